//! One step of the coupled implicit integrator ([`crate::engine::coupled`]): the cell and the
//! neighbours as in every step, then Newton's iteration on the bodies' end-of-step velocities,
//! each iterate's forces from the law run on trial positions from the pairs' saved states; the
//! last iterate's pair states are kept. A step that fails its accuracy or convergence test is
//! redone from its start (what the attempt changed, saved before it: `StepStart`) with half the
//! dt.

use crate::engine::cell::PeriodicCell;
use crate::engine::coupled::system::{PairJacobian, System, WeakPairs};
use crate::engine::coupled::{next_dt, pair_jacobian, Kink};
use crate::engine::integrator::Newton;
use crate::engine::interactions::Interaction;
use crate::engine::neighbors::NeighborList;
use crate::error::Error;
use crate::law::{LawEvents, PairObservables, SharedParams};
use crate::vec3::Vec3;

use super::detection::Pending;
use super::gather::{add_pair_force, for_each_pair_of_body};
use super::{EngineCounters, Simulation};

/// Pairs farther apart than this many mean radii (their lubrication resistance ∝ 1/u is at
/// most a hundredth of a near contact's) enter Newton's linear systems on the block diagonal
/// only ([`WeakPairs`]): the conjugate gradient then works on the contact network and
/// the near pairs, a third or less of the interactions at the paper's max_dist = 2.
const WEAK_GAP: f64 = 0.1;

/// The neighbour list's skin may grow to this many times its own where the cell is wide
/// enough ([`NeighborList::build`]): a coupled step moves the spheres a hundred times farther
/// than a leapfrog step, and with the leapfrog's skin the list was rebuilt every other step.
const SKIN_GROWTH: f64 = 4.0;

/// Linear solves per Newton iteration at most: the first, and again while the film pairs the
/// solution carries into asperity contact change (`coupled::film_kink`).
const KINK_PASSES: usize = 3;

/// Why an attempt at a step was not accepted.
enum Refusal {
    /// Newton's iteration did not converge.
    Newton {
        /// Its last correction, in asperity heights.
        correction: f64,
        /// The largest net force on a sphere at the last iterate, in mean pair loads
        /// ([`newton_residual`]).
        residual: f64,
    },
    /// A gap changed more than twice `gap_change`: its measure, and what the (otherwise
    /// complete) attempt did.
    GapChange(f64, Accepted),
    /// A pair's normal turned by more than a right angle within the step: the two spheres
    /// passed through each other (the gap, measured on the other side, may look unchanged).
    Tunnel,
    /// The law found no solution for a pair over this dt (its own sub-stepping and backward
    /// Euler included; measured at φ = 0.60, γ̇* = 1e-9, dt = 400 t_contact): a shorter step
    /// may have one. At `dt_min` the law's own error ends the run.
    Law(Error),
}

/// The state at the start of a step that a refused attempt goes back to: what the attempt
/// changes and the next one reads. Not the pairs' observer outputs nor their forces, which
/// every evaluation of the law writes before anything reads them; the neighbour list is
/// rebuilt (its candidates hold images of the cell it was built in, which an attempt may have
/// flipped).
struct StepStart {
    cell: PeriodicCell,
    pos: Vec<Vec3>,
    vel: Vec<Vec3>,
    ang_vel: Vec<Vec3>,
    newton: Newton,
    events: LawEvents,
    counters: EngineCounters,
    /// The sorted storage, its dead slots, and the fresh interactions.
    interactions: Vec<Interaction>,
    dead: usize,
    fresh: Vec<Interaction>,
    pending: Pending,
}

/// What an accepted attempt measured.
struct Accepted {
    newton: u32,
    cg: u64,
    gap_change: f64,
    /// Per body, how far the step moved its velocity and spin from the free motion without
    /// gravity ([`crate::engine::coupled::Predictor`]).
    change: Vec<(Vec3, Vec3)>,
}

impl Simulation {
    /// One accepted step of the coupled integrator, and the dt of the next.
    pub(super) fn coupled_step(&mut self) -> Result<(), Error> {
        self.neighbors.max_skin = SKIN_GROWTH * self.neighbors.skin;
        let start = self.step_start();
        // The gap change of the last refused attempt (at twice this dt).
        let mut refused_change: Option<f64> = None;
        loop {
            let dt = self.dt;
            let attempt = self.coupled_attempt(dt, &start)?;
            // A gap change that halving dt did not reduce by a quarter is not a resolution
            // error of the step but a jump of the law's own (a contact switching, a film
            // draining within the step): the step is then accepted, and counted.
            let attempt = match attempt {
                Err(Refusal::GapChange(rho, done))
                    if refused_change.is_some_and(|before| rho > 0.75 * before) =>
                {
                    self.coupled_stats.unresolved_gap_changes += 1;
                    Ok(done)
                }
                other => other,
            };
            match attempt {
                Ok(done) => {
                    self.coupled_stats
                        .accept(dt, done.newton, done.cg, done.gap_change);
                    self.coupled_predictor
                        .record(done.change, dt, &self.particles.radius);
                    self.drop_ended();
                    self.time += dt;
                    self.iter += 1;
                    let l = self.cell.vel_grad;
                    let l_max = (l - crate::vec3::Mat3::identity() * (l.trace() / 3.)).amax();
                    let rho = done.gap_change.min(self.coupled.gap_change);
                    self.dt = next_dt(&self.coupled, dt, rho, l_max);
                    return Ok(());
                }
                Err(refusal) => {
                    if let Refusal::GapChange(rho, _) = refusal {
                        refused_change = Some(rho);
                    }
                    let retry = dt * 0.5;
                    if retry < self.coupled.dt_min {
                        return Err(match refusal {
                            Refusal::Law(e) => e,
                            other => self.coupled_failure(dt, &other),
                        });
                    }
                    self.restore(&start);
                    self.coupled_stats.rejected += 1;
                    self.dt = retry;
                }
            }
        }
    }

    /// The state a refused attempt goes back to.
    fn step_start(&self) -> StepStart {
        let p = &self.particles;
        StepStart {
            cell: self.cell.clone(),
            pos: p.pos.clone(),
            vel: p.vel.clone(),
            ang_vel: p.ang_vel.clone(),
            newton: self.newton.clone(),
            events: self.events,
            counters: self.counters,
            interactions: self.store.interactions.clone(),
            dead: self.store.dead,
            fresh: self.store.fresh.clone(),
            pending: self.pending.clone(),
        }
    }

    /// Go back to the start of the step.
    fn restore(&mut self, s: &StepStart) {
        self.cell.clone_from(&s.cell);
        self.particles.pos.clone_from(&s.pos);
        self.particles.vel.clone_from(&s.vel);
        self.particles.ang_vel.clone_from(&s.ang_vel);
        self.newton.clone_from(&s.newton);
        (self.events, self.counters) = (s.events, s.counters);
        let store = &mut self.store;
        store.interactions.clone_from(&s.interactions);
        store.fresh.clone_from(&s.fresh);
        store.dead = s.dead;
        store
            .observed
            .resize(s.interactions.len(), PairObservables::default());
        store
            .fresh_observed
            .resize(s.fresh.len(), PairObservables::default());
        store.keys = store.interactions.iter().map(|it| it.key()).collect();
        store.forces.clear();
        store.fresh_forces.clear();
        (store.adjacency_stale, store.fresh_stale) = (true, true);
        store.newly_ended = (0, 0);
        store.ended_keys.clear();
        self.pending.clone_from(&s.pending);
        let skin = self.neighbors.skin;
        self.neighbors = NeighborList::new(self.detection_factor, skin);
        self.neighbors.max_skin = SKIN_GROWTH * skin;
    }

    /// The error that ends a run whose step cannot be made within `dt_min`.
    fn coupled_failure(&self, dt: f64, refusal: &Refusal) -> Error {
        let s = &self.coupled;
        let (what, hint) = match refusal {
            Refusal::Newton {
                correction,
                residual,
            } => (
                format!(
                    "Newton's iteration did not converge in max_newton = {} iterations (last \
                     correction {correction:.3e} asperity heights, newton_tol = {:e}; largest \
                     net force {residual:.3e} mean pair loads, force_tol = {:e})",
                    s.max_newton, s.newton_tol, s.force_tol
                ),
                "raise [coupled] max_newton, max_cg, newton_tol or force_tol, or lower dt_min",
            ),
            Refusal::GapChange(rho, _) => (
                format!(
                    "a gap changed by {rho:.3e} of itself in one step (gap_change = {})",
                    s.gap_change
                ),
                "raise [coupled] gap_change or lower dt_min",
            ),
            Refusal::Tunnel => (
                "two spheres passed through each other within a step (a pair's normal reversed)"
                    .to_string(),
                "lower [coupled] dt_min or dt_max, or the forces that drive the spheres",
            ),
            Refusal::Law(e) => (e.to_string(), "lower [coupled] dt_min or dt_max"),
        };
        Error::Coupled {
            step: self.iter,
            message: format!(
                "the coupled integrator needs dt < dt_min = {:e} (last try dt = {dt:e}): {what}; {hint}",
                s.dt_min
            ),
        }
    }

    /// One try at the step with `dt` from the state at its `start`. On refusal the state is
    /// left half-way: the caller restores it.
    fn coupled_attempt(
        &mut self,
        dt: f64,
        start: &StepStart,
    ) -> Result<Result<Accepted, Refusal>, Error> {
        self.dt = dt;
        self.update_cell(dt);
        let compactions = self.store.compactions;
        self.detect_new_interactions();
        let n = self.particles.len();
        // The pairs as each Newton iterate starts them: the sorted storage is the step's start
        // unless a flip of the cell re-imaged it or the detection compacted it.
        let moved =
            self.counters.flips != start.counters.flips || self.store.compactions != compactions;
        let copy = moved.then(|| self.store.interactions.clone());
        let saved_main: &[Interaction] = copy.as_deref().unwrap_or(&start.interactions);
        let saved_fresh: Vec<Interaction> = self.store.fresh.clone();
        let events = self.events;
        let batched = self.counters.batched;
        let torques = self.kernel.terms().is_none_or(|t| t.any_torque());
        let update = self.newton.begin(&mut self.cell, dt, torques);
        let p = &self.particles;
        let x0: Vec<Vec3> = p.pos.clone();
        let free: Vec<(Vec3, Vec3)> = (0..n)
            .map(|b| match p.blocked_dofs(b) {
                d if d.is_free() => update.free_motion(&p.pos[b], &p.vel[b], &p.ang_vel[b]),
                d => update.free_motion_blocked(d, &p.pos[b], &p.vel[b], &p.ang_vel[b]),
            })
            .collect();
        let masses: Vec<(f64, f64)> = (0..n).map(|b| (p.mass[b], p.inertia[b])).collect();
        // Blocked degrees of freedom keep their free motion (YADE: no acceleration from the
        // forces); empty when no body has any.
        let blocked: Vec<[bool; 6]> = if p.any_blocked() {
            (0..n)
                .map(|b| {
                    let d = p.blocked_dofs(b);
                    [0, 1, 2, 3, 4, 5].map(|k| {
                        if k < 3 {
                            d.translation(k)
                        } else {
                            d.rotation(k - 3)
                        }
                    })
                })
                .collect()
        } else {
            Vec::new()
        };
        let height = self.asperity_height();
        // Newton starts from the free motion without gravity (the velocities of the last
        // step carried by the cell): an overdamped sphere's velocity barely changes in a step,
        // while free fall over a large dt could carry it through its neighbour. To that the
        // last step's change from its free motion is added, scaled to this dt (`Predictor`).
        let gravity_dt = self.newton.gravity * dt;
        let mut motion = free.clone();
        if gravity_dt != Vec3::zeros() {
            for (b, m) in motion.iter_mut().enumerate() {
                let d = p.blocked_dofs(b);
                for k in 0..3 {
                    if !d.translation(k) {
                        m.0[k] -= gravity_dt[k];
                    }
                }
            }
        }
        let guess = motion.clone();
        self.coupled_predictor
            .extrapolate(&mut motion, dt, &blocked);
        let mut correction = f64::INFINITY;
        let mut residual = f64::INFINITY;
        let mut cg_total = 0u64;
        let shared = SharedParams::new(&self.material, &self.fluid);
        for iteration in 0..=self.coupled.max_newton {
            // The law at the end of the step for this guess, from the saved pair states.
            for b in 0..n {
                let (v, w) = motion[b];
                self.particles.pos[b] = x0[b] + v * dt;
                self.particles.vel[b] = v;
                self.particles.ang_vel[b] = w;
            }
            if iteration > 0 {
                self.store.interactions.clone_from_slice(saved_main);
                self.store.fresh.clone_from_slice(&saved_fresh);
                self.events = events;
                self.counters.batched = batched;
            }
            match self.compute_pair_forces() {
                Ok(()) => {}
                Err(e @ Error::Law { .. }) => return Ok(Err(Refusal::Law(e))),
                Err(e) => return Err(e),
            }
            let (force, torque, load) = self.pair_force_sums();
            self.particles.force.clone_from(&force);
            self.particles.torque.clone_from(&torque);
            // −R = dt F − M (v − v*): the right-hand side of Newton's correction below.
            let mut rhs = vec![0.0; 6 * n];
            for b in 0..n {
                let ((v, w), (vf, wf)) = (motion[b], free[b]);
                let (m, inertia) = masses[b];
                for d in 0..3 {
                    rhs[6 * b + d] = dt * force[b][d] - m * (v[d] - vf[d]);
                    rhs[6 * b + 3 + d] = if torques {
                        dt * torque[b][d] - inertia * (w[d] - wf[d])
                    } else {
                        0.
                    };
                }
            }
            for (body, dofs) in blocked.iter().enumerate() {
                for (k, &is_blocked) in dofs.iter().enumerate() {
                    if is_blocked {
                        rhs[6 * body + k] = 0.0;
                    }
                }
            }
            residual = newton_residual(&rhs, &self.particles.radius, dt * load);
            if iteration > 0
                && correction <= self.coupled.newton_tol
                && residual <= self.coupled.force_tol
            {
                self.newton.finish(&self.cell);
                let gap_change = gap_change(saved_main, &self.store.interactions, height)
                    .max(gap_change(&saved_fresh, &self.store.fresh, height));
                let done = Accepted {
                    newton: iteration,
                    cg: cg_total,
                    gap_change,
                    change: motion
                        .iter()
                        .zip(&guess)
                        .map(|(m, f)| (m.0 - f.0, m.1 - f.1))
                        .collect(),
                };
                if tunnelled(saved_main, &self.store.interactions)
                    || tunnelled(&saved_fresh, &self.store.fresh)
                {
                    return Ok(Err(Refusal::Tunnel));
                }
                if gap_change > 2. * self.coupled.gap_change {
                    return Ok(Err(Refusal::GapChange(gap_change, done)));
                }
                return Ok(Ok(done));
            }
            if iteration == self.coupled.max_newton {
                break;
            }
            // The Newton correction (M + dt K) δ = −R.
            let (mut strong, weak, kinks) = self.pair_jacobians(&shared, dt, torques);
            // The film pairs that the solution carries into asperity contact take the contact
            // slope from 2εa on (`coupled::film_kink`): the linear model is solved again with
            // them so, until it carries the same pairs across (at most KINK_PASSES solves).
            // Every pass's right-hand side is zero on the blocked unknowns.
            //
            // Each pair's normal resistance on the branch the law is on (the film's for a film
            // pair):
            let branch_slopes: Vec<f64> = strong.iter().map(|j| j.c_normal).collect();
            let cg_tol = linear_tolerance(self.coupled.cg_tol, self.coupled.force_tol, residual);
            let mut crossing = vec![false; strong.len()];
            let weak = WeakPairs::new(n, &weak, dt);
            let mut delta = Vec::new();
            for pass in 0..KINK_PASSES {
                let mut b = rhs.clone();
                for (k, jac) in strong.iter_mut().enumerate() {
                    jac.c_normal = match (crossing[k], kinks[k]) {
                        (true, Some(kink)) => {
                            // The force the film's slope gives up to 2εa, in excess of the
                            // contact slope's from here: dt (c_contact − c_film) d_un/dt, along
                            // n on the first body.
                            let offset =
                                jac.normal * ((kink.c_contact - branch_slopes[k]) * kink.d_un);
                            for d in 0..3 {
                                b[6 * jac.i as usize + d] += offset[d];
                                b[6 * jac.j as usize + d] -= offset[d];
                            }
                            kink.c_contact
                        }
                        _ => branch_slopes[k],
                    };
                }
                for (body, dofs) in blocked.iter().enumerate() {
                    for (k, &is_blocked) in dofs.iter().enumerate() {
                        if is_blocked {
                            b[6 * body + k] = 0.0;
                        }
                    }
                }
                let system = System::assemble(&masses, dt, &strong, &weak).with_blocked(&blocked);
                let (solution, info) = system.solve(&b, cg_tol, self.coupled.max_cg as usize);
                cg_total += info.iterations as u64;
                delta = solution;
                let mut changed = false;
                for (k, jac) in strong.iter().enumerate() {
                    if let Some(kink) = kinks[k] {
                        let crosses = closing(jac, &delta, dt) > kink.d_un;
                        changed |= crosses != crossing[k];
                        crossing[k] = crosses;
                    }
                }
                if !changed || pass + 1 == KINK_PASSES {
                    break;
                }
            }
            let mut largest = 0.0f64;
            for b in 0..n {
                let dv = Vec3::new(delta[6 * b], delta[6 * b + 1], delta[6 * b + 2]);
                let dw = Vec3::new(delta[6 * b + 3], delta[6 * b + 4], delta[6 * b + 5]);
                motion[b].0 += dv;
                motion[b].1 += dw;
                let arm = self.particles.radius[b];
                largest = largest.max(dv.norm() * dt).max(dw.norm() * arm * dt);
            }
            correction = largest / height;
            if !correction.is_finite() {
                break;
            }
        }
        Ok(Err(Refusal::Newton {
            correction,
            residual,
        }))
    }

    /// The asperity height 2εa of the smallest sphere, the scale of the gaps that carry the
    /// stress (without roughness, 10⁻³ of its radius).
    fn asperity_height(&self) -> f64 {
        let r = self.particles.min_radius();
        if self.fluid.eps > 0. {
            2. * self.fluid.eps * r
        } else {
            1e-3 * r
        }
    }

    /// Each body's force and torque sums over its pairs, in `(i, j)` order (the sorted
    /// storage's and the fresh interactions' rows merged, as in the leapfrog's gather), and
    /// the mean pair load of a body, 2 Σ|f| / N over the pairs \[N\] (the scale of
    /// [`newton_residual`]).
    fn pair_force_sums(&mut self) -> (Vec<Vec3>, Vec<Vec3>, f64) {
        let n = self.particles.len();
        self.store.refresh_adjacency(n);
        let s = &self.store;
        let mut force = vec![Vec3::zeros(); n];
        let mut torque = vec![Vec3::zeros(); n];
        for b in 0..n {
            let (mut fs, mut ts) = (Vec3::zeros(), Vec3::zeros());
            let rows = (b as u32, s.adjacency.row(b), s.fresh_adjacency.row(b));
            for_each_pair_of_body(rows, &s.forces, &s.fresh_forces, |e, pf| {
                add_pair_force(&mut fs, &mut ts, pf, e.first());
            });
            (force[b], torque[b]) = (fs, ts);
        }
        // Ended interactions and dead slots hold zeros.
        let total: f64 = s
            .forces
            .iter()
            .chain(&s.fresh_forces)
            .map(|pf| pf.force1.norm())
            .sum();
        (force, torque, 2.0 * total / n.max(1) as f64)
    }

    /// Every live pair's linearised response after this iterate's law, in `(i, j)` order (the
    /// sorted storage and the fresh interactions merged, so that the bits do not depend on
    /// when the storage was compacted), split into the strong ones (gap below [`WEAK_GAP`] mean radii: contacts and near
    /// lubrication, in the conjugate gradient's operator) and the weak ones (on the block
    /// diagonal: [`WeakPairs`]); without torques, only the translations.
    ///
    /// With each strong pair, its asperity contact ahead when it is on the film branch
    /// ([`crate::engine::coupled::film_kink`]).
    fn pair_jacobians(
        &self,
        shared: &SharedParams,
        dt: f64,
        torques: bool,
    ) -> (Vec<PairJacobian>, Vec<PairJacobian>, Vec<Option<Kink>>) {
        let radius = &self.particles.radius;
        let (mut strong, mut weak, mut kinks) = (Vec::new(), Vec::new(), Vec::new());
        let s = &self.store;
        let main = s.interactions.iter().zip(&s.observed);
        let fresh = s.fresh.iter().zip(&s.fresh_observed);
        for pair in merge_by_key(main, fresh) {
            let radii = (radius[pair.0.i as usize], radius[pair.0.j as usize]);
            let Some((mut jac, kink)) = pair_jacobian(&self.law, shared, pair, radii, dt) else {
                continue;
            };
            if !torques {
                (jac.arms, jac.c_roll, jac.c_twist) = ((0., 0.), 0., 0.);
            }
            if pair.0.state.u < WEAK_GAP * 0.5 * (radii.0 + radii.1) {
                strong.push(jac);
                kinks.push(kink);
            } else {
                weak.push(jac);
            }
        }
        (strong, weak, kinks)
    }
}

/// Newton's residual R = M (v − v*) − dt F as a force: the largest over the bodies of the
/// norm of its translational part and of its rotational part over the body's radius, given
/// `minus_r` = −R (six unknowns a body, zero on the blocked ones), relative to `scale`, dt
/// times the mean pair load of a body. Each body's residual is the net force (torque) the
/// iterate leaves on it, so this is the force imbalance a step accepts, in the units of the
/// forces that carry the stress. The position criterion alone (`newton_tol`) did not bound
/// it at low rates: a correction of a tenth of an asperity height is, through a contact's
/// stiffness, many times the quasi-static contact forces there (measured at N = 250,
/// φ = 0.60, St = 7·10⁻⁴: at the stop, a median of 5·10⁻³ mean loads at γ̇* = 10⁻⁷ and 3.6 at
/// 10⁻⁹). Without any pair force (`scale` zero) it is zero: the position criterion decides.
fn newton_residual(minus_r: &[f64], radius: &[f64], scale: f64) -> f64 {
    if scale <= 0. {
        return 0.;
    }
    let norm = |x: &[f64]| (x[0] * x[0] + x[1] * x[1] + x[2] * x[2]).sqrt();
    let largest = minus_r
        .chunks_exact(6)
        .zip(radius)
        .map(|(r, &a)| norm(&r[..3]).max(norm(&r[3..]) / a))
        .fold(0.0, f64::max);
    largest / scale
}

/// The relative residual to solve Newton's linear system to, given the iterate's force
/// `residual` ([`newton_residual`]): `cg_tol` while the residual is far above `force_tol`
/// (more than `force_tol / cg_tol` times it), then `force_tol / residual`, the reduction that
/// would bring it to `force_tol`, but never tighter than [`TIGHTEST_SOLVE`] (nor than
/// `cg_tol`, where that is tighter). An inexact Newton method's forcing term (Eisenstat and
/// Walker, SIAM J. Sci. Comput. 17, 1996, choose it from the residual's progress): where the
/// force test decides, a solve to 0.1 leaves Newton several iterations of residual to remove,
/// each a law evaluation and a solve. Measured on the bench's prepared states (N = 250,
/// St = 7·10⁻⁴, φ = 0.60, γ̇* = 10⁻⁹): 6.1 Newton iterations a step with every solve to 0.1,
/// 2.2 with every solve to 10⁻², for the same number of conjugate-gradient iterations in all;
/// to 10⁻³, 1.9 iterations but 1.5 times the conjugate-gradient iterations. At γ̇* = 10⁻⁷,
/// where Newton stops after one iteration in most steps, every solve to 10⁻² doubled the
/// conjugate-gradient iterations for 10 % fewer Newton iterations: there the residual is
/// already near `force_tol`, and this keeps 0.1.
fn linear_tolerance(cg_tol: f64, force_tol: f64, residual: f64) -> f64 {
    let tightest = TIGHTEST_SOLVE.min(cg_tol);
    if residual > 0. && residual.is_finite() {
        (force_tol / residual).clamp(tightest, cg_tol)
    } else {
        cg_tol
    }
}

/// The tightest relative residual [`linear_tolerance`] asks of a linear solve (measured: see
/// there).
const TIGHTEST_SOLVE: f64 = 1e-2;

/// How much the Newton correction `delta` (six unknowns a body) closes the undeformed gap of
/// the pair `jac` over a step of `dt` \[m\] (negative where it opens it).
fn closing(jac: &PairJacobian, delta: &[f64], dt: f64) -> f64 {
    let v = |b: u32| {
        let k = 6 * b as usize;
        Vec3::new(delta[k], delta[k + 1], delta[k + 2])
    };
    -dt * jac.normal.dot(&(v(jac.j) - v(jac.i)))
}

/// Two sequences of pairs sorted by key, merged in key order (for equal keys, `a`'s first).
fn merge_by_key<'a>(
    a: impl Iterator<Item = (&'a Interaction, &'a PairObservables)>,
    b: impl Iterator<Item = (&'a Interaction, &'a PairObservables)>,
) -> impl Iterator<Item = (&'a Interaction, &'a PairObservables)> {
    let (mut a, mut b) = (a.peekable(), b.peekable());
    std::iter::from_fn(move || match (a.peek(), b.peek()) {
        (Some(x), Some(y)) if x.0.key() <= y.0.key() => a.next(),
        (Some(_), Some(_)) => b.next(),
        (Some(_), None) => a.next(),
        (None, _) => b.next(),
    })
}

/// Whether a pair that existed at the start of the step (`before`) and still does (`after`,
/// the same order) has its normal turned by more than a right angle.
fn tunnelled(before: &[Interaction], after: &[Interaction]) -> bool {
    before
        .iter()
        .zip(after)
        .filter(|(_, a)| !a.ended)
        .any(|(b, a)| matches!((b.normal, a.normal), (Some(n0), Some(n1)) if n0.dot(&n1) < 0.))
}

/// The largest relative change of a gap over the step, |u′ − u| / (u + `height`), over the
/// pairs that existed at its start (`before`) and still do (`after`, the same order).
fn gap_change(before: &[Interaction], after: &[Interaction], height: f64) -> f64 {
    before
        .iter()
        .zip(after)
        .filter(|(b, a)| b.state.u >= 0. && !a.ended)
        .map(|(b, a)| (a.state.u - b.state.u).abs() / (b.state.u.max(0.) + height))
        .fold(0.0, f64::max)
}

#[cfg(test)]
mod tests {
    use super::{linear_tolerance, newton_residual, TIGHTEST_SOLVE};

    /// The linear solve's tolerance: cg_tol far from the force test, the reduction that would
    /// pass it nearer, never tighter than TIGHTEST_SOLVE nor than a tighter cg_tol.
    #[test]
    fn linear_tolerance_tightens_toward_the_force_test() {
        assert_eq!(linear_tolerance(0.1, 1e-2, 0.05), 0.1);
        assert!((linear_tolerance(0.1, 1e-2, 0.5) - 0.02).abs() < 1e-15);
        assert_eq!(linear_tolerance(0.1, 1e-2, 100.0), TIGHTEST_SOLVE);
        assert_eq!(linear_tolerance(1e-3, 1e-2, 0.05), 1e-3);
        assert_eq!(linear_tolerance(0.1, 1e-2, 0.0), 0.1);
        assert_eq!(linear_tolerance(0.1, 1e-2, f64::INFINITY), 0.1);
    }

    /// The residual is the largest net force on a body (its torque counted over its radius),
    /// relative to the scale; without pair forces it is zero.
    #[test]
    fn newton_residual_is_the_largest_net_force_over_the_scale() {
        // Body 0: force (3, 4, 0), torque 0; body 1: force 0, torque (0, 0, 12) on radius 2.
        let minus_r = [3., 4., 0., 0., 0., 0., 0., 0., 0., 0., 0., 12.];
        assert_eq!(newton_residual(&minus_r, &[1., 2.], 2.), 3.0);
        assert_eq!(newton_residual(&minus_r, &[1., 4.], 2.), 2.5);
        assert_eq!(newton_residual(&minus_r, &[1., 2.], 0.), 0.0);
    }
}
