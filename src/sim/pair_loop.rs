//! Stage 3, the pair forces: geometry and law for every interaction (YADE's
//! `InteractionLoop`), in parallel over fixed chunks; each pair writes only its own history
//! and its own [`PairForces`]. On one thread (leapfrog) the loop also makes the bodies' force
//! sums, in the gather's order.

use std::sync::Mutex;

use crate::cell::PeriodicCell;
use crate::error::{Error, LawError};
use crate::integrator::Integrator;
use crate::interactions::{Interaction, PairForces};
use crate::law::batch::{BatchContext, BatchStep, Lanes, BATCH};
use crate::law::kernel::{Kernel, PairInput};
use crate::law::{
    BodyMotion, LawEvents, LawOutcome, LubricationLaw, LubricationState, PairObservables,
    PairParams, SharedParams,
};
use crate::particles::Particles;
use crate::vec3::Vec3;

use super::gather::add_pair_force;
use super::{Simulation, BODY_BLOCK};

/// Interactions per task of the parallel pair loop (fixed, so that nothing depends on the
/// number of threads).
const PAIR_CHUNK: usize = 256;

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
        self.sums_made =
            self.integrator == Integrator::Leapfrog && rayon::current_num_threads() == 1;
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
        let (p, cell, dt) = (&self.particles, &self.cell, self.dt);
        let shared = SharedParams::new(&self.material, &self.fluid);
        let law = (&self.law, &shared, &self.kernel);
        let observe = self.observe_parts || self.integrator == Integrator::Implicit;
        let main = (
            &mut self.store.interactions[..],
            &mut self.store.forces[..],
            &mut self.store.observed[..],
        );
        let fresh = (
            &mut self.store.fresh[..],
            &mut self.store.fresh_forces[..],
            &mut self.store.fresh_observed[..],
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
        self.store.newly_ended = (main.2.len(), fresh.2.len());
        self.store.ended_keys = main.2;
        self.store.ended_keys.extend_from_slice(&fresh.2);
        self.counters.batched += main.3 + fresh.3;
        if let Some((_, source)) = main.1.or(fresh.1) {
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
