//! The coupled implicit integrator (`integrator = "coupled"`, `src/engine/coupled/`) against
//! exact behaviour: a squeeze film that stops where the lubrication ODE says, the same bits for
//! one and two threads, and a failure that names its settings.

use std::path::PathBuf;

use rheodem::config::packing::{random_cloud, CloudSpec};
use rheodem::config::particle_file::SphereRow as Sphere;
use rheodem::config::scene::{CellSpec, RunSpec, Scene, TimeStep};
use rheodem::engine::coupled::CoupledSettings;
use rheodem::engine::integrator::Integrator;
use rheodem::engine::simulation::Simulation;
use rheodem::law::{FluidParams, LubricationLaw, Material};
use rheodem::vec3::{Mat3, Vec3};

fn scene(h: Mat3, spheres: Vec<Sphere>, vel_grad: Mat3, material: Material, dt: f64) -> Scene {
    Scene {
        cell: CellSpec {
            periodic: true,
            h,
            vel_grad,
            homo_deform: 2,
            flip: false,
        },
        material,
        materials: Vec::new(),
        fluid: FluidParams {
            eta: 1.0,
            eps: 1e-3,
            keps: 10.0,
        },
        law: LubricationLaw::default(),
        detection_factor: 1.5,
        spheres,
        particle_file: PathBuf::from("<generated>"),
        run: RunSpec {
            time_step: TimeStep::Fixed(dt),
            steps: 0,
            record_every: 1,
            trajectory_every: 0,
            vtk_every: 0,
            integrator: Integrator::Coupled,
            interactions_until: 0,
            coupled: CoupledSettings::defaults(dt),
            gravity: Vec3::zeros(),
            sum_order: rheodem::config::scene::SumOrder::Sorted,
        },
        protocol: None,
    }
}

/// The gap of the only interaction.
fn gap(sim: &mut Simulation) -> f64 {
    let states = sim.states();
    assert_eq!(states.len(), 1);
    states[0].1.u
}

/// Two equal spheres (radius a = 1) approach head-on with relative velocity V₀ through the
/// fluid and nothing else. For stiff spheres the law's normal force is the lubrication force
/// 3/2 ν_n u̇/u (ν_n = π η a²), so m_red dV/dt = −(3/2) ν_n V / u, i.e. V = V₀ − (3ν_n /
/// (2 m_red)) ln(u/u₀): the spheres stop at u_stop = u₀ exp(2 m_red V₀ / (3 ν_n)). The
/// coupled integrator, whose dt grows from 10⁻³ to many relaxation times of the film, follows
/// that gap evolution: V(u) along the way within 1.5 % of V₀ for gap_change ≤ 0.2, and the
/// stopping gap to first order in gap_change (within 2 % at 0.01).
#[test]
fn a_squeeze_film_stops_at_the_gap_of_the_lubrication_ode() {
    let (u0, v0) = (0.5, -5.0);
    let material = Material {
        young: 1e6,
        poisson: 0.3,
        density: 1.0,
        friction_angle: 0.0,
    };
    let mass = 4.0 / 3.0 * std::f64::consts::PI;
    let m_red = mass / 2.0;
    let nu_n = std::f64::consts::PI;
    let u_stop = u0 * (2.0 * m_red * v0 / (3.0 * nu_n)).exp();
    assert!(u_stop > 0.02 && u_stop < 0.1, "{u_stop}");
    let sphere = |x: f64, vx: f64| Sphere {
        pos: Vec3::new(x, 10.0, 10.0),
        radius: 1.0,
        vel: Vec3::new(vx, 0.0, 0.0),
        ang_vel: Vec3::zeros(),
        blocked: Default::default(),
        material: None,
    };
    let spheres = vec![
        sphere(9.0 - u0 / 2.0, -v0 / 2.0),
        sphere(11.0 + u0 / 2.0, v0 / 2.0),
    ];
    let mut errors = Vec::new();
    for gap_change in [0.2, 0.05, 0.01] {
        let mut sc = scene(
            Mat3::identity() * 20.0,
            spheres.clone(),
            Mat3::zeros(),
            material,
            1e-3,
        );
        sc.run.coupled.gap_change = gap_change;
        let mut sim = sc.simulation(1e-3);
        let mut worst_along = 0.0f64;
        let mut steps = 0;
        while sim.time < 50.0 {
            sim.step().expect("step");
            steps += 1;
            let u = gap(&mut sim);
            let v = sim.particles.vel[1].x - sim.particles.vel[0].x;
            // V(u) of the ODE, where the spheres still move.
            let v_exact = v0 - 3.0 * nu_n / (2.0 * m_red) * (u / u0).ln();
            if v_exact < 0.1 * v0 {
                worst_along = worst_along.max((v - v_exact).abs() / v0.abs());
            }
        }
        let u_end = gap(&mut sim);
        let err = (u_end - u_stop).abs() / u_stop;
        let stats = sim.coupled_stats;
        eprintln!(
            "gap_change {gap_change}: u_end {u_end:.5} vs {u_stop:.5} ({err:.2e}), V(u) within \
             {worst_along:.2e} of V0, {steps} steps, dt {:.2e} .. {:.2e}",
            stats.dt_min_used, stats.dt_max_used
        );
        assert!(
            stats.dt_max_used > 1.0,
            "dt grew far beyond the film's relaxation time"
        );
        assert!(worst_along < 0.015, "V(u) off the ODE by {worst_along}");
        assert!(sim.particles.vel[1].x - sim.particles.vel[0].x < 1e-6 * v0.abs());
        errors.push(err);
    }
    // Backward Euler: first order in the step, so in gap_change (measured 0.149, 0.054, 0.016).
    assert!(errors[2] < 0.02, "stopping gap off by {}", errors[2]);
    assert!(
        errors[0] > errors[1] && errors[1] > errors[2] && errors[0] > 5.0 * errors[2],
        "converges with gap_change: {errors:?}"
    );
}

fn dense_scene(integrator: Integrator) -> Scene {
    let (h, spheres) = random_cloud(&CloudSpec {
        n: 300,
        phi: 0.35,
        eps: 1e-3,
        mean_radius: 1.0,
        polydispersity: 0.1,
        min_gap: 0.005,
        seed: 4,
    })
    .expect("cloud");
    let material = Material {
        young: 1.0,
        poisson: 0.3,
        density: 5.0,
        friction_angle: 0.2,
    };
    let shear = Mat3::new(-0.002, 0.01, 0.0, 0.0, -0.002, 0.0, 0.0, 0.0, -0.002);
    let mut sc = scene(h, spheres, shear, material, 0.05);
    sc.run.integrator = integrator;
    sc.law.max_dist = 1.0;
    sc
}

/// The coupled integrator keeps the engine's guarantee: the same bits for one and two threads
/// (its operator sums each body's pairs in row order, faer's solver runs sequentially), with
/// interactions created and ended along the way; and it is not the leapfrog.
#[test]
fn coupled_integrator_gives_the_same_bits_for_one_and_two_threads() {
    let sc = dense_scene(Integrator::Coupled);
    let run = |threads: usize, sc: &Scene| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .expect("pool")
            .install(|| {
                let mut sim = sc.simulation(0.05);
                for _ in 0..60 {
                    sim.step().expect("step");
                }
                sim
            })
    };
    let one = run(1, &sc);
    let two = run(2, &sc);
    assert!(one.interaction_count() > 500);
    assert!(one.counters.ended > 0 && one.coupled_stats.steps == 60);
    assert_eq!(one.body_bits(), two.body_bits());
    assert_eq!(one.dt.to_bits(), two.dt.to_bits());
    assert_eq!(one.coupled_stats, two.coupled_stats);
    let leapfrog = run(2, &dense_scene(Integrator::Leapfrog));
    assert_ne!(one.body_bits(), leapfrog.body_bits());
}

/// A step that cannot be made within dt_min ends the run with one line naming the values and
/// what to change.
#[test]
fn a_step_below_dt_min_names_the_settings() {
    let mut sc = dense_scene(Integrator::Coupled);
    sc.run.coupled.gap_change = 1e-9;
    sc.run.coupled.dt_min = 0.01;
    let mut sim = sc.simulation(0.05);
    let err = (0..50)
        .find_map(|_| sim.step().err())
        .expect("the run fails");
    let text = err.to_string();
    assert!(text.contains("dt_min = 1e-2"), "{text}");
    assert!(text.contains("gap_change = 0.000000001"), "{text}");
    assert!(text.contains("[coupled]"), "{text}");
    assert!(!text.contains('\n'), "{text}");
    assert_eq!(err.exit_code(), 1);
}

/// At a fixed dt (the stability map's mode) the coupled step keeps that dt whatever the gaps
/// do, and a Newton iteration that cannot converge ends the run with the Newton message
/// instead of a smaller dt.
#[test]
fn a_fixed_dt_coupled_run_keeps_its_dt_or_fails_on_newton() {
    use rheodem::engine::coupled::CoupledSettings;
    let mut sc = dense_scene(Integrator::Coupled);
    sc.run.coupled = CoupledSettings::fixed(0.05);
    let mut sim = sc.simulation(0.05);
    for _ in 0..30 {
        sim.step().expect("step");
    }
    let s = sim.coupled_stats;
    assert_eq!((s.steps, s.rejected), (30, 0));
    assert_eq!((s.dt_min_used, s.dt_max_used), (0.05, 0.05));
    assert!(s.last_gap_change > 0.0);
    let mut sc = dense_scene(Integrator::Coupled);
    sc.run.coupled = CoupledSettings {
        max_newton: 1,
        newton_tol: 1e-12,
        ..CoupledSettings::fixed(0.05)
    };
    let mut sim = sc.simulation(0.05);
    let err = sim
        .step()
        .expect_err("one Newton iteration to 1e-12 cannot converge");
    let text = err.to_string();
    assert!(
        text.contains("Newton's iteration did not converge"),
        "{text}"
    );
    assert!(text.contains("dt_min = 5e-2"), "{text}");
}

/// Newton stops only when both criteria hold: a last correction within `newton_tol` asperity
/// heights *and* no sphere left with a net force above `force_tol` mean pair loads. With the
/// position criterion loose, the force criterion alone decides whether the step converges.
#[test]
fn newton_also_stops_on_the_force_residual() {
    use rheodem::engine::coupled::CoupledSettings;
    let loose = CoupledSettings {
        max_newton: 2,
        newton_tol: 1.0,
        force_tol: 1.0,
        ..CoupledSettings::fixed(0.05)
    };
    let mut sc = dense_scene(Integrator::Coupled);
    sc.run.coupled = loose;
    let mut sim = sc.simulation(0.05);
    for _ in 0..5 {
        sim.step().expect("loose criteria: converges");
    }
    let mut sc = dense_scene(Integrator::Coupled);
    sc.run.coupled = CoupledSettings {
        force_tol: 1e-12,
        ..loose
    };
    let mut sim = sc.simulation(0.05);
    let err = (0..5)
        .find_map(|_| sim.step().err())
        .expect("a force residual of 1e-12 mean loads in two iterations cannot be reached");
    let text = err.to_string();
    assert!(text.contains("force_tol = 1e-12"), "{text}");
    assert!(text.contains("mean pair loads"), "{text}");
    assert!(!text.contains('\n'), "{text}");
}

/// The coupled protocol compresses exactly as YADE's leapfrog does (the paper's protocol, at
/// the leapfrog's dt): the same steps to the switch and the same bits at it, the coupled
/// integrator taking over only for the shear. (The compression closes a fraction of the
/// density gap per step, so another dt would be another compression.)
#[test]
fn the_coupled_protocol_compresses_as_the_leapfrog_does() {
    use rheodem::config::suspension::Suspension;
    use rheodem::drive::protocol::{Controller, Phase};
    let compressed = |integrator: &str| {
        let text = format!(
            "[suspension]\nn = 60\nphi = 0.45\ngdot_star = 1.0e-3\nstokes = 7.0e-2\nseed = 5\n\
             [protocol]\nstrain = 0.05\naverage_strain = 0.02\ncompression_gain = 4.0e-3\n\
             integrator = \"{integrator}\"\n"
        );
        let derived = Suspension::from_toml(&text).unwrap().derive().unwrap();
        let TimeStep::Fixed(dt) = derived.scene.run.time_step else {
            panic!("a fixed first dt")
        };
        let mut sim = derived.scene.simulation(dt);
        let mut controller = Controller::new(derived.protocol.clone(), derived.scene.fluid.eps);
        controller.start(&mut sim);
        while controller.phase == Phase::Compression {
            let step = sim.iter;
            sim.step().unwrap();
            controller.after_step(&mut sim, step);
            assert!(sim.iter < 20_000, "the compression ends");
        }
        (dt, sim.iter, sim.particles.pos.clone(), sim.integrator)
    };
    let (dt_leap, steps_leap, pos_leap, _) = compressed("leapfrog");
    let (dt_coupled, steps_coupled, pos_coupled, shear) = compressed("coupled");
    assert_eq!(dt_coupled, dt_leap);
    assert_eq!(steps_coupled, steps_leap);
    assert_eq!(pos_coupled, pos_leap, "bit for bit");
    assert_eq!(
        shear,
        Integrator::Coupled,
        "the shear is the coupled integrator's"
    );
}

/// A sphere (radius a = 1) pushed onto a fixed one by a constant force F (gravity on it
/// alone: the other is fixed, `blocked = "xyzXYZ"`), through the fluid. Overdamped, the law's
/// normal force balances F: (3/2) ν_n u̇/u = −F, so the gap decays as u₀ exp(−t/τ) with
/// τ = 3ν_n/(2F), until the asperities touch at u = 2εa; then the asperity spring takes the
/// load and the gap settles where k_ε (2εa − u) = F. The coupled integrator, its dt growing
/// from 10⁻⁴ τ to several τ, follows that gap evolution (to first order in gap_change) and
/// ends at that equilibrium. Newton starts from the last velocity, not from free fall, which
/// over such steps would carry the sphere through the fixed one (a step whose pair normal
/// reverses is refused). The same in an aperiodic scene (`[cell] periodic = false`).
#[test]
fn a_sphere_pushed_by_a_constant_force_follows_the_gap_law() {
    use rheodem::engine::particles::BlockedDofs;
    use rheodem::law::PairParams;
    let u0 = 0.5;
    let material = Material {
        young: 1e6,
        poisson: 0.3,
        density: 1e-3,
        friction_angle: 0.0,
    };
    let g = 10.0;
    let mass = 4.0 / 3.0 * std::f64::consts::PI * material.density;
    let force = mass * g;
    let sphere = |y: f64, blocked: &str| Sphere {
        pos: Vec3::new(10.0, y, 10.0),
        radius: 1.0,
        vel: Vec3::zeros(),
        ang_vel: Vec3::zeros(),
        blocked: BlockedDofs::parse(blocked).unwrap(),
        material: None,
    };
    let spheres = vec![sphere(9.0, "xyzXYZ"), sphere(11.0 + u0, "")];
    let mut errors = Vec::new();
    // In a periodic cell, and in an aperiodic scene (no cell: the same pair, no image).
    for (periodic, gap_change) in [(true, 0.2), (true, 0.05), (false, 0.2), (false, 0.05)] {
        let mut sc = scene(
            Mat3::identity() * 20.0,
            spheres.clone(),
            Mat3::zeros(),
            material,
            1e-2,
        );
        if !periodic {
            sc.cell = CellSpec::aperiodic();
        }
        sc.run.gravity = Vec3::new(0.0, -g, 0.0);
        sc.run.coupled.gap_change = gap_change;
        // Gaps of hundreds of asperity heights: the default newton_tol (0.1 of them, the scale
        // of a dense suspension's gaps) leaves errors that add up over the steps (measured:
        // 4 % at gap_change 0.05), and 0.01 of them still 1.1 % (0.2 % before Newton started
        // from the last step's change, its error then cancelling the step's in part); 10⁻³
        // gives the step's own error (the same with 10⁻⁴).
        sc.run.coupled.newton_tol = 1e-3;
        let p = PairParams::from_materials(&sc.material, 1.0, &sc.material, 1.0, &sc.fluid);
        let tau = 1.5 * p.nun / force;
        let asperities = 2.0 * sc.fluid.eps;
        let mut sim = sc.simulation(1e-2);
        let mut worst = 0.0f64;
        let mut steps = 0;
        while sim.time < 20.0 * tau {
            sim.step().expect("step");
            steps += 1;
            let u = gap(&mut sim);
            // The lubrication stage, past the first inertial instants (m u/(3/2 ν_n) ≈ 10⁻⁴ τ).
            let exact = u0 * (-sim.time / tau).exp();
            if sim.time > 1e-2 * tau && exact > 10.0 * asperities {
                worst = worst.max((u / exact - 1.0).abs());
            }
            assert!(
                sim.particles.pos[0] == spheres[0].pos,
                "the fixed sphere stays"
            );
        }
        let u_end = gap(&mut sim);
        let u_eq = asperities - force / p.keps;
        let stats = sim.coupled_stats;
        assert_eq!(sim.periodic(), periodic);
        eprintln!(
            "periodic {periodic}, gap_change {gap_change}: u(t) within {worst:.2e} of u0 exp(-t/tau), u_end {u_end:.6e} \
             vs {u_eq:.6e}, {steps} steps, dt {:.2e} .. {:.2e} (tau = {tau:.3e})",
            stats.dt_min_used, stats.dt_max_used
        );
        assert!(
            stats.dt_max_used > 0.05 * tau,
            "dt grew to a good part of tau"
        );
        assert!(
            (u_end - u_eq).abs() < 1e-3 * asperities,
            "settles where the asperity spring carries F: {u_end} vs {u_eq}"
        );
        errors.push(worst);
    }
    // Measured: 1.9 % and 0.7 %, with and without a cell.
    for e in errors.chunks(2) {
        assert!(e[0] < 0.03, "the gap law within 3 %: {errors:?}");
        assert!(e[1] < 0.01, "the gap law within 1 %: {errors:?}");
        assert!(e[0] > 2.0 * e[1], "converges with gap_change: {errors:?}");
    }
}

/// A coupled shear bounded by `[coupled] dt_max` below its flow bound gets the step budget of
/// that dt: strain / (γ̇ dt_max) steps at least, four times that as the cap (it used to be
/// the flow bound's, and a run at γ̇* = 10⁻⁹ with dt_max = 5·10⁴ stopped at strain 4.8 of 10).
#[test]
fn a_dt_max_below_the_flow_bound_sets_the_step_budget() {
    use rheodem::config::suspension::Suspension;
    let steps = |coupled: &str| {
        let text = format!(
            "[suspension]\nn = 60\nphi = 0.45\ngdot_star = 1.0e-6\nstokes = 7.0e-2\nseed = 5\n\
             [protocol]\nstrain = 0.5\naverage_strain = 0.2\nintegrator = \"coupled\"\n{coupled}"
        );
        let derived = Suspension::from_toml(&text).unwrap().derive().unwrap();
        (derived.scene.run.steps, derived.protocol.gdot)
    };
    let (free, gdot) = steps("");
    // The flow bound, strain_per_step / γ̇ (5e-4 / γ̇), then a dt_max a third of it (still
    // above the first dt, the leapfrog's).
    let dt_max = 5e-4 / gdot / 3.0;
    let (bounded, _) = steps(&format!("[coupled]\ndt_max = {dt_max:e}\n"));
    let shear = |per_step: f64| 4 * (0.5_f64 / per_step).ceil() as u64;
    assert_eq!(bounded - free, shear(gdot * dt_max) - shear(5e-4));
    assert_eq!(
        shear(gdot * dt_max),
        3 * shear(5e-4),
        "a third of the dt, three times the steps"
    );
}
