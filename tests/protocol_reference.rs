//! The protocol, step for step: for every point in `reference/protocol/NAME/` (derived scene and
//! initial cloud from `rheodem prepare`, YADE's run of them with `yade_scripts/rheology.py`),
//! rheodem's timeseries agrees with YADE's on every column to 1e-8 of the column's largest
//! magnitude over the whole run: compression, the switch at the same step, cell flips, shear.
//! `RHEODEM_PROTOCOL_REFERENCE_DIR=DIR` reads YADE's outputs from `DIR/NAME/yade/` (live CI).

use std::path::{Path, PathBuf};

use rheodem::config::scene::Scene;
use rheodem::drive::compare::{compare_tables, read_table, Tolerance};

#[test]
fn protocol_timeseries_agree_with_yade() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("reference/protocol");
    let mut points: Vec<PathBuf> = std::fs::read_dir(&root)
        .unwrap()
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.join("derived.toml").exists())
        .collect();
    points.sort();
    assert!(!points.is_empty());
    for p in points {
        let name = p.file_name().unwrap().to_string_lossy().to_string();
        let ydir = std::env::var_os("RHEODEM_PROTOCOL_REFERENCE_DIR")
            .map(|d| PathBuf::from(d).join(&name).join("yade"))
            .unwrap_or_else(|| p.join("yade"));
        let scene = Scene::from_file(&p.join("derived.toml")).unwrap();
        let out = tempfile::tempdir().unwrap();
        rheodem::drive::run::run_scene(&scene, out.path()).unwrap();
        let yade = read_table(&ydir.join("timeseries.csv")).unwrap();
        let ours = read_table(&out.path().join("timeseries.csv")).unwrap();
        let report = compare_tables(&yade, &ours, "yade", "rheodem").unwrap();
        let tol = Tolerance::column(1e-8);
        assert!(report.passes(&tol), "{name}:\n{}", report.table(&tol));
        let yrun: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(ydir.join("run.json")).unwrap()).unwrap();
        let orun: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(out.path().join("run.json")).unwrap())
                .unwrap();
        assert_eq!(
            yrun["switch_step"], orun["switch_step"],
            "{name}: switch step"
        );
    }
}
