//! The `rheodem` binary as a user meets it: bad input gives one line naming the field and value
//! with exit code 2 and no panic; good input writes the agreed CSV; `compare` exits 1 on a
//! difference.

use std::path::{Path, PathBuf};

use assert_cmd::Command;

fn rheodem() -> Command {
    Command::cargo_bin("rheodem").expect("binary built")
}

fn manifest(p: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(p)
}

/// Every file in `tests/bad_cases/` starts with `# expect: MESSAGE`; running it must fail with
/// exit code 2 and a single stderr line containing MESSAGE.
#[test]
fn bad_cases_fail_with_one_line_naming_field_and_value() {
    let dir = manifest("tests/bad_cases");
    let mut files: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    files.sort();
    assert!(files.len() >= 10, "bad cases present");
    let out = tempfile::tempdir().unwrap();
    let mut failures = Vec::new();
    for f in &files {
        let text = std::fs::read_to_string(f).unwrap();
        let expect = text
            .lines()
            .next()
            .and_then(|l| l.strip_prefix("# expect: "))
            .unwrap_or_else(|| panic!("{} lacks a first line '# expect: …'", f.display()))
            .to_string();
        let o = rheodem()
            .args(["pair", f.to_str().unwrap(), "--out"])
            .arg(out.path().join("x.csv"))
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&o.stderr).to_string();
        let lines: Vec<_> = stderr.lines().collect();
        let ok = o.status.code() == Some(2)
            && lines.len() == 1
            && lines[0].contains(&expect)
            && !stderr.contains("panicked");
        if !ok {
            failures.push(format!(
                "{}: exit {:?}, stderr {:?}, expected {:?}",
                f.display(),
                o.status.code(),
                stderr,
                expect
            ));
        }
        assert!(
            !out.path().join("x.csv").exists(),
            "{}: no output on bad input",
            f.display()
        );
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn missing_case_file_is_exit_2() {
    rheodem()
        .args(["pair", "/nonexistent/case.toml", "--out", "/tmp/never.csv"])
        .assert()
        .code(2)
        .stderr(predicates::str::contains("/nonexistent/case.toml"));
}

#[test]
fn pair_writes_the_shared_columns() {
    let out = tempfile::tempdir().unwrap();
    let csv = out.path().join("o.csv");
    rheodem()
        .args([
            "pair",
            manifest("reference/pair/approach_slow_res0.toml")
                .to_str()
                .unwrap(),
            "--out",
        ])
        .arg(&csv)
        .assert()
        .success();
    let text = std::fs::read_to_string(&csv).unwrap();
    let header = text.lines().next().unwrap();
    assert!(header.starts_with("step,time,u,ue,contact,slip,normal_force_x,normal_force_y,normal_force_z,normal_contact_force_x"));
    assert!(header.ends_with("torque2_x,torque2_y,torque2_z"));
    assert_eq!(header.split(',').count(), 30);
    assert_eq!(text.lines().count(), 1201);
}

#[test]
fn compare_passes_on_identical_and_fails_on_perturbed() {
    let reference = manifest("reference/pair/approach_slow_res0.yade.csv");
    rheodem()
        .arg("compare")
        .arg(&reference)
        .arg(&reference)
        .assert()
        .success();

    let text = std::fs::read_to_string(&reference).unwrap();
    let mut lines: Vec<String> = text.lines().map(String::from).collect();
    // Perturb u (column 2) of one row (line 500, data row 499) by one part in 1e6.
    let mut f: Vec<String> = lines[500].split(',').map(String::from).collect();
    let u: f64 = f[2].parse().unwrap();
    f[2] = format!("{:?}", u * (1. + 1e-6));
    lines[500] = f.join(",");
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("perturbed.csv");
    std::fs::write(&p, lines.join("\n") + "\n").unwrap();
    rheodem()
        .arg("compare")
        .arg(&reference)
        .arg(&p)
        .assert()
        .code(1)
        .stdout(
            predicates::str::contains(
                "out of tolerance (rtol 1e-9) in 1 columns:\n  u: column error",
            )
            .and(predicates::str::contains("first at row 499")),
        );
    rheodem()
        .arg("compare")
        .arg(&reference)
        .arg(&p)
        .args(["--rtol", "1e-5"])
        .assert()
        .success();
    // 0 is bit for bit: one ulp in one row fails.
    let mut f: Vec<String> = lines[500].split(',').map(String::from).collect();
    f[2] = format!("{:?}", u.next_up());
    lines[500] = f.join(",");
    std::fs::write(&p, lines.join("\n") + "\n").unwrap();
    rheodem()
        .arg("compare")
        .arg(&reference)
        .arg(&p)
        .args(["--rtol", "0"])
        .assert()
        .code(1)
        .stdout(predicates::str::contains(
            "out of tolerance (bit for bit) in 1 columns:\n  u: 1 of the rows differ in their bits (first at row 499",
        ));
    rheodem()
        .arg("compare")
        .arg(&reference)
        .arg(&reference)
        .args(["--rtol", "0"])
        .assert()
        .success()
        .stdout(predicates::str::contains("agree (bit for bit)"));
    rheodem()
        .arg("compare")
        .arg(&reference)
        .arg(&reference)
        .arg("--rtol=-1")
        .assert()
        .code(2)
        .stderr(predicates::str::contains(
            "--rtol = -1: a tolerance is a number >= 0",
        ));
}

/// `--row-rtol` holds each row to its own magnitude: a row far below the column's peak that is
/// wrong by 1e-6 of itself passes the column error and fails the row error.
#[test]
fn compare_row_rtol_catches_small_rows() {
    let dir = tempfile::tempdir().unwrap();
    let r = dir.path().join("r.csv");
    let o = dir.path().join("o.csv");
    std::fs::write(&r, "step,f\n0,4000.0\n1,0.001\n").unwrap();
    std::fs::write(&o, "step,f\n0,4000.0\n1,0.001000001\n").unwrap();
    rheodem().arg("compare").arg(&r).arg(&o).assert().success();
    rheodem()
        .arg("compare")
        .arg(&r)
        .arg(&o)
        .args(["--row-rtol", "1e-9"])
        .assert()
        .code(1)
        .stdout(predicates::str::contains("row error 1.000e-6 at row 1"));
}

/// Where YADE recurses without end (an interaction that starts with a negative gap), rheodem
/// stops at once with a diagnostic and exit code 1.
#[test]
fn initial_overlap_stops_with_a_diagnostic_instead_of_looping() {
    let text = std::fs::read_to_string(manifest("reference/pair/periodic_shear_y_res0.toml"))
        .unwrap()
        .replace(
            "position = [5.0, 8.495, 5.0]",
            "position = [5.0, 8.505, 5.0]",
        );
    let dir = tempfile::tempdir().unwrap();
    let case = dir.path().join("overlap.toml");
    std::fs::write(&case, text).unwrap();
    rheodem()
        .arg("pair")
        .arg(&case)
        .arg("--out")
        .arg(dir.path().join("o.csv"))
        .timeout(std::time::Duration::from_secs(20))
        .assert()
        .code(1)
        .stderr(
            predicates::str::contains("step 0")
                .and(predicates::str::contains("no positive gap root")),
        );
}

use predicates::prelude::PredicateBooleanExt;

/// Malformed scene files and particle files: one line naming the field and value, exit 2.
#[test]
fn bad_scenes_fail_with_one_line() {
    let good_particles = "id,x,y,z,radius\n0,1.0,1.0,1.0,1.0\n1,4.0,1.0,1.0,1.0\n";
    let scene = |cell: &str, run: &str| {
        format!(
            "[cell]\n{cell}\n[material]\nyoung = 1.0\n[law]\ndetection_factor = 1.5\n[particles]\nfile = \"p.csv\"\n[run]\n{run}\n"
        )
    };
    let h = "h = [[20.0, 0.0, 0.0], [0.0, 20.0, 0.0], [0.0, 0.0, 20.0]]";
    let cases: Vec<(String, &str, &str)> = vec![
        (
            scene("", "dt = 0.01\nsteps = 10"),
            good_particles,
            "cell.h = <missing>: is required",
        ),
        (
            scene(&format!("{h}\nhomo_deform = 3"), "dt = 0.01\nsteps = 10"),
            good_particles,
            "cell.homo_deform = 3: must be 0, 1 or 2",
        ),
        (
            scene(h, "dt = -0.01\nsteps = 10"),
            good_particles,
            "run.dt = -0.01: must be > 0",
        ),
        (
            scene(h, "steps = 10"),
            good_particles,
            "run.dt = <missing>: give dt or a [run.timestepper] table",
        ),
        (
            scene(h, "dt = 0.01\nsteps = 0"),
            good_particles,
            "run.steps = <missing>: is required (>= 1)",
        ),
        (
            scene(h, "dt = 0.01\nsteps = 10\nintegrator = \"euler\""),
            good_particles,
            "run.integrator = \"euler\": must be \"leapfrog\", \"implicit\" or \"coupled\"",
        ),
        (
            scene(
                h,
                "dt = 0.01\nsteps = 10\nintegrator = \"coupled\"\n[coupled]\ngap_change = 0",
            ),
            good_particles,
            "coupled.gap_change = 0: must be in (0, 10]",
        ),
        (
            scene(
                h,
                "dt = 0.01\nsteps = 10\nintegrator = \"coupled\"\n[coupled]\ndt_min = 0.5",
            ),
            good_particles,
            "coupled.dt_min = 0.5: must be in (0, 1e-2], the first dt",
        ),
        (
            scene(h, "dt = 0.01\nsteps = 10\n[coupled]\nmax_newton = 3"),
            good_particles,
            "coupled = given with integrator = \"leapfrog\": is read only by integrator = \"coupled\"",
        ),
        (
            scene(h, "steps = 10\n[run.timestepper]\nmax_dt = 0.0"),
            good_particles,
            "run.timestepper.max_dt = 0: must be > 0",
        ),
        (
            scene(h, "steps = 10\n[run.timestepper]\nfirst_dt = -1e-3"),
            good_particles,
            "run.timestepper.first_dt = -0.001: must be > 0",
        ),
        (
            scene(h, "dt = 0.01\nsteps = 10\nsum_order = \"random\""),
            good_particles,
            "run.sum_order = \"random\": must be \"sorted\" or \"yade\"",
        ),
        (
            scene(h, "dt = 0.01\nsteps = 10\nverlet_dist = -0.5"),
            good_particles,
            "run.verlet_dist = -0.5: is read only with sum_order = \"yade\"",
        ),
        (
            scene(h, "dt = 0.01\nsteps = 10\nsum_order = \"yade\"\nverlet_dist = 0.0"),
            good_particles,
            "run.verlet_dist = 0: must be finite and non-zero",
        ),
        (
            scene(
                h,
                "dt = 0.01\nsteps = 10\nsum_order = \"yade\"\nintegrator = \"implicit\"",
            ),
            good_particles,
            "run.sum_order = \"yade\": needs integrator = \"leapfrog\" (YADE's own)",
        ),
        (
            scene(h, "dt = 0.01\nsteps = 10\nrecord = 3"),
            good_particles,
            "run.record = 3: is not a known key",
        ),
        (
            scene(
                "h = [[20.0, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, 20.0]]",
                "dt = 0.01\nsteps = 10",
            ),
            good_particles,
            "cell.h = det = 0: must have a positive volume",
        ),
        (
            scene(h, "dt = 0.01\nsteps = 10"),
            "id,x,y,radius\n0,1,1,1\n",
            "has no column `z`",
        ),
        (
            scene(h, "dt = 0.01\nsteps = 10"),
            "id,x,y,z,radius\n1,1,1,1,1\n",
            "line 2: id = 1, expected 0",
        ),
        (
            scene(h, "dt = 0.01\nsteps = 10"),
            "id,x,y,z,radius\n0,nan,1,1,1\n",
            "line 2: x = NaN must be finite",
        ),
        (
            scene(h, "dt = 0.01\nsteps = 10"),
            "id,x,y,z,radius\n0,1,1,1,-1\n",
            "line 2: radius = -1 must be > 0",
        ),
        (
            scene(
                "h = [[4.0, 0.0, 0.0], [0.0, 4.0, 0.0], [0.0, 0.0, 4.0]]",
                "dt = 0.01\nsteps = 10",
            ),
            good_particles,
            "must exceed twice the interaction range",
        ),
        (
            scene(h, "dt = 0.01\nsteps = 10"),
            "id,x,y,z,radius\n0,1.0,1.0,1.0,1.0\n1,2.5,1.0,1.0,1.0\n",
            "spheres 0 and 1 (lines 2 and 3) overlap by 5e-1 at the start",
        ),
        (
            scene(&format!("periodic = false\n{h}"), "dt = 0.01\nsteps = 10"),
            good_particles,
            "cell.h = [[20.0, 0.0, 0.0], [0.0, 20.0, 0.0], [0.0, 0.0, 20.0]]: is a property of \
             the periodic cell: an aperiodic scene (cell.periodic = false) has none; remove it",
        ),
        (
            scene("periodic = false\nflip = true", "dt = 0.01\nsteps = 10"),
            good_particles,
            "cell.flip = true: is a property of the periodic cell",
        ),
        (
            scene("periodic = false\nvel_grad = [[0.0, 1.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]]", "dt = 0.01\nsteps = 10"),
            good_particles,
            "cell.vel_grad = [[0.0, 1.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]]: is a property of the periodic cell",
        ),
        (
            scene("periodic = \"no\"", "dt = 0.01\nsteps = 10"),
            good_particles,
            "cell.periodic = \"no\"",
        ),
        (
            scene("periodic = false", "dt = 0.01\nsteps = 10"),
            "id,x,y,z,radius\n0,1.0,1.0,1.0,1.0\n1,2.5,1.0,1.0,1.0\n",
            "spheres 0 and 1 (lines 2 and 3) overlap by 5e-1 at the start",
        ),
        (
            scene(h, "dt = 0.01\nsteps = 10").replace("p.csv", "missing.csv"),
            good_particles,
            "particles.file = \"missing.csv\": no such file (looked for ",
        ),
    ];
    let dir = tempfile::tempdir().unwrap();
    for (k, (text, particles, expect)) in cases.iter().enumerate() {
        let d = dir.path().join(format!("s{k}"));
        std::fs::create_dir_all(&d).unwrap();
        std::fs::write(d.join("scene.toml"), text).unwrap();
        std::fs::write(d.join("p.csv"), particles).unwrap();
        let o = rheodem()
            .arg("run")
            .arg(d.join("scene.toml"))
            .arg("--out")
            .arg(d.join("out"))
            .arg("--quiet")
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr).to_string();
        assert_eq!(o.status.code(), Some(2), "case {k}: {err}");
        assert_eq!(err.lines().count(), 1, "case {k}: one line: {err}");
        assert!(
            err.contains(expect),
            "case {k}: expected {expect:?} in {err:?}"
        );
        assert!(!err.contains("panicked"));
    }
}

/// `rheodem run` never destroys work: into an output directory that holds an earlier run's
/// results it refuses (exit 2, one line naming `--resume` and `--force`) and leaves them as they
/// were; with `--force` it runs again; `--resume` and `--force` together are refused by the
/// command line.
#[test]
fn run_refuses_to_overwrite_results_unless_forced() {
    let scene = manifest("reference/small/chain3_shear/scene.toml");
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let run = |extra: &[&str]| {
        rheodem()
            .arg("run")
            .arg(&scene)
            .arg("--out")
            .arg(&out)
            .arg("--quiet")
            .args(extra)
            .output()
            .unwrap()
    };
    assert!(run(&[]).status.success());
    let first = std::fs::read_to_string(out.join("timeseries.csv")).unwrap();
    std::fs::write(out.join("timeseries.csv"), "kept\n").unwrap();
    let again = run(&[]);
    assert_eq!(again.status.code(), Some(2));
    let err = String::from_utf8_lossy(&again.stderr);
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    assert!(
        err.contains("holds the results of an earlier run (run.json)")
            && err.contains("--resume")
            && err.contains("--force"),
        "{err}"
    );
    assert_eq!(
        std::fs::read_to_string(out.join("timeseries.csv")).unwrap(),
        "kept\n"
    );
    // A checkpoint left by an interrupted run is named as such.
    std::fs::remove_file(out.join("run.json")).unwrap();
    std::fs::write(out.join("checkpoint.bin"), "x").unwrap();
    let err = String::from_utf8_lossy(&run(&[]).stderr).to_string();
    assert!(err.contains("the checkpoint of an unfinished run"), "{err}");
    std::fs::remove_file(out.join("checkpoint.bin")).unwrap();
    assert!(run(&["--force"]).status.success());
    assert_eq!(
        std::fs::read_to_string(out.join("timeseries.csv")).unwrap(),
        first
    );
    assert_eq!(run(&["--force", "--resume"]).status.code(), Some(2));
}

/// `collect` on a directory without any point exits 2 and writes nothing.
#[test]
fn collect_on_no_points_is_an_error() {
    let dir = tempfile::tempdir().unwrap();
    let o = rheodem().arg("collect").arg(dir.path()).output().unwrap();
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("no point directory with a summary.json"),
        "{err}"
    );
    assert!(!dir.path().join("flowcurves.csv").exists());
}

/// `-j`/`--threads` sets the threads of the parallel loops; the results are the same bits for
/// any number of them. 0 is refused by the command line.
#[test]
fn threads_option_leaves_results_unchanged() {
    let scene = manifest("reference/small/r64_phi055_shear/scene.toml");
    let dir = tempfile::tempdir().unwrap();
    let mut outputs = Vec::new();
    for j in ["1", "2"] {
        let out = dir.path().join(format!("j{j}"));
        rheodem()
            .args(["-j", j, "run"])
            .arg(&scene)
            .arg("--out")
            .arg(&out)
            .arg("--quiet")
            .assert()
            .success();
        outputs.push(std::fs::read(out.join("timeseries.csv")).unwrap());
    }
    assert_eq!(outputs[0], outputs[1]);
    rheodem()
        .args(["--threads", "0", "run"])
        .arg(&scene)
        .arg("--out")
        .arg(dir.path().join("j0"))
        .assert()
        .code(2);
}

/// A suspension that is not overdamped is run, with a warning that says so.
#[test]
fn a_large_stokes_number_is_warned_about() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("s.toml");
    std::fs::write(
        &file,
        "[suspension]\nn = 60\nphi = 0.4\ngdot_star = 1e-3\nstokes = 50\n",
    )
    .unwrap();
    rheodem()
        .arg("prepare")
        .arg(&file)
        .arg("--out")
        .arg(dir.path().join("p"))
        .assert()
        .success()
        .stderr(predicates::str::contains(
            "warning: suspension.stokes = 50: not << 1",
        ));
}

/// Too few spheres for the interaction range is an error about the user's `n` (not about the
/// derived scene's cell), with a number of spheres that is enough.
#[test]
fn too_few_spheres_names_n() {
    let dir = tempfile::tempdir().unwrap();
    let point = dir.path().join("point.toml");
    let write_point = |n: usize| {
        let text = format!("[suspension]\nn = {n}\nphi = 0.6\ngdot_star = 1e-3\nstokes = 7e-3\n");
        std::fs::write(&point, text).unwrap();
    };
    write_point(8);
    let o = rheodem()
        .arg("run")
        .arg(&point)
        .arg("--out")
        .arg(dir.path().join("out"))
        .arg("--quiet")
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr).to_string();
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.contains("n = 8: too few spheres"), "{err}");
    assert!(!err.contains("cell.h"), "{err}");
    let enough: usize = err
        .split("; n = ")
        .nth(1)
        .and_then(|rest| rest.split(' ').next())
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("a number of spheres in {err}"));
    write_point(enough);
    let o = rheodem()
        .arg("prepare")
        .arg(&point)
        .arg("--out")
        .arg(dir.path().join("prep"))
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

/// `--replicas` is for suspension files: on a scene file it is refused naming the option.
/// `collect` refuses a summary.json of another version, naming it.
#[test]
fn replicas_option_and_summary_versions() {
    let scene = manifest("reference/small/chain3_shear/scene.toml");
    let dir = tempfile::tempdir().unwrap();
    let o = rheodem()
        .arg("run")
        .arg(&scene)
        .arg("--out")
        .arg(dir.path().join("out"))
        .args(["--quiet", "--replicas", "3"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("--replicas = 3: is for suspension files"),
        "{err}"
    );
    let point = dir.path().join("sweep/phi_0.5_gdot_1e-3");
    std::fs::create_dir_all(&point).unwrap();
    std::fs::write(
        point.join("summary.json"),
        r#"{"eta_tau": 1.0, "engine": "rheodem 0.0.9"}"#,
    )
    .unwrap();
    let o = rheodem()
        .arg("collect")
        .arg(dir.path().join("sweep"))
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("version (none), written by rheodem 0.0.9")
            && err.contains("reads \"rheodem summary\" version 2"),
        "{err}"
    );
}

/// `[run.timestepper]` first_dt, default_dt and max_dt, as YADE's O.dt before the run,
/// GlobalStiffnessTimeStepper.defaultDt and maxDt: step 0 runs at first_dt; with no loaded
/// interaction the stepper falls back to default_dt; once interactions carry force its dt never
/// exceeds max_dt (here far below the stiffness limit, so it binds at every update).
#[test]
fn timestepper_first_default_and_max_dt() {
    let dir = tempfile::tempdir().unwrap();
    let run = |particles: &str, stepper: &str| -> Vec<f64> {
        std::fs::write(dir.path().join("p.csv"), particles).unwrap();
        let text = format!(
            "[cell]\nh = [[20.0, 0.0, 0.0], [0.0, 20.0, 0.0], [0.0, 0.0, 20.0]]\n[material]\nyoung = 1.0\ndensity = 1.0\n[law]\ndetection_factor = 1.5\n[particles]\nfile = \"p.csv\"\n[run]\nsteps = 4\n[run.timestepper]\n{stepper}\n"
        );
        std::fs::write(dir.path().join("s.toml"), text).unwrap();
        let out = dir.path().join("out");
        let st = rheodem()
            .args([
                "run",
                dir.path().join("s.toml").to_str().unwrap(),
                "--force",
                "--out",
            ])
            .arg(&out)
            .output()
            .unwrap();
        assert!(
            st.status.success(),
            "{}",
            String::from_utf8_lossy(&st.stderr)
        );
        let ts = std::fs::read_to_string(out.join("timeseries.csv")).unwrap();
        ts.lines()
            .skip(1)
            .map(|l| l.split(',').nth(2).unwrap().parse().unwrap())
            .collect()
    };
    // One sphere alone: no interaction, the fallback.
    let alone = "id,x,y,z,radius\n0,1.0,1.0,1.0,1.0\n";
    assert_eq!(
        run(alone, "first_dt = 3e-3\ndefault_dt = 2e-4"),
        [3e-3, 2e-4, 2e-4, 2e-4]
    );
    // A lubricated pair (gap 0.1): the stiffness limit is ~1, max_dt 1e-4 binds.
    let pair = "id,x,y,z,radius\n0,1.0,1.0,1.0,1.0\n1,3.1,1.0,1.0,1.0\n";
    assert_eq!(
        run(pair, "first_dt = 1e-5\nmax_dt = 1e-4"),
        [1e-5, 1e-4, 1e-4, 1e-4]
    );
    // Without max_dt the same pair's dt is the stiffness limit, far above it.
    let free = run(pair, "first_dt = 1e-5");
    assert_eq!(free[0], 1e-5);
    assert!(free[1] > 1e-2, "{free:?}");
}
