//! Nothing is lost when a run stops: an interrupted run (Ctrl-C, or SIGKILL of the process)
//! continued with `--resume` writes exactly the files of an uninterrupted run, byte for byte.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

const POINT: &str =
    "[suspension]\nn = 60\nphi = 0.45\ngdot_star = 1.0e-3\nstokes = 7.0e-2\nseed = 5\n\
[protocol]\nstrain = 0.6\naverage_strain = 0.3\ncompression_gain = 4.0e-3\n";

fn bin() -> PathBuf {
    PathBuf::from(env!("CARGO_BIN_EXE_rheodem"))
}

/// The same point sheared to strain 3: long enough (about a second) that a SIGKILL soon after
/// the first checkpoint finds the run still going, however fast the engine gets on this scene.
const LONG_POINT: &str =
    "[suspension]\nn = 60\nphi = 0.45\ngdot_star = 1.0e-3\nstokes = 7.0e-2\nseed = 5\n\
[protocol]\nstrain = 3.0\naverage_strain = 0.3\ncompression_gain = 4.0e-3\n";

fn write_point(dir: &Path) -> PathBuf {
    write_point_text(dir, POINT)
}

fn write_point_text(dir: &Path, text: &str) -> PathBuf {
    let p = dir.join("point.toml");
    std::fs::write(&p, text).unwrap();
    p
}

fn read(p: &Path) -> String {
    std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

fn uninterrupted(dir: &Path) -> PathBuf {
    uninterrupted_point(dir, POINT)
}

fn uninterrupted_point(dir: &Path, text: &str) -> PathBuf {
    let point = write_point_text(dir, text);
    let out = dir.join("whole");
    let st = Command::new(bin())
        .arg("run")
        .arg(&point)
        .arg("--out")
        .arg(&out)
        .arg("--quiet")
        .status()
        .unwrap();
    assert!(st.success());
    out
}

fn same_outputs(a: &Path, b: &Path) {
    assert_eq!(
        read(&a.join("timeseries.csv")),
        read(&b.join("timeseries.csv")),
        "timeseries identical"
    );
    let sa: serde_json::Value = serde_json::from_str(&read(&a.join("summary.json"))).unwrap();
    let sb: serde_json::Value = serde_json::from_str(&read(&b.join("summary.json"))).unwrap();
    assert_eq!(sa["results"], sb["results"], "same results, bit for bit");
    assert!(sa["results"]["eta_tau"]["mean"].is_f64());
    assert!(
        !b.join("checkpoint.bin").exists(),
        "checkpoint removed once finished"
    );
}

/// Run the point `text` uninterrupted, then again interrupted by the flag after `after_ms` and
/// resumed; checks that the second was interrupted, that the two end with the same outputs,
/// and returns both output directories.
fn interrupted_then_resumed(dir: &Path, text: &str, after_ms: u64) -> (PathBuf, PathBuf) {
    let whole = uninterrupted_point(dir, text);
    let point = write_point_text(dir, text);
    let out = dir.join("parts");
    let flag = Arc::new(AtomicBool::new(false));
    let setter = flag.clone();
    let t = std::thread::spawn(move || {
        std::thread::sleep(Duration::from_millis(after_ms));
        setter.store(true, Ordering::SeqCst);
    });
    let opts = rheodem::drive::run::RunOptions {
        progress: false,
        checkpoint_seconds: 0.0,
        resume: false,
        interrupt: Some(flag),
        ..Default::default()
    };
    let first = rheodem::drive::point::run_point(&point, &out, &opts).unwrap();
    t.join().unwrap();
    assert!(first.interrupted, "stopped by the flag");
    assert!(out.join("checkpoint.bin").exists());
    let resumed = rheodem::drive::point::run_point(
        &point,
        &out,
        &rheodem::drive::run::RunOptions {
            resume: true,
            ..Default::default()
        },
    )
    .unwrap();
    assert!(!resumed.interrupted);
    same_outputs(&whole, &out);
    (whole, out)
}

#[test]
fn interrupted_then_resumed_equals_uninterrupted() {
    let dir = tempfile::tempdir().unwrap();
    // The long point (about 0.7 s here): the flag, raised after 0.1 s, finds it running.
    interrupted_then_resumed(dir.path(), LONG_POINT, 100);
}

/// The coupled integrator resumes bit for bit too: its next dt, its settings and its counters
/// are in the checkpoint, and so is the protocol's switch from YADE's leapfrog (the
/// compression's) to the coupled one.
#[test]
fn coupled_integrator_interrupted_then_resumed_equals_uninterrupted() {
    let text = format!("{LONG_POINT}integrator = \"coupled\"\n");
    let dir = tempfile::tempdir().unwrap();
    let (whole, out) = interrupted_then_resumed(dir.path(), &text, 150);
    let run = |d: &Path| -> serde_json::Value {
        serde_json::from_str(&read(&d.join("run.json"))).unwrap()
    };
    assert_eq!(run(&whole)["coupled"], run(&out)["coupled"]);
    assert!(run(&out)["coupled"]["dt_max_used"].as_f64().unwrap() > 0.0);
}

/// `rheodem [global] run POINT --out OUT` with checkpoints every 0.12 s, killed with SIGKILL
/// `linger_ms` after `OUT/checkpoint` appeared; asserts it had not finished.
fn kill_after_checkpoint(
    point: &Path,
    out: &Path,
    global: &[&str],
    checkpoint: &str,
    linger_ms: u64,
) {
    let mut child = Command::new(bin())
        .args(global)
        .arg("run")
        .arg(point)
        .arg("--out")
        .arg(out)
        .args(["--quiet", "--checkpoint-minutes", "0.002"])
        .spawn()
        .unwrap();
    let t0 = Instant::now();
    while !out.join(checkpoint).exists() {
        assert!(
            t0.elapsed() < Duration::from_secs(60),
            "no checkpoint appeared"
        );
        std::thread::sleep(Duration::from_millis(5));
    }
    std::thread::sleep(Duration::from_millis(linger_ms));
    child.kill().unwrap(); // SIGKILL
    assert!(!child.wait().unwrap().success(), "killed before finishing");
    assert!(!out.join("summary.json").exists());
}

#[test]
fn killed_with_sigkill_then_resumed_equals_uninterrupted() {
    let dir = tempfile::tempdir().unwrap();
    let whole = uninterrupted_point(dir.path(), LONG_POINT);
    let point = write_point_text(dir.path(), LONG_POINT);
    let out = dir.path().join("killed");
    kill_after_checkpoint(&point, &out, &[], "checkpoint.bin", 50);
    let st = Command::new(bin())
        .arg("run")
        .arg(&point)
        .arg("--out")
        .arg(&out)
        .args(["--quiet", "--resume"])
        .status()
        .unwrap();
    assert!(st.success());
    same_outputs(&whole, &out);
}

/// A checkpoint of another layout (or not a checkpoint at all) is refused with a one-line error
/// naming the file and the formats, exit 2, instead of being misread.
#[test]
fn a_checkpoint_of_another_format_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    // A finished run leaves what a resume reads besides the checkpoint (the derived scene).
    let out = uninterrupted(dir.path());
    let point = write_point(dir.path());
    for (content, expect) in [
        (&b"rheodem checkpoint format 1\n\0\0\0\0"[..], "format 1"),
        (
            &b"rheodem checkpoint format 5 written by rheodem 0.0.1\n\0\0"[..],
            "written by rheodem 0.0.1 in checkpoint format 5",
        ),
        (&b"\x07\0\0\0garbage"[..], "not a rheodem checkpoint"),
    ] {
        std::fs::write(out.join("checkpoint.bin"), content).unwrap();
        let o = Command::new(bin())
            .arg("run")
            .arg(&point)
            .arg("--out")
            .arg(&out)
            .args(["--quiet", "--resume"])
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(2));
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains("checkpoint.bin"), "{err}");
        assert!(err.contains(expect), "{err}");
        assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    }
}

/// A point of three replicas killed with SIGKILL while its replicas run (some finished, some
/// checkpointed, perhaps one not started) continues with `--resume` to the summary of an
/// uninterrupted run: the finished replicas are kept, the others resumed or started.
#[test]
fn killed_replicas_resume_to_the_same_summary() {
    let dir = tempfile::tempdir().unwrap();
    let text = POINT
        .replace("seed = 5\n", "seed = 5\nreplicas = 3\n")
        .replace("strain = 0.6", "strain = 1.5");
    let whole = uninterrupted_point(dir.path(), &text);
    let point = write_point_text(dir.path(), &text);
    let out = dir.path().join("killed");
    kill_after_checkpoint(&point, &out, &["-j", "2"], "replica_0/checkpoint.bin", 30);
    // Without --resume the directory is refused: it holds an unfinished replica.
    let o = Command::new(bin())
        .arg("run")
        .arg(&point)
        .arg("--out")
        .arg(&out)
        .arg("--quiet")
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("replica_0/"));
    let st = Command::new(bin())
        .arg("run")
        .arg(&point)
        .arg("--out")
        .arg(&out)
        .args(["--quiet", "--resume"])
        .status()
        .unwrap();
    assert!(st.success());
    let s = |d: &Path| -> serde_json::Value {
        serde_json::from_str(&read(&d.join("summary.json"))).unwrap()
    };
    assert_eq!(s(&whole)["results"], s(&out)["results"]);
    assert_eq!(s(&out)["replicas"], 3);
    for k in 0..3 {
        let r = format!("replica_{k}/timeseries.csv");
        assert_eq!(read(&whole.join(&r)), read(&out.join(&r)), "{r}");
    }
}

/// An aperiodic scene (`[cell] periodic = false`: no cell, the neighbour list over the spheres'
/// bounding box) stopped by the flag and resumed writes the files of an uninterrupted run, byte
/// for byte: timeseries, trajectory, interaction changes and VTK frames.
#[test]
fn aperiodic_scene_interrupted_then_resumed_equals_uninterrupted() {
    use rheodem::config::scene::Scene;
    let dir = tempfile::tempdir().unwrap();
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("reference/small/open24_cluster");
    std::fs::copy(src.join("initial.csv"), dir.path().join("initial.csv")).unwrap();
    let text: String = read(&src.join("scene.toml"))
        .lines()
        .map(|l| match l.split(" = ").next() {
            Some("steps") => "steps = 100000".to_string(),
            Some("record_every") => "record_every = 100".to_string(),
            Some("trajectory_every") => "trajectory_every = 5000\nvtk_every = 20000".to_string(),
            Some("interactions_until") => "interactions_until = 100000".to_string(),
            _ => l.to_string(),
        })
        .collect::<Vec<_>>()
        .join("\n");
    std::fs::write(dir.path().join("scene.toml"), text).unwrap();
    let scene = Scene::from_file(&dir.path().join("scene.toml")).unwrap();
    assert!(!scene.cell.periodic);
    let (whole, parts) = whole_and_resumed(&scene, dir.path(), 30);
    for f in [
        "timeseries.csv",
        "trajectory.csv",
        "interactions.csv",
        "vtk/spheres_000080000.vtu",
        "vtk/interactions_000080000.vtu",
        "vtk/spheres.pvd",
    ] {
        assert_eq!(read(&whole.join(f)), read(&parts.join(f)), "{f} identical");
    }
    assert!(
        !parts.join("vtk/cell.pvd").exists(),
        "no cell, no cell file"
    );
}

/// With `sum_order = "yade"` the emulated YADE collider and container are part of the state: an
/// export of YADE's `SimpleShear_lubrication.py` (500 spheres under compression, the collider
/// running every step) stopped by the flag and resumed writes the files of an uninterrupted run,
/// byte for byte.
#[test]
fn yade_order_scene_interrupted_then_resumed_equals_uninterrupted() {
    use rheodem::config::scene::{Scene, SumOrder};
    let dir = tempfile::tempdir().unwrap();
    let src = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("reference/yade_examples/SimpleShear_lubrication");
    std::fs::copy(src.join("particles.csv"), dir.path().join("particles.csv")).unwrap();
    let text: String = read(&src.join("scene.toml"))
        .lines()
        .map(|l| match l.split(" = ").next() {
            Some("steps") => "steps = 400".to_string(),
            Some("trajectory_every") => "trajectory_every = 50".to_string(),
            _ => l.to_string(),
        })
        .collect::<Vec<_>>()
        .join("\n");
    std::fs::write(dir.path().join("scene.toml"), text).unwrap();
    let scene = Scene::from_file(&dir.path().join("scene.toml")).unwrap();
    assert!(matches!(scene.run.sum_order, SumOrder::Yade { .. }));
    let (whole, parts) = whole_and_resumed(&scene, dir.path(), 100);
    for f in ["timeseries.csv", "trajectory.csv"] {
        assert_eq!(
            read(&whole.join(f)),
            read(&parts.join(f)),
            "{f} of the resumed run"
        );
    }
}

/// `scene` run whole into `DIR/whole`, and into `DIR/parts` stopped by the flag after
/// `after_ms` (a checkpoint written) then resumed to the end: the two output directories.
fn whole_and_resumed(
    scene: &rheodem::config::scene::Scene,
    dir: &Path,
    after_ms: u64,
) -> (PathBuf, PathBuf) {
    use rheodem::drive::run::{run_scene_with, RunOptions};
    let quiet = || RunOptions {
        checkpoint_seconds: 0.0,
        ..Default::default()
    };
    let whole = dir.join("whole");
    assert!(!run_scene_with(scene, &whole, &quiet()).unwrap().interrupted);
    let parts = dir.join("parts");
    let flag = Arc::new(AtomicBool::new(false));
    let setter = flag.clone();
    let t = std::thread::spawn(move || {
        std::thread::sleep(Duration::from_millis(after_ms));
        setter.store(true, Ordering::SeqCst);
    });
    let interrupt = RunOptions {
        interrupt: Some(flag),
        ..quiet()
    };
    let first = run_scene_with(scene, &parts, &interrupt).unwrap();
    t.join().unwrap();
    assert!(first.interrupted, "stopped by the flag");
    assert!(parts.join("checkpoint.bin").exists());
    let resume = RunOptions {
        resume: true,
        ..quiet()
    };
    let resumed = run_scene_with(scene, &parts, &resume).unwrap();
    assert!(!resumed.interrupted && resumed.resumed_from > 0);
    (whole, parts)
}
