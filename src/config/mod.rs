//! Input files: strict TOML reading ([`reader`]), the scene ([`scene`]) and its particle file
//! ([`particle_file`]), suspension
//! ([`suspension`]) and pair case ([`pair_case`]) formats, and seeded random clouds of spheres
//! for them ([`packing`]); CSV tables of numbers ([`table`]).

pub mod coupled;
pub mod packing;
pub mod pair_case;
pub mod particle_file;
pub mod reader;
pub mod scene;
pub mod suspension;
pub mod table;

pub use pair_case::PairCase;
