//! Charts that say which normal resolution and time step to use, in two parts: the pair
//! ([`pair`]: the law of [`crate::law`] sampled on canonical pair motions and compared with the
//! continuous model it discretises, integrated to high accuracy) and the engine ([`engine`]: the
//! whole engine on small sheared suspensions).
//!
//! | module | holds |
//! |---|---|
//! | [`pair`] | two spheres in prescribed motion, the law stepped on them ([`pair::run_law`]) |
//! | [`pair::reference`] | the continuous model and its adaptive Dormand–Prince integrator with contact events |
//! | [`pair::work_precision`] | error against cost per method over a time-step sweep (`rheodem chart work-precision`) |
//! | [`pair::stability`] | maps of accurate / inaccurate / capped / failed over (dt/τ, u/a) (`rheodem chart stability`) |
//! | [`engine`] | many-body harness: a sheared state prepared once, continued per method, dt or law setting, blow-up checks |
//! | [`engine::work_precision`] | steady stresses against a small-dt run, against wall time per strain (`rheodem chart work-precision --many-body`) |
//! | [`engine::stability`] | largest stable dt against φ, γ̇*, St and the binding constraint (`rheodem chart engine-stability`) |
//! | [`engine::max_dist`] | steady stresses and cost against the lubrication range (`rheodem chart max-dist`) |
//! | [`command`] | the `rheodem chart` command line |

pub mod command;
pub mod engine;
pub mod pair;

use std::path::Path;

use crate::error::Error;

/// Write `prefix.csv` from a header and rows of fields.
pub(crate) fn write_csv(path: &Path, header: &[&str], rows: &[Vec<String>]) -> Result<(), Error> {
    let mut s = header.join(",");
    s.push('\n');
    for r in rows {
        s.push_str(&r.join(","));
        s.push('\n');
    }
    if let Some(d) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(d).map_err(|source| Error::Io {
            path: d.display().to_string(),
            source,
        })?;
    }
    std::fs::write(path, s).map_err(|source| Error::Io {
        path: path.display().to_string(),
        source,
    })
}

/// A number as CSV text (shortest round trip; `nan` for NaN).
pub(crate) fn num(x: f64) -> String {
    crate::drive::pair::fmt_f64(x)
}

pub(crate) use crate::figure::{sci, LogTicks, FONT};
