//! Physical invariants of the pair law, over random motions (proptest):
//!
//! * angular momentum: the torques are those of the tangential force at the contact point plus
//!   equal and opposite lubrication torques, so `(x₁ − x₂′) × F₁ + T₁ + T₂ = 0`;
//! * invariance under a rigid translation and a rigid rotation of the whole pair and its motion;
//! * swapping the two spheres swaps the torques and reverses the force on body 1;
//! * the gap stays positive while the asperities are not crushed (un > −εa).

use proptest::prelude::*;
use rheodem::config::pair_case::{MotionSegment, PairCase, SphereSpec};
use rheodem::drive::pair::{run_pair, PairRow};
use rheodem::law::{FluidParams, LubricationLaw, Material, Resolution};
use rheodem::vec3::{cross, Mat3, Vec3};

const FORCE: usize = 0; // index of normal_force in PairRow::vectors
const SHEAR: usize = 3;
const T1: usize = 6;
const T2: usize = 7;

#[derive(Debug, Clone)]
struct Motion {
    r2: f64,
    gap: f64,
    direction: Vec3,
    approach: f64,
    slide: Vec3,
    w1: Vec3,
    w2: Vec3,
    resolution: Resolution,
    friction: f64,
}

fn vec3(r: f64) -> impl Strategy<Value = Vec3> {
    (-r..r, -r..r, -r..r).prop_map(|(x, y, z)| Vec3::new(x, y, z))
}

fn motion() -> impl Strategy<Value = Motion> {
    (
        0.5..1.5f64,
        0.002..0.02f64,
        vec3(1.0).prop_filter("not degenerate", |v| v.norm() > 0.2),
        0.0..1.0f64,
        vec3(2e-2),
        vec3(0.5),
        vec3(0.5),
        prop_oneof![
            Just(Resolution::Exact),
            Just(Resolution::NewtonRaphson),
            Just(Resolution::Dichotomy),
            Just(Resolution::ExactAdim)
        ],
        0.0..0.6f64,
    )
        .prop_map(
            |(r2, gap, d, approach, slide, w1, w2, resolution, friction)| Motion {
                r2,
                gap,
                direction: d.normalize(),
                approach,
                slide,
                w1,
                w2,
                resolution,
                friction,
            },
        )
}

/// A case from a motion, transformed by `rot` and `shift`; `swap` exchanges the spheres.
fn build(m: &Motion, rot: &Mat3, shift: Vec3, swap: bool) -> PairCase {
    let dt = 1e-3;
    let steps = 400;
    let r1 = 1.0;
    let mat = |f: f64| Material {
        young: 1e6,
        poisson: 0.3,
        density: 1000.0,
        friction_angle: f,
    };
    let x1 = Vec3::zeros();
    let x2 = m.direction * (r1 + m.r2 + m.gap);
    // Approach speed that consumes at most `approach` of the initial gap plus a bit of the
    // asperity layer, never crushing it.
    let v_n = -m.direction * (m.approach * (m.gap + 5e-4) / (steps as f64 * dt));
    let v2 = v_n + (m.slide - m.direction * m.slide.dot(&m.direction));
    let t = |v: Vec3| rot * v;
    let mut s = [
        SphereSpec {
            radius: r1,
            material: mat(m.friction),
            position: t(x1) + shift,
        },
        SphereSpec {
            radius: m.r2,
            material: mat(m.friction * 0.8),
            position: t(x2) + shift,
        },
    ];
    let mut vel = [Vec3::zeros(), t(v2)];
    let mut ang = [t(m.w1), t(m.w2)];
    if swap {
        s.swap(0, 1);
        vel.swap(0, 1);
        ang.swap(0, 1);
    }
    PairCase {
        dt,
        steps,
        detection_factor: 2.0,
        fluid: FluidParams {
            eta: 1.0,
            eps: 1e-3,
            keps: 10.0,
        },
        // Iterative resolutions converged to rounding, so that the invariants test the law and
        // not where the iteration happens to stop (at the default 1e-8 the normal force is only
        // defined to about kn a tol / theta ~ 1e-2 N, comparable to a slow-approach force).
        law: LubricationLaw {
            resolution: m.resolution,
            solution_tol: 1e-13,
            max_iter: 200,
            ..LubricationLaw::default()
        },
        spheres: s,
        motion: vec![MotionSegment {
            steps,
            velocity: vel,
            angular_velocity: ang,
        }],
        cell: None,
    }
}

fn rows(c: &PairCase) -> Vec<PairRow> {
    run_pair(c).expect("runs").rows
}

/// Largest |map(a) − b| over all rows of vector `k`, relative to the largest magnitude of any
/// finite force or torque of run `a` (a vector that should vanish is judged against the pair's
/// forces, not against its own rounding noise). A component that is NaN on one side only is an
/// infinite difference; NaN on both sides at the same place is none.
fn rel_diff(a: &[PairRow], b: &[PairRow], k: usize, map: impl Fn(&Vec3) -> Vec3) -> f64 {
    assert_eq!(a.len(), b.len(), "runs of different lengths");
    let scale = a
        .iter()
        .flat_map(|r| r.vectors.iter().map(|v| v.norm()))
        .filter(|x| x.is_finite())
        .fold(1e-300, f64::max);
    let mut worst = 0.0f64;
    for (ra, rb) in a.iter().zip(b) {
        let (x, y) = (map(&ra.vectors[k]), rb.vectors[k]);
        for c in 0..3 {
            let d = match (x[c].is_nan(), y[c].is_nan()) {
                (true, true) => 0.0,
                (false, false) => (x[c] - y[c]).abs(),
                _ => f64::INFINITY,
            };
            worst = worst.max(d);
        }
    }
    worst / scale
}

/// Whether two gaps agree within `tol` of the first (both NaN at the same row counts as equal).
fn same_gap(u1: f64, u2: f64, tol: f64) -> bool {
    (u1.is_nan() && u2.is_nan()) || (u1 - u2).abs() <= tol * u1.abs()
}

/// How closely a rigid motion of the pair reproduces the forces: rounding, amplified by the
/// conditioning of the gap equation (resolutions 1 and 2 solve in δ = ln(u/a), whose residual is
/// flat to a few ulps over a wider range of δ).
fn tolerance(m: &Motion) -> f64 {
    if m.resolution.uses_log_gap() {
        1e-5
    } else {
        1e-6
    }
}

fn rotation(axis: Vec3, angle: f64) -> Mat3 {
    *nalgebra::Rotation3::from_axis_angle(&nalgebra::Unit::new_normalize(axis), angle).matrix()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, rng_seed: proptest::test_runner::RngSeed::Fixed(20261212), failure_persistence: None, .. ProptestConfig::default() })]

    #[test]
    fn angular_momentum_is_balanced(m in motion()) {
        let c = build(&m, &Mat3::identity(), Vec3::zeros(), false);
        let v2 = c.motion[0].velocity[1];
        let mut x2 = c.spheres[1].position;
        for (k, r) in rows(&c).iter().enumerate() {
            if k > 0 { x2 += v2 * c.dt; }
            if r.u.is_nan() { continue; }
            let f1 = r.vectors[FORCE] + r.vectors[SHEAR];
            let residual = cross(&(c.spheres[0].position - x2), &f1) + r.vectors[T1] + r.vectors[T2];
            let scale = r.vectors[SHEAR].norm() * 2.0 + r.vectors[T1].norm() + 1e-300;
            prop_assert!(residual.norm() <= 1e-9 * scale, "step {k}: residual {residual:?}, scale {scale}");
        }
    }

    #[test]
    fn invariant_under_translation(m in motion(), shift in vec3(50.0)) {
        let a = rows(&build(&m, &Mat3::identity(), Vec3::zeros(), false));
        let b = rows(&build(&m, &Mat3::identity(), shift, false));
        for k in 0..8 {
            prop_assert!(rel_diff(&a, &b, k, |v| *v) < tolerance(&m), "vector {k}");
        }
        for (ra, rb) in a.iter().zip(&b) {
            prop_assert!(same_gap(ra.u, rb.u, tolerance(&m)), "u {} vs {}", ra.u, rb.u);
        }
    }

    #[test]
    fn invariant_under_rotation(m in motion(), axis in vec3(1.0).prop_filter("axis", |v| v.norm() > 0.1), angle in 0.0..std::f64::consts::TAU) {
        let rot = rotation(axis, angle);
        let a = rows(&build(&m, &Mat3::identity(), Vec3::zeros(), false));
        let b = rows(&build(&m, &rot, Vec3::zeros(), false));
        for k in 0..8 {
            prop_assert!(rel_diff(&a, &b, k, |v| rot * v) < tolerance(&m), "vector {k}");
        }
    }

    #[test]
    fn swapping_the_spheres_mirrors_the_forces(m in motion()) {
        let a = rows(&build(&m, &Mat3::identity(), Vec3::zeros(), false));
        let b = rows(&build(&m, &Mat3::identity(), Vec3::zeros(), true));
        for k in 0..6 {
            prop_assert!(rel_diff(&a, &b, k, |v| -v) < tolerance(&m), "vector {k}");
        }
        let swapped_t2: Vec<PairRow> = b.iter().map(|r| { let mut r = *r; r.vectors[T1] = r.vectors[T2]; r }).collect();
        prop_assert!(rel_diff(&a, &swapped_t2, T1, |v| *v) < tolerance(&m), "torque1 = swapped torque2");
    }

    #[test]
    fn gap_stays_positive(m in motion()) {
        for r in rows(&build(&m, &Mat3::identity(), Vec3::zeros(), false)) {
            prop_assert!(r.u.is_nan() || r.u > 0.0, "u = {} at step {}", r.u, r.step);
        }
    }
}

/// The comparisons above cannot pass a NaN: a NaN force on one side only is an infinite
/// difference, on both sides at the same place none.
#[test]
fn a_nan_on_one_side_fails_the_comparison() {
    let m = Motion {
        r2: 1.0,
        gap: 0.01,
        direction: Vec3::new(1.0, 0.0, 0.0),
        approach: 0.5,
        slide: Vec3::new(0.0, 1e-2, 0.0),
        w1: Vec3::new(0.0, 0.0, 0.3),
        w2: Vec3::new(0.1, 0.0, 0.0),
        resolution: Resolution::Exact,
        friction: 0.3,
    };
    let a = rows(&build(&m, &Mat3::identity(), Vec3::zeros(), false));
    let mut b = a.clone();
    assert_eq!(rel_diff(&a, &b, FORCE, |v| *v), 0.0);
    b[3].vectors[FORCE][1] = f64::NAN;
    assert!(rel_diff(&a, &b, FORCE, |v| *v).is_infinite());
    let mut a2 = a.clone();
    a2[3].vectors[FORCE][1] = f64::NAN;
    assert_eq!(rel_diff(&a2, &b, FORCE, |v| *v), 0.0);
    assert!(!same_gap(1.0, f64::NAN, 1.0));
    assert!(same_gap(f64::NAN, f64::NAN, 0.0));
}
