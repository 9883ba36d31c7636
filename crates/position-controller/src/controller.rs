//! The controller as a co-simulation unit: its one state, the error integral `z`, advanced
//! exactly over a step with the measured position held (the reference integrated in closed
//! form, [`crate::law::reference_integral`]). The anti-windup decision is taken at the start
//! of each step, so a step that crosses the saturation limit integrates for the whole step
//! or not at all (a difference of one step's integral against continuous time).

use crate::law;
use crate::params::{self, Parameters};
use crate::variables::{Inputs, Outputs};

/// Why the controller cannot go on: the co-simulation core's error, shared by the
/// project's models (the name kept for the controller's callers).
pub use cosim::ModelError as ControllerError;

/// Everything needed to continue a run bit for bit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StateRecord {
    pub t: f64,
    pub z: f64,
    pub inputs: Inputs,
    pub parameters: Parameters,
}

/// The controller: parameters, inputs held between calls, time and integral.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PositionController {
    p: Parameters,
    inputs: Inputs,
    t: f64,
    z: f64,
}

impl PositionController {
    /// A controller with these parameters (checked), the default inputs, at t = 0, z = 0.
    pub fn new(params: Parameters) -> Result<Self, ControllerError> {
        params::check(&params)?;
        Ok(PositionController {
            p: params,
            inputs: Inputs::default(),
            t: 0.0,
            z: 0.0,
        })
    }

    pub fn parameters(&self) -> &Parameters {
        &self.p
    }

    /// Replaces the parameters (checked; on error nothing changes); the state is kept.
    pub fn set_parameters(&mut self, params: Parameters) -> Result<(), ControllerError> {
        params::check(&params)?;
        self.p = params;
        Ok(())
    }

    pub fn inputs(&self) -> Inputs {
        self.inputs
    }

    /// Sets the inputs, held until the next call; a non-finite value is refused by name.
    pub fn set_inputs(&mut self, inputs: Inputs) -> Result<(), ControllerError> {
        for (name, value) in inputs.named() {
            if !value.is_finite() {
                return Err(ControllerError::NonFiniteInput { name, value });
            }
        }
        self.inputs = inputs;
        Ok(())
    }

    /// Starts at time `t0` with the integral at zero.
    pub fn initialize(&mut self, t0: f64) {
        self.t = t0;
        self.z = 0.0;
    }

    pub fn time(&self) -> f64 {
        self.t
    }

    /// The error integral.
    pub fn integral(&self) -> f64 {
        self.z
    }

    /// The error now.
    pub fn error(&self) -> f64 {
        law::setpoint(&self.p, self.t, self.inputs.x_ref) - self.inputs.x_p
    }

    /// Advances to `t_end` (not before the current time) with the inputs held, exactly.
    pub fn advance_to(&mut self, t_end: f64) -> Result<(), ControllerError> {
        if !(t_end.is_finite() && t_end >= self.t) {
            return Err(ControllerError::BadState {
                reason: format!("cannot advance from t = {} s to t = {t_end} s", self.t),
            });
        }
        if law::integrating(&self.p, self.error(), self.z) {
            let dt = t_end - self.t;
            let ref_integral = if self.p.ref_mode == 0 {
                self.inputs.x_ref * dt
            } else {
                law::reference_integral(&self.p, self.t, t_end)
            };
            self.z += ref_integral - self.inputs.x_p * dt;
        }
        self.t = t_end;
        Ok(())
    }

    /// The outputs now (the command follows the measured position at once: direct
    /// feed-through).
    pub fn outputs(&self) -> Outputs {
        let x_set = law::setpoint(&self.p, self.t, self.inputs.x_ref);
        let e = x_set - self.inputs.x_p;
        let (u, raw) = law::command(&self.p, e, self.z);
        Outputs {
            u_cmd: u,
            e,
            x_set,
            z: self.z,
            saturated: raw != u,
        }
    }

    /// Why the state is not usable, if it is not (a non-finite integral).
    pub fn non_physical(&self) -> Option<String> {
        (!self.z.is_finite()).then(|| format!("the error integral z = {} is not finite", self.z))
    }

    /// A record from which [`PositionController::restore`] continues bit for bit.
    pub fn save(&self) -> StateRecord {
        StateRecord {
            t: self.t,
            z: self.z,
            inputs: self.inputs,
            parameters: self.p,
        }
    }

    /// Restores a saved record (parameters checked, values finite); on error nothing changes.
    pub fn restore(&mut self, rec: &StateRecord) -> Result<(), ControllerError> {
        params::check(&rec.parameters)?;
        if !rec.t.is_finite() || !rec.z.is_finite() {
            return Err(ControllerError::BadState {
                reason: "non-finite time or integral".into(),
            });
        }
        let mut next = PositionController {
            p: rec.parameters,
            inputs: self.inputs,
            t: rec.t,
            z: rec.z,
        };
        next.set_inputs(rec.inputs)?;
        *self = next;
        Ok(())
    }
}
