//! The many-body charts (`rheodem chart work-precision --many-body`, `chart engine-stability`,
//! `chart max-dist`) run with `--quick` through the command line: they write their files, and
//! their numbers are those of a physical system (the reference has no error and the stable
//! runs agree with it within their noise, the largest dt blows up, the stability limit is
//! bracketed by a run that survived and one that blew up, a longer lubrication range means more
//! interactions and more dissipation). Nothing here is timed.

use std::collections::HashMap;
use std::path::Path;

use assert_cmd::Command;

fn rheodem() -> Command {
    Command::cargo_bin("rheodem").expect("binary built")
}

/// Rows of a CSV file as maps from column name to field.
fn rows(path: &Path) -> Vec<HashMap<String, String>> {
    let mut r = csv::Reader::from_path(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let header: Vec<String> = r.headers().unwrap().iter().map(String::from).collect();
    r.records()
        .map(|rec| {
            let rec = rec.unwrap();
            header
                .iter()
                .cloned()
                .zip(rec.iter().map(String::from))
                .collect()
        })
        .collect()
}

fn f(row: &HashMap<String, String>, k: &str) -> f64 {
    let v = row.get(k).unwrap_or_else(|| panic!("no column {k}"));
    if v == "nan" {
        return f64::NAN;
    }
    v.parse().unwrap_or_else(|_| panic!("{k} = {v:?}"))
}

fn assert_files(dir: &Path, names: &[&str]) {
    for n in names {
        let p = dir.join(n);
        let len = std::fs::metadata(&p)
            .unwrap_or_else(|_| panic!("{} missing", p.display()))
            .len();
        assert!(len > 200, "{} is only {len} bytes", p.display());
    }
}

#[test]
fn many_body_work_precision_quick() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("wp");
    rheodem()
        .args(["chart", "work-precision", "--many-body", "--quick", "--out"])
        .arg(&out)
        .assert()
        .success();
    assert_files(
        &out,
        &[
            "many_body_work_precision.csv",
            "many_body_work_precision.png",
            "many_body_work_precision.svg",
        ],
    );
    let rs = rows(&out.join("many_body_work_precision.csv"));
    // 3 methods x 4 time steps.
    assert_eq!(rs.len(), 12);
    let methods: Vec<&str> = rs.iter().map(|r| r["method"].as_str()).collect();
    assert_eq!(methods[0], "res0_theta0.5_leapfrog");
    assert_eq!(methods[4], "res0_theta0.55_leapfrog");
    assert_eq!(methods[8], "res0_theta0.55_implicit");
    let reference = &rs[0];
    assert_eq!(reference["status"], "ok");
    let quantities = ["eta_tau", "eta_p", "mu"];
    for q in quantities {
        // The reference is compared with itself.
        assert_eq!(f(reference, &format!("{q}_error")), 0.0, "{q}");
        let sem = f(reference, &format!("{q}_sem"));
        assert!(sem > 0.0 && sem.is_finite(), "{q} SEM {sem}");
    }
    // A dense suspension (phi = 0.58) is much more viscous than its fluid, in shear and in
    // pressure, with a macroscopic friction of order one.
    assert!(f(reference, "eta_tau") > 2.0, "{:?}", reference["eta_tau"]);
    assert!(f(reference, "eta_p") > 1.0, "{:?}", reference["eta_p"]);
    let mu = f(reference, "mu");
    assert!(mu > 0.1 && mu < 10.0, "mu = {mu}");
    for r in &rs {
        let x = f(r, "dt_over_t_rot");
        let implicit = r["integrator"] == "implicit";
        // Steps per unit strain are 1/(gdot dt): t_rot and gdot as the CSV states them.
        let sps = f(r, "steps_per_strain") * f(r, "dt") * 1e-3;
        assert!((sps - 1.0).abs() < 1e-9, "steps per strain {sps}");
        if x == 0.05 {
            // Every method is stable at the smallest dt and agrees with the reference within
            // a few of its SEMs.
            assert_eq!(r["status"], "ok", "{}", r["method"]);
        }
        if x >= 0.6 {
            if implicit {
                // The implicit integrator runs beyond the leapfrog's limit.
                assert_eq!(r["status"], "ok", "{} at {x}", r["method"]);
            } else {
                // 0.6 and 3 t_rot are beyond YADE's leapfrog's limit: blown up early, with a
                // reason.
                assert_eq!(r["status"], "blown_up", "{} at {x}", r["method"]);
                assert!(f(r, "steps") < 1000.0);
                assert!(!r["reason"].is_empty());
            }
        }
        if r["status"] == "ok" {
            assert!(f(r, "strain") >= 0.6 - 1e-9, "settle 0.1 + window 0.5");
            assert!(f(r, "interactions_per_particle") > 1.0);
            for q in quantities {
                let e = f(r, &format!("{q}_error_over_ref_sem"));
                assert!(
                    e.is_finite() && e < 3.0,
                    "{} at {x}: {q} {e} SEM",
                    r["method"]
                );
            }
        }
    }
}

fn engine_stability_quick(out: &Path) {
    rheodem()
        .args(["chart", "engine-stability", "--quick", "--out"])
        .arg(out)
        .assert()
        .success();
}

/// The coupled integrator runs in the many-body chart with its adaptive dt, one run per
/// tolerance scale, each at its mean dt; a looser tolerance takes larger steps.
#[test]
fn many_body_work_precision_runs_the_coupled_integrator_per_tolerance() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("wp");
    rheodem()
        .args([
            "chart",
            "work-precision",
            "--many-body",
            "--quick",
            "--methods",
            "res0_theta0.55_leapfrog,res0_theta0.55_coupled",
            "--dts",
            "0.1",
            "--coupled-tolerances",
            "4,1",
            "--format",
            "png",
            "--out",
        ])
        .arg(&out)
        .assert()
        .success();
    let rs = rows(&out.join("many_body_work_precision.csv"));
    assert_eq!(rs.len(), 3, "one leapfrog run, two coupled ones");
    assert_eq!(rs[0]["integrator"], "leapfrog");
    assert_eq!(rs[0]["coupled_tolerance"], "");
    let tol: Vec<f64> = rs[1..].iter().map(|r| f(r, "coupled_tolerance")).collect();
    assert_eq!(tol, [1.0, 4.0], "sorted");
    for r in &rs[1..] {
        assert_eq!(r["integrator"], "coupled");
        assert_eq!(r["status"], "ok", "{r:?}");
        // The mean dt is the run's: steps per strain as counted.
        let counted = f(r, "steps") / f(r, "strain");
        assert!((f(r, "steps_per_strain") / counted - 1.0).abs() < 1e-9);
        // Its own wall time per strain is its cost.
        assert!((f(r, "cost_s_per_strain") / f(r, "wall_s_per_strain") - 1.0).abs() < 1e-9);
    }
    // Larger bounds, larger mean steps (the flow bound, 5e-4 of strain per step at the
    // default, is 0.24 t_rot here), beyond the leapfrog's 0.1 t_rot.
    assert!(f(&rs[2], "dt") > 1.5 * f(&rs[1], "dt"), "{rs:?}");
    assert!(f(&rs[1], "dt") > 2.0 * f(&rs[0], "dt"), "{rs:?}");
    // At its default bounds it agrees with the leapfrog within a few SEMs.
    for q in ["eta_tau", "eta_p", "mu"] {
        let e = f(&rs[1], &format!("{q}_error_over_ref_sem"));
        assert!(e.is_finite() && e < 3.0, "{q}: {e} SEM");
    }
}

#[test]
fn engine_stability_quick_brackets_the_limit_and_names_the_constraint() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("es");
    engine_stability_quick(&out);
    assert_files(
        &out,
        &[
            "engine_stability.csv",
            "engine_stability_trials.csv",
            "engine_stability.png",
            "engine_stability.svg",
        ],
    );
    let points = rows(&out.join("engine_stability.csv"));
    let trials = rows(&out.join("engine_stability_trials.csv"));
    assert_eq!(
        points.len(),
        4,
        "phi 0.55, gdot* 1e-3, St 7e-3 and 7e-2, leapfrog and implicit"
    );
    for p in &points {
        assert_eq!(p["bracket"], "bracketed", "{p:?}");
        let (lo, hi) = (
            f(p, "largest_stable_dt_over_t_rot"),
            f(p, "smallest_unstable_dt_over_t_rot"),
        );
        // Two bisections of a factor 2: the bracket is at most 2^(1/4) wide.
        assert!(
            lo < hi && hi / lo <= 2f64.powf(0.25) * (1.0 + 1e-12),
            "{lo} {hi}"
        );
        let steps: f64 = f(p, "steps_per_trial");
        let mine: Vec<&HashMap<String, String>> = trials
            .iter()
            .filter(|t| t["method"] == p["method"] && t["stokes"] == p["stokes"])
            .filter(|t| t["variant"] == "full")
            .collect();
        let at = |x: f64| {
            mine.iter()
                .find(|t| f(t, "dt_over_t_rot") == x)
                .unwrap_or_else(|| panic!("no trial at {x}"))
        };
        // A run at lo survived every step, one at hi blew up before the end.
        assert_eq!(at(lo)["outcome"], "stable");
        assert_eq!(f(at(lo), "steps"), steps);
        assert_eq!(at(hi)["outcome"], "blown_up");
        assert!(f(at(hi), "steps") < steps);
        // No trial below lo blew up, none above hi survived (the search is consistent).
        for t in &mine {
            let x = f(t, "dt_over_t_rot");
            if x <= lo {
                assert_eq!(t["outcome"], "stable", "{x}");
            }
            if x >= hi {
                assert_eq!(t["outcome"], "blown_up", "{x}");
            }
        }
        assert!(!p["runaway"].is_empty());
        // St only scales the masses: dt/t_rot and dt/t_contact scale as t_rot/t_contact.
        let ratio = f(p, "t_rot") / f(p, "t_contact");
        assert!(
            (f(p, "largest_stable_dt_over_t_contact") / lo / ratio - 1.0).abs() < 1e-12,
            "{p:?}"
        );
    }
    for st in ["0.007", "0.07"] {
        let of = |m: &str| {
            points
                .iter()
                .find(|p| p["method"] == m && p["stokes"] == st)
                .unwrap()
        };
        let (lf, im) = (of("res0_theta0.55_leapfrog"), of("res0_theta0.55_implicit"));
        // YADE's leapfrog: roll lubrication binds, below t_rot (in YADE 2023.02a 0.5 t_rot blew up).
        assert_eq!(lf["binding"], "roll_twist", "{lf:?}");
        assert!(f(lf, "largest_stable_dt_over_t_rot") < 1.0);
        // The implicit integrator: limited by the contact stiffness, more than ten times the
        // leapfrog's step, of the order of t_contact.
        assert_eq!(im["binding"], "normal_contact", "{im:?}");
        assert!(
            f(im, "largest_stable_dt_over_t_rot") > 10.0 * f(lf, "largest_stable_dt_over_t_rot")
        );
        let tc = f(im, "largest_stable_dt_over_t_contact");
        assert!(tc > 0.1 && tc < 10.0, "{tc}");
    }
    // Seeded: a second run writes the same numbers.
    let again = dir.path().join("es2");
    engine_stability_quick(&again);
    for name in ["engine_stability.csv", "engine_stability_trials.csv"] {
        assert_eq!(
            std::fs::read_to_string(out.join(name)).unwrap(),
            std::fs::read_to_string(again.join(name)).unwrap(),
            "{name}"
        );
    }
}

#[test]
fn max_dist_quick_more_range_more_interactions_more_dissipation() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("md");
    rheodem()
        .args(["chart", "max-dist", "--quick", "--out"])
        .arg(&out)
        .assert()
        .success();
    assert_files(&out, &["max_dist.csv", "max_dist.png", "max_dist.svg"]);
    let rs = rows(&out.join("max_dist.csv"));
    let md: Vec<f64> = rs.iter().map(|r| f(r, "max_dist")).collect();
    assert_eq!(md, vec![0.25, 1.0, 2.0]);
    for r in &rs {
        assert_eq!(r["status"], "ok");
        assert_eq!(f(r, "detection_factor"), 1.0 + f(r, "max_dist") / 2.0);
        assert!(f(r, "wall_s_per_step") > 0.0);
    }
    // More range, more interactions per sphere.
    for w in rs.windows(2) {
        assert!(
            f(&w[1], "interactions_per_particle") > f(&w[0], "interactions_per_particle"),
            "{} -> {}",
            w[0]["max_dist"],
            w[1]["max_dist"]
        );
    }
    let reference = rs.last().unwrap();
    for q in ["eta_tau", "eta_p", "mu"] {
        assert_eq!(f(reference, &format!("{q}_relative_to_largest")), 0.0);
    }
    // Every pair within range adds dissipation: the shortest range gives a clearly smaller
    // shear viscosity (beyond three of its relative SEMs).
    let short = &rs[0];
    let rel = f(short, "eta_tau_relative_to_largest");
    let sem = f(short, "eta_tau_relative_sem");
    assert!(rel < -3.0 * sem && sem > 0.0, "{rel} ± {sem}");
}

#[test]
fn bad_chart_options_fail_with_exit_code_2() {
    let dir = tempfile::tempdir().unwrap();
    for args in [
        vec![
            "chart",
            "work-precision",
            "--many-body",
            "--methods",
            "res9_theta0.5",
        ],
        vec!["chart", "work-precision", "--many-body", "--dts", "0,0.1"],
        vec![
            "chart",
            "work-precision",
            "--many-body",
            "--coupled-tolerances",
            "1,-2",
        ],
        vec!["chart", "engine-stability", "--phis", "0.9"],
        vec!["chart", "max-dist", "--max-dists", "0,1"],
    ] {
        let o = rheodem()
            .args(&args)
            .arg("--out")
            .arg(dir.path())
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(err.lines().count(), 1, "{err}");
    }
    // --suspension belongs to the many-body chart.
    rheodem()
        .args(["chart", "work-precision", "--suspension", "x.toml", "--out"])
        .arg(dir.path())
        .assert()
        .failure();
}
