//! The cylinder assembled: parameters, inputs (held between calls, or extrapolated to
//! first order from the communication point at which they were set), the state and the
//! stiff solver (the project's Rodas4, crate `ode`).

use hydraulics::chamber;
use ode::{
    Method, OdeSystem, Rodas4, SolverError, SolverOptions, SolverStats, StepReport,
    MAX_STEPS_PER_CALL, N_MAX,
};

use crate::equations::{self, Eval, N, P_A, P_B, V_P, X_P};
use crate::params::{self, Derived, ParamError, Parameters, PortMode};
use crate::ports;
use crate::variables::{Inputs, Outputs};

/// A chamber pressure this far below the vapour pressure is non-physical (the chamber law
/// cannot cross `p_vap` in exact arithmetic; a solver overshoot of this size, or a state
/// set from outside, is refused).
pub const VAPOUR_MARGIN: f64 = 1e5;

/// Why the model cannot go on.
#[derive(Debug, Clone, PartialEq)]
pub enum CylinderError {
    /// The parameter set failed its checks.
    Parameter(ParamError),
    /// An input (or an input derivative) is NaN or infinite.
    NonFiniteInput { name: &'static str, value: f64 },
    /// Extrapolated with its derivative, a TLM impedance would reach zero or below within
    /// the step asked for.
    Extrapolation {
        name: &'static str,
        value: f64,
        t: f64,
    },
    /// The initial state asked for is not physical (e.g. a balancing pressure below vapour).
    Initial(String),
    /// The integrator failed; the state is the last accepted one.
    Solver(SolverError),
    /// A state record that does not fit this model.
    BadState { reason: String },
}

impl std::fmt::Display for CylinderError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            CylinderError::Parameter(e) => e.fmt(f),
            CylinderError::NonFiniteInput { name, value } => {
                write!(f, "input {name} is not finite ({value})")
            }
            CylinderError::Extrapolation { name, value, t } => write!(
                f,
                "the input {name} extrapolated with its derivative is {value:e} at t = {t} s, not positive: take a shorter step or set the input again"
            ),
            CylinderError::Initial(s) => write!(f, "initial state: {s}"),
            CylinderError::Solver(e) => write!(f, "solver failure: {e}"),
            CylinderError::BadState { reason } => write!(f, "invalid model state: {reason}"),
        }
    }
}

impl std::error::Error for CylinderError {}

impl From<ParamError> for CylinderError {
    fn from(e: ParamError) -> Self {
        CylinderError::Parameter(e)
    }
}

/// Everything needed to continue a run bit for bit (for fmi2Get/SetFMUstate).
#[derive(Debug, Clone, PartialEq)]
pub struct StateRecord {
    pub t: f64,
    pub x: [f64; N],
    /// The inputs as set at `t_inputs`.
    pub inputs: Inputs,
    /// Their time derivatives (see [`Cylinder::set_input_derivatives`]; zero: held).
    pub input_derivatives: Inputs,
    /// The communication point at which `inputs` hold exactly (equal to `t` when the
    /// derivatives are zero, so that equal states give equal records).
    pub t_inputs: f64,
    pub parameters: Parameters,
    pub h_next: f64,
    pub stats: SolverStats,
}

/// The equations with the inputs held, or extrapolated to first order from `t0` at rates
/// `du`: what the integrator sees.
struct System<'a> {
    p: &'a Parameters,
    d: &'a Derived,
    u: &'a Inputs,
    du: &'a Inputs,
    t0: f64,
}

impl System<'_> {
    fn inputs_at(&self, t: f64) -> Inputs {
        inputs_at(self.u, self.du, self.t0, t)
    }
}

impl OdeSystem for System<'_> {
    fn dim(&self) -> usize {
        N
    }
    fn rhs(&self, t: f64, x: &[f64], dxdt: &mut [f64]) {
        let u = self.inputs_at(t);
        let e = equations::evaluate(self.p, self.d, &u, x);
        equations::derivatives(self.p, &e, &u, dxdt);
    }
    /// With the inputs held the equations do not depend on time.
    fn is_autonomous(&self) -> bool {
        *self.du == Inputs::ZERO
    }
}

/// The inputs `u` set at `t0`, extrapolated at rates `du` to `t` (exactly `u` when held).
fn inputs_at(u: &Inputs, du: &Inputs, t0: f64, t: f64) -> Inputs {
    if *du == Inputs::ZERO {
        *u
    } else {
        u.extrapolated(du, t - t0)
    }
}

/// The first TLM impedance (`Zc_A`, `Zc_B`) that is not positive in `u`, if any.
fn non_positive_impedance(u: &Inputs) -> Option<(&'static str, f64)> {
    [("Zc_A", u.Zc_A), ("Zc_B", u.Zc_B)]
        .into_iter()
        .find(|(_, v)| !(*v > 0.0))
}

fn solver_options(p: &Parameters, d: &Derived) -> SolverOptions {
    let mut atol = [0.0; N_MAX];
    // Scales: the stroke, 1 m/s, 10 bar.
    atol[X_P] = p.rtol * p.L_s;
    atol[V_P] = p.rtol;
    atol[P_A] = p.rtol * 1e6;
    atol[P_B] = p.rtol * 1e6;
    SolverOptions {
        rtol: p.rtol,
        atol,
        h_max: d.h_max,
        h_min: 1e-14,
        max_steps: MAX_STEPS_PER_CALL,
        // Rodas4 with its Jacobian by differences (the cylinder's four states are cheap).
        method: Method::Rodas4,
    }
}

/// The cylinder: parameters, inputs, state and solver.
#[derive(Debug, Clone)]
pub struct Cylinder {
    p: Parameters,
    d: Derived,
    /// The inputs as set at `t_inputs`, and their derivatives (zero: held).
    inputs: Inputs,
    input_derivatives: Inputs,
    t_inputs: f64,
    t: f64,
    x: [f64; N],
    solver: Rodas4,
}

impl Cylinder {
    /// A cylinder with these parameters (checked), the default inputs, initialized at t = 0.
    pub fn new(params: Parameters) -> Result<Self, CylinderError> {
        let d = params::check(&params)?;
        let mut c = Cylinder {
            p: params,
            d,
            inputs: Inputs::default(),
            input_derivatives: Inputs::ZERO,
            t_inputs: 0.0,
            t: 0.0,
            x: [0.0; N],
            solver: Rodas4::new(solver_options(&params, &d)),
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
        self.solver.restart();
        Ok(())
    }

    /// The inputs as last set (at time [`Cylinder::inputs_time`]; see
    /// [`Cylinder::inputs_now`] for their extrapolation to the current time).
    pub fn inputs(&self) -> Inputs {
        self.inputs
    }

    /// The inputs at the current time: the values set, extrapolated with their
    /// derivatives (if any) from the time they were set.
    pub fn inputs_now(&self) -> Inputs {
        inputs_at(&self.inputs, &self.input_derivatives, self.t_inputs, self.t)
    }

    /// The communication point at which the inputs were last set.
    pub fn inputs_time(&self) -> f64 {
        self.t_inputs
    }

    /// The input derivatives in use (zero unless set since the last `set_inputs`).
    pub fn input_derivatives(&self) -> Inputs {
        self.input_derivatives
    }

    /// Sets the inputs at the current time, held until the next call; a non-finite input,
    /// or a TLM impedance that is not positive, is refused by name and nothing changes.
    /// As `fmi2SetReal` does in FMI 2.0, setting the inputs resets their derivatives to
    /// zero (call [`Cylinder::set_input_derivatives`] after this to extrapolate again).
    pub fn set_inputs(&mut self, inputs: Inputs) -> Result<(), CylinderError> {
        for (name, value) in inputs.named() {
            if !value.is_finite() {
                return Err(CylinderError::NonFiniteInput { name, value });
            }
        }
        if let Some((name, value)) = non_positive_impedance(&inputs) {
            return Err(CylinderError::Initial(format!(
                "the characteristic impedance {name} = {value:e} must be positive"
            )));
        }
        let changed = inputs != self.inputs_now() || self.input_derivatives != Inputs::ZERO;
        self.inputs = inputs;
        self.input_derivatives = Inputs::ZERO;
        self.t_inputs = self.t;
        if changed {
            self.solver.restart();
        }
        Ok(())
    }

    /// Sets the first time derivatives of the inputs at the current communication point
    /// (`fmi2SetRealInputDerivatives` with order 1): until the next `set_inputs` or
    /// `set_input_derivatives`, every input is `u(t) = u(t_c) + du (t - t_c)`, where `t_c`
    /// is the current time and `u(t_c)` the inputs now (as set, extrapolated to `t_c` if
    /// derivatives were already in use). The outputs' direct feed-through (the port flows)
    /// follows the extrapolated inputs. A non-finite rate is refused by name and nothing
    /// changes; a step over which an extrapolated TLM impedance would not stay positive is
    /// refused by [`Cylinder::advance_to`] before it starts.
    pub fn set_input_derivatives(&mut self, du: &Inputs) -> Result<(), CylinderError> {
        for (name, value) in du.named() {
            if !value.is_finite() {
                return Err(CylinderError::NonFiniteInput { name, value });
            }
        }
        let now = self.inputs_now();
        if *du != self.input_derivatives || now != self.inputs {
            self.inputs = now;
            self.t_inputs = self.t;
            self.input_derivatives = *du;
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
        let p_b = (p.p_A0 * self.d.A_A - self.inputs.F_L) / self.d.A_B;
        if !(p_b >= p.p_vap && p_b <= p.p_max) {
            return Err(CylinderError::Initial(format!(
                "init_mode = 1: balancing p_A0 = {:e} Pa against F_L = {:e} N needs p_B = {p_b:e} Pa, outside [p_vap, p_max] = [{:e}, {:e}] Pa; raise p_A0 or set init_mode = 0",
                p.p_A0, self.inputs.F_L, p.p_vap, p.p_max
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
        self.t_inputs = t0;
        self.solver = Rodas4::new(solver_options(&self.p, &self.d));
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
        let h_max = self.solver.options().h_max;
        if h_max.is_finite() && h_max > 0.0 {
            h_max
        } else {
            f64::INFINITY
        }
    }

    /// The fewest internal steps an advance by `dt` needs under the step bound `h_max`
    /// (0 when unbounded); above [`MAX_STEPS_PER_CALL`] the advance would fail after all
    /// that work.
    pub fn min_steps_for(&self, dt: f64) -> f64 {
        let h_max = self.solver.options().h_max;
        if h_max.is_finite() && h_max > 0.0 {
            (dt / h_max).ceil()
        } else {
            0.0
        }
    }

    /// Advances to `t_end` with the inputs held, or extrapolated with their derivatives.
    /// On error the state is the last accepted one and [`Cylinder::time`] tells its time;
    /// with TLM ports, a step at whose end an extrapolated impedance is not positive is
    /// refused before it starts ([`CylinderError::Extrapolation`]; the extrapolation is
    /// linear, so positive at both ends means positive throughout).
    pub fn advance_to(&mut self, t_end: f64) -> Result<StepReport, CylinderError> {
        if self.d.port_mode == PortMode::Tlm && self.input_derivatives != Inputs::ZERO {
            let end = inputs_at(&self.inputs, &self.input_derivatives, self.t_inputs, t_end);
            if let Some((name, value)) = non_positive_impedance(&end) {
                return Err(CylinderError::Extrapolation {
                    name,
                    value,
                    t: t_end,
                });
            }
        }
        let sys = System {
            p: &self.p,
            d: &self.d,
            u: &self.inputs,
            du: &self.input_derivatives,
            t0: self.t_inputs,
        };
        self.solver
            .advance(&sys, &mut self.t, &mut self.x, t_end)
            .map_err(CylinderError::Solver)
    }

    /// Every bond quantity now (with the inputs now, [`Cylinder::inputs_now`]).
    pub fn evaluate(&self) -> Eval {
        equations::evaluate(&self.p, &self.d, &self.inputs_now(), &self.x)
    }

    /// The outputs now (the TLM port flows follow c and Zc at once: direct feed-through).
    pub fn outputs(&self) -> Outputs {
        let e = self.evaluate();
        Outputs {
            x_p: e.x_p,
            v_p: e.v_p,
            p_A: e.p_A,
            p_B: e.p_B,
            p_A_tlm: e.p_A,
            q_A_tlm: ports::port_flow_out(e.q_in_A),
            p_B_tlm: e.p_B,
            q_B_tlm: ports::port_flow_out(e.q_in_B),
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
        Outputs {
            q_A_tlm: ports::port_flow_out(d_in_a),
            q_B_tlm: ports::port_flow_out(d_in_b),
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
            inputs: self.inputs,
            input_derivatives: self.input_derivatives,
            t_inputs: if self.input_derivatives == Inputs::ZERO {
                self.t
            } else {
                self.t_inputs
            },
            parameters: self.p,
            h_next: self.solver.h_next(),
            stats: self.solver.stats(),
        }
    }

    /// Restores a saved record (parameters checked; inputs, their derivatives and the
    /// state finite; the inputs' time not after the state's, and equal to it when the
    /// inputs are held; the TLM impedances positive when set and now); on error nothing
    /// changes.
    pub fn restore(&mut self, rec: &StateRecord) -> Result<(), CylinderError> {
        let d = params::check(&rec.parameters)?;
        if !rec.t.is_finite()
            || rec.x.iter().any(|v| !v.is_finite())
            || !(rec.h_next >= 0.0 && rec.h_next.is_finite())
        {
            return Err(CylinderError::BadState {
                reason: "non-finite time, state or step size".into(),
            });
        }
        if !rec.t_inputs.is_finite() || rec.t_inputs > rec.t {
            return Err(CylinderError::BadState {
                reason: format!(
                    "the inputs' time t_inputs = {} s is not finite or after the state's time t = {} s",
                    rec.t_inputs, rec.t
                ),
            });
        }
        if rec.input_derivatives == Inputs::ZERO && rec.t_inputs != rec.t {
            return Err(CylinderError::BadState {
                reason: format!(
                    "held inputs (no derivatives) are recorded at their state's time, not at t_inputs = {} s against t = {} s",
                    rec.t_inputs, rec.t
                ),
            });
        }
        let mut next = Cylinder {
            p: rec.parameters,
            d,
            inputs: self.inputs,
            input_derivatives: Inputs::ZERO,
            t_inputs: rec.t,
            t: rec.t,
            x: rec.x,
            solver: Rodas4::new(solver_options(&rec.parameters, &d)),
        };
        next.set_inputs(rec.inputs)?;
        for (name, value) in rec.input_derivatives.named() {
            if !value.is_finite() {
                return Err(CylinderError::NonFiniteInput { name, value });
            }
        }
        next.input_derivatives = rec.input_derivatives;
        next.t_inputs = rec.t_inputs;
        let now = next.inputs_now();
        if let Some((name, value)) = now.named().into_iter().find(|(_, v)| !v.is_finite()) {
            return Err(CylinderError::NonFiniteInput { name, value });
        }
        if d.port_mode == PortMode::Tlm {
            if let Some((name, value)) = non_positive_impedance(&now) {
                return Err(CylinderError::Extrapolation {
                    name,
                    value,
                    t: rec.t,
                });
            }
        }
        next.solver.set_h_next(rec.h_next);
        next.solver.set_stats(rec.stats);
        *self = next;
        Ok(())
    }
}
