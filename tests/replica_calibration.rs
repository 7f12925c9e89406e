//! The error bars of a point are calibrated: on a cheap scene (50 spheres, φ = 0.55, strain
//! 2.5), ten points of three replicas each are compared with the mean of ten other seeds.
//!
//! * A 1σ interval of a 3-replica point (its `ci68`, combined in quadrature with the
//!   reference mean's own standard error) covers the reference mean in at least 6 of the 10
//!   trials, for each of η_τ, η_p, μ and Z (a 68 % interval covers 6.8 of 10 on average).
//! * Measured in its standard errors, a point's distance from the reference has a mean square
//!   between 1/3 and 3 (≈ 1 for honest errors; the t distribution of R = 3 makes it larger).
//! * The single run's own standard error (from its autocorrelation time) does not pass: as
//!   summary.json warns, it covers far less than 68 % here, which is why points have replicas.

use std::path::Path;

use rheodem::config::suspension::Suspension;
use rheodem::drive::point::run_suspension;
use rheodem::drive::summary::Summary;

const POINT: &str = "[suspension]\nn = 50\nphi = 0.55\ngdot_star = 1.0e-3\nstokes = 7.0e-2\n\
[protocol]\nstrain = 2.5\naverage_strain = 1.5\ncompression_gain = 2.0e-3\n";

const QUANTITIES: [&str; 4] = ["eta_tau", "eta_p", "mu", "z"];

fn point(dir: &Path, seed: u64, replicas: usize) -> Summary {
    let text = POINT.replace(
        "n = 50\n",
        &format!("n = 50\nseed = {seed}\nreplicas = {replicas}\n"),
    );
    let susp = Suspension::from_toml(&text).unwrap();
    let out = dir.join(format!("seed{seed}_r{replicas}"));
    run_suspension(&susp, "calibration", &out, &Default::default())
        .unwrap()
        .summary
        .unwrap()
}

#[test]
fn replica_error_bars_cover_the_scatter_of_other_seeds() {
    let dir = tempfile::tempdir().unwrap();
    // The reference: ten seeds (101-110) as one point of ten replicas.
    let reference = point(dir.path(), 101, 10);
    // Ten trials of three replicas each, seeds 1-30.
    let trials: Vec<Summary> = (0..10).map(|t| point(dir.path(), 1 + 3 * t, 3)).collect();
    for q in QUANTITIES {
        let r = reference.get(q);
        let mut covered = 0;
        let mut single_covered = 0;
        let mut z2 = 0.0;
        for t in &trials {
            let p = t.get(q);
            let d = (p.mean - r.mean).abs();
            let ci68 = p.ci68.expect("three replicas have a ci68");
            covered += (d <= ci68.hypot(r.error)) as usize;
            z2 += (d / p.error.hypot(r.error)).powi(2) / trials.len() as f64;
            for run in &p.replicas {
                single_covered += ((run.mean - r.mean).abs() <= run.sem.hypot(r.error)) as usize;
            }
        }
        eprintln!(
            "{q}: reference {:.4} ± {:.4}; 3-replica ci68 covers {covered}/10, mean z² = {z2:.2}; \
             single-run SEM covers {single_covered}/30",
            r.mean, r.error
        );
        assert!(
            covered >= 6,
            "{q}: 3-replica 1σ intervals cover {covered} of 10"
        );
        assert!((1.0 / 3.0..=3.0).contains(&z2), "{q}: mean square z = {z2}");
        assert!(
            single_covered < 15,
            "{q}: the single-run SEMs covered {single_covered} of 30: the test scene no \
             longer shows their bias"
        );
    }
}
