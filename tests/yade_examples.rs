//! YADE's own lubrication examples, exported with `yade_scripts/export.py`: rheodem runs each
//! committed export (`reference/yade_examples/NAME/scene.toml`) and is held to YADE's 1000 steps
//! of the same scene (`NAME/yade/`, made by `ci/regen_yade_examples.sh`) with the rule of
//! `tests/common/yade_examples.rs`: positions and stresses within 1e-8, relative, through each
//! example's strict window, and within 10 x YADE's own round-off divergence after it. No YADE
//! is needed; `tests/yade_export.rs` redoes the export and YADE's run live.

#[path = "common/yade_examples.rs"]
mod yade_examples;

use std::path::Path;

use rheodem::config::scene::Scene;

fn run(name: &str) {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("reference/yade_examples")
        .join(name);
    let scene = Scene::from_file(&dir.join("scene.toml")).expect("the committed export reads");
    let out = tempfile::tempdir().expect("tempdir");
    rheodem::drive::run::run_scene(&scene, out.path()).expect("rheodem runs the export");
    let strict = yade_examples::strict_until(name).expect("a strict window for every example");
    match yade_examples::check(&dir, &dir.join("yade"), out.path(), strict) {
        Ok(note) => eprintln!("{name}: {note}"),
        Err(e) => panic!("{name}: {e}"),
    }
    let n = yade_examples::check_bit_for_bit(&dir.join("yade"), out.path())
        .unwrap_or_else(|e| panic!("{name}: {e}"));
    eprintln!("{name}: {n} trajectory and timeseries values bit for bit");
}

#[test]
fn shear_flow_two_spheres() {
    run("shearFlowTwoSpheres");
}

#[test]
fn simple_shear_lubrication_compression() {
    run("SimpleShear_lubrication");
}
