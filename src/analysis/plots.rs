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
//! stress) through white (0.5) to green (1, Newtonian).

use std::error::Error as StdError;
use std::ops::Range;
use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;

use super::error::{AnalysisError, Result};
use super::exponents::{ExponentPoint, THINNING_HIGH, THINNING_LOW};
use super::flowcurves::{distinct, FlowCurves, FlowPoint};
use super::models::{Bgp2011, Chevremont2019, RigidModel};
use super::scaling::{Quantity, ScalingParams, ScanRow};
use super::sgr::SgrParams;

type DrawResult<T> = std::result::Result<T, Box<dyn StdError>>;

use crate::figure::{render, sci, FONT};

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
    format!("γ˙* = {}", sci(g))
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

/// One panel of a per-rate quantity against φ, log y, with the two models and the φc line.
fn phi_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    c: &FlowCurves,
    phi_c: f64,
    (caption, y_desc): (&str, &str),
    get: impl Fn(&FlowPoint) -> f64,
    model: impl Fn(&dyn RigidModel, f64) -> Option<f64> + Copy,
    legend: Option<SeriesLabelPosition>,
) -> DrawResult<()>
where
    DB::ErrorType: 'static,
{
    let groups = by_rate(c);
    let xr = lin_range(c.points.iter().map(|p| p.phi));
    let yr = log_range(c.points.iter().map(&get));
    let mut chart = ChartBuilder::on(area)
        .caption(caption, (FONT, 26))
        .margin(15)
        .x_label_area_size(55)
        .y_label_area_size(85)
        .build_cartesian_2d(xr.clone(), yr.clone().log_scale())?;
    chart
        .configure_mesh()
        .x_desc("φ")
        .y_desc(y_desc)
        .label_style((FONT, 18))
        .axis_desc_style((FONT, 24))
        .y_label_formatter(&|v| sci(*v))
        .x_label_formatter(&|v| format!("{v:.2}"))
        .light_line_style(WHITE)
        .draw()?;
    let n = groups.len();
    for (k, (g, pts)) in groups.iter().enumerate() {
        let col = rate_color(k, n);
        let line: Vec<(f64, f64)> = pts.iter().map(|p| (p.phi, get(p))).collect();
        chart
            .draw_series(LineSeries::new(line.clone(), col.stroke_width(2)))?
            .label(rate_label(*g))
            .legend(move |(x, y)| Circle::new((x + 10, y), 5, col.filled()));
        chart.draw_series(
            line.iter()
                .map(|&(x, y)| Circle::new((x, y), 4, col.filled())),
        )?;
    }
    let bgp = Bgp2011::new(phi_c);
    let che = Chevremont2019::new(phi_c);
    let in_range = |v: &(f64, f64)| v.1 > yr.start && v.1 < yr.end;
    let cc: Vec<_> = model_curve(&che, xr.start, model)
        .into_iter()
        .filter(in_range)
        .collect();
    chart
        .draw_series(LineSeries::new(cc, BLACK.stroke_width(3)))?
        .label(che.label())
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 22, y)], BLACK.stroke_width(3)));
    let cb: Vec<_> = model_curve(&bgp, xr.start, model)
        .into_iter()
        .filter(in_range)
        .collect();
    chart
        .draw_series(DashedLineSeries::new(cb, 10, 6, MODEL_BLUE.stroke_width(3)))?
        .label(bgp.label())
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 22, y)], MODEL_BLUE.stroke_width(3)));
    chart
        .draw_series(LineSeries::new(
            vec![(phi_c, yr.start), (phi_c, yr.end)],
            PHI_C_GREEN.stroke_width(3),
        ))?
        .label(format!("φc = {phi_c}"))
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 22, y)], PHI_C_GREEN.stroke_width(3)));
    if let Some(pos) = legend {
        chart
            .configure_series_labels()
            .position(pos)
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font((FONT, 16))
            .draw()?;
    }
    Ok(())
}

fn draw_viscosity<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    c: &FlowCurves,
    phi_c: f64,
) -> DrawResult<()>
where
    DB::ErrorType: 'static,
{
    let panels = root.split_evenly((1, 2));
    phi_panel(
        &panels[0],
        c,
        phi_c,
        ("(a) shear viscosity", "η_τ"),
        |p| p.eta_tau,
        |m, x| m.eta_tau(x),
        Some(SeriesLabelPosition::UpperLeft),
    )?;
    phi_panel(
        &panels[1],
        c,
        phi_c,
        ("(b) normal viscosity", "η_p"),
        |p| p.eta_p,
        |m, x| m.eta_p(x),
        None,
    )?;
    Ok(())
}

fn draw_friction<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    c: &FlowCurves,
    phi_c: f64,
) -> DrawResult<()>
where
    DB::ErrorType: 'static,
{
    phi_panel(
        root,
        c,
        phi_c,
        ("friction coefficient", "μ = η_τ/η_p"),
        |p| p.mu,
        |m, x| m.mu(x),
        Some(SeriesLabelPosition::LowerLeft),
    )
}

/// Fig. 1: η_τ and η_p against φ per γ̇*, with the Boyer 2011 (dashed blue) and Chèvremont
/// 2019 (solid black) models and the φc line.
pub fn viscosity(c: &FlowCurves, phi_c: f64, out: &Path) -> Result<Vec<PathBuf>> {
    Ok(render!(out, (1700, 750), draw_viscosity(c, phi_c))?)
}

/// Fig. 2: μ against φ per γ̇*, with the models.
pub fn friction(c: &FlowCurves, phi_c: f64, out: &Path) -> Result<Vec<PathBuf>> {
    Ok(render!(out, (1000, 780), draw_friction(c, phi_c))?)
}

fn collapse_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    c: &FlowCurves,
    p: &ScalingParams,
    f_range: Option<(f64, f64)>,
    q: Quantity,
    corrected: bool,
    (caption, legend): (&str, bool),
) -> DrawResult<()>
where
    DB::ErrorType: 'static,
{
    let name = match q {
        Quantity::Tau => "τ*",
        Quantity::P => "p*",
    };
    let raw = |pt: &FlowPoint| match q {
        Quantity::Tau => pt.eta_tau * pt.gdot_star,
        Quantity::P => pt.eta_p * pt.gdot_star,
    };
    let scaled = |pt: &FlowPoint| {
        let g = pt.gdot_star;
        let x = p.x(pt.phi, g);
        let mut v = raw(pt);
        if corrected {
            v -= g.powf(p.y_over_znu + p.omega_over_z) * p.g(q, x);
        }
        (x, v / g.powf(p.y_over_znu))
    };
    let groups = by_rate(c);
    let all: Vec<(f64, f64)> = c.points.iter().map(scaled).filter(|v| v.1 > 0.0).collect();
    let xr = lin_range(all.iter().map(|v| v.0));
    let yr = log_range(all.iter().map(|v| v.1));
    let y_desc = if corrected {
        format!("[{name} − γ˙*^(y/zν+ω/z) g(x)] / γ˙*^(y/zν)")
    } else {
        format!("{name} / γ˙*^(y/zν)")
    };
    let mut chart = ChartBuilder::on(area)
        .caption(caption, (FONT, 26))
        .margin(15)
        .x_label_area_size(55)
        .y_label_area_size(85)
        .build_cartesian_2d(xr.clone(), yr.clone().log_scale())?;
    chart
        .configure_mesh()
        .x_desc("x = (φ − φc) / γ˙*^(1/zν)")
        .y_desc(y_desc)
        .label_style((FONT, 18))
        .axis_desc_style((FONT, 22))
        .y_label_formatter(&|v| sci(*v))
        .light_line_style(WHITE)
        .draw()?;
    let n = groups.len();
    for (k, (g, pts)) in groups.iter().enumerate() {
        let col = rate_color(k, n);
        chart
            .draw_series(
                pts.iter()
                    .map(scaled)
                    .filter(|v| v.1 > 0.0)
                    .map(|v| Circle::new(v, 4, col.filled())),
            )?
            .label(rate_label(*g))
            .legend(move |(x, y)| Circle::new((x + 10, y), 5, col.filled()));
    }
    // f(x) only where it was fitted: an exp-polynomial diverges outside.
    let (f0, f1) = f_range.map_or((xr.start, xr.end), |(a, b)| {
        (a.max(xr.start), b.min(xr.end))
    });
    let curve: Vec<(f64, f64)> = (0..=300)
        .map(|k| f0 + (f1 - f0) * k as f64 / 300.0)
        .map(|x| (x, p.f(q, x)))
        .filter(|v| v.1 > yr.start && v.1 < yr.end)
        .collect();
    chart
        .draw_series(LineSeries::new(curve, BLACK.stroke_width(2)))?
        .label("fitted f(x)")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 22, y)], BLACK.stroke_width(2)));
    chart
        .draw_series(DashedLineSeries::new(
            vec![(0.0, yr.start), (0.0, yr.end)],
            6,
            6,
            PHI_C_GREEN.stroke_width(2),
        ))?
        .label("x = 0 (φ = φc)")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 22, y)], PHI_C_GREEN.stroke_width(2)));
    if legend {
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperLeft)
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font((FONT, 15))
            .draw()?;
    }
    // Inset: the unscaled flow curves, 𝒫 against γ̇* per φ.
    let (w, h) = area.dim_in_pixel();
    let inset = area.margin(h as i32 * 52 / 100, 80, w as i32 * 58 / 100, 30);
    inset.fill(&WHITE)?;
    let phis = distinct(c.points.iter().map(|p| p.phi));
    let gr = log_range(c.points.iter().map(|p| p.gdot_star));
    let vr = log_range(c.points.iter().map(raw));
    let mut ic = ChartBuilder::on(&inset)
        .caption("unscaled; colour φ: low green → high magenta", (FONT, 14))
        .margin(4)
        .x_label_area_size(34)
        .y_label_area_size(62)
        .build_cartesian_2d(gr.log_scale(), vr.log_scale())?;
    ic.configure_mesh()
        .x_desc("γ˙*")
        .y_desc(name)
        .label_style((FONT, 13))
        .axis_desc_style((FONT, 15))
        .x_label_formatter(&|v| sci(*v))
        .y_label_formatter(&|v| sci(*v))
        .x_labels(4)
        .y_labels(4)
        .light_line_style(WHITE)
        .draw()?;
    let nphi = phis.len();
    for (k, phi) in phis.iter().enumerate() {
        let mut pts: Vec<(f64, f64)> = c
            .points
            .iter()
            .filter(|p| (p.phi - phi).abs() <= 1e-12)
            .map(|p| (p.gdot_star, raw(p)))
            .collect();
        pts.sort_by(|a, b| a.0.partial_cmp(&b.0).unwrap());
        let t = if nphi > 1 {
            k as f64 / (nphi - 1) as f64
        } else {
            0.0
        };
        let col = r_color(1.0 - t);
        ic.draw_series(LineSeries::new(pts, col.stroke_width(2)))?;
    }
    Ok(())
}

fn draw_collapse<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    c: &FlowCurves,
    p: &ScalingParams,
    f_range: Option<(f64, f64)>,
    corrected: bool,
    title: &str,
) -> DrawResult<()>
where
    DB::ErrorType: 'static,
{
    let root = if title.is_empty() {
        root.clone()
    } else {
        root.titled(title, (FONT, 28))?
    };
    let panels = root.split_evenly((1, 2));
    let note = format!(
        "φc = {:.4}, y/zν = {:.3}, 1/zν = {:.3}",
        p.phi_c, p.y_over_znu, p.one_over_znu
    );
    collapse_panel(
        &panels[0],
        c,
        p,
        f_range,
        Quantity::P,
        corrected,
        (&format!("(a) pressure   [{note}]"), true),
    )?;
    collapse_panel(
        &panels[1],
        c,
        p,
        f_range,
        Quantity::Tau,
        corrected,
        ("(b) shear stress", false),
    )?;
    Ok(())
}

/// Figs. 3 and 4: the scaling collapse of p* and τ*, without (default) or with the fitted
/// corrections removed, the fitted f(x) over `f_range` (the x range it was fitted on), and an
/// inset of the unscaled flow curves.
pub fn collapse(
    c: &FlowCurves,
    p: &ScalingParams,
    f_range: Option<(f64, f64)>,
    corrected: bool,
    title: &str,
    out: &Path,
) -> Result<Vec<PathBuf>> {
    Ok(render!(
        out,
        (1700, 780),
        draw_collapse(c, p, f_range, corrected, title)
    )?)
}

fn map_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    pts: &[ExponentPoint],
    tau: bool,
    phi_c: f64,
    caption: &str,
) -> DrawResult<()>
where
    DB::ErrorType: 'static,
{
    let phis = distinct(pts.iter().map(|p| p.phi));
    let rates = distinct(pts.iter().map(|p| p.gdot_star));
    // Cell edges: midpoints (φ linear, γ̇* logarithmic).
    let edges = |v: &[f64], log: bool| -> Vec<f64> {
        let t: Vec<f64> = v.iter().map(|x| if log { x.ln() } else { *x }).collect();
        let n = t.len();
        let mut e = Vec::with_capacity(n + 1);
        let step0 = if n > 1 { t[1] - t[0] } else { 1.0 };
        let step1 = if n > 1 { t[n - 1] - t[n - 2] } else { 1.0 };
        e.push(t[0] - step0 / 2.0);
        for k in 1..n {
            e.push(0.5 * (t[k - 1] + t[k]));
        }
        e.push(t[n - 1] + step1 / 2.0);
        e.into_iter()
            .map(|x| if log { x.exp() } else { x })
            .collect()
    };
    let xe = edges(&phis, false);
    let ye = edges(&rates, true);
    let mut chart = ChartBuilder::on(area)
        .caption(caption, (FONT, 24))
        .margin(12)
        .x_label_area_size(50)
        .y_label_area_size(80)
        .build_cartesian_2d(
            xe[0]..xe[xe.len() - 1],
            (ye[0]..ye[ye.len() - 1]).log_scale(),
        )?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc("φ")
        .y_desc("γ˙*")
        .label_style((FONT, 17))
        .axis_desc_style((FONT, 22))
        .y_label_formatter(&|v| sci(*v))
        .x_label_formatter(&|v| format!("{v:.3}"))
        .draw()?;
    let idx = |v: &[f64], x: f64| {
        v.iter()
            .position(|y| (y - x).abs() <= 1e-12 * x.abs().max(1e-300))
    };
    let mut grid = vec![vec![f64::NAN; rates.len()]; phis.len()];
    for p in pts {
        if let (Some(i), Some(j)) = (idx(&phis, p.phi), idx(&rates, p.gdot_star)) {
            grid[i][j] = if tau { p.r_tau } else { p.r_p };
        }
    }
    for i in 0..phis.len() {
        for j in 0..rates.len() {
            let r = grid[i][j];
            if r.is_finite() {
                chart.draw_series(std::iter::once(Rectangle::new(
                    [(xe[i], ye[j]), (xe[i + 1], ye[j + 1])],
                    r_color(r).filled(),
                )))?;
            }
        }
    }
    // Regime boundaries: cell edges where R crosses 0.25 or 0.75.
    let crosses = |a: f64, b: f64, level: f64| (a - level) * (b - level) < 0.0;
    for level in [THINNING_LOW, THINNING_HIGH] {
        let style = BLACK.stroke_width(if level == THINNING_LOW { 3 } else { 2 });
        for i in 0..phis.len() {
            for j in 0..rates.len() {
                let r = grid[i][j];
                if i + 1 < phis.len() && crosses(r, grid[i + 1][j], level) {
                    chart.draw_series(std::iter::once(PathElement::new(
                        vec![(xe[i + 1], ye[j]), (xe[i + 1], ye[j + 1])],
                        style,
                    )))?;
                }
                if j + 1 < rates.len() && crosses(r, grid[i][j + 1], level) {
                    chart.draw_series(std::iter::once(PathElement::new(
                        vec![(xe[i], ye[j + 1]), (xe[i + 1], ye[j + 1])],
                        style,
                    )))?;
                }
            }
        }
    }
    if phi_c > xe[0] && phi_c < xe[xe.len() - 1] {
        chart.draw_series(std::iter::once(TriangleMarker::new(
            (phi_c, ye[0] * (ye[ye.len() - 1] / ye[0]).powf(0.03)),
            14,
            MODEL_BLUE.filled(),
        )))?;
    }
    Ok(())
}

fn draw_maps<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    sets: &[(String, Vec<ExponentPoint>)],
    phi_c: f64,
) -> DrawResult<()>
where
    DB::ErrorType: 'static,
{
    let (w, _) = root.dim_in_pixel();
    let (main, bar) = root.split_horizontally(w - 130);
    let panels = main.split_evenly((sets.len(), 2));
    let letters = ["a", "b", "c", "d", "e", "f", "g", "h"];
    for (k, (name, pts)) in sets.iter().enumerate() {
        let la = letters.get(2 * k).unwrap_or(&"");
        let lb = letters.get(2 * k + 1).unwrap_or(&"");
        map_panel(
            &panels[2 * k],
            pts,
            true,
            phi_c,
            &format!("({la}) R_τ, {name}"),
        )?;
        map_panel(
            &panels[2 * k + 1],
            pts,
            false,
            phi_c,
            &format!("({lb}) R_p, {name}"),
        )?;
    }
    // Colour bar.
    let mut cb = ChartBuilder::on(&bar)
        .margin_top(60)
        .margin_bottom(60)
        .margin_right(20)
        .y_label_area_size(60)
        .caption("R", (FONT, 24))
        .build_cartesian_2d(0.0..1.0, 0.0..4.0)?;
    // y in quarters of R, so that the ticks fall on 0, 0.25, 0.5, 0.75, 1.
    cb.configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .y_labels(5)
        .label_style((FONT, 18))
        .y_label_formatter(&|v| format!("{:.2}", v / 4.0))
        .draw()?;
    cb.draw_series((0..100).map(|k| {
        let r = k as f64 / 100.0;
        Rectangle::new(
            [(0.0, 4.0 * r), (1.0, 4.0 * r + 0.04)],
            r_color(r + 0.005).filled(),
        )
    }))?;
    for level in [THINNING_LOW, THINNING_HIGH] {
        cb.draw_series(std::iter::once(PathElement::new(
            vec![(0.0, 4.0 * level), (1.0, 4.0 * level)],
            BLACK.stroke_width(2),
        )))?;
    }
    Ok(())
}

/// Fig. 5: maps of R_τ (left) and R_p (right), one row per data set, with the regime
/// boundaries R = 0.25 (thick) and 0.75 (thin) and φc marked by a blue triangle.
pub fn exponent_maps(
    sets: &[(String, Vec<ExponentPoint>)],
    phi_c: f64,
    out: &Path,
) -> Result<Vec<PathBuf>> {
    if sets.is_empty() || sets.iter().any(|s| s.1.is_empty()) {
        return Err(AnalysisError::Degenerate("exponent maps: no data".into()));
    }
    let h = 620 * sets.len() as u32;
    Ok(render!(out, (1600, h), draw_maps(sets, phi_c))?)
}

fn draw_sgr_collapse<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    c: &FlowCurves,
    p: &SgrParams,
) -> DrawResult<()>
where
    DB::ErrorType: 'static,
{
    let panels = root.split_evenly((1, 2));
    let groups = by_rate(c);
    let n = groups.len();
    let jr = log_range(c.points.iter().map(|q| q.j));
    for (panel, (is_phi, caption)) in panels.iter().zip([
        (true, "(a) φ/φc(p*) = 1 − aφ J^bφ, Eqs. (6), (8)"),
        (false, "(b) μ/μc(p*) = 1 + aμ J^bμ, Eqs. (7), (9)"),
    ]) {
        let yv = |q: &FlowPoint| {
            if is_phi {
                q.phi / p.phi_c(q.p_star)
            } else {
                q.mu / p.mu_c(q.p_star)
            }
        };
        let model = |j: f64| {
            if is_phi {
                1.0 - p.a_phi * j.powf(p.b_phi)
            } else {
                1.0 + p.a_mu * j.powf(p.b_mu)
            }
        };
        let curve: Vec<(f64, f64)> = (0..=300)
            .map(|k| (jr.start.ln() + (jr.end / jr.start).ln() * k as f64 / 300.0).exp())
            .map(|j| (j, model(j)))
            .filter(|v| v.1 > 0.0)
            .collect();
        let yr_vals: Vec<f64> = c
            .points
            .iter()
            .map(yv)
            .chain(curve.iter().map(|v| v.1))
            .collect();
        macro_rules! draw_points {
            ($chart:expr) => {
                for (k, (g, pts)) in groups.iter().enumerate() {
                    let col = rate_color(k, n);
                    $chart
                        .draw_series(
                            pts.iter()
                                .map(|q| Circle::new((q.j, yv(q)), 4, col.filled())),
                        )?
                        .label(rate_label(*g))
                        .legend(move |(x, y)| Circle::new((x + 10, y), 5, col.filled()));
                }
            };
        }
        let desc = if is_phi {
            "φ / φc(p*)"
        } else {
            "μ / μc(p*)"
        };
        if is_phi {
            let yr = lin_range(yr_vals.iter().copied());
            let mut chart = ChartBuilder::on(panel)
                .caption(caption, (FONT, 24))
                .margin(15)
                .x_label_area_size(55)
                .y_label_area_size(80)
                .build_cartesian_2d(jr.clone().log_scale(), yr)?;
            chart
                .configure_mesh()
                .x_desc("J = 1/η_p")
                .y_desc(desc)
                .label_style((FONT, 18))
                .axis_desc_style((FONT, 22))
                .x_label_formatter(&|v| sci(*v))
                .light_line_style(WHITE)
                .draw()?;
            draw_points!(chart);
            chart
                .draw_series(DashedLineSeries::new(curve, 10, 6, BLACK.stroke_width(3)))?
                .label("Eq. (6)")
                .legend(|(x, y)| {
                    PathElement::new(vec![(x, y), (x + 22, y)], BLACK.stroke_width(3))
                });
            chart
                .configure_series_labels()
                .position(SeriesLabelPosition::LowerLeft)
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK)
                .label_font((FONT, 15))
                .draw()?;
        } else {
            let yr = log_range(yr_vals.iter().copied());
            let mut chart = ChartBuilder::on(panel)
                .caption(caption, (FONT, 24))
                .margin(15)
                .x_label_area_size(55)
                .y_label_area_size(80)
                .build_cartesian_2d(jr.clone().log_scale(), yr.log_scale())?;
            chart
                .configure_mesh()
                .x_desc("J = 1/η_p")
                .y_desc(desc)
                .label_style((FONT, 18))
                .axis_desc_style((FONT, 22))
                .x_label_formatter(&|v| sci(*v))
                .y_label_formatter(&|v| sci(*v))
                .light_line_style(WHITE)
                .draw()?;
            draw_points!(chart);
            chart.draw_series(LineSeries::new(curve, BLACK.stroke_width(3)))?;
        }
    }
    Ok(())
}

/// Fig. 6: the SGR collapse, φ/φc(p*) and μ/μc(p*) against J, with Eq. (6) (dashed) and
/// Eq. (7) (solid).
pub fn sgr_collapse(c: &FlowCurves, p: &SgrParams, out: &Path) -> Result<Vec<PathBuf>> {
    Ok(render!(out, (1700, 750), draw_sgr_collapse(c, p))?)
}

fn draw_sgr_predictions<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    c: &FlowCurves,
    p: &SgrParams,
) -> DrawResult<()>
where
    DB::ErrorType: 'static,
{
    let panels = root.split_evenly((1, 3));
    let groups = by_rate(c);
    let n = groups.len();
    let xr = lin_range(c.points.iter().map(|q| q.phi));
    // Predicted curves per rate on a fine φ grid.
    let curves: Vec<Vec<super::sgr::Prediction>> = groups
        .iter()
        .map(|(g, _)| {
            (0..=200)
                .filter_map(|k| {
                    p.predict(xr.start + (xr.end - xr.start) * k as f64 / 200.0, *g)
                        .ok()
                })
                .collect()
        })
        .collect();
    type Getter = fn(&FlowPoint) -> f64;
    type PGetter = fn(&super::sgr::Prediction) -> f64;
    let specs: [(&str, &str, Getter, PGetter); 3] = [
        ("(a) normal viscosity", "η_p", |q| q.eta_p, |r| r.eta_p),
        ("(b) shear viscosity", "η_τ", |q| q.eta_tau, |r| r.eta_tau),
        ("(c) friction coefficient", "μ", |q| q.mu, |r| r.mu),
    ];
    for (k, (caption, desc, get, pget)) in specs.iter().enumerate() {
        let yr = log_range(c.points.iter().map(get));
        let mut chart = ChartBuilder::on(&panels[k])
            .caption(*caption, (FONT, 24))
            .margin(15)
            .x_label_area_size(55)
            .y_label_area_size(85)
            .build_cartesian_2d(xr.clone(), yr.clone().log_scale())?;
        chart
            .configure_mesh()
            .x_desc("φ")
            .y_desc(*desc)
            .label_style((FONT, 18))
            .axis_desc_style((FONT, 22))
            .y_label_formatter(&|v| sci(*v))
            .x_label_formatter(&|v| format!("{v:.2}"))
            .light_line_style(WHITE)
            .draw()?;
        for (i, (g, pts)) in groups.iter().enumerate() {
            let col = rate_color(i, n);
            let line: Vec<(f64, f64)> = curves[i]
                .iter()
                .map(|r| (r.phi, pget(r)))
                .filter(|v| v.1 > yr.start && v.1 < yr.end)
                .collect();
            chart
                .draw_series(LineSeries::new(line, col.stroke_width(2)))?
                .label(rate_label(*g))
                .legend(move |(x, y)| {
                    Rectangle::new([(x + 5, y - 5), (x + 15, y + 5)], col.filled())
                });
            chart.draw_series(pts.iter().map(|q| {
                let (x, y) = (q.phi, get(q));
                Rectangle::new([(x - 0.002, y / 1.04), (x + 0.002, y * 1.04)], col.filled())
            }))?;
        }
        if k == 0 {
            chart
                .configure_series_labels()
                .position(SeriesLabelPosition::UpperLeft)
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK)
                .label_font((FONT, 14))
                .draw()?;
        }
    }
    Ok(())
}

/// Fig. 7: SGR predictions (solid lines, Eq. (10) and η_τ = μ η_p) over the data (squares).
pub fn sgr_predictions(c: &FlowCurves, p: &SgrParams, out: &Path) -> Result<Vec<PathBuf>> {
    Ok(render!(out, (2100, 750), draw_sgr_predictions(c, p))?)
}

fn draw_scan<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, rows: &[ScanRow]) -> DrawResult<()>
where
    DB::ErrorType: 'static,
{
    let panels = root.split_evenly((1, 2));
    let xr = log_range(rows.iter().map(|r| r.gdot_max));
    let yr = lin_range(rows.iter().map(|r| r.chi2_dof).chain([0.0, 1.0]));
    let mut chart = ChartBuilder::on(&panels[0])
        .caption("(a) χ²/DOF against γ˙*_max", (FONT, 24))
        .margin(15)
        .x_label_area_size(55)
        .y_label_area_size(80)
        .build_cartesian_2d(xr.clone().log_scale(), yr)?;
    chart
        .configure_mesh()
        .x_desc("γ˙*_max")
        .y_desc("χ²/DOF")
        .label_style((FONT, 18))
        .axis_desc_style((FONT, 22))
        .x_label_formatter(&|v| sci(*v))
        .y_label_formatter(&|v| format!("{v:.2}"))
        .draw()?;
    let pts: Vec<(f64, f64)> = rows.iter().map(|r| (r.gdot_max, r.chi2_dof)).collect();
    chart.draw_series(DashedLineSeries::new(
        vec![(xr.start, 1.0), (xr.end, 1.0)],
        8,
        6,
        PHI_C_GREEN.stroke_width(2),
    ))?;
    chart.draw_series(LineSeries::new(pts.clone(), BLACK.stroke_width(2)))?;
    chart.draw_series(pts.iter().map(|&v| Circle::new(v, 5, BLACK.filled())))?;
    let yr2 = lin_range(
        rows.iter()
            .flat_map(|r| [r.values[1], r.values[2], r.values[3]]),
    );
    let mut chart = ChartBuilder::on(&panels[1])
        .caption("(b) exponents against γ˙*_max", (FONT, 24))
        .margin(15)
        .x_label_area_size(55)
        .y_label_area_size(80)
        .build_cartesian_2d(xr.log_scale(), yr2)?;
    chart
        .configure_mesh()
        .x_desc("γ˙*_max")
        .y_desc("exponent")
        .light_line_style(WHITE)
        .label_style((FONT, 18))
        .axis_desc_style((FONT, 22))
        .x_label_formatter(&|v| sci(*v))
        .draw()?;
    for (k, name, col) in [(1, "y/zν", RED), (2, "1/zν", BLUE), (3, "ω/z", PHI_C_GREEN)] {
        let pts: Vec<(f64, f64)> = rows.iter().map(|r| (r.gdot_max, r.values[k])).collect();
        chart
            .draw_series(LineSeries::new(pts.clone(), col.stroke_width(2)))?
            .label(name)
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 22, y)], col.stroke_width(2)));
        chart.draw_series(pts.iter().map(|&v| Circle::new(v, 5, col.filled())))?;
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font((FONT, 18))
        .draw()?;
    Ok(())
}

/// χ²/DOF and the exponents of the critical-scaling fit against γ̇*_max.
pub fn scan(rows: &[ScanRow], out: &Path) -> Result<Vec<PathBuf>> {
    if rows.is_empty() {
        return Err(AnalysisError::Degenerate("scan plot: no rows".into()));
    }
    Ok(render!(out, (1600, 700), draw_scan(rows))?)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn colour_maps_hit_their_stops() {
        assert_eq!(r_color(0.0), RGBColor(142, 1, 82));
        assert_eq!(r_color(0.5), RGBColor(247, 247, 247));
        assert_eq!(r_color(1.0), RGBColor(39, 100, 25));
        assert_eq!(r_color(7.0), RGBColor(39, 100, 25));
        assert_eq!(viridis(1.0), RGBColor(253, 231, 37));
        assert_eq!(sci(1e-9), "1e-9");
        assert_eq!(sci(3.1622776e-6), "3.2e-6");
    }
}
