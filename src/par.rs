//! Grain sizes of the parallel loops.
//!
//! Every parallel loop of a step either works on fixed chunks whose results are combined in a
//! fixed order, or on bodies independently: the bits never depend on how the work is split. The
//! split only decides how much each task does, and a task much shorter than the time it takes
//! to wake another thread (tens of microseconds on a busy virtual machine) costs more than it
//! saves.

/// Smallest number of bodies per task in the cheap per-body loops (integration, the Verlet
/// list's displacement check): a few microseconds of work.
pub const MIN_BODIES_PER_TASK: usize = 4096;
