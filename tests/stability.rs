//! A scene run above its explicit stability limit is detected and reported, never silently
//! wrong: the paper's dense scene (bench/paper_n1000) is stable at dt = 0.15 t_rot and blows up
//! within a few dozen steps at 0.5 t_rot (as it does in YADE 2023.02a), which rheodem reports as
//! a blow-up naming dt / t_rot, with exit code 1. The implicit integrator runs the same scene at
//! 0.5 t_rot and at 32 t_rot, which is 1.68 times the contact time t_contact = √(m/kn) of the
//! smallest sphere (the test computes the ratio from the scene and requires it above 1.5), and
//! is reported unstable, naming dt / t_contact, at 256 t_rot (13.4 t_contact). Measured on this
//! scene for 400 steps: stable up to 64 t_rot (3.4 t_contact), blown up at 128 t_rot.

use std::path::Path;
use std::process::Command;

fn scene_with_dt(dir: &Path, factor: f64, steps: u64) -> std::path::PathBuf {
    scene_with(dir, factor, steps, "leapfrog")
}

fn scene_with(dir: &Path, factor: f64, steps: u64, integrator: &str) -> std::path::PathBuf {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("bench/paper_n1000");
    let text = std::fs::read_to_string(root.join("scene.toml")).unwrap();
    let dt: f64 = text
        .lines()
        .find_map(|l| l.strip_prefix("dt = "))
        .unwrap()
        .parse()
        .unwrap();
    // The committed scene uses dt = 0.15 t_rot.
    let new = text
        .lines()
        .map(|l| {
            if l.starts_with("dt = ") {
                format!(
                    "dt = {:?}\nintegrator = \"{integrator}\"",
                    dt / 0.15 * factor
                )
            } else if l.starts_with("steps = ") {
                format!("steps = {steps}")
            } else {
                l.to_string()
            }
        })
        .collect::<Vec<_>>()
        .join("\n");
    std::fs::copy(root.join("initial.csv"), dir.join("initial.csv")).unwrap();
    let p = dir.join(format!("scene_{factor}_{integrator}.toml"));
    std::fs::write(&p, new).unwrap();
    p
}

#[test]
fn stable_at_015_t_rot_and_reported_unstable_at_05_t_rot() {
    let dir = tempfile::tempdir().unwrap();
    let bin = env!("CARGO_BIN_EXE_rheodem");
    let ok = Command::new(bin)
        .arg("run")
        .arg(scene_with_dt(dir.path(), 0.15, 150))
        .arg("--out")
        .arg(dir.path().join("a"))
        .arg("--quiet")
        .output()
        .unwrap();
    assert!(
        ok.status.success(),
        "{}",
        String::from_utf8_lossy(&ok.stderr)
    );
    let bad = Command::new(bin)
        .arg("run")
        .arg(scene_with_dt(dir.path(), 0.5, 150))
        .arg("--out")
        .arg(dir.path().join("b"))
        .arg("--quiet")
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&bad.stderr);
    assert_eq!(bad.status.code(), Some(1), "{err}");
    assert!(
        err.contains("the run blew up") && err.contains("dt / t_rot = 0.5"),
        "{err}"
    );
    let step: u64 = err
        .split("step ")
        .nth(1)
        .unwrap()
        .split(':')
        .next()
        .unwrap()
        .parse()
        .unwrap();
    assert!(step < 100, "detected early (step {step})");
    assert_eq!(err.lines().count(), 1);
}

fn run_quiet(scene: &Path, out: &Path) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_rheodem"))
        .arg("run")
        .arg(scene)
        .arg("--out")
        .arg(out)
        .arg("--quiet")
        .output()
        .unwrap()
}

/// dt / t_rot and dt / t_contact of the smallest sphere of the bench scene at `factor` t_rot,
/// from the scene's own radii and material: t_contact = √(m/kn) with kn = E r (two equal spheres).
fn contact_time_ratio(factor: f64) -> f64 {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("bench/paper_n1000");
    let scene = rheodem::config::scene::Scene::from_file(&root.join("scene.toml")).unwrap();
    let r = scene
        .spheres
        .iter()
        .map(|s| s.radius)
        .fold(f64::INFINITY, f64::min);
    let rho = scene.material.density;
    let m = 4. / 3. * std::f64::consts::PI * r.powi(3) * rho;
    let t_contact = (m / (scene.material.young * r)).sqrt();
    let t_rot = rheodem::config::packing::t_rot(r, rho, scene.fluid.eta, scene.fluid.eps);
    // The committed scene runs at 0.15 t_rot (scene_with scales its dt from there).
    let rheodem::config::scene::TimeStep::Fixed(dt) = scene.run.time_step else {
        panic!("the bench scene has a fixed dt");
    };
    assert!(
        (dt / t_rot - 0.15).abs() < 1e-3,
        "bench scene dt = {} t_rot",
        dt / t_rot
    );
    factor * t_rot / t_contact
}

#[test]
fn implicit_integrator_is_stable_where_the_leapfrog_is_not() {
    let dir = tempfile::tempdir().unwrap();
    let beyond_contact = contact_time_ratio(32.0);
    assert!(
        beyond_contact > 1.5,
        "32 t_rot is only {beyond_contact:.2} t_contact: the test would not exercise dt > t_contact"
    );
    for factor in [0.5, 32.0] {
        let o = run_quiet(
            &scene_with(dir.path(), factor, 150, "implicit"),
            &dir.path().join(format!("ok_{factor}")),
        );
        assert!(
            o.status.success(),
            "implicit at {factor} t_rot: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        let ts = std::fs::read_to_string(dir.path().join(format!("ok_{factor}/timeseries.csv")))
            .unwrap();
        assert!(ts.lines().count() >= 2, "recorded rows");
    }
    let bad = run_quiet(
        &scene_with(dir.path(), 256.0, 150, "implicit"),
        &dir.path().join("bad"),
    );
    let err = String::from_utf8_lossy(&bad.stderr);
    assert_eq!(bad.status.code(), Some(1), "{err}");
    assert!(
        err.contains("the run blew up") && err.contains("dt / t_contact = 13.4"),
        "{err}"
    );
    assert_eq!(err.lines().count(), 1);
}
