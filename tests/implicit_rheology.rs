//! The implicit integrator's flow-curve points against rheodem's own leapfrog (YADE's integrator,
//! ported), with replicas, at the four slow rheology points
//! (`reference/rheology/NAME/suspension.toml`).
//!
//! The reference, `reference/rheology/integrators/runs.csv` (`ci/integrators_rheology.sh`), holds
//! **rheodem's** leapfrog runs of each point for seeds 1..n (steady η_τ, η_p, μ, Z and the number
//! of steps), not YADE's: a YADE run of one point takes 8–15 minutes here, so YADE replicas of all
//! four points were not made. rheodem's leapfrog stands in for YADE soundly because it is held to
//! YADE directly at every level: step for step on small scenes of 2 to 256 spheres
//! (`tests/small_references.rs`: cell and counts bit for bit, stresses to round-off over the first
//! 100 steps and within 10× YADE's own round-off divergence after), through a whole
//! compress-then-shear run (every column within 10⁻⁸, `tests/protocol_reference.rs`); and at
//! rheology level on seed 1 of
//! these same four points, whose steady values agree with YADE's committed runs of them
//! (`tests/rheology_references.rs`; the seed-1 leapfrog rows of `runs.csv` are runs of the same
//! inputs, seed 1 and dt = 0.15 t_rot). Replica means of the leapfrog are held to YADE's replica
//! means at a smaller point (N = 300, γ̇* = 10⁻³, five seeds) by `tests/rheology_ci.rs`.
//!
//! Single runs of two integrators follow different trajectories from the first step, so their
//! steady means differ by the scatter between independent realisations, which a single run's
//! autocorrelation standard error underestimates several-fold. The comparison is therefore
//! between replicas: this test reruns the implicit integrator for the same seeds
//! (dt = 0.15 t_contact) and asks that the replica means agree within 3 combined replica standard
//! errors (sample sd / √n for each integrator). It also checks that the implicit runs take at
//! least 3 times fewer steps. Any NaN (a value, a gap, the step ratio) fails. Slow (about 10
//! minutes on 2 cores): `cargo test --release --test implicit_rheology -- --ignored`.

#[path = "common/integrators.rs"]
mod integrators;

#[test]
#[ignore = "slow: the whole protocol, three seeds, at every rheology reference point"]
fn implicit_flow_curve_points_agree_with_the_leapfrog_replicas() {
    integrators::agrees_with_the_leapfrog(integrators::RHEOLOGY, "implicit", 3.0, 3.0);
}
