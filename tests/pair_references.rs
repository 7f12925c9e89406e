//! Force-law parity with YADE: one test per case in `reference/pair/`.
//!
//! For every `NAME.toml` with a `NAME.yade.csv` beside it (written by Debian's yade 2023.02a
//! through `yade_scripts/pair.py`), rheodem runs the case and every value of every row must be
//! YADE's **bit for bit**: the same `f64` (YADE's CSV holds Python's shortest round-trip repr,
//! rheodem's its own, so parsing both gives the exact doubles; +0 and −0 differ). A failing
//! column is reported with how many rows differ, the first of them, the largest distance in ulps
//! and the relative errors. Each warning YADE printed (counted in `NAME.yade.log`, which must
//! exist) must be counted the same number of times by rheodem. Adding a case file and its CSV
//! adds a test.
//!
//! `RHEODEM_PAIR_REFERENCE_DIR` points the harness at another directory of YADE outputs (CI
//! regenerates them live with `ci/regen_references.sh DIR` and runs this test against DIR).

use std::path::{Path, PathBuf};

use libtest_mimic::{Arguments, Failed, Trial};
use rheodem::config::PairCase;
use rheodem::drive::compare::{compare_tables, read_table, Table, Tolerance};
use rheodem::drive::pair::{header, run_pair};
use rheodem::law::LawEvents;

fn case_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("reference/pair")
}

fn yade_dir() -> PathBuf {
    std::env::var_os("RHEODEM_PAIR_REFERENCE_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(case_dir)
}

/// The warning counts in a `.yade.log` written by `ci/yade_guard.py`, as rheodem counts them.
fn yade_events(log: &str) -> LawEvents {
    let mut e = LawEvents::default();
    for line in log.lines() {
        let Some((count, msg)) = line.trim().split_once(" x ") else {
            continue;
        };
        let Ok(n) = count.trim().parse::<u64>() else {
            continue;
        };
        let slot = if msg.contains("minimal sub-step reached") {
            &mut e.min_sub_step
        } else if msg.contains("was used") {
            &mut e.second_root
        } else if msg.contains("nul gap found") {
            &mut e.null_gap
        } else if msg.contains("NULL GAP ON") {
            &mut e.zero_gap
        } else if msg.contains("Max Substepping reach") {
            &mut e.max_substepping
        } else if msg.contains("at starting point") {
            &mut e.negative_start
        } else if msg.contains("not implemented for resolution>") {
            &mut e.keps_ignored
        } else if msg.contains("Gap is negative or null") {
            &mut e.negative_gap
        } else {
            continue;
        };
        *slot += n;
    }
    e
}

fn run_case(toml_path: &Path, yade_csv: &Path, yade_log: &Path) -> Result<(), Failed> {
    let text =
        std::fs::read_to_string(toml_path).map_err(|e| format!("{}: {e}", toml_path.display()))?;
    let case = PairCase::from_toml(&text).map_err(|e| format!("{}: {e}", toml_path.display()))?;
    let run = run_pair(&case).map_err(|e| format!("rheodem failed: {e}"))?;
    let ours = Table {
        header: header(),
        rows: run
            .rows
            .iter()
            .map(|r| {
                r.fields()
                    .iter()
                    .map(|f| f.parse::<f64>().expect("own output"))
                    .collect()
            })
            .collect(),
    };
    let reference = read_table(yade_csv).map_err(|e| e.to_string())?;
    let report = compare_tables(
        &reference,
        &ours,
        &yade_csv.display().to_string(),
        "rheodem",
    )
    .map_err(|e| e.to_string())?;
    let reasons = report.reasons(&Tolerance::EXACT);
    if !reasons.is_empty() {
        return Err(format!(
            "not bit for bit with YADE in {} columns:\n  {}",
            reasons.len(),
            reasons.join("\n  ")
        )
        .into());
    }
    let log = std::fs::read_to_string(yade_log).map_err(|e| {
        format!(
            "{}: {e} (YADE's warning counts; ci/regen_references.sh writes it beside the CSV)",
            yade_log.display()
        )
    })?;
    let mut ours = run.events;
    ours.max_iter = 0; // YADE logs this one at debug level only
    let theirs = yade_events(&log);
    if ours != theirs {
        return Err(
            format!("warning counts differ:\n  yade    {theirs:?}\n  rheodem {ours:?}").into(),
        );
    }
    Ok(())
}

fn main() {
    let args = Arguments::from_args();
    let mut cases: Vec<PathBuf> = std::fs::read_dir(case_dir())
        .expect("reference/pair exists")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    cases.sort();
    let ydir = yade_dir();
    let trials: Vec<Trial> = cases
        .into_iter()
        .filter_map(|toml| {
            let name = toml.file_stem()?.to_str()?.to_string();
            let csv = ydir.join(format!("{name}.yade.csv"));
            let log = ydir.join(format!("{name}.yade.log"));
            Some(Trial::test(format!("pair::{name}"), move || {
                if !csv.exists() {
                    return Err(format!(
                        "{} has no YADE reference {}: run ci/regen_references.sh",
                        toml.display(),
                        csv.display()
                    )
                    .into());
                }
                run_case(&toml, &csv, &log)
            }))
        })
        .collect();
    assert!(
        !trials.is_empty(),
        "no pair reference cases found in {}",
        ydir.display()
    );
    libtest_mimic::run(&args, trials).exit();
}
