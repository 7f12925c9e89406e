//! Validation of the fits on synthetic flow curves of known truth and noise (issue: analysis).
//!
//! * The critical-scaling fit, Eq. (5), recovers the paper's φc, y/zν, 1/zν, ω/z (and the derived
//!   y, α) within three jackknife standard errors, with χ²/DOF ≈ 1.
//! * Over repeated noise draws the jackknife errors match the scatter of the fitted values.
//! * The same for the SGR fit, Eqs. (6)–(9), with the paper's coarse-range parameters.
//! * rheodem's optimum agrees with scipy.optimize.least_squares ('trf') to 1e-6 relative on the
//!   committed examples (ci/scipy_crosscheck.py → ci/scipy_reference.json).
//! * The committed examples fit to the parameters they were generated from.

#![allow(clippy::needless_range_loop)]

use std::path::{Path, PathBuf};

use rheodem::analysis::flowcurves::{FlowCurves, Selection};
use rheodem::analysis::scaling::{self, ScalingOptions, REPORTED};
use rheodem::analysis::sgr::{self, SgrOptions, SgrParams, FITTED};
use rheodem::analysis::synthetic::*;

fn manifest(p: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(p)
}

const FINE_NOISE: Noise = Noise {
    rel_tau: 0.02,
    rel_p: 0.01,
    seed: 0,
};
const COARSE_NOISE: Noise = Noise {
    rel_tau: 0.02,
    rel_p: 0.02,
    seed: 0,
};

fn scaling_opts() -> ScalingOptions {
    ScalingOptions {
        selection: Selection {
            gdot_max: Some(3.2e-6),
            ..Default::default()
        },
        ..Default::default()
    }
}

fn truth_reported() -> [f64; 6] {
    let p = paper_scaling_params();
    [
        p.phi_c,
        p.y_over_znu,
        p.one_over_znu,
        p.omega_over_z,
        p.y(),
        p.alpha(),
    ]
}

#[test]
fn scaling_fit_recovers_the_papers_exponents_within_their_errors() {
    let c = scaling_curves(
        &paper_scaling_params(),
        &fine_phis(),
        &paper_rates(),
        &Noise {
            seed: 11,
            ..FINE_NOISE
        },
    );
    let f = scaling::fit(&c, &scaling_opts()).unwrap();
    assert_eq!(f.n_points, 96);
    assert_eq!(f.dof, 2 * 96 - 22);
    let truth = truth_reported();
    for k in 0..6 {
        let z = (f.values[k] - truth[k]) / f.errors[k];
        eprintln!(
            "scaling {:<13} fit {:.5} ± {:.5}  truth {:.5}  ({z:+.2}σ)",
            REPORTED[k], f.values[k], f.errors[k], truth[k]
        );
        assert!(z.abs() < 3.0, "{}: {z}σ", REPORTED[k]);
    }
    // χ²/DOF of a correct model with correct SEMs: 1 ± √(2/DOF)
    let band = 3.0 * (2.0 / f.dof as f64).sqrt();
    assert!((f.values[6] - 1.0).abs() < band, "chi2/dof {}", f.values[6]);
}

fn mean_std(v: &[f64]) -> (f64, f64) {
    let n = v.len() as f64;
    let m = v.iter().sum::<f64>() / n;
    (
        m,
        (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (n - 1.0)).sqrt(),
    )
}

#[test]
fn scaling_jackknife_errors_match_the_scatter_over_noise_draws() {
    let draws = 24;
    let truth = truth_reported();
    let mut vals = vec![Vec::new(); 6];
    let mut errs = vec![Vec::new(); 6];
    for seed in 0..draws {
        let c = scaling_curves(
            &paper_scaling_params(),
            &fine_phis(),
            &paper_rates(),
            &Noise {
                seed: 1000 + seed,
                ..FINE_NOISE
            },
        );
        let f = scaling::fit(&c, &scaling_opts()).unwrap();
        for k in 0..6 {
            vals[k].push(f.values[k]);
            errs[k].push(f.errors[k]);
        }
    }
    for k in 0..6 {
        let (m, s) = mean_std(&vals[k]);
        let jk = (errs[k].iter().map(|e| e * e).sum::<f64>() / draws as f64).sqrt();
        let ratio = jk / s;
        eprintln!(
            "scaling {:<13} mean {:.5} truth {:.5} scatter {:.5} jackknife {:.5} ratio {:.2}",
            REPORTED[k], m, truth[k], s, jk, ratio
        );
        // 24 draws: the scatter itself is known to ±15 % (1σ).
        assert!(ratio > 0.6 && ratio < 1.6, "{}: ratio {ratio}", REPORTED[k]);
        // unbiased: the mean of the draws within 4 standard errors of the truth
        assert!(
            (m - truth[k]).abs() < 4.0 * s / (draws as f64).sqrt(),
            "{}: mean {m} truth {}",
            REPORTED[k],
            truth[k]
        );
    }
}

fn sgr_truth() -> (SgrParams, [f64; 9]) {
    let p = SgrParams::paper_coarse();
    (p, p.fitted())
}

#[test]
fn sgr_fit_recovers_the_papers_parameters_within_their_errors() {
    let (p, truth) = sgr_truth();
    let c = sgr_curves(
        &p,
        &coarse_phis(),
        &paper_rates(),
        &Noise {
            seed: 12,
            ..COARSE_NOISE
        },
    )
    .unwrap();
    let f = sgr::fit(&c, &SgrOptions::new(p.phi_c0)).unwrap();
    let got = f.params.fitted();
    for k in 0..9 {
        let z = (got[k] - truth[k]) / f.errors[k];
        eprintln!(
            "sgr {:<6} fit {:.5} ± {:.5}  truth {:.5}  ({z:+.2}σ)",
            FITTED[k], got[k], f.errors[k], truth[k]
        );
        assert!(z.abs() < 3.0, "{}: {z}σ", FITTED[k]);
    }
    let d = p.derived();
    for k in 0..4 {
        assert!(((f.derived[k] - d[k]) / f.derived_errors[k]).abs() < 3.0);
    }
}

#[test]
fn sgr_jackknife_errors_match_the_scatter_over_noise_draws() {
    let (p, truth) = sgr_truth();
    let draws = 24;
    let mut vals = vec![Vec::new(); 9];
    let mut errs = vec![Vec::new(); 9];
    for seed in 0..draws {
        let c = sgr_curves(
            &p,
            &coarse_phis(),
            &paper_rates(),
            &Noise {
                seed: 2000 + seed,
                ..COARSE_NOISE
            },
        )
        .unwrap();
        let f = sgr::fit(&c, &SgrOptions::new(p.phi_c0)).unwrap();
        let v = f.params.fitted();
        for k in 0..9 {
            vals[k].push(v[k]);
            errs[k].push(f.errors[k]);
        }
    }
    for k in 0..9 {
        let (m, s) = mean_std(&vals[k]);
        let jk = (errs[k].iter().map(|e| e * e).sum::<f64>() / draws as f64).sqrt();
        let ratio = jk / s;
        eprintln!(
            "sgr {:<6} mean {:.5} truth {:.5} scatter {:.5} jackknife {:.5} ratio {:.2}",
            FITTED[k], m, truth[k], s, jk, ratio
        );
        assert!(ratio > 0.6 && ratio < 1.6, "{}: ratio {ratio}", FITTED[k]);
        assert!(
            (m - truth[k]).abs() < 4.0 * s / (draws as f64).sqrt(),
            "{}: mean {m} truth {}",
            FITTED[k],
            truth[k]
        );
    }
}

fn reference() -> serde_json::Value {
    let text = std::fs::read_to_string(manifest("ci/scipy_reference.json")).unwrap();
    serde_json::from_str(&text).unwrap()
}

fn floats(v: &serde_json::Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

fn max_rel(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs() / x.abs().max(y.abs()))
        .fold(0.0, f64::max)
}

#[test]
fn scaling_optimum_agrees_with_scipy_trf() {
    // Both run the same grid of 9 starts (scaling.rs, ci/scipy_crosscheck.py) and keep the
    // lowest χ²; the optimum must be the same.
    let r = &reference()["scaling"];
    let c = FlowCurves::read(&manifest(r["data"].as_str().unwrap())).unwrap();
    let opts = ScalingOptions {
        selection: Selection {
            gdot_max: r["gdot_max"].as_f64(),
            ..Default::default()
        },
        jackknife_blocks: Some(0),
        ..Default::default()
    };
    let f = scaling::fit(&c, &opts).unwrap();
    let theirs = floats(&r["theta"]);
    let ours = f.params.to_vec();
    let reported = [
        f.values[0],
        f.values[1],
        f.values[2],
        f.values[3],
        f.values[4],
        f.values[5],
        f.values[6],
    ];
    let sc = [
        theirs[0],
        theirs[1],
        theirs[2],
        theirs[3],
        r["y"].as_f64().unwrap(),
        r["alpha"].as_f64().unwrap(),
        r["chi2_dof"].as_f64().unwrap(),
    ];
    let rel = max_rel(&reported, &sc);
    let rel_all = max_rel(&ours, &theirs);
    let rel_newton = max_rel(&ours, &floats(&r["theta_newton"]));
    let chi2 = r["chi2"].as_f64().unwrap();
    eprintln!(
        "scaling vs scipy trf: max relative difference {rel:.2e} over phi_c, y/znu, 1/znu, \
         omega/z, y, alpha, chi2/dof; {rel_all:.2e} over all 22 parameters ({rel_newton:.2e} \
         after Newton refinement of scipy's result); chi2 {} vs {chi2}",
        f.chi2
    );
    assert!(rel < 1e-6, "{rel}");
    // trf's stopping rule leaves ~1e-6 in the flattest coefficient (g_tau_3); refined by
    // Newton steps the two optima coincide.
    assert!(rel_all < 1e-5, "{rel_all}");
    assert!(rel_newton < 1e-6, "{rel_newton}");
    assert!((f.chi2 / chi2 - 1.0).abs() < 1e-10);
}

#[test]
fn sgr_optimum_agrees_with_scipy_trf() {
    let r = &reference()["sgr"];
    let c = FlowCurves::read(&manifest(r["data"].as_str().unwrap())).unwrap();
    let mut opts = SgrOptions::new(r["phi_c0"].as_f64().unwrap());
    let s = floats(&r["start"]);
    let mut start = [0.0; 9];
    start.copy_from_slice(&s);
    opts.start = Some(start);
    opts.jackknife_blocks = Some(0);
    let f = sgr::fit(&c, &opts).unwrap();
    let rel = max_rel(&f.params.fitted(), &floats(&r["theta"]));
    eprintln!("sgr vs scipy: max relative difference over the 9 parameters {rel:.2e}");
    assert!(rel < 1e-6, "{rel}");
}

#[test]
fn committed_examples_fit_to_their_generating_parameters() {
    let c = FlowCurves::read(&manifest("examples/flowcurves_fine.csv")).unwrap();
    assert_eq!(c.points.len(), 12 * 13);
    let f = scaling::fit(&c, &scaling_opts()).unwrap();
    let truth = truth_reported();
    for k in 0..6 {
        assert!(
            ((f.values[k] - truth[k]) / f.errors[k]).abs() < 3.0,
            "{} {} ± {} vs {}",
            REPORTED[k],
            f.values[k],
            f.errors[k],
            truth[k]
        );
    }
    let c = FlowCurves::read(&manifest("examples/flowcurves_coarse.csv")).unwrap();
    let (p, truth) = sgr_truth();
    let f = sgr::fit(&c, &SgrOptions::new(p.phi_c0)).unwrap();
    let got = f.params.fitted();
    for k in 0..9 {
        assert!(
            ((got[k] - truth[k]) / f.errors[k]).abs() < 3.0,
            "{}",
            FITTED[k]
        );
    }
    // and the SGR prediction reproduces the data it was generated from within the noise
    let mut worst = 0.0f64;
    for q in &c.points {
        let pr = f.params.predict(q.phi, q.gdot_star).unwrap();
        worst = worst.max(((pr.eta_p - q.eta_p) / q.eta_p_sem).abs());
    }
    assert!(worst < 5.0, "worst eta_p deviation {worst} SEM");
}
