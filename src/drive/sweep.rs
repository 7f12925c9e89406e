//! Sweeps: a grid of flow-curve points φ × γ̇*, one directory per point, run in parallel on the
//! local cores (each point a `rheodem run` child process with one thread), points already done
//! skipped and interrupted ones resumed, and `flowcurves.csv` collected at the end. For clusters,
//! a Slurm job-array script runs one point per array task in the same layout.
//!
//! Each point is `replicas` runs (default 3) that differ only in their seed, so that every
//! point of `flowcurves.csv` has an error bar from the scatter between seeds.
//!
//! ```toml
//! [sweep]
//! phi = [0.55, 0.60]                                          # a list, or
//! gdot_star = { from = 1e-4, to = 1e-2, count = 3, log = true }   # a range (log or linear)
//! jobs = 2                                                    # parallel points (default: cores)
//! replicas = 3                                                # runs per point (default 3)
//! [suspension]          # the base point, without phi and gdot_star (docs/protocol.md)
//! n = 250
//! [protocol]            # optional, as in a suspension file
//! [law]                 # optional
//! ```

use std::path::{Path, PathBuf};
use std::process::Command;

use crate::config::reader::{parse_toml, TableReader};
use crate::config::suspension::{Suspension, MAX_REPLICAS};
use crate::drive::summary::Summary;
use crate::error::{ConfigError, Error};

/// Replicas per point of a sweep unless `[sweep] replicas` says otherwise.
pub const DEFAULT_SWEEP_REPLICAS: usize = 3;

/// A parsed sweep.
#[derive(Debug, Clone)]
pub struct Sweep {
    /// Volume fractions.
    pub phi: Vec<f64>,
    /// Dimensionless shear rates.
    pub gdot_star: Vec<f64>,
    /// Parallel points.
    pub jobs: usize,
    /// Runs per point (seeds seed, seed + 1, …).
    pub replicas: usize,
    /// The base suspension file text without `phi`/`gdot_star` (re-emitted per point).
    base: toml::Table,
}

fn axis(t: &mut TableReader, key: &str, lo: f64, hi: f64) -> Result<Vec<f64>, ConfigError> {
    let field = t.field(key);
    if t.is_table(key) {
        let sub = t.table_req(key)?;
        let mut r = sub.allow_only(&["from", "to", "count", "log"])?;
        let from = r.f64_req("from")?;
        let to = r.f64_req("to")?;
        let count = r.i64_req("count")?;
        let log = r.bool_or("log", false)?;
        r.finish()?;
        if !(1..=10_000).contains(&count) {
            return Err(ConfigError::new(
                format!("{field}.count"),
                count.to_string(),
                "must be in 1..=10000",
            ));
        }
        if log && (from <= 0. || to <= 0.) {
            return Err(ConfigError::new(
                format!("{field}.from"),
                from.to_string(),
                "a log range needs from, to > 0",
            ));
        }
        let n = count as usize;
        let v: Vec<f64> = (0..n)
            .map(|k| {
                let f = if n == 1 {
                    0.0
                } else {
                    k as f64 / (n - 1) as f64
                };
                let x = if k == 0 {
                    from
                } else if k == n - 1 {
                    to
                } else if log {
                    (from.ln() + f * (to.ln() - from.ln())).exp()
                } else {
                    from + f * (to - from)
                };
                // Twelve significant digits: no 0.0010000000000000002 in directory names.
                format!("{x:.11e}").parse::<f64>().expect("formatted float")
            })
            .collect();
        return check(field, v, lo, hi);
    }
    let list = t.vec_f64_opt(key)?.ok_or_else(|| {
        ConfigError::new(
            field.clone(),
            "<missing>",
            "is required (a list or {from, to, count, log})",
        )
    })?;
    check(field, list, lo, hi)
}

fn check(field: String, v: Vec<f64>, lo: f64, hi: f64) -> Result<Vec<f64>, ConfigError> {
    if v.is_empty() {
        return Err(ConfigError::new(field, "[]", "must not be empty"));
    }
    for x in &v {
        if !(*x > lo && *x <= hi) {
            return Err(ConfigError::new(
                field,
                x.to_string(),
                format!("values must be in ({lo}, {hi}]"),
            ));
        }
    }
    Ok(v)
}

impl Sweep {
    /// Parse and validate (each point is validated as a suspension file).
    pub fn from_toml(text: &str) -> Result<Self, ConfigError> {
        let root = parse_toml(text)?;
        let mut r =
            TableReader::new("", &root).allow_only(&["sweep", "suspension", "protocol", "law"])?;
        let mut s = r
            .table_req("sweep")?
            .allow_only(&["phi", "gdot_star", "jobs", "replicas"])?;
        let phi = axis(&mut s, "phi", 0.0, 0.95)?;
        let gdot_star = axis(&mut s, "gdot_star", 0.0, 1.0)?;
        let cores = std::thread::available_parallelism()
            .map(|n| n.get())
            .unwrap_or(1) as i64;
        let jobs = s.i64_or("jobs", cores)?;
        if !(1..=1024).contains(&jobs) {
            return Err(ConfigError::new(
                s.field("jobs"),
                jobs.to_string(),
                "must be in 1..=1024",
            ));
        }
        let replicas = s.i64_or("replicas", DEFAULT_SWEEP_REPLICAS as i64)?;
        if !(1..=MAX_REPLICAS as i64).contains(&replicas) {
            return Err(ConfigError::new(
                s.field("replicas"),
                replicas.to_string(),
                format!("must be in 1..={MAX_REPLICAS}"),
            ));
        }
        s.finish()?;
        let _ = r.table_req("suspension")?;
        let _ = r.table_opt("protocol")?;
        let _ = r.table_opt("law")?;
        r.finish()?;
        let mut base = root.clone();
        base.remove("sweep");
        if let Some(toml::Value::Table(t)) = base.get("suspension") {
            for k in ["phi", "gdot_star", "replicas"] {
                if t.contains_key(k) {
                    return Err(ConfigError::new(
                        format!("suspension.{k}"),
                        t[k].to_string(),
                        format!("is set by [sweep] {k}; remove it"),
                    ));
                }
            }
        }
        let sweep = Self {
            phi,
            gdot_star,
            jobs: jobs as usize,
            replicas: replicas as usize,
            base,
        };
        for (_, text) in sweep.points() {
            Suspension::from_toml(&text)?;
        }
        Ok(sweep)
    }

    /// Read a sweep file.
    pub fn from_file(path: &Path) -> Result<Self, Error> {
        let text = std::fs::read_to_string(path).map_err(|source| Error::Io {
            path: path.display().to_string(),
            source,
        })?;
        Self::from_toml(&text).map_err(|source| Error::Config {
            path: path.display().to_string(),
            source,
        })
    }

    /// Every point: its directory name and its suspension file text, φ-major.
    pub fn points(&self) -> Vec<(String, String)> {
        let mut out = Vec::new();
        for &phi in &self.phi {
            for &g in &self.gdot_star {
                let mut t = self.base.clone();
                if let Some(toml::Value::Table(s)) = t.get_mut("suspension") {
                    s.insert("phi".into(), toml::Value::Float(phi));
                    s.insert("gdot_star".into(), toml::Value::Float(g));
                    s.insert(
                        "replicas".into(),
                        toml::Value::Integer(self.replicas as i64),
                    );
                }
                out.push((format!("phi_{phi:.5}_gdot_{g:.4e}"), t.to_string()));
            }
        }
        out
    }

    /// Write every point's `suspension.toml` under `out`; returns the point directories.
    pub fn lay_out(&self, out: &Path) -> Result<Vec<PathBuf>, Error> {
        std::fs::create_dir_all(out).map_err(|source| Error::Io {
            path: out.display().to_string(),
            source,
        })?;
        let out = &out.canonicalize().map_err(|source| Error::Io {
            path: out.display().to_string(),
            source,
        })?;
        let mut dirs = Vec::new();
        for (name, text) in self.points() {
            let d = out.join(name);
            std::fs::create_dir_all(&d).map_err(|source| Error::Io {
                path: d.display().to_string(),
                source,
            })?;
            let f = d.join("suspension.toml");
            let header = "# A point of a rheodem sweep (written by `rheodem sweep`).\n";
            std::fs::write(&f, format!("{header}{text}")).map_err(|source| Error::Io {
                path: f.display().to_string(),
                source,
            })?;
            dirs.push(d);
        }
        Ok(dirs)
    }
}

/// What a sweep did.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepOutcome {
    /// Points it ran (finished or failed).
    pub ran: usize,
    /// Points done already.
    pub done_before: usize,
    /// Points another sweep process was running ([`Claim`]), left to it.
    pub running_elsewhere: usize,
    /// The points that failed.
    pub failed: Vec<String>,
}

/// Run every point not yet done and not being run by another sweep (at most `limit` of them,
/// in the sweep's order, when given: one slice of a campaign), `jobs` at a time, then collect.
pub fn run_sweep(
    sweep: &Sweep,
    out: &Path,
    rheodem: &Path,
    limit: Option<usize>,
) -> Result<SweepOutcome, Error> {
    let dirs = sweep.lay_out(out)?;
    let open: Vec<&PathBuf> = dirs
        .iter()
        .filter(|d| !d.join("summary.json").exists())
        .collect();
    let done_before = dirs.len() - open.len();
    let mut todo: Vec<&PathBuf> = open.iter().copied().filter(|d| !Claim::held(d)).collect();
    let running_elsewhere = std::sync::atomic::AtomicUsize::new(open.len() - todo.len());
    if let Some(limit) = limit {
        todo.truncate(limit);
    }
    let next = std::sync::atomic::AtomicUsize::new(0);
    let ran = std::sync::atomic::AtomicUsize::new(0);
    let failed = std::sync::Mutex::new(Vec::new());
    std::thread::scope(|s| {
        for _ in 0..sweep.jobs.min(todo.len().max(1)) {
            s.spawn(|| loop {
                let k = next.fetch_add(1, std::sync::atomic::Ordering::SeqCst);
                let Some(d) = todo.get(k) else { break };
                // Claimed since the listing by another sweep, or finished by it.
                let Some(_claim) = Claim::take(d) else {
                    running_elsewhere.fetch_add(1, std::sync::atomic::Ordering::SeqCst);
                    continue;
                };
                if d.join("summary.json").exists() {
                    continue;
                }
                let mut cmd = Command::new(rheodem);
                cmd.arg("run")
                    .arg(d.join("suspension.toml"))
                    .arg("--out")
                    .arg(d)
                    .arg("--quiet");
                // An unfinished point: continued (its finished replicas kept, the others
                // from their checkpoints), else run again over whatever a killed run left
                // (the sweep's own directory, no result in it).
                if started(d) {
                    cmd.arg("--resume");
                } else {
                    cmd.arg("--force");
                }
                cmd.env("RAYON_NUM_THREADS", "1");
                let log = std::fs::File::create(d.join("log.txt"));
                if let Ok(f) = log {
                    let f2 = f.try_clone();
                    cmd.stdout(f);
                    if let Ok(f2) = f2 {
                        cmd.stderr(f2);
                    }
                }
                let ok = cmd.status().map(|s| s.success()).unwrap_or(false);
                ran.fetch_add(1, std::sync::atomic::Ordering::SeqCst);
                eprintln!(
                    "rheodem sweep: {} {}",
                    if ok { "done" } else { "FAILED" },
                    d.display()
                );
                if !ok {
                    failed.lock().expect("lock").push(d.display().to_string());
                }
            });
        }
    });
    collect(out)?;
    let running_elsewhere = running_elsewhere.into_inner();
    let failed = failed.into_inner().expect("lock");
    Ok(SweepOutcome {
        ran: ran.into_inner(),
        done_before,
        running_elsewhere,
        failed,
    })
}

/// One sweep process's claim on a point: `DIR/running.lock`, created exclusively and holding
/// the process id, removed when the point ends. Two sweeps of one folder (two slices of a
/// campaign started on one clone) therefore never run the same point; a lock whose process is
/// gone (a killed sweep) is taken over.
pub struct Claim(PathBuf);

impl Claim {
    const FILE: &'static str = "running.lock";

    /// Whether a live process other than this one holds the point's lock.
    pub fn held(d: &Path) -> bool {
        let pid = std::fs::read_to_string(d.join(Self::FILE))
            .ok()
            .and_then(|s| s.trim().parse::<u32>().ok());
        pid.is_some_and(|p| p != std::process::id() && process_alive(p))
    }

    /// Claim the point, unless a live process holds it.
    pub fn take(d: &Path) -> Option<Self> {
        use std::io::Write;
        let f = d.join(Self::FILE);
        for _ in 0..2 {
            match std::fs::OpenOptions::new()
                .write(true)
                .create_new(true)
                .open(&f)
            {
                Ok(mut file) => {
                    let _ = write!(file, "{}", std::process::id());
                    return Some(Self(f));
                }
                Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {
                    if Self::held(d) {
                        return None;
                    }
                    // Its process is gone: take it over.
                    let _ = std::fs::remove_file(&f);
                }
                // A folder where no lock can be written: run without one.
                Err(_) => return Some(Self(PathBuf::new())),
            }
        }
        None
    }
}

impl Drop for Claim {
    fn drop(&mut self) {
        if !self.0.as_os_str().is_empty() {
            let _ = std::fs::remove_file(&self.0);
        }
    }
}

/// Whether process `pid` exists (`kill(pid, 0)`; where that is not known, assume it does).
fn process_alive(pid: u32) -> bool {
    #[cfg(unix)]
    {
        // SAFETY: signal 0 only checks that the process exists and may be signalled.
        let rc = unsafe { libc::kill(pid as libc::pid_t, 0) };
        rc == 0 || std::io::Error::last_os_error().raw_os_error() == Some(libc::EPERM)
    }
    #[cfg(not(unix))]
    {
        let _ = pid;
        true
    }
}

/// Whether a point directory holds a run to continue: a checkpoint, or replica directories.
fn started(d: &Path) -> bool {
    d.join("checkpoint.bin").exists()
        || std::fs::read_dir(d).is_ok_and(|mut e| {
            e.any(|e| e.is_ok_and(|e| e.file_name().to_string_lossy().starts_with("replica_")))
        })
}

/// The columns of `flowcurves.csv`: each `_sem` is the error bar of summary.json (the
/// replicas' standard error when `n_replicas` ≥ 2, else one run's).
pub const FLOWCURVE_COLUMNS: [&str; 17] = [
    "phi",
    "gdot_star",
    "eta_tau",
    "eta_tau_sem",
    "eta_p",
    "eta_p_sem",
    "mu",
    "mu_sem",
    "z",
    "p_star",
    "j",
    "z_sem",
    "phi_measured",
    "reliable",
    "n_replicas",
    "p_star_sem",
    "j_sem",
];

/// A flowcurves.csv row of a point's summary, in [`FLOWCURVE_COLUMNS`] order.
fn flowcurve_row(s: &Summary) -> Vec<f64> {
    let (m, e) = (|k: &str| s.get(k).mean, |k: &str| s.get(k).error);
    vec![
        s.phi(),
        s.gdot_star(),
        m("eta_tau"),
        e("eta_tau"),
        m("eta_p"),
        e("eta_p"),
        m("mu"),
        e("mu"),
        m("z"),
        m("p_star"),
        m("j"),
        e("z"),
        m("phi_measured"),
        s.reliable() as u8 as f64,
        s.replicas as f64,
        e("p_star"),
        e("j"),
    ]
}

/// The columns of `costs.csv`: what each point cost, with the means over its replicas.
pub const COST_COLUMNS: [&str; 14] = [
    "phi",
    "gdot_star",
    "integrator",
    "replicas",
    "steps",
    "compression_steps",
    "shear_steps",
    "shear_dt_min",
    "shear_dt_max",
    "newton_per_step",
    "cg_per_newton",
    "wall_seconds",
    "cpu_seconds",
    "commit",
];

/// One point's row of `costs.csv` ([`COST_COLUMNS`]): steps, the shear's dt range and
/// iterations (the coupled integrator's; empty for the others, whose dt is fixed: their dt in
/// both dt columns), as means over the replicas, and the point's wall and CPU time.
fn cost_row(s: &Summary) -> Vec<String> {
    let runs: Vec<&serde_json::Value> = s.runs.iter().map(|r| &r.derived).collect();
    let num = |v: &serde_json::Value| v.as_f64().unwrap_or(f64::NAN);
    let mean = |f: &dyn Fn(&serde_json::Value) -> f64| -> String {
        let xs: Vec<f64> = runs.iter().map(|r| f(r)).collect();
        let m = xs.iter().sum::<f64>() / xs.len().max(1) as f64;
        if m.is_finite() {
            crate::drive::pair::fmt_f64(m)
        } else {
            String::new()
        }
    };
    let fold = |f: &dyn Fn(&serde_json::Value) -> f64, min: bool| -> String {
        let xs = runs.iter().map(|r| f(r));
        let x = if min {
            xs.fold(f64::INFINITY, f64::min)
        } else {
            xs.fold(f64::NEG_INFINITY, f64::max)
        };
        if x.is_finite() {
            crate::drive::pair::fmt_f64(x)
        } else {
            String::new()
        }
    };
    let coupled = |r: &serde_json::Value, k: &str| num(&r["coupled"][k]);
    let shear_dt = |r: &serde_json::Value, k: &str| match r["coupled"].is_object() {
        true => coupled(r, k),
        false => num(&r["dt"]),
    };
    let integrator = runs
        .first()
        .and_then(|r| r["integrator"].as_str())
        .unwrap_or("")
        .to_string();
    let opt = |x: Option<f64>| x.map(crate::drive::pair::fmt_f64).unwrap_or_default();
    vec![
        crate::drive::pair::fmt_f64(s.phi()),
        crate::drive::pair::fmt_f64(s.gdot_star()),
        integrator,
        s.replicas.to_string(),
        mean(&|r| num(&r["steps"])),
        mean(&|r| num(&r["switch_step"])),
        mean(&|r| num(&r["steps"]) - num(&r["switch_step"])),
        fold(&|r| shear_dt(r, "dt_min_used"), true),
        fold(&|r| shear_dt(r, "dt_max_used"), false),
        mean(&|r| coupled(r, "newton_iterations") / coupled(r, "steps")),
        mean(&|r| coupled(r, "cg_iterations") / coupled(r, "newton_iterations")),
        crate::drive::pair::fmt_f64(s.wall_seconds),
        opt(s.cpu_seconds),
        s.commit.clone().unwrap_or_default(),
    ]
}

/// Gather every `*/summary.json` under `dir` into `dir/flowcurves.csv` and what each point
/// cost into `dir/costs.csv` (both sorted by φ then γ̇*); returns the number of points (none:
/// nothing is written).
pub fn collect(dir: &Path) -> Result<usize, Error> {
    let mut rows: Vec<Vec<f64>> = Vec::new();
    let mut costs: Vec<(f64, f64, Vec<String>)> = Vec::new();
    let entries = std::fs::read_dir(dir).map_err(|source| Error::Io {
        path: dir.display().to_string(),
        source,
    })?;
    for e in entries.flatten() {
        let f = e.path().join("summary.json");
        if !f.exists() {
            continue;
        }
        let summary = Summary::read(&f)?;
        rows.push(flowcurve_row(&summary));
        costs.push((summary.phi(), summary.gdot_star(), cost_row(&summary)));
    }
    costs.sort_by(|a, b| {
        (a.0, a.1)
            .partial_cmp(&(b.0, b.1))
            .unwrap_or(std::cmp::Ordering::Equal)
    });
    rows.sort_by(|a, b| {
        (a[0], a[1])
            .partial_cmp(&(b[0], b[1]))
            .unwrap_or(std::cmp::Ordering::Equal)
    });
    if rows.is_empty() {
        return Ok(0);
    }
    let mut text = FLOWCURVE_COLUMNS.join(",") + "\n";
    for r in &rows {
        text += &r
            .iter()
            .map(|x| crate::drive::pair::fmt_f64(*x))
            .collect::<Vec<_>>()
            .join(",");
        text += "\n";
    }
    write_file(&dir.join("flowcurves.csv"), &text)?;
    let mut text = COST_COLUMNS.join(",") + "\n";
    for (_, _, r) in &costs {
        text += &r.join(",");
        text += "\n";
    }
    write_file(&dir.join("costs.csv"), &text)?;
    Ok(rows.len())
}

/// Write `text` to `path`, an error naming the path if that fails.
fn write_file(path: &Path, text: &str) -> Result<(), Error> {
    std::fs::write(path, text).map_err(|source| Error::Io {
        path: path.display().to_string(),
        source,
    })
}

/// A Slurm job-array script running one point per array task, in the layout of `run_sweep`.
pub fn slurm_script(dirs: &[PathBuf], rheodem: &Path) -> String {
    let list: Vec<String> = dirs
        .iter()
        .map(|d| format!("  {:?}", d.display().to_string()))
        .collect();
    format!(
        "#!/usr/bin/env bash\n\
         # A rheodem sweep as a Slurm job array: one flow-curve point per array task.\n\
         # Submit with: sbatch sweep.slurm ; then gather with: rheodem collect <this directory>\n\
         #SBATCH --job-name=rheodem-sweep\n\
         #SBATCH --array=0-{last}\n\
         #SBATCH --cpus-per-task=1\n\
         #SBATCH --time=48:00:00\n\
         set -euo pipefail\n\
         points=(\n{list}\n)\n\
         d=${{points[$SLURM_ARRAY_TASK_ID]}}\n\
         if [ -f \"$d/summary.json\" ]; then echo \"$d: done already\"; exit 0; fi\n\
         resume=(--force)\n\
         if [ -f \"$d/checkpoint.bin\" ] || compgen -G \"$d/replica_*\" > /dev/null; then resume=(--resume); fi\n\
         export RAYON_NUM_THREADS=${{SLURM_CPUS_PER_TASK:-1}}\n\
         exec {bin:?} run \"$d/suspension.toml\" --out \"$d\" --quiet \"${{resume[@]}}\"\n",
        last = dirs.len().saturating_sub(1),
        list = list.join("\n"),
        bin = rheodem.display().to_string(),
    )
}
