//! The many-body engine: the cell, the spheres, their neighbours and interactions, one time
//! step in YADE's order ([`simulation`]), and the observables it samples.

pub mod batch;
pub mod cell;
pub mod collider;
pub mod coupled;
pub mod geometry;
pub mod integrator;
pub mod interactions;
pub mod kernel;
pub mod materials;
pub mod neighbors;
pub mod par;
pub mod particles;
pub mod self_coupling;
pub mod simulation;
pub mod stress;
pub mod timestep;
