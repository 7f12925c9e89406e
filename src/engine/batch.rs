//! The engine's part of the batch step of resolution 0 ([`crate::law::batch`]): load the lanes
//! of up to [`BATCH`] interactions from the bodies, the cell and the interaction records, make
//! their geometry (by the functions of [`super::geometry`], lane by lane), run the law's stages
//! over the lanes, and write the common-path lanes back; the others are flagged for the scalar
//! kernel, which the pair loop then runs on them from the same state.
//!
//! The whole batch is compiled once per combination of terms and per instruction set: for AVX2
//! where the processor has it (four lanes per instruction instead of two; Rust never fuses a
//! multiply and an add by itself, so every operation rounds as with SSE2 and the bits are the
//! same), with FMA too and the logarithms inline where [`libm_log`] reproduces the library's,
//! else for the baseline instruction set.

use super::cell::PeriodicCell;
use super::geometry::{self, BodyMotion};
use super::interactions::{Interaction, PairForces};
use super::materials::BodyMaterials;
use super::particles::Particles;
use crate::law::batch::{
    get, logarithms, normal_theta_step, put, tangential_and_torques, Lanes, BATCH,
};
use crate::law::{libm_log, LubricationLaw, PairObservables, Resolution, SharedParams};
use crate::vec3::Vec3;
use std::f64::consts::PI;

/// What every batch of a step reads: the law, the parameters all pairs share, the bodies, the
/// cell, dt, and whether the observer-only outputs are written this step
/// ([`crate::engine::simulation::Simulation::observe_parts`]).
#[derive(Clone, Copy)]
pub struct BatchContext<'a> {
    /// The law's settings.
    pub law: &'a LubricationLaw,
    /// The parameters every pair shares.
    pub shared: &'a SharedParams,
    /// Per-body materials: each pair's friction coefficient from its bodies' (`None`: one
    /// material, `shared`'s).
    pub materials: Option<&'a BodyMaterials>,
    /// The bodies.
    pub particles: &'a Particles,
    /// The cell.
    pub cell: &'a PeriodicCell,
    /// Time step \[s\].
    pub dt: f64,
    /// Write the observer-only outputs.
    pub observe: bool,
}

/// Up to [`BATCH`] interactions with their output records and observer-only outputs, aligned,
/// and a flag per interaction: on return `scalar[k]` is true for every live interaction the
/// batch left to the scalar kernel (untouched).
pub struct BatchRecords<'a> {
    /// The interactions (history and parameters).
    pub interactions: &'a mut [Interaction],
    /// This step's forces and torques of each.
    pub forces: &'a mut [PairForces],
    /// Their observer-only outputs.
    pub observed: &'a mut [PairObservables],
    /// Left to the scalar kernel.
    pub scalar: &'a mut [bool],
}

/// The signature of a batch step: the step's context, the batch's records and the lanes to
/// work in.
pub type BatchStep = fn(&BatchContext<'_>, BatchRecords<'_>, &mut Lanes);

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
    records: BatchRecords<'_>,
    lanes: &mut Lanes,
) {
    step_body::<T, R, W, F, false>(cx, records, lanes)
}

/// A batch step compiled for extra instruction sets: `$name` checks nothing and calls
/// `$body`, compiled with `$features` (`L`: the logarithms inline, [`libm_log`]).
macro_rules! isa_variant {
    ($name:ident, $body:ident, $features:literal, $inline_log:literal) => {
        #[doc = concat!("One batch (see [`BatchStep`]), compiled for ", $features, ".")]
        #[cfg(target_arch = "x86_64")]
        fn $name<const T: bool, const R: bool, const W: bool, const F: bool>(
            cx: &BatchContext<'_>,
            records: BatchRecords<'_>,
            lanes: &mut Lanes,
        ) {
            // SAFETY: `select` hands this function out only where the processor reports
            // every feature it is compiled with.
            unsafe { $body::<T, R, W, F>(cx, records, lanes) }
        }

        #[cfg(target_arch = "x86_64")]
        #[target_feature(enable = $features)]
        fn $body<const T: bool, const R: bool, const W: bool, const F: bool>(
            cx: &BatchContext<'_>,
            records: BatchRecords<'_>,
            lanes: &mut Lanes,
        ) {
            step_body::<T, R, W, F, $inline_log>(cx, records, lanes)
        }
    };
}

isa_variant!(step_avx2, step_body_avx2, "avx2", false);
isa_variant!(step_avx2_fma, step_body_avx2_fma, "avx2,fma", true);

/// The stages of one batch, inlined into each instruction-set variant; `L`: the logarithms by
/// [`libm_log::ln_main`] (bitwise `f64::ln`, without the calls) where it applies.
#[inline(always)]
fn step_body<const T: bool, const R: bool, const W: bool, const F: bool, const L: bool>(
    cx: &BatchContext<'_>,
    records: BatchRecords<'_>,
    lanes: &mut Lanes,
) {
    let BatchRecords {
        interactions: inter,
        forces: out,
        observed: obs,
        scalar,
    } = records;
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
    let records = BatchRecords {
        interactions: inter,
        forces: out,
        observed: obs,
        scalar,
    };
    scatter::<T>(lanes, records, cx.observe);
}

/// Load the lanes: bodies, images, history and parameters of every interaction; a lane the
/// batch cannot take (ended, new, or never integrated) is marked off the common path.
#[inline(always)]
fn gather(l: &mut Lanes, inter: &[Interaction], cx: &BatchContext<'_>) {
    let (p, cell, shared, materials) = (cx.particles, cx.cell, cx.shared, cx.materials);
    for (k, it) in inter.iter().enumerate() {
        let on_path = !it.ended && it.normal.is_some() && it.state.u != -1.;
        l.on_path[k] = on_path;
        if !on_path {
            continue;
        }
        let (i, j) = (it.i as usize, it.j as usize);
        let cd = &it.cell_dist;
        let (shift, shift_vel, shift_vel_current) = cell.image(cd);
        put(&mut l.pos1, k, p.pos[i]);
        put(&mut l.pos2, k, p.pos[j] + shift);
        put(&mut l.vel1, k, p.vel[i]);
        put(&mut l.vel2, k, p.vel[j]);
        put(&mut l.ang_vel1, k, p.ang_vel[i]);
        put(&mut l.ang_vel2, k, p.ang_vel[j]);
        put(&mut l.shift_vel, k, shift_vel);
        put(&mut l.shift_vel_current, k, shift_vel_current);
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
        l.mum[k] = match materials {
            None => shared.mum,
            Some(m) => m.friction(it.i, it.j),
        };
        l.ln_a[k] = q.ln_a;
    }
    for k in inter.len()..BATCH {
        l.on_path[k] = false;
    }
}

/// [`ScGeom`](crate::law::ScGeom) of every lane, by the geometry stage's own functions
/// ([`geometry::normal_part`], [`geometry::tangent_plane`] only with the tangential force,
/// [`geometry::normal_velocity`]), lane by lane.
#[inline(always)]
fn geometry<const T: bool>(l: &mut Lanes, dt: f64) {
    for k in 0..BATCH {
        let m = BodyMotion {
            pos1: get(&l.pos1, k),
            pos2: get(&l.pos2, k),
            vel1: get(&l.vel1, k),
            vel2: get(&l.vel2, k),
            ang_vel1: get(&l.ang_vel1, k),
            ang_vel2: get(&l.ang_vel2, k),
        };
        let mut g = geometry::normal_part(&m, l.radius1[k], l.radius2[k]);
        if T {
            let prev = get(&l.prev_normal, k);
            geometry::tangent_plane(&mut g, Some(&prev), &m, &get(&l.shift_vel, k), dt);
            put(&mut l.orthonormal_axis, k, g.orthonormal_axis);
            put(&mut l.twist_axis, k, g.twist_axis);
            put(&mut l.shear_inc, k, g.shear_inc);
        }
        l.undot[k] = geometry::normal_velocity(&g, &m, &get(&l.shift_vel_current, k));
        put(&mut l.normal, k, g.normal);
        put(&mut l.relative_spin, k, g.relative_spin);
        l.penetration_depth[k] = g.penetration_depth;
    }
}

/// Write the common-path lanes back to their interactions and output records; flag the others
/// for the scalar kernel.
#[inline(always)]
fn scatter<const T: bool>(l: &Lanes, records: BatchRecords<'_>, observe: bool) {
    let BatchRecords {
        interactions: inter,
        forces: out,
        observed: obs,
        scalar,
    } = records;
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
