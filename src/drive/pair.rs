//! The single-pair harness: two spheres in prescribed motion, the law evaluated every step, every
//! output YADE exposes recorded. It reproduces, step for step, what `yade_scripts/pair.py` makes
//! YADE do:
//!
//! 1. the periodic cell advances (`Cell::integrateAndUpdate`, before any engine);
//! 2. both spheres get this step's position and (angular) velocity — positions advance as
//!    `x[k] = x[k-1] + dt v[k-1]`;
//! 3. the collider and `Ig2_Sphere_Sphere_ScGeom` create the interaction when the centres are
//!    within `detection_factor (R₁ + R₂)`, with the nearest periodic image; an existing one has
//!    its geometry updated and keeps its image;
//! 4. `Ip2` sets the pair parameters of a new interaction, `Law2` computes forces and torques, and
//!    may end the interaction (then it can be created anew next step);
//! 5. the NewtonIntegrator makes a pending velocity gradient effective;
//! 6. the row of the step is recorded.

use std::io::Write;

use crate::config::PairCase;
use crate::engine::cell::PeriodicCell;
use crate::engine::geometry::{sc_geom, within_detection, BodyMotion, ImageVelocity};
use crate::error::{Error, LawError};
use crate::law::{LawEvents, LawOutcome, LubricationState, PairParams, ScGeom};
use crate::vec3::Vec3;

/// Names of the vector columns, each written as `_x`, `_y`, `_z`.
pub const VECTOR_COLUMNS: [&str; 8] = [
    "normal_force",
    "normal_contact_force",
    "normal_lubrication_force",
    "shear_force",
    "shear_contact_force",
    "shear_lubrication_force",
    "torque1",
    "torque2",
];

/// The CSV header shared with `yade_scripts/pair.py`.
pub fn header() -> Vec<String> {
    let mut h: Vec<String> = ["step", "time", "u", "ue", "contact", "slip"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    for v in VECTOR_COLUMNS {
        for a in ["x", "y", "z"] {
            h.push(format!("{v}_{a}"));
        }
    }
    h
}

/// What one step of the pair records.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PairRow {
    /// Step index (YADE `O.iter` during the step).
    pub step: u64,
    /// Time at the start of the step (YADE `O.time` during the step) \[s\].
    pub time: f64,
    /// Gap \[m\]; NaN without interaction.
    pub u: f64,
    /// Deflection \[m\]; NaN without interaction.
    pub ue: f64,
    /// Asperity contact.
    pub contact: bool,
    /// Coulomb slip.
    pub slip: bool,
    /// The eight vectors of [`VECTOR_COLUMNS`], in that order.
    pub vectors: [Vec3; 8],
}

impl PairRow {
    fn empty(step: u64, time: f64) -> Self {
        Self {
            step,
            time,
            u: f64::NAN,
            ue: f64::NAN,
            contact: false,
            slip: false,
            vectors: [Vec3::zeros(); 8],
        }
    }

    /// The row as CSV fields (shortest round-trip decimal form of each number).
    pub fn fields(&self) -> Vec<String> {
        let mut f = vec![
            self.step.to_string(),
            fmt_f64(self.time),
            fmt_f64(self.u),
            fmt_f64(self.ue),
            (self.contact as u8).to_string(),
            (self.slip as u8).to_string(),
        ];
        for v in &self.vectors {
            f.extend([fmt_f64(v.x), fmt_f64(v.y), fmt_f64(v.z)]);
        }
        f
    }
}

/// Shortest decimal text that reads back to the same f64 (as Python's `repr`).
pub fn fmt_f64(x: f64) -> String {
    if x.is_nan() {
        "nan".to_string()
    } else {
        format!("{x:?}")
    }
}

/// A live interaction of the pair.
struct PairInteraction {
    params: PairParams,
    state: LubricationState,
    geom: ScGeom,
    cell_dist: [i32; 3],
}

/// The result of running a pair case.
pub struct PairRun {
    /// One row per step.
    pub rows: Vec<PairRow>,
    /// Warnings YADE would have printed, counted.
    pub events: LawEvents,
    /// Steps at which an interaction was created.
    pub created: u64,
}

/// Run a pair case and collect its rows.
pub fn run_pair(case: &PairCase) -> Result<PairRun, Error> {
    let dt = case.dt;
    let [s1, s2] = &case.spheres;
    let mut cell = case
        .cell
        .as_ref()
        .map(|c| PeriodicCell::new(c.h, c.vel_grad));
    let mut pos = [s1.position, s2.position];
    let mut inter: Option<PairInteraction> = None;
    let mut events = LawEvents::default();
    let mut rows = Vec::with_capacity(case.steps as usize);
    let mut time = 0.0f64;
    let mut created = 0;

    for k in 0..case.steps {
        if let Some(c) = cell.as_mut() {
            c.integrate_and_update(dt);
        }
        if k > 0 {
            let prev = case.segment_at(k - 1);
            for (p, v) in pos.iter_mut().zip(prev.velocity.iter()) {
                *p += v * dt;
            }
        }
        let seg = case.segment_at(k);
        // Collider + Ig2: create the interaction when within detection range, else update it.
        let (cell_dist, previous_normal) = match inter.as_ref() {
            Some(i) => (i.cell_dist, Some(i.geom.normal)),
            None => (
                cell.as_ref()
                    .map_or([0; 3], |c| c.nearest_image(&pos[0], &pos[1])),
                None,
            ),
        };
        let (shift2, image) = match cell.as_ref() {
            Some(c) => (
                c.shift_pos(&cell_dist),
                ImageVelocity {
                    for_shear: c.shift_vel(&cell_dist),
                    current: c.shift_vel_current(&cell_dist),
                },
            ),
            None => (Vec3::zeros(), ImageVelocity::none()),
        };
        // The image position as YADE forms it, x₂ + shift (also without a cell: + 0).
        let motion = BodyMotion {
            pos1: pos[0],
            pos2: pos[1] + shift2,
            vel1: seg.velocity[0],
            vel2: seg.velocity[1],
            ang_vel1: seg.angular_velocity[0],
            ang_vel2: seg.angular_velocity[1],
        };
        let radii = (s1.radius, s2.radius);
        match inter.as_mut() {
            Some(i) => {
                i.geom = sc_geom(previous_normal.as_ref(), &motion, radii, &image, dt);
            }
            None => {
                if within_detection(
                    &motion.pos1,
                    &motion.pos2,
                    s1.radius,
                    s2.radius,
                    case.detection_factor,
                ) {
                    created += 1;
                    inter = Some(PairInteraction {
                        params: PairParams::from_materials(
                            &s1.material,
                            s1.radius,
                            &s2.material,
                            s2.radius,
                            &case.fluid,
                        ),
                        state: LubricationState::new(),
                        geom: sc_geom(None, &motion, radii, &image, dt),
                        cell_dist,
                    });
                }
            }
        }

        let mut row = PairRow::empty(k, time);
        if let Some(i) = inter.as_mut() {
            let outcome = case
                .law
                .apply(&i.params, &mut i.state, &i.geom, dt, &mut events)
                .map_err(|source: LawError| Error::Law { step: k, source })?;
            match outcome {
                LawOutcome::Ended => inter = None,
                LawOutcome::Applied {
                    torque1, torque2, ..
                } => {
                    let s = &i.state;
                    // YADE reads the torques from its force container, per-body sums that
                    // start at +0: a torque component of −0 is read there as +0.
                    let container = |t: Vec3| Vec3::zeros() + t;
                    row.u = s.u;
                    row.ue = s.ue;
                    row.contact = s.contact;
                    row.slip = s.slip;
                    row.vectors = [
                        s.normal_force,
                        s.normal_contact_force,
                        s.normal_lubrication_force,
                        s.shear_force,
                        s.shear_contact_force,
                        s.shear_lubrication_force,
                        container(torque1),
                        container(torque2),
                    ];
                }
            }
        }
        if let Some(c) = cell.as_mut() {
            c.commit_vel_grad();
        }
        rows.push(row);
        time += dt;
    }
    Ok(PairRun {
        rows,
        events,
        created,
    })
}

/// Write rows as CSV with the shared header.
pub fn write_csv(path: &std::path::Path, rows: &[PairRow]) -> Result<(), Error> {
    let io_err = |source| Error::Io {
        path: path.display().to_string(),
        source,
    };
    let tmp = path.with_extension("csv.tmp");
    {
        let f = std::fs::File::create(&tmp).map_err(io_err)?;
        let mut w = std::io::BufWriter::new(f);
        writeln!(w, "{}", header().join(",")).map_err(io_err)?;
        for r in rows {
            writeln!(w, "{}", r.fields().join(",")).map_err(io_err)?;
        }
        w.flush().map_err(io_err)?;
    }
    std::fs::rename(&tmp, path).map_err(io_err)
}
