//! A many-body simulation in a periodic cell, or in an unbounded domain (an aperiodic scene,
//! YADE `O.periodic = False`): one time step in YADE's order (`Scene::moveToNextTimeStep`), each
//! stage in the file named for it.
//!
//! An aperiodic scene has no cell: stage 1 does nothing, the neighbour search bins the spheres
//! over their bounding box ([`crate::engine::neighbors::open_cell_list_candidates`]), every
//! interaction has `cell_dist` zero (no image shift and no image velocity, as in YADE's
//! `InteractionLoop` and Law2 without a cell), the integrator has no homothetic or convective
//! term (YADE's `NewtonIntegrator` applies them in periodic scenes only), and positions are
//! never wrapped. [`Simulation::cell`] is then an inert placeholder with `h` = 0.
//!
//! | stage | file | what | YADE |
//! |---|---|---|---|
//! | 1. cell | here, [`Simulation::step`] | the cell moves, and flips when asked; a flip re-images the interactions | `Cell::integrateAndUpdate`, `flipCell` |
//! | 2. neighbours | `detection.rs` | the Verlet list is rebuilt when needed; candidates not yet interacting (the pending list) that are within the detection distance become interactions; with [`Simulation::track_yade_order`], first YADE's collider is emulated for the order of its container ([`crate::engine::collider`]) | `InsertionSortCollider` + `Ig2` |
//! | 3. pair forces | `pair_loop.rs` | geometry and law for every interaction, in parallel; each pair writes only its own record | `InteractionLoop` |
//! | 4–5. gather and integration | `gather.rs` | each body sums its pairs' forces and torques in interaction order, or in YADE's container order (the same bits for any number of threads), then the integrator moves it, in one pass | `NewtonIntegrator` |
//! | — | `storage.rs` | the interactions and their per-pair records: the sorted storage, the fresh interactions, compaction, adjacency rows; interactions the law ended leave it after the step | `InteractionContainer` |
//!
//! Observables are sampled by the caller after the step, as YADE's recorder does.

mod coupled_step;
mod detection;
mod gather;
mod pair_loop;
mod storage;

use crate::engine::cell::{int_mat_vec, inverse_flip, PeriodicCell};
use crate::engine::collider::ContainerOrder;
use crate::engine::coupled::{CoupledSettings, CoupledStats, Predictor};
use crate::engine::integrator::{Integrator, Newton};
use crate::engine::interactions::Interaction;
use crate::engine::kernel::Kernel;
use crate::engine::materials::BodyMaterials;
use crate::engine::neighbors::NeighborList;
use crate::engine::particles::Particles;
use crate::engine::self_coupling::{PairCoupling, SelfBlock};
use crate::engine::stress::{phi_in, porosity_in, spheres_box_volume, stresses, StressParts};
use crate::error::Error;
use crate::law::{
    FluidParams, LawEvents, LubricationLaw, LubricationState, Material, PairObservables,
};
use crate::vec3::{Mat3, Vec3};

use detection::Pending;
use storage::Storage;

/// Bodies per task of the gather, and the granularity of the sections of bodies that each
/// thread starts on (the pair loop's sections follow them).
const BODY_BLOCK: usize = 32;

/// A pair's viscous coefficients with its normal (implicit integrator).
type NormalCoupling = (PairCoupling, Vec3);

/// Counters of what the engine did.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct EngineCounters {
    /// Interactions created.
    pub created: u64,
    /// Interactions ended by the law.
    pub ended: u64,
    /// Cell flips.
    pub flips: u64,
    /// Pair steps done on the common path of the kernel's batch step ([`crate::engine::batch`]);
    /// the others went through the scalar kernel.
    pub batched: u64,
}

/// What a simulation starts from (a scene file makes one: `config::scene::Scene::simulation`).
#[derive(Debug, Clone)]
pub struct Setup {
    /// The periodic cell and its velocity gradient (ignored when `periodic` is false).
    pub cell: PeriodicCell,
    /// Whether the scene is periodic (YADE `O.periodic`).
    pub periodic: bool,
    /// The spheres.
    pub particles: Particles,
    /// The law's settings.
    pub law: LubricationLaw,
    /// Fluid parameters (Ip2).
    pub fluid: FluidParams,
    /// Material of every sphere; with per-body materials (`materials`), the first body's (as a
    /// scene builds it), and the pairs then take nothing from it: their kn, ks and μ come from
    /// `materials`.
    pub material: Material,
    /// Per-body materials, when the bodies do not all share `material`
    /// ([`crate::engine::materials`]); `None`: one material.
    pub materials: Option<BodyMaterials>,
    /// Detection factor (`interactionDetectionFactor`).
    pub detection_factor: f64,
    /// Whether the cell flips automatically.
    pub flip: bool,
    /// The Newton integrator's settings.
    pub newton: Newton,
    /// Explicit or implicit.
    pub integrator: Integrator,
    /// The coupled integrator's settings (read only by [`Integrator::Coupled`]).
    pub coupled: CoupledSettings,
    /// Time step \[s\] (the coupled integrator's first).
    pub dt: f64,
}

/// Everything a run needs to continue bit for bit: the state without the neighbour list and
/// the storage layout, which do not change the results (`tests/engine.rs`).
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct Snapshot {
    cell: PeriodicCell,
    periodic: bool,
    particles: Particles,
    interactions: Vec<Interaction>,
    observed: Vec<PairObservables>,
    law: LubricationLaw,
    fluid: FluidParams,
    material: Material,
    materials: Option<BodyMaterials>,
    detection_factor: f64,
    flip: bool,
    skin: f64,
    newton: Newton,
    integrator: Integrator,
    coupled: CoupledSettings,
    coupled_stats: CoupledStats,
    coupled_predictor: Predictor,
    dt: f64,
    iter: u64,
    time: f64,
    events: LawEvents,
    counters: EngineCounters,
    /// The emulated YADE container, when tracked ([`Simulation::track_yade_order`]).
    yade_order: Option<Box<ContainerOrder>>,
}

/// The neighbour list's skin: a tenth of the smallest radius `r_min` (YADE's collider uses half
/// of it as verletDist), whatever the integrator. The coupled integrator lets a build grow it
/// where the cell is wide enough for one image per pair ([`NeighborList::build`]); a fixed
/// larger skin broke that in a 60-sphere cell, where a resumed run then created an interaction
/// the uninterrupted one had missed.
fn skin(r_min: f64) -> f64 {
    0.1 * r_min
}

impl Snapshot {
    /// The same state with other per-body materials (`None`: every body has the snapshot's
    /// one material). The interactions keep the parameters they were made with; those made
    /// afterwards take the new materials. For checks of the several-material path against the
    /// one-material one (`tests/materials.rs`).
    pub fn with_materials(mut self, materials: Option<BodyMaterials>) -> Self {
        self.materials = materials;
        self
    }

    /// The same state continued by another integrator, from time step `dt` (the coupled
    /// integrator with `coupled`); the neighbour list is rebuilt.
    pub fn with_integrator(
        mut self,
        integrator: Integrator,
        dt: f64,
        coupled: CoupledSettings,
    ) -> Self {
        self.integrator = integrator;
        self.dt = dt;
        self.coupled = coupled;
        self.coupled_stats = CoupledStats::default();
        self.coupled_predictor = Predictor::default();
        self.skin = skin(self.particles.min_radius());
        self
    }
}

/// The whole state of a run.
pub struct Simulation {
    /// The periodic cell (an inert placeholder, `h` = 0, in an aperiodic scene).
    pub cell: PeriodicCell,
    /// Whether the scene is periodic (YADE `O.periodic`); fixed when the simulation is built.
    periodic: bool,
    /// The spheres.
    pub particles: Particles,
    /// The interactions and their per-pair records ([`storage`]).
    store: Storage,
    /// Per body, this step's force and torque sums, when the pair loop made them (`sums_made`:
    /// on one thread, the pair loop's serial path).
    sums: (Vec<Vec3>, Vec<Vec3>),
    /// This step's pair loop made the sums.
    sums_made: bool,
    /// The candidates that are not interactions: the only ones stage 2 tests.
    pending: Pending,
    /// Candidate pairs.
    pub neighbors: NeighborList,
    /// The law.
    pub law: LubricationLaw,
    /// The pair-step kernel, selected from `law`, `fluid` and `material` when the simulation
    /// is built ([`Kernel::select`]); select it again after changing any of them.
    pub kernel: Kernel,
    /// Fluid parameters (Ip2).
    pub fluid: FluidParams,
    /// Material of every sphere; with per-body materials (`materials`), the first body's.
    pub material: Material,
    /// Per-body materials, when the bodies do not all share `material`; fixed when the
    /// simulation is built (the kernel is selected from them).
    materials: Option<BodyMaterials>,
    /// Detection factor.
    pub detection_factor: f64,
    /// Whether the cell flips automatically.
    pub flip: bool,
    /// The integrator.
    pub newton: Newton,
    /// Explicit (YADE's), with each sphere's own viscous coupling implicit, or coupled.
    pub integrator: Integrator,
    /// The coupled integrator's settings ([`crate::engine::coupled`]); a protocol may change
    /// `dt_max` between steps.
    pub coupled: CoupledSettings,
    /// What the coupled integrator did so far.
    pub coupled_stats: CoupledStats,
    /// The coupled integrator's first guess for the next step, from the last.
    pub(crate) coupled_predictor: Predictor,
    /// Per body, the 6×6 self-coupling block of this step (implicit integrator only).
    self_blocks: Vec<SelfBlock>,
    /// Per interaction (sorted storage, then fresh), this step's viscous coefficients and
    /// normal (implicit integrator only; kept to reuse the allocation).
    couplings: (Vec<NormalCoupling>, Vec<NormalCoupling>),
    /// Time step \[s\].
    pub dt: f64,
    /// Index of the next step (YADE `O.iter`).
    pub iter: u64,
    /// Time at the start of the next step (YADE `O.time`) \[s\].
    pub time: f64,
    /// Warnings YADE would print, counted.
    pub events: LawEvents,
    /// Engine counters.
    pub counters: EngineCounters,
    /// The emulated YADE container, when the sums follow its order
    /// ([`Simulation::track_yade_order`]).
    yade_order: Option<Box<ContainerOrder>>,
    /// Whether the next steps write every pair's observer-only outputs — its normal force and
    /// the parts of its force, its deflection and damping coefficients (read by the stress
    /// decomposition, the time stepper and the implicit integrator, always written for the
    /// latter). On by
    /// default; a driver that samples stresses only on some steps turns it off for the others
    /// (the batch step then leaves those outputs as they were: cheaper in memory traffic, and
    /// the dynamics is the same bit for bit).
    pub observe_parts: bool,
}

impl Simulation {
    /// Set up a simulation at step 0 (time 0, no interaction yet).
    pub fn new(setup: Setup) -> Self {
        let Setup {
            cell,
            periodic,
            particles,
            law,
            fluid,
            material,
            materials,
            detection_factor,
            flip,
            newton,
            integrator,
            coupled,
            dt,
        } = setup;
        let skin = skin(particles.min_radius());
        let cell = if periodic {
            cell
        } else {
            PeriodicCell::new(Mat3::zeros(), Mat3::zeros())
        };
        let newton = if periodic {
            newton
        } else {
            Newton {
                homo_deform: 0,
                ..newton
            }
        };
        Self::from_snapshot(Snapshot {
            cell,
            periodic,
            particles,
            interactions: Vec::new(),
            observed: Vec::new(),
            law,
            fluid,
            material,
            materials,
            detection_factor,
            flip,
            skin,
            newton,
            integrator,
            coupled,
            coupled_stats: CoupledStats::default(),
            coupled_predictor: Predictor::default(),
            dt,
            iter: 0,
            time: 0.0,
            events: LawEvents::default(),
            counters: EngineCounters::default(),
            yade_order: None,
        })
    }

    /// Advance one step (the coupled integrator: one accepted step, which sets the next dt).
    pub fn step(&mut self) -> Result<(), Error> {
        if self.integrator == Integrator::Coupled {
            return self.coupled_step();
        }
        let dt = self.dt;
        self.update_cell(dt);
        self.run_yade_collider();
        self.detect_new_interactions();
        self.compute_pair_forces()?;
        self.gather_and_integrate(dt);
        if let Some(order) = self.yade_order.as_deref_mut() {
            let h = self.periodic.then_some(&self.cell.h);
            order.after_motion(&self.particles.pos, h, dt);
        }
        self.drop_ended();
        self.time += dt;
        self.iter += 1;
        Ok(())
    }

    /// A snapshot of the state, for checkpoints (compacts the storage first).
    pub fn snapshot(&mut self) -> Snapshot {
        self.compact();
        Snapshot {
            cell: self.cell.clone(),
            periodic: self.periodic,
            particles: self.particles.clone(),
            interactions: self.store.interactions.clone(),
            observed: self.store.observed.clone(),
            law: self.law,
            fluid: self.fluid,
            material: self.material,
            materials: self.materials.clone(),
            detection_factor: self.detection_factor,
            flip: self.flip,
            skin: self.neighbors.skin,
            newton: self.newton.clone(),
            integrator: self.integrator,
            coupled: self.coupled,
            coupled_stats: self.coupled_stats,
            coupled_predictor: self.coupled_predictor.clone(),
            dt: self.dt,
            iter: self.iter,
            time: self.time,
            events: self.events,
            counters: self.counters,
            yade_order: self.yade_order.clone(),
        }
    }

    /// Continue from a snapshot (also the start of a simulation: [`Simulation::new`]).
    pub fn from_snapshot(s: Snapshot) -> Self {
        let mut sim = Self {
            cell: s.cell,
            periodic: s.periodic,
            particles: s.particles,
            store: Storage::with_fresh(s.interactions, s.observed),
            sums: Default::default(),
            sums_made: false,
            pending: Pending::default(),
            neighbors: NeighborList::new(s.detection_factor, s.skin),
            law: s.law,
            kernel: match &s.materials {
                None => Kernel::select(&s.law, &s.fluid, &s.material),
                Some(m) => Kernel::select_materials(&s.law, &s.fluid, m.materials()),
            },
            fluid: s.fluid,
            material: s.material,
            materials: s.materials,
            detection_factor: s.detection_factor,
            flip: s.flip,
            newton: s.newton,
            integrator: s.integrator,
            coupled: s.coupled,
            coupled_stats: s.coupled_stats,
            coupled_predictor: s.coupled_predictor,
            self_blocks: Vec::new(),
            couplings: Default::default(),
            dt: s.dt,
            iter: s.iter,
            time: s.time,
            events: s.events,
            counters: s.counters,
            yade_order: s.yade_order,
            observe_parts: true,
        };
        sim.compact();
        sim
    }

    /// The live interactions, sorted by `(i, j)` (compacts the storage first).
    pub fn interactions(&mut self) -> &[Interaction] {
        self.compact();
        &self.store.interactions
    }

    /// The live interactions sorted by `(i, j)` with their law states whole — history and
    /// observer-only outputs joined (compacts the storage first).
    pub fn states(&mut self) -> Vec<(Interaction, LubricationState)> {
        self.compact();
        let joined = self.store.interactions.iter().zip(&self.store.observed);
        joined
            .map(|(it, o)| (it.clone(), LubricationState::join(&it.state, o)))
            .collect()
    }

    /// Every live interaction, in a fixed order (the sorted storage, then the fresh ones).
    pub fn live_interactions(&self) -> impl Iterator<Item = &Interaction> {
        self.live_pairs().map(|(it, _)| it)
    }

    /// Every live interaction with its observer-only outputs of the last step that wrote
    /// them (every step with [`Simulation::observe_parts`] on), in the same order as
    /// [`Simulation::live_interactions`].
    /// With [`Simulation::track_yade_order`], in YADE's container order instead.
    pub fn live_pairs(&self) -> impl Iterator<Item = (&Interaction, &PairObservables)> {
        let store = &self.store;
        let ordered = self.yade_order.as_deref().map(|order| {
            let (items, _) = store.in_container_order(order);
            items
                .into_iter()
                .map(|(_, _, k, fresh)| {
                    if fresh {
                        (&store.fresh[k], &store.fresh_observed[k])
                    } else {
                        (&store.interactions[k], &store.observed[k])
                    }
                })
                .collect::<Vec<_>>()
        });
        let sorted = ordered.is_none().then(|| store.live_pairs());
        sorted
            .into_iter()
            .flatten()
            .chain(ordered.into_iter().flatten())
    }

    /// From now on, sum each body's forces and torques, the time stepper's stiffnesses and the
    /// stresses in the order of YADE's interaction container, which is tracked by emulating
    /// YADE's collider ([`crate::engine::collider`]) with `verlet_dist` (YADE's
    /// `InsertionSortCollider.verletDist`: negative, that many smallest radii). For parity with
    /// YADE on scenes where a body has three interactions or more; leapfrog only. Call it
    /// before the first step.
    pub fn track_yade_order(&mut self, verlet_dist: f64) {
        self.yade_order = Some(Box::new(ContainerOrder::new(
            &self.particles.radius,
            self.detection_factor,
            verlet_dist,
            self.periodic,
        )));
    }

    /// The emulated YADE container ([`Simulation::track_yade_order`]), if tracked.
    pub fn yade_order(&self) -> Option<&ContainerOrder> {
        self.yade_order.as_deref()
    }

    /// Stage 2's first half with [`Simulation::track_yade_order`]: YADE's collider inserts and
    /// erases the potential interactions of this step (the real set is what the last step
    /// left).
    fn run_yade_collider(&mut self) {
        if let Some(order) = self.yade_order.as_deref_mut() {
            let real = order.real_flags(self.store.live_pairs().map(|(it, _)| it.key()));
            let h = self.periodic.then_some(&self.cell.h);
            order.collide(
                self.iter,
                &self.particles.pos,
                &self.particles.radius,
                h,
                real,
            );
        }
    }

    /// Number of live interactions.
    pub fn interaction_count(&self) -> usize {
        self.store.interaction_count()
    }

    /// Fold the fresh interactions into the sorted storage and drop the dead slots.
    pub fn compact(&mut self) {
        self.store.compact();
    }

    /// The per-body materials, `None` when every body has [`Simulation::material`].
    pub fn body_materials(&self) -> Option<&BodyMaterials> {
        self.materials.as_ref()
    }

    /// Whether the scene is periodic (YADE `O.periodic`).
    pub fn periodic(&self) -> bool {
        self.periodic
    }

    /// The periodic cell's vectors, `None` in an aperiodic scene (what the neighbour search
    /// takes).
    pub fn cell_h(&self) -> Option<&Mat3> {
        self.periodic.then_some(&self.cell.h)
    }

    /// Stage 1: the cell moves before any force is computed; a flip re-images interactions.
    /// Nothing in an aperiodic scene.
    fn update_cell(&mut self, dt: f64) {
        if !self.periodic {
            return;
        }
        self.cell.integrate_and_update(dt);
        if self.flip {
            if let Some(f) = self.cell.flip() {
                let inv = inverse_flip(&f);
                for it in self
                    .store
                    .interactions
                    .iter_mut()
                    .chain(self.store.fresh.iter_mut())
                {
                    it.cell_dist = int_mat_vec(&inv, &it.cell_dist);
                }
                self.neighbors.build(
                    Some(&self.cell.h),
                    &self.particles.pos,
                    &self.particles.radius,
                );
                if let Some(order) = self.yade_order.as_deref_mut() {
                    order.flipped(&inv);
                }
                self.counters.flips += 1;
            }
        }
    }

    /// Every body's position, velocity, angular velocity, force and torque, as bits (for
    /// checking that two runs are the same bit for bit).
    pub fn body_bits(&self) -> Vec<u64> {
        let p = &self.particles;
        let mut b = Vec::with_capacity(15 * p.len());
        for k in 0..p.len() {
            for v in [
                &p.pos[k],
                &p.vel[k],
                &p.ang_vel[k],
                &p.force[k],
                &p.torque[k],
            ] {
                b.extend(v.iter().map(|x| x.to_bits()));
            }
        }
        b
    }

    /// The stress parts now ([`crate::engine::stress::stresses`]); all zero in an aperiodic
    /// scene, as YADE's `getTotalStresses` and `getTotalDynamicStress` return them there.
    pub fn stresses(&self) -> StressParts {
        if self.periodic {
            stresses(&self.cell, &self.particles, self.live_pairs())
        } else {
            StressParts::zero()
        }
    }

    /// The volume stresses and volume fractions refer to: the cell's, or in an aperiodic scene
    /// the spheres' bounding box ([`spheres_box_volume`], YADE `utils.porosity()`'s) \[m³\].
    pub fn volume(&self) -> f64 {
        if self.periodic {
            self.cell.volume()
        } else {
            spheres_box_volume(&self.particles)
        }
    }

    /// The volume fraction, roughness layer counted, in [`Simulation::volume`].
    pub fn phi(&self) -> f64 {
        phi_in(self.volume(), &self.particles, self.fluid.eps)
    }

    /// YADE's `utils.porosity()`, bare radii, in [`Simulation::volume`].
    pub fn porosity(&self) -> f64 {
        porosity_in(self.volume(), &self.particles)
    }

    /// Number of interactions in asperity contact.
    pub fn contacts(&self) -> usize {
        self.live_interactions()
            .filter(|it| it.state.contact)
            .count()
    }
}
