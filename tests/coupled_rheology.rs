//! The coupled integrator's flow-curve points (`integrator = "coupled"`, its default settings)
//! against rheodem's own leapfrog (YADE's integrator, ported; held to YADE at every level, see
//! `tests/implicit_rheology.rs`), with replicas, at the four slow rheology points
//! (`reference/rheology/NAME/suspension.toml`: N = 400, γ̇* = 10⁻⁴, St = 7·10⁻³, φ = 0.50, 0.60,
//! 0.64, 0.70, strain 4 averaged over the last 3).
//!
//! Each point is rerun with the coupled integrator for the seeds of the leapfrog replicas in
//! `reference/rheology/integrators/runs.csv` (its compression YADE's leapfrog's, at the
//! leapfrog's dt; its shear with dt adapting to strain_per_step = 5·10⁻⁴), and the replica means of η_τ, η_p,
//! μ and Z must lie within 2 combined replica standard errors of the leapfrog's, with at least 3
//! times fewer steps. The runs that made `reference/rheology/integrators/coupled_runs.csv` are
//! the same (`INTEGRATORS=coupled ci/integrators_rheology.sh DIR`). Slow (about 15 minutes on 2
//! cores): `cargo test --release --test coupled_rheology -- --ignored`. Four points at the
//! paper's St run in the test command (the second test, about 1.5 minutes on a quiet machine).

#[path = "common/integrators.rs"]
mod integrators;

#[test]
#[ignore = "slow: the whole protocol, three seeds, at every rheology reference point"]
fn coupled_flow_curve_points_agree_with_the_leapfrog_replicas() {
    integrators::agrees_with_the_leapfrog(integrators::RHEOLOGY, "coupled", 2.0, 3.0);
}

/// At the paper's St = 7·10⁻⁴ (`reference/rheology_paper_st/`: N = 250, φ = 0.60,
/// γ̇* = 10⁻³, 10⁻⁴, 10⁻⁵ and 10⁻⁷, strain 3 averaged over the last 2), the coupled replicas
/// against the committed leapfrog replicas (each 5–13 minutes of leapfrog; the coupled ones
/// 12–26 s each). The compression is the leapfrog's in both, so the runs start their shear from
/// the same states: at 10⁻³ they stay close (0.01 combined replica standard errors apart), at
/// the lower rates they part (largest gap 1.98, η_p at 10⁻⁴: the bar of 2 is met, only
/// just; 1.15 at most at 10⁻⁵ and 10⁻⁷; see the folder's README). 2 combined errors and 20
/// times fewer steps are required.
#[test]
fn coupled_replicas_at_the_paper_st_agree_with_the_leapfrog_replicas() {
    integrators::agrees_with_the_leapfrog(integrators::PAPER_ST, "coupled", 2.0, 20.0);
}
