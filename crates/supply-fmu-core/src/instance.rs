//! The supply as an [`fmi2::Model`]: the [`Supply`] model's calls, nothing else. Every
//! FMI rule that concerns a variable or a time is the variable store's ([`fmi2::store`]),
//! the same as the other FMUs': parameters and inputs stored before initialization and the
//! model built from them (checked, so an out-of-range value or a start draw the pump
//! cannot deliver is reported by name); inputs outside their declared range clamped with
//! fmi2Warning; parameters out of range refused at the call; no Real ever returned
//! non-finite with fmi2OK.
//!
//! The supply's own choice: a step that the solver cannot complete, or that ends in a
//! **non-physical state** (a pressure below vapour pressure by more than `VAPOUR_MARGIN`
//! or above `p_max`, a non-finite value), returns **fmi2Discard** with a message and the
//! instance stays at the start of the step (`fmi2LastSuccessfulTime` says so).
#![forbid(unsafe_code)]

use fmi2::codec::{Reader, Writer};
use fmi2::{FmiError, Model, Stop};
use hydraulic_supply::params::Parameters;
use hydraulic_supply::variables::Table;
use hydraulic_supply::{Inputs, Outputs, StateRecord, StepReport, Supply, SupplyError};

use crate::state;

/// One FMU instance: the variable store over the supply.
pub type Instance = fmi2::Store<SupplyModel>;

/// The supply model as the variable store drives it.
pub struct SupplyModel {
    pub model: Supply,
}

impl Model for SupplyModel {
    type Table = Table;
    type Record = StateRecord;
    type Report = StepReport;
    const TEST_PANIC_ENV: &'static str = "SUPPLY_FMI_TEST_PANIC";
    const STATE_MAGIC: &'static [u8; 8] = state::MAGIC;
    const STATE_VERSION: u32 = state::FORMAT_VERSION;

    fn build(params: &Parameters, inputs: &Inputs, t0: f64) -> Result<Self, FmiError> {
        let mut model = Supply::new(*params)?;
        model.set_inputs(*inputs)?;
        model.initialize(t0)?;
        Ok(SupplyModel { model })
    }
    fn time(&self) -> f64 {
        self.model.time()
    }
    fn outputs(&self) -> Outputs {
        self.model.outputs()
    }
    fn calculated(&self, vr: u32) -> Option<f64> {
        self.model.derived().calculated(vr)
    }
    fn set_parameters(&mut self, params: &Parameters) -> Result<(), FmiError> {
        Ok(self.model.set_parameters(*params)?)
    }
    fn set_inputs(&mut self, inputs: &Inputs) -> Result<(), FmiError> {
        Ok(self.model.set_inputs(*inputs)?)
    }
    fn step_bound(&self) -> f64 {
        self.model.step_bound()
    }
    fn step_limit(&self) -> fmi2::StepLimit {
        self.model.step_limit()
    }
    fn advance_to(&mut self, t_end: f64) -> Result<StepReport, Stop> {
        self.model.advance_to(t_end).map_err(|e| match e {
            SupplyError::Solver(e) => Stop::Failed(e.to_string()),
            e => Stop::Error(e.into()),
        })
    }
    fn non_physical(&self) -> Option<String> {
        self.model.non_physical()
    }
    fn work_summary(&self) -> String {
        let s = self.model.stats();
        format!("{} steps, {} rejected", s.steps, s.rejected)
    }
    fn output_derivative(&self, dir: &Inputs) -> Result<Outputs, FmiError> {
        Ok(self.model.output_derivative(dir))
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
