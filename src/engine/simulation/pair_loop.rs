//! Stage 3, the pair forces: geometry and law for every interaction (YADE's
//! `InteractionLoop`), in parallel over fixed chunks; each pair writes only its own history
//! and its own [`PairForces`]. On one thread (leapfrog) the loop also makes the bodies' force
//! sums, in the gather's order.

use crate::engine::batch::{BatchContext, BatchRecords, BatchStep};
use crate::engine::cell::PeriodicCell;
use crate::engine::geometry::BodyMotion;
use crate::engine::integrator::Integrator;
use crate::engine::interactions::{Interaction, PairForces};
use crate::engine::kernel::{Kernel, PairInput};
use crate::engine::materials::BodyMaterials;
use crate::engine::particles::Particles;
use crate::error::{Error, LawError};
use crate::law::batch::{Lanes, BATCH};
use crate::law::{
    LawEvents, LawOutcome, LubricationLaw, LubricationState, PairObservables, PairParams,
    SharedParams,
};
use crate::vec3::Vec3;

use super::gather::add_pair_force;
use super::{Simulation, BODY_BLOCK};

/// Interactions per task of the parallel pair loop (fixed, so that nothing depends on the
/// number of threads).
const PAIR_CHUNK: usize = 256;

/// A run of interactions with their force records and observer-only outputs, aligned.
pub(super) struct PairRecords<'a> {
    /// The interactions (history and parameters).
    pub(super) interactions: &'a mut [Interaction],
    /// This step's forces and torques of each.
    pub(super) forces: &'a mut [PairForces],
    /// Their observer-only outputs.
    pub(super) observed: &'a mut [PairObservables],
}

impl<'a> PairRecords<'a> {
    /// The records in the pair loop's fixed chunks, each with the index of its first
    /// interaction.
    fn chunks(self) -> impl Iterator<Item = (usize, PairRecords<'a>)> {
        let Self {
            interactions,
            forces,
            observed,
        } = self;
        interactions
            .chunks_mut(PAIR_CHUNK)
            .zip(forces.chunks_mut(PAIR_CHUNK))
            .zip(observed.chunks_mut(PAIR_CHUNK))
            .enumerate()
            .map(|(c, ((interactions, forces), observed))| {
                let chunk = PairRecords {
                    interactions,
                    forces,
                    observed,
                };
                (c * PAIR_CHUNK, chunk)
            })
    }
}

/// What the pair loop reads and never writes: the bodies, the cell, the law's settings, the
/// parameters every pair shares, the scene's kernel, the time step, and whether the
/// observer-only outputs are written this step.
#[derive(Clone, Copy)]
struct PairContext<'a> {
    particles: &'a Particles,
    cell: &'a PeriodicCell,
    law: &'a LubricationLaw,
    shared: &'a SharedParams,
    /// Per-body materials: each pair's friction coefficient from its bodies' (`None`: one
    /// material, every pair with `shared`'s).
    materials: Option<&'a BodyMaterials>,
    kernel: &'a Kernel,
    dt: f64,
    observe: bool,
}

/// What the pair loop over one storage (or one chunk of it) reports.
#[derive(Debug, Default)]
struct LoopReport {
    /// Warning counts.
    events: LawEvents,
    /// The first law error, with the index of its interaction in the storage.
    first_error: Option<(usize, LawError)>,
    /// The keys of the interactions the law ended, in storage order.
    ended: Vec<(u32, u32)>,
    /// How many pair steps the batch step took.
    batched: u64,
}

impl LoopReport {
    /// This report followed by `later`'s (a later chunk of the same storage): the counts
    /// added, the first error kept, the ended keys in storage order.
    fn then(mut self, later: LoopReport) -> LoopReport {
        self.events.add(&later.events);
        self.first_error = match (self.first_error, later.first_error) {
            (Some(x), Some(y)) => Some(if x.0 <= y.0 { x } else { y }),
            (x, y) => x.or(y),
        };
        self.ended.extend(later.ended);
        self.batched += later.batched;
        self
    }
}

/// The force and torque sums of every body, which the one-thread pair loop makes.
struct BodySums<'a> {
    force: &'a mut [Vec3],
    torque: &'a mut [Vec3],
}

impl Simulation {
    /// Stage 3: geometry and law for every interaction, in parallel over fixed chunks; each
    /// pair writes only its own history and its own [`PairForces`].
    ///
    /// On one thread (leapfrog integrator) the loop instead adds each pair's shares to its
    /// bodies' sums as it goes, in key order ([`serial_pair_forces`]): the gather's additions
    /// in the gather's order, so the same bits, without storing the sorted storage's
    /// [`PairForces`] and reading them back (at N = 32 000, 44 MB each way per step).
    pub(super) fn compute_pair_forces(&mut self) -> Result<(), Error> {
        let n = self.particles.len();
        self.sums_made = self.integrator == Integrator::Leapfrog
            && rayon::current_num_threads() == 1
            && self.yade_order.is_none();
        if self.sums_made {
            self.sums.0.resize(n, Vec3::zeros());
            self.sums.1.resize(n, Vec3::zeros());
        } else {
            self.store
                .forces
                .resize(self.store.interactions.len(), PairForces::default());
        }
        self.store
            .fresh_forces
            .resize(self.store.fresh.len(), PairForces::default());
        let shared = SharedParams::new(&self.material, &self.fluid);
        let cx = PairContext {
            particles: &self.particles,
            cell: &self.cell,
            law: &self.law,
            shared: &shared,
            materials: self.materials.as_ref(),
            kernel: &self.kernel,
            dt: self.dt,
            observe: self.observe_parts || self.integrator != Integrator::Leapfrog,
        };
        let main = PairRecords {
            interactions: &mut self.store.interactions[..],
            forces: &mut self.store.forces[..],
            observed: &mut self.store.observed[..],
        };
        let fresh = PairRecords {
            interactions: &mut self.store.fresh[..],
            forces: &mut self.store.fresh_forces[..],
            observed: &mut self.store.fresh_observed[..],
        };
        let (main, fresh) = if self.sums_made {
            let sums = BodySums {
                force: &mut self.sums.0[..],
                torque: &mut self.sums.1[..],
            };
            serial_pair_forces(main, fresh, sums, &cx)
        } else {
            let sections = crate::engine::par::sections(n, BODY_BLOCK);
            pair_forces(main, fresh, &sections, &cx)
        };
        self.events.add(&main.events);
        self.events.add(&fresh.events);
        self.store.newly_ended = (main.ended.len(), fresh.ended.len());
        self.store.ended_keys = main.ended;
        self.store.ended_keys.extend_from_slice(&fresh.ended);
        self.counters.batched += main.batched + fresh.batched;
        if let Some((_, source)) = main.first_error.or(fresh.first_error) {
            return Err(Error::Law {
                step: self.iter,
                source,
            });
        }
        Ok(())
    }
}

/// The pair loop on one thread: the fresh interactions into their records, then the sorted
/// ones chunk by chunk through a scratch buffer, each pair's shares added to its bodies' sums
/// (`sums`, zeroed first) in key order, the fresh ones merged in by key — for every body the
/// additions of the gather ([`add_pair_force`]) in the order of its rows, hence the same bits.
/// The sorted storage's per-pair force records are neither written nor read.
fn serial_pair_forces(
    main: PairRecords<'_>,
    fresh: PairRecords<'_>,
    sums: BodySums<'_>,
    cx: &PairContext<'_>,
) -> (LoopReport, LoopReport) {
    let BodySums { force, torque } = sums;
    force.fill(Vec3::zeros());
    torque.fill(Vec3::zeros());
    let mut add = |it: &Interaction, pf: &PairForces| {
        let (i, j) = (it.i as usize, it.j as usize);
        add_pair_force(&mut force[i], &mut torque[i], pf, true);
        add_pair_force(&mut force[j], &mut torque[j], pf, false);
    };
    let PairRecords {
        interactions: fresh_inter,
        forces: fresh_out,
        observed: fresh_obs,
    } = fresh;
    let fresh_chunk = PairRecords {
        interactions: &mut *fresh_inter,
        forces: &mut *fresh_out,
        observed: fresh_obs,
    };
    let fresh_result = pair_forces_chunk(0, fresh_chunk, cx);
    let mut pending = fresh_inter.iter().zip(fresh_out.iter()).peekable();
    let mut scratch = [PairForces::default(); PAIR_CHUNK];
    let mut main_result = LoopReport::default();
    let chunks = main
        .interactions
        .chunks_mut(PAIR_CHUNK)
        .zip(main.observed.chunks_mut(PAIR_CHUNK));
    for (c, (inter, obs)) in chunks.enumerate() {
        let computed = &mut scratch[..inter.len()];
        let chunk = PairRecords {
            interactions: &mut *inter,
            forces: &mut *computed,
            observed: obs,
        };
        main_result = main_result.then(pair_forces_chunk(c * PAIR_CHUNK, chunk, cx));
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

/// The pair loop over both storages (the sorted one, then the fresh interactions), in fixed
/// chunks, as one parallel loop: a report for each storage. Each thread starts on the chunks
/// whose first bodies are in its section of the bodies (`body_sections`,
/// [`crate::engine::par::map_in_sections`]), the same section whose bodies it then gathers and moves:
/// from step to step a thread keeps its records, its bodies and their forces in its own core's
/// cache (on two threads a tenth off the step).
fn pair_forces(
    main: PairRecords<'_>,
    fresh: PairRecords<'_>,
    body_sections: &[usize],
    cx: &PairContext<'_>,
) -> (LoopReport, LoopReport) {
    // The sections of the chunks: where each section of the bodies starts among the sorted
    // interactions (whose rows are their first bodies'); the fresh chunks close the last one.
    let n_main = main.interactions.len().div_ceil(PAIR_CHUNK);
    let total = n_main + fresh.interactions.len().div_ceil(PAIR_CHUNK);
    let mut bounds: Vec<usize> = body_sections
        .iter()
        .map(|&b| main.interactions.partition_point(|it| (it.i as usize) < b) / PAIR_CHUNK)
        .collect();
    bounds[0] = 0;
    *bounds.last_mut().expect("at least one section") = total;
    let chunks: Vec<_> = main.chunks().chain(fresh.chunks()).collect();
    let reports = crate::engine::par::map_in_sections(&bounds, chunks, |_, (first, chunk)| {
        pair_forces_chunk(first, chunk, cx)
    });
    let (mut m, mut f) = (LoopReport::default(), LoopReport::default());
    for (k, r) in reports.into_iter().enumerate() {
        if k < n_main {
            m = m.then(r);
        } else {
            f = f.then(r);
        }
    }
    (m, f)
}

/// One chunk of the pair loop, its first interaction at index `first` of its storage: through
/// the kernel's batch step where it has one, else pair by pair.
fn pair_forces_chunk(first: usize, chunk: PairRecords<'_>, cx: &PairContext<'_>) -> LoopReport {
    if let Some(batch) = cx.kernel.batch() {
        return pair_forces_batched(batch, first, chunk, cx);
    }
    let mut acc = LoopReport::default();
    let records = chunk
        .interactions
        .iter_mut()
        .zip(chunk.forces.iter_mut())
        .zip(chunk.observed.iter_mut());
    for (k, ((it, f), o)) in records.enumerate() {
        if it.ended {
            *f = PairForces::default();
            continue;
        }
        scalar_pair(first + k, (it, f, o), cx, &mut acc);
    }
    acc
}

/// One live interaction (at `index` of its storage) through the scalar kernel, into the
/// chunk's report: the first law error, and the key of an interaction the law ended (whose
/// forces are then zeros).
fn scalar_pair(
    index: usize,
    (it, f, o): (&mut Interaction, &mut PairForces, &mut PairObservables),
    cx: &PairContext<'_>,
    acc: &mut LoopReport,
) {
    if let Err(e) = pair_step(it, f, o, cx, &mut acc.events) {
        acc.first_error.get_or_insert((index, e));
    }
    if it.ended {
        *f = PairForces::default();
        acc.ended.push(it.key());
    }
}

/// One chunk of the pair loop through the kernel's batch step ([`crate::engine::batch`]): batches
/// of [`BATCH`] interactions, then the scalar kernel for the pairs a batch left off its common
/// path, in storage order. `first` is the chunk's first index (for the error's position).
fn pair_forces_batched(
    batch: BatchStep,
    first: usize,
    chunk: PairRecords<'_>,
    cx: &PairContext<'_>,
) -> LoopReport {
    let mut acc = LoopReport::default();
    let bcx = BatchContext {
        law: cx.law,
        shared: cx.shared,
        materials: cx.materials,
        particles: cx.particles,
        cell: cx.cell,
        dt: cx.dt,
        observe: cx.observe,
    };
    let PairRecords {
        interactions,
        forces,
        observed,
    } = chunk;
    LANES.with_borrow_mut(|lanes| {
        let chunks = interactions
            .chunks_mut(BATCH)
            .zip(forces.chunks_mut(BATCH))
            .zip(observed.chunks_mut(BATCH));
        for (b, ((inter, out), obs)) in chunks.enumerate() {
            let mut scalar = [false; BATCH];
            let scalar = &mut scalar[..inter.len()];
            let records = BatchRecords {
                interactions: &mut *inter,
                forces: &mut *out,
                observed: &mut *obs,
                scalar: &mut *scalar,
            };
            batch(&bcx, records, lanes);
            let records = inter.iter_mut().zip(out.iter_mut()).zip(obs.iter_mut());
            for (k, ((it, f), o)) in records.enumerate() {
                if !scalar[k] {
                    if it.ended {
                        *f = PairForces::default();
                    } else {
                        acc.batched += 1;
                    }
                    continue;
                }
                let index = first + b * BATCH + k;
                scalar_pair(index, (it, f, o), cx, &mut acc);
            }
        }
    });
    acc
}

thread_local! {
    /// Each thread's working storage for the batch step (every batch writes the lanes it
    /// reads, so it is neither cleared nor reallocated between chunks).
    static LANES: std::cell::RefCell<Box<Lanes>> = std::cell::RefCell::new(Box::default());
}

/// One interaction's step: geometry, then the law, by the scene's kernel; results go to the
/// history and to `out`.
fn pair_step(
    it: &mut Interaction,
    out: &mut PairForces,
    obs: &mut PairObservables,
    cx: &PairContext<'_>,
    events: &mut LawEvents,
) -> Result<(), LawError> {
    let (i, j) = (it.i as usize, it.j as usize);
    let p = cx.particles;
    let input = PairInput {
        motion: BodyMotion {
            pos1: p.pos[i],
            pos2: p.pos[j] + cx.cell.shift_pos(&it.cell_dist),
            vel1: p.vel[i],
            vel2: p.vel[j],
            ang_vel1: p.ang_vel[i],
            ang_vel2: p.ang_vel[j],
        },
        radius1: p.radius[i],
        radius2: p.radius[j],
        cell: cx.cell,
        cell_dist: it.cell_dist,
        dt: cx.dt,
    };
    let mut params = PairParams::of_pair(&it.params, input.radius1, input.radius2, cx.shared);
    if let Some(m) = cx.materials {
        params.mum = m.friction(it.i, it.j);
    }
    // The law works on its whole state: the record's history joined with the outputs.
    let mut state = LubricationState::join(&it.state, obs);
    let outcome = cx
        .kernel
        .step(cx.law, &input, &params, &mut state, &mut it.normal, events);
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
