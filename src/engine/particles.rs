//! The spheres, as struct-of-arrays: one contiguous vector per quantity, indexed by body id.
//!
//! Positions are never wrapped into the periodic cell (as in YADE, where `state.pos` is the
//! unwrapped position and interactions carry the image shift `cellDist`).

use crate::vec3::Vec3;
use std::f64::consts::PI;

/// All spheres of a simulation.
#[derive(Debug, Clone, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct Particles {
    /// Radius \[m\].
    pub radius: Vec<f64>,
    /// Mass \[kg\].
    pub mass: Vec<f64>,
    /// Moment of inertia (the same about every axis) [kg·m²].
    pub inertia: Vec<f64>,
    /// Position, unwrapped \[m\].
    pub pos: Vec<Vec3>,
    /// Velocity [m/s].
    pub vel: Vec<Vec3>,
    /// Angular velocity [rad/s].
    pub ang_vel: Vec<Vec3>,
    /// Force of the current step \[N\].
    pub force: Vec<Vec3>,
    /// Torque of the current step [N·m].
    pub torque: Vec<Vec3>,
}

impl Particles {
    /// Number of spheres.
    pub fn len(&self) -> usize {
        self.radius.len()
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.radius.is_empty()
    }

    /// Add a sphere of `radius` and `density` at `pos`, with mass V·ρ and inertia 2/5·V·r²·ρ,
    /// V = 4/3·π·r³ — in the order `yade.utils.sphere` computes them.
    pub fn push(&mut self, pos: Vec3, radius: f64, density: f64, vel: Vec3, ang_vel: Vec3) {
        let volume = (4. / 3.) * PI * radius.powf(3.);
        let geom_inertia = (2. / 5.) * volume * radius.powf(2.);
        self.radius.push(radius);
        self.mass.push(volume * density);
        self.inertia.push(geom_inertia * density);
        self.pos.push(pos);
        self.vel.push(vel);
        self.ang_vel.push(ang_vel);
        self.force.push(Vec3::zeros());
        self.torque.push(Vec3::zeros());
    }

    /// Total sphere volume Σ 4/3 π r³ (YADE `Shop::getSpheresVolume`).
    pub fn spheres_volume(&self) -> f64 {
        self.radius
            .iter()
            .map(|r| (4. / 3.) * PI * r.powf(3.))
            .sum()
    }

    /// Smallest radius.
    pub fn min_radius(&self) -> f64 {
        self.radius.iter().cloned().fold(f64::INFINITY, f64::min)
    }

    /// Largest radius.
    pub fn max_radius(&self) -> f64 {
        self.radius.iter().cloned().fold(0.0, f64::max)
    }
}
