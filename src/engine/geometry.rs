//! Sphere–sphere contact geometry: YADE's `ScGeom`, as `Ig2_Sphere_Sphere_ScGeom::go` and
//! `ScGeom::precompute` (YADE `pkg/dem/Ig2_Sphere_Sphere_ScGeom.cpp`, `pkg/dem/ScGeom.cpp`)
//! build it each step.
//!
//! The branch vector runs from body 1 to the image of body 2, `x₂ + shift2 − x₁`; its unit
//! vector is the normal n, the penetration depth is `R₁ + R₂ − |x₂ + shift2 − x₁|` (so the gap
//! un = −penetration depth), and the contact point sits midway in the overlap. The tangent plane
//! turns with n from step to step; a tangential vector carried by the pair (the shear force) is
//! rotated by the two small-angle rotations `orthonormal_axis = n_prev × n` and
//! `twist_axis = (dt/2) n_prev·(ω₁ + ω₂) n_prev`.

use crate::law::BodyMotion;
use crate::vec3::{cross, dot, norm, norm_squared, Vec3};

/// The geometry of one sphere pair at the current step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ScGeom {
    /// Unit normal from body 1 towards body 2.
    pub normal: Vec3,
    /// R₁ + R₂ − distance \[m\]: positive when the spheres overlap.
    pub penetration_depth: f64,
    /// Middle of the overlap (or of the gap) on the line of centres \[m\].
    pub contact_point: Vec3,
    /// Radius of body 1 \[m\].
    pub radius1: f64,
    /// Radius of body 2 \[m\].
    pub radius2: f64,
    /// Tangential relative displacement over the last step \[m\].
    pub shear_inc: Vec3,
    /// Rotation vector of the twist of the tangent plane about the normal over the step.
    pub twist_axis: Vec3,
    /// Rotation vector that turns the previous normal into the current one (small angle).
    pub orthonormal_axis: Vec3,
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

impl ScGeom {
    /// Compute this step's geometry. `previous_normal` is the normal of the last step for a
    /// surviving interaction and `None` for a new one (no tangent-plane rotation then).
    /// `shift2` is `hSize·cellDist` and `shift_vel` the image velocity `velGrad·prevHSize·cellDist`
    /// (`Cell::intrShiftVel`) used for the shear increment.
    #[allow(clippy::too_many_arguments)]
    pub fn compute(
        previous_normal: Option<&Vec3>,
        m: &BodyMotion,
        radius1: f64,
        radius2: f64,
        shift2: &Vec3,
        shift_vel: &Vec3,
        dt: f64,
    ) -> ScGeom {
        let mut g = Self::compute_normal(m, radius1, radius2, shift2);
        if let Some(prev) = previous_normal {
            let angle = dt * 0.5 * dot(prev, &(m.ang_vel1 + m.ang_vel2));
            g.orthonormal_axis = cross(prev, &g.normal);
            g.twist_axis = prev * angle;
        }
        let v = g.incident_velocity_ratchet_free(m, shift_vel);
        let tangential = v - g.normal * dot(&g.normal, &v);
        g.shear_inc = tangential * dt;
        g
    }

    /// The part of [`ScGeom::compute`] that the normal direction needs: normal, penetration
    /// depth and contact point, by the same operations. The tangent-plane fields (shear
    /// increment, rotation axes) are left zero; only the tangential force reads them, so a
    /// kernel without it uses this (`compute` starts with it).
    pub fn compute_normal(m: &BodyMotion, radius1: f64, radius2: f64, shift2: &Vec3) -> ScGeom {
        let branch = (m.pos2 + shift2) - m.pos1;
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
            shear_inc: Vec3::zeros(),
            twist_axis: Vec3::zeros(),
            orthonormal_axis: Vec3::zeros(),
        }
    }

    /// Relative velocity of body 2 with respect to body 1 at the contact, with the branch
    /// lengths fixed to the radii to avoid granular ratcheting (McNamara et al.):
    /// `ScGeom::getIncidentVel(…, avoidGranularRatcheting = true)`.
    pub fn incident_velocity_ratchet_free(&self, m: &BodyMotion, shift_vel: &Vec3) -> Vec3 {
        let alpha =
            (self.radius1 + self.radius2) / (self.radius1 + self.radius2 - self.penetration_depth);
        let spin2 = cross(&m.ang_vel2, &(self.normal * -self.radius2));
        let spin1 = cross(&m.ang_vel1, &(self.normal * self.radius1));
        let mut v = (m.vel2 - m.vel1) * alpha + spin2 - spin1;
        v += shift_vel * alpha;
        v
    }

    /// Relative velocity at the contact point from the actual branch vectors:
    /// `ScGeom::getIncidentVel(…, avoidGranularRatcheting = false)`, as Law2 uses it for the
    /// normal velocity u̇n. `shift2` is the image shift of body 2, `shift_vel` its velocity.
    pub fn incident_velocity_at_contact(
        &self,
        m: &BodyMotion,
        shift2: &Vec3,
        shift_vel: &Vec3,
    ) -> Vec3 {
        let c1x = self.contact_point - m.pos1;
        let c2x = self.contact_point - (m.pos2 + shift2);
        let mut v = (m.vel2 + cross(&m.ang_vel2, &c2x)) - (m.vel1 + cross(&m.ang_vel1, &c1x));
        v += shift_vel;
        v
    }

    /// Carry a tangential vector into the current tangent plane (`ScGeom::rotate`).
    pub fn rotate(&self, v: &Vec3) -> Vec3 {
        crate::law::formulas::rotate_with_pair(*v, &self.orthonormal_axis, &self.twist_axis)
    }
}
