//! VTK output (`[run] vtk_every`) read back by a real VTK reader: `ci/check_vtk.py` reads
//! every frame with meshio and checks it against the run's own trajectory.csv (positions
//! wrapped into the cell, velocities, spins, interaction lines drawn to the periodic image,
//! the force parts, the ParaView collections and their times).
//!
//! The reader is the Python of `RHEODEM_PYTHON` (ci/test.sh makes a virtual environment with
//! meshio and sets it), else `python3`. Where neither has meshio the reader part is skipped with
//! a message, except under CI (`CI` set), where that is a failure.

use std::path::{Path, PathBuf};
use std::process::Command;

fn manifest(p: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(p)
}

#[test]
fn vtk_frames_read_back_with_meshio() {
    let dir = tempfile::tempdir().unwrap();
    let src = manifest("reference/small/r64_phi055_shear");
    for f in ["scene.toml", "initial.csv"] {
        std::fs::copy(src.join(f), dir.path().join(f)).unwrap();
    }
    let scene = std::fs::read_to_string(dir.path().join("scene.toml")).unwrap();
    let scene = scene
        .lines()
        .filter(|l| !l.starts_with("trajectory_every") && !l.starts_with("interactions_until"))
        .map(|l| match l {
            "[run]" => "[run]\ntrajectory_every = 200\nvtk_every = 200",
            l => l,
        })
        .collect::<Vec<_>>()
        .join("\n");
    std::fs::write(dir.path().join("scene.toml"), scene).unwrap();
    let out = dir.path().join("out");
    let st = Command::new(env!("CARGO_BIN_EXE_rheodem"))
        .arg("run")
        .arg(dir.path().join("scene.toml"))
        .arg("--out")
        .arg(&out)
        .arg("--quiet")
        .status()
        .unwrap();
    assert!(st.success());
    // Five frames (steps 0, 200, ..., 800 of 1000), three files each, and the collections.
    let frames = std::fs::read_to_string(out.join("vtk/frames.csv")).unwrap();
    assert_eq!(frames.lines().count(), 1 + 5, "{frames}");
    for what in ["spheres", "interactions", "cell"] {
        assert!(out.join(format!("vtk/{what}_000000800.vtu")).exists());
        assert!(out.join(format!("vtk/{what}.pvd")).exists());
    }
    let python = std::env::var("RHEODEM_PYTHON").unwrap_or_else(|_| "python3".into());
    let has_meshio = Command::new(&python)
        .args(["-c", "import meshio"])
        .status()
        .is_ok_and(|s| s.success());
    if !has_meshio {
        assert!(
            std::env::var_os("CI").is_none(),
            "{python} has no meshio under CI (ci/test.sh installs it)"
        );
        eprintln!(
            "vtk test: {python} has no meshio; reader check skipped (bash ci/test.sh runs it)"
        );
        return;
    }
    let o = Command::new(&python)
        .arg(manifest("ci/check_vtk.py"))
        .arg(&out)
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
    assert_eq!(String::from_utf8_lossy(&o.stdout).lines().count(), 5);
}

/// The numbers of the first `<DataArray>` after `<Points>`, as 3-vectors.
fn points_of(vtu: &str) -> Vec<[f64; 3]> {
    let after = &vtu[vtu.find("<Points>").expect("a <Points> element")..];
    let body = &after[after.find('>').unwrap() + 1..];
    let body = &body[body.find('>').unwrap() + 1..body.find("</DataArray>").unwrap()];
    let xs: Vec<f64> = body
        .split_whitespace()
        .map(|t| t.parse().expect("a number"))
        .collect();
    xs.chunks(3).map(|c| [c[0], c[1], c[2]]).collect()
}

/// Without a cell (`[cell] periodic = false`) the spheres are drawn where they are, never
/// wrapped, each interaction starts at its first sphere's position, and a run writes no cell
/// file nor `cell.pvd`.
#[test]
fn aperiodic_frames_are_not_wrapped_and_have_no_cell() {
    use rheodem::config::scene::Scene;
    let dir = tempfile::tempdir().unwrap();
    let src = manifest("reference/small/open24_cluster");
    std::fs::copy(src.join("initial.csv"), dir.path().join("initial.csv")).unwrap();
    let text = std::fs::read_to_string(src.join("scene.toml"))
        .unwrap()
        .replace("[run]", "[run]\nvtk_every = 500");
    std::fs::write(dir.path().join("scene.toml"), text).unwrap();
    let scene = Scene::from_file(&dir.path().join("scene.toml")).unwrap();
    let out = dir.path().join("out");
    rheodem::drive::run::run_scene(&scene, &out).unwrap();
    assert!(out.join("vtk/spheres_000001500.vtu").exists());
    assert!(out.join("vtk/interactions.pvd").exists());
    let names: Vec<String> = std::fs::read_dir(out.join("vtk"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().to_string())
        .collect();
    assert!(
        names.iter().all(|n| !n.starts_with("cell")),
        "no cell files: {names:?}"
    );
    let mut sim = scene.simulation(match scene.run.time_step {
        rheodem::config::scene::TimeStep::Fixed(dt) => dt,
        _ => unreachable!("the scene has a fixed dt"),
    });
    for _ in 0..1500 {
        sim.step().unwrap();
    }
    let spheres = rheodem::drive::vtk::spheres_vtu(&sim, sim.time);
    let drawn = points_of(&spheres);
    let pos: Vec<[f64; 3]> = sim.particles.pos.iter().map(|x| [x.x, x.y, x.z]).collect();
    assert_eq!(drawn, pos, "positions as they are");
    let (lo, hi) = pos.iter().fold((f64::MAX, f64::MIN), |(lo, hi), p| {
        (lo.min(p[0]), hi.max(p[0]))
    });
    assert!(hi - lo > 10.0, "the cluster spread ({lo}..{hi})");
    let lines = points_of(&rheodem::drive::vtk::interactions_vtu(&sim, sim.time));
    let pairs: Vec<_> = sim.live_interactions().map(|it| it.i as usize).collect();
    assert!(!pairs.is_empty());
    for (k, i) in pairs.iter().enumerate() {
        assert_eq!(lines[2 * k], pos[*i], "line {k} starts at its first sphere");
    }
}
