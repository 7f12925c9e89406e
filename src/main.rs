//! The `rheodem` command line: parse, call the library, print.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};
use rheodem::config::PairCase;
use rheodem::error::Error;

#[derive(Parser)]
#[command(
    name = "rheodem",
    version,
    about = "Rheology of dense suspensions of soft spheres, YADE-compatible",
    after_help = "--out/-o names a directory for the commands that write several files (run, \
                  sweep, prepare, pack, chart, bench), the file itself for pair, and a path \
                  without extension for plot (OUT.png and OUT.svg)."
)]
struct Cli {
    /// Threads of the parallel loops, given before the command (default: RAYON_NUM_THREADS if
    /// set, else every core). Results do not depend on it.
    #[arg(short = 'j', long, value_parser = clap::value_parser!(u32).range(1..))]
    threads: Option<u32>,
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run a pair case (two spheres in prescribed motion) and write one CSV row per step.
    Pair {
        /// The case file (TOML).
        case: PathBuf,
        /// Output CSV.
        #[arg(short, long)]
        out: PathBuf,
    },
    /// Run a scene file (docs/scene-format.md) or a suspension file (docs/protocol.md: the
    /// compress-then-shear protocol, ending with summary.json) into the output directory.
    Run {
        /// The scene or suspension file (TOML).
        scene: PathBuf,
        /// Output directory.
        #[arg(short, long)]
        out: PathBuf,
        /// Continue from OUT/checkpoint.bin.
        #[arg(long, conflicts_with = "force")]
        resume: bool,
        /// Overwrite the results or the checkpoint of an earlier run in OUT (without it, such
        /// an OUT is refused).
        #[arg(long)]
        force: bool,
        /// Minutes of wall time between checkpoints (0: only on Ctrl-C).
        #[arg(long, default_value_t = 5.0)]
        checkpoint_minutes: f64,
        /// No progress bar.
        #[arg(long)]
        quiet: bool,
        /// Replicas of a suspension point (seeds seed, seed + 1, ...; overrides [suspension]
        /// replicas): the error bars are then the replicas' standard error.
        #[arg(long, value_parser = clap::value_parser!(u32).range(1..=rheodem::config::suspension::MAX_REPLICAS as i64))]
        replicas: Option<u32>,
    },
    /// Run a grid of flow-curve points (phi x gdot*) in parallel, skipping points already done,
    /// and collect OUT/flowcurves.csv; or, with --emit-slurm, write a Slurm job-array script.
    Sweep {
        /// The sweep file (TOML).
        sweep: PathBuf,
        /// Output directory (default: next to the sweep file, named after it).
        #[arg(short, long)]
        out: Option<PathBuf>,
        /// Only lay out the points and write OUT/sweep.slurm (one point per array task).
        #[arg(long)]
        emit_slurm: bool,
        /// Run at most this many of the points not yet done (in the file's order, φ-major),
        /// then collect: one slice of a campaign.
        #[arg(long)]
        limit: Option<usize>,
    },
    /// Gather the summary.json of every point directory under DIR into DIR/flowcurves.csv, and
    /// what each point cost (integrator, steps, dt, iterations, CPU time, commit) into
    /// DIR/costs.csv.
    Collect {
        /// The sweep directory.
        dir: PathBuf,
    },
    /// Derive a suspension file into OUT/derived.toml and OUT/initial.csv (what YADE's
    /// yade_scripts/rheology.py reads), without running.
    Prepare {
        /// The suspension file.
        suspension: PathBuf,
        /// Output directory.
        #[arg(short, long)]
        out: PathBuf,
    },
    /// Write a dense random packing and a scene with the paper's parameters (a = 1, E = 1,
    /// eta0 = 1, simple shear) into a directory: DIR/scene.toml and DIR/initial.csv.
    Pack {
        /// Number of spheres.
        #[arg(long, default_value_t = 1000)]
        n: usize,
        /// Volume fraction (counting the roughness layer).
        #[arg(long, default_value_t = 0.60)]
        phi: f64,
        /// Random seed.
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Dimensionless shear rate gdot* = eta0 gdot / E.
        #[arg(long, default_value_t = 1e-4)]
        gdot_star: f64,
        /// Stokes number St = rho a^2 gdot / eta0.
        #[arg(long, default_value_t = 7e-4)]
        stokes: f64,
        /// Roughness eps.
        #[arg(long, default_value_t = 1e-3)]
        eps: f64,
        /// Asperity stiffness factor.
        #[arg(long, default_value_t = 5e4)]
        keps: f64,
        /// Detection factor.
        #[arg(long, default_value_t = 2.0)]
        detection_factor: f64,
        /// MaxDist in units of a.
        #[arg(long, default_value_t = 2.0)]
        max_dist: f64,
        /// Steps of the scene's run.
        #[arg(long, default_value_t = 1000)]
        steps: u64,
        /// Timeseries row every N steps.
        #[arg(long, default_value_t = 10)]
        record_every: u64,
        /// Output directory.
        #[arg(short, long)]
        out: PathBuf,
    },
    /// Compare a result CSV with a reference CSV, column by column; exit 1 when any is out of
    /// tolerance. Each column shows its column error (relative to the column's largest
    /// magnitude), its row error (each row relative to its own magnitude, floored at --floor),
    /// how many rows differ in their bits and the largest distance in ulps.
    Compare {
        /// Reference CSV (e.g. YADE's).
        reference: PathBuf,
        /// CSV to check.
        ours: PathBuf,
        /// Largest allowed error relative to each column's largest magnitude in the reference;
        /// 0 means bit for bit (every row the same f64).
        #[arg(long, default_value_t = 1e-9)]
        rtol: f64,
        /// Also require every row within this error relative to its own magnitude (floored at
        /// --floor); 0 means bit for bit.
        #[arg(long)]
        row_rtol: Option<f64>,
        /// Absolute floor of the row error: a reference value smaller than this in magnitude
        /// counts as this large.
        #[arg(long, default_value_t = rheodem::drive::compare::DEFAULT_FLOOR)]
        floor: f64,
    },
    /// Fit flow curves: critical scaling, rate exponents, soft granular rheology.
    Fit(rheodem::analysis::command::FitArgs),
    /// Draw the paper's figures from flow curves (PNG and SVG).
    Plot(rheodem::analysis::command::PlotArgs),
    /// Charts for choosing a normal resolution and time step: work-precision diagrams and
    /// stability maps of the pair law (CSV, PNG and SVG).
    Chart(rheodem::charts::command::ChartArgs),
    /// Benchmarks: `bench terms`, the cost of each optional term of the law on a dense scene;
    /// `bench scaling`, the two-thread speedup of an ideal parallel loop on this machine.
    Bench(rheodem::bench::terms::BenchArgs),
}

fn read_case(path: &PathBuf) -> Result<PairCase, Error> {
    let text = std::fs::read_to_string(path).map_err(|source| Error::Io {
        path: path.display().to_string(),
        source,
    })?;
    PairCase::from_toml(&text).map_err(|source| Error::Config {
        path: path.display().to_string(),
        source,
    })
}

fn run(cli: Cli) -> Result<ExitCode, Error> {
    match cli.command {
        Command::Fit(args) => {
            rheodem::analysis::command::run_fit(args)?;
            Ok(ExitCode::SUCCESS)
        }
        Command::Plot(args) => {
            rheodem::analysis::command::run_plot(args)?;
            Ok(ExitCode::SUCCESS)
        }
        Command::Chart(args) => {
            rheodem::charts::command::run_chart(args)?;
            Ok(ExitCode::SUCCESS)
        }
        Command::Bench(args) => {
            rheodem::bench::terms::run_bench(args)?;
            Ok(ExitCode::SUCCESS)
        }
        Command::Pair { case, out } => {
            let c = read_case(&case)?;
            let run = rheodem::drive::pair::run_pair(&c)?;
            rheodem::drive::pair::write_csv(&out, &run.rows)?;
            println!(
                "rheodem pair: {} steps written to {}",
                run.rows.len(),
                out.display()
            );
            for line in run.events.report() {
                eprintln!("warning (as YADE): {line}");
            }
            Ok(ExitCode::SUCCESS)
        }
        Command::Run {
            scene,
            out,
            resume,
            force,
            checkpoint_minutes,
            quiet,
            replicas,
        } => {
            let suspension = rheodem::drive::point::is_suspension_file(&scene)?;
            if replicas.is_some() && !suspension {
                return Err(Error::Config {
                    path: scene.display().to_string(),
                    source: rheodem::error::ConfigError::new(
                        "--replicas",
                        replicas.unwrap_or(1).to_string(),
                        "is for suspension files (a scene file is one run of its own particles)",
                    ),
                });
            }
            if !(resume || force) {
                refuse_to_overwrite(&out)?;
            }
            let interrupt = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
            let flag = interrupt.clone();
            // Ctrl-C: finish the step, write a checkpoint, stop (a second Ctrl-C kills).
            let _ = ctrlc::set_handler(move || {
                if flag.swap(true, std::sync::atomic::Ordering::SeqCst) {
                    std::process::exit(130);
                }
            });
            let opts = rheodem::drive::run::RunOptions {
                progress: !quiet,
                checkpoint_seconds: 60.0 * checkpoint_minutes,
                resume,
                interrupt: Some(interrupt),
                ..Default::default()
            };
            if !suspension {
                let sc = rheodem::config::scene::Scene::from_file(&scene)?;
                let report = rheodem::drive::run::run_scene_with(&sc, &out, &opts)?;
                if report.interrupted {
                    return Ok(interrupted(&[report.steps]));
                }
                println!(
                    "rheodem run: {}; outputs in {}",
                    steps_line(&report),
                    out.display()
                );
                return Ok(ExitCode::SUCCESS);
            }
            warn_about(&scene)?;
            let mut susp = rheodem::config::suspension::Suspension::from_file(&scene)?;
            if let Some(r) = replicas {
                susp.spec.replicas = r as usize;
            }
            let point = rheodem::drive::point::run_suspension(
                &susp,
                &scene.display().to_string(),
                &out,
                &opts,
            )?;
            if point.interrupted {
                let steps: Vec<u64> = point.runs.iter().flatten().map(|r| r.steps).collect();
                return Ok(interrupted(&steps));
            }
            for (k, run) in point.runs.iter().enumerate() {
                let who = match point.runs.len() {
                    1 => String::new(),
                    _ => format!(" replica_{k}:"),
                };
                match run {
                    Some(r) => println!("rheodem run:{who} {}", steps_line(r)),
                    None => println!("rheodem run:{who} finished earlier, kept"),
                }
            }
            if let Some(s) = &point.summary {
                print_summary(s, &out);
            }
            Ok(ExitCode::SUCCESS)
        }
        Command::Sweep {
            sweep,
            out,
            emit_slurm,
            limit,
        } => {
            let sw = rheodem::drive::sweep::Sweep::from_file(&sweep)?;
            let out = out.unwrap_or_else(|| {
                let stem = sweep
                    .file_stem()
                    .map(|s| s.to_string_lossy().to_string())
                    .unwrap_or_else(|| "sweep".into());
                sweep.with_file_name(format!("{stem}_points"))
            });
            let me = std::env::current_exe().map_err(|source| Error::Io {
                path: "rheodem".into(),
                source,
            })?;
            if emit_slurm {
                let dirs = sw.lay_out(&out)?;
                let script = out.join("sweep.slurm");
                std::fs::write(&script, rheodem::drive::sweep::slurm_script(&dirs, &me)).map_err(
                    |source| Error::Io {
                        path: script.display().to_string(),
                        source,
                    },
                )?;
                println!(
                    "rheodem sweep: {} points laid out; submit {} (array 0-{})",
                    dirs.len(),
                    script.display(),
                    dirs.len().saturating_sub(1)
                );
                return Ok(ExitCode::SUCCESS);
            }
            let o = rheodem::drive::sweep::run_sweep(&sw, &out, &me, limit)?;
            let elsewhere = match o.running_elsewhere {
                0 => String::new(),
                n => format!(", {n} running in another sweep"),
            };
            println!(
                "rheodem sweep: {} point(s) run, {} already done{elsewhere}, {} failed; {}",
                o.ran,
                o.done_before,
                o.failed.len(),
                out.join("flowcurves.csv").display()
            );
            let failed = o.failed;
            for f in &failed {
                eprintln!("failed point: {f} (see its log.txt)");
            }
            Ok(if failed.is_empty() {
                ExitCode::SUCCESS
            } else {
                ExitCode::from(1)
            })
        }
        Command::Collect { dir } => {
            let n = rheodem::drive::sweep::collect(&dir)?;
            if n == 0 {
                eprintln!(
                    "error: {}: no point directory with a summary.json under it (nothing collected)",
                    dir.display()
                );
                return Ok(ExitCode::from(2));
            }
            println!(
                "rheodem collect: {n} point(s) in {} (what each cost: {})",
                dir.join("flowcurves.csv").display(),
                dir.join("costs.csv").display()
            );
            Ok(ExitCode::SUCCESS)
        }
        Command::Prepare { suspension, out } => {
            warn_about(&suspension)?;
            let (_, scene) = rheodem::drive::point::prepare(&suspension, &out)?;
            println!(
                "rheodem prepare: {} spheres, dt = {:?}; wrote {} and {}",
                scene.spheres.len(),
                match scene.run.time_step {
                    rheodem::config::scene::TimeStep::Fixed(dt) => dt,
                    _ => f64::NAN,
                },
                out.join("derived.toml").display(),
                out.join("initial.csv").display()
            );
            Ok(ExitCode::SUCCESS)
        }
        Command::Pack {
            n,
            phi,
            seed,
            gdot_star,
            stokes,
            eps,
            keps,
            detection_factor,
            max_dist,
            steps,
            record_every,
            out,
        } => {
            use rheodem::config::packing::{
                dense_packing, paper_scene_toml, CloudSpec, PaperScene,
            };
            use rheodem::config::particle_file::write_particles;
            let bad = |source| Error::Config {
                path: "rheodem pack".into(),
                source,
            };
            let (h, spheres) = dense_packing(&CloudSpec {
                n,
                phi,
                eps,
                mean_radius: 1.0,
                polydispersity: 0.1,
                min_gap: 2e-3,
                seed,
            })
            .map_err(bad)?;
            let io = |source| Error::Io {
                path: out.display().to_string(),
                source,
            };
            std::fs::create_dir_all(&out).map_err(io)?;
            write_particles(&out.join("initial.csv"), &spheres).map_err(io)?;
            let r_min = spheres
                .iter()
                .map(|s| s.radius)
                .fold(f64::INFINITY, f64::min);
            let text = paper_scene_toml(
                h[(0, 0)],
                r_min,
                &PaperScene {
                    gdot_star,
                    stokes,
                    eps,
                    keps,
                    detection_factor,
                    max_dist,
                    steps,
                    record_every,
                },
            );
            std::fs::write(out.join("scene.toml"), text).map_err(io)?;
            println!(
                "rheodem pack: {n} spheres at phi = {phi} in {}",
                out.display()
            );
            Ok(ExitCode::SUCCESS)
        }
        Command::Compare {
            reference,
            ours,
            rtol,
            row_rtol,
            floor,
        } => {
            for (name, v) in [("--rtol", Some(rtol)), ("--row-rtol", row_rtol)] {
                if let Some(v) = v.filter(|v| v.is_nan() || *v < 0.) {
                    return Err(Error::Config {
                        path: "rheodem compare".into(),
                        source: rheodem::error::ConfigError::new(
                            name,
                            v.to_string(),
                            "a tolerance is a number >= 0 (0: bit for bit)",
                        ),
                    });
                }
            }
            if floor.is_nan() || floor <= 0. {
                return Err(Error::Config {
                    path: "rheodem compare".into(),
                    source: rheodem::error::ConfigError::new(
                        "--floor",
                        floor.to_string(),
                        "the floor is a number > 0",
                    ),
                });
            }
            let tol = rheodem::drive::compare::Tolerance { rtol, row_rtol };
            let report = rheodem::drive::compare::compare_files(&reference, &ours, floor)?;
            print!("{}", report.table(&tol));
            if report.passes(&tol) {
                println!(
                    "all {} columns agree ({tol}) over {} rows",
                    report.columns.len(),
                    report.rows
                );
                Ok(ExitCode::SUCCESS)
            } else {
                let reasons = report.reasons(&tol);
                println!("out of tolerance ({tol}) in {} columns:", reasons.len());
                for r in reasons {
                    println!("  {r}");
                }
                Ok(ExitCode::from(1))
            }
        }
    }
}

/// Run the command inside rayon's thread pool, sized by `RAYON_NUM_THREADS` (default: every
/// core). With one thread the main thread is the pool's only worker, so every parallel loop
/// runs inline. With more, the whole command runs on one of the pool's workers: each parallel
/// loop of a step is then split from inside the pool, where the other workers, still looking
/// for work after the previous loop, take their share at once. Called from outside, every loop
/// would be handed to the pool while the main thread sleeps until it is done — two thread
/// wake-ups per loop, several loops per step (about 15% of a one-thread step on
/// bench/paper_n1000, a few per cent of a two-thread one).
fn run_in_pool(cli: Cli) -> Result<ExitCode, Error> {
    let from_env = || {
        std::env::var("RAYON_NUM_THREADS")
            .ok()
            .and_then(|v| v.trim().parse::<usize>().ok())
            .filter(|&n| n > 0)
    };
    let threads = cli
        .threads
        .map(|n| n as usize)
        .or_else(from_env)
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    let builder = rayon::ThreadPoolBuilder::new().num_threads(threads);
    if threads == 1 {
        if let Err(e) = builder.use_current_thread().build_global() {
            eprintln!("warning: rayon thread pool: {e}");
        }
        return run(cli);
    }
    match builder.build() {
        Ok(pool) => pool.install(|| run(cli)),
        Err(e) => {
            eprintln!("warning: rayon thread pool: {e}");
            run(cli)
        }
    }
}

fn main() -> ExitCode {
    match run_in_pool(Cli::parse()) {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(e.exit_code() as u8)
        }
    }
}

/// `rheodem run` never destroys work: an output directory that holds the results or the
/// checkpoint of an earlier run is refused, naming what it holds and the two ways on.
fn refuse_to_overwrite(out: &std::path::Path) -> Result<(), Error> {
    // The directory itself, and the replica directories of a point of several runs.
    let mut dirs = vec![out.to_path_buf()];
    if let Ok(entries) = std::fs::read_dir(out) {
        let mut replicas: Vec<_> = entries
            .flatten()
            .map(|e| e.path())
            .filter(|p| {
                p.is_dir()
                    && p.file_name()
                        .is_some_and(|n| n.to_string_lossy().starts_with("replica_"))
            })
            .collect();
        replicas.sort();
        dirs.extend(replicas);
    }
    let held = dirs.iter().find_map(|d| {
        [
            "checkpoint.bin",
            "run.json",
            "summary.json",
            "timeseries.csv",
        ]
        .into_iter()
        .map(|f| d.join(f))
        .find(|f| f.exists())
    });
    let Some(held) = held else { return Ok(()) };
    let held = held
        .strip_prefix(out)
        .map(|p| p.display().to_string())
        .unwrap_or_else(|_| held.display().to_string());
    let what = if held.ends_with("checkpoint.bin") {
        "the checkpoint of an unfinished run"
    } else {
        "the results of an earlier run"
    };
    Err(Error::Config {
        path: out.display().to_string(),
        source: rheodem::error::ConfigError::new(
            "--out",
            out.display().to_string(),
            format!(
                "holds {what} ({held}): continue it with --resume, or overwrite it with --force"
            ),
        ),
    })
}

/// One line on a run's steps and wall time: a resumed run says how many steps of the total
/// this invocation ran, and its time per step is theirs.
fn steps_line(r: &rheodem::drive::run::RunReport) -> String {
    let ran = r.steps - r.resumed_from;
    let per = 1e3 * r.wall_seconds / ran.max(1) as f64;
    let resumed = match r.resumed_from {
        0 => String::new(),
        from => format!(" (resumed at step {from}: {ran} steps in this run)"),
    };
    format!(
        "{} steps{resumed} in {:.2} s ({per:.3} ms/step), {} interactions at the end",
        r.steps, r.wall_seconds, r.interactions
    )
}

/// The exit of an interrupted run: checkpoints written, how to continue.
fn interrupted(steps: &[u64]) -> ExitCode {
    let at: Vec<String> = steps.iter().map(|s| s.to_string()).collect();
    eprintln!(
        "rheodem run: interrupted at step {}; checkpoint written, continue with --resume",
        at.join(", ")
    );
    ExitCode::from(130)
}

/// The headline of a point: φ, γ̇*, and η_τ, η_p, μ, Z with their error bars; a warning when
/// an error is unreliable.
fn print_summary(s: &rheodem::drive::summary::Summary, out: &std::path::Path) {
    let q = |k: &str| {
        let r = s.get(k);
        format!("{k} = {:.5e} ± {:.2e}", r.mean, r.error)
    };
    let what = match s.replicas {
        1 => "± one run's standard error".to_string(),
        r => format!("± standard error of {r} replicas"),
    };
    println!(
        "phi = {}, gdot* = {}: {}, {}, {}, {} ({what}); {}",
        s.phi(),
        s.gdot_star(),
        q("eta_tau"),
        q("eta_p"),
        q("mu"),
        q("z"),
        out.join("summary.json").display()
    );
    for w in &s.warnings {
        eprintln!("warning: {w}");
    }
}

/// Print what a suspension file allows but its user should hear about (to stderr).
fn warn_about(suspension: &std::path::Path) -> Result<(), Error> {
    for w in rheodem::config::suspension::Suspension::from_file(suspension)?.warnings() {
        eprintln!("warning: {w}");
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use clap::CommandFactory;

    /// clap's own consistency checks of every command (no two options share a short name,
    /// groups name existing arguments, ...), which release builds skip at run time.
    #[test]
    fn command_line_is_consistent() {
        super::Cli::command().debug_assert();
    }
}
