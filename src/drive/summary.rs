//! `summary.json`: what a flow-curve point found, each number once and with its unit.
//!
//! A point is R ≥ 1 runs of one suspension that differ only in their seed (replicas). Each
//! observable's `mean` and `error` are the replica mean and the standard error from the
//! replicas' scatter, s/√R, floored at the runs' own errors propagated to the mean (when
//! R ≥ 2); or, for one run, its own standard error from the integrated autocorrelation time,
//! which the statistics flag `reliable: false` when the run is shorter than 50 τ_int (the
//! usual case for a short point). `docs/protocol.md` ("Error bars") says what each field
//! means.

use std::collections::BTreeMap;
use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::config::suspension::Suspension;
use crate::drive::protocol::{Estimate, SteadyRheology};
use crate::drive::run::write_json;
use crate::error::Error;
use crate::stats::{combine_means, t_factor_68, MIN_AUTOCORRELATION_TIMES};

/// The `format` of a summary.json.
pub const FORMAT: &str = "rheodem summary";
/// The `version` of the layout this module writes (1: rheodem before replicas, with the
/// results at the top level and copied under `steady_state`).
pub const VERSION: u32 = 2;

/// The fewest replicas whose scatter counts as a reliable error (two give a standard error
/// from one degree of freedom, uncertain by a factor of two either way).
pub const MIN_RELIABLE_REPLICAS: usize = 3;

/// One observable of a point.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PointResult {
    /// The mean: over the replicas' means, or the single run's.
    pub mean: f64,
    /// Its error bar (one standard error): see the module's documentation.
    pub error: f64,
    /// Whether `error` can be trusted: R ≥ [`MIN_RELIABLE_REPLICAS`], or a single run spanning
    /// at least 50 integrated autocorrelation times.
    pub reliable: bool,
    /// R ≥ 2: the half-width of a 68 % confidence interval for the mean, `error` times the
    /// Student t factor of R − 1 degrees of freedom ([`t_factor_68`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ci68: Option<f64>,
    /// R ≥ 2: the standard deviation of the replicas' means (the scatter between seeds).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub replica_sd: Option<f64>,
    /// R ≥ 2: the runs' own errors propagated to the mean, √(Σ semᵣ²)/R.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub within_run_error: Option<f64>,
    /// R ≥ 2: each replica's own estimate, in the order of `runs`.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub replicas: Vec<Estimate>,
    /// R = 1: the run's integrated autocorrelation time \[samples\].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tau_int: Option<f64>,
    /// R = 1: the run's effective number of independent samples, N/τ_int.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub n_eff: Option<f64>,
}

/// One run of a point, as summary.json lists it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunRecord {
    /// Its directory, relative to the point's (`.` for a point of one run).
    pub dir: String,
    /// Its seed.
    pub seed: u64,
    /// What was derived for it: dt and what bound it, time scales, steps, the switch step.
    pub derived: serde_json::Value,
}

/// A finished run of a point, to be summarised.
#[derive(Debug, Clone)]
pub struct RunOutcome {
    /// Its record.
    pub record: RunRecord,
    /// Its steady-state rheology (its `steady.json`).
    pub steady: SteadyRheology,
    /// Its warnings (`run.json`).
    pub warnings: Vec<String>,
}

/// The whole of `summary.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    /// [`FORMAT`].
    pub format: String,
    /// [`VERSION`].
    pub version: u32,
    /// The rheodem that wrote it.
    pub engine: String,
    /// Replicas R.
    pub replicas: usize,
    /// What `error` is, in words.
    pub error_bars: String,
    /// The observables ([`OBSERVABLES`], and `j`).
    pub results: BTreeMap<String, PointResult>,
    /// The unit and meaning of each result and of the other numbers.
    pub units: BTreeMap<String, String>,
    /// The runs.
    pub runs: Vec<RunRecord>,
    /// Every input: the suspension (φ, γ̇*, the first seed, R, …), protocol, law.
    pub inputs: serde_json::Value,
    /// What a reader should know (unreliable errors, the law's events).
    pub warnings: Vec<String>,
    /// Wall time of this invocation \[s\].
    pub wall_seconds: f64,
    /// Time the threads of this invocation's process spent on a CPU \[s\] (a point resumed
    /// from checkpoints counts only its last invocation; absent in older files).
    #[serde(default)]
    pub cpu_seconds: Option<f64>,
    /// The git commit of the rheodem that wrote it ([`crate::COMMIT`]; absent in older
    /// files).
    #[serde(default)]
    pub commit: Option<String>,
}

/// How an observable is read off a run's steady state.
pub type Pick = fn(&SteadyRheology) -> Estimate;

/// The observables of a point: key, how it is read off a run's steady state, unit and meaning.
pub const OBSERVABLES: [(&str, Pick, &str); 11] = [
    (
        "eta_tau",
        |s| s.eta_tau,
        "1: η_τ = τ/(η₀γ̇), shear stress over the solvent's",
    ),
    (
        "eta_p",
        |s| s.eta_p,
        "1: η_p = p/(η₀γ̇), pressure over the solvent's shear stress",
    ),
    ("mu", |s| s.mu, "1: μ = τ/p, macroscopic friction"),
    ("z", |s| s.z, "1: Z = 2 N_c/N, asperity contacts per sphere"),
    (
        "p_star",
        |s| s.p,
        "E: p* = p/E, particle pressure in units of Young's modulus",
    ),
    (
        "tau_star",
        |s| s.tau,
        "E: τ* = τ/E, shear stress in units of Young's modulus",
    ),
    (
        "phi_measured",
        |s| s.phi,
        "1: volume fraction counting the roughness layer",
    ),
    (
        "eta_tau_contact",
        |s| s.eta_tau_contact,
        "1: contact part of η_τ",
    ),
    (
        "eta_tau_lubrication",
        |s| s.eta_tau_lubrication,
        "1: lubrication part of η_τ",
    ),
    (
        "eta_p_contact",
        |s| s.eta_p_contact,
        "1: contact part of η_p",
    ),
    (
        "eta_p_lubrication",
        |s| s.eta_p_lubrication,
        "1: lubrication part of η_p",
    ),
];

/// The observables a point's reliability is judged on (flowcurves.csv's `reliable`).
pub const HEADLINE: [&str; 4] = ["eta_tau", "eta_p", "mu", "z"];

fn result_of(runs: &[&Estimate]) -> PointResult {
    if let [one] = runs {
        return PointResult {
            mean: one.mean,
            error: one.sem,
            reliable: one.reliable,
            ci68: None,
            replica_sd: None,
            within_run_error: None,
            replicas: Vec::new(),
            tau_int: Some(one.tau_int),
            n_eff: Some(one.n_eff),
        };
    }
    let means: Vec<f64> = runs.iter().map(|e| e.mean).collect();
    let sems: Vec<f64> = runs.iter().map(|e| e.sem).collect();
    let r = runs.len();
    let c = combine_means(&means, &sems, r >= MIN_RELIABLE_REPLICAS).expect("R >= 2 finite means");
    PointResult {
        mean: c.mean,
        error: c.sem,
        reliable: c.reliable,
        ci68: Some(t_factor_68(r) * c.sem),
        replica_sd: Some(c.between_sem * (r as f64).sqrt()),
        within_run_error: Some(c.within_sem),
        replicas: runs.iter().map(|e| **e).collect(),
        tau_int: None,
        n_eff: None,
    }
}

/// J = γ̇*/p*, its error propagated from p*'s (δJ/J = δp*/p*).
fn viscous_number(gdot_star: f64, p: &PointResult) -> PointResult {
    let j = gdot_star / p.mean;
    PointResult {
        mean: j,
        error: j * p.error / p.mean.abs(),
        reliable: p.reliable,
        ci68: p.ci68.map(|c| j * c / p.mean.abs()),
        replica_sd: None,
        within_run_error: None,
        replicas: Vec::new(),
        tau_int: None,
        n_eff: None,
    }
}

fn units() -> BTreeMap<String, String> {
    let mut u: BTreeMap<String, String> = OBSERVABLES
        .iter()
        .map(|(k, _, unit)| (k.to_string(), unit.to_string()))
        .collect();
    for (k, v) in [
        ("j", "1: J = γ̇*/p* = η₀γ̇/p, viscous number"),
        (
            "tau_int",
            "samples: timeseries rows, 1/samples_per_strain of strain apart",
        ),
        (
            "n_eff",
            "samples: independent samples in the averaging window, N/τ_int",
        ),
        ("error", "as the mean: one standard error of the mean"),
        (
            "ci68",
            "as the mean: half-width of a 68 % confidence interval",
        ),
        (
            "runs.derived.dt",
            "η₀/E: time in units of η₀/E (sphere radius a = 1, E = 1, η₀ = 1)",
        ),
        ("runs.derived.time_scales", "η₀/E"),
        ("wall_seconds", "s"),
        ("cpu_seconds", "s"),
    ] {
        u.insert(k.into(), v.into());
    }
    u
}

/// The summary of a point's finished runs (in replica order).
pub fn summarize(susp: &Suspension, runs: &[RunOutcome], wall_seconds: f64) -> Summary {
    let r = runs.len();
    let mut results = BTreeMap::new();
    for (key, of, _) in OBSERVABLES {
        let estimates: Vec<Estimate> = runs.iter().map(|o| of(&o.steady)).collect();
        let refs: Vec<&Estimate> = estimates.iter().collect();
        results.insert(key.to_string(), result_of(&refs));
    }
    let j = viscous_number(susp.spec.gdot_star, &results["p_star"]);
    results.insert("j".into(), j);
    let mut warnings = Vec::new();
    if r == 1 {
        let weak: Vec<&str> = HEADLINE
            .iter()
            .copied()
            .filter(|k| !results[*k].reliable)
            .collect();
        if !weak.is_empty() {
            let n_eff: Vec<f64> = weak.iter().filter_map(|k| results[*k].n_eff).collect();
            let lo = n_eff.iter().cloned().fold(f64::INFINITY, f64::min);
            let hi = n_eff.iter().cloned().fold(0.0, f64::max);
            warnings.push(format!(
                "the single-run errors of {} are unreliable: n_eff = {lo:.1}–{hi:.1} independent \
                 samples, fewer than the {MIN_AUTOCORRELATION_TIMES} the autocorrelation estimate \
                 needs, and such short runs typically understate the scatter between seeds \
                 several-fold; run replicas ([suspension] replicas = 3, or run --replicas 3)",
                weak.join(", ")
            ));
        }
    } else if r < MIN_RELIABLE_REPLICAS {
        warnings.push(format!(
            "{r} replicas: a standard error from their scatter is itself uncertain by a factor \
             of two; use at least {MIN_RELIABLE_REPLICAS}"
        ));
    }
    for o in runs {
        for w in &o.warnings {
            warnings.push(match r {
                1 => w.clone(),
                _ => format!("{} (seed {}): {w}", o.record.dir, o.record.seed),
            });
        }
    }
    let error_bars = match r {
        1 => "one run's standard error of the mean, from its integrated autocorrelation time \
              (see `reliable`)"
            .to_string(),
        _ => format!(
            "standard error of the mean of {r} replicas (seeds {}–{}) from their scatter, s/√R, \
             or the runs' own errors propagated to the mean where larger; ci68 = {:.3} × error",
            susp.spec.seed,
            susp.spec.seed + r as u64 - 1,
            t_factor_68(r)
        ),
    };
    Summary {
        format: FORMAT.into(),
        version: VERSION,
        engine: format!("rheodem {}", crate::VERSION),
        replicas: r,
        error_bars,
        results,
        units: units(),
        runs: runs.iter().map(|o| o.record.clone()).collect(),
        inputs: serde_json::json!({
            "suspension": susp.spec,
            "protocol": susp.protocol,
            "dt_factor": susp.dt_factor,
            "samples_per_strain": susp.samples_per_strain,
            "detection_factor": susp.detection_factor,
            "law": {
                "resolution": susp.law.resolution as i32, "theta": susp.law.theta,
                "max_sub_steps": susp.law.max_sub_steps, "max_dist": susp.law.max_dist,
                "tangential": susp.law.tangential, "twist": susp.law.twist, "roll": susp.law.roll,
            },
        }),
        warnings,
        wall_seconds,
        cpu_seconds: crate::bench::process_cpu_seconds(),
        commit: Some(crate::COMMIT.to_string()),
    }
}

impl Summary {
    /// Read a summary.json; one of another format or version is an error that says which.
    pub fn read(path: &Path) -> Result<Self, Error> {
        let bad = |message: String| Error::Csv {
            path: path.display().to_string(),
            message,
        };
        let text = std::fs::read_to_string(path).map_err(|source| Error::Io {
            path: path.display().to_string(),
            source,
        })?;
        let v: serde_json::Value =
            serde_json::from_str(&text).map_err(|e| bad(format!("not JSON: {e}")))?;
        let (format, version) = (v["format"].as_str(), v["version"].as_u64());
        if format != Some(FORMAT) || version != Some(VERSION as u64) {
            return Err(bad(format!(
                "a summary of format {:?} version {}, written by {}; this rheodem {} reads \
                 {FORMAT:?} version {VERSION} (rerun the point, or run --resume on it, to \
                 rewrite it)",
                format.unwrap_or("(none)"),
                version.map_or("(none)".into(), |v| v.to_string()),
                v["engine"].as_str().unwrap_or("an older rheodem"),
                crate::VERSION
            )));
        }
        serde_json::from_value(v).map_err(|e| bad(format!("not a rheodem summary: {e}")))
    }

    /// Write it atomically.
    pub fn write(&self, path: &Path) -> Result<(), Error> {
        write_json(path, &serde_json::to_value(self).expect("json"))
    }

    /// The result `key` (one of [`OBSERVABLES`] or `j`).
    pub fn get(&self, key: &str) -> &PointResult {
        self.results
            .get(key)
            .unwrap_or_else(|| panic!("summary has no result {key:?}"))
    }

    /// The point's input φ.
    pub fn phi(&self) -> f64 {
        self.inputs["suspension"]["phi"]
            .as_f64()
            .unwrap_or(f64::NAN)
    }

    /// The point's input γ̇*.
    pub fn gdot_star(&self) -> f64 {
        self.inputs["suspension"]["gdot_star"]
            .as_f64()
            .unwrap_or(f64::NAN)
    }

    /// Whether the errors of η_τ, η_p, μ and Z are all reliable.
    pub fn reliable(&self) -> bool {
        HEADLINE.iter().all(|k| self.get(k).reliable)
    }
}
