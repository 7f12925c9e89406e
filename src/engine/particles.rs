//! The spheres, as struct-of-arrays: one contiguous vector per quantity, indexed by body id.
//!
//! Positions are never wrapped into the periodic cell (as in YADE, where `state.pos` is the
//! unwrapped position and interactions carry the image shift `cellDist`).

use crate::vec3::Vec3;
use std::f64::consts::PI;

/// The degrees of freedom of a body that its force and torque do not drive (YADE
/// `State.blockedDOFs`, `core/State.hpp`): translations along x, y, z and rotations about them,
/// spelled as YADE spells them, `"xyzXYZ"` for all six (what `utils.sphere(fixed=True)` and
/// `Body.dynamic = False` set) and `""` for none.
///
/// A blocked component keeps its velocity (or spin): the integrator adds no acceleration to
/// it, but the cell's convective and homothetic terms still change it
/// ([`crate::engine::integrator::BodyUpdate::advance_blocked`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
pub struct BlockedDofs(u8);

impl BlockedDofs {
    /// Nothing blocked: the body moves freely.
    pub const FREE: Self = Self(0);
    /// Every translation and rotation blocked: a fixed body (YADE's non-dynamic body).
    pub const ALL: Self = Self(0b11_1111);
    /// The letters, in YADE's order: translations x, y, z, then rotations X, Y, Z.
    const LETTERS: [char; 6] = ['x', 'y', 'z', 'X', 'Y', 'Z'];

    /// From YADE's spelling: any of the letters `xyzXYZ`, each at most once, in any order.
    /// The error says which character is wrong (YADE itself ignores unknown letters; a scene
    /// refuses them).
    pub fn parse(s: &str) -> Result<Self, String> {
        let mut bits = 0u8;
        for c in s.chars() {
            let k = Self::LETTERS.iter().position(|&l| l == c).ok_or_else(|| {
                format!("{c:?} is not one of x, y, z (translations) or X, Y, Z (rotations)")
            })?;
            if bits & (1 << k) != 0 {
                return Err(format!("{c:?} is given twice"));
            }
            bits |= 1 << k;
        }
        Ok(Self(bits))
    }

    /// YADE's spelling (the letters of the blocked degrees of freedom in the order `xyzXYZ`).
    pub fn name(self) -> String {
        (0..6)
            .filter(|k| self.0 & (1 << k) != 0)
            .map(|k| Self::LETTERS[k])
            .collect()
    }

    /// Whether the translation along `axis` (0, 1, 2) is blocked.
    #[inline(always)]
    pub fn translation(self, axis: usize) -> bool {
        self.0 & (1 << axis) != 0
    }

    /// Whether the rotation about `axis` (0, 1, 2) is blocked.
    #[inline(always)]
    pub fn rotation(self, axis: usize) -> bool {
        self.0 & (8 << axis) != 0
    }

    /// Nothing blocked.
    #[inline(always)]
    pub fn is_free(self) -> bool {
        self == Self::FREE
    }

    /// Everything blocked: forces never move the body (YADE `Body::isDynamic` is false).
    #[inline(always)]
    pub fn is_fixed(self) -> bool {
        self == Self::ALL
    }
}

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
    /// Blocked degrees of freedom per body, or empty when no body has any (the common case,
    /// which the integration then never looks at): see [`Particles::blocked_dofs`].
    pub blocked: Vec<BlockedDofs>,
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
    /// V = 4/3·π·r³ — in the order `yade.utils.sphere` computes them, and with its powers:
    /// that is Python code, whose `radius**2` is the C library's `pow`, which is not always
    /// the correctly rounded `radius * radius` (r = 0.10331337325349302: one ulp above it).
    /// The compiler turns `powf(2.)` with a constant exponent into that product, so the
    /// exponent is hidden from it ([`std::hint::black_box`]).
    pub fn push(&mut self, pos: Vec3, radius: f64, density: f64, vel: Vec3, ang_vel: Vec3) {
        let volume = (4. / 3.) * PI * radius.powf(3.);
        let geom_inertia = (2. / 5.) * volume * radius.powf(std::hint::black_box(2.));
        self.radius.push(radius);
        self.mass.push(volume * density);
        self.inertia.push(geom_inertia * density);
        self.pos.push(pos);
        self.vel.push(vel);
        self.ang_vel.push(ang_vel);
        self.force.push(Vec3::zeros());
        self.torque.push(Vec3::zeros());
        if !self.blocked.is_empty() {
            self.blocked.push(BlockedDofs::FREE);
        }
    }

    /// Block degrees of freedom of body `k` (YADE `b.state.blockedDOFs = ...`).
    pub fn set_blocked(&mut self, k: usize, dofs: BlockedDofs) {
        if self.blocked.is_empty() {
            if dofs.is_free() {
                return;
            }
            self.blocked = vec![BlockedDofs::FREE; self.len()];
        }
        self.blocked[k] = dofs;
    }

    /// The blocked degrees of freedom of body `k`.
    #[inline(always)]
    pub fn blocked_dofs(&self, k: usize) -> BlockedDofs {
        self.blocked.get(k).copied().unwrap_or_default()
    }

    /// Whether any body has a blocked degree of freedom.
    pub fn any_blocked(&self) -> bool {
        self.blocked.iter().any(|d| !d.is_free())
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn blocked_dofs_read_and_spell_as_yade() {
        for (s, name) in [("", ""), ("zx", "xz"), ("XYZ", "XYZ"), ("ZyxXYz", "xyzXYZ")] {
            assert_eq!(BlockedDofs::parse(s).unwrap().name(), name);
        }
        assert!(BlockedDofs::parse("xyzXYZ").unwrap().is_fixed());
        assert!(BlockedDofs::parse("").unwrap().is_free());
        let xz = BlockedDofs::parse("xZ").unwrap();
        assert!(xz.translation(0) && !xz.translation(1) && !xz.translation(2));
        assert!(!xz.rotation(0) && !xz.rotation(1) && xz.rotation(2));
        assert!(BlockedDofs::parse("xw").unwrap_err().contains("'w'"));
        assert!(BlockedDofs::parse("xx").unwrap_err().contains("twice"));
    }

    #[test]
    fn blocked_stays_empty_until_something_is_blocked() {
        let mut p = Particles::default();
        for _ in 0..3 {
            p.push(Vec3::zeros(), 1.0, 1.0, Vec3::zeros(), Vec3::zeros());
        }
        p.set_blocked(1, BlockedDofs::FREE);
        assert!(p.blocked.is_empty() && !p.any_blocked());
        p.set_blocked(2, BlockedDofs::ALL);
        p.push(Vec3::zeros(), 1.0, 1.0, Vec3::zeros(), Vec3::zeros());
        assert_eq!(p.blocked.len(), 4);
        assert!(p.blocked_dofs(2).is_fixed() && p.blocked_dofs(3).is_free() && p.any_blocked());
    }
}
