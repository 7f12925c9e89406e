//! Sweeps as a user runs them: 6 points run in parallel and collect; a second call skips them;
//! a sweep killed with SIGKILL (the whole process group) resumes and gives the same flow curves;
//! the Slurm job-array script runs points with bash for given SLURM_ARRAY_TASK_ID values; bad
//! suspension and sweep files fail with one line naming the field and value, exit code 2.

use std::os::unix::process::CommandExt;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

const SWEEP: &str = "[sweep]\nphi = [0.40, 0.45]\ngdot_star = { from = 1.0e-3, to = 1.0e-2, count = 3, log = true }\njobs = 2\n\
[suspension]\nn = 60\nstokes = 7.0e-2\nseed = 5\n\
[protocol]\nstrain = 0.6\naverage_strain = 0.3\ncompression_gain = 4.0e-3\n";

fn bin() -> PathBuf {
    PathBuf::from(env!("CARGO_BIN_EXE_rheodem"))
}

fn flowcurves(dir: &Path) -> Vec<Vec<f64>> {
    let text = std::fs::read_to_string(dir.join("flowcurves.csv")).expect("flowcurves.csv");
    let mut lines = text.lines();
    assert_eq!(
        lines.next().unwrap(),
        "phi,gdot_star,eta_tau,eta_tau_sem,eta_p,eta_p_sem,mu,mu_sem,z,p_star,j,z_sem,phi_measured,reliable,n_replicas,p_star_sem,j_sem"
    );
    lines
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect()
}

fn sweep_file(dir: &Path) -> PathBuf {
    let p = dir.join("sweep.toml");
    std::fs::write(&p, SWEEP).unwrap();
    p
}

#[test]
fn sweep_runs_skips_and_collects() {
    let dir = tempfile::tempdir().unwrap();
    let sw = sweep_file(dir.path());
    let out = dir.path().join("points");
    let o = Command::new(bin())
        .arg("sweep")
        .arg(&sw)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let rows = flowcurves(&out);
    assert_eq!(rows.len(), 6);
    assert_eq!((rows[0][0], rows[0][1]), (0.40, 1.0e-3));
    assert_eq!((rows[5][0], rows[5][1]), (0.45, 1.0e-2));
    for r in &rows {
        assert!(r[2] > 0.0 && r[2].is_finite(), "eta_tau > 0: {r:?}");
        assert!(r[3] > 0.0, "with an error bar");
        assert_eq!(r[14], 3.0, "three replicas per point by default");
    }
    // Each point's error bar is its replicas' standard error (or their own, where larger).
    let point = out.join("phi_0.40000_gdot_1.0000e-3");
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(point.join("summary.json")).unwrap())
            .unwrap();
    let eta = &s["results"]["eta_tau"];
    let means: Vec<f64> = eta["replicas"]
        .as_array()
        .unwrap()
        .iter()
        .map(|e| e["mean"].as_f64().unwrap())
        .collect();
    assert_eq!(means.len(), 3);
    let m = means.iter().sum::<f64>() / 3.0;
    let se = (means.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / 2.0 / 3.0).sqrt();
    assert!((rows[0][2] - m).abs() <= 1e-12 * m, "mean of the replicas");
    assert!(
        rows[0][3] >= se * (1.0 - 1e-12),
        "error at least the replicas' SE"
    );
    for k in 0..3 {
        assert!(point.join(format!("replica_{k}/steady.json")).exists());
    }
    // Denser is more viscous at every rate.
    for k in 0..3 {
        assert!(rows[3 + k][2] > rows[k][2]);
    }
    let again = Command::new(bin())
        .arg("sweep")
        .arg(&sw)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&again.stdout);
    assert!(text.contains("0 point(s) run, 6 already done"), "{text}");
    assert_eq!(flowcurves(&out), rows);
}

#[test]
fn killed_sweep_resumes_to_the_same_flow_curves() {
    let dir = tempfile::tempdir().unwrap();
    let sw = sweep_file(dir.path());
    let whole = dir.path().join("whole");
    assert!(Command::new(bin())
        .arg("sweep")
        .arg(&sw)
        .arg("--out")
        .arg(&whole)
        .output()
        .unwrap()
        .status
        .success());

    let out = dir.path().join("killed");
    let mut child = Command::new(bin())
        .arg("sweep")
        .arg(&sw)
        .arg("--out")
        .arg(&out)
        .process_group(0)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let t0 = Instant::now();
    let done = |d: &Path| {
        std::fs::read_dir(d)
            .map(|r| {
                r.flatten()
                    .filter(|e| e.path().join("summary.json").exists())
                    .count()
            })
            .unwrap_or(0)
    };
    while done(&out) < 1 {
        assert!(t0.elapsed() < Duration::from_secs(120), "no point finished");
        std::thread::sleep(Duration::from_millis(20));
    }
    // SIGKILL the sweep and the points it is running.
    let pgid = child.id();
    assert!(Command::new("kill")
        .args(["-9", "--", &format!("-{pgid}")])
        .status()
        .unwrap()
        .success());
    let _ = child.wait();
    let finished = done(&out);
    assert!(finished < 6, "killed mid-sweep ({finished} points done)");
    let o = Command::new(bin())
        .arg("sweep")
        .arg(&sw)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(String::from_utf8_lossy(&o.stdout).contains(&format!("{finished} already done")));
    assert_eq!(
        flowcurves(&out),
        flowcurves(&whole),
        "same flow curves as the uninterrupted sweep"
    );
}

#[test]
fn slurm_array_script_runs_points_with_bash() {
    let dir = tempfile::tempdir().unwrap();
    let sw = sweep_file(dir.path());
    let out = dir.path().join("cluster");
    let o = Command::new(bin())
        .arg("sweep")
        .arg(&sw)
        .arg("--out")
        .arg(&out)
        .arg("--emit-slurm")
        .output()
        .unwrap();
    assert!(o.status.success());
    let script = out.join("sweep.slurm");
    let text = std::fs::read_to_string(&script).unwrap();
    assert!(text.contains("#SBATCH --array=0-5"));
    for task in [0, 4, 5] {
        let st = Command::new("bash")
            .arg(&script)
            .env("SLURM_ARRAY_TASK_ID", task.to_string())
            .status()
            .unwrap();
        assert!(st.success(), "array task {task}");
    }
    // A task whose point is done exits at once.
    let o = Command::new("bash")
        .arg(&script)
        .env("SLURM_ARRAY_TASK_ID", "4")
        .output()
        .unwrap();
    assert!(String::from_utf8_lossy(&o.stdout).contains("done already"));
    let c = Command::new(bin())
        .arg("collect")
        .arg(&out)
        .output()
        .unwrap();
    assert!(String::from_utf8_lossy(&c.stdout).contains("3 point(s)"));
    let rows = flowcurves(&out);
    assert_eq!(
        rows.iter().map(|r| (r[0], r[1])).collect::<Vec<_>>(),
        vec![(0.40, 1.0e-3), (0.45, 3.16227766017e-3), (0.45, 1.0e-2)]
    );
}

#[test]
fn bad_suspension_and_sweep_files_name_the_field() {
    let cases: &[(&str, &str, &str)] = &[
        ("run", "[suspension]\nn = 60\nphi = 0.5\n", "suspension.gdot_star = <missing>: is required"),
        ("run", "[suspension]\nn = 60\nphi = 1.5\ngdot_star = 1e-3\n", "suspension.phi = 1.5: must be in (0, 0.95]"),
        ("run", "[suspension]\nn = 60\nphi = 0.5\ngdot_star = 1e-3\nvolume_fraction = 3\n", "suspension.volume_fraction = 3: is not a known key"),
        ("run", "[suspension]\nn = 60\nphi = 0.5\ngdot_star = 1e-3\n[protocol]\nstrain = 2.0\naverage_strain = 3.0\n", "protocol.average_strain = 3: must be in (0, strain = 2]"),
        ("run", "[suspension]\nn = 60\nphi = 0.05\ngdot_star = 1e-3\n", "protocol.phi_init = 0.1: must be below suspension.phi = 0.05"),
        ("run", "[suspension]\nn = 60\nphi = 0.5\ngdot_star = nan\n", "suspension.gdot_star = nan: must be finite"),
        ("sweep", "[sweep]\nphi = []\ngdot_star = [1e-3]\n[suspension]\nn = 60\n", "sweep.phi = []: must not be empty"),
        ("sweep", "[sweep]\nphi = [0.5]\ngdot_star = { from = 0.0, to = 1e-2, count = 3, log = true }\n[suspension]\nn = 60\n", "sweep.gdot_star.from = 0: a log range needs from, to > 0"),
        ("sweep", "[sweep]\nphi = [0.5]\ngdot_star = [1e-3]\n[suspension]\nn = 60\nphi = 0.5\n", "suspension.phi = 0.5: is set by [sweep] phi; remove it"),
        ("sweep", "[sweep]\nphi = [0.5]\ngdot_star = [1e-3]\n[suspension]\nn = 60\nreplicas = 2\n", "suspension.replicas = 2: is set by [sweep] replicas; remove it"),
        ("sweep", "[sweep]\nphi = [0.5]\ngdot_star = [1e-3]\nreplicas = 0\n[suspension]\nn = 60\n", "sweep.replicas = 0: must be in 1..=1000"),
        ("run", "[suspension]\nn = 60\nphi = 0.5\ngdot_star = 1e-3\nreplicas = 0\n", "suspension.replicas = 0: must be in 1..=1000"),
        ("sweep", "[sweep]\nphi = [0.5]\ngdot_star = [1e-3]\njobs = 0\n[suspension]\nn = 60\n", "sweep.jobs = 0: must be in 1..=1024"),
    ];
    let dir = tempfile::tempdir().unwrap();
    for (k, (cmd, text, expect)) in cases.iter().enumerate() {
        let f = dir.path().join(format!("bad{k}.toml"));
        std::fs::write(&f, text).unwrap();
        let out = dir.path().join(format!("out{k}"));
        let o = Command::new(bin())
            .arg(cmd)
            .arg(&f)
            .arg("--out")
            .arg(&out)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{cmd} {text:?}: {err}");
        assert_eq!(err.lines().count(), 1, "one line: {err}");
        assert!(err.contains(expect), "expected {expect:?} in {err:?}");
        assert!(!err.contains("panicked"));
    }
}

/// The example sweep of the docs is a valid sweep of 6 points of 3 replicas, and the README's
/// default job is a point of 3 replicas.
#[test]
fn the_example_sweep_and_default_job_are_valid() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let sw = rheodem::drive::sweep::Sweep::from_file(&root.join("examples/sweep.toml")).unwrap();
    assert_eq!((sw.phi.len(), sw.gdot_star.len(), sw.replicas), (2, 3, 3));
    let s = rheodem::config::suspension::Suspension::from_file(
        &root.join("examples/default/suspension.toml"),
    )
    .unwrap();
    assert_eq!(s.spec.replicas, 3);
}

/// A campaign runs in slices: `--limit N` runs the first N points not yet done (φ-major), the
/// next call the next ones, leaving alone a point that another live sweep has claimed (its
/// `running.lock`) and taking over one whose claimant is gone; each summary names the commit
/// and the CPU time of its point.
#[test]
fn sweep_slices_with_limit_and_records_commit_and_cpu_time() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("sweep.toml");
    std::fs::write(
        &p,
        SWEEP
            .replace("strain = 0.6", "strain = 0.3")
            .replace("average_strain = 0.3", "average_strain = 0.15")
            .replace("count = 3", "count = 2"),
    )
    .unwrap();
    let out = dir.path().join("points");
    let slice = |limit: &str| {
        let o = Command::new(bin())
            .args(["sweep", "--limit", limit, "--out"])
            .arg(&out)
            .arg(&p)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        String::from_utf8_lossy(&o.stdout).to_string()
    };
    let done = || -> Vec<String> {
        let mut d: Vec<String> = std::fs::read_dir(&out)
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|d| d.join("summary.json").exists())
            .map(|d| d.file_name().unwrap().to_string_lossy().to_string())
            .collect();
        d.sort();
        d
    };
    // The first point is claimed by a live process (this test's).
    let first = out.join("phi_0.40000_gdot_1.0000e-3");
    std::fs::create_dir_all(&first).unwrap();
    std::fs::write(first.join("running.lock"), std::process::id().to_string()).unwrap();
    let text = slice("1");
    assert!(
        text.contains("1 point(s) run, 0 already done, 1 running in another sweep"),
        "{text}"
    );
    assert_eq!(done(), vec!["phi_0.40000_gdot_1.0000e-2".to_string()]);
    let s: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(out.join(&done()[0]).join("summary.json")).unwrap(),
    )
    .unwrap();
    let commit = s["commit"].as_str().expect("a commit");
    assert!(!commit.is_empty(), "{commit}");
    let cpu = s["cpu_seconds"].as_f64().expect("CPU seconds");
    assert!(cpu > 0.0 && cpu.is_finite(), "{cpu}");
    // Its claimant is gone (a process that has ended): the next slice takes it over.
    let mut gone = Command::new("true").spawn().unwrap();
    let gone_pid = gone.id();
    gone.wait().unwrap();
    std::fs::write(first.join("running.lock"), gone_pid.to_string()).unwrap();
    let rest = slice("10");
    assert!(
        rest.contains("3 point(s) run, 1 already done, 0 failed"),
        "{rest}"
    );
    assert_eq!(done().len(), 4);
    assert!(
        !first.join("running.lock").exists(),
        "the claim is released"
    );
    assert_eq!(flowcurves(&out).len(), 4);
}
