//! The Python front of rheodem: a scene loaded from its TOML file, stepped (`O.run`), its state
//! read and set from numpy arrays (what YADE's `PyRunner`s touch), Python callbacks run where a
//! `PyRunner` placed after the `NewtonIntegrator` runs, and checkpoints (`O.save` / `O.load`)
//! that resume bit for bit.
//!
//! Everything here is a thin layer over the main crate: a scene is started as `rheodem run`
//! starts it ([`rheodem::drive::run::start`]), each step goes through the same loop with its
//! updaters ([`rheodem::drive::stepping::drive`]), stresses are those of `timeseries.csv`
//! ([`rheodem::engine::stress::stresses`]) and checkpoints are `rheodem run`'s
//! ([`rheodem::drive::checkpoint::Checkpoint`]). Bad input raises a Python exception naming the
//! field; a Rust error becomes an exception, and a panic inside the engine (a bug) becomes
//! `rheodem.RheodemError` instead of crossing the boundary.

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::PathBuf;

use numpy::ndarray::{Array1, Array2, Array3};
use numpy::{
    PyArray1, PyArray2, PyArray3, PyArrayDescrMethods, PyArrayDyn, PyArrayMethods, PyUntypedArray,
    PyUntypedArrayMethods,
};
use pyo3::exceptions::{PyOSError, PyRuntimeError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use rheodem::config::scene::Scene;
use rheodem::drive::checkpoint::Checkpoint;
use rheodem::drive::protocol::Next;
use rheodem::drive::stepping::{drive, End, Observer, StepInfo, Updaters};
use rheodem::engine::geometry::{normal_part, BodyMotion};
use rheodem::engine::integrator::Integrator;
use rheodem::engine::neighbors::{interaction_reach, perpendicular_widths};
use rheodem::engine::simulation::Simulation;
use rheodem::engine::stress::stresses;
use rheodem::error::Error;
use rheodem::vec3::{Mat3, Vec3};

pyo3::create_exception!(
    _rheodem,
    RheodemError,
    PyRuntimeError,
    "A run failed inside rheodem (a law failure, a blow-up, or an internal error)."
);

/// A Rust error as the Python exception of its kind: bad input (`ValueError`), a file
/// (`OSError`), or a failed run (`RheodemError`).
fn to_py_err(e: Error) -> PyErr {
    let text = e.to_string();
    match e {
        Error::Config { .. } | Error::Csv { .. } => PyValueError::new_err(text),
        Error::Io { .. } => PyOSError::new_err(text),
        _ => RheodemError::new_err(text),
    }
}

/// Run `f`, turning a panic inside the engine into `RheodemError` instead of letting it cross
/// into Python.
fn guarded<T>(what: &str, f: impl FnOnce() -> PyResult<T>) -> PyResult<T> {
    match catch_unwind(AssertUnwindSafe(f)) {
        Ok(r) => r,
        Err(payload) => {
            let msg = payload
                .downcast_ref::<String>()
                .cloned()
                .or_else(|| payload.downcast_ref::<&str>().map(|s| s.to_string()))
                .unwrap_or_else(|| "unknown panic".into());
            Err(RheodemError::new_err(format!(
                "{what}: internal error in rheodem (please report): {msg}"
            )))
        }
    }
}

/// A shape as Python writes a tuple: `(3,)`, `(2, 3)`.
fn fmt_shape(shape: &[usize]) -> String {
    match shape {
        [n] => format!("({n},)"),
        _ => {
            let parts: Vec<String> = shape.iter().map(|n| n.to_string()).collect();
            format!("({})", parts.join(", "))
        }
    }
}

/// The values of `obj`, a float64 numpy array of shape `shape`, in row-major order; a
/// `TypeError` (not an array, another dtype) or `ValueError` (another shape, a non-finite
/// value) naming `field` otherwise.
fn read_f64s(obj: &Bound<'_, PyAny>, field: &str, shape: &[usize]) -> PyResult<Vec<f64>> {
    let py = obj.py();
    let Ok(untyped) = obj.cast::<PyUntypedArray>() else {
        let ty = obj.get_type().name()?;
        return Err(PyTypeError::new_err(format!(
            "{field}: expected a numpy.ndarray of float64 with shape {}, got {ty}",
            fmt_shape(shape)
        )));
    };
    let dtype = untyped.dtype();
    if !dtype.is_equiv_to(&numpy::dtype::<f64>(py)) {
        return Err(PyTypeError::new_err(format!(
            "{field}: expected dtype float64, got {}",
            dtype.str()?
        )));
    }
    if untyped.shape() != shape {
        return Err(PyValueError::new_err(format!(
            "{field}: expected shape {}, got {}",
            fmt_shape(shape),
            fmt_shape(untyped.shape())
        )));
    }
    let array = obj.cast::<PyArrayDyn<f64>>()?;
    let values: Vec<f64> = array.try_readonly()?.as_array().iter().copied().collect();
    if let Some(k) = values.iter().position(|x| !x.is_finite()) {
        let cols = shape.last().copied().unwrap_or(1).max(1);
        return Err(PyValueError::new_err(format!(
            "{field}: non-finite value {} at [{}, {}]",
            values[k],
            k / cols,
            k % cols
        )));
    }
    Ok(values)
}

/// `obj` as one `(N, 3)` array of vectors.
fn read_vec3s(obj: &Bound<'_, PyAny>, field: &str, n: usize) -> PyResult<Vec<Vec3>> {
    let v = read_f64s(obj, field, &[n, 3])?;
    Ok(v.chunks_exact(3)
        .map(|c| Vec3::new(c[0], c[1], c[2]))
        .collect())
}

/// `obj` as a 3×3 matrix (row i, column j as in YADE's `Matrix3`).
fn read_mat3(obj: &Bound<'_, PyAny>, field: &str) -> PyResult<Mat3> {
    let v = read_f64s(obj, field, &[3, 3])?;
    Ok(Mat3::from_fn(|i, j| v[3 * i + j]))
}

fn vec3s<'py>(py: Python<'py>, v: &[Vec3]) -> Bound<'py, PyArray2<f64>> {
    PyArray2::from_owned_array(py, Array2::from_shape_fn((v.len(), 3), |(k, c)| v[k][c]))
}

fn mat3<'py>(py: Python<'py>, m: &Mat3) -> Bound<'py, PyArray2<f64>> {
    PyArray2::from_owned_array(py, Array2::from_shape_fn((3, 3), |(i, j)| m[(i, j)]))
}

fn scalars<'py>(py: Python<'py>, v: Vec<f64>) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_owned_array(py, Array1::from_vec(v))
}

/// The four per-body parts of `getStressForEachBody`, each an `(N, 3, 3)` array.
type BodyStresses<'py> = (
    Bound<'py, PyArray3<f64>>,
    Bound<'py, PyArray3<f64>>,
    Bound<'py, PyArray3<f64>>,
    Bound<'py, PyArray3<f64>>,
);

/// The five parts of `getTotalStresses`, each a `(3, 3)` array.
type Stresses<'py> = (
    Bound<'py, PyArray2<f64>>,
    Bound<'py, PyArray2<f64>>,
    Bound<'py, PyArray2<f64>>,
    Bound<'py, PyArray2<f64>>,
    Bound<'py, PyArray2<f64>>,
);

/// Asks the loop for every pair's observer-only outputs (forces by part, deflection) on every
/// step, so that whatever Python reads after a step is of that step; the dynamics is the same
/// bit for bit with or without them ([`Simulation::observe_parts`]).
struct EveryPart;

impl Observer for EveryPart {
    fn needs_parts(&self, _step: u64) -> bool {
        true
    }
    fn observe(&mut self, _: &mut Simulation, _: &StepInfo, _: &Updaters) -> Result<Next, Error> {
        Ok(Next::Continue)
    }
}

/// A Python callback and when it runs, as YADE's `PeriodicEngine` decides for a `PyRunner`.
struct Callback {
    id: u64,
    function: Py<PyAny>,
    iter_period: u64,
    virt_period: f64,
    init_run: bool,
    /// `nDone`: times it ran (its first activation counts, run or not).
    n_done: u64,
    /// `iterLast`, `virtLast`: the iteration and time of its last activation.
    iter_last: u64,
    virt_last: f64,
}

impl Callback {
    /// `PeriodicEngine::isActivated` with YADE's `O.iter` and `O.time` of the step (`iterNow`,
    /// `virtNow`): due when a period has passed since the last activation (the last one is 0
    /// before any, so a callback added late runs at its first step, as a new `PyRunner`
    /// does); otherwise its first call only starts the counting, and runs it with `init_run`.
    /// An iteration below the last one (an earlier state loaded) starts the counting again.
    fn activated(&mut self, iter_now: u64, virt_now: f64) -> bool {
        if iter_now < self.iter_last {
            self.n_done = 0;
        }
        let by_iter =
            self.iter_period > 0 && iter_now.saturating_sub(self.iter_last) >= self.iter_period;
        let by_time = self.virt_period > 0.0 && virt_now - self.virt_last >= self.virt_period;
        if by_iter || by_time || self.n_done == 0 {
            let first = self.n_done == 0 && !(by_iter || by_time);
            self.iter_last = iter_now;
            self.virt_last = virt_now;
            self.n_done += 1;
            return !first || self.init_run;
        }
        false
    }
}

/// A rheodem simulation: a scene with its time stepper and protocol, stepped from Python.
///
/// `Simulation(path)` loads a scene file (`docs/scene-format.md`) at step 0, as `rheodem run`
/// starts it; `Simulation.load(dir)` continues from a checkpoint. The YADE names: `run` is
/// `O.run(n, True)`, `iter`, `time`, `dt` are `O.iter`, `O.time`, `O.dt`, `positions`,
/// `velocities`, `spins` are the bodies' `state.pos`, `state.vel`, `state.angVel`, `h` and
/// `vel_grad` are `O.cell.hSize` and `O.cell.velGrad`, `add_callback` is a `PyRunner`.
#[pyclass(name = "Simulation", module = "rheodem", unsendable)]
struct PySimulation {
    sim: Simulation,
    updaters: Updaters,
    callbacks: Vec<Callback>,
    next_id: u64,
    /// The step whose callbacks are running (their `O.iter` and `O.time`).
    during: Option<StepInfo>,
    /// The positions the last step's pair forces were computed at (its start, for the explicit
    /// and implicit integrators): where YADE's `ScGeom::contactPoint` of that step lies.
    forces_at: Option<Vec<Vec3>>,
}

impl PySimulation {
    fn from_parts(sim: Simulation, updaters: Updaters) -> Self {
        Self {
            sim,
            updaters,
            callbacks: Vec::new(),
            next_id: 0,
            during: None,
            forces_at: None,
        }
    }

    /// One step through the run loop with the updaters (time stepper, protocol); returns the
    /// step taken and whether the protocol has finished.
    fn step_once(&mut self) -> PyResult<(StepInfo, bool)> {
        let at = StepInfo {
            step: self.sim.iter,
            time: self.sim.time,
            dt: self.sim.dt,
        };
        self.forces_at = Some(self.sim.particles.pos.clone());
        let (sim, updaters) = (&mut self.sim, &mut self.updaters);
        let ended = guarded("step", || {
            let mut parts = EveryPart;
            let mut observers: [&mut dyn Observer; 1] = [&mut parts];
            drive(sim, updaters, &mut observers, at.step + 1, None).map_err(to_py_err)
        })?;
        let protocol_done = self.updaters.controller.is_some() && ended.how == End::Finished;
        Ok((at, protocol_done))
    }

    /// The callbacks due after step `at` (YADE's `PyRunner`s after the `NewtonIntegrator`), run
    /// in the order they were added, with `iter` and `time` reading YADE's `O.iter` and
    /// `O.time` of that step while they run.
    fn run_callbacks(slf: &Bound<'_, Self>, at: StepInfo) -> PyResult<()> {
        let ids: Vec<u64> = slf.borrow().callbacks.iter().map(|c| c.id).collect();
        for id in ids {
            let function = {
                let mut me = slf.borrow_mut();
                let Some(c) = me.callbacks.iter_mut().find(|c| c.id == id) else {
                    continue; // removed by an earlier callback
                };
                if !c.activated(at.step, at.time) {
                    continue;
                }
                let f = c.function.clone_ref(slf.py());
                me.during = Some(at);
                f
            };
            let result = function.call0(slf.py());
            slf.borrow_mut().during = None;
            result?;
        }
        Ok(())
    }
}

#[pymethods]
impl PySimulation {
    /// Load a scene file (TOML, `docs/scene-format.md`) at step 0, started as `rheodem run`
    /// starts it: its time step or time stepper (`GlobalStiffnessTimeStepper`), its gravity,
    /// blocked bodies and protocol.
    #[new]
    fn new(path: PathBuf) -> PyResult<Self> {
        guarded("Simulation", || {
            let scene = Scene::from_file(&path).map_err(to_py_err)?;
            let (sim, updaters) = rheodem::drive::run::start(&scene);
            Ok(Self::from_parts(sim, updaters))
        })
    }

    /// Continue from the checkpoint `dir/checkpoint.bin` written by `save` (or by `rheodem run`):
    /// YADE's `O.load`. The state, time stepper and protocol are restored bit for bit; Python
    /// callbacks are not saved, add them again.
    #[staticmethod]
    fn load(dir: PathBuf) -> PyResult<Self> {
        guarded("load", || {
            let c = Checkpoint::read(&dir).map_err(to_py_err)?;
            let updaters = c.updaters();
            Ok(Self::from_parts(Simulation::from_snapshot(c.sim), updaters))
        })
    }

    /// Write a checkpoint to `dir/checkpoint.bin` (the directory is made if needed): YADE's
    /// `O.save`. `Simulation.load(dir)` continues from it bit for bit.
    fn save(&mut self, dir: PathBuf) -> PyResult<()> {
        if self.during.is_some() {
            return Err(RheodemError::new_err(
                "save: not from inside a callback (the step is not finished); save after run()",
            ));
        }
        guarded("save", || {
            std::fs::create_dir_all(&dir).map_err(|source| {
                to_py_err(Error::Io {
                    path: dir.display().to_string(),
                    source,
                })
            })?;
            let steps = self.sim.iter;
            Checkpoint::new(self.sim.snapshot(), self.updaters.clone(), steps)
                .write(&dir)
                .map_err(to_py_err)
        })
    }

    /// Run `n` steps (YADE's `O.run(n, True)`), with the time stepper and protocol between the
    /// steps and the due callbacks after each; returns the steps run. It stops early when the
    /// scene's protocol has finished, and raises what a callback raised (the step it ran after is
    /// complete). Ctrl-C raises `KeyboardInterrupt` between two steps.
    fn run(slf: &Bound<'_, Self>, n: u64) -> PyResult<u64> {
        if slf.borrow().during.is_some() {
            return Err(RheodemError::new_err(
                "run: not from inside a callback (YADE's O.run from a PyRunner is not supported either)",
            ));
        }
        for k in 0..n {
            let (at, protocol_done) = slf.borrow_mut().step_once()?;
            Self::run_callbacks(slf, at)?;
            slf.py().check_signals()?;
            if protocol_done {
                return Ok(k + 1);
            }
        }
        Ok(n)
    }

    /// Run one step (YADE's `O.step()`), callbacks included.
    fn step(slf: &Bound<'_, Self>) -> PyResult<()> {
        Self::run(slf, 1).map(|_| ())
    }

    /// Call `function()` after the steps YADE's `PyRunner(iterPeriod=iter_period,
    /// virtPeriod=virt_period, initRun=init_run)` placed after the `NewtonIntegrator` would run
    /// it (at least one period must be given). Returns an id for `remove_callback`.
    #[pyo3(signature = (function, iter_period = 0, virt_period = 0.0, init_run = false))]
    fn add_callback(
        &mut self,
        function: Bound<'_, PyAny>,
        iter_period: i64,
        virt_period: f64,
        init_run: bool,
    ) -> PyResult<u64> {
        if !function.is_callable() {
            return Err(PyTypeError::new_err(format!(
                "function: expected a callable, got {}",
                function.get_type().name()?
            )));
        }
        if iter_period < 0 {
            return Err(PyValueError::new_err(format!(
                "iter_period: must be >= 0, got {iter_period}"
            )));
        }
        if !(virt_period.is_finite() && virt_period >= 0.0) {
            return Err(PyValueError::new_err(format!(
                "virt_period: must be finite and >= 0, got {virt_period}"
            )));
        }
        if iter_period == 0 && virt_period == 0.0 {
            return Err(PyValueError::new_err(
                "iter_period, virt_period: give at least one period (> 0)",
            ));
        }
        let id = self.next_id;
        self.next_id += 1;
        self.callbacks.push(Callback {
            id,
            function: function.unbind(),
            iter_period: iter_period as u64,
            virt_period,
            init_run,
            n_done: 0,
            iter_last: 0,
            virt_last: 0.0,
        });
        Ok(id)
    }

    /// Remove the callback `id` (from `add_callback`); returns whether there was one.
    fn remove_callback(&mut self, id: u64) -> bool {
        let before = self.callbacks.len();
        self.callbacks.retain(|c| c.id != id);
        self.callbacks.len() != before
    }

    /// YADE's `O.iter`: steps done; inside a callback, the index of the step it runs after
    /// (what `O.iter` reads in a `PyRunner`).
    #[getter]
    fn iter(&self) -> u64 {
        self.during.map_or(self.sim.iter, |at| at.step)
    }

    /// YADE's `O.time` \[s\]: the sum of the steps' dt; inside a callback, the time at the start
    /// of the step it runs after (what `O.time` reads in a `PyRunner`).
    #[getter]
    fn time(&self) -> f64 {
        self.during.map_or(self.sim.time, |at| at.time)
    }

    /// YADE's `O.dt` \[s\]: the time step of the next step (a time stepper may change it).
    #[getter]
    fn get_dt(&self) -> f64 {
        self.sim.dt
    }

    /// Set `O.dt`. Inside a callback, as in a `PyRunner`, the step's own time advance uses the
    /// new value (YADE adds `O.dt` to `O.time` after the last engine).
    #[setter]
    fn set_dt(&mut self, dt: f64) -> PyResult<()> {
        if !(dt.is_finite() && dt > 0.0) {
            return Err(PyValueError::new_err(format!(
                "dt: must be finite and > 0, got {dt}"
            )));
        }
        self.sim.dt = dt;
        if let Some(at) = self.during {
            self.sim.time = at.time + dt;
        }
        Ok(())
    }

    /// Number of bodies.
    fn __len__(&self) -> usize {
        self.sim.particles.len()
    }

    /// Positions, `(N, 3)` (`state.pos`, unwrapped) \[m\].
    #[getter]
    fn get_positions<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        vec3s(py, &self.sim.particles.pos)
    }

    #[setter]
    fn set_positions(&mut self, value: Bound<'_, PyAny>) -> PyResult<()> {
        self.sim.particles.pos = read_vec3s(&value, "positions", self.sim.particles.len())?;
        Ok(())
    }

    /// Velocities, `(N, 3)` (`state.vel`) \[m/s\].
    #[getter]
    fn get_velocities<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        vec3s(py, &self.sim.particles.vel)
    }

    #[setter]
    fn set_velocities(&mut self, value: Bound<'_, PyAny>) -> PyResult<()> {
        self.sim.particles.vel = read_vec3s(&value, "velocities", self.sim.particles.len())?;
        Ok(())
    }

    /// Angular velocities, `(N, 3)` (`state.angVel`) \[rad/s\].
    #[getter]
    fn get_spins<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        vec3s(py, &self.sim.particles.ang_vel)
    }

    #[setter]
    fn set_spins(&mut self, value: Bound<'_, PyAny>) -> PyResult<()> {
        self.sim.particles.ang_vel = read_vec3s(&value, "spins", self.sim.particles.len())?;
        Ok(())
    }

    /// Forces of the last step, `(N, 3)` (`O.forces.f(id)`) \[N\].
    #[getter]
    fn forces<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        vec3s(py, &self.sim.particles.force)
    }

    /// Torques of the last step, `(N, 3)` (`O.forces.t(id)`) [N·m].
    #[getter]
    fn torques<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        vec3s(py, &self.sim.particles.torque)
    }

    /// Radii, `(N,)` (`shape.radius`) \[m\].
    #[getter]
    fn radii<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        scalars(py, self.sim.particles.radius.clone())
    }

    /// Masses, `(N,)` (`state.mass`) \[kg\].
    #[getter]
    fn masses<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        scalars(py, self.sim.particles.mass.clone())
    }

    /// Each body's material id, `(N,)` int64 (`b.material.id`): the particle file's `material`
    /// column where the bodies have several materials (`[[materials]]`), 0 for every body of a
    /// one-material scene (the id of the one material `yade_scripts/run.py` appends).
    #[getter]
    fn material_ids<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<i64>> {
        let n = self.sim.particles.len();
        let ids: Vec<i64> = match self.sim.body_materials() {
            Some(m) => (0..n).map(|b| m.id_of(b)).collect(),
            None => vec![0; n],
        };
        PyArray1::from_vec(py, ids)
    }

    /// The cell vectors as columns, `(3, 3)` (`O.cell.hSize`) \[m\].
    #[getter]
    fn get_h<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        mat3(py, &self.sim.cell.h)
    }

    /// Set `O.cell.hSize`: as YADE's setter, the previous cell becomes this one too and `trsf`
    /// is kept (`Cell::setHSize`, then `integrateAndUpdate(0)`); it must have a positive volume
    /// and, as a scene's `cell.h`, be wider than twice the interaction range.
    #[setter]
    fn set_h(&mut self, value: Bound<'_, PyAny>) -> PyResult<()> {
        let h = read_mat3(&value, "h")?;
        let det = h.determinant();
        if det.is_nan() || det <= 0.0 {
            return Err(PyValueError::new_err(format!(
                "h: the cell vectors (columns) must span a positive volume, got det(h) = {det}"
            )));
        }
        let p = &self.sim.particles;
        let reach = interaction_reach(
            p.max_radius(),
            self.sim.detection_factor,
            self.sim.law.max_dist,
        );
        let width = perpendicular_widths(&h)
            .into_iter()
            .fold(f64::INFINITY, f64::min);
        if width < 2. * reach {
            return Err(PyValueError::new_err(format!(
                "h: smallest width {width} must exceed twice the interaction range 2*{reach} \
                 (one image per pair), as a scene's cell.h must"
            )));
        }
        self.sim.cell.h = h;
        self.sim.cell.integrate_and_update(0.0);
        Ok(())
    }

    /// The velocity gradient in effect, `(3, 3)` (`O.cell.velGrad`) \[1/s\].
    #[getter]
    fn get_vel_grad<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        mat3(py, &self.sim.cell.vel_grad)
    }

    /// Set `O.cell.velGrad`: as in YADE the new gradient waits (`nextVelGrad`) and the
    /// `NewtonIntegrator` of the next step applies it, after that step's forces; until then the
    /// getter reads the one in effect.
    #[setter]
    fn set_vel_grad(&mut self, value: Bound<'_, PyAny>) -> PyResult<()> {
        self.sim.cell.next_vel_grad = Some(read_mat3(&value, "vel_grad")?);
        Ok(())
    }

    /// The cell's total transformation, `(3, 3)` (`O.cell.trsf`).
    #[getter]
    fn trsf<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        mat3(py, &self.sim.cell.trsf)
    }

    /// The cell's volume (`O.cell.volume`) \[m³\].
    #[getter]
    fn volume(&self) -> f64 {
        self.sim.cell.volume()
    }

    /// The live interactions sorted by `(id1, id2)`, as a dict of numpy arrays with one row per
    /// interaction (YADE's `I.id1`, `I.id2`, `I.cellDist` and `I.phys` of `LubricationPhys`):
    /// `ids` (M, 2) int64, `cell_dist` (M, 3) int64, `u`, `ue`, `kn`, `ks`, `cn`, `cs` (M,),
    /// `normal_force`, `normal_contact_force`, `normal_lubrication_force`, `shear_force`,
    /// `shear_contact_force`, `shear_lubrication_force` (M, 3), on the first body, and
    /// `contact`, `slip` (M,) bool.
    fn interactions<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        self.sim.compact();
        let mut pairs: Vec<_> = self.sim.live_pairs().collect();
        // (With sum_order = "yade" they come in YADE's container order.)
        pairs.sort_unstable_by_key(|(it, _)| it.key());
        let m = pairs.len();
        let d = PyDict::new(py);
        let ids = Array2::from_shape_fn((m, 2), |(k, c)| {
            let it = pairs[k].0;
            i64::from(if c == 0 { it.i } else { it.j })
        });
        d.set_item("ids", PyArray2::from_owned_array(py, ids))?;
        let cell = Array2::from_shape_fn((m, 3), |(k, c)| i64::from(pairs[k].0.cell_dist[c]));
        d.set_item("cell_dist", PyArray2::from_owned_array(py, cell))?;
        let column = |f: &dyn Fn(usize) -> f64| scalars(py, (0..m).map(f).collect());
        d.set_item("u", column(&|k| pairs[k].0.state.u))?;
        d.set_item("ue", column(&|k| pairs[k].1.ue))?;
        d.set_item("kn", column(&|k| pairs[k].0.params.kn))?;
        d.set_item("ks", column(&|k| pairs[k].0.params.ks))?;
        d.set_item("cn", column(&|k| pairs[k].1.cn))?;
        d.set_item("cs", column(&|k| pairs[k].1.cs))?;
        let vectors = |f: &dyn Fn(usize) -> Vec3| {
            let v: Vec<Vec3> = (0..m).map(f).collect();
            vec3s(py, &v)
        };
        d.set_item("normal_force", vectors(&|k| pairs[k].1.normal_force))?;
        let part = |k: usize| pairs[k].1.normal_contact_force;
        d.set_item("normal_contact_force", vectors(&part))?;
        let part = |k: usize| pairs[k].1.normal_lubrication_force;
        d.set_item("normal_lubrication_force", vectors(&part))?;
        d.set_item("shear_force", vectors(&|k| pairs[k].0.state.shear_force))?;
        let part = |k: usize| pairs[k].1.shear_contact_force;
        d.set_item("shear_contact_force", vectors(&part))?;
        let part = |k: usize| pairs[k].1.shear_lubrication_force;
        d.set_item("shear_lubrication_force", vectors(&part))?;
        let flags =
            |f: &dyn Fn(usize) -> bool| PyArray1::from_owned_array(py, Array1::from_shape_fn(m, f));
        d.set_item("contact", flags(&|k| pairs[k].0.state.contact))?;
        d.set_item("slip", flags(&|k| pairs[k].0.state.slip))?;
        Ok(d)
    }

    /// The interaction between bodies `id1` and `id2` in either order (YADE's
    /// `O.interactions[id1, id2]` when `O.interactions.has(id1, id2)` and it `isReal`), as a
    /// dict of its fields (those of `interactions`, one value each), or `None`.
    fn interaction<'py>(
        &mut self,
        py: Python<'py>,
        id1: i64,
        id2: i64,
    ) -> PyResult<Option<Bound<'py, PyDict>>> {
        let (lo, hi) = (id1.min(id2), id1.max(id2));
        self.sim.compact();
        let Some((it, obs)) = self
            .sim
            .live_pairs()
            .find(|(it, _)| i64::from(it.i) == lo && i64::from(it.j) == hi)
        else {
            return Ok(None);
        };
        let d = PyDict::new(py);
        d.set_item("ids", (it.i, it.j))?;
        d.set_item(
            "cell_dist",
            (it.cell_dist[0], it.cell_dist[1], it.cell_dist[2]),
        )?;
        d.set_item("u", it.state.u)?;
        d.set_item("ue", obs.ue)?;
        d.set_item("kn", it.params.kn)?;
        d.set_item("ks", it.params.ks)?;
        d.set_item("cn", obs.cn)?;
        d.set_item("cs", obs.cs)?;
        let v = |x: &Vec3| PyArray1::from_owned_array(py, Array1::from_vec(vec![x[0], x[1], x[2]]));
        d.set_item("normal_force", v(&obs.normal_force))?;
        d.set_item("normal_contact_force", v(&obs.normal_contact_force))?;
        d.set_item("normal_lubrication_force", v(&obs.normal_lubrication_force))?;
        d.set_item("shear_force", v(&it.state.shear_force))?;
        d.set_item("shear_contact_force", v(&obs.shear_contact_force))?;
        d.set_item("shear_lubrication_force", v(&obs.shear_lubrication_force))?;
        d.set_item("contact", it.state.contact)?;
        d.set_item("slip", it.state.slip)?;
        Ok(Some(d))
    }

    /// Number of live interactions.
    #[getter]
    fn interaction_count(&self) -> usize {
        self.sim.interaction_count()
    }

    /// YADE's `Law2_ScGeom_ImplicitLubricationPhys.getTotalStresses()`: the tuple (normal
    /// contact, shear contact, normal lubrication, shear lubrication, potential) of `(3, 3)`
    /// stresses \[Pa\], summed over the interactions in the order `timeseries.csv`'s `nc_*`,
    /// `sc_*`, `nl_*`, `sl_*` columns are (by `(id1, id2)`, or in YADE's container order with
    /// `[run] sum_order = "yade"`). The last, the stress of
    /// `normalPotentialForce`, is zero: this law has no potential force, and YADE returns zeros
    /// there too.
    fn total_stresses<'py>(&mut self, py: Python<'py>) -> Stresses<'py> {
        self.sim.compact();
        let s = stresses(&self.sim.cell, &self.sim.particles, self.sim.live_pairs());
        (
            mat3(py, &s.normal_contact),
            mat3(py, &s.shear_contact),
            mat3(py, &s.normal_lubrication),
            mat3(py, &s.shear_lubrication),
            mat3(py, &Mat3::zeros()),
        )
    }

    /// YADE's `Law2_ScGeom_ImplicitLubricationPhys.getStressForEachBody()`: per body, the
    /// normal contact, shear contact, normal lubrication and shear lubrication stresses, each
    /// an `(N, 3, 3)` array \[Pa\]. Each interaction adds F ⊗ (c − x₁)·3/(4πr₁³) to its first
    /// body and −F ⊗ (c − x₂′)·3/(4πr₂³) to its second (x₂′ its image), with F the force part on
    /// the first body, x the positions now, and c the contact point of the step that made F
    /// (`ScGeom::contactPoint`, at the positions that step computed its forces at); summed in
    /// `(id1, id2)` order, or in YADE's container order with `[run] sum_order = "yade"`. The volume-weighted sum over bodies divided by the cell's volume is
    /// `total_stresses()` (to rounding).
    fn stress_for_each_body<'py>(&mut self, py: Python<'py>) -> PyResult<BodyStresses<'py>> {
        self.sim.compact();
        let p = &self.sim.particles;
        let n = p.len();
        // The coupled integrator runs the law at the end of its step, on the positions now.
        let at =
            match (self.sim.integrator, &self.forces_at) {
                (Integrator::Coupled, _) => &p.pos,
                (_, Some(at)) => at,
                (_, None) if self.sim.interaction_count() == 0 => &p.pos,
                (_, None) => return Err(RheodemError::new_err(
                    "stress_for_each_body: the positions of the last step's forces are not in a \
                     checkpoint; run a step after load first",
                )),
            };
        let mut parts = vec![[Mat3::zeros(); 4]; n];
        let zero = Vec3::zeros();
        for (it, obs) in self.sim.live_pairs() {
            let (i, j) = (it.i as usize, it.j as usize);
            let shift = self.sim.cell.shift_pos(&it.cell_dist);
            let motion = BodyMotion {
                pos1: at[i],
                pos2: at[j] + shift,
                vel1: zero,
                vel2: zero,
                ang_vel1: zero,
                ang_vel2: zero,
            };
            let contact_point = normal_part(&motion, p.radius[i], p.radius[j]).contact_point;
            let weight = |r: f64| 3.0 / (4.0 * std::f64::consts::PI * r.powf(3.0));
            let l1 = (contact_point - p.pos[i]) * weight(p.radius[i]);
            let l2 = (contact_point - (p.pos[j] + shift)) * weight(p.radius[j]);
            let forces = [
                obs.normal_contact_force,
                obs.shear_contact_force,
                obs.normal_lubrication_force,
                obs.shear_lubrication_force,
            ];
            for (k, f) in forces.iter().enumerate() {
                parts[i][k] += f * l1.transpose();
                parts[j][k] -= f * l2.transpose();
            }
        }
        let part = |k: usize| {
            let a = Array3::from_shape_fn((n, 3, 3), |(b, r, c)| parts[b][k][(r, c)]);
            PyArray3::from_owned_array(py, a)
        };
        Ok((part(0), part(1), part(2), part(3)))
    }

    /// YADE's `utils.getTotalDynamicStress()`: the kinetic stress Σ m v′v′ᵀ / V of the
    /// velocities' fluctuations v′ = v − L x, `(3, 3)` \[Pa\] (`timeseries.csv`'s `kin_*`).
    fn kinetic_stress<'py>(&mut self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        self.sim.compact();
        let s = stresses(&self.sim.cell, &self.sim.particles, self.sim.live_pairs());
        mat3(py, &s.kinetic)
    }

    fn __repr__(&self) -> String {
        format!(
            "<rheodem.Simulation: {} bodies, {} interactions, iter {}, time {:e}, dt {:e}>",
            self.sim.particles.len(),
            self.sim.interaction_count(),
            self.iter(),
            self.time(),
            self.sim.dt
        )
    }
}

/// The compiled part of the `rheodem` package (`import rheodem` re-exports it).
#[pymodule]
fn _rheodem(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PySimulation>()?;
    m.add("RheodemError", m.py().get_type::<RheodemError>())?;
    m.add("__version__", rheodem::VERSION)?;
    Ok(())
}
