//! What a model provides to the FMI layer: the [`Slave`] trait, and the small types its
//! methods exchange with the layer.

use std::path::PathBuf;

use crate::state_machine::State;

/// An error to report with `fmi2Error`; the text names what is wrong.
#[derive(Debug, Clone, PartialEq)]
pub struct FmiError(pub String);

impl<E: std::fmt::Display> From<E> for FmiError {
    fn from(e: E) -> Self {
        FmiError(e.to_string())
    }
}

/// The error of a Model Exchange call to an FMU that declares co-simulation only.
pub fn no_model_exchange() -> FmiError {
    FmiError(
        "this FMU supports co-simulation only (its model description declares no <ModelExchange>)"
            .into(),
    )
}

/// How a successful call ended.
#[derive(Debug, Clone, PartialEq)]
pub enum Done {
    /// `fmi2OK`.
    Ok,
    /// `fmi2Warning`: done, with something the importer should know (logged by the layer).
    Warning(String),
    /// `fmi2Discard`: not done (a step the slave could not complete, a status it cannot
    /// give); the reason is logged by the layer.
    Discard(String),
}

/// What `fmi2SetupExperiment` said.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Experiment {
    pub start: f64,
    pub stop: Option<f64>,
    pub tolerance: Option<f64>,
}

impl Default for Experiment {
    fn default() -> Self {
        Experiment {
            start: 0.0,
            stop: None,
            tolerance: None,
        }
    }
}

impl Experiment {
    /// The experiment, checked: finite start, and a stop time (if any) finite and not before
    /// the start; a tolerance (if any) finite and positive.
    pub fn checked(
        tolerance: Option<f64>,
        start: f64,
        stop: Option<f64>,
    ) -> Result<Experiment, FmiError> {
        if !start.is_finite() {
            return Err(FmiError(format!("startTime = {start} is not finite")));
        }
        if let Some(stop) = stop {
            if !stop.is_finite() || stop < start {
                return Err(FmiError(format!(
                    "stopTime = {stop} must be finite and not before startTime = {start}"
                )));
            }
        }
        if let Some(tol) = tolerance {
            if !tol.is_finite() || tol <= 0.0 {
                return Err(FmiError(format!(
                    "tolerance = {tol} must be finite and positive"
                )));
            }
        }
        Ok(Experiment {
            start,
            stop,
            tolerance,
        })
    }
}

/// One FMU instance's model, in safe Rust. The layer calls these methods only in the states
/// the call table allows; `state` is passed where a per-variable rule depends on it.
pub trait Slave: Sized {
    /// The model description's GUID (fmi2Instantiate refuses any other).
    const GUID: &'static str;
    /// The environment variable of the panic test hook (see [`crate::glue`]).
    const TEST_PANIC_ENV: &'static str;
    /// A saved instance state (`fmi2GetFMUstate`).
    type Snapshot;

    /// A fresh instance: default parameters and inputs, start time 0.
    fn instantiate(resources: Option<PathBuf>) -> Result<Self, FmiError>;
    /// The resource folder given at instantiation (kept over fmi2Reset).
    fn resources(&self) -> Option<PathBuf>;
    /// `fmi2SetupExperiment`, already checked by [`Experiment::checked`].
    fn setup_experiment(&mut self, e: Experiment) -> Result<Done, FmiError>;
    fn enter_initialization(&mut self) -> Result<Done, FmiError>;
    /// Leaves initialization: the model is complete and consistent at the start time.
    fn exit_initialization(&mut self) -> Result<Done, FmiError>;
    /// `fmi2Terminate`; the text is logged (category logEvents).
    fn terminate(&mut self) -> String;
    /// The instance's time.
    fn time(&self) -> f64;
    /// The end of the last completed step (`fmi2LastSuccessfulTime`).
    fn last_successful_time(&self) -> f64;

    fn get_real(&mut self, state: State, vrs: &[u32], out: &mut [f64]) -> Result<(), FmiError>;
    fn get_integer(&mut self, state: State, vrs: &[u32], out: &mut [i32]) -> Result<(), FmiError>;
    fn get_boolean(&mut self, state: State, vrs: &[u32], out: &mut [bool]) -> Result<(), FmiError>;
    fn set_real(&mut self, state: State, vrs: &[u32], values: &[f64]) -> Result<Done, FmiError>;
    fn set_integer(&mut self, state: State, vrs: &[u32], values: &[i32]) -> Result<Done, FmiError>;
    fn set_boolean(&mut self, state: State, vrs: &[u32], values: &[bool])
        -> Result<Done, FmiError>;
    /// The error for a String access to `vr` (the project's FMUs have no String variable).
    fn string_variable(&self, vr: u32) -> FmiError;

    /// `fmi2DoStep` from `t` (checked by the slave to be its time) by `h`.
    fn do_step(&mut self, t: f64, h: f64) -> Result<Done, FmiError>;
    /// After a completed step, a one-line account of the solver's work (logSolver).
    fn step_log(&self) -> String;

    /// `fmi2GetDirectionalDerivative`: `dv_unknown = J dv_known` for the listed unknowns
    /// (outputs) and knowns (inputs).
    fn directional_derivative(
        &mut self,
        _state: State,
        _unknown: &[u32],
        _known: &[u32],
        _dv_known: &[f64],
        _dv_unknown: &mut [f64],
    ) -> Result<Done, FmiError> {
        Err(FmiError(
            "not provided by this FMU (providesDirectionalDerivative = false)".into(),
        ))
    }

    /// `fmi2SetRealInputDerivatives`.
    fn set_input_derivatives(
        &mut self,
        _state: State,
        _vrs: &[u32],
        _order: &[i32],
        _values: &[f64],
    ) -> Result<Done, FmiError> {
        Err(FmiError(
            "input derivatives are not supported (canInterpolateInputs = false)".into(),
        ))
    }

    // ---- Model Exchange (section 3 of the standard) ----------------------------------

    /// Whether the model description declares `<ModelExchange>` (fmi2Instantiate accepts
    /// `fmi2ModelExchange` only then).
    fn supports_model_exchange() -> bool {
        false
    }
    /// Tells a fresh (or reset) instance which interface it serves.
    fn set_model_exchange(&mut self, _on: bool) {}
    /// The number of continuous states and of event indicators (Model Exchange).
    fn model_exchange_sizes(&self) -> (usize, usize) {
        (0, 0)
    }
    /// `fmi2SetTime`.
    fn set_time(&mut self, _t: f64) -> Result<Done, FmiError> {
        Err(no_model_exchange())
    }
    /// `fmi2SetContinuousStates` (`x` has the declared length).
    fn set_continuous_states(&mut self, _x: &[f64]) -> Result<Done, FmiError> {
        Err(no_model_exchange())
    }
    /// `fmi2GetContinuousStates`.
    fn continuous_states(&mut self, _state: State, _x: &mut [f64]) -> Result<Done, FmiError> {
        Err(no_model_exchange())
    }
    /// `fmi2GetDerivatives`.
    fn derivatives(&mut self, _state: State, _dx: &mut [f64]) -> Result<Done, FmiError> {
        Err(no_model_exchange())
    }
    /// `fmi2GetEventIndicators`.
    fn event_indicators(&mut self, _state: State, _z: &mut [f64]) -> Result<Done, FmiError> {
        Err(no_model_exchange())
    }
    /// `fmi2GetNominalsOfContinuousStates`.
    fn nominals(&self, _out: &mut [f64]) -> Result<Done, FmiError> {
        Err(no_model_exchange())
    }
    /// `fmi2CompletedIntegratorStep`: `(outcome, enterEventMode, terminateSimulation)`.
    fn completed_integrator_step(&mut self) -> Result<(Done, bool, bool), FmiError> {
        Err(no_model_exchange())
    }

    /// Everything needed to continue from here, with the state-machine state `mode`.
    fn snapshot(&self, mode: State) -> Self::Snapshot;
    /// Restores a snapshot (on error nothing changes); returns its state-machine state.
    fn restore(&mut self, s: &Self::Snapshot) -> Result<State, FmiError>;
    /// The byte form of a snapshot.
    fn serialize(s: &Self::Snapshot) -> Vec<u8>;
    /// A snapshot from its byte form, checked as strictly as values set through the API;
    /// the error says what is wrong.
    fn deserialize(bytes: &[u8]) -> Result<Self::Snapshot, String>;
}
