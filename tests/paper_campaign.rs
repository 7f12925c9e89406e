//! The paper's campaign as committed (`campaigns/paper_coarse/`), read and never rerun:
//! `rheodem collect` rebuilds each part's `flowcurves.csv` and `costs.csv` from the committed
//! summaries alone, byte for byte; every point records what computed it (integrator, dt,
//! steps, CPU time, commit); the analysis' flow-curve file is the parts' points together; and
//! the committed fits (`analysis/*.json`, written by `analyse.sh`) are what `rheodem fit` gives
//! on those points, shown as such in `docs/reproducing-the-paper.md` — or, while the points
//! cannot carry a fit yet, `rheodem fit` still fails with the reason the page gives.

use std::path::{Path, PathBuf};
use std::process::Command;

use serde_json::Value;

fn bin() -> PathBuf {
    PathBuf::from(env!("CARGO_BIN_EXE_rheodem"))
}

fn campaign() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("campaigns/paper_coarse")
}

/// The parts of the N = 250 set, which the analysis reads.
const PARTS: [&str; 2] = ["high_rate", "low_rate"];

/// Every part, the N = 1000 check (compared with the others point by point) among them.
const ALL_PARTS: [&str; 3] = ["high_rate", "low_rate", "finite_size"];

/// The point folders of a part that hold a committed summary.
fn points(part: &str) -> Vec<PathBuf> {
    let dir = campaign().join(format!("{part}_points"));
    let Ok(entries) = std::fs::read_dir(&dir) else {
        return Vec::new();
    };
    let mut v: Vec<PathBuf> = entries
        .map(|e| e.unwrap().path())
        .filter(|p| p.join("summary.json").is_file())
        .collect();
    v.sort();
    v
}

fn read(p: &Path) -> String {
    std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

#[test]
fn collect_rebuilds_each_part_from_its_summaries() {
    let mut parts = 0;
    for part in ALL_PARTS {
        let pts = points(part);
        if pts.is_empty() {
            continue;
        }
        parts += 1;
        // Only what git keeps: each point's summary.json and suspension.toml.
        let tmp = tempfile::tempdir().unwrap();
        for p in &pts {
            let dst = tmp.path().join(p.file_name().unwrap());
            std::fs::create_dir(&dst).unwrap();
            for f in ["summary.json", "suspension.toml"] {
                std::fs::copy(p.join(f), dst.join(f)).unwrap();
            }
        }
        let out = Command::new(bin())
            .arg("collect")
            .arg(tmp.path())
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let committed = campaign().join(format!("{part}_points"));
        for f in ["flowcurves.csv", "costs.csv"] {
            assert_eq!(
                read(&tmp.path().join(f)),
                read(&committed.join(f)),
                "{part}: {f} rebuilt from the summaries differs from the committed one"
            );
        }
        assert_eq!(
            read(&committed.join("flowcurves.csv")).lines().count(),
            pts.len() + 1,
            "{part}: one row per committed point"
        );
    }
    assert!(parts > 0, "no committed point in campaigns/paper_coarse");
}

#[test]
fn every_point_records_what_computed_it() {
    for part in ALL_PARTS {
        for p in points(part) {
            let s: Value = serde_json::from_str(&read(&p.join("summary.json"))).unwrap();
            let name = p.display();
            let commit = s["commit"]
                .as_str()
                .unwrap_or_else(|| panic!("{name}: commit"));
            assert!(commit.len() >= 7, "{name}: commit {commit}");
            assert!(s["cpu_seconds"].as_f64().unwrap() > 0.0, "{name}");
            let runs = s["runs"].as_array().unwrap();
            assert_eq!(runs.len() as u64, s["replicas"].as_u64().unwrap(), "{name}");
            assert!(runs.len() >= 3, "{name}: replicas");
            for r in runs {
                let d = &r["derived"];
                assert!(d["integrator"].is_string(), "{name}: integrator");
                assert!(d["dt"].as_f64().unwrap() > 0.0, "{name}: dt");
                assert!(d["steps"].as_u64().unwrap() > 0, "{name}: steps");
            }
        }
    }
}

/// The analysis' flow curves: every part's rows, sorted by φ then γ̇*, under one header.
#[test]
fn the_analysis_reads_every_committed_point() {
    let (mut header, mut rows) = (None, Vec::new());
    for part in PARTS {
        if points(part).is_empty() {
            continue;
        }
        let text = read(&campaign().join(format!("{part}_points/flowcurves.csv")));
        let mut lines = text.lines();
        let h = lines.next().unwrap().to_string();
        assert_eq!(header.get_or_insert_with(|| h.clone()), &h);
        rows.extend(lines.map(str::to_string));
    }
    let key = |r: &String| -> (f64, f64) {
        let mut f = r.split(',').map(|x| x.parse::<f64>().unwrap());
        (f.next().unwrap(), f.next().unwrap())
    };
    rows.sort_by(|a, b| key(a).partial_cmp(&key(b)).unwrap());
    let expected = format!("{}\n{}\n", header.unwrap(), rows.join("\n"));
    assert_eq!(
        read(&campaign().join("analysis/flowcurves.csv")),
        expected,
        "campaigns/paper_coarse/analysis/flowcurves.csv is not the parts' points: rerun analyse.sh"
    );
}

fn fit(args: &[&str]) -> Result<Value, String> {
    let out = Command::new(bin()).args(args).output().unwrap();
    if out.status.success() {
        Ok(serde_json::from_slice(&out.stdout).unwrap())
    } else {
        Err(String::from_utf8_lossy(&out.stderr).trim().to_string())
    }
}

/// The scaling fit on the committed points: equal to the committed JSON in every reported
/// number, each shown on the page; or, without one, the same refusal as the page's.
#[test]
fn the_scaling_fit_is_the_one_on_the_page() {
    let ana = campaign().join("analysis");
    let fc = ana.join("flowcurves.csv");
    let page = read(&Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/reproducing-the-paper.md"));
    let result = fit(&["fit", "scaling", fc.to_str().unwrap(), "--scan", "--json"]);
    match (ana.join("scaling.json").is_file(), result) {
        (true, Ok(v)) => {
            let committed: Value = serde_json::from_str(&read(&ana.join("scaling.json"))).unwrap();
            for (key, dec) in [
                ("phi_c", 4),
                ("y_over_znu", 3),
                ("one_over_znu", 3),
                ("y", 3),
                ("alpha", 3),
                ("omega_over_z", 3),
                ("chi2_dof", 2),
            ] {
                let (a, b) = (v[key].as_f64().unwrap(), committed[key].as_f64().unwrap());
                assert!(
                    (a - b).abs() <= 1e-9 * b.abs().max(1e-12),
                    "{key}: fit {a}, committed {b}"
                );
                let shown = format!("{b:.dec$}");
                assert!(page.contains(&shown), "{key} = {shown} is not on the page");
            }
        }
        (false, Err(message)) => {
            let reason = read(&ana.join("scaling.json.error.txt"));
            let reason = reason.trim();
            assert!(
                message.contains(reason),
                "fit scaling fails with {message:?}, the page says {reason:?}"
            );
            assert!(page.contains(reason), "the page does not give the reason");
        }
        (true, Err(m)) => panic!("scaling.json is committed, but the fit now fails: {m}"),
        (false, Ok(_)) => {
            panic!("the points now carry a scaling fit: rerun campaigns/paper_coarse/analyse.sh")
        }
    }
}
