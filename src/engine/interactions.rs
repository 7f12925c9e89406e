//! The interactions: the only owner of per-pair history.
//!
//! One contiguous vector, sorted by `(i, j)`, holds every real interaction with its geometry of
//! the last step (the previous normal, for the tangent-plane rotation) and the law state it
//! reads back (gap memory, shear force); this step's forces ([`PairForces`]) and the outputs
//! only observers read ([`crate::law::PairObservables`]) are kept beside it, aligned with it.
//! Neighbour-list rebuilds never touch it: a pair
//! lives from the step its centres come within the detection distance until the law ends it
//! (YADE's `Interaction` with `ScGeom` and `LubricationPhys`).

use crate::law::{PairHistory, StoredParams};
use crate::vec3::Vec3;

/// One real interaction between bodies `i < j` (body `j` through image `cell_dist`): what it
/// must remember from step to step — and nothing else: this step's outputs that only observers
/// read ([`crate::law::PairObservables`]) live in an array of their own beside the records
/// ([`crate::engine::simulation::Simulation::live_pairs`]).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[repr(C)]
pub struct Interaction {
    /// First body.
    pub i: u32,
    /// Second body.
    pub j: u32,
    /// Image of `j` (YADE `cellDist`).
    pub cell_dist: [i32; 3],
    /// The law ended the interaction this step.
    pub ended: bool,
    /// Contact normal of the last step (the only geometry carried over, for the rotation of
    /// the tangent plane); `None` before the first computation.
    pub normal: Option<Vec3>,
    /// Pair parameters (Ip2), fixed at creation: the part the record keeps
    /// ([`crate::law::PairParams::of_pair`] makes the rest).
    pub params: StoredParams,
    /// What the law reads back of its state (YADE `LubricationPhys`).
    pub state: PairHistory,
}

impl Interaction {
    /// A new interaction, to be computed for the first time this step.
    pub fn new(i: u32, j: u32, cell_dist: [i32; 3], params: StoredParams) -> Self {
        Self {
            i,
            j,
            cell_dist,
            params,
            state: PairHistory::new(),
            normal: None,
            ended: false,
        }
    }

    /// The ordering key.
    pub fn key(&self) -> (u32, u32) {
        (self.i, self.j)
    }
}

/// What one interaction contributes to its bodies this step, stored apart from the history so
/// that the per-body gather reads a small contiguous array.
///
/// Laid out (`repr(C)`) with what body `j` takes first: the gather reads a body's pairs as `i`
/// one after the other, but its pairs as `j` from all over the array, and those 48 bytes then
/// span one cache line more often than two. An interaction the law has ended gives zeros
/// ([`PairForces::default`]).
#[derive(Debug, Clone, Copy, PartialEq)]
#[repr(C)]
pub struct PairForces {
    /// Total force on `i` (on `j` it is the opposite) \[N\].
    pub force1: Vec3,
    /// Torque on `j` [N·m].
    pub torque2: Vec3,
    /// Torque on `i` [N·m].
    pub torque1: Vec3,
}

impl Default for PairForces {
    /// Zeros: what an ended interaction gives.
    fn default() -> Self {
        Self {
            force1: Vec3::zeros(),
            torque2: Vec3::zeros(),
            torque1: Vec3::zeros(),
        }
    }
}

/// For each body, the interactions it takes part in, as a compressed row list, each row in
/// `(i, j)` order. The engine keeps one for the sorted storage (rebuilt after a compaction)
/// and one for the fresh interactions (rebuilt whenever they change), and merges a body's two
/// rows by key ([`Entry::key`]): its sums then do not depend on when the storage was compacted.
/// Built from both storages at once, the rows come out merged.
#[derive(Debug, Clone, Default)]
pub struct Adjacency {
    /// Row starts, one per body plus one.
    pub start: Vec<usize>,
    /// The rows.
    pub entries: Vec<Entry>,
}

/// One interaction of a body's row: where it is stored (its index in the sorted storage, or
/// among the fresh ones) and whether the body is its `i`, packed in 32 bits, and the other
/// body (which gives the interaction's key without reading its record).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Entry(u32, u32);

impl Entry {
    const FRESH: u32 = 2;
    const FIRST: u32 = 1;

    fn new(index: usize, fresh: bool, first: bool, partner: u32) -> Self {
        assert!(index < 1 << 30, "more than 2^30 interactions");
        let mut bits = (index as u32) << 2;
        if fresh {
            bits |= Self::FRESH;
        }
        if first {
            bits |= Self::FIRST;
        }
        Self(bits, partner)
    }

    /// Index in its storage.
    pub fn index(self) -> usize {
        (self.0 >> 2) as usize
    }

    /// Stored among the fresh interactions (created since the last compaction).
    pub fn fresh(self) -> bool {
        self.0 & Self::FRESH != 0
    }

    /// The body is the interaction's `i` (body 1).
    pub fn first(self) -> bool {
        self.0 & Self::FIRST != 0
    }

    /// The interaction's key, `(i, j)`, in the row of body `body`.
    pub fn key(self, body: u32) -> (u32, u32) {
        if self.first() {
            (body, self.1)
        } else {
            (self.1, body)
        }
    }
}

impl Adjacency {
    /// Build for `n` bodies from the sorted storage `sorted` and the fresh interactions `fresh`
    /// (each sorted by key, no key in both).
    pub fn build(n: usize, sorted: &[Interaction], fresh: &[Interaction]) -> Self {
        let mut start = vec![0usize; n + 1];
        for it in sorted.iter().chain(fresh) {
            start[it.i as usize + 1] += 1;
            start[it.j as usize + 1] += 1;
        }
        for b in 0..n {
            start[b + 1] += start[b];
        }
        let mut fill = start.clone();
        let mut entries = vec![Entry(0, 0); start[n]];
        let mut put = |it: &Interaction, index: usize, fresh: bool| {
            entries[fill[it.i as usize]] = Entry::new(index, fresh, true, it.j);
            fill[it.i as usize] += 1;
            entries[fill[it.j as usize]] = Entry::new(index, fresh, false, it.i);
            fill[it.j as usize] += 1;
        };
        // Both storages walked together in key order: every row comes out in key order.
        let (mut a, mut f) = (0, 0);
        while a < sorted.len() || f < fresh.len() {
            if f == fresh.len() || (a < sorted.len() && sorted[a].key() < fresh[f].key()) {
                put(&sorted[a], a, false);
                a += 1;
            } else {
                put(&fresh[f], f, true);
                f += 1;
            }
        }
        Self { start, entries }
    }

    /// Build for `n` bodies from interactions `(i, j, index, fresh)` given in the order each
    /// body's row must visit them (YADE's container order,
    /// [`crate::engine::collider::ContainerOrder`]).
    pub fn build_in_order(n: usize, items: &[(u32, u32, usize, bool)]) -> Self {
        let mut start = vec![0usize; n + 1];
        for &(i, j, _, _) in items {
            start[i as usize + 1] += 1;
            start[j as usize + 1] += 1;
        }
        for b in 0..n {
            start[b + 1] += start[b];
        }
        let mut fill = start.clone();
        let mut entries = vec![Entry(0, 0); start[n]];
        for &(i, j, index, fresh) in items {
            entries[fill[i as usize]] = Entry::new(index, fresh, true, j);
            fill[i as usize] += 1;
            entries[fill[j as usize]] = Entry::new(index, fresh, false, i);
            fill[j as usize] += 1;
        }
        Self { start, entries }
    }

    /// Body `b`'s row (empty for a body beyond the last one built).
    pub fn row(&self, b: usize) -> &[Entry] {
        if b + 1 < self.start.len() {
            &self.entries[self.start[b]..self.start[b + 1]]
        } else {
            &[]
        }
    }
}
