//! Work-precision diagrams (`rheodem chart work-precision`): the error of each method against
//! the converged reference, over a sweep of time steps, against its cost.
//!
//! ## Canonical motions (a = 1, kn = 1, t_visc = 3π/2; see [`canonical_motions`])
//! * `approach_slow`, `approach_medium`, `approach_fast`: the undeformed gap closes at constant
//!   speed from 0.02a to 0 (at rest: gap εa, half into the asperities), then is held; the speeds
//!   have elasto-hydrodynamic gaps u_EHD = √(3ν_n V/(2kn)) = 10⁻³a, 10⁻²a, 10⁻¹a (the film
//!   drains quasi-statically, the surfaces deflect at 10⁻²a, they deflect long before contact);
//!   the hold lasts at least 5000 t_visc (ten relaxation times at the final gap);
//! * `squeeze`: un = 0.01a (1 − ½ sin 2πt/P) over two periods P = 4 τ(0.01a), out of contact,
//!   smooth: the case the orders of convergence are read from;
//! * `slide`: at rest in asperity contact (un = 0), sliding at V = 10⁻³ a/t_visc for 8 relaxation
//!   times ν_t/kt of the (frictionless) Maxwell element; the error is that of the shear force;
//! * `roll`: the squeeze while the spheres roll on each other at ±Ω = 10⁻³/t_visc; the error is
//!   that of the torque (and of the normal force).
//!
//! ## Error and cost
//! The error is the largest |X − X_ref| over the steps relative to the largest |X_ref| over the
//! motion, for X the quantities the motion observes (the worst of them); the reference is
//! [`super::reference::solve`] with tolerance 10⁻¹², sampled at the finest step. The cost is the
//! wall time of one run (the fastest of 5 timings of as many repetitions as take ≥ 2 ms) when timing
//! is on, and is always also given as the number of steps. Each `N = 2^k` steps over the motion's
//! duration, k over the options' levels; every breakpoint of un(t) falls on a step.

use std::path::{Path, PathBuf};
use std::time::Instant;

use plotters::coord::Shift;
use plotters::prelude::*;

use super::reference::{self, ContinuousModel, Reference};
use super::{
    all_methods, compare, num, paper_pair, run_law, sci, stiff_methods, t_visc, write_csv, Errors,
    GapProgram, Method, Motion, Observed, FONT, THETAS,
};
use crate::error::Error;
use crate::law::{LawEvents, Resolution};

/// Settings of `rheodem chart work-precision`.
#[derive(Debug, Clone, PartialEq)]
pub struct WorkPrecisionOptions {
    /// Smallest and largest k of the sweep N = 2^k steps.
    pub levels: (u32, u32),
    /// The k range over which orders of convergence are fitted.
    pub fit_levels: (u32, u32),
    /// Measure wall time (tests leave it off).
    pub timing: bool,
    /// Tolerance of the reference integration.
    pub tol: f64,
}

impl Default for WorkPrecisionOptions {
    fn default() -> Self {
        Self {
            levels: (3, 16),
            fit_levels: (7, 11),
            timing: true,
            tol: 1e-12,
        }
    }
}

impl WorkPrecisionOptions {
    /// Up to 2^12 steps, untimed: for quick looks and tests.
    pub fn quick() -> Self {
        Self {
            levels: (3, 12),
            timing: false,
            ..Self::default()
        }
    }
}

const NORMAL: Observed = Observed {
    normal: true,
    shear: false,
    torque: false,
};

/// The canonical motions, in the paper's pair.
pub fn canonical_motions() -> Vec<Motion> {
    let p = paper_pair(1.0);
    let model = ContinuousModel::new(&p, Resolution::Exact);
    let tv = t_visc(&p);
    let a = p.a;
    let mut out = Vec::new();
    for (name, what, u_ehd) in [
        ("approach_slow", "slow", 1e-3),
        ("approach_medium", "medium", 1e-2),
        ("approach_fast", "fast", 1e-1),
    ] {
        let v = super::stability::approach_speed(&model, u_ehd * a);
        let ramp = 0.02 * a / v;
        let mut duration = ramp;
        while duration < ramp + 5000.0 * tv {
            duration *= 2.0;
        }
        out.push(Motion {
            name: name.into(),
            title: format!(
                "Approach into contact, {what} (u_EHD = {} a): un from 0.02a to 0, then held",
                sci(u_ehd)
            ),
            duration,
            gap: GapProgram::Ramp {
                from: 0.02 * a,
                to: 0.0,
                ramp,
            },
            slide_speed: 0.0,
            spin: 0.0,
            observed: NORMAL,
        });
    }
    let um = 0.01 * a;
    let period = 4.0 * model.relaxation_time(um);
    let squeeze = GapProgram::Sine {
        mean: um,
        amplitude: -0.5 * um,
        period,
    };
    out.push(Motion {
        name: "squeeze".into(),
        title: "Oscillatory squeeze: un = 0.01a (1 − ½ sin 2πt/P), P = 4τ(0.01a), out of contact"
            .into(),
        duration: 2.0 * period,
        gap: squeeze.clone(),
        slide_speed: 0.0,
        spin: 0.0,
        observed: NORMAL,
    });
    let u_rest = model.equilibrium_gap(0.0);
    let tau_t = model.tangential_viscosity(u_rest) / model.kt;
    out.push(Motion {
        name: "slide".into(),
        title: "Sliding in asperity contact (un = 0, frictionless) from rest: shear force".into(),
        duration: 8.0 * tau_t,
        gap: GapProgram::Ramp {
            from: 0.0,
            to: 0.0,
            ramp: 0.0,
        },
        slide_speed: 1e-3 * a / tv,
        spin: 0.0,
        observed: Observed {
            normal: true,
            shear: true,
            torque: false,
        },
    });
    out.push(Motion {
        name: "roll".into(),
        title: "Rolling (±Ω) during the oscillatory squeeze: torque and normal force".into(),
        duration: 2.0 * period,
        gap: squeeze,
        slide_speed: 0.0,
        spin: 1e-3 / tv,
        observed: Observed {
            normal: true,
            shear: false,
            torque: true,
        },
    });
    out
}

/// Whether a motion reaches asperity contact (then resolution 0 with keps = 5·10⁴ is charted).
fn reaches_contact(m: &Motion) -> bool {
    m.name.starts_with("approach") || m.name == "slide"
}

/// One point of a work-precision diagram.
#[derive(Debug, Clone)]
pub struct WpPoint {
    /// Name of the motion.
    pub motion: String,
    /// The method.
    pub method: Method,
    /// Number of steps.
    pub steps: usize,
    /// Time step.
    pub dt: f64,
    /// dt / t_visc.
    pub dt_over_tvisc: f64,
    /// Wall time of one run \[s\] (NaN untimed).
    pub wall_s: f64,
    /// The errors of each quantity.
    pub errors: Errors,
    /// The worst error among the observed quantities (NaN: the run failed).
    pub error: f64,
    /// The law's warnings.
    pub events: LawEvents,
    /// Why the run stopped, if it did.
    pub failure: Option<String>,
}

fn wall_time(method: &Method, motion: &Motion, steps: usize) -> f64 {
    let mut reps = 1usize;
    loop {
        let t0 = Instant::now();
        for _ in 0..reps {
            std::hint::black_box(run_law(method, motion, steps));
        }
        if t0.elapsed().as_secs_f64() >= 2e-3 || reps >= 1 << 20 {
            break;
        }
        reps *= 4;
    }
    (0..5)
        .map(|_| {
            let t0 = Instant::now();
            for _ in 0..reps {
                std::hint::black_box(run_law(method, motion, steps));
            }
            t0.elapsed().as_secs_f64() / reps as f64
        })
        .fold(f64::INFINITY, f64::min)
}

/// The references of the motions for one model, at the finest level.
fn solve_reference(
    m: &Method,
    motion: &Motion,
    opts: &WorkPrecisionOptions,
) -> Result<Reference, Error> {
    reference::solve(
        &ContinuousModel::for_method(m),
        motion,
        1 << opts.levels.1,
        opts.tol,
    )
    .map_err(|e| {
        Error::Analysis(crate::analysis::AnalysisError::Degenerate(format!(
            "reference of {}: {e}",
            motion.name
        )))
    })
}

/// Sweep every method over every motion.
pub fn run(motions: &[Motion], opts: &WorkPrecisionOptions) -> Result<Vec<WpPoint>, Error> {
    let tv = t_visc(&paper_pair(1.0));
    let mut out = Vec::new();
    for motion in motions {
        let mut groups = vec![(
            all_methods(),
            solve_reference(&all_methods()[0], motion, opts)?,
        )];
        if reaches_contact(motion) {
            let stiff = stiff_methods();
            let r = solve_reference(&stiff[0], motion, opts)?;
            groups.push((stiff, r));
        }
        for (methods, r) in &groups {
            for m in methods {
                for k in opts.levels.0..=opts.levels.1 {
                    let n = 1usize << k;
                    let tr = run_law(m, motion, n);
                    let errors = compare(&tr, r, 1 << (opts.levels.1 - k));
                    let wall_s = if opts.timing {
                        wall_time(m, motion, n)
                    } else {
                        f64::NAN
                    };
                    let dt = motion.duration / n as f64;
                    out.push(WpPoint {
                        motion: motion.name.clone(),
                        method: *m,
                        steps: n,
                        dt,
                        dt_over_tvisc: dt / tv,
                        wall_s,
                        errors,
                        error: errors.worst(&motion.observed),
                        events: tr.events,
                        failure: tr.failure,
                    });
                }
            }
        }
    }
    Ok(out)
}

/// The order of convergence: the least-squares slope of ln(error) against ln(dt) over the
/// points of one motion and method with 2^lo ≤ N ≤ 2^hi (None with fewer than 3 usable points).
pub fn fit_order(points: &[WpPoint], motion: &str, m: &Method, lo: u32, hi: u32) -> Option<f64> {
    let xy: Vec<(f64, f64)> = points
        .iter()
        .filter(|p| p.motion == motion && p.method == *m)
        .filter(|p| p.steps >= 1 << lo && p.steps <= 1 << hi)
        .filter(|p| p.error.is_finite() && p.error > 0.0)
        .map(|p| (p.dt.ln(), p.error.ln()))
        .collect();
    if xy.len() < 3 {
        return None;
    }
    let n = xy.len() as f64;
    let mx = xy.iter().map(|v| v.0).sum::<f64>() / n;
    let my = xy.iter().map(|v| v.1).sum::<f64>() / n;
    let sxy: f64 = xy.iter().map(|v| (v.0 - mx) * (v.1 - my)).sum();
    let sxx: f64 = xy.iter().map(|v| (v.0 - mx) * (v.0 - mx)).sum();
    Some(sxy / sxx)
}

/// One fitted order.
#[derive(Debug, Clone, PartialEq)]
pub struct Order {
    /// Motion.
    pub motion: String,
    /// Method.
    pub method: Method,
    /// Fitted order (NaN when it could not be fitted).
    pub order: f64,
}

/// Orders of every (motion, method) over the options' fit levels.
pub fn orders(points: &[WpPoint], opts: &WorkPrecisionOptions) -> Vec<Order> {
    let mut keys: Vec<(String, Method)> = Vec::new();
    for p in points {
        if !keys
            .iter()
            .any(|(mo, me)| *mo == p.motion && *me == p.method)
        {
            keys.push((p.motion.clone(), p.method));
        }
    }
    keys.into_iter()
        .map(|(motion, method)| {
            let order = fit_order(
                points,
                &motion,
                &method,
                opts.fit_levels.0,
                opts.fit_levels.1,
            )
            .unwrap_or(f64::NAN);
            Order {
                motion,
                method,
                order,
            }
        })
        .collect()
}

/// Write `work_precision.csv`, `orders.csv` and the figures into `dir`.
pub fn write(
    points: &[WpPoint],
    motions: &[Motion],
    opts: &WorkPrecisionOptions,
    dir: &Path,
) -> Result<Vec<PathBuf>, Error> {
    let mut files = Vec::new();
    let csv = dir.join("work_precision.csv");
    let rows: Vec<Vec<String>> = points
        .iter()
        .map(|p| {
            vec![
                p.motion.clone(),
                p.method.id(),
                (p.method.resolution as i32).to_string(),
                num(p.method.theta),
                num(p.method.keps),
                p.steps.to_string(),
                num(p.dt),
                num(p.dt_over_tvisc),
                num(p.wall_s),
                num(p.error),
                num(p.errors.normal),
                num(p.errors.shear),
                num(p.errors.torque),
                p.events.min_sub_step.to_string(),
                p.events.max_substepping.to_string(),
                p.events.max_iter.to_string(),
                format!(
                    "\"{}\"",
                    p.failure.clone().unwrap_or_default().replace('"', "'")
                ),
            ]
        })
        .collect();
    write_csv(
        &csv,
        &[
            "motion",
            "method",
            "resolution",
            "theta",
            "keps",
            "steps",
            "dt",
            "dt_over_tvisc",
            "wall_s",
            "error",
            "error_normal",
            "error_shear",
            "error_torque",
            "min_sub_step",
            "max_substepping",
            "max_iter",
            "failure",
        ],
        &rows,
    )?;
    files.push(csv);
    let ocsv = dir.join("orders.csv");
    let orows: Vec<Vec<String>> = orders(points, opts)
        .iter()
        .map(|o| {
            vec![
                o.motion.clone(),
                o.method.id(),
                num(o.order),
                (1u64 << opts.fit_levels.0).to_string(),
                (1u64 << opts.fit_levels.1).to_string(),
            ]
        })
        .collect();
    write_csv(
        &ocsv,
        &["motion", "method", "order", "steps_from", "steps_to"],
        &orows,
    )?;
    files.push(ocsv);
    let timed = points.iter().any(|p| p.wall_s.is_finite());
    for motion in motions {
        let pts: Vec<&WpPoint> = points
            .iter()
            .filter(|p| p.motion == motion.name && p.method.keps == 1.0)
            .collect();
        if pts.is_empty() {
            continue;
        }
        let prefix = dir.join(format!("work_precision_{}", motion.name));
        files.extend(crate::figure::render!(
            &prefix,
            (1900, 820),
            draw_motion(&pts, &motion.title, timed)
        )?);
    }
    let stiff: Vec<&WpPoint> = points.iter().filter(|p| p.method.keps != 1.0).collect();
    if !stiff.is_empty() {
        let names: Vec<&Motion> = motions.iter().filter(|m| reaches_contact(m)).collect();
        let prefix = dir.join("work_precision_keps5e4");
        files.extend(crate::figure::render!(
            &prefix,
            (1900, 1000),
            draw_stiff(&stiff, &names)
        )?);
    }
    Ok(files)
}

type DrawResult<T> = std::result::Result<T, Box<dyn std::error::Error>>;

fn res_color(r: Resolution) -> RGBColor {
    match r {
        Resolution::Exact => RGBColor(31, 119, 180),
        Resolution::NewtonRaphson => RGBColor(255, 127, 14),
        Resolution::Dichotomy => RGBColor(44, 160, 44),
        Resolution::ExactAdim => RGBColor(214, 39, 40),
    }
}

/// Marker radius: large for resolution 0, shrinking, so that coinciding curves stay visible.
fn marker_size(r: Resolution) -> i32 {
    match r {
        Resolution::Exact => 9,
        Resolution::NewtonRaphson => 7,
        Resolution::Dichotomy => 5,
        Resolution::ExactAdim => 3,
    }
}

fn theta_index(theta: f64) -> usize {
    THETAS.iter().position(|&t| t == theta).unwrap_or(0)
}

/// A marker of θ's shape (circle 0.5, triangle 0.55, square 1) at a point.
fn marker<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    (x, y): (i32, i32),
    theta: f64,
    size: i32,
    style: ShapeStyle,
) -> DrawResult<()>
where
    DB::ErrorType: 'static,
{
    match theta_index(theta) {
        0 => area.draw(&Circle::new((x, y), size, style))?,
        1 => area.draw(&PathElement::new(
            vec![
                (x, y - size),
                (x - size, y + size),
                (x + size, y + size),
                (x, y - size),
            ],
            style,
        ))?,
        _ => area.draw(&Rectangle::new(
            [(x - size, y - size), (x + size, y + size)],
            style,
        ))?,
    }
    Ok(())
}

fn line_style(theta: f64) -> (u32, u32) {
    // (dash, gap) in pixels; solid for θ = 0.5.
    match theta_index(theta) {
        0 => (1000, 0),
        1 => (12, 6),
        _ => (3, 5),
    }
}

/// Errors below this are drawn at it.
const FLOOR: f64 = 1e-16;

/// One panel: error against `x` (cost or dt) per method, with order-1 and order-2 guides.
fn panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    pts: &[&WpPoint],
    (x_of, x_desc): (&dyn Fn(&WpPoint) -> f64, &str),
    caption: &str,
    increasing: bool,
    methods: &[Method],
) -> DrawResult<()>
where
    DB::ErrorType: 'static,
{
    let xs: Vec<f64> = pts.iter().map(|p| x_of(p)).filter(|x| *x > 0.0).collect();
    let errs: Vec<f64> = pts
        .iter()
        .map(|p| p.error)
        .filter(|e| e.is_finite())
        .map(|e| e.max(FLOOR))
        .collect();
    if xs.is_empty() || errs.is_empty() {
        return Ok(());
    }
    let (xl, xh) = xs
        .iter()
        .fold((f64::INFINITY, 0.0f64), |(a, b), &x| (a.min(x), b.max(x)));
    let (el, eh) = errs
        .iter()
        .fold((f64::INFINITY, 0.0f64), |(a, b), &e| (a.min(e), b.max(e)));
    let x_range = xl / 1.6..xh * 1.6;
    let y_top = (eh * 3.0).max(2.0);
    let y_range = el / 3.0..y_top;
    let mut chart = ChartBuilder::on(area)
        .caption(caption, (FONT, 24))
        .margin(14)
        .x_label_area_size(58)
        .y_label_area_size(86)
        .build_cartesian_2d(x_range.clone().log_scale(), y_range.clone().log_scale())?;
    chart
        .configure_mesh()
        .x_desc(x_desc)
        .y_desc("error (relative to the largest reference value)")
        .label_style((FONT, 18))
        .axis_desc_style((FONT, 20))
        .x_label_formatter(&|v| sci(*v))
        .y_label_formatter(&|v| sci(*v))
        .light_line_style(WHITE)
        .bold_line_style(RGBColor(225, 225, 225))
        .draw()?;
    // Slope guides from the corner of the smallest errors.
    let (x_a, y_a) = if increasing { (xl, el) } else { (xh, el) };
    for (order, label) in [(1.0, "order 1"), (2.0, "order 2")] {
        let s: f64 = if increasing { order } else { -order };
        // Extend until the guide leaves the y range or the x range.
        let x_end = if increasing {
            (x_a * (y_range.end / y_a).powf(1.0 / s)).min(xh)
        } else {
            (x_a * (y_range.end / y_a).powf(1.0 / s)).max(xl)
        };
        let line: Vec<(f64, f64)> = (0..=50)
            .map(|k| x_a * (x_end / x_a).powf(k as f64 / 50.0))
            .map(|x| (x, y_a * (x / x_a).powf(s)))
            .collect();
        let end = *line.last().expect("51 points");
        chart.draw_series(DashedLineSeries::new(
            line,
            8,
            6,
            RGBColor(110, 110, 110).stroke_width(2),
        ))?;
        chart.draw_series(std::iter::once(Text::new(
            label,
            end,
            (FONT, 17).into_font().color(&RGBColor(90, 90, 90)),
        )))?;
    }
    for m in methods {
        let mut mine: Vec<&&WpPoint> = pts.iter().filter(|p| p.method == *m).collect();
        mine.sort_by(|a, b| x_of(a).total_cmp(&x_of(b)));
        let col = res_color(m.resolution);
        let line: Vec<(f64, f64)> = mine
            .iter()
            .filter(|p| p.error.is_finite() && x_of(p) > 0.0)
            .map(|p| (x_of(p), p.error.max(FLOOR)))
            .collect();
        let (dash, gap) = line_style(m.theta);
        if gap == 0 {
            chart.draw_series(LineSeries::new(line.clone(), col.stroke_width(2)))?;
        } else {
            chart.draw_series(DashedLineSeries::new(
                line.clone(),
                dash,
                gap,
                col.stroke_width(2),
            ))?;
        }
        let size = marker_size(m.resolution);
        let style = if size >= 7 {
            col.stroke_width(2)
        } else {
            col.filled()
        };
        for &pt in &line {
            match theta_index(m.theta) {
                0 => chart.draw_series(std::iter::once(
                    EmptyElement::at(pt) + Circle::new((0, 0), size, style),
                ))?,
                1 if style.filled => chart.draw_series(std::iter::once(
                    EmptyElement::at(pt)
                        + Polygon::new(vec![(0, -size), (-size, size), (size, size)], style),
                ))?,
                1 => chart.draw_series(std::iter::once(
                    EmptyElement::at(pt)
                        + PathElement::new(
                            vec![(0, -size), (-size, size), (size, size), (0, -size)],
                            style,
                        ),
                ))?,
                _ => chart.draw_series(std::iter::once(
                    EmptyElement::at(pt) + Rectangle::new([(-size, -size), (size, size)], style),
                ))?,
            };
        }
        // Failed runs: a cross on the top edge.
        for p in mine.iter().filter(|p| !p.error.is_finite()) {
            let c = col.stroke_width(3);
            chart.draw_series(std::iter::once(
                EmptyElement::at((x_of(p), y_range.end))
                    + PathElement::new(vec![(-7, 2), (7, 16)], c)
                    + PathElement::new(vec![(-7, 16), (7, 2)], c),
            ))?;
        }
    }
    Ok(())
}

/// The legend of resolutions (colours) and θ (markers and lines).
fn legend<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, stiff: bool) -> DrawResult<()>
where
    DB::ErrorType: 'static,
{
    let mut y = 30;
    let text = |s: &str| (s.to_string(), (FONT, 19));
    if !stiff {
        area.draw(&Text::new("colour: resolution", (10, y), (FONT, 19)))?;
        y += 30;
        for r in 0..4 {
            let res = Resolution::from_index(r).expect("0..4");
            let c = res_color(res);
            area.draw(&Rectangle::new([(14, y), (40, y + 18)], c.filled()))?;
            let (s, f) = text(&format!("res {r}"));
            area.draw(&Text::new(s, (50, y), f))?;
            y += 28;
        }
        y += 12;
    }
    area.draw(&Text::new("marker, line: θ", (10, y), (FONT, 19)))?;
    y += 34;
    for theta in THETAS {
        let (dash, gap) = line_style(theta);
        let st = BLACK.stroke_width(2);
        if gap == 0 {
            area.draw(&PathElement::new(vec![(10, y), (70, y)], st))?;
        } else {
            let mut x = 10;
            while x < 70 {
                area.draw(&PathElement::new(
                    vec![(x, y), ((x + dash as i32).min(70), y)],
                    st,
                ))?;
                x += (dash + gap) as i32;
            }
        }
        marker(area, (40, y), theta, 7, BLACK.stroke_width(2))?;
        let (s, f) = text(&format!("θ = {theta}"));
        area.draw(&Text::new(s, (80, y - 10), f))?;
        y += 34;
    }
    y += 10;
    let notes: &[&str] = if stiff {
        &["× on the top edge:", "the run failed."]
    } else {
        &[
            "Markers shrink from",
            "res 0 to res 3 so that",
            "coinciding curves",
            "stay visible.",
            "",
            "× on the top edge:",
            "the run failed.",
        ]
    };
    for &line in notes {
        area.draw(&Text::new(line, (10, y), (FONT, 16)))?;
        y += 22;
    }
    Ok(())
}

fn draw_motion<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    pts: &[&WpPoint],
    title: &str,
    timed: bool,
) -> DrawResult<()>
where
    DB::ErrorType: 'static,
{
    let root = root.titled(title, (FONT, 26))?;
    let (w, _) = root.dim_in_pixel();
    let (main, side) = root.split_horizontally(w - 210);
    let panels = main.split_evenly((1, 2));
    let methods = all_methods();
    if timed {
        panel(
            &panels[0],
            pts,
            (&|p| p.wall_s, "cost: wall time of one run [s]"),
            "(a) work-precision",
            false,
            &methods,
        )?;
    } else {
        panel(
            &panels[0],
            pts,
            (&|p| p.steps as f64, "cost: number of steps"),
            "(a) work-precision (untimed)",
            false,
            &methods,
        )?;
    }
    panel(
        &panels[1],
        pts,
        (&|p| p.dt_over_tvisc, "dt / t_visc"),
        "(b) convergence",
        true,
        &methods,
    )?;
    legend(&side, false)
}

fn draw_stiff<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    pts: &[&WpPoint],
    motions: &[&Motion],
) -> DrawResult<()>
where
    DB::ErrorType: 'static,
{
    let root = root.titled(
        "Resolution 0 with the paper's keps = 5e4 (its own reference): error against dt",
        (FONT, 26),
    )?;
    let (w, _) = root.dim_in_pixel();
    let (main, side) = root.split_horizontally(w - 210);
    let n = motions.len().max(1);
    let cols = n.div_ceil(2);
    let panels = main.split_evenly((2, cols));
    let methods = stiff_methods();
    for (k, m) in motions.iter().enumerate() {
        let mine: Vec<&WpPoint> = pts.iter().copied().filter(|p| p.motion == m.name).collect();
        panel(
            &panels[k],
            &mine,
            (&|p| p.dt_over_tvisc, "dt / t_visc"),
            &m.name,
            true,
            &methods,
        )?;
    }
    legend(&side, true)
}
