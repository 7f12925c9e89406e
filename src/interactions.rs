//! The interactions: the only owner of per-pair history.
//!
//! One contiguous vector, sorted by `(i, j)`, holds every real interaction with its geometry of
//! the last step (the previous normal, for the tangent-plane rotation), its law state (gap
//! memory, shear force) and this step's results. Neighbour-list rebuilds never touch it: a pair
//! lives from the step its centres come within the detection distance until the law ends it
//! (YADE's `Interaction` with `ScGeom` and `LubricationPhys`).

use crate::geometry::ScGeom;
use crate::law::{LubricationState, PairParams};
use crate::vec3::Vec3;

/// One real interaction between bodies `i < j` (body `j` through image `cell_dist`).
#[derive(Debug, Clone, PartialEq)]
pub struct Interaction {
    /// First body.
    pub i: u32,
    /// Second body.
    pub j: u32,
    /// Image of `j` (YADE `cellDist`).
    pub cell_dist: [i32; 3],
    /// Pair parameters (Ip2), fixed at creation.
    pub params: PairParams,
    /// Law state (YADE `LubricationPhys`).
    pub state: LubricationState,
    /// Geometry of the last computed step (YADE `ScGeom`).
    pub geom: ScGeom,
    /// Whether the geometry has been computed once (false: new this step).
    pub has_geom: bool,
    /// This step's total force on `i` (on `j` it is the opposite) [N].
    pub force1: Vec3,
    /// This step's torque on `i` [N·m].
    pub torque1: Vec3,
    /// This step's torque on `j` [N·m].
    pub torque2: Vec3,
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
            geom: ScGeom {
                normal: Vec3::zeros(),
                penetration_depth: 0.0,
                contact_point: Vec3::zeros(),
                radius1: 0.0,
                radius2: 0.0,
                shear_inc: Vec3::zeros(),
                twist_axis: Vec3::zeros(),
                orthonormal_axis: Vec3::zeros(),
            },
            has_geom: false,
            force1: Vec3::zeros(),
            torque1: Vec3::zeros(),
            torque2: Vec3::zeros(),
            ended: false,
        }
    }

    /// The ordering key.
    pub fn key(&self) -> (u32, u32) {
        (self.i, self.j)
    }
}

/// For each body, the interactions it takes part in, as a compressed row list: entries
/// `start[b]..start[b+1]` of `entries` are `(interaction index, is_first_body)` in increasing
/// interaction index, so that forces are summed in one fixed order whatever the threads.
#[derive(Debug, Clone, Default)]
pub struct Adjacency {
    /// Row starts, one per body plus one.
    pub start: Vec<usize>,
    /// `(interaction index, body is i)`.
    pub entries: Vec<(u32, bool)>,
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
        let mut entries = vec![(0u32, false); start[n]];
        for (k, it) in inter.iter().enumerate() {
            entries[fill[it.i as usize]] = (k as u32, true);
            fill[it.i as usize] += 1;
            entries[fill[it.j as usize]] = (k as u32, false);
            fill[it.j as usize] += 1;
        }
        Self { start, entries }
    }
}
