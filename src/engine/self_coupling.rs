//! Each sphere's own viscous coupling, for the opt-in implicit integrator
//! ([`crate::engine::integrator::Integrator::Implicit`]).
//!
//! # Why
//! YADE's `NewtonIntegrator` updates velocities explicitly: ω ← ω + dt T/I. The roll and twist
//! lubrication torques of `Law2_ScGeom_ImplicitLubricationPhys` are pure dashpots,
//! T₁ = c_roll (ω₂ − ω₁)_⊥ + c_twist (ω₂ − ω₁)_∥, with c_roll = ν_n (3a/2 + 63u/500) ln(a/u)
//! growing without bound as the gap u closes, so the explicit update is stable only while
//! dt c_roll / I stays below about 2: dt ≲ t_rot = I/(3/2 π η a³ ln(1/2ε)) in asperity
//! contact, about 25 times below the contact-stiffness limit √(m/kn) in the paper's scene
//! (as measured in YADE 2023.02a). The normal and tangential forces do not have this problem:
//! the law integrates their dashpots in series with a spring, so their response to a change of
//! velocity over one step is bounded by that spring's k·dt.
//!
//! # What
//! Linearise every pair's force and torque in the velocities, (F, T) ≈ (F, T)ₙ − K Δ(v, ω), with
//! K = Σ_pairs Bᵀ c B ≥ 0 (c the pair's viscous coefficients, B the map from the two bodies'
//! velocities to the relative velocity the dashpot sees), and keep of K only its diagonal 6×6
//! block per body, D_b. The integrator then solves, per body,
//!
//! ```text
//!   (M + 2 dt D_b) Δ = M Δ_explicit,      M = diag(m, m, m, I, I, I),
//! ```
//!
//! instead of Δ = Δ_explicit. Because (x₁ + x₂)ᵀ c (x₁ + x₂) ≤ 2 (x₁ᵀ c x₁ + x₂ᵀ c x₂), K ≤ 2D
//! as quadratic forms, so every eigenvalue λ of dt (M + 2 dt D)⁻¹ K lies in [0, 1]: the linear
//! viscous part of the update multiplies each mode by 1 − λ ∈ [0, 1], monotone decay for any dt
//! (with the factor 1 instead of 2 a relative rotation of two equal spheres would flip sign
//! every step at large dt). Fixed points are unchanged (Δ = 0 exactly where the explicit Δ is
//! 0), so steady states, where the forces on each sphere balance, are those of the explicit
//! scheme; the price is first-order damping of fast transients, negligible where dt ≪ 1/γ̇.
//!
//! The coefficients per pair ([`PairCoupling`]):
//! * roll and twist: c_roll, c_twist of the law (`tangential.rs`, the same functions), on the
//!   ω block, c_roll (I − nnᵀ) + c_twist nnᵀ; negative coefficients (resolutions 1–2 beyond
//!   u = a, YADE's sign) are left explicit;
//! * tangential: the Maxwell element's response to the shear displacement over the step,
//!   c_shear = dt ks ν_t/(ν_t + ks dt) while sliding or out of contact, dt ks in sticking
//!   contact; the relative tangential velocity of the contact point is
//!   P(v₂ − v₁) + r₁ n×ω₁ + r₂ n×ω₂ (P = I − nnᵀ), giving for body 1 the block
//!   c_shear [P, −r₁\[n\]×; r₁\[n\]×, r₁² P] and for body 2 c_shear [P, r₂\[n\]×; −r₂\[n\]×, r₂² P].
//!
//! The normal dashpot is left explicit: the law's own series spring bounds it by kn·dt, which is
//! the contact-stiffness limit the time step keeps anyway.

use crate::engine::interactions::Interaction;
use crate::law::{LubricationLaw, PairObservables, PairParams, Resolution, SharedParams};
use crate::vec3::Vec3;

/// One pair's viscous coefficients.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PairCoupling {
    /// Tangential: force per unit relative tangential velocity over the step [N·s/m].
    pub c_shear: f64,
    /// Roll lubrication [N·m·s] (0 when off or not applied).
    pub c_roll: f64,
    /// Twist lubrication [N·m·s].
    pub c_twist: f64,
}

impl PairCoupling {
    /// The coefficients of interaction `it` after this step's law, whose state holds the gap
    /// and the contact/slip flags, and its outputs `obs` ν_t (`radius1`, `radius2` the bodies'
    /// radii, `shared` the parameters all pairs share).
    pub fn of(
        law: &LubricationLaw,
        shared: &SharedParams,
        it: &Interaction,
        obs: &PairObservables,
        (radius1, radius2): (f64, f64),
        dt: f64,
    ) -> Self {
        let p = &PairParams::of_pair(&it.params, radius1, radius2, shared);
        let s = &it.state;
        if it.normal.is_none() {
            return Self::default();
        }
        // With a fluid and u <= 0 the law applies no torque and keeps the old shear force.
        if p.eta > 0. && s.u.partial_cmp(&0.) != Some(std::cmp::Ordering::Greater) {
            return Self::default();
        }
        let a = (radius1 + radius2) / 2.;
        let c_shear = if !law.tangential {
            0.
        } else if s.contact && !s.slip {
            dt * p.ks
        } else if obs.cs > 0. {
            dt * p.ks * obs.cs / (obs.cs + p.ks * dt)
        } else {
            0.
        };
        let (mut c_roll, mut c_twist) = (0., 0.);
        if p.eta > 0. && (law.roll || law.twist) {
            let coefficients = if law.resolution.uses_log_gap() {
                law.roll_twist_coefficients_log(p, s.delta, a)
            } else {
                debug_assert!(matches!(
                    law.resolution,
                    Resolution::Exact | Resolution::ExactAdim
                ));
                law.roll_twist_coefficients(p, s.u, s.u.ln(), a)
            };
            if let Some((cr, ct)) = coefficients {
                if law.roll {
                    c_roll = cr.max(0.);
                }
                if law.twist {
                    c_twist = ct.max(0.);
                }
            }
        }
        Self {
            c_shear,
            c_roll,
            c_twist,
        }
    }
}

/// A symmetric 3×3 matrix as its six independent entries (xx, yy, zz, xy, xz, yz).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
struct Sym3([f64; 6]);

impl Sym3 {
    /// self += c n nᵀ.
    fn add_outer(&mut self, c: f64, n: &Vec3) {
        let m = &mut self.0;
        m[0] += c * n.x * n.x;
        m[1] += c * n.y * n.y;
        m[2] += c * n.z * n.z;
        m[3] += c * n.x * n.y;
        m[4] += c * n.x * n.z;
        m[5] += c * n.y * n.z;
    }
    fn get(&self, r: usize, k: usize) -> f64 {
        let m = &self.0;
        match (r.min(k), r.max(k)) {
            (0, 0) => m[0],
            (1, 1) => m[1],
            (2, 2) => m[2],
            (0, 1) => m[3],
            (0, 2) => m[4],
            _ => m[5],
        }
    }
}

/// One body's self-coupling block D (6×6, translation then rotation), accumulated in the
/// compact form the pair contributions share:
///
/// ```text
///   D = [ S I − N        [w]×            ]
///       [ −[w]×          R I − Q         ]
/// ```
///
/// with S = Σ c_shear, N = Σ c_shear nnᵀ, w = Σ ∓ c_shear r n (− for the pair's body 1),
/// R = Σ (c_shear r² + c_roll), Q = Σ (c_shear r² + c_roll − c_twist) nnᵀ.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SelfBlock {
    s: f64,
    n: Sym3,
    w: Vec3,
    r: f64,
    q: Sym3,
}

impl SelfBlock {
    /// Add the contribution of a pair with `normal` to the body that is its body 1 (`first`)
    /// or body 2, whose lever (radius) is `arm`.
    pub fn add(&mut self, c: &PairCoupling, normal: &Vec3, arm: f64, first: bool) {
        let sign = if first { -1. } else { 1. };
        let rot = c.c_shear * arm * arm + c.c_roll;
        self.s += c.c_shear;
        self.n.add_outer(c.c_shear, normal);
        self.w += *normal * (sign * c.c_shear * arm);
        self.r += rot;
        self.q.add_outer(rot - c.c_twist, normal);
    }

    /// The dense 6×6 matrix D.
    pub fn dense(&self) -> [[f64; 6]; 6] {
        let mut d = [[0.; 6]; 6];
        let w = [self.w.x, self.w.y, self.w.z];
        let cross = [[0., -w[2], w[1]], [w[2], 0., -w[0]], [-w[1], w[0], 0.]];
        for r in 0..3 {
            for k in 0..3 {
                let id = if r == k { 1. } else { 0. };
                d[r][k] = self.s * id - self.n.get(r, k);
                d[r][3 + k] = cross[r][k];
                d[3 + r][k] = -cross[r][k];
                d[3 + r][3 + k] = self.r * id - self.q.get(r, k);
            }
        }
        d
    }

    /// Solve (M + 2 dt D) Δ = M Δ_explicit for one body of mass `m` and inertia `inertia`;
    /// returns (Δv, Δω). `dv`, `dw` are the explicit increments.
    pub fn solve(&self, m: f64, inertia: f64, dt: f64, dv: Vec3, dw: Vec3) -> (Vec3, Vec3) {
        if self.s == 0. && self.r == 0. {
            return (dv, dw);
        }
        let d = self.dense();
        let mut a = nalgebra::Matrix6::<f64>::zeros();
        for r in 0..6 {
            for k in 0..6 {
                a[(r, k)] = 2. * dt * d[r][k];
            }
        }
        for r in 0..3 {
            a[(r, r)] += m;
            a[(3 + r, 3 + r)] += inertia;
        }
        let rhs = nalgebra::Vector6::new(
            m * dv.x,
            m * dv.y,
            m * dv.z,
            inertia * dw.x,
            inertia * dw.y,
            inertia * dw.z,
        );
        // M + 2 dt D is symmetric positive definite (D ≥ 0); Cholesky cannot fail unless the
        // input is not finite, in which case the explicit increment goes through unchanged and
        // the blow-up is reported downstream.
        match a.cholesky() {
            Some(ch) => {
                let x = ch.solve(&rhs);
                (Vec3::new(x[0], x[1], x[2]), Vec3::new(x[3], x[4], x[5]))
            }
            None => (dv, dw),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const ARM1: f64 = 1.1;
    const ARM2: f64 = 0.9;

    fn pair() -> PairCoupling {
        PairCoupling {
            c_shear: 0.7,
            c_roll: 3.0,
            c_twist: 0.2,
        }
    }

    /// The blocks are the diagonal blocks of K = Bᵀ c B: check against K built from B, and
    /// that K ≤ 2 (D₁ ⊕ D₂) (the stability argument of the module docs).
    #[test]
    fn blocks_are_the_diagonal_of_the_pair_jacobian_and_bound_it() {
        let n = Vec3::new(0.48, -0.6, 0.64);
        let c = pair();
        let nv = nalgebra::Vector3::new(n.x, n.y, n.z);
        let proj = nalgebra::Matrix3::identity() - nv * nv.transpose();
        let cross = nv.cross_matrix();
        // Relative tangential velocity: −P v₁ + r₁[n]× ω₁ + P v₂ + r₂[n]× ω₂.
        let mut b = nalgebra::SMatrix::<f64, 3, 12>::zeros();
        b.fixed_view_mut::<3, 3>(0, 0).copy_from(&(-proj));
        b.fixed_view_mut::<3, 3>(0, 3).copy_from(&(cross * ARM1));
        b.fixed_view_mut::<3, 3>(0, 6).copy_from(&proj);
        b.fixed_view_mut::<3, 3>(0, 9).copy_from(&(cross * ARM2));
        // Relative angular velocity ω₂ − ω₁, split into roll and twist parts.
        let mut w = nalgebra::SMatrix::<f64, 3, 12>::zeros();
        w.fixed_view_mut::<3, 3>(0, 3)
            .copy_from(&(-nalgebra::Matrix3::identity()));
        w.fixed_view_mut::<3, 3>(0, 9)
            .copy_from(&nalgebra::Matrix3::identity());
        let visc = proj * c.c_roll + nv * nv.transpose() * c.c_twist;
        let k = b.transpose() * b * c.c_shear + w.transpose() * visc * w;
        let (mut d1, mut d2) = (SelfBlock::default(), SelfBlock::default());
        d1.add(&c, &n, ARM1, true);
        d2.add(&c, &n, ARM2, false);
        let (d1, d2) = (d1.dense(), d2.dense());
        let mut dd = nalgebra::SMatrix::<f64, 12, 12>::zeros();
        for r in 0..6 {
            for q in 0..6 {
                assert!((d1[r][q] - k[(r, q)]).abs() < 1e-14, "body 1 ({r},{q})");
                assert!(
                    (d2[r][q] - k[(6 + r, 6 + q)]).abs() < 1e-14,
                    "body 2 ({r},{q})"
                );
                assert_eq!(d1[r][q], d1[q][r]);
                dd[(r, q)] = d1[r][q];
                dd[(6 + r, 6 + q)] = d2[r][q];
            }
        }
        let gap = dd * 2. - k;
        let min_eig = gap.symmetric_eigenvalues().min();
        assert!(min_eig > -1e-12, "2D - K has eigenvalue {min_eig}");
    }

    /// A sphere spinning against a much heavier, fixed neighbour through a very stiff roll
    /// dashpot: the explicit update overshoots and grows, the implicit one decays monotonically.
    #[test]
    fn stiff_roll_relaxes_monotonically() {
        let c = PairCoupling {
            c_shear: 0.,
            c_roll: 50.,
            c_twist: 0.,
        };
        let mut d = SelfBlock::default();
        d.add(&c, &Vec3::new(1., 0., 0.), 1., true);
        let (inertia, dt) = (1.0, 1.0); // dt c / I = 50: explicit factor 1 − 50
        let mut w = Vec3::new(0., 0., 1.);
        for _ in 0..20 {
            let torque = w * (-c.c_roll);
            let (_, dw) = d.solve(1.0, inertia, dt, Vec3::zeros(), torque * (dt / inertia));
            let next = w + dw;
            assert!(next.z >= 0. && next.z < w.z);
            w = next;
        }
        assert!(w.z < 1e-5);
    }
}
