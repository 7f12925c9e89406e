//! The `rheodem chart …` command line: argument structs (clap) and the function that runs them.
//! `main.rs` only embeds [`ChartArgs`] and calls [`run_chart`].

use std::path::PathBuf;

use clap::{Args, Subcommand};

use super::engine::max_dist::{self, MaxDistOptions};
use super::engine::stability::{self as engine_stability, EngineStabilityOptions};
use super::engine::work_precision::{self as many_body, ManyBodyOptions};
use super::engine::EngineMethod;
use super::pair::stability::{self, StabilityOptions};
use super::pair::work_precision::{self, WorkPrecisionOptions};
use crate::analysis::AnalysisError;
use crate::error::Error;
use crate::figure::FigureOptions;

/// `rheodem chart …`
#[derive(Debug, Args)]
pub struct ChartArgs {
    /// Which chart.
    #[command(subcommand)]
    pub what: ChartCommand,
    /// Figure formats and size.
    #[command(flatten)]
    pub figure: FigureOptions,
}

/// Which chart.
#[derive(Debug, Subcommand)]
pub enum ChartCommand {
    /// Error against cost of every resolution x theta on the canonical pair motions (approach
    /// into contact at three speeds, oscillatory squeeze, sliding, rolling) over a sweep of dt,
    /// against a converged reference: OUT/work_precision.csv, OUT/orders.csv and one figure per
    /// motion (PNG and SVG). With --many-body: the steady mean stresses of a small dense
    /// suspension against a converged small-dt run, against the wall time per unit strain:
    /// OUT/many_body_work_precision.csv and .png/.svg.
    WorkPrecision {
        /// Output directory.
        #[arg(short, long)]
        out: PathBuf,
        /// Pair level: up to 2^12 steps instead of 2^16, untimed. Many-body: a short preparation
        /// and window and 4 time steps (under a minute).
        #[arg(long)]
        quick: bool,
        /// Do not measure wall time (the cost axis is then the number of steps; pair level only).
        #[arg(long)]
        untimed: bool,
        /// The many-body chart instead of the pair-level one.
        #[arg(long)]
        many_body: bool,
        /// Many-body: the suspension file (default: examples/charts/dense_small.toml, built in).
        #[arg(long, requires = "many_body")]
        suspension: Option<PathBuf>,
        /// Many-body: methods as `res<R>_theta<T>[_leapfrog|_implicit|_coupled]`, comma-separated; the first
        /// at the smallest dt is the reference (default res0_theta0.5_leapfrog,
        /// res0_theta0.55_leapfrog,res0_theta0.55_implicit).
        #[arg(long, value_delimiter = ',', requires = "many_body")]
        methods: Vec<String>,
        /// Many-body: the sweep of dt/t_rot, comma-separated (default
        /// 0.02,0.05,0.1,0.15,0.2,0.25,0.3,0.5,1,2,3,5,8,12,20).
        #[arg(long, value_delimiter = ',', requires = "many_body")]
        dts: Vec<f64>,
        /// Many-body: strain sampled by each run (default 2.5; --quick 0.5).
        #[arg(long, requires = "many_body")]
        window: Option<f64>,
        /// Many-body: the coupled integrator's runs, each with its adaptive dt at s times its
        /// default accuracy bounds (strain_per_step, gap_change), comma-separated (default
        /// 0.25,0.5,1,2,4,8; --quick 1,4); coupled methods do not take the dt sweep.
        #[arg(long, value_delimiter = ',', requires = "many_body")]
        coupled_tolerances: Vec<f64>,
    },
    /// Maps of accurate / inaccurate / capped / failed over (dt/tau(u0), u0/a) per method, for an
    /// approach into contact at each speed: OUT/stability.csv, OUT/stability_boundaries.csv and
    /// one figure per speed (PNG and SVG).
    Stability {
        /// Output directory.
        #[arg(short, long)]
        out: PathBuf,
        /// Two points per decade instead of 4.
        #[arg(long)]
        quick: bool,
        /// Approach speeds as elasto-hydrodynamic gaps u_EHD/a, comma-separated.
        #[arg(long, value_delimiter = ',', default_values_t = [1e-3, 1e-2, 1e-1])]
        speeds: Vec<f64>,
    },
    /// For the engine (a small packing sheared at each phi, gdot*, St), the largest dt/t_rot
    /// that survives a fixed number of steps, per method, and the constraint that binds there:
    /// OUT/engine_stability.csv, OUT/engine_stability_trials.csv, OUT/engine_stability.png/.svg.
    EngineStability {
        /// Output directory.
        #[arg(short, long)]
        out: PathBuf,
        /// Two points per method (phi 0.55, gdot* 1e-3, St 7e-3 and 7e-2), 600 steps, 2
        /// bisections.
        #[arg(long)]
        quick: bool,
        /// Volume fractions, comma-separated (default 0.45,0.55,0.62).
        #[arg(long, value_delimiter = ',')]
        phis: Vec<f64>,
        /// gdot* values, comma-separated (default 1e-4,1e-3,1e-2).
        #[arg(long, value_delimiter = ',')]
        gdots: Vec<f64>,
        /// Stokes numbers, comma-separated (default 7e-4,7e-3,7e-2).
        #[arg(long, value_delimiter = ',')]
        stokes: Vec<f64>,
        /// Methods as `res<R>_theta<T>[_leapfrog|_implicit|_coupled]` (the coupled integrator at
        /// a fixed dt), comma-separated (default
        /// res0_theta0.55_leapfrog,res0_theta0.55_implicit).
        #[arg(long, value_delimiter = ',')]
        methods: Vec<String>,
        /// Steps a trial must survive (default 3000; --quick 600).
        #[arg(long)]
        steps: Option<u64>,
        /// Spheres (default 250).
        #[arg(long)]
        n: Option<usize>,
    },
    /// The lubrication range law.max_dist (units of a) against accuracy (steady stresses
    /// relative to the largest max_dist, with SEM) and cost (interactions per sphere, wall time
    /// per step) for a small dense sheared suspension: OUT/max_dist.csv, OUT/max_dist.png/.svg.
    MaxDist {
        /// Output directory.
        #[arg(short, long)]
        out: PathBuf,
        /// Three ranges (0.25, 1, 2), 250 spheres, a short preparation and window (under a
        /// minute).
        #[arg(long)]
        quick: bool,
        /// The suspension file (default: examples/charts/dense_500.toml, built in; with --quick
        /// examples/charts/dense_small.toml).
        #[arg(long)]
        suspension: Option<PathBuf>,
        /// The sweep of max_dist/a, comma-separated; the largest is the reference (default
        /// 0.1,0.25,0.5,1,1.5,2,3).
        #[arg(long, value_delimiter = ',')]
        max_dists: Vec<f64>,
        /// Strain sampled by each run (default 4; --quick 0.5).
        #[arg(long)]
        window: Option<f64>,
    },
}

fn option(message: String) -> Error {
    Error::Analysis(AnalysisError::Option(message))
}

/// Engine methods from their ids (`res0_theta0.55_leapfrog`, integrator optional).
fn parse_methods(ids: &[String]) -> Result<Vec<EngineMethod>, Error> {
    ids.iter()
        .map(|s| {
            EngineMethod::parse(s.trim()).ok_or_else(|| {
                option(format!(
                    "--methods: `{s}` is not a method (res<0-3>_theta<(0,1]>[_leapfrog|_implicit|_coupled], e.g. res0_theta0.55_implicit)"
                ))
            })
        })
        .collect()
}

/// Run a chart command, print what was written and the headline numbers.
pub fn run_chart(args: ChartArgs) -> Result<(), Error> {
    let fig = &args.figure;
    match args.what {
        ChartCommand::WorkPrecision {
            out,
            quick,
            many_body: true,
            suspension,
            methods,
            dts,
            window,
            coupled_tolerances,
            ..
        } => {
            let mut opts = if quick {
                ManyBodyOptions::quick()
            } else {
                ManyBodyOptions::default()
            };
            if !methods.is_empty() {
                opts.methods = parse_methods(&methods)?;
            }
            if !dts.is_empty() {
                if dts.iter().any(|x| !(x.is_finite() && *x > 0.0)) {
                    return Err(option(format!(
                        "--dts {dts:?}: every dt/t_rot must be a positive number"
                    )));
                }
                opts.dt_over_t_rot = dts;
            }
            if let Some(w) = window {
                if !(w.is_finite() && w > 0.0) {
                    return Err(option(format!("--window {w}: must be a positive strain")));
                }
                opts.window = w;
            }
            if !coupled_tolerances.is_empty() {
                if coupled_tolerances
                    .iter()
                    .any(|s| !(s.is_finite() && *s > 0.0))
                {
                    return Err(option(format!(
                        "--coupled-tolerances {coupled_tolerances:?}: every scale must be a positive number"
                    )));
                }
                let mut s = coupled_tolerances;
                s.sort_by(f64::total_cmp);
                s.dedup();
                opts.coupled_tolerances = s;
            }
            let susp = many_body::suspension(suspension.as_deref())?;
            let res = many_body::run(&susp, &opts, &|line| eprintln!("{line}"))?;
            for f in many_body::write(&res, &out, fig)? {
                println!("wrote {}", f.display());
            }
            for line in many_body::summary(&res) {
                println!("  {line}");
            }
        }
        ChartCommand::WorkPrecision {
            out,
            quick,
            untimed,
            ..
        } => {
            let mut opts = if quick {
                WorkPrecisionOptions::quick()
            } else {
                WorkPrecisionOptions::default()
            };
            if untimed {
                opts.timing = false;
            }
            let motions = work_precision::canonical_motions();
            let points = work_precision::run(&motions, &opts)?;
            let files = work_precision::write(&points, &motions, &opts, &out, fig)?;
            for f in &files {
                println!("wrote {}", f.display());
            }
            println!(
                "orders of convergence on the squeeze (N = {}..{} steps):",
                1u64 << opts.fit_levels.0,
                1u64 << opts.fit_levels.1
            );
            for o in work_precision::orders(&points, &opts)
                .iter()
                .filter(|o| o.motion == "squeeze")
            {
                println!("  {:28} {:.3}", o.method.label(), o.order);
            }
        }
        ChartCommand::Stability { out, quick, speeds } => {
            if speeds.is_empty() || speeds.iter().any(|s| !(s.is_finite() && *s > 0.0)) {
                return Err(Error::Analysis(AnalysisError::Option(format!(
                    "--speeds {speeds:?}: every speed must be a positive number"
                ))));
            }
            let mut opts = if quick {
                StabilityOptions::quick()
            } else {
                StabilityOptions::default()
            };
            opts.speeds = speeds;
            let points = stability::run(&opts)?;
            let files = stability::write(&points, &out, fig)?;
            for f in &files {
                println!("wrote {}", f.display());
            }
            println!("per map and method:");
            for line in stability::summary(&points) {
                println!("  {line}");
            }
        }
        ChartCommand::EngineStability {
            out,
            quick,
            phis,
            gdots,
            stokes,
            methods,
            steps,
            n,
        } => {
            let mut opts = if quick {
                EngineStabilityOptions::quick()
            } else {
                EngineStabilityOptions::default()
            };
            let positive = |name: &str, v: &[f64], hi: f64| -> Result<(), Error> {
                if v.iter().any(|x| !(x.is_finite() && *x > 0.0 && *x <= hi)) {
                    return Err(option(format!(
                        "--{name} {v:?}: every value must be in (0, {hi}]"
                    )));
                }
                Ok(())
            };
            if !phis.is_empty() {
                positive("phis", &phis, 0.64)?;
                opts.phis = phis;
            }
            if !gdots.is_empty() {
                positive("gdots", &gdots, 1.0)?;
                opts.gdots = gdots;
            }
            if !stokes.is_empty() {
                positive("stokes", &stokes, 1e3)?;
                opts.stokes = stokes;
            }
            if !methods.is_empty() {
                opts.methods = parse_methods(&methods)?;
            }
            if let Some(s) = steps {
                if s == 0 {
                    return Err(option("--steps 0: must be >= 1".into()));
                }
                opts.steps = s;
            }
            if let Some(n) = n {
                if n < 2 {
                    return Err(option(format!("--n {n}: must be >= 2")));
                }
                opts.n = n;
            }
            let points = engine_stability::run(&opts, &|line| eprintln!("{line}"))?;
            for f in engine_stability::write(&points, &opts, &out, fig)? {
                println!("wrote {}", f.display());
            }
            for line in engine_stability::summary(&points) {
                println!("  {line}");
            }
        }
        ChartCommand::MaxDist {
            out,
            quick,
            suspension,
            max_dists,
            window,
        } => {
            let mut opts = if quick {
                MaxDistOptions::quick()
            } else {
                MaxDistOptions::default()
            };
            if !max_dists.is_empty() {
                if max_dists.iter().any(|x| !(x.is_finite() && *x > 0.0)) {
                    return Err(option(format!(
                        "--max-dists {max_dists:?}: every max_dist must be a positive number"
                    )));
                }
                opts.max_dists = max_dists;
            }
            if let Some(w) = window {
                if !(w.is_finite() && w > 0.0) {
                    return Err(option(format!("--window {w}: must be a positive strain")));
                }
                opts.window = w;
            }
            let susp = max_dist::suspension(suspension.as_deref(), quick)?;
            let res = max_dist::run(&susp, &opts, &|line| eprintln!("{line}"))?;
            for f in max_dist::write(&res, &out, fig)? {
                println!("wrote {}", f.display());
            }
            for line in max_dist::summary(&res) {
                println!("  {line}");
            }
        }
    }
    Ok(())
}
