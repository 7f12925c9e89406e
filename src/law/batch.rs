//! The law's part of the pair step of resolution 0 over a batch of pairs at once: the same
//! floating-point operations as the scene-minimal kernels (and so as the full kernel,
//! [`LubricationLaw::apply`]), reorganised as a few loops over [`BATCH`] pairs so that
//! independent pairs overlap. The engine loads the lanes, computes their geometry and writes the
//! results back ([`crate::engine::batch`]); here are the normal θ-step, the logarithms, the
//! tangential force and the torques, every formula from [`super::formulas`].
//!
//! One pair's step is a long chain of dependent operations (√ for the distance, divisions for
//! the normal, the quadratic of the gap with another √, two logarithms, the Maxwell division):
//! done pair after pair, the processor waits on each link. Done stage by stage for a batch —
//! geometry (`Ig2_Sphere_Sphere_ScGeom::go`, `ScGeom::precompute`), the normal θ-step
//! (`Law2_ScGeom_ImplicitLubricationPhys::trapz_integrate_u` on its common path), the logarithms,
//! then the tangential force and the torques (`computeShearForceAndTorques`), all in YADE's
//! `pkg/dem/Lubrication.cpp` — every stage is a loop of independent iterations over
//! struct-of-arrays lanes, which the compiler turns into vector instructions and the processor
//! runs in parallel. No operation is added, removed or reordered within a pair: the results are
//! the kernels' bits (`tests/kernels.rs` checks it).
//!
//! **The common path only.** A pair takes the batch when it was already integrated at the last
//! step (not new) and this step is the plain one: the interaction does not end, the quadratic
//! has a positive first root that is the one kept, and the contact status does not change over
//! the step. Everything else — a new pair, the end beyond `max_dist`, sub-stepping, the
//! backward-Euler fallback, the second root, a null root, a contact switch — is left untouched
//! and flagged, and the caller runs the scalar kernel on it from the same state. The batch is
//! for scenes with a fluid (η > 0) and resolution 0, the paper's case; other scenes use the
//! scalar kernels throughout.

use super::{formulas, libm_log, LubricationLaw};
use crate::vec3::Vec3;

/// Pairs per batch: enough independent work to fill the vector units and the out-of-order
/// window, small enough for the lanes (about 20 KB) to stay in the L1 cache.
pub const BATCH: usize = 32;

/// One scalar per lane.
pub(crate) type S = [f64; BATCH];
/// One vector per lane, component-major (x of every lane, then y, then z).
pub(crate) type V = [S; 3];

/// The vector of lane `l`.
#[inline(always)]
pub(crate) fn get(v: &V, l: usize) -> Vec3 {
    Vec3::new(v[0][l], v[1][l], v[2][l])
}

/// Set the vector of lane `l`.
#[inline(always)]
pub(crate) fn put(v: &mut V, l: usize, x: Vec3) {
    v[0][l] = x.x;
    v[1][l] = x.y;
    v[2][l] = x.z;
}

/// The working storage of one batch, reused from batch to batch.
#[derive(Clone)]
pub struct Lanes {
    // --- inputs, gathered from the bodies and the interaction records
    pub(crate) pos1: V,
    /// Position of the image of body 2, x₂ + hSize·cellDist.
    pub(crate) pos2: V,
    pub(crate) vel1: V,
    pub(crate) vel2: V,
    pub(crate) ang_vel1: V,
    pub(crate) ang_vel2: V,
    /// Image velocity for the shear increment (`Cell::intrShiftVel`).
    pub(crate) shift_vel: V,
    /// Image velocity for u̇n (Law2's, with the current hSize).
    pub(crate) shift_vel_current: V,
    pub(crate) prev_normal: V,
    pub(crate) prev_shear_force: V,
    pub(crate) radius1: S,
    pub(crate) radius2: S,
    pub(crate) u: S,
    pub(crate) prev_dot_u: S,
    pub(crate) kn: S,
    pub(crate) ks: S,
    pub(crate) keps: S,
    pub(crate) nun: S,
    pub(crate) eta: S,
    pub(crate) eps: S,
    pub(crate) mum: S,
    pub(crate) ln_a: S,
    pub(crate) cn: S,
    // --- geometry
    pub(crate) normal: V,
    pub(crate) penetration_depth: S,
    pub(crate) shear_inc: V,
    pub(crate) orthonormal_axis: V,
    pub(crate) twist_axis: V,
    pub(crate) undot: S,
    /// ω₂ − ω₁.
    pub(crate) relative_spin: V,
    /// The pair can take the common path as far as the gather can tell (alive, integrated).
    pub(crate) on_path: [bool; BATCH],
    // --- normal direction
    /// The pair is on the common path (see the module's documentation).
    pub(crate) fast: [bool; BATCH],
    /// The lane must be redone with every case of the normal step.
    pub(crate) redo: [bool; BATCH],
    /// u at the end of the step.
    pub(crate) new_u: S,
    /// The θ-method's memory of u̇ at the end of the step.
    pub(crate) new_prev_dot_u: S,
    pub(crate) contact: [bool; BATCH],
    /// k (un − u).
    pub(crate) force: S,
    // --- logarithms
    pub(crate) ln_u: S,
    pub(crate) ln_2a_u: S,
    // --- tangential force and torques
    pub(crate) shear_force: V,
    pub(crate) shear_contact_force: V,
    pub(crate) shear_lubrication_force: V,
    pub(crate) nut: S,
    pub(crate) slip: [bool; BATCH],
    pub(crate) torque1: V,
    pub(crate) torque2: V,
}

impl Default for Lanes {
    fn default() -> Self {
        let s = [0.0; BATCH];
        let v = [s; 3];
        Lanes {
            pos1: v,
            pos2: v,
            vel1: v,
            vel2: v,
            ang_vel1: v,
            ang_vel2: v,
            shift_vel: v,
            shift_vel_current: v,
            prev_normal: v,
            prev_shear_force: v,
            radius1: s,
            radius2: s,
            u: s,
            prev_dot_u: s,
            kn: s,
            ks: s,
            keps: s,
            nun: s,
            eta: s,
            eps: s,
            mum: s,
            ln_a: s,
            cn: s,
            normal: v,
            penetration_depth: s,
            shear_inc: v,
            orthonormal_axis: v,
            twist_axis: v,
            undot: s,
            relative_spin: v,
            on_path: [false; BATCH],
            fast: [false; BATCH],
            redo: [false; BATCH],
            new_u: s,
            new_prev_dot_u: s,
            contact: [false; BATCH],
            force: s,
            ln_u: s,
            ln_2a_u: s,
            shear_force: v,
            shear_contact_force: v,
            shear_lubrication_force: v,
            nut: s,
            slip: [false; BATCH],
            torque1: v,
            torque2: v,
        }
    }
}

/// The θ-step of the gap on its common path (`normalForce_trapezoidal` with
/// `trapz_integrate_u` at depth 0, [`super::normal`]); a lane that leaves
/// it is marked off the path and its results are not used. On the path u = the first root > 0
/// (not NaN), so that the shear stage never meets the scalar kernel's u ≤ 0 early return.
#[inline(always)]
pub(crate) fn normal_theta_step(l: &mut Lanes, law: &LubricationLaw, dt: f64) {
    let (theta, max_dist) = (law.theta, law.max_dist);
    // Every lane as if out of asperity contact with the quadratic formula (straight-line code
    // that vectorises), then the lanes for which that was wrong again with every case.
    let mut any_general = false;
    for k in 0..BATCH {
        let redo = normal_lane::<false>(l, k, theta, max_dist, dt) & l.on_path[k];
        l.redo[k] = redo;
        any_general |= redo;
    }
    if any_general {
        for k in 0..BATCH {
            if l.redo[k] {
                normal_lane::<true>(l, k, theta, max_dist, dt);
            }
        }
    }
}

/// One lane of [`normal_theta_step`]. `GENERAL = false` assumes the pair out of asperity
/// contact at the start of the step and Δ not dominated by c, and returns whether either
/// assumption failed (the lane must then be redone with `GENERAL = true`, which handles both
/// cases as the scalar port does, and returns false). Reads only the gathered inputs, so that a
/// redone lane starts from them again.
#[inline(always)]
fn normal_lane<const GENERAL: bool>(
    l: &mut Lanes,
    k: usize,
    theta: f64,
    max_dist: f64,
    dt: f64,
) -> bool {
    let (r1, r2) = (l.radius1[k], l.radius2[k]);
    let a = (r1 + r2) / 2.;
    let pd = l.penetration_depth[k];
    let gap = -pd;
    let u_prev = l.u[k];
    // The interaction ends: left to the scalar kernel.
    let ends = (gap > max_dist * a) & (u_prev > -0.99 * pd);
    let un = -pd;
    let (nu, k_n, keps) = (l.nun[k] * 3. / 2., l.kn[k], l.keps[k]);
    let eps = 2. * l.eps[k] * a;
    let with_contact = u_prev < 2. * l.eps[k] * a;
    let (keff, un_eff) = formulas::effective_spring(k_n, keps, eps, un, GENERAL && with_contact);
    let w = nu / (dt * keff);
    let (b, cc) = formulas::theta_quadratic(w, theta, keff, un_eff, l.prev_dot_u[k], u_prev);
    let delta = b * b - 4. * cc;
    // The first-order roots where |c| ≪ Δ, else the quadratic formula (the scalar port's
    // choice).
    let first_order = formulas::first_order_regime(cc, delta);
    let rr = if GENERAL && first_order {
        formulas::first_order_roots(b, cc)
    } else {
        formulas::quadratic_roots(b, delta)
    };
    let rr0 = rr[0];
    let first_root_kept = formulas::first_root_kept(rr, u_prev);
    let u = rr0;
    let has_contact = u < eps;
    l.fast[k] = l.on_path[k]
        & !ends
        & (delta >= 0.)
        & (rr0 > 0.)
        & first_root_kept
        & (has_contact == with_contact);
    l.new_prev_dot_u[k] = formulas::dot_u_memory(keff, u, un_eff);
    l.new_u[k] = u;
    l.force[k] = formulas::spring_force(k_n, un, u);
    l.contact[k] = u < 2. * l.eps[k] * a;
    !GENERAL & (with_contact | first_order)
}

/// ln u, and ln(2a + u) for ν_t.
#[inline(always)]
pub(crate) fn logarithms<const T: bool, const L: bool>(l: &mut Lanes) {
    if !L {
        for k in 0..BATCH {
            l.ln_u[k] = l.new_u[k].ln();
        }
        if T {
            for k in 0..BATCH {
                let a = (l.radius1[k] + l.radius2[k]) / 2.;
                l.ln_2a_u[k] = (2. * a + l.new_u[k]).ln();
            }
        }
        return;
    }
    // glibc's own algorithm inline on its main path, lane by lane; the library for the rest.
    let mut off_path = false;
    for k in 0..BATCH {
        let u = l.new_u[k];
        l.ln_u[k] = libm_log::ln_main(u);
        off_path |= !libm_log::on_main_path(u);
    }
    if T {
        for k in 0..BATCH {
            let a = (l.radius1[k] + l.radius2[k]) / 2.;
            let x = 2. * a + l.new_u[k];
            l.ln_2a_u[k] = libm_log::ln_main(x);
            off_path |= !libm_log::on_main_path(x);
        }
    }
    if off_path {
        for k in 0..BATCH {
            let u = l.new_u[k];
            if !libm_log::on_main_path(u) {
                l.ln_u[k] = u.ln();
            }
            if T {
                let a = (l.radius1[k] + l.radius2[k]) / 2.;
                let x = 2. * a + u;
                if !libm_log::on_main_path(x) {
                    l.ln_2a_u[k] = x.ln();
                }
            }
        }
    }
}

/// `computeShearForceAndTorques` with u > 0 (which the common path guarantees), lane by lane:
/// the operations of the scalar kernels' tangential force and torques
/// ([`super::tangential`]).
#[inline(always)]
pub(crate) fn tangential_and_torques<const T: bool, const R: bool, const W: bool, const F: bool>(
    l: &mut Lanes,
    dt: f64,
) {
    // Every lane as if out of asperity contact (straight-line code that vectorises), then the
    // lanes in contact again with the contact cases of the Maxwell element.
    let mut any_contact = false;
    for k in 0..BATCH {
        tangential_lane::<T, R, W, F, false>(l, k, dt);
        any_contact |= l.fast[k] & l.contact[k];
    }
    if T && any_contact {
        for k in 0..BATCH {
            if l.fast[k] && l.contact[k] {
                tangential_lane::<T, R, W, F, true>(l, k, dt);
            }
        }
    }
}

/// One lane of [`tangential_and_torques`]; `CONTACT = false` takes the pair out of asperity
/// contact, `true` handles both cases. Writes only outputs, so a lane can be redone.
#[inline(always)]
fn tangential_lane<
    const T: bool,
    const R: bool,
    const W: bool,
    const F: bool,
    const CONTACT: bool,
>(
    l: &mut Lanes,
    k: usize,
    dt: f64,
) {
    let (r1, r2) = (l.radius1[k], l.radius2[k]);
    let a = (r1 + r2) / 2.;
    let u = l.new_u[k];
    let normal = get(&l.normal, k);
    let pd = l.penetration_depth[k];
    let mut shear_force = Vec3::zeros();
    if T {
        // ν_t, with ln(2a + u) and ln u from the logarithm stage.
        let nut = formulas::tangential_dashpot(l.eta[k], a, u, l.ln_2a_u[k], l.ln_u[k]);
        let ft_prev = formulas::rotate_with_pair(
            get(&l.prev_shear_force, k),
            &get(&l.orthonormal_axis, k),
            &get(&l.twist_axis, k),
        );
        // The two contact cases, below the Coulomb limit and at it, only where CONTACT.
        let coulomb = (CONTACT && l.contact[k]).then(|| {
            if F {
                let fc = formulas::asperity_force(l.keps[k], u, 2. * l.eps[k] * a);
                formulas::coulomb_limit(&(normal * fc), l.mum[k])
            } else {
                0.
            }
        });
        let dus = get(&l.shear_inc, k);
        let ft = formulas::maxwell_step(ft_prev, dus, l.ks[k], nut, dt, coulomb, false);
        put(&mut l.shear_contact_force, k, ft.contact);
        put(&mut l.shear_lubrication_force, k, ft.lubrication);
        l.slip[k] = ft.slip;
        l.nut[k] = nut;
        shear_force = ft.force;
    }
    put(&mut l.shear_force, k, shear_force);
    // Kept by the pair where ν_n = 0 (written back in `scatter` only where ν_n > 0).
    l.cn[k] = formulas::normal_damping(l.nun[k], u);
    if !(T || R || W) {
        put(&mut l.torque1, k, Vec3::zeros());
        put(&mut l.torque2, k, Vec3::zeros());
        return;
    }
    let (mut cr, mut ct) = (Vec3::zeros(), Vec3::zeros());
    if R || W {
        let (roll_vel, twist_vel) = formulas::roll_and_twist(get(&l.relative_spin, k), &normal);
        // YADE applies the lubrication torques only where u < a.
        let near = a > u;
        let log_ratio = l.ln_a[k] - l.ln_u[k];
        let (c_roll, c_twist) = formulas::roll_twist_coefficients(l.nun[k], a, u, log_ratio);
        if R {
            cr = if near {
                roll_vel * c_roll
            } else {
                Vec3::zeros()
            };
        }
        if W {
            ct = if near {
                twist_vel * c_twist
            } else {
                Vec3::zeros()
            };
        }
    }
    let (t1, t2) = formulas::torques(&shear_force, &normal, (r1, r2, pd), cr, ct);
    put(&mut l.torque1, k, t1);
    put(&mut l.torque2, k, t2);
}
