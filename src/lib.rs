//! # rheodem
//!
//! Rheology of dense non-Brownian suspensions of soft spheres: YADE-DEM's lubricated soft
//! contact (Chèvremont, Bodiguel & Chareyre 2020) in Rust, number for number.
//!
//! ## Where things are
//! Four layers, one folder each, and the law beside them (`docs/architecture.md` draws the
//! map and one step's data flow).
//!
//! | module | holds | YADE counterpart |
//! |---|---|---|
//! | [`engine`] | **the many-body engine** | |
//! | [`engine::simulation`] | one time step, a file per stage: `mod.rs` the cell, `detection.rs` new interactions, `pair_loop.rs` pair forces, `gather.rs` gather and integration, `storage.rs` the interactions' records | `Scene::moveToNextTimeStep` |
//! | [`engine::cell`] | the periodic cell under a velocity gradient | `Cell` |
//! | [`engine::particles`] | spheres as struct-of-arrays | `Body`, `State` |
//! | [`engine::neighbors`] | Verlet candidate pairs from cell lists in a sheared cell | `InsertionSortCollider` |
//! | [`engine::interactions`] | per-pair history, adjacency rows | `Interaction` |
//! | [`engine::geometry`] | the geometry stage: each pair's `ScGeom` from its bodies | `Ig2_Sphere_Sphere_ScGeom`, `ScGeom::precompute` |
//! | [`engine::kernel`], [`engine::batch`] | one pair's step (geometry, then the law) compiled for the scene's terms; the same over 32 pairs | `InteractionLoop` |
//! | [`engine::integrator`] | leapfrog with the homothetic terms | `NewtonIntegrator` |
//! | [`engine::self_coupling`] | each sphere's own viscous coupling, for the opt-in implicit integrator | — |
//! | [`engine::coupled`] | the opt-in coupled implicit integrator: backward Euler for all spheres, Newton with faer's conjugate gradient, adaptive dt | — |
//! | [`engine::timestep`] | fixed dt or the stiffness rule | `GlobalStiffnessTimeStepper` |
//! | [`engine::stress`] | stress by component, volume fraction | `getTotalStresses`, `getTotalDynamicStress` |
//! | [`engine::par`] | grain sizes and the sections of the parallel loops | — |
//! | [`law`] | **the pair law**: parameters, normal resolutions, tangential force, torques; each formula once ([`law::formulas`]); the step generic over its optional terms ([`law::terms`]); it reads the geometry as data ([`law::ScGeom`]) and imports nothing of the engine | `Ip2_FrictMat_FrictMat_LubricationPhys`, `Law2_ScGeom_ImplicitLubricationPhys` |
//! | [`config`] | **inputs**, strictly validated: scene, suspension, pair case and sweep files; seeded random clouds ([`config::packing`]) | `yade.pack.randomPeriPack` |
//! | [`drive`] | **what runs the engine** | |
//! | [`drive::stepping`], [`drive::checkpoint`] | the one stepping loop: updaters (time stepper, protocol), observers, checkpoints | `O.run()` with its engines |
//! | [`drive::run`], [`drive::output`] | running a scene file: its recorder, logs and progress as observers, its CSV outputs | `yade_scripts/run.py` |
//! | [`drive::pair`] | one pair in prescribed motion, recorded step by step | `yade_scripts/pair.py` |
//! | [`drive::protocol`] | the compress-then-shear protocol, steady-state rheology | the paper's scripts |
//! | [`drive::point`] | a flow-curve point from a suspension file: prepare, run, summary.json | — |
//! | [`drive::sweep`] | grids of points in parallel, Slurm arrays, flowcurves.csv | — |
//! | [`drive::compare`] | per-column comparison against references | — |
//! | [`mod@bench`] | **tools**: the cost of each term of the law ([`bench::terms`]), the ideal parallel loop ([`bench::scaling`]) | — |
//! | [`analysis`], [`stats`] | critical scaling, rate exponents, soft granular rheology, figures; steady-state means, autocorrelation and blocking errors, replicas | — |
//! | [`charts`] | work-precision diagrams and stability maps of the pair law and of the engine | — |
//! | [`figure`] | the figure kit: embedded font, PNG and SVG from one drawing, axis labels | — |
//! | [`vec3`], [`error`] | 3-vectors and 3×3 matrices with Eigen's rounding; the error types | Eigen |
//!
//! ## Order of one step (YADE's)
//! cell update → (neighbours) → geometry → pair law → integration → updaters and observables
//! ([`drive::stepping`]).
//!
//! ## Glossary
//! `u` gap between the deformed surfaces, `un` undeformed gap (= −penetration depth),
//! `ue = un − u` elastic deflection, `a` mean radius, `eps` roughness ε (asperities of height
//! 2εa), `keps` asperity stiffness factor, `nun` = π η a², `h` = YADE `hSize`,
//! `vel_grad` = YADE `velGrad`, `cell_dist` = YADE `Interaction::cellDist`.
//!
//! Units: whatever consistent system the input uses (YADE documents SI).

#![warn(missing_docs)]

pub mod analysis;
pub mod bench;
pub mod charts;
pub mod config;
pub mod drive;
pub mod engine;
pub mod error;
pub mod figure;
pub mod law;
#[cfg(feature = "mutants")]
pub mod mutants;
pub mod stats;
pub mod vec3;

/// The version of rheodem, as recorded in outputs.
pub const VERSION: &str = env!("CARGO_PKG_VERSION");

/// The git commit rheodem was built from (short hash, `-dirty` when tracked files differed
/// from it, `unknown` outside a git checkout), as recorded in summary.json.
pub const COMMIT: &str = env!("RHEODEM_COMMIT");
