//! The servovalve assembled from the bond-graph elements (API skeleton; implementation in
//! progress).

use crate::params::{self, Derived, ParamError, Parameters};
use crate::solver::{Rodas4, SolverError, SolverStats, StepReport, N_MAX};

/// The FMU's inputs (SI units, absolute pressures).
#[allow(non_snake_case)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Inputs {
    pub u_cmd: f64,
    pub i_in: f64,
    pub p_S: f64,
    pub p_T: f64,
    pub p_A: f64,
    pub p_B: f64,
}

impl Default for Inputs {
    /// The start values of modelDescription.xml.
    fn default() -> Self {
        todo!()
    }
}

/// Everything the model reports at the current time (SI units).
#[allow(non_snake_case)]
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Outputs {
    pub q_A: f64,
    pub q_B: f64,
    pub q_S: f64,
    pub q_T: f64,
    pub x_s: f64,
    pub x_s_rel: f64,
    pub theta_f: f64,
    pub x_f: f64,
    pub p_L: f64,
    pub p_R: f64,
    pub p_E: f64,
    pub i_tm: f64,
    pub F_flow: f64,
    pub cavitation: bool,
    pub flapper_contact: bool,
    pub spool_contact: bool,
}

/// Why the model cannot go on.
#[derive(Debug, Clone, PartialEq)]
pub enum ModelError {
    Parameter(ParamError),
    /// An input that is NaN or infinite; names the input.
    NonFiniteInput { name: &'static str, value: f64 },
    Solver(SolverError),
}

/// Everything needed to continue a run bit for bit (for fmi2Get/SetFMUstate).
#[derive(Debug, Clone, PartialEq)]
pub struct StateRecord {
    pub t: f64,
    pub x: [f64; N_MAX],
    pub inputs: Inputs,
    pub parameters: Parameters,
    pub h_next: f64,
    pub stats: SolverStats,
}

/// The servovalve: parameters, inputs, state and solver.
#[derive(Debug, Clone)]
pub struct Servovalve {
    params: Parameters,
    derived: Derived,
    inputs: Inputs,
    t: f64,
    x: [f64; N_MAX],
    solver: Rodas4,
}

impl Servovalve {
    /// A valve with these parameters (checked), the default inputs, and the null
    /// equilibrium state at t = 0.
    pub fn new(params: Parameters) -> Result<Self, ModelError> { let _ = (params::check(&params), params); todo!() }
    pub fn parameters(&self) -> &Parameters { &self.params }
    pub fn derived(&self) -> &Derived { &self.derived }
    /// Replaces the parameters (checked; the state is kept).
    pub fn set_parameters(&mut self, params: Parameters) -> Result<(), ModelError> { let _ = params; todo!() }
    pub fn inputs(&self) -> Inputs { self.inputs }
    /// Sets the inputs, held until the next call; a non-finite input is refused by name.
    pub fn set_inputs(&mut self, inputs: Inputs) -> Result<(), ModelError> { let _ = inputs; todo!() }
    /// Puts the state at the null equilibrium for the current inputs and parameters, at t0.
    pub fn initialize(&mut self, t0: f64) { let _ = t0; todo!() }
    pub fn time(&self) -> f64 { self.t }
    /// Advances to t_end with the inputs held. On error, the state is the last accepted one.
    pub fn advance_to(&mut self, t_end: f64) -> Result<StepReport, ModelError> { let _ = t_end; todo!() }
    /// The outputs at the current time and inputs.
    pub fn outputs(&self) -> Outputs { todo!() }
    /// The solver's cumulative counters.
    pub fn stats(&self) -> SolverStats { self.solver.stats() }
    pub fn save(&self) -> StateRecord { todo!() }
    pub fn restore(&mut self, rec: &StateRecord) -> Result<(), ModelError> { let _ = rec; todo!() }
}

/// Steady blocked-port leakage at a held spool position (quasi-static leakage test).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Leakage {
    /// Flow through the four metering orifices to tank (m^3/s).
    pub q_spool: f64,
    /// Pilot-stage flow to tank (m^3/s).
    pub q_pilot: f64,
    /// Total flow to tank, q_spool + q_pilot (m^3/s).
    pub q_total: f64,
    /// Port pressures at which q_A = q_B = 0 (Pa, absolute).
    pub p_A: f64,
    pub p_B: f64,
}

/// Blocked-port leakage at spool position `x_s`, supply `p_S`, tank `p_T` (absolute Pa).
#[allow(non_snake_case)]
pub fn blocked_port_leakage(params: &Parameters, x_s: f64, p_S: f64, p_T: f64) -> Result<Leakage, ModelError> {
    let _ = (params, x_s, p_S, p_T);
    todo!()
}
