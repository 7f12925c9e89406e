//! Broad phase: which pairs of spheres may interact soon.
//!
//! A Verlet list of candidate pairs `(i, j, cellDist)` within `detection_factor·(rᵢ + rⱼ) + skin`
//! is built with cell lists in reduced (sheared) coordinates s = h⁻¹x: the cell is cut into
//! `nₖ = ⌊wₖ / range⌋` slabs along each reduced axis, wₖ being the perpendicular width of the
//! cell across axis k, so every pair within range lies in the same or an adjacent bin, whatever
//! the shear. Bins wrap periodically and the wrap gives the image of the partner. The list is
//! rebuilt when particles or the cell have moved enough to bring an unlisted pair within range.
//!
//! The narrow phase (`Ig2_Sphere_Sphere_ScGeom`'s distance test) runs every step over the
//! candidates; [`brute_force_candidates`] is the O(N²) reference the tests compare against.
//! YADE's counterpart is `InsertionSortCollider` (sweep and prune with a Verlet distance);
//! what matters for parity is that both find every pair within the detection distance.
//!
//! Aperiodic scenes (YADE `O.periodic = False`) have no cell: [`open_cell_list_candidates`]
//! bins the spheres over their current bounding box instead, every `cell_dist` is zero, and
//! the list is rebuilt once a sphere has moved half the skin since the last build
//! ([`NeighborList::update`] with no cell).

use rayon::prelude::*;

use crate::vec3::{cross, det, norm, Mat3, Vec3};

/// A pair that may interact: body `i < j`, the image `cell_dist` of `j` (its position shifted by
/// `h·cell_dist`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct Candidate {
    /// First body.
    pub i: u32,
    /// Second body (> i).
    pub j: u32,
    /// Image of `j` as integer cell coordinates (YADE `Interaction::cellDist`).
    pub cell_dist: [i32; 3],
}

/// Perpendicular widths of the cell across each pair of cell vectors: V / |hⱼ × hₖ|.
pub fn perpendicular_widths(h: &Mat3) -> [f64; 3] {
    let v = det(h).abs();
    let c = |a: usize, b: usize| norm(&cross(&h.column(a).into(), &h.column(b).into()));
    [v / c(1, 2), v / c(2, 0), v / c(0, 1)]
}

/// The farthest apart two centres can be and still interact: the detection distance
/// `detection_factor · 2 r_max`, or the law's `max_dist` (in mean radii) past contact, whichever
/// is larger. A cell whose smallest [`perpendicular_widths`] is below twice this would let a
/// pair interact through two images (the engine assumes one).
pub fn interaction_reach(max_radius: f64, detection_factor: f64, max_dist: f64) -> f64 {
    2. * max_radius * detection_factor.max(1. + max_dist / 2.)
}

/// Reduced coordinates split into the integer period and the fraction in [0, 1).
fn reduce(hinv: &Mat3, x: &Vec3) -> ([i32; 3], Vec3) {
    let s = hinv * x;
    let p = [s.x.floor(), s.y.floor(), s.z.floor()];
    let mut w = Vec3::new(s.x - p[0], s.y - p[1], s.z - p[2]);
    for k in 0..3 {
        if w[k] >= 1.0 {
            w[k] = 0.0; // rounding of s − ⌊s⌋ for s just below an integer
        }
    }
    ([p[0] as i32, p[1] as i32, p[2] as i32], w)
}

fn add(a: [i32; 3], b: [i32; 3]) -> [i32; 3] {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}
fn sub(a: [i32; 3], b: [i32; 3]) -> [i32; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

/// All pairs closer than `factor·(rᵢ + rⱼ) + skin` through their nearest image. O(N²): the
/// reference for tests and tiny systems.
///
/// Where the cell is wide enough that at most one image of a partner can lie within range
/// (half the smallest perpendicular width beyond the largest range), only the image that wraps
/// the reduced separation into (−½, ½)³ is tried: any other image o has some
/// |Δsₖ + oₖ| ≥ ½, hence a distance of at least half the width wₖ (the distance across the
/// lattice planes k is wₖ |Δsₖ + oₖ|), out of range. The pairs and images found, and the
/// distances computed for them, are those of [`all_images_candidates`], bit for bit, at a
/// 27th of its cost.
pub fn brute_force_candidates(
    h: &Mat3,
    pos: &[Vec3],
    radius: &[f64],
    factor: f64,
    skin: f64,
) -> Vec<Candidate> {
    let rmax = radius.iter().cloned().fold(0.0, f64::max);
    let widest_range = 2. * rmax * factor + skin;
    let widths = perpendicular_widths(h);
    if 0.5 * widths.iter().cloned().fold(f64::INFINITY, f64::min) <= widest_range {
        return all_images_candidates(h, pos, radius, factor, skin);
    }
    each_pair_within_range(h, pos, radius, (factor, skin), |gap, range| {
        let o = [0, 1, 2].map(|k| -(gap[k].round() as i32));
        let ds = gap + Vec3::new(o[0] as f64, o[1] as f64, o[2] as f64);
        ((h * ds).norm() < range).then_some(o)
    })
}

/// All pairs closer than `factor·(rᵢ + rⱼ) + skin` through their nearest image, by checking every
/// pair against the 27 neighbouring images (cells so small that two images of a partner may be
/// within range, and the reference of [`brute_force_candidates`]'s single-image path).
pub fn all_images_candidates(
    h: &Mat3,
    pos: &[Vec3],
    radius: &[f64],
    factor: f64,
    skin: f64,
) -> Vec<Candidate> {
    each_pair_within_range(h, pos, radius, (factor, skin), |gap, range| {
        let mut best: Option<(f64, [i32; 3])> = None;
        for ox in -1..=1 {
            for oy in -1..=1 {
                for oz in -1..=1 {
                    let ds = gap + Vec3::new(ox as f64, oy as f64, oz as f64);
                    let d = (h * ds).norm();
                    if d < range && best.is_none_or(|(bd, _)| d < bd) {
                        best = Some((d, [ox, oy, oz]));
                    }
                }
            }
        }
        best.map(|(_, o)| o)
    })
}

/// Every pair `i < j` whose partner image `image(Δs, range)` finds within its range
/// `factor·(rᵢ + rⱼ) + skin` (Δs the reduced separation of the wrapped positions, the image as
/// the shift of Δs), as candidates in `(i, j)` order.
fn each_pair_within_range(
    h: &Mat3,
    pos: &[Vec3],
    radius: &[f64],
    (factor, skin): (f64, f64),
    image: impl Fn(Vec3, f64) -> Option<[i32; 3]>,
) -> Vec<Candidate> {
    let hinv = h.try_inverse().expect("cell has positive volume");
    let red: Vec<_> = pos.iter().map(|x| reduce(&hinv, x)).collect();
    let mut out = Vec::new();
    for i in 0..pos.len() {
        for j in i + 1..pos.len() {
            let range = factor * (radius[i] + radius[j]) + skin;
            if let Some(o) = image(red[j].1 - red[i].1, range) {
                out.push(Candidate {
                    i: i as u32,
                    j: j as u32,
                    cell_dist: add(o, sub(red[i].0, red[j].0)),
                });
            }
        }
    }
    out
}

/// The same set as [`brute_force_candidates`], in O(N) with cell lists; sorted by `(i, j)`.
pub fn cell_list_candidates(
    h: &Mat3,
    pos: &[Vec3],
    radius: &[f64],
    factor: f64,
    skin: f64,
) -> Vec<Candidate> {
    let n = pos.len();
    let rmax = radius.iter().cloned().fold(0.0, f64::max);
    let range = 2. * rmax * factor + skin;
    let widths = perpendicular_widths(h);
    let nb: [usize; 3] = [0, 1, 2].map(|k| ((widths[k] / range).floor() as usize).max(1));
    if nb.iter().any(|&b| b < 3) || n < 32 {
        return brute_force_candidates(h, pos, radius, factor, skin);
    }
    let hinv = h.try_inverse().expect("cell has positive volume");
    let red: Vec<_> = pos.iter().map(|x| reduce(&hinv, x)).collect();
    let bin_of = |w: &Vec3| -> [usize; 3] {
        [0, 1, 2].map(|k| ((w[k] * nb[k] as f64) as usize).min(nb[k] - 1))
    };
    let flat = |b: [usize; 3]| (b[0] * nb[1] + b[1]) * nb[2] + b[2];
    let nbins = nb[0] * nb[1] * nb[2];
    let bins: Vec<usize> = red.iter().map(|(_, w)| flat(bin_of(w))).collect();
    let (start, members) = bin_members(&bins, nbins);
    let per_body: Vec<Vec<Candidate>> = (0..n)
        .into_par_iter()
        .map(|i| {
            let (pi, wi) = red[i];
            let bi = bin_of(&wi);
            let mut found = Vec::new();
            for dx in -1i64..=1 {
                for dy in -1i64..=1 {
                    for dz in -1i64..=1 {
                        let mut o = [0i32; 3];
                        let mut b = [0usize; 3];
                        for (k, d) in [dx, dy, dz].into_iter().enumerate() {
                            let mut v = bi[k] as i64 + d;
                            if v < 0 {
                                v += nb[k] as i64;
                                o[k] = -1;
                            } else if v >= nb[k] as i64 {
                                v -= nb[k] as i64;
                                o[k] = 1;
                            }
                            b[k] = v as usize;
                        }
                        let f = flat(b);
                        for &j in &members[start[f]..start[f + 1]] {
                            let j = j as usize;
                            if j <= i {
                                continue;
                            }
                            let (pj, wj) = red[j];
                            let ds = wj - wi + Vec3::new(o[0] as f64, o[1] as f64, o[2] as f64);
                            let d = (h * ds).norm();
                            if d < factor * (radius[i] + radius[j]) + skin {
                                found.push(Candidate {
                                    i: i as u32,
                                    j: j as u32,
                                    cell_dist: add(o, sub(pi, pj)),
                                });
                            }
                        }
                    }
                }
            }
            found.sort_unstable();
            found
        })
        .collect();
    per_body.into_iter().flatten().collect()
}

/// All pairs `i < j` of an unbounded (aperiodic) domain closer than `factor·(rᵢ + rⱼ) + skin`,
/// `cell_dist` zero, in `(i, j)` order. O(N²): the reference of [`open_cell_list_candidates`].
pub fn open_brute_force_candidates(
    pos: &[Vec3],
    radius: &[f64],
    factor: f64,
    skin: f64,
) -> Vec<Candidate> {
    let mut out = Vec::new();
    for i in 0..pos.len() {
        for j in i + 1..pos.len() {
            if open_pair_within(pos, radius, factor, skin, i, j) {
                out.push(Candidate {
                    i: i as u32,
                    j: j as u32,
                    cell_dist: [0; 3],
                });
            }
        }
    }
    out
}

/// The one distance test of both aperiodic searches, so that they find the same set bit for bit.
#[inline]
fn open_pair_within(
    pos: &[Vec3],
    radius: &[f64],
    factor: f64,
    skin: f64,
    i: usize,
    j: usize,
) -> bool {
    (pos[j] - pos[i]).norm() < factor * (radius[i] + radius[j]) + skin
}

/// At most this many bins per sphere in [`open_cell_list_candidates`]: a scene whose spheres
/// are spread far apart gets wider bins rather than an almost empty grid.
const OPEN_BINS_PER_SPHERE: f64 = 4.0;

/// The same set as [`open_brute_force_candidates`], in O(N) with cell lists over the current
/// bounding box of the centres; sorted by `(i, j)`, the same for any number of threads.
///
/// The bins are cubes of side at least the largest range (times 1 + 10⁻⁶, so that the rounding
/// of a centre's bin index never puts two spheres within range two bins apart), widened where
/// the box would need more than four bins per sphere; a pair within range
/// then lies in the same or adjacent bins.
pub fn open_cell_list_candidates(
    pos: &[Vec3],
    radius: &[f64],
    factor: f64,
    skin: f64,
) -> Vec<Candidate> {
    let n = pos.len();
    if n < 32 {
        return open_brute_force_candidates(pos, radius, factor, skin);
    }
    let rmax = radius.iter().cloned().fold(0.0, f64::max);
    let range = 2. * rmax * factor + skin;
    let mut lo = pos[0];
    let mut hi = pos[0];
    for x in pos {
        lo = lo.inf(x);
        hi = hi.sup(x);
    }
    let extent = hi - lo;
    if !(extent.iter().all(|e| e.is_finite()) && range > 0.) {
        return open_brute_force_candidates(pos, radius, factor, skin);
    }
    let limit = OPEN_BINS_PER_SPHERE * n as f64;
    let mut side = range * (1. + 1e-6);
    let bins_along = |side: f64| extent.map(|e| (e / side).floor() + 1.);
    while bins_along(side).product() > limit {
        side *= 1.5;
    }
    let nb: [usize; 3] = {
        let b = bins_along(side);
        [b.x as usize, b.y as usize, b.z as usize]
    };
    let bin_of = |x: &Vec3| -> [usize; 3] {
        [0, 1, 2].map(|k| (((x[k] - lo[k]) / side) as usize).min(nb[k] - 1))
    };
    let flat = |b: [usize; 3]| (b[0] * nb[1] + b[1]) * nb[2] + b[2];
    let nbins = nb[0] * nb[1] * nb[2];
    let bins: Vec<usize> = pos.iter().map(|x| flat(bin_of(x))).collect();
    let (start, members) = bin_members(&bins, nbins);
    let per_body: Vec<Vec<Candidate>> = (0..n)
        .into_par_iter()
        .map(|i| {
            let bi = bin_of(&pos[i]);
            let mut found = Vec::new();
            let span = |k: usize| bi[k].saturating_sub(1)..=(bi[k] + 1).min(nb[k] - 1);
            for bx in span(0) {
                for by in span(1) {
                    for bz in span(2) {
                        let f = flat([bx, by, bz]);
                        for &j in &members[start[f]..start[f + 1]] {
                            let j = j as usize;
                            if j > i && open_pair_within(pos, radius, factor, skin, i, j) {
                                found.push(Candidate {
                                    i: i as u32,
                                    j: j as u32,
                                    cell_dist: [0; 3],
                                });
                            }
                        }
                    }
                }
            }
            found.sort_unstable();
            found
        })
        .collect();
    per_body.into_iter().flatten().collect()
}

/// How candidates are found.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NeighborMode {
    /// Cell lists with a Verlet skin, rebuilt when needed (the default).
    Verlet,
    /// The O(N²) search every step with no skin: the plain reference path for tests.
    BruteForceEveryStep,
}

/// A Verlet list of candidates with the state needed to decide when to rebuild it.
#[derive(Debug, Clone)]
pub struct NeighborList {
    /// How candidates are found.
    pub mode: NeighborMode,
    /// Candidate pairs, sorted by `(i, j)`.
    pub candidates: Vec<Candidate>,
    /// Verlet skin \[m\].
    pub skin: f64,
    /// The largest skin a build may use where the cell is wide enough \[m\] (at least `skin`;
    /// [`NeighborList::build`] says when it is used).
    pub max_skin: f64,
    /// Detection factor.
    pub factor: f64,
    /// Reduced coordinates at the last build (absolute positions without a cell).
    ref_red: Vec<Vec3>,
    ref_h: Mat3,
    range: f64,
    /// The skin of the current build \[m\].
    build_skin: f64,
    /// How many times the list was built.
    pub builds: u64,
}

impl NeighborList {
    /// An empty list with the given skin; built on the first [`NeighborList::update`].
    pub fn new(factor: f64, skin: f64) -> Self {
        Self {
            mode: NeighborMode::Verlet,
            candidates: Vec::new(),
            skin,
            max_skin: skin,
            factor,
            ref_red: Vec::new(),
            ref_h: Mat3::zeros(),
            range: 0.0,
            build_skin: skin,
            builds: 0,
        }
    }

    /// Rebuild now, in the periodic cell `h` or, with no cell, an unbounded domain.
    ///
    /// In a cell: with `skin`, or up to `max_skin` where the cell leaves room: as long as
    /// the detection range plus the skin stays within half the cell's smallest perpendicular
    /// width, a pair is within range through one image at most, now and (the cell deforming by
    /// less than skin/range before the next build) until then, so which pairs the list holds
    /// does not depend on when it was built. A smaller cell gets `skin`. Without a cell there
    /// are no images, and a build uses `max_skin` (at least `skin`) whatever the domain.
    pub fn build(&mut self, h: Option<&Mat3>, pos: &[Vec3], radius: &[f64]) {
        let detection = 2. * radius.iter().cloned().fold(0.0, f64::max) * self.factor;
        match h {
            Some(h) => {
                let room = 0.5
                    * perpendicular_widths(h)
                        .into_iter()
                        .fold(f64::INFINITY, f64::min);
                self.build_skin = (room - detection).clamp(self.skin, self.max_skin.max(self.skin));
                self.candidates =
                    cell_list_candidates(h, pos, radius, self.factor, self.build_skin);
                let hinv = h.try_inverse().expect("cell has positive volume");
                self.ref_red = pos.iter().map(|x| hinv * x).collect();
                self.ref_h = *h;
            }
            None => {
                self.build_skin = self.max_skin.max(self.skin);
                self.candidates =
                    open_cell_list_candidates(pos, radius, self.factor, self.build_skin);
                self.ref_red = pos.to_vec();
                self.ref_h = Mat3::identity();
            }
        }
        self.range = detection + self.build_skin;
        self.builds += 1;
    }

    /// Whether every pair now within `range − skin` is still certain to be listed.
    ///
    /// With ΔF = h·h_ref⁻¹ − I the cell's deformation since the build and Δs the bodies'
    /// displacements in reduced coordinates, a pair that was not listed (|b_ref| ≥ range) has
    /// now |b| ≥ (1 − ‖ΔF‖)(range − 2‖h_ref‖ max|Δs|) (Frobenius norms bound the spectral ones).
    /// Without a cell (`h` = `None`) the same bound with ΔF = 0 and Δs the displacements
    /// themselves: |b| ≥ range − 2 max|Δx|.
    fn still_valid(&self, h: Option<&Mat3>, pos: &[Vec3]) -> bool {
        let Some(h) = h else {
            let max_dx = self.max_shift(pos, |x| *x);
            return self.range - 2. * max_dx >= self.range - self.build_skin;
        };
        let hinv = h.try_inverse().expect("cell has positive volume");
        let max_ds = self.max_shift(pos, |x| hinv * x);
        let ref_hinv = self.ref_h.try_inverse().expect("cell has positive volume");
        let strain = (h * ref_hinv - Mat3::identity()).norm();
        let reach = (1. - strain) * (self.range - 2. * self.ref_h.norm() * max_ds);
        strain < 1. && reach >= self.range - self.build_skin
    }

    /// The largest |map(x) − ref| over the bodies since the last build.
    fn max_shift(&self, pos: &[Vec3], map: impl Fn(&Vec3) -> Vec3 + Sync) -> f64 {
        pos.par_iter()
            .zip(self.ref_red.par_iter())
            .with_min_len(crate::engine::par::MIN_BODIES_PER_TASK)
            .map(|(x, s0)| (map(x) - s0).norm())
            .reduce(|| 0.0, f64::max)
    }

    /// Rebuild if an unlisted pair could have come within range; returns whether it did. `h`
    /// is the periodic cell, `None` in an aperiodic scene.
    pub fn update(&mut self, h: Option<&Mat3>, pos: &[Vec3], radius: &[f64]) -> bool {
        if self.mode == NeighborMode::BruteForceEveryStep {
            self.candidates = match h {
                Some(h) => brute_force_candidates(h, pos, radius, self.factor, 0.0),
                None => open_brute_force_candidates(pos, radius, self.factor, 0.0),
            };
            self.builds += 1;
            return true;
        }
        if self.builds == 0 || self.ref_red.len() != pos.len() || !self.still_valid(h, pos) {
            self.build(h, pos, radius);
            true
        } else {
            false
        }
    }
}

/// A counting sort of bodies into `nbins` bins (`bins[i]` the bin of body i): the start of
/// each bin's members (`nbins + 1` offsets) and the members, bodies keeping increasing id
/// order within a bin.
fn bin_members(bins: &[usize], nbins: usize) -> (Vec<usize>, Vec<u32>) {
    let mut start = vec![0usize; nbins + 1];
    for &b in bins {
        start[b + 1] += 1;
    }
    for b in 0..nbins {
        start[b + 1] += start[b];
    }
    let mut fill = start.clone();
    let mut members = vec![0u32; bins.len()];
    for (i, &b) in bins.iter().enumerate() {
        members[fill[b]] = i as u32;
        fill[b] += 1;
    }
    (start, members)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn widths_of_a_sheared_cell() {
        let h = Mat3::new(10., 5., 0., 0., 10., 0., 0., 0., 10.);
        let w = perpendicular_widths(&h);
        assert!((w[1] - 10.).abs() < 1e-12, "y width unchanged by xy shear");
        assert!(
            (w[0] - 10. / (1.25f64).sqrt()).abs() < 1e-12,
            "x width shrinks"
        );
    }
}
