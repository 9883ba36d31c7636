//! The cylinder as an [`fmi2::Model`]: the [`Cylinder`] model's calls and its coupling
//! monitor, nothing else. Every FMI rule that concerns a variable or a time is the
//! variable store's ([`fmi2::store`]), the same as the servovalve FMU's: parameters and
//! inputs stored before initialization and the model built from them (checked, so an
//! out-of-range value or an impossible initial balance is reported by name); inputs
//! outside their declared range clamped with fmi2Warning; parameters out of range refused
//! at the call; no Real ever returned non-finite with fmi2OK.
//!
//! The cylinder's own choices:
//! - A step that the solver cannot complete, or that ends in a **non-physical state** (a
//!   chamber pressure below vapour pressure by more than `VAPOUR_MARGIN` or above `p_max`,
//!   a crushed chamber, a non-finite value), returns **fmi2Discard** with a message; the
//!   instance stays at the start of the step (`fmi2LastSuccessfulTime` says so). This is
//!   how an unstable explicit coupling shows itself to the importer, never as fmi2OK.
//! - A completed step whose chamber pressures show the signature of an unstable explicit
//!   coupling (the change over a step alternating in sign and growing for several steps:
//!   `cylinder::monitor`) returns **fmi2Warning** naming the port, with an estimate of the
//!   step it would need, and the advice to use TLM ports. The monitor is part of the FMU
//!   state.
//! - Input interpolation to first order (`canInterpolateInputs = true`,
//!   fmi2SetRealInputDerivatives with order 1): `u(t) = u + du (t - t_c)` from the
//!   communication point `t_c` at which the derivative was set, in the right-hand side
//!   and in the port flows' feed-through, until the input is set again
//!   (`Cylinder::set_input_derivatives`); an extrapolated input is clamped into its
//!   declared range (so a TLM impedance stays at or above its minimum).
//! - Directional derivatives (`providesDirectionalDerivative = true`): the outputs'
//!   partial derivatives with respect to the inputs at the current point, the state held.
//!   The chamber pressures are states, so their derivatives are zero; the port flows
//!   `q_A_tlm`, `q_B_tlm` are the feed-through (`Cylinder::output_derivative`).
#![forbid(unsafe_code)]

use cylinder::monitor::{CouplingMonitor, StepSample};
use cylinder::params::{Parameters, PortMode};
use cylinder::variables::Table;
use cylinder::{Cylinder, CylinderError, Inputs, Outputs, StepReport};
use fmi2::codec::{Reader, Writer};
use fmi2::{FmiError, Model, Stop};

use crate::state::{self, Record};

/// One FMU instance: the variable store over the cylinder.
pub type Instance = fmi2::Store<CylinderModel>;

/// The cylinder model and the monitor of its coupling, as the variable store drives them.
pub struct CylinderModel {
    pub model: Cylinder,
    pub monitor: CouplingMonitor,
}

impl Model for CylinderModel {
    type Table = Table;
    type Record = Record;
    type Report = StepReport;
    const TEST_PANIC_ENV: &'static str = "CYLINDER_FMI_TEST_PANIC";
    const STATE_MAGIC: &'static [u8; 8] = state::MAGIC;
    const STATE_VERSION: u32 = state::FORMAT_VERSION;

    fn build(params: &Parameters, inputs: &Inputs, t0: f64) -> Result<Self, FmiError> {
        let mut model = Cylinder::new(*params)?;
        model.set_inputs(*inputs)?;
        model.initialize(t0)?;
        let x = model.state();
        let monitor = CouplingMonitor::new([x[2], x[3]]);
        Ok(CylinderModel { model, monitor })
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
    fn input_derivatives(&self) -> Inputs {
        self.model.input_derivatives()
    }
    fn set_input_derivatives(&mut self, du: &Inputs) -> Result<(), FmiError> {
        Ok(self.model.set_input_derivatives(du)?)
    }
    fn inputs_leaving_range(&self, t_end: f64) -> Option<String> {
        self.model
            .held_inputs()
            .leaving_range(self.model.time(), t_end)
    }
    fn step_bound(&self) -> f64 {
        self.model.step_bound()
    }
    fn step_limit(&self) -> fmi2::StepLimit {
        self.model.step_limit()
    }
    fn output_derivative(&self, dir: &Inputs) -> Result<Outputs, FmiError> {
        Ok(self.model.output_derivative(dir))
    }
    fn advance_to(&mut self, t_end: f64) -> Result<StepReport, Stop> {
        self.model.advance_to(t_end).map_err(|e| match e {
            CylinderError::Solver(e) => Stop::Failed(e.to_string()),
            e => Stop::Error(e.into()),
        })
    }
    fn non_physical(&self) -> Option<String> {
        self.model.non_physical()
    }
    /// The coupling monitor's verdict on the step's chamber pressures (and inflows, in
    /// the flow-port mode).
    fn after_step(&mut self, h: f64) -> Option<String> {
        let e = self.model.evaluate();
        let flows = self.model.derived().port_mode == PortMode::Flow;
        let samples = [
            StepSample {
                p: e.p_A,
                q_in: flows.then_some(e.q_in_A),
                volume: e.V_A,
            },
            StepSample {
                p: e.p_B,
                q_in: flows.then_some(e.q_in_B),
                volume: e.V_B,
            },
        ];
        self.monitor
            .observe(samples, self.model.parameters().beta, h)
    }
    fn work_summary(&self) -> String {
        let s = self.model.stats();
        format!("{} steps, {} rejected", s.steps, s.rejected)
    }
    fn save(&self) -> Record {
        Record {
            model: self.model.save(),
            monitor: self.monitor,
        }
    }
    fn restore(&mut self, record: &Record) -> Result<(), FmiError> {
        self.model.restore(&record.model)?;
        self.monitor = record.monitor;
        Ok(())
    }
    fn record_time(record: &Record) -> f64 {
        record.model.t
    }
    fn record_parameters(record: &Record) -> Option<Parameters> {
        Some(record.model.parameters)
    }
    fn write_record(record: &Record, w: &mut Writer) {
        state::write_record(record, w)
    }
    fn read_record(r: &mut Reader) -> Result<Record, String> {
        state::read_record(r)
    }
}
