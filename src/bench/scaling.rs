//! `rheodem bench scaling`: the two-thread speedup this machine gives, right now, to an ideal
//! parallel loop — the yardstick for the engine's own 2-thread / 1-thread ratio.
//!
//! The loop has the shape of the pair loop of a step on `bench/paper_n1000` and none of its
//! costs beyond arithmetic: `--regions` parallel loops one after the other, each over
//! `--items` independent items in the pair loop's fixed chunks, each item about as much
//! floating-point work as the law's step of one pair (square roots, logarithms, divisions, as in the law) on
//! nothing but its own index, writing one number. There is no shared data to move between the
//! cores and no sequential part, so whatever keeps its ratio below 2 — another tenant on the
//! host's cores, a lower clock with both cores busy, the time a sleeping thread takes to wake —
//! bounds what any program gets from the second core at that moment. One-thread and
//! two-thread measurements alternate, each in its own rayon pool entered the way the `run`
//! command enters its pool, and the fastest of `--repeats` of each is kept (noise only ever
//! adds time).

use std::time::Instant;

use clap::Args;
use rayon::prelude::*;

use crate::error::{ConfigError, Error};

/// Options of `rheodem bench scaling`.
#[derive(Debug, Clone, Args)]
pub struct ScalingArgs {
    /// Independent items per parallel loop (the bench scene has about 19 000 interactions).
    #[arg(long, default_value_t = 19_000)]
    pub items: usize,
    /// Parallel loops per measurement, one after the other (as steps are).
    #[arg(long, default_value_t = 400)]
    pub regions: usize,
    /// Measurements of each thread count; the fastest is kept.
    #[arg(long, default_value_t = 5)]
    pub repeats: usize,
}

/// Items per task, as in the pair loop.
const CHUNK: usize = 256;

/// What the measurement found: the fastest wall time per loop with one and two threads \[s\].
#[derive(Debug, Clone, Copy)]
pub struct Scaling {
    /// One thread.
    pub one: f64,
    /// Two threads.
    pub two: f64,
}

impl Scaling {
    /// One-thread time over two-thread time.
    pub fn ratio(&self) -> f64 {
        self.one / self.two
    }
}

/// A few tens of nanoseconds of arithmetic that depends only on `k`.
fn item_work(k: usize) -> f64 {
    let mut x = 1.5 + (k % 977) as f64 * 1e-3;
    for _ in 0..4 {
        x = (x.ln() + 2.0 * x.sqrt()) / (1.0 + 0.25 * x) + 1.0;
    }
    x
}

/// A bad option, named with its value.
fn bad(field: &str, value: String, why: &str) -> Error {
    Error::Config {
        path: "rheodem bench scaling".into(),
        source: ConfigError::new(field, value, why),
    }
}

/// Wall time of `regions` loops over `items` items on a pool of `threads` threads [s].
fn measure(threads: usize, items: usize, regions: usize) -> Result<f64, Error> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| bad("threads", threads.to_string(), &e.to_string()))?;
    let mut out = vec![0.0f64; items];
    let wall = pool.install(|| {
        let start = Instant::now();
        for _ in 0..regions {
            out.par_chunks_mut(CHUNK)
                .enumerate()
                .for_each(|(c, chunk)| {
                    for (k, y) in chunk.iter_mut().enumerate() {
                        *y = item_work(c * CHUNK + k);
                    }
                });
            std::hint::black_box(&out);
        }
        start.elapsed().as_secs_f64()
    });
    Ok(wall / regions as f64)
}

/// Alternate one-thread and two-thread measurements; keep the fastest of each.
pub fn measure_scaling(a: &ScalingArgs) -> Result<Scaling, Error> {
    for (field, v) in [
        ("--items", a.items),
        ("--regions", a.regions),
        ("--repeats", a.repeats),
    ] {
        if v == 0 {
            return Err(bad(field, "0".into(), "must be >= 1"));
        }
    }
    let (mut one, mut two) = (f64::INFINITY, f64::INFINITY);
    for _ in 0..a.repeats {
        one = one.min(measure(1, a.items, a.regions)?);
        two = two.min(measure(2, a.items, a.regions)?);
    }
    Ok(Scaling { one, two })
}

/// Run `rheodem bench scaling` and print its two lines.
pub fn run_scaling(a: &ScalingArgs) -> Result<(), Error> {
    let s = measure_scaling(a)?;
    println!(
        "ideal parallel loop ({} loops of {} independent items, fastest of {}): \
         1 thread {:.3} ms/loop, 2 threads {:.3} ms/loop",
        a.regions,
        a.items,
        a.repeats,
        1e3 * s.one,
        1e3 * s.two
    );
    println!("ideal parallel loop 2 threads / 1 thread: {:.2}", s.ratio());
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn item_work_is_finite_and_depends_on_the_index() {
        let (a, b) = (item_work(0), item_work(1));
        assert!(a.is_finite() && b.is_finite());
        assert_ne!(a, b);
    }

    #[test]
    fn zero_items_is_refused_by_name() {
        let a = ScalingArgs {
            items: 0,
            regions: 1,
            repeats: 1,
        };
        let e = measure_scaling(&a).unwrap_err().to_string();
        assert!(e.contains("--items") && e.contains('0'), "{e}");
    }
}
