//! A many-body simulation in a periodic cell: one time step in YADE's order.
//!
//! 1. **cell** — `Cell::integrateAndUpdate`, then `flipCell` when asked (YADE's step prologue);
//! 2. **neighbours** — the Verlet list is rebuilt when needed; candidates not yet interacting
//!    (listed again after each rebuild and whenever an interaction ends) are tested with the
//!    detection distance and become interactions (collider + `Ig2`);
//! 3. **pair forces** — for every interaction, in parallel: geometry (`ScGeom`), then the law;
//!    each pair writes only its own record;
//! 4. **gather** — each body sums its pairs' forces and torques in interaction order (bitwise
//!    the same for any number of threads; on one thread the pair loop makes the same sums as
//!    it goes, in the same order);
//! 5. **integration** — the NewtonIntegrator (a pending velocity gradient takes effect first),
//!    in the same pass over the bodies as the gather; then interactions the law ended are
//!    dropped;
//! 6. **observables** — sampled by the caller after the step, as YADE's recorder does.

use rayon::prelude::*;
use std::sync::Mutex;

use crate::cell::{int_mat_vec, inverse_flip, PeriodicCell};
use crate::config::scene::Scene;
use crate::error::{Error, LawError};
use crate::geometry::within_detection;
use crate::integrator::{Integrator, Newton};
use crate::interactions::{Adjacency, Entry, Interaction, PairForces};
use crate::law::batch::{BatchContext, BatchStep, Lanes, BATCH};
use crate::law::kernel::{Kernel, PairInput};
use crate::law::{
    BodyMotion, FluidParams, LawEvents, LawOutcome, LubricationLaw, LubricationState, Material,
    PairObservables, PairParams, SharedParams, StoredParams,
};
use crate::neighbors::{Candidate, NeighborList};
use crate::particles::Particles;
use crate::self_coupling::{PairCoupling, SelfBlock};
use crate::vec3::Vec3;

/// Interactions per task of the parallel pair loop (fixed, so that nothing depends on the
/// number of threads).
const PAIR_CHUNK: usize = 256;

/// Bodies per task of the gather, and the granularity of the sections of bodies that each
/// thread starts on (the pair loop's sections follow them).
const BODY_BLOCK: usize = 32;

/// Candidates per task of the parallel search for new interactions (fixed, as above).
const CANDIDATE_CHUNK: usize = 2048;

/// A pair's viscous coefficients with its normal (implicit integrator).
type NormalCoupling = (PairCoupling, Vec3);

/// Counters of what the engine did.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct EngineCounters {
    /// Interactions created.
    pub created: u64,
    /// Interactions ended by the law.
    pub ended: u64,
    /// Cell flips.
    pub flips: u64,
    /// Pair steps done on the common path of the kernel's batch step ([`crate::law::batch`]);
    /// the others went through the scalar kernel.
    pub batched: u64,
}

/// Everything a run needs to continue bit for bit: the state without the neighbour list and
/// the storage layout, which do not change the results (`tests/engine.rs`).
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct Snapshot {
    cell: PeriodicCell,
    particles: Particles,
    interactions: Vec<Interaction>,
    observed: Vec<PairObservables>,
    law: LubricationLaw,
    fluid: FluidParams,
    material: Material,
    detection_factor: f64,
    flip: bool,
    skin: f64,
    newton: Newton,
    integrator: Integrator,
    dt: f64,
    iter: u64,
    time: f64,
    events: LawEvents,
    counters: EngineCounters,
}

/// The whole state of a run.
pub struct Simulation {
    /// The periodic cell.
    pub cell: PeriodicCell,
    /// The spheres.
    pub particles: Particles,
    /// Interactions sorted by `(i, j)`; entries whose `ended` flag is set are dead slots until
    /// the next [`Simulation::compact`].
    interactions: Vec<Interaction>,
    /// Interactions created since the last compaction, sorted by `(i, j)`.
    fresh: Vec<Interaction>,
    /// The observer-only outputs of `interactions`, aligned with them (kept apart so that the
    /// pair loop of a step nobody observes streams the records alone).
    observed: Vec<PairObservables>,
    /// The same for `fresh`.
    fresh_observed: Vec<PairObservables>,
    /// Dead slots in `interactions`.
    dead: usize,
    /// The `(i, j)` keys of `interactions`, dense, for the merge with the candidates.
    keys: Vec<(u32, u32)>,
    /// Per body, its interactions in the sorted storage, in key order (built after each
    /// compaction, when the gather first needs it).
    adjacency: Adjacency,
    /// The same for the fresh interactions (rebuilt whenever they change: O(N + fresh), where
    /// rebuilding both would be O(interactions) on every step that creates one).
    fresh_adjacency: Adjacency,
    /// `adjacency` no longer matches the sorted storage (it was compacted).
    adjacency_stale: bool,
    /// `fresh_adjacency` no longer matches the fresh interactions (some were created or
    /// dropped).
    fresh_stale: bool,
    /// Per body, this step's force and torque sums, when the pair loop made them (`sums_made`:
    /// on one thread, [`serial_pair_forces`]).
    sums: (Vec<Vec3>, Vec<Vec3>),
    /// This step's pair loop made the sums.
    sums_made: bool,
    /// The candidates that are not interactions: the only ones stage 2 tests.
    pending: Pending,
    /// This step's per-pair forces and torques, aligned with `interactions`.
    forces: Vec<PairForces>,
    /// The same for `fresh`.
    fresh_forces: Vec<PairForces>,
    /// Interactions the law ended this step (in the sorted storage, among the fresh ones).
    newly_ended: (usize, usize),
    /// Their keys.
    ended_keys: Vec<(u32, u32)>,
    /// Candidate pairs.
    pub neighbors: NeighborList,
    /// The law.
    pub law: LubricationLaw,
    /// The pair-step kernel, selected from `law`, `fluid` and `material` when the simulation
    /// is built ([`Kernel::select`]); select it again after changing any of them.
    pub kernel: Kernel,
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
    /// Explicit (YADE's) or with each sphere's own viscous coupling implicit.
    pub integrator: Integrator,
    /// Per body, the 6×6 self-coupling block of this step (implicit integrator only).
    self_blocks: Vec<SelfBlock>,
    /// Per interaction (sorted storage, then fresh), this step's viscous coefficients and
    /// normal (implicit integrator only; kept to reuse the allocation).
    couplings: (Vec<NormalCoupling>, Vec<NormalCoupling>),
    /// Time step \[s\].
    pub dt: f64,
    /// Index of the next step (YADE `O.iter`).
    pub iter: u64,
    /// Time at the start of the next step (YADE `O.time`) \[s\].
    pub time: f64,
    /// Warnings YADE would print, counted.
    pub events: LawEvents,
    /// Engine counters.
    pub counters: EngineCounters,
    /// Whether the next steps write every pair's observer-only outputs — its normal force and
    /// the parts of its force, its deflection and damping coefficients (read by the stress
    /// decomposition, the time stepper and the implicit integrator, always written for the
    /// latter). On by
    /// default; a driver that samples stresses only on some steps turns it off for the others
    /// (the batch step then leaves those outputs as they were: cheaper in memory traffic, and
    /// the dynamics is the same bit for bit).
    pub observe_parts: bool,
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
            fresh: Vec::new(),
            observed: Vec::new(),
            fresh_observed: Vec::new(),
            dead: 0,
            keys: Vec::new(),
            adjacency: Adjacency::default(),
            fresh_adjacency: Adjacency::default(),
            adjacency_stale: true,
            fresh_stale: true,
            sums: Default::default(),
            sums_made: false,
            pending: Pending::default(),
            forces: Vec::new(),
            fresh_forces: Vec::new(),
            newly_ended: (0, 0),
            ended_keys: Vec::new(),
            neighbors: NeighborList::new(scene.detection_factor, skin),
            law: scene.law,
            kernel: Kernel::select(&scene.law, &scene.fluid, &scene.material),
            fluid: scene.fluid,
            material: scene.material,
            detection_factor: scene.detection_factor,
            flip: scene.cell.flip,
            newton: Newton::new(scene.cell.homo_deform),
            integrator: scene.run.integrator,
            self_blocks: Vec::new(),
            couplings: Default::default(),
            dt,
            iter: 0,
            time: 0.0,
            events: LawEvents::default(),
            counters: EngineCounters::default(),
            observe_parts: true,
        }
    }

    /// Advance one step.
    pub fn step(&mut self) -> Result<(), Error> {
        let dt = self.dt;
        self.update_cell(dt);
        self.detect_new_interactions();
        self.compute_pair_forces()?;
        self.gather_and_integrate(dt);
        self.drop_ended();
        self.time += dt;
        self.iter += 1;
        Ok(())
    }

    /// A snapshot of the state, for checkpoints (compacts the storage first).
    pub fn snapshot(&mut self) -> Snapshot {
        self.compact();
        Snapshot {
            cell: self.cell.clone(),
            particles: self.particles.clone(),
            interactions: self.interactions.clone(),
            observed: self.observed.clone(),
            law: self.law,
            fluid: self.fluid,
            material: self.material,
            detection_factor: self.detection_factor,
            flip: self.flip,
            skin: self.neighbors.skin,
            newton: self.newton.clone(),
            integrator: self.integrator,
            dt: self.dt,
            iter: self.iter,
            time: self.time,
            events: self.events,
            counters: self.counters,
        }
    }

    /// Continue from a snapshot.
    pub fn from_snapshot(s: Snapshot) -> Self {
        let mut sim = Self {
            cell: s.cell,
            particles: s.particles,
            interactions: Vec::new(),
            fresh: s.interactions,
            observed: Vec::new(),
            fresh_observed: s.observed,
            dead: 0,
            keys: Vec::new(),
            adjacency: Adjacency::default(),
            fresh_adjacency: Adjacency::default(),
            adjacency_stale: true,
            fresh_stale: true,
            sums: Default::default(),
            sums_made: false,
            pending: Pending::default(),
            forces: Vec::new(),
            fresh_forces: Vec::new(),
            newly_ended: (0, 0),
            ended_keys: Vec::new(),
            neighbors: NeighborList::new(s.detection_factor, s.skin),
            law: s.law,
            kernel: Kernel::select(&s.law, &s.fluid, &s.material),
            fluid: s.fluid,
            material: s.material,
            detection_factor: s.detection_factor,
            flip: s.flip,
            newton: s.newton,
            integrator: s.integrator,
            self_blocks: Vec::new(),
            couplings: Default::default(),
            dt: s.dt,
            iter: s.iter,
            time: s.time,
            events: s.events,
            counters: s.counters,
            observe_parts: true,
        };
        sim.compact();
        sim
    }

    /// The live interactions, sorted by `(i, j)` (compacts the storage first).
    pub fn interactions(&mut self) -> &[Interaction] {
        self.compact();
        &self.interactions
    }

    /// The live interactions sorted by `(i, j)` with their law states whole — history and
    /// observer-only outputs joined (compacts the storage first).
    pub fn states(&mut self) -> Vec<(Interaction, LubricationState)> {
        self.compact();
        let joined = self.interactions.iter().zip(&self.observed);
        joined
            .map(|(it, o)| (it.clone(), LubricationState::join(&it.state, o)))
            .collect()
    }

    /// Every live interaction, in a fixed order (the sorted storage, then the fresh ones).
    pub fn live_interactions(&self) -> impl Iterator<Item = &Interaction> {
        self.live_pairs().map(|(it, _)| it)
    }

    /// Every live interaction with its observer-only outputs of the last step that wrote
    /// them (every step with [`Simulation::observe_parts`] on), in the same order as
    /// [`Simulation::live_interactions`].
    pub fn live_pairs(&self) -> impl Iterator<Item = (&Interaction, &PairObservables)> {
        let main = self.interactions.iter().zip(&self.observed);
        let fresh = self.fresh.iter().zip(&self.fresh_observed);
        main.chain(fresh).filter(|(it, _)| !it.ended)
    }

    /// Number of live interactions.
    pub fn interaction_count(&self) -> usize {
        self.interactions.len() - self.dead + self.fresh.len()
    }

    /// Fold the fresh interactions into the sorted storage and drop the dead slots.
    pub fn compact(&mut self) {
        if self.fresh.is_empty() && self.dead == 0 {
            return;
        }
        let mut main = (
            std::mem::take(&mut self.interactions),
            std::mem::take(&mut self.observed),
        );
        if self.dead > 0 {
            drop_ended_records(&mut main.0, &mut main.1);
        }
        let fresh = (
            std::mem::take(&mut self.fresh),
            std::mem::take(&mut self.fresh_observed),
        );
        (self.interactions, self.observed) = merge_sorted(main, fresh);
        self.dead = 0;
        (self.adjacency_stale, self.fresh_stale) = (true, true);
        self.keys = self.interactions.iter().map(|it| it.key()).collect();
        self.forces.clear();
        self.forces
            .resize(self.interactions.len(), PairForces::default());
        self.fresh_forces.clear();
    }

    /// Stage 1: the cell moves before any force is computed; a flip re-images interactions.
    fn update_cell(&mut self, dt: f64) {
        self.cell.integrate_and_update(dt);
        if self.flip {
            if let Some(f) = self.cell.flip() {
                let inv = inverse_flip(&f);
                for it in self.interactions.iter_mut().chain(self.fresh.iter_mut()) {
                    it.cell_dist = int_mat_vec(&inv, &it.cell_dist);
                }
                self.neighbors
                    .build(&self.cell.h, &self.particles.pos, &self.particles.radius);
                self.counters.flips += 1;
            }
        }
    }

    /// Stage 2: candidates within the detection distance become interactions.
    ///
    /// Only the candidates that are not interactions are tested (the pending list); the
    /// pairs created come out in key order, whatever the number of threads.
    fn detect_new_interactions(&mut self) {
        if self
            .neighbors
            .update(&self.cell.h, &self.particles.pos, &self.particles.radius)
        {
            self.compact();
        }
        if self.pending.built_with != Some(self.neighbors.builds) {
            self.pending.pairs = self.unmatched_candidates();
            self.pending.built_with = Some(self.neighbors.builds);
        }
        let (p, cell, factor) = (&self.particles, &self.cell, self.detection_factor);
        let (material, fluid) = (&self.material, &self.fluid);
        let pending = &self.pending.pairs;
        // Which pending pairs are within the detection distance (in key order), then their
        // interactions, written in parallel straight into one vector of the right length.
        let found: Vec<u32> = pending
            .par_chunks(CANDIDATE_CHUNK)
            .enumerate()
            .flat_map_iter(|(n, chunk)| {
                chunk.iter().enumerate().filter_map(move |(k, c)| {
                    let (i, j) = (c.i as usize, c.j as usize);
                    let image = p.pos[j] + cell.shift_pos(&c.cell_dist);
                    within_detection(&p.pos[i], &image, p.radius[i], p.radius[j], factor)
                        .then_some((n * CANDIDATE_CHUNK + k) as u32)
                })
            })
            .collect();
        let created: Vec<Interaction> = found
            .par_iter()
            .map(|&k| {
                let c = &pending[k as usize];
                let (ri, rj) = (p.radius[c.i as usize], p.radius[c.j as usize]);
                let params = StoredParams::of(material, ri, rj, fluid);
                Interaction::new(c.i, c.j, c.cell_dist, params)
            })
            .collect();
        if !created.is_empty() {
            self.counters.created += created.len() as u64;
            let mut made = created.iter().map(|it| it.key()).peekable();
            self.pending.pairs.retain(|c| {
                if made.peek() == Some(&(c.i, c.j)) {
                    made.next();
                    false
                } else {
                    true
                }
            });
            let fresh = (
                std::mem::take(&mut self.fresh),
                std::mem::take(&mut self.fresh_observed),
            );
            let observed = vec![PairObservables::default(); created.len()];
            (self.fresh, self.fresh_observed) = merge_sorted(fresh, (created, observed));
            self.fresh_stale = true;
        }
        if self.fresh.len() + self.dead > self.interactions.len() / 16 + 64 {
            self.compact();
        }
    }

    /// The candidates that are not live interactions, in key order: fixed chunks of the sorted
    /// candidates, each merged with the sorted keys from its own start.
    fn unmatched_candidates(&self) -> Vec<Candidate> {
        let (keys, main, fresh) = (&self.keys, &self.interactions, &self.fresh);
        let all_live = self.dead == 0;
        self.neighbors
            .candidates
            .par_chunks(CANDIDATE_CHUNK)
            .flat_map_iter(|chunk| {
                let first = (chunk[0].i, chunk[0].j);
                let mut k = keys.partition_point(|key| *key < first);
                chunk.iter().copied().filter(move |c| {
                    let key = (c.i, c.j);
                    while k < keys.len() && keys[k] < key {
                        k += 1;
                    }
                    let in_main = k < keys.len() && keys[k] == key && (all_live || !main[k].ended);
                    !in_main && fresh.binary_search_by_key(&key, |it| it.key()).is_err()
                })
            })
            .collect()
    }

    /// Stage 3: geometry and law for every interaction, in parallel over fixed chunks; each
    /// pair writes only its own history and its own [`PairForces`].
    ///
    /// On one thread (leapfrog integrator) the loop instead adds each pair's shares to its
    /// bodies' sums as it goes, in key order ([`serial_pair_forces`]): the gather's additions
    /// in the gather's order, so the same bits, without storing the sorted storage's
    /// [`PairForces`] and reading them back (at N = 32 000, 44 MB each way per step).
    fn compute_pair_forces(&mut self) -> Result<(), Error> {
        let n = self.particles.len();
        self.sums_made =
            self.integrator == Integrator::Leapfrog && rayon::current_num_threads() == 1;
        if self.sums_made {
            self.sums.0.resize(n, Vec3::zeros());
            self.sums.1.resize(n, Vec3::zeros());
        } else {
            self.forces
                .resize(self.interactions.len(), PairForces::default());
        }
        self.fresh_forces
            .resize(self.fresh.len(), PairForces::default());
        let (p, cell, dt) = (&self.particles, &self.cell, self.dt);
        let shared = SharedParams::new(&self.material, &self.fluid);
        let law = (&self.law, &shared, &self.kernel);
        let observe = self.observe_parts || self.integrator == Integrator::Implicit;
        let main = (
            &mut self.interactions[..],
            &mut self.forces[..],
            &mut self.observed[..],
        );
        let fresh = (
            &mut self.fresh[..],
            &mut self.fresh_forces[..],
            &mut self.fresh_observed[..],
        );
        let (main, fresh) = if self.sums_made {
            let sums = (&mut self.sums.0[..], &mut self.sums.1[..]);
            serial_pair_forces(main, fresh, sums, p, cell, law, (dt, observe))
        } else {
            let sections = crate::par::sections(n, BODY_BLOCK);
            pair_forces(main, fresh, &sections, p, cell, law, (dt, observe))
        };
        self.events.add(&main.0);
        self.events.add(&fresh.0);
        self.newly_ended = (main.2.len(), fresh.2.len());
        self.ended_keys = main.2;
        self.ended_keys.extend_from_slice(&fresh.2);
        self.counters.batched += main.3 + fresh.3;
        if let Some((_, source)) = main.1.or(fresh.1) {
            return Err(Error::Law {
                step: self.iter,
                source,
            });
        }
        Ok(())
    }

    /// Stages 4 and 5, one pass over the bodies: each body sums its pairs' forces and torques
    /// over its adjacency rows, in `(i, j)` order — the sorted storage's row and the fresh
    /// interactions' merged, so that the bits do not depend on when the storage was last
    /// compacted — or takes the sums the pair loop made in that order (one thread, leapfrog),
    /// then the integrator moves it
    /// ([`crate::integrator::BodyUpdate::advance`]; a pending velocity gradient takes effect
    /// first). For the implicit integrator the body's self-coupling block
    /// ([`crate::self_coupling`]) is summed in the same pass and order. A body's sums read only
    /// the pairs' forces, never another body's motion, so the two stages can share the pass.
    fn gather_and_integrate(&mut self, dt: f64) {
        if !self.sums_made {
            self.refresh_adjacency();
        }
        let torques = self.kernel.terms().is_none_or(|t| t.any_torque());
        let update = self.newton.begin(&mut self.cell, dt, torques);
        let (adj, fresh_adj) = (&self.adjacency, &self.fresh_adjacency);
        let (forces, fresh_forces) = (&self.forces[..], &self.fresh_forces[..]);
        let sums = self.sums_made.then_some(&self.sums);
        let Particles {
            radius,
            mass,
            inertia,
            pos,
            vel,
            ang_vel,
            force,
            torque,
        } = &mut self.particles;
        // For the implicit integrator, each pair's viscous coefficients first, in storage
        // order; they are summed per body in the same pass and order as the forces.
        let implicit = self.integrator == Integrator::Implicit;
        if implicit {
            let (law, radius) = (&self.law, &*radius);
            let shared = SharedParams::new(&self.material, &self.fluid);
            let coupling = |(it, obs): (&Interaction, &PairObservables)| {
                if it.ended {
                    (PairCoupling::default(), Vec3::zeros())
                } else {
                    let radii = (radius[it.i as usize], radius[it.j as usize]);
                    let c = PairCoupling::of(law, &shared, it, obs, radii, dt);
                    (c, it.normal.unwrap_or_else(Vec3::zeros))
                }
            };
            let (main, fresh) = &mut self.couplings;
            self.interactions
                .par_iter()
                .zip(&self.observed)
                .map(coupling)
                .collect_into_vec(main);
            self.fresh
                .par_iter()
                .zip(&self.fresh_observed)
                .map(coupling)
                .collect_into_vec(fresh);
            self.self_blocks.resize(radius.len(), SelfBlock::default());
        }
        let (main, fresh) = (&self.couplings.0, &self.couplings.1);
        // Blocks of bodies in the same sections as the pair loop's chunks: a thread sums mostly
        // the forces it has just computed.
        let n = pos.len();
        let mut self_blocks = self.self_blocks.chunks_mut(BODY_BLOCK);
        let blocks: Vec<_> = pos
            .chunks_mut(BODY_BLOCK)
            .zip(vel.chunks_mut(BODY_BLOCK))
            .zip(ang_vel.chunks_mut(BODY_BLOCK))
            .zip(
                force
                    .chunks_mut(BODY_BLOCK)
                    .zip(torque.chunks_mut(BODY_BLOCK)),
            )
            .map(|block| {
                let sb = if implicit { self_blocks.next() } else { None };
                Mutex::new(Some((block, sb)))
            })
            .collect();
        let bounds: Vec<usize> = crate::par::sections(n, BODY_BLOCK)
            .iter()
            .map(|b| b.div_ceil(BODY_BLOCK))
            .collect();
        crate::par::for_each_in_sections(&bounds, |k| {
            let taken = blocks[k].lock().expect("block").take();
            let ((((x, v), w), (f, t)), mut sb) = taken.expect("each block runs once");
            let block = x.iter_mut().zip(v).zip(w).zip(f.iter_mut().zip(t));
            for (o, (((x, v), w), (f, t))) in block.enumerate() {
                let b = k * BODY_BLOCK + o;
                let (mut fs, mut ts) = (Vec3::zeros(), Vec3::zeros());
                let rows = (b as u32, adj.row(b), fresh_adj.row(b));
                let self_block = match (sb.as_deref_mut(), sums) {
                    (None, Some(sums)) => {
                        (fs, ts) = (sums.0[b], sums.1[b]);
                        None
                    }
                    (None, None) => {
                        for_each_pair_of_body(rows, forces, fresh_forces, |e, pf| {
                            add_pair_force(&mut fs, &mut ts, pf, e.first());
                        });
                        None
                    }
                    (Some(sb), _) => {
                        let (mut blk, arm) = (SelfBlock::default(), radius[b]);
                        for_each_pair_of_body(rows, forces, fresh_forces, |e, pf| {
                            add_pair_force(&mut fs, &mut ts, pf, e.first());
                            let k = e.index();
                            let (c, n) = if e.fresh() { &fresh[k] } else { &main[k] };
                            blk.add(c, n, arm, e.first());
                        });
                        sb[o] = blk;
                        Some(&sb[o])
                    }
                };
                (*f, *t) = (fs, ts);
                let body = (mass[b], inertia[b]);
                update.advance(body, fs, ts, self_block, x, v, w);
            }
        });
        self.newton.finish(&self.cell);
    }

    /// The adjacency rows of a storage that changed.
    fn refresh_adjacency(&mut self) {
        let n = self.particles.len();
        if self.adjacency_stale {
            self.adjacency = Adjacency::build(n, &self.interactions, &[]);
            self.adjacency_stale = false;
        }
        if self.fresh_stale {
            self.fresh_adjacency = Adjacency::build(n, &[], &self.fresh);
            self.fresh_stale = false;
        }
    }

    /// The bookkeeping of the interactions the law ended this step: ended fresh ones leave
    /// their storage, ended sorted ones become dead slots, their pairs are candidates again.
    fn drop_ended(&mut self) {
        let (main_ended, fresh_ended) = self.newly_ended;
        if fresh_ended > 0 {
            drop_ended_records(&mut self.fresh, &mut self.fresh_observed);
            self.fresh_forces.clear();
            self.fresh_stale = true;
        }
        if main_ended + fresh_ended > 0 && self.pending.built_with == Some(self.neighbors.builds) {
            // An ended pair is a candidate again.
            self.pending
                .reinstate(&self.ended_keys, &self.neighbors.candidates);
        }
        self.counters.ended += (main_ended + fresh_ended) as u64;
        self.dead += main_ended;
    }

    /// Every body's position, velocity, angular velocity, force and torque, as bits (for
    /// checking that two runs are the same bit for bit).
    pub fn body_bits(&self) -> Vec<u64> {
        let p = &self.particles;
        let mut b = Vec::with_capacity(15 * p.len());
        for k in 0..p.len() {
            for v in [
                &p.pos[k],
                &p.vel[k],
                &p.ang_vel[k],
                &p.force[k],
                &p.torque[k],
            ] {
                b.extend(v.iter().map(|x| x.to_bits()));
            }
        }
        b
    }

    /// Number of interactions in asperity contact.
    pub fn contacts(&self) -> usize {
        self.live_interactions()
            .filter(|it| it.state.contact)
            .count()
    }
}

/// Add one pair's force and torque to the sums of its body 1 (`first`) or body 2.
#[inline]
fn add_pair_force(fs: &mut Vec3, ts: &mut Vec3, pf: &PairForces, first: bool) {
    if first {
        *fs += pf.force1;
        *ts += pf.torque1;
    } else {
        *fs -= pf.force1;
        *ts += pf.torque2;
    }
}

/// Visit the interactions of one body's adjacency rows, `(body, sorted row, fresh row)`, in
/// key order (the two rows merged), with their forces: `visit(entry, forces)`. An interaction
/// the law has ended gives zeros, which leave a sum that starts at +0 unchanged bit for bit
/// (such a sum is never −0), as skipping it would.
#[inline]
fn for_each_pair_of_body(
    (body, sorted, fresh): (u32, &[Entry], &[Entry]),
    forces: &[PairForces],
    fresh_forces: &[PairForces],
    mut visit: impl FnMut(Entry, &PairForces),
) {
    let mut a = 0;
    for &f in fresh {
        let next = f.key(body);
        while a < sorted.len() && sorted[a].key(body) < next {
            visit(sorted[a], &forces[sorted[a].index()]);
            a += 1;
        }
        visit(f, &fresh_forces[f.index()]);
    }
    for &e in &sorted[a..] {
        visit(e, &forces[e.index()]);
    }
}

/// The pair loop on one thread: the fresh interactions into their records, then the sorted
/// ones chunk by chunk through a scratch buffer, each pair's shares added to its bodies' sums
/// (`sums`, zeroed first) in key order, the fresh ones merged in by key — for every body the
/// additions of the gather ([`add_pair_force`]) in the order of its rows, hence the same bits.
/// The sorted storage's per-pair force records are neither written nor read.
fn serial_pair_forces(
    (inter, _, obs): PairChunk<'_>,
    fresh: PairChunk<'_>,
    (force, torque): BodySums<'_>,
    p: &Particles,
    cell: &PeriodicCell,
    law: LawParts<'_>,
    (dt, observe): (f64, bool),
) -> (ChunkResult, ChunkResult) {
    force.fill(Vec3::zeros());
    torque.fill(Vec3::zeros());
    let mut add = |it: &Interaction, pf: &PairForces| {
        let (i, j) = (it.i as usize, it.j as usize);
        add_pair_force(&mut force[i], &mut torque[i], pf, true);
        add_pair_force(&mut force[j], &mut torque[j], pf, false);
    };
    let (fresh_inter, fresh_out, fresh_obs) = fresh;
    let fresh_result = pair_forces_chunk(
        0,
        (fresh_inter, fresh_out, fresh_obs),
        p,
        cell,
        law,
        (dt, observe),
    );
    let mut pending = fresh_inter.iter().zip(fresh_out.iter()).peekable();
    let mut scratch = [PairForces::default(); PAIR_CHUNK];
    let mut main_result = no_result();
    let chunks = inter.chunks_mut(PAIR_CHUNK).zip(obs.chunks_mut(PAIR_CHUNK));
    for (c, (inter, obs)) in chunks.enumerate() {
        let computed = &mut scratch[..inter.len()];
        let chunk = (&mut *inter, &mut *computed, obs);
        let r = pair_forces_chunk(c * PAIR_CHUNK, chunk, p, cell, law, (dt, observe));
        main_result = combine(main_result, r);
        for (it, pf) in inter.iter().zip(computed.iter()) {
            while let Some((f, fpf)) = pending.next_if(|(f, _)| f.key() < it.key()) {
                add(f, fpf);
            }
            add(it, pf);
        }
    }
    for (f, fpf) in pending {
        add(f, fpf);
    }
    (main_result, fresh_result)
}

/// The force and torque sums of the bodies.
type BodySums<'a> = (&'a mut [Vec3], &'a mut [Vec3]);

/// The pair loop over both storages (the sorted one, then the fresh interactions), in fixed
/// chunks, as one parallel loop: for each storage the warning counts, the first law error,
/// and the interactions the law ended. `law` is the law's settings with the scene's kernel.
/// Each thread starts on the chunks whose first bodies are in its section of the bodies
/// (`body_sections`, [`crate::par::for_each_in_sections`]), the same section whose bodies it
/// then gathers and moves: from step to step a thread keeps its records, its bodies and their
/// forces in its own core's cache (on two threads a tenth off the step).
fn pair_forces(
    main: PairChunk<'_>,
    fresh: PairChunk<'_>,
    body_sections: &[usize],
    p: &Particles,
    cell: &PeriodicCell,
    law: LawParts<'_>,
    (dt, observe): (f64, bool),
) -> (ChunkResult, ChunkResult) {
    // The sections of the chunks: where each section of the bodies starts among the sorted
    // interactions (whose rows are their first bodies'); the fresh chunks close the last one.
    let total = main.0.len().div_ceil(PAIR_CHUNK) + fresh.0.len().div_ceil(PAIR_CHUNK);
    let mut bounds: Vec<usize> = body_sections
        .iter()
        .map(|&b| main.0.partition_point(|it| (it.i as usize) < b) / PAIR_CHUNK)
        .collect();
    bounds[0] = 0;
    *bounds.last_mut().expect("at least one section") = total;
    let chunks: Vec<_> = storage_chunks(main, false)
        .chain(storage_chunks(fresh, true))
        .map(|c| Mutex::new(Some(c)))
        .collect();
    let results: Vec<Mutex<Option<(bool, ChunkResult)>>> =
        (0..total).map(|_| Mutex::new(None)).collect();
    crate::par::for_each_in_sections(&bounds, |k| {
        let taken = chunks[k].lock().expect("chunk").take();
        let (is_fresh, first, chunk) = taken.expect("each chunk runs once");
        let r = pair_forces_chunk(first, chunk, p, cell, law, (dt, observe));
        *results[k].lock().expect("result") = Some((is_fresh, r));
    });
    let (mut m, mut f) = (no_result(), no_result());
    for r in results {
        let (is_fresh, r) = r.into_inner().expect("result").expect("every chunk ran");
        if is_fresh {
            f = combine(f, r);
        } else {
            m = combine(m, r);
        }
    }
    (m, f)
}

/// One storage's interactions and their output records in the pair loop's fixed chunks, each
/// with whether the storage is the fresh one and the index of its first interaction.
fn storage_chunks<'a>(
    (inter, out, obs): PairChunk<'a>,
    is_fresh: bool,
) -> impl Iterator<Item = (bool, usize, PairChunk<'a>)> {
    inter
        .chunks_mut(PAIR_CHUNK)
        .zip(out.chunks_mut(PAIR_CHUNK))
        .zip(obs.chunks_mut(PAIR_CHUNK))
        .enumerate()
        .map(move |(c, ((inter, out), obs))| (is_fresh, c * PAIR_CHUNK, (inter, out, obs)))
}

/// A chunk of interactions with their output records and observer-only outputs.
type PairChunk<'a> = (
    &'a mut [Interaction],
    &'a mut [PairForces],
    &'a mut [PairObservables],
);

/// Two chunk results of one storage, `a` before `b`: the counts added, the first error kept,
/// the ended keys in storage order.
fn combine(a: ChunkResult, b: ChunkResult) -> ChunkResult {
    let (mut ev, ea, mut ended, ba) = a;
    let (eb_ev, eb, nb, bb) = b;
    ev.add(&eb_ev);
    let err = match (ea, eb) {
        (Some(x), Some(y)) => Some(if x.0 <= y.0 { x } else { y }),
        (x, y) => x.or(y),
    };
    ended.extend(nb);
    (ev, err, ended, ba + bb)
}

/// A result that reports nothing: the start of a combination of chunk results.
fn no_result() -> ChunkResult {
    (LawEvents::default(), None, Vec::new(), 0)
}

/// One chunk of the pair loop, its first interaction at index `first` of its storage: through
/// the kernel's batch step where it has one, else pair by pair.
fn pair_forces_chunk(
    first: usize,
    (inter, out, obs): PairChunk<'_>,
    p: &Particles,
    cell: &PeriodicCell,
    law: LawParts<'_>,
    (dt, observe): (f64, bool),
) -> ChunkResult {
    if let Some(batch) = law.2.batch() {
        let chunk = (inter, out, obs);
        return pair_forces_batched(batch, first, chunk, p, cell, law, (dt, observe));
    }
    let mut acc = no_result();
    let records = inter.iter_mut().zip(out.iter_mut()).zip(obs.iter_mut());
    for (k, ((it, f), o)) in records.enumerate() {
        if it.ended {
            *f = PairForces::default();
            continue;
        }
        scalar_pair(first + k, (it, f, o), p, cell, law, dt, &mut acc);
    }
    acc
}

/// One live interaction (at `index` of its storage) through the scalar kernel, into the
/// chunk's result: the first law error, and the key of an interaction the law ended (whose
/// forces are then zeros).
fn scalar_pair(
    index: usize,
    (it, f, o): (&mut Interaction, &mut PairForces, &mut PairObservables),
    p: &Particles,
    cell: &PeriodicCell,
    law: LawParts<'_>,
    dt: f64,
    (ev, err, ended, _): &mut ChunkResult,
) {
    if let Err(e) = pair_step(it, f, o, p, cell, law, dt, ev) {
        err.get_or_insert((index, e));
    }
    if it.ended {
        *f = PairForces::default();
        ended.push(it.key());
    }
}

/// The law's settings, the parameters every pair shares, and the scene's kernel.
type LawParts<'a> = (&'a LubricationLaw, &'a SharedParams, &'a Kernel);

/// What the pair loop over one storage (or one chunk of it) reports: warning counts, the first
/// law error with its index, the keys of the interactions the law ended, how many pair steps
/// the batch step took.
type ChunkResult = (LawEvents, Option<(usize, LawError)>, Vec<(u32, u32)>, u64);

/// One chunk of the pair loop through the kernel's batch step ([`crate::law::batch`]): batches
/// of [`BATCH`] interactions, then the scalar kernel for the pairs a batch left off its common
/// path, in storage order. `first` is the chunk's first index (for the error's position).
fn pair_forces_batched(
    batch: BatchStep,
    first: usize,
    (inter, out, obs): PairChunk<'_>,
    p: &Particles,
    cell: &PeriodicCell,
    law: LawParts<'_>,
    (dt, observe): (f64, bool),
) -> ChunkResult {
    let mut acc = no_result();
    let cx = BatchContext {
        law: law.0,
        shared: law.1,
        particles: p,
        cell,
        dt,
        observe,
    };
    LANES.with_borrow_mut(|lanes| {
        let chunks = inter.chunks_mut(BATCH).zip(out.chunks_mut(BATCH));
        for (b, ((inter, out), obs)) in chunks.zip(obs.chunks_mut(BATCH)).enumerate() {
            let mut scalar = [false; BATCH];
            let scalar = &mut scalar[..inter.len()];
            batch(&cx, inter, out, obs, lanes, scalar);
            let records = inter.iter_mut().zip(out.iter_mut()).zip(obs.iter_mut());
            for (k, ((it, f), o)) in records.enumerate() {
                if !scalar[k] {
                    if it.ended {
                        *f = PairForces::default();
                    } else {
                        acc.3 += 1;
                    }
                    continue;
                }
                let index = first + b * BATCH + k;
                scalar_pair(index, (it, f, o), p, cell, law, dt, &mut acc);
            }
        }
    });
    acc
}

/// The candidates that are not interactions, found again after every neighbour-list build
/// and whenever an interaction ends; those that become interactions leave it.
#[derive(Debug, Default)]
struct Pending {
    /// Sorted by key.
    pairs: Vec<Candidate>,
    /// The neighbour list's build count they were found from (`None`: to be found again).
    built_with: Option<u64>,
}

impl Pending {
    /// The interactions of `keys` have ended: their candidates (in `candidates`, sorted) are
    /// pending again, in order — what listing the unmatched candidates afresh would give.
    fn reinstate(&mut self, keys: &[(u32, u32)], candidates: &[Candidate]) {
        let mut back: Vec<Candidate> = keys
            .iter()
            .flat_map(|&key| {
                let lo = candidates.partition_point(|c| (c.i, c.j) < key);
                candidates[lo..]
                    .iter()
                    .take_while(move |c| (c.i, c.j) == key)
            })
            .copied()
            .collect();
        if back.is_empty() {
            return;
        }
        back.sort_unstable();
        // One merge of the two sorted lists.
        let old = std::mem::take(&mut self.pairs);
        self.pairs.reserve(old.len() + back.len());
        let (mut a, mut b) = (old.into_iter().peekable(), back.into_iter().peekable());
        while let (Some(x), Some(y)) = (a.peek(), b.peek()) {
            let next = if x <= y { a.next() } else { b.next() };
            self.pairs.extend(next);
        }
        self.pairs.extend(a);
        self.pairs.extend(b);
    }
}

thread_local! {
    /// Each thread's working storage for the batch step (every batch writes the lanes it
    /// reads, so it is neither cleared nor reallocated between chunks).
    static LANES: std::cell::RefCell<Box<Lanes>> = std::cell::RefCell::new(Box::default());
}

/// One interaction's step: geometry, then the law, by the scene's kernel; results go to the
/// history and to `out`.
#[allow(clippy::too_many_arguments)]
fn pair_step(
    it: &mut Interaction,
    out: &mut PairForces,
    obs: &mut PairObservables,
    p: &Particles,
    cell: &PeriodicCell,
    (law, shared, kernel): LawParts<'_>,
    dt: f64,
    events: &mut LawEvents,
) -> Result<(), LawError> {
    let (i, j) = (it.i as usize, it.j as usize);
    let input = PairInput {
        motion: BodyMotion {
            pos1: p.pos[i],
            pos2: p.pos[j],
            vel1: p.vel[i],
            vel2: p.vel[j],
            ang_vel1: p.ang_vel[i],
            ang_vel2: p.ang_vel[j],
        },
        radius1: p.radius[i],
        radius2: p.radius[j],
        cell,
        cell_dist: it.cell_dist,
        dt,
    };
    let params = PairParams::of_pair(&it.params, input.radius1, input.radius2, shared);
    // The law works on its whole state: the record's history joined with the outputs.
    let mut state = LubricationState::join(&it.state, obs);
    let outcome = kernel.step(law, &input, &params, &mut state, &mut it.normal, events);
    (it.state, *obs) = state.split();
    match outcome? {
        LawOutcome::Applied {
            force1,
            torque1,
            torque2,
        } => {
            *out = PairForces {
                force1,
                torque1,
                torque2,
            };
        }
        LawOutcome::Ended => it.ended = true,
    }
    Ok(())
}

/// Merge two vectors sorted by key.
fn merge_sorted(a: Records, b: Records) -> Records {
    debug_assert!(a.0.len() == a.1.len() && b.0.len() == b.1.len());
    // One side empty (the first step, most compactions): no copy of the other.
    if a.0.is_empty() {
        return b;
    }
    if b.0.is_empty() {
        return a;
    }
    let n = a.0.len() + b.0.len();
    let mut out = (Vec::with_capacity(n), Vec::with_capacity(n));
    let mut ia = a.0.into_iter().zip(a.1).peekable();
    let mut ib = b.0.into_iter().zip(b.1).peekable();
    loop {
        let next = match (ia.peek(), ib.peek()) {
            (Some(x), Some(y)) => {
                if x.0.key() <= y.0.key() {
                    ia.next()
                } else {
                    ib.next()
                }
            }
            (Some(_), None) => ia.next(),
            (None, Some(_)) => ib.next(),
            (None, None) => break,
        };
        let (it, o) = next.expect("peeked");
        out.0.push(it);
        out.1.push(o);
    }
    out
}

/// Interaction records with their observer-only outputs, aligned.
type Records = (Vec<Interaction>, Vec<PairObservables>);

/// Drop the records the law has ended, with their outputs, keeping the order.
fn drop_ended_records(records: &mut Vec<Interaction>, observed: &mut Vec<PairObservables>) {
    let mut keep = records.iter().map(|it| !it.ended);
    observed.retain(|_| keep.next().expect("outputs aligned with the records"));
    records.retain(|it| !it.ended);
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A body's two rows, the sorted storage's and the fresh interactions', merged by key,
    /// visit its interactions in the order of one row built from both storages: the order the
    /// sums are made in does not depend on which storage an interaction is in.
    #[test]
    fn merged_rows_visit_in_key_order() {
        let params = StoredParams::of(&Material::default(), 1.0, 1.0, &FluidParams::default());
        let make = |keys: &[(u32, u32)]| -> Vec<Interaction> {
            keys.iter()
                .map(|&(i, j)| Interaction::new(i, j, [0, 0, 0], params))
                .collect()
        };
        let sorted = make(&[(0, 2), (0, 5), (1, 2), (2, 3), (2, 6), (3, 5)]);
        let fresh = make(&[(0, 3), (1, 5), (2, 4), (2, 7), (4, 5)]);
        let n = 8;
        let both = Adjacency::build(n, &sorted, &fresh);
        let (a, f) = (
            Adjacency::build(n, &sorted, &[]),
            Adjacency::build(n, &[], &fresh),
        );
        // Each pair's force tells which interaction it is.
        let tag = |k: usize, fresh: bool| PairForces {
            force1: Vec3::new(k as f64, fresh as u8 as f64, 0.),
            torque1: Vec3::zeros(),
            torque2: Vec3::zeros(),
        };
        let forces: Vec<_> = (0..sorted.len()).map(|k| tag(k, false)).collect();
        let fresh_forces: Vec<_> = (0..fresh.len()).map(|k| tag(k, true)).collect();
        for b in 0..n {
            let mut visited = Vec::new();
            let rows = (b as u32, a.row(b), f.row(b));
            for_each_pair_of_body(rows, &forces, &fresh_forces, |e, pf| {
                visited.push((e, pf.force1));
            });
            let expected: Vec<_> = both
                .row(b)
                .iter()
                .map(|&e| (e, tag(e.index(), e.fresh()).force1))
                .collect();
            assert_eq!(visited, expected, "body {b}");
            let keys: Vec<_> = visited.iter().map(|(e, _)| e.key(b as u32)).collect();
            assert!(keys.windows(2).all(|w| w[0] < w[1]), "body {b}: {keys:?}");
        }
    }
}
