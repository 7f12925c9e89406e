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
    about = "Rheology of dense suspensions of soft spheres, YADE-compatible"
)]
struct Cli {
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
        #[arg(long)]
        out: PathBuf,
    },
    /// Compare a result CSV with a reference CSV, column by column; exit 1 when any is out of
    /// tolerance.
    Compare {
        /// Reference CSV (e.g. YADE's).
        reference: PathBuf,
        /// CSV to check.
        ours: PathBuf,
        /// Largest allowed error relative to each column's largest magnitude in the reference.
        #[arg(long, default_value_t = 1e-9)]
        rtol: f64,
    },
    /// Fit flow curves: critical scaling, rate exponents, soft granular rheology.
    Fit(rheodem::analysis::command::FitArgs),
    /// Draw the paper's figures from flow curves (PNG and SVG).
    Plot(rheodem::analysis::command::PlotArgs),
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
        Command::Pair { case, out } => {
            let c = read_case(&case)?;
            let run = rheodem::pair::run_pair(&c)?;
            rheodem::pair::write_csv(&out, &run.rows)?;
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
        Command::Compare {
            reference,
            ours,
            rtol,
        } => {
            let report = rheodem::compare::compare_files(&reference, &ours)?;
            print!("{}", report.table(rtol));
            if report.passes(rtol) {
                println!(
                    "all {} columns within rtol {rtol:e} over {} rows",
                    report.columns.len(),
                    report.rows
                );
                Ok(ExitCode::SUCCESS)
            } else {
                let bad: Vec<_> = report
                    .columns
                    .iter()
                    .filter(|c| !c.passes(rtol))
                    .map(|c| c.name.as_str())
                    .collect();
                println!("out of tolerance (rtol {rtol:e}): {}", bad.join(", "));
                Ok(ExitCode::from(1))
            }
        }
    }
}

fn main() -> ExitCode {
    match run(Cli::parse()) {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(e.exit_code() as u8)
        }
    }
}
