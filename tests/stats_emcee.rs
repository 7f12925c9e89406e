//! rheodem::stats against emcee and pyblock, on the committed series of `ci/data/`.
//!
//! `ci/data/emcee_crosscheck.json` was written by `ci/emcee_crosscheck.py` (emcee's
//! `integrated_time` with c = 5, tol = 50, and pyblock's `reblock` and `find_optimal_block`).
//! [`integrated_time`] is the same algorithm as emcee's, summed directly instead of by FFT, so τ
//! must agree to 1e-6 relative (it does to ~1e-14) and the window exactly; the blocking levels
//! are the same arithmetic as pyblock's and agree to 1e-9.

use std::path::{Path, PathBuf};

use rheodem::stats::{
    autocorrelation_estimate, blocking_estimate, blocking_levels, integrated_time, long_enough,
    optimal_block, Method,
};
use serde_json::Value;

const TAU_RTOL: f64 = 1e-6;
const BLOCK_RTOL: f64 = 1e-9;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn read_series(path: &Path) -> Vec<f64> {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("x"), "{}: header", path.display());
    lines
        .map(|l| {
            l.parse()
                .unwrap_or_else(|e| panic!("{}: {l}: {e}", path.display()))
        })
        .collect()
}

fn reference() -> Value {
    let path = root().join("ci/data/emcee_crosscheck.json");
    serde_json::from_str(&std::fs::read_to_string(&path).expect("committed reference")).unwrap()
}

fn rel(a: f64, b: f64) -> f64 {
    if a == b {
        0.0
    } else {
        (a - b).abs() / a.abs().max(b.abs())
    }
}

fn f(v: &Value) -> f64 {
    v.as_f64().expect("number")
}

fn u(v: &Value) -> usize {
    v.as_u64().expect("integer") as usize
}

#[test]
fn every_committed_series_has_reference_values() {
    let doc = reference();
    let mut listed: Vec<String> = doc["series"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| s["file"].as_str().unwrap().to_owned())
        .collect();
    listed.sort();
    let mut present: Vec<String> = std::fs::read_dir(root().join("ci/data"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "csv"))
        .map(|p| format!("ci/data/{}", p.file_name().unwrap().to_str().unwrap()))
        .collect();
    present.sort();
    assert_eq!(listed, present);
    assert!(listed.len() >= 3);
}

#[test]
fn integrated_time_agrees_with_emcee() {
    let doc = reference();
    let (c, tol) = (f(&doc["c"]), f(&doc["tol"]));
    let mut worst = 0.0f64;
    for s in doc["series"].as_array().unwrap() {
        let file = s["file"].as_str().unwrap();
        let x = read_series(&root().join(file));
        assert_eq!(x.len(), u(&s["n"]), "{file}: length");
        let e = &s["emcee"];
        let it = integrated_time(&x, c).unwrap();
        let r = rel(it.tau, f(&e["tau"]));
        worst = worst.max(r);
        eprintln!(
            "{file}: tau {:.9} vs emcee {:.9} (rel {r:.1e}), window {} vs {}",
            it.tau,
            f(&e["tau"]),
            it.window,
            u(&e["window"])
        );
        assert!(
            r <= TAU_RTOL,
            "{file}: tau {} vs emcee {}",
            it.tau,
            e["tau"]
        );
        assert_eq!(it.window, u(&e["window"]), "{file}: window");
        assert!(it.window_found);
        // emcee raises "chain is too short" exactly where rheodem calls the series unreliable.
        let too_short = e["too_short"].as_bool().unwrap();
        assert_eq!(!long_enough(x.len(), it.tau, tol), too_short, "{file}");
        let est = autocorrelation_estimate(&x).unwrap();
        assert_eq!(est.reliable, !too_short, "{file}: reliable flag");
        assert_eq!(
            est.method,
            Method::Autocorrelation {
                window: it.window,
                tau_err: it.tau_err
            }
        );
    }
    eprintln!("worst relative difference from emcee: {worst:.1e}");
}

#[test]
fn blocking_agrees_with_pyblock() {
    let doc = reference();
    for s in doc["series"].as_array().unwrap() {
        let file = s["file"].as_str().unwrap();
        let x = read_series(&root().join(file));
        let p = &s["pyblock"];
        let theirs = p["levels"].as_array().unwrap();
        let ours = blocking_levels(&x).unwrap();
        assert_eq!(ours.len(), theirs.len(), "{file}: number of levels");
        let mut worst = 0.0f64;
        for (o, t) in ours.iter().zip(theirs) {
            assert_eq!(o.level, u(&t["block"]), "{file}");
            assert_eq!(o.n_blocks, u(&t["ndata"]), "{file}: level {}", o.level);
            // Means are compared on the scale of the level's standard error (a mean near 0 has
            // no meaningful relative error).
            let mean_err = (o.mean - f(&t["mean"])).abs() / o.std_err;
            for r in [
                mean_err,
                rel(o.std_err, f(&t["std_err"])),
                rel(o.std_err_err, f(&t["std_err_err"])),
            ] {
                worst = worst.max(r);
                assert!(r <= BLOCK_RTOL, "{file}: level {}: {o:?} vs {t}", o.level);
            }
        }
        let opt = p["optimal_block"].as_u64().map(|k| k as usize);
        assert_eq!(optimal_block(&ours), opt, "{file}: optimal block");
        let b = blocking_estimate(&x).unwrap();
        if let (Some(k), Method::Blocking { level, plateau, .. }) = (opt, b.method) {
            assert!(plateau);
            assert_eq!(level, k);
            assert_eq!(b.sem, ours[k].std_err);
        }
        eprintln!("{file}: pyblock optimal block {opt:?}, worst relative difference {worst:.1e}");
    }
}
