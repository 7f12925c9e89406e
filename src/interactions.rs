//! The interactions: the only owner of per-pair history.
//!
//! One contiguous vector, sorted by `(i, j)`, holds every real interaction with its geometry of
//! the last step (the previous normal, for the tangent-plane rotation), its law state (gap
//! memory, shear force) and this step's results. Neighbour-list rebuilds never touch it: a pair
//! lives from the step its centres come within the detection distance until the law ends it
//! (YADE's `Interaction` with `ScGeom` and `LubricationPhys`).

use crate::law::{LubricationState, PairParams};
use crate::vec3::Vec3;

/// One real interaction between bodies `i < j` (body `j` through image `cell_dist`): what it
/// must remember from step to step.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Interaction {
    /// First body.
    pub i: u32,
    /// Second body.
    pub j: u32,
    /// Image of `j` (YADE `cellDist`).
    pub cell_dist: [i32; 3],
    /// Pair parameters (Ip2), fixed at creation.
    pub params: PairParams,
    /// Law state (YADE `LubricationPhys`), including this step's force parts.
    pub state: LubricationState,
    /// Contact normal of the last step (the only geometry carried over, for the rotation of
    /// the tangent plane); `None` before the first computation.
    pub normal: Option<Vec3>,
    /// The law ended the interaction this step.
    pub ended: bool,
}

impl Interaction {
    /// A new interaction, to be computed for the first time this step.
    pub fn new(i: u32, j: u32, cell_dist: [i32; 3], params: PairParams) -> Self {
        Self {
            i,
            j,
            cell_dist,
            params,
            state: LubricationState::new(),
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
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PairForces {
    /// Total force on `i` (on `j` it is the opposite) [N].
    pub force1: Vec3,
    /// Torque on `i` [N·m].
    pub torque1: Vec3,
    /// Torque on `j` [N·m].
    pub torque2: Vec3,
    /// Whether the interaction is alive (false once the law has ended it).
    pub live: bool,
}

impl Default for PairForces {
    fn default() -> Self {
        Self {
            force1: Vec3::zeros(),
            torque1: Vec3::zeros(),
            torque2: Vec3::zeros(),
            live: true,
        }
    }
}

/// For each body, the interactions it takes part in, as a compressed row list: entries
/// `start[b]..start[b+1]` of `entries` are `(interaction index, other body, body is i)` in
/// increasing interaction index (= increasing `(i, j)` key), so that forces are summed in one
/// fixed order whatever the threads, without touching the interaction records.
#[derive(Debug, Clone, Default)]
pub struct Adjacency {
    /// Row starts, one per body plus one.
    pub start: Vec<usize>,
    /// `(interaction index, other body, body is i)`.
    pub entries: Vec<(u32, u32, bool)>,
}

impl Adjacency {
    /// Build for `n` bodies.
    pub fn build(n: usize, inter: &[Interaction]) -> Self {
        let mut start = vec![0usize; n + 1];
        for it in inter {
            start[it.i as usize + 1] += 1;
            start[it.j as usize + 1] += 1;
        }
        for b in 0..n {
            start[b + 1] += start[b];
        }
        let mut fill = start.clone();
        let mut entries = vec![(0u32, 0u32, false); start[n]];
        for (k, it) in inter.iter().enumerate() {
            entries[fill[it.i as usize]] = (k as u32, it.j, true);
            fill[it.i as usize] += 1;
            entries[fill[it.j as usize]] = (k as u32, it.i, false);
            fill[it.j as usize] += 1;
        }
        Self { start, entries }
    }
}
