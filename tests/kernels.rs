//! The scene-minimal kernels (`src/engine/kernel.rs`) against the full kernel.
//!
//! For every one of the 15 specialised kernels, on a law, fluid and material with exactly its
//! terms (the others switched off or zeroed), the specialised kernel and the full kernel
//! (`geometry::sc_geom` + `LubricationLaw::apply`, every term at run time) must produce the same
//! bits: forces, torques, every field of the pair state, the normal carried to the next step,
//! the warning counts and the errors. Checked
//!
//! * on seeded random pairs (ChaCha8): random materials, fluids, resolutions and θ, random cells
//!   and images, pairs created fresh or carried in the middle of their life with a random state,
//!   each followed over a prescribed random motion for many steps;
//! * on a short many-body run (the 256-sphere frictional scene of `reference/small`, compressed
//!   further so that pairs reach asperity contact), every body's position, velocity, angular
//!   velocity, force and torque after every step, and every interaction's state at the end;
//!
//! and that the checks can fail: dropping any one term from a kernel changes the result on
//! these same cases. `Kernel::select` is checked over every combination of the scene's switches.
//!
//! The one documented difference: where no term makes a torque, the specialised kernel writes
//! +0 torques and the full kernel's are ±0 (0 crossed with the normal); they are compared as
//! numbers there, and the per-body torques, which sum them from +0, bit for bit.

mod common;

use std::path::Path;

use common::{body_bits, scene_with, state_bits, vbits};

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rheodem::config::scene::Scene;
use rheodem::engine::cell::PeriodicCell;
use rheodem::engine::geometry::BodyMotion;
use rheodem::engine::kernel::{Kernel, PairInput};
use rheodem::engine::simulation::Simulation;
use rheodem::error::LawError;
use rheodem::law::terms::Terms;
use rheodem::law::{
    FluidParams, LawEvents, LawOutcome, LubricationLaw, LubricationState, Material, PairParams,
    Resolution,
};
use rheodem::vec3::{cross, norm, Mat3, Vec3};

// ---------------------------------------------------------------------------------------------
// Bitwise comparison

/// One pair: the law's output, its history and its counts, as a kernel leaves them.
#[derive(Debug, Clone)]
struct PairRun {
    state: LubricationState,
    normal: Option<Vec3>,
    events: LawEvents,
}

/// The differences between two results of the same step, empty when bit for bit the same.
/// `zero_torques`: the kernel has no torque term (torques compared as numbers, and must be 0).
fn differences(
    full: (&Result<LawOutcome, LawError>, &PairRun),
    kern: (&Result<LawOutcome, LawError>, &PairRun),
    zero_torques: bool,
) -> Vec<String> {
    let mut d = Vec::new();
    match (full.0, kern.0) {
        (Err(a), Err(b)) => {
            if format!("{a:?}") != format!("{b:?}") {
                d.push(format!("errors {a:?} / {b:?}"));
            }
        }
        (Ok(LawOutcome::Ended), Ok(LawOutcome::Ended)) => {}
        (
            Ok(LawOutcome::Applied {
                force1: f1,
                torque1: a1,
                torque2: a2,
            }),
            Ok(LawOutcome::Applied {
                force1: f2,
                torque1: b1,
                torque2: b2,
            }),
        ) => {
            if vbits(f1) != vbits(f2) {
                d.push(format!("force {f1:?} / {f2:?}"));
            }
            if zero_torques {
                let zero = Vec3::zeros();
                if *a1 != zero || *a2 != zero {
                    d.push(format!(
                        "full kernel torques {a1:?} {a2:?} without a torque term"
                    ));
                }
                if vbits(b1) != vbits(&zero) || vbits(b2) != vbits(&zero) {
                    d.push(format!("kernel torques {b1:?} {b2:?} are not +0"));
                }
            } else if vbits(a1) != vbits(b1) || vbits(a2) != vbits(b2) {
                d.push(format!("torques {a1:?} {a2:?} / {b1:?} {b2:?}"));
            }
        }
        (a, b) => d.push(format!("outcomes {a:?} / {b:?}")),
    }
    if state_bits(&full.1.state) != state_bits(&kern.1.state) {
        d.push(format!("states {:?} / {:?}", full.1.state, kern.1.state));
    }
    if full.1.normal.map(|n| vbits(&n)) != kern.1.normal.map(|n| vbits(&n)) {
        d.push(format!("normals {:?} / {:?}", full.1.normal, kern.1.normal));
    }
    if full.1.events != kern.1.events {
        d.push(format!("events {:?} / {:?}", full.1.events, kern.1.events));
    }
    d
}

// ---------------------------------------------------------------------------------------------
// Random pairs

fn log_uniform(rng: &mut ChaCha8Rng, lo: f64, hi: f64) -> f64 {
    (lo.ln() + (hi.ln() - lo.ln()) * rng.random::<f64>()).exp()
}

fn uniform(rng: &mut ChaCha8Rng, lo: f64, hi: f64) -> f64 {
    lo + (hi - lo) * rng.random::<f64>()
}

fn random_vec(rng: &mut ChaCha8Rng, scale: f64) -> Vec3 {
    Vec3::new(
        uniform(rng, -1., 1.),
        uniform(rng, -1., 1.),
        uniform(rng, -1., 1.),
    ) * scale
}

fn random_unit(rng: &mut ChaCha8Rng) -> Vec3 {
    loop {
        let v = random_vec(rng, 1.0);
        let n = norm(&v);
        if n > 0.1 && n <= 1.0 {
            return v / n;
        }
    }
}

/// A pair in prescribed motion: everything but the terms.
#[derive(Debug, Clone)]
struct PairCase {
    law: LubricationLaw,
    fluid: FluidParams,
    young: f64,
    poisson: f64,
    radius: [f64; 2],
    cell: PeriodicCell,
    cell_dist: [i32; 3],
    /// Positions, velocities, angular velocities at step 0 (body 2 as stored: before the shift).
    motion: BodyMotion,
    /// Random changes of the velocities per step.
    kick: f64,
    spin_kick: f64,
    dt: f64,
    steps: usize,
    /// `None`: a fresh interaction; otherwise the state and previous normal it carries.
    carried: Option<(LubricationState, Vec3)>,
}

fn random_case(rng: &mut ChaCha8Rng) -> PairCase {
    let resolution = match rng.random_range(0..10) {
        0..=4 => Resolution::Exact,
        5 => Resolution::NewtonRaphson,
        6 => Resolution::Dichotomy,
        _ => Resolution::ExactAdim,
    };
    let theta = [0.5, 0.55, 1.0, uniform(rng, 0.5, 1.0)][rng.random_range(0..4)];
    let law = LubricationLaw {
        resolution,
        theta,
        max_dist: [2.0, 1.0, 0.1][rng.random_range(0..3)],
        ..LubricationLaw::default()
    };
    let eps = log_uniform(rng, 1e-3, 2e-2);
    let fluid = FluidParams {
        eta: log_uniform(rng, 0.1, 10.0),
        eps,
        keps: [1.0, 5e4, log_uniform(rng, 1.0, 1e3)][rng.random_range(0..3)],
    };
    let radius = [uniform(rng, 0.7, 1.3), uniform(rng, 0.7, 1.3)];
    let a = (radius[0] + radius[1]) / 2.;
    let young = log_uniform(rng, 0.5, 5.0);
    // The gap to start from, in units of a: from beyond MaxDist down to asperity contact and
    // (rarely) a small overlap.
    let gap = match rng.random_range(0..10) {
        0 => -log_uniform(rng, 1e-6, 1e-3) * a,
        1..=4 => log_uniform(rng, 1e-4, 1e-2) * a,
        5..=8 => log_uniform(rng, 1e-2, 1.0) * a,
        _ => uniform(rng, 1.0, 2.5) * law.max_dist * a,
    };
    let n = random_unit(rng);
    let side = uniform(rng, 8.0, 12.0);
    let h = Mat3::new(
        side,
        uniform(rng, -0.3, 0.3) * side,
        0.0,
        0.0,
        side * uniform(rng, 0.9, 1.1),
        uniform(rng, -0.1, 0.1) * side,
        0.0,
        0.0,
        side,
    );
    let vel_grad = if rng.random_range(0..3) == 0 {
        Mat3::zeros()
    } else {
        Mat3::from_fn(|_, _| uniform(rng, -1.0, 1.0) * log_uniform(rng, 1e-4, 1e-1))
    };
    // Time scale of the gap: the viscous time 3 nu_n/(2 kn a) = 3 pi eta a/(2 kn), kn ~ E a.
    let t_visc = 1.5 * std::f64::consts::PI * fluid.eta / young;
    let dt = log_uniform(rng, 1e-4, 0.3) * t_visc;
    let mut cell = PeriodicCell::new(h, vel_grad);
    cell.commit_vel_grad();
    cell.integrate_and_update(dt);
    let cell_dist = if rng.random_range(0..3) == 0 {
        [
            rng.random_range(-1..=1),
            rng.random_range(-1..=1),
            rng.random_range(-1..=1),
        ]
    } else {
        [0; 3]
    };
    let pos1 = random_vec(rng, side / 2.);
    let image = pos1 + n * (radius[0] + radius[1] + gap);
    let pos2 = image - cell.shift_pos(&cell_dist);
    // Relative motion: approach (or separation), sliding and spins.
    let speed = log_uniform(rng, 1e-5, 1e-1) * a / t_visc;
    let approach = if rng.random_range(0..4) == 0 {
        speed
    } else {
        -speed
    };
    let slide_speed = log_uniform(rng, 1e-5, 1e-1) * a / t_visc;
    let slide = random_vec(rng, slide_speed);
    let slide = slide - n * slide.dot(&n);
    let spin = log_uniform(rng, 1e-5, 1.0) / t_visc;
    let motion = BodyMotion {
        pos1,
        pos2,
        vel1: Vec3::zeros(),
        vel2: n * approach + slide,
        ang_vel1: if rng.random_range(0..5) == 0 {
            Vec3::zeros()
        } else {
            random_vec(rng, spin)
        },
        ang_vel2: random_vec(rng, spin),
    };
    let carried = if rng.random_range(0..2) == 0 {
        None
    } else {
        // A pair in the middle of its life: a previous normal close to the current one and a
        // state near equilibrium at this gap.
        let prev_n = {
            let tilt = log_uniform(rng, 1e-8, 1e-2);
            let p = n + random_vec(rng, tilt);
            p / norm(&p)
        };
        let un = gap;
        let ue = log_uniform(rng, 1e-8, 1e-3) * a * if un < 0. { 1.0 } else { 0.5 };
        let u = if un - ue > 0. {
            un - ue
        } else {
            log_uniform(rng, 1e-5, 1e-3) * a
        };
        let mut s = LubricationState::new();
        s.u = u;
        s.ue = un - u;
        s.prev_un = un + approach * dt;
        s.prev_dot_u = uniform(rng, -1.0, 1.0) * u * young * a * 1e-3;
        s.delta = (u / a).ln();
        s.contact = u < 2. * eps * a;
        let tangent = cross(&prev_n, &random_unit(rng));
        s.shear_force = tangent * log_uniform(rng, 1e-10, 1e-2) * young * a;
        s.cs = uniform(rng, 0.0, 1.0);
        s.slip = rng.random_range(0..2) == 0;
        Some((s, prev_n))
    };
    PairCase {
        law,
        fluid,
        young,
        poisson: uniform(rng, 0.2, 0.45),
        radius,
        cell,
        cell_dist,
        motion,
        kick: log_uniform(rng, 1e-6, 1e-2) * a / t_visc,
        spin_kick: log_uniform(rng, 1e-6, 1e-1) / t_visc,
        dt,
        steps: rng.random_range(5..60),
        carried,
    }
}

/// The law, fluid and material of `case` with exactly `terms`; `extra` decides the switches
/// that do not matter (roll and twist when dry, the friction angle without tangential force)
/// and the friction angle.
fn with_terms(
    case: &PairCase,
    terms: Terms,
    extra: &mut ChaCha8Rng,
) -> (LubricationLaw, FluidParams, Material) {
    let law = LubricationLaw {
        tangential: terms.tangential,
        roll: if terms.fluid {
            terms.roll
        } else {
            extra.random()
        },
        twist: if terms.fluid {
            terms.twist
        } else {
            extra.random()
        },
        ..case.law
    };
    let fluid = FluidParams {
        eta: if terms.fluid { case.fluid.eta } else { 0.0 },
        ..case.fluid
    };
    let friction_angle = if terms.friction || (!terms.tangential && extra.random()) {
        uniform(extra, 0.05, 1.2)
    } else {
        0.0
    };
    let material = Material {
        young: case.young,
        poisson: case.poisson,
        density: 1.0,
        friction_angle,
    };
    (law, fluid, material)
}

/// Run `case` through `kernel` step by step, calling `each` with every step's output.
fn run_pair(
    case: &PairCase,
    law: &LubricationLaw,
    fluid: &FluidParams,
    material: &Material,
    kernel: &Kernel,
    mut each: impl FnMut(usize, &Result<LawOutcome, LawError>, &PairRun),
) {
    let params =
        PairParams::from_materials(material, case.radius[0], material, case.radius[1], fluid);
    let (state, normal) = match &case.carried {
        Some((s, n)) => (*s, Some(*n)),
        None => (LubricationState::new(), None),
    };
    let mut run = PairRun {
        state,
        normal,
        events: LawEvents::default(),
    };
    // The motion's own random kicks, the same for every kernel.
    let mut rng = ChaCha8Rng::seed_from_u64(case.steps as u64 ^ case.dt.to_bits());
    let mut m = case.motion;
    for k in 0..case.steps {
        let input = PairInput {
            // The kernel takes the interacting image of body 2.
            motion: BodyMotion {
                pos2: m.pos2 + case.cell.shift_pos(&case.cell_dist),
                ..m
            },
            radius1: case.radius[0],
            radius2: case.radius[1],
            cell: &case.cell,
            cell_dist: case.cell_dist,
            dt: case.dt,
        };
        let out = kernel.step(
            law,
            &input,
            &params,
            &mut run.state,
            &mut run.normal,
            &mut run.events,
        );
        each(k, &out, &run);
        if !matches!(out, Ok(LawOutcome::Applied { .. })) {
            break;
        }
        m.pos1 += m.vel1 * case.dt;
        m.pos2 += m.vel2 * case.dt;
        m.vel2 += random_vec(&mut rng, case.kick);
        m.ang_vel1 += random_vec(&mut rng, case.spin_kick);
        m.ang_vel2 += random_vec(&mut rng, case.spin_kick);
    }
}

/// Every step's output of a run.
fn record(
    case: &PairCase,
    law: &LubricationLaw,
    fluid: &FluidParams,
    material: &Material,
    kernel: &Kernel,
) -> Vec<(Result<LawOutcome, LawError>, PairRun)> {
    let mut out = Vec::new();
    run_pair(case, law, fluid, material, kernel, |_, o, r| {
        out.push((o.clone(), r.clone()))
    });
    out
}

/// The first difference between two recorded runs, if any.
fn first_difference(
    full: &[(Result<LawOutcome, LawError>, PairRun)],
    kern: &[(Result<LawOutcome, LawError>, PairRun)],
    zero_torques: bool,
) -> Option<String> {
    if full.len() != kern.len() {
        return Some(format!("{} steps / {} steps", full.len(), kern.len()));
    }
    for (k, (f, s)) in full.iter().zip(kern).enumerate() {
        let d = differences((&f.0, &f.1), (&s.0, &s.1), zero_torques);
        if !d.is_empty() {
            return Some(format!("step {k}: {}", d.join("; ")));
        }
    }
    None
}

const CASES: usize = 600;

/// What the random cases went through, to show that they exercise the branches that matter.
#[derive(Debug, Default)]
struct Coverage {
    steps: usize,
    contact: usize,
    slip: usize,
    ended: usize,
    errors: usize,
    negative_gap: u64,
}

#[test]
fn every_kernel_equals_the_full_kernel_on_random_pairs() {
    let mut rng = ChaCha8Rng::seed_from_u64(0x6b65726e656c73);
    let cases: Vec<PairCase> = (0..CASES).map(|_| random_case(&mut rng)).collect();
    let mut coverage = Coverage::default();
    let mut failures = Vec::new();
    for terms in Terms::all_kernels() {
        let mut extra = ChaCha8Rng::seed_from_u64(17);
        for (c, case) in cases.iter().enumerate() {
            let (law, fluid, material) = with_terms(case, terms, &mut extra);
            let kernel = Kernel::select(&law, &fluid, &material);
            assert_eq!(kernel.terms(), Some(terms), "select for {}", terms.name());
            let full = record(case, &law, &fluid, &material, &Kernel::full());
            let kern = record(case, &law, &fluid, &material, &kernel);
            if let Some(d) = first_difference(&full, &kern, !terms.any_torque()) {
                failures.push(format!("kernel {} case {c}: {d}", terms.name()));
            }
            for (o, r) in &full {
                coverage.steps += 1;
                coverage.contact += r.state.contact as usize;
                coverage.slip += (r.state.contact && r.state.slip) as usize;
                match o {
                    Ok(LawOutcome::Ended) => coverage.ended += 1,
                    Err(_) => coverage.errors += 1,
                    _ => {}
                }
            }
            coverage.negative_gap += full.last().map_or(0, |r| r.1.events.negative_gap);
        }
    }
    assert!(
        failures.is_empty(),
        "{} of {} runs differ; first ones:\n{}",
        failures.len(),
        15 * CASES,
        failures[..failures.len().min(10)].join("\n")
    );
    // The random cases reach asperity contact, Coulomb slip, the end of interactions, the
    // skipped shear of a closed gap and law failures.
    eprintln!("coverage over all kernels: {coverage:?}");
    assert!(coverage.contact > coverage.steps / 50, "{coverage:?}");
    assert!(coverage.slip > coverage.steps / 200, "{coverage:?}");
    assert!(coverage.ended > 0, "{coverage:?}");
    assert!(coverage.negative_gap > 0, "{coverage:?}");
}

/// Dropping any one term from a kernel must show: on the same random cases, the kernel without
/// the term differs from the full kernel with it, on at least half of them (a quarter for
/// friction, which needs a sliding asperity contact).
#[test]
fn a_kernel_missing_a_term_is_detected() {
    let mut rng = ChaCha8Rng::seed_from_u64(0x6b65726e656c73);
    let cases: Vec<PairCase> = (0..CASES / 3).map(|_| random_case(&mut rng)).collect();
    type Drop = fn(Terms) -> Terms;
    let drops: [(&str, Drop); 5] = [
        ("tangential", |t| Terms {
            tangential: false,
            ..t
        }),
        ("roll", |t| Terms { roll: false, ..t }),
        ("twist", |t| Terms { twist: false, ..t }),
        ("friction", |t| Terms {
            friction: false,
            ..t
        }),
        ("fluid", |t| Terms { fluid: false, ..t }),
    ];
    for (name, drop) in drops {
        let with = Terms::ALL;
        let without = drop(with).normalised();
        let (mut detected, mut total) = (0, 0);
        let mut extra = ChaCha8Rng::seed_from_u64(17);
        for case in &cases {
            let (law, fluid, material) = with_terms(case, with, &mut extra);
            let full = record(case, &law, &fluid, &material, &Kernel::full());
            let wrong = record(case, &law, &fluid, &material, &Kernel::specialised(without));
            // The right kernel agrees (the comparison is not merely noisy)...
            let right = record(
                case,
                &law,
                &fluid,
                &material,
                &Kernel::select(&law, &fluid, &material),
            );
            assert_eq!(first_difference(&full, &right, false), None);
            // ...and the wrong one is caught where the term acts.
            total += 1;
            if first_difference(&full, &wrong, false).is_some() {
                detected += 1;
            }
        }
        eprintln!("dropping {name}: {detected} of {total} runs differ");
        // Some runs cannot show a term: they end or fail at once, or sit at u <= 0 where YADE
        // skips the shear force and torques; resolutions 1 and 2 apply no roll or twist torque
        // while u < a. Friction acts only on the runs that reach asperity contact and slide.
        let needed = if name == "friction" {
            total / 4
        } else {
            total / 2
        };
        assert!(
            detected >= needed,
            "dropping {name} changed only {detected} of {total} runs"
        );
    }
}

// ---------------------------------------------------------------------------------------------
// Selection

#[test]
fn select_picks_the_kernel_of_each_combination() {
    let mut seen = Vec::new();
    for tangential in [false, true] {
        for roll in [false, true] {
            for twist in [false, true] {
                for angle in [0.0, -0.0, 0.3] {
                    for eta in [0.0, 1.0, 1e-3, f64::NAN] {
                        let law = LubricationLaw {
                            tangential,
                            roll,
                            twist,
                            ..LubricationLaw::default()
                        };
                        let fluid = FluidParams {
                            eta,
                            ..FluidParams::default()
                        };
                        let material = Material {
                            friction_angle: angle,
                            ..Material::default()
                        };
                        let k = Kernel::select(&law, &fluid, &material);
                        let expected = if eta.is_nan() {
                            None
                        } else {
                            let wet = eta > 0.0;
                            // tan(−0) = −0: not the +0 that makes the cap exactly 0.
                            let frictional = angle.to_bits() != 0;
                            Some(Terms {
                                tangential,
                                roll: roll && wet,
                                twist: twist && wet,
                                friction: tangential && frictional,
                                fluid: wet,
                            })
                        };
                        assert_eq!(
                            k.terms(),
                            expected,
                            "tangential {tangential} roll {roll} twist {twist} angle {angle} eta {eta}"
                        );
                        if expected.is_none() {
                            assert_eq!(k, Kernel::full());
                        } else if !seen.contains(&k.terms()) {
                            seen.push(k.terms());
                        }
                    }
                }
            }
        }
    }
    // Every specialised kernel is reachable from some scene.
    assert_eq!(seen.len(), 15);
    assert_eq!(Terms::all_kernels().len(), 15);
}

// ---------------------------------------------------------------------------------------------
// Many bodies

fn friction_scene() -> Scene {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("reference/small/r256_phi062_friction_shear_compress/scene.toml");
    let mut sc = Scene::from_file(&path).expect("scene");
    // Compress ten times faster than the reference run, so that pairs reach asperity contact
    // within the few steps run here.
    sc.cell.vel_grad *= 10.0;
    sc
}

const BODY_STEPS: usize = 60;

#[test]
fn every_kernel_equals_the_full_kernel_in_a_many_body_run() {
    let base = friction_scene();
    let dt = 0.0219;
    let mut max_contacts = 0;
    for terms in Terms::all_kernels() {
        let sc = scene_with(&base, terms);
        // Dry, the 5e4 asperities have no damping: a smaller step keeps the run finite.
        let dt = if terms.fluid { dt } else { dt / 20. };
        let mut full = sc.simulation(dt);
        let mut kern = sc.simulation(dt);
        assert_eq!(kern.kernel.terms(), Some(terms), "from_scene selects");
        full.kernel = Kernel::full();
        for step in 0..BODY_STEPS {
            let a = full.step();
            let b = kern.step();
            assert_eq!(
                format!("{a:?}"),
                format!("{b:?}"),
                "kernel {} step {step}",
                terms.name()
            );
            assert!(a.is_ok(), "kernel {} step {step}: {a:?}", terms.name());
            assert!(
                body_bits(&full) == body_bits(&kern),
                "kernel {}: bodies differ after step {step}",
                terms.name()
            );
            assert_eq!(full.events, kern.events, "kernel {}", terms.name());
            max_contacts = max_contacts.max(kern.contacts());
        }
        let (fi, ki) = (full.states(), kern.states());
        assert_eq!(fi.len(), ki.len());
        for ((x, xs), (y, ys)) in fi.iter().zip(&ki) {
            assert_eq!(x.key(), y.key());
            assert_eq!(
                state_bits(xs),
                state_bits(ys),
                "kernel {}: pair {:?}",
                terms.name(),
                x.key()
            );
            assert_eq!(x.normal.map(|n| vbits(&n)), y.normal.map(|n| vbits(&n)));
        }
        // A snapshot selects the same kernel again.
        let again = Simulation::from_snapshot(kern.snapshot());
        assert_eq!(again.kernel.terms(), Some(terms));
    }
    assert!(max_contacts > 10, "only {max_contacts} contacts reached");
}

/// The many-body comparison can fail too: a kernel that drops the roll torque gives another
/// trajectory on the same scene.
#[test]
fn a_many_body_run_with_a_term_dropped_differs() {
    let sc = scene_with(&friction_scene(), Terms::ALL);
    let mut full = sc.simulation(0.0219);
    let mut wrong = sc.simulation(0.0219);
    full.kernel = Kernel::full();
    wrong.kernel = Kernel::specialised(Terms {
        roll: false,
        ..Terms::ALL
    });
    let mut differ = false;
    for _ in 0..10 {
        full.step().expect("step");
        wrong.step().expect("step");
        differ |= body_bits(&full) != body_bits(&wrong);
    }
    assert!(differ);
}
