//! `rheodem bench terms` as a user runs it, shortened to one step per measurement: it runs every
//! configuration with both kernels, finds them bitwise equal, and writes its three CSV files with
//! the agreed columns. Nothing here depends on the timings themselves.

use std::path::Path;

use assert_cmd::Command;

fn read_csv(path: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut lines = text.lines();
    let header = lines
        .next()
        .expect("header")
        .split(',')
        .map(String::from)
        .collect();
    let rows = lines
        .map(|l| l.split(',').map(String::from).collect())
        .collect();
    (header, rows)
}

#[test]
fn bench_terms_runs_every_configuration_and_writes_its_tables() {
    let out = tempfile::tempdir().unwrap();
    let scene = Path::new(env!("CARGO_MANIFEST_DIR")).join("bench/paper_n1000/scene.toml");
    let o = Command::cargo_bin("rheodem")
        .expect("binary built")
        .args([
            "bench",
            "terms",
            "--steps",
            "1",
            "--warmup",
            "1",
            "--repeats",
            "2",
        ])
        .arg("--scene")
        .arg(&scene)
        .arg("--out")
        .arg(out.path())
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        o.status.success(),
        "{stdout}\n{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(stdout.contains("cost of each term"), "{stdout}");

    let (h, rows) = read_csv(&out.path().join("configurations.csv"));
    let col = |name: &str| h.iter().position(|c| c == name).expect(name);
    let names: Vec<&str> = rows
        .iter()
        .map(|r| r[col("configuration")].as_str())
        .collect();
    assert_eq!(
        names,
        [
            "all",
            "no_tangential",
            "no_roll",
            "no_twist",
            "no_torques",
            "friction"
        ]
    );
    let kernels: Vec<&str> = rows.iter().map(|r| r[col("kernel")].as_str()).collect();
    assert_eq!(
        kernels,
        [
            "tangential+roll+twist+fluid",
            "roll+twist+fluid",
            "tangential+twist+fluid",
            "tangential+roll+fluid",
            "fluid",
            "tangential+roll+twist+friction+fluid"
        ]
    );
    for r in &rows {
        assert_eq!(r[col("identical")], "true", "{r:?}");
        assert!(r[col("interactions")].parse::<usize>().unwrap() > 10_000);
        for c in ["full_ms_per_step", "specialised_ms_per_step"] {
            let ms: f64 = r[col(c)].parse().unwrap();
            assert!(ms.is_finite() && ms > 0.0, "{c} = {ms}");
        }
    }

    let (h, rows) = read_csv(&out.path().join("term_costs.csv"));
    assert_eq!(
        h,
        [
            "term",
            "with",
            "without",
            "full_cost_ms_per_step",
            "full_cost_percent",
            "specialised_cost_ms_per_step",
            "specialised_cost_percent",
            "full_cost_cpu_ms_per_step",
            "full_cost_cpu_percent",
            "specialised_cost_cpu_ms_per_step",
            "specialised_cost_cpu_percent"
        ]
    );
    let terms: Vec<&str> = rows.iter().map(|r| r[0].as_str()).collect();
    assert_eq!(
        terms,
        ["tangential", "roll", "twist", "all_torques", "friction"]
    );

    let (_, rows) = read_csv(&out.path().join("measurements.csv"));
    assert_eq!(rows.len(), 2 * 6 * 2, "rounds x configurations x kernels");
}

/// `rheodem bench coupled` on 40 spheres, one point, a few steps.
const SHORT_BENCH_COUPLED: [&str; 14] = [
    "bench",
    "coupled",
    "--n",
    "40",
    "--phi",
    "0.5",
    "--gdot",
    "1e-5",
    "--fixed-steps",
    "5",
    "--warmup-strain",
    "0.002",
    "--coupled-strain",
    "0.005",
];

/// `rheodem bench coupled`, shortened (40 spheres, one point, a few steps): it prepares the
/// point, runs the three integrators and writes one row per method with the steps of a
/// strain-10 point that follow from each one's dt. Nothing here depends on the timings.
#[test]
fn bench_coupled_runs_the_three_integrators_and_writes_its_table() {
    let out = tempfile::tempdir().unwrap();
    let o = Command::cargo_bin("rheodem")
        .expect("binary built")
        .args(SHORT_BENCH_COUPLED)
        .arg("--out")
        .arg(out.path())
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let (header, rows) = read_csv(&out.path().join("coupled.csv"));
    assert_eq!(
        header,
        [
            "phi",
            "gdot_star",
            "method",
            "dt_min",
            "dt_max",
            "steps_strain10",
            "ms_per_step",
            "cpu_s_strain10",
            "extrapolated_from_strain",
            "z",
            "newton_per_step",
            "rejected_steps"
        ]
    );
    let methods: Vec<&str> = rows.iter().map(|r| r[2].as_str()).collect();
    assert_eq!(methods, ["leapfrog", "implicit", "coupled"]);
    let col = |r: &Vec<String>, k: usize| r[k].parse::<f64>().unwrap();
    for r in &rows {
        // A fixed dt: 10 / (gdot dt) steps.
        if r[2] != "coupled" {
            let expected = 10.0 / (1e-5 * col(r, 3));
            assert!((col(r, 5) / expected - 1.0).abs() < 1e-9, "{r:?}");
        }
        assert!(col(r, 6) > 0.0 && col(r, 7) > 0.0, "{r:?}");
    }
    // Z from the same prepared state (1.9 at φ = 0.5 for 40 spheres), within a contact a
    // sphere of each other over these few steps; Newton iterations and redone steps only for
    // the coupled integrator.
    let z: Vec<f64> = rows.iter().map(|r| col(r, 9)).collect();
    assert!(z.iter().all(|&z| z > 0.5 && z < 12.0), "{z:?}");
    assert!((z[2] - z[0]).abs() < 1.0, "{z:?}");
    assert!(rows[0][10].is_empty() && rows[1][11].is_empty(), "{rows:?}");
    assert!(
        col(&rows[2], 10) >= 1.0 && col(&rows[2], 11) >= 0.0,
        "{rows:?}"
    );
    // The coupled dt grows beyond the implicit one, to at most strain_per_step / gdot.
    let coupled = &rows[2];
    assert!(col(coupled, 4) > col(&rows[1], 3), "{coupled:?}");
    assert!(
        col(coupled, 4) <= 5e-4 / 1e-5 * (1.0 + 1e-12),
        "{coupled:?}"
    );
    assert!(col(coupled, 5) >= 10.0 / 5e-4 * 0.999, "{coupled:?}");
}

/// `rheodem bench coupled --prepared DIR` writes each point's prepared state once and reuses
/// it: the second invocation does not prepare again, and starts from the same bits (the
/// coupled integrator takes exactly the same steps).
#[test]
fn bench_coupled_reuses_its_prepared_states() {
    let out = tempfile::tempdir().unwrap();
    let prepared = out.path().join("prepared");
    let run = |name: &str| {
        let dir = out.path().join(name);
        let o = Command::cargo_bin("rheodem")
            .expect("binary built")
            .args(SHORT_BENCH_COUPLED)
            .arg("--prepared")
            .arg(&prepared)
            .arg("--out")
            .arg(&dir)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let (_, rows) = read_csv(&dir.join("coupled.csv"));
        rows
    };
    let first = run("first");
    let states: Vec<_> = std::fs::read_dir(&prepared)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    assert_eq!(states.len(), 1, "one point, one state: {states:?}");
    let checkpoint = states[0].join("checkpoint.bin");
    let written = std::fs::metadata(&checkpoint).unwrap().modified().unwrap();
    let second = run("second");
    assert_eq!(
        std::fs::metadata(&checkpoint).unwrap().modified().unwrap(),
        written,
        "reused, not rewritten"
    );
    // Same state, same adaptive steps (columns: dt range and strain-10 step count).
    assert_eq!(first[2][2], "coupled");
    assert_eq!(first[2][3..6], second[2][3..6]);
}
