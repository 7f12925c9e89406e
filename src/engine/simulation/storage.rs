//! The interactions and their per-pair records (YADE's `InteractionContainer`).
//!
//! Two storages, both sorted by `(i, j)`: the sorted storage, whose ended interactions are dead
//! slots until the next compaction, and the interactions created since (the fresh ones), which
//! a compaction merges in. Beside each, aligned with it: the observer-only outputs of its pairs
//! and this step's per-pair forces; per body, adjacency rows into each, which the gather merges
//! by key so that the order of the sums does not depend on where an interaction is stored.

use crate::engine::collider::ContainerOrder;
use crate::engine::interactions::{Adjacency, Interaction, PairForces};
use crate::law::PairObservables;

use super::Simulation;

/// The interactions of a run with their per-pair records.
#[derive(Debug, Default)]
pub(super) struct Storage {
    /// Interactions sorted by `(i, j)`; entries whose `ended` flag is set are dead slots until
    /// the next [`Storage::compact`].
    pub(super) interactions: Vec<Interaction>,
    /// Interactions created since the last compaction, sorted by `(i, j)`.
    pub(super) fresh: Vec<Interaction>,
    /// The observer-only outputs of `interactions`, aligned with them (kept apart so that the
    /// pair loop of a step nobody observes streams the records alone).
    pub(super) observed: Vec<PairObservables>,
    /// The same for `fresh`.
    pub(super) fresh_observed: Vec<PairObservables>,
    /// Dead slots in `interactions`.
    pub(super) dead: usize,
    /// The `(i, j)` keys of `interactions`, dense, for the merge with the candidates.
    pub(super) keys: Vec<(u32, u32)>,
    /// Per body, its interactions in the sorted storage, in key order (built after each
    /// compaction, when the gather first needs it).
    pub(super) adjacency: Adjacency,
    /// The same for the fresh interactions (rebuilt whenever they change: O(N + fresh), where
    /// rebuilding both would be O(interactions) on every step that creates one).
    pub(super) fresh_adjacency: Adjacency,
    /// `adjacency` no longer matches the sorted storage (it was compacted).
    pub(super) adjacency_stale: bool,
    /// `fresh_adjacency` no longer matches the fresh interactions (some were created or
    /// dropped).
    pub(super) fresh_stale: bool,
    /// This step's per-pair forces and torques, aligned with `interactions`.
    pub(super) forces: Vec<PairForces>,
    /// The same for `fresh`.
    pub(super) fresh_forces: Vec<PairForces>,
    /// Interactions the law ended this step (in the sorted storage, among the fresh ones).
    pub(super) newly_ended: (usize, usize),
    /// Their keys.
    pub(super) ended_keys: Vec<(u32, u32)>,
    /// Compactions so far (the coupled step tells from it whether its sorted storage moved).
    pub(super) compactions: u64,
}

impl Storage {
    /// A storage holding `interactions` (sorted by key) as fresh ones, to be compacted.
    pub(super) fn with_fresh(
        interactions: Vec<Interaction>,
        observed: Vec<PairObservables>,
    ) -> Self {
        Self {
            fresh: interactions,
            fresh_observed: observed,
            adjacency_stale: true,
            fresh_stale: true,
            ..Self::default()
        }
    }

    /// Every live interaction with its observer-only outputs: the sorted storage, then the
    /// fresh ones.
    pub(super) fn live_pairs(&self) -> impl Iterator<Item = (&Interaction, &PairObservables)> {
        let main = self.interactions.iter().zip(&self.observed);
        let fresh = self.fresh.iter().zip(&self.fresh_observed);
        main.chain(fresh).filter(|(it, _)| !it.ended)
    }

    /// Every live record `(i, j, index, fresh)` in the order of YADE's container `order`
    /// (each put at its slot, then the slots walked: O(interactions + container)). Any live
    /// record the container lacks (which the emulation should never leave) comes after them in
    /// key order, and their number is returned too.
    pub(super) fn in_container_order(
        &self,
        order: &ContainerOrder,
    ) -> (Vec<(u32, u32, usize, bool)>, usize) {
        let main = self
            .interactions
            .iter()
            .enumerate()
            .map(|(k, it)| (it, k, false));
        let fresh = self.fresh.iter().enumerate().map(|(k, it)| (it, k, true));
        let mut at = vec![u32::MAX; order.container().len()];
        let mut rest = Vec::new();
        let live: Vec<(u32, u32, usize, bool)> = main
            .chain(fresh)
            .filter(|(it, _, _)| !it.ended)
            .map(|(it, k, f)| (it.i, it.j, k, f))
            .collect();
        for (n, &(i, j, _, _)) in live.iter().enumerate() {
            match order.slot(i, j) {
                Some(s) => at[s as usize] = n as u32,
                None => rest.push(live[n]),
            }
        }
        let missing = rest.len();
        rest.sort_unstable_by_key(|&(i, j, _, _)| (i, j));
        let items = at
            .iter()
            .filter(|&&n| n != u32::MAX)
            .map(|&n| live[n as usize])
            .chain(rest)
            .collect();
        (items, missing)
    }

    /// Number of live interactions.
    pub(super) fn interaction_count(&self) -> usize {
        self.interactions.len() - self.dead + self.fresh.len()
    }

    /// Fold the fresh interactions into the sorted storage and drop the dead slots.
    pub(super) fn compact(&mut self) {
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
        self.compactions += 1;
        (self.adjacency_stale, self.fresh_stale) = (true, true);
        self.keys = self.interactions.iter().map(|it| it.key()).collect();
        self.forces.clear();
        self.forces
            .resize(self.interactions.len(), PairForces::default());
        self.fresh_forces.clear();
    }

    /// The adjacency rows of a storage that changed.
    pub(super) fn refresh_adjacency(&mut self, n: usize) {
        if self.adjacency_stale {
            self.adjacency = Adjacency::build(n, &self.interactions, &[]);
            self.adjacency_stale = false;
        }
        if self.fresh_stale {
            self.fresh_adjacency = Adjacency::build(n, &[], &self.fresh);
            self.fresh_stale = false;
        }
    }
}

impl Simulation {
    /// The bookkeeping of the interactions the law ended this step: ended fresh ones leave
    /// their storage, ended sorted ones become dead slots, their pairs are candidates again.
    pub(super) fn drop_ended(&mut self) {
        let (main_ended, fresh_ended) = self.store.newly_ended;
        if fresh_ended > 0 {
            drop_ended_records(&mut self.store.fresh, &mut self.store.fresh_observed);
            self.store.fresh_forces.clear();
            self.store.fresh_stale = true;
        }
        if main_ended + fresh_ended > 0 && self.pending.built_with == Some(self.neighbors.builds) {
            // An ended pair is a candidate again.
            self.pending
                .reinstate(&self.store.ended_keys, &self.neighbors.candidates);
        }
        self.counters.ended += (main_ended + fresh_ended) as u64;
        self.store.dead += main_ended;
    }
}

/// Merge two vectors sorted by key.
pub(super) fn merge_sorted(a: Records, b: Records) -> Records {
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
pub(super) type Records = (Vec<Interaction>, Vec<PairObservables>);

/// Drop the records the law has ended, with their outputs, keeping the order.
fn drop_ended_records(records: &mut Vec<Interaction>, observed: &mut Vec<PairObservables>) {
    let mut keep = records.iter().map(|it| !it.ended);
    observed.retain(|_| keep.next().expect("outputs aligned with the records"));
    records.retain(|it| !it.ended);
}
