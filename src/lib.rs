//! # rheodem
//!
//! Rheology of dense non-Brownian suspensions of soft spheres: YADE-DEM's lubricated soft
//! contact (Chèvremont, Bodiguel & Chareyre 2020) in Rust, number for number.
//!
//! ## Where things are
//! | module | holds | YADE counterpart |
//! |---|---|---|
//! | [`vec3`] | 3-vectors and 3×3 matrices with Eigen's rounding | Eigen |
//! | [`cell`] | the periodic cell under a velocity gradient | `Cell` |
//! | [`geometry`] | sphere–sphere contact geometry | `ScGeom`, `Ig2_Sphere_Sphere_ScGeom` |
//! | [`law`] | pair parameters, normal resolutions, tangential force, torques; the scene-minimal kernels ([`law::kernel`]) | `Ip2_FrictMat_FrictMat_LubricationPhys`, `Law2_ScGeom_ImplicitLubricationPhys` |
//! | [`pair`] | one pair in prescribed motion, recorded step by step | `yade_scripts/pair.py` |
//! | [`particles`] | spheres as struct-of-arrays | `Body`, `State` |
//! | [`packing`] | seeded random clouds of non-overlapping spheres | `yade.pack.randomPeriPack` |
//! | [`neighbors`] | Verlet candidate pairs from cell lists in a sheared cell | `InsertionSortCollider` |
//! | [`interactions`] | per-pair history, sorted contiguous storage | `Interaction`, `InteractionContainer` |
//! | [`integrator`] | leapfrog with the homothetic terms | `NewtonIntegrator` |
//! | [`self_coupling`] | each sphere's own viscous coupling, for the opt-in implicit integrator | — |
//! | [`timestep`] | fixed dt or the stiffness rule | `GlobalStiffnessTimeStepper` |
//! | [`stress`] | stress by component, volume fraction | `getTotalStresses`, `getTotalDynamicStress` |
//! | [`sim`] | one time step of a scene, a file per stage: `sim/mod.rs` the cell, `sim/detection.rs` new interactions, `sim/pair_loop.rs` pair forces, `sim/gather.rs` gather and integration, `sim/storage.rs` the interactions' records | `Scene::moveToNextTimeStep` |
//! | [`run`], [`output`] | running a scene file, its CSV outputs | `yade_scripts/run.py` |
//! | [`protocol`] | the compress-then-shear protocol, steady-state rheology | the paper's scripts |
//! | [`point`] | a flow-curve point from a suspension file: prepare, run, summary.json | — |
//! | [`sweep`] | grids of points in parallel, Slurm arrays, flowcurves.csv | — |
//! | [`stats`] | steady-state means, autocorrelation and blocking errors, replicas | — |
//! | [`config`] | input files, strictly validated | — |
//! | [`compare`] | per-column comparison against references | — |
//! | [`analysis`] | critical scaling, rate exponents, soft granular rheology, figures | — |
//! | [`bench_terms`] | `rheodem bench terms`: the cost of each optional term of the law per step | — |
//! | [`charts`] | work-precision diagrams and stability maps of the pair law against its continuous model | — |
//!
//! ## Order of one step (YADE's)
//! cell update → (neighbours) → geometry → pair law → integration → observables.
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
pub mod bench_scaling;
pub mod bench_terms;
pub mod cell;
pub mod charts;
pub mod compare;
pub mod config;
pub mod error;
pub mod geometry;
pub mod integrator;
pub mod interactions;
pub mod law;
#[cfg(feature = "mutants")]
pub mod mutants;
pub mod neighbors;
pub mod output;
pub mod packing;
pub mod pair;
pub mod par;
pub mod particles;
pub mod point;
pub mod protocol;
pub mod run;
pub mod self_coupling;
pub mod sim;
pub mod stats;
pub mod stress;
pub mod sweep;
pub mod timestep;
pub mod vec3;

/// The version of rheodem, as recorded in outputs.
pub const VERSION: &str = env!("CARGO_PKG_VERSION");
