//! Running a scene: set up, step, record, and say what happened.

use std::path::Path;
use std::time::Instant;

use crate::config::scene::{Scene, TimeStep};
use crate::error::Error;
use crate::output::{
    timeseries_header, timeseries_row, trajectory_frame, trajectory_header, CsvSink,
};
use crate::sim::Simulation;
use crate::timestep::StiffnessTimeStepper;

/// What a finished run reports.
#[derive(Debug, Clone)]
pub struct RunReport {
    /// Steps run.
    pub steps: u64,
    /// Wall time [s].
    pub wall_seconds: f64,
    /// Neighbour-list builds.
    pub neighbor_builds: u64,
    /// Interactions at the end.
    pub interactions: usize,
}

/// Run `scene` for its `[run] steps`, writing `timeseries.csv` (and `trajectory.csv`) into `out`.
pub fn run_scene(scene: &Scene, out: &Path) -> Result<RunReport, Error> {
    std::fs::create_dir_all(out).map_err(|source| Error::Io {
        path: out.display().to_string(),
        source,
    })?;
    // With a time stepper, step 0 runs at YADE's default Scene.dt (the stepper runs after the
    // integrator, so its first dt applies from step 1); it falls back to safety·PWaveTimeStep.
    let dt = match scene.run.time_step {
        TimeStep::Fixed(dt) => dt,
        TimeStep::Stiffness { .. } => crate::timestep::YADE_DEFAULT_DT,
    };
    let mut sim = Simulation::from_scene(scene, dt);
    let mut stepper = match scene.run.time_step {
        TimeStep::Stiffness {
            safety,
            visc_el,
            every,
        } => Some(StiffnessTimeStepper::new(
            safety,
            visc_el,
            every,
            crate::timestep::initial_dt(scene),
        )),
        TimeStep::Fixed(_) => None,
    };
    let mut ts = CsvSink::create(&out.join("timeseries.csv"), &timeseries_header())?;
    let mut traj = if scene.run.trajectory_every > 0 {
        Some(CsvSink::create(
            &out.join("trajectory.csv"),
            &trajectory_header(),
        )?)
    } else {
        None
    };
    let start = Instant::now();
    for _ in 0..scene.run.steps {
        let (step, time, dt) = (sim.iter, sim.time, sim.dt);
        sim.step()?;
        let recording = step % scene.run.record_every == 0;
        if recording || stepper.is_some() {
            // Observers sum over interactions in (i, j) order.
            sim.compact();
        }
        if let Some(st) = stepper.as_mut() {
            st.after_step(&mut sim, step);
            // YADE advances O.time after all engines, i.e. by the dt the stepper just set.
            sim.time = time + sim.dt;
        }
        if recording {
            ts.row(&timeseries_row(&sim, step, time, dt))?;
        }
        if let Some(t) = traj.as_mut() {
            if step % scene.run.trajectory_every == 0 {
                trajectory_frame(t, &sim, step)?;
            }
        }
    }
    let report = RunReport {
        steps: sim.iter,
        wall_seconds: start.elapsed().as_secs_f64(),
        neighbor_builds: sim.neighbors.builds,
        interactions: sim.interaction_count(),
    };
    let json = serde_json::json!({
        "engine": format!("rheodem {}", crate::VERSION),
        "steps": report.steps,
        "dt": sim.dt,
        "wall_seconds": report.wall_seconds,
        "particles": sim.particles.len(),
        "interactions_at_end": report.interactions,
        "interactions_created": sim.counters.created,
        "interactions_ended": sim.counters.ended,
        "cell_flips": sim.counters.flips,
        "neighbor_builds": report.neighbor_builds,
        "warnings": sim.events.report(),
        "time_step_binding": stepper.as_ref().map(|s| s.binding.to_string()),
        "particle_file": scene.particle_file.display().to_string(),
    });
    std::fs::write(
        out.join("run.json"),
        serde_json::to_string_pretty(&json).expect("json"),
    )
    .map_err(|source| Error::Io {
        path: out.join("run.json").display().to_string(),
        source,
    })?;
    Ok(report)
}
