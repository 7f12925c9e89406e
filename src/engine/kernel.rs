//! Scene-minimal kernels: one pair's step — the contact geometry (`Ig2_Sphere_Sphere_ScGeom::go`,
//! YADE `pkg/dem/Ig2_Sphere_Sphere_ScGeom.cpp`) then `Law2_ScGeom_ImplicitLubricationPhys::go`
//! (YADE `pkg/dem/Lubrication.cpp`) — compiled once for each combination of the terms a scene
//! can leave out, so that a term a scene does not use costs nothing.
//!
//! The terms ([`Terms`], [`crate::law::terms`]) and what each one costs when it is on:
//!
//! * **tangential** (`activateTangencialLubrication`): the Maxwell element of the contact spring
//!   ks and the tangential dashpot ν_t(u) = (π η / 2) [−2a + (2a + u) ln((2a + u)/u)]. It needs the
//!   shear increment and the two rotations of the tangent plane (`ScGeom::precompute`), ν_t (two
//!   logarithms) and the rotation of the previous tangential force into the current plane;
//! * **roll** (`activateRollLubrication`): C_roll = ν_n (3a/2 + 63u/500) ln(a/u) (ω₂ − ω₁)_⊥;
//! * **twist** (`activateTwistLubrication`): C_twist = ν_n u ln(a/u) (ω₂ − ω₁)_∥. Both torques
//!   need the split of the relative angular velocity and ln u;
//! * **friction**: the Coulomb cap μ |F_n,contact| of the tangential contact force. μ = 0
//!   (`friction_angle = 0`) makes the cap 0, known at compile time: a frictionless kernel skips
//!   the norm of the normal contact force;
//! * **fluid**: η > 0. A dry contact (η = 0) has no lubrication at all: no logarithms, ν_t = 0,
//!   and no roll or twist torque whatever the law's switches say (YADE gates both on η > 0).
//!
//! With none of tangential, roll and twist on, nothing makes a torque: the kernel writes zero
//! torques without computing the lever arm. The asperity contact (u < 2εa) cannot be left out
//! at load time — ε > 0 in every valid scene and whether a pair touches is known only as it
//! runs — so it is not a switch; nor is the normal resolution, a single well-predicted branch
//! per pair that the kernels take at run time exactly as the full kernel does.
//!
//! **Selection.** [`Kernel::select`] reads the law's switches, the fluid's η and the material's
//! friction angle once, when a [`crate::engine::simulation::Simulation`] is built from a scene or a snapshot,
//! and returns the kernel with exactly the terms the scene uses ([`Terms::of_scene`]). The
//! parallel pair loop then calls that one function for every interaction. Anything outside the
//! cases the kernels cover (η not a number) selects the full kernel. A scene of several
//! materials ([`crate::engine::materials`]) has friction compiled in when any pair of its
//! materials has μ ≠ +0 ([`Kernel::select_materials`]); its pairs of μ = 0 then go through the
//! cap as the full kernel takes them (μ · |F_n,contact| with μ = 0).
//!
//! **The full kernel** ([`Kernel::full`]) is [`geometry::sc_geom`] followed by
//! [`LubricationLaw::apply`], every term switched at run time: the port of YADE that the YADE
//! references check. A specialised kernel performs the same floating-point operations in the
//! same order with the branches that the scene makes dead removed at compile time (the law's
//! step is one generic function, [`LubricationLaw::apply_with`]), so its forces,
//! torques, states and warning counts have the same bits (`tests/kernels.rs`). Two exceptions,
//! both outside a physical run: the frictionless cap is +0 where YADE's 0 · |F_n,contact| would be
//! NaN (a non-finite contact force), and without any torque term the kernel's torques are +0
//! where the full kernel's are ±0 (a zero tangential force crossed with the normal); the per-body
//! sums, which start from +0, are the same bits either way.
//!
//! At most 15 kernels are compiled: with a fluid, tangential × roll × twist, and friction only
//! with tangential (12); dry, tangential with or without friction, or nothing (3). Each of the 12
//! with a fluid also has a batch step for resolution 0 ([`super::batch`]: the same operations
//! over 32 pairs at once, same bits), which the pair loop uses where [`Kernel::batch`] gives one.

use super::batch::{self, BatchStep};
use super::cell::PeriodicCell;
use super::geometry::{self, BodyMotion, ImageVelocity};
use crate::error::LawError;
use crate::law::terms::{Compiled, Terms};
use crate::law::{FluidParams, LawEvents, LawOutcome, LubricationLaw, LubricationState};
use crate::law::{Material, PairParams};
use crate::vec3::Vec3;

/// What the pair loop hands to a kernel for one interaction besides its history.
#[derive(Debug, Clone, Copy)]
pub struct PairInput<'a> {
    /// Positions, velocities and angular velocities of both bodies (the position of body 2
    /// is its interacting image's, x₂ + hSize·cellDist).
    pub motion: BodyMotion,
    /// Radius of body 1 \[m\].
    pub radius1: f64,
    /// Radius of body 2 \[m\].
    pub radius2: f64,
    /// The periodic cell (for the image shift of body 2 and its velocities).
    pub cell: &'a PeriodicCell,
    /// The image of body 2 (YADE `cellDist`).
    pub cell_dist: [i32; 3],
    /// Time step \[s\].
    pub dt: f64,
}

/// The signature of a kernel: the law's settings, the pair's input, its parameters, its state
/// and its previous normal (both updated), the warning counts.
pub type PairStep = fn(
    &LubricationLaw,
    &PairInput<'_>,
    &PairParams,
    &mut LubricationState,
    &mut Option<Vec3>,
    &mut LawEvents,
) -> Result<LawOutcome, LawError>;

/// The pair-step function a simulation runs, chosen once.
#[derive(Clone, Copy)]
pub struct Kernel {
    /// The terms compiled in; `None` for the full kernel.
    terms: Option<Terms>,
    step: PairStep,
    /// The same terms over a batch of pairs on the common path of resolution 0
    /// ([`super::batch`]); `None` for the full kernel and for a dry scene.
    batch: Option<BatchStep>,
}

impl std::fmt::Debug for Kernel {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Kernel({})", self.name())
    }
}

impl PartialEq for Kernel {
    /// Two kernels are the same when they have the same terms compiled in.
    fn eq(&self, other: &Self) -> bool {
        self.terms == other.terms
    }
}

impl Kernel {
    /// The full kernel: [`geometry::sc_geom`] then [`LubricationLaw::apply`], every term
    /// switched at run time.
    pub fn full() -> Self {
        Kernel {
            terms: None,
            step: full_step,
            batch: None,
        }
    }

    /// The kernel for a scene: the specialised one with the terms it uses, or the full one
    /// where none applies ([`Terms::of_scene`]).
    pub fn select(law: &LubricationLaw, fluid: &FluidParams, material: &Material) -> Self {
        match Terms::of_scene(law, fluid, material) {
            Some(t) => Self::specialised(t),
            None => Self::full(),
        }
    }

    /// The kernel for a scene of several materials ([`Terms::of_materials`]).
    pub fn select_materials(
        law: &LubricationLaw,
        fluid: &FluidParams,
        materials: &[Material],
    ) -> Self {
        match Terms::of_materials(law, fluid, materials) {
            Some(t) => Self::specialised(t),
            None => Self::full(),
        }
    }

    /// The kernel compiled with exactly `terms` (after [`Terms::normalised`]). It equals the
    /// full kernel only for a law, fluid and material whose [`Terms::of_scene`] are these.
    pub fn specialised(terms: Terms) -> Self {
        let t = terms.normalised();
        // (tangential, roll, twist, friction, fluid); the const parameters in the same order.
        let step: PairStep = match (t.tangential, t.roll, t.twist, t.friction, t.fluid) {
            (true, true, true, true, true) => step::<true, true, true, true, true>,
            (true, true, true, false, true) => step::<true, true, true, false, true>,
            (true, true, false, true, true) => step::<true, true, false, true, true>,
            (true, true, false, false, true) => step::<true, true, false, false, true>,
            (true, false, true, true, true) => step::<true, false, true, true, true>,
            (true, false, true, false, true) => step::<true, false, true, false, true>,
            (true, false, false, true, true) => step::<true, false, false, true, true>,
            (true, false, false, false, true) => step::<true, false, false, false, true>,
            (false, true, true, _, true) => step::<false, true, true, false, true>,
            (false, true, false, _, true) => step::<false, true, false, false, true>,
            (false, false, true, _, true) => step::<false, false, true, false, true>,
            (false, false, false, _, true) => step::<false, false, false, false, true>,
            (true, _, _, true, false) => step::<true, false, false, true, false>,
            (true, _, _, false, false) => step::<true, false, false, false, false>,
            (false, _, _, _, false) => step::<false, false, false, false, false>,
        };
        let batch = t
            .fluid
            .then(|| batch::select(t.tangential, t.roll, t.twist, t.friction));
        Kernel {
            terms: Some(t),
            step,
            batch,
        }
    }

    /// The batch step of the same terms, where there is one ([`super::batch`]).
    pub fn batch(&self) -> Option<BatchStep> {
        self.batch
    }

    /// The same kernel with its batch step compiled for the baseline instruction set whatever
    /// the processor has ([`batch::select_portable`]; for checking it).
    pub fn with_portable_batch(mut self) -> Self {
        if let (Some(t), Some(_)) = (self.terms, self.batch) {
            self.batch = Some(batch::select_portable(
                t.tangential,
                t.roll,
                t.twist,
                t.friction,
            ));
        }
        self
    }

    /// The same kernel without its batch step: every pair through [`Kernel::step`] (for
    /// checking the batch against it).
    pub fn without_batch(mut self) -> Self {
        self.batch = None;
        self
    }

    /// The terms compiled in; `None` for the full kernel.
    pub fn terms(&self) -> Option<Terms> {
        self.terms
    }

    /// `"full"`, or the terms of a specialised kernel ([`Terms::name`]).
    pub fn name(&self) -> String {
        match self.terms {
            Some(t) => t.name(),
            None => "full".into(),
        }
    }

    /// One step of one pair: its geometry, then the law. `normal` is the pair's normal of the
    /// last step (`None` for a new pair) and becomes this step's.
    #[inline]
    pub fn step(
        &self,
        law: &LubricationLaw,
        input: &PairInput<'_>,
        params: &PairParams,
        state: &mut LubricationState,
        normal: &mut Option<Vec3>,
        events: &mut LawEvents,
    ) -> Result<LawOutcome, LawError> {
        (self.step)(law, input, params, state, normal, events)
    }
}

/// The full kernel: [`geometry::sc_geom`] then [`LubricationLaw::apply`], every term at run
/// time.
fn full_step(
    law: &LubricationLaw,
    input: &PairInput<'_>,
    params: &PairParams,
    state: &mut LubricationState,
    normal: &mut Option<Vec3>,
    events: &mut LawEvents,
) -> Result<LawOutcome, LawError> {
    let (cell, cd) = (input.cell, &input.cell_dist);
    let image = ImageVelocity {
        for_shear: cell.shift_vel(cd),
        current: cell.shift_vel_current(cd),
    };
    let radii = (input.radius1, input.radius2);
    let geom = geometry::sc_geom(normal.as_ref(), &input.motion, radii, &image, input.dt);
    *normal = Some(geom.normal);
    law.apply(params, state, &geom, input.dt, events)
}

/// A specialised kernel: `T` tangential, `R` roll, `W` twist, `F` friction, `FL` fluid. The
/// same operations as [`full_step`] where the term is on, none where it is off: the geometry
/// without the tangent plane where there is no tangential force, then the law with the
/// switches compiled in ([`Compiled`]).
fn step<const T: bool, const R: bool, const W: bool, const F: bool, const FL: bool>(
    law: &LubricationLaw,
    input: &PairInput<'_>,
    params: &PairParams,
    state: &mut LubricationState,
    normal: &mut Option<Vec3>,
    events: &mut LawEvents,
) -> Result<LawOutcome, LawError> {
    let (cell, cd, m) = (input.cell, &input.cell_dist, &input.motion);
    let mut geom = geometry::normal_part(m, input.radius1, input.radius2);
    // The shear increment and the tangent-plane rotations serve the tangential force only.
    if T {
        geometry::tangent_plane(&mut geom, normal.as_ref(), m, &cell.shift_vel(cd), input.dt);
    }
    geom.normal_velocity = geometry::normal_velocity(&geom, m, &cell.shift_vel_current(cd));
    *normal = Some(geom.normal);
    let switches = Compiled::<T, R, W, F, FL>;
    law.apply_with(switches, params, state, (&geom, input.dt), events)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fifteen_distinct_kernels() {
        let all = Terms::all_kernels();
        assert_eq!(all.len(), 15);
        for t in &all {
            assert_eq!(Kernel::specialised(*t).terms(), Some(*t));
        }
    }

    #[test]
    fn names() {
        assert_eq!(Terms::ALL.name(), "tangential+roll+twist+friction+fluid");
        assert_eq!(Kernel::full().name(), "full");
        let dry = Terms {
            fluid: false,
            ..Terms::ALL
        }
        .normalised();
        assert_eq!(dry.name(), "tangential+friction");
    }
}
