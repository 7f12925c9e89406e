//! The slow integrator tests' shared part: the leapfrog replicas of a set of points (the four
//! rheology reference points, `reference/rheology/integrators/runs.csv`, or the paper-St points,
//! `reference/rheology_paper_st/runs.csv`), a point run by another integrator, and their
//! comparison in combined replica standard errors (`tests/implicit_rheology.rs`,
//! `tests/coupled_rheology.rs`).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use rheodem::config::suspension::Suspension;

#[path = "replicas.rs"]
mod replicas;
use replicas::{replica_stats, two_at_a_time};

/// The steady quantities compared.
pub const QUANTITIES: [&str; 4] = ["eta_tau", "eta_p", "mu", "z"];

/// One run: steady values by quantity, and the number of steps.
pub type PointRun = (BTreeMap<&'static str, f64>, u64);

/// A set of points with committed leapfrog replicas.
#[derive(Debug, Clone, Copy)]
pub struct PointSet {
    /// The folder of the points' `NAME/suspension.toml`, under `reference/`.
    pub dir: &'static str,
    /// The runs' CSV (one row per integrator and seed), under that folder.
    pub runs: &'static str,
    /// Points the CSV must have.
    pub points: usize,
}

/// The four rheology reference points (N = 400, γ̇* = 10⁻⁴, St = 7·10⁻³).
pub const RHEOLOGY: PointSet = PointSet {
    dir: "rheology",
    runs: "integrators/runs.csv",
    points: 4,
};

/// The points at the paper's St = 7·10⁻⁴ (N = 250, φ = 0.60, γ̇* = 10⁻³, 10⁻⁴, 10⁻⁵, 10⁻⁷).
#[allow(dead_code)] // used by tests/coupled_rheology.rs only, not by implicit_rheology.rs
pub const PAPER_ST: PointSet = PointSet {
    dir: "rheology_paper_st",
    runs: "runs.csv",
    points: 4,
};

fn root(set: PointSet) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("reference")
        .join(set.dir)
}

/// The run of one point and seed with `integrator` (its lines `dt_factor = 0.15` and
/// `integrator = ...` replace the file's dt_factor line): steady values and the number of steps.
pub fn point_run(set: PointSet, point: &str, seed: u64, integrator: &str) -> PointRun {
    let text = std::fs::read_to_string(root(set).join(point).join("suspension.toml")).unwrap();
    let text = text
        .lines()
        .map(|l| {
            if l.starts_with("seed = ") {
                format!("seed = {seed}")
            } else if l.starts_with("dt_factor = ") {
                format!("dt_factor = 0.15\nintegrator = \"{integrator}\"")
            } else {
                l.to_string()
            }
        })
        .collect::<Vec<_>>()
        .join("\n");
    // Fail here, with the parse error, rather than inside the run.
    Suspension::from_toml(&text).unwrap();
    let out = tempfile::tempdir().unwrap();
    let dir = out.path().join("point");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("suspension.toml");
    std::fs::write(&path, &text).unwrap();
    rheodem::drive::point::run_point(&path, &dir, &Default::default()).unwrap();
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    let mut v = BTreeMap::new();
    for q in QUANTITIES {
        v.insert(q, json["results"][q]["mean"].as_f64().unwrap());
    }
    (v, json["runs"][0]["derived"]["steps"].as_u64().unwrap())
}

/// The leapfrog rows of the set's runs CSV, by point and seed.
pub fn leapfrog_replicas(set: PointSet) -> BTreeMap<String, BTreeMap<u64, PointRun>> {
    // The CSV has text columns (point, integrator, dt_binding): read it as text.
    let text = std::fs::read_to_string(root(set).join(set.runs)).unwrap();
    let rows: Vec<Vec<String>> = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(String::from).collect())
        .collect();
    let header: Vec<&str> = text.lines().next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let mut leapfrog: BTreeMap<String, BTreeMap<u64, PointRun>> = BTreeMap::new();
    for r in &rows {
        if r[col("integrator")] != "leapfrog" {
            continue;
        }
        let mut v = BTreeMap::new();
        for q in QUANTITIES {
            v.insert(q, r[col(q)].parse::<f64>().unwrap());
        }
        let steps: u64 = r[col("steps")].parse().unwrap();
        leapfrog
            .entry(r[col("point")].clone())
            .or_default()
            .insert(r[col("seed")].parse().unwrap(), (v, steps));
    }
    assert!(
        leapfrog.len() >= set.points,
        "leapfrog replicas for {} points",
        set.points
    );
    leapfrog
}

/// Rerun every leapfrog replica's point and seed with `integrator` (two at a time, one thread
/// each) and hold the replica means to the leapfrog's: within `max_gap` combined replica
/// standard errors (sample sd / √n for each), with at least `min_ratio` times fewer steps. Any
/// NaN (a value, a gap, the step ratio) fails.
pub fn agrees_with_the_leapfrog(set: PointSet, integrator: &str, max_gap: f64, min_ratio: f64) {
    let leapfrog = leapfrog_replicas(set);
    let jobs: Vec<(String, u64)> = leapfrog
        .iter()
        .flat_map(|(p, seeds)| seeds.keys().map(move |s| (p.clone(), *s)))
        .collect();
    let results: Vec<((String, u64), PointRun)> = two_at_a_time(&jobs, |(p, s)| {
        ((p.clone(), *s), point_run(set, p, *s, integrator))
    });
    let mut failures = Vec::new();
    for (point, seeds) in &leapfrog {
        let ours: Vec<&PointRun> = results
            .iter()
            .filter(|((p, _), _)| p == point)
            .map(|(_, r)| r)
            .collect();
        for q in QUANTITIES {
            let a = replica_stats(&seeds.values().map(|(v, _)| v[q]).collect::<Vec<_>>());
            let b = replica_stats(&ours.iter().map(|(v, _)| v[q]).collect::<Vec<_>>());
            let combined = (a.1 * a.1 + b.1 * b.1).sqrt();
            let gap = (a.0 - b.0).abs() / combined;
            eprintln!(
                "{point} {q}: leapfrog {:.4} ± {:.2}, {integrator} {:.4} ± {:.2}: {gap:.2} combined SE",
                a.0, a.1, b.0, b.1
            );
            // Written so that a NaN anywhere (a value, a mean, an error, the gap) fails.
            if !(a.0.is_finite() && b.0.is_finite() && combined.is_finite() && gap <= max_gap) {
                failures.push(format!("{point} {q}: {gap:.2} combined replica SE"));
            }
        }
        let steps_l = seeds.values().map(|(_, s)| *s as f64).sum::<f64>();
        let steps_i = ours.iter().map(|(_, s)| *s as f64).sum::<f64>();
        let ratio = steps_l / steps_i;
        eprintln!("{point}: {ratio:.2} times fewer steps");
        // NaN-safe: a NaN ratio fails.
        if !(ratio.is_finite() && ratio >= min_ratio) {
            failures.push(format!("{point}: only {ratio:.2} times fewer steps"));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
