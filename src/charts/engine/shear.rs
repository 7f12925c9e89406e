//! A continued run under simple shear: the method, dt and law settings changed on a copy of the
//! prepared state, then sampled at fixed strains and watched for blow-ups.

use super::*;

/// How long a continued run goes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Length {
    /// Settle over `settle` strain, then sample over `window` strain.
    Strain {
        /// Strain run before sampling starts.
        settle: f64,
        /// Strain sampled.
        window: f64,
        /// Samples per unit strain.
        samples_per_strain: f64,
    },
    /// A fixed number of steps, sampled every `sample_every` steps.
    Steps {
        /// Steps.
        steps: u64,
        /// Steps between samples.
        sample_every: u64,
    },
}

/// What a continued run did.
#[derive(Debug, Clone)]
pub struct RunOutcome {
    /// Samples of the window (strain measured from the start of the continued run).
    pub samples: Vec<Sample>,
    /// Steps run.
    pub steps: u64,
    /// Strain run.
    pub strain: f64,
    /// Wall time of the stepping and sampling \[s\].
    pub wall_s: f64,
    /// Why and at which step (of this run) it blew up.
    pub blew_up: Option<(u64, String)>,
    /// Mean number of live interactions per sphere over the samples.
    pub interactions_per_particle: f64,
    /// Fluctuating kinetic energy at the start and at the end (or at the blow-up).
    pub kinetic_energy: (f64, f64),
    /// Sub-step fallbacks of the law during the run ("minimal sub-step reached").
    pub min_sub_steps: u64,
}

/// A law change besides the method (for the max-dist chart and the stability diagnosis).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct LawChange {
    /// Lubrication range max_dist \[a\], with the detection factor 1 + max_dist/2 (the
    /// interaction is created at the gap where the law would end it, for equal spheres).
    pub max_dist: Option<f64>,
    /// Switch the roll and twist lubrication torques off.
    pub no_roll_twist: bool,
    /// Switch the tangential lubrication force off.
    pub no_tangential: bool,
}

fn sample(sim: &mut Simulation, strain: f64, contacts_too: bool) -> Sample {
    sim.compact();
    let s = stresses(&sim.cell, &sim.particles, sim.live_pairs());
    let flat = |m: &Mat3| std::array::from_fn::<f64, 9, _>(|k| m[(k / 3, k % 3)]);
    Sample {
        strain,
        shear: true,
        phi: phi(&sim.cell, &sim.particles, sim.fluid.eps),
        sigma: flat(&s.total_interparticle()),
        sigma_contact: flat(&(s.normal_contact + s.shear_contact)),
        contacts: if contacts_too { sim.contacts() } else { 0 },
    }
}

/// A copy of the prepared state set up for `method` at `dt` with `change`: the law's settings
/// changed, and the pair kernel selected again for them (a simulation selects it once, from
/// the law it was built with).
pub fn continued(
    prep: &Prepared,
    method: &EngineMethod,
    dt: f64,
    change: &LawChange,
) -> Simulation {
    let mut sim = prep.simulation();
    method.apply(&mut sim);
    sim.dt = dt;
    if method.integrator == Integrator::Coupled {
        // A fixed dt, like the other methods here: the charts ask what dt the method survives.
        sim.coupled = crate::engine::coupled::CoupledSettings::fixed(dt);
        sim.coupled_stats = Default::default();
    }
    if let Some(m) = change.max_dist {
        let df = 1.0 + 0.5 * m;
        sim.law.max_dist = m;
        sim.detection_factor = df;
        sim.neighbors = crate::engine::neighbors::NeighborList::new(df, sim.neighbors.skin);
    }
    if change.no_roll_twist {
        sim.law.roll = false;
        sim.law.twist = false;
    }
    if change.no_tangential {
        sim.law.tangential = false;
    }
    sim.kernel = Kernel::select(&sim.law, &sim.fluid, &sim.material);
    sim
}

/// Continue `prep` under its simple shear with `method` at time step `dt`, for `length`.
pub fn run_shear(
    prep: &Prepared,
    method: &EngineMethod,
    dt: f64,
    change: &LawChange,
    length: Length,
) -> RunOutcome {
    run_continued(prep, continued(prep, method, dt, change), length)
}

/// Run `sim`, a state [`continued`] from `prep` (its settings possibly changed since), under
/// `prep`'s simple shear for `length`.
pub fn run_continued(prep: &Prepared, mut sim: Simulation, length: Length) -> RunOutcome {
    let gdot = prep.gdot;
    let n = prep.n as f64;
    let ke0 = fluctuating_kinetic_energy(&sim);
    let sub0 = sim.events.min_sub_step;
    let t0 = sim.time;
    let out = RunOutcome {
        samples: Vec::new(),
        steps: 0,
        strain: 0.0,
        wall_s: 0.0,
        blew_up: None,
        interactions_per_particle: f64::NAN,
        kinetic_energy: (ke0, ke0),
        min_sub_steps: 0,
    };
    let (next_sample, sample_step, end_strain, max_steps) = match length {
        Length::Strain {
            settle,
            window,
            samples_per_strain,
        } => (settle, 1.0 / samples_per_strain, settle + window, u64::MAX),
        Length::Steps {
            steps,
            sample_every,
        } => (0.0, sample_every as f64, f64::INFINITY, steps),
    };
    let mut sampler = ShearSampler {
        out,
        length,
        gdot,
        t0,
        ke0,
        n,
        next_sample,
        sample_step,
        end_strain,
        inter_sum: 0.0,
    };
    let start = Instant::now();
    let budget = sim.iter.saturating_add(max_steps);
    let ended = drive(
        &mut sim,
        &mut Updaters::default(),
        &mut [&mut sampler],
        budget,
        None,
    );
    let ShearSampler {
        mut out, inter_sum, ..
    } = sampler;
    if let Err(e) = ended {
        out.blew_up = Some((out.steps, e.to_string()));
    }
    out.wall_s = start.elapsed().as_secs_f64();
    out.kinetic_energy.1 = fluctuating_kinetic_energy(&sim);
    out.min_sub_steps = sim.events.min_sub_step - sub0;
    if !out.samples.is_empty() {
        out.interactions_per_particle = inter_sum / out.samples.len() as f64;
    }
    out
}

/// A continued run's sampling and blow-up watch ([`run_shear`]): the stresses at each sampling
/// strain (or every `sample_every` steps), the checks every [`CHECK_EVERY`] steps and at each
/// sample; a blow-up ends the run, recorded in the outcome.
struct ShearSampler {
    out: RunOutcome,
    length: Length,
    gdot: f64,
    /// Time at the start of the run.
    t0: f64,
    /// The fluctuating kinetic energy at the start.
    ke0: f64,
    /// Spheres.
    n: f64,
    next_sample: f64,
    sample_step: f64,
    end_strain: f64,
    /// Σ interactions per particle over the samples.
    inter_sum: f64,
}

impl Observer for ShearSampler {
    fn needs_parts(&self, _step: u64) -> bool {
        true
    }
    fn observe(&mut self, sim: &mut Simulation, _: &StepInfo, _: &Updaters) -> Result<Next, Error> {
        let out = &mut self.out;
        let step = out.steps;
        out.steps += 1;
        let strain = self.gdot * (sim.time - self.t0);
        out.strain = strain;
        let next = self.next_sample;
        let sampling = match self.length {
            Length::Strain { .. } => strain >= next - 1e-12 * next.max(1.0),
            Length::Steps { .. } => out.steps as f64 >= next,
        };
        if sampling || step.is_multiple_of(CHECK_EVERY) {
            if let Some(why) = unphysical(sim, self.gdot, self.ke0) {
                out.blew_up = Some((step, why));
                return Ok(Next::Done);
            }
        }
        if sampling {
            let s = sample(sim, strain, true);
            self.inter_sum += sim.interaction_count() as f64 / self.n;
            out.samples.push(s);
            self.next_sample += self.sample_step;
        }
        Ok(if strain >= self.end_strain {
            Next::Done
        } else {
            Next::Continue
        })
    }
}

/// The steady-state rheology of a run's samples (all of them), as `summary.json` defines it.
pub fn steady(
    prep: &Prepared,
    samples: &[Sample],
) -> Result<crate::drive::protocol::SteadyRheology, crate::stats::StatsError> {
    let last = samples.last().map_or(0.0, |s| s.strain);
    let first = samples.first().map_or(0.0, |s| s.strain);
    let spec = crate::config::scene::ProtocolSpec {
        phi: prep.phi,
        phi_init: 0.1,
        gdot: prep.gdot,
        compression_gain: 0.0,
        switch_tolerance: 0.0,
        strain: last,
        average_strain: (last - first).max(0.0) + 1e-12,
    };
    crate::drive::protocol::steady_rheology(samples, &spec, prep.n, prep.eta)
}
