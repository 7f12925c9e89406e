//! The `rheodem chart …` command line: argument structs (clap) and the function that runs them.
//! `main.rs` only embeds [`ChartArgs`] and calls [`run_chart`].

use std::path::PathBuf;

use clap::{Args, Subcommand};

use super::stability::{self, StabilityOptions};
use super::work_precision::{self, WorkPrecisionOptions};
use crate::analysis::AnalysisError;
use crate::error::Error;

/// `rheodem chart …`
#[derive(Debug, Args)]
pub struct ChartArgs {
    #[command(subcommand)]
    pub what: ChartCommand,
}

/// Which chart.
#[derive(Debug, Subcommand)]
pub enum ChartCommand {
    /// Error against cost of every resolution x theta on the canonical pair motions (approach
    /// into contact at three speeds, oscillatory squeeze, sliding, rolling) over a sweep of dt,
    /// against a converged reference: OUT/work_precision.csv, OUT/orders.csv and one figure per
    /// motion (PNG and SVG).
    WorkPrecision {
        /// Output directory.
        #[arg(long)]
        out: PathBuf,
        /// Up to 2^12 steps instead of 2^16, untimed.
        #[arg(long)]
        quick: bool,
        /// Do not measure wall time (the cost axis is then the number of steps).
        #[arg(long)]
        untimed: bool,
    },
    /// Maps of accurate / inaccurate / capped / failed over (dt/tau(u0), u0/a) per method, for an
    /// approach into contact at each speed: OUT/stability.csv, OUT/stability_boundaries.csv and
    /// one figure per speed (PNG and SVG).
    Stability {
        /// Output directory.
        #[arg(long)]
        out: PathBuf,
        /// Two points per decade instead of 4.
        #[arg(long)]
        quick: bool,
        /// Approach speeds as elasto-hydrodynamic gaps u_EHD/a, comma-separated.
        #[arg(long, value_delimiter = ',', default_values_t = [1e-3, 1e-2, 1e-1])]
        speeds: Vec<f64>,
    },
}

/// Run a chart command, print what was written and the headline numbers.
pub fn run_chart(args: ChartArgs) -> Result<(), Error> {
    match args.what {
        ChartCommand::WorkPrecision {
            out,
            quick,
            untimed,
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
            let files = work_precision::write(&points, &motions, &opts, &out)?;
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
            let files = stability::write(&points, &out)?;
            for f in &files {
                println!("wrote {}", f.display());
            }
            println!("per map and method:");
            for line in stability::summary(&points) {
                println!("  {line}");
            }
        }
    }
    Ok(())
}
