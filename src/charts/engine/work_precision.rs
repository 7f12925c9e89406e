//! Many-body work-precision (`rheodem chart work-precision --many-body`): the error of the
//! steady mean stresses against a converged small-dt run, against the wall time per unit strain,
//! with the standard error of the mean as the noise floor.
//!
//! ## What is run
//! A suspension file's protocol is run once, to `prepare_strain` of post-compression shear
//! ([`crate::charts::engine::prepare_suspension`]). From that one state, every method of the list and
//! every dt of the sweep (dt/t_rot, t_rot the roll-lubrication time of the smallest sphere)
//! continue the shear over the same strains: `settle`, then `window` sampled
//! `samples_per_strain` times per unit strain ([`crate::charts::engine::run_shear`]). The steady mean of
//! η_τ = τ/(η₀γ̇), η_p = p/(η₀γ̇) and μ = τ/p over the window and its SEM come from
//! [`crate::stats::autocorrelation_estimate`] (as `summary.json`).
//!
//! The coupled integrator (a method `…_coupled`) is run as it is meant to be, with its adaptive
//! dt, once per value s of `coupled_tolerances`: its two accuracy bounds (strain_per_step and
//! gap_change, [`CoupledSettings`]) at s times their defaults, from dt = 0.15 t_contact. Its
//! point is drawn at its mean dt (time over steps) and its own wall time per unit strain.
//!
//! ## Error and cost
//! The reference is the first method of the list at the smallest dt of the sweep. The error of a
//! run is |mean − mean_ref| of each quantity. Runs that start from the same state and follow the
//! same shear stay correlated for a while, so the error of a small dt can lie below the SEM; once
//! the trajectories have decorrelated (the dynamics are chaotic) the difference of two means is
//! of the order of √2 SEM whatever dt: the SEM of the reference is the noise floor, drawn as a
//! band. The cost is the wall time per unit strain: the method's wall time per step (stepping
//! and sampling; pooled over its runs that did not blow up, [`ManyBodyResult::wall_per_step`])
//! times the run's steps per unit strain 1/(γ̇ dt) — for a run that blew up, what a full run
//! would have cost. Wall times are those of the machine at the time (noisy where it is shared);
//! the CSV also gives each run's own wall time and its steps per unit strain.

use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;

use super::{prepare_suspension, run_shear, steady, EngineMethod, LawChange, Length, Prepared};
use crate::charts::{num, sci, write_csv, LogTicks, FONT};
use crate::config::suspension::Suspension;
use crate::drive::protocol::{Estimate, SteadyRheology};
use crate::engine::coupled::CoupledSettings;
use crate::engine::integrator::Integrator;
use crate::error::Error;
use crate::figure::y_bar;
use crate::law::Resolution;

/// The suspension the chart uses unless told otherwise (250 spheres, φ = 0.58, γ̇* = 10⁻³,
/// St = 0.07), as committed in `examples/charts/dense_small.toml`.
pub const DEFAULT_SUSPENSION: &str = include_str!("../../../examples/charts/dense_small.toml");

/// The quantities compared, with their names in CSV files and figures.
pub const QUANTITIES: [(&str, &str); 3] = [
    ("eta_tau", "shear viscosity"),
    ("eta_p", "pressure viscosity"),
    ("mu", "friction μ = τ/p"),
];

/// Settings of the many-body work-precision chart.
#[derive(Debug, Clone, PartialEq)]
pub struct ManyBodyOptions {
    /// Methods; the first at the smallest dt is the reference.
    pub methods: Vec<EngineMethod>,
    /// The sweep of dt/t_rot (sorted ascending).
    pub dt_over_t_rot: Vec<f64>,
    /// Post-compression strain of the preparation.
    pub prepare_strain: f64,
    /// Strain of each run before sampling.
    pub settle: f64,
    /// Strain sampled.
    pub window: f64,
    /// Samples per unit strain.
    pub samples_per_strain: f64,
    /// The coupled integrator's sweep: each value s runs it with its adaptive dt at s times
    /// its default accuracy bounds (strain_per_step and gap_change), instead of the dt sweep.
    pub coupled_tolerances: Vec<f64>,
}

/// The default methods: resolution 0 with θ = 0.5 (the reference, second order in the gap
/// equation) and YADE's θ = 0.55, with YADE's leapfrog, and θ = 0.55 with the implicit
/// integrator.
pub fn default_methods() -> Vec<EngineMethod> {
    vec![
        EngineMethod::leapfrog(Resolution::Exact, 0.5),
        EngineMethod::leapfrog(Resolution::Exact, 0.55),
        EngineMethod::implicit(Resolution::Exact, 0.55),
    ]
}

impl Default for ManyBodyOptions {
    fn default() -> Self {
        Self {
            methods: default_methods(),
            dt_over_t_rot: vec![
                0.02, 0.05, 0.1, 0.15, 0.2, 0.25, 0.3, 0.5, 1.0, 2.0, 3.0, 5.0, 8.0, 12.0, 20.0,
            ],
            prepare_strain: 1.0,
            settle: 0.25,
            window: 2.5,
            samples_per_strain: 200.0,
            coupled_tolerances: vec![0.25, 0.5, 1.0, 2.0, 4.0, 8.0],
        }
    }
}

impl ManyBodyOptions {
    /// A short preparation, a short window and four time steps, the two largest beyond the
    /// leapfrog's limit: for tests and quick looks (about 15 s on an idle two-core machine).
    pub fn quick() -> Self {
        Self {
            dt_over_t_rot: vec![0.05, 0.15, 0.6, 3.0],
            prepare_strain: 0.3,
            settle: 0.1,
            window: 0.5,
            coupled_tolerances: vec![1.0, 4.0],
            ..Self::default()
        }
    }
}

/// One run of the sweep.
#[derive(Debug, Clone)]
pub struct MbPoint {
    /// The method.
    pub method: EngineMethod,
    /// dt/t_rot (for an adaptive dt, its mean: the run's time over its steps).
    pub x: f64,
    /// The coupled integrator's tolerance scale s (its accuracy bounds × s, dt adaptive);
    /// `None` for a fixed dt.
    pub tolerance: Option<f64>,
    /// Time step (for an adaptive dt, its mean).
    pub dt: f64,
    /// dt/t_contact.
    pub dt_over_t_contact: f64,
    /// Steps run.
    pub steps: u64,
    /// Strain run.
    pub strain: f64,
    /// Wall time \[s\].
    pub wall_s: f64,
    /// Steps per unit strain, 1/(γ̇ dt) (for an adaptive dt, measured: steps over strain).
    pub steps_per_strain: f64,
    /// Why (and at which step) it blew up.
    pub blew_up: Option<(u64, String)>,
    /// Mean live interactions per sphere.
    pub interactions_per_particle: f64,
    /// Backward-Euler fallbacks of the law.
    pub min_sub_steps: u64,
    /// The steady means and SEMs (None if it blew up or had too few samples).
    pub steady: Option<SteadyRheology>,
}

impl MbPoint {
    /// Its time step in words: `dt/t_rot = 0.15`, or `tolerance ×2 (mean dt/t_rot = 3.1)`.
    pub fn step_label(&self) -> String {
        match self.tolerance {
            None => format!("dt/t_rot = {:<5}", self.x),
            Some(s) => format!("tolerance ×{s} (mean dt/t_rot = {:.3})", self.x),
        }
    }

    /// Wall time per unit strain: wall time per step × steps per unit strain.
    pub fn wall_per_strain(&self) -> f64 {
        if self.steps == 0 {
            return f64::NAN;
        }
        self.wall_s / self.steps as f64 * self.steps_per_strain
    }

    /// The estimate of a quantity of [`QUANTITIES`].
    pub fn estimate(&self, key: &str) -> Option<Estimate> {
        let s = self.steady.as_ref()?;
        Some(match key {
            "eta_tau" => s.eta_tau,
            "eta_p" => s.eta_p,
            "mu" => s.mu,
            _ => return None,
        })
    }
}

/// The prepared state and every run.
pub struct ManyBodyResult {
    /// The state the runs continue from.
    pub prepared: Prepared,
    /// The runs, method by method, dt ascending.
    pub points: Vec<MbPoint>,
    /// Wall time of the preparation \[s\].
    pub prepare_wall_s: f64,
}

impl ManyBodyResult {
    /// A method's wall time per step: its total wall time over its total steps, over the runs
    /// that did not blow up (all of its runs if every one did). Pooling the runs of a method
    /// takes out most of the noise of a shared machine; the cost of a step does not depend on dt
    /// beyond the law's rare sub-steps and the neighbour rebuilds.
    pub fn wall_per_step(&self, m: &EngineMethod) -> f64 {
        let mine = |ok: bool| {
            let (w, s) = self
                .points
                .iter()
                .filter(|p| p.method == *m && (!ok || p.blew_up.is_none()))
                .fold((0.0, 0u64), |(w, s), p| (w + p.wall_s, s + p.steps));
            if s > 0 {
                w / s as f64
            } else {
                f64::NAN
            }
        };
        let pooled = mine(true);
        if pooled.is_finite() {
            pooled
        } else {
            mine(false)
        }
    }

    /// The cost drawn: the method's wall time per step × the run's steps per unit strain \[s\];
    /// for an adaptive dt, whose cost per step depends on its tolerance (Newton iterations),
    /// the run's own wall time per unit strain.
    pub fn cost_per_strain(&self, p: &MbPoint) -> f64 {
        if p.tolerance.is_some() {
            return p.wall_per_strain();
        }
        self.wall_per_step(&p.method) * p.steps_per_strain
    }

    /// The reference run: the first method at the smallest dt.
    pub fn reference(&self) -> Option<&MbPoint> {
        self.points.first().filter(|p| p.steady.is_some())
    }

    /// |mean − mean_ref| of `key` (NaN where either has no steady state).
    pub fn error(&self, p: &MbPoint, key: &str) -> f64 {
        match (
            p.estimate(key),
            self.reference().and_then(|r| r.estimate(key)),
        ) {
            (Some(a), Some(b)) => (a.mean - b.mean).abs(),
            _ => f64::NAN,
        }
    }

    /// The standard error of [`Self::error`]: the two SEMs in quadrature, as if the runs were
    /// independent (an upper bound: a run continued from the reference's prepared state is
    /// positively correlated with it); NaN for the reference itself.
    pub fn error_sem(&self, p: &MbPoint, key: &str) -> f64 {
        let r = match self.reference() {
            Some(r) if !std::ptr::eq(r, p) => r,
            _ => return f64::NAN,
        };
        match (p.estimate(key), r.estimate(key)) {
            (Some(a), Some(b)) => a.sem.hypot(b.sem),
            _ => f64::NAN,
        }
    }
}

/// Read a suspension file, or the default one.
pub fn suspension(path: Option<&Path>) -> Result<Suspension, Error> {
    match path {
        Some(p) => Suspension::from_file(p),
        None => Suspension::from_toml(DEFAULT_SUSPENSION).map_err(|source| Error::Config {
            path: "examples/charts/dense_small.toml".into(),
            source,
        }),
    }
}

/// Prepare once, then run every method at every dt, in turn (one run at a time, so that wall
/// times are comparable).
pub fn run(
    susp: &Suspension,
    opts: &ManyBodyOptions,
    progress: &dyn Fn(&str),
) -> Result<ManyBodyResult, Error> {
    let started = std::time::Instant::now();
    let prepared = prepare_suspension(susp, opts.prepare_strain)?;
    let prepare_wall_s = started.elapsed().as_secs_f64();
    prepared.check_images(susp.detection_factor)?;
    progress(&format!(
        "prepared: {} steps to post-compression strain {:.3} at dt = {:.3e} ({:.2} t_rot) in {:.1} s",
        prepared.steps,
        prepared.strain,
        prepared.dt,
        prepared.dt / prepared.scales.t_rot,
        prepare_wall_s
    ));
    let mut xs = opts.dt_over_t_rot.clone();
    xs.sort_by(f64::total_cmp);
    xs.dedup();
    let length = Length::Strain {
        settle: opts.settle,
        window: opts.window,
        samples_per_strain: opts.samples_per_strain,
    };
    let mut points = Vec::new();
    for m in &opts.methods {
        // A fixed dt per run, or the coupled integrator's adaptive dt per tolerance.
        let runs: Vec<(f64, Option<f64>)> = if m.integrator == Integrator::Coupled {
            opts.coupled_tolerances
                .iter()
                .map(|&s| (0.0, Some(s)))
                .collect()
        } else {
            xs.iter().map(|&x| (x, None)).collect()
        };
        for (x, tolerance) in runs {
            let (o, dt, x) = match tolerance {
                None => {
                    let dt = x * prepared.scales.t_rot;
                    let o = run_shear(&prepared, m, dt, &LawChange::default(), length);
                    (o, dt, x)
                }
                Some(s) => {
                    let o = run_adaptive(&prepared, m, s, length);
                    let dt = if o.steps > 0 {
                        o.strain / (prepared.gdot * o.steps as f64)
                    } else {
                        f64::NAN
                    };
                    (o, dt, dt / prepared.scales.t_rot)
                }
            };
            let steady = if o.blew_up.is_none() {
                let window: Vec<_> = o
                    .samples
                    .iter()
                    .filter(|s| s.strain >= opts.settle * (1.0 - 1e-12))
                    .copied()
                    .collect();
                steady(&prepared, &window).ok()
            } else {
                None
            };
            let p = MbPoint {
                method: *m,
                x,
                tolerance,
                dt,
                dt_over_t_contact: dt / prepared.scales.t_contact,
                steps: o.steps,
                strain: o.strain,
                wall_s: o.wall_s,
                steps_per_strain: 1.0 / (prepared.gdot * dt),
                blew_up: o.blew_up,
                interactions_per_particle: o.interactions_per_particle,
                min_sub_steps: o.min_sub_steps,
                steady,
            };
            progress(&format!(
                "{:28} {} {}",
                m.label(),
                p.step_label(),
                match (&p.blew_up, &p.steady) {
                    (Some((s, why)), _) => format!("blew up at step {s}: {why}"),
                    (None, Some(s)) => format!(
                        "eta_tau = {:.4} ± {:.4}, eta_p = {:.4} ± {:.4}, mu = {:.4} ± {:.4} ({:.1} s/strain)",
                        s.eta_tau.mean,
                        s.eta_tau.sem,
                        s.eta_p.mean,
                        s.eta_p.sem,
                        s.mu.mean,
                        s.mu.sem,
                        p.wall_per_strain()
                    ),
                    (None, None) => "too few samples".into(),
                }
            ));
            points.push(p);
        }
    }
    Ok(ManyBodyResult {
        prepared,
        points,
        prepare_wall_s,
    })
}

/// Continue `prep` with the coupled `method` at its adaptive dt, its accuracy bounds
/// (strain_per_step, gap_change) `tolerance` times its defaults, from dt = 0.15 t_contact.
fn run_adaptive(
    prep: &Prepared,
    method: &EngineMethod,
    tolerance: f64,
    length: Length,
) -> super::RunOutcome {
    let dt0 = 0.15 * prep.scales.t_contact;
    let mut sim = super::continued(prep, method, dt0, &LawChange::default());
    let defaults = CoupledSettings::defaults(dt0);
    sim.coupled = CoupledSettings {
        strain_per_step: defaults.strain_per_step * tolerance,
        gap_change: defaults.gap_change * tolerance,
        ..defaults
    };
    sim.coupled_stats = Default::default();
    super::run_continued(prep, sim, length)
}

/// Write `many_body_work_precision.csv` and `many_body_work_precision.png/.svg` into `dir`.
pub fn write(
    res: &ManyBodyResult,
    dir: &Path,
    fig: &crate::figure::FigureOptions,
) -> Result<Vec<PathBuf>, Error> {
    let mut header: Vec<String> = [
        "method",
        "resolution",
        "theta",
        "integrator",
        "dt",
        "dt_over_t_rot",
        "dt_over_t_contact",
        "coupled_tolerance",
        "steps",
        "strain",
        "wall_s",
        "steps_per_strain",
        "wall_s_per_strain",
        "method_wall_s_per_step",
        "cost_s_per_strain",
        "status",
        "blow_up_step",
        "reason",
        "interactions_per_particle",
        "min_sub_steps",
        "samples",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    for (k, _) in QUANTITIES {
        for suffix in ["", "_sem", "_n_eff", "_error", "_error_over_ref_sem"] {
            header.push(format!("{k}{suffix}"));
        }
    }
    let reference = res.reference();
    let rows: Vec<Vec<String>> = res
        .points
        .iter()
        .map(|p| {
            let mut r = vec![
                p.method.id(),
                (p.method.resolution as i32).to_string(),
                num(p.method.theta),
                p.method.integrator.name().into(),
                num(p.dt),
                num(p.x),
                num(p.dt_over_t_contact),
                p.tolerance.map_or(String::new(), num),
                p.steps.to_string(),
                num(p.strain),
                num(p.wall_s),
                num(p.steps_per_strain),
                num(p.wall_per_strain()),
                num(res.wall_per_step(&p.method)),
                num(res.cost_per_strain(p)),
                if p.blew_up.is_some() {
                    "blown_up".into()
                } else if p.steady.is_some() {
                    "ok".into()
                } else {
                    "too_few_samples".into()
                },
                p.blew_up
                    .as_ref()
                    .map_or(String::new(), |(s, _)| s.to_string()),
                format!(
                    "\"{}\"",
                    p.blew_up
                        .as_ref()
                        .map_or(String::new(), |(_, w)| w.replace('"', "'"))
                ),
                num(p.interactions_per_particle),
                p.min_sub_steps.to_string(),
                p.steady.as_ref().map_or(0, |s| s.samples).to_string(),
            ];
            for (k, _) in QUANTITIES {
                let e = p.estimate(k);
                let err = res.error(p, k);
                let ref_sem = reference
                    .and_then(|q| q.estimate(k))
                    .map_or(f64::NAN, |e| e.sem);
                r.push(num(e.map_or(f64::NAN, |e| e.mean)));
                r.push(num(e.map_or(f64::NAN, |e| e.sem)));
                r.push(num(e.map_or(f64::NAN, |e| e.n_eff)));
                r.push(num(err));
                r.push(num(err / ref_sem));
            }
            r
        })
        .collect();
    let csv = dir.join("many_body_work_precision.csv");
    let h: Vec<&str> = header.iter().map(|s| s.as_str()).collect();
    write_csv(&csv, &h, &rows)?;
    let mut files = vec![csv];
    let prefix = dir.join("many_body_work_precision");
    files.extend(crate::figure::render!(
        &prefix,
        (1900, 1150),
        fig,
        draw(res)
    )?);
    Ok(files)
}

/// One line per method and dt: the errors in units of the reference's SEM.
pub fn summary(res: &ManyBodyResult) -> Vec<String> {
    let mut lines = Vec::new();
    if let Some(r) = res.reference() {
        let s = r.steady.as_ref().expect("reference has a steady state");
        lines.push(format!(
            "reference {} at dt/t_rot = {}: eta_tau = {:.4} ± {:.4}, eta_p = {:.4} ± {:.4}, mu = {:.4} ± {:.4}",
            r.method.label(),
            r.x,
            s.eta_tau.mean,
            s.eta_tau.sem,
            s.eta_p.mean,
            s.eta_p.sem,
            s.mu.mean,
            s.mu.sem
        ));
    }
    for p in &res.points {
        let body = if let Some((step, _)) = &p.blew_up {
            format!("blew up at step {step}")
        } else {
            QUANTITIES
                .iter()
                .map(|(k, _)| {
                    let sem = res
                        .reference()
                        .and_then(|r| r.estimate(k))
                        .map_or(f64::NAN, |e| e.sem);
                    let e = res.error(p, k);
                    format!("|d{k}| = {:.2e} ({:.2} SEM)", e, e / sem)
                })
                .collect::<Vec<_>>()
                .join(", ")
        };
        lines.push(format!(
            "{:28} {} {:7.1} s/strain  {body}",
            p.method.label(),
            p.step_label(),
            res.cost_per_strain(p)
        ));
    }
    lines
}

type DrawResult<T> = std::result::Result<T, Box<dyn std::error::Error>>;

/// Colour of the k-th method of a list.
pub(crate) fn method_color(k: usize) -> RGBColor {
    const C: [RGBColor; 6] = [
        RGBColor(31, 119, 180),
        RGBColor(214, 39, 40),
        RGBColor(44, 160, 44),
        RGBColor(148, 103, 189),
        RGBColor(255, 127, 14),
        RGBColor(140, 86, 75),
    ];
    C[k % C.len()]
}

fn draw<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, res: &ManyBodyResult) -> DrawResult<()>
where
    DB::ErrorType: 'static,
{
    let prep = &res.prepared;
    let title = format!(
        "Many-body work-precision: N = {}, φ = {:.3}, γ̇* = {}, St = {}: steady means against the reference run",
        prep.n,
        prep.phi,
        crate::figure::sci_sup(prep.gdot),
        crate::figure::sci_sup(prep.density * prep.gdot),
    );
    let root = crate::figure::rich_caption(root, &title, 28.0)?;
    let (w, _) = root.dim_in_pixel();
    let (main, side) = root.split_horizontally(w - 300);
    let panels = main.split_evenly((2, 3));
    let mut methods: Vec<EngineMethod> = Vec::new();
    for p in &res.points {
        if !methods.contains(&p.method) {
            methods.push(p.method);
        }
    }
    for (k, (key, name)) in QUANTITIES.iter().enumerate() {
        panel(
            &panels[k],
            res,
            &methods,
            key,
            &format!("({}) {name}", (b'a' + k as u8) as char),
            (&|p| res.cost_per_strain(p), "wall time per unit strain [s]"),
        )?;
        panel(
            &panels[3 + k],
            res,
            &methods,
            key,
            &format!("({}) {name}", (b'd' + k as u8) as char),
            (&|p| p.x, "dt / t_rot"),
        )?;
    }
    // Legend.
    let mut y = 30;
    side.draw(&Text::new("method", (10, y), (FONT, 20)))?;
    y += 32;
    for (k, m) in methods.iter().enumerate() {
        let c = method_color(k);
        side.draw(&PathElement::new(
            vec![(10, y + 9), (50, y + 9)],
            c.stroke_width(3),
        ))?;
        side.draw(&Circle::new((30, y + 9), 6, c.filled()))?;
        side.draw(&Text::new(m.label(), (58, y), (FONT, 18)))?;
        y += 30;
    }
    y += 14;
    let reference = res.reference();
    let notes = [
        "bars: ±1 SEM of the",
        "difference (the two SEMs",
        "in quadrature)",
        "",
        "grey band: SEM of the",
        "reference's mean (the",
        "noise floor: below it the",
        "difference is not resolved",
        "by the window)",
        "",
        "◆ on the bottom edge:",
        "the reference (error 0)",
        "",
        "× at the top (one row per",
        "method): the run blew up",
        "",
    ];
    let tolerances: Vec<f64> = res.points.iter().filter_map(|p| p.tolerance).collect();
    let adaptive = match (tolerances.first(), tolerances.last()) {
        (Some(lo), Some(hi)) => vec![
            "coupled: adaptive dt,".to_string(),
            format!("tolerance ×{lo} to ×{hi} of"),
            "its default bounds, each".into(),
            "point at its mean dt".into(),
            String::new(),
        ],
        _ => Vec::new(),
    };
    for line in notes.iter().map(|l| l.to_string()).chain(adaptive) {
        side.draw(&Text::new(line, (10, y), (FONT, 18)))?;
        y += 22;
    }
    if let Some(r) = reference {
        let lines = [
            format!("reference: {}", r.method.label()),
            format!("at {}", r.step_label().trim_end()),
            format!("window: strain {:.2}", window_of(r)),
            format!("after {:.2} of settling", r.strain - window_of(r)),
        ];
        for l in lines {
            side.draw(&Text::new(l, (10, y), (FONT, 18)))?;
            y += 22;
        }
    }
    Ok(())
}

fn window_of(p: &MbPoint) -> f64 {
    p.steady.as_ref().map_or(0.0, |s| s.window[1] - s.window[0])
}

/// One panel; `(x_of, x_desc)`: the x axis, its value of a point and its label.
fn panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    res: &ManyBodyResult,
    methods: &[EngineMethod],
    key: &str,
    caption: &str,
    (x_of, x_desc): (&dyn Fn(&MbPoint) -> f64, &str),
) -> DrawResult<()>
where
    DB::ErrorType: 'static,
{
    let xs: Vec<f64> = res
        .points
        .iter()
        .map(x_of)
        .filter(|x| x.is_finite() && *x > 0.0)
        .collect();
    let sem = res
        .reference()
        .and_then(|r| r.estimate(key))
        .map_or(f64::NAN, |e| e.sem);
    let errs: Vec<f64> = res
        .points
        .iter()
        .map(|p| res.error(p, key))
        .filter(|e| e.is_finite() && *e > 0.0)
        .chain(std::iter::once(sem).filter(|s| s.is_finite() && *s > 0.0))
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
    let x_range = xl / 1.4..xh * 1.4;
    // Room above the data for one row of blow-up crosses per method.
    let rows = methods.len().max(1) as f64;
    let y_range = el / 4.0..eh * 4.0 * 3f64.powf(rows);
    let mut chart = ChartBuilder::on(area)
        .caption(caption, (FONT, 24))
        .margin(14)
        .x_label_area_size(58)
        .y_label_area_size(90)
        .build_cartesian_2d(x_range.clone().log_scale(), y_range.clone().log_scale())?;
    let (xt, yt) = (LogTicks::new(&x_range), LogTicks::new(&y_range));
    chart
        .configure_mesh()
        .x_desc(x_desc)
        .y_desc("|mean − mean_ref|")
        .label_style((FONT, 19))
        .axis_desc_style((FONT, 20))
        .x_label_formatter(&|v| xt.label(*v))
        .y_label_formatter(&|v| yt.label(*v))
        .light_line_style(WHITE)
        .bold_line_style(RGBColor(225, 225, 225))
        .draw()?;
    if sem.is_finite() && sem > 0.0 {
        chart.draw_series(std::iter::once(Rectangle::new(
            [(x_range.start, y_range.start), (x_range.end, sem)],
            RGBColor(200, 200, 200).mix(0.5).filled(),
        )))?;
        chart.draw_series(std::iter::once(PathElement::new(
            vec![(x_range.start, sem), (x_range.end, sem)],
            RGBColor(120, 120, 120).stroke_width(2),
        )))?;
        chart.draw_series(std::iter::once(Text::new(
            format!("SEM = {}", sci(sem)),
            (x_range.start * 1.05, sem),
            (FONT, 16).into_font().color(&RGBColor(80, 80, 80)),
        )))?;
    }
    let reference = res.reference();
    for (k, m) in methods.iter().enumerate() {
        let col = method_color(k);
        let mut mine: Vec<&MbPoint> = res.points.iter().filter(|p| p.method == *m).collect();
        mine.sort_by(|a, b| a.x.total_cmp(&b.x));
        let line: Vec<(f64, f64)> = mine
            .iter()
            .map(|p| (x_of(p), res.error(p, key)))
            .filter(|(x, e)| x.is_finite() && *x > 0.0 && e.is_finite() && *e > 0.0)
            .collect();
        chart.draw_series(LineSeries::new(line.clone(), col.stroke_width(2)))?;
        chart.draw_series(mine.iter().filter_map(|p| {
            let pt = (x_of(p), res.error(p, key));
            let ok = pt.0.is_finite() && pt.0 > 0.0 && pt.1.is_finite() && pt.1 > 0.0;
            ok.then(|| y_bar(pt, res.error_sem(p, key), y_range.start, col))
                .flatten()
        }))?;
        chart.draw_series(
            line.iter()
                .map(|&pt| EmptyElement::at(pt) + Circle::new((0, 0), 6, col.filled())),
        )?;
        for p in &mine {
            let x = x_of(p);
            if !(x.is_finite() && x > 0.0) {
                continue;
            }
            let is_ref = reference.is_some_and(|r| std::ptr::eq(r, *p));
            if is_ref {
                chart.draw_series(std::iter::once(
                    EmptyElement::at((x, y_range.start))
                        + Polygon::new(vec![(0, -20), (-9, -11), (0, -2), (9, -11)], col.filled()),
                ))?;
            } else if p.blew_up.is_some() {
                // One row of crosses per method, so that coinciding blow-ups stay visible.
                let c = col.stroke_width(3);
                let dy = 3 + 18 * k as i32;
                chart.draw_series(std::iter::once(
                    EmptyElement::at((x, y_range.end))
                        + PathElement::new(vec![(-7, dy), (7, dy + 14)], c)
                        + PathElement::new(vec![(-7, dy + 14), (7, dy)], c),
                ))?;
            }
        }
    }
    Ok(())
}
