//! Per-body materials (`[[materials]]` and the particle file's `material` column,
//! `docs/scene-format.md`), held to YADE's rules and to the one-material engine:
//!
//! 1. Each body's mass and inertia come from its own material's density (`utils.sphere`), and
//!    the time stepper's default dt is `PWaveTimeStep` with each body's own Young's modulus —
//!    the number YADE 2023.02a's `PWaveTimeStep()` gives for the same two spheres.
//! 2. A mixed pair's stiffnesses are those of `Ip2_FrictMat_FrictMat_LubricationPhys` from both
//!    materials (the interaction's first body's first), and its friction coefficient is
//!    tan(min(φ₁, φ₂)): after a frictional run with three materials, every contact's shear
//!    contact force is within μ of its pair times its normal contact force (at it when
//!    slipping), and none at all where a frictionless material takes part — with each
//!    integrator.
//! 3. The several-material path with materials of equal properties runs the one-material
//!    path's bits exactly (leapfrog, implicit, coupled), so mixing costs nothing in numbers.
//! 4. A checkpoint keeps the materials: a run resumed from one is the uninterrupted run, bit
//!    for bit.
//! 5. Bad input gives an error naming the field and the value.
//!
//! The YADE parity of whole runs is in `tests/small_references.rs` (the scenes
//! `r64_phi062_materials3_shear_compress` and `open24_materials2_gravity`).

use std::path::{Path, PathBuf};

use rheodem::config::scene::Scene;
use rheodem::engine::integrator::Integrator;
use rheodem::engine::materials::BodyMaterials;
use rheodem::engine::simulation::Simulation;
use rheodem::law::{PairParams, Resolution};
use rheodem::vec3::norm;

fn small(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("reference/small")
        .join(name)
        .join("scene.toml")
}

/// Write `scene` and `particles` into a fresh directory and read them.
fn scene_from(scene: &str, particles: &str) -> Result<Scene, String> {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("scene.toml"), scene).unwrap();
    std::fs::write(dir.path().join("p.csv"), particles).unwrap();
    Scene::from_file(&dir.path().join("scene.toml")).map_err(|e| e.to_string())
}

const TWO: &str = "[[materials]]\nid = 0\nyoung = 1.0\npoisson = 0.3\ndensity = 5.0\n\
                   [[materials]]\nid = 1\nyoung = 9.0\npoisson = 0.3\ndensity = 2.0\n";

fn scene_text(materials: &str) -> String {
    format!(
        "[cell]\nperiodic = false\n{materials}[law]\ndetection_factor = 1.5\n\
         [particles]\nfile = \"p.csv\"\n[run]\nsteps = 10\n[run.timestepper]\nsafety = 1.0\n"
    )
}

#[test]
fn masses_and_pwave_time_step_are_per_body() {
    let sc = scene_from(
        &scene_text(TWO),
        "id,x,y,z,radius,material\n0,0,0,0,1.0,0\n1,5,0,0,1.2,1\n",
    )
    .unwrap();
    let p = sc.particles();
    let v = |r: f64| (4. / 3.) * std::f64::consts::PI * r.powf(3.);
    assert_eq!(p.mass, vec![v(1.0) * 5.0, v(1.2) * 2.0]);
    assert_eq!(
        p.inertia,
        vec![
            (2. / 5.) * v(1.0) * 1.0f64.powf(2.) * 5.0,
            (2. / 5.) * v(1.2) * 1.2f64.powf(2.) * 2.0
        ]
    );
    // YADE 2023.02a, `PWaveTimeStep()` of these two spheres (sphere((0,0,0), 1.0) of
    // FrictMat(young=1, density=5), sphere((5,0,0), 1.2) of FrictMat(young=9, density=2)):
    // 0.565685424949238, the second sphere's r/√(E/ρ); with the first material's E for both it
    // would be 1.697.
    assert_eq!(sc.stepper_fallback_dt(), 0.565685424949238);
    let m = sc.body_materials().expect("two materials");
    assert_eq!((m.id_of(0), m.id_of(1)), (0, 1));
}

/// Every live interaction of `sim`, checked against Ip2's mixing rules from `materials`: kn and
/// ks from both bodies' materials, and (after the law) the Coulomb limit of the contact force
/// with μ = tan(min(φᵢ, φⱼ)). Returns (contacts, slipping contacts, frictional contacts).
fn check_pairs(sim: &mut Simulation, materials: &BodyMaterials) -> (usize, usize, usize) {
    let radius = sim.particles.radius.clone();
    let fluid = sim.fluid;
    let (mut contacts, mut slipping, mut frictional) = (0, 0, 0);
    for (it, state) in sim.states() {
        let (i, j) = (it.i as usize, it.j as usize);
        let p = PairParams::from_materials(
            materials.of(i),
            radius[i],
            materials.of(j),
            radius[j],
            &fluid,
        );
        assert_eq!(it.params, p.stored(), "pair ({i}, {j}): Ip2's kn, ks, ln a");
        if !state.contact {
            continue;
        }
        contacts += 1;
        let mu = materials
            .of(i)
            .friction_angle
            .min(materials.of(j).friction_angle)
            .tan();
        let cap = mu * norm(&state.normal_contact_force);
        let fs = norm(&state.shear_contact_force);
        if mu == 0. {
            assert_eq!(fs, 0.0, "pair ({i}, {j}): frictionless, yet {fs:e}");
        } else {
            frictional += 1;
            assert!(
                fs <= cap * (1. + 1e-12),
                "pair ({i}, {j}): {fs:e} > μ F_n {cap:e}"
            );
        }
        if state.slip && mu > 0. {
            slipping += 1;
            assert!(
                (fs - cap).abs() <= 1e-12 * cap,
                "pair ({i}, {j}) slips at {fs:e}, not at μ F_n = {cap:e}"
            );
        }
    }
    (contacts, slipping, frictional)
}

#[test]
fn mixed_pairs_follow_ip2_with_every_integrator() {
    let sc = Scene::from_file(&small("r64_phi062_materials3_shear_compress")).unwrap();
    let materials = sc.body_materials().expect("three materials");
    assert_eq!(materials.materials().len(), 3);
    for integrator in [
        Integrator::Leapfrog,
        Integrator::Implicit,
        Integrator::Coupled,
    ] {
        let mut s = sc.clone();
        s.run.integrator = integrator;
        let mut sim = s.simulation(0.0245);
        assert_eq!(sim.kernel.terms().map(|t| t.friction), Some(true));
        let mut most = (0, 0, 0);
        while sim.iter < 1000 && sim.time < 24.5 {
            sim.step().unwrap();
            if sim.iter.is_multiple_of(50) {
                let c = check_pairs(&mut sim, &materials);
                most = (most.0.max(c.0), most.1.max(c.1), most.2.max(c.2));
            }
        }
        // The run reaches frictional contacts; with the leapfrog and the implicit integrator
        // some of them slide at the sampled steps (with the coupled integrator none did there).
        eprintln!(
            "{integrator:?}: most (contacts, sliding, frictional) at a sampled step: {most:?}"
        );
        assert!(most.2 >= 5, "{integrator:?}: contacts {most:?}");
        if integrator != Integrator::Coupled {
            assert!(most.1 >= 1, "{integrator:?}: contacts {most:?}");
        }
    }
}

/// The several-material path (a table of μ, kn and ks from each pair's two materials) with two
/// materials of equal properties gives the one-material path's bits, step by step.
#[test]
fn equal_materials_run_the_one_material_bits() {
    let sc = Scene::from_file(&small("r64_phi062_shear_compress")).unwrap();
    assert!(sc.body_materials().is_none());
    let mut sc = sc.clone();
    sc.material.friction_angle = 0.4;
    assert_eq!(sc.law.resolution, Resolution::Exact);
    let m = sc.material;
    let n = sc.spheres.len();
    for integrator in [
        Integrator::Leapfrog,
        Integrator::Implicit,
        Integrator::Coupled,
    ] {
        let mut s = sc.clone();
        s.run.integrator = integrator;
        let mut one = s.simulation(0.0245);
        let mut snap = s.simulation(0.0245).snapshot();
        let several = BodyMaterials::new(
            vec![m, m],
            vec![0, 1],
            (0..n as u32).map(|b| b % 2).collect(),
        );
        snap = rheodem::engine::simulation::Snapshot::with_materials(snap, Some(several));
        let mut two = Simulation::from_snapshot(snap);
        assert!(two.body_materials().is_some());
        assert_eq!(one.kernel, two.kernel);
        for _ in 0..300 {
            one.step().unwrap();
            two.step().unwrap();
            assert_eq!(
                one.body_bits(),
                two.body_bits(),
                "{integrator:?}, step {}",
                one.iter
            );
        }
        assert_eq!(one.interactions(), two.interactions());
    }
}

#[test]
fn checkpoints_keep_the_materials() {
    use rheodem::drive::checkpoint::Checkpoint;
    let sc = Scene::from_file(&small("r64_phi062_materials3_shear_compress")).unwrap();
    let (mut whole, updaters) = rheodem::drive::run::start(&sc);
    let (mut part, _) = rheodem::drive::run::start(&sc);
    for _ in 0..400 {
        whole.step().unwrap();
        part.step().unwrap();
    }
    let dir = tempfile::tempdir().unwrap();
    Checkpoint::new(part.snapshot(), updaters, 1000)
        .write(dir.path())
        .unwrap();
    let mut resumed = Simulation::from_snapshot(Checkpoint::read(dir.path()).unwrap().sim);
    assert_eq!(resumed.body_materials(), whole.body_materials());
    for _ in 400..1000 {
        whole.step().unwrap();
        resumed.step().unwrap();
    }
    assert_eq!(whole.body_bits(), resumed.body_bits());
    assert_eq!(whole.interactions(), resumed.interactions());
}

#[test]
fn bad_materials_name_the_field_and_the_value() {
    let single = "[material]\nyoung = 1.0\n";
    let rows = "id,x,y,z,radius\n0,0,0,0,1.0\n1,5,0,0,1.2\n";
    let with = |ids: [&str; 2]| {
        format!(
            "id,x,y,z,radius,material\n0,0,0,0,1.0,{}\n1,5,0,0,1.2,{}\n",
            ids[0], ids[1]
        )
    };
    let cases: Vec<(String, String, &str)> = vec![
        (
            scene_text(&format!("{single}{TWO}")),
            rows.into(),
            "materials = given with [material]: give one of them",
        ),
        (
            scene_text(&TWO.replace("id = 1", "id = 0")),
            with(["0", "0"]),
            "materials[1].id = 0: repeats materials[0].id",
        ),
        (
            scene_text(&TWO.replace("id = 1", "id = -1")),
            with(["0", "0"]),
            "materials[1].id = -1: must be >= 0",
        ),
        (
            scene_text(&TWO.replace("id = 1\n", "")),
            with(["0", "0"]),
            "materials[1].id = <missing>: is required",
        ),
        (
            scene_text(&TWO.replace("young = 9.0", "young = -9.0")),
            with(["0", "1"]),
            "materials[1].young = -9",
        ),
        (
            scene_text(&TWO.replace("density = 2.0", "density = 2.0\ncolour = 1")),
            with(["0", "1"]),
            "materials[1].colour = 1: is not a known key",
        ),
        (
            scene_text(TWO),
            with(["0", "4"]),
            "line 3: material = 4 is not the id of any [[materials]] (ids 0, 1)",
        ),
        (
            scene_text(TWO),
            with(["0", "x"]),
            "line 3: material = \"x\" is not an integer",
        ),
        (
            scene_text(TWO),
            rows.into(),
            "has no column `material`, which 2 [[materials]] (ids 0, 1) need",
        ),
        (
            scene_text(single),
            with(["0", "0"]),
            "line 2: material = 0: the particle file's material column names [[materials]] ids",
        ),
    ];
    for (k, (scene, particles, expect)) in cases.iter().enumerate() {
        let e = scene_from(scene, particles).expect_err(expect);
        assert!(e.contains(expect), "case {k}: expected {expect:?} in {e:?}");
    }
    // One [[materials]] needs no column; the form without it is the [material] one.
    let one = "[[materials]]\nid = 5\nyoung = 2.0\ndensity = 3.0\n";
    let a = scene_from(&scene_text(one), rows).unwrap();
    let b = scene_from(
        &scene_text("[material]\nyoung = 2.0\ndensity = 3.0\n"),
        rows,
    )
    .unwrap();
    assert!(a.body_materials().is_none());
    assert_eq!(a.particles(), b.particles());
    assert_eq!(a.stepper_fallback_dt(), b.stepper_fallback_dt());
}

#[test]
fn the_kernel_is_frictionless_only_when_every_pair_is() {
    let frictionless = TWO.to_string();
    let sc = scene_from(
        &scene_text(
            &frictionless
                .replace("density = 5.0", "density = 5.0\nfriction_angle = 0.0")
                .replace("density = 2.0", "density = 2.0\nfriction_angle = 0.0"),
        ),
        "id,x,y,z,radius,material\n0,0,0,0,1.0,0\n1,5,0,0,1.2,1\n",
    )
    .unwrap();
    let t = sc.simulation(1e-3).kernel.terms().unwrap();
    assert!(!t.friction);
    let sc = scene_from(
        &scene_text(
            &frictionless
                .replace("density = 5.0", "density = 5.0\nfriction_angle = 0.0")
                .replace("density = 2.0", "density = 2.0\nfriction_angle = 0.3"),
        ),
        "id,x,y,z,radius,material\n0,0,0,0,1.0,0\n1,5,0,0,1.2,1\n",
    )
    .unwrap();
    // μ of the 0-1 pair is 0, of a 1-1 pair tan 0.3: friction is compiled in.
    let t = sc.simulation(1e-3).kernel.terms().unwrap();
    assert!(t.friction);
}
