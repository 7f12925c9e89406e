//! The paper's analyses of flow curves (Vernekar, Mari, Chareyre & Bodiguel, "Critical scaling
//! and soft granular rheology of frictionless non-Brownian suspensions across jamming";
//! equation numbers are the paper's).
//!
//! | module | holds |
//! |---|---|
//! | [`flowcurves`] | `flowcurves.csv` reading, writing, validation and selection |
//! | [`lsq`] | bounded Levenberg–Marquardt least squares |
//! | [`jackknife`] | delete-one-block jackknife errors |
//! | [`roots`] | Brent's bracketed root finder |
//! | [`scaling`] | critical scaling with corrections, Eq. (5); γ̇*_max scan |
//! | [`exponents`] | local rate exponent maps R (Sec. VI) |
//! | [`sgr`] | soft granular rheology, Eqs. (6)–(10) |
//! | [`models`] | rigid-suspension reference curves (Boyer 2011, Chèvremont 2019) |
//! | [`synthetic`] | synthetic flow curves with seeded noise |
//! | [`report`] | JSON and text reports of the fits |
//! | [`plots`] | the paper's figures, PNG and SVG |
//! | [`command`] | the `rheodem fit` and `rheodem plot` command lines |

// Index loops over parallel arrays read more plainly than zipped iterators in this numerics.
#![allow(clippy::needless_range_loop)]

pub mod command;
pub mod error;
pub mod exponents;
pub mod flowcurves;
pub mod jackknife;
pub mod lsq;
pub mod models;
pub mod plots;
pub mod report;
pub mod roots;
pub mod scaling;
pub mod sgr;
pub mod synthetic;

pub use error::AnalysisError;
