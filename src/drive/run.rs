//! Running a scene: set up, step, record, checkpoint, and say what happened.
//!
//! A run writes `timeseries.csv` (and `trajectory.csv`, `interactions.csv`) row by row,
//! `run.json` at the end and, for a protocol scene (`docs/protocol.md`), `steady.json` with the
//! steady-state rheology. The stepping is [`drive`]'s loop; what a run adds are its observers:
//! the recorder (timeseries rows, the protocol's samples and its blow-up check), the trajectory
//! and interaction logs, and the progress bar. Checkpoints ([`Checkpoint`], written atomically)
//! are taken every `checkpoint_seconds` of wall time, on Ctrl-C, and when the step budget runs
//! out before the protocol finished; `--resume` continues from the last one bit for bit,
//! truncating the CSV files to the rows it had written.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;
use std::sync::Arc;
use std::time::Instant;

use crate::config::scene::{Scene, TimeStep};
use crate::drive::checkpoint::{io_err, truncate_csv, Checkpoint};
use crate::drive::output::{
    interaction_changes, interactions_header, timeseries_header, timeseries_row, trajectory_frame,
    trajectory_header, CsvSink, InteractionKey,
};
use crate::drive::protocol::{steady_rheology, Controller, Next, Phase, Sample};
use crate::drive::stepping::{self, drive, Checkpointing, End, Observer, StepInfo, Updaters};
use crate::engine::integrator::Integrator;
use crate::engine::simulation::Simulation;
use crate::engine::timestep::StiffnessTimeStepper;
use crate::error::{ConfigError, Error};

/// How to run.
#[derive(Debug, Clone)]
pub struct RunOptions {
    /// Show a progress bar (only drawn on a terminal).
    pub progress: bool,
    /// Wall-clock seconds between checkpoints (0: none except on Ctrl-C).
    pub checkpoint_seconds: f64,
    /// Continue from `OUT/checkpoint.bin`.
    pub resume: bool,
    /// Set to stop at the next step with a checkpoint (Ctrl-C).
    pub interrupt: Option<Arc<AtomicBool>>,
    /// Draw the bar in this group of bars (one per replica of a point), labelled `label`.
    pub bars: Option<indicatif::MultiProgress>,
    /// The bar's label (e.g. `replica 2`).
    pub label: String,
}

impl Default for RunOptions {
    fn default() -> Self {
        Self {
            progress: false,
            checkpoint_seconds: 300.0,
            resume: false,
            interrupt: None,
            bars: None,
            label: String::new(),
        }
    }
}

/// What a finished run reports.
#[derive(Debug, Clone)]
pub struct RunReport {
    /// Steps run (in total, over resumes).
    pub steps: u64,
    /// The step this invocation started from (0, or the checkpoint's step on a resume).
    pub resumed_from: u64,
    /// Wall time of this invocation's stepping \[s\] (the steps from `resumed_from` on).
    pub wall_seconds: f64,
    /// Neighbour-list builds in this invocation.
    pub neighbor_builds: u64,
    /// Interactions at the end.
    pub interactions: usize,
    /// Whether the run was interrupted (checkpoint written, not finished).
    pub interrupted: bool,
}

/// The recorder: every `record_every` steps a `timeseries.csv` row with this step's stresses
/// and, under a protocol, the phase and strain, a [`Sample`] for the steady-state averages and
/// the blow-up check.
struct Recorder {
    sink: CsvSink,
    record_every: u64,
    rows: u64,
    samples: Vec<Sample>,
}

impl Recorder {
    fn recording(&self, step: u64) -> bool {
        step.is_multiple_of(self.record_every)
    }
}

impl Observer for Recorder {
    fn needs_parts(&self, step: u64) -> bool {
        self.recording(step)
    }
    fn needs_order(&self, step: u64) -> bool {
        // Observers sum over interactions in (i, j) order.
        self.recording(step)
    }
    fn observe(
        &mut self,
        sim: &mut Simulation,
        at: &StepInfo,
        updaters: &Updaters,
    ) -> Result<Next, Error> {
        if !self.recording(at.step) {
            return Ok(Next::Continue);
        }
        // The stresses of this step, once: for the row and for the protocol's sample.
        let s = sim.stresses();
        let mut row = timeseries_row(sim, at.step, at.time, at.dt, &s);
        if let Some(c) = &updaters.controller {
            let shear = c.phase == Phase::Shear;
            row.push((shear as u8).to_string());
            row.push(crate::drive::pair::fmt_f64(c.strain));
            let flat = |m: &crate::vec3::Mat3| std::array::from_fn(|k| m[(k / 3, k % 3)]);
            self.samples.push(Sample {
                strain: c.strain,
                shear,
                phi: sim.phi(),
                sigma: flat(&s.total_interparticle()),
                sigma_contact: flat(&(s.normal_contact + s.shear_contact)),
                contacts: sim.contacts(),
            });
            if let Some(why) = blow_up(sim) {
                return Err(Error::Unstable {
                    step: at.step,
                    what: why,
                    dt: at.dt,
                    hint: stability_hint(sim),
                });
            }
        }
        self.sink.row(&row)?;
        self.rows += 1;
        Ok(Next::Continue)
    }
    fn save(&self, into: &mut Checkpoint) {
        into.timeseries_rows = self.rows;
        into.samples = self.samples.clone();
    }
}

/// `trajectory.csv`: every body's position, velocity and spin every `every` steps.
struct TrajectoryLog {
    sink: CsvSink,
    every: u64,
    rows: u64,
}

impl Observer for TrajectoryLog {
    fn observe(
        &mut self,
        sim: &mut Simulation,
        at: &StepInfo,
        _: &Updaters,
    ) -> Result<Next, Error> {
        if at.step.is_multiple_of(self.every) {
            trajectory_frame(&mut self.sink, sim, at.step)?;
            self.rows += sim.particles.len() as u64;
        }
        Ok(Next::Continue)
    }
    fn save(&self, into: &mut Checkpoint) {
        into.trajectory_rows = self.rows;
    }
}

/// `interactions.csv`: the changes of the interaction set, for the steps before `until`.
struct InteractionLog {
    sink: CsvSink,
    until: u64,
    rows: u64,
    /// The interaction set last written.
    set: Vec<InteractionKey>,
}

impl Observer for InteractionLog {
    fn observe(
        &mut self,
        sim: &mut Simulation,
        at: &StepInfo,
        _: &Updaters,
    ) -> Result<Next, Error> {
        if at.step < self.until {
            self.rows += interaction_changes(&mut self.sink, &mut self.set, sim, at.step)?;
        }
        Ok(Next::Continue)
    }
    fn save(&self, into: &mut Checkpoint) {
        into.interaction_rows = self.rows;
        into.interaction_set = self.set.clone();
    }
}

/// The progress bar (drawn only on a terminal): steps done, and under a protocol the phase,
/// φ and strain on recorded steps, the bar's length set when the shear starts.
struct Progress {
    bar: indicatif::ProgressBar,
    record_every: u64,
}

impl Observer for Progress {
    fn observe(
        &mut self,
        sim: &mut Simulation,
        at: &StepInfo,
        u: &Updaters,
    ) -> Result<Next, Error> {
        if let (Some(c), true) = (&u.controller, at.step.is_multiple_of(self.record_every)) {
            let shear = c.phase == Phase::Shear;
            self.bar.set_message(format!(
                "{} phi={:.5} strain={:.4}",
                if shear { "shear" } else { "compression" },
                c.phi,
                c.strain
            ));
            if shear && c.switch_step == Some(at.step) {
                // The coupled integrator's dt grows to its flow bound |L| dt = strain_per_step
                // (or dt_max).
                let dt = match sim.integrator {
                    Integrator::Coupled => sim.coupled.flow_dt(c.spec.gdot),
                    _ => sim.dt,
                };
                let shear_steps = (c.spec.strain / (c.spec.gdot * dt)).ceil() as u64;
                self.bar.set_length(at.step + shear_steps + 1);
            }
        }
        self.bar.set_position(sim.iter);
        Ok(Next::Continue)
    }
}

/// A run's simulation and updaters at step 0 of `scene`, as `rheodem run` starts it: the time
/// step (YADE's default `Scene.dt` for step 0 under a time stepper), the
/// `GlobalStiffnessTimeStepper` and the protocol controller, started. The Python front
/// (`python/`) starts its simulations here too.
pub fn start(scene: &Scene) -> (Simulation, Updaters) {
    // With a time stepper, step 0 runs at YADE's default Scene.dt (the stepper runs after the
    // integrator, so its first dt applies from step 1); it falls back to safety·PWaveTimeStep.
    let dt = match scene.run.time_step {
        TimeStep::Fixed(dt) => dt,
        TimeStep::Stiffness { first_dt, .. } => {
            first_dt.unwrap_or(crate::engine::timestep::YADE_DEFAULT_DT)
        }
    };
    let stepper = match scene.run.time_step {
        TimeStep::Stiffness {
            safety,
            visc_el,
            every,
            max_dt,
            ..
        } => Some(
            StiffnessTimeStepper::new(safety, visc_el, every, scene.stepper_fallback_dt())
                .with_max_dt(max_dt.unwrap_or(f64::MAX)),
        ),
        TimeStep::Fixed(_) => None,
    };
    let mut sim = scene.simulation(dt);
    let controller = scene.protocol.clone().map(|p| {
        let mut c = Controller::new(p, scene.fluid.eps);
        c.start(&mut sim);
        c
    });
    (
        sim,
        Updaters {
            stepper,
            controller,
        },
    )
}

/// Look for the states that mean the run has gone wrong, as opposed to states the law handles
/// however extreme: a body with a non-finite position, velocity or spin; a pair whose gap u,
/// deflection ue or normal force is not finite; or two centres closer than [`CENTRES_APART`]
/// of the smaller radius (the spheres have passed through each other and their normal is
/// ill-defined).
///
/// A deep overlap of the undeformed surfaces alone is not a blow-up. Under a fast compression the
/// soft spheres of the paper's units (E = 1, so kn ~ a) deflect, in series with the
/// lubrication film, by as much as a radius while the lubricated gap u stays open (the pair
/// 51–95 of the 250-sphere scene of `reference/protocol/n250_fast_compression` at step 88:
/// u = 0.04, ue = −1.05, with radii 1.14 and 1.01), and YADE's run goes on through it
/// (`tests/protocol_reference.rs`).
pub(crate) fn blow_up(sim: &Simulation) -> Option<String> {
    let p = &sim.particles;
    let finite = |v: &crate::vec3::Vec3| v.iter().all(|x| x.is_finite());
    if let Some(b) =
        (0..p.len()).find(|&b| !(finite(&p.pos[b]) && finite(&p.vel[b]) && finite(&p.ang_vel[b])))
    {
        return Some(format!(
            "body {b} has a non-finite position, velocity or spin"
        ));
    }
    for (it, obs) in sim.live_pairs() {
        let (i, j) = (it.i as usize, it.j as usize);
        let (u, ue) = (it.state.u, obs.ue);
        if !(u.is_finite() && ue.is_finite() && finite(&obs.normal_force)) {
            return Some(format!(
                "bodies {i} and {j}: non-finite gap u = {u:e}, deflection ue = {ue:e} or normal force"
            ));
        }
        let rmin = p.radius[i].min(p.radius[j]);
        let dist = (p.pos[j] + sim.cell.shift_pos(&it.cell_dist) - p.pos[i]).norm();
        if dist < CENTRES_APART * rmin {
            return Some(format!(
                "bodies {i} and {j} have passed through each other: centres {dist:.3e} apart, \
                 less than {CENTRES_APART} of the smaller radius {rmin:.3e} (gap u = {u:.3e}, \
                 deflection ue = {ue:.3e})"
            ));
        }
    }
    None
}

/// Two centres closer than this fraction of the smaller radius are a blow-up (the run's blow-up check).
pub const CENTRES_APART: f64 = 0.1;

/// What to say about the time step after a blow-up. For YADE's leapfrog: the rotational
/// lubrication time t_rot of the smallest sphere, which limits explicit integration at small
/// gaps (0.15 t_rot was stable everywhere in YADE's measurements, 0.3 t_rot blew up at
/// phi = 0.64). For the implicit integrator: the contact time √(m/kn) of the smallest sphere.
fn stability_hint(sim: &Simulation) -> String {
    let p = &sim.particles;
    let b = (0..p.len())
        .min_by(|&a, &b| p.radius[a].partial_cmp(&p.radius[b]).expect("finite"))
        .unwrap_or(0);
    let r = p.radius.get(b).copied().unwrap_or(1.0);
    let eta = sim.fluid.eta.max(f64::MIN_POSITIVE);
    let inertia = p.inertia.get(b).copied().unwrap_or(0.0);
    let t_rot = crate::law::formulas::rotational_time(inertia, r, eta, sim.fluid.eps);
    // kn of two equal spheres of radius r: E r (E of that sphere's own material).
    let young = sim
        .body_materials()
        .map_or(sim.material.young, |m| m.of(b).young);
    let t_contact = (p.mass.get(b).copied().unwrap_or(0.0) / (young * r)).sqrt();
    // dt = 0.15 t_rot, as a suspension derives it, is within the limit (not 0.150… above it).
    let above_limit = sim.dt / t_rot > STABLE_DT_OVER_T_ROT * (1.0 + 1e-9);
    match sim.integrator {
        Integrator::Leapfrog if t_rot.is_nan() || t_rot <= 0.0 => format!(
            "with eps = {} the rotational lubrication time ~ ln(a/u) has no floor (no roughness \
             layer stops the gaps closing), so no dt is stable at every gap: a smaller dt, or \
             eps > 0, may help. The last checkpoint, if any, is kept",
            sim.fluid.eps
        ),
        Integrator::Leapfrog if above_limit => format!(
            "this is most likely the explicit integration above its stability limit: dt / t_rot = {:.3} \
             with t_rot = {t_rot:.4e} (rotational lubrication time of the smallest sphere); \
             dt <= {STABLE_DT_OVER_T_ROT} t_rot is stable for roll lubrication at small gaps (or use [run] \
             integrator = \"implicit\", limited by the contact stiffness only). The last checkpoint, if any, is kept",
            sim.dt / t_rot
        ),
        Integrator::Leapfrog => format!(
            "dt / t_rot = {:.3} (t_rot = {t_rot:.4e}, the rotational lubrication time of the smallest \
             sphere) is within the range found stable (<= {STABLE_DT_OVER_T_ROT}), so the time step is \
             probably not the cause: look at the pair or body named, the initial cloud and the \
             compression rate (protocol.compression_gain). The last checkpoint, if any, is kept",
            sim.dt / t_rot
        ),
        Integrator::Implicit => format!(
            "dt / t_contact = {:.3} with t_contact = sqrt(m/kn) = {t_contact:.4e} (smallest sphere; dt / t_rot = {:.1}); \
             the implicit integrator is limited by the contact stiffness. The last checkpoint, if any, is kept",
            sim.dt / t_contact,
            sim.dt / t_rot
        ),
        Integrator::Coupled => format!(
            "the coupled integrator's step is implicit in every pair force, so dt (here {:.3} \
             t_contact, {:.1} t_rot) is not a stability limit: look at the pair or body named and at \
             [coupled] gap_change and strain_per_step (smaller values give smaller steps). The last \
             checkpoint, if any, is kept",
            sim.dt / t_contact,
            sim.dt / t_rot
        ),
    }
}

/// The largest dt / t_rot found stable for YADE's leapfrog with roll lubrication at small gaps
/// (0.3 blew up at φ = 0.64 in YADE's measurements).
pub const STABLE_DT_OVER_T_ROT: f64 = 0.15;

/// Run `scene` into `out` with default options (no progress bar, checkpoints every 5 minutes).
pub fn run_scene(scene: &Scene, out: &Path) -> Result<RunReport, Error> {
    run_scene_with(scene, out, &RunOptions::default())
}

/// Run `scene` into `out`.
pub fn run_scene_with(scene: &Scene, out: &Path, opts: &RunOptions) -> Result<RunReport, Error> {
    std::fs::create_dir_all(out).map_err(io_err(out))?;
    let ts_path = out.join("timeseries.csv");
    let traj_path = out.join("trajectory.csv");
    let inter_path = out.join("interactions.csv");
    let mut header = timeseries_header();
    if scene.protocol.is_some() {
        header.push("phase".into());
        header.push("strain".into());
    }
    let (traj_on, inter_on) = (
        scene.run.trajectory_every > 0,
        scene.run.interactions_until > 0,
    );
    // A new run, or the state and the rows of the last checkpoint, the CSV files cut to them.
    let (mut sim, mut updaters, budget, written) = if opts.resume {
        let c = Checkpoint::read(out)?;
        truncate_csv(&ts_path, c.timeseries_rows)?;
        if traj_on {
            truncate_csv(&traj_path, c.trajectory_rows)?;
        }
        if inter_on {
            truncate_csv(&inter_path, c.interaction_rows)?;
        }
        let updaters = c.updaters();
        let Checkpoint {
            sim,
            samples,
            timeseries_rows,
            trajectory_rows,
            interaction_rows,
            interaction_set,
            steps_cap,
            ..
        } = c;
        let written = (
            samples,
            timeseries_rows,
            trajectory_rows,
            interaction_rows,
            interaction_set,
        );
        (Simulation::from_snapshot(sim), updaters, steps_cap, written)
    } else {
        let (sim, updaters) = start(scene);
        (sim, updaters, scene.run.steps, Default::default())
    };
    let (samples, ts_rows, traj_rows, inter_rows, set) = written;
    let sink = |path: &Path, header: Vec<String>| match opts.resume {
        true => CsvSink::append(path),
        false => CsvSink::create(path, &header),
    };
    let mut recorder = Recorder {
        sink: sink(&ts_path, header)?,
        record_every: scene.run.record_every,
        rows: ts_rows,
        samples,
    };
    let mut traj = match traj_on {
        true => Some(TrajectoryLog {
            sink: sink(&traj_path, trajectory_header())?,
            every: scene.run.trajectory_every,
            rows: traj_rows,
        }),
        false => None,
    };
    let mut inter = match inter_on {
        true => Some(InteractionLog {
            sink: sink(&inter_path, interactions_header())?,
            until: scene.run.interactions_until,
            rows: inter_rows,
            set,
        }),
        false => None,
    };
    let resumed_from = sim.iter;
    let expected = updaters
        .controller
        .as_ref()
        .map_or(budget, |c| c.expected_steps(&sim).min(budget));
    let mut vtk = match scene.run.vtk_every {
        0 => None,
        every => Some(crate::drive::vtk::VtkLog::new(
            &out.join("vtk"),
            every,
            sim.iter,
        )?),
    };
    let mut progress = Progress {
        bar: progress_bar(opts, expected, sim.iter),
        record_every: scene.run.record_every,
    };
    let n = sim.particles.len();
    let start = Instant::now();
    let builds_before = sim.neighbors.builds;
    let ended = {
        let mut observers: Vec<&mut dyn Observer> = vec![&mut recorder];
        if let Some(t) = traj.as_mut() {
            observers.push(t);
        }
        if let Some(i) = inter.as_mut() {
            observers.push(i);
        }
        if let Some(v) = vtk.as_mut() {
            observers.push(v);
        }
        observers.push(&mut progress);
        let checkpoints = Checkpointing {
            dir: out,
            every_seconds: opts.checkpoint_seconds,
            interrupt: opts.interrupt.as_deref(),
        };
        let ended = drive(
            &mut sim,
            &mut updaters,
            &mut observers,
            budget,
            Some(checkpoints),
        )
        .map_err(|e| match e {
            Error::Law { step, source } => Error::Unstable {
                step,
                what: source.to_string(),
                dt: sim.dt,
                hint: stability_hint(&sim),
            },
            other => other,
        })?;
        if ended.how == End::BudgetSpent {
            stepping::checkpoint(&mut sim, &updaters, &observers, budget).write(out)?;
            let c = updaters
                .controller
                .as_ref()
                .expect("a budget spent has a protocol");
            return Err(Error::Config {
                path: out.display().to_string(),
                source: ConfigError::new(
                    "run.steps",
                    budget.to_string(),
                    format!(
                        "reached before the protocol finished (phase {:?}, phi = {:.6}, strain = {:.4}); checkpoint kept",
                        c.phase, c.phi, c.strain
                    ),
                ),
            });
        }
        ended
    };
    progress.bar.finish_and_clear();
    let interrupted = ended.how == End::Interrupted;
    let report = RunReport {
        steps: sim.iter,
        resumed_from,
        wall_seconds: start.elapsed().as_secs_f64(),
        neighbor_builds: sim.neighbors.builds - builds_before,
        interactions: sim.interaction_count(),
        interrupted,
    };
    if interrupted {
        return Ok(report);
    }
    let json = serde_json::json!({
        "engine": format!("rheodem {}", crate::VERSION),
        "steps": report.steps,
        "dt": sim.dt,
        "wall_seconds": report.wall_seconds,
        "first_step_seconds": ended.first_step_seconds,
        "particles": n,
        "interactions_at_end": report.interactions,
        "interactions_created": sim.counters.created,
        "interactions_ended": sim.counters.ended,
        "cell_flips": sim.counters.flips,
        "pair_steps_batched": sim.counters.batched,
        "neighbor_builds": report.neighbor_builds,
        "warnings": sim.events.report(),
        "time_step_binding": updaters.stepper.as_ref().map(|s| s.binding.to_string()),
        "switch_step": updaters.controller.as_ref().and_then(|c| c.switch_step),
        "particle_file": scene.particle_file.display().to_string(),
        "integrator": sim.integrator.name(),
        "coupled": (sim.integrator == Integrator::Coupled).then(|| {
            let c = &sim.coupled_stats;
            serde_json::json!({
                "steps": c.steps,
                "rejected_steps": c.rejected,
                "unresolved_gap_changes": c.unresolved_gap_changes,
                "newton_iterations": c.newton_iterations,
                "cg_iterations": c.cg_iterations,
                "dt_min_used": c.dt_min_used,
                "dt_max_used": c.dt_max_used,
                "settings": sim.coupled,
            })
        }),
    });
    write_json(&out.join("run.json"), &json)?;
    if let Some(c) = &updaters.controller {
        let steady =
            steady_rheology(&recorder.samples, &c.spec, n, sim.fluid.eta).map_err(|e| {
                Error::Config {
                    path: out.display().to_string(),
                    source: ConfigError::new(
                        "protocol.average_strain",
                        c.spec.average_strain.to_string(),
                        format!("too few samples in the averaging window: {e}"),
                    ),
                }
            })?;
        write_json(
            &out.join("steady.json"),
            &serde_json::to_value(&steady).expect("json"),
        )?;
    }
    let _ = std::fs::remove_file(out.join("checkpoint.bin"));
    Ok(report)
}

/// A progress bar of `len` steps at `pos`, drawn only when asked and on a terminal; in
/// `opts.bars` (one line per replica) when given.
fn progress_bar(opts: &RunOptions, len: u64, pos: u64) -> indicatif::ProgressBar {
    if !(opts.progress && std::io::stderr().is_terminal()) {
        return indicatif::ProgressBar::hidden();
    }
    let b = indicatif::ProgressBar::new(len);
    b.set_style(
        indicatif::ProgressStyle::with_template(
            "{prefix}{msg} [{bar:30}] {pos}/{len} steps, {per_sec}, ETA {eta}",
        )
        .expect("template")
        .progress_chars("=> "),
    );
    if !opts.label.is_empty() {
        b.set_prefix(format!("{}: ", opts.label));
    }
    b.set_position(pos);
    match &opts.bars {
        Some(m) => m.add(b),
        None => b,
    }
}

/// Write pretty JSON atomically.
pub fn write_json(path: &Path, v: &serde_json::Value) -> Result<(), Error> {
    let tmp: PathBuf = path.with_extension("json.tmp");
    std::fs::write(&tmp, serde_json::to_string_pretty(v).expect("json") + "\n")
        .map_err(io_err(&tmp))?;
    std::fs::rename(&tmp, path).map_err(io_err(path))
}
