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

/// The cube root of the C library (`cbrt` of glibc's libm), the one Python's `math.cbrt` and
/// YADE's C++ call. Rust's `f64::cbrt` is not it: the standard library links its own port of
/// musl's `cbrt` (compiler-builtins), which rounds differently (x = 0.1/0.1009: one ulp below
/// glibc's), and a plain `extern "C"` declaration binds to that same port. So glibc's is looked
/// up at run time in `libm.so.6`; where there is none (another C library), `f64::cbrt`.
pub fn libm_cbrt(x: f64) -> f64 {
    use std::sync::OnceLock;
    type Cbrt = unsafe extern "C" fn(f64) -> f64;
    static CBRT: OnceLock<Option<Cbrt>> = OnceLock::new();
    let f = CBRT.get_or_init(|| {
        // SAFETY: dlopen and dlsym with NUL-terminated names; the handle is kept open for the
        // life of the process, and `cbrt` has the C signature double(double).
        unsafe {
            let lib = libc::dlopen(c"libm.so.6".as_ptr(), libc::RTLD_NOW | libc::RTLD_LOCAL);
            if lib.is_null() {
                return None;
            }
            let sym = libc::dlsym(lib, c"cbrt".as_ptr());
            (!sym.is_null()).then(|| std::mem::transmute::<*mut libc::c_void, Cbrt>(sym))
        }
    });
    match f {
        // SAFETY: glibc's cbrt is a pure function of a double.
        Some(f) => unsafe { f(x) },
        None => x.cbrt(),
    }
}

#[cfg(test)]
mod libm_tests {
    /// glibc's cube root, not Rust's: they differ on this input (measured), and glibc's is the
    /// value Python's `math.cbrt` gives (0.9970178749376876).
    #[test]
    fn cbrt_is_the_c_librarys() {
        let x = 0.1 / 0.1009;
        assert_eq!(super::libm_cbrt(x), 0.9970178749376876);
        assert_ne!(
            x.cbrt(),
            0.9970178749376876,
            "Rust's own cube root rounds otherwise"
        );
    }
}
