//! Error types. A [`ConfigError`] names the bad field and value in one line; the binary turns it
//! into exit code 2.

use std::fmt;

/// A field of an input file that is missing, malformed or out of range.
#[derive(Debug, Clone, PartialEq)]
pub struct ConfigError {
    /// Dotted path of the field, e.g. `sphere[1].radius`.
    pub field: String,
    /// The offending value as written (or `<missing>`).
    pub value: String,
    /// What is wrong with it.
    pub reason: String,
}

impl ConfigError {
    /// A new error for `field` = `value`, which `reason`.
    pub fn new(
        field: impl Into<String>,
        value: impl Into<String>,
        reason: impl Into<String>,
    ) -> Self {
        Self {
            field: field.into(),
            value: value.into(),
            reason: reason.into(),
        }
    }
}

impl fmt::Display for ConfigError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} = {}: {}", self.field, self.value, self.reason)
    }
}

impl std::error::Error for ConfigError {}

/// Failures of the lubricated-contact law that YADE itself cannot get past.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LawError {
    /// Resolution 0: even backward Euler has no positive root (a negative previous gap).
    /// YADE 2023.02a recurses here without end, printing "minimal sub-step reached" forever.
    #[error("resolution 0: no positive gap root even with backward Euler (previous gap u = {u_prev:e}); YADE loops forever here")]
    NoPositiveRoot {
        /// The gap at the previous step.
        u_prev: f64,
    },
    /// Resolution 2: the dichotomy found no finite bracket (YADE throws "Lubrication law error").
    #[error("resolution 2: dichotomy found no finite initial bracket around log-gap {prev_delta:e} (YADE: \"Initial point problem\")")]
    DichotomyBracket {
        /// The previous log-gap δ = ln(u/a).
        prev_delta: f64,
    },
}

/// Any error of a rheodem command.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// Bad input file: exit code 2.
    #[error("{path}: {source}")]
    Config {
        /// The file.
        path: String,
        /// What is wrong.
        source: ConfigError,
    },
    /// A law failure during a run.
    #[error("step {step}: {source}")]
    Law {
        /// The step at which it happened.
        step: u64,
        /// What failed.
        source: LawError,
    },
    /// The run blew up: the state became unphysical (a law failure, non-finite values, spheres
    /// passed through each other). The hint says whether dt is the likely cause. The last
    /// checkpoint, if any, is kept.
    #[error("step {step}: the run blew up ({what}) with dt = {dt:e}; {hint}")]
    Unstable {
        /// The step.
        step: u64,
        /// What went wrong.
        what: String,
        /// The time step.
        dt: f64,
        /// What to do.
        hint: String,
    },
    /// The coupled integrator could not make a step within its settings (the message names
    /// the values and what to change). The last checkpoint, if any, is kept.
    #[error("step {step}: {message}")]
    Coupled {
        /// The step.
        step: u64,
        /// What failed, with the values, and what to change.
        message: String,
    },
    /// One replica of a point failed (the others ran to their end and are kept).
    #[error("{dir} (seed {seed}): {source}")]
    Replica {
        /// Its directory.
        dir: String,
        /// Its seed.
        seed: u64,
        /// What failed.
        source: Box<Error>,
    },
    /// Reading or writing a file failed.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// The OS error.
        source: std::io::Error,
    },
    /// An analysis (fit, prediction, figure) failed; see [`crate::analysis::AnalysisError`].
    #[error(transparent)]
    Analysis(#[from] crate::analysis::AnalysisError),
    /// A CSV file could not be read.
    #[error("{path}: {message}")]
    Csv {
        /// The file.
        path: String,
        /// What is wrong.
        message: String,
    },
}

impl Error {
    /// The process exit code for this error: 2 for bad input, 1 otherwise.
    pub fn exit_code(&self) -> i32 {
        match self {
            Error::Config { .. } | Error::Csv { .. } => 2,
            Error::Io { .. } => 2,
            Error::Law { .. } | Error::Unstable { .. } | Error::Coupled { .. } => 1,
            Error::Analysis(e) => e.exit_code(),
            Error::Replica { source, .. } => source.exit_code(),
        }
    }
}

impl From<crate::figure::FigureError> for Error {
    /// A figure that failed is an analysis failure (exit code 1).
    fn from(e: crate::figure::FigureError) -> Self {
        Error::Analysis(e.into())
    }
}
