//! The law's formulas, each written once: pure functions of numbers, called by the scalar port
//! ([`super::normal`], [`super::tangential`]), the scene-minimal kernels ([`crate::engine::kernel`]) and
//! the batch step ([`super::batch`], lane by lane), so that all three compute the same
//! operations in the same order and agree bit for bit (`tests/kernels.rs`, `tests/batch.rs`).
//!
//! Names and equations follow `Law2_ScGeom_ImplicitLubricationPhys` (YADE
//! `pkg/dem/Lubrication.cpp`) and Chèvremont et al. (2020); a = (r₁ + r₂)/2 is the pair's mean
//! radius, u the gap between the deformed surfaces, un the undeformed gap.

use std::f64::consts::PI;

use crate::vec3::{cross, dot, norm, Vec3};

/// Resolution 0: the spring in series with the lubrication dashpot over one step, k_eff and
/// the gap it pulls towards: kn and un out of asperity contact, kn + k_ε and
/// (kn un + k_ε 2εa)/(kn + k_ε) in contact (`eps` = 2εa).
#[inline(always)]
pub fn effective_spring(kn: f64, keps: f64, eps: f64, un: f64, with_contact: bool) -> (f64, f64) {
    if with_contact {
        (kn + keps, (kn * un + keps * eps) / (kn + keps))
    } else {
        (kn, un)
    }
}

/// Resolution 0: the coefficients (b, c) of u² + b u + c = 0, the θ-method step of the gap
/// equation (3/2) ν_n u̇/u = k_eff (un_eff − u) from u_prev, with `w` = (3/2) ν_n / (dt k_eff)
/// and `prev_dot_u` = k_eff u (un_eff − u) of the previous step (`trapz_integrate_u`).
#[inline(always)]
pub fn theta_quadratic(
    w: f64,
    theta: f64,
    keff: f64,
    un_eff: f64,
    prev_dot_u: f64,
    u_prev: f64,
) -> (f64, f64) {
    (
        w / theta - un_eff,
        (-prev_dot_u * (1. - theta) / keff - w * u_prev) / theta,
    )
}

/// Where the closed-form roots of u² + b u + c lose their digits: |c| ≪ Δ = b² − 4c, where
/// the first-order roots ±c/b are used instead.
#[inline(always)]
pub fn first_order_regime(cc: f64, delta: f64) -> bool {
    -cc < 1e-12 * delta
}

/// The two roots of u² + b u + c = 0 by the quadratic formula, given Δ = b² − 4c ≥ 0.
#[inline(always)]
pub fn quadratic_roots(b: f64, delta: f64) -> [f64; 2] {
    let sqrt_delta = delta.sqrt();
    [0.5 * (-b + sqrt_delta), 0.5 * (-b - sqrt_delta)]
}

/// The first-order roots of u² + b u + c = 0 where |c| ≪ Δ.
#[inline(always)]
pub fn first_order_roots(b: f64, cc: f64) -> [f64; 2] {
    [-cc / b, cc / b]
}

/// Whether the first root is the new gap: the one closer to u_prev that is positive, or the
/// only positive one (YADE's choice; the other is counted as "second root used").
#[inline(always)]
pub fn first_root_kept(rr: [f64; 2], u_prev: f64) -> bool {
    ((rr[0] - u_prev).abs() < (rr[1] - u_prev).abs()) & (rr[0] > 0.) | (rr[1] <= 0.)
}

/// Resolution 0's memory of u̇ for the next step: k_eff u (un_eff − u).
#[inline(always)]
pub fn dot_u_memory(keff: f64, u: f64, un_eff: f64) -> f64 {
    keff * u * (un_eff - u)
}

/// The normal spring force magnitude kn (un − u) on body 1 along the normal.
#[inline(always)]
pub fn spring_force(kn: f64, un: f64, u: f64) -> f64 {
    kn * (un - u)
}

/// The normal viscous coefficient (3/2) ν_n / u \[N·s/m\] (YADE's `cn`).
#[inline(always)]
pub fn normal_damping(nun: f64, u: f64) -> f64 {
    3. / 2. * nun / u
}

/// A vector carried along with the pair over the step (`ScGeom::rotate`): the rotation of the
/// normal (`orthonormal_axis`), then the twist about it (`twist_axis`), to first order.
#[inline(always)]
pub fn rotate_with_pair(v: Vec3, orthonormal_axis: &Vec3, twist_axis: &Vec3) -> Vec3 {
    let mut r = v;
    r -= cross(&r, orthonormal_axis);
    r -= cross(&r, twist_axis);
    r
}

/// The rotational lubrication time t_rot = I / ((3/2) π η r³ ln(1/(2ε))) \[s\] of a sphere of
/// radius `r` and moment of inertia `inertia`: how fast the roll lubrication torque at the
/// smallest gap, 2εr, damps its spin, which bounds the explicit leapfrog's dt (in YADE
/// 2023.02a 0.15 t_rot was stable in the paper's scenes, 0.3 t_rot blew up at φ = 0.64).
#[inline]
pub fn rotational_time(inertia: f64, r: f64, eta: f64, eps: f64) -> f64 {
    inertia / (1.5 * PI * eta * r.powi(3) * (1. / (2. * eps)).ln())
}

/// The asperity contact force magnitude k_ε (u − 2εa) (`eps` = 2εa), negative in contact.
#[inline(always)]
pub fn asperity_force(keps: f64, u: f64, eps: f64) -> f64 {
    keps * (u - eps)
}

/// The tangential lubrication coefficient ν_t = (π η / 2) [−2a + (2a + u)(ln(2a + u) − ln u)]
/// \[N·s/m\], from the two logarithms.
#[inline(always)]
pub fn tangential_dashpot(eta: f64, a: f64, u: f64, ln_2a_u: f64, ln_u: f64) -> f64 {
    PI * eta / 2. * (-2. * a + (2. * a + u) * (ln_2a_u - ln_u))
}

/// The tangential force of the Maxwell element over one step and its parts.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MaxwellForce {
    /// The force applied \[N\].
    pub force: Vec3,
    /// Its asperity-contact part (the spring's).
    pub contact: Vec3,
    /// Its lubrication part (the dashpot's).
    pub lubrication: Vec3,
    /// The contact force is at the Coulomb limit.
    pub slip: bool,
}

/// The Maxwell element (spring ks in series with the dashpot ν_t) over one step, by backward
/// Euler: from the previous force `ft_prev` (already rotated with the pair) and the shear
/// increment `dus`. Out of asperity contact (`coulomb` = `None`) the element relaxes freely; in
/// contact the spring acts alone up to the Coulomb limit, beyond which the capped force relaxes
/// through the dashpot (`log_variant`: the differently rounded update of
/// `shearForce_firstOrder_log`).
#[inline(always)]
pub fn maxwell_step(
    ft_prev: Vec3,
    dus: Vec3,
    ks: f64,
    nut: f64,
    dt: f64,
    coulomb: Option<f64>,
    log_variant: bool,
) -> MaxwellForce {
    let Some(limit) = coulomb else {
        let free = (ft_prev + dus * ks) * nut / (nut + ks * dt);
        return MaxwellForce {
            force: free,
            contact: Vec3::zeros(),
            lubrication: free,
            slip: false,
        };
    };
    let trial = ft_prev + dus * ks;
    if norm(&trial) > limit {
        let capped = trial * (limit / norm(&trial));
        let force = if log_variant {
            (capped * ks * dt + ft_prev * nut + dus * ks * nut) / (ks * dt + nut)
        } else {
            ((capped * dt + dus * nut) * ks + ft_prev * nut) / (ks * dt + nut)
        };
        MaxwellForce {
            force,
            contact: capped,
            lubrication: dus * nut / dt,
            slip: true,
        }
    } else {
        MaxwellForce {
            force: trial,
            contact: trial,
            lubrication: Vec3::zeros(),
            slip: false,
        }
    }
}

/// The Coulomb limit μ |F_n,contact| of the tangential contact force (μ below 0 counts as 0).
#[inline(always)]
pub fn coulomb_limit(normal_contact_force: &Vec3, mum: f64) -> f64 {
    norm(normal_contact_force) * mum.max(0.)
}

/// Resolutions 0 and 3: the roll and twist lubrication coefficients \[N·m·s\] at gap u,
/// c_roll = ν_n (3a/2 + 63u/500) ln(a/u) and c_twist = ν_n u ln(a/u), from `log_ratio` =
/// ln a − ln u.
#[inline(always)]
pub fn roll_twist_coefficients(nun: f64, a: f64, u: f64, log_ratio: f64) -> (f64, f64) {
    let coefficients = (
        nun * (3. / 2. * a + 63. / 500. * u) * log_ratio,
        nun * u * log_ratio,
    );
    #[cfg(feature = "mutants")]
    let coefficients = mutate_roll_twist(coefficients);
    coefficients
}

/// Resolutions 1 and 2: the same with δ = ln(u/a), c_roll = −(3/2) ν_n a (21 e^δ/250 + 1) δ and
/// c_twist = −ν_n a e^δ δ.
#[inline(always)]
pub fn roll_twist_coefficients_log(nun: f64, a: f64, delta: f64) -> (f64, f64) {
    let coefficients = (
        -nun * a * 3. / 2. * (21. / 250. * delta.exp() + 1.) * delta,
        -nun * a * delta.exp() * delta,
    );
    #[cfg(feature = "mutants")]
    let coefficients = mutate_roll_twist(coefficients);
    coefficients
}

/// The relative angular velocity ω₂ − ω₁ split into its roll (tangent) and twist (along the
/// normal) parts.
#[inline(always)]
pub fn roll_and_twist(rel: Vec3, normal: &Vec3) -> (Vec3, Vec3) {
    let twist = *normal * dot(&rel, normal);
    (rel - twist, twist)
}

/// The torques on bodies 1 and 2: the tangential force at the contact point (lever arms
/// r − pd/2 along the normal, pd the penetration depth) plus the lubrication torques.
#[inline(always)]
pub fn torques(
    shear_force: &Vec3,
    normal: &Vec3,
    (r1, r2, pd): (f64, f64, f64),
    roll: Vec3,
    twist: Vec3,
) -> (Vec3, Vec3) {
    let arm = cross(shear_force, normal);
    let c1 = arm * (-(r1 - pd / 2.)) + roll + twist;
    let c2 = arm * (-(r2 - pd / 2.)) - roll - twist;
    (c1, c2)
}

/// The `twist_sign` and `roll_ulp` faults of [`crate::mutants`] on (c_roll, c_twist).
#[cfg(feature = "mutants")]
fn mutate_roll_twist((c_roll, c_twist): (f64, f64)) -> (f64, f64) {
    use crate::mutants::is;
    (
        if is("roll_ulp") {
            c_roll.next_up()
        } else {
            c_roll
        },
        if is("twist_sign") { -c_twist } else { c_twist },
    )
}
