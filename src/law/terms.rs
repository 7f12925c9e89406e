//! The optional terms of the law, and the switches one pair step reads them through.
//!
//! A scene can leave out the tangential force (`activateTangencialLubrication`), the roll and
//! twist lubrication torques (`activateRollLubrication`, `activateTwistLubrication`), friction
//! (μ = 0) and the fluid (η = 0), all attributes of `Law2_ScGeom_ImplicitLubricationPhys` and
//! `Ip2_FrictMat_FrictMat_LubricationPhys` (YADE `pkg/dem/Lubrication.cpp`). The law's step is
//! written once, generic over [`Switches`]: [`RunTime`] reads every switch from the law's
//! settings and the pair's parameters as YADE does (the full kernel, the port the YADE
//! references check); [`Compiled`] fixes them at compile time, so that a term the scene does not
//! use costs nothing (the scene-minimal kernels of [`crate::engine::kernel`]). The two perform
//! the same floating-point operations in the same order where a term is on.

use super::{FluidParams, LubricationLaw, Material, PairParams};

/// The optional terms of the law, as one kernel has them compiled in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Terms {
    /// The tangential force (Maxwell element of ks and ν_t), `activateTangencialLubrication`.
    pub tangential: bool,
    /// The roll lubrication torque, `activateRollLubrication` with η > 0.
    pub roll: bool,
    /// The twist lubrication torque, `activateTwistLubrication` with η > 0.
    pub twist: bool,
    /// The Coulomb cap of the tangential contact force with μ ≠ +0 (only with `tangential`).
    pub friction: bool,
    /// A fluid, η > 0; `false`: a dry contact, η ≤ 0.
    pub fluid: bool,
}

impl Terms {
    /// Every term on: a frictional contact in a fluid with all three lubrication switches.
    pub const ALL: Terms = Terms {
        tangential: true,
        roll: true,
        twist: true,
        friction: true,
        fluid: true,
    };

    /// The terms a scene uses, from the law's switches, the fluid's viscosity and the material's
    /// friction angle (one material for every sphere, as a [`crate::engine::simulation::Simulation`] has it);
    /// `None` where no specialised kernel applies (η is NaN: the full kernel then runs).
    ///
    /// The pair's friction coefficient is μ = tan(min(φ₁, φ₂)) (`Ip2_FrictMat_FrictMat_
    /// LubricationPhys`); the kernel is frictionless only when μ is exactly +0, because the full
    /// kernel's cap is |F_n,c| · max(μ, 0), whose sign of zero (μ = −0) could differ.
    pub fn of_scene(
        law: &LubricationLaw,
        fluid: &FluidParams,
        material: &Material,
    ) -> Option<Self> {
        Self::of_materials(law, fluid, std::slice::from_ref(material))
    }

    /// The terms a scene of several materials uses (per-body materials,
    /// [`crate::engine::materials`]): as [`Terms::of_scene`], with friction on when the
    /// friction coefficient of any pair of the materials (a material with itself included) is
    /// not exactly +0. With one material, [`Terms::of_scene`]'s.
    pub fn of_materials(
        law: &LubricationLaw,
        fluid: &FluidParams,
        materials: &[Material],
    ) -> Option<Self> {
        let with_fluid = if fluid.eta > 0. {
            true
        } else if fluid.eta <= 0. {
            false
        } else {
            return None;
        };
        let friction = materials.iter().any(|a| {
            materials.iter().any(|b| {
                let mu = a.friction_angle.min(b.friction_angle).tan();
                mu.to_bits() != 0f64.to_bits()
            })
        });
        Some(
            Terms {
                tangential: law.tangential,
                roll: law.roll,
                twist: law.twist,
                friction,
                fluid: with_fluid,
            }
            .normalised(),
        )
    }

    /// The same terms with the ones that cannot act switched off: roll and twist without a
    /// fluid, friction without the tangential force.
    pub fn normalised(self) -> Self {
        Terms {
            tangential: self.tangential,
            roll: self.roll && self.fluid,
            twist: self.twist && self.fluid,
            friction: self.friction && self.tangential,
            fluid: self.fluid,
        }
    }

    /// Whether any term makes a torque (tangential force at the contact point, roll, twist).
    pub fn any_torque(&self) -> bool {
        self.tangential || self.roll || self.twist
    }

    /// Every distinct kernel: the normalised combinations, in a fixed order (15 of them).
    pub fn all_kernels() -> Vec<Terms> {
        let mut out: Vec<Terms> = Vec::new();
        for bits in 0..32u32 {
            let t = Terms {
                tangential: bits & 1 != 0,
                roll: bits & 2 != 0,
                twist: bits & 4 != 0,
                friction: bits & 8 != 0,
                fluid: bits & 16 != 0,
            }
            .normalised();
            if !out.contains(&t) {
                out.push(t);
            }
        }
        out
    }

    /// A short name: the terms that are on, joined by `+` (`"none"` for none).
    pub fn name(&self) -> String {
        let names = [
            (self.tangential, "tangential"),
            (self.roll, "roll"),
            (self.twist, "twist"),
            (self.friction, "friction"),
            (self.fluid, "fluid"),
        ];
        let on: Vec<&str> = names.iter().filter(|(b, _)| *b).map(|(_, n)| *n).collect();
        if on.is_empty() {
            "none".into()
        } else {
            on.join("+")
        }
    }
}

/// How one pair step decides which terms to compute. Every method is a pure predicate of
/// the law's settings and the pair's parameters; the law's step reads them at the points where
/// YADE tests the same condition.
pub trait Switches: Copy {
    /// The tangential force is computed (else it is zero).
    fn tangential(self, law: &LubricationLaw) -> bool;
    /// The roll lubrication torque is applied.
    fn roll(self, law: &LubricationLaw, p: &PairParams) -> bool;
    /// The twist lubrication torque is applied.
    fn twist(self, law: &LubricationLaw, p: &PairParams) -> bool;
    /// The Coulomb cap μ |F_n,contact| is computed (else the cap is 0).
    fn friction(self) -> bool;
    /// There is a fluid: η > 0 (the dashpots and the logarithms of the gap).
    fn fluid(self, p: &PairParams) -> bool;
    /// With u ≤ 0 the tangential force and the torques are skipped (YADE's "gap is negative"
    /// early return, taken unless η ≤ 0).
    fn skips_closed_gap(self, p: &PairParams) -> bool;
    /// ln u is needed (by ν_t or by the torque coefficients).
    fn needs_ln_gap(self, law: &LubricationLaw, p: &PairParams) -> bool;
    /// Some term may make a torque; without any, the torques are zero and not computed.
    fn any_torque(self, law: &LubricationLaw, p: &PairParams) -> bool;
}

/// Every switch read at run time, as YADE does: the full kernel.
#[derive(Debug, Clone, Copy, Default)]
pub struct RunTime;

impl Switches for RunTime {
    #[inline(always)]
    fn tangential(self, law: &LubricationLaw) -> bool {
        law.tangential
    }
    #[inline(always)]
    fn roll(self, law: &LubricationLaw, p: &PairParams) -> bool {
        law.roll && p.eta > 0.
    }
    #[inline(always)]
    fn twist(self, law: &LubricationLaw, p: &PairParams) -> bool {
        law.twist && p.eta > 0.
    }
    #[inline(always)]
    fn friction(self) -> bool {
        true
    }
    #[inline(always)]
    fn fluid(self, p: &PairParams) -> bool {
        p.eta > 0.
    }
    #[inline(always)]
    #[allow(clippy::neg_cmp_op_on_partial_ord)]
    fn skips_closed_gap(self, p: &PairParams) -> bool {
        // `!(η ≤ 0)`, not `η > 0`: a NaN viscosity takes the early return, as in YADE.
        !(p.eta <= 0.)
    }
    #[inline(always)]
    fn needs_ln_gap(self, _law: &LubricationLaw, p: &PairParams) -> bool {
        p.eta > 0.
    }
    #[inline(always)]
    fn any_torque(self, _law: &LubricationLaw, _p: &PairParams) -> bool {
        // YADE always computes the torques (±0 without any term).
        true
    }
}

/// The switches fixed at compile time: `T` tangential, `R` roll, `W` twist, `F` friction,
/// `FL` fluid (as [`Terms::normalised`] leaves them; roll and twist act only with a fluid).
#[derive(Debug, Clone, Copy, Default)]
pub struct Compiled<const T: bool, const R: bool, const W: bool, const F: bool, const FL: bool>;

impl<const T: bool, const R: bool, const W: bool, const F: bool, const FL: bool> Switches
    for Compiled<T, R, W, F, FL>
{
    #[inline(always)]
    fn tangential(self, _law: &LubricationLaw) -> bool {
        T
    }
    #[inline(always)]
    fn roll(self, _law: &LubricationLaw, _p: &PairParams) -> bool {
        R && FL
    }
    #[inline(always)]
    fn twist(self, _law: &LubricationLaw, _p: &PairParams) -> bool {
        W && FL
    }
    #[inline(always)]
    fn friction(self) -> bool {
        F
    }
    #[inline(always)]
    fn fluid(self, _p: &PairParams) -> bool {
        FL
    }
    #[inline(always)]
    fn skips_closed_gap(self, _p: &PairParams) -> bool {
        FL
    }
    #[inline(always)]
    fn needs_ln_gap(self, _law: &LubricationLaw, _p: &PairParams) -> bool {
        FL && (T || R || W)
    }
    #[inline(always)]
    fn any_torque(self, _law: &LubricationLaw, _p: &PairParams) -> bool {
        T || (R && FL) || (W && FL)
    }
}
