//! The cylinder assembled: parameters, inputs (held between calls, or extrapolated to
//! first order from the communication point at which they were set), the state and the
//! stiff solver (the project's Rodas4, crate `ode`).

use cosim::{HeldInputs, HeldRecord, SolverRecord, StepLimit, Stepper};
use hydraulics::chamber;
use ode::{Method, OdeSystem, SolverOptions, SolverStats, StepReport};

use crate::equations::{self, Eval, N, P_A, P_B, X_P};
use crate::params::{self, Derived, ParamError, Parameters, PortMode};
use crate::ports;
use crate::variables::{Inputs, Outputs, VARIABLES};

/// A chamber pressure this far below the vapour pressure is non-physical (the chamber law
/// cannot cross `p_vap` in exact arithmetic; a solver overshoot of this size, or a state
/// set from outside, is refused).
pub const VAPOUR_MARGIN: f64 = 1e5;

/// Why the model cannot go on: the co-simulation core's error, shared by the project's
/// models (the name kept for the cylinder's callers).
pub use cosim::ModelError as CylinderError;

/// Everything needed to continue a run bit for bit (for fmi2Get/SetFMUstate).
#[derive(Debug, Clone, PartialEq)]
pub struct StateRecord {
    pub t: f64,
    pub x: [f64; N],
    /// The inputs as set, their time derivatives (see
    /// [`Cylinder::set_input_derivatives`]; zero: held) and the communication point at
    /// which they hold exactly (equal to `t` when held, so that equal states give equal
    /// records).
    pub inputs: HeldRecord<Inputs>,
    pub parameters: Parameters,
    /// The integrator's proposed next step and counters.
    pub solver: SolverRecord,
}

/// The equations with the inputs held, or extrapolated to first order (clamped into their
/// declared ranges): what the integrator sees.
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
        let u = self.held.at(t);
        let e = equations::evaluate(self.p, self.d, &u, x);
        equations::derivatives(self.p, &e, &u, dxdt);
    }
    /// With the inputs held the equations do not depend on time.
    fn is_autonomous(&self) -> bool {
        self.held.is_held()
    }
}

/// The first TLM impedance (`Zc_A`, `Zc_B`) that is not positive in `u`, if any.
// NaN must count as not positive, which `*v <= 0.0` would let through.
#[allow(clippy::neg_cmp_op_on_partial_ord)]
fn non_positive_impedance(u: &Inputs) -> Option<(&'static str, f64)> {
    [("Zc_A", u.Zc_A), ("Zc_B", u.Zc_B)]
        .into_iter()
        .find(|(_, v)| !(*v > 0.0))
}

/// Scales: the stroke, 1 m/s, 10 bar; Rodas4 with its Jacobian by differences (the
/// cylinder's four states are cheap).
fn solver_options(p: &Parameters, d: &Derived) -> SolverOptions {
    cosim::stepper::options(p.rtol, &[p.L_s, 1.0, 1e6, 1e6], d.h_max, Method::Rodas4)
}

/// The cylinder: parameters, inputs, state and solver.
#[derive(Debug, Clone)]
pub struct Cylinder {
    p: Parameters,
    d: Derived,
    /// The inputs as set, and their derivatives (zero: held).
    held: HeldInputs<Inputs>,
    t: f64,
    x: [f64; N],
    solver: Stepper,
}

impl Cylinder {
    /// A cylinder with these parameters (checked), the default inputs, initialized at t = 0.
    pub fn new(params: Parameters) -> Result<Self, CylinderError> {
        let d = params::check(&params)?;
        let mut c = Cylinder {
            p: params,
            d,
            held: HeldInputs::new(&VARIABLES, Inputs::default(), 0.0)?,
            t: 0.0,
            x: [0.0; N],
            solver: Stepper::new(solver_options(&params, &d)),
        };
        c.initialize(0.0)?;
        Ok(c)
    }

    pub fn parameters(&self) -> &Parameters {
        &self.p
    }

    pub fn derived(&self) -> &Derived {
        &self.d
    }

    /// Replaces the parameters (checked; on error nothing changes); the state is kept.
    pub fn set_parameters(&mut self, params: Parameters) -> Result<(), CylinderError> {
        let d = params::check(&params)?;
        if d.port_mode != self.d.port_mode {
            return Err(ParamError::Inconsistent {
                names: "port_mode",
                reason: "the port causality cannot change during a run".into(),
            }
            .into());
        }
        self.p = params;
        self.d = d;
        self.solver.set_options(solver_options(&self.p, &self.d));
        Ok(())
    }

    /// The inputs as last set (at time [`Cylinder::inputs_time`]; see
    /// [`Cylinder::inputs_now`] for their extrapolation to the current time).
    pub fn inputs(&self) -> Inputs {
        self.held.values()
    }

    /// The inputs at the current time: the values set, extrapolated with their
    /// derivatives (if any) from the time they were set, clamped into their declared
    /// ranges.
    pub fn inputs_now(&self) -> Inputs {
        self.held.at(self.t)
    }

    /// The communication point at which the inputs were last set.
    pub fn inputs_time(&self) -> f64 {
        self.held.time()
    }

    /// The input derivatives in use (zero unless set since the last `set_inputs`).
    pub fn input_derivatives(&self) -> Inputs {
        self.held.rates()
    }

    /// The inputs held or extrapolated (for the FMI layer's warning when an extrapolation
    /// leaves its declared range).
    pub fn held_inputs(&self) -> &HeldInputs<Inputs> {
        &self.held
    }

    /// Sets the inputs at the current time, held until the next call; a non-finite input,
    /// or a TLM impedance that is not positive, is refused by name and nothing changes.
    /// As `fmi2SetReal` does in FMI 2.0, setting the inputs resets their derivatives to
    /// zero (call [`Cylinder::set_input_derivatives`] after this to extrapolate again).
    pub fn set_inputs(&mut self, inputs: Inputs) -> Result<(), CylinderError> {
        if inputs.named().iter().any(|(_, v)| !v.is_finite()) {
            // Refused by name, before the impedance check.
            return self.held.set(inputs, self.t).map(|_| ());
        }
        if let Some((name, value)) = non_positive_impedance(&inputs) {
            return Err(CylinderError::Initial(format!(
                "the characteristic impedance {name} = {value:e} must be positive"
            )));
        }
        if self.held.set(inputs, self.t)? {
            self.solver.restart();
        }
        Ok(())
    }

    /// Sets the first time derivatives of the inputs at the current communication point
    /// (`fmi2SetRealInputDerivatives` with order 1): until the next `set_inputs` or
    /// `set_input_derivatives`, every input is `u(t) = u(t_c) + du (t - t_c)`, where `t_c`
    /// is the current time and `u(t_c)` the inputs now (as set, extrapolated to `t_c` if
    /// derivatives were already in use). The outputs' direct feed-through (the port flows)
    /// follows the extrapolated inputs. An extrapolated input is clamped into its declared
    /// range (as the FMI layer clamps a value set outside it; so a TLM impedance stays at
    /// or above its declared minimum). A non-finite rate is refused by name and nothing
    /// changes.
    pub fn set_input_derivatives(&mut self, du: &Inputs) -> Result<(), CylinderError> {
        if self.held.set_rates(du, self.t)? {
            self.solver.restart();
        }
        Ok(())
    }

    /// The initial chamber pressures: `p_A0` and `p_B0`, or with `init_mode = 1` the
    /// chamber-B pressure that balances `p_A0` and the load: `p_B0 = (p_A0 A_A - F_L) / A_B`.
    pub fn initial_pressures(&self) -> Result<(f64, f64), CylinderError> {
        let p = &self.p;
        if p.init_mode == 0 {
            return Ok((p.p_A0, p.p_B0));
        }
        let f_l = self.held.values().F_L;
        let p_b = (p.p_A0 * self.d.A_A - f_l) / self.d.A_B;
        if !(p_b >= p.p_vap && p_b <= p.p_max) {
            return Err(CylinderError::Initial(format!(
                "init_mode = 1: balancing p_A0 = {:e} Pa against F_L = {:e} N needs p_B = {p_b:e} Pa, outside [p_vap, p_max] = [{:e}, {:e}] Pa; raise p_A0 or set init_mode = 0",
                p.p_A0, f_l, p.p_vap, p.p_max
            )));
        }
        Ok((p.p_A0, p_b))
    }

    /// Puts the piston at rest at `x_0` with the initial chamber pressures, at time `t0`;
    /// the solver's counters and step-size history are cleared.
    pub fn initialize(&mut self, t0: f64) -> Result<(), CylinderError> {
        let (p_a, p_b) = self.initial_pressures()?;
        self.x = [self.p.x_0, 0.0, p_a, p_b];
        self.t = t0;
        self.held.restart_at(t0);
        self.solver = Stepper::new(solver_options(&self.p, &self.d));
        Ok(())
    }

    pub fn time(&self) -> f64 {
        self.t
    }

    /// The state `[x_p, v_p, p_A, p_B]`.
    pub fn state(&self) -> &[f64; N] {
        &self.x
    }

    /// The bound on the solver's internal step in force (s; infinite when unbounded), the
    /// `h_max` that [`Self::min_steps_for`] divides by.
    pub fn step_bound(&self) -> f64 {
        self.solver.step_bound()
    }

    /// The fewest internal steps an advance by `dt` needs under the step bound `h_max`
    /// (0 when unbounded); above [`Cylinder::step_limit`] the advance would fail after all
    /// that work.
    pub fn min_steps_for(&self, dt: f64) -> f64 {
        self.solver.min_steps_for(dt)
    }

    /// The most internal steps one advance can take before the solver stops it: the
    /// cylinder's Jacobian is by differences at every step, so the differenced-Jacobian
    /// limit (`ode::MAX_DIFFERENCED_STEPS_PER_CALL`).
    pub fn step_limit(&self) -> StepLimit {
        self.solver.step_limit(false, false)
    }

    /// Advances to `t_end` with the inputs held, or extrapolated with their derivatives
    /// (clamped into their declared ranges). On error the state is the last accepted one
    /// and [`Cylinder::time`] tells its time.
    pub fn advance_to(&mut self, t_end: f64) -> Result<StepReport, CylinderError> {
        let sys = System {
            p: &self.p,
            d: &self.d,
            held: &self.held,
        };
        self.solver.advance(&sys, &mut self.t, &mut self.x, t_end)
    }

    /// Every bond quantity now (with the inputs now, [`Cylinder::inputs_now`]).
    pub fn evaluate(&self) -> Eval {
        equations::evaluate(&self.p, &self.d, &self.inputs_now(), &self.x)
    }

    /// The outputs now (the TLM port flows follow c and Zc at once: direct feed-through).
    pub fn outputs(&self) -> Outputs {
        let u = self.inputs_now();
        let e = equations::evaluate(&self.p, &self.d, &u, &self.x);
        let (q_a, q_b) = (
            ports::port_flow_out(e.q_in_A),
            ports::port_flow_out(e.q_in_B),
        );
        Outputs {
            x_p: e.x_p,
            v_p: e.v_p,
            p_A: e.p_A,
            p_B: e.p_B,
            p_A_tlm: e.p_A,
            q_A_tlm: q_a,
            p_B_tlm: e.p_B,
            q_B_tlm: q_b,
            w_A: ports::wave(e.p_A, u.Zc_A, q_a),
            w_B: ports::wave(e.p_B, u.Zc_B, q_b),
            F_p: e.F_p,
            V_A: e.V_A,
            V_B: e.V_B,
            q_int: e.q_int,
            q_ext: e.q_ext,
            end_stop: e.in_contact,
            cavitation: chamber::is_cavitating(e.p_A, self.p.p_vap)
                || chamber::is_cavitating(e.p_B, self.p.p_vap),
        }
    }

    /// The outputs' directional derivative along the input direction `dir`, the state
    /// held: `dy = (dh/du) dir`, the instantaneous feed-through (what
    /// fmi2GetDirectionalDerivative gives in co-simulation). The chamber pressures are
    /// states (C elements), so `p_A`, `p_B`, `p_A_tlm`, `p_B_tlm` and everything computed
    /// from the state alone have zero derivative; the one feed-through is the port flow:
    /// `q_A_tlm = -q_A` with flow ports, `q_A_tlm = (p_A - c_A) / Zc_A` with TLM ports.
    pub fn output_derivative(&self, dir: &Inputs) -> Outputs {
        let u = &self.inputs_now();
        let tlm = self.d.port_mode == PortMode::Tlm;
        // The chamber inflow's derivative: the flow input itself, or through p = c + Zc q.
        let inflow = |c: f64, zc: f64, p: f64, dq: f64, dc: f64, dzc: f64| {
            if tlm {
                let (by_c, by_zc) = ports::tlm_inflow_partials(c, zc, p);
                by_c * dc + by_zc * dzc
            } else {
                dq
            }
        };
        let d_in_a = inflow(u.c_A, u.Zc_A, self.x[P_A], dir.q_A, dir.c_A, dir.Zc_A);
        let d_in_b = inflow(u.c_B, u.Zc_B, self.x[P_B], dir.q_B, dir.c_B, dir.Zc_B);
        // The waves w = p + Zc q_tlm: with TLM ports w = 2 p - c (p a state), so dw = -dc;
        // with flow ports q_tlm = -q, so dw = -Zc dq - q dZc.
        let wave = |zc: f64, q: f64, dq: f64, dc: f64, dzc: f64| {
            if tlm {
                -dc
            } else {
                -zc * dq - q * dzc
            }
        };
        Outputs {
            q_A_tlm: ports::port_flow_out(d_in_a),
            q_B_tlm: ports::port_flow_out(d_in_b),
            w_A: wave(u.Zc_A, u.q_A, dir.q_A, dir.c_A, dir.Zc_A),
            w_B: wave(u.Zc_B, u.q_B, dir.q_B, dir.c_B, dir.Zc_B),
            ..Outputs::default()
        }
    }

    /// Why the current state is not physical, if it is not: a non-finite state, a chamber
    /// pressure below `p_vap - VAPOUR_MARGIN` or above `p_max`, a chamber volume crushed
    /// to its floor.
    pub fn non_physical(&self) -> Option<String> {
        let names = ["x_p", "v_p", "p_A", "p_B"];
        if let Some(k) = self.x.iter().position(|v| !v.is_finite()) {
            return Some(format!("{} = {} is not finite", names[k], self.x[k]));
        }
        for (name, p) in [("p_A", self.x[P_A]), ("p_B", self.x[P_B])] {
            if p < self.p.p_vap - VAPOUR_MARGIN {
                return Some(format!(
                    "chamber pressure {name} = {p:e} Pa is below the vapour pressure {:e} Pa by more than {VAPOUR_MARGIN:e} Pa",
                    self.p.p_vap
                ));
            }
            if p > self.p.p_max {
                return Some(format!(
                    "chamber pressure {name} = {p:e} Pa is above p_max = {:e} Pa (the proof pressure)",
                    self.p.p_max
                ));
            }
        }
        if !self.evaluate().volume_ok {
            return Some(format!(
                "the piston at x_p = {:e} m has crushed a chamber to its volume floor",
                self.x[X_P]
            ));
        }
        None
    }

    pub fn stats(&self) -> SolverStats {
        self.solver.stats()
    }

    /// A record from which [`Cylinder::restore`] continues the run bit for bit.
    pub fn save(&self) -> StateRecord {
        StateRecord {
            t: self.t,
            x: self.x,
            inputs: self.held.save(self.t),
            parameters: self.p,
            solver: self.solver.save(),
        }
    }

    /// Restores a saved record (parameters checked; the inputs, their derivatives and the
    /// state finite; the inputs' time not after the state's, and equal to it when the
    /// inputs are held; the TLM impedances set positive); on error nothing changes.
    pub fn restore(&mut self, rec: &StateRecord) -> Result<(), CylinderError> {
        let d = params::check(&rec.parameters)?;
        if !rec.t.is_finite() || rec.x.iter().any(|v| !v.is_finite()) {
            return Err(CylinderError::BadState {
                reason: "non-finite time or state".into(),
            });
        }
        let held = HeldInputs::restore(&VARIABLES, &rec.inputs, rec.t)?;
        if let Some((name, value)) = non_positive_impedance(&held.values()) {
            return Err(CylinderError::Initial(format!(
                "the characteristic impedance {name} = {value:e} must be positive"
            )));
        }
        *self = Cylinder {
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
