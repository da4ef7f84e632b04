//! Errors of the physics core: invalid input, and simulations that cannot go on.

use std::fmt;

/// Everything the core can refuse or fail at. No function of the core panics on user input.
#[derive(Clone, Debug, PartialEq)]
pub enum Error {
    /// A parameter is out of its valid range; `name` is the parameter, `message` says what is valid.
    InvalidParameter {
        /// The parameter's name as the user spells it.
        name: String,
        /// What was given and what is valid.
        message: String,
    },
    /// An argument of the wrong kind (a string where a number goes); `message` says what goes there.
    InvalidType {
        /// The argument's name as the user spells it.
        name: String,
        /// What was given and what goes there.
        message: String,
    },
    /// A state given to the simulator is not admissible (NaN, penetration, wrong size).
    InvalidState(String),
    /// The simulation met a condition it cannot integrate through (for example an unbounded
    /// number of events in one step).
    Simulation(String),
}

impl Error {
    /// A parameter with a value outside `valid` (written as the valid range, with unit).
    pub fn parameter(name: &str, value: f64, valid: &str) -> Self {
        Error::InvalidParameter {
            name: name.to_string(),
            message: format!("{name} = {value} is invalid: must be {valid}"),
        }
    }

    /// A parameter refused for a reason given in full by `message`.
    pub fn parameter_msg(name: &str, message: &str) -> Self {
        Error::InvalidParameter { name: name.to_string(), message: format!("{name}: {message}") }
    }

    /// An argument of the wrong kind: `message` in full, naming it and what goes there.
    pub fn kind(name: &str, message: String) -> Self {
        Error::InvalidType { name: name.to_string(), message }
    }
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Error::InvalidParameter { message, .. } | Error::InvalidType { message, .. } => f.write_str(message),
            Error::InvalidState(m) => write!(f, "invalid state: {m}"),
            Error::Simulation(m) => write!(f, "simulation failed: {m}"),
        }
    }
}

impl std::error::Error for Error {}
