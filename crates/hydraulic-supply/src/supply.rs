//! The supply assembled: parameters, the input held between calls (`cosim::HeldInputs`,
//! never extrapolated: the supply declares no input interpolation), the state and the
//! stiff solver (the project's Rodas4, crate `ode`, through `cosim::Stepper`).

use cosim::{HeldInputs, HeldRecord, SolverRecord, StepLimit, Stepper};
use ode::{Method, OdeSystem, SolverOptions, SolverStats, StepReport};

use crate::equations::{self, Eval, N, P_P, P_S};
use crate::params::{self, Derived, Parameters};
use crate::variables::{Inputs, Outputs, VARIABLES};

/// A pressure this far below the vapour pressure is non-physical (the chamber law cannot
/// cross `p_vap` in exact arithmetic; an overshoot of this size, or a forged state, is
/// refused).
pub const VAPOUR_MARGIN: f64 = 1e5;

/// Why the model cannot go on: the co-simulation core's error, shared by the project's
/// models (the name kept for the supply's callers).
pub use cosim::ModelError as SupplyError;

/// Everything needed to continue a run bit for bit (for fmi2Get/SetFMUstate).
#[derive(Debug, Clone, PartialEq)]
pub struct StateRecord {
    pub t: f64,
    pub x: [f64; N],
    /// The input as set, held (its rate always zero) and timed at `t`.
    pub inputs: HeldRecord<Inputs>,
    pub parameters: Parameters,
    /// The integrator's proposed next step and counters.
    pub solver: SolverRecord,
}

struct System<'a> {
    p: &'a Parameters,
    d: &'a Derived,
    held: &'a HeldInputs<Inputs>,
}

impl OdeSystem for System<'_> {
    fn dim(&self) -> usize {
        N
    }
    fn rhs(&self, t: f64, x: &[f64], dxdt: &mut [f64]) {
        let e = equations::evaluate(self.p, self.d, &self.held.at(t), x);
        equations::derivatives(self.p, self.d, &e, dxdt);
    }
    /// The input is held within a call.
    fn is_autonomous(&self) -> bool {
        self.held.is_held()
    }
}

/// Absolute-tolerance scales of the states: 10 bar, the pump's flow (at least 1 l/min).
pub fn scales(p: &Parameters) -> [f64; N] {
    [1e6, p.Q_p.max(1.0 / 60000.0), 1e6]
}

fn solver_options(p: &Parameters, d: &Derived) -> SolverOptions {
    cosim::stepper::options(p.rtol, &scales(p), d.h_max, Method::Rodas4)
}

/// The supply: parameters, input, state and solver.
#[derive(Debug, Clone)]
pub struct Supply {
    p: Parameters,
    d: Derived,
    /// The input as set, held over each step.
    held: HeldInputs<Inputs>,
    t: f64,
    x: [f64; N],
    solver: Stepper,
}

impl Supply {
    /// A supply with these parameters (checked), the default input, initialized at t = 0.
    pub fn new(params: Parameters) -> Result<Self, SupplyError> {
        let d = params::check(&params)?;
        let mut s = Supply {
            p: params,
            d,
            held: HeldInputs::new(&VARIABLES, Inputs::default(), 0.0)?,
            t: 0.0,
            x: [0.0; N],
            solver: Stepper::new(solver_options(&params, &d)),
        };
        s.initialize(0.0)?;
        Ok(s)
    }

    pub fn parameters(&self) -> &Parameters {
        &self.p
    }

    pub fn derived(&self) -> &Derived {
        &self.d
    }

    /// Replaces the parameters (checked; on error nothing changes); the state is kept.
    pub fn set_parameters(&mut self, params: Parameters) -> Result<(), SupplyError> {
        let d = params::check(&params)?;
        self.p = params;
        self.d = d;
        self.solver.set_options(solver_options(&self.p, &self.d));
        Ok(())
    }

    pub fn inputs(&self) -> Inputs {
        self.held.values()
    }

    /// Sets the input, held until the next call; a non-finite value is refused by name and
    /// nothing changes.
    pub fn set_inputs(&mut self, inputs: Inputs) -> Result<(), SupplyError> {
        if self.held.set(inputs, self.t)? {
            self.solver.restart();
        }
        Ok(())
    }

    /// The initial state: with `init_mode = 1` the steady state for the current `q_S`
    /// ([`equations::steady_state`]), with 0 both volumes at `p_P0` and the line at rest.
    pub fn initial_state(&self) -> Result<[f64; N], SupplyError> {
        if self.p.init_mode == 0 {
            return Ok([self.p.p_P0, 0.0, self.p.p_P0]);
        }
        if self.p.port_mode == 1 {
            let u = self.held.values();
            return equations::steady_state_tlm(&self.p, &self.d, u.c_S, u.Zc_S).ok_or_else(|| {
                SupplyError::Initial(format!(
                    "init_mode = 1, port_mode = 1: no draw the pump (Q_p = {:e} m3/s) can deliver balances the line's c_S = {:e} Pa, Zc_S = {:e} Pa s/m3; set c_S near the supply pressure or init_mode = 0",
                    self.p.Q_p, u.c_S, u.Zc_S
                ))
            });
        }
        equations::steady_state(&self.p, &self.d, self.held.values().q_S).ok_or_else(|| {
            SupplyError::Initial(format!(
                "init_mode = 1: the pump (Q_p = {:e} m3/s) cannot deliver q_S = {:e} m3/s above the vapour pressure; lower q_S or set init_mode = 0",
                self.p.Q_p, self.held.values().q_S
            ))
        })
    }

    /// Puts the state at its initial value at time `t0`; the solver's counters and
    /// step-size history are cleared.
    pub fn initialize(&mut self, t0: f64) -> Result<(), SupplyError> {
        self.x = self.initial_state()?;
        self.t = t0;
        self.held.restart_at(t0);
        self.solver = Stepper::new(solver_options(&self.p, &self.d));
        Ok(())
    }

    pub fn time(&self) -> f64 {
        self.t
    }

    /// The state `[p_P, q_l, p_S]`.
    pub fn state(&self) -> &[f64; N] {
        &self.x
    }

    /// The bound on the solver's internal step in force (s).
    pub fn step_bound(&self) -> f64 {
        self.solver.step_bound()
    }

    /// The fewest internal steps an advance by `dt` needs under the step bound `h_max`;
    /// above [`Supply::step_limit`] the advance would fail after all that work.
    pub fn min_steps_for(&self, dt: f64) -> f64 {
        self.solver.min_steps_for(dt)
    }

    /// The most internal steps one advance can take before the solver stops it: the
    /// supply's Jacobian is by differences at every step, so the differenced-Jacobian
    /// limit (`ode::MAX_DIFFERENCED_STEPS_PER_CALL`).
    pub fn step_limit(&self) -> StepLimit {
        self.solver.step_limit(false, false)
    }

    /// Advances to `t_end` with the input held. On error the state is the last accepted
    /// one and [`Supply::time`] tells its time.
    pub fn advance_to(&mut self, t_end: f64) -> Result<StepReport, SupplyError> {
        let sys = System {
            p: &self.p,
            d: &self.d,
            held: &self.held,
        };
        self.solver.advance(&sys, &mut self.t, &mut self.x, t_end)
    }

    /// Every bond quantity now.
    pub fn evaluate(&self) -> Eval {
        equations::evaluate(&self.p, &self.d, &self.held.at(self.t), &self.x)
    }

    /// The outputs now.
    pub fn outputs(&self) -> Outputs {
        let u = self.held.at(self.t);
        let e = equations::evaluate(&self.p, &self.d, &u, &self.x);
        Outputs {
            p_S: e.p_S,
            p_P: e.p_P,
            q_l: e.q_l,
            q_rv: e.q_rv,
            q_pump: e.q_pump,
            relief_open: e.q_rv > 0.01 * self.p.Q_p,
            p_S_tlm: e.p_S,
            q_S_tlm: e.q_out,
            w_S: equations::wave(&u, e.p_S, e.q_out),
        }
    }

    /// The outputs' directional derivative along the input direction `dir`, the state held:
    /// `dy = (dh/du) dir`, the instantaneous feed-through (fmi2GetDirectionalDerivative in
    /// co-simulation). Every pressure and the line flow are states, so only the port flow
    /// and the wave move: with a flow port `q_S_tlm = q_S` and `w_S = p_S + Zc_S q_S`; with
    /// a TLM port `q_S_tlm = (p_S - c_S) / Zc_S` and `w_S = 2 p_S - c_S`.
    pub fn output_derivative(&self, dir: &Inputs) -> Outputs {
        let u = self.held.at(self.t);
        let (dq, dw) = if self.p.port_mode == 1 {
            let q = (self.x[P_S] - u.c_S) / u.Zc_S;
            (-dir.c_S / u.Zc_S - q * dir.Zc_S / u.Zc_S, -dir.c_S)
        } else {
            (dir.q_S, u.Zc_S * dir.q_S + u.q_S * dir.Zc_S)
        };
        Outputs {
            q_S_tlm: dq,
            w_S: dw,
            ..Outputs::default()
        }
    }

    /// Why the current state is not physical, if it is not: a non-finite state, a pressure
    /// below `p_vap - VAPOUR_MARGIN` or above `p_max`.
    pub fn non_physical(&self) -> Option<String> {
        let names = ["p_P", "q_l", "p_S"];
        if let Some(k) = self.x.iter().position(|v| !v.is_finite()) {
            return Some(format!("{} = {} is not finite", names[k], self.x[k]));
        }
        for (name, p) in [("p_P", self.x[P_P]), ("p_S", self.x[P_S])] {
            if p < self.p.p_vap - VAPOUR_MARGIN {
                return Some(format!(
                    "pressure {name} = {p:e} Pa is below the vapour pressure {:e} Pa by more than {VAPOUR_MARGIN:e} Pa",
                    self.p.p_vap
                ));
            }
            if p > self.p.p_max {
                return Some(format!(
                    "pressure {name} = {p:e} Pa is above p_max = {:e} Pa (the proof pressure)",
                    self.p.p_max
                ));
            }
        }
        None
    }

    pub fn stats(&self) -> SolverStats {
        self.solver.stats()
    }

    /// A record from which [`Supply::restore`] continues the run bit for bit.
    pub fn save(&self) -> StateRecord {
        StateRecord {
            t: self.t,
            x: self.x,
            inputs: self.held.save(self.t),
            parameters: self.p,
            solver: self.solver.save(),
        }
    }

    /// Restores a saved record (parameters checked; input and state finite; the input
    /// held, its rate zero, timed at the state's time); on error nothing changes.
    pub fn restore(&mut self, rec: &StateRecord) -> Result<(), SupplyError> {
        let d = params::check(&rec.parameters)?;
        if !rec.t.is_finite() || rec.x.iter().any(|v| !v.is_finite()) {
            return Err(SupplyError::BadState {
                reason: "non-finite time or state".into(),
            });
        }
        let held = HeldInputs::restore_held(&VARIABLES, &rec.inputs, rec.t)?;
        *self = Supply {
            p: rec.parameters,
            d,
            held,
            t: rec.t,
            x: rec.x,
            solver: Stepper::restored(solver_options(&rec.parameters, &d), &rec.solver)?,
        };
        Ok(())
    }
}
