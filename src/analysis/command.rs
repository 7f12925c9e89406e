//! The `rheodem fit …` and `rheodem plot …` command lines: argument structs (clap) and the
//! functions that run them. `main.rs` only embeds [`FitArgs`] and [`PlotArgs`] and calls
//! [`run_fit`] and [`run_plot`].

use std::path::{Path, PathBuf};

use clap::{Args, Subcommand};

use super::error::{AnalysisError, Result};
use super::exponents;
use super::flowcurves::{FlowCurves, Selection};
use super::models::PHI_C_FIGURES;
use super::plots;
use super::report;
use super::scaling::{self, ScalingOptions, ScalingParams};
use super::sgr::{self, SgrOptions, SgrParams};
use crate::figure::FigureOptions;

/// `rheodem fit …`
#[derive(Debug, Args)]
pub struct FitArgs {
    /// Which fit.
    #[command(subcommand)]
    pub what: FitCommand,
}

/// The φ and γ̇* range of the state points a command uses.
#[derive(Debug, Clone, Args)]
pub struct RangeArgs {
    /// Smallest φ used.
    #[arg(long)]
    pub phi_min: Option<f64>,
    /// Largest φ used.
    #[arg(long)]
    pub phi_max: Option<f64>,
    /// Smallest γ̇* used.
    #[arg(long)]
    pub gdot_min: Option<f64>,
    /// Largest γ̇* used (the paper's γ̇*_max).
    #[arg(long)]
    pub gdot_max: Option<f64>,
}

impl RangeArgs {
    fn selection(&self) -> Selection {
        Selection {
            phi_min: self.phi_min,
            phi_max: self.phi_max,
            gdot_min: self.gdot_min,
            gdot_max: self.gdot_max,
        }
    }
}

/// Which fit.
#[derive(Debug, Subcommand)]
pub enum FitCommand {
    /// Critical scaling of τ* and p* with corrections, Eq. (5), jackknife errors.
    Scaling {
        /// flowcurves.csv
        file: PathBuf,
        /// The range of the data used.
        #[command(flatten)]
        range: RangeArgs,
        /// Hold a parameter fixed, e.g. `--fix phi_c=0.6404` (repeatable; any of phi_c,
        /// y_over_znu, one_over_znu, omega_over_z, f_tau_K, g_tau_K, f_p_K, g_p_K).
        #[arg(long, value_name = "NAME=VALUE")]
        fix: Vec<String>,
        /// Jackknife blocks (default: one per state point; 0: no jackknife).
        #[arg(long)]
        blocks: Option<usize>,
        /// Also scan χ²/DOF against γ̇*_max over every rate of the data.
        #[arg(long)]
        scan: bool,
        /// Print one JSON object.
        #[arg(long)]
        json: bool,
    },
    /// Local rate exponents R = d ln P / d ln γ̇* of τ* and p* (Sec. VI).
    Exponents {
        /// flowcurves.csv
        file: PathBuf,
        /// The range of the data used.
        #[command(flatten)]
        range: RangeArgs,
        /// Rates per local cubic fit (default: the whole flow curve).
        #[arg(long)]
        window: Option<usize>,
        /// Write the map as CSV here.
        #[arg(short, long)]
        out: Option<PathBuf>,
        /// Print one JSON object.
        #[arg(long)]
        json: bool,
    },
    /// Soft granular rheology, Eqs. (6)–(9), and its prediction, Eq. (10). φc(0) is held fixed:
    /// give it (`--phi-c0`) or a scaling fit to take it from (`--scaling`), one of the two.
    #[command(group(clap::ArgGroup::new("phi_c").required(true).args(["phi_c0", "scaling"])))]
    Sgr {
        /// flowcurves.csv
        file: PathBuf,
        /// The range of the data used.
        #[command(flatten)]
        range: RangeArgs,
        /// φc(0) held fixed.
        #[arg(long)]
        phi_c0: Option<f64>,
        /// Take φc(0) from this `rheodem fit scaling --json` output.
        #[arg(long)]
        scaling: Option<PathBuf>,
        /// Hold a parameter fixed, e.g. `--fix d_mu=0.655` (repeatable).
        #[arg(long, value_name = "NAME=VALUE")]
        fix: Vec<String>,
        /// Jackknife blocks (default: one per state point; 0: no jackknife).
        #[arg(long)]
        blocks: Option<usize>,
        /// Write the predicted η_p, η_τ, μ at every state point of the file (all of it) here.
        #[arg(long)]
        predict: Option<PathBuf>,
        /// Print one JSON object.
        #[arg(long)]
        json: bool,
    },
}

/// `rheodem plot …`
#[derive(Debug, Args)]
pub struct PlotArgs {
    /// Which figure.
    #[command(subcommand)]
    pub what: PlotCommand,
    /// Figure formats and size.
    #[command(flatten)]
    pub figure: FigureOptions,
}

/// Which figure. Each writes OUT.png and OUT.svg (`--format` for others).
#[derive(Debug, Subcommand)]
pub enum PlotCommand {
    /// η_τ and η_p against φ per γ̇*, with the Boyer et al. 2011 model (Fig. 1).
    Viscosity {
        /// flowcurves.csv
        file: PathBuf,
        /// Output path without extension.
        #[arg(short, long)]
        out: PathBuf,
        /// Jamming point of the models and of the vertical line.
        #[arg(long, default_value_t = PHI_C_FIGURES)]
        phi_c: f64,
        /// Where --phi-c comes from, said in the legend after its value (e.g. "paper",
        /// "scaling fit"; default: not said).
        #[arg(long, default_value = "")]
        phi_c_source: String,
        /// Also draw the Chèvremont-type form μ = μc + aJ^½ + J, φ = φc/(1 + bJ^½), whose
        /// constants are this crate's reading, not checked against the 2019 article.
        #[arg(long)]
        chevremont: bool,
    },
    /// μ against φ per γ̇*, with the Boyer et al. 2011 model (Fig. 2).
    Friction {
        /// flowcurves.csv
        file: PathBuf,
        /// Output path without extension.
        #[arg(short, long)]
        out: PathBuf,
        /// Jamming point of the models and of the vertical line.
        #[arg(long, default_value_t = PHI_C_FIGURES)]
        phi_c: f64,
        /// Where --phi-c comes from, said in the legend after its value (e.g. "paper",
        /// "scaling fit"; default: not said).
        #[arg(long, default_value = "")]
        phi_c_source: String,
        /// Also draw the Chèvremont-type form μ = μc + aJ^½ + J, φ = φc/(1 + bJ^½), whose
        /// constants are this crate's reading, not checked against the 2019 article.
        #[arg(long)]
        chevremont: bool,
    },
    /// Scaling collapse of p* and τ* without corrections (Figs. 3 and 4).
    Collapse {
        /// flowcurves.csv
        file: PathBuf,
        /// Output path without extension.
        #[arg(short, long)]
        out: PathBuf,
        /// Exponents from this `rheodem fit scaling --json` output (default: fit this file).
        #[arg(long)]
        scaling: Option<PathBuf>,
        /// Subtract the fitted correction γ̇*^(ω/z) g(x) before scaling.
        #[arg(long)]
        corrected: bool,
        /// Title of the figure.
        #[arg(long, default_value = "")]
        title: String,
    },
    /// Maps of R_τ and R_p over (φ, γ̇*), one row per file (Fig. 5).
    Exponents {
        /// flowcurves.csv files (e.g. coarse then fine).
        #[arg(required = true)]
        files: Vec<PathBuf>,
        /// Output path without extension.
        #[arg(short, long)]
        out: PathBuf,
        /// Rates per local cubic fit (default: the whole flow curve).
        #[arg(long)]
        window: Option<usize>,
        /// Jamming point marked on the maps.
        #[arg(long, default_value_t = PHI_C_FIGURES)]
        phi_c: f64,
    },
    /// SGR collapse: φ/φc(p*) and μ/μc(p*) against J with Eqs. (6), (7) (Fig. 6).
    SgrCollapse {
        /// flowcurves.csv
        file: PathBuf,
        /// Output path without extension.
        #[arg(short, long)]
        out: PathBuf,
        /// Parameters from this `rheodem fit sgr --json` output (default: fit this file).
        #[arg(long)]
        sgr: Option<PathBuf>,
        /// φc(0) when fitting this file.
        #[arg(long, default_value_t = PHI_C_FIGURES)]
        phi_c0: f64,
    },
    /// SGR predictions of η_p, η_τ and μ over the data (Fig. 7).
    SgrPredict {
        /// flowcurves.csv
        file: PathBuf,
        /// Output path without extension.
        #[arg(short, long)]
        out: PathBuf,
        /// Parameters from this `rheodem fit sgr --json` output (default: fit this file).
        #[arg(long)]
        sgr: Option<PathBuf>,
        /// φc(0) when fitting this file.
        #[arg(long, default_value_t = PHI_C_FIGURES)]
        phi_c0: f64,
    },
    /// χ²/DOF and the exponents against γ̇*_max (Sec. V).
    Scan {
        /// flowcurves.csv
        file: PathBuf,
        /// Output path without extension.
        #[arg(short, long)]
        out: PathBuf,
        /// The range of the data used.
        #[command(flatten)]
        range: RangeArgs,
    },
}

/// Parse `NAME=VALUE` options.
pub fn parse_fixes(fix: &[String]) -> Result<Vec<(String, f64)>> {
    fix.iter()
        .map(|s| {
            let (name, value) = s
                .split_once('=')
                .ok_or_else(|| AnalysisError::Option(format!("--fix {s}: expected NAME=VALUE")))?;
            let v: f64 = value.trim().parse().map_err(|_| {
                AnalysisError::Option(format!("--fix {s}: `{value}` is not a number"))
            })?;
            Ok((name.trim().to_string(), v))
        })
        .collect()
}

fn print_json(v: &serde_json::Value) {
    println!(
        "{}",
        serde_json::to_string_pretty(v).expect("JSON serialises")
    );
}

fn write_text(path: &Path, text: &str) -> Result<()> {
    std::fs::write(path, text).map_err(|e| AnalysisError::Input(format!("{}: {e}", path.display())))
}

/// Run `rheodem fit …`.
pub fn run_fit(args: FitArgs) -> Result<()> {
    match args.what {
        FitCommand::Scaling {
            file,
            range,
            fix,
            blocks,
            scan,
            json,
        } => {
            let curves = FlowCurves::read(&file)?;
            let opts = ScalingOptions {
                selection: range.selection(),
                fixed: parse_fixes(&fix)?,
                jackknife_blocks: blocks,
                ..Default::default()
            };
            let fit = scaling::fit(&curves, &opts)?;
            let rows = if scan {
                let mut o = opts.clone();
                o.selection.gdot_max = None;
                Some(scaling::scan(&curves, &o)?)
            } else {
                None
            };
            if json {
                print_json(&report::scaling_json(&fit, rows.as_deref()));
            } else {
                print!("{}", report::scaling_text(&fit, rows.as_deref()));
            }
        }
        FitCommand::Exponents {
            file,
            range,
            window,
            out,
            json,
        } => {
            let curves = FlowCurves::read(&file)?.select(&range.selection());
            let map = exponents::exponent_map(&curves, window)?;
            if let Some(out) = out {
                write_text(&out, &report::exponents_csv(&map))?;
            }
            if json {
                print_json(&report::exponents_json(&map, window));
            } else {
                print!("{}", report::exponents_csv(&map));
            }
        }
        FitCommand::Sgr {
            file,
            range,
            phi_c0,
            scaling,
            fix,
            blocks,
            predict,
            json,
        } => {
            // clap's `phi_c` group gives exactly one of the two.
            let phi_c0 = match (phi_c0, scaling) {
                (Some(v), _) => v,
                (None, Some(path)) => report::read_phi_c(&path)?,
                (None, None) => unreachable!("the phi_c argument group is required"),
            };
            let curves = FlowCurves::read(&file)?;
            let mut opts = SgrOptions::new(phi_c0);
            opts.selection = range.selection();
            opts.fixed = parse_fixes(&fix)?;
            opts.jackknife_blocks = blocks;
            let fit = sgr::fit(&curves, &opts)?;
            if let Some(path) = predict {
                let preds = curves
                    .points
                    .iter()
                    .map(|p| fit.params.predict(p.phi, p.gdot_star))
                    .collect::<Result<Vec<_>>>()?;
                write_text(&path, &report::predictions_csv(&preds))?;
            }
            if json {
                print_json(&report::sgr_json(&fit));
            } else {
                print!("{}", report::sgr_text(&fit));
            }
        }
    }
    Ok(())
}

fn scaling_params(
    file: &FlowCurves,
    from: Option<&Path>,
) -> Result<(ScalingParams, Option<(f64, f64)>)> {
    match from {
        Some(p) => report::read_scaling(p),
        None => {
            let f = scaling::fit(
                file,
                &ScalingOptions {
                    jackknife_blocks: Some(0),
                    ..Default::default()
                },
            )?;
            Ok((f.params, Some(f.x_range)))
        }
    }
}

fn sgr_params(file: &FlowCurves, from: Option<&Path>, phi_c0: f64) -> Result<SgrParams> {
    match from {
        Some(p) => report::read_sgr(p),
        None => {
            let mut o = SgrOptions::new(phi_c0);
            o.jackknife_blocks = Some(0);
            Ok(sgr::fit(file, &o)?.params)
        }
    }
}

/// Run `rheodem plot …`; prints the files written.
pub fn run_plot(args: PlotArgs) -> Result<()> {
    let fig = &args.figure;
    let written = match args.what {
        PlotCommand::Viscosity {
            file,
            out,
            phi_c,
            phi_c_source,
            chevremont,
        } => plots::viscosity(
            &FlowCurves::read(&file)?,
            (phi_c, &phi_c_source),
            chevremont,
            &out,
            fig,
        )?,
        PlotCommand::Friction {
            file,
            out,
            phi_c,
            phi_c_source,
            chevremont,
        } => plots::friction(
            &FlowCurves::read(&file)?,
            (phi_c, &phi_c_source),
            chevremont,
            &out,
            fig,
        )?,
        PlotCommand::Collapse {
            file,
            out,
            scaling,
            corrected,
            title,
        } => {
            let curves = FlowCurves::read(&file)?;
            let (p, x_range) = scaling_params(&curves, scaling.as_deref())?;
            plots::collapse(&curves, &p, (x_range, corrected), &title, &out, fig)?
        }
        PlotCommand::Exponents {
            files,
            out,
            window,
            phi_c,
        } => {
            let mut sets = Vec::new();
            for f in &files {
                let c = FlowCurves::read(f)?;
                let name = f
                    .file_stem()
                    .map(|s| s.to_string_lossy().to_string())
                    .unwrap_or_default();
                sets.push((name, exponents::exponent_map(&c, window)?));
            }
            plots::exponent_maps(&sets, phi_c, &out, fig)?
        }
        PlotCommand::SgrCollapse {
            file,
            out,
            sgr,
            phi_c0,
        } => {
            let curves = FlowCurves::read(&file)?;
            let p = sgr_params(&curves, sgr.as_deref(), phi_c0)?;
            plots::sgr_collapse(&curves, &p, &out, fig)?
        }
        PlotCommand::SgrPredict {
            file,
            out,
            sgr,
            phi_c0,
        } => {
            let curves = FlowCurves::read(&file)?;
            let p = sgr_params(&curves, sgr.as_deref(), phi_c0)?;
            plots::sgr_predictions(&curves, &p, &out, fig)?
        }
        PlotCommand::Scan { file, out, range } => {
            let curves = FlowCurves::read(&file)?;
            let opts = ScalingOptions {
                selection: range.selection(),
                jackknife_blocks: Some(0),
                ..Default::default()
            };
            plots::scan(&scaling::scan(&curves, &opts)?, &out, fig)?
        }
    };
    for w in written {
        println!("{}", w.display());
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fixes_parse_and_bad_ones_are_named() {
        assert_eq!(
            parse_fixes(&["phi_c=0.6404".into()]).unwrap(),
            vec![("phi_c".to_string(), 0.6404)]
        );
        let e = parse_fixes(&["phi_c".into()]).unwrap_err();
        assert_eq!(e.to_string(), "--fix phi_c: expected NAME=VALUE");
        let e = parse_fixes(&["phi_c=abc".into()]).unwrap_err();
        assert_eq!(e.to_string(), "--fix phi_c=abc: `abc` is not a number");
    }
}
