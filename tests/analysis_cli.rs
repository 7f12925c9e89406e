//! `rheodem fit …` and `rheodem plot …` as a user meets them: the three fits run on the
//! committed examples and print one JSON object with `<key>_err` siblings; degenerate or bad
//! input (too few points, one rate only, φc not bracketed, NaN, bad options) fails with exit
//! code 2 and one line naming the problem; every figure is written as PNG and SVG.

use std::path::{Path, PathBuf};

use assert_cmd::Command;

fn rheodem() -> Command {
    Command::cargo_bin("rheodem").expect("binary built")
}

fn manifest(p: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(p)
}

fn fine() -> String {
    manifest("examples/flowcurves_fine.csv")
        .display()
        .to_string()
}

fn coarse() -> String {
    manifest("examples/flowcurves_coarse.csv")
        .display()
        .to_string()
}

fn json_of(args: &[&str]) -> serde_json::Value {
    let o = rheodem().args(args).output().unwrap();
    assert!(
        o.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    serde_json::from_slice(&o.stdout).expect("one JSON object on stdout")
}

/// Runs and expects exit 2 with a single stderr line containing `expect`.
fn fails_with(args: &[&str], expect: &str) {
    let o = rheodem().args(args).output().unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr).to_string();
    let lines: Vec<_> = stderr.lines().collect();
    assert_eq!(o.status.code(), Some(2), "{args:?}: {stderr}");
    assert_eq!(lines.len(), 1, "{args:?}: {stderr}");
    assert!(
        lines[0].contains(expect),
        "{args:?}: {stderr:?} lacks {expect:?}"
    );
    assert!(!stderr.contains("panicked"));
    assert!(o.stdout.is_empty(), "no output on failure");
}

/// `fit sgr` needs φc(0) from exactly one of `--phi-c0` and `--scaling`: a clap argument
/// group, shown as required alternatives in its usage line, refused when both or neither are
/// given (clap's usage error, exit 2, naming both options).
#[test]
fn fit_sgr_takes_phi_c0_from_exactly_one_of_two_options() {
    let help = rheodem().args(["fit", "sgr", "--help"]).output().unwrap();
    let help = String::from_utf8_lossy(&help.stdout).to_string();
    let usage = help
        .lines()
        .find(|l| l.starts_with("Usage:"))
        .expect("a usage line");
    assert!(
        usage.contains("<--phi-c0 <PHI_C0>|--scaling <SCALING>>"),
        "{usage}"
    );
    for args in [
        vec!["fit", "sgr", "flowcurves.csv"],
        vec![
            "fit",
            "sgr",
            "flowcurves.csv",
            "--phi-c0",
            "0.64",
            "--scaling",
            "s.json",
        ],
    ] {
        let o = rheodem().args(&args).output().unwrap();
        let err = String::from_utf8_lossy(&o.stderr).to_string();
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(
            err.contains("--phi-c0") && err.contains("--scaling"),
            "{err}"
        );
        assert!(o.stdout.is_empty() && !err.contains("panicked"), "{err}");
    }
}

#[test]
fn fit_scaling_json_has_every_key_with_its_error() {
    let v = json_of(&["fit", "scaling", &fine(), "--gdot-max", "3.2e-6", "--json"]);
    for key in [
        "phi_c",
        "y_over_znu",
        "one_over_znu",
        "omega_over_z",
        "y",
        "alpha",
        "chi2_dof",
    ] {
        let val = v[key].as_f64().unwrap_or_else(|| panic!("{key}"));
        let err = v[format!("{key}_err")].as_f64().unwrap();
        assert!(val.is_finite() && err > 0.0, "{key} = {val} ± {err}");
    }
    // the committed example was generated with φc = 0.6404 (relative SEM 2 %, 1 %)
    let (pc, e) = (
        v["phi_c"].as_f64().unwrap(),
        v["phi_c_err"].as_f64().unwrap(),
    );
    assert!((pc - 0.6404).abs() < 3.0 * e, "{pc} ± {e}");
    assert_eq!(v["n_points"], 96);
    assert_eq!(v["jackknife_blocks"], 96);
}

#[test]
fn fit_scaling_fix_and_scan() {
    let v = json_of(&[
        "fit",
        "scaling",
        &fine(),
        "--gdot-max",
        "3.2e-6",
        "--fix",
        "phi_c=0.6404",
        "--blocks",
        "8",
        "--scan",
        "--json",
    ]);
    assert_eq!(v["phi_c"].as_f64(), Some(0.6404));
    assert_eq!(v["phi_c_err"].as_f64(), Some(0.0));
    assert_eq!(v["fixed"][0], "phi_c");
    let scan = v["scan"].as_array().unwrap();
    // 13 rates; cut-offs with fewer than 3 rates are skipped
    assert_eq!(scan.len(), 11);
    assert!(scan.iter().all(|r| r["phi_c"].as_f64() == Some(0.6404)));
}

#[test]
fn fit_sgr_json_and_predictions() {
    let dir = tempfile::tempdir().unwrap();
    let pred = dir.path().join("pred.csv");
    let v = json_of(&[
        "fit",
        "sgr",
        &coarse(),
        "--phi-c0",
        "0.6404",
        "--predict",
        pred.to_str().unwrap(),
        "--json",
    ]);
    let truth = [0.404, 0.36, 2.79, 0.79, 0.083, 50.5, 0.447, 1.662, 0.655];
    for (key, t) in [
        "a_phi", "b_phi", "c_phi", "d_phi", "mu_c0", "a_mu", "b_mu", "c_mu", "d_mu",
    ]
    .iter()
    .zip(truth)
    {
        let val = v[*key].as_f64().unwrap();
        let err = v[format!("{key}_err")].as_f64().unwrap();
        assert!((val - t).abs() < 3.0 * err, "{key}: {val} ± {err} vs {t}");
    }
    for key in ["y", "znu", "alpha", "y_over_znu"] {
        assert!(v[format!("{key}_err")].as_f64().unwrap() > 0.0);
    }
    let text = std::fs::read_to_string(&pred).unwrap();
    assert!(text.starts_with("phi,gdot_star,eta_p,eta_tau,mu,j,p_star\n"));
    assert_eq!(text.lines().count(), 1 + 23 * 13);
}

#[test]
fn fit_sgr_takes_phi_c0_from_a_scaling_json() {
    let dir = tempfile::tempdir().unwrap();
    let s = dir.path().join("scaling.json");
    let o = rheodem()
        .args([
            "fit",
            "scaling",
            &fine(),
            "--gdot-max",
            "3.2e-6",
            "--blocks",
            "0",
            "--json",
        ])
        .output()
        .unwrap();
    assert!(o.status.success());
    std::fs::write(&s, &o.stdout).unwrap();
    let phi_c: f64 = serde_json::from_slice::<serde_json::Value>(&o.stdout).unwrap()["phi_c"]
        .as_f64()
        .unwrap();
    let v = json_of(&[
        "fit",
        "sgr",
        &coarse(),
        "--scaling",
        s.to_str().unwrap(),
        "--blocks",
        "0",
        "--json",
    ]);
    assert_eq!(v["phi_c0"].as_f64(), Some(phi_c));
    assert!(v["a_phi_err"].is_null(), "no jackknife asked");
}

#[test]
fn fit_exponents_regimes_follow_the_physics() {
    let v = json_of(&["fit", "exponents", &coarse(), "--json"]);
    let pts = v["points"].as_array().unwrap();
    assert_eq!(pts.len(), 23 * 13);
    let at = |phi: f64, g: f64| {
        pts.iter()
            .find(|p| {
                (p["phi"].as_f64().unwrap() - phi).abs() < 1e-9
                    && (p["gdot_star"].as_f64().unwrap() / g - 1.0).abs() < 1e-6
            })
            .unwrap()
    };
    // dilute and slow: Newtonian; dense and slow: yield stress (both stresses)
    assert_eq!(at(0.4, 1e-9)["regime_p"], "newtonian");
    assert_eq!(at(0.4, 1e-9)["regime_tau"], "newtonian");
    assert_eq!(at(0.84, 1e-9)["regime_p"], "yield_stress");
    assert_eq!(at(0.84, 1e-9)["regime_tau"], "yield_stress");
    assert!((at(0.4, 1e-9)["r_p"].as_f64().unwrap() - 1.0).abs() < 0.05);
}

#[test]
fn degenerate_and_bad_inputs_fail_with_one_line() {
    let f = fine();
    let c = coarse();
    fails_with(
        &[
            "fit",
            "scaling",
            &f,
            "--gdot-min",
            "1e-6",
            "--gdot-max",
            "1e-6",
        ],
        "needs flow curves at 3 or more distinct gdot_star",
    );
    fails_with(
        &[
            "fit",
            "sgr",
            &c,
            "--gdot-min",
            "1e-6",
            "--gdot-max",
            "1e-6",
            "--phi-c0",
            "0.64",
        ],
        "SGR fit needs flow curves at 2 or more distinct gdot_star",
    );
    fails_with(
        &[
            "fit",
            "scaling",
            &f,
            "--phi-max",
            "0.6385",
            "--gdot-max",
            "3.2e-6",
            "--blocks",
            "0",
        ],
        "all state points lie on one side of the fitted phi_c",
    );
    fails_with(
        &[
            "fit",
            "scaling",
            &f,
            "--phi-max",
            "0.638",
            "--fix",
            "phi_c=0.6404",
        ],
        "all state points lie on one side of the fixed phi_c = 0.6404",
    );
    fails_with(
        &[
            "fit",
            "scaling",
            &f,
            "--phi-max",
            "0.635",
            "--gdot-max",
            "1e-8",
        ],
        "critical scaling needs 3 or more distinct phi",
    );
    fails_with(
        &["fit", "scaling", &f, "--fix", "phi_x=1"],
        "--fix phi_x: unknown scaling parameter",
    );
    fails_with(
        &["fit", "scaling", &f, "--fix", "phi_c"],
        "expected NAME=VALUE",
    );
    fails_with(
        &["fit", "scaling", &f, "--phi-min", "0.9"],
        "no state point inside the selected phi/gdot_star range",
    );
    fails_with(
        &["fit", "exponents", &f, "--gdot-max", "1e-8"],
        "a cubic fit needs at least 4",
    );
    fails_with(
        &["fit", "scaling", "/nonexistent/flowcurves.csv"],
        "/nonexistent/flowcurves.csv",
    );
}

#[test]
fn too_few_points_and_nan_are_named() {
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(fine()).unwrap();
    let header_end = text.find("phi,gdot_star").unwrap();
    let mut lines = text[header_end..].lines();
    let header = lines.next().unwrap();
    // 3 φ × 3 rates = 9 state points for 22 parameters
    let rows: Vec<&str> = lines
        .filter(|l| {
            let f: Vec<&str> = l.split(',').collect();
            ["0.634", "0.64", "0.645"].contains(&f[0]) && ["1e-9", "1e-8", "1e-7"].contains(&f[1])
        })
        .collect();
    assert_eq!(rows.len(), 9);
    let few = dir.path().join("few.csv");
    std::fs::write(&few, format!("{header}\n{}\n", rows.join("\n"))).unwrap();
    fails_with(
        &["fit", "scaling", few.to_str().unwrap()],
        "22 free parameters and needs at least 12 state points",
    );
    let six = dir.path().join("six.csv");
    std::fs::write(&six, format!("{header}\n{}\n", rows[..6].join("\n"))).unwrap();
    fails_with(
        &["fit", "sgr", six.to_str().unwrap(), "--phi-c0", "0.64"],
        "SGR fit needs at least 7 state points for 4 + 5 free parameters; found 6",
    );
    // a NaN in a column a fit uses; line numbers count the header comments
    let mut bad: Vec<String> = text.lines().map(str::to_string).collect();
    let k = bad.iter().position(|l| l.starts_with("0.634,")).unwrap() + 2;
    let mut f: Vec<String> = bad[k].split(',').map(str::to_string).collect();
    f[4] = "NaN".into();
    bad[k] = f.join(",");
    let nan = dir.path().join("nan.csv");
    std::fs::write(&nan, bad.join("\n")).unwrap();
    let expect = format!("line {}: eta_p = NaN is not finite", k + 1);
    fails_with(&["fit", "scaling", nan.to_str().unwrap()], &expect);
    fails_with(&["fit", "exponents", nan.to_str().unwrap()], &expect);
}

fn is_png(p: &Path) -> bool {
    std::fs::read(p)
        .map(|b| b.len() > 10_000 && b.starts_with(b"\x89PNG\r\n\x1a\n"))
        .unwrap_or(false)
}

#[test]
fn every_figure_is_written_as_png_and_svg() {
    let dir = tempfile::tempdir().unwrap();
    let d = |n: &str| dir.path().join(n).display().to_string();
    let s = dir.path().join("scaling.json");
    let o = rheodem()
        .args([
            "fit",
            "scaling",
            &fine(),
            "--gdot-max",
            "3.2e-6",
            "--blocks",
            "0",
            "--json",
        ])
        .output()
        .unwrap();
    std::fs::write(&s, &o.stdout).unwrap();
    let sg = dir.path().join("sgr.json");
    let o = rheodem()
        .args([
            "fit",
            "sgr",
            &coarse(),
            "--phi-c0",
            "0.6404",
            "--blocks",
            "0",
            "--json",
        ])
        .output()
        .unwrap();
    std::fs::write(&sg, &o.stdout).unwrap();
    let (s, sg) = (s.display().to_string(), sg.display().to_string());
    let runs: Vec<(Vec<String>, &str)> = vec![
        (
            vec!["viscosity".into(), coarse(), "--out".into(), d("visc")],
            "visc",
        ),
        (
            vec!["friction".into(), coarse(), "--out".into(), d("mu")],
            "mu",
        ),
        (
            vec![
                "collapse".into(),
                fine(),
                "--scaling".into(),
                s.clone(),
                "--out".into(),
                d("cf"),
            ],
            "cf",
        ),
        (
            vec![
                "collapse".into(),
                coarse(),
                "--scaling".into(),
                s,
                "--out".into(),
                d("cc"),
            ],
            "cc",
        ),
        (
            vec![
                "exponents".into(),
                coarse(),
                fine(),
                "--out".into(),
                d("maps"),
            ],
            "maps",
        ),
        (
            vec![
                "sgr-collapse".into(),
                coarse(),
                "--sgr".into(),
                sg.clone(),
                "--out".into(),
                d("sc"),
            ],
            "sc",
        ),
        (
            vec![
                "sgr-predict".into(),
                coarse(),
                "--sgr".into(),
                sg,
                "--out".into(),
                d("sp"),
            ],
            "sp",
        ),
        (
            vec!["scan".into(), fine(), "--out".into(), d("scan")],
            "scan",
        ),
    ];
    for (args, stem) in runs {
        let o = rheodem().arg("plot").args(&args).output().unwrap();
        assert!(
            o.status.success(),
            "{args:?}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        assert!(
            is_png(&dir.path().join(format!("{stem}.png"))),
            "{stem}.png"
        );
        let svg = std::fs::read_to_string(dir.path().join(format!("{stem}.svg"))).unwrap();
        assert!(
            svg.starts_with("<svg") && svg.contains("</svg>"),
            "{stem}.svg"
        );
    }
}
