//! The batch step of resolution 0 (`src/engine/batch.rs`, the law's stages in
//! `src/law/batch.rs`) against the scalar kernel of the same terms, bit for bit — both the
//! variant the processor selects (AVX2 where it has it) and the baseline-instruction-set one.
//!
//! A simulation uses its kernel's batch step for every pair on the common path and the scalar
//! kernel for the rest (new pairs, ends, sub-steps, second roots, contact switches). Run with
//! and without the batch (`Kernel::without_batch`), every body's position, velocity, angular
//! velocity, force and torque must have the same bits after every step, and every interaction's
//! state at the end; the warning counts too. Checked for each of the 12 kernels with a fluid on
//! a 256-sphere frictional scene compressed hard enough for asperity contacts, Coulomb slip and
//! contact switches, with the counts showing that both paths ran; on a sheared dense scene where
//! the batch takes nearly every pair; and that resolutions other than 0 never take it.

mod common;

use std::path::Path;

use common::{body_bits, scene_with, state_bits, vbits};

use rheodem::config::scene::Scene;
use rheodem::engine::simulation::Simulation;
use rheodem::law::terms::Terms;
use rheodem::law::{LubricationState, Resolution};

fn small_scene(name: &str) -> Scene {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("reference/small")
        .join(name)
        .join("scene.toml");
    Scene::from_file(&path).expect("scene")
}

/// The frictional 256-sphere scene compressed ten times faster than its reference run and with
/// radii 0.04% larger, so that pairs reach asperity contact (and, with friction, the Coulomb
/// limit) within a few dozen steps.
fn contact_scene() -> Scene {
    let mut sc = small_scene("r256_phi062_friction_shear_compress");
    sc.cell.vel_grad *= 10.0;
    // Radii 0.04% larger: the closest pairs start just outside the asperity height 2εa.
    for s in &mut sc.spheres {
        s.radius *= 1.0004;
    }
    sc
}

/// What a compared run saw: pair steps in all, on the batch path, in contact, slipping.
#[derive(Debug, Default)]
struct Seen {
    pair_steps: u64,
    batched: u64,
    contacts: u64,
    slips: u64,
}

/// Run `sc` with and without the batch for `steps` steps, asserting the same bits throughout.
fn compare(sc: &Scene, dt: f64, steps: usize, what: &str) -> Seen {
    let mut batch = sc.simulation(dt);
    let mut portable = sc.simulation(dt);
    portable.kernel = portable.kernel.with_portable_batch();
    let mut scalar = sc.simulation(dt);
    scalar.kernel = scalar.kernel.without_batch();
    assert!(scalar.kernel.batch().is_none());
    let mut seen = Seen::default();
    for step in 0..steps {
        let a = batch.step();
        let b = scalar.step();
        let c = portable.step();
        assert_eq!(format!("{a:?}"), format!("{b:?}"), "{what}: step {step}");
        assert_eq!(format!("{c:?}"), format!("{b:?}"), "{what}: step {step}");
        assert!(a.is_ok(), "{what}: step {step}: {a:?}");
        let bits = body_bits(&scalar);
        assert!(
            body_bits(&batch) == bits,
            "{what}: bodies differ after step {step}"
        );
        assert!(
            body_bits(&portable) == bits,
            "{what}: bodies differ after step {step} (baseline instruction set)"
        );
        assert_eq!(batch.events, scalar.events, "{what}: step {step}");
        assert_eq!(portable.events, scalar.events, "{what}: step {step}");
        seen.pair_steps += batch.interaction_count() as u64;
        seen.contacts += batch.contacts() as u64;
        seen.slips += batch.live_interactions().filter(|it| it.state.slip).count() as u64;
    }
    let (x, y) = (batch.states(), scalar.states());
    assert_eq!(x.len(), y.len(), "{what}");
    for ((p, ps), (q, qs)) in x.iter().zip(&y) {
        assert_eq!(p.key(), q.key(), "{what}");
        assert_eq!(state_bits(ps), state_bits(qs), "{what}: pair {:?}", p.key());
        assert_eq!(p.normal.map(|n| vbits(&n)), q.normal.map(|n| vbits(&n)));
    }
    assert_eq!(scalar.counters.batched, 0);
    seen.batched = batch.counters.batched;
    seen
}

#[test]
fn the_batch_equals_the_scalar_kernel_for_every_kernel_with_a_fluid() {
    let base = contact_scene();
    let mut kernels = 0;
    for terms in Terms::all_kernels().into_iter().filter(|t| t.fluid) {
        kernels += 1;
        let sc = scene_with(&base, terms);
        assert!(sc.simulation(0.0219).kernel.batch().is_some());
        let seen = compare(&sc, 0.0219, 80, &terms.name());
        // Both paths ran: most pair steps in the batch, some through the scalar kernel.
        assert!(
            seen.batched * 10 > seen.pair_steps * 8,
            "{}: {seen:?}",
            terms.name()
        );
        assert!(seen.batched < seen.pair_steps, "{}: {seen:?}", terms.name());
        assert!(seen.contacts > 100, "{}: {seen:?}", terms.name());
        if terms.tangential {
            assert!(seen.slips > 0, "{}: {seen:?}", terms.name());
        }
    }
    assert_eq!(kernels, 12);
}

#[test]
fn the_batch_takes_nearly_every_pair_of_a_sheared_dense_scene() {
    let sc = small_scene("r256_phi062_shear");
    let seen = compare(&sc, 0.0219, 200, "r256_phi062_shear");
    assert!(seen.batched * 100 > seen.pair_steps * 98, "{seen:?}");
}

#[test]
fn other_resolutions_never_take_the_batch() {
    for resolution in [
        Resolution::NewtonRaphson,
        Resolution::Dichotomy,
        Resolution::ExactAdim,
    ] {
        let mut sc = small_scene("r64_phi055_shear");
        sc.law.resolution = resolution;
        sc.fluid.keps = 1.0;
        let seen = compare(&sc, 0.02, 30, &format!("{resolution:?}"));
        assert_eq!(seen.batched, 0, "{resolution:?}");
        assert!(seen.pair_steps > 0);
    }
}

/// The bitwise comparison can fail: one ulp more on one coordinate gives other bits.
#[test]
fn the_comparison_sees_one_ulp() {
    let sc = small_scene("r256_phi062_shear");
    let mut a = sc.simulation(0.02);
    let mut b = sc.simulation(0.02);
    b.particles.pos[7].x = f64::from_bits(b.particles.pos[7].x.to_bits() + 1);
    let mut differ = false;
    for _ in 0..5 {
        a.step().expect("step");
        b.step().expect("step");
        differ |= body_bits(&a) != body_bits(&b);
    }
    assert!(differ);
}

/// Steps nobody observes may skip the observer-only outputs (`Simulation::observe_parts`):
/// the bodies keep the same bits every step, and on an observed step every pair's state and
/// the stress decomposition are those of a run that writes them every step — on the contact
/// scene, where the parts change fast.
#[test]
fn unobserved_steps_change_nothing_but_the_skipped_outputs() {
    let sc = contact_scene();
    let mut always = sc.simulation(0.02);
    let mut sometimes = sc.simulation(0.02);
    let mut skipped_differ = false;
    for step in 0..120 {
        sometimes.observe_parts = step % 10 == 0;
        always.step().expect("step");
        sometimes.step().expect("step");
        assert_eq!(
            always.body_bits(),
            sometimes.body_bits(),
            "bodies at step {step}"
        );
        let states = |s: &Simulation| {
            s.live_pairs()
                .map(|(it, obs)| state_bits(&LubricationState::join(&it.state, obs)))
                .collect::<Vec<_>>()
        };
        if sometimes.observe_parts {
            assert_eq!(states(&always), states(&sometimes), "states at step {step}");
            let stress = |s: &mut Simulation| {
                s.compact();
                rheodem::engine::stress::stresses(&s.cell, &s.particles, s.live_pairs())
            };
            assert_eq!(
                stress(&mut always),
                stress(&mut sometimes),
                "stress at step {step}"
            );
        } else {
            skipped_differ |= states(&always) != states(&sometimes);
        }
    }
    assert!(
        skipped_differ,
        "unobserved steps really skip the outputs (else this test shows nothing)"
    );
    assert!(always.contacts() > 0, "the scene reached asperity contact");
}
