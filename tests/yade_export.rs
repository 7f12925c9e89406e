//! `yade_scripts/export.py` live, with Debian's yade (skipped, with a message, where `yade` is not
//! installed; CI's live part installs it and runs this test):
//!
//! 1. YADE's `shearFlowTwoSpheres.py` and `SimpleShear_lubrication.py` (the copies in
//!    `reference/yade_examples/NAME/`, as Debian ships them) are exported, the export is checked
//!    to be the committed one byte for byte, both engines run its 1000 steps (`yade -n -x
//!    yade_scripts/run.py` and rheodem), and they must agree by the rule of
//!    `tests/common/yade_examples.rs` (1e-8 relative through each example's strict window). The
//!    live YADE outputs must also be the committed ones bit for bit.
//! 2. Bad input: a script with a box and a facet, and one with another law and the default
//!    damping, give one stderr line per offending item, exit 2, and write nothing.
//! 3. `ci/scgeom6d_identity.py`: YADE's numbers are the same with Ig2_Sphere_Sphere_ScGeom6D as
//!    with Ig2_Sphere_Sphere_ScGeom, which the export relies on.
//! 4. An `O.save` file of SimpleShear_lubrication.py exports as the script does.
//! 5. YADE's `checkLubrication.py` and `checkLubricationWithRoughness.py` pass their own check in
//!    YADE, and export to the committed files byte for byte.
//! 6. A script with three materials (two in `O.materials`, one given to `utils.sphere` only)
//!    exports as three `[[materials]]` and a `material` column, and both engines run the export
//!    to the same numbers (every column within 1e-12 of its scale over 400 steps; measured:
//!    below 1e-15).
//!
//! Every YADE run goes through `ci/yade_guard.py`. `RHEODEM_LIVE_YADE_TESTS=0` skips the test too.

#[path = "common/yade_examples.rs"]
mod yade_examples;

use std::path::{Path, PathBuf};
use std::process::Command;

use rheodem::config::scene::Scene;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn have_yade() -> bool {
    if std::env::var("RHEODEM_LIVE_YADE_TESTS").as_deref() == Ok("0") {
        eprintln!(
            "yade_export: skipped, RHEODEM_LIVE_YADE_TESTS=0 (ci/test.sh runs it in its live part)"
        );
        return false;
    }
    let found = Command::new("yade")
        .arg("--version")
        .output()
        .map(|o| o.status.success())
        .unwrap_or(false);
    if !found {
        eprintln!("yade_export: skipped, `yade` is not installed (apt-get install yade)");
    }
    found
}

/// Runs `yade -n -x ARGS` in `cwd` under the guard; (exit status, stdout, stderr).
fn guarded_yade(cwd: &Path, env: &[(&str, String)], args: &[&str]) -> (i32, String, String) {
    let logs = tempfile::tempdir().expect("tempdir");
    let (out, err) = (logs.path().join("stdout"), logs.path().join("stderr"));
    let mut cmd = Command::new("python3");
    cmd.current_dir(cwd)
        .arg(root().join("ci/yade_guard.py"))
        .args(["--timeout", "600", "--log"])
        .arg(logs.path().join("guard.log"))
        .arg("--stdout")
        .arg(&out)
        .arg("--stderr")
        .arg(&err)
        .args(["--", "yade", "-n", "-x"])
        .args(args);
    for (k, v) in env {
        cmd.env(k, v);
    }
    let status = cmd.output().expect("python3 runs the guard").status;
    let read = |p: &Path| std::fs::read_to_string(p).unwrap_or_default();
    (status.code().unwrap_or(-1), read(&out), read(&err))
}

/// The export in `export/` run by YADE (`yade_scripts/run.py`, into `work/yade`) and by
/// rheodem (`scene`, read from it, into `work/rheodem`): the two output folders.
fn run_in_both(work: &Path, export: &Path, scene: &Scene, name: &str) -> (PathBuf, PathBuf) {
    let yade_out = work.join("yade");
    let run = root().join("yade_scripts/run.py");
    let (code, out, err) = guarded_yade(
        work,
        &[],
        &[
            path(&run),
            path(&export.join("scene.toml")),
            path(&yade_out),
        ],
    );
    assert_eq!(code, 0, "{name}: YADE's run failed\n{out}\n{err}");
    let ours = work.join("rheodem");
    rheodem::drive::run::run_scene(scene, &ours).expect("rheodem runs the export");
    (yade_out, ours)
}

fn path(p: &Path) -> &str {
    p.to_str().expect("utf-8 path")
}

fn example(name: &str) {
    let dir = root().join("reference/yade_examples").join(name);
    let work = tempfile::tempdir().expect("tempdir");
    let export = work.path().join("export");
    let script = dir.join(format!("{name}.py"));
    let table = dir.join("params.table");
    let env: Vec<(&str, String)> = if table.exists() {
        vec![("YADE_BATCH", format!("{}:2", path(&table)))]
    } else {
        vec![]
    };
    let exporter = root().join("yade_scripts/export.py");
    let (code, out, err) = guarded_yade(
        work.path(),
        &env,
        &[
            path(&exporter),
            path(&script),
            path(&export),
            "--steps",
            "1000",
            "--trajectory-every",
            "111",
        ],
    );
    assert_eq!(code, 0, "{name}: export failed\n{out}\n{err}");
    for f in ["scene.toml", "particles.csv", "pyrunners.txt", "notes.txt"] {
        let live = std::fs::read(export.join(f)).expect("export wrote it");
        let committed = std::fs::read(dir.join(f)).expect("committed");
        assert!(
            live == committed,
            "{name}: the live export's {f} differs from the committed one"
        );
    }
    let scene = Scene::from_file(&export.join("scene.toml")).expect("rheodem reads the export");
    let (yade_out, ours) = run_in_both(work.path(), &export, &scene, name);
    let strict = yade_examples::strict_until(name).expect("a strict window");
    match yade_examples::check(&dir, &yade_out, &ours, strict) {
        Ok(note) => eprintln!("{name}: {note}"),
        Err(e) => panic!("{name}: {e}"),
    }
    let n = yade_examples::check_bit_for_bit(&yade_out, &ours)
        .unwrap_or_else(|e| panic!("{name}: {e}"));
    eprintln!("{name}: {n} trajectory and timeseries values bit for bit");
    for f in ["timeseries.csv", "trajectory.csv"] {
        let live = std::fs::read(yade_out.join(f)).expect("YADE wrote it");
        let committed = std::fs::read(dir.join("yade").join(f)).expect("committed");
        assert!(
            live == committed,
            "{name}: live YADE's {f} differs from the committed reference"
        );
    }
}

#[test]
fn shear_flow_two_spheres() {
    if have_yade() {
        example("shearFlowTwoSpheres");
    }
}

#[test]
fn simple_shear_lubrication() {
    if have_yade() {
        example("SimpleShear_lubrication");
    }
}

/// YADE's checks of the law (`reference/yade_examples/NAME/`, as Debian ships them): YADE passes
/// each as it is (exit 0; a failing `check()` exits 1), and the live export is the committed one
/// byte for byte (`python/tests/test_yade_checks.py` runs that export with the script's
/// `check()`).
fn yade_check(name: &str) {
    let dir = root().join("reference/yade_examples").join(name);
    let work = tempfile::tempdir().expect("tempdir");
    let script = dir.join(format!("{name}.py"));
    let (code, out, err) = guarded_yade(work.path(), &[], &[path(&script)]);
    assert_eq!(code, 0, "{name}: YADE fails its own check\n{out}\n{err}");
    let export = work.path().join("export");
    let exporter = root().join("yade_scripts/export.py");
    let (code, out, err) = guarded_yade(
        work.path(),
        &[],
        &[path(&exporter), path(&script), path(&export)],
    );
    assert_eq!(code, 0, "{name}: export failed\n{out}\n{err}");
    for f in ["scene.toml", "particles.csv", "pyrunners.txt", "notes.txt"] {
        let live = std::fs::read(export.join(f)).expect("export wrote it");
        let committed = std::fs::read(dir.join(f)).expect("committed");
        assert!(
            live == committed,
            "{name}: the live export's {f} differs from the committed one"
        );
    }
}

#[test]
fn check_lubrication() {
    if have_yade() {
        yade_check("checkLubrication");
    }
}

#[test]
fn check_lubrication_with_roughness() {
    if have_yade() {
        yade_check("checkLubricationWithRoughness");
    }
}

fn refused(case: &str, expected: &[&str]) {
    let work = tempfile::tempdir().expect("tempdir");
    let out = work.path().join("out");
    let script = root()
        .join("tests/yade_export_cases")
        .join(format!("{case}.py"));
    let exporter = root().join("yade_scripts/export.py");
    let (code, stdout, stderr) = guarded_yade(
        work.path(),
        &[],
        &[path(&exporter), path(&script), path(&out)],
    );
    assert_eq!(code, 2, "{case}: exit status\n{stdout}\n{stderr}");
    let lines: Vec<&str> = stderr
        .lines()
        .filter(|l| l.starts_with("export.py: cannot port: "))
        .collect();
    assert_eq!(
        lines.len(),
        expected.len(),
        "{case}: one line per offending item, got\n{}",
        lines.join("\n")
    );
    for (want, got) in expected.iter().zip(&lines) {
        assert!(
            got.contains(want),
            "{case}: expected a line with {want:?}, got {got:?}"
        );
    }
    assert!(
        stderr.contains(&format!(
            "export.py: {} item(s) cannot be ported",
            expected.len()
        )),
        "{case}: the closing count\n{stderr}"
    );
    assert!(!out.exists(), "{case}: nothing may be written");
}

#[test]
fn unsupported_shapes_are_refused() {
    if have_yade() {
        refused(
            "box_and_facet",
            &[
                "bound functor Bo1_Box_Aabb",
                "bound functor Bo1_Facet_Aabb",
                "geometry functor Ig2_Facet_Sphere_ScGeom",
                "shape Box on body 2",
                "shape Facet on body 3",
            ],
        );
    }
}

#[test]
fn unsupported_law_is_refused() {
    if have_yade() {
        refused(
            "other_law",
            &[
                "physics functor Ip2_FrictMat_FrictMat_FrictPhys",
                "law functor Law2_ScGeom_FrictPhys_CundallStrack",
                "NewtonIntegrator.damping = 0.2",
            ],
        );
    }
}

#[test]
fn scgeom6d_gives_yade_the_same_numbers() {
    if !have_yade() {
        return;
    }
    let work = tempfile::tempdir().expect("tempdir");
    let check = root().join("ci/scgeom6d_identity.py");
    for scene in ["chain3_shear", "lattice64_contact_roll_twist"] {
        let toml = root()
            .join("reference/small")
            .join(scene)
            .join("scene.toml");
        let (code, out, err) = guarded_yade(work.path(), &[], &[path(&check), path(&toml), "300"]);
        assert_eq!(
            code, 0,
            "{scene}: ScGeom6D changed YADE's numbers\n{out}\n{err}"
        );
        assert!(
            out.contains("identical bit for bit over 300 steps"),
            "{out}"
        );
    }
}

/// An `O.save` file exports as the script that made it: the same particle file, the same scene
/// but for the header line naming the input.
#[test]
fn saved_simulation_exports_like_its_script() {
    if !have_yade() {
        return;
    }
    let name = "SimpleShear_lubrication";
    let dir = root().join("reference/yade_examples").join(name);
    let work = tempfile::tempdir().expect("tempdir");
    let saver = work.path().join("save.py");
    std::fs::write(
        &saver,
        "import sys\n\
         type(O).run = lambda self, *a, **k: None\n\
         exec(compile(open(sys.argv[1]).read(), sys.argv[1], 'exec'), globals())\n\
         O.save(sys.argv[2])\n",
    )
    .expect("write");
    let saved = work.path().join("saved.yade.gz");
    let script = dir.join(format!("{name}.py"));
    let (code, out, err) = guarded_yade(
        work.path(),
        &[],
        &[path(&saver), path(&script), path(&saved)],
    );
    assert_eq!(code, 0, "O.save failed\n{out}\n{err}");
    let export = work.path().join("export");
    let exporter = root().join("yade_scripts/export.py");
    let (code, out, err) = guarded_yade(
        work.path(),
        &[],
        &[
            path(&exporter),
            path(&saved),
            path(&export),
            "--steps",
            "1000",
            "--trajectory-every",
            "111",
        ],
    );
    assert_eq!(code, 0, "export of the saved file failed\n{out}\n{err}");
    let read = |p: PathBuf| std::fs::read_to_string(p).expect("read");
    assert_eq!(
        read(export.join("particles.csv")),
        read(dir.join("particles.csv"))
    );
    let body = |t: String| t.lines().skip(1).collect::<Vec<_>>().join("\n");
    assert_eq!(
        body(read(export.join("scene.toml"))),
        body(read(dir.join("scene.toml")))
    );
}

#[test]
fn several_materials_export_and_run() {
    if !have_yade() {
        return;
    }
    use rheodem::drive::compare::{compare_column, read_table, DEFAULT_FLOOR};
    let work = tempfile::tempdir().expect("tempdir");
    let export = work.path().join("export");
    let script = root().join("tests/yade_export_cases/three_materials.py");
    let exporter = root().join("yade_scripts/export.py");
    let (code, out, err) = guarded_yade(
        work.path(),
        &[],
        &[
            path(&exporter),
            path(&script),
            path(&export),
            "--trajectory-every",
            "50",
        ],
    );
    assert_eq!(code, 0, "export failed\n{out}\n{err}");
    let toml = std::fs::read_to_string(export.join("scene.toml")).unwrap();
    assert_eq!(toml.matches("[[materials]]").count(), 3, "{toml}");
    assert!(!toml.contains("[material]\n"), "{toml}");
    let scene = Scene::from_file(&export.join("scene.toml")).expect("rheodem reads the export");
    let materials = scene.body_materials().expect("several materials");
    let ids: Vec<i64> = (0..4).map(|b| materials.id_of(b)).collect();
    // O.materials ids 0 and 1; the material outside O.materials gets the next free id, 2.
    assert_eq!(ids, vec![0, 1, 2, 1]);
    assert_eq!(materials.of(2).friction_angle, 0.6);
    assert_eq!(materials.of(1).young, 2.5);
    let notes = std::fs::read_to_string(export.join("notes.txt")).unwrap();
    assert!(notes.contains("not in O.materials (id -1): exported as [[materials]] id 2"));
    let (yade_out, ours) = run_in_both(work.path(), &export, &scene, "three_materials");
    for f in ["timeseries.csv", "trajectory.csv"] {
        let y = read_table(&yade_out.join(f)).unwrap();
        let o = read_table(&ours.join(f)).unwrap();
        assert_eq!(y.header, o.header, "{f}");
        assert_eq!(y.rows.len(), o.rows.len(), "{f}");
        for (k, name) in y.header.iter().enumerate() {
            let col = |t: &rheodem::drive::compare::Table| -> Vec<f64> {
                t.rows.iter().map(|r| r[k]).collect()
            };
            let c = compare_column(name, &col(&y), &col(&o), DEFAULT_FLOOR);
            assert!(
                c.error <= 1e-12,
                "{f} {name}: column error {:e} at row {}",
                c.error,
                c.worst_row
            );
        }
    }
}
