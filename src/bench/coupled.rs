//! `rheodem bench coupled`: steps, cost per step and CPU time of a strain-10 flow-curve point
//! for YADE's leapfrog, the implicit self-coupling integrator and the coupled integrator, side
//! by side in one invocation, on the paper's St = 7·10⁻⁴ (by default N = 250, φ = 0.60 and
//! 0.66, γ̇* = 10⁻⁹, 10⁻⁷, 10⁻⁵, 10⁻³).
//!
//! For each (φ, γ̇*) the sheared state is prepared once: the suspension's compress-then-shear
//! protocol with the implicit integrator (cheap, and the same compression for all three
//! methods), to a post-compression strain of 0.05. From that state, on one thread (a pool of
//! its own, whatever `-j` says; the preparation uses every thread):
//!
//! * **leapfrog** (dt = `dt_factor` × the binding time scale, YADE's rule) and **implicit**
//!   (dt = `dt_factor` × t_contact) run `--fixed-steps` steps; their dt is fixed, so the steps
//!   of a strain-10 point are exactly 10 / (γ̇ dt): *the run is cut after those steps and its
//!   step count and CPU time extrapolated* (said in the table);
//! * **coupled** (its defaults, or `--strain-per-step`, `--gap-change`) runs `--coupled-strain`
//!   of strain after a warm-up of `--warmup-strain` (dt grows from the implicit one to its
//!   accuracy bound), and its steps per unit strain over the measured part give its count for
//!   strain 10 (extrapolated too, from a measured strain).
//!
//! Beside the costs, each row gives the contact number Z averaged over the timed steps
//! (counted outside the timing) and, for the coupled integrator, its Newton iterations per step
//! and the steps it redid with a smaller dt: a change that makes the coupled step cheaper by
//! changing the physics shows as a Z away from the fixed-dt methods' from the same prepared
//! state (their window is the first few steps from it, the coupled one's follows the warm-up,
//! so expect them to differ by Z's drift over the warm-up, ~10 %, not by a factor). (One did: taking the asperity-contact stiffness for pairs just out of contact made
//! the step at φ = 0.60, γ̇* = 10⁻⁹ 2.2 times cheaper here, by Newton stopping early on a
//! Jacobian too stiff for closing pairs, and the contacts never formed: Z 0.35 against 3.84 over
//! a whole point.)
//!
//! Cost per step is the process CPU time per step (one thread: wall and CPU agree on a quiet
//! machine); the CPU time per point is steps × cost, and the ratios are the leapfrog's and the
//! implicit integrator's over the coupled one's, measured in the same invocation. The
//! compression (about ln((φ − φ_init)/tolerance)/gain ≈ 10⁴ steps for every method) is left out
//! of the counts, and said so.
//!
//! With `--prepared DIR` each point's prepared state is written to DIR as a checkpoint (named
//! after n, φ, γ̇*, St and the seed) and read back by later invocations instead of being
//! prepared again, so that the integrators' settings can be compared on the same states.

use std::io::Write;
use std::path::PathBuf;

use clap::Args;

use crate::charts::engine::prepare_suspension_with;
use crate::config::suspension::Suspension;
use crate::config::suspension::TimeScales;
use crate::drive::checkpoint::Checkpoint;
use crate::drive::stepping::Updaters;
use crate::engine::coupled::CoupledSettings;
use crate::engine::integrator::Integrator;
use crate::engine::simulation::{Simulation, Snapshot};
use crate::error::{ConfigError, Error};

/// Options of `rheodem bench coupled`.
#[derive(Debug, Clone, Args)]
pub struct CoupledArgs {
    /// Spheres.
    #[arg(long, default_value_t = 250)]
    pub n: usize,
    /// Volume fractions.
    #[arg(long, value_delimiter = ',', default_value = "0.60,0.66")]
    pub phi: Vec<f64>,
    /// Dimensionless shear rates γ̇*.
    #[arg(long, value_delimiter = ',', default_value = "1e-9,1e-7,1e-5,1e-3")]
    pub gdot: Vec<f64>,
    /// Stokes number.
    #[arg(long, default_value_t = 7e-4)]
    pub stokes: f64,
    /// Seed of the initial cloud.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Steps timed for the fixed-dt integrators (leapfrog, implicit).
    #[arg(long, default_value_t = 1500)]
    pub fixed_steps: u64,
    /// Strain of the coupled integrator's warm-up (its dt grows to its bound).
    #[arg(long, default_value_t = 0.05)]
    pub warmup_strain: f64,
    /// Strain the coupled integrator is timed over.
    #[arg(long, default_value_t = 0.25)]
    pub coupled_strain: f64,
    /// The coupled integrator's strain_per_step (default: its own).
    #[arg(long)]
    pub strain_per_step: Option<f64>,
    /// The coupled integrator's gap_change (default: its own).
    #[arg(long)]
    pub gap_change: Option<f64>,
    /// The coupled integrator's newton_tol (default: its own).
    #[arg(long)]
    pub newton_tol: Option<f64>,
    /// The coupled integrator's force_tol (default: its own).
    #[arg(long)]
    pub force_tol: Option<f64>,
    /// The coupled integrator's cg_tol (default: its own).
    #[arg(long)]
    pub cg_tol: Option<f64>,
    /// Keep the prepared sheared states in this folder (one checkpoint per point, named after
    /// n, φ, γ̇*, St and seed) and reuse them when the bench is run again: the preparation
    /// takes most of a point's time.
    #[arg(long)]
    pub prepared: Option<PathBuf>,
    /// Output directory (OUT/coupled.csv).
    #[arg(short, long, default_value = "out/bench_coupled")]
    pub out: PathBuf,
}

/// The prepared state of `susp` (strain 0.05 past the compression), from `cache` when it holds
/// one for this point, else prepared (and written there when a cache is given).
fn prepared_state(
    susp: &Suspension,
    a: &CoupledArgs,
    phi: f64,
    gdot: f64,
) -> Result<(Snapshot, TimeScales), Error> {
    let scales = susp
        .derive()
        .map_err(|source| Error::Config {
            path: "bench coupled point".into(),
            source,
        })?
        .scales;
    let dir = a.prepared.as_ref().map(|root| {
        root.join(format!(
            "n{}_phi{phi}_gdot{gdot:e}_st{:e}_seed{}",
            a.n, a.stokes, a.seed
        ))
    });
    if let Some(dir) = dir.as_ref().filter(|d| d.join("checkpoint.bin").exists()) {
        return Ok((Checkpoint::read(dir)?.sim, scales));
    }
    let prep = prepare_suspension_with(susp, 0.05, false)?;
    if let Some(dir) = &dir {
        std::fs::create_dir_all(dir).map_err(|source| Error::Io {
            path: dir.display().to_string(),
            source,
        })?;
        let none = Updaters {
            stepper: None,
            controller: None,
        };
        Checkpoint::new(prep.snapshot.clone(), none, 0).write(dir)?;
    }
    Ok((prep.snapshot, scales))
}

/// One method at one point.
#[derive(Debug, Clone, Copy)]
struct Measured {
    /// Steps of a strain-10 point (extrapolated from the measured strain).
    steps_10: f64,
    /// CPU seconds per step.
    cost: f64,
    /// dt range used.
    dt: (f64, f64),
    /// The contact number Z averaged over the timed steps (after each): a solver change that
    /// made a step cheaper by changing the physics shows here, against the fixed-dt methods'
    /// Z from the same prepared state.
    z: f64,
    /// Coupled only: Newton iterations per accepted step, and the steps redone with a smaller
    /// dt, over the timed steps (NaN for the others).
    newton_per_step: f64,
    rejected: f64,
}

impl Measured {
    fn cpu_10(&self) -> f64 {
        self.steps_10 * self.cost
    }
}

/// A CSV field: empty for NaN (a column that does not apply to the method).
fn blank_nan(x: f64) -> String {
    if x.is_nan() {
        String::new()
    } else {
        format!("{x:e}")
    }
}

/// CPU time of this process \[s\] (all its threads).
fn cpu_seconds() -> f64 {
    #[cfg(unix)]
    {
        let mut ts = libc::timespec {
            tv_sec: 0,
            tv_nsec: 0,
        };
        // SAFETY: clock_gettime writes into the timespec it is given.
        unsafe { libc::clock_gettime(libc::CLOCK_PROCESS_CPUTIME_ID, &mut ts) };
        ts.tv_sec as f64 + ts.tv_nsec as f64 * 1e-9
    }
    #[cfg(not(unix))]
    {
        static START: std::sync::OnceLock<std::time::Instant> = std::sync::OnceLock::new();
        START
            .get_or_init(std::time::Instant::now)
            .elapsed()
            .as_secs_f64()
    }
}

/// Run `sim` until its time passes `until` (or for `steps` steps); returns steps, the CPU s of
/// the steps, and the mean contact number Z after them (counted outside the timing).
fn run_until(sim: &mut Simulation, until: f64, steps: u64) -> Result<(u64, f64, f64), Error> {
    let mut cpu = 0.;
    let mut contacts = 0usize;
    let mut k = 0;
    while sim.time < until && k < steps {
        let t0 = cpu_seconds();
        sim.step()?;
        cpu += cpu_seconds() - t0;
        contacts += sim.contacts();
        k += 1;
    }
    let z = 2.0 * contacts as f64 / (k.max(1) as f64 * sim.particles.len() as f64);
    Ok((k, cpu, z))
}

fn fixed(
    snap: &Snapshot,
    integrator: Integrator,
    dt: f64,
    gdot: f64,
    steps: u64,
) -> Result<Measured, Error> {
    let mut sim = Simulation::from_snapshot(snap.clone().with_integrator(
        integrator,
        dt,
        CoupledSettings::defaults(dt),
    ));
    sim.observe_parts = false;
    sim.step()?; // the neighbour list is rebuilt after a restore
    let (k, cpu, z) = run_until(&mut sim, f64::INFINITY, steps)?;
    Ok(Measured {
        steps_10: 10.0 / (gdot * dt),
        cost: cpu / k as f64,
        dt: (dt, dt),
        z,
        newton_per_step: f64::NAN,
        rejected: f64::NAN,
    })
}

fn coupled(
    snap: &Snapshot,
    settings: CoupledSettings,
    dt: f64,
    gdot: f64,
    a: &CoupledArgs,
) -> Result<Measured, Error> {
    let mut sim = Simulation::from_snapshot(snap.clone().with_integrator(
        Integrator::Coupled,
        dt,
        settings,
    ));
    let t_start = sim.time;
    run_until(&mut sim, t_start + a.warmup_strain / gdot, u64::MAX)?;
    let t_measure = sim.time;
    let before = sim.coupled_stats;
    let (k, cpu, z) = run_until(&mut sim, t_measure + a.coupled_strain / gdot, u64::MAX)?;
    let strain = gdot * (sim.time - t_measure);
    let after = sim.coupled_stats;
    if std::env::var_os("RHEODEM_BENCH_DEBUG").is_some() {
        eprintln!("coupled: {after:?}");
    }
    Ok(Measured {
        steps_10: k as f64 * 10.0 / strain,
        cost: cpu / k as f64,
        dt: (after.dt_min_used, after.dt_max_used),
        z,
        newton_per_step: (after.newton_iterations - before.newton_iterations) as f64
            / (after.steps - before.steps).max(1) as f64,
        rejected: (after.rejected - before.rejected) as f64,
    })
}

/// `rheodem bench coupled`: print the table and write OUT/coupled.csv.
pub fn run_coupled_bench(a: &CoupledArgs) -> Result<(), Error> {
    let bad = |field: &str, v: String, why: &str| Error::Config {
        path: "bench coupled".into(),
        source: ConfigError::new(field, v, why),
    };
    if a.n < 20 {
        return Err(bad("--n", a.n.to_string(), "must be >= 20"));
    }
    if !(a.coupled_strain > 0. && a.warmup_strain >= 0.) {
        return Err(bad(
            "--coupled-strain",
            a.coupled_strain.to_string(),
            "must be > 0",
        ));
    }
    std::fs::create_dir_all(&a.out).map_err(|source| Error::Io {
        path: a.out.display().to_string(),
        source,
    })?;
    let csv_path = a.out.join("coupled.csv");
    let mut csv = std::fs::File::create(&csv_path).map_err(|source| Error::Io {
        path: csv_path.display().to_string(),
        source,
    })?;
    let io = |source| Error::Io {
        path: csv_path.display().to_string(),
        source,
    };
    writeln!(
        csv,
        "phi,gdot_star,method,dt_min,dt_max,steps_strain10,ms_per_step,cpu_s_strain10,extrapolated_from_strain,z,newton_per_step,rejected_steps"
    )
    .map_err(io)?;
    println!(
        "rheodem bench coupled: N = {}, St = {:e}, one thread; steps and CPU time of the shear of a strain-10 point \
         (the compression, ~1e4 steps for every method, left out). Leapfrog and implicit: cut after {} steps and \
         extrapolated (fixed dt); coupled: measured over strain {} after a warm-up of {}, extrapolated.",
        a.n, a.stokes, a.fixed_steps, a.coupled_strain, a.warmup_strain
    );
    println!(
        "{:>5} {:>8} | {:>10} {:>8} {:>10} | {:>10} {:>8} {:>10} | {:>9} {:>8} {:>10} {:>19} | {:>6} {:>8} {:>8} | {:>6} {:>6} {:>6} {:>6}",
        "phi", "gdot*", "leap steps", "ms/step", "leap cpu s", "impl steps", "ms/step", "impl cpu s",
        "cpl steps", "ms/step", "cpl cpu s", "cpl dt range", "cost x", "leap/cpl", "impl/cpl",
        "Z leap", "Z cpl", "newton", "redone"
    );
    for &phi in &a.phi {
        for &gdot in &a.gdot {
            let text = format!(
                "[suspension]\nn = {}\nphi = {phi}\ngdot_star = {gdot:e}\nstokes = {:e}\nseed = {}\n\
                 [protocol]\nintegrator = \"implicit\"\nstrain = 1.0\naverage_strain = 0.5\n",
                a.n, a.stokes, a.seed
            );
            let susp = Suspension::from_toml(&text).map_err(|source| Error::Config {
                path: "bench coupled point".into(),
                source,
            })?;
            // The preparation on every thread the run has; the timed runs on one.
            let (snapshot, s) = prepared_state(&susp, a, phi, gdot)?;
            let dt_leap = 0.15 * s.binding().0;
            let dt_impl = 0.15 * s.t_contact;
            let one = rayon::ThreadPoolBuilder::new()
                .num_threads(1)
                .build()
                .map_err(|e| bad("threads", "1".into(), &e.to_string()))?;
            let leap = one.install(|| {
                fixed(
                    &snapshot,
                    Integrator::Leapfrog,
                    dt_leap,
                    gdot,
                    a.fixed_steps,
                )
            })?;
            let imp = one.install(|| {
                fixed(
                    &snapshot,
                    Integrator::Implicit,
                    dt_impl,
                    gdot,
                    a.fixed_steps,
                )
            })?;
            let mut settings = CoupledSettings::defaults(dt_impl);
            if let Some(x) = a.strain_per_step {
                settings.strain_per_step = x;
            }
            if let Some(x) = a.gap_change {
                settings.gap_change = x;
            }
            if let Some(x) = a.newton_tol {
                settings.newton_tol = x;
            }
            if let Some(x) = a.force_tol {
                settings.force_tol = x;
            }
            if let Some(x) = a.cg_tol {
                settings.cg_tol = x;
            }
            let cpl = one.install(|| coupled(&snapshot, settings, dt_impl, gdot, a))?;
            println!(
                "{phi:>5.2} {gdot:>8.0e} | {:>10.3e} {:>8.3} {:>10.3e} | {:>10.3e} {:>8.3} {:>10.3e} | {:>9.0} {:>8.3} {:>10.3e} {:>9.2e}-{:>9.2e} | {:>6.1} {:>8.1} {:>8.1} | {:>6.2} {:>6.2} {:>6.2} {:>6}",
                leap.steps_10, leap.cost * 1e3, leap.cpu_10(),
                imp.steps_10, imp.cost * 1e3, imp.cpu_10(),
                cpl.steps_10, cpl.cost * 1e3, cpl.cpu_10(), cpl.dt.0, cpl.dt.1,
                cpl.cost / leap.cost, leap.cpu_10() / cpl.cpu_10(), imp.cpu_10() / cpl.cpu_10(),
                leap.z, cpl.z, cpl.newton_per_step, cpl.rejected
            );
            for (name, m, from) in [
                ("leapfrog", &leap, gdot * dt_leap * a.fixed_steps as f64),
                ("implicit", &imp, gdot * dt_impl * a.fixed_steps as f64),
                ("coupled", &cpl, a.coupled_strain),
            ] {
                writeln!(
                    csv,
                    "{phi},{gdot:e},{name},{:e},{:e},{:e},{:e},{:e},{from:e},{:e},{},{}",
                    m.dt.0,
                    m.dt.1,
                    m.steps_10,
                    m.cost * 1e3,
                    m.cpu_10(),
                    m.z,
                    blank_nan(m.newton_per_step),
                    blank_nan(m.rejected)
                )
                .map_err(io)?;
            }
        }
    }
    println!("written {}", csv_path.display());
    Ok(())
}
