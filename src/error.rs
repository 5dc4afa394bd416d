//! The crate's error type. Every refusal of user input names the parameter, the value
//! given and the range allowed, so that a message alone tells the user what to change.

use std::fmt;

/// What went wrong.
#[derive(Clone, Debug, thiserror::Error)]
pub enum Error {
    /// A parameter lies outside its allowed range.
    #[error("{name} = {value} is out of range: {allowed}")]
    OutOfRange {
        /// The parameter, as the user spelled it (e.g. `tau`, `boundaries.top`).
        name: String,
        /// The value given, formatted.
        value: String,
        /// What is allowed, as a phrase (e.g. `must be > 0.5`).
        allowed: String,
    },
    /// Two parameters that cannot be used together.
    #[error("{first} and {second} conflict: {why}")]
    Conflict {
        /// The first parameter and its value.
        first: String,
        /// The second parameter and its value.
        second: String,
        /// Why they cannot go together.
        why: String,
    },
    /// A case file could not be read: the parser's message, with the key and line.
    #[error("case file: {0}")]
    CaseFile(String),
    /// A checkpoint could not be read: what is wrong with it.
    #[error("checkpoint: {0}")]
    Checkpoint(String),
    /// A health check failed: the run is stopped at `step`.
    #[error("step {step}: {quantity} = {value} at node ({i}, {j})")]
    Health {
        /// The step checked.
        step: u64,
        /// The node.
        i: usize,
        /// The node.
        j: usize,
        /// What was wrong (e.g. `density`, `lattice Mach number`, `bodies[0] J`).
        quantity: String,
        /// Its value.
        value: f64,
    },
    /// An output could not be written.
    #[error("{path}: {what}")]
    Output {
        /// The file or directory.
        path: String,
        /// What went wrong.
        what: String,
    },
    /// The worker threads could not be started.
    #[error("{0}")]
    Threads(String),
    /// A body could not be represented or advanced.
    #[error("bodies[{body}]: {what}")]
    Solid {
        /// The body's index.
        body: usize,
        /// What went wrong, with the node and the way out where there is one.
        what: String,
    },
    /// A step was asked of a simulation whose run had already stopped: why it stopped.
    #[error("the run stopped earlier: {0}")]
    Stopped(Box<Error>),
}

impl Error {
    /// A parameter out of range.
    pub fn out_of_range(
        name: impl Into<String>,
        value: impl fmt::Display,
        allowed: impl Into<String>,
    ) -> Self {
        Error::OutOfRange {
            name: name.into(),
            value: value.to_string(),
            allowed: allowed.into(),
        }
    }
}

/// The crate's result type.
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// Refuses a value that is not finite.
pub(crate) fn finite(name: &str, value: f64) -> Result<f64> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(Error::out_of_range(name, value, "must be a finite number"))
    }
}

/// Refuses a value that is not finite and strictly positive.
pub(crate) fn positive(name: &str, value: f64) -> Result<f64> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(Error::out_of_range(
            name,
            value,
            "must be a finite number > 0",
        ))
    }
}
