//! A scene run above its explicit stability limit is detected and reported, never silently
//! wrong: the paper's dense scene (bench/paper_n1000) is stable at dt = 0.15 t_rot and blows up
//! within a few dozen steps at 0.5 t_rot (as YADE does, yade-facts.md), which rheodem reports as
//! a blow-up naming dt / t_rot, with exit code 1.

use std::path::Path;
use std::process::Command;

fn scene_with_dt(dir: &Path, factor: f64, steps: u64) -> std::path::PathBuf {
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
                format!("dt = {:?}", dt / 0.15 * factor)
            } else if l.starts_with("steps = ") {
                format!("steps = {steps}")
            } else {
                l.to_string()
            }
        })
        .collect::<Vec<_>>()
        .join("\n");
    std::fs::copy(root.join("initial.csv"), dir.join("initial.csv")).unwrap();
    let p = dir.join(format!("scene_{factor}.toml"));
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
