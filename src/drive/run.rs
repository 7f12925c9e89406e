//! Running a scene: set up, step, record, checkpoint, and say what happened.
//!
//! A run writes `timeseries.csv` (and `trajectory.csv`) row by row, `run.json` at the end and,
//! for a protocol scene (`docs/protocol.md`), `summary.json` with the steady-state rheology.
//! Checkpoints (`checkpoint.bin`, written atomically: temporary file then rename) are taken
//! every `checkpoint_seconds` of wall time, on Ctrl-C, and before a diagnosed blow-up; `--resume`
//! continues from the last one bit for bit, truncating the CSV files to the rows it had written.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::Instant;

use serde::{Deserialize, Serialize};

use crate::config::scene::{Scene, TimeStep};
use crate::drive::output::{
    interaction_changes, interactions_header, timeseries_header, timeseries_row, trajectory_frame,
    trajectory_header, CsvSink, InteractionKey,
};
use crate::drive::protocol::{steady_rheology, Controller, Next, Phase, Sample};
use crate::engine::integrator::Integrator;
use crate::engine::simulation::{Simulation, Snapshot};
use crate::engine::stress::{phi, stresses};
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
}

impl Default for RunOptions {
    fn default() -> Self {
        Self {
            progress: false,
            checkpoint_seconds: 300.0,
            resume: false,
            interrupt: None,
        }
    }
}

/// What a finished run reports.
#[derive(Debug, Clone)]
pub struct RunReport {
    /// Steps run (in total, over resumes).
    pub steps: u64,
    /// Wall time of this invocation's stepping \[s\].
    pub wall_seconds: f64,
    /// Neighbour-list builds in this invocation.
    pub neighbor_builds: u64,
    /// Interactions at the end.
    pub interactions: usize,
    /// Whether the run was interrupted (checkpoint written, not finished).
    pub interrupted: bool,
}

/// The layout of `checkpoint.bin`: raised whenever the state it holds changes shape (2: the
/// engine counters gained `batched`; 3: the interaction record laid out with its observer-only
/// outputs last; 4: it keeps only kn, ks and ln a of the pair parameters; 5: the normal force
/// among the observer-only outputs; 6: those outputs in an array of their own beside the
/// records), so that a checkpoint of another layout is refused with a message instead of being
/// misread.
const CHECKPOINT_FORMAT: u32 = 6;

/// The first line of every checkpoint.
fn checkpoint_header() -> String {
    format!("rheodem checkpoint format {CHECKPOINT_FORMAT}\n")
}

/// Everything needed to continue a run.
#[derive(Serialize, Deserialize)]
struct Checkpoint {
    sim: Snapshot,
    controller: Option<Controller>,
    stepper: Option<StiffnessTimeStepper>,
    samples: Vec<Sample>,
    timeseries_rows: u64,
    trajectory_rows: u64,
    interaction_rows: u64,
    interaction_set: Vec<InteractionKey>,
    steps_cap: u64,
}

/// The state of a run in progress.
struct RunState {
    sim: Simulation,
    controller: Option<Controller>,
    stepper: Option<StiffnessTimeStepper>,
    samples: Vec<Sample>,
    timeseries_rows: u64,
    trajectory_rows: u64,
    interaction_rows: u64,
    /// The interaction set last written to `interactions.csv`.
    interaction_set: Vec<InteractionKey>,
    steps_cap: u64,
}

fn io_err(path: &Path) -> impl Fn(std::io::Error) -> Error + '_ {
    move |source| Error::Io {
        path: path.display().to_string(),
        source,
    }
}

impl RunState {
    fn new(scene: &Scene) -> Self {
        // With a time stepper, step 0 runs at YADE's default Scene.dt (the stepper runs after the
        // integrator, so its first dt applies from step 1); it falls back to safety·PWaveTimeStep.
        let dt = match scene.run.time_step {
            TimeStep::Fixed(dt) => dt,
            TimeStep::Stiffness { .. } => crate::engine::timestep::YADE_DEFAULT_DT,
        };
        let stepper = match scene.run.time_step {
            TimeStep::Stiffness {
                safety,
                visc_el,
                every,
            } => Some(StiffnessTimeStepper::new(
                safety,
                visc_el,
                every,
                scene.stepper_fallback_dt(),
            )),
            TimeStep::Fixed(_) => None,
        };
        Self {
            sim: scene.simulation(dt),
            controller: scene
                .protocol
                .clone()
                .map(|p| Controller::new(p, scene.fluid.eps)),
            stepper,
            samples: Vec::new(),
            timeseries_rows: 0,
            trajectory_rows: 0,
            interaction_rows: 0,
            interaction_set: Vec::new(),
            steps_cap: scene.run.steps,
        }
    }

    fn checkpoint(&mut self, out: &Path) -> Result<(), Error> {
        let c = Checkpoint {
            sim: self.sim.snapshot(),
            controller: self.controller.clone(),
            stepper: self.stepper.clone(),
            samples: self.samples.clone(),
            timeseries_rows: self.timeseries_rows,
            trajectory_rows: self.trajectory_rows,
            interaction_rows: self.interaction_rows,
            interaction_set: self.interaction_set.clone(),
            steps_cap: self.steps_cap,
        };
        let path = out.join("checkpoint.bin");
        let tmp = out.join("checkpoint.bin.tmp");
        let f = std::fs::File::create(&tmp).map_err(io_err(&tmp))?;
        let mut w = std::io::BufWriter::new(f);
        use std::io::Write;
        w.write_all(checkpoint_header().as_bytes())
            .map_err(io_err(&tmp))?;
        bincode::serialize_into(&mut w, &c).map_err(|e| Error::Io {
            path: tmp.display().to_string(),
            source: std::io::Error::other(e.to_string()),
        })?;
        w.flush().map_err(io_err(&tmp))?;
        w.get_ref().sync_all().map_err(io_err(&tmp))?;
        std::fs::rename(&tmp, &path).map_err(io_err(&path))
    }

    fn restore(out: &Path) -> Result<Self, Error> {
        let path = out.join("checkpoint.bin");
        let f = std::fs::File::open(&path).map_err(io_err(&path))?;
        let mut r = std::io::BufReader::new(f);
        let bad = |what: String| Error::Io {
            path: path.display().to_string(),
            source: std::io::Error::other(what),
        };
        let header = checkpoint_header();
        let mut found = Vec::with_capacity(header.len());
        use std::io::BufRead;
        r.read_until(b'\n', &mut found).map_err(io_err(&path))?;
        if found != header.as_bytes() {
            let found = String::from_utf8_lossy(&found);
            let found = found.trim_end();
            return Err(bad(if found.starts_with("rheodem checkpoint ") {
                format!(
                    "{found}, but this rheodem {} reads format {CHECKPOINT_FORMAT}: run from the \
                     start, or resume with the version that wrote it",
                    crate::VERSION
                )
            } else {
                "not a rheodem checkpoint, or one from before checkpoints carried their version"
                    .into()
            }));
        }
        let c: Checkpoint = bincode::deserialize_from(r)
            .map_err(|e| bad(format!("damaged rheodem checkpoint: {e}")))?;
        Ok(Self {
            sim: Simulation::from_snapshot(c.sim),
            controller: c.controller,
            stepper: c.stepper,
            samples: c.samples,
            timeseries_rows: c.timeseries_rows,
            trajectory_rows: c.trajectory_rows,
            interaction_rows: c.interaction_rows,
            interaction_set: c.interaction_set,
            steps_cap: c.steps_cap,
        })
    }
}

/// Keep the header and the first `rows` data rows of a CSV file.
fn truncate_csv(path: &Path, rows: u64) -> Result<(), Error> {
    let text = std::fs::read_to_string(path).map_err(io_err(path))?;
    let kept: Vec<&str> = text.lines().take(rows as usize + 1).collect();
    std::fs::write(path, kept.join("\n") + "\n").map_err(io_err(path))
}

/// Look for the states that mean the run has gone wrong: non-finite positions, or an overlap
/// deeper than the smaller radius.
pub(crate) fn blow_up(sim: &Simulation) -> Option<String> {
    let p = &sim.particles;
    if let Some(b) = (0..p.len()).find(|&b| {
        !(p.pos[b].iter().all(|x| x.is_finite()) && p.vel[b].iter().all(|x| x.is_finite()))
    }) {
        return Some(format!("body {b} has a non-finite position or velocity"));
    }
    for (it, obs) in sim.live_pairs() {
        let un = it.state.u + obs.ue;
        let rmin = p.radius[it.i as usize].min(p.radius[it.j as usize]);
        if un < -rmin {
            return Some(format!(
                "bodies {} and {} overlap by {:.3e}, more than a radius ({rmin:.3e})",
                it.i, it.j, -un
            ));
        }
    }
    None
}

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
    // kn of two equal spheres of radius r: E r.
    let t_contact = (p.mass.get(b).copied().unwrap_or(0.0) / (sim.material.young * r)).sqrt();
    match sim.integrator {
        Integrator::Leapfrog => format!(
            "dt / t_rot = {:.3} with t_rot = {t_rot:.4e} (rotational lubrication time of the smallest sphere); \
             dt <= 0.15 t_rot is stable for roll lubrication at small gaps (or use [run] integrator = \"implicit\", \
             limited by the contact stiffness only). The last checkpoint, if any, is kept",
            sim.dt / t_rot
        ),
        Integrator::Implicit => format!(
            "dt / t_contact = {:.3} with t_contact = sqrt(m/kn) = {t_contact:.4e} (smallest sphere; dt / t_rot = {:.1}); \
             the implicit integrator is limited by the contact stiffness. The last checkpoint, if any, is kept",
            sim.dt / t_contact,
            sim.dt / t_rot
        ),
    }
}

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
    let (mut st, mut ts, mut traj, mut inter) = if opts.resume {
        let st = RunState::restore(out)?;
        truncate_csv(&ts_path, st.timeseries_rows)?;
        let traj = if scene.run.trajectory_every > 0 {
            truncate_csv(&traj_path, st.trajectory_rows)?;
            Some(CsvSink::append(&traj_path)?)
        } else {
            None
        };
        let inter = if scene.run.interactions_until > 0 {
            truncate_csv(&inter_path, st.interaction_rows)?;
            Some(CsvSink::append(&inter_path)?)
        } else {
            None
        };
        (st, CsvSink::append(&ts_path)?, traj, inter)
    } else {
        let traj = if scene.run.trajectory_every > 0 {
            Some(CsvSink::create(&traj_path, &trajectory_header())?)
        } else {
            None
        };
        let inter = if scene.run.interactions_until > 0 {
            Some(CsvSink::create(&inter_path, &interactions_header())?)
        } else {
            None
        };
        (
            RunState::new(scene),
            CsvSink::create(&ts_path, &header)?,
            traj,
            inter,
        )
    };
    let n = st.sim.particles.len();
    let bar = if opts.progress && std::io::stderr().is_terminal() {
        let b = indicatif::ProgressBar::new(st.steps_cap);
        b.set_style(
            indicatif::ProgressStyle::with_template(
                "{msg} [{bar:30}] {pos}/{len} steps, {per_sec}, ETA {eta}",
            )
            .expect("template")
            .progress_chars("=> "),
        );
        b.set_position(st.sim.iter);
        b
    } else {
        indicatif::ProgressBar::hidden()
    };
    let start = Instant::now();
    let builds_before = st.sim.neighbors.builds;
    let mut last_checkpoint = Instant::now();
    let mut interrupted = false;
    let mut done = false;
    // Wall time up to the end of this invocation's first step (neighbour list built and every
    // interaction created there), reported apart from the steady stepping.
    let mut first_step_seconds = None;
    while !done {
        let (step, time, dt) = (st.sim.iter, st.sim.time, st.sim.dt);
        if step >= st.steps_cap {
            if let Some(c) = st.controller.clone() {
                st.checkpoint(out)?;
                return Err(Error::Config {
                    path: out.display().to_string(),
                    source: ConfigError::new(
                        "run.steps",
                        st.steps_cap.to_string(),
                        format!(
                            "reached before the protocol finished (phase {:?}, phi = {:.6}, strain = {:.4}); checkpoint kept",
                            c.phase, c.phi, c.strain
                        ),
                    ),
                });
            }
            break;
        }
        // Force parts are read only on recorded steps, and every step by a time stepper.
        st.sim.observe_parts = step % scene.run.record_every == 0 || st.stepper.is_some();
        let stepped = st.sim.step();
        first_step_seconds.get_or_insert_with(|| start.elapsed().as_secs_f64());
        if let Err(e) = stepped {
            return Err(match e {
                Error::Law { step, source } => Error::Unstable {
                    step,
                    what: source.to_string(),
                    dt,
                    hint: stability_hint(&st.sim),
                },
                other => other,
            });
        }
        let recording = step % scene.run.record_every == 0;
        if recording || st.stepper.is_some() {
            // Observers sum over interactions in (i, j) order.
            st.sim.compact();
        }
        if let Some(s) = st.stepper.as_mut() {
            s.after_step(&mut st.sim, step);
            // YADE advances O.time after all engines, i.e. by the dt the stepper just set.
            st.sim.time = time + st.sim.dt;
        }
        if let Some(c) = st.controller.as_mut() {
            done = c.after_step(&mut st.sim, step, time) == Next::Done;
        }
        if recording {
            // The stresses of this step, once: for the row and for the protocol's sample.
            let s = stresses(&st.sim.cell, &st.sim.particles, st.sim.live_pairs());
            let mut row = timeseries_row(&st.sim, step, time, dt, &s);
            if let Some(c) = &st.controller {
                let shear = c.phase == Phase::Shear;
                row.push((shear as u8).to_string());
                row.push(crate::drive::pair::fmt_f64(c.strain));
                let flat = |m: &crate::vec3::Mat3| {
                    let mut a = [0.0; 9];
                    for i in 0..3 {
                        for j in 0..3 {
                            a[3 * i + j] = m[(i, j)];
                        }
                    }
                    a
                };
                st.samples.push(Sample {
                    strain: c.strain,
                    shear,
                    phi: phi(&st.sim.cell, &st.sim.particles, st.sim.fluid.eps),
                    sigma: flat(&s.total_interparticle()),
                    sigma_contact: flat(&(s.normal_contact + s.shear_contact)),
                    contacts: st.sim.contacts(),
                });
                if let Some(why) = blow_up(&st.sim) {
                    return Err(Error::Unstable {
                        step,
                        what: why,
                        dt,
                        hint: stability_hint(&st.sim),
                    });
                }
                bar.set_message(format!(
                    "{} phi={:.5} strain={:.4}",
                    if shear { "shear" } else { "compression" },
                    c.phi,
                    c.strain
                ));
                if shear && c.switch_step == Some(step) {
                    let shear_steps = (c.spec.strain / (c.spec.gdot * st.sim.dt)).ceil() as u64;
                    bar.set_length(step + shear_steps + 1);
                }
            }
            ts.row(&row)?;
            st.timeseries_rows += 1;
        }
        if let Some(t) = traj.as_mut() {
            if step % scene.run.trajectory_every == 0 {
                trajectory_frame(t, &st.sim, step)?;
                st.trajectory_rows += n as u64;
            }
        }
        if let Some(t) = inter.as_mut() {
            if step < scene.run.interactions_until {
                st.interaction_rows +=
                    interaction_changes(t, &mut st.interaction_set, &mut st.sim, step)?;
            }
        }
        bar.set_position(st.sim.iter);
        if st.controller.is_none() && st.sim.iter >= scene.run.steps {
            done = true;
        }
        let stop = opts
            .interrupt
            .as_ref()
            .is_some_and(|f| f.load(Ordering::SeqCst));
        if !done
            && (stop
                || (opts.checkpoint_seconds > 0.0
                    && last_checkpoint.elapsed().as_secs_f64() >= opts.checkpoint_seconds))
        {
            st.checkpoint(out)?;
            last_checkpoint = Instant::now();
            if stop {
                interrupted = true;
                break;
            }
        }
    }
    bar.finish_and_clear();
    let wall = start.elapsed().as_secs_f64();
    let report = RunReport {
        steps: st.sim.iter,
        wall_seconds: wall,
        neighbor_builds: st.sim.neighbors.builds - builds_before,
        interactions: st.sim.interaction_count(),
        interrupted,
    };
    if interrupted {
        return Ok(report);
    }
    let json = serde_json::json!({
        "engine": format!("rheodem {}", crate::VERSION),
        "steps": report.steps,
        "dt": st.sim.dt,
        "wall_seconds": report.wall_seconds,
        "first_step_seconds": first_step_seconds,
        "particles": n,
        "interactions_at_end": report.interactions,
        "interactions_created": st.sim.counters.created,
        "interactions_ended": st.sim.counters.ended,
        "cell_flips": st.sim.counters.flips,
        "pair_steps_batched": st.sim.counters.batched,
        "neighbor_builds": report.neighbor_builds,
        "warnings": st.sim.events.report(),
        "time_step_binding": st.stepper.as_ref().map(|s| s.binding.to_string()),
        "switch_step": st.controller.as_ref().and_then(|c| c.switch_step),
        "particle_file": scene.particle_file.display().to_string(),
    });
    write_json(&out.join("run.json"), &json)?;
    if let Some(c) = &st.controller {
        let steady = steady_rheology(&st.samples, &c.spec, n, st.sim.fluid.eta).map_err(|e| {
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

/// Write pretty JSON atomically.
pub fn write_json(path: &Path, v: &serde_json::Value) -> Result<(), Error> {
    let tmp: PathBuf = path.with_extension("json.tmp");
    std::fs::write(&tmp, serde_json::to_string_pretty(v).expect("json") + "\n")
        .map_err(io_err(&tmp))?;
    std::fs::rename(&tmp, path).map_err(io_err(path))
}
