//! The pair charts: the law of [`crate::law`] sampled on canonical pair motions ([`run_law`])
//! and compared with the continuous model it discretises ([`reference`](mod@reference)), as work-precision
//! diagrams ([`work_precision`]) and stability maps ([`stability`]).
//!
//! ## The pair
//! Two equal spheres with the paper's parameters: a = 1, E = 1 (kn = 1), Poisson 0.3
//! (ks = 0.3 kn), η = 1, ε = 10⁻³, frictionless. Time is reported in units of the viscous time
//! `t_visc = 3ν_n/(2 kn a)` (= 3π/2 here), the unit in which resolutions 1–3 work.
//!
//! ## How the law is sampled
//! [`run_law`] calls [`LubricationLaw::apply`] directly, step k at `t_k = k T/N`, with a geometry
//! built from the prescribed motion: the undeformed gap `un(t_k)`, the normal along x, the
//! normal velocity the secant `(un_k − un_{k−1})/dt` (what a DEM step sees), the shear
//! increment the exact tangential displacement over the step, and angular velocities ±Ω about z
//! for rolling. The pair starts at rest in equilibrium (`u̇ = 0`, which every resolution stores
//! as `prevDotU = 0`), so no start-up step of YADE's (`u = −1`) enters the comparison.

pub mod reference;
pub mod stability;
pub mod work_precision;

use crate::engine::geometry::{normal_velocity, BodyMotion};
use crate::law::{
    FluidParams, LawEvents, LawOutcome, LubricationLaw, LubricationState, Material, PairParams,
    Resolution, ScGeom,
};
use crate::vec3::Vec3;

/// The θ values every resolution is charted with.
pub const THETAS: [f64; 3] = [0.5, 0.55, 1.0];

/// The asperity stiffness factor of the paper's scenes, charted for resolution 0 only
/// (resolutions 1–3 ignore keps).
pub const PAPER_KEPS: f64 = 5e4;

/// One way of integrating the law: a resolution, its θ, and the asperity stiffness factor.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Method {
    /// Normal resolution.
    pub resolution: Resolution,
    /// θ of the θ-method.
    pub theta: f64,
    /// keps / kn.
    pub keps: f64,
}

impl Method {
    /// Human-readable name, e.g. `res 0, θ=0.55`.
    pub fn label(&self) -> String {
        let mut s = format!("res {}, θ={}", self.resolution as i32, self.theta);
        if self.keps != 1.0 {
            s.push_str(&format!(", keps={:e}", self.keps));
        }
        s
    }

    /// Name for CSV files, e.g. `res0_theta0.55` or `res0_theta1_keps5e4`.
    pub fn id(&self) -> String {
        let mut s = format!("res{}_theta{}", self.resolution as i32, self.theta);
        if self.keps != 1.0 {
            s.push_str(&format!("_keps{:e}", self.keps));
        }
        s
    }

    /// The law with YADE's defaults but this resolution and θ.
    pub fn law(&self) -> LubricationLaw {
        LubricationLaw {
            resolution: self.resolution,
            theta: self.theta,
            ..LubricationLaw::default()
        }
    }

    /// The pair parameters with this keps.
    pub fn params(&self) -> PairParams {
        paper_pair(self.keps)
    }
}

/// The 12 methods compared across resolutions: 0–3 × θ ∈ {0.5, 0.55, 1}, keps = 1.
pub fn all_methods() -> Vec<Method> {
    let mut v = Vec::new();
    for r in 0..4 {
        for theta in THETAS {
            v.push(Method {
                resolution: Resolution::from_index(r).expect("0..4"),
                theta,
                keps: 1.0,
            });
        }
    }
    v
}

/// Resolution 0 with the paper's keps = 5·10⁴, θ ∈ {0.5, 0.55, 1}.
pub fn stiff_methods() -> Vec<Method> {
    THETAS
        .iter()
        .map(|&theta| Method {
            resolution: Resolution::Exact,
            theta,
            keps: PAPER_KEPS,
        })
        .collect()
}

/// Sphere radius (both spheres).
pub const RADIUS: f64 = 1.0;

/// The paper's pair: a = 1, E = 1, Poisson 0.3, η = 1, ε = 10⁻³, frictionless, given keps.
pub fn paper_pair(keps: f64) -> PairParams {
    let m = Material {
        young: 1.0,
        poisson: 0.3,
        density: 1.0,
        friction_angle: 0.0,
    };
    let fluid = FluidParams {
        eta: 1.0,
        eps: 1e-3,
        keps,
    };
    PairParams::from_materials(&m, RADIUS, &m, RADIUS, &fluid)
}

/// The viscous time `3ν_n/(2 kn a)`.
pub fn t_visc(p: &PairParams) -> f64 {
    1.5 * p.nun / (p.kn * p.a)
}

/// Prescribed undeformed gap un(t).
#[derive(Debug, Clone, PartialEq)]
pub enum GapProgram {
    /// From `from` to `to` linearly over `[0, ramp]`, then held at `to`.
    Ramp {
        /// un at t = 0.
        from: f64,
        /// un from t = ramp on.
        to: f64,
        /// Duration of the ramp.
        ramp: f64,
    },
    /// `mean + amplitude sin(2π t/period)`.
    Sine {
        /// Mean un.
        mean: f64,
        /// Amplitude (negative: the gap closes first).
        amplitude: f64,
        /// Period.
        period: f64,
    },
}

impl GapProgram {
    /// un(t).
    pub fn un(&self, t: f64) -> f64 {
        match *self {
            GapProgram::Ramp { from, to, ramp } => {
                if t >= ramp {
                    to
                } else {
                    from + (to - from) * (t / ramp)
                }
            }
            GapProgram::Sine {
                mean,
                amplitude,
                period,
            } => mean + amplitude * (2.0 * std::f64::consts::PI * t / period).sin(),
        }
    }

    /// Times inside the motion where un(t) is not smooth.
    pub fn breakpoints(&self) -> Vec<f64> {
        match *self {
            GapProgram::Ramp { ramp, .. } => vec![ramp],
            GapProgram::Sine { .. } => vec![],
        }
    }
}

/// What a chart compares along a motion.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Observed {
    /// The normal force kn (un − u).
    pub normal: bool,
    /// The tangential force.
    pub shear: bool,
    /// The torque on body 1.
    pub torque: bool,
}

/// A prescribed relative motion of the pair.
#[derive(Debug, Clone, PartialEq)]
pub struct Motion {
    /// Short name (file names, CSV).
    pub name: String,
    /// Title of its figure.
    pub title: String,
    /// Duration T.
    pub duration: f64,
    /// The undeformed gap.
    pub gap: GapProgram,
    /// Constant tangential speed of body 2 relative to body 1 (along y).
    pub slide_speed: f64,
    /// Ω: body 1 turns at +Ω, body 2 at −Ω about z (rolling without sliding).
    pub spin: f64,
    /// What the error is measured on.
    pub observed: Observed,
}

/// The law's outputs along a motion, one entry per step (index 0 is the initial state).
#[derive(Debug, Clone)]
pub struct LawTrace {
    /// Gap u.
    pub u: Vec<f64>,
    /// Normal force on body 1 along the normal (kn (un − u)).
    pub normal: Vec<f64>,
    /// Tangential force on body 1 along y.
    pub shear: Vec<f64>,
    /// Torque on body 1 about z.
    pub torque: Vec<f64>,
    /// Warnings counted by the law.
    pub events: LawEvents,
    /// The law's error, if it stopped.
    pub failure: Option<String>,
}

/// Run the law of `method` on `motion` with `steps` steps of `T/steps`.
pub fn run_law(method: &Method, motion: &Motion, steps: usize) -> LawTrace {
    let law = method.law();
    let p = method.params();
    let model = reference::ContinuousModel::for_method(method);
    let a = p.a;
    let dt = motion.duration / steps as f64;
    let un0 = motion.gap.un(0.0);
    let u0 = model.equilibrium_gap(un0);
    let mut state = LubricationState::new();
    state.u = u0;
    state.ue = un0 - u0;
    state.prev_un = un0;
    state.prev_dot_u = 0.0;
    state.delta = (u0 / a).ln();
    state.contact = u0 < 2.0 * p.eps * a;
    let torque0 = -2.0 * motion.spin * model.roll_torque_coefficient(u0);
    let mut tr = LawTrace {
        u: vec![u0],
        normal: vec![p.kn * (un0 - u0)],
        shear: vec![0.0],
        torque: vec![torque0],
        events: LawEvents::default(),
        failure: None,
    };
    let mut un_prev = un0;
    let zero = Vec3::zeros();
    for k in 1..=steps {
        let t = motion.duration * k as f64 / steps as f64;
        let t_prev = motion.duration * (k - 1) as f64 / steps as f64;
        let un = motion.gap.un(t);
        let undot = (un - un_prev) / dt;
        let spin = Vec3::new(0.0, 0.0, motion.spin);
        let m = BodyMotion {
            pos1: zero,
            pos2: Vec3::new(2.0 * RADIUS + un, 0.0, 0.0),
            vel1: zero,
            vel2: Vec3::new(undot, motion.slide_speed, 0.0),
            ang_vel1: spin,
            ang_vel2: -spin,
        };
        let pd = -un;
        let mut geom = ScGeom {
            normal: Vec3::new(1.0, 0.0, 0.0),
            penetration_depth: pd,
            contact_point: Vec3::new(RADIUS - 0.5 * pd, 0.0, 0.0),
            radius1: RADIUS,
            radius2: RADIUS,
            normal_velocity: 0.,
            relative_spin: m.ang_vel2 - m.ang_vel1,
            shear_inc: Vec3::new(0.0, motion.slide_speed * (t - t_prev), 0.0),
            twist_axis: zero,
            orthonormal_axis: zero,
        };
        geom.normal_velocity = normal_velocity(&geom, &m, &zero);
        match law.apply(&p, &mut state, &geom, dt, &mut tr.events) {
            Ok(LawOutcome::Applied { torque1, .. }) => {
                tr.u.push(state.u);
                tr.normal.push(state.normal_force.x);
                tr.shear.push(state.shear_force.y);
                tr.torque.push(torque1.z);
            }
            Ok(LawOutcome::Ended) => {
                tr.failure = Some(format!("interaction ended at step {k}"));
                break;
            }
            Err(e) => {
                tr.failure = Some(e.to_string());
                break;
            }
        }
        un_prev = un;
    }
    tr
}

/// Errors of a law trace against a reference, each relative to the largest magnitude of the
/// reference quantity over the motion; NaN where the trace stopped early or is not finite.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Errors {
    /// Normal force.
    pub normal: f64,
    /// Tangential force.
    pub shear: f64,
    /// Torque.
    pub torque: f64,
}

impl Errors {
    /// The largest error among the quantities the motion observes.
    pub fn worst(&self, o: &Observed) -> f64 {
        let mut w: f64 = 0.0;
        for (on, e) in [
            (o.normal, self.normal),
            (o.shear, self.shear),
            (o.torque, self.torque),
        ] {
            if on {
                if e.is_nan() {
                    return f64::NAN;
                }
                w = w.max(e);
            }
        }
        w
    }
}

/// Compare a trace of `steps` steps with a reference sampled every `stride` of its points.
pub fn compare(tr: &LawTrace, r: &reference::Reference, stride: usize) -> Errors {
    let n = (r.u.len() - 1) / stride;
    if tr.u.len() != n + 1 {
        return Errors {
            normal: f64::NAN,
            shear: f64::NAN,
            torque: f64::NAN,
        };
    }
    let rel = |law: &[f64], refv: &[f64], scale: f64| -> f64 {
        let mut e: f64 = 0.0;
        for k in 0..=n {
            let d = (law[k] - refv[k * stride]).abs();
            if !d.is_finite() {
                return f64::NAN;
            }
            e = e.max(d);
        }
        if scale > 0.0 {
            e / scale
        } else {
            e
        }
    };
    Errors {
        normal: rel(&tr.normal, &r.normal, r.max_normal),
        shear: rel(&tr.shear, &r.shear, r.max_shear),
        torque: rel(&tr.torque, &r.torque, r.max_torque),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::charts::sci;

    #[test]
    fn every_method_keeps_a_pair_at_rest_at_rest() {
        // The start state of run_law is the rest state of every resolution: out of contact
        // (un = 0.05a) and in asperity contact (un = 0, u = εa with keps = 1).
        for un in [0.05, 0.0] {
            let motion = Motion {
                name: "rest".into(),
                title: String::new(),
                duration: 100.0,
                gap: GapProgram::Ramp {
                    from: un,
                    to: un,
                    ramp: 0.0,
                },
                slide_speed: 0.0,
                spin: 0.0,
                observed: Observed {
                    normal: true,
                    shear: true,
                    torque: false,
                },
            };
            for m in all_methods() {
                let tr = run_law(&m, &motion, 50);
                assert!(tr.failure.is_none(), "{}", m.label());
                let u0 = tr.u[0];
                for &u in &tr.u {
                    assert!(
                        (u / u0 - 1.0).abs() < 1e-9,
                        "{} un = {un}: {u} vs {u0}",
                        m.label()
                    );
                }
            }
        }
    }

    #[test]
    fn worst_error_ignores_quantities_not_observed() {
        let e = Errors {
            normal: 1e-3,
            shear: f64::NAN,
            torque: 0.5,
        };
        let o = Observed {
            normal: true,
            shear: false,
            torque: false,
        };
        assert_eq!(e.worst(&o), 1e-3);
        assert!(e.worst(&Observed { shear: true, ..o }).is_nan());
        assert_eq!(e.worst(&Observed { torque: true, ..o }), 0.5);
        assert_eq!(sci(1e-3), "1e-3");
        assert_eq!(sci(3.16e-2), "3.2e-2");
    }
}
