//! The periodic cell under a homogeneous velocity gradient: YADE's `Cell` (`core/Cell.hpp`,
//! `core/Cell.cpp`).
//!
//! The columns of `h` (YADE `hSize`) are the three cell vectors. Each step, before any force is
//! computed, the cell advances by the velocity gradient L (`velGrad`):
//! `h ← h + dt L h` and `trsf ← trsf + dt L trsf` (`Cell::integrateAndUpdate`). A pair that
//! crosses the boundary refers to the image of body 2 shifted by `h·cellDist`, which moves with
//! velocity `L·h·cellDist`.
//!
//! A velocity gradient set by the user becomes effective only when the NewtonIntegrator runs
//! (YADE keeps it in `nextVelGrad` until then), so a gradient given at the start is not yet seen
//! by step 0's cell update nor by its forces. [`PeriodicCell::commit_vel_grad`] is that moment.

use crate::vec3::{det, int_to_real, mat_mat, mat_vec, Mat3, Vec3};

/// A periodic, deforming parallelepiped cell.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PeriodicCell {
    /// Cell vectors as columns \[m\] (YADE `hSize`).
    pub h: Mat3,
    /// `h` before the last update (YADE `prevHSize`).
    pub prev_h: Mat3,
    /// Velocity gradient L [1/s] in effect (YADE `velGrad`).
    pub vel_grad: Mat3,
    /// A velocity gradient waiting to take effect (YADE `nextVelGrad` with `velGradChanged`).
    pub next_vel_grad: Option<Mat3>,
    /// Total transformation since the reference state (YADE `trsf`).
    pub trsf: Mat3,
    /// `L · prev_h`, cached by the last update (YADE `_vGradTimesPrevH`).
    vel_grad_times_prev_h: Mat3,
    /// `L · h`, cached by the last update (what Law2 recomputes for every pair).
    vel_grad_times_h: Mat3,
}

impl PeriodicCell {
    /// A cell with vectors `h` (columns), at rest, with `vel_grad` pending as if a script had
    /// just set it.
    pub fn new(h: Mat3, vel_grad: Mat3) -> Self {
        Self {
            h,
            prev_h: h,
            vel_grad: Mat3::zeros(),
            next_vel_grad: Some(vel_grad),
            trsf: Mat3::identity(),
            vel_grad_times_prev_h: Mat3::zeros(),
            vel_grad_times_h: Mat3::zeros(),
        }
    }

    /// Advance the cell over one step (`Cell::integrateAndUpdate`).
    pub fn integrate_and_update(&mut self, dt: f64) {
        let trsf_inc = self.vel_grad * dt;
        self.trsf += mat_mat(&trsf_inc, &self.trsf);
        self.prev_h = self.h;
        self.vel_grad_times_prev_h = mat_mat(&self.vel_grad, &self.prev_h);
        self.h += mat_mat(&trsf_inc, &self.h);
        self.vel_grad_times_h = mat_mat(&self.vel_grad, &self.h);
    }

    /// Make a pending velocity gradient effective (done by YADE's NewtonIntegrator, after the
    /// forces of the step). Returns the change of L, which the integrator applies to velocities.
    pub fn commit_vel_grad(&mut self) -> Mat3 {
        match self.next_vel_grad.take() {
            Some(l) => {
                let change = l - self.vel_grad;
                self.vel_grad = l;
                change
            }
            None => Mat3::zeros(),
        }
    }

    /// Shift of the image `cell_dist` of a body: `h · cellDist` (`Cell::intrShiftPos`).
    pub fn shift_pos(&self, cell_dist: &[i32; 3]) -> Vec3 {
        if *cell_dist == [0; 3] {
            return Vec3::zeros();
        }
        mat_vec(&self.h, &int_to_real(cell_dist))
    }

    /// The image `cell_dist` at once: its shift ([`PeriodicCell::shift_pos`]) and its two
    /// velocities ([`PeriodicCell::shift_vel`], [`PeriodicCell::shift_vel_current`]), the
    /// same numbers, with one test for the common case of no image.
    #[inline(always)]
    pub fn image(&self, cell_dist: &[i32; 3]) -> (Vec3, Vec3, Vec3) {
        if *cell_dist == [0; 3] {
            return (Vec3::zeros(), Vec3::zeros(), Vec3::zeros());
        }
        let c = int_to_real(cell_dist);
        (
            mat_vec(&self.h, &c),
            mat_vec(&self.vel_grad_times_prev_h, &c),
            mat_vec(&self.vel_grad_times_h, &c),
        )
    }

    /// Velocity of that image as the contact geometry uses it: `L · prev_h · cellDist`
    /// (`Cell::intrShiftVel`).
    pub fn shift_vel(&self, cell_dist: &[i32; 3]) -> Vec3 {
        if *cell_dist == [0; 3] {
            return Vec3::zeros();
        }
        mat_vec(&self.vel_grad_times_prev_h, &int_to_real(cell_dist))
    }

    /// Velocity of that image as the lubrication law computes it: `(L · h) · cellDist`
    /// (`Law2_ScGeom_ImplicitLubricationPhys::go`, which uses the current `h`).
    pub fn shift_vel_current(&self, cell_dist: &[i32; 3]) -> Vec3 {
        if *cell_dist == [0; 3] {
            return Vec3::zeros();
        }
        mat_vec(&self.vel_grad_times_h, &int_to_real(cell_dist))
    }

    /// Flip the cell to its most compact equivalent shape (`Cell::flipCell`): each cell vector
    /// gets integer multiples of the other two subtracted so that its coordinates along them lie
    /// in [−½, ½]. Returns the integer flip matrix F (h ← h F) when the shape changed; the
    /// images of interactions then become `F⁻¹ · cellDist` ([`inverse_flip`]).
    pub fn flip(&mut self) -> Option<[[i32; 3]; 3]> {
        let mut h_temp = self.h;
        let mut flip = [[1i32, 0, 0], [0, 1, 0], [0, 0, 1]];
        for i in 0..3 {
            let (j, k) = ((i + 1) % 3, (i + 2) % 3);
            let normal = crate::vec3::cross(&h_temp.column(j).into(), &h_temp.column(k).into());
            let mut base = h_temp;
            base.set_column(i, &normal);
            let coords = base.try_inverse().expect("cell is degenerate") * h_temp.column(i);
            let mut step = [[0i32; 3]; 3];
            step[j][i] = -((coords[j] + 0.5).floor() as i32);
            step[k][i] = -((coords[k] + 0.5).floor() as i32);
            let step_real = Mat3::from_fn(|r, c| step[r][c] as f64);
            h_temp += mat_mat(&h_temp, &step_real);
            let mut next = flip;
            for (r, row) in next.iter_mut().enumerate() {
                for (c, v) in row.iter_mut().enumerate() {
                    *v += (0..3).map(|m| flip[r][m] * step[m][c]).sum::<i32>();
                }
            }
            flip = next;
        }
        if flip == [[1, 0, 0], [0, 1, 0], [0, 0, 1]] {
            return None;
        }
        self.h = h_temp;
        // YADE's postLoad: integrateAndUpdate(0), which also resets prevHSize.
        self.integrate_and_update(0.0);
        Some(flip)
    }

    /// Cell volume det(h) \[m³\] (`Cell::getVolume`).
    pub fn volume(&self) -> f64 {
        det(&self.h)
    }

    /// The image of `pos2` nearest to `pos1`, as integer cell coordinates: the `cellDist` that
    /// the collider gives a pair whose partners are closer than half a cell.
    pub fn nearest_image(&self, pos1: &Vec3, pos2: &Vec3) -> [i32; 3] {
        let inv = self
            .h
            .try_inverse()
            .expect("cell is degenerate (zero volume)");
        let frac = inv * (*pos1 - *pos2);
        [
            frac.x.round() as i32,
            frac.y.round() as i32,
            frac.z.round() as i32,
        ]
    }
}

/// The inverse of a unimodular flip matrix (its adjugate), as YADE applies it to `cellDist`.
pub fn inverse_flip(f: &[[i32; 3]; 3]) -> [[i32; 3]; 3] {
    let m = |r: usize, c: usize| f[r][c];
    [
        [
            m(1, 1) * m(2, 2) - m(2, 1) * m(1, 2),
            m(2, 1) * m(0, 2) - m(2, 2) * m(0, 1),
            m(0, 1) * m(1, 2) - m(0, 2) * m(1, 1),
        ],
        [
            m(1, 2) * m(2, 0) - m(1, 0) * m(2, 2),
            m(0, 0) * m(2, 2) - m(0, 2) * m(2, 0),
            m(0, 2) * m(1, 0) - m(1, 2) * m(0, 0),
        ],
        [
            m(1, 0) * m(2, 1) - m(2, 0) * m(1, 1),
            m(2, 0) * m(0, 1) - m(2, 1) * m(0, 0),
            m(0, 0) * m(1, 1) - m(1, 0) * m(0, 1),
        ],
    ]
}

/// `m · v` for integer matrices and vectors.
pub fn int_mat_vec(m: &[[i32; 3]; 3], v: &[i32; 3]) -> [i32; 3] {
    [0, 1, 2].map(|r| (0..3).map(|c| m[r][c] * v[c]).sum())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn flip_of_a_cell_sheared_past_half() {
        let mut c = PeriodicCell::new(
            Mat3::new(10., 6., 0., 0., 10., 0., 0., 0., 10.),
            Mat3::zeros(),
        );
        let f = c.flip().expect("h_xy / h_yy = 0.6 flips");
        assert!((c.h[(0, 1)] + 4.0).abs() < 1e-12);
        assert_eq!(f[0][1], -1);
        let inv = inverse_flip(&f);
        assert_eq!(int_mat_vec(&inv, &int_mat_vec(&f, &[1, 2, 3])), [1, 2, 3]);
        assert!(c.flip().is_none(), "already compact");
    }

    #[test]
    fn vel_grad_takes_effect_after_commit() {
        let l = Mat3::new(0., 1., 0., 0., 0., 0., 0., 0., 0.);
        let mut c = PeriodicCell::new(Mat3::identity() * 10., l);
        c.integrate_and_update(0.1);
        assert_eq!(c.h, Mat3::identity() * 10.);
        assert_eq!(c.commit_vel_grad(), l);
        c.integrate_and_update(0.1);
        assert!((c.h[(0, 1)] - 1.0).abs() < 1e-15);
        assert_eq!(c.volume(), 1000.0);
    }

    #[test]
    fn nearest_image_across_boundary() {
        let c = PeriodicCell::new(Mat3::identity() * 10., Mat3::zeros());
        let img = c.nearest_image(&Vec3::new(0.5, 5., 5.), &Vec3::new(9.4, 5., 5.));
        assert_eq!(img, [-1, 0, 0]);
        let p2 = Vec3::new(9.4, 5., 5.) + c.shift_pos(&img);
        assert!((p2.x + 0.6).abs() < 1e-12);
    }
}
