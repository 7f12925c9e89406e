//! Stage 2, the neighbours: candidates within the detection distance become interactions
//! (YADE's collider and `Ig2_Sphere_Sphere_ScGeom`'s distance test).
//!
//! Only the candidates that are not interactions are tested: the pending list, found again
//! after every rebuild of the neighbour list and whenever an interaction ends.

use rayon::prelude::*;

use crate::engine::geometry::within_detection;
use crate::engine::interactions::Interaction;
use crate::engine::neighbors::Candidate;
use crate::law::{PairObservables, StoredParams};

use super::storage::{merge_sorted, Storage};
use super::Simulation;

/// Candidates per task of the parallel search for new interactions (fixed, so that nothing
/// depends on the number of threads).
const CANDIDATE_CHUNK: usize = 2048;

impl Simulation {
    /// Stage 2: candidates within the detection distance become interactions.
    ///
    /// Only the candidates that are not interactions are tested (the pending list); the
    /// pairs created come out in key order, whatever the number of threads.
    pub(super) fn detect_new_interactions(&mut self) {
        if let Some(order) = self.yade_order.as_deref() {
            // YADE's InteractionLoop: every potential interaction of the emulated container is
            // tested, through the image its collider gave it (which need not be the nearest).
            let real = order.real_flags(self.store.live_pairs().map(|(it, _)| it.key()));
            let mut pairs: Vec<Candidate> = order
                .entries()
                .zip(real)
                .filter(|(_, real)| !real)
                .map(|(((i, j), cell_dist), _)| Candidate { i, j, cell_dist })
                .collect();
            pairs.sort_unstable();
            self.pending.pairs = pairs;
            self.pending.built_with = None;
        } else {
            let h = self.periodic.then_some(&self.cell.h);
            if self
                .neighbors
                .update(h, &self.particles.pos, &self.particles.radius)
            {
                self.compact();
            }
            if self.pending.built_with != Some(self.neighbors.builds) {
                self.pending.pairs = self.store.unmatched(&self.neighbors.candidates);
                self.pending.built_with = Some(self.neighbors.builds);
            }
        }
        let (p, cell, factor) = (&self.particles, &self.cell, self.detection_factor);
        let (material, materials, fluid) = (&self.material, self.materials.as_ref(), &self.fluid);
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
                let params = match materials {
                    None => StoredParams::of(material, ri, rj, fluid),
                    Some(m) => m.stored(c.i, c.j, ri, rj, fluid),
                };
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
                std::mem::take(&mut self.store.fresh),
                std::mem::take(&mut self.store.fresh_observed),
            );
            let observed = vec![PairObservables::default(); created.len()];
            (self.store.fresh, self.store.fresh_observed) =
                merge_sorted(fresh, (created, observed));
            self.store.fresh_stale = true;
        }
        if self.store.fresh.len() + self.store.dead > self.store.interactions.len() / 16 + 64 {
            self.compact();
        }
    }
}

impl Storage {
    /// The `candidates` (sorted) that are not live interactions, in key order: fixed chunks of the sorted
    /// candidates, each merged with the sorted keys from its own start.
    fn unmatched(&self, candidates: &[Candidate]) -> Vec<Candidate> {
        let (keys, main, fresh) = (&self.keys, &self.interactions, &self.fresh);
        let all_live = self.dead == 0;
        candidates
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
}

/// The candidates that are not interactions, found again after every neighbour-list build
/// and whenever an interaction ends; those that become interactions leave it.
#[derive(Debug, Clone, Default)]
pub(super) struct Pending {
    /// Sorted by key.
    pub(super) pairs: Vec<Candidate>,
    /// The neighbour list's build count they were found from (`None`: to be found again).
    pub(super) built_with: Option<u64>,
}

impl Pending {
    /// The interactions of `keys` have ended: their candidates (in `candidates`, sorted) are
    /// pending again, in order — what listing the unmatched candidates afresh would give.
    pub(super) fn reinstate(&mut self, keys: &[(u32, u32)], candidates: &[Candidate]) {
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
