//! Errors of the analyses. Each names the problem in one line; bad or degenerate input maps to
//! exit code 2, a numerical failure on good input to exit code 1.

/// Any failure of a fit, a prediction or a figure.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum AnalysisError {
    /// The input file or a value in it is unusable (missing column, NaN, non-positive rate…).
    #[error("{0}")]
    Input(String),
    /// The data cannot determine the fit (too few points, one rate only, φc not bracketed…).
    #[error("{0}")]
    Degenerate(String),
    /// An option is malformed (e.g. `--fix name=value` with an unknown name).
    #[error("{0}")]
    Option(String),
    /// The SGR implicit relation, Eq. (10), has no root at this state point.
    #[error("SGR prediction: no root of Eq. (10) for eta_p at phi = {phi}, gdot_star = {gdot_star:e}: {reason}")]
    NoRoot {
        /// Packing fraction.
        phi: f64,
        /// Normalised shear rate.
        gdot_star: f64,
        /// Why no bracket exists.
        reason: String,
    },
    /// The least-squares solver did not reach a minimum.
    #[error("least squares did not converge: {0}")]
    NotConverged(String),
    /// Drawing or writing a figure failed.
    #[error("{0}")]
    Plot(#[from] crate::figure::FigureError),
}

impl AnalysisError {
    /// The process exit code: 2 for bad or degenerate input and bad options, 1 otherwise.
    pub fn exit_code(&self) -> i32 {
        match self {
            AnalysisError::Input(_) | AnalysisError::Degenerate(_) | AnalysisError::Option(_) => 2,
            AnalysisError::NoRoot { .. }
            | AnalysisError::NotConverged(_)
            | AnalysisError::Plot(_) => 1,
        }
    }
}

/// Shorthand for results of this module.
pub type Result<T> = std::result::Result<T, AnalysisError>;
