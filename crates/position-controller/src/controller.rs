//! The controller as a co-simulation unit: its one state, the error integral `z`, advanced
//! exactly over a step with the measured position held (the reference integrated in closed
//! form, [`crate::law::reference_integral`]). The anti-windup decision is taken at the start
//! of each step, so a step that crosses the saturation limit integrates for the whole step
//! or not at all (a difference of one step's integral against continuous time). The inputs
//! are the co-simulation core's [`HeldInputs`], held over a step (the controller declares
//! no input interpolation), and saved as its [`HeldRecord`].

use cosim::{HeldInputs, HeldRecord};

use crate::law;
use crate::params::{self, Parameters};
use crate::variables::{Inputs, Outputs, VARIABLES};

/// Why the controller cannot go on: the co-simulation core's error, shared by the
/// project's models (the name kept for the controller's callers).
pub use cosim::ModelError as ControllerError;

/// Everything needed to continue a run bit for bit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StateRecord {
    pub t: f64,
    pub z: f64,
    /// The inputs as set, held (their rates always zero) and timed at `t`.
    pub inputs: HeldRecord<Inputs>,
    pub parameters: Parameters,
}

/// The controller: parameters, inputs held between calls, time and integral.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PositionController {
    p: Parameters,
    held: HeldInputs<Inputs>,
    t: f64,
    z: f64,
}

impl PositionController {
    /// A controller with these parameters (checked), the default inputs, at t = 0, z = 0.
    pub fn new(params: Parameters) -> Result<Self, ControllerError> {
        params::check(&params)?;
        Ok(PositionController {
            p: params,
            held: HeldInputs::new(&VARIABLES, Inputs::default(), 0.0)?,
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
        self.held.values()
    }

    /// Sets the inputs, held until the next call; a non-finite value is refused by name
    /// and nothing changes.
    pub fn set_inputs(&mut self, inputs: Inputs) -> Result<(), ControllerError> {
        self.held.set(inputs, self.t)?;
        Ok(())
    }

    /// Starts at time `t0` with the integral at zero.
    pub fn initialize(&mut self, t0: f64) {
        self.t = t0;
        self.z = 0.0;
        self.held.restart_at(t0);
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
        law::setpoint(&self.p, self.t, self.inputs().x_ref) - self.inputs().x_p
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
                self.inputs().x_ref * dt
            } else {
                law::reference_integral(&self.p, self.t, t_end)
            };
            self.z += ref_integral - self.inputs().x_p * dt;
        }
        self.t = t_end;
        Ok(())
    }

    /// The outputs now (the command follows the measured position at once: direct
    /// feed-through).
    pub fn outputs(&self) -> Outputs {
        let x_set = law::setpoint(&self.p, self.t, self.inputs().x_ref);
        let e = x_set - self.inputs().x_p;
        let (u, raw) = law::command(&self.p, e, self.z);
        Outputs {
            u_cmd: u,
            e,
            x_set,
            z: self.z,
            saturated: raw != u,
        }
    }

    /// Why the state is not usable, if it is not: a non-finite error integral `z`, or one
    /// whose integral action `K_i z` (and so the unsaturated command `K_p e + K_i z`) is
    /// not finite, which the saturation would hide as `+-u_max`. (The integral has no
    /// tighter bound that every legal call sequence keeps: the anti-windup decision is
    /// taken at the start of a step, and a step may be as long as the importer likes.)
    pub fn non_physical(&self) -> Option<String> {
        if !self.z.is_finite() {
            return Some(format!(
                "the error integral z = {} m s is not finite",
                self.z
            ));
        }
        let action = self.p.K_i * self.z;
        let raw = law::command(&self.p, self.error(), self.z).1;
        if !action.is_finite() || !raw.is_finite() {
            return Some(format!(
                "the error integral z = {:e} m s is beyond its limit: its integral action K_i z = {action:e} V (K_i = {:e} V/(m s)) and the unsaturated command K_p e + K_i z = {raw:e} V are not finite",
                self.z, self.p.K_i
            ));
        }
        None
    }

    /// A record from which [`PositionController::restore`] continues bit for bit.
    pub fn save(&self) -> StateRecord {
        StateRecord {
            t: self.t,
            z: self.z,
            inputs: self.held.save(self.t),
            parameters: self.p,
        }
    }

    /// Restores a saved record (parameters checked; values finite; the inputs held, their
    /// rates zero, timed at the state's time); on error nothing changes.
    pub fn restore(&mut self, rec: &StateRecord) -> Result<(), ControllerError> {
        params::check(&rec.parameters)?;
        if !rec.t.is_finite() || !rec.z.is_finite() {
            return Err(ControllerError::BadState {
                reason: "non-finite time or integral".into(),
            });
        }
        let held = HeldInputs::restore_held(&VARIABLES, &rec.inputs, rec.t)?;
        *self = PositionController {
            p: rec.parameters,
            held,
            t: rec.t,
            z: rec.z,
        };
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A controller integrating `e = x_ref - x_p` with K_p = 0 (never saturated at the
    /// start of a step) and the largest declared K_i.
    fn integrating(k_i: f64) -> PositionController {
        let p = Parameters {
            ref_mode: 0,
            K_p: 0.0,
            K_i: k_i,
            ..Parameters::default()
        };
        let mut c = PositionController::new(p).unwrap();
        c.set_inputs(Inputs {
            x_p: -10.0,
            x_ref: 10.0,
        })
        .unwrap();
        c
    }

    #[test]
    fn an_integral_whose_action_overflows_is_non_physical_by_name() {
        // e = 20 m for 1e298 s: z = 2e299 m s, finite; K_i z = 2e308 V overflows.
        let mut c = integrating(1e9);
        c.advance_to(1e298).unwrap();
        let z = c.integral();
        assert!((z - 2e299).abs() < 1e285, "{z:e}");
        // The saturation hides it: the command reads u_max.
        assert_eq!(c.outputs().u_cmd, c.parameters().u_max);
        let why = c.non_physical().expect("K_i z = inf is not physical");
        assert!(
            why.contains(&format!("error integral z = {z:e}")) && why.contains("K_i z = inf"),
            "{why}"
        );
        // The same integral with K_i = 1 is finite: physical.
        let mut c = integrating(1.0);
        c.advance_to(1e298).unwrap();
        assert_eq!(c.non_physical(), None);
        // Beyond the range of f64: z itself is not finite.
        let mut c = integrating(1.0);
        c.advance_to(1e308).unwrap();
        assert!(c.non_physical().unwrap().contains("z = inf"));
    }

    #[test]
    fn a_record_with_an_input_rate_or_an_input_time_off_the_state_is_refused() {
        let mut c = integrating(1.0);
        c.advance_to(0.5).unwrap();
        let good = c.save();
        assert_eq!(good.inputs.t, 0.5);
        let mut back = integrating(2.0);
        back.restore(&good).unwrap();
        // Equal states give equal records (held inputs are timed at the state's time).
        assert_eq!(back.save(), good);
        let mut bad = good;
        bad.inputs.rates.x_p = 1.0;
        let e = back.restore(&bad).unwrap_err().to_string();
        assert!(e.contains("dx_p/dt"), "{e}");
        let mut bad = good;
        bad.inputs.t = 0.25;
        let e = back.restore(&bad).unwrap_err().to_string();
        assert!(e.contains("t_inputs"), "{e}");
        assert_eq!(back.save(), good, "nothing changed");
    }
}
