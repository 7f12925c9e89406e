//! The least-squares problem of the critical-scaling fit: the data (τ*, p* and their SEMs per
//! state point), Eq. (5) for each quantity with its gradient, and the residuals and Jacobian
//! the solver reads.

use super::*;

/// τ*, p* and their SEMs at each state point, taken from a flow-curve file.
#[derive(Debug, Clone, PartialEq)]
pub struct ScalingData {
    /// φ.
    pub phi: Vec<f64>,
    /// γ̇*.
    pub gdot: Vec<f64>,
    /// τ* = η_τ γ̇*.
    pub tau: Vec<f64>,
    /// SEM of τ*.
    pub tau_sem: Vec<f64>,
    /// p* = η_p γ̇*.
    pub p: Vec<f64>,
    /// SEM of p*.
    pub p_sem: Vec<f64>,
}

impl ScalingData {
    /// From flow curves; every used value must be finite and positive.
    pub fn from_curves(fc: &FlowCurves) -> Result<Self> {
        let cols = [
            Column::Phi,
            Column::GdotStar,
            Column::EtaTau,
            Column::EtaTauSem,
            Column::EtaP,
            Column::EtaPSem,
        ];
        fc.require(&cols, &cols)?;
        let pts = &fc.points;
        Ok(Self {
            phi: pts.iter().map(|p| p.phi).collect(),
            gdot: pts.iter().map(|p| p.gdot_star).collect(),
            tau: pts.iter().map(|p| p.eta_tau * p.gdot_star).collect(),
            tau_sem: pts.iter().map(|p| p.eta_tau_sem * p.gdot_star).collect(),
            p: pts.iter().map(|p| p.eta_p * p.gdot_star).collect(),
            p_sem: pts.iter().map(|p| p.eta_p_sem * p.gdot_star).collect(),
        })
    }

    /// Number of state points.
    pub fn len(&self) -> usize {
        self.phi.len()
    }

    /// Whether there is no state point.
    pub fn is_empty(&self) -> bool {
        self.phi.is_empty()
    }

    /// The state points with these indices.
    pub fn subset(&self, idx: &[usize]) -> Self {
        let pick = |v: &Vec<f64>| idx.iter().map(|&i| v[i]).collect();
        Self {
            phi: pick(&self.phi),
            gdot: pick(&self.gdot),
            tau: pick(&self.tau),
            tau_sem: pick(&self.tau_sem),
            p: pick(&self.p),
            p_sem: pick(&self.p_sem),
        }
    }
}

/// Residuals of Eq. (5): τ* residuals for every state point, then p* residuals.
pub struct ScalingProblem<'a> {
    data: &'a ScalingData,
    ln_g: Vec<f64>,
}

impl<'a> ScalingProblem<'a> {
    /// The problem for `data`.
    pub fn new(data: &'a ScalingData) -> Self {
        Self {
            data,
            ln_g: data.gdot.iter().map(|g| g.ln()).collect(),
        }
    }
}

/// Where one quantity's coefficients sit in the parameter vector: the `nf` of its polynomial
/// f from `off_f`, the `ng` of g from `off_g`.
struct Layout {
    off_f: usize,
    nf: usize,
    off_g: usize,
    ng: usize,
}

/// The shear stress's coefficients.
const TAU: Layout = Layout {
    off_f: OFF_F_TAU,
    nf: NF,
    off_g: OFF_G_TAU,
    ng: NG_TAU,
};

/// The pressure's coefficients.
const PRESSURE: Layout = Layout {
    off_f: OFF_F_P,
    nf: NF,
    off_g: OFF_G_P,
    ng: NG_P,
};

/// One quantity's model value and, optionally, its gradient into `row` (length N_PARAMS).
fn model(t: &[f64], q: &Layout, phi: f64, ln_g: f64, row: Option<&mut [f64]>) -> f64 {
    let Layout {
        off_f,
        nf,
        off_g,
        ng,
    } = *q;
    let (phi_c, a, b, w) = (t[0], t[1], t[2], t[3]);
    let ga = (a * ln_g).exp();
    let gw = (w * ln_g).exp();
    let inv = (-b * ln_g).exp();
    let x = (phi - phi_c) * inv;
    let cf = &t[off_f..off_f + nf];
    let cg = &t[off_g..off_g + ng];
    let fa = poly(cf, x).exp();
    let gb = gw * poly(cg, x).exp();
    let val = ga * (fa + gb);
    if let Some(row) = row {
        let dpdx = ga * (fa * dpoly(cf, x) + gb * dpoly(cg, x));
        row[0] = -dpdx * inv;
        row[1] = ln_g * val;
        row[2] = -dpdx * x * ln_g;
        row[3] = ga * gb * ln_g;
        let mut xk = 1.0;
        for k in 0..nf.max(ng) {
            if k < nf {
                row[off_f + k] = ga * fa * xk;
            }
            if k < ng {
                row[off_g + k] = ga * gb * xk;
            }
            xk *= x;
        }
    }
    val
}

impl Problem for ScalingProblem<'_> {
    fn residual_count(&self) -> usize {
        2 * self.data.len()
    }

    fn residuals(&self, t: &[f64], r: &mut [f64]) {
        let d = self.data;
        let n = d.len();
        for i in 0..n {
            let tau = model(t, &TAU, d.phi[i], self.ln_g[i], None);
            let p = model(t, &PRESSURE, d.phi[i], self.ln_g[i], None);
            r[i] = (tau - d.tau[i]) / d.tau_sem[i];
            r[n + i] = (p - d.p[i]) / d.p_sem[i];
        }
    }

    fn jacobian(&self, t: &[f64], jac: &mut DMatrix<f64>) {
        let d = self.data;
        let n = d.len();
        let mut row = vec![0.0; N_PARAMS];
        jac.fill(0.0);
        for i in 0..n {
            row.fill(0.0);
            model(t, &TAU, d.phi[i], self.ln_g[i], Some(&mut row));
            for (k, v) in row.iter().enumerate() {
                jac[(i, k)] = v / d.tau_sem[i];
            }
            row.fill(0.0);
            model(t, &PRESSURE, d.phi[i], self.ln_g[i], Some(&mut row));
            for (k, v) in row.iter().enumerate() {
                jac[(n + i, k)] = v / d.p_sem[i];
            }
        }
    }
}
