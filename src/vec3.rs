//! Small fixed-size linear algebra with YADE's rounding.
//!
//! Debian's YADE 2023.02a is built on Eigen, whose unrolled reductions over three terms sum as
//! `x0 + (x1 + x2)` (measured on the binary: `Vector3.dot`, `norm` and `Matrix3 * Vector3` all
//! agree with that order and not with `(x0 + x1) + x2`). Bit-level parity with YADE needs the
//! same order, so every reduction that feeds a force goes through these helpers rather than
//! through nalgebra's own operators. Component-wise operations (`+`, `-`, scalar `*`) round the
//! same in any library and use nalgebra directly.

pub use nalgebra::{Matrix3, Vector3};

/// 3-vector of f64.
pub type Vec3 = Vector3<f64>;
/// 3×3 matrix of f64.
pub type Mat3 = Matrix3<f64>;

/// Sum of three terms in Eigen's order: `x0 + (x1 + x2)`.
#[inline(always)]
pub fn sum3(x0: f64, x1: f64, x2: f64) -> f64 {
    x0 + (x1 + x2)
}

/// Dot product, `a·b`, summed as Eigen does.
#[inline(always)]
pub fn dot(a: &Vec3, b: &Vec3) -> f64 {
    sum3(a.x * b.x, a.y * b.y, a.z * b.z)
}

/// Squared Euclidean norm, summed as Eigen does.
#[inline(always)]
pub fn norm_squared(a: &Vec3) -> f64 {
    dot(a, a)
}

/// Euclidean norm.
#[inline(always)]
pub fn norm(a: &Vec3) -> f64 {
    norm_squared(a).sqrt()
}

/// Cross product `a × b` (the same formula as Eigen's and nalgebra's).
#[inline(always)]
pub fn cross(a: &Vec3, b: &Vec3) -> Vec3 {
    Vec3::new(
        a.y * b.z - a.z * b.y,
        a.z * b.x - a.x * b.z,
        a.x * b.y - a.y * b.x,
    )
}

/// Matrix–vector product `m v`, each row reduced as Eigen does.
#[inline(always)]
pub fn mat_vec(m: &Mat3, v: &Vec3) -> Vec3 {
    Vec3::new(
        sum3(m[(0, 0)] * v.x, m[(0, 1)] * v.y, m[(0, 2)] * v.z),
        sum3(m[(1, 0)] * v.x, m[(1, 1)] * v.y, m[(1, 2)] * v.z),
        sum3(m[(2, 0)] * v.x, m[(2, 1)] * v.y, m[(2, 2)] * v.z),
    )
}

/// Matrix–matrix product `a b`, each coefficient reduced as Eigen does.
#[inline(always)]
pub fn mat_mat(a: &Mat3, b: &Mat3) -> Mat3 {
    Mat3::from_fn(|i, j| {
        sum3(
            a[(i, 0)] * b[(0, j)],
            a[(i, 1)] * b[(1, j)],
            a[(i, 2)] * b[(2, j)],
        )
    })
}

/// Determinant by cofactors along the first column, in Eigen's order.
pub fn det(m: &Mat3) -> f64 {
    let helper =
        |a: usize, b: usize, c: usize| m[(0, a)] * (m[(1, b)] * m[(2, c)] - m[(1, c)] * m[(2, b)]);
    helper(0, 1, 2) - helper(1, 0, 2) + helper(2, 0, 1)
}

/// Integer cell-image vector as reals.
#[inline(always)]
pub fn int_to_real(v: &[i32; 3]) -> Vec3 {
    Vec3::new(v[0] as f64, v[1] as f64, v[2] as f64)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dot_is_right_nested() {
        // (1e16 + -1e16) + 1 = 1, but 1e16 + (-1e16 + 1) = 0 in f64.
        let a = Vec3::new(1e16, -1e16, 1.0);
        let b = Vec3::new(1.0, 1.0, 1.0);
        assert_eq!(dot(&a, &b), 0.0);
    }

    #[test]
    fn det_of_shear_matrix() {
        let m = Mat3::new(2.0, 0.5, 0.0, 0.0, 3.0, 0.0, 0.0, 0.0, 4.0);
        assert_eq!(det(&m), 24.0);
    }

    #[test]
    fn mat_vec_matches_nalgebra_for_exact_values() {
        let m = Mat3::new(1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0);
        let v = Vec3::new(1.0, -1.0, 2.0);
        assert_eq!(mat_vec(&m, &v), m * v);
        assert_eq!(mat_mat(&m, &m), m * m);
    }
}
