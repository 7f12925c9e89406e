//! A flow-curve point: a suspension file in the paper's terms becomes a derived scene and an
//! initial cloud (`rheodem prepare`), is run through the protocol (`rheodem run`), and ends as
//! `summary.json` ([`crate::drive::summary`]) with every input, every derived parameter and the
//! steady-state rheology with its error bars.
//!
//! A point of R > 1 replicas runs replica k (seed `seed + k`) in `OUT/replica_k/`, each a
//! complete run directory, as many at a time as there are threads (each replica's parallel
//! loops get an equal share of them; the results do not depend on it), and writes the
//! summary of all of them to `OUT/summary.json`. A point of one run is run in `OUT` itself.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::Instant;

use crate::config::scene::Scene;
use crate::config::suspension::Suspension;
use crate::drive::protocol::SteadyRheology;
use crate::drive::run::{run_scene_with, RunOptions, RunReport};
use crate::drive::summary::{summarize, RunOutcome, RunRecord, Summary};
use crate::engine::integrator::Integrator;
use crate::error::Error;

/// Whether a TOML file is a suspension file (it has a `[suspension]` table).
pub fn is_suspension_file(path: &Path) -> Result<bool, Error> {
    let text = std::fs::read_to_string(path).map_err(|source| Error::Io {
        path: path.display().to_string(),
        source,
    })?;
    Ok(text
        .parse::<toml::Table>()
        .map(|t| t.contains_key("suspension"))
        .unwrap_or(false))
}

/// Write `derived.toml` and `initial.csv` for a suspension file into `out`; returns the
/// suspension and the derived scene as read back from `derived.toml`.
pub fn prepare(path: &Path, out: &Path) -> Result<(Suspension, Scene), Error> {
    let susp = Suspension::from_file(path)?;
    let scene = prepare_suspension(&susp, &path.display().to_string(), out)?;
    Ok((susp, scene))
}

/// Write `derived.toml` and `initial.csv` of `susp` (read from `source`) into `out`; returns
/// the derived scene as read back from `derived.toml`.
pub fn prepare_suspension(susp: &Suspension, source: &str, out: &Path) -> Result<Scene, Error> {
    let derived = susp.derive().map_err(|source_err| Error::Config {
        path: source.to_string(),
        source: source_err,
    })?;
    derived.write(out, source)?;
    Scene::from_file(&out.join("derived.toml"))
}

/// What a point's runs did in this invocation.
#[derive(Debug, Clone)]
pub struct PointReport {
    /// Each run's report (`None`: finished in an earlier invocation and kept as it was).
    pub runs: Vec<Option<RunReport>>,
    /// Wall time of this invocation \[s\].
    pub wall_seconds: f64,
    /// Whether a run was interrupted (its checkpoint written; the point is not finished).
    pub interrupted: bool,
    /// The summary written (none when interrupted).
    pub summary: Option<Summary>,
}

/// The directory of replica `k` of a point of `replicas` runs in `out`.
pub fn replica_dir(out: &Path, replicas: usize, k: usize) -> PathBuf {
    match replicas {
        1 => out.to_path_buf(),
        _ => out.join(format!("replica_{k}")),
    }
}

/// Whether `dir` holds a finished run (its steady state, and no checkpoint of a later part).
fn finished(dir: &Path) -> bool {
    dir.join("steady.json").exists()
        && dir.join("run.json").exists()
        && !dir.join("checkpoint.bin").exists()
}

fn read_json<T: serde::de::DeserializeOwned>(path: &Path) -> Result<T, Error> {
    let text = std::fs::read_to_string(path).map_err(|source| Error::Io {
        path: path.display().to_string(),
        source,
    })?;
    serde_json::from_str(&text).map_err(|e| Error::Csv {
        path: path.display().to_string(),
        message: format!("not what rheodem wrote: {e}"),
    })
}

/// What summary.json records of a finished run in `dir`: dt, what bound it, the time scales of
/// its smallest sphere, steps, the switch step, the integrator; and the run's warnings.
fn run_record(
    susp: &Suspension,
    scene: &Scene,
    dir: &Path,
    rel: &str,
) -> Result<(RunRecord, Vec<String>), Error> {
    let run: serde_json::Value = read_json(&dir.join("run.json"))?;
    let r_min = scene
        .spheres
        .iter()
        .map(|s| s.radius)
        .fold(f64::INFINITY, f64::min);
    let scales = susp.time_scales(r_min);
    // What set dt: the integrator's own limit (the leapfrog's is the smallest time scale).
    let binding = match susp.integrator {
        Integrator::Leapfrog => scales.binding().1,
        Integrator::Implicit => "contact stiffness sqrt(m/kn)",
        Integrator::Coupled => "adaptive (coupled): strain_per_step and gap_change",
    };
    let derived = serde_json::json!({
        "density": susp.density(),
        "dt": run["dt"],
        "time_scales": scales,
        "dt_binding": binding,
        "cell_side_initial": scene.cell.h[(0, 0)],
        "record_every": scene.run.record_every,
        "switch_step": run["switch_step"],
        "steps": run["steps"],
        "integrator": run["integrator"],
        "coupled": run["coupled"],
        "wall_seconds": run["wall_seconds"],
    });
    let warnings = run["warnings"]
        .as_array()
        .map(|w| {
            w.iter()
                .filter_map(|x| x.as_str().map(String::from))
                .collect()
        })
        .unwrap_or_default();
    let record = RunRecord {
        dir: rel.to_string(),
        seed: susp.spec.seed,
        derived,
    };
    Ok((record, warnings))
}

/// Run one replica (`susp` has its seed) in `dir`, or take its finished result: continued
/// from its checkpoint under `resume`, started afresh otherwise (and under `resume` when a
/// replica of several had not written a checkpoint yet). `None`: interrupted.
fn run_replica(
    susp: &Suspension,
    source: &str,
    dir: &Path,
    rel: &str,
    several: bool,
    opts: &RunOptions,
) -> Result<(Option<RunOutcome>, Option<RunReport>), Error> {
    if opts.resume && finished(dir) {
        let scene = Scene::from_file(&dir.join("derived.toml"))?;
        return Ok((Some(outcome(susp, &scene, dir, rel)?), None));
    }
    let resume = opts.resume && (!several || dir.join("checkpoint.bin").exists());
    let scene = if resume {
        Scene::from_file(&dir.join("derived.toml"))?
    } else {
        prepare_suspension(susp, source, dir)?
    };
    let opts = RunOptions {
        resume,
        ..opts.clone()
    };
    let report = run_scene_with(&scene, dir, &opts)?;
    if report.interrupted {
        return Ok((None, Some(report)));
    }
    Ok((Some(outcome(susp, &scene, dir, rel)?), Some(report)))
}

fn outcome(susp: &Suspension, scene: &Scene, dir: &Path, rel: &str) -> Result<RunOutcome, Error> {
    let steady: SteadyRheology = read_json(&dir.join("steady.json"))?;
    let (record, warnings) = run_record(susp, scene, dir, rel)?;
    Ok(RunOutcome {
        record,
        steady,
        warnings,
    })
}

/// Run a suspension point from its file: see [`run_suspension`].
pub fn run_point(path: &Path, out: &Path, opts: &RunOptions) -> Result<PointReport, Error> {
    let susp = Suspension::from_file(path)?;
    run_suspension(&susp, &path.display().to_string(), out, opts)
}

/// Run the point `susp` (read from `source`) into `out`: its R replicas (prepared, unless
/// resumed), then `summary.json`. A replica that fails does not stop the others; the first
/// failure is returned once they have finished.
pub fn run_suspension(
    susp: &Suspension,
    source: &str,
    out: &Path,
    opts: &RunOptions,
) -> Result<PointReport, Error> {
    let started = Instant::now();
    let r = susp.spec.replicas;
    std::fs::create_dir_all(out).map_err(|source| Error::Io {
        path: out.display().to_string(),
        source,
    })?;
    let threads = rayon::current_num_threads();
    let workers = r.min(threads).max(1);
    let per_replica = (threads / workers).max(1);
    let bars = (r > 1 && opts.progress).then(indicatif::MultiProgress::new);
    let results: Vec<Mutex<Option<Result<_, Error>>>> = (0..r).map(|_| Mutex::new(None)).collect();
    let next = AtomicUsize::new(0);
    let work = |k: usize| {
        let replica = match r {
            1 => susp.clone(),
            _ => susp.replica(k),
        };
        let dir = replica_dir(out, r, k);
        let rel = match r {
            1 => ".".to_string(),
            _ => format!("replica_{k}"),
        };
        let opts = RunOptions {
            bars: bars.clone(),
            label: if r > 1 { rel.clone() } else { String::new() },
            ..opts.clone()
        };
        run_replica(&replica, source, &dir, &rel, r > 1, &opts).map_err(|e| match r {
            1 => e,
            _ => Error::Replica {
                dir: dir.display().to_string(),
                seed: replica.spec.seed,
                source: Box::new(e),
            },
        })
    };
    if workers == 1 {
        // One at a time, on the calling thread's pool.
        for (k, slot) in results.iter().enumerate() {
            if opts
                .interrupt
                .as_deref()
                .is_some_and(|f| f.load(Ordering::SeqCst))
            {
                break; // Ctrl-C: start no further replica
            }
            *slot.lock().expect("lock") = Some(work(k));
        }
    } else {
        std::thread::scope(|s| {
            for _ in 0..workers {
                s.spawn(|| {
                    let pool = rayon::ThreadPoolBuilder::new()
                        .num_threads(per_replica)
                        .build()
                        .expect("a thread pool");
                    loop {
                        if opts
                            .interrupt
                            .as_deref()
                            .is_some_and(|f| f.load(Ordering::SeqCst))
                        {
                            break; // Ctrl-C: start no further replica
                        }
                        let k = next.fetch_add(1, Ordering::SeqCst);
                        let Some(slot) = results.get(k) else { break };
                        let res = pool.install(|| work(k));
                        *slot.lock().expect("lock") = Some(res);
                    }
                });
            }
        });
    }
    let mut outcomes = Vec::with_capacity(r);
    let mut runs = Vec::with_capacity(r);
    let mut interrupted = false;
    let mut first_error = None;
    for slot in results {
        match slot.into_inner().expect("lock") {
            // Not started: interrupted before its turn.
            None => {
                interrupted = true;
                runs.push(None);
            }
            Some(Ok((outcome, report))) => {
                interrupted |= outcome.is_none();
                outcomes.extend(outcome);
                runs.push(report);
            }
            Some(Err(e)) => {
                first_error.get_or_insert(e);
            }
        }
    }
    if let Some(e) = first_error {
        return Err(e);
    }
    let wall_seconds = started.elapsed().as_secs_f64();
    let summary = (!interrupted).then(|| summarize(susp, &outcomes, wall_seconds));
    if let Some(s) = &summary {
        s.write(&out.join("summary.json"))?;
    }
    Ok(PointReport {
        runs,
        wall_seconds,
        interrupted,
        summary,
    })
}
