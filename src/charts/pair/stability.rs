//! Stability maps (`rheodem chart stability`): for each method, where in the plane of the
//! dimensionless time step and the dimensionless gap the law is accurate, inaccurate, hits its
//! sub-step or iteration cap, or fails.
//!
//! ## Coordinates
//! * y = u₀/a, the gap at which the pair starts, at rest;
//! * x = dt/τ(u₀), with τ(u) = 3ν_n/(2 k u) the relaxation time of the gap at rest: the viscous
//!   time `t_visc = 3ν_n/(2 kn a)` scaled by the gap (k = kn) out of asperity contact, the elastic
//!   time of the asperities (k = kn + keps) in contact (u₀ < 2εa).
//!
//! ## The test at a point: an approach into asperity contact at a fixed speed
//! The pair starts at rest at gap u₀ (undeformed gap un₀ = u₀ out of contact). The undeformed
//! gap then closes at the constant speed V until it reaches un = 0 (the undeformed surfaces
//! touch; from u₀ < 2εa: by u₀ more), but for at most 20 τ(u₀); then it is held for half the
//! approach time, and for at least 40 steps. The speed is given as the elasto-hydrodynamic gap
//! `u_EHD = √(3ν_n V/(2 kn))`: where u₀ ≫ u_EHD the approach is quasi-static, where u₀ ≪ u_EHD
//! the lubrication film cannot drain and the surfaces deflect. The dashed line of a map is
//! `V dt = u₀`, a step that would close the whole gap.
//!
//! ## Classes
//! With the error the largest |Fn − Fn_ref| over the steps relative to the largest |Fn_ref|:
//! * **failed**: the law stopped (no positive root, no dichotomy bracket), a non-finite or
//!   non-positive gap, or growing energy (the distance to the final rest gap, over which the exact
//!   solution decays monotonically during the hold, is larger at the end than at its start);
//! * **capped**: otherwise, the law hit a cap at least once (resolution 0 fell back to backward
//!   Euler at its smallest sub-step, resolution 1 returned at its deepest sub-step, resolution 2
//!   ended at its iteration cap);
//! * **accurate**: otherwise, error < 10⁻³; **inaccurate**: error ≥ 10⁻³;
//! * **unreachable**: the start or the end of the approach needs an undeformed overlap beyond
//!   a/2 (resolution 0 with keps = 5·10⁴ below 2εa).

use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;
use rayon::prelude::*;

use super::reference::{self, ContinuousModel};
use super::{
    all_methods, compare, run_law, stiff_methods, GapProgram, LawTrace, Method, Motion, Observed,
    THETAS,
};
use crate::charts::{num, sci, write_csv, LogTicks, FONT};
use crate::error::Error;
use crate::law::{LawEvents, Resolution};

/// Errors below this are accurate.
pub const ACCURATE_BELOW: f64 = 1e-3;

/// The class of a point of a map.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Class {
    /// Error below [`ACCURATE_BELOW`], no cap hit.
    Accurate,
    /// Error at or above [`ACCURATE_BELOW`], no cap hit.
    Inaccurate,
    /// A sub-step or iteration cap was hit, nothing failed.
    Capped,
    /// The law stopped, or produced a non-finite or non-positive gap, or growing energy.
    Failed,
    /// The test needs an undeformed overlap beyond a/2.
    Unreachable,
}

impl Class {
    /// Its name in CSV files and legends.
    pub fn name(self) -> &'static str {
        match self {
            Class::Accurate => "accurate",
            Class::Inaccurate => "inaccurate",
            Class::Capped => "capped",
            Class::Failed => "failed",
            Class::Unreachable => "unreachable",
        }
    }

    fn color(self) -> RGBColor {
        match self {
            Class::Accurate => RGBColor(26, 152, 80),
            Class::Inaccurate => RGBColor(254, 204, 92),
            Class::Capped => RGBColor(69, 117, 180),
            Class::Failed => RGBColor(215, 25, 28),
            Class::Unreachable => RGBColor(210, 210, 210),
        }
    }
}

/// Settings of `rheodem chart stability`.
#[derive(Debug, Clone, PartialEq)]
pub struct StabilityOptions {
    /// Approach speeds, as u_EHD/a; one map each.
    pub speeds: Vec<f64>,
    /// log₁₀ of the smallest and largest dt/τ.
    pub x_decades: (i32, i32),
    /// log₁₀ of the smallest and largest u₀/a.
    pub y_decades: (i32, i32),
    /// Points per decade of dt/τ (default 4).
    pub x_per_decade: usize,
    /// Points per decade of u₀/a (default 4).
    pub y_per_decade: usize,
    /// Tolerance of the reference integration.
    pub tol: f64,
}

impl Default for StabilityOptions {
    fn default() -> Self {
        Self {
            speeds: vec![1e-3, 1e-2, 1e-1],
            x_decades: (-3, 3),
            y_decades: (-4, 0),
            x_per_decade: 4,
            y_per_decade: 4,
            tol: 1e-10,
        }
    }
}

impl StabilityOptions {
    /// A coarse grid (2 points per decade in each direction), for quick looks and tests.
    pub fn quick() -> Self {
        Self {
            x_per_decade: 2,
            y_per_decade: 2,
            ..Self::default()
        }
    }
}

fn grid(decades: (i32, i32), per: usize) -> Vec<f64> {
    let n = (decades.1 - decades.0) as usize * per;
    (0..=n)
        .map(|i| 10f64.powf(decades.0 as f64 + i as f64 / per as f64))
        .collect()
}

/// The test motion at one point of a map.
#[derive(Debug, Clone)]
pub struct TestCase {
    /// The motion (its duration is `steps · dt`).
    pub motion: Motion,
    /// Number of steps.
    pub steps: usize,
    /// Time step.
    pub dt: f64,
    /// τ(u₀).
    pub tau: f64,
    /// First step of the hold.
    pub hold_from: usize,
    /// Gap at rest at the end of the approach.
    pub u_rest: f64,
}

/// The approach speed V of an elasto-hydrodynamic gap u_EHD: `V = 2 kn u_EHD²/(3 ν_n)`.
pub fn approach_speed(model: &ContinuousModel, u_ehd: f64) -> f64 {
    model.kn * u_ehd * u_ehd / (1.5 * model.nun)
}

/// The test at (x = dt/τ(u₀), y = u₀/a) for approach speed `speed` = u_EHD/a, or `None`
/// where it is unreachable.
pub fn test_case(model: &ContinuousModel, x: f64, y: f64, speed: f64) -> Option<TestCase> {
    let a = model.a;
    let u0 = y * a;
    let un0 = model.undeformed_gap_at_rest(u0);
    let un_end = if u0 > model.contact_gap {
        0.0
    } else {
        un0 - u0
    };
    if un0 < -0.5 * a || un_end < -0.5 * a || !model.equilibrium_gap(un_end).is_finite() {
        return None;
    }
    let v = approach_speed(model, speed * a);
    let tau = model.relaxation_time(u0);
    let dt = x * tau;
    let ramp = ((un0 - un_end) / v).min(20.0 * tau);
    let ramp_steps = (ramp / dt).ceil() as usize;
    let steps = ((1.5 * ramp / dt).ceil() as usize).max(ramp_steps + 40);
    let to = un0 - v * ramp;
    let motion = Motion {
        name: "stability".into(),
        title: String::new(),
        duration: steps as f64 * dt,
        gap: GapProgram::Ramp {
            from: un0,
            to,
            ramp,
        },
        slide_speed: 0.0,
        spin: 0.0,
        observed: Observed {
            normal: true,
            shear: false,
            torque: false,
        },
    };
    Some(TestCase {
        motion,
        steps,
        dt,
        tau,
        hold_from: ramp_steps,
        u_rest: model.equilibrium_gap(to),
    })
}

/// Whether the law hit one of its caps.
pub fn hit_cap(e: &LawEvents) -> bool {
    e.min_sub_step + e.max_substepping + e.max_iter > 0
}

/// The class of a law trace on a test with error `error`, and why.
pub fn classify(tr: &LawTrace, error: f64, case: &TestCase) -> (Class, String) {
    if let Some(f) = &tr.failure {
        return (Class::Failed, f.clone());
    }
    if tr.u.iter().chain(&tr.normal).any(|v| !v.is_finite()) || !error.is_finite() {
        return (Class::Failed, "not a number".into());
    }
    if let Some(k) = tr.u.iter().position(|&u| u <= 0.0) {
        return (Class::Failed, format!("non-positive gap at step {k}"));
    }
    let e = &tr.events;
    if e.null_gap + e.zero_gap + e.negative_gap > 0 {
        return (Class::Failed, "null gap".into());
    }
    let last = tr.u.len() - 1;
    if case.hold_from < last {
        let d0 = (tr.u[case.hold_from] - case.u_rest).abs();
        let d1 = (tr.u[last] - case.u_rest).abs();
        if d1 > d0 * (1.0 + 1e-6) && d1 > 1e-9 * case.u_rest {
            return (
                Class::Failed,
                format!("growing energy: |u - u_rest| from {d0:e} to {d1:e} during the hold"),
            );
        }
    }
    if hit_cap(e) {
        let mut why = Vec::new();
        for (n, what) in [
            (e.min_sub_step, "minimal sub-step reached"),
            (e.max_substepping, "max sub-stepping reached"),
            (e.max_iter, "max iterations reached"),
        ] {
            if n > 0 {
                why.push(format!("{what} {n}x"));
            }
        }
        return (Class::Capped, why.join("; "));
    }
    if error < ACCURATE_BELOW {
        (Class::Accurate, String::new())
    } else {
        (Class::Inaccurate, String::new())
    }
}

/// One point of a map.
#[derive(Debug, Clone)]
pub struct MapPoint {
    /// The method.
    pub method: Method,
    /// u_EHD/a of the approach.
    pub speed: f64,
    /// dt/τ(u₀).
    pub x: f64,
    /// u₀/a.
    pub y: f64,
    /// Time step (NaN when unreachable).
    pub dt: f64,
    /// Number of steps (0 when unreachable).
    pub steps: usize,
    /// The class.
    pub class: Class,
    /// Error of the normal force relative to its largest reference magnitude.
    pub error: f64,
    /// Why it failed or was capped.
    pub reason: String,
    /// The law's warning counts.
    pub events: LawEvents,
}

/// Evaluate one point.
pub fn evaluate(method: &Method, x: f64, y: f64, speed: f64, tol: f64) -> Result<MapPoint, Error> {
    let model = ContinuousModel::for_method(method);
    let mut p = MapPoint {
        method: *method,
        speed,
        x,
        y,
        dt: f64::NAN,
        steps: 0,
        class: Class::Unreachable,
        error: f64::NAN,
        reason: String::new(),
        events: LawEvents::default(),
    };
    let Some(case) = test_case(&model, x, y, speed) else {
        p.reason = "needs an undeformed overlap beyond a/2".into();
        return Ok(p);
    };
    let r = reference::solve(&model, &case.motion, case.steps, tol).map_err(|e| {
        Error::Analysis(crate::analysis::AnalysisError::Degenerate(format!(
            "stability reference at dt/tau = {x:e}, u0/a = {y:e}: {e}"
        )))
    })?;
    let tr = run_law(method, &case.motion, case.steps);
    let err = compare(&tr, &r, 1).normal;
    let (class, reason) = classify(&tr, err, &case);
    p.dt = case.dt;
    p.steps = case.steps;
    p.class = class;
    p.error = err;
    p.reason = reason;
    p.events = tr.events;
    Ok(p)
}

/// The methods of the maps: the 12 of [`all_methods`], then resolution 0 with keps = 5·10⁴.
pub fn map_methods() -> Vec<Method> {
    let mut m = all_methods();
    m.extend(stiff_methods());
    m
}

/// Every point of every map, in parallel.
pub fn run(opts: &StabilityOptions) -> Result<Vec<MapPoint>, Error> {
    let xs = grid(opts.x_decades, opts.x_per_decade);
    let ys = grid(opts.y_decades, opts.y_per_decade);
    let mut jobs = Vec::new();
    for &speed in &opts.speeds {
        for m in map_methods() {
            for &y in &ys {
                for &x in &xs {
                    jobs.push((m, x, y, speed));
                }
            }
        }
    }
    jobs.par_iter()
        .map(|(m, x, y, s)| evaluate(m, *x, *y, *s, opts.tol))
        .collect()
}

/// Where the classes change along one row (fixed u₀/a) of one map.
#[derive(Debug, Clone, PartialEq)]
pub struct RowBoundary {
    /// The method.
    pub method: Method,
    /// u_EHD/a.
    pub speed: f64,
    /// u₀/a.
    pub y: f64,
    /// Smallest accurate dt/τ of the row (NaN: none).
    pub accurate_from: f64,
    /// Largest dt/τ of the first run of accurate points from there (NaN: none).
    pub accurate_to: f64,
    /// Smallest dt/τ at which the method is capped (NaN: nowhere).
    pub first_capped: f64,
    /// Smallest dt/τ at which it fails (NaN: nowhere).
    pub first_failed: f64,
}

/// Row boundaries of every map, from its points.
pub fn boundaries(points: &[MapPoint]) -> Vec<RowBoundary> {
    let mut keys: Vec<(Method, f64, f64)> = Vec::new();
    for p in points.iter().filter(|p| p.class != Class::Unreachable) {
        if !keys.contains(&(p.method, p.speed, p.y)) {
            keys.push((p.method, p.speed, p.y));
        }
    }
    keys.into_iter()
        .map(|(method, speed, y)| {
            let mut row: Vec<&MapPoint> = points
                .iter()
                .filter(|p| p.method == method && p.speed == speed && p.y == y)
                .collect();
            row.sort_by(|a, c| a.x.total_cmp(&c.x));
            let run: Vec<&&MapPoint> = row
                .iter()
                .skip_while(|p| p.class != Class::Accurate)
                .take_while(|p| p.class == Class::Accurate)
                .collect();
            let accurate_from = run.first().map_or(f64::NAN, |p| p.x);
            let accurate_to = run.last().map_or(f64::NAN, |p| p.x);
            let first = |c: Class| row.iter().find(|p| p.class == c).map_or(f64::NAN, |p| p.x);
            RowBoundary {
                method,
                speed,
                y,
                accurate_from,
                accurate_to,
                first_capped: first(Class::Capped),
                first_failed: first(Class::Failed),
            }
        })
        .collect()
}

/// Write `stability.csv`, `stability_boundaries.csv` and one figure per speed
/// (`stability_uehd<speed>.png/.svg`) into `dir`; returns the files written.
pub fn write(
    points: &[MapPoint],
    dir: &Path,
    fig: &crate::figure::FigureOptions,
) -> Result<Vec<PathBuf>, Error> {
    let mut files = Vec::new();
    let csv = dir.join("stability.csv");
    let header = [
        "u_ehd_over_a",
        "method",
        "resolution",
        "theta",
        "keps",
        "dt_over_tau",
        "gap_over_a",
        "dt",
        "steps",
        "class",
        "error",
        "min_sub_step",
        "max_substepping",
        "max_iter",
        "second_root",
        "reason",
    ];
    let rows: Vec<Vec<String>> = points
        .iter()
        .map(|p| {
            vec![
                num(p.speed),
                p.method.id(),
                (p.method.resolution as i32).to_string(),
                num(p.method.theta),
                num(p.method.keps),
                num(p.x),
                num(p.y),
                num(p.dt),
                p.steps.to_string(),
                p.class.name().into(),
                num(p.error),
                p.events.min_sub_step.to_string(),
                p.events.max_substepping.to_string(),
                p.events.max_iter.to_string(),
                p.events.second_root.to_string(),
                format!("\"{}\"", p.reason.replace('"', "'")),
            ]
        })
        .collect();
    write_csv(&csv, &header, &rows)?;
    files.push(csv);
    let bcsv = dir.join("stability_boundaries.csv");
    let brows: Vec<Vec<String>> = boundaries(points)
        .iter()
        .map(|b| {
            vec![
                num(b.speed),
                b.method.id(),
                num(b.y),
                num(b.accurate_from),
                num(b.accurate_to),
                num(b.first_capped),
                num(b.first_failed),
            ]
        })
        .collect();
    write_csv(
        &bcsv,
        &[
            "u_ehd_over_a",
            "method",
            "gap_over_a",
            "accurate_from_dt_over_tau",
            "accurate_to_dt_over_tau",
            "first_capped_dt_over_tau",
            "first_failed_dt_over_tau",
        ],
        &brows,
    )?;
    files.push(bcsv);
    let mut speeds: Vec<f64> = points.iter().map(|p| p.speed).collect();
    speeds.sort_by(f64::total_cmp);
    speeds.dedup();
    for s in speeds {
        let pts: Vec<&MapPoint> = points.iter().filter(|p| p.speed == s).collect();
        let prefix = dir.join(format!("stability_uehd{}", sci(s)));
        files.extend(crate::figure::render!(
            &prefix,
            (2000, 1280),
            fig,
            draw_maps(&pts, s)
        )?);
    }
    Ok(files)
}

type DrawResult<T> = std::result::Result<T, Box<dyn std::error::Error>>;

/// Cell edges of a logarithmic grid: geometric midpoints, extended by half a step at the ends.
fn log_edges(v: &[f64]) -> Vec<f64> {
    let n = v.len();
    let step = if n > 1 { (v[1] / v[0]).sqrt() } else { 2.0 };
    let mut e = vec![v[0] / step];
    for k in 1..n {
        e.push((v[k - 1] * v[k]).sqrt());
    }
    e.push(v[n - 1] * step);
    e
}

fn draw_maps<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    pts: &[&MapPoint],
    speed: f64,
) -> DrawResult<()>
where
    DB::ErrorType: 'static,
{
    let title = format!(
        "Stability maps: approach into contact at u_EHD = {} a (colour: class; dashed: V dt = u₀; dotted: dt = τ; grey line: u₀ = 2εa)",
        sci(speed)
    );
    let root = root.titled(&title, (FONT, 26))?;
    let (w, h) = root.dim_in_pixel();
    let (main, legend) = root.split_vertically(h - 60);
    let panels = main.split_evenly((3, 5));
    let columns: [(Resolution, f64); 5] = [
        (Resolution::Exact, 1.0),
        (Resolution::NewtonRaphson, 1.0),
        (Resolution::Dichotomy, 1.0),
        (Resolution::ExactAdim, 1.0),
        (Resolution::Exact, super::PAPER_KEPS),
    ];
    for (row, &theta) in THETAS.iter().enumerate() {
        for (col, &(res, keps)) in columns.iter().enumerate() {
            let method = Method {
                resolution: res,
                theta,
                keps,
            };
            let mine: Vec<&MapPoint> = pts.iter().copied().filter(|p| p.method == method).collect();
            map_panel(&panels[row * 5 + col], &mine, &method, speed)?;
        }
    }
    // Legend.
    let classes = [
        Class::Accurate,
        Class::Inaccurate,
        Class::Capped,
        Class::Failed,
        Class::Unreachable,
    ];
    let descr = [
        "accurate (error < 1e-3)",
        "inaccurate",
        "capped (sub-step/iteration cap)",
        "failed (no root, NaN, u ≤ 0, energy)",
        "unreachable (overlap > a/2)",
    ];
    let slot = (w as i32 - 40) / classes.len() as i32;
    for (k, (c, d)) in classes.iter().zip(descr).enumerate() {
        let x0 = 20 + k as i32 * slot;
        legend.draw(&Rectangle::new(
            [(x0, 15), (x0 + 30, 45)],
            c.color().filled(),
        ))?;
        legend.draw(&Rectangle::new([(x0, 15), (x0 + 30, 45)], BLACK))?;
        legend.draw(&Text::new(d, (x0 + 40, 18), (FONT, 20)))?;
    }
    Ok(())
}

fn map_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    pts: &[&MapPoint],
    method: &Method,
    speed: f64,
) -> DrawResult<()>
where
    DB::ErrorType: 'static,
{
    let mut xs: Vec<f64> = pts.iter().map(|p| p.x).collect();
    let mut ys: Vec<f64> = pts.iter().map(|p| p.y).collect();
    xs.sort_by(f64::total_cmp);
    xs.dedup();
    ys.sort_by(f64::total_cmp);
    ys.dedup();
    if xs.is_empty() || ys.is_empty() {
        return Ok(());
    }
    let xe = log_edges(&xs);
    let ye = log_edges(&ys);
    let (x0, x1) = (xe[0], xe[xe.len() - 1]);
    let (y0, y1) = (ye[0], ye[ye.len() - 1]);
    let mut chart = ChartBuilder::on(area)
        .caption(method.label(), (FONT, 21))
        .margin(8)
        .x_label_area_size(44)
        .y_label_area_size(62)
        .build_cartesian_2d((x0..x1).log_scale(), (y0..y1).log_scale())?;
    let (xt, yt) = (LogTicks::new(&(x0..x1)), LogTicks::new(&(y0..y1)));
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc("dt/τ(u₀)")
        .y_desc("u₀/a")
        .label_style((FONT, 15))
        .axis_desc_style((FONT, 17))
        .x_labels(4)
        .y_labels(5)
        .x_label_formatter(&|v| xt.label(*v))
        .y_label_formatter(&|v| yt.label(*v))
        .draw()?;
    let ix = |v: f64| xs.iter().position(|&x| x == v);
    let iy = |v: f64| ys.iter().position(|&y| y == v);
    for p in pts {
        if let (Some(i), Some(j)) = (ix(p.x), iy(p.y)) {
            chart.draw_series(std::iter::once(Rectangle::new(
                [(xe[i], ye[j]), (xe[i + 1], ye[j + 1])],
                p.class.color().filled(),
            )))?;
        }
    }
    let model = ContinuousModel::for_method(method);
    let eps2 = model.contact_gap / model.a;
    chart.draw_series(std::iter::once(PathElement::new(
        vec![(x0, eps2), (x1, eps2)],
        RGBColor(90, 90, 90).stroke_width(2),
    )))?;
    chart.draw_series(DashedLineSeries::new(
        vec![(1.0, y0), (1.0, y1)],
        3,
        5,
        BLACK.stroke_width(2),
    ))?;
    // V dt = u0  ⟺  dt/τ(u0) = u0/(V τ(u0)).
    let v = approach_speed(&model, speed * model.a);
    let line: Vec<(f64, f64)> = (0..=200)
        .map(|k| y0 * (y1 / y0).powf(k as f64 / 200.0))
        .filter(|&y| model.undeformed_gap_at_rest(y * model.a) >= -0.5 * model.a)
        .map(|y| {
            let u = y * model.a;
            (u / (v * model.relaxation_time(u)), y)
        })
        .filter(|&(x, _)| x > x0 && x < x1)
        .collect();
    chart.draw_series(DashedLineSeries::new(line, 10, 6, BLACK.stroke_width(2)))?;
    Ok(())
}

/// One line per map and method: the dt/τ range accurate at every gap (the first accurate run
/// of each row, intersected over the rows), and the smallest dt/τ at which the method is capped
/// or fails anywhere.
pub fn summary(points: &[MapPoint]) -> Vec<String> {
    let b = boundaries(points);
    let mut keys: Vec<(f64, Method)> = Vec::new();
    for r in &b {
        if !keys.contains(&(r.speed, r.method)) {
            keys.push((r.speed, r.method));
        }
    }
    keys.iter()
        .map(|&(speed, method)| {
            let rows: Vec<&RowBoundary> = b
                .iter()
                .filter(|r| r.speed == speed && r.method == method)
                .collect();
            let (lo, hi) = rows.iter().fold((0.0f64, f64::INFINITY), |(lo, hi), r| {
                if r.accurate_from.is_nan() {
                    (f64::INFINITY, f64::NAN)
                } else {
                    (lo.max(r.accurate_from), hi.min(r.accurate_to))
                }
            });
            let acc = if lo <= hi {
                format!("[{}, {}]", sci(lo), sci(hi))
            } else {
                "none".into()
            };
            let min_of = |f: &dyn Fn(&RowBoundary) -> f64| {
                rows.iter()
                    .map(|r| f(r))
                    .filter(|x| x.is_finite())
                    .fold(f64::NAN, f64::min)
            };
            format!(
                "u_EHD = {:5}  {:24} accurate at every gap for dt/tau in {:18} capped from {:7} failed from {:7}",
                sci(speed),
                method.label(),
                acc,
                show(min_of(&|r| r.first_capped)),
                show(min_of(&|r| r.first_failed)),
            )
        })
        .collect()
}

fn show(x: f64) -> String {
    if x.is_finite() {
        sci(x)
    } else {
        "-".into()
    }
}
