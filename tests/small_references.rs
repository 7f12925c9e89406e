//! Many-body parity with YADE: one test per scene in `reference/small/NAME/`.
//!
//! rheodem runs `scene.toml` and is held to YADE's outputs (`yade/*.csv`, written by
//! `yade_scripts/run.py`) and to YADE's own sensitivity to round-off: a twin YADE run whose
//! initial positions were all moved by 1e-13 a (`divergence.csv` per trajectory frame,
//! `divergence_stress.csv` per timeseries row: how far the twin drifted from the run). The checks:
//!
//! 1. **Interaction sets**: over the first 100 steps, the set of every step — which pairs,
//!    through which periodic image — is exactly YADE's (`yade/interactions.csv`).
//! 2. **Cell, time and counts, bit for bit, every row**: `step`, `time`, `dt`, `trsf_*`, `h_*`,
//!    `volume`, `porosity`, `interactions`, `contacts`. `phi` (a sum of sphere volumes, summed in
//!    another order) within 1e-14 of itself. In an aperiodic scene (`open*`, `[cell] periodic =
//!    false`) `volume` and `porosity` are those of the spheres' bounding box, functions of the
//!    extreme positions, which the divergence rule (check 4) lets differ by round-off: there they
//!    are held within 1e-13 of themselves (measured: 4.4e-15), `trsf_*` and `h_*` (identity and
//!    zero) still bit for bit, and every stress part, zero in YADE there, must be zero (check 3).
//! 3. **Stresses over the first 100 steps** within 1e-13 of the largest magnitude of their part
//!    (`nc`, `sc`, `nl`, `sl`, `kin`) over those rows: before the dynamics has amplified
//!    anything, the two engines differ only by the order of their sums (measured: below 2e-15,
//!    1e-14 for the kinetic part of the friction scene), while a change of 1e-12 in any law
//!    parameter shows at 3e-13 or more.
//! 4. **The divergence rule, every row and frame of the whole run**: each stress component, and
//!    at every trajectory frame the largest position, velocity and spin difference over the
//!    bodies, stays within 10 × YADE's own divergence (the twin's, its running maximum up to
//!    that row, since a single row can cross by chance), or within a floor below anything the
//!    twin shows: 1e-14 a for positions, 1e-15 of the quantity's largest magnitude otherwise.
//! 5. **What only gravity and the cell move, bit for bit, every frame**: a fixed body
//!    (blockedDOFs `xyzXYZ`) whole; the spin about a blocked rotation axis; position and
//!    velocity along a blocked translation whose row of the velocity gradient involves only
//!    blocked translations (the convective term L v reads nothing a force changed); and, when
//!    `interactions.csv` covers the whole run, every body that never interacts. No force
//!    reaches these, so the two engines must do the same arithmetic (gravity, the convective
//!    and homothetic terms, dt) in the same order.
//!
//! 6. **In YADE's order of the sums, bit for bit**: the scene run again with
//!    `[run] sum_order = "yade"` (rheodem then sums each body's forces in the order of YADE's
//!    interaction container, emulating YADE's collider with its default `verletDist`, the one
//!    `yade_scripts/run.py` gives it): every trajectory value of every frame and every timeseries
//!    column but the stresses and `phi` must be YADE's bits, over the whole run.
//!
//! `RHEODEM_SMALL_REFERENCE_DIR=DIR` reads the YADE outputs from `DIR/NAME/yade/` and the
//! divergence files from `DIR/NAME/` instead (CI regenerates the smallest scenes live).

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use libtest_mimic::{Arguments, Failed, Trial};
use rheodem::config::scene::{Scene, SumOrder};
use rheodem::drive::compare::{compare_column, read_table, same_bits, Table, DEFAULT_FLOOR};

#[path = "common/series.rs"]
mod series;
use series::{column, running_max};

/// Steps of the early window (checks 1 and 3).
const EARLY_STEPS: u64 = 100;
/// Check 3: stresses in the early window, relative to their part's largest magnitude.
const EARLY_RTOL: f64 = 1e-13;
/// Check 4: how many times YADE's own divergence rheodem may differ by.
const DIVERGENCE_FACTOR: f64 = 10.0;
/// Check 4: the position floor, in units of the mean radius (the twin starts at 1e-13 a).
const POSITION_FLOOR: f64 = 1e-14;
/// Check 4: the floor of the other quantities, relative to their largest magnitude.
const RELATIVE_FLOOR: f64 = 1e-15;
/// Check 2: columns that must be YADE's bit for bit (with `trsf_*` and `h_*`).
const EXACT: [&str; 7] = [
    "step",
    "time",
    "dt",
    "volume",
    "porosity",
    "interactions",
    "contacts",
];
/// Check 2: `phi`'s row tolerance.
const PHI_RTOL: f64 = 1e-14;
/// Check 2, aperiodic scenes: the row tolerance of `volume` and `porosity` (the bounding box
/// of the spheres, moved by round-off like the positions).
const BOX_RTOL: f64 = 1e-13;
/// The stress parts of the timeseries.
const PARTS: [&str; 5] = ["nc", "sc", "nl", "sl", "kin"];

fn scenes_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("reference/small")
}

/// Where the YADE outputs of a scene are: `(yade/ directory, directory of divergence files)`.
fn yade_dirs(name: &str) -> (PathBuf, PathBuf) {
    let root = std::env::var_os("RHEODEM_SMALL_REFERENCE_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(scenes_dir);
    (root.join(name).join("yade"), root.join(name))
}

/// Whether `diff` is within the divergence rule: `diff ≤ max(floor, factor × envelope)`. NaN
/// anywhere fails.
fn within(diff: f64, floor: f64, envelope: f64) -> bool {
    diff <= floor.max(DIVERGENCE_FACTOR * envelope)
}

/// Check 2: cell, time and counts bit for bit; `phi` within [`PHI_RTOL`] (and, without a cell,
/// `volume` and `porosity` within [`BOX_RTOL`]).
fn check_exact_columns(yade: &Table, ours: &Table, periodic: bool) -> Result<(), String> {
    let mut bad = Vec::new();
    for name in &yade.header {
        let of_box = !periodic && (name == "volume" || name == "porosity");
        let exact = !of_box
            && (EXACT.contains(&name.as_str())
                || name.starts_with("trsf_")
                || name.starts_with("h_"));
        let rtol = if of_box { BOX_RTOL } else { PHI_RTOL };
        if !exact && name != "phi" && !of_box {
            continue;
        }
        let y = column(yade, name, "YADE's timeseries")?;
        let o = column(ours, name, "rheodem's timeseries")?;
        let c = compare_column(name, &y, &o, DEFAULT_FLOOR);
        if exact && c.mismatches > 0 {
            bad.push(format!(
                "{name}: {} rows not bit for bit (first: row {:?}; largest {} ulps)",
                c.mismatches, c.first_mismatch, c.max_ulps
            ));
        } else if !exact && (c.row_error.is_nan() || c.row_error > rtol) {
            bad.push(format!(
                "{name}: row error {:.2e} at row {} > {rtol:e}",
                c.row_error, c.worst_row_of_row_error
            ));
        }
    }
    if bad.is_empty() {
        Ok(())
    } else {
        Err(format!("cell, time and counts:\n  {}", bad.join("\n  ")))
    }
}

/// The nine columns of a stress part.
fn part_columns<'a>(header: &'a [String], part: &str) -> Vec<&'a String> {
    header
        .iter()
        .filter(|h| h.strip_prefix(part).is_some_and(|r| r.starts_with('_')))
        .collect()
}

/// Checks 3 and 4 on the stresses; returns a note on the closest approach to each limit.
fn check_stresses(yade: &Table, ours: &Table, twin: &Table) -> Result<String, String> {
    let steps = column(yade, "step", "YADE's timeseries")?;
    let n_early = steps
        .iter()
        .take_while(|&&s| s < EARLY_STEPS as f64)
        .count();
    if n_early == 0 {
        return Err("no YADE rows within the first 100 steps".into());
    }
    let twin_steps = column(twin, "step", "divergence_stress.csv")?;
    if twin_steps != steps {
        return Err(format!(
            "divergence_stress.csv has {} rows, the timeseries {} (or other steps)",
            twin_steps.len(),
            steps.len()
        ));
    }
    let mut bad = Vec::new();
    let mut notes = Vec::new();
    for part in PARTS {
        let cols = part_columns(&yade.header, part);
        if cols.len() != 9 {
            return Err(format!(
                "YADE's timeseries has {} columns of {part}",
                cols.len()
            ));
        }
        let envelope = running_max(&column(twin, part, "divergence_stress.csv")?);
        let mut ys = Vec::new();
        let mut os = Vec::new();
        for c in &cols {
            ys.push(column(yade, c, "YADE's timeseries")?);
            os.push(column(ours, c, "rheodem's timeseries")?);
        }
        let largest = |rows: std::ops::Range<usize>| {
            ys.iter()
                .flat_map(|y| y[rows.clone()].iter())
                .fold(0.0f64, |m, x| m.max(x.abs()))
        };
        let early_scale = largest(0..n_early);
        let floor = RELATIVE_FLOOR * largest(0..steps.len());
        let (mut early_worst, mut late_worst) = (0.0f64, 0.0f64);
        'part: for (j, c) in cols.iter().enumerate() {
            for k in 0..steps.len() {
                let (y, o) = (ys[j][k], os[j][k]);
                if same_bits(y, o) {
                    continue;
                }
                let d = (y - o).abs();
                if k < n_early {
                    let e = d / early_scale.max(f64::MIN_POSITIVE);
                    early_worst = early_worst.max(e);
                    if e.is_nan() || e > EARLY_RTOL {
                        bad.push(format!(
                            "{c} at step {}: yade {y:e}, rheodem {o:e}: {e:.2e} of the part's scale in the first {EARLY_STEPS} steps (> {EARLY_RTOL:e})",
                            steps[k]
                        ));
                        break 'part;
                    }
                }
                if !within(d, floor, envelope[k]) {
                    bad.push(format!(
                        "{c} at step {}: yade {y:e}, rheodem {o:e}: |diff| {d:.2e} > max(floor {floor:.1e}, {DIVERGENCE_FACTOR} x YADE's divergence {:.2e})",
                        steps[k], envelope[k]
                    ));
                    break 'part;
                }
                late_worst = late_worst.max(d / floor.max(DIVERGENCE_FACTOR * envelope[k]));
            }
        }
        notes.push(format!(
            "{part} {early_worst:.0e} / {:.0}%",
            100. * late_worst
        ));
    }
    if bad.is_empty() {
        Ok(format!(
            "stresses (early error of the part's scale / share of the divergence limit): {}",
            notes.join(", ")
        ))
    } else {
        Err(format!("stresses:\n  {}", bad.join("\n  ")))
    }
}

/// Per frame, the largest difference over the bodies of a 3-vector quantity (`x`, `vx`, `wx`).
fn frame_max(yade: &Table, ours: &Table, first: &str) -> Result<Vec<(u64, f64, f64)>, String> {
    let comps: Vec<String> = ["x", "y", "z"]
        .iter()
        .map(|c| first.replacen('x', c, 1))
        .collect();
    let ys = column(yade, "step", "YADE's trajectory")?;
    let os = column(ours, "step", "rheodem's trajectory")?;
    let yi = column(yade, "id", "YADE's trajectory")?;
    let oi = column(ours, "id", "rheodem's trajectory")?;
    if ys != os || yi != oi {
        return Err(format!(
            "trajectory frames differ: {} rows vs {}, or other steps or bodies",
            ys.len(),
            os.len()
        ));
    }
    let mut yc = Vec::new();
    let mut oc = Vec::new();
    for c in &comps {
        yc.push(column(yade, c, "YADE's trajectory")?);
        oc.push(column(ours, c, "rheodem's trajectory")?);
    }
    // (step, largest difference, largest magnitude in YADE's frame)
    let mut out: Vec<(u64, f64, f64)> = Vec::new();
    for k in 0..ys.len() {
        let mut d2 = 0.0;
        let mut m2 = 0.0;
        for j in 0..3 {
            let (y, o) = (yc[j][k], oc[j][k]);
            d2 += if same_bits(y, o) {
                0.0
            } else {
                (y - o) * (y - o)
            };
            m2 += y * y;
        }
        let (d, m) = (f64::sqrt(d2), f64::sqrt(m2));
        let s = ys[k] as u64;
        match out.last_mut() {
            Some((ls, dm, mm)) if *ls == s => {
                *dm = if d.is_nan() || dm.is_nan() {
                    f64::NAN
                } else {
                    dm.max(d)
                };
                *mm = mm.max(m);
            }
            _ => out.push((s, d, m)),
        }
    }
    Ok(out)
}

/// Check 4 on positions, velocities and spins at every trajectory frame.
fn check_trajectory(
    yade: &Table,
    ours: &Table,
    divergence: &Table,
    a: f64,
) -> Result<String, String> {
    let dsteps = column(divergence, "step", "divergence.csv")?;
    let mut notes = Vec::new();
    for (first, div_col, what) in [
        ("x", "max_dpos", "position"),
        ("vx", "max_dvel", "velocity"),
        ("wx", "max_dspin", "spin"),
    ] {
        let frames = frame_max(yade, ours, first)?;
        let env: HashMap<u64, f64> = dsteps
            .iter()
            .map(|s| *s as u64)
            .zip(running_max(&column(divergence, div_col, "divergence.csv")?))
            .collect();
        let floor = if what == "position" {
            POSITION_FLOOR * a
        } else {
            RELATIVE_FLOOR * frames.iter().fold(0.0f64, |m, f| m.max(f.2))
        };
        let mut worst = (0u64, 0.0f64, 0.0f64);
        for (s, d, _) in &frames {
            let e = *env
                .get(s)
                .ok_or_else(|| format!("divergence.csv has no step {s}"))?;
            if !within(*d, floor, e) {
                return Err(format!(
                    "step {s}: largest {what} difference {d:.3e} > max(floor {floor:.1e}, {DIVERGENCE_FACTOR} x YADE's divergence {e:.3e})"
                ));
            }
            let share = d / floor.max(DIVERGENCE_FACTOR * e);
            if share > worst.2 {
                worst = (*s, *d, share);
            }
        }
        notes.push(format!("{what} {:.0}% (step {})", 100. * worst.2, worst.0));
    }
    Ok(format!(
        "trajectory (worst share of the divergence limit): {}",
        notes.join(", ")
    ))
}

/// Check 1: both files list the same changes, row for row.
fn check_interactions(yade: &Path, ours: &Path) -> Result<String, String> {
    let read = |p: &Path| std::fs::read_to_string(p).map_err(|e| format!("{}: {e}", p.display()));
    let (y, o) = (read(yade)?, read(ours)?);
    let (yl, ol): (Vec<&str>, Vec<&str>) = (y.lines().collect(), o.lines().collect());
    if yl.len() < 2 {
        return Err("YADE's interactions.csv lists no interaction".into());
    }
    for (k, (a, b)) in yl.iter().zip(&ol).enumerate() {
        if a != b {
            return Err(format!(
                "interaction sets differ at line {}: yade `{a}`, rheodem `{b}`",
                k + 1
            ));
        }
    }
    if yl.len() != ol.len() {
        return Err(format!(
            "interaction sets differ: yade lists {} rows, rheodem {}",
            yl.len() - 1,
            ol.len() - 1
        ));
    }
    let last_step = yl.last().and_then(|l| l.split(',').next()).unwrap_or("0");
    Ok(format!(
        "interaction sets identical ({} rows up to step {last_step})",
        yl.len() - 1
    ))
}

/// Check 5: the trajectory values no force reaches (fixed bodies, blocked components, bodies
/// that never interact), bit for bit. `None` when the scene has none.
fn check_force_free(
    scene: &Scene,
    yade: &Table,
    ours: &Table,
    yade_interactions: &Path,
) -> Result<Option<String>, String> {
    const COLS: [&str; 9] = ["x", "y", "z", "vx", "vy", "vz", "wx", "wy", "wz"];
    let n = scene.spheres.len();
    let l = scene.cell.vel_grad;
    // Per body, which of COLS no force reaches.
    let mut exact = vec![[false; 9]; n];
    for (b, s) in scene.spheres.iter().enumerate() {
        let d = s.blocked;
        if d.is_fixed() {
            exact[b] = [true; 9];
            continue;
        }
        // Blocked translations whose convective term reads only blocked translations.
        let mut set: Vec<bool> = (0..3).map(|k| d.translation(k)).collect();
        loop {
            let drop = (0..3).find(|&k| set[k] && (0..3).any(|j| !set[j] && l[(k, j)] != 0.0));
            match drop {
                Some(k) => set[k] = false,
                None => break,
            }
        }
        for k in 0..3 {
            exact[b][k] = set[k];
            exact[b][3 + k] = set[k];
            exact[b][6 + k] = d.rotation(k);
        }
    }
    if scene.run.interactions_until >= scene.run.steps {
        let text = std::fs::read_to_string(yade_interactions)
            .map_err(|e| format!("{}: {e}", yade_interactions.display()))?;
        let mut met = vec![false; n];
        for line in text.lines().skip(1) {
            let f: Vec<&str> = line.split(',').collect();
            for id in [f[2], f[3]] {
                let id: usize = id
                    .parse()
                    .map_err(|_| format!("interactions.csv: {line}"))?;
                met[id] = true;
            }
        }
        for b in (0..n).filter(|&b| !met[b]) {
            exact[b] = [true; 9];
        }
    }
    if exact.iter().all(|e| e.iter().all(|&x| !x)) {
        return Ok(None);
    }
    let ids = column(yade, "id", "YADE's trajectory")?;
    let steps = column(yade, "step", "YADE's trajectory")?;
    let mut checked = 0usize;
    for (j, c) in COLS.iter().enumerate() {
        let y = column(yade, c, "YADE's trajectory")?;
        let o = column(ours, c, "rheodem's trajectory")?;
        for k in 0..y.len() {
            let b = ids[k] as usize;
            if !exact[b][j] {
                continue;
            }
            checked += 1;
            if !same_bits(y[k], o[k]) {
                return Err(format!(
                    "body {b} ({:?}), {c} at step {}: yade {:e}, rheodem {:e}: moved by no force, \
                     so it must be YADE's bit for bit",
                    scene.spheres[b].blocked.name(),
                    steps[k],
                    y[k],
                    o[k]
                ));
            }
        }
    }
    let bodies = exact.iter().filter(|e| e.iter().any(|&x| x)).count();
    Ok(Some(format!(
        "force-free values bit for bit: {checked} values of {bodies} bodies"
    )))
}

fn read(p: &Path) -> Result<Table, String> {
    read_table(p).map_err(|e| e.to_string())
}

fn run_scene(dir: &Path, name: &str) -> Result<(), Failed> {
    let (ydir, ddir) = yade_dirs(name);
    let scene = Scene::from_file(&dir.join("scene.toml")).map_err(|e| e.to_string())?;
    if scene.run.interactions_until < EARLY_STEPS {
        return Err(format!(
            "{name}: scene.toml must set [run] interactions_until >= {EARLY_STEPS}"
        )
        .into());
    }
    if scene.run.trajectory_every == 0 {
        return Err(format!("{name}: scene.toml must record a trajectory").into());
    }
    let out = tempfile::tempdir().map_err(|e| e.to_string())?;
    rheodem::drive::run::run_scene(&scene, out.path())
        .map_err(|e| format!("rheodem failed: {e}"))?;
    let note = check_interactions(
        &ydir.join("interactions.csv"),
        &out.path().join("interactions.csv"),
    )?;
    eprintln!("{name}: {note}");
    let yts = read(&ydir.join("timeseries.csv"))?;
    let ots = read(&out.path().join("timeseries.csv"))?;
    if yts.rows.len() != ots.rows.len() {
        return Err(format!(
            "timeseries: yade {} rows, rheodem {}",
            yts.rows.len(),
            ots.rows.len()
        )
        .into());
    }
    check_exact_columns(&yts, &ots, scene.cell.periodic)?;
    let note = check_stresses(&yts, &ots, &read(&ddir.join("divergence_stress.csv"))?)?;
    eprintln!("{name}: {note}");
    let a = scene.spheres.iter().map(|s| s.radius).sum::<f64>() / scene.spheres.len() as f64;
    let (ytraj, otraj) = (
        read(&ydir.join("trajectory.csv"))?,
        read(&out.path().join("trajectory.csv"))?,
    );
    let note = check_trajectory(&ytraj, &otraj, &read(&ddir.join("divergence.csv"))?, a)?;
    eprintln!("{name}: {note}");
    if let Some(note) = check_force_free(&scene, &ytraj, &otraj, &ydir.join("interactions.csv"))? {
        eprintln!("{name}: {note}");
    }
    let note = check_yade_order(&scene, &yts, &ytraj)?;
    eprintln!("{name}: {note}");
    Ok(())
}

/// Check 6: the scene run with `sum_order = "yade"`, its trajectory and its timeseries but the
/// stresses and `phi` equal to YADE's bit for bit.
fn check_yade_order(scene: &Scene, yts: &Table, ytraj: &Table) -> Result<String, String> {
    let mut scene = scene.clone();
    scene.run.sum_order = SumOrder::Yade {
        verlet_dist: rheodem::engine::collider::DEFAULT_VERLET_DIST,
    };
    let out = tempfile::tempdir().map_err(|e| e.to_string())?;
    rheodem::drive::run::run_scene(&scene, out.path())
        .map_err(|e| format!("rheodem (sum_order = \"yade\") failed: {e}"))?;
    let mut compared = 0;
    for (file, yade, skip) in [
        ("trajectory.csv", ytraj, &[][..]),
        ("timeseries.csv", yts, &PARTS[..]),
    ] {
        let ours = read(&out.path().join(file))?;
        if ours.rows.len() != yade.rows.len() {
            return Err(format!("sum_order = \"yade\": {file} has other rows"));
        }
        for name in &yade.header {
            if name == "phi" || skip.iter().any(|p| name.starts_with(&format!("{p}_"))) {
                continue;
            }
            let (a, b) = (column(yade, name, file)?, column(&ours, name, file)?);
            if let Some(k) = (0..a.len()).find(|&k| !same_bits(a[k], b[k])) {
                return Err(format!(
                    "sum_order = \"yade\": {file} column {name} not YADE's bits from row {k} \
                     (YADE {:e}, rheodem {:e})",
                    a[k], b[k]
                ));
            }
            compared += a.len();
        }
    }
    Ok(format!(
        "sum_order = \"yade\": {compared} trajectory and timeseries values bit for bit"
    ))
}

fn main() {
    let args = Arguments::from_args();
    let mut dirs: Vec<PathBuf> = std::fs::read_dir(scenes_dir())
        .map(|rd| {
            rd.filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|p| p.join("scene.toml").exists())
                .collect()
        })
        .unwrap_or_default();
    dirs.sort();
    assert!(!dirs.is_empty(), "no scenes in reference/small");
    let trials = dirs
        .into_iter()
        .map(|d| {
            let name = d
                .file_name()
                .expect("dir name")
                .to_string_lossy()
                .to_string();
            Trial::test(format!("small::{name}"), move || {
                if !yade_dirs(&name).0.join("timeseries.csv").exists() {
                    return Err(format!("{name} has no YADE output: run ci/regen_small.sh").into());
                }
                run_scene(&d, &name)
            })
        })
        .collect();
    libtest_mimic::run(&args, trials).exit();
}
