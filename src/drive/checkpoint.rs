//! Checkpoints: everything a run needs to continue bit for bit, in `OUT/checkpoint.bin`,
//! written atomically (temporary file, flushed to disk, then renamed) and read back with its
//! layout checked: its first line names the layout (format) and the rheodem that wrote it, so that
//! a checkpoint of another layout is refused with one line saying both, instead of being misread.

use std::io::{BufRead, Write};
use std::path::Path;

use serde::{Deserialize, Serialize};

use super::output::InteractionKey;
use super::protocol::Sample;
use super::stepping::Updaters;
use crate::engine::simulation::Snapshot;
use crate::error::Error;

/// The layout of `checkpoint.bin`: raised whenever the state it holds changes shape (2: the
/// engine counters gained `batched`; 3: the interaction record laid out with its observer-only
/// outputs last; 4: it keeps only kn, ks and ln a of the pair parameters; 5: the normal force
/// among the observer-only outputs; 6: those outputs in an array of their own beside the
/// records; 7: the coupled integrator's settings and counters; 8: the bodies' blocked degrees
/// of freedom and the integrator's gravity; 9: whether the scene is periodic; 10: the per-body
/// materials; 11: the bodies' inertia computed as yade.utils.sphere does; 12: the coupled integrator's force_tol).
const CHECKPOINT_FORMAT: u32 = 14;

/// The first line of every checkpoint: the layout and the rheodem that wrote it.
fn checkpoint_header() -> String {
    format!(
        "rheodem checkpoint format {CHECKPOINT_FORMAT} written by rheodem {}\n",
        crate::VERSION
    )
}

/// The layout and writer a checkpoint's first line names: `(format, version)`, the version
/// `None` for the checkpoints of before it was written there; `None` for anything else.
fn parse_header(line: &str) -> Option<(u32, Option<&str>)> {
    let rest = line.strip_prefix("rheodem checkpoint format ")?;
    let (format, by) = match rest.split_once(" written by rheodem ") {
        Some((f, v)) => (f, Some(v)),
        None => (rest, None),
    };
    Some((format.parse().ok()?, by))
}

/// Everything needed to continue a run: the simulation, the updaters, and what the observers
/// had written (rows of each CSV file, the protocol's samples, the interaction set last
/// written).
#[derive(Serialize, Deserialize)]
pub struct Checkpoint {
    /// The simulation.
    pub sim: Snapshot,
    /// The protocol controller.
    pub controller: Option<super::protocol::Controller>,
    /// The time stepper.
    pub stepper: Option<crate::engine::timestep::StiffnessTimeStepper>,
    /// The protocol's samples so far.
    pub samples: Vec<Sample>,
    /// Data rows written to `timeseries.csv`.
    pub timeseries_rows: u64,
    /// Data rows written to `trajectory.csv`.
    pub trajectory_rows: u64,
    /// Data rows written to `interactions.csv`.
    pub interaction_rows: u64,
    /// The interaction set last written to `interactions.csv`.
    pub interaction_set: Vec<InteractionKey>,
    /// The run's step budget.
    pub steps_cap: u64,
}

/// The error of an I/O operation on `path`.
pub(crate) fn io_err(path: &Path) -> impl Fn(std::io::Error) -> Error + '_ {
    move |source| Error::Io {
        path: path.display().to_string(),
        source,
    }
}

impl Checkpoint {
    /// A checkpoint of `sim` and `updaters` with nothing written yet.
    pub fn new(sim: Snapshot, updaters: Updaters, steps_cap: u64) -> Self {
        Self {
            sim,
            controller: updaters.controller,
            stepper: updaters.stepper,
            samples: Vec::new(),
            timeseries_rows: 0,
            trajectory_rows: 0,
            interaction_rows: 0,
            interaction_set: Vec::new(),
            steps_cap,
        }
    }

    /// The updaters it holds.
    pub fn updaters(&self) -> Updaters {
        Updaters {
            stepper: self.stepper.clone(),
            controller: self.controller.clone(),
        }
    }

    /// Write `dir/checkpoint.bin` atomically.
    pub fn write(&self, dir: &Path) -> Result<(), Error> {
        let path = dir.join("checkpoint.bin");
        let tmp = dir.join("checkpoint.bin.tmp");
        let f = std::fs::File::create(&tmp).map_err(io_err(&tmp))?;
        let mut w = std::io::BufWriter::new(f);
        w.write_all(checkpoint_header().as_bytes())
            .map_err(io_err(&tmp))?;
        bincode::serialize_into(&mut w, self).map_err(|e| Error::Io {
            path: tmp.display().to_string(),
            source: std::io::Error::other(e.to_string()),
        })?;
        w.flush().map_err(io_err(&tmp))?;
        w.get_ref().sync_all().map_err(io_err(&tmp))?;
        std::fs::rename(&tmp, &path).map_err(io_err(&path))
    }

    /// Read `dir/checkpoint.bin`, refusing one of another layout.
    pub fn read(dir: &Path) -> Result<Self, Error> {
        let path = dir.join("checkpoint.bin");
        let f = std::fs::File::open(&path).map_err(io_err(&path))?;
        let mut r = std::io::BufReader::new(f);
        let bad = |what: String| Error::Io {
            path: path.display().to_string(),
            source: std::io::Error::other(what),
        };
        let mut found = Vec::new();
        r.read_until(b'\n', &mut found).map_err(io_err(&path))?;
        let found = String::from_utf8_lossy(&found);
        match parse_header(found.trim_end()) {
            Some((CHECKPOINT_FORMAT, _)) => {}
            Some((format, by)) => {
                let writer = by.map_or(
                    "a rheodem before checkpoints named their version".into(),
                    |v| format!("rheodem {v}"),
                );
                return Err(bad(format!(
                    "written by {writer} in checkpoint format {format}; this rheodem {} reads \
                     format {CHECKPOINT_FORMAT}: run from the start, or resume with the version that \
                     wrote it",
                    crate::VERSION
                )));
            }
            None => {
                return Err(bad(
                    "not a rheodem checkpoint, or one from before checkpoints carried their format"
                        .into(),
                ))
            }
        }
        bincode::deserialize_from(r).map_err(|e| bad(format!("damaged rheodem checkpoint: {e}")))
    }
}

/// Keep the header and the first `rows` data rows of a CSV file (on resume: the rows the
/// checkpoint had written).
pub fn truncate_csv(path: &Path, rows: u64) -> Result<(), Error> {
    let text = std::fs::read_to_string(path).map_err(io_err(path))?;
    let kept: Vec<&str> = text.lines().take(rows as usize + 1).collect();
    std::fs::write(path, kept.join("\n") + "\n").map_err(io_err(path))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn headers_name_format_and_writer() {
        let h = checkpoint_header();
        assert_eq!(
            parse_header(h.trim_end()),
            Some((CHECKPOINT_FORMAT, Some(crate::VERSION)))
        );
        // A checkpoint of before the version was written is still read by its format.
        assert_eq!(parse_header("rheodem checkpoint format 6"), Some((6, None)));
        assert_eq!(parse_header("rheodem checkpoint format x"), None);
        assert_eq!(parse_header("\u{7}garbage"), None);
    }
}
