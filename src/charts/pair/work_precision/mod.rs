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
    all_methods, compare, paper_pair, run_law, stiff_methods, t_visc, Errors, GapProgram, Method,
    Motion, Observed, THETAS,
};
use crate::charts::{num, sci, write_csv, LogTicks, FONT};
use crate::error::Error;
use crate::law::{LawEvents, Resolution};

mod figure;

use figure::{draw_motion, draw_stiff};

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
    fig: &crate::figure::FigureOptions,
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
            fig,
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
            fig,
            draw_stiff(&stiff, &names)
        )?);
    }
    Ok(files)
}

type DrawResult<T> = std::result::Result<T, Box<dyn std::error::Error>>;
