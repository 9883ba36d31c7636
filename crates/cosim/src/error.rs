//! Why a model cannot go on: one error for the four models, and the parameter error it
//! carries.

use ode::SolverError;

/// A parameter set that a model cannot run with.
#[derive(Debug, Clone, PartialEq)]
pub enum ParamError {
    /// A value outside its declared range (or not finite).
    OutOfRange {
        name: &'static str,
        value: f64,
        min: f64,
        max: f64,
    },
    /// A relation between parameters does not hold.
    Inconsistent { names: &'static str, reason: String },
}

impl std::fmt::Display for ParamError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ParamError::OutOfRange {
                name,
                value,
                min,
                max,
            } => write!(
                f,
                "parameter {name} = {value:e} is outside its allowed range [{min:e}, {max:e}]"
            ),
            ParamError::Inconsistent { names, reason } => write!(f, "parameters {names}: {reason}"),
        }
    }
}

impl std::error::Error for ParamError {}

/// Why a model cannot go on.
#[derive(Debug, Clone, PartialEq)]
pub enum ModelError {
    /// The parameter set failed its checks.
    Parameter(ParamError),
    /// An input (or an input derivative) is NaN or infinite.
    NonFiniteInput { name: &'static str, value: f64 },
    /// An input outside what the equations accept (e.g. a negative TLM impedance).
    BadInput { name: &'static str, reason: String },
    /// The initial state asked for is not physical or does not exist.
    Initial(String),
    /// The integrator failed; the state is the last accepted one.
    Solver(SolverError),
    /// A state record that does not fit this model.
    BadState { reason: String },
}

impl std::fmt::Display for ModelError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ModelError::Parameter(e) => e.fmt(f),
            ModelError::NonFiniteInput { name, value } => {
                write!(f, "input {name} is not finite ({value})")
            }
            ModelError::BadInput { name, reason } => write!(f, "input {name}: {reason}"),
            ModelError::Initial(s) => write!(f, "initial state: {s}"),
            ModelError::Solver(e) => write!(f, "solver failure: {e}"),
            ModelError::BadState { reason } => write!(f, "invalid model state: {reason}"),
        }
    }
}

impl std::error::Error for ModelError {}

impl From<ParamError> for ModelError {
    fn from(e: ParamError) -> Self {
        ModelError::Parameter(e)
    }
}

impl From<SolverError> for ModelError {
    fn from(e: SolverError) -> Self {
        ModelError::Solver(e)
    }
}
