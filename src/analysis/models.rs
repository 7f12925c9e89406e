//! Rigid-suspension reference curves drawn in the paper's Figs. 1 and 2 (Sec. IV): μ(J) and
//! φ(J) laws of frictionless-limit dense suspensions, with their jamming point set to the
//! critical-scaling φc = 0.6404 and nothing else changed.
//!
//! Both are of the form φ(J) = φc/(1 + b J^½), so below jamming J = ((φc/φ − 1)/b)², and the
//! viscosities are η_p = 1/J, η_τ = μ(J)/J (J = η₀γ̇/p).
//!
//! * Boyer, Guazzelli & Pouliquen, PRL 107, 188301 (2011):
//!   μ(J) = μ₁ + (μ₂ − μ₁)/(1 + J₀/J) + J + (5/2) φm J^½, φ(J) = φm/(1 + J^½),
//!   μ₁ = 0.32, μ₂ = 0.7, J₀ = 0.005 (φm = 0.585 in the original, φc here).
//! * Chèvremont, Chareyre & Bodiguel, PRF 4, 064302 (2019): taken here as
//!   μ(J) = μc + a J^½ + J, φ(J) = φc/(1 + b J^½) with μc = 0.36 (the value the paper quotes for
//!   this model, Sec. IV) and a = 1.6, b = 1. The form and the values of a and b are this
//!   crate's reading and have not been checked against the 2019 article; they are parameters
//!   of [`Chevremont2019`] so that a user can set the published ones.

/// A rigid-particle μ(J), φ(J) rheology.
pub trait RigidModel {
    /// The jamming point φc.
    fn phi_c(&self) -> f64;
    /// Friction coefficient μ(J).
    fn mu_of_j(&self, j: f64) -> f64;
    /// The b of φ(J) = φc/(1 + b J^½).
    fn b(&self) -> f64;
    /// A short label for legends.
    fn label(&self) -> &'static str;

    /// Viscous number at φ < φc: J = ((φc/φ − 1)/b)²; `None` at or above jamming.
    fn j_of_phi(&self, phi: f64) -> Option<f64> {
        if phi > 0.0 && phi < self.phi_c() {
            Some(((self.phi_c() / phi - 1.0) / self.b()).powi(2))
        } else {
            None
        }
    }
    /// η_p = 1/J at φ < φc.
    fn eta_p(&self, phi: f64) -> Option<f64> {
        self.j_of_phi(phi).map(|j| 1.0 / j)
    }
    /// η_τ = μ(J)/J at φ < φc.
    fn eta_tau(&self, phi: f64) -> Option<f64> {
        self.j_of_phi(phi).map(|j| self.mu_of_j(j) / j)
    }
    /// μ(J(φ)) at φ < φc.
    fn mu(&self, phi: f64) -> Option<f64> {
        self.j_of_phi(phi).map(|j| self.mu_of_j(j))
    }
}

/// Boyer, Guazzelli & Pouliquen (2011).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bgp2011 {
    /// Jamming point (0.6404 in the paper's figures).
    pub phi_c: f64,
    /// μ₁ = μc.
    pub mu_1: f64,
    /// μ₂.
    pub mu_2: f64,
    /// J₀.
    pub j0: f64,
}

impl Bgp2011 {
    /// The published constants with the given jamming point.
    pub fn new(phi_c: f64) -> Self {
        Self {
            phi_c,
            mu_1: 0.32,
            mu_2: 0.7,
            j0: 0.005,
        }
    }
}

impl RigidModel for Bgp2011 {
    fn phi_c(&self) -> f64 {
        self.phi_c
    }
    fn mu_of_j(&self, j: f64) -> f64 {
        self.mu_1 + (self.mu_2 - self.mu_1) / (1.0 + self.j0 / j) + j + 2.5 * self.phi_c * j.sqrt()
    }
    fn b(&self) -> f64 {
        1.0
    }
    fn label(&self) -> &'static str {
        "Boyer et al. 2011"
    }
}

/// Chèvremont, Chareyre & Bodiguel (2019), as read by this crate (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Chevremont2019 {
    /// Jamming point (0.6404 in the paper's figures).
    pub phi_c: f64,
    /// μc (0.36).
    pub mu_c: f64,
    /// a of μ = μc + a J^½ + J.
    pub a: f64,
    /// b of φ = φc/(1 + b J^½).
    pub b: f64,
}

impl Chevremont2019 {
    /// μc = 0.36, a = 1.6, b = 1 with the given jamming point.
    pub fn new(phi_c: f64) -> Self {
        Self {
            phi_c,
            mu_c: 0.36,
            a: 1.6,
            b: 1.0,
        }
    }
}

impl RigidModel for Chevremont2019 {
    fn phi_c(&self) -> f64 {
        self.phi_c
    }
    fn mu_of_j(&self, j: f64) -> f64 {
        self.mu_c + self.a * j.sqrt() + j
    }
    fn b(&self) -> f64 {
        self.b
    }
    fn label(&self) -> &'static str {
        "Chèvremont et al. 2019"
    }
}

/// The jamming point both reference models use in the paper's figures.
pub const PHI_C_FIGURES: f64 = 0.6404;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bgp_normal_viscosity_is_phi_squared_over_distance_squared() {
        // φ(J) = φc/(1 + √J) ⇒ η_p = 1/J = φ²/(φc − φ)², the BGP normal viscosity.
        let m = Bgp2011::new(PHI_C_FIGURES);
        for phi in [0.4, 0.55, 0.63] {
            let want = phi * phi / (PHI_C_FIGURES - phi).powi(2);
            assert!((m.eta_p(phi).unwrap() / want - 1.0).abs() < 1e-12);
        }
        assert!(m.eta_p(0.6404).is_none() && m.eta_p(0.7).is_none());
    }

    #[test]
    fn bgp_shear_viscosity_matches_its_closed_form() {
        // η_s = 1 + (5/2)φ(1 − φ/φc)⁻¹ + μ₁/J + (μ₂ − μ₁)/(J + J₀), J = (φc/φ − 1)².
        let m = Bgp2011::new(PHI_C_FIGURES);
        let phi = 0.5;
        let j = (PHI_C_FIGURES / phi - 1.0f64).powi(2);
        let want = 1.0 + 2.5 * phi / (1.0 - phi / PHI_C_FIGURES) + 0.32 / j + 0.38 / (j + 0.005);
        assert!((m.eta_tau(phi).unwrap() / want - 1.0).abs() < 1e-12);
    }

    #[test]
    fn friction_tends_to_mu_c_at_jamming_and_viscosity_diverges_as_power_two() {
        for (m, mu_c) in [
            (&Bgp2011::new(PHI_C_FIGURES) as &dyn RigidModel, 0.32),
            (&Chevremont2019::new(PHI_C_FIGURES), 0.36),
        ] {
            let mu = m.mu(PHI_C_FIGURES - 1e-9).unwrap();
            assert!((mu - mu_c).abs() < 1e-3, "{}: {mu}", m.label());
            // d ln η_p / d ln(φc − φ) → −2
            let (d1, d2) = (1e-5, 2e-5);
            let s = (m.eta_p(PHI_C_FIGURES - d2).unwrap().ln()
                - m.eta_p(PHI_C_FIGURES - d1).unwrap().ln())
                / (d2 / d1).ln();
            assert!((s + 2.0).abs() < 1e-3, "{}: {s}", m.label());
        }
    }
}
