//! The lubricated soft contact of Chèvremont, Bodiguel & Chareyre (2020), as YADE 2023.02a
//! implements it in `pkg/dem/Lubrication.cpp`:
//!
//! * [`PairParams::from_materials`] — `Ip2_FrictMat_FrictMat_LubricationPhys::go`: stiffnesses,
//!   friction, mean radius and the normal lubrication coefficient of one pair;
//! * [`LubricationLaw::apply`] — `Law2_ScGeom_ImplicitLubricationPhys::go`: the gap ODE of the
//!   normal direction solved by one of four `resolution` methods ([`normal`]), the visco-elastic
//!   tangential force with Coulomb slip and the roll and twist lubrication torques
//!   ([`tangential`]).
//! * [`LubricationLaw::apply_with`] — the same step with the terms a scene can leave out
//!   (tangential force, roll, twist, friction, fluid) switched at compile time ([`terms`]); the
//!   engine's scene-minimal kernels ([`crate::engine::kernel`]) are built from it, and `apply`
//!   is the full kernel they are tested against, bit for bit;
//! * [`batch`] — the law's stages of resolution 0 over 32 pairs at once.
//!
//! The law reads the pair's geometry as plain data ([`ScGeom`], filled by the engine's geometry
//! stage) and never looks at the bodies: nothing in this module imports the engine.
//!
//! Units are those of the input (SI in YADE's docs): lengths m, forces N, viscosity Pa·s.
//! The state of one pair between steps is [`LubricationState`] (YADE's `LubricationPhys`).
//!
//! Floating-point expressions are written in the order YADE evaluates them, so that results agree
//! to the last bits; where an operation looks odd, it is because YADE does it that way.

pub mod batch;
pub mod formulas;
pub mod geometry;
pub mod libm_log;
pub mod normal;
pub mod tangential;
pub mod terms;

pub use geometry::ScGeom;
use terms::{RunTime, Switches};

use crate::error::LawError;
use crate::vec3::Vec3;

/// A `FrictMat` material: the properties a sphere carries.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Material {
    /// Young's modulus E \[Pa\].
    pub young: f64,
    /// Poisson ratio ν [-]; in this law it scales the tangential stiffness, ks = ν kn.
    pub poisson: f64,
    /// Density ρ [kg/m³].
    pub density: f64,
    /// Friction angle \[rad\]; the pair uses μ = tan(min angle).
    pub friction_angle: f64,
}

impl Default for Material {
    /// YADE's `FrictMat` defaults.
    fn default() -> Self {
        Self {
            young: 1e9,
            poisson: 0.25,
            density: 1000.0,
            friction_angle: 0.5,
        }
    }
}

/// Attributes of `Ip2_FrictMat_FrictMat_LubricationPhys`.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct FluidParams {
    /// Fluid viscosity η₀ [Pa·s]; 0 makes a dry contact.
    pub eta: f64,
    /// Roughness ε: asperity height as a fraction of the mean radius [-].
    pub eps: f64,
    /// Asperity stiffness as a multiple of kn [-] (used by resolution 0 only).
    pub keps: f64,
}

impl Default for FluidParams {
    fn default() -> Self {
        Self {
            eta: 1.0,
            eps: 1e-3,
            keps: 1.0,
        }
    }
}

/// Parameters of one pair, fixed when its interaction is created.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PairParams {
    /// Normal stiffness kn = 2 E₁R₁E₂R₂/(E₁R₁ + E₂R₂) [N/m].
    pub kn: f64,
    /// Tangential stiffness ks = 2 E₁R₁ν₁E₂R₂ν₂/(E₁R₁ν₁ + E₂R₂ν₂) [N/m].
    pub ks: f64,
    /// Asperity stiffness keps·kn [N/m].
    pub keps: f64,
    /// Friction coefficient μ = tan(min(friction angles)) [-].
    pub mum: f64,
    /// Mean radius a = (R₁ + R₂)/2 \[m\].
    pub a: f64,
    /// Normal lubrication coefficient ν_n = π η a² [N·s]; the force is 3/2 ν_n u̇/u.
    pub nun: f64,
    /// Viscosity η [Pa·s].
    pub eta: f64,
    /// Roughness ε [-].
    pub eps: f64,
    /// ln a, cached (the torques use ln a − ln u).
    pub ln_a: f64,
}

impl PairParams {
    /// Mirrors `Ip2_FrictMat_FrictMat_LubricationPhys::go` (YADE `pkg/dem/Lubrication.cpp`;
    /// its Hertz coefficient `kno` is left out: the law never reads it).
    pub fn from_materials(
        m1: &Material,
        r1: f64,
        m2: &Material,
        r2: f64,
        fluid: &FluidParams,
    ) -> Self {
        let (ea, eb, va, vb) = (m1.young, m2.young, m1.poisson, m2.poisson);
        let (da, db) = (r1, r2);
        let kn = 2. * ea * da * eb * db / (ea * da + eb * db);
        #[cfg(feature = "mutants")]
        let kn = if crate::mutants::is("kn_1e-12") {
            kn * (1. + 1e-12)
        } else {
            kn
        };
        let ks = 2. * ea * da * va * eb * db * vb / (ea * da * va + eb * db * vb);
        let a = (da + db) / 2.;
        Self {
            kn,
            ks,
            keps: kn * fluid.keps,
            mum: m1.friction_angle.min(m2.friction_angle).tan(),
            a,
            nun: std::f64::consts::PI * fluid.eta * a * a,
            eta: fluid.eta,
            eps: fluid.eps,
            ln_a: a.ln(),
        }
    }

    /// What an interaction keeps of them ([`StoredParams`]).
    pub fn stored(&self) -> StoredParams {
        StoredParams {
            kn: self.kn,
            ks: self.ks,
            ln_a: self.ln_a,
        }
    }

    /// The parameters of a pair of spheres of one material, from what its interaction keeps:
    /// bit for bit those of [`PairParams::from_materials`] (the same operations on the same
    /// numbers).
    #[inline]
    pub fn of_pair(stored: &StoredParams, r1: f64, r2: f64, shared: &SharedParams) -> Self {
        let a = (r1 + r2) / 2.;
        Self {
            kn: stored.kn,
            ks: stored.ks,
            keps: stored.kn * shared.keps,
            mum: shared.mum,
            a,
            nun: std::f64::consts::PI * shared.eta * a * a,
            eta: shared.eta,
            eps: shared.eps,
            ln_a: stored.ln_a,
        }
    }
}

/// The part of a pair's parameters an interaction keeps in its record: those that cost a
/// division or a logarithm to make. The rest follows from the radii and [`SharedParams`]
/// ([`PairParams::of_pair`]); a leaner record is less memory to stream every step.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct StoredParams {
    /// Normal stiffness kn [N/m].
    pub kn: f64,
    /// Tangential stiffness ks [N/m].
    pub ks: f64,
    /// ln a [-].
    pub ln_a: f64,
}

impl StoredParams {
    /// For spheres of radii `r1`, `r2` and one material (Ip2, as [`PairParams::from_materials`]).
    pub fn of(material: &Material, r1: f64, r2: f64, fluid: &FluidParams) -> Self {
        PairParams::from_materials(material, r1, material, r2, fluid).stored()
    }
}

/// The pair parameters every pair of one material and fluid shares.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SharedParams {
    /// Asperity stiffness as a multiple of kn [-].
    pub keps: f64,
    /// Friction coefficient μ = tan(friction angle) [-].
    pub mum: f64,
    /// Viscosity η [Pa·s].
    pub eta: f64,
    /// Roughness ε [-].
    pub eps: f64,
}

impl SharedParams {
    /// Of `material` in `fluid`.
    pub fn new(material: &Material, fluid: &FluidParams) -> Self {
        Self {
            keps: fluid.keps,
            // from_materials' min of the two angles, with both the same (a NaN angle too).
            mum: material.friction_angle.min(material.friction_angle).tan(),
            eta: fluid.eta,
            eps: fluid.eps,
        }
    }
}

/// How the gap equation of the normal direction is integrated (`Law2::resolution`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum Resolution {
    /// 0: exact θ-method on u, with sub-stepping, backward-Euler fallback and contact switching.
    Exact = 0,
    /// 1: Newton–Raphson on δ = ln(u/a), dimensionless.
    NewtonRaphson = 1,
    /// 2: dichotomy on δ = ln(u/a), dimensionless.
    Dichotomy = 2,
    /// 3: exact dimensionless solution with contact prediction.
    ExactAdim = 3,
}

impl Resolution {
    /// The method with YADE's number, if it exists.
    pub fn from_index(i: i64) -> Option<Self> {
        match i {
            0 => Some(Self::Exact),
            1 => Some(Self::NewtonRaphson),
            2 => Some(Self::Dichotomy),
            3 => Some(Self::ExactAdim),
            _ => None,
        }
    }
    /// Whether the shear force and torques use the δ = ln(u/a) formulas.
    pub fn uses_log_gap(self) -> bool {
        matches!(self, Self::NewtonRaphson | Self::Dichotomy)
    }
}

/// Attributes of `Law2_ScGeom_ImplicitLubricationPhys`.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct LubricationLaw {
    /// Normal resolution method.
    pub resolution: Resolution,
    /// θ of the θ-method (1 backward Euler, 0.5 trapezoidal).
    pub theta: f64,
    /// Largest sub-stepping depth: the smallest sub-step is dt/2^max_sub_steps.
    pub max_sub_steps: i32,
    /// Residual tolerance of resolutions 1 and 2.
    pub solution_tol: f64,
    /// Iteration cap of resolutions 1 and 2.
    pub max_iter: i32,
    /// Gap beyond which (in units of a) an interaction ends, unless it is still elastically loaded.
    pub max_dist: f64,
    /// `activateTangencialLubrication`: compute the tangential force at all.
    pub tangential: bool,
    /// `activateTwistLubrication`.
    pub twist: bool,
    /// `activateRollLubrication`.
    pub roll: bool,
}

impl Default for LubricationLaw {
    fn default() -> Self {
        Self {
            resolution: Resolution::Exact,
            theta: 0.55,
            max_sub_steps: 4,
            solution_tol: 1e-8,
            max_iter: 30,
            max_dist: 2.0,
            tangential: true,
            twist: true,
            roll: true,
        }
    }
}

/// Counts of the situations in which YADE prints a warning or an error, per interaction.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct LawEvents {
    /// Resolution 0 fell back to backward Euler ("minimal sub-step reached").
    pub min_sub_step: u64,
    /// Resolution 0 kept the second root ("root 1 was used").
    pub second_root: u64,
    /// Resolution 0 found a zero gap ("nul gap found").
    pub null_gap: u64,
    /// Resolution 1 returned at its deepest sub-step ("Max Substepping reach").
    pub max_substepping: u64,
    /// Resolution 2 ended at its iteration cap.
    pub max_iter: u64,
    /// Resolutions 1–2 started with a negative gap ("phys->u < 0 at starting point").
    pub negative_start: u64,
    /// Resolutions 1–3 with keps ≠ 1 ("keps!=1 not implemented for resolution>0").
    pub keps_ignored: u64,
    /// Shear force and torques skipped because u ≤ 0 with a fluid ("Gap is negative or null").
    pub negative_gap: u64,
    /// The normal resolution ended on u = 0 exactly ("NULL GAP ON id1 id2").
    pub zero_gap: u64,
}

impl LawEvents {
    /// Add another set of counts.
    pub fn add(&mut self, o: &LawEvents) {
        self.min_sub_step += o.min_sub_step;
        self.second_root += o.second_root;
        self.null_gap += o.null_gap;
        self.max_substepping += o.max_substepping;
        self.max_iter += o.max_iter;
        self.negative_start += o.negative_start;
        self.keps_ignored += o.keps_ignored;
        self.negative_gap += o.negative_gap;
        self.zero_gap += o.zero_gap;
    }

    /// One line per non-zero count, with YADE's wording.
    pub fn report(&self) -> Vec<String> {
        let items = [
            (
                self.min_sub_step,
                "minimal sub-step reached (backward Euler used)",
            ),
            (self.second_root, "root 1 was used"),
            (self.null_gap, "nul gap found"),
            (self.max_substepping, "Max Substepping reach (resolution 1)"),
            (self.max_iter, "Max iteration reach (resolution 2)"),
            (self.negative_start, "phys->u < 0 at starting point"),
            (
                self.keps_ignored,
                "keps!=1 not implemented for resolution>0",
            ),
            (
                self.negative_gap,
                "gap is negative or null: shear force and torques skipped",
            ),
            (
                self.zero_gap,
                "NULL GAP (u = 0 after the normal resolution)",
            ),
        ];
        items
            .iter()
            .filter(|(n, _)| *n > 0)
            .map(|(n, what)| format!("{what}: {n} time(s)"))
            .collect()
    }
}

/// Per-pair state carried from step to step (YADE's `LubricationPhys`), plus this step's outputs:
/// first what the law reads back ([`PairHistory`]), then the outputs only observers read
/// ([`PairObservables`]: the normal force and the parts of the force for the stress
/// decomposition, the deflection and the damping coefficients), which the batch step leaves
/// unwritten on steps nobody observes ([`crate::engine::simulation::Simulation::observe_parts`]). The engine
/// stores the two parts apart.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[repr(C)]
pub struct LubricationState {
    /// Gap u between the (undeformed-minus-deflection) surfaces at the end of the step \[m\];
    /// −1 marks an interaction that has not been integrated yet.
    pub u: f64,
    /// Undeformed gap un of the previous step \[m\] (resolution 0).
    pub prev_un: f64,
    /// Resolution-dependent memory of u̇ for the θ-method.
    pub prev_dot_u: f64,
    /// δ = ln(u/a) (resolutions 1 and 2).
    pub delta: f64,
    /// Tangential force on body 1 \[N\].
    pub shear_force: Vec3,
    /// The surfaces touch through their asperities: u < 2εa.
    pub contact: bool,
    /// The tangential contact force is at the Coulomb limit.
    pub slip: bool,
    /// Surface deflection ue = un − u \[m\].
    pub ue: f64,
    /// Normal force on body 1 \[N\].
    pub normal_force: Vec3,
    /// The asperity-contact part of the normal force \[N\].
    pub normal_contact_force: Vec3,
    /// Its lubrication part \[N\].
    pub normal_lubrication_force: Vec3,
    /// The contact part of the tangential force \[N\].
    pub shear_contact_force: Vec3,
    /// Its lubrication part \[N\].
    pub shear_lubrication_force: Vec3,
    /// Normal damping coefficient 3/2 ν_n/u [N·s/m] (output only).
    pub cn: f64,
    /// Tangential damping coefficient ν_t [N·s/m] (output only).
    pub cs: f64,
}

impl LubricationState {
    /// The state of a freshly created interaction (`u = -1`, `prevDotU = 0`).
    pub fn new() -> Self {
        Self {
            u: -1.0,
            ue: 0.0,
            prev_un: 0.0,
            prev_dot_u: 0.0,
            delta: 0.0,
            contact: false,
            slip: false,
            normal_force: Vec3::zeros(),
            normal_contact_force: Vec3::zeros(),
            normal_lubrication_force: Vec3::zeros(),
            shear_force: Vec3::zeros(),
            shear_contact_force: Vec3::zeros(),
            shear_lubrication_force: Vec3::zeros(),
            cn: 0.0,
            cs: 0.0,
        }
    }
}

impl Default for LubricationState {
    fn default() -> Self {
        Self::new()
    }
}

/// The part of a [`LubricationState`] the law reads back on the next step: what an
/// interaction of the many-body engine carries in its record ([`crate::engine::interactions`]).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[repr(C)]
pub struct PairHistory {
    /// Gap u at the end of the step \[m\]; −1: not integrated yet.
    pub u: f64,
    /// Undeformed gap un of the previous step \[m\] (resolution 0).
    pub prev_un: f64,
    /// Resolution-dependent memory of u̇ for the θ-method.
    pub prev_dot_u: f64,
    /// δ = ln(u/a) (resolutions 1 and 2).
    pub delta: f64,
    /// Tangential force on body 1 \[N\].
    pub shear_force: Vec3,
    /// The surfaces touch through their asperities.
    pub contact: bool,
    /// The tangential contact force is at the Coulomb limit.
    pub slip: bool,
}

/// The part of a [`LubricationState`] only observers read (the stress decomposition, the time
/// stepper, the implicit integrator): the engine keeps it in an array of its own beside the
/// interaction records, so that a step nobody observes streams half the bytes per pair.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[repr(C)]
pub struct PairObservables {
    /// Surface deflection ue = un − u \[m\].
    pub ue: f64,
    /// Normal force on body 1 \[N\].
    pub normal_force: Vec3,
    /// The asperity-contact part of the normal force \[N\].
    pub normal_contact_force: Vec3,
    /// Its lubrication part \[N\].
    pub normal_lubrication_force: Vec3,
    /// The contact part of the tangential force \[N\].
    pub shear_contact_force: Vec3,
    /// Its lubrication part \[N\].
    pub shear_lubrication_force: Vec3,
    /// Normal damping coefficient 3/2 ν_n/u [N·s/m].
    pub cn: f64,
    /// Tangential damping coefficient ν_t [N·s/m].
    pub cs: f64,
}

impl PairHistory {
    /// A freshly created interaction's ([`LubricationState::new`]).
    pub fn new() -> Self {
        LubricationState::new().split().0
    }
}

impl Default for PairHistory {
    fn default() -> Self {
        Self::new()
    }
}

impl Default for PairObservables {
    fn default() -> Self {
        LubricationState::new().split().1
    }
}

impl LubricationState {
    /// The state as its two parts.
    pub fn split(&self) -> (PairHistory, PairObservables) {
        (
            PairHistory {
                u: self.u,
                prev_un: self.prev_un,
                prev_dot_u: self.prev_dot_u,
                delta: self.delta,
                shear_force: self.shear_force,
                contact: self.contact,
                slip: self.slip,
            },
            PairObservables {
                ue: self.ue,
                normal_force: self.normal_force,
                normal_contact_force: self.normal_contact_force,
                normal_lubrication_force: self.normal_lubrication_force,
                shear_contact_force: self.shear_contact_force,
                shear_lubrication_force: self.shear_lubrication_force,
                cn: self.cn,
                cs: self.cs,
            },
        )
    }

    /// The state from its two parts.
    pub fn join(h: &PairHistory, o: &PairObservables) -> Self {
        Self {
            u: h.u,
            prev_un: h.prev_un,
            prev_dot_u: h.prev_dot_u,
            delta: h.delta,
            shear_force: h.shear_force,
            contact: h.contact,
            slip: h.slip,
            ue: o.ue,
            normal_force: o.normal_force,
            normal_contact_force: o.normal_contact_force,
            normal_lubrication_force: o.normal_lubrication_force,
            shear_contact_force: o.shear_contact_force,
            shear_lubrication_force: o.shear_lubrication_force,
            cn: o.cn,
            cs: o.cs,
        }
    }
}

/// What one application of the law produced.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum LawOutcome {
    /// Forces and torques on both bodies (force on body 2 is `-force1`).
    Applied {
        /// Total force on body 1 \[N\].
        force1: Vec3,
        /// Torque on body 1 [N·m].
        torque1: Vec3,
        /// Torque on body 2 [N·m].
        torque2: Vec3,
    },
    /// The interaction ends (gap beyond `max_dist·a` and not elastically held); nothing applied.
    Ended,
}

impl LubricationLaw {
    /// Mirrors `Law2_ScGeom_ImplicitLubricationPhys::go`: one step of one pair, from its
    /// geometry and relative motion ([`ScGeom`]), its parameters and its state (updated).
    ///
    /// Every term is switched at run time from `self` and `params` ([`RunTime`]): this is the
    /// full kernel, the reference that the scene-minimal kernels are tested against.
    pub fn apply(
        &self,
        params: &PairParams,
        state: &mut LubricationState,
        geom: &ScGeom,
        dt: f64,
        events: &mut LawEvents,
    ) -> Result<LawOutcome, LawError> {
        self.apply_with(RunTime, params, state, (geom, dt), events)
    }

    /// The same step with the terms that `sw` computes ([`terms`]): [`RunTime`] for the full
    /// kernel, [`terms::Compiled`] for a scene-minimal one. The normal step is the same for all;
    /// the tangential force and the torques follow the switches.
    #[inline(always)]
    pub fn apply_with<S: Switches>(
        &self,
        sw: S,
        params: &PairParams,
        state: &mut LubricationState,
        (geom, dt): (&ScGeom, f64),
        events: &mut LawEvents,
    ) -> Result<LawOutcome, LawError> {
        if !self.normal_step(params, state, geom, dt, events)? {
            return Ok(LawOutcome::Ended);
        }
        let (torque1, torque2) =
            self.shear_force_and_torques(sw, params, state, (geom, dt), events);
        Ok(LawOutcome::Applied {
            force1: state.normal_force + state.shear_force,
            torque1,
            torque2,
        })
    }

    /// The first part of `Law2_ScGeom_ImplicitLubricationPhys::go`, up to the tangential
    /// force: the end of the interaction beyond MaxDist, the start of a new one, and the normal
    /// resolution. Returns `false` when the interaction ends (nothing else is then done).
    /// Shared by the full kernel and every scene-minimal kernel: no term is optional here.
    #[inline]
    fn normal_step(
        &self,
        params: &PairParams,
        state: &mut LubricationState,
        geom: &ScGeom,
        dt: f64,
        events: &mut LawEvents,
    ) -> Result<bool, LawError> {
        let a = geom.mean_radius();
        let gap = -geom.penetration_depth;

        // An interaction ends beyond MaxDist unless it is still elastically held (u > 0.99 un).
        if gap > self.max_dist * a && state.u > -0.99 * geom.penetration_depth {
            return Ok(false);
        }
        let mut is_new = false;
        if state.u == -1. {
            state.u = gap;
            is_new = true;
        }
        state.normal_force = Vec3::zeros();
        state.normal_contact_force = Vec3::zeros();
        state.normal_lubrication_force = Vec3::zeros();

        if params.keps != params.kn && self.resolution != Resolution::Exact {
            events.keps_ignored += 1;
        }
        let step = normal::NormalStep {
            law: self,
            p: params,
            geom,
            dt,
            is_new,
        };
        // The dimensionless resolutions need a fluid; without one (ν_n ≤ 0) YADE runs
        // resolution 0 (`!(ν_n ≤ 0)`: a NaN ν_n keeps the method asked for).
        #[allow(clippy::neg_cmp_op_on_partial_ord)]
        let with_fluid = !(params.nun <= 0.);
        match self.resolution {
            Resolution::NewtonRaphson | Resolution::Dichotomy if with_fluid => {
                step.log_gap(state, events)?
            }
            Resolution::ExactAdim if with_fluid => step.exact_adim(state),
            _ => step.exact(state, events)?,
        }
        if state.u == 0. {
            events.zero_gap += 1;
        }
        Ok(true)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        /// What an interaction keeps, with the shared parameters, gives back every pair
        /// parameter bit for bit.
        #[test]
        fn of_pair_rebuilds_from_materials_exactly(
            r1 in 1e-6f64..1e3,
            r2 in 1e-6f64..1e3,
            young in 1e-3f64..1e12,
            poisson in 0.0f64..0.49,
            friction_angle in 0.0f64..1.5,
            eta in 0.0f64..1e3,
            eps in 0.0f64..0.1,
            keps in 0.0f64..1e6,
        ) {
            let m = Material { young, poisson, density: 1.0, friction_angle };
            let fluid = FluidParams { eta, eps, keps };
            let full = PairParams::from_materials(&m, r1, &m, r2, &fluid);
            let rebuilt = PairParams::of_pair(&full.stored(), r1, r2, &SharedParams::new(&m, &fluid));
            let bits = |p: &PairParams| {
                [p.kn, p.ks, p.keps, p.mum, p.a, p.nun, p.eta, p.eps, p.ln_a].map(f64::to_bits)
            };
            prop_assert_eq!(bits(&full), bits(&rebuilt));
        }
    }
}
