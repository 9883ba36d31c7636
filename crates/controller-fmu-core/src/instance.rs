//! The position controller as an [`fmi2::Model`]: the [`PositionController`]'s calls,
//! nothing else. Every FMI rule that concerns a variable or a time is the variable
//! store's ([`fmi2::store`]), the same as the other FMUs' (inputs outside their declared
//! range clamped with fmi2Warning, parameters out of range refused at the call, no Real
//! returned non-finite with fmi2OK).
//!
//! The controller's own choices: the step is exact (the integral of the error in closed
//! form with the measured position held), so a tolerance is not used and the step has no
//! internal step bound; a step ending in a **non-physical state** (an error integral that
//! is not finite, or whose integral action `K_i z` is not: `PositionController::
//! non_physical`) is fmi2Discard with a message naming `z`, the instance back at the start
//! of the step, and an FMU state giving one is refused.
#![forbid(unsafe_code)]

use fmi2::codec::{Reader, Writer};
use fmi2::{FmiError, Model, Stop};
use position_controller::params::Parameters;
use position_controller::variables::Table;
use position_controller::{Inputs, Outputs, PositionController, StateRecord};

use crate::state;

/// One FMU instance: the variable store over the controller.
pub type Instance = fmi2::Store<ControllerModel>;

/// The controller as the variable store drives it.
pub struct ControllerModel {
    pub model: PositionController,
}

/// A completed step's account (the logSolver line).
pub struct ExactStep {
    pub t: f64,
}

impl std::fmt::Display for ExactStep {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "step to t = {} s: exact (closed-form integral of the error)",
            self.t
        )
    }
}

impl Model for ControllerModel {
    type Table = Table;
    type Record = StateRecord;
    type Report = ExactStep;
    const TEST_PANIC_ENV: &'static str = "CONTROLLER_FMI_TEST_PANIC";
    const STATE_MAGIC: &'static [u8; 8] = state::MAGIC;
    const STATE_VERSION: u32 = state::FORMAT_VERSION;

    fn build(params: &Parameters, inputs: &Inputs, t0: f64) -> Result<Self, FmiError> {
        let mut model = PositionController::new(*params)?;
        model.set_inputs(*inputs)?;
        model.initialize(t0);
        Ok(ControllerModel { model })
    }
    fn time(&self) -> f64 {
        self.model.time()
    }
    fn outputs(&self) -> Outputs {
        self.model.outputs()
    }
    fn calculated(&self, _vr: u32) -> Option<f64> {
        None
    }
    fn set_parameters(&mut self, params: &Parameters) -> Result<(), FmiError> {
        Ok(self.model.set_parameters(*params)?)
    }
    fn set_inputs(&mut self, inputs: &Inputs) -> Result<(), FmiError> {
        Ok(self.model.set_inputs(*inputs)?)
    }
    /// One exact step per communication step (and no internal step bound, so no step
    /// is refused for its length).
    fn step_limit(&self) -> fmi2::StepLimit {
        fmi2::StepLimit {
            steps: 1,
            name: "exact step per communication step",
        }
    }
    fn advance_to(&mut self, t_end: f64) -> Result<ExactStep, Stop> {
        self.model
            .advance_to(t_end)
            .map_err(|e| Stop::Error(e.into()))?;
        Ok(ExactStep { t: t_end })
    }
    fn non_physical(&self) -> Option<String> {
        self.model.non_physical()
    }
    fn work_summary(&self) -> String {
        "exact steps".into()
    }
    fn save(&self) -> StateRecord {
        self.model.save()
    }
    fn restore(&mut self, record: &StateRecord) -> Result<(), FmiError> {
        Ok(self.model.restore(record)?)
    }
    fn record_time(record: &StateRecord) -> f64 {
        record.t
    }
    fn record_parameters(record: &StateRecord) -> Option<Parameters> {
        Some(record.parameters)
    }
    fn write_record(record: &StateRecord, w: &mut Writer) {
        state::write_record(record, w)
    }
    fn read_record(r: &mut Reader) -> Result<StateRecord, String> {
        state::read_record(r)
    }
}
