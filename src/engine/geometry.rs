//! The geometry stage: each pair's [`ScGeom`] from its two bodies, as
//! `Ig2_Sphere_Sphere_ScGeom::go` and `ScGeom::precompute` build it each step (YADE
//! `pkg/dem/Ig2_Sphere_Sphere_ScGeom.cpp`, `pkg/dem/ScGeom.cpp`), with the relative velocities
//! `Law2_ScGeom_ImplicitLubricationPhys::go` takes from the bodies (`ScGeom::getIncidentVel`).
//! The law then reads the geometry as plain data and never looks at the bodies.
//!
//! The branch vector runs from body 1 to the image of body 2, `x₂ + shift2 − x₁`; its unit
//! vector is the normal n, the penetration depth is `R₁ + R₂ − |x₂ + shift2 − x₁|` (so the gap
//! un = −penetration depth), and the contact point sits midway in the overlap. The three parts
//! are apart ([`normal_part`], [`tangent_plane`], [`normal_velocity`]) so that a kernel without
//! the tangential force skips the tangent plane; [`sc_geom`] makes all of them.

use crate::law::ScGeom;
use crate::vec3::{cross, dot, norm, norm_squared, Vec3};

/// Kinematics of the two bodies of a pair.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BodyMotion {
    /// Position of body 1 \[m\].
    pub pos1: Vec3,
    /// Position of the image of body 2 that interacts, x₂ + hSize·cellDist \[m\].
    pub pos2: Vec3,
    /// Velocity of body 1 [m/s].
    pub vel1: Vec3,
    /// Velocity of body 2 [m/s].
    pub vel2: Vec3,
    /// Angular velocity of body 1 [rad/s].
    pub ang_vel1: Vec3,
    /// Angular velocity of body 2 [rad/s].
    pub ang_vel2: Vec3,
}

/// The velocity of the image of body 2 relative to body 2 itself, in the two forms YADE uses
/// (both zero without a periodic image).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ImageVelocity {
    /// `Cell::intrShiftVel`, velGrad·prevHSize·cellDist: for the shear increment.
    pub for_shear: Vec3,
    /// velGrad·hSize·cellDist with the current hSize: Law2's, for u̇n.
    pub current: Vec3,
}

impl ImageVelocity {
    /// No image: both zero.
    pub fn none() -> Self {
        Self {
            for_shear: Vec3::zeros(),
            current: Vec3::zeros(),
        }
    }
}

/// Whether two spheres are close enough for an interaction to be created:
/// `Ig2_Sphere_Sphere_ScGeom` with `interactionDetectionFactor` (equal to the collider's
/// `aabbEnlargeFactor` in every scene rheodem writes, so that the bounding boxes never veto it).
pub fn within_detection(
    pos1: &Vec3,
    pos2_image: &Vec3,
    r1: f64,
    r2: f64,
    detection_factor: f64,
) -> bool {
    let branch = *pos2_image - *pos1;
    let reach = detection_factor * (r1 + r2);
    reach * reach - norm_squared(&branch) >= 0.
}

/// This step's whole geometry: [`normal_part`], [`tangent_plane`] and [`normal_velocity`].
/// `previous_normal` is the normal of the last step for a surviving interaction and `None` for
/// a new one (no tangent-plane rotation then).
#[inline(always)]
pub fn sc_geom(
    previous_normal: Option<&Vec3>,
    m: &BodyMotion,
    (radius1, radius2): (f64, f64),
    image: &ImageVelocity,
    dt: f64,
) -> ScGeom {
    let mut g = normal_part(m, radius1, radius2);
    tangent_plane(&mut g, previous_normal, m, &image.for_shear, dt);
    g.normal_velocity = normal_velocity(&g, m, &image.current);
    g
}

/// Normal, penetration depth, contact point and relative spin ω₂ − ω₁
/// (`Ig2_Sphere_Sphere_ScGeom::go`); the tangent-plane fields and u̇n are left zero.
#[inline(always)]
pub fn normal_part(m: &BodyMotion, radius1: f64, radius2: f64) -> ScGeom {
    let branch = m.pos2 - m.pos1;
    let dist = norm(&branch);
    let normal = Vec3::new(branch.x / dist, branch.y / dist, branch.z / dist);
    let penetration_depth = radius1 + radius2 - dist;
    let contact_point = m.pos1 + normal * (radius1 - 0.5 * penetration_depth);
    ScGeom {
        normal,
        penetration_depth,
        contact_point,
        radius1,
        radius2,
        normal_velocity: 0.,
        relative_spin: m.ang_vel2 - m.ang_vel1,
        shear_inc: Vec3::zeros(),
        twist_axis: Vec3::zeros(),
        orthonormal_axis: Vec3::zeros(),
    }
}

/// The tangent plane's motion over the step (`ScGeom::precompute`): the two rotations of the
/// plane and the shear increment, the tangential part of the ratchet-free incident velocity
/// times dt. `shift_vel` is [`ImageVelocity::for_shear`].
#[inline(always)]
pub fn tangent_plane(
    g: &mut ScGeom,
    previous_normal: Option<&Vec3>,
    m: &BodyMotion,
    shift_vel: &Vec3,
    dt: f64,
) {
    if let Some(prev) = previous_normal {
        let angle = dt * 0.5 * dot(prev, &(m.ang_vel1 + m.ang_vel2));
        g.orthonormal_axis = cross(prev, &g.normal);
        g.twist_axis = prev * angle;
    }
    let v = incident_velocity_ratchet_free(g, m, shift_vel);
    let tangential = v - g.normal * dot(&g.normal, &v);
    g.shear_inc = tangential * dt;
}

/// Relative velocity of body 2 with respect to body 1 at the contact, with the branch
/// lengths fixed to the radii to avoid granular ratcheting (McNamara et al.):
/// `ScGeom::getIncidentVel(…, avoidGranularRatcheting = true)`.
#[inline(always)]
fn incident_velocity_ratchet_free(g: &ScGeom, m: &BodyMotion, shift_vel: &Vec3) -> Vec3 {
    let alpha = (g.radius1 + g.radius2) / (g.radius1 + g.radius2 - g.penetration_depth);
    let spin2 = cross(&m.ang_vel2, &(g.normal * -g.radius2));
    let spin1 = cross(&m.ang_vel1, &(g.normal * g.radius1));
    let mut v = (m.vel2 - m.vel1) * alpha + spin2 - spin1;
    v += shift_vel * alpha;
    v
}

/// u̇n: the relative velocity at the contact point from the actual branch vectors
/// (`ScGeom::getIncidentVel(…, avoidGranularRatcheting = false)`, as Law2 uses it) along the
/// normal. `shift_vel` is [`ImageVelocity::current`].
#[inline(always)]
pub fn normal_velocity(g: &ScGeom, m: &BodyMotion, shift_vel: &Vec3) -> f64 {
    let c1x = g.contact_point - m.pos1;
    let c2x = g.contact_point - m.pos2;
    let mut v = (m.vel2 + cross(&m.ang_vel2, &c2x)) - (m.vel1 + cross(&m.ang_vel1, &c1x));
    v += shift_vel;
    dot(&v, &g.normal)
}
