//! The coupled integrator's flow-curve points (`integrator = "coupled"`, its default settings)
//! against rheodem's own leapfrog (YADE's integrator, ported; held to YADE at every level, see
//! `tests/implicit_rheology.rs`), with replicas, at the four slow rheology points
//! (`reference/rheology/NAME/suspension.toml`: N = 400, γ̇* = 10⁻⁴, St = 7·10⁻³, φ = 0.50, 0.60,
//! 0.64, 0.70, strain 4 averaged over the last 3).
//!
//! Each point is rerun with the coupled integrator for the seeds of the leapfrog replicas in
//! `reference/rheology/integrators/runs.csv` (its compression at the first dt, 0.15 t_contact;
//! its shear with dt adapting to strain_per_step = 5·10⁻⁴), and the replica means of η_τ, η_p,
//! μ and Z must lie within 2 combined replica standard errors of the leapfrog's, with at least 3
//! times fewer steps. The runs that made `reference/rheology/integrators/coupled_runs.csv` are
//! the same (`INTEGRATORS=coupled ci/integrators_rheology.sh DIR`). Slow (about 15 minutes on 2
//! cores): `cargo test --release --test coupled_rheology -- --ignored`.

#[path = "common/integrators.rs"]
mod integrators;

#[test]
#[ignore = "slow: the whole protocol, three seeds, at every rheology reference point"]
fn coupled_flow_curve_points_agree_with_the_leapfrog_replicas() {
    integrators::agrees_with_the_leapfrog("coupled", 2.0, 3.0);
}
