//! Preparing the sheared state a chart continues from: a suspension file's compress-then-shear
//! protocol, or a dense packing sheared from rest, each driven by the run's loop with a
//! blow-up check.

use super::*;

fn min_radius(spheres: &[SphereRow]) -> f64 {
    spheres
        .iter()
        .map(|s| s.radius)
        .fold(f64::INFINITY, f64::min)
}

fn blown_up_during_preparation(step: u64, dt: f64, what: String) -> Error {
    Error::Unstable {
        step,
        what,
        dt,
        hint: "the preparation of a chart's sheared state must be stable; lower its dt_factor"
            .into(),
    }
}

/// Run the compress-then-shear protocol of `susp` (with its own dt) until `shear_strain` of
/// post-compression strain; returns the state at that point.
pub fn prepare_suspension(susp: &Suspension, shear_strain: f64) -> Result<Prepared, Error> {
    prepare_suspension_with(susp, shear_strain, true)
}

/// [`prepare_suspension`], with or without its blow-up check (`checked`): the check's
/// runaway-velocity bound, 100 γ̇ ℓ, is met by the compression's own velocities at
/// γ̇* ≲ 10⁻⁷, where it means nothing (`rheodem bench coupled` runs without it).
pub fn prepare_suspension_with(
    susp: &Suspension,
    shear_strain: f64,
    checked: bool,
) -> Result<Prepared, Error> {
    let derived = susp.derive().map_err(|source| Error::Config {
        path: "suspension".into(),
        source,
    })?;
    let scene = &derived.scene;
    let TimeStep::Fixed(dt) = scene.run.time_step else {
        unreachable!("derived scenes have a fixed dt")
    };
    let mut sim = scene.simulation(dt);
    let mut controller = Controller::new(derived.protocol.clone(), scene.fluid.eps);
    controller.start(&mut sim);
    let mut updaters = Updaters {
        stepper: None,
        controller: Some(controller),
    };
    let cap = scene.run.steps;
    let mut check = Check::preparation(derived.protocol.gdot);
    let mut stop = StopAtStrain {
        strain: shear_strain,
        reached: false,
    };
    let ended = if checked {
        drive(
            &mut sim,
            &mut updaters,
            &mut [&mut check, &mut stop],
            cap,
            None,
        )
    } else {
        drive(&mut sim, &mut updaters, &mut [&mut stop], cap, None)
    }
    .map_err(|e| match e {
        e @ Error::Law { .. } => blown_up_during_preparation(sim.iter, dt, e.to_string()),
        other => other,
    })?;
    let c = updaters.controller.expect("the protocol's controller");
    if !stop.reached {
        let why = match ended.how {
            End::BudgetSpent => format!("step cap {cap} reached"),
            _ => "the protocol finished".into(),
        };
        return Err(blown_up_during_preparation(
            sim.iter,
            dt,
            format!("{why} at phase {:?}, strain {:.3}", c.phase, c.strain),
        ));
    }
    Ok(Prepared {
        snapshot: sim.snapshot(),
        scales: derived.scales,
        gdot: derived.protocol.gdot,
        n: scene.spheres.len(),
        eta: scene.fluid.eta,
        dt,
        steps: sim.iter,
        strain: c.strain,
        phi: c.phi,
        density: scene.material.density,
    })
}

/// What [`prepare_packed`] packs and shears.
#[derive(Debug, Clone, PartialEq)]
pub struct PackedSpec {
    /// Spheres.
    pub n: usize,
    /// Volume fraction (with the roughness layer).
    pub phi: f64,
    /// Seed of the packing.
    pub seed: u64,
    /// The state point (γ̇*, St, ε, keps, polydispersity, Poisson; its `n`, `phi` and `seed`
    /// are ignored) and the law.
    pub suspension: Suspension,
    /// Shear strain run from the packing.
    pub strain: f64,
    /// Time step of that shear, as a fraction of the smallest time scale.
    pub dt_factor: f64,
}

/// A dense packing at φ (smallest surface gap 2εa, as `rheodem pack` makes it), sheared from
/// rest at γ̇ for `strain`.
pub fn prepare_packed(spec: &PackedSpec) -> Result<Prepared, Error> {
    let s = &spec.suspension;
    let bad = |source| Error::Config {
        path: "packing".into(),
        source,
    };
    let (h, spheres) = dense_packing(&CloudSpec {
        n: spec.n,
        phi: spec.phi,
        eps: s.spec.eps,
        mean_radius: 1.0,
        polydispersity: s.spec.polydispersity,
        min_gap: 2.0 * s.spec.eps,
        seed: spec.seed,
    })
    .map_err(bad)?;
    let scales = s.time_scales(min_radius(&spheres));
    let dt = spec.dt_factor * scales.binding().0;
    let gdot = s.spec.gdot_star;
    let mut vg = Mat3::zeros();
    vg[(0, 1)] = gdot;
    let steps = (spec.strain / (gdot * dt)).ceil() as u64;
    let scene = Scene {
        cell: CellSpec {
            periodic: true,
            h,
            vel_grad: vg,
            homo_deform: 2,
            flip: true,
        },
        material: crate::law::Material {
            young: 1.0,
            poisson: s.spec.poisson,
            density: s.density(),
            friction_angle: s.spec.friction.atan(),
        },
        materials: Vec::new(),
        fluid: FluidParams {
            eta: 1.0,
            eps: s.spec.eps,
            keps: s.spec.keps,
        },
        law: s.law,
        detection_factor: s.detection_factor,
        spheres,
        particle_file: "packed".into(),
        run: RunSpec {
            time_step: TimeStep::Fixed(dt),
            steps,
            record_every: steps.max(1),
            trajectory_every: 0,
            vtk_every: 0,
            interactions_until: 0,
            integrator: s.integrator,
            coupled: crate::engine::coupled::CoupledSettings::defaults(dt),
            gravity: crate::vec3::Vec3::zeros(),
            sum_order: crate::config::scene::SumOrder::Sorted,
        },
        protocol: None,
    };
    let mut sim = scene.simulation(dt);
    let mut check = Check::preparation(gdot);
    drive(
        &mut sim,
        &mut Updaters::default(),
        &mut [&mut check],
        steps,
        None,
    )
    .map_err(|e| match e {
        e @ Error::Law { .. } => blown_up_during_preparation(sim.iter, dt, e.to_string()),
        other => other,
    })?;
    let phi_now = phi(&sim.cell, &sim.particles, s.spec.eps);
    Ok(Prepared {
        snapshot: sim.snapshot(),
        scales,
        gdot,
        n: spec.n,
        eta: 1.0,
        dt,
        steps,
        strain: gdot * dt * steps as f64,
        phi: phi_now,
        density: s.density(),
    })
}

/// The blow-up check of a chart's runs ([`unphysical`]), every [`CHECK_EVERY`] steps; during a
/// preparation a blow-up is an error.
struct Check {
    gdot: f64,
    /// The fluctuating kinetic energy at the start (NaN: no growth check).
    ke0: f64,
}

impl Check {
    /// The check of a preparation (no kinetic-energy growth check).
    fn preparation(gdot: f64) -> Self {
        Self {
            gdot,
            ke0: f64::NAN,
        }
    }
}

impl Observer for Check {
    fn needs_parts(&self, _step: u64) -> bool {
        true
    }
    fn observe(
        &mut self,
        sim: &mut Simulation,
        at: &StepInfo,
        _: &Updaters,
    ) -> Result<Next, Error> {
        if at.step.is_multiple_of(CHECK_EVERY) {
            if let Some(why) = unphysical(sim, self.gdot, self.ke0) {
                return Err(blown_up_during_preparation(at.step, at.dt, why));
            }
        }
        Ok(Next::Continue)
    }
}

/// Ends a preparation once the protocol's shear has reached `strain`.
struct StopAtStrain {
    strain: f64,
    reached: bool,
}

impl Observer for StopAtStrain {
    fn observe(&mut self, _: &mut Simulation, _: &StepInfo, u: &Updaters) -> Result<Next, Error> {
        let c = u
            .controller
            .as_ref()
            .expect("a preparation runs the protocol");
        self.reached = c.phase == Phase::Shear && c.strain >= self.strain;
        Ok(if self.reached {
            Next::Done
        } else {
            Next::Continue
        })
    }
}
