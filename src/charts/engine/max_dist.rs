//! The lubrication range (`rheodem chart max-dist`): the steady stresses of a small dense
//! sheared suspension against `law.max_dist`, relative to the largest max_dist of the sweep, and
//! what a larger range costs (interactions per sphere, wall time per step).
//!
//! The suspension's protocol is run once to `prepare_strain` of post-compression shear (at its
//! own max_dist, YADE's default 2). From that state each max_dist m continues the same shear with
//! the detection factor 1 + m/2 (for equal spheres an interaction is then created at the gap m·a
//! at which the law ends it: `Law2` erases a pair beyond max_dist·a unless it is still
//! elastically held), with the suspension's dt and YADE's resolution 0, θ = 0.55: interactions
//! beyond the new range end at the next step, new ones within it are created as spheres come
//! within range. Each run settles over `settle` strain and is sampled over `window`; its steady
//! means and SEMs are those of `summary.json`. The wall time per step is the fastest of
//! `timing_repeats` short runs from the prepared state (the main run's own is in the CSV too).
//! The cell must stay wider than twice the reach of the largest pair at the largest max_dist
//! ([`crate::charts::engine::Prepared::check_images`]): 500 spheres up to max_dist = 3.

use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;

use super::work_precision::{method_color, QUANTITIES};
use super::{prepare_suspension, run_shear, steady, EngineMethod, LawChange, Length};
use crate::charts::{num, write_csv, FONT};
use crate::config::suspension::Suspension;
use crate::drive::protocol::{Estimate, SteadyRheology};
use crate::error::Error;
use crate::law::Resolution;

/// The suspension of the full chart (500 spheres, φ = 0.58, γ̇* = 10⁻³, St = 0.07), as committed
/// in `examples/charts/dense_500.toml`; `--quick` uses the 250 spheres of
/// [`crate::charts::engine::work_precision::DEFAULT_SUSPENSION`], up to max_dist = 2.
pub const DEFAULT_SUSPENSION: &str = include_str!("../../../examples/charts/dense_500.toml");

/// Read a suspension file, or the default one of the full (500 spheres) or quick (250) chart.
pub fn suspension(path: Option<&Path>, quick: bool) -> Result<Suspension, Error> {
    match (path, quick) {
        (Some(_), _) | (None, true) => super::work_precision::suspension(path),
        (None, false) => {
            Suspension::from_toml(DEFAULT_SUSPENSION).map_err(|source| Error::Config {
                path: "examples/charts/dense_500.toml".into(),
                source,
            })
        }
    }
}

/// Settings of `rheodem chart max-dist`.
#[derive(Debug, Clone, PartialEq)]
pub struct MaxDistOptions {
    /// The sweep of max_dist \[a\]; the largest is the reference.
    pub max_dists: Vec<f64>,
    /// The method.
    pub method: EngineMethod,
    /// Post-compression strain of the preparation.
    pub prepare_strain: f64,
    /// Strain of each run before sampling.
    pub settle: f64,
    /// Strain sampled.
    pub window: f64,
    /// Samples per unit strain.
    pub samples_per_strain: f64,
    /// Timing runs per max_dist (`timing_steps` each, from the prepared state; the fastest
    /// gives the wall time per step drawn). 0: the main run's own wall time.
    pub timing_repeats: usize,
    /// Steps of each timing run.
    pub timing_steps: u64,
}

impl Default for MaxDistOptions {
    fn default() -> Self {
        Self {
            max_dists: vec![0.1, 0.25, 0.5, 1.0, 1.5, 2.0, 3.0],
            method: EngineMethod::leapfrog(Resolution::Exact, 0.55),
            prepare_strain: 1.0,
            settle: 0.5,
            window: 4.0,
            samples_per_strain: 200.0,
            timing_repeats: 3,
            timing_steps: 500,
        }
    }
}

impl MaxDistOptions {
    /// Three ranges (0.25, 1, 2), a short preparation and window, no timing runs: for tests and
    /// quick looks (with the 250 spheres of [`suspension`]`(None, true)`).
    pub fn quick() -> Self {
        Self {
            max_dists: vec![0.25, 1.0, 2.0],
            prepare_strain: 0.3,
            settle: 0.1,
            window: 0.5,
            timing_repeats: 0,
            ..Self::default()
        }
    }
}

/// One run of the sweep.
#[derive(Debug, Clone)]
pub struct MaxDistPoint {
    /// max_dist \[a\].
    pub max_dist: f64,
    /// Detection factor used.
    pub detection_factor: f64,
    /// Steps run.
    pub steps: u64,
    /// Wall time \[s\].
    pub wall_s: f64,
    /// Fastest wall time per step of the timing runs \[s\] (NaN: none).
    pub timed_wall_per_step: f64,
    /// Mean live interactions per sphere.
    pub interactions_per_particle: f64,
    /// Why it blew up, if it did.
    pub blew_up: Option<(u64, String)>,
    /// Steady means and SEMs.
    pub steady: Option<SteadyRheology>,
}

impl MaxDistPoint {
    /// Wall time per step \[s\]: the fastest timing run's, or the main run's.
    pub fn wall_per_step(&self) -> f64 {
        if self.timed_wall_per_step.is_finite() {
            self.timed_wall_per_step
        } else {
            self.wall_s / self.steps.max(1) as f64
        }
    }

    /// The estimate of a quantity of [`QUANTITIES`] (or `z`, `eta_tau_lubrication`, …).
    pub fn estimate(&self, key: &str) -> Option<Estimate> {
        let s = self.steady.as_ref()?;
        Some(match key {
            "eta_tau" => s.eta_tau,
            "eta_p" => s.eta_p,
            "mu" => s.mu,
            "z" => s.z,
            "eta_tau_lubrication" => s.eta_tau_lubrication,
            "eta_p_lubrication" => s.eta_p_lubrication,
            _ => return None,
        })
    }
}

/// The sweep and what it started from.
pub struct MaxDistResult {
    /// Spheres, φ, γ̇*, dt/t_rot of the runs.
    pub n: usize,
    /// Measured φ of the prepared state.
    pub phi: f64,
    /// γ̇*.
    pub gdot: f64,
    /// dt/t_rot.
    pub dt_over_t_rot: f64,
    /// The runs, max_dist ascending.
    pub points: Vec<MaxDistPoint>,
}

impl MaxDistResult {
    /// The reference: the largest max_dist.
    pub fn reference(&self) -> Option<&MaxDistPoint> {
        self.points.last().filter(|p| p.steady.is_some())
    }

    /// (mean − mean_ref)/|mean_ref| and SEM/|mean_ref| of `key`.
    pub fn relative(&self, p: &MaxDistPoint, key: &str) -> (f64, f64) {
        match (
            p.estimate(key),
            self.reference().and_then(|r| r.estimate(key)),
        ) {
            (Some(a), Some(b)) => ((a.mean - b.mean) / b.mean.abs(), a.sem / b.mean.abs()),
            _ => (f64::NAN, f64::NAN),
        }
    }
}

/// The extra quantities of the CSV (besides [`QUANTITIES`]).
const EXTRA: [&str; 3] = ["z", "eta_tau_lubrication", "eta_p_lubrication"];

/// Prepare once, then run every max_dist in turn.
pub fn run(
    susp: &Suspension,
    opts: &MaxDistOptions,
    progress: &dyn Fn(&str),
) -> Result<MaxDistResult, Error> {
    let prepared = prepare_suspension(susp, opts.prepare_strain)?;
    progress(&format!(
        "prepared: {} steps to post-compression strain {:.3} at dt = {:.3e} ({:.2} t_rot), max_dist = {}",
        prepared.steps,
        prepared.strain,
        prepared.dt,
        prepared.dt / prepared.scales.t_rot,
        susp.law.max_dist
    ));
    let mut ms = opts.max_dists.clone();
    ms.sort_by(f64::total_cmp);
    ms.dedup();
    for &m in &ms {
        prepared.check_images(1.0 + 0.5 * m)?;
    }
    let length = Length::Strain {
        settle: opts.settle,
        window: opts.window,
        samples_per_strain: opts.samples_per_strain,
    };
    let mut points = Vec::new();
    for &m in &ms {
        let change = LawChange {
            max_dist: Some(m),
            ..LawChange::default()
        };
        let o = run_shear(&prepared, &opts.method, prepared.dt, &change, length);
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
        let timed_wall_per_step = (0..opts.timing_repeats)
            .map(|_| {
                let t = run_shear(
                    &prepared,
                    &opts.method,
                    prepared.dt,
                    &change,
                    Length::Steps {
                        steps: opts.timing_steps,
                        sample_every: opts.timing_steps,
                    },
                );
                t.wall_s / t.steps.max(1) as f64
            })
            .fold(f64::NAN, f64::min);
        // Interactions are averaged over the samples, i.e. over the window (after settling).
        let p = MaxDistPoint {
            max_dist: m,
            detection_factor: 1.0 + 0.5 * m,
            steps: o.steps,
            wall_s: o.wall_s,
            timed_wall_per_step,
            interactions_per_particle: o.interactions_per_particle,
            blew_up: o.blew_up,
            steady,
        };
        progress(&format!(
            "max_dist = {m:<5} {:.2} interactions/sphere, {:.3} ms/step, {}",
            p.interactions_per_particle,
            1e3 * p.wall_per_step(),
            match (&p.blew_up, &p.steady) {
                (Some((s, w)), _) => format!("blew up at step {s}: {w}"),
                (None, Some(s)) => format!(
                    "eta_tau = {:.4} ± {:.4}, eta_p = {:.4} ± {:.4}, mu = {:.4} ± {:.4}",
                    s.eta_tau.mean, s.eta_tau.sem, s.eta_p.mean, s.eta_p.sem, s.mu.mean, s.mu.sem
                ),
                (None, None) => "too few samples".into(),
            }
        ));
        points.push(p);
    }
    Ok(MaxDistResult {
        n: prepared.n,
        phi: prepared.phi,
        gdot: prepared.gdot,
        dt_over_t_rot: prepared.dt / prepared.scales.t_rot,
        points,
    })
}

/// Write `max_dist.csv` and `max_dist.png/.svg` into `dir`.
pub fn write(
    res: &MaxDistResult,
    dir: &Path,
    fig: &crate::figure::FigureOptions,
) -> Result<Vec<PathBuf>, Error> {
    let mut header: Vec<String> = [
        "max_dist",
        "detection_factor",
        "steps",
        "wall_s",
        "run_wall_s_per_step",
        "wall_s_per_step",
        "interactions_per_particle",
        "status",
        "samples",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    let keys: Vec<&str> = QUANTITIES
        .iter()
        .map(|(k, _)| *k)
        .chain(EXTRA.iter().copied())
        .collect();
    for k in &keys {
        for suffix in ["", "_sem", "_relative_to_largest", "_relative_sem"] {
            header.push(format!("{k}{suffix}"));
        }
    }
    let rows: Vec<Vec<String>> = res
        .points
        .iter()
        .map(|p| {
            let mut r = vec![
                num(p.max_dist),
                num(p.detection_factor),
                p.steps.to_string(),
                num(p.wall_s),
                num(p.wall_s / p.steps.max(1) as f64),
                num(p.wall_per_step()),
                num(p.interactions_per_particle),
                if p.blew_up.is_some() {
                    "blown_up"
                } else if p.steady.is_some() {
                    "ok"
                } else {
                    "too_few_samples"
                }
                .into(),
                p.steady.as_ref().map_or(0, |s| s.samples).to_string(),
            ];
            for k in &keys {
                let e = p.estimate(k);
                let (rel, rel_sem) = res.relative(p, k);
                r.push(num(e.map_or(f64::NAN, |e| e.mean)));
                r.push(num(e.map_or(f64::NAN, |e| e.sem)));
                r.push(num(rel));
                r.push(num(rel_sem));
            }
            r
        })
        .collect();
    let csv = dir.join("max_dist.csv");
    let h: Vec<&str> = header.iter().map(|s| s.as_str()).collect();
    write_csv(&csv, &h, &rows)?;
    let mut files = vec![csv];
    let prefix = dir.join("max_dist");
    files.extend(crate::figure::render!(
        &prefix,
        (1900, 700),
        fig,
        draw(res)
    )?);
    Ok(files)
}

/// One line per max_dist.
pub fn summary(res: &MaxDistResult) -> Vec<String> {
    res.points
        .iter()
        .map(|p| {
            let parts: Vec<String> = QUANTITIES
                .iter()
                .map(|(k, _)| {
                    let (r, s) = res.relative(p, k);
                    format!("{k} {:+.2}% ± {:.2}%", 100.0 * r, 100.0 * s)
                })
                .collect();
            format!(
                "max_dist = {:<5} {:6.2} interactions/sphere {:7.3} ms/step  relative to max_dist = {}: {}",
                p.max_dist,
                p.interactions_per_particle,
                1e3 * p.wall_per_step(),
                res.reference().map_or(f64::NAN, |r| r.max_dist),
                parts.join(", ")
            )
        })
        .collect()
}

type DrawResult<T> = std::result::Result<T, Box<dyn std::error::Error>>;

/// A label of a logarithmic max_dist axis at 1, 2, 3 and 5 times a power of ten.
fn short_label(v: f64) -> String {
    let e = v.log10().floor();
    let m = v / 10f64.powf(e);
    if [1.0, 2.0, 3.0, 5.0, 10.0]
        .iter()
        .any(|t| (m - t).abs() < 1e-6 * t)
    {
        format!("{}", (v * 1e6).round() / 1e6)
    } else {
        String::new()
    }
}

fn draw<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, res: &MaxDistResult) -> DrawResult<()>
where
    DB::ErrorType: 'static,
{
    let title = format!(
        "Lubrication range: N = {}, φ = {:.3}, γ̇* = {}, dt = {:.2} t_{{rot}}, resolution 0, θ = 0.55",
        res.n,
        res.phi,
        crate::figure::sci_sup(res.gdot),
        res.dt_over_t_rot
    );
    let root = crate::figure::rich_caption(root, &title, 28.0)?;
    let panels = root.split_evenly((1, 3));
    let pts: Vec<&MaxDistPoint> = res.points.iter().collect();
    let ms: Vec<f64> = pts.iter().map(|p| p.max_dist).collect();
    let (ml, mh) = (
        ms.iter().cloned().fold(f64::INFINITY, f64::min),
        ms.iter().cloned().fold(0.0, f64::max),
    );
    let x_range = (ml / 1.3)..(mh * 1.3);
    // (a) relative stresses.
    let mut lo: f64 = 0.0;
    let mut hi: f64 = 0.0;
    for p in &pts {
        for (k, _) in QUANTITIES {
            let (r, s) = res.relative(p, k);
            if r.is_finite() {
                lo = lo.min(r - s);
                hi = hi.max(r + s);
            }
        }
    }
    let span = (hi - lo).max(1e-3);
    let y_range = (lo - 0.08 * span) * 100.0..(hi + 0.08 * span) * 100.0;
    let mut chart = ChartBuilder::on(&panels[0])
        .caption(
            "(a) steady means relative to the largest max_dist",
            (FONT, 22),
        )
        .margin(14)
        .x_label_area_size(56)
        .y_label_area_size(80)
        .build_cartesian_2d(x_range.clone().log_scale(), y_range.clone())?;
    chart
        .configure_mesh()
        .x_desc("max_dist / a")
        .y_desc("(mean − mean_ref) / mean_ref [%]")
        .label_style((FONT, 18))
        .axis_desc_style((FONT, 20))
        .x_label_formatter(&|v| short_label(*v))
        .light_line_style(WHITE)
        .bold_line_style(RGBColor(225, 225, 225))
        .draw()?;
    chart.draw_series(std::iter::once(PathElement::new(
        vec![(x_range.start, 0.0), (x_range.end, 0.0)],
        BLACK.stroke_width(1),
    )))?;
    let nq = QUANTITIES.len() as f64;
    for (k, (key, name)) in QUANTITIES.iter().enumerate() {
        let col = method_color(k);
        // Offset the quantities slightly in x so the bars stay apart.
        let f = 1.0 + 0.04 * (k as f64 - (nq - 1.0) / 2.0);
        let line: Vec<(f64, f64, f64)> = pts
            .iter()
            .map(|p| {
                let (r, s) = res.relative(p, key);
                (p.max_dist * f, 100.0 * r, 100.0 * s)
            })
            .filter(|(_, r, _)| r.is_finite())
            .collect();
        chart
            .draw_series(LineSeries::new(
                line.iter().map(|&(x, y, _)| (x, y)),
                col.stroke_width(2),
            ))?
            .label(format!("{name} (bar: its SEM)"))
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 30, y)], col.stroke_width(3)));
        for &(x, y, s) in &line {
            chart.draw_series(std::iter::once(PathElement::new(
                vec![(x, y - s), (x, y + s)],
                col.stroke_width(2),
            )))?;
            chart.draw_series(std::iter::once(Circle::new((x, y), 6, col.filled())))?;
        }
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperLeft)
        .label_font((FONT, 18))
        .background_style(WHITE.mix(0.85))
        .border_style(RGBColor(180, 180, 180))
        .draw()?;
    // (b) interactions per sphere, (c) wall time per step.
    let cost_panel = |area: &DrawingArea<DB, Shift>,
                      caption: &str,
                      y_desc: &str,
                      y_of: &dyn Fn(&MaxDistPoint) -> f64|
     -> DrawResult<()> {
        let ys: Vec<f64> = pts
            .iter()
            .map(|p| y_of(p))
            .filter(|y| y.is_finite())
            .collect();
        let top = ys.iter().cloned().fold(0.0, f64::max) * 1.15;
        let mut chart = ChartBuilder::on(area)
            .caption(caption, (FONT, 22))
            .margin(14)
            .x_label_area_size(56)
            .y_label_area_size(80)
            .build_cartesian_2d(x_range.clone().log_scale(), 0.0..top.max(1e-12))?;
        chart
            .configure_mesh()
            .x_desc("max_dist / a")
            .y_desc(y_desc)
            .label_style((FONT, 18))
            .axis_desc_style((FONT, 20))
            .x_label_formatter(&|v| short_label(*v))
            .light_line_style(WHITE)
            .bold_line_style(RGBColor(225, 225, 225))
            .draw()?;
        let col = RGBColor(60, 60, 60);
        let line: Vec<(f64, f64)> = pts
            .iter()
            .map(|p| (p.max_dist, y_of(p)))
            .filter(|(_, y)| y.is_finite())
            .collect();
        chart.draw_series(LineSeries::new(line.clone(), col.stroke_width(2)))?;
        chart.draw_series(line.iter().map(|&pt| Circle::new(pt, 6, col.filled())))?;
        Ok(())
    };
    cost_panel(
        &panels[1],
        "(b) interactions per sphere",
        "live interactions / N",
        &|p| p.interactions_per_particle,
    )?;
    cost_panel(
        &panels[2],
        "(c) wall time per step (fastest of the timing runs)",
        "wall time per step [ms]",
        &|p| 1e3 * p.wall_per_step(),
    )?;
    Ok(())
}
