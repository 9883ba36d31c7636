//! What an FMU's model supplies to the variable store ([`crate::store::Store`]): the
//! [`Model`] trait. The store does everything else: value-reference lookup, causality
//! dispatch, the per-variable rules, the input clamping policy, the experiment set-up,
//! DoStep's time checks and up-front work bound, the step's outcome, FMU states and
//! their common byte form. See the crate documentation for a minimal FMU.

use std::fmt::{Debug, Display};

use md_types::{InputValues, VariableTable};

use crate::codec::{Reader, Writer};
use crate::slave::FmiError;

/// The model's parameter type (generated from its XML).
pub type Params<M> = <<M as Model>::Table as VariableTable>::Parameters;
/// The model's input type (generated from its XML); it also carries input derivatives.
pub type Inputs<M> = <<M as Model>::Table as VariableTable>::Inputs;
/// The model's output type (generated from its XML).
pub type Outputs<M> = <<M as Model>::Table as VariableTable>::Outputs;

/// Why a step did not complete.
#[derive(Debug, Clone, PartialEq)]
pub enum Stop {
    /// The solver could not complete the step (fmi2Discard with this reason); the model
    /// holds its last accepted point.
    Failed(String),
    /// Anything else (fmi2Error).
    Error(FmiError),
}

/// One FMU's model as the variable store drives it. Everything is safe Rust; the store
/// calls these methods only after its own checks (a value reaching [`Model::set_inputs`]
/// is finite and within its declared range; parameters are finite and in range, their
/// relations are the model's to check).
pub trait Model: Sized {
    /// The model description as a type (md-codegen's generated `Table`): GUID, variables,
    /// capabilities, the parameter, input and output types.
    type Table: VariableTable;
    /// What [`Model::save`] records: everything needed to continue bit for bit.
    type Record: Clone + PartialEq + Debug;
    /// A completed step's account of the solver's work (its `Display` is the logSolver
    /// line).
    type Report: Display;

    /// The environment variable of the FMI layer's panic test hook (see [`crate::glue`]).
    const TEST_PANIC_ENV: &'static str;
    /// The FMU-state byte format's magic (8 bytes, the FMU's own) and version.
    const STATE_MAGIC: &'static [u8; 8];
    const STATE_VERSION: u32;
    /// After a solver failure inside a step: `true` leaves the model at its last accepted
    /// internal time (fmi2LastSuccessfulTime says which) if that point is physical;
    /// `false` (and always when it is not physical) puts it back at the start of the step.
    const KEEP_PARTIAL_STEP: bool = false;

    /// The model from these parameters (checked by the model, the error naming what is
    /// wrong) and inputs, initialized at `t0`. Called at instantiation with the defaults,
    /// and whenever initialization needs the model after parameters or inputs changed.
    fn build(params: &Params<Self>, inputs: &Inputs<Self>, t0: f64) -> Result<Self, FmiError>;
    /// The model's time.
    fn time(&self) -> f64;
    /// The outputs now (with direct feed-through of the current inputs).
    fn outputs(&self) -> Outputs<Self>;
    /// The calculated parameter with value reference `vr`.
    fn calculated(&self, vr: u32) -> Option<f64>;
    /// New parameters during the run (only tunable ones have changed).
    fn set_parameters(&mut self, params: &Params<Self>) -> Result<(), FmiError>;
    /// New inputs at the current time (held, or extrapolated with derivatives set after).
    fn set_inputs(&mut self, inputs: &Inputs<Self>) -> Result<(), FmiError>;
    /// The input derivatives in use (models that cannot interpolate: none).
    fn input_derivatives(&self) -> Inputs<Self> {
        <Inputs<Self> as InputValues>::ZERO
    }
    /// First-order input derivatives from the current time on (called only when the
    /// table declares `canInterpolateInputs = true`).
    fn set_input_derivatives(&mut self, _du: &Inputs<Self>) -> Result<(), FmiError> {
        Err(FmiError(
            "input derivatives are not supported by this model".into(),
        ))
    }
    /// With input derivatives in use: the warning for each input whose extrapolation leaves
    /// its declared range within the step from the model's time to `t_end` (the model
    /// clamps it there, as the store clamps a value set outside its range), if any; the
    /// step then returns fmi2Warning with it (once: a later step starts outside).
    fn inputs_leaving_range(&self, _t_end: f64) -> Option<String> {
        None
    }
    /// The bound on the solver's internal step in force (s; infinite when unbounded).
    fn step_bound(&self) -> f64 {
        f64::INFINITY
    }
    /// The most internal steps one [`Model::advance_to`] can take before its solver stops
    /// it (the integrator's [`cosim::Stepper::step_limit`], so the one rule with the limits
    /// a run is stopped at: `ode::MAX_STEPS_PER_CALL`, or the lower
    /// `ode::MAX_DIFFERENCED_STEPS_PER_CALL` when every step forms its Jacobian by
    /// differences); a step that needs more at [`Model::step_bound`] is discarded before it
    /// starts, with a message naming the limit.
    fn step_limit(&self) -> cosim::StepLimit;
    /// Advances to `t_end` with the inputs as set.
    fn advance_to(&mut self, t_end: f64) -> Result<Self::Report, Stop>;
    /// Why the current state is not physical, if it is not (a step ending there is
    /// discarded back to its start; an FMU state giving it is refused). The store checks
    /// the outputs' finiteness itself.
    fn non_physical(&self) -> Option<String> {
        None
    }
    /// After a completed step of size `h`: a warning for the importer, if any (e.g. the
    /// signature of an unstable coupling).
    fn after_step(&mut self, _h: f64) -> Option<String> {
        None
    }
    /// The solver's cumulative work for the Terminate line, e.g. "12 steps, 0 rejected".
    fn work_summary(&self) -> String;
    /// The outputs' directional derivative along the input direction `dir` (a value per
    /// input, zero for the inputs not in the call), the state held: `(dh/du) dir`, the
    /// instantaneous feed-through at the current point (called only when the table
    /// declares `providesDirectionalDerivative = true`; the store picks the requested
    /// outputs and checks the call).
    fn output_derivative(&self, _dir: &Inputs<Self>) -> Result<Outputs<Self>, FmiError> {
        Err(FmiError(
            "directional derivatives are not provided by this model".into(),
        ))
    }

    // ---- Model Exchange (called only when the table declares `<ModelExchange>`; the
    // vectors have the length of its list of states, in that order) ----

    /// Sets the model's time (the inputs are held at their values as set).
    fn set_time(&mut self, _t: f64) -> Result<(), FmiError> {
        Err(crate::slave::no_model_exchange())
    }
    /// The continuous states.
    fn continuous_states(&self, _x: &mut [f64]) {}
    /// Sets the continuous states (the store has checked that each is finite); the model
    /// checks what it can (it keeps nothing on error).
    fn set_continuous_states(&mut self, _x: &[f64]) -> Result<(), FmiError> {
        Err(crate::slave::no_model_exchange())
    }
    /// The states' time derivatives at the current time, states and inputs.
    fn state_derivatives(&self, _dx: &mut [f64]) {}
    /// The event indicators (their number is the table's `numberOfEventIndicators`).
    fn event_indicators(&self, _z: &mut [f64]) {}
    /// The derivatives' directional derivative `(df/dx) dx + (df/du) du` at the current
    /// point (called only when `<ModelExchange>` declares `providesDirectionalDerivative`).
    fn state_derivative_derivative(
        &self,
        _dx: &[f64],
        _du: &Inputs<Self>,
        _out: &mut [f64],
    ) -> Result<(), FmiError> {
        Err(FmiError(
            "directional derivatives of the state derivatives are not provided by this model"
                .into(),
        ))
    }

    /// A record from which [`Model::restore`] continues bit for bit.
    fn save(&self) -> Self::Record;
    /// Restores a record (on error nothing changes).
    fn restore(&mut self, record: &Self::Record) -> Result<(), FmiError>;
    /// The model time of a record.
    fn record_time(record: &Self::Record) -> f64;
    /// The parameters a record runs with, if it carries its own copy: a saved state whose
    /// model is built has them equal to the store's, and a state where they differ (a
    /// forged one) is refused.
    fn record_parameters(_record: &Self::Record) -> Option<Params<Self>> {
        None
    }
    /// Writes a record's payload (after the store's common fields).
    fn write_record(record: &Self::Record, w: &mut Writer);
    /// Reads a record's payload, every field validated as strictly as a value set
    /// through the API; the error names the field.
    fn read_record(r: &mut Reader) -> Result<Self::Record, String>;
}
