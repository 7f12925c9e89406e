//! Regenerates the committed synthetic example data:
//!
//! ```text
//! cargo run --release --example make_flowcurves
//! ```
//!
//! * `examples/flowcurves_fine.csv`: the critical-scaling ansatz, Eq. (5), with the paper's
//!   φc = 0.6404, y/zν = 0.270, 1/zν = 0.233, ω/z = 0.31 on the fine grid 0.634 ≤ φ ≤ 0.645,
//!   10⁻⁹ ≤ γ̇* ≤ 10⁻³; relative SEM 2 % on η_τ and 1 % on η_p.
//! * `examples/flowcurves_coarse.csv`: the SGR prediction, Eq. (10), with the paper's coarse
//!   parameters on 0.40 ≤ φ ≤ 0.84; relative SEM 2 % on both viscosities.

use std::path::Path;

use rheodem::analysis::sgr::SgrParams;
use rheodem::analysis::synthetic::*;

fn main() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples");
    let fine = Noise {
        rel_tau: 0.02,
        rel_p: 0.01,
        seed: 2024,
    };
    let p = paper_scaling_params();
    let c = scaling_curves(&p, &fine_phis(), &paper_rates(), &fine);
    let f = |v: &[f64]| {
        v.iter()
            .map(|x| x.to_string())
            .collect::<Vec<_>>()
            .join(", ")
    };
    c.write(
        &dir.join("flowcurves_fine.csv"),
        &[
            "SYNTHETIC data, not a simulation: rheodem's critical-scaling ansatz, Eq. (5) of the paper,".into(),
            format!(
                "with phi_c = {}, y/znu = {}, 1/znu = {}, omega/z = {} (the paper's values) and scaling functions",
                p.phi_c, p.y_over_znu, p.one_over_znu, p.omega_over_z
            ),
            format!("ln f_tau = [{}], ln g_tau = [{}],", f(&p.f_tau), f(&p.g_tau)),
            format!("ln f_p = [{}], ln g_p = [{}] (polynomial coefficients in x).", f(&p.f_p), f(&p.g_p)),
            format!(
                "Noise: eta_tau x (1 + {} N(0,1)), eta_p x (1 + {} N(0,1)), ChaCha8 seed {}; SEM = relative noise x noiseless value.",
                fine.rel_tau, fine.rel_p, fine.seed
            ),
            "z (coordination) is not modelled and is written as nan. Regenerate: cargo run --release --example make_flowcurves".into(),
        ],
    )
    .expect("write fine");
    let coarse = Noise {
        rel_tau: 0.02,
        rel_p: 0.02,
        seed: 2025,
    };
    let s = SgrParams::paper_coarse();
    let c = sgr_curves(&s, &coarse_phis(), &paper_rates(), &coarse).expect("SGR predictions");
    c.write(
        &dir.join("flowcurves_coarse.csv"),
        &[
            "SYNTHETIC data, not a simulation: the soft-granular-rheology prediction, Eq. (10) of the paper, with".into(),
            format!(
                "the paper's coarse-range parameters phi_c0 = {}, a_phi = {}, b_phi = {}, c_phi = {}, d_phi = {},",
                s.phi_c0, s.a_phi, s.b_phi, s.c_phi, s.d_phi
            ),
            format!(
                "mu_c0 = {}, a_mu = {}, b_mu = {}, c_mu = {}, d_mu = {}; eta_tau = mu(J, p*) eta_p.",
                s.mu_c0, s.a_mu, s.b_mu, s.c_mu, s.d_mu
            ),
            format!(
                "Noise: eta_tau x (1 + {} N(0,1)), eta_p x (1 + {} N(0,1)), ChaCha8 seed {}; mu, p_star, j from the noisy viscosities.",
                coarse.rel_tau, coarse.rel_p, coarse.seed
            ),
            "z (coordination) is not modelled and is written as nan. Regenerate: cargo run --release --example make_flowcurves".into(),
        ],
    )
    .expect("write coarse");
    println!("wrote examples/flowcurves_fine.csv and examples/flowcurves_coarse.csv");
}
