//! Stresses of a periodic packing: the decomposition of
//! `Law2_ScGeom_VirtualLubricationPhys::getTotalStresses` (normal contact, shear contact, normal
//! lubrication, shear lubrication) and `Shop::getTotalDynamicStress` (kinetic), and the volume
//! fractions.
//!
//! YADE sums, per body, F ⊗ (contact point − body centre) weighted by 3/(4πr³), then multiplies
//! each body's sum by 4πr³/3 and divides by the cell volume. The contact point cancels between the
//! two bodies, leaving σ = (1/V) Σ F₁ ⊗ (x₂ + h·cellDist − x₁) over interactions, with F₁ the
//! force part on body 1 of this step and the positions as they are when the stress is sampled
//! (after integration, as YADE's recorder sees them). Kinetic: σ_kin = (1/V) Σ m v′ v′ᵀ with
//! v′ = v − L x the fluctuating velocity.
//!
//! Aperiodic scenes (measured on Debian's YADE 2023.02a): `getTotalStresses` logs "This method
//! can only be used in periodic simulations" and returns five zero matrices, and
//! `utils.getTotalDynamicStress()` logs "Must provide volume if scene is not periodic!" and
//! returns zero, so every stress part is zero there ([`StressParts::zero`]): YADE defines no
//! stress without a cell. `utils.porosity()` divides by the volume of the spheres' bounding box
//! instead ([`spheres_box_volume`]), which is also the volume rheodem reports for such scenes.

use rayon::prelude::*;

use crate::engine::cell::PeriodicCell;
use crate::engine::interactions::Interaction;
use crate::engine::particles::Particles;
use crate::law::PairObservables;
use crate::vec3::{mat_vec, Mat3, Vec3};
use std::f64::consts::PI;

/// The stress parts \[Pa\].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StressParts {
    /// Normal asperity-contact stress.
    pub normal_contact: Mat3,
    /// Tangential contact stress.
    pub shear_contact: Mat3,
    /// Normal lubrication stress.
    pub normal_lubrication: Mat3,
    /// Tangential lubrication stress.
    pub shear_lubrication: Mat3,
    /// Kinetic stress Σ m v′v′ᵀ / V.
    pub kinetic: Mat3,
}

impl StressParts {
    /// Every part zero: what YADE's stress functions return in an aperiodic scene.
    pub fn zero() -> Self {
        Self {
            normal_contact: Mat3::zeros(),
            shear_contact: Mat3::zeros(),
            normal_lubrication: Mat3::zeros(),
            shear_lubrication: Mat3::zeros(),
            kinetic: Mat3::zeros(),
        }
    }

    /// The parts in output order, with their column prefixes.
    pub fn named(&self) -> [(&'static str, &Mat3); 5] {
        [
            ("nc", &self.normal_contact),
            ("sc", &self.shear_contact),
            ("nl", &self.normal_lubrication),
            ("sl", &self.shear_lubrication),
            ("kin", &self.kinetic),
        ]
    }

    /// Sum of the contact and lubrication parts (no kinetic part).
    pub fn total_interparticle(&self) -> Mat3 {
        self.normal_contact + self.shear_contact + self.normal_lubrication + self.shear_lubrication
    }
}

/// Bodies per chunk of the deterministic kinetic-stress reduction (fixed, so sums do not depend
/// on the number of threads).
const CHUNK: usize = 512;

fn outer(a: &Vec3, b: &Vec3) -> Mat3 {
    a * b.transpose()
}

/// All stress parts at the current state, summed over `inter` — interactions with their
/// observer-only outputs ([`crate::engine::simulation::Simulation::live_pairs`]) — in its order.
pub fn stresses<'a>(
    cell: &PeriodicCell,
    p: &Particles,
    inter: impl Iterator<Item = (&'a Interaction, &'a PairObservables)>,
) -> StressParts {
    let v = cell.volume();
    let mut s = [Mat3::zeros(); 4];
    for (it, st) in inter {
        let branch = p.pos[it.j as usize] + cell.shift_pos(&it.cell_dist) - p.pos[it.i as usize];
        s[0] += outer(&st.normal_contact_force, &branch);
        s[1] += outer(&st.shear_contact_force, &branch);
        s[2] += outer(&st.normal_lubrication_force, &branch);
        s[3] += outer(&st.shear_lubrication_force, &branch);
    }
    let kin_partial: Vec<Mat3> = (0..p.len())
        .collect::<Vec<_>>()
        .par_chunks(CHUNK)
        .map(|idx| {
            let mut k = Mat3::zeros();
            for &b in idx {
                let fluct = p.vel[b] - mat_vec(&cell.vel_grad, &p.pos[b]);
                k += outer(&fluct, &fluct) * p.mass[b];
            }
            k
        })
        .collect();
    let kinetic = kin_partial.iter().fold(Mat3::zeros(), |a, b| a + b);
    StressParts {
        normal_contact: s[0] / v,
        shear_contact: s[1] / v,
        normal_lubrication: s[2] / v,
        shear_lubrication: s[3] / v,
        kinetic: kinetic / v,
    }
}

/// Volume fraction counting the roughness layer: 4π/(3V) Σ (rᵢ(1+ε))³.
pub fn phi(cell: &PeriodicCell, p: &Particles, eps: f64) -> f64 {
    phi_in(cell.volume(), p, eps)
}

/// [`phi`] in a volume `v` \[m³\], computed as `yade_scripts/run.py` and `rheology.py` compute
/// it in Python: each cube with the C library's `pow` (`(r*(1+eps))**3`, which is not the
/// twice-rounded `x*x*x`), summed in body order.
pub fn phi_in(v: f64, p: &Particles, eps: f64) -> f64 {
    4. * PI / (3. * v)
        * p.radius
            .iter()
            .fold(0.0, |s, r| s + (r * (1. + eps)).powf(3.))
}

/// YADE's `utils.porosity()`: (V − Σ 4/3 π r³)/V with bare radii.
pub fn porosity(cell: &PeriodicCell, p: &Particles) -> f64 {
    porosity_in(cell.volume(), p)
}

/// [`porosity`] in a volume `v` \[m³\].
pub fn porosity_in(v: f64, p: &Particles) -> f64 {
    (v - p.spheres_volume()) / v
}

/// The volume of the spheres' axis-aligned bounding box, surfaces included
/// (Δx Δy Δz of YADE's `Shop::aabbExtrema()`, what `Shop::getPorosity` divides by in an
/// aperiodic scene) \[m³\]. Each bound is the running minimum (maximum) of x ∓ r in body order.
pub fn spheres_box_volume(p: &Particles) -> f64 {
    let mut lo = Vec3::repeat(f64::INFINITY);
    let mut hi = Vec3::repeat(f64::NEG_INFINITY);
    for (x, &r) in p.pos.iter().zip(&p.radius) {
        let rrr = Vec3::repeat(r);
        let (a, b) = (x - rrr, x + rrr);
        for k in 0..3 {
            if a[k] < lo[k] {
                lo[k] = a[k];
            }
            if hi[k] < b[k] {
                hi[k] = b[k];
            }
        }
    }
    let d = hi - lo;
    d.x * d.y * d.z
}
