//! The servovalve as an [`fmi2::Model`]: the [`Servovalve`] model's calls, nothing else.
//!
//! Every FMI rule that concerns a variable or a time is the variable store's
//! ([`fmi2::store`]): before initialization parameters and inputs are only stored and
//! the model is built from them (checked with `params::check`, so an out-of-range value is
//! reported with its name and range) and put at its null equilibrium at the start time
//! when the importer leaves initialization mode, or reads an output or calculated
//! parameter during it; inputs outside their declared range are clamped with fmi2Warning;
//! parameters out of range are refused at the call; DoStep's time checks are relative to
//! the time, not the step. After initialization, inputs go to the model at once (the port
//! flows follow the port pressures directly).
//!
//! The valve's own choices: input interpolation to first order
//! (`canInterpolateInputs = true`); directional derivatives from the analytic tangent pass
//! of `valve::jacobian` (`providesDirectionalDerivative = true`: the outputs' partial
//! derivatives with respect to the inputs at the current point, the state held); after a
//! solver failure inside a step the valve stays at its last accepted internal time
//! (`KEEP_PARTIAL_STEP`); after each step the coupling monitor (`valve::monitor`) watches
//! the port pressure inputs and warns of an unstable explicit coupling.
//!
//! Model Exchange (`servovalve::valve::me`): the full set of 16 continuous states (the
//! states of effects that are off stay constant), their derivatives and the state
//! Jacobian's directional derivatives from the analytic Jacobian, six event indicators
//! (spool stops, flapper at the nozzles, current limit).
#![forbid(unsafe_code)]

use fmi2::codec::{Reader, Writer};
use fmi2::{FmiError, Model, Stop};
use servovalve::params::Parameters;
use servovalve::solver::StepReport;
use servovalve::valve::{Inputs, ModelError, Outputs, Servovalve, StateRecord};
use servovalve::variables::Table;

use crate::state;

/// One FMU instance: the variable store over the valve.
pub type Instance = fmi2::Store<Valve>;

/// The servovalve model, as the variable store drives it.
pub struct Valve(pub Servovalve);

impl Model for Valve {
    type Table = Table;
    type Record = StateRecord;
    type Report = StepReport;
    const TEST_PANIC_ENV: &'static str = "SERVOVALVE_FMI_TEST_PANIC";
    const STATE_MAGIC: &'static [u8; 8] = state::MAGIC;
    const STATE_VERSION: u32 = state::FORMAT_VERSION;
    const KEEP_PARTIAL_STEP: bool = true;

    fn build(params: &Parameters, inputs: &Inputs, t0: f64) -> Result<Self, FmiError> {
        let mut model = Servovalve::new(*params)?;
        model.set_inputs(*inputs)?;
        model.initialize(t0);
        Ok(Valve(model))
    }
    fn time(&self) -> f64 {
        self.0.time()
    }
    fn outputs(&self) -> Outputs {
        self.0.outputs()
    }
    fn calculated(&self, vr: u32) -> Option<f64> {
        self.0.derived().calculated(vr)
    }
    fn set_parameters(&mut self, params: &Parameters) -> Result<(), FmiError> {
        Ok(self.0.set_parameters(*params)?)
    }
    fn set_inputs(&mut self, inputs: &Inputs) -> Result<(), FmiError> {
        Ok(self.0.set_inputs(*inputs)?)
    }
    fn input_derivatives(&self) -> Inputs {
        self.0.input_derivatives()
    }
    fn set_input_derivatives(&mut self, du: &Inputs) -> Result<(), FmiError> {
        Ok(self.0.set_input_derivatives(du)?)
    }
    fn inputs_leaving_range(&self, t_end: f64) -> Option<String> {
        self.0.held_inputs().leaving_range(self.0.time(), t_end)
    }
    fn step_bound(&self) -> f64 {
        self.0.step_bound()
    }
    fn step_limit(&self) -> fmi2::StepLimit {
        self.0.step_limit()
    }
    fn output_derivative(&self, dir: &Inputs) -> Result<Outputs, FmiError> {
        Ok(self.0.output_derivative(dir))
    }
    fn advance_to(&mut self, t_end: f64) -> Result<StepReport, Stop> {
        self.0.advance_to(t_end).map_err(|e| match e {
            ModelError::Solver(e) => Stop::Failed(e.to_string()),
            e => Stop::Error(e.into()),
        })
    }
    fn non_physical(&self) -> Option<String> {
        self.0.non_physical()
    }
    fn after_step(&mut self, h: f64) -> Option<String> {
        self.0.after_step(h)
    }
    fn work_summary(&self) -> String {
        let s = self.0.stats();
        format!("{} steps, {} rejected", s.steps, s.rejected)
    }
    fn set_time(&mut self, t: f64) -> Result<(), FmiError> {
        self.0.set_time(t);
        Ok(())
    }
    fn continuous_states(&self, x: &mut [f64]) {
        x.copy_from_slice(&self.0.full_state());
    }
    fn set_continuous_states(&mut self, x: &[f64]) -> Result<(), FmiError> {
        self.0.set_full_state(x);
        Ok(())
    }
    fn state_derivatives(&self, dx: &mut [f64]) {
        dx.copy_from_slice(&self.0.full_derivatives());
    }
    fn event_indicators(&self, z: &mut [f64]) {
        z.copy_from_slice(&self.0.event_indicators());
    }
    fn state_derivative_derivative(
        &self,
        dx: &[f64],
        du: &Inputs,
        out: &mut [f64],
    ) -> Result<(), FmiError> {
        out.copy_from_slice(&self.0.full_derivative_derivative(dx, du));
        Ok(())
    }
    fn save(&self) -> StateRecord {
        self.0.save()
    }
    fn restore(&mut self, record: &StateRecord) -> Result<(), FmiError> {
        Ok(self.0.restore(record)?)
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
