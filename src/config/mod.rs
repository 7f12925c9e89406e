//! Input files: strict TOML reading ([`reader`]) and the pair case format ([`pair_case`]).

pub mod pair_case;
pub mod reader;
pub mod scene;
pub mod suspension;

pub use pair_case::PairCase;
