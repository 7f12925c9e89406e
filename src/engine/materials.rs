//! Per-body materials: several `FrictMat`s in one scene, each body with its own (YADE's
//! `Body.material`, shared between bodies by `O.materials`).
//!
//! A body's material gives it its mass and inertia (from the density, as `yade.utils.sphere`
//! does: [`crate::engine::particles::Particles::push`]) and its share of each of its pairs'
//! parameters, mixed by the rules of `Ip2_FrictMat_FrictMat_LubricationPhys::go` (YADE
//! `pkg/dem/Lubrication.cpp`, [`PairParams::from_materials`]): the stiffnesses kn and ks from
//! both Young's moduli, Poisson ratios and radii, the friction coefficient
//! μ = tan(min(φ₁, φ₂)) from both friction angles.
//!
//! A scene whose bodies all share one material has no [`BodyMaterials`]: its pair parameters
//! come from that material alone, through the same code and to the same bits as before
//! per-body materials existed. With several, an interaction keeps its kn and ks in its record
//! as before (made from both bodies' materials when it is created), and its μ is looked up in
//! a table of the materials' pairs by the two bodies' materials when the law runs.

use crate::law::{FluidParams, Material, PairParams, StoredParams};

/// The materials of a scene whose bodies do not all share one, and which one each body has.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct BodyMaterials {
    /// The materials, by index.
    materials: Vec<Material>,
    /// YADE's `Material.id` of each (what the particle file's `material` column holds).
    ids: Vec<i64>,
    /// Per body, the index of its material.
    of_body: Vec<u32>,
    /// μ = tan(min(φₐ, φ_b)) of every pair of materials, row-major by index.
    friction: Vec<f64>,
}

impl BodyMaterials {
    /// `materials` with their YADE ids, and the index (into `materials`) of each body's.
    ///
    /// # Panics
    /// If the lengths differ, a body's index is out of range, or there is no material.
    pub fn new(materials: Vec<Material>, ids: Vec<i64>, of_body: Vec<u32>) -> Self {
        assert_eq!(materials.len(), ids.len(), "one id per material");
        assert!(!materials.is_empty(), "at least one material");
        assert!(
            of_body.iter().all(|&m| (m as usize) < materials.len()),
            "every body's material index must name a material"
        );
        let n = materials.len();
        let mut friction = Vec::with_capacity(n * n);
        for a in &materials {
            for b in &materials {
                // PairParams::from_materials' own expression, so the same bits.
                friction.push(a.friction_angle.min(b.friction_angle).tan());
            }
        }
        Self {
            materials,
            ids,
            of_body,
            friction,
        }
    }

    /// The materials, by index.
    pub fn materials(&self) -> &[Material] {
        &self.materials
    }

    /// YADE's `Material.id` of each material, by index.
    pub fn ids(&self) -> &[i64] {
        &self.ids
    }

    /// The index of body `b`'s material.
    pub fn index_of(&self, b: usize) -> usize {
        self.of_body[b] as usize
    }

    /// Body `b`'s material.
    pub fn of(&self, b: usize) -> &Material {
        &self.materials[self.index_of(b)]
    }

    /// YADE's `b.material.id` of body `b`.
    pub fn id_of(&self, b: usize) -> i64 {
        self.ids[self.index_of(b)]
    }

    /// Number of bodies.
    pub fn bodies(&self) -> usize {
        self.of_body.len()
    }

    /// The friction coefficient of the pair of bodies `i`, `j`: tan(min(φᵢ, φⱼ)), as
    /// [`PairParams::from_materials`] makes it.
    #[inline]
    pub fn friction(&self, i: u32, j: u32) -> f64 {
        let n = self.materials.len();
        let (a, b) = (self.of_body[i as usize], self.of_body[j as usize]);
        self.friction[a as usize * n + b as usize]
    }

    /// What the interaction of bodies `i` (radius `ri`) and `j` (radius `rj`) keeps of its
    /// parameters: those of `Ip2_FrictMat_FrictMat_LubricationPhys` with body `i`'s material
    /// first, as YADE passes them (the interaction's first body's).
    pub fn stored(&self, i: u32, j: u32, ri: f64, rj: f64, fluid: &FluidParams) -> StoredParams {
        PairParams::from_materials(self.of(i as usize), ri, self.of(j as usize), rj, fluid).stored()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn mat(young: f64, poisson: f64, friction_angle: f64) -> Material {
        Material {
            young,
            poisson,
            density: 1.0,
            friction_angle,
        }
    }

    #[test]
    fn mixed_pairs_follow_ip2() {
        let m = BodyMaterials::new(
            vec![mat(1.0, 0.3, 0.0), mat(3.0, 0.2, 0.4)],
            vec![4, 9],
            vec![0, 1, 1],
        );
        let fluid = FluidParams::default();
        let p =
            PairParams::from_materials(&mat(1.0, 0.3, 0.0), 1.1, &mat(3.0, 0.2, 0.4), 0.9, &fluid);
        assert_eq!(m.stored(0, 1, 1.1, 0.9, &fluid), p.stored());
        // kn = 2 E1 R1 E2 R2 / (E1 R1 + E2 R2) with E1 R1 = 1.1, E2 R2 = 2.7.
        let kn = 2. * 1.1 * 2.7 / (1.1 + 2.7);
        assert!((p.kn - kn).abs() < 1e-15 * kn);
        // The smaller angle wins: frictionless against anything.
        assert_eq!(m.friction(0, 1).to_bits(), 0f64.to_bits());
        assert_eq!(m.friction(1, 0).to_bits(), 0f64.to_bits());
        assert_eq!(m.friction(1, 2), 0.4f64.tan());
        assert_eq!((m.id_of(0), m.id_of(2)), (4, 9));
    }
}
