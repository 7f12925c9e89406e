//! The order of YADE's interaction container, tracked by emulating the collider that fills it.
//!
//! YADE sums each body's forces and torques (`InteractionLoop` into the `ForceContainer`), the
//! stiffnesses of `GlobalStiffnessTimeStepper` and the stresses of `getStressLubrication` by one
//! loop over its interactions, in the order they sit in `InteractionContainer::linIntrs`. Floating
//! point addition is not associative, so a body with three or more interactions gets sums that
//! differ in the last bits from rheodem's `(i, j)` order; on a dense scene the difference grows
//! step after step. Reproducing YADE bit for bit there needs its order, and that order is made by
//! two things only, both emulated here:
//!
//! - **The container** (`core/InteractionContainer.cpp`): `insert` appends; `erase` moves the last
//!   interaction into the freed slot. An interaction the law ends (`requestErase`) only loses its
//!   geometry and physics and keeps its slot, so when it becomes real again it is summed where it
//!   was.
//! - **The collider** (`pkg/common/InsertionSortCollider.cpp`), which alone inserts and erases:
//!   when it runs (`isActivated`: some body has left its bound, or the periodic cell changed size
//!   faster than one length unit per time unit, as `NewtonIntegrator::saveMaximaDisplacement` and
//!   `NewtonIntegrator::action` report it) it updates every body's bound (`Bo1_Sphere_Aabb::go`,
//!   then `BoundDispatcher::processBody`, whose sweep length adapts with `targetInterv`), erases
//!   the potential interactions whose bounds no longer overlap
//!   (`InteractionContainer::conditionalyEraseNonReal`), and inserts a potential interaction for
//!   each pair whose bounds come to overlap, in the order its insertion sort meets them
//!   (`insertionSort`, `insertionSortPeri`); on its first run it sorts the bounds and sweeps along
//!   axis 0 instead (`findOverlaps`).
//!
//! Which pairs are *real* (have geometry) is rheodem's own detection, the same set as YADE's; the
//! emulation only says in which slot each sits. It follows YADE's defaults: `verletDist` = −0.5
//! (half the smallest radius), `targetInterv` = 100, `minSweepDistFactor` = 0.1,
//! `overlapTolerance` = 1e-7, `sortAxis` = 0, one thread.

use rustc_hash::FxHashMap as HashMap;

use crate::vec3::{norm, norm_squared, sum3, Mat3, Vec3};

/// YADE's `InsertionSortCollider.targetInterv` default.
const TARGET_INTERV: f64 = 100.;
/// YADE's `InsertionSortCollider.minSweepDistFactor` default.
const MIN_SWEEP_DIST_FACTOR: f64 = 0.1;
/// YADE's `InsertionSortCollider.overlapTolerance` default.
const OVERLAP_TOLERANCE: f64 = 1e-7;
/// YADE's `InsertionSortCollider.verletDist` default: this many times the smallest radius.
pub const DEFAULT_VERLET_DIST: f64 = -0.5;

/// One end of a body's bound along one axis (YADE `InsertionSortCollider::Bounds`).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
struct Bound {
    /// Coordinate along the axis, shifted by `period` cells into the cell.
    coord: f64,
    /// The body.
    id: u32,
    /// Periodic cell coordinate.
    period: i32,
    /// The lower end.
    is_min: bool,
}

impl Bound {
    /// YADE's `Bounds::operator<`.
    fn lt(&self, b: &Bound) -> bool {
        if self.id == b.id && self.coord == b.coord {
            return self.is_min;
        }
        self.coord < b.coord
    }

    /// YADE's `Bounds::operator>`.
    fn gt(&self, b: &Bound) -> bool {
        if self.id == b.id && self.coord == b.coord {
            return !self.is_min;
        }
        self.coord > b.coord
    }
}

/// The bounds along one axis (YADE `InsertionSortCollider::VecBounds`).
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize, serde::Deserialize)]
struct AxisBounds {
    v: Vec<Bound>,
    /// Cell size along the axis (periodic scenes).
    cell_dim: f64,
    /// Index of the lowest coordinate, where the periodic list wraps.
    lo_idx: usize,
}

impl AxisBounds {
    /// Index `i` wrapped into the list (`VecBounds::norm`).
    fn norm(&self, i: i64) -> usize {
        let n = self.v.len() as i64;
        let i = if i < 0 { i + n } else { i };
        (i % n) as usize
    }
}

/// One body's bound (YADE `Aabb` with its `Bound` bookkeeping).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
struct BodyBound {
    min: Vec3,
    max: Vec3,
    /// Position at the last update (`Bound::refPos`).
    ref_pos: Vec3,
    /// Iteration of the last update (`Bound::lastUpdateIter`).
    last_update: u64,
    /// How much the bound was enlarged (`Bound::sweepLength`).
    sweep_length: f64,
}

/// The geometry of the cell the collider reads (YADE `Cell`'s cached size, skew cosines and
/// unshearing transformation, `Cell::integrateAndUpdate`).
struct CellShape {
    size: Vec3,
    cos: Vec3,
    unshear: Mat3,
    has_shear: bool,
}

impl CellShape {
    fn of(h: &Mat3) -> Self {
        let mut size = Vec3::zeros();
        let mut hnorm = Mat3::zeros();
        for i in 0..3 {
            let base: Vec3 = h.column(i).into();
            size[i] = norm(&base);
            let unit = base / size[i];
            hnorm.set_column(i, &unit);
        }
        let mut cos = Vec3::zeros();
        for i in 0..3 {
            let (i1, i2) = ((i + 1) % 3, (i + 2) % 3);
            let a: Vec3 = hnorm.column(i1).into();
            let b: Vec3 = hnorm.column(i2).into();
            cos[i] = norm_squared(&crate::vec3::cross(&a, &b));
        }
        let has_shear = (0..3).any(|r| (0..3).any(|c| r != c && h[(r, c)] != 0.));
        Self {
            size,
            cos,
            unshear: eigen_inverse(&hnorm),
            has_shear,
        }
    }
}

/// A 3×3 inverse computed as Eigen computes it (cofactors, the determinant from the first
/// column, each entry the cofactor times the inverse determinant).
fn eigen_inverse(m: &Mat3) -> Mat3 {
    let cof = |i: usize, j: usize| {
        let (i1, i2, j1, j2) = ((i + 1) % 3, (i + 2) % 3, (j + 1) % 3, (j + 2) % 3);
        m[(i1, j1)] * m[(i2, j2)] - m[(i1, j2)] * m[(i2, j1)]
    };
    let c0 = [cof(0, 0), cof(1, 0), cof(2, 0)];
    let det = sum3(c0[0] * m[(0, 0)], c0[1] * m[(1, 0)], c0[2] * m[(2, 0)]);
    let inv_det = 1. / det;
    let mut r = Mat3::zeros();
    for c in 0..3 {
        r[(0, c)] = c0[c] * inv_det;
    }
    for row in 1..3 {
        for c in 0..3 {
            r[(row, c)] = cof(c, row) * inv_det;
        }
    }
    r
}

/// `Matrix3 * Vector3` in Eigen's order.
fn mat_vec(m: &Mat3, v: &Vec3) -> Vec3 {
    crate::vec3::mat_vec(m, v)
}

/// The emulated collider and container (module doc).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ContainerOrder {
    periodic: bool,
    /// `Bo1_Sphere_Aabb.aabbEnlargeFactor` (the detection factor; 1 when not positive).
    enlarge: f64,
    /// The absolute verletDist (`sweepDist`).
    sweep_dist: f64,
    bodies: Vec<BodyBound>,
    axes: [AxisBounds; 3],
    /// `linIntrs`: the interactions, real and potential, `(id1 < id2)`.
    container: Vec<(u32, u32)>,
    /// Each one's `Interaction::cellDist`, the image of `id2` the collider found the bounds
    /// overlapping through (kept for the interaction's life, re-imaged by a flip).
    cell_dists: Vec<[i32; 3]>,
    /// Each interaction's slot in `container`.
    #[serde(with = "slot_map")]
    slots: HashMap<(u32, u32), u32>,
    /// `NewtonIntegrator::maxVelocitySq` after the last step.
    max_velocity_sq: f64,
    /// `NewtonIntegrator::prevCellSize`, unset before the first step.
    prev_cell_size: Option<Vec3>,
    /// The collider has run once (its stride is active).
    initialized: bool,
    /// Collider runs so far.
    pub runs: u64,
}

/// The slot map as a list, for serde (keys that are tuples are not JSON map keys).
mod slot_map {
    use rustc_hash::FxHashMap as HashMap;

    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    pub fn serialize<S: Serializer>(m: &HashMap<(u32, u32), u32>, s: S) -> Result<S::Ok, S::Error> {
        let mut v: Vec<(u32, u32, u32)> = m.iter().map(|(&(i, j), &k)| (i, j, k)).collect();
        v.sort_unstable();
        v.serialize(s)
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(
        d: D,
    ) -> Result<HashMap<(u32, u32), u32>, D::Error> {
        let v: Vec<(u32, u32, u32)> = Vec::deserialize(d)?;
        Ok(v.into_iter().map(|(i, j, k)| ((i, j), k)).collect())
    }
}

impl ContainerOrder {
    /// An empty container for `n` bodies with radii `radius`, before the collider's first run.
    /// `verlet_dist` as YADE takes it (negative: that many times the smallest radius).
    pub fn new(radius: &[f64], detection_factor: f64, verlet_dist: f64, periodic: bool) -> Self {
        let r_min = radius.iter().copied().fold(f64::INFINITY, f64::min);
        let sweep_dist = if verlet_dist < 0. {
            if r_min.is_finite() {
                verlet_dist.abs() * r_min
            } else {
                0.
            }
        } else {
            verlet_dist
        };
        Self {
            periodic,
            enlarge: if detection_factor > 0. {
                detection_factor
            } else {
                1.
            },
            sweep_dist,
            bodies: Vec::new(),
            axes: Default::default(),
            container: Vec::new(),
            cell_dists: Vec::new(),
            slots: HashMap::default(),
            max_velocity_sq: 0.,
            prev_cell_size: None,
            initialized: false,
            runs: 0,
        }
    }

    /// The cell flipped (`Cell::flipCell`, which invalidates the collider's persistent data):
    /// the next run sorts the bounds afresh and sweeps for overlaps, keeping the container
    /// and each body's bound history.
    pub fn invalidate(&mut self) {
        for axis in &mut self.axes {
            axis.v.clear();
        }
    }

    /// The slot of interaction `(i < j)`, if the container holds it.
    pub fn slot(&self, i: u32, j: u32) -> Option<u32> {
        self.slots.get(&(i, j)).copied()
    }

    /// The container, in order.
    pub fn container(&self) -> &[(u32, u32)] {
        &self.container
    }

    fn insert(&mut self, i: u32, j: u32, cell_dist: [i32; 3]) {
        if self.slots.contains_key(&(i, j)) {
            return;
        }
        self.slots.insert((i, j), self.container.len() as u32);
        self.container.push((i, j));
        self.cell_dists.push(cell_dist);
    }

    /// The container's interactions with their `cellDist`, in order.
    pub fn entries(&self) -> impl Iterator<Item = ((u32, u32), [i32; 3])> + '_ {
        self.container
            .iter()
            .copied()
            .zip(self.cell_dists.iter().copied())
    }

    /// The cell flipped by `flip` (`Cell::flipCell`): every interaction's `cellDist` becomes
    /// `inverse · cellDist`, and the next run sorts the bounds afresh ([`Self::invalidate`]).
    pub fn flipped(&mut self, inverse: &[[i32; 3]; 3]) {
        for c in &mut self.cell_dists {
            *c = crate::engine::cell::int_mat_vec(inverse, c);
        }
        self.invalidate();
    }

    /// Per slot of the container, whether its interaction is among `real` (the keys of the
    /// interactions that have geometry).
    pub fn real_flags(&self, real: impl Iterator<Item = (u32, u32)>) -> Vec<bool> {
        let mut flags = vec![false; self.container.len()];
        for (i, j) in real {
            if let Some(s) = self.slot(i, j) {
                flags[s as usize] = true;
            }
        }
        flags
    }

    /// `InteractionContainer::erase`: the last interaction moves into the freed slot.
    fn erase_at(&mut self, pos: usize) {
        let key = self.container[pos];
        self.slots.remove(&key);
        let last = self.container.len() - 1;
        if pos < last {
            let moved = self.container[last];
            self.container[pos] = moved;
            self.cell_dists[pos] = self.cell_dists[last];
            self.slots.insert(moved, pos as u32);
        }
        self.container.pop();
        self.cell_dists.pop();
    }

    /// The collider's part of step `iter` (it runs after the cell update, before the
    /// interaction loop): whether it runs, then bounds, erasures and insertions.
    /// `real`: per slot, whether its interaction has geometry now (was real after the last
    /// step; [`ContainerOrder::real_flags`]).
    pub fn collide(
        &mut self,
        iter: u64,
        pos: &[Vec3],
        radius: &[f64],
        h: Option<&Mat3>,
        mut real: Vec<bool>,
    ) {
        assert_eq!(real.len(), self.container.len(), "a flag per slot");
        let n = pos.len();
        // isActivated: strides start after the first run; lists of bounds to (re)build (the
        // first run, or after a flip of the cell) make it run too.
        let init_sort = self.axes[0].v.len() != 2 * n;
        if self.initialized && !init_sort {
            let m = self.max_velocity_sq;
            if !(m >= 1. || m == 0.) {
                return;
            }
        }
        self.runs += 1;
        if self.bodies.len() != n {
            // New bounds: the first update of each takes the whole sweep distance.
            self.bodies = vec![
                BodyBound {
                    min: Vec3::zeros(),
                    max: Vec3::zeros(),
                    ref_pos: Vec3::zeros(),
                    last_update: iter,
                    sweep_length: 0.,
                };
                n
            ];
        }
        if init_sort {
            for axis in &mut self.axes {
                axis.v.clear();
                for id in 0..n as u32 {
                    for is_min in [true, false] {
                        axis.v.push(Bound {
                            coord: 0.,
                            id,
                            period: 0,
                            is_min,
                        });
                    }
                }
            }
        }
        let shape = h.filter(|_| self.periodic).map(CellShape::of);
        if let Some(s) = &shape {
            for (k, axis) in self.axes.iter_mut().enumerate() {
                axis.cell_dim = s.size[k];
            }
        }
        // BoundDispatcher: every body, in id order.
        for (id, b) in self.bodies.iter_mut().enumerate() {
            let half = Vec3::repeat(self.enlarge * radius[id]);
            let (mut lo, mut hi) = match &shape {
                None => (pos[id] - half, pos[id] + half),
                Some(s) => {
                    let mut half = half;
                    if s.has_shear {
                        let reference = half;
                        for i in 0..3 {
                            let (i1, i2) = ((i + 1) % 3, (i + 2) % 3);
                            half[i1] += 0.5 * reference[i1] * (1. / s.cos[i] - 1.);
                            half[i2] += 0.5 * reference[i2] * (1. / s.cos[i] - 1.);
                        }
                    }
                    let c = mat_vec(&s.unshear, &pos[id]);
                    (c - half, c + half)
                }
            };
            if iter > b.last_update {
                let disp = pos[id] - b.ref_pos;
                let dist = disp.x.abs().max(disp.y.abs().max(disp.z.abs()));
                if dist != 0. {
                    let mut length = dist * TARGET_INTERV / (iter - b.last_update) as f64;
                    length = length.max(0.9 * b.sweep_length);
                    b.sweep_length =
                        (MIN_SWEEP_DIST_FACTOR * self.sweep_dist).max(length.min(self.sweep_dist));
                } else {
                    b.sweep_length = 0.;
                }
            } else {
                b.sweep_length = self.sweep_dist;
            }
            b.ref_pos = pos[id];
            b.last_update = iter;
            if b.sweep_length > 0. {
                lo -= Vec3::repeat(b.sweep_length);
                hi += Vec3::repeat(b.sweep_length);
            }
            b.min = lo;
            b.max = hi;
        }
        // Copy the bounds into the lists.
        let periodic = shape.is_some();
        for (k, axis) in self.axes.iter_mut().enumerate() {
            let dim = axis.cell_dim;
            for bd in axis.v.iter_mut() {
                let b = &self.bodies[bd.id as usize];
                let raw = if bd.is_min { b.min[k] } else { b.max[k] };
                bd.coord = if periodic {
                    raw - dim * bd.period as f64
                } else {
                    raw
                };
                if init_sort && periodic {
                    let x_norm = bd.coord / dim;
                    let p = x_norm.floor();
                    bd.period = p as i32;
                    bd.coord = (x_norm - p) * dim;
                }
            }
        }
        // Erase the potential interactions whose bounds have parted.
        let mut pos_k = 0;
        while pos_k < self.container.len() {
            let (i, j) = self.container[pos_k];
            if !real[pos_k] && self.overlap(i, j, shape.as_ref()).is_none() {
                self.erase_at(pos_k);
                real.swap_remove(pos_k);
            } else {
                pos_k += 1;
            }
        }
        if init_sort {
            for axis in &mut self.axes {
                axis.lo_idx = 0;
                // std::sort with Bounds::operator<; the keys are distinct but for equal
                // coordinates, so a stable sort orders them the same.
                axis.v.sort_by(|a, b| {
                    if a.lt(b) {
                        std::cmp::Ordering::Less
                    } else if b.lt(a) {
                        std::cmp::Ordering::Greater
                    } else {
                        std::cmp::Ordering::Equal
                    }
                });
            }
            self.find_overlaps(shape.as_ref());
        } else {
            for k in 0..3 {
                if periodic {
                    self.insertion_sort_peri(k, shape.as_ref());
                } else {
                    self.insertion_sort(k);
                }
            }
        }
        self.initialized = true;
    }

    /// `NewtonIntegrator`'s report to the collider after step's motion: the cell's change of
    /// size over `dt`, squared, or 2 if any body has left its bound (0.5 if none has).
    pub fn after_motion(&mut self, pos: &[Vec3], h: Option<&Mat3>, dt: f64) {
        let size = h.filter(|_| self.periodic).map(|h| CellShape::of(h).size);
        let mut m = match (size, self.prev_cell_size) {
            (Some(now), Some(prev)) if now != prev => norm_squared(&(prev - now)) / (dt * dt),
            _ => 0.,
        };
        for (id, b) in self.bodies.iter().enumerate() {
            let disp = pos[id] - b.ref_pos;
            let d = disp.x.abs().max(disp.y.abs().max(disp.z.abs()));
            let flag = if d == 0. || d < b.sweep_length {
                0.5
            } else {
                2.
            };
            m = m.max(flag);
        }
        self.max_velocity_sq = m;
        if size.is_some() {
            self.prev_cell_size = size;
        }
    }

    /// Whether the bounds of `i` and `j` overlap (`spatialOverlap`, `spatialOverlapPeri`), and
    /// through which image of `j` (zero in an aperiodic scene).
    fn overlap(&self, i: u32, j: u32, shape: Option<&CellShape>) -> Option<[i32; 3]> {
        let (a, b) = (&self.bodies[i as usize], &self.bodies[j as usize]);
        let Some(s) = shape else {
            let over = (0..3).all(|k| a.min[k] <= b.max[k] && a.max[k] >= b.min[k]);
            return over.then_some([0; 3]);
        };
        let mut periods = [0; 3];
        for (k, period) in periods.iter_mut().enumerate() {
            let inv = 1. / s.size[k];
            let lmin = (b.min[k] - a.max[k]) * inv;
            let lmax = (b.max[k] - a.max[k]) * inv;
            let shifted_min = (a.min[k] - a.max[k]) * inv + 1.;
            if lmax - lmin > 0.5 || shifted_min < 0. {
                // YADE stops here: a body spans over half the cell.
                return None;
            }
            let period1 = lmax.floor() as i32;
            if lmin - period1 as f64 <= OVERLAP_TOLERANCE {
                *period = -period1;
            } else if lmax - period1 as f64 + OVERLAP_TOLERANCE >= shifted_min {
                *period = -period1 - 1;
            } else {
                return None;
            }
        }
        Some(periods)
    }

    /// `handleBoundInversion(Peri)`: a new potential interaction if the bounds overlap.
    fn inversion(&mut self, a: u32, b: u32, shape: Option<&CellShape>) {
        let (i, j) = if a < b { (a, b) } else { (b, a) };
        if self.slots.contains_key(&(i, j)) {
            return;
        }
        if let Some(cell_dist) = self.overlap(i, j, shape) {
            self.insert(i, j, cell_dist);
        }
    }

    /// `findOverlaps` along axis 0 after the initial sort.
    fn find_overlaps(&mut self, shape: Option<&CellShape>) {
        let v = self.axes[0].v.clone();
        let len = v.len();
        let mut found = Vec::new();
        for i in 0..len {
            if !v[i].is_min {
                continue;
            }
            let iid = v[i].id;
            if shape.is_none() {
                let mut j = i + 1;
                while j < len && v[j].id != iid {
                    if v[j].is_min && self.overlap(iid, v[j].id, None).is_some() {
                        found.push((iid, v[j].id));
                    }
                    j += 1;
                }
            } else {
                let mut j = self.axes[0].norm(i as i64 + 1);
                while v[j].id != iid {
                    if v[j].is_min {
                        found.push((iid, v[j].id));
                    }
                    j = self.axes[0].norm(j as i64 + 1);
                }
            }
        }
        for (a, b) in found {
            if shape.is_none() {
                let (i, j) = if a < b { (a, b) } else { (b, a) };
                self.insert(i, j, [0; 3]);
            } else {
                self.inversion(a, b, shape);
            }
        }
    }

    /// `insertionSort` (aperiodic) along axis `k`, with inversions.
    fn insertion_sort(&mut self, k: usize) {
        let mut v = std::mem::take(&mut self.axes[k].v);
        for i in 1..v.len() {
            let vi = v[i];
            let mut j = i as i64 - 1;
            while j >= 0 && v[j as usize].gt(&vi) {
                let vj = v[j as usize];
                v[j as usize + 1] = vj;
                if vi.is_min && !vj.is_min && vi.id != vj.id {
                    self.inversion(vi.id, vj.id, None);
                }
                j -= 1;
            }
            v[(j + 1) as usize] = vi;
        }
        self.axes[k].v = v;
    }

    /// `insertionSortPeri` along axis `k`, with inversions.
    fn insertion_sort_peri(&mut self, k: usize, shape: Option<&CellShape>) {
        let mut ax = std::mem::take(&mut self.axes[k]);
        let size = ax.v.len();
        if size == 0 {
            self.axes[k] = ax;
            return;
        }
        let dim = ax.cell_dim;
        let mut ui = 0usize;
        loop {
            if !(ui < size || {
                let a = ax.norm(ui as i64);
                let b = ax.norm(ui as i64 - 1);
                ax.v[a].coord < ax.v[b].coord
            }) {
                break;
            }
            let i = ax.norm(ui as i64);
            let i_1 = ax.norm(i as i64 - 1);
            if i == ax.lo_idx && ax.v[i].coord < 0. {
                ax.v[i].period -= 1;
                ax.v[i].coord += dim;
                ax.lo_idx = ax.norm(ax.lo_idx as i64 + 1);
            }
            let i_cmp = ax.v[i].coord + if i == ax.lo_idx { dim } else { 0. };
            if ax.v[i_1].coord <= i_cmp {
                ui += 1;
                continue;
            }
            let mut j = i_1;
            let mut vi = ax.v[i];
            let is_min = vi.is_min;
            while j < ui
                && ax.v[j].coord
                    > vi.coord
                        + if ax.norm(j as i64 + 1) == ax.lo_idx {
                            dim
                        } else {
                            0.
                        }
            {
                let j1 = ax.norm(j as i64 + 1);
                ax.v[j1] = ax.v[j];
                if j == ax.lo_idx && vi.coord < 0. {
                    vi.period -= 1;
                    vi.coord += dim;
                    ax.lo_idx = ax.norm(ax.lo_idx as i64 + 1);
                } else if j1 == ax.lo_idx {
                    ax.v[j1].period += 1;
                    ax.v[j1].coord -= dim;
                    ax.lo_idx = ax.norm(ax.lo_idx as i64 - 1);
                }
                let vj = ax.v[j];
                if is_min && !vj.is_min && vi.id != ax.v[j1].id {
                    let other = ax.v[j1].id;
                    self.inversion(vi.id, other, shape);
                }
                j = ax.norm(j as i64 - 1);
            }
            let at = ax.norm(j as i64 + 1);
            ax.v[at] = vi;
            ui += 1;
        }
        // Keep the coordinates within [0, cellDim].
        let mut i = ax.norm(ax.lo_idx as i64 - 1);
        while ax.v[i].coord > dim {
            ax.v[i].period += 1;
            ax.v[i].coord -= dim;
            ax.lo_idx = i;
            i = ax.norm(i as i64 - 1);
        }
        self.axes[k] = ax;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn v(x: f64, y: f64, z: f64) -> Vec3 {
        Vec3::new(x, y, z)
    }

    /// `erase` moves the container's last interaction into the freed slot; `insert` appends.
    #[test]
    fn erase_moves_the_last_into_the_gap() {
        let mut c = ContainerOrder::new(&[1.0; 5], 1.0, DEFAULT_VERLET_DIST, false);
        for (i, j) in [(0, 1), (1, 2), (2, 3), (3, 4)] {
            c.insert(i, j, [0, 0, i as i32]);
        }
        c.insert(1, 2, [9, 9, 9]); // already there: nothing
        c.erase_at(1);
        assert_eq!(c.container(), &[(0, 1), (3, 4), (2, 3)]);
        assert_eq!(c.cell_dists, vec![[0, 0, 0], [0, 0, 3], [0, 0, 2]]);
        assert_eq!(c.slot(3, 4), Some(1));
        assert_eq!(c.slot(1, 2), None);
        c.erase_at(2);
        assert_eq!(c.container(), &[(0, 1), (3, 4)]);
        c.insert(1, 2, [0; 3]);
        assert_eq!(c.slot(1, 2), Some(2));
    }

    /// The first run sorts the bounds along x and sweeps each lower bound up to its body's
    /// upper one: pairs come in the order of their lower bounds along x, whatever the ids.
    /// Later runs add each new overlap when the insertion sort meets it, and erase the
    /// potential interactions whose bounds parted (not the real ones).
    #[test]
    fn aperiodic_order_follows_the_sweep_and_the_sort() {
        let r = [0.6; 4];
        let mut pos = vec![v(2., 0., 0.), v(0., 0., 0.), v(1., 0., 0.), v(10., 0., 0.)];
        let mut c = ContainerOrder::new(&r, 1.0, DEFAULT_VERLET_DIST, false);
        c.collide(0, &pos, &r, None, c.real_flags([].into_iter()));
        // Bounds [x ± (0.6 + 0.3)]: 1-2 and 2-0 overlap, 1-0 do not (0.9 < 2 - 0.9 = 1.1).
        assert_eq!(c.container(), &[(1, 2), (0, 2)]);
        // Nothing moved beyond its bound: the next run is skipped.
        c.after_motion(&pos, None, 1.0);
        c.collide(1, &pos, &r, None, c.real_flags([].into_iter()));
        assert_eq!(c.runs, 1);
        // Body 3 comes next to body 0 and body 1 leaves: the run erases 1-2 (potential), keeps
        // 0-2 (real), and inserts 0-3.
        pos[3] = v(3., 0., 0.);
        pos[1] = v(-5., 0., 0.);
        c.after_motion(&pos, None, 1.0);
        c.collide(2, &pos, &r, None, c.real_flags([(0, 2)].into_iter()));
        assert_eq!(c.runs, 2);
        assert_eq!(c.container(), &[(0, 2), (0, 3)]);
    }

    /// In a periodic cell a pair across the boundary overlaps through the wrap, and the
    /// insertion sort with its periods finds a pair that comes to overlap across it.
    #[test]
    fn periodic_pairs_across_the_boundary() {
        let h = Mat3::from_diagonal(&v(10., 10., 10.));
        let r = [0.5; 3];
        let mut pos = vec![v(0.2, 5., 5.), v(9.7, 5., 5.), v(5., 5., 5.)];
        let mut c = ContainerOrder::new(&r, 1.0, DEFAULT_VERLET_DIST, true);
        c.collide(0, &pos, &r, Some(&h), c.real_flags([].into_iter()));
        assert_eq!(c.container(), &[(0, 1)]);
        // Body 1's image one cell down along x (at -0.3) is the one next to body 0.
        assert_eq!(c.entries().next(), Some(((0, 1), [-1, 0, 0])));
        // Body 2 moves to just across the boundary from body 1's other side.
        pos[2] = v(-1.0, 5.2, 5.);
        c.after_motion(&pos, Some(&h), 1.0);
        let all = c.container().to_vec();
        c.collide(1, &pos, &r, Some(&h), c.real_flags(all.into_iter()));
        assert_eq!(c.container(), &[(0, 1), (0, 2), (1, 2)]);
        // The lists stay sorted with their coordinates in [0, cell size].
        for axis in &c.axes {
            let lo = axis.lo_idx;
            let n = axis.v.len();
            for k in 0..n - 1 {
                let (a, b) = (&axis.v[(lo + k) % n], &axis.v[(lo + k + 1) % n]);
                assert!(a.coord <= b.coord, "{a:?} before {b:?}");
            }
            assert!(axis
                .v
                .iter()
                .all(|b| (0. ..=axis.cell_dim).contains(&b.coord)));
        }
    }

    /// Eigen's 3x3 inverse: exact on a diagonal and a shear, the identity with its input.
    #[test]
    fn eigen_inverse_inverts() {
        let m = Mat3::new(1., 0.3, 0., 0., 1., 0., 0., 0., 2.);
        let p = eigen_inverse(&m) * m;
        assert!((p - Mat3::identity()).abs().max() < 1e-15);
    }
}
