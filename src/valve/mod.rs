//! The servovalve assembled from the bond-graph elements, with its state and solver.
//!
//! [`Servovalve`] holds the parameters, the inputs (held between calls, as in a
//! co-simulation step), the state vector and the [`Rodas4`] integrator. A run reads inputs,
//! advances, and reads outputs:
//!
//! ```
//! use servovalve::valve::{Inputs, Servovalve};
//! use servovalve::params::Parameters;
//! let mut v = Servovalve::new(Parameters::default()).unwrap();
//! v.set_inputs(Inputs { u_cmd: 5.0, ..Inputs::default() }).unwrap();
//! v.initialize(0.0);
//! for k in 1..=100 {
//!     v.advance_to(k as f64 * 1e-4).unwrap();
//! }
//! assert!(v.outputs().x_s > 0.0);
//! ```
//!
//! Modules: [`layout`] (where each state lives), [`equations`] (every bond's effort and
//! flow, the state equations and the energy audit), [`electronics`] (the spool-position
//! controller), [`steady`] (null equilibrium and blocked-port leakage).

pub mod electronics;
pub mod equations;
pub mod jacobian;
pub mod layout;
pub mod me;
pub mod monitor;
pub mod steady;

/// The co-simulation core's records of the inputs and of the integrator (crate cosim).
pub use cosim::{HeldInputs, HeldRecord, SolverRecord};
use cosim::{StepLimit, Stepper};

use crate::params::{self, ParamError, Parameters};
use crate::solver::{Matrix, Method, OdeSystem, SolverOptions, SolverStats, StepReport, N_MAX};
use crate::variables::VARIABLES;

use equations::{Assembly, Eval};
use layout::Layout;

/// The FMU's inputs and outputs: generated from modelDescription.xml (see
/// [`crate::variables`]), one field per variable, so no list of them is written by hand.
pub use crate::variables::{Inputs, Outputs};

/// Why the model cannot go on: the co-simulation core's error, shared by the project's
/// models.
pub use cosim::ModelError;

/// Everything needed to continue a run bit for bit (for fmi2Get/SetFMUstate). The solver
/// method is a setting of the instance, not part of its state: [`Servovalve::restore`]
/// keeps the instance's.
#[derive(Debug, Clone, PartialEq)]
pub struct StateRecord {
    pub t: f64,
    pub x: [f64; N_MAX],
    /// The inputs as set, their time derivatives (see
    /// [`Servovalve::set_input_derivatives`]) and the time at which they hold exactly
    /// (the model's time when held, so that equal states give equal records).
    pub inputs: HeldRecord<Inputs>,
    pub parameters: Parameters,
    pub energy_audit: bool,
    /// The integrator's proposed next step and counters.
    pub solver: SolverRecord,
    /// The coupling monitor ([`monitor`]).
    pub monitor: monitor::ValveMonitor,
}

/// The equations with the inputs held, or extrapolated to first order (clamped into their
/// declared ranges): what the integrator sees.
struct System<'a> {
    asm: &'a Assembly,
    held: &'a HeldInputs<Inputs>,
    /// Offer the analytic Jacobian (not with the energy audit, whose rows it lacks: the
    /// solver then forms the Jacobian by differences).
    analytic: bool,
}

impl OdeSystem for System<'_> {
    fn dim(&self) -> usize {
        self.asm.layout.n
    }
    fn rhs(&self, t: f64, x: &[f64], dxdt: &mut [f64]) {
        let u = self.held.at(t);
        let e = self.asm.evaluate(&u, x);
        self.asm.derivatives(&e, dxdt);
    }
    /// With the inputs held the equations do not depend on time.
    fn is_autonomous(&self) -> bool {
        self.held.is_held()
    }
    /// Not where an extrapolated input is clamped (its rate does not act there; the
    /// solver then takes `df/dt` by differences).
    fn linearization(
        &self,
        t: f64,
        x: &[f64],
        dxdt: &mut [f64],
        jac: &mut Matrix,
        f_t: &mut [f64],
    ) -> bool {
        if !self.analytic || self.held.is_clamped(t) {
            return false;
        }
        let u = self.held.at(t);
        let e = self.asm.jacobian(&u, &self.held.rates(), x, jac, f_t);
        self.asm.derivatives(&e, dxdt);
        true
    }
    /// The same, into the solver's `n x n` block (what the integrator calls).
    fn linearization_rows(
        &self,
        t: f64,
        x: &[f64],
        dxdt: &mut [f64],
        jac: &mut [f64],
        f_t: &mut [f64],
    ) -> bool {
        if !self.analytic || self.held.is_clamped(t) {
            return false;
        }
        let u = self.held.at(t);
        let e = self.asm.jacobian_rows(&u, &self.held.rates(), x, jac, f_t);
        self.asm.derivatives(&e, dxdt);
        true
    }
}

/// The servovalve: parameters, inputs, state and solver.
#[derive(Debug, Clone)]
pub struct Servovalve {
    asm: Assembly,
    held: HeldInputs<Inputs>,
    t: f64,
    x: [f64; N_MAX],
    solver: Stepper,
    method: Method,
    energy_audit: bool,
    monitor: monitor::ValveMonitor,
}

/// The solver settings for these equations. The new methods take their steps from the
/// error estimate alone unless the parameter `h_max` sets a bound; `Method::Rodas4Classic` keeps
/// the automatic bound of [`params::Derived::h_max`] (a tenth of the fastest mechanical
/// mode's period).
fn solver_options(asm: &Assembly, method: Method) -> SolverOptions {
    let h_max = match method {
        Method::Rodas4 | Method::Ros34Pw2 if asm.p.h_max <= 0.0 => f64::INFINITY,
        _ => asm.d.h_max,
    };
    cosim::stepper::options(asm.p.rtol, &asm.layout.scales(), h_max, method)
}

/// A pilot chamber pressure this far below the vapour pressure is non-physical (Pa; the
/// cylinder's margin).
pub const VAPOUR_MARGIN: f64 = 1e5;

/// The spool beyond its end caps by more than this fraction of `x_s_stop` (and the
/// deflection of the stop under twice the largest pressure force) is non-physical.
pub const STOP_MARGIN: f64 = 0.5;

/// The highest pressure any port can bring to the valve: the declared maximum of the
/// supply pressure `p_S` (Pa); a pilot chamber above it is non-physical.
pub fn p_max() -> f64 {
    VARIABLES
        .iter()
        .find(|d| d.name == "p_S")
        .and_then(|d| d.max)
        .unwrap_or(f64::INFINITY)
}

/// The most internal steps one [`Servovalve::advance_to`] may take before it fails.
pub use crate::solver::MAX_STEPS_PER_CALL;

impl Servovalve {
    /// The bound on the solver's internal step in force (s; infinite when unbounded), the
    /// `h_max` that [`Self::min_steps_for`] divides by.
    pub fn step_bound(&self) -> f64 {
        self.solver.step_bound()
    }

    /// The fewest internal steps an advance by `dt` needs under the step bound `h_max`
    /// (0 when the step is unbounded): more than [`MAX_STEPS_PER_CALL`] means the call
    /// would fail after all that work, which a caller can tell beforehand.
    pub fn min_steps_for(&self, dt: f64) -> f64 {
        self.solver.min_steps_for(dt)
    }

    /// The most internal steps one advance can take before the solver stops it
    /// (`cosim::Stepper::step_limit`): [`MAX_STEPS_PER_CALL`] with the analytic
    /// linearization, the lower `ode::MAX_DIFFERENCED_STEPS_PER_CALL` where every step
    /// forms its Jacobian by differences (the energy audit, `Method::Rodas4Classic`). (Where
    /// an extrapolated input is clamped the linearization falls back to differences for
    /// those steps; the solver's own work bound stops such a run as it goes.)
    pub fn step_limit(&self) -> StepLimit {
        self.solver
            .step_limit(self.asm.layout.audit.is_none(), false)
    }

    /// A valve with these parameters (checked), the default inputs, and the null
    /// equilibrium state at t = 0.
    pub fn new(params: Parameters) -> Result<Self, ModelError> {
        Self::build(params, false)
    }

    /// As [`Servovalve::new`], with three extra states integrating the energy delivered by
    /// the sources, the energy dissipated in the R elements and the modulated-C residual
    /// (see [`Servovalve::energy`]); used by the power-balance tests.
    pub fn with_energy_audit(params: Parameters) -> Result<Self, ModelError> {
        Self::build(params, true)
    }

    fn build(params: Parameters, energy_audit: bool) -> Result<Self, ModelError> {
        let d = params::check(&params)?;
        let layout = Layout::new(&params, energy_audit);
        let asm = Assembly::new(params, d, layout);
        let method = Method::default();
        let solver = Stepper::new(solver_options(&asm, method));
        let mut v = Servovalve {
            asm,
            held: HeldInputs::new(&VARIABLES, Inputs::default(), 0.0)?,
            t: 0.0,
            x: [0.0; N_MAX],
            solver,
            method,
            energy_audit,
            monitor: monitor::ValveMonitor::default(),
        };
        v.initialize(0.0);
        Ok(v)
    }

    /// The parameters as set. With `oil_grade` 32 or 46, `rho` and `mu` here are the
    /// parameters as given, not the oil in force: that is [`Self::derived`]'s `rho`, `mu`
    /// (and the assembly's `p`).
    pub fn parameters(&self) -> &Parameters {
        &self.asm.given
    }

    pub fn derived(&self) -> &params::Derived {
        &self.asm.d
    }

    /// The assembled equations (for tests and analysis tools).
    pub fn assembly(&self) -> &Assembly {
        &self.asm
    }

    /// Replaces the parameters (checked; on error nothing changes). The state is kept; a
    /// change of model structure (m_f between zero and non-zero) is refused.
    pub fn set_parameters(&mut self, params: Parameters) -> Result<(), ModelError> {
        let d = params::check(&params)?;
        let layout = Layout::new(&params, self.energy_audit);
        if layout != self.asm.layout {
            // The effects whose switch changed between zero and non-zero.
            let changed: Vec<&'static str> = crate::effects::EFFECTS
                .iter()
                .filter(|e| e.states > 0 && e.is_on(&self.asm.given) != e.is_on(&params))
                .map(|e| e.switch)
                .collect();
            return Err(ModelError::Parameter(ParamError::Inconsistent {
                names: changed.first().copied().unwrap_or("model structure"),
                reason: format!(
                    "switching {} between zero and non-zero adds or removes states of the model; that needs a new instance",
                    changed.join(", ")
                ),
            }));
        }
        self.asm = Assembly::new(params, d, layout);
        self.solver
            .set_options(solver_options(&self.asm, self.method));
        Ok(())
    }

    /// The integration method (default [`Method::Rodas4`]).
    pub fn solver_method(&self) -> Method {
        self.method
    }

    /// Selects the integration method; [`Method::Rodas4Classic`] is the solver as it was
    /// before issue 8 (finite-difference Jacobian at every step, the automatic `h_max`),
    /// kept for comparison. The state and counters are kept.
    pub fn set_solver_method(&mut self, method: Method) {
        self.method = method;
        self.solver.set_options(solver_options(&self.asm, method));
    }

    /// The inputs as last set (at time [`Servovalve::inputs_time`]; see
    /// [`Servovalve::inputs_now`] for their extrapolation to the current time).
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
    /// or a negative TLM impedance, is refused by name and nothing changes. As `fmi2SetReal` does in FMI 2.0, setting the
    /// inputs resets their derivatives to zero (call
    /// [`Servovalve::set_input_derivatives`] after this to extrapolate again).
    pub fn set_inputs(&mut self, inputs: Inputs) -> Result<(), ModelError> {
        for (name, value) in [
            ("Zc_A", inputs.Zc_A),
            ("Zc_B", inputs.Zc_B),
            ("Zc_S", inputs.Zc_S),
            ("Zc_T", inputs.Zc_T),
        ] {
            if value < 0.0 {
                return Err(ModelError::BadInput {
                    name,
                    reason: format!("characteristic impedance {value:e} Pa s/m3 is negative"),
                });
            }
        }
        if self.held.set(inputs, self.t)? {
            self.solver.restart();
        }
        Ok(())
    }

    /// Sets the first time derivatives of the inputs at the current communication point
    /// (`fmi2SetRealInputDerivatives` with order 1): until the next `set_inputs` or
    /// `set_input_derivatives`, every input is `u(t) = u(t_c) + du * (t - t_c)`, where
    /// `t_c` is the current time and `u(t_c)` the inputs now (as set, extrapolated to
    /// `t_c` if derivatives were already in use). The outputs' direct feed-through follows
    /// the extrapolated inputs. An extrapolated input is clamped into its declared range
    /// (as the FMI layer clamps a value set outside it). A non-finite rate is refused by
    /// name and nothing changes.
    pub fn set_input_derivatives(&mut self, du: &Inputs) -> Result<(), ModelError> {
        if self.held.set_rates(du, self.t)? {
            self.solver.restart();
        }
        Ok(())
    }

    /// Puts the state at the null equilibrium for the current inputs and parameters, at
    /// time `t0`: spool and flapper centred and at rest, pilot chambers at the pressures at
    /// which their inflow equals their nozzle flow, controller integral zero, energy
    /// quadratures zero. The solver's counters and step-size history are cleared.
    /// With every port a TLM port (`port_mode = 2`) the supply and tank pressures at rest
    /// are taken as the lines' wave variables `c_S` and `c_T` (the pressures at zero flow).
    pub fn initialize(&mut self, t0: f64) {
        let u = self.held.values();
        let (p_s, p_t) = if self.asm.d.tlm_supply {
            (u.c_S, u.c_T)
        } else {
            (u.p_S, u.p_T)
        };
        let (p_l, p_r, _) = steady::pilot_at_rest(&self.asm, 0.0, p_s, p_t);
        self.x = [0.0; N_MAX];
        self.x[layout::P_L] = p_l;
        self.x[layout::P_R] = p_r;
        // The electronics and the torque motor's extensions start at their steady state for
        // the initial current demand (the valve was powered before t0).
        let l = self.asm.layout;
        let i0 = self.asm.evaluate(&u, &self.x).i_dem;
        if let Some(k) = l.delay {
            self.x[k] = i0;
        }
        for k in [l.coil, l.hysteresis].into_iter().flatten() {
            self.x[k] = i0;
        }
        if let Some(k) = l.eddy {
            self.x[k] = crate::elements::mechanics::motor_torque(self.asm.p.K_m, i0);
        }
        self.t = t0;
        self.held.restart_at(t0);
        self.solver = Stepper::new(solver_options(&self.asm, self.method));
        let e = self.asm.evaluate(&u, &self.x);
        self.monitor =
            monitor::ValveMonitor::new([e.p_S, e.p_T, e.p_A, e.p_B], [e.q_S, e.q_T, e.q_A, e.q_B]);
    }

    /// After a completed communication step of length `h`: the coupling monitor's warning,
    /// if a port pressure input oscillates as an unstable explicit coupling makes it, or
    /// has just gone outside `[p_vap / 2, p_max]` ([`monitor`]). Only the ports whose
    /// pressures are plain inputs are watched.
    pub fn after_step(&mut self, h: f64) -> Option<String> {
        let u = self.inputs_now();
        let e = self.asm.evaluate(&u, &self.x);
        let plain = [
            !self.asm.d.tlm_supply,
            !self.asm.d.tlm_supply,
            !self.asm.d.tlm,
            !self.asm.d.tlm,
        ];
        let p = [e.p_S, e.p_T, e.p_A, e.p_B];
        let q = [e.q_S, e.q_T, e.q_A, e.q_B];
        let samples: [Option<monitor::PortSample>; 4] =
            std::array::from_fn(|k| plain[k].then_some(monitor::PortSample { p: p[k], q: q[k] }));
        let conductance = |k: usize| {
            let mut dir = Inputs::ZERO;
            match k {
                0 => dir.p_S = 1.0,
                1 => dir.p_T = 1.0,
                2 => dir.p_A = 1.0,
                _ => dir.p_B = 1.0,
            }
            let d = self.asm.output_derivative(&u, &dir, &self.x);
            [d.q_S, d.q_T, d.q_A, d.q_B][k].abs()
        };
        let pa = &self.asm.p;
        let mut m = self.monitor;
        let text = m.observe(samples, (pa.p_vap, p_max(), pa.beta), h, &conductance);
        self.monitor = m;
        text
    }

    pub fn time(&self) -> f64 {
        self.t
    }

    /// The state vector (its layout in [`layout`]).
    pub fn state(&self) -> &[f64] {
        &self.x[..self.asm.layout.n]
    }

    /// Advances to `t_end` with the inputs held. On error the state is the last accepted
    /// one and [`Servovalve::time`] tells its time.
    pub fn advance_to(&mut self, t_end: f64) -> Result<StepReport, ModelError> {
        let sys = System {
            asm: &self.asm,
            held: &self.held,
            analytic: self.asm.layout.audit.is_none(),
        };
        let n = self.asm.layout.n;
        self.solver
            .advance(&sys, &mut self.t, &mut self.x[..n], t_end)
    }

    /// Every bond quantity at the current time and inputs.
    pub fn evaluate(&self) -> Eval {
        self.asm.evaluate(&self.inputs_now(), &self.x)
    }

    /// The outputs at the current time and the current inputs (the flows follow a change
    /// of the port pressures at once: direct feed-through).
    pub fn outputs(&self) -> Outputs {
        let u = self.inputs_now();
        let e = self.asm.evaluate(&u, &self.x);
        Outputs {
            q_A: e.q_A,
            q_B: e.q_B,
            q_S: e.q_S,
            q_T: e.q_T,
            x_s: e.x_s,
            x_s_rel: e.x_s / self.asm.p.x_s_max,
            theta_f: e.theta_f,
            x_f: e.x_f,
            p_L: e.p_L,
            p_R: e.p_R,
            p_E: e.p_E,
            i_tm: e.i_tm,
            F_flow: e.F_flow,
            x_s_meas: e.x_s_meas,
            p_A_tlm: e.p_A,
            q_A_tlm: e.q_A,
            p_B_tlm: e.p_B,
            q_B_tlm: e.q_B,
            p_S_tlm: e.p_S,
            q_S_tlm: -e.q_S,
            p_T_tlm: e.p_T,
            q_T_tlm: e.q_T,
            // The waves sent into the lines, p + Zc q with q out of the valve.
            w_A: e.p_A + u.Zc_A * e.q_A,
            w_B: e.p_B + u.Zc_B * e.q_B,
            w_S: e.p_S - u.Zc_S * e.q_S,
            w_T: e.p_T + u.Zc_T * e.q_T,
            cavitation: e.cavitation,
            flapper_contact: e.flapper_contact,
            spool_contact: e.spool_contact,
        }
    }

    /// The outputs' directional derivative along the input direction `dir` at the current
    /// time and inputs, the state held: the instantaneous feed-through `(dh/du) dir` (see
    /// [`Assembly::output_derivative`]). The spool position is a state, so the command
    /// reaches no flow at once: `dq/du_cmd = 0`; it reaches `i_tm` when the coil has no
    /// state of its own.
    pub fn output_derivative(&self, dir: &Inputs) -> Outputs {
        self.asm.output_derivative(&self.inputs_now(), dir, &self.x)
    }

    /// With the energy audit on: (energy delivered by the sources, energy dissipated,
    /// modulated-C residual) since initialization, and the energy now stored (J).
    pub fn energy(&self) -> Option<Energy> {
        let k = self.asm.layout.audit?;
        Some(Energy {
            delivered: self.x[k],
            dissipated: self.x[k + 1],
            modulated_c: self.x[k + 2],
            stored: self.asm.stored_energy(&self.evaluate()),
        })
    }

    /// Why the current state is not physical, if it is not: a non-finite state, a pilot
    /// chamber pressure below the vapour pressure by more than [`VAPOUR_MARGIN`] (the
    /// chamber law cannot cross `p_vap` in exact arithmetic) or above [`p_max`], the
    /// spool beyond its end caps `x_s_stop` by more than [`STOP_MARGIN`] of them plus the
    /// penetration at which the stop's spring `K_stop` holds twice the largest pressure
    /// force on the spool, `2 p_max A_s / K_stop` (no legal run pushes it further).
    pub fn non_physical(&self) -> Option<String> {
        let n = self.asm.layout.n;
        if let Some(k) = self.x[..n].iter().position(|v| !v.is_finite()) {
            return Some(format!("state {k} = {} is not finite", self.x[k]));
        }
        let p = &self.asm.p;
        let p_max = p_max();
        for (name, v) in [("p_L", self.x[layout::P_L]), ("p_R", self.x[layout::P_R])] {
            if v < p.p_vap - VAPOUR_MARGIN || v > p_max {
                return Some(format!(
                    "pilot chamber pressure {name} = {v:e} Pa is outside [p_vap - {VAPOUR_MARGIN:e}, p_max] = [{:e}, {p_max:e}] Pa",
                    p.p_vap - VAPOUR_MARGIN
                ));
            }
        }
        let x_s = self.x[layout::X_S];
        let limit = p.x_s_stop * (1.0 + STOP_MARGIN) + 2.0 * p_max * self.asm.d.A_s / p.K_stop;
        if x_s.abs() > limit {
            return Some(format!(
                "spool position x_s = {x_s:e} m is beyond its end caps x_s_stop = {:e} m by more than their margin (|x_s| <= {limit:e} m)",
                p.x_s_stop
            ));
        }
        None
    }

    /// The solver's cumulative counters.
    pub fn stats(&self) -> SolverStats {
        self.solver.stats()
    }

    /// A record from which [`Servovalve::restore`] continues the run bit for bit.
    pub fn save(&self) -> StateRecord {
        StateRecord {
            t: self.t,
            x: self.x,
            inputs: self.held.save(self.t),
            parameters: self.asm.given,
            energy_audit: self.energy_audit,
            solver: self.solver.save(),
            monitor: self.monitor,
        }
    }

    /// Restores a saved record, validated (parameters checked, finite time and states,
    /// the inputs' time consistent with the state's, a non-negative step size); on error
    /// nothing changes.
    pub fn restore(&mut self, rec: &StateRecord) -> Result<(), ModelError> {
        let d = params::check(&rec.parameters)?;
        let layout = Layout::new(&rec.parameters, rec.energy_audit);
        if !rec.t.is_finite() || rec.x[..layout.n].iter().any(|v| !v.is_finite()) {
            return Err(ModelError::BadState {
                reason: "non-finite time or state".into(),
            });
        }
        let held = HeldInputs::restore(&VARIABLES, &rec.inputs, rec.t)?;
        let asm = Assembly::new(rec.parameters, d, layout);
        let solver = Stepper::restored(solver_options(&asm, self.method), &rec.solver)?;
        rec.monitor
            .validate()
            .map_err(|reason| ModelError::BadState { reason })?;
        *self = Servovalve {
            asm,
            held,
            t: rec.t,
            x: rec.x,
            solver,
            method: self.method,
            energy_audit: rec.energy_audit,
            monitor: rec.monitor,
        };
        Ok(())
    }
}

/// The energy audit's totals (J); see [`Servovalve::with_energy_audit`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Energy {
    pub delivered: f64,
    pub dissipated: f64,
    pub modulated_c: f64,
    pub stored: f64,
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

/// Blocked-port leakage at spool position `x_s` (m), supply `p_S` and tank `p_T`
/// (absolute Pa): the port pressures at which both ports carry no flow, the metering flow
/// to tank there, and the pilot flow with the flapper where the spool's forces balance.
#[allow(non_snake_case)]
pub fn blocked_port_leakage(
    params: &Parameters,
    x_s: f64,
    p_S: f64,
    p_T: f64,
) -> Result<Leakage, ModelError> {
    for (name, value) in [("x_s", x_s), ("p_S", p_S), ("p_T", p_T)] {
        if !value.is_finite() {
            return Err(ModelError::NonFiniteInput { name, value });
        }
    }
    let d = params::check(params)?;
    let asm = Assembly::new(*params, d, Layout::new(params, false));
    Ok(steady::leakage(&asm, x_s, p_S, p_T))
}
