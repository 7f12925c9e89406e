//! The implicit integrator's flow-curve points against rheodem's own leapfrog (YADE's integrator,
//! ported), with replicas, at the four slow rheology points
//! (`reference/rheology/NAME/suspension.toml`).
//!
//! The reference, `reference/rheology/integrators/runs.csv` (`ci/integrators_rheology.sh`), holds
//! **rheodem's** leapfrog runs of each point for seeds 1..n (steady η_τ, η_p, μ, Z and the number
//! of steps), not YADE's: a YADE run of one point takes 8–15 minutes here, so YADE replicas of all
//! four points were not made. rheodem's leapfrog stands in for YADE soundly because it is held to
//! YADE directly at every level: step for step on small scenes of 2 to 256 spheres
//! (`tests/small_references.rs`: cell and counts bit for bit, stresses to round-off over the first
//! 100 steps and within 10× YADE's own round-off divergence after), through a whole
//! compress-then-shear run (every column within 10⁻⁸, `tests/protocol_reference.rs`); and at
//! rheology level on seed 1 of
//! these same four points, whose steady values agree with YADE's committed runs of them
//! (`tests/rheology_references.rs`; the seed-1 leapfrog rows of `runs.csv` are runs of the same
//! inputs, seed 1 and dt = 0.15 t_rot). Replica means of the leapfrog are held to YADE's replica
//! means at a smaller point (N = 300, γ̇* = 10⁻³, five seeds) by `tests/rheology_ci.rs`.
//!
//! Single runs of two integrators follow different trajectories from the first step, so their
//! steady means differ by the scatter between independent realisations, which a single run's
//! autocorrelation standard error underestimates several-fold. The comparison is therefore
//! between replicas: this test reruns the implicit integrator for the same seeds
//! (dt = 0.15 t_contact) and asks that the replica means agree within 3 combined replica standard
//! errors (sample sd / √n for each integrator). It also checks that the implicit runs take at
//! least 3 times fewer steps. Any NaN (a value, a gap, the step ratio) fails. Slow (about 10
//! minutes on 2 cores): `cargo test --release --test implicit_rheology -- --ignored`.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use rheodem::config::suspension::Suspension;

#[path = "common/replicas.rs"]
mod replicas;
use replicas::{replica_stats, two_at_a_time};

const QUANTITIES: [&str; 4] = ["eta_tau", "eta_p", "mu", "z"];

/// One run: steady values by quantity, and the number of steps.
type PointRun = (BTreeMap<&'static str, f64>, u64);

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("reference/rheology")
}

/// The implicit run of one point and seed: steady values and the number of steps.
fn implicit_point(point: &str, seed: u64) -> PointRun {
    let text = std::fs::read_to_string(root().join(point).join("suspension.toml")).unwrap();
    let text = text
        .lines()
        .map(|l| {
            if l.starts_with("seed = ") {
                format!("seed = {seed}")
            } else if l.starts_with("dt_factor = ") {
                "dt_factor = 0.15\nintegrator = \"implicit\"".to_string()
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
        v.insert(q, json[q].as_f64().unwrap());
    }
    (v, json["derived"]["steps"].as_u64().unwrap())
}

#[test]
#[ignore = "slow: the whole protocol, three seeds, at every rheology reference point"]
fn implicit_flow_curve_points_agree_with_the_leapfrog_replicas() {
    // The CSV has text columns (point, integrator, dt_binding): read it as text.
    let text = std::fs::read_to_string(root().join("integrators/runs.csv")).unwrap();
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
    assert!(leapfrog.len() >= 4, "leapfrog replicas for 4 points");
    let jobs: Vec<(String, u64)> = leapfrog
        .iter()
        .flat_map(|(p, seeds)| seeds.keys().map(move |s| (p.clone(), *s)))
        .collect();
    // Two at a time (the machine has 2 cores), one thread each.
    let results: Vec<((String, u64), PointRun)> =
        two_at_a_time(&jobs, |(p, s)| ((p.clone(), *s), implicit_point(p, *s)));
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
                "{point} {q}: leapfrog {:.4} ± {:.2}, implicit {:.4} ± {:.2}: {gap:.2} combined SE",
                a.0, a.1, b.0, b.1
            );
            // Written so that a NaN anywhere (a value, a mean, an error, the gap) fails.
            if !(a.0.is_finite() && b.0.is_finite() && combined.is_finite() && gap <= 3.0) {
                failures.push(format!("{point} {q}: {gap:.2} combined replica SE"));
            }
        }
        let steps_l = seeds.values().map(|(_, s)| *s as f64).sum::<f64>();
        let steps_i = ours.iter().map(|(_, s)| *s as f64).sum::<f64>();
        let ratio = steps_l / steps_i;
        eprintln!("{point}: {ratio:.2} times fewer steps");
        // NaN-safe: a NaN ratio fails.
        if !(ratio.is_finite() && ratio >= 3.0) {
            failures.push(format!("{point}: only {ratio:.2} times fewer steps"));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
