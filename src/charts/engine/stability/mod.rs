//! Engine stability map (`rheodem chart engine-stability`): for each method, the largest time
//! step at which a small sheared packing survives a fixed number of steps, against φ, γ̇* and St,
//! and which constraint binds there.
//!
//! ## A point (φ, γ̇*, St)
//! The packing ([`crate::charts::engine::prepare_packed`]: FIRE at φ, smallest gap 2εa, seeded) is
//! sheared from rest at γ̇* for `prepare_strain` with dt = `prepare_dt_factor` × the smallest
//! time scale, at the largest St of the grid (the cheapest: the fewest steps per unit strain);
//! for the other St the same state is continued with masses and inertias scaled
//! ([`crate::charts::engine::Prepared::with_density`]), the microstructure of an overdamped suspension
//! being that of its φ and γ̇*. Time scales of the smallest sphere (`src/config/suspension.rs`):
//! t_rot (roll lubrication), t_contact = √(m/kn), t_tangential = m/ν_t(2εr).
//!
//! ## The search
//! A trial continues the state with the method at dt for `steps` steps and is *stable* if it does
//! not blow up (the checks of [`crate::charts::engine`]: law failure, non-finite state, overlap beyond a
//! radius, non-positive gap, runaway velocity or rotation, kinetic energy growing a million-fold).
//! From dt = `start` t_rot (YADE's leapfrog) or `start_implicit` t_contact (the implicit
//! integrator) the step is doubled (or halved) until the outcome changes, within `range` (in
//! units of t_rot, respectively t_contact), then the bracket [largest stable, smallest unstable]
//! is bisected `bisections` times in log dt. Stability is that of `steps` steps: a slower
//! instability, or a rarer configuration in a longer run, can lower it.
//!
//! ## The binding constraint
//! At [`DIAGNOSE_FACTOR`] times the smallest unstable dt found the trial is repeated with the roll
//! and twist lubrication torques off: if it is then stable, roll/twist lubrication binds (t_rot).
//! If not, it is repeated with the tangential lubrication off as well: stable then means
//! tangential lubrication binds (t_tangential, which acts on rotation through the lever arm as
//! well as on translation); unstable still, the normal direction binds (the law's series
//! spring kn and dashpot: contact stiffness, t_contact). What ran away in the first unstable trial
//! (rotation, velocity, an overlap, the law's gap, the coupled integrator's Newton iteration) is
//! given alongside. For the implicit integrator, whose implicit terms are exactly these,
//! switching them off also removes damping and can itself destabilise a run: there "normal"
//! means that removing them did not help.
//!
//! ## The coupled integrator
//! Its dt adapts to accuracy in a run; here it runs at the trial's fixed dt with neither of its
//! accuracy criteria ([`crate::engine::coupled::CoupledSettings::fixed`]), from `start_implicit`
//! t_contact like the implicit integrator: a trial fails when the step blows up by the checks
//! above or when its Newton iteration does not converge (dt cannot be halved).
//!
//! ## Periodic images
//! Interactions are keyed by the pair, so a pair must not reach a second periodic image: the
//! preparation checks that the largest pair's reach is below half the cell's smallest width
//! over the flip range ([`crate::charts::engine::Prepared::check_images`]), which at φ = 0.62 with
//! detection factor 2 takes about 250 spheres.

use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;
use rayon::prelude::*;

use super::work_precision::method_color;
use super::{
    prepare_packed, run_shear, EngineMethod, Integrator, LawChange, Length, PackedSpec, Prepared,
};
use crate::charts::{num, sci, write_csv, LogTicks, FONT};
use crate::config::suspension::Suspension;
use crate::error::Error;
use crate::law::Resolution;

mod figure;

use figure::draw;

/// The binding constraint is looked for this far beyond the smallest unstable dt, so that the
/// run-to-run scatter of a stability limit (a few per cent) is not taken for a constraint.
pub const DIAGNOSE_FACTOR: f64 = 1.5;

/// Settings of `rheodem chart engine-stability`.
#[derive(Debug, Clone, PartialEq)]
pub struct EngineStabilityOptions {
    /// Volume fractions.
    pub phis: Vec<f64>,
    /// γ̇* values.
    pub gdots: Vec<f64>,
    /// Stokes numbers.
    pub stokes: Vec<f64>,
    /// Spheres.
    pub n: usize,
    /// Seed of the packings.
    pub seed: u64,
    /// Methods.
    pub methods: Vec<EngineMethod>,
    /// Steps a trial must survive.
    pub steps: u64,
    /// Shear strain of the preparation.
    pub prepare_strain: f64,
    /// dt of the preparation, as a fraction of the smallest time scale.
    pub prepare_dt_factor: f64,
    /// First trial dt, in units of the time scale the method is limited by in principle
    /// ([`limiting_scale`]: t_rot for the leapfrog, t_contact for the implicit integrator).
    pub start: f64,
    /// The search stays within these dt, in the same units.
    pub range: (f64, f64),
    /// First trial dt/t_contact of the implicit integrator.
    pub start_implicit: f64,
    /// Bisections of the bracket (in log dt).
    pub bisections: u32,
    /// Find the binding constraint at the smallest unstable dt.
    pub diagnose: bool,
}

/// The default methods: resolution 0 with YADE's θ = 0.55, with YADE's leapfrog and with the
/// implicit integrator.
pub fn default_methods() -> Vec<EngineMethod> {
    vec![
        EngineMethod::leapfrog(Resolution::Exact, 0.55),
        EngineMethod::implicit(Resolution::Exact, 0.55),
    ]
}

impl Default for EngineStabilityOptions {
    fn default() -> Self {
        Self {
            phis: vec![0.45, 0.55, 0.62],
            gdots: vec![1e-4, 1e-3, 1e-2],
            stokes: vec![7e-4, 7e-3, 7e-2],
            n: 250,
            seed: 1,
            methods: default_methods(),
            steps: 3000,
            prepare_strain: 0.3,
            prepare_dt_factor: 0.1,
            start: 0.15,
            range: (0.005, 64.0),
            start_implicit: 0.5,
            bisections: 4,
            diagnose: true,
        }
    }
}

impl EngineStabilityOptions {
    /// Two points (φ = 0.55, γ̇* = 10⁻³, St = 7·10⁻³ and 7·10⁻²) per method, 600 steps per
    /// trial, two bisections: for tests and quick looks.
    pub fn quick() -> Self {
        Self {
            phis: vec![0.55],
            gdots: vec![1e-3],
            stokes: vec![7e-3, 7e-2],
            steps: 600,
            prepare_strain: 0.1,
            bisections: 2,
            ..Self::default()
        }
    }
}

/// Which law change a trial ran with.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Variant {
    /// The law as it is.
    Full,
    /// Roll and twist lubrication off.
    NoRollTwist,
    /// Roll, twist and tangential lubrication off.
    NoRollTwistTangential,
}

impl Variant {
    /// Name in CSV files.
    pub fn id(self) -> &'static str {
        match self {
            Variant::Full => "full",
            Variant::NoRollTwist => "no_roll_twist",
            Variant::NoRollTwistTangential => "no_roll_twist_tangential",
        }
    }

    fn change(self) -> LawChange {
        LawChange {
            max_dist: None,
            no_roll_twist: self != Variant::Full,
            no_tangential: self == Variant::NoRollTwistTangential,
        }
    }
}

/// One trial run.
#[derive(Debug, Clone)]
pub struct Trial {
    /// dt/t_rot.
    pub x: f64,
    /// Law change.
    pub variant: Variant,
    /// Whether it survived.
    pub stable: bool,
    /// Steps run.
    pub steps: u64,
    /// Why it blew up.
    pub reason: String,
    /// Fluctuating kinetic energy at the start and the end.
    pub kinetic_energy: (f64, f64),
}

/// The binding constraint, as diagnosed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Binding {
    /// Stable without roll and twist lubrication: t_rot.
    RollTwist,
    /// Stable only without tangential lubrication as well: t_tangential.
    Tangential,
    /// Unstable even then: contact stiffness (t_contact).
    Normal,
    /// Not diagnosed (no unstable dt found, or diagnosis off).
    Unknown,
}

impl Binding {
    /// Name in CSV files and figures.
    pub fn name(self) -> &'static str {
        match self {
            Binding::RollTwist => "roll/twist lubrication (t_rot)",
            Binding::Tangential => "tangential lubrication (t_tangential)",
            Binding::Normal => "normal: contact stiffness (t_contact)",
            Binding::Unknown => "unknown",
        }
    }

    /// Short id in CSV files.
    pub fn id(self) -> &'static str {
        match self {
            Binding::RollTwist => "roll_twist",
            Binding::Tangential => "tangential",
            Binding::Normal => "normal_contact",
            Binding::Unknown => "unknown",
        }
    }
}

/// The result at one (method, φ, γ̇*, St).
#[derive(Debug, Clone)]
pub struct StabilityPoint {
    /// The method.
    pub method: EngineMethod,
    /// Target φ.
    pub phi: f64,
    /// γ̇*.
    pub gdot: f64,
    /// St.
    pub stokes: f64,
    /// The prepared state's measured φ, time scales, density.
    pub prepared: PreparedInfo,
    /// Largest stable dt/t_rot found (None: unstable down to the range's bottom).
    pub lo: Option<f64>,
    /// Smallest unstable dt/t_rot found (None: stable up to the range's top).
    pub hi: Option<f64>,
    /// Every trial, in order.
    pub trials: Vec<Trial>,
    /// The binding constraint.
    pub binding: Binding,
    /// What ran away in the first unstable trial of the full law at `hi`.
    pub runaway: String,
}

/// What the charts need to know of a prepared state.
#[derive(Debug, Clone, Copy)]
pub struct PreparedInfo {
    /// Measured φ.
    pub phi: f64,
    /// Density.
    pub density: f64,
    /// Time scales of the smallest sphere.
    pub scales: crate::config::suspension::TimeScales,
    /// Steps and strain of the preparation.
    pub steps: u64,
    /// Strain of the preparation.
    pub strain: f64,
}

fn point_suspension(phi: f64, gdot: f64, stokes: f64, n: usize, seed: u64) -> Suspension {
    let text = format!(
        "[suspension]\nn = {n}\nphi = {phi:?}\ngdot_star = {gdot:?}\nstokes = {stokes:?}\nseed = {seed}\n"
    );
    Suspension::from_toml(&text).expect("a valid generated suspension")
}

fn trial(prep: &Prepared, m: &EngineMethod, x: f64, v: Variant, steps: u64) -> Trial {
    let o = run_shear(
        prep,
        m,
        x * prep.scales.t_rot,
        &v.change(),
        Length::Steps {
            steps,
            sample_every: steps.div_ceil(10).max(1),
        },
    );
    Trial {
        x,
        variant: v,
        stable: o.blew_up.is_none(),
        steps: o.steps,
        reason: o.blew_up.map(|(_, w)| w).unwrap_or_default(),
        kinetic_energy: o.kinetic_energy,
    }
}

fn runaway_kind(reason: &str) -> String {
    if reason.contains("runaway rotation") {
        "rotation".into()
    } else if reason.contains("runaway velocity") {
        "velocity".into()
    } else if reason.contains("passed through each other") {
        "passed through".into()
    } else if reason.contains("non-finite") {
        "non-finite".into()
    } else if reason.contains("no positive gap root") || reason.contains("gap") {
        "gap (law failure)".into()
    } else if reason.contains("kinetic energy") {
        "kinetic energy".into()
    } else if reason.contains("Newton's iteration did not converge") {
        "Newton (coupled)".into()
    } else if reason.is_empty() {
        String::new()
    } else {
        "other".into()
    }
}

/// The time scale a method is limited by in principle, in units of t_rot: t_rot for YADE's
/// leapfrog (roll lubrication, explicit), t_contact for the implicit integrator (its viscous
/// self-coupling is implicit, the contact spring is not).
pub fn limiting_scale(m: &EngineMethod, scales: &crate::config::suspension::TimeScales) -> f64 {
    match m.integrator {
        Integrator::Leapfrog => 1.0,
        Integrator::Implicit | Integrator::Coupled => scales.t_contact / scales.t_rot,
    }
}

/// Search one point.
pub fn search(
    prep: &Prepared,
    m: &EngineMethod,
    opts: &EngineStabilityOptions,
    (phi, gdot, stokes): (f64, f64, f64),
) -> StabilityPoint {
    let mut trials = Vec::new();
    let mut run = |x: f64, v: Variant| {
        let t = trial(prep, m, x, v, opts.steps);
        let s = t.stable;
        trials.push(t);
        s
    };
    let (mut lo, mut hi) = (None, None);
    let unit = limiting_scale(m, &prep.scales);
    let (start, bottom, top) = match m.integrator {
        Integrator::Leapfrog => (opts.start, opts.range.0, opts.range.1),
        Integrator::Implicit | Integrator::Coupled => {
            (opts.start_implicit, opts.range.0, opts.range.1)
        }
    };
    let (bottom, top) = (bottom * unit, top * unit);
    let mut x = start * unit;
    if run(x, Variant::Full) {
        lo = Some(x);
        loop {
            x *= 2.0;
            if x > top {
                break;
            }
            if run(x, Variant::Full) {
                lo = Some(x);
            } else {
                hi = Some(x);
                break;
            }
        }
    } else {
        hi = Some(x);
        loop {
            x /= 2.0;
            if x < bottom {
                break;
            }
            if run(x, Variant::Full) {
                lo = Some(x);
                break;
            }
            hi = Some(x);
        }
    }
    if let (Some(mut l), Some(mut h)) = (lo, hi) {
        for _ in 0..opts.bisections {
            let mid = (l * h).sqrt();
            if run(mid, Variant::Full) {
                l = mid;
            } else {
                h = mid;
            }
        }
        lo = Some(l);
        hi = Some(h);
    }
    let mut binding = Binding::Unknown;
    if let (Some(h), true) = (hi, opts.diagnose) {
        let x = DIAGNOSE_FACTOR * h;
        binding = if run(x, Variant::NoRollTwist) {
            Binding::RollTwist
        } else if run(x, Variant::NoRollTwistTangential) {
            Binding::Tangential
        } else {
            Binding::Normal
        };
    }
    let runaway = hi
        .and_then(|h| {
            trials
                .iter()
                .find(|t| t.x == h && t.variant == Variant::Full && !t.stable)
        })
        .map_or(String::new(), |t| runaway_kind(&t.reason));
    StabilityPoint {
        method: *m,
        phi,
        gdot,
        stokes,
        prepared: PreparedInfo {
            phi: prep.phi,
            density: prep.density,
            scales: prep.scales,
            steps: prep.steps,
            strain: prep.strain,
        },
        lo,
        hi,
        trials,
        binding,
        runaway,
    }
}

/// Prepare every (φ, γ̇*) and search every (method, St), in parallel over the points.
pub fn run(
    opts: &EngineStabilityOptions,
    progress: &(dyn Fn(&str) + Sync),
) -> Result<Vec<StabilityPoint>, Error> {
    let st_max = opts.stokes.iter().cloned().fold(f64::NAN, f64::max);
    let mut pairs = Vec::new();
    for &phi in &opts.phis {
        for &g in &opts.gdots {
            pairs.push((phi, g));
        }
    }
    let preps: Vec<((f64, f64), Prepared)> = pairs
        .par_iter()
        .map(|&(phi, g)| {
            let spec = PackedSpec {
                n: opts.n,
                phi,
                seed: opts.seed,
                suspension: point_suspension(phi, g, st_max, opts.n, opts.seed),
                strain: opts.prepare_strain,
                dt_factor: opts.prepare_dt_factor,
            };
            let p = prepare_packed(&spec)?;
            p.check_images(spec.suspension.detection_factor)?;
            progress(&format!(
                "prepared phi = {phi}, gdot* = {g:e}: {} steps to strain {:.3} at St = {st_max:e}",
                p.steps, p.strain
            ));
            Ok(((phi, g), p))
        })
        .collect::<Result<_, Error>>()?;
    let mut jobs = Vec::new();
    for m in &opts.methods {
        for ((phi, g), p) in &preps {
            for &st in &opts.stokes {
                jobs.push((*m, *phi, *g, st, p));
            }
        }
    }
    let mut points: Vec<StabilityPoint> = jobs
        .par_iter()
        .map(|&(m, phi, g, st, p)| {
            let prep = p.with_density(st / g);
            let r = search(&prep, &m, opts, (phi, g, st));
            progress(&format!(
                "{:28} phi = {phi}, gdot* = {g:e}, St = {st:e}: largest stable dt/t_rot {} (unstable {}), binding: {}",
                m.label(),
                show(r.lo),
                show(r.hi),
                r.binding.name()
            ));
            r
        })
        .collect();
    points.sort_by(|a, b| {
        let key = |p: &StabilityPoint| {
            (
                opts.methods
                    .iter()
                    .position(|m| *m == p.method)
                    .unwrap_or(0),
                p.phi,
                p.gdot,
                p.stokes,
            )
        };
        let (ka, kb) = (key(a), key(b));
        ka.0.cmp(&kb.0)
            .then(ka.1.total_cmp(&kb.1))
            .then(ka.2.total_cmp(&kb.2))
            .then(ka.3.total_cmp(&kb.3))
    });
    Ok(points)
}

fn show(x: Option<f64>) -> String {
    x.map_or("-".into(), |v| format!("{v:.3}"))
}

fn opt(x: Option<f64>) -> String {
    x.map_or(String::new(), num)
}

/// Write `engine_stability.csv`, `engine_stability_trials.csv` and
/// `engine_stability.png/.svg` into `dir`.
pub fn write(
    points: &[StabilityPoint],
    opts: &EngineStabilityOptions,
    dir: &Path,
    fig: &crate::figure::FigureOptions,
) -> Result<Vec<PathBuf>, Error> {
    let csv = dir.join("engine_stability.csv");
    let rows: Vec<Vec<String>> = points
        .iter()
        .map(|p| {
            let s = &p.prepared.scales;
            let per = |x: Option<f64>, t: f64| opt(x.map(|v| v * s.t_rot / t));
            vec![
                p.method.id(),
                num(p.phi),
                num(p.prepared.phi),
                num(p.gdot),
                num(p.stokes),
                num(p.prepared.density),
                num(s.t_rot),
                num(s.t_contact),
                num(s.t_tangential),
                s.binding().1.into(),
                opt(p.lo),
                opt(p.hi),
                per(p.lo, s.t_contact),
                per(p.hi, s.t_contact),
                per(p.lo, s.t_tangential),
                match (p.lo, p.hi) {
                    (Some(_), Some(_)) => "bracketed",
                    (Some(_), None) => "stable_to_range_top",
                    (None, Some(_)) => "unstable_to_range_bottom",
                    (None, None) => "none",
                }
                .into(),
                p.binding.id().into(),
                p.runaway.clone(),
                p.trials.len().to_string(),
                opts.steps.to_string(),
            ]
        })
        .collect();
    write_csv(
        &csv,
        &[
            "method",
            "phi",
            "phi_measured",
            "gdot_star",
            "stokes",
            "density",
            "t_rot",
            "t_contact",
            "t_tangential",
            "smallest_time_scale",
            "largest_stable_dt_over_t_rot",
            "smallest_unstable_dt_over_t_rot",
            "largest_stable_dt_over_t_contact",
            "smallest_unstable_dt_over_t_contact",
            "largest_stable_dt_over_t_tangential",
            "bracket",
            "binding",
            "runaway",
            "trials",
            "steps_per_trial",
        ],
        &rows,
    )?;
    let tcsv = dir.join("engine_stability_trials.csv");
    let mut trows = Vec::new();
    for p in points {
        for t in &p.trials {
            trows.push(vec![
                p.method.id(),
                num(p.phi),
                num(p.gdot),
                num(p.stokes),
                num(t.x),
                num(t.x * p.prepared.scales.t_rot / p.prepared.scales.t_contact),
                t.variant.id().into(),
                if t.stable { "stable" } else { "blown_up" }.into(),
                t.steps.to_string(),
                num(t.kinetic_energy.0),
                num(t.kinetic_energy.1),
                format!("\"{}\"", t.reason.replace('"', "'")),
            ]);
        }
    }
    write_csv(
        &tcsv,
        &[
            "method",
            "phi",
            "gdot_star",
            "stokes",
            "dt_over_t_rot",
            "dt_over_t_contact",
            "variant",
            "outcome",
            "steps",
            "kinetic_energy_start",
            "kinetic_energy_end",
            "reason",
        ],
        &trows,
    )?;
    let mut files = vec![csv, tcsv];
    let prefix = dir.join("engine_stability");
    let mut methods: Vec<EngineMethod> = Vec::new();
    for p in points {
        if !methods.contains(&p.method) {
            methods.push(p.method);
        }
    }
    let mut stokes: Vec<f64> = points.iter().map(|p| p.stokes).collect();
    stokes.sort_by(f64::total_cmp);
    stokes.dedup();
    let size = (
        (560 * stokes.len() as u32 + 330).max(1200),
        480 * methods.len() as u32 + 120,
    );
    files.extend(crate::figure::render!(
        &prefix,
        size,
        fig,
        draw(points, &methods, &stokes, opts)
    )?);
    Ok(files)
}

/// One line per point.
pub fn summary(points: &[StabilityPoint]) -> Vec<String> {
    points
        .iter()
        .map(|p| {
            let s = &p.prepared.scales;
            format!(
                "{:28} phi = {:<4} gdot* = {:<6} St = {:<6} stable dt/t_rot <= {} (blew up at {}; dt/t_contact {}), binding: {}{}",
                p.method.label(),
                p.phi,
                sci(p.gdot),
                sci(p.stokes),
                show(p.lo),
                show(p.hi),
                show(p.lo.map(|v| v * s.t_rot / s.t_contact)),
                p.binding.name(),
                if p.runaway.is_empty() {
                    String::new()
                } else {
                    format!(", runaway {}", p.runaway)
                }
            )
        })
        .collect()
}

type DrawResult<T> = std::result::Result<T, Box<dyn std::error::Error>>;
