//! What runs the engine: a scene file or a suspension file from start to end (with its
//! recorder, protocol, checkpoints and progress), one pair in prescribed motion, grids of
//! flow-curve points, and the comparison of outputs with references.

pub mod checkpoint;
pub mod compare;
pub mod output;
pub mod pair;
pub mod point;
pub mod protocol;
pub mod run;
pub mod stepping;
pub mod summary;
pub mod sweep;
pub mod vtk;
