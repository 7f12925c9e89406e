//! Rheology-level parity with YADE within a CI budget: replica means of one small flow-curve point.
//!
//! `reference/rheology_ci/seedK/` holds, for each seed K, the derived scene and initial cloud
//! written by `rheodem prepare` and YADE's own run of the compress-then-shear protocol on them
//! (`yade_scripts/rheology.py`, committed in `seedK/yade/`, made by `ci/regen_rheology_ci.sh`).
//! rheodem runs the same `derived.toml` of every seed; the steady η_τ, η_p, μ and Z of each run
//! of either engine come from the same estimator on the same recorded rows
//! (`samples_from_timeseries` + `steady_rheology`); the test then asks that the replica means of
//! the two engines agree within 3 combined replica standard errors (sample sd / √R per engine).
//! A single run's autocorrelation error understates the scatter between independent clouds, so
//! the replica scatter is the error bar here. Any non-finite value fails.

use std::path::{Path, PathBuf};
use std::time::Instant;

use rheodem::config::scene::Scene;
use rheodem::drive::compare::read_table;
use rheodem::drive::protocol::{samples_from_timeseries, steady_rheology};

#[path = "common/replicas.rs"]
mod replicas;
use replicas::{replica_stats, two_at_a_time};

const QUANTITIES: [&str; 4] = ["eta_tau", "eta_p", "mu", "z"];

/// Steady η_τ, η_p, μ, Z of one run, in the order of `QUANTITIES`.
type Steady = [f64; 4];

fn seeds() -> Vec<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("reference/rheology_ci");
    let mut v: Vec<PathBuf> = std::fs::read_dir(&dir)
        .map(|r| {
            r.flatten()
                .map(|e| e.path())
                .filter(|p| {
                    p.join("derived.toml").exists() && p.join("yade/timeseries.csv").exists()
                })
                .collect()
        })
        .unwrap_or_default();
    v.sort();
    v
}

/// The steady values of one timeseries, with the protocol of `scene`.
fn steady(file: &Path, scene: &Scene) -> Steady {
    let spec = scene.protocol.clone().expect("a protocol scene");
    let table = read_table(file).unwrap_or_else(|e| panic!("{}: {e}", file.display()));
    let s = steady_rheology(
        &samples_from_timeseries(&table).unwrap(),
        &spec,
        scene.spheres.len(),
        1.0,
    )
    .unwrap_or_else(|e| panic!("{}: {e:?}", file.display()));
    eprintln!(
        "{}: {} samples in strain [{}, {}]",
        file.display(),
        s.samples,
        s.window[0],
        s.window[1]
    );
    [s.eta_tau.mean, s.eta_p.mean, s.mu.mean, s.z.mean]
}

/// rheodem's and YADE's steady values for one seed directory.
fn seed_values(dir: &Path) -> (Steady, Steady) {
    let scene = Scene::from_file(&dir.join("derived.toml")).unwrap();
    let out = tempfile::tempdir().unwrap();
    let start = Instant::now();
    rheodem::drive::run::run_scene(&scene, out.path()).unwrap();
    eprintln!(
        "{}: rheodem run in {:.1} s",
        dir.display(),
        start.elapsed().as_secs_f64()
    );
    (
        steady(&out.path().join("timeseries.csv"), &scene),
        steady(&dir.join("yade/timeseries.csv"), &scene),
    )
}

#[test]
fn replica_means_agree_with_yade_within_three_standard_errors() {
    let start = Instant::now();
    let dirs = seeds();
    assert!(
        dirs.len() >= 4,
        "at least 4 seeds with YADE outputs under reference/rheology_ci, found {}",
        dirs.len()
    );
    // The seeds are independent: two at a time (CI has 2 cores), each run on one thread.
    let runs = two_at_a_time(&dirs, |d| seed_values(d));
    let mut failures = Vec::new();
    for (d, (ours, yade)) in dirs.iter().zip(&runs) {
        let name = d.file_name().unwrap().to_string_lossy();
        for (k, q) in QUANTITIES.iter().enumerate() {
            eprintln!("{name} {q}: rheodem {:.6}, yade {:.6}", ours[k], yade[k]);
            if !(ours[k].is_finite() && yade[k].is_finite()) {
                failures.push(format!(
                    "{name} {q}: not finite (rheodem {}, yade {})",
                    ours[k], yade[k]
                ));
            }
        }
    }
    for (k, q) in QUANTITIES.iter().enumerate() {
        let (mr, sr) = replica_stats(&runs.iter().map(|(o, _)| o[k]).collect::<Vec<_>>());
        let (my, sy) = replica_stats(&runs.iter().map(|(_, y)| y[k]).collect::<Vec<_>>());
        let combined = (sr * sr + sy * sy).sqrt();
        let gap = (mr - my).abs();
        eprintln!(
            "{q}: rheodem {mr:.6} ± {sr:.2e}, yade {my:.6} ± {sy:.2e} ({} replicas): gap {gap:.2e} = {:.3} combined SE",
            runs.len(),
            gap / combined
        );
        // Written so that a NaN anywhere (gap or combined) fails.
        if !(gap.is_finite() && combined.is_finite() && gap <= 3.0 * combined) {
            failures.push(format!(
                "{q}: rheodem {mr} ± {sr}, yade {my} ± {sy}: gap {gap} > 3 × {combined} (or not finite)"
            ));
        }
    }
    eprintln!("rheology_ci: {:.1} s", start.elapsed().as_secs_f64());
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// With `sum_order = "yade"` (rheodem sums each body's forces in the order of YADE's
/// interaction container and tests the potential interactions through the images YADE's
/// collider gave them, emulating that collider) the same derived scenes give YADE's run bit for
/// bit: every row of every column but the stresses (whose formula sums its terms in another
/// order) — cell, time, dt, φ, porosity, interaction and contact counts, phase and strain — for
/// the whole protocol, compression, flips and shear, of every seed.
#[test]
fn in_yade_order_every_seed_is_yade_bit_for_bit() {
    use rheodem::config::scene::SumOrder;
    use rheodem::drive::compare::same_bits;
    let dirs = seeds();
    assert!(dirs.len() >= 4);
    let runs = two_at_a_time(&dirs, |d| {
        let mut scene = Scene::from_file(&d.join("derived.toml")).unwrap();
        scene.run.sum_order = SumOrder::Yade {
            verlet_dist: rheodem::engine::collider::DEFAULT_VERLET_DIST,
        };
        let out = tempfile::tempdir().unwrap();
        rheodem::drive::run::run_scene(&scene, out.path()).unwrap();
        read_table(&out.path().join("timeseries.csv")).unwrap()
    });
    let stress = ["nc_", "sc_", "nl_", "sl_", "kin_"];
    for (d, ours) in dirs.iter().zip(&runs) {
        let yade = read_table(&d.join("yade/timeseries.csv")).unwrap();
        let name = d.file_name().unwrap().to_string_lossy();
        assert_eq!(ours.rows.len(), yade.rows.len(), "{name}: rows");
        let mut compared = 0;
        for col in &yade.header {
            if stress.iter().any(|p| col.starts_with(p)) {
                continue;
            }
            let (a, b) = (yade.column(col).unwrap(), ours.column(col).unwrap());
            if let Some(k) = (0..a.len()).find(|&k| !same_bits(a[k], b[k])) {
                panic!(
                    "{name}: {col} not YADE's bits from row {k}: YADE {:e}, rheodem {:e}",
                    a[k], b[k]
                );
            }
            compared += a.len();
        }
        eprintln!("{name}: {compared} values bit for bit");
    }
}
