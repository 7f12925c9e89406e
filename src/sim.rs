//! A many-body simulation in a periodic cell: one time step in YADE's order.
//!
//! 1. **cell** — `Cell::integrateAndUpdate`, then `flipCell` when asked (YADE's step prologue);
//! 2. **neighbours** — the Verlet list is rebuilt when needed; candidates not yet interacting are
//!    tested with the detection distance and become interactions (collider + `Ig2`);
//! 3. **pair forces** — for every interaction, in parallel: geometry (`ScGeom`), then the law;
//!    each pair writes only its own record;
//! 4. **gather** — each body sums its pairs' forces and torques in interaction order (bitwise
//!    the same for any number of threads); interactions the law ended are dropped;
//! 5. **integration** — the NewtonIntegrator (a pending velocity gradient takes effect first);
//! 6. **observables** — sampled by the caller after the step, as YADE's recorder does.

use rayon::prelude::*;

use crate::cell::{int_mat_vec, inverse_flip, PeriodicCell};
use crate::config::scene::Scene;
use crate::error::{Error, LawError};
use crate::geometry::{within_detection, ScGeom};
use crate::integrator::Newton;
use crate::interactions::{Adjacency, Interaction};
use crate::law::{
    BodyMotion, FluidParams, LawEvents, LawOutcome, LubricationLaw, Material, PairParams,
};
use crate::neighbors::NeighborList;
use crate::particles::Particles;
use crate::vec3::Vec3;

/// Counters of what the engine did.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct EngineCounters {
    /// Interactions created.
    pub created: u64,
    /// Interactions ended by the law.
    pub ended: u64,
    /// Cell flips.
    pub flips: u64,
}

/// The whole state of a run.
pub struct Simulation {
    /// The periodic cell.
    pub cell: PeriodicCell,
    /// The spheres.
    pub particles: Particles,
    /// Real interactions, sorted by `(i, j)`.
    pub interactions: Vec<Interaction>,
    adjacency: Adjacency,
    /// Candidate pairs.
    pub neighbors: NeighborList,
    /// The law.
    pub law: LubricationLaw,
    /// Fluid parameters (Ip2).
    pub fluid: FluidParams,
    /// Material of every sphere.
    pub material: Material,
    /// Detection factor.
    pub detection_factor: f64,
    /// Whether the cell flips automatically.
    pub flip: bool,
    /// The integrator.
    pub newton: Newton,
    /// Time step [s].
    pub dt: f64,
    /// Index of the next step (YADE `O.iter`).
    pub iter: u64,
    /// Time at the start of the next step (YADE `O.time`) [s].
    pub time: f64,
    /// Warnings YADE would print, counted.
    pub events: LawEvents,
    /// Engine counters.
    pub counters: EngineCounters,
}

impl Simulation {
    /// Set up a scene at step 0 with time step `dt`.
    pub fn from_scene(scene: &Scene, dt: f64) -> Self {
        let mut particles = Particles::default();
        for s in &scene.spheres {
            particles.push(s.pos, s.radius, scene.material.density, s.vel, s.ang_vel);
        }
        let cell = PeriodicCell::new(scene.cell.h, scene.cell.vel_grad);
        // Skin: a tenth of the smallest radius (YADE's collider uses half of it as verletDist).
        let skin = 0.1 * particles.min_radius();
        Self {
            cell,
            particles,
            interactions: Vec::new(),
            adjacency: Adjacency::default(),
            neighbors: NeighborList::new(scene.detection_factor, skin),
            law: scene.law,
            fluid: scene.fluid,
            material: scene.material,
            detection_factor: scene.detection_factor,
            flip: scene.cell.flip,
            newton: Newton::new(scene.cell.homo_deform),
            dt,
            iter: 0,
            time: 0.0,
            events: LawEvents::default(),
            counters: EngineCounters::default(),
        }
    }

    /// Advance one step.
    pub fn step(&mut self) -> Result<(), Error> {
        let dt = self.dt;
        self.update_cell(dt);
        self.detect_new_interactions();
        self.compute_pair_forces()?;
        self.gather_forces();
        self.newton.step(&mut self.cell, &mut self.particles, dt);
        self.time += dt;
        self.iter += 1;
        Ok(())
    }

    /// Stage 1: the cell moves before any force is computed; a flip re-images interactions.
    fn update_cell(&mut self, dt: f64) {
        self.cell.integrate_and_update(dt);
        if self.flip {
            if let Some(f) = self.cell.flip() {
                let inv = inverse_flip(&f);
                for it in &mut self.interactions {
                    it.cell_dist = int_mat_vec(&inv, &it.cell_dist);
                }
                self.neighbors
                    .build(&self.cell.h, &self.particles.pos, &self.particles.radius);
                self.counters.flips += 1;
            }
        }
    }

    /// Stage 2: candidates within the detection distance become interactions.
    fn detect_new_interactions(&mut self) {
        let p = &self.particles;
        self.neighbors.update(&self.cell.h, &p.pos, &p.radius);
        let mut fresh = Vec::new();
        let mut k = 0;
        for c in &self.neighbors.candidates {
            while k < self.interactions.len() && self.interactions[k].key() < (c.i, c.j) {
                k += 1;
            }
            if k < self.interactions.len() && self.interactions[k].key() == (c.i, c.j) {
                continue;
            }
            let (i, j) = (c.i as usize, c.j as usize);
            let image = p.pos[j] + self.cell.shift_pos(&c.cell_dist);
            if within_detection(
                &p.pos[i],
                &image,
                p.radius[i],
                p.radius[j],
                self.detection_factor,
            ) {
                let params = PairParams::from_materials(
                    &self.material,
                    p.radius[i],
                    &self.material,
                    p.radius[j],
                    &self.fluid,
                );
                fresh.push(Interaction::new(c.i, c.j, c.cell_dist, params));
            }
        }
        if !fresh.is_empty() {
            self.counters.created += fresh.len() as u64;
            let old = std::mem::take(&mut self.interactions);
            self.interactions = merge_sorted(old, fresh);
            self.adjacency = Adjacency::build(p.len(), &self.interactions);
        }
    }

    /// Stage 3: geometry and law for every interaction, in parallel.
    fn compute_pair_forces(&mut self) -> Result<(), Error> {
        let p = &self.particles;
        let cell = &self.cell;
        let law = &self.law;
        let dt = self.dt;
        let (events, error) = self
            .interactions
            .par_iter_mut()
            .enumerate()
            .map(|(k, it)| {
                let mut ev = LawEvents::default();
                let err = pair_step(it, p, cell, law, dt, &mut ev)
                    .err()
                    .map(|e| (k, e));
                (ev, err)
            })
            .reduce(
                || (LawEvents::default(), None),
                |(mut a, ea), (b, eb)| {
                    a.add(&b);
                    let e = match (ea, eb) {
                        (Some(x), Some(y)) => Some(if x.0 <= y.0 { x } else { y }),
                        (x, y) => x.or(y),
                    };
                    (a, e)
                },
            );
        self.events.add(&events);
        if let Some((_, source)) = error {
            return Err(Error::Law {
                step: self.iter,
                source,
            });
        }
        Ok(())
    }

    /// Stage 4: per-body sums in a fixed order, then drop ended interactions.
    fn gather_forces(&mut self) {
        let inter = &self.interactions;
        let adj = &self.adjacency;
        let p = &mut self.particles;
        p.force
            .par_iter_mut()
            .zip(p.torque.par_iter_mut())
            .enumerate()
            .for_each(|(b, (f, t))| {
                let mut fs = Vec3::zeros();
                let mut ts = Vec3::zeros();
                for &(k, first) in &adj.entries[adj.start[b]..adj.start[b + 1]] {
                    let it = &inter[k as usize];
                    if it.ended {
                        continue;
                    }
                    if first {
                        fs += it.force1;
                        ts += it.torque1;
                    } else {
                        fs -= it.force1;
                        ts += it.torque2;
                    }
                }
                *f = fs;
                *t = ts;
            });
        let before = self.interactions.len();
        self.interactions.retain(|it| !it.ended);
        let ended = before - self.interactions.len();
        if ended > 0 {
            self.counters.ended += ended as u64;
            self.adjacency = Adjacency::build(self.particles.len(), &self.interactions);
        }
    }

    /// Number of interactions in asperity contact.
    pub fn contacts(&self) -> usize {
        self.interactions
            .iter()
            .filter(|it| it.state.contact)
            .count()
    }
}

/// One interaction's step: geometry update, then the law; the results stay in the record.
fn pair_step(
    it: &mut Interaction,
    p: &Particles,
    cell: &PeriodicCell,
    law: &LubricationLaw,
    dt: f64,
    events: &mut LawEvents,
) -> Result<(), LawError> {
    let (i, j) = (it.i as usize, it.j as usize);
    let motion = BodyMotion {
        pos1: p.pos[i],
        pos2: p.pos[j],
        vel1: p.vel[i],
        vel2: p.vel[j],
        ang_vel1: p.ang_vel[i],
        ang_vel2: p.ang_vel[j],
    };
    let shift2 = cell.shift_pos(&it.cell_dist);
    let previous = if it.has_geom { Some(&it.geom) } else { None };
    it.geom = ScGeom::compute(
        previous,
        &motion,
        p.radius[i],
        p.radius[j],
        &shift2,
        &cell.shift_vel(&it.cell_dist),
        dt,
    );
    it.has_geom = true;
    let shift_vel = cell.shift_vel_current(&it.cell_dist);
    match law.apply(
        &it.params,
        &mut it.state,
        &it.geom,
        &motion,
        &shift2,
        &shift_vel,
        dt,
        events,
    )? {
        LawOutcome::Applied {
            force1,
            torque1,
            torque2,
        } => {
            it.force1 = force1;
            it.torque1 = torque1;
            it.torque2 = torque2;
        }
        LawOutcome::Ended => it.ended = true,
    }
    Ok(())
}

/// Merge two vectors sorted by key.
fn merge_sorted(a: Vec<Interaction>, b: Vec<Interaction>) -> Vec<Interaction> {
    let mut out = Vec::with_capacity(a.len() + b.len());
    let mut ia = a.into_iter().peekable();
    let mut ib = b.into_iter().peekable();
    loop {
        match (ia.peek(), ib.peek()) {
            (Some(x), Some(y)) => {
                if x.key() <= y.key() {
                    out.push(ia.next().expect("peeked"));
                } else {
                    out.push(ib.next().expect("peeked"));
                }
            }
            (Some(_), None) => out.extend(ia.by_ref()),
            (None, Some(_)) => out.extend(ib.by_ref()),
            (None, None) => break,
        }
    }
    out
}
