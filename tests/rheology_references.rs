//! Rheology-level parity with YADE at the slow reference points: for every point
//! `reference/rheology/NAME/` that has a `derived.toml` (the derived scene and initial cloud
//! written by `rheodem prepare`), rheodem runs the protocol on that `derived.toml` and its steady
//! η_τ, η_p, μ and Z are compared with those of YADE's own run of the same point, committed in
//! `reference/rheology/NAME/yade/timeseries.csv` (Debian's yade 2023.02a running
//! `yade_scripts/rheology.py` on the same two files, `ci/regen_rheology.sh`). Both timeseries go
//! through the same estimator (`samples_from_timeseries` + `steady_rheology`), and each quantity
//! must agree within 3 combined single-run standard errors (the autocorrelation SEM of each run);
//! a NaN in any mean or error fails. Slow (minutes per point): `cargo test --release -- --ignored`.

use std::path::{Path, PathBuf};

use rheodem::config::scene::Scene;
use rheodem::drive::compare::read_table;
use rheodem::drive::protocol::{samples_from_timeseries, steady_rheology};

fn points() -> Vec<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("reference/rheology");
    let mut v: Vec<PathBuf> = std::fs::read_dir(&dir)
        .map(|r| {
            r.flatten()
                .map(|e| e.path())
                .filter(|p| p.join("derived.toml").exists())
                .collect()
        })
        .unwrap_or_default();
    v.sort();
    v
}

/// Run one point and compare; returns the failures.
fn check_point(p: &Path) -> Vec<String> {
    let mut failures = Vec::new();
    let scene = Scene::from_file(&p.join("derived.toml")).unwrap();
    let spec = scene.protocol.clone().expect("a protocol scene");
    let out = tempfile::tempdir().unwrap();
    rheodem::drive::run::run_scene(&scene, out.path()).unwrap();
    let n = scene.spheres.len();
    let steady = |file: &Path| {
        steady_rheology(
            &samples_from_timeseries(&read_table(file).unwrap()).unwrap(),
            &spec,
            n,
            1.0,
        )
        .unwrap()
    };
    let ours = steady(&out.path().join("timeseries.csv"));
    let yade = steady(&p.join("yade/timeseries.csv"));
    for (name, a, b) in [
        ("eta_tau", ours.eta_tau, yade.eta_tau),
        ("eta_p", ours.eta_p, yade.eta_p),
        ("mu", ours.mu, yade.mu),
        ("z", ours.z, yade.z),
    ] {
        let combined = (a.sem * a.sem + b.sem * b.sem).sqrt();
        let gap = (a.mean - b.mean).abs();
        eprintln!(
            "{}: {name} rheodem {:.5e} ± {:.1e}, yade {:.5e} ± {:.1e}: {:.2} combined SEM",
            p.file_name().unwrap().to_string_lossy(),
            a.mean,
            a.sem,
            b.mean,
            b.sem,
            gap / combined.max(1e-300)
        );
        // Written so that a NaN anywhere (either mean, either error) fails.
        let finite = [a.mean, a.sem, b.mean, b.sem].iter().all(|x| x.is_finite());
        if !(finite && gap <= 3.0 * combined) {
            failures.push(format!(
                "{}: {name} differs by {:.1} combined SEM (rheodem {} ± {}, yade {} ± {})",
                p.display(),
                gap / combined,
                a.mean,
                a.sem,
                b.mean,
                b.sem
            ));
        }
    }
    failures
}

#[test]
#[ignore = "slow: runs the whole protocol at every rheology reference point"]
fn steady_rheology_agrees_with_yade_within_three_standard_errors() {
    let pts = points();
    assert!(
        pts.len() >= 4,
        "at least 4 reference points, found {}",
        pts.len()
    );
    // The points are independent: run them side by side.
    let results: Vec<Vec<String>> = std::thread::scope(|sc| {
        let handles: Vec<_> = pts
            .iter()
            .map(|p| sc.spawn(move || check_point(p)))
            .collect();
        handles
            .into_iter()
            .map(|h| h.join().expect("point thread"))
            .collect()
    });
    let failures: Vec<String> = results.into_iter().flatten().collect();
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
