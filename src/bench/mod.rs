//! Benchmarks: `rheodem bench terms` (the cost of each optional term of the law per step) and
//! `rheodem bench scaling` (the two-thread speedup of an ideal parallel loop on this machine),
//! `rheodem bench coupled` (steps and CPU time of a flow-curve point for the three integrators).

pub mod coupled;
pub mod scaling;
pub mod terms;

/// Seconds the threads of this process have spent on a CPU (`CLOCK_PROCESS_CPUTIME_ID`);
/// `None` where it is not known.
#[cfg(unix)]
pub fn process_cpu_seconds() -> Option<f64> {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: clock_gettime writes one timespec through the valid pointer it is given.
    let rc = unsafe { libc::clock_gettime(libc::CLOCK_PROCESS_CPUTIME_ID, &mut ts) };
    (rc == 0).then_some(ts.tv_sec as f64 + ts.tv_nsec as f64 * 1e-9)
}

/// Not known here.
#[cfg(not(unix))]
pub fn process_cpu_seconds() -> Option<f64> {
    None
}
