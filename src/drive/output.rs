//! Output files of a scene run (`docs/scene-format.md`): `timeseries.csv`, `trajectory.csv`.
//! Rows are flushed as they are written, so a killed run keeps everything up to its last row.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use crate::drive::pair::fmt_f64;
use crate::engine::simulation::Simulation;
use crate::engine::stress::StressParts;
use crate::error::Error;
use crate::vec3::Mat3;

const AXES: [&str; 9] = ["xx", "xy", "xz", "yx", "yy", "yz", "zx", "zy", "zz"];

/// The `timeseries.csv` header.
pub fn timeseries_header() -> Vec<String> {
    let mut h: Vec<String> = vec!["step".into(), "time".into(), "dt".into()];
    for prefix in ["trsf", "h"] {
        h.extend(AXES.iter().map(|a| format!("{prefix}_{a}")));
    }
    h.extend(["volume", "phi", "porosity", "interactions", "contacts"].map(String::from));
    for prefix in ["nc", "sc", "nl", "sl", "kin"] {
        h.extend(AXES.iter().map(|a| format!("{prefix}_{a}")));
    }
    h
}

fn push_mat(row: &mut Vec<String>, m: &Mat3) {
    for i in 0..3 {
        for j in 0..3 {
            row.push(fmt_f64(m[(i, j)]));
        }
    }
}

fn io(path: &Path) -> impl Fn(std::io::Error) -> Error + '_ {
    move |source| Error::Io {
        path: path.display().to_string(),
        source,
    }
}

/// A CSV file written row by row and flushed after each row.
pub struct CsvSink {
    path: PathBuf,
    w: BufWriter<File>,
}

impl CsvSink {
    /// Create (truncate) `path` and write the header.
    pub fn create(path: &Path, header: &[String]) -> Result<Self, Error> {
        let f = File::create(path).map_err(io(path))?;
        let mut s = Self {
            path: path.to_path_buf(),
            w: BufWriter::new(f),
        };
        s.row(header)?;
        Ok(s)
    }

    /// Append to an existing file (for resumed runs).
    pub fn append(path: &Path) -> Result<Self, Error> {
        let f = std::fs::OpenOptions::new()
            .append(true)
            .open(path)
            .map_err(io(path))?;
        Ok(Self {
            path: path.to_path_buf(),
            w: BufWriter::new(f),
        })
    }

    /// Write one row and flush it.
    pub fn row(&mut self, fields: &[String]) -> Result<(), Error> {
        let p = self.path.clone();
        writeln!(self.w, "{}", fields.join(",")).map_err(io(&p))?;
        self.w.flush().map_err(io(&p))
    }
}

/// The timeseries row of the step just completed (`step` and `time` as during that step), with
/// its stresses `s` ([`crate::engine::stress::stresses`]).
pub fn timeseries_row(
    sim: &Simulation,
    step: u64,
    time: f64,
    dt: f64,
    s: &StressParts,
) -> Vec<String> {
    let mut row = vec![step.to_string(), fmt_f64(time), fmt_f64(dt)];
    push_mat(&mut row, &sim.cell.trsf);
    push_mat(&mut row, &sim.cell.h);
    row.push(fmt_f64(sim.volume()));
    row.push(fmt_f64(sim.phi()));
    row.push(fmt_f64(sim.porosity()));
    row.push(sim.interaction_count().to_string());
    row.push(sim.contacts().to_string());
    for (_, m) in s.named() {
        push_mat(&mut row, m);
    }
    row
}

/// The `trajectory.csv` header.
pub fn trajectory_header() -> Vec<String> {
    [
        "step", "id", "x", "y", "z", "vx", "vy", "vz", "wx", "wy", "wz",
    ]
    .map(String::from)
    .to_vec()
}

/// The `interactions.csv` header. The file holds the set of real interactions at the end of
/// step 0 (`change` = 1 for every row), then for every later step the changes: `change` = 1 for
/// an interaction that appeared, −1 for one that is gone; bodies `id1 < id2`, `id2` seen through
/// the image `cell_x, cell_y, cell_z` (YADE `cellDist`); rows of a step sorted by
/// `(change, id1, id2, cell)`.
pub fn interactions_header() -> Vec<String> {
    ["step", "change", "id1", "id2", "cell_x", "cell_y", "cell_z"]
        .map(String::from)
        .to_vec()
}

/// One interaction as `interactions.csv` names it.
pub type InteractionKey = (u32, u32, [i32; 3]);

/// Write the changes of the interaction set since `prev` (the set written last, empty before
/// step 0) and make `prev` the current set; returns the number of rows.
pub fn interaction_changes(
    sink: &mut CsvSink,
    prev: &mut Vec<InteractionKey>,
    sim: &mut Simulation,
    step: u64,
) -> Result<u64, Error> {
    let mut now: Vec<InteractionKey> = sim
        .interactions()
        .iter()
        .map(|it| (it.i, it.j, it.cell_dist))
        .collect();
    now.sort_unstable();
    let gone = prev.iter().filter(|k| now.binary_search(k).is_err());
    let new = now.iter().filter(|k| prev.binary_search(k).is_err());
    let mut rows = 0;
    for (change, keys) in [(-1, gone.collect::<Vec<_>>()), (1, new.collect())] {
        for (i, j, c) in keys {
            writeln!(sink.w, "{step},{change},{i},{j},{},{},{}", c[0], c[1], c[2])
                .map_err(io(&sink.path.clone()))?;
            rows += 1;
        }
    }
    *prev = now;
    let p = sink.path.clone();
    sink.w.flush().map_err(io(&p))?;
    Ok(rows)
}

/// Write one trajectory frame.
pub fn trajectory_frame(sink: &mut CsvSink, sim: &Simulation, step: u64) -> Result<(), Error> {
    let p = &sim.particles;
    for b in 0..p.len() {
        let (x, v, w) = (p.pos[b], p.vel[b], p.ang_vel[b]);
        let row = vec![
            step.to_string(),
            b.to_string(),
            fmt_f64(x.x),
            fmt_f64(x.y),
            fmt_f64(x.z),
            fmt_f64(v.x),
            fmt_f64(v.y),
            fmt_f64(v.z),
            fmt_f64(w.x),
            fmt_f64(w.y),
            fmt_f64(w.z),
        ];
        writeln!(sink.w, "{}", row.join(",")).map_err(io(&sink.path.clone()))?;
    }
    let p = sink.path.clone();
    sink.w.flush().map_err(io(&p))
}
