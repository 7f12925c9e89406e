//! The paper's figures, each written as PNG and SVG (plotters; text in DejaVu Sans, embedded).
//!
//! | function | figure of the paper |
//! |---|---|
//! | [`viscosity`] | Fig. 1: η_τ and η_p against φ per γ̇*, rigid-suspension models, φc line |
//! | [`friction`] | Fig. 2: μ against φ per γ̇*, models |
//! | [`collapse`] | Figs. 3, 4: 𝒫/γ̇*^(y/zν) against x = Δφ/γ̇*^(1/zν), inset unscaled |
//! | [`exponent_maps`] | Fig. 5: R_τ and R_p over (φ, γ̇*), regime boundaries 0.25 and 0.75 |
//! | [`sgr_collapse`] | Fig. 6: φ/φc(p*) and μ/μc(p*) against J with Eqs. (6), (7) |
//! | [`sgr_predictions`] | Fig. 7: Eq. (10) predictions of η_p, η_τ, μ over the data |
//! | [`scan`] | χ²/DOF and exponents against γ̇*_max (Sec. V) |
//!
//! Colours follow the paper: γ̇* from yellow (slow) to blue (fast); R from magenta (0, yield
//! stress) through white (0.5) to green (1, Newtonian). Every data point carries its ±1 SEM bar
//! (from the `*_sem` columns, propagated linearly to derived quantities); where a bar is shorter
//! than the marker it is hidden by it. Legends stand in a strip beside the panels.

use std::error::Error as StdError;
use std::ops::Range;
use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;

use super::error::{AnalysisError, Result};
use super::sgr::SgrParams;
use crate::analysis::exponents::{ExponentPoint, THINNING_HIGH, THINNING_LOW};
use crate::analysis::flowcurves::{distinct, FlowCurves, FlowPoint};
use crate::analysis::models::{Bgp2011, Chevremont2019, RigidModel};
use crate::analysis::scaling::{Quantity, ScalingParams, ScanRow};

type DrawResult<T> = std::result::Result<T, Box<dyn StdError>>;

mod collapse;
mod maps;
mod rigid;
mod sgr;

pub use collapse::{collapse, scan};
pub use maps::exponent_maps;
pub use rigid::{friction, viscosity};
pub use sgr::{sgr_collapse, sgr_predictions};

use crate::figure::{
    axis_titles, legend, log_axis, render, sci_sup, x_bar, y_bar, FigureOptions, LogTicks, Mark,
    FONT,
};

fn lerp_stops(stops: &[(f64, (u8, u8, u8))], t: f64) -> RGBColor {
    let t = t.clamp(0.0, 1.0);
    for w in stops.windows(2) {
        let ((t0, c0), (t1, c1)) = (w[0], w[1]);
        if t <= t1 {
            let s = (t - t0) / (t1 - t0);
            let m = |a: u8, b: u8| (a as f64 + s * (b as f64 - a as f64)).round() as u8;
            return RGBColor(m(c0.0, c1.0), m(c0.1, c1.1), m(c0.2, c1.2));
        }
    }
    let c = stops[stops.len() - 1].1;
    RGBColor(c.0, c.1, c.2)
}

/// Viridis-like: 0 → dark blue, 1 → yellow.
fn viridis(t: f64) -> RGBColor {
    lerp_stops(
        &[
            (0.0, (68, 1, 84)),
            (0.25, (59, 82, 139)),
            (0.5, (33, 145, 140)),
            (0.75, (94, 201, 98)),
            (1.0, (253, 231, 37)),
        ],
        t,
    )
}

/// Colour of the k-th of n rates (ascending): slow yellow, fast blue.
fn rate_color(k: usize, n: usize) -> RGBColor {
    let t = if n > 1 {
        k as f64 / (n - 1) as f64
    } else {
        0.0
    };
    viridis(1.0 - 0.92 * t)
}

/// Diverging magenta–white–green for R in [0, 1].
fn r_color(r: f64) -> RGBColor {
    lerp_stops(
        &[
            (0.0, (142, 1, 82)),
            (0.25, (222, 119, 174)),
            (0.5, (247, 247, 247)),
            (0.75, (127, 188, 65)),
            (1.0, (39, 100, 25)),
        ],
        r,
    )
}

const MODEL_BLUE: RGBColor = RGBColor(31, 90, 200);
const PHI_C_GREEN: RGBColor = RGBColor(0, 150, 60);

fn log_range(vals: impl Iterator<Item = f64>) -> Range<f64> {
    let (lo, hi) = vals
        .filter(|v| v.is_finite() && *v > 0.0)
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
    if !lo.is_finite() {
        return 0.1..10.0;
    }
    let pad = (hi / lo).powf(0.04).max(1.2);
    lo / pad..hi * pad
}

fn lin_range(vals: impl Iterator<Item = f64>) -> Range<f64> {
    let (lo, hi) = vals
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
    if !lo.is_finite() {
        return 0.0..1.0;
    }
    let pad = ((hi - lo) * 0.04).max(1e-9);
    lo - pad..hi + pad
}

/// The stretches of a sampled curve that lie strictly inside the vertical range `yr`, each to be
/// drawn as a line of its own: joining the samples left after dropping those outside would draw
/// a straight line across every excursion (along the axis, for a curve dipping below it).
fn stretches_inside(curve: &[(f64, f64)], yr: &Range<f64>) -> Vec<Vec<(f64, f64)>> {
    curve
        .split(|v| !(v.1 > yr.start && v.1 < yr.end))
        .filter(|s| s.len() > 1)
        .map(<[_]>::to_vec)
        .collect()
}

#[cfg(test)]
mod stretches_tests {
    #[test]
    fn a_dip_below_the_axis_splits_the_line() {
        let curve = [
            (0.0, 5.0),
            (1.0, 4.0),
            (2.0, 0.5),
            (3.0, 0.2),
            (4.0, 3.0),
            (5.0, 6.0),
            (6.0, 20.0),
            (7.0, 2.0),
        ];
        let s = super::stretches_inside(&curve, &(1.0..10.0));
        assert_eq!(
            s,
            vec![vec![(0.0, 5.0), (1.0, 4.0)], vec![(4.0, 3.0), (5.0, 6.0)]]
        );
    }
}

/// State points grouped by rate (ascending), each group sorted by φ.
fn by_rate(c: &FlowCurves) -> Vec<(f64, Vec<FlowPoint>)> {
    distinct(c.points.iter().map(|p| p.gdot_star))
        .into_iter()
        .map(|g| {
            let mut v: Vec<FlowPoint> = c
                .points
                .iter()
                .filter(|p| (p.gdot_star - g).abs() <= 1e-12 * g)
                .copied()
                .collect();
            v.sort_by(|a, b| a.phi.partial_cmp(&b.phi).unwrap());
            (g, v)
        })
        .collect()
}

fn rate_label(g: f64) -> String {
    format!("γ̇* = {}", sci_sup(g))
}

/// The width in pixels of the legend strip beside the panels.
const LEGEND_W: u32 = 270;

/// The panels' area and the legend strip to its right.
fn with_legend_strip<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
) -> (DrawingArea<DB, Shift>, DrawingArea<DB, Shift>) {
    let (w, _) = root.dim_in_pixel();
    root.split_horizontally(w.saturating_sub(LEGEND_W))
}

/// One legend entry per rate: its colour, a point with its error bar.
fn rate_entries(groups: &[(f64, Vec<FlowPoint>)]) -> Vec<(Mark, String)> {
    let n = groups.len();
    groups
        .iter()
        .enumerate()
        .map(|(k, (g, _))| (Mark::DotBar(rate_color(k, n)), rate_label(*g)))
        .collect()
}

/// The SEM of p* = η_p γ̇*.
fn p_star_sem(p: &FlowPoint) -> f64 {
    p.eta_p_sem * p.gdot_star
}

/// The SEM of J = γ̇*/p* = 1/η_p: σ_J = J σ_p*/p*.
fn j_sem(p: &FlowPoint) -> f64 {
    p.j * p_star_sem(p) / p.p_star
}

/// Model curves below φc on a fine grid.
fn model_curve(
    m: &dyn RigidModel,
    phi_lo: f64,
    f: impl Fn(&dyn RigidModel, f64) -> Option<f64>,
) -> Vec<(f64, f64)> {
    let hi = m.phi_c() - 1e-4;
    (0..=400)
        .filter_map(|k| {
            let phi = phi_lo + (hi - phi_lo) * k as f64 / 400.0;
            f(m, phi).map(|v| (phi, v))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn point(eta_p: f64, eta_p_sem: f64, gdot_star: f64) -> FlowPoint {
        FlowPoint {
            phi: 0.6,
            gdot_star,
            eta_tau: 1.0,
            eta_tau_sem: 0.0,
            eta_p,
            eta_p_sem,
            mu: 1.0 / eta_p,
            mu_sem: 0.0,
            z: f64::NAN,
            p_star: eta_p * gdot_star,
            j: 1.0 / eta_p,
        }
    }

    #[test]
    fn derived_errors_propagate_linearly() {
        let p = point(200.0, 4.0, 1e-5);
        assert!((p_star_sem(&p) - 4e-5).abs() < 1e-18);
        // J = 1/η_p: σ_J/J = σ_p/η_p = 2 %.
        assert!((j_sem(&p) - 0.02 * p.j).abs() < 1e-15);
    }

    #[test]
    fn colour_maps_hit_their_stops() {
        assert_eq!(r_color(0.0), RGBColor(142, 1, 82));
        assert_eq!(r_color(0.5), RGBColor(247, 247, 247));
        assert_eq!(r_color(1.0), RGBColor(39, 100, 25));
        assert_eq!(r_color(7.0), RGBColor(39, 100, 25));
        assert_eq!(viridis(1.0), RGBColor(253, 231, 37));
        assert_eq!(rate_label(3.1622776e-6), "γ̇* = 3.2×10⁻⁶");
    }
}
