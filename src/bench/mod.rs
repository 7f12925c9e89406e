//! Benchmarks: `rheodem bench terms` (the cost of each optional term of the law per step) and
//! `rheodem bench scaling` (the two-thread speedup of an ideal parallel loop on this machine),
//! `rheodem bench coupled` (steps and CPU time of a flow-curve point for the three integrators).

pub mod coupled;
pub mod scaling;
pub mod terms;
