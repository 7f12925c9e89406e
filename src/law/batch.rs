//! The pair step of resolution 0 over a batch of pairs at once: the same floating-point
//! operations as the scene-minimal kernels of [`super::kernel`] (and so as the full kernel),
//! reorganised as a few loops over [`BATCH`] pairs so that independent pairs overlap.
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

use super::{formulas, libm_log, LubricationLaw, PairObservables, Resolution, SharedParams};
use crate::engine::cell::PeriodicCell;
use crate::engine::interactions::{Interaction, PairForces};
use crate::engine::particles::Particles;
use crate::vec3::{cross, dot, norm, Vec3};
use std::f64::consts::PI;

/// Pairs per batch: enough independent work to fill the vector units and the out-of-order
/// window, small enough for the lanes (about 20 KB) to stay in the L1 cache.
pub const BATCH: usize = 32;

/// One scalar per lane.
type S = [f64; BATCH];
/// One vector per lane, component-major (x of every lane, then y, then z).
type V = [S; 3];

#[inline(always)]
fn get(v: &V, l: usize) -> Vec3 {
    Vec3::new(v[0][l], v[1][l], v[2][l])
}

#[inline(always)]
fn put(v: &mut V, l: usize, x: Vec3) {
    v[0][l] = x.x;
    v[1][l] = x.y;
    v[2][l] = x.z;
}

/// The working storage of one batch, reused from batch to batch.
#[derive(Clone)]
pub struct Lanes {
    // --- inputs, gathered from the bodies and the interaction records
    pos1: V,
    /// Position of the image of body 2, x₂ + hSize·cellDist.
    pos2: V,
    vel1: V,
    vel2: V,
    ang_vel1: V,
    ang_vel2: V,
    /// Image velocity for the shear increment (`Cell::intrShiftVel`).
    shift_vel: V,
    /// Image velocity for u̇n (Law2's, with the current hSize).
    shift_vel_current: V,
    prev_normal: V,
    prev_shear_force: V,
    radius1: S,
    radius2: S,
    u: S,
    prev_dot_u: S,
    kn: S,
    ks: S,
    keps: S,
    nun: S,
    eta: S,
    eps: S,
    mum: S,
    ln_a: S,
    cn: S,
    // --- geometry
    normal: V,
    penetration_depth: S,
    shear_inc: V,
    orthonormal_axis: V,
    twist_axis: V,
    undot: S,
    /// The pair can take the common path as far as the gather can tell (alive, integrated).
    on_path: [bool; BATCH],
    // --- normal direction
    /// The pair is on the common path (see the module's documentation).
    fast: [bool; BATCH],
    /// The lane must be redone with every case of the normal step.
    redo: [bool; BATCH],
    /// u at the end of the step.
    new_u: S,
    /// The θ-method's memory of u̇ at the end of the step.
    new_prev_dot_u: S,
    contact: [bool; BATCH],
    /// k (un − u).
    force: S,
    // --- logarithms
    ln_u: S,
    ln_2a_u: S,
    // --- tangential force and torques
    shear_force: V,
    shear_contact_force: V,
    shear_lubrication_force: V,
    nut: S,
    slip: [bool; BATCH],
    torque1: V,
    torque2: V,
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

/// What every batch of a step reads: the law, the parameters all pairs share, the bodies, the
/// cell, dt, and whether the observer-only outputs are written this step
/// ([`crate::engine::simulation::Simulation::observe_parts`]).
#[derive(Clone, Copy)]
pub struct BatchContext<'a> {
    /// The law's settings.
    pub law: &'a LubricationLaw,
    /// The parameters every pair shares.
    pub shared: &'a SharedParams,
    /// The bodies.
    pub particles: &'a Particles,
    /// The cell.
    pub cell: &'a PeriodicCell,
    /// Time step \[s\].
    pub dt: f64,
    /// Write the observer-only outputs.
    pub observe: bool,
}

/// The signature of a batch step: the step's context, up to [`BATCH`] interactions with their
/// output records and observer-only outputs, and the lanes to work in. On return `scalar[k]` is true for every live
/// interaction the batch left to the scalar kernel (untouched).
pub type BatchStep = fn(
    &BatchContext<'_>,
    &mut [Interaction],
    &mut [PairForces],
    &mut [PairObservables],
    &mut Lanes,
    &mut [bool],
);

/// The batch step of each combination of terms, for `$step` (a generic function of the four
/// const parameters).
macro_rules! by_terms {
    ($step:ident, $t:expr, $r:expr, $w:expr, $f:expr) => {
        match ($t, $r, $w, $f) {
            (true, true, true, true) => $step::<true, true, true, true>,
            (true, true, true, false) => $step::<true, true, true, false>,
            (true, true, false, true) => $step::<true, true, false, true>,
            (true, true, false, false) => $step::<true, true, false, false>,
            (true, false, true, true) => $step::<true, false, true, true>,
            (true, false, true, false) => $step::<true, false, true, false>,
            (true, false, false, true) => $step::<true, false, false, true>,
            (true, false, false, false) => $step::<true, false, false, false>,
            (false, true, true, _) => $step::<false, true, true, false>,
            (false, true, false, _) => $step::<false, true, false, false>,
            (false, false, true, _) => $step::<false, false, true, false>,
            (false, false, false, _) => $step::<false, false, false, false>,
        }
    };
}

/// The batch step with tangential force, roll, twist and friction compiled in as asked (a fluid
/// always), for the kernel of the same terms: compiled for AVX2 where the processor has it
/// (four lanes per instruction instead of two; Rust never fuses a multiply and an add by
/// itself, so every operation rounds as with SSE2 and the bits are the same) — with FMA too,
/// and the logarithms inline, where [`libm_log`] reproduces the library's — else for the
/// baseline instruction set.
pub fn select(tangential: bool, roll: bool, twist: bool, friction: bool) -> BatchStep {
    #[cfg(target_arch = "x86_64")]
    {
        let avx2 = std::arch::is_x86_feature_detected!("avx2");
        if avx2 && std::arch::is_x86_feature_detected!("fma") && libm_log::matches_libm() {
            return by_terms!(step_avx2_fma, tangential, roll, twist, friction);
        }
        if avx2 {
            return by_terms!(step_avx2, tangential, roll, twist, friction);
        }
    }
    select_portable(tangential, roll, twist, friction)
}

/// The same, always for the baseline instruction set (what [`select`] falls back to; for
/// checking the two against each other).
pub fn select_portable(tangential: bool, roll: bool, twist: bool, friction: bool) -> BatchStep {
    by_terms!(step, tangential, roll, twist, friction)
}

/// One batch (see [`BatchStep`]), baseline instruction set.
fn step<const T: bool, const R: bool, const W: bool, const F: bool>(
    cx: &BatchContext<'_>,
    inter: &mut [Interaction],
    out: &mut [PairForces],
    obs: &mut [PairObservables],
    lanes: &mut Lanes,
    scalar: &mut [bool],
) {
    step_body::<T, R, W, F, false>(cx, inter, out, obs, lanes, scalar)
}

/// One batch (see [`BatchStep`]), compiled for AVX2.
#[cfg(target_arch = "x86_64")]
fn step_avx2<const T: bool, const R: bool, const W: bool, const F: bool>(
    cx: &BatchContext<'_>,
    inter: &mut [Interaction],
    out: &mut [PairForces],
    obs: &mut [PairObservables],
    lanes: &mut Lanes,
    scalar: &mut [bool],
) {
    // SAFETY: `select` hands this function out only where the processor reports AVX2.
    unsafe { step_body_avx2::<T, R, W, F>(cx, inter, out, obs, lanes, scalar) }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn step_body_avx2<const T: bool, const R: bool, const W: bool, const F: bool>(
    cx: &BatchContext<'_>,
    inter: &mut [Interaction],
    out: &mut [PairForces],
    obs: &mut [PairObservables],
    lanes: &mut Lanes,
    scalar: &mut [bool],
) {
    step_body::<T, R, W, F, false>(cx, inter, out, obs, lanes, scalar)
}

/// One batch (see [`BatchStep`]), compiled for AVX2 and FMA, with the logarithms inline
/// ([`libm_log`]).
#[cfg(target_arch = "x86_64")]
fn step_avx2_fma<const T: bool, const R: bool, const W: bool, const F: bool>(
    cx: &BatchContext<'_>,
    inter: &mut [Interaction],
    out: &mut [PairForces],
    obs: &mut [PairObservables],
    lanes: &mut Lanes,
    scalar: &mut [bool],
) {
    // SAFETY: `select` hands this function out only where the processor reports AVX2 and FMA.
    unsafe { step_body_avx2_fma::<T, R, W, F>(cx, inter, out, obs, lanes, scalar) }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn step_body_avx2_fma<const T: bool, const R: bool, const W: bool, const F: bool>(
    cx: &BatchContext<'_>,
    inter: &mut [Interaction],
    out: &mut [PairForces],
    obs: &mut [PairObservables],
    lanes: &mut Lanes,
    scalar: &mut [bool],
) {
    step_body::<T, R, W, F, true>(cx, inter, out, obs, lanes, scalar)
}

/// The stages of one batch, inlined into each instruction-set variant; `L`: the logarithms by
/// [`libm_log::ln_main`] (bitwise `f64::ln`, without the calls) where it applies.
#[inline(always)]
fn step_body<const T: bool, const R: bool, const W: bool, const F: bool, const L: bool>(
    cx: &BatchContext<'_>,
    inter: &mut [Interaction],
    out: &mut [PairForces],
    obs: &mut [PairObservables],
    lanes: &mut Lanes,
    scalar: &mut [bool],
) {
    let n = inter.len();
    assert!(n <= BATCH && out.len() == n && obs.len() == n && scalar.len() == n);
    let (law, dt) = (cx.law, cx.dt);
    // The common path starts at depth 0 of the sub-stepping, which needs max_sub_steps ≥ 0.
    if law.resolution != Resolution::Exact || law.max_sub_steps < 0 {
        for (s, it) in scalar.iter_mut().zip(inter.iter()) {
            *s = !it.ended;
        }
        return;
    }
    gather(lanes, inter, cx);
    geometry::<T>(lanes, dt);
    normal_theta_step(lanes, law, dt);
    if T || R || W {
        logarithms::<T, L>(lanes);
    }
    tangential_and_torques::<T, R, W, F>(lanes, dt);
    scatter::<T>(lanes, inter, out, obs, scalar, cx.observe);
}

/// Load the lanes: bodies, images, history and parameters of every interaction; a lane the
/// batch cannot take (ended, new, or never integrated) is marked off the common path.
#[inline(always)]
fn gather(l: &mut Lanes, inter: &[Interaction], cx: &BatchContext<'_>) {
    let (p, cell, shared) = (cx.particles, cx.cell, cx.shared);
    for (k, it) in inter.iter().enumerate() {
        let on_path = !it.ended && it.normal.is_some() && it.state.u != -1.;
        l.on_path[k] = on_path;
        if !on_path {
            continue;
        }
        let (i, j) = (it.i as usize, it.j as usize);
        let cd = &it.cell_dist;
        put(&mut l.pos1, k, p.pos[i]);
        put(&mut l.pos2, k, p.pos[j] + cell.shift_pos(cd));
        put(&mut l.vel1, k, p.vel[i]);
        put(&mut l.vel2, k, p.vel[j]);
        put(&mut l.ang_vel1, k, p.ang_vel[i]);
        put(&mut l.ang_vel2, k, p.ang_vel[j]);
        put(&mut l.shift_vel, k, cell.shift_vel(cd));
        put(&mut l.shift_vel_current, k, cell.shift_vel_current(cd));
        put(
            &mut l.prev_normal,
            k,
            it.normal.expect("checked on the common path"),
        );
        put(&mut l.prev_shear_force, k, it.state.shear_force);
        l.radius1[k] = p.radius[i];
        l.radius2[k] = p.radius[j];
        let (s, q) = (&it.state, &it.params);
        l.u[k] = s.u;
        l.prev_dot_u[k] = s.prev_dot_u;
        // The pair's parameters as `PairParams::of_pair` makes them.
        let a = (p.radius[i] + p.radius[j]) / 2.;
        l.kn[k] = q.kn;
        l.ks[k] = q.ks;
        l.keps[k] = q.kn * shared.keps;
        l.nun[k] = PI * shared.eta * a * a;
        l.eta[k] = shared.eta;
        l.eps[k] = shared.eps;
        l.mum[k] = shared.mum;
        l.ln_a[k] = q.ln_a;
    }
    for k in inter.len()..BATCH {
        l.on_path[k] = false;
    }
}

/// `ScGeom` of every lane ([`crate::engine::geometry::ScGeom::compute`], or `compute_normal` without
/// the tangential force) and the normal relative velocity u̇n that Law2 takes from it
/// ([`crate::engine::geometry::ScGeom::incident_velocity_at_contact`]).
#[inline(always)]
fn geometry<const T: bool>(l: &mut Lanes, dt: f64) {
    for k in 0..BATCH {
        let (pos1, pos2) = (get(&l.pos1, k), get(&l.pos2, k));
        let (r1, r2) = (l.radius1[k], l.radius2[k]);
        let branch = pos2 - pos1;
        let dist = norm(&branch);
        let normal = Vec3::new(branch.x / dist, branch.y / dist, branch.z / dist);
        let pd = r1 + r2 - dist;
        let contact_point = pos1 + normal * (r1 - 0.5 * pd);
        let (w1, w2) = (get(&l.ang_vel1, k), get(&l.ang_vel2, k));
        let (v1, v2) = (get(&l.vel1, k), get(&l.vel2, k));
        if T {
            let prev = get(&l.prev_normal, k);
            let angle = dt * 0.5 * dot(&prev, &(w1 + w2));
            put(&mut l.orthonormal_axis, k, cross(&prev, &normal));
            put(&mut l.twist_axis, k, prev * angle);
            // Ratchet-free incident velocity (`getIncidentVel`, avoidGranularRatcheting).
            let alpha = (r1 + r2) / (r1 + r2 - pd);
            let spin2 = cross(&w2, &(normal * -r2));
            let spin1 = cross(&w1, &(normal * r1));
            let mut v = (v2 - v1) * alpha + spin2 - spin1;
            v += get(&l.shift_vel, k) * alpha;
            let tangential = v - normal * dot(&normal, &v);
            put(&mut l.shear_inc, k, tangential * dt);
        }
        let c1x = contact_point - pos1;
        let c2x = contact_point - pos2;
        let mut rel_v = (v2 + cross(&w2, &c2x)) - (v1 + cross(&w1, &c1x));
        rel_v += get(&l.shift_vel_current, k);
        l.undot[k] = dot(&rel_v, &normal);
        put(&mut l.normal, k, normal);
        l.penetration_depth[k] = pd;
    }
}

/// The θ-step of the gap on its common path (`normalForce_trapezoidal` with
/// `trapz_integrate_u` at depth 0, [`LubricationLaw::normal_force_exact`]); a lane that leaves
/// it is marked off the path and its results are not used. On the path u = the first root > 0
/// (not NaN), so that the shear stage never meets the scalar kernel's u ≤ 0 early return.
#[inline(always)]
fn normal_theta_step(l: &mut Lanes, law: &LubricationLaw, dt: f64) {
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
fn logarithms<const T: bool, const L: bool>(l: &mut Lanes) {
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

/// `computeShearForceAndTorques` with u > 0 (which the common path guarantees):
/// [`super::kernel`]'s `shear_and_torques` with the Maxwell element of
/// [`LubricationLaw::maxwell_shear_force`], lane by lane.
#[inline(always)]
fn tangential_and_torques<const T: bool, const R: bool, const W: bool, const F: bool>(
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
        let rel = get(&l.ang_vel2, k) - get(&l.ang_vel1, k);
        let (roll_vel, twist_vel) = formulas::roll_and_twist(rel, &normal);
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

/// Write the common-path lanes back to their interactions and output records; flag the others
/// for the scalar kernel.
#[inline(always)]
fn scatter<const T: bool>(
    l: &Lanes,
    inter: &mut [Interaction],
    out: &mut [PairForces],
    obs: &mut [PairObservables],
    scalar: &mut [bool],
    observe: bool,
) {
    let records = inter.iter_mut().zip(out.iter_mut()).zip(obs.iter_mut());
    for (k, ((it, f), o)) in records.enumerate() {
        if !l.fast[k] {
            scalar[k] = !it.ended;
            continue;
        }
        scalar[k] = false;
        let normal = get(&l.normal, k);
        let a = (l.radius1[k] + l.radius2[k]) / 2.;
        let s = &mut it.state;
        let un = -l.penetration_depth[k];
        s.prev_dot_u = l.new_prev_dot_u[k];
        s.prev_un = un;
        s.u = l.new_u[k];
        let normal_force = normal * l.force[k];
        s.contact = l.contact[k];
        s.shear_force = get(&l.shear_force, k);
        if T {
            s.slip = l.slip[k];
        }
        it.normal = Some(normal);
        if observe {
            o.normal_force = normal_force;
            let fc = if s.contact {
                l.keps[k] * (s.u - 2. * l.eps[k] * a)
            } else {
                0.
            };
            o.normal_contact_force = normal * fc;
            o.normal_lubrication_force = o.normal_force - o.normal_contact_force;
            o.ue = un - s.u;
            if T {
                o.shear_contact_force = get(&l.shear_contact_force, k);
                o.shear_lubrication_force = get(&l.shear_lubrication_force, k);
                o.cs = l.nut[k];
            } else {
                o.shear_contact_force = Vec3::zeros();
                o.shear_lubrication_force = Vec3::zeros();
            }
            if l.nun[k] > 0. {
                o.cn = l.cn[k];
            }
        }
        *f = PairForces {
            force1: normal_force + s.shear_force,
            torque1: get(&l.torque1, k),
            torque2: get(&l.torque2, k),
        };
    }
}
