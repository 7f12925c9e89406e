//! The agreement rule for YADE's own examples exported with `yade_scripts/export.py`
//! (`reference/yade_examples/NAME/`), shared by `tests/yade_examples.rs` (committed YADE outputs)
//! and `tests/yade_export.rs` (a live export and YADE run).
//!
//! At every trajectory frame the largest position difference over the bodies, and at every
//! timeseries row the largest difference of each stress part (`nc`, `sc`, `nl`, `sl`, `kin`, over
//! its nine components), must be within [`RTOL`] of the frame's largest position (the part's
//! largest magnitude over the run) — through step `strict_until` without exception. Beyond it a
//! row may instead be within [`TWIN_FACTOR`] times YADE's own divergence: how far a YADE run of a
//! copy whose positions were moved by 1e-13 a drifted from the run by then (`divergence.csv`,
//! `divergence_stress.csv`, their running maximum). Past that point no engine that is not YADE
//! bit for bit can be held to 1e-8: YADE does not hold it against itself.

use std::path::Path;

use rheodem::drive::compare::{read_table, same_bits, Table};

#[path = "series.rs"]
mod series;
use series::{column as col, running_max};

/// Relative agreement asked for.
pub const RTOL: f64 = 1e-8;
/// How many times YADE's own divergence a row may differ by once the strict window is over.
pub const TWIN_FACTOR: f64 = 10.0;
const PARTS: [&str; 5] = ["nc", "sc", "nl", "sl", "kin"];
const AXES: [&str; 9] = ["xx", "xy", "xz", "yx", "yy", "yz", "zx", "zy", "zz"];

fn read(p: &Path) -> Result<Table, String> {
    read_table(p).map_err(|e| format!("{}: {e}", p.display()))
}

fn diff(a: f64, b: f64) -> f64 {
    if same_bits(a, b) {
        0.0
    } else {
        (a - b).abs()
    }
}

/// One quantity's verdict over the run.
struct Verdict {
    /// The last step through which every row was within [`RTOL`].
    strict_through: Option<u64>,
    /// Largest share of the twin allowance used by a row past the strict window.
    worst_twin_share: f64,
}

fn judge(
    what: &str,
    rows: &[(u64, f64, f64)],
    twin: &[f64],
    strict_until: u64,
) -> Result<Verdict, String> {
    let mut strict_through = None;
    let mut broken = false;
    let mut worst = 0.0f64;
    for (k, &(step, d, scale)) in rows.iter().enumerate() {
        let strict = d <= RTOL * scale;
        if strict && !broken {
            strict_through = Some(step);
            continue;
        }
        broken = true;
        if strict {
            continue;
        }
        if step <= strict_until {
            return Err(format!(
                "{what}, step {step}: difference {d:.3e} > {RTOL:e} x {scale:.3e} inside the strict window (through step {strict_until})"
            ));
        }
        let allowed = TWIN_FACTOR * twin[k];
        if d.is_nan() || d > allowed {
            return Err(format!(
                "{what}, step {step}: difference {d:.3e} > {RTOL:e} x {scale:.3e} and > {TWIN_FACTOR} x YADE's own divergence {:.3e}",
                twin[k]
            ));
        }
        worst = worst.max(d / allowed);
    }
    Ok(Verdict {
        strict_through,
        worst_twin_share: worst,
    })
}

fn describe(what: &str, v: &Verdict, last: u64) -> String {
    match v.strict_through {
        Some(s) if s == last => format!("{what} within {RTOL:e} at every step"),
        Some(s) => format!(
            "{what} within {RTOL:e} through step {s}, then within {:.0}% of {TWIN_FACTOR} x YADE's own divergence",
            100.0 * v.worst_twin_share
        ),
        None => format!(
            "{what} within {:.0}% of {TWIN_FACTOR} x YADE's own divergence",
            100.0 * v.worst_twin_share
        ),
    }
}

/// Checks rheodem's outputs in `ours` against YADE's in `yade` for the example in `example`
/// (its divergence files); a summary line, or what failed.
pub fn check(
    example: &Path,
    yade: &Path,
    ours: &Path,
    strict_until: u64,
) -> Result<String, String> {
    let (yts, ots) = (
        read(&yade.join("timeseries.csv"))?,
        read(&ours.join("timeseries.csv"))?,
    );
    let steps = col(&yts, "step", "YADE's timeseries")?;
    if steps != col(&ots, "step", "rheodem's timeseries")? {
        return Err("the timeseries have other steps".into());
    }
    let last = *steps.last().ok_or("empty timeseries")? as u64;
    let dstress = read(&example.join("divergence_stress.csv"))?;
    if col(&dstress, "step", "divergence_stress.csv")? != steps {
        return Err("divergence_stress.csv has other steps than the timeseries".into());
    }
    let mut notes = Vec::new();
    for part in PARTS {
        let mut y = Vec::new();
        let mut o = Vec::new();
        for a in AXES {
            let name = format!("{part}_{a}");
            y.push(col(&yts, &name, "YADE's timeseries")?);
            o.push(col(&ots, &name, "rheodem's timeseries")?);
        }
        let scale = y
            .iter()
            .flatten()
            .fold(0.0f64, |m, x| m.max(x.abs()))
            .max(f64::MIN_POSITIVE);
        let rows: Vec<(u64, f64, f64)> = (0..steps.len())
            .map(|k| {
                let d = (0..9).map(|c| diff(y[c][k], o[c][k])).fold(0.0, f64::max);
                (steps[k] as u64, d, scale)
            })
            .collect();
        let twin = running_max(&col(&dstress, part, "divergence_stress.csv")?);
        let v = judge(&format!("stress {part}"), &rows, &twin, strict_until)?;
        notes.push(describe(part, &v, last));
    }
    let (ytr, otr) = (
        read(&yade.join("trajectory.csv"))?,
        read(&ours.join("trajectory.csv"))?,
    );
    let (fs, fi) = (
        col(&ytr, "step", "YADE's trajectory")?,
        col(&ytr, "id", "YADE's trajectory")?,
    );
    if fs != col(&otr, "step", "rheodem's trajectory")?
        || fi != col(&otr, "id", "rheodem's trajectory")?
    {
        return Err("the trajectories have other frames or bodies".into());
    }
    let yp: Vec<Vec<f64>> = ["x", "y", "z"]
        .iter()
        .map(|c| col(&ytr, c, "YADE's trajectory"))
        .collect::<Result<_, _>>()?;
    let op: Vec<Vec<f64>> = ["x", "y", "z"]
        .iter()
        .map(|c| col(&otr, c, "rheodem's trajectory"))
        .collect::<Result<_, _>>()?;
    let mut frames: Vec<(u64, f64, f64)> = Vec::new();
    for k in 0..fs.len() {
        let d = (0..3)
            .map(|c| diff(yp[c][k], op[c][k]).powi(2))
            .sum::<f64>()
            .sqrt();
        let m = (0..3).map(|c| yp[c][k].powi(2)).sum::<f64>().sqrt();
        match frames.last_mut() {
            Some((s, dm, mm)) if *s == fs[k] as u64 => {
                *dm = if d.is_nan() { f64::NAN } else { dm.max(d) };
                *mm = mm.max(m);
            }
            _ => frames.push((fs[k] as u64, d, m)),
        }
    }
    let dpos = read(&example.join("divergence.csv"))?;
    let dsteps: Vec<u64> = col(&dpos, "step", "divergence.csv")?
        .iter()
        .map(|s| *s as u64)
        .collect();
    if dsteps != frames.iter().map(|f| f.0).collect::<Vec<_>>() {
        return Err("divergence.csv has other frames than the trajectory".into());
    }
    let twin = running_max(&col(&dpos, "max_dpos", "divergence.csv")?);
    let v = judge("positions", &frames, &twin, strict_until)?;
    let last_frame = frames.last().map_or(0, |f| f.0);
    notes.push(describe(
        &format!("positions ({} frames)", frames.len()),
        &v,
        last_frame,
    ));
    Ok(notes.join("; "))
}

/// With `sum_order = "yade"` (every export writes it) rheodem sums in YADE's order, and then
/// every trajectory value (positions, velocities, spins of every body at every frame) and every
/// timeseries column but the stresses (whose formulas differ from YADE's in the order of their
/// own terms) must be YADE's bit for bit. `Ok` with how many values were compared.
pub fn check_bit_for_bit(yade: &Path, ours: &Path) -> Result<usize, String> {
    let mut compared = 0;
    for (file, skip) in [("trajectory.csv", &[][..]), ("timeseries.csv", &PARTS[..])] {
        let (y, o) = (read(&yade.join(file))?, read(&ours.join(file))?);
        for name in &y.header {
            if skip.iter().any(|p| name.starts_with(&format!("{p}_"))) || name == "phi" {
                continue;
            }
            let (a, b) = (col(&y, name, file)?, col(&o, name, file)?);
            if a.len() != b.len() {
                return Err(format!("{file}: column {name} has other rows"));
            }
            if let Some(k) = (0..a.len()).find(|&k| !same_bits(a[k], b[k])) {
                return Err(format!(
                    "{file}: {name} not bit for bit from row {k}: YADE {:e}, rheodem {:e}",
                    a[k], b[k]
                ));
            }
            compared += a.len();
        }
    }
    Ok(compared)
}

/// Through which step each example must hold [`RTOL`] without the twin allowance (its README
/// says why).
pub fn strict_until(name: &str) -> Option<u64> {
    match name {
        "shearFlowTwoSpheres" => Some(999),
        "SimpleShear_lubrication" => Some(STRICT_SIMPLE_SHEAR),
        _ => None,
    }
}

/// SimpleShear_lubrication (compression): rheodem within 1e-8 of YADE through this step: the
/// whole run, since with YADE's order of the sums the trajectory is YADE's bit for bit.
const STRICT_SIMPLE_SHEAR: u64 = 999;
