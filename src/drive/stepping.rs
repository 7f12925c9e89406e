//! The one loop that advances a simulation, with what acts between its steps: the updaters
//! that change the simulation (the time stepper, the protocol controller: YADE's engines after
//! the `NewtonIntegrator`) and the observers that read it (recorders, checks, progress), then
//! the checkpoints. `rheodem run` ([`super::run`]) and the engine charts
//! ([`crate::charts::engine`]) both drive their simulations through [`drive`].
//!
//! After each step, in this order: the storage is compacted when someone reads the
//! interactions in `(i, j)` order (a recorded step, or the time stepper); the time stepper sets
//! the next dt and YADE's `O.time` advances by it; the controller sets the next velocity
//! gradient; each observer reads the state; the run ends when the controller's strain is spent,
//! an observer says so, or (without a controller) the step budget is reached; else a checkpoint
//! is written when its time has come or the run is interrupted.

use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use super::checkpoint::Checkpoint;
use super::protocol::{Controller, Next};
use crate::engine::simulation::Simulation;
use crate::engine::timestep::StiffnessTimeStepper;
use crate::error::Error;

/// The step just taken: its index, the time at its start and its dt.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepInfo {
    /// Index of the step (YADE `O.iter` before it).
    pub step: u64,
    /// Time at its start \[s\].
    pub time: f64,
    /// The dt it ran with \[s\].
    pub dt: f64,
}

/// What changes the simulation between steps, in YADE's order: the time stepper, then the
/// protocol controller (both optional).
#[derive(Debug, Clone, Default)]
pub struct Updaters {
    /// `GlobalStiffnessTimeStepper`.
    pub stepper: Option<StiffnessTimeStepper>,
    /// The compress-then-shear protocol.
    pub controller: Option<Controller>,
}

/// Something that reads the simulation after each step.
pub trait Observer {
    /// Whether it reads, after step `step`, the pairs' observer-only outputs (forces by part,
    /// deflections: [`Simulation::observe_parts`]).
    fn needs_parts(&self, _step: u64) -> bool {
        false
    }
    /// Whether it reads the interactions in `(i, j)` order after step `step` (sums over pairs
    /// that must not depend on the storage's layout): the storage is then compacted first.
    fn needs_order(&self, _step: u64) -> bool {
        false
    }
    /// Read the state after a step (the updaters have run); [`Next::Done`] ends the run.
    fn observe(
        &mut self,
        sim: &mut Simulation,
        at: &StepInfo,
        updaters: &Updaters,
    ) -> Result<Next, Error>;
    /// Put what it has written so far in a checkpoint (rows, samples), to continue from there.
    fn save(&self, _into: &mut Checkpoint) {}
}

/// When checkpoints are written.
#[derive(Debug, Clone, Copy)]
pub struct Checkpointing<'a> {
    /// The run's output directory (`checkpoint.bin` goes there).
    pub dir: &'a Path,
    /// Wall-clock seconds between checkpoints (0: only on interruption).
    pub every_seconds: f64,
    /// Set to stop at the next step with a checkpoint (Ctrl-C).
    pub interrupt: Option<&'a AtomicBool>,
}

/// How the loop ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum End {
    /// The run is complete: the protocol's strain is spent, an observer said so, or (without a
    /// protocol) the step budget is reached.
    Finished,
    /// The step budget is spent before the protocol finished.
    BudgetSpent,
    /// Interrupted, with a checkpoint written.
    Interrupted,
}

/// What the loop reports.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ended {
    /// How it ended.
    pub how: End,
    /// Wall time to the end of this invocation's first step (which builds the neighbour list
    /// and creates every interaction) \[s\]; `None` without any step.
    pub first_step_seconds: Option<f64>,
}

/// Advance `sim` until the run ends (see the module's documentation): at most to step
/// `budget` (YADE's `O.iter`), with the updaters between the steps and then the observers.
/// A law error is returned as it came ([`Error::Law`]); an observer's error ends the loop.
pub fn drive(
    sim: &mut Simulation,
    updaters: &mut Updaters,
    observers: &mut [&mut dyn Observer],
    budget: u64,
    checkpoints: Option<Checkpointing<'_>>,
) -> Result<Ended, Error> {
    let start = Instant::now();
    let mut last_checkpoint = Instant::now();
    let mut first_step_seconds = None;
    loop {
        let at = StepInfo {
            step: sim.iter,
            time: sim.time,
            dt: sim.dt,
        };
        if at.step >= budget {
            let how = match updaters.controller {
                Some(_) => End::BudgetSpent,
                None => End::Finished,
            };
            return Ok(Ended {
                how,
                first_step_seconds,
            });
        }
        let timed = updaters.stepper.is_some();
        sim.observe_parts = timed || observers.iter().any(|o| o.needs_parts(at.step));
        let stepped = sim.step();
        first_step_seconds.get_or_insert_with(|| start.elapsed().as_secs_f64());
        stepped?;
        if timed || observers.iter().any(|o| o.needs_order(at.step)) {
            sim.compact();
        }
        if let Some(s) = updaters.stepper.as_mut() {
            s.after_step(sim, at.step);
            // YADE advances O.time after all engines, i.e. by the dt the stepper just set.
            sim.time = at.time + sim.dt;
        }
        let mut done = false;
        if let Some(c) = updaters.controller.as_mut() {
            done = c.after_step(sim, at.step) == Next::Done;
        }
        for o in observers.iter_mut() {
            done |= o.observe(sim, &at, updaters)? == Next::Done;
        }
        if updaters.controller.is_none() && sim.iter >= budget {
            done = true;
        }
        if done {
            return Ok(Ended {
                how: End::Finished,
                first_step_seconds,
            });
        }
        let Some(cp) = checkpoints else { continue };
        let stop = cp.interrupt.is_some_and(|f| f.load(Ordering::SeqCst));
        let due =
            cp.every_seconds > 0.0 && last_checkpoint.elapsed().as_secs_f64() >= cp.every_seconds;
        if stop || due {
            checkpoint(sim, updaters, observers, budget).write(cp.dir)?;
            last_checkpoint = Instant::now();
            if stop {
                return Ok(Ended {
                    how: End::Interrupted,
                    first_step_seconds,
                });
            }
        }
    }
}

/// The checkpoint of the run as it stands: the simulation, the updaters, what each observer
/// has written, and the step budget.
pub fn checkpoint(
    sim: &mut Simulation,
    updaters: &Updaters,
    observers: &[&mut dyn Observer],
    budget: u64,
) -> Checkpoint {
    let mut c = Checkpoint::new(sim.snapshot(), updaters.clone(), budget);
    for o in observers {
        o.save(&mut c);
    }
    c
}
