//! The many-body engine against its own reference paths:
//! cell lists against brute force, the Verlet list against a brute-force search every step,
//! one thread against two (bitwise), and a flipped cell against the unflipped one; and the same
//! for aperiodic scenes (`[cell] periodic = false`: no cell, cell lists over the bounding box).

use std::path::PathBuf;

use rheodem::config::packing::{random_cloud, CloudSpec};
use rheodem::config::scene::{CellSpec, RunSpec, Scene, TimeStep};
use rheodem::engine::integrator::Integrator;
use rheodem::engine::neighbors::{
    all_images_candidates, brute_force_candidates, cell_list_candidates,
    open_brute_force_candidates, open_cell_list_candidates, NeighborMode,
};
use rheodem::engine::simulation::Simulation;
use rheodem::law::{FluidParams, LubricationLaw, Material};
use rheodem::vec3::{Mat3, Vec3};

fn scene(n: usize, phi: f64, vel_grad: Mat3, seed: u64) -> Scene {
    let (h, spheres) = random_cloud(&CloudSpec {
        n,
        phi,
        eps: 1e-3,
        mean_radius: 1.0,
        polydispersity: 0.1,
        min_gap: 0.005,
        seed,
    })
    .expect("cloud");
    Scene {
        cell: CellSpec {
            periodic: true,
            h,
            vel_grad,
            homo_deform: 2,
            flip: false,
        },
        material: Material {
            young: 1.0,
            poisson: 0.3,
            density: 5.0,
            friction_angle: 0.2,
        },
        materials: Vec::new(),
        fluid: FluidParams {
            eta: 1.0,
            eps: 1e-3,
            keps: 10.0,
        },
        law: LubricationLaw {
            max_dist: 1.0,
            ..LubricationLaw::default()
        },
        detection_factor: 1.5,
        spheres,
        particle_file: PathBuf::from("<generated>"),
        run: RunSpec {
            time_step: TimeStep::Fixed(0.05),
            steps: 0,
            record_every: 1,
            trajectory_every: 0,
            vtk_every: 0,
            integrator: Default::default(),
            interactions_until: 0,
            coupled: Default::default(),
            gravity: Vec3::zeros(),
            sum_order: rheodem::config::scene::SumOrder::Sorted,
        },
        protocol: None,
    }
}

/// A thread pool of `n` threads, to run a simulation on.
fn pool(n: usize) -> rayon::ThreadPool {
    rayon::ThreadPoolBuilder::new()
        .num_threads(n)
        .build()
        .expect("pool")
}

fn shear_and_compression() -> Mat3 {
    Mat3::new(-0.02, 0.1, 0.0, 0.0, -0.02, 0.0, 0.0, 0.0, -0.02)
}

fn run(sc: &Scene, steps: usize, mode: NeighborMode) -> Simulation {
    let mut sim = sc.simulation(0.05);
    sim.neighbors.mode = mode;
    for _ in 0..steps {
        sim.step().expect("step");
    }
    sim
}

#[test]
fn cell_lists_find_exactly_the_brute_force_pairs() {
    let sc = scene(400, 0.3, Mat3::zeros(), 11);
    let side = sc.cell.h[(0, 0)];
    let shapes = [
        sc.cell.h,
        Mat3::new(side, 0.45 * side, 0.0, 0.0, side, 0.0, 0.0, 0.0, side),
        Mat3::new(
            0.9 * side,
            -0.3 * side,
            0.1 * side,
            0.0,
            1.1 * side,
            0.2 * side,
            0.0,
            0.0,
            side,
        ),
    ];
    let pos: Vec<Vec3> = sc
        .spheres
        .iter()
        .map(|s| s.pos + Vec3::new(3.0 * side, -side, 0.5))
        .collect();
    let radius: Vec<f64> = sc.spheres.iter().map(|s| s.radius).collect();
    for h in shapes {
        for skin in [0.0, 0.1, 0.5] {
            let mut a = cell_list_candidates(&h, &pos, &radius, 1.5, skin);
            let mut b = brute_force_candidates(&h, &pos, &radius, 1.5, skin);
            a.sort();
            b.sort();
            assert!(!b.is_empty());
            assert_eq!(
                a, b,
                "cell lists differ from brute force (skin {skin}, h {h})"
            );
        }
    }
}

/// The brute force's single-image path (a cell wider than twice the range) finds the same
/// pairs and images as checking all 27 images, in sheared and skewed cells, and falls back to
/// all images where two could be in range.
#[test]
fn single_image_brute_force_equals_all_images() {
    let sc = scene(250, 0.4, Mat3::zeros(), 5);
    let side = sc.cell.h[(0, 0)];
    let radius: Vec<f64> = sc.spheres.iter().map(|s| s.radius).collect();
    let pos: Vec<Vec3> = sc
        .spheres
        .iter()
        .map(|s| s.pos + Vec3::new(-2.0 * side, side, 0.25))
        .collect();
    for (k, shear) in [0.0, 0.3, -0.49, 0.5].into_iter().enumerate() {
        let h = Mat3::new(
            side,
            shear * side,
            0.05 * k as f64 * side,
            0.0,
            side,
            0.0,
            0.0,
            0.0,
            side,
        );
        for (factor, skin) in [(1.2, 0.0), (2.0, 0.1), (2.0, 0.4), (6.0, 0.0)] {
            let fast = brute_force_candidates(&h, &pos, &radius, factor, skin);
            let all = all_images_candidates(&h, &pos, &radius, factor, skin);
            assert!(!all.is_empty());
            assert_eq!(fast, all, "shear {shear}, factor {factor}, skin {skin}");
        }
    }
}

#[test]
fn verlet_list_run_equals_brute_force_every_step() {
    let sc = scene(250, 0.35, shear_and_compression(), 5);
    let a = run(&sc, 300, NeighborMode::Verlet);
    let b = run(&sc, 300, NeighborMode::BruteForceEveryStep);
    assert!(
        a.neighbors.builds < 300,
        "the Verlet list is reused ({} builds)",
        a.neighbors.builds
    );
    assert!(
        a.counters.created > 500,
        "interactions were created ({})",
        a.counters.created
    );
    assert!(
        a.counters.ended > 10,
        "interactions ended, so their pairs were candidates again ({})",
        a.counters.ended
    );
    let keys = |s: &mut Simulation| {
        s.interactions()
            .iter()
            .map(|i| (i.i, i.j, i.cell_dist))
            .collect::<Vec<_>>()
    };
    let (mut a, mut b) = (a, b);
    assert_eq!(keys(&mut a), keys(&mut b));
    assert_eq!(
        a.particles.pos, b.particles.pos,
        "trajectories identical to the bit"
    );
    assert_eq!(a.particles.ang_vel, b.particles.ang_vel);
}

#[test]
fn one_and_two_threads_give_identical_bits() {
    let sc = scene(600, 0.35, shear_and_compression(), 9);
    // On one thread the pair loop makes the force sums itself, on two the gather makes them
    // from the pair records: the same additions in the same order. Interactions created after
    // the first step (fresh ones, merged in by key) and ended ones (zeros) take part.
    let one = pool(1).install(|| run(&sc, 200, NeighborMode::Verlet));
    let two = pool(2).install(|| run(&sc, 200, NeighborMode::Verlet));
    let first = pool(1).install(|| run(&sc, 1, NeighborMode::Verlet));
    assert!(one.interaction_count() > 1000);
    assert!(one.counters.created > first.counters.created + 100);
    assert!(one.counters.ended > 0);
    assert_eq!(one.particles.pos, two.particles.pos);
    assert_eq!(one.particles.vel, two.particles.vel);
    assert_eq!(one.particles.ang_vel, two.particles.ang_vel);
    let s1 = rheodem::engine::stress::stresses(&one.cell, &one.particles, one.live_pairs());
    let s2 = rheodem::engine::stress::stresses(&two.cell, &two.particles, two.live_pairs());
    assert_eq!(s1, s2);
}

/// Summed in YADE's container order (`sum_order = "yade"`), the same bits on one thread as on
/// two, and not those of the sorted order (the scene has bodies with several interactions, so
/// the order shows).
#[test]
fn yade_order_is_the_same_on_one_and_two_threads() {
    let mut sc = scene(600, 0.35, shear_and_compression(), 9);
    sc.run.sum_order = rheodem::config::scene::SumOrder::Yade {
        verlet_dist: rheodem::engine::collider::DEFAULT_VERLET_DIST,
    };
    let one = pool(1).install(|| run(&sc, 200, NeighborMode::Verlet));
    let two = pool(2).install(|| run(&sc, 200, NeighborMode::Verlet));
    assert!(one.yade_order().expect("tracked").runs > 1);
    assert_eq!(one.particles.pos, two.particles.pos);
    assert_eq!(one.particles.vel, two.particles.vel);
    assert_eq!(one.particles.ang_vel, two.particles.ang_vel);
    let s1 = rheodem::engine::stress::stresses(&one.cell, &one.particles, one.live_pairs());
    let s2 = rheodem::engine::stress::stresses(&two.cell, &two.particles, two.live_pairs());
    assert_eq!(s1, s2);
    sc.run.sum_order = rheodem::config::scene::SumOrder::Sorted;
    let sorted = pool(1).install(|| run(&sc, 200, NeighborMode::Verlet));
    assert_ne!(
        one.particles.pos, sorted.particles.pos,
        "the order of the sums shows"
    );
}

/// The implicit integrator keeps the engine's guarantees: the same bits for 1 and 2 threads and
/// for a Verlet list as for a brute-force search every step (its per-body blocks are summed in
/// the same fixed order as the forces), and it is a different integrator (not the leapfrog).
#[test]
fn implicit_integrator_is_deterministic() {
    let mut sc = scene(400, 0.35, shear_and_compression(), 9);
    sc.run.integrator = Integrator::Implicit;
    let one = pool(1).install(|| run(&sc, 200, NeighborMode::Verlet));
    let two = pool(2).install(|| run(&sc, 200, NeighborMode::Verlet));
    let brute = pool(2).install(|| run(&sc, 200, NeighborMode::BruteForceEveryStep));
    assert!(one.interaction_count() > 500);
    assert_eq!(one.particles.pos, two.particles.pos);
    assert_eq!(one.particles.ang_vel, two.particles.ang_vel);
    assert_eq!(one.particles.pos, brute.particles.pos);
    assert_eq!(one.particles.ang_vel, brute.particles.ang_vel);
    sc.run.integrator = Integrator::Leapfrog;
    let leapfrog = run(&sc, 200, NeighborMode::Verlet);
    assert_ne!(one.particles.ang_vel, leapfrog.particles.ang_vel);
}

#[test]
fn a_flipped_cell_is_the_same_physics() {
    // Strain 0.01 per step: h_xy/h_yy passes 0.5 near step 50.
    let mut sc = scene(
        250,
        0.35,
        Mat3::new(0.0, 0.2, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0),
        21,
    );
    let side = sc.cell.h[(1, 1)];
    let plain = run(&sc, 80, NeighborMode::Verlet);
    sc.cell.flip = true;
    let flipped = run(&sc, 80, NeighborMode::Verlet);
    assert_eq!(flipped.counters.flips, 1, "one flip");
    assert_eq!(plain.counters.flips, 0);
    let expected = plain.cell.h[(0, 1)] - plain.cell.h[(1, 1)];
    assert!(
        (flipped.cell.h[(0, 1)] - expected).abs() < 1e-9 * side,
        "h_xy lost one h_yy"
    );
    assert_eq!(plain.interaction_count(), flipped.interaction_count());
    let dmax = plain
        .particles
        .pos
        .iter()
        .zip(&flipped.particles.pos)
        .map(|(a, b)| (a - b).norm())
        .fold(0.0, f64::max);
    assert!(dmax < 1e-9, "positions agree: {dmax}");
    let s1 = rheodem::engine::stress::stresses(&plain.cell, &plain.particles, plain.live_pairs())
        .total_interparticle();
    let s2 =
        rheodem::engine::stress::stresses(&flipped.cell, &flipped.particles, flipped.live_pairs())
            .total_interparticle();
    assert!(
        (s1 - s2).norm() <= 1e-8 * s1.norm(),
        "stress continuous across the flip"
    );
}

/// The cloud of `scene(n, phi, ..)` as an aperiodic scene, with random velocities (sd `v_sd`)
/// that spread it out of the box it was drawn in.
fn open_scene(n: usize, phi: f64, v_sd: f64, seed: u64) -> Scene {
    use rand::{RngExt, SeedableRng};
    let mut sc = scene(n, phi, Mat3::zeros(), seed);
    sc.cell = CellSpec::aperiodic();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    for s in &mut sc.spheres {
        s.vel = Vec3::from_fn(|_, _| v_sd * (rng.random::<f64>() - 0.5));
    }
    sc
}

/// Without a cell, the cell lists over the bounding box find exactly the pairs of the O(N²)
/// search, in the same order, also where the spheres are spread so far apart that the bins
/// are widened (a far cluster), and for any skin.
#[test]
fn open_cell_lists_find_exactly_the_brute_force_pairs() {
    let sc = scene(400, 0.3, Mat3::zeros(), 13);
    let radius: Vec<f64> = sc.spheres.iter().map(|s| s.radius).collect();
    let near: Vec<Vec3> = sc
        .spheres
        .iter()
        .map(|s| s.pos + Vec3::new(-7.25, 3.0, 1e3))
        .collect();
    let mut far = near.clone();
    for x in far.iter_mut().skip(300) {
        *x += Vec3::new(5e4, -2e4, 0.0);
    }
    for pos in [near, far] {
        for skin in [0.0, 0.1, 0.5] {
            let a = open_cell_list_candidates(&pos, &radius, 1.5, skin);
            let b = open_brute_force_candidates(&pos, &radius, 1.5, skin);
            assert!(b.len() > 100, "{} pairs", b.len());
            assert!(a.iter().all(|c| c.cell_dist == [0; 3]));
            assert_eq!(a, b, "skin {skin}");
        }
    }
}

/// An aperiodic run keeps the engine's guarantees: the Verlet list over the bounding box gives
/// the same bits as a brute-force search every step, one thread the same as two; interactions
/// form and end, none has an image, the spheres leave the box they started in unwrapped, and
/// the stresses are zero (YADE's `getTotalStresses` without a cell).
#[test]
fn aperiodic_runs_are_deterministic_and_unwrapped() {
    let sc = open_scene(200, 0.3, 0.4, 3);
    let steps = 400;
    // The implicit integrator (each sphere's own viscous coupling implicit) reads no cell
    // either: the same guarantees.
    let mut implicit = sc.clone();
    implicit.run.integrator = Integrator::Implicit;
    let a = pool(1).install(|| run(&implicit, steps, NeighborMode::Verlet));
    let b = pool(2).install(|| run(&implicit, steps, NeighborMode::BruteForceEveryStep));
    assert_eq!(a.particles.pos, b.particles.pos);
    assert_eq!(a.particles.ang_vel, b.particles.ang_vel);
    let one = pool(1).install(|| run(&sc, steps, NeighborMode::Verlet));
    let two = pool(2).install(|| run(&sc, steps, NeighborMode::Verlet));
    let brute = pool(2).install(|| run(&sc, steps, NeighborMode::BruteForceEveryStep));
    assert_ne!(
        a.particles.ang_vel, one.particles.ang_vel,
        "another integrator"
    );
    assert!(!one.periodic());
    assert!(
        one.neighbors.builds > 1 && one.neighbors.builds < steps as u64 / 2,
        "the Verlet list is rebuilt, not every step ({} builds)",
        one.neighbors.builds
    );
    assert!(one.counters.created > 300, "{}", one.counters.created);
    assert!(one.counters.ended > 10, "{}", one.counters.ended);
    for other in [&two, &brute] {
        assert_eq!(one.particles.pos, other.particles.pos);
        assert_eq!(one.particles.vel, other.particles.vel);
        assert_eq!(one.particles.ang_vel, other.particles.ang_vel);
    }
    assert!(one.live_interactions().all(|it| it.cell_dist == [0; 3]));
    let start_hi = sc.spheres.iter().fold(f64::MIN, |m, s| m.max(s.pos.x));
    let start_lo = sc.spheres.iter().fold(f64::MAX, |m, s| m.min(s.pos.x));
    let now_hi = one.particles.pos.iter().fold(f64::MIN, |m, x| m.max(x.x));
    let now_lo = one.particles.pos.iter().fold(f64::MAX, |m, x| m.min(x.x));
    assert!(
        now_hi - now_lo > start_hi - start_lo + 0.5 && now_lo < start_lo - 0.5,
        "the cloud spread beyond where it started ({start_lo}..{start_hi} -> {now_lo}..{now_hi})"
    );
    let s = one.stresses();
    assert_eq!(s, rheodem::engine::stress::StressParts::zero());
    let box_volume = rheodem::engine::stress::spheres_box_volume(&one.particles);
    assert_eq!(one.volume(), box_volume);
    assert!(one.porosity() > 0.0 && one.porosity() < 1.0);
}
