//! Helpers shared by the integration tests that compare runs bit for bit.

use rheodem::config::scene::Scene;
use rheodem::engine::simulation::Simulation;
use rheodem::law::terms::Terms;
use rheodem::law::LubricationState;
use rheodem::vec3::Vec3;

/// The bits of a vector's components.
pub fn vbits(v: &Vec3) -> [u64; 3] {
    [v.x.to_bits(), v.y.to_bits(), v.z.to_bits()]
}

/// Every field of the pair state, as bits.
pub fn state_bits(s: &LubricationState) -> Vec<u64> {
    let mut b = vec![
        s.u.to_bits(),
        s.ue.to_bits(),
        s.prev_un.to_bits(),
        s.prev_dot_u.to_bits(),
        s.delta.to_bits(),
        s.contact as u64,
        s.slip as u64,
        s.cn.to_bits(),
        s.cs.to_bits(),
    ];
    for v in [
        &s.normal_force,
        &s.normal_contact_force,
        &s.normal_lubrication_force,
        &s.shear_force,
        &s.shear_contact_force,
        &s.shear_lubrication_force,
    ] {
        b.extend_from_slice(&vbits(v));
    }
    b
}

/// Every body's position, velocity, angular velocity, force and torque, as bits.
pub fn body_bits(sim: &Simulation) -> Vec<u64> {
    sim.body_bits()
}

/// The scene with exactly `terms`: the switches, η = 0 when dry, the friction angle 0 when
/// frictionless.
pub fn scene_with(base: &Scene, terms: Terms) -> Scene {
    let mut sc = base.clone();
    sc.law.tangential = terms.tangential;
    sc.law.roll = terms.roll;
    sc.law.twist = terms.twist;
    if !terms.fluid {
        sc.fluid.eta = 0.0;
    }
    if !terms.friction {
        sc.material.friction_angle = 0.0;
    }
    sc
}
