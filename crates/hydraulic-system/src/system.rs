//! The monolith: the four models' equations in one state vector, one right-hand side and
//! one Rodas4 (the project's `servovalve::solver`), with no communication step: every
//! connection holds at every instant.
//!
//! State vector: the valve's states (its own layout), then the cylinder's `[x_p, v_p,
//! p_A, p_B]`, then the supply's `[p_P, q_l, p_S]` if present, then the controller's
//! integral `z` if present. Each component starts where its FMU would start from the same
//! parameters and input start values (the valve at its null equilibrium for its `p_S`
//! start value, the cylinder balanced, the supply in the steady state of its `q_S` start
//! value, the integral at zero), so the monolith and a co-simulation of the FMUs begin
//! from the same point.
//!
//! **TLM lines lumped.** A lossless line of impedance `Zc` and delay `T` is, for
//! frequencies well below `1 / T`, a capacitance `C = T / Zc` (and an inertance `Zc T`)
//! between its ends: the oil it holds, `V = beta T / Zc` at bulk modulus `beta`. Where
//! the description couples a port pair by a TLM line ([`crate::spec::TlmLines`]), the
//! monolith couples the pair plainly and adds that volume to the chamber at the line's
//! end, with the chamber's own `beta`: the cylinder's `V_A0`, `V_B0`, the supply's `V_S0`
//! (the inertance `Zc T`, a few bar at the fastest flow changes, is not lumped: it is
//! part of the difference a comparison sees). Each model still starts where its FMU
//! starts: from the parameters and start values as given (TLM port modes included).
//! With the valve's `port_mode = 2` the tank port is a TLM port too, fed by the constant
//! `c_T`; the monolith takes the tank at `p_T = c_T` (the line's `Zc_T q_T` is neglected:
//! keep `Zc_T` small, an ideal tank).

use cylinder::equations as cyl_eq;
use hydraulic_supply::equations as sup_eq;
use position_controller::law;
use servovalve::solver::{
    Method, OdeSystem, Rodas4, SolverError, SolverOptions, SolverStats, N_MAX,
};
use servovalve::valve::equations::Assembly;
use servovalve::valve::{Inputs as ValveInputs, Servovalve};

use crate::spec::{Spec, SpecError, Values};
use md_types::{Causality, VarType};

/// Why the monolith cannot be built or run.
#[derive(Debug, Clone, PartialEq)]
pub enum SystemError {
    Spec(SpecError),
    /// The integrator failed at time `t`.
    Solver {
        t: f64,
        error: SolverError,
    },
    /// The state left the physical range at time `t`.
    NonPhysical {
        t: f64,
        reason: String,
    },
}

impl std::fmt::Display for SystemError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            SystemError::Spec(e) => e.fmt(f),
            SystemError::Solver { t, error } => {
                write!(f, "monolith: solver failure at t = {t} s: {error}")
            }
            SystemError::NonPhysical { t, reason } => {
                write!(f, "monolith: non-physical state at t = {t} s: {reason}")
            }
        }
    }
}

impl std::error::Error for SystemError {}

impl From<SpecError> for SystemError {
    fn from(e: SpecError) -> Self {
        SystemError::Spec(e)
    }
}

/// Applies (name, value) pairs to a model's parameters and inputs through their setters.
fn apply<P, U>(
    component: &'static str,
    values: &Values,
    p: &mut P,
    u: &mut U,
    set_real: fn(&mut P, u32, f64) -> bool,
    set_integer: fn(&mut P, u32, i32) -> bool,
    set_input: fn(&mut U, &str, f64) -> bool,
) -> Result<(), SpecError> {
    for (def, x) in values {
        let ok = match (def.causality, def.ty) {
            (Causality::Input, _) => set_input(u, def.name, *x),
            (_, VarType::Integer) => set_integer(p, def.vr, *x as i32),
            _ => set_real(p, def.vr, *x),
        };
        if !ok {
            return Err(SpecError::Value {
                component,
                reason: format!("{} cannot be set", def.name),
            });
        }
    }
    Ok(())
}

/// The assembled models with their inputs that no connection drives.
#[derive(Debug, Clone)]
pub struct Models {
    pub valve: Assembly,
    /// The valve's inputs as given (p_S and u_cmd are used unless a supply or controller
    /// drives them; p_A, p_B, always driven by the cylinder).
    pub valve_inputs: ValveInputs,
    pub cylinder: cylinder::Parameters,
    pub cylinder_derived: cylinder::Derived,
    pub cylinder_inputs: cylinder::Inputs,
    pub supply: Option<(hydraulic_supply::Parameters, hydraulic_supply::Derived)>,
    pub controller: Option<(position_controller::Parameters, position_controller::Inputs)>,
}

/// Offsets of each component's states.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Layout {
    pub n_valve: usize,
    pub cyl: usize,
    pub supply: Option<usize>,
    pub controller: Option<usize>,
    pub n: usize,
}

/// Every connected quantity at one instant.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Sample {
    pub t: f64,
    pub x_p: f64,
    pub v_p: f64,
    pub p_A: f64,
    pub p_B: f64,
    pub q_A: f64,
    pub q_B: f64,
    pub q_S: f64,
    pub p_S: f64,
    pub u_cmd: f64,
    pub x_s: f64,
    pub p_P: f64,
    pub q_rv: f64,
}

impl Sample {
    /// The column names of [`Sample::row`].
    pub const COLUMNS: [&'static str; 13] = [
        "time", "x_p", "v_p", "p_A", "p_B", "q_A", "q_B", "q_S", "p_S", "u_cmd", "x_s", "p_P",
        "q_rv",
    ];
    pub fn row(&self) -> [f64; 13] {
        [
            self.t, self.x_p, self.v_p, self.p_A, self.p_B, self.q_A, self.q_B, self.q_S, self.p_S,
            self.u_cmd, self.x_s, self.p_P, self.q_rv,
        ]
    }
}

impl Models {
    /// Builds and checks every model from the description.
    pub fn new(spec: &Spec) -> Result<(Models, [f64; N_MAX], Layout), SystemError> {
        let err = |component: &'static str| {
            move |e: &dyn std::fmt::Display| SpecError::Value {
                component,
                reason: e.to_string(),
            }
        };
        let mut vp = servovalve::params::Parameters::default();
        let mut vu = ValveInputs::default();
        apply(
            "valve",
            &spec.valve,
            &mut vp,
            &mut vu,
            |p, r, x| p.set_real(r, x),
            |p, r, x| p.set_integer(r, x),
            |u, n, x| u.set(n, x),
        )?;
        let tlm = spec.tlm;
        let delay = spec.line_delay.unwrap_or(0.0);
        let want_valve_mode = match (tlm.a, tlm.b, tlm.s) {
            (false, false, false) => 0,
            (true, true, false) => 1,
            (true, true, true) => 2,
            _ => return Err(SpecError::Connections(
                "TLM lines on A and B, or on A, B and S (the valve's port_mode 1 or 2), or none"
                    .into(),
            )
            .into()),
        };
        if vp.port_mode != want_valve_mode {
            return Err(SpecError::Value {
                component: "valve",
                reason: format!(
                    "port_mode = {} but the connections need {want_valve_mode} (0: pressure ports; 1: TLM lines on A, B; 2: on A, B, S)",
                    vp.port_mode
                ),
            }
            .into());
        }
        // The valve as its FMU starts (port mode as given), and the plain-port valve whose
        // equations the monolith integrates.
        let vp_given = vp;
        vp.port_mode = 0;
        if want_valve_mode == 2 {
            vu.p_T = vu.c_T;
        }
        let mut cp = cylinder::Parameters::default();
        let mut cu = cylinder::Inputs::default();
        apply(
            "cylinder",
            &spec.cylinder,
            &mut cp,
            &mut cu,
            |p, r, x| p.set_real(r, x),
            |p, r, x| p.set_integer(r, x),
            |u, n, x| u.set(n, x),
        )?;
        if cp.port_mode != tlm.a as i32 {
            return Err(SpecError::Value {
                component: "cylinder",
                reason: format!(
                    "port_mode = {} but the connections need {} (0: flow ports; 1: TLM lines)",
                    cp.port_mode, tlm.a as i32
                ),
            }
            .into());
        }
        // The line's impedance, the same at both ends.
        let line = |component: &'static str, name: &str, zc_here: f64, zc_valve: f64| {
            if (zc_here - zc_valve).abs() > 1e-12 * zc_valve.abs() {
                Err(SpecError::Value {
                    component,
                    reason: format!(
                        "the TLM line's impedance differs at its ends: {component}.{name} = {zc_here:e}, valve.{name} = {zc_valve:e}"
                    ),
                })
            } else {
                Ok(zc_here)
            }
        };
        let mut cyl = cylinder::Cylinder::new(cp).map_err(|e| err("cylinder")(&e))?;
        cyl.set_inputs(cu).map_err(|e| err("cylinder")(&e))?;
        cyl.initialize(0.0).map_err(|e| err("cylinder")(&e))?;
        let x_cyl = *cyl.state();
        if tlm.a {
            // The lines' oil lumped into the chambers, the ports plain.
            let zc_a = line("cylinder", "Zc_A", cu.Zc_A, vu.Zc_A)?;
            let zc_b = line("cylinder", "Zc_B", cu.Zc_B, vu.Zc_B)?;
            cp.V_A0 += cp.beta * delay / zc_a;
            cp.V_B0 += cp.beta * delay / zc_b;
            cp.port_mode = 0;
            cyl = cylinder::Cylinder::new(cp).map_err(|e| err("cylinder")(&e))?;
        }

        let supply = match &spec.supply {
            None => None,
            Some(values) => {
                let mut sp = hydraulic_supply::Parameters::default();
                let mut su = hydraulic_supply::Inputs::default();
                apply(
                    "supply",
                    values,
                    &mut sp,
                    &mut su,
                    |p, r, x| p.set_real(r, x),
                    |p, r, x| p.set_integer(r, x),
                    |u, n, x| u.set(n, x),
                )?;
                if sp.port_mode != tlm.s as i32 {
                    return Err(SpecError::Value {
                        component: "supply",
                        reason: format!(
                            "port_mode = {} but the connections need {} (0: flow port; 1: TLM line)",
                            sp.port_mode, tlm.s as i32
                        ),
                    }
                    .into());
                }
                let mut s = hydraulic_supply::Supply::new(sp).map_err(|e| err("supply")(&e))?;
                s.set_inputs(su).map_err(|e| err("supply")(&e))?;
                s.initialize(0.0).map_err(|e| err("supply")(&e))?;
                let x0 = *s.state();
                if tlm.s {
                    let zc = line("supply", "Zc_S", su.Zc_S, vu.Zc_S)?;
                    sp.V_S0 += sp.beta * delay / zc;
                    sp.port_mode = 0;
                    s = hydraulic_supply::Supply::new(sp).map_err(|e| err("supply")(&e))?;
                }
                Some((s, sp, x0))
            }
        };
        let controller = match &spec.controller {
            None => None,
            Some(values) => {
                let mut kp = position_controller::Parameters::default();
                let mut ku = position_controller::Inputs::default();
                apply(
                    "controller",
                    values,
                    &mut kp,
                    &mut ku,
                    |p, r, x| p.set_real(r, x),
                    |p, r, x| p.set_integer(r, x),
                    |u, n, x| u.set(n, x),
                )?;
                position_controller::PositionController::new(kp)
                    .map_err(|e| err("controller")(&e))?;
                Some((kp, ku))
            }
        };
        // The valve starts at its null equilibrium for its own input start values, as its
        // FMU does.
        vp.rtol = spec.rtol;
        let mut given = vp_given;
        given.rtol = spec.rtol;
        let mut valve = Servovalve::new(given).map_err(|e| err("valve")(&e))?;
        valve.set_inputs(vu).map_err(|e| err("valve")(&e))?;
        valve.initialize(0.0);
        let x_valve = valve.state().to_vec();
        if given.port_mode != vp.port_mode {
            valve = Servovalve::new(vp).map_err(|e| err("valve")(&e))?;
        }
        let n_valve = valve.assembly().layout.n;
        assert_eq!(n_valve, x_valve.len(), "the port mode moves no valve state");
        let cyl_at = n_valve;
        let mut n = cyl_at + cyl_eq::N;
        let supply_at = supply.as_ref().map(|_| {
            n += sup_eq::N;
            n - sup_eq::N
        });
        let controller_at = controller.as_ref().map(|_| {
            n += 1;
            n - 1
        });
        if n > N_MAX {
            return Err(SpecError::Value {
                component: "valve",
                reason: format!(
                    "{n} states: more than the solver's {N_MAX} (switch off valve extensions)"
                ),
            }
            .into());
        }
        let mut x = [0.0; N_MAX];
        x[..n_valve].copy_from_slice(&x_valve);
        x[cyl_at..cyl_at + cyl_eq::N].copy_from_slice(&x_cyl);
        if let (Some(k), Some((_, _, x0))) = (supply_at, &supply) {
            x[k..k + sup_eq::N].copy_from_slice(x0);
        }
        let models = Models {
            valve: *valve.assembly(),
            valve_inputs: vu,
            cylinder: cp,
            cylinder_derived: *cyl.derived(),
            cylinder_inputs: cu,
            supply: supply.map(|(s, p, _)| (p, *s.derived())),
            controller,
        };
        let layout = Layout {
            n_valve,
            cyl: cyl_at,
            supply: supply_at,
            controller: controller_at,
            n,
        };
        Ok((models, x, layout))
    }

    /// Every connected quantity, the valve's inputs and the derivatives at `(t, x)`.
    pub fn evaluate(&self, l: &Layout, t: f64, x: &[f64], dxdt: Option<&mut [f64]>) -> Sample {
        let xc = &x[l.cyl..l.cyl + cyl_eq::N];
        let mut vu = self.valve_inputs;
        vu.p_A = xc[cyl_eq::P_A];
        vu.p_B = xc[cyl_eq::P_B];
        if let (Some(k), Some(_)) = (l.supply, &self.supply) {
            vu.p_S = x[k + sup_eq::P_S];
        }
        let mut ctrl_rate = 0.0;
        if let (Some(k), Some((kp, ku))) = (l.controller, &self.controller) {
            let e = law::setpoint(kp, t, ku.x_ref) - xc[cyl_eq::X_P];
            let z = x[k];
            vu.u_cmd = law::command(kp, e, z).0;
            ctrl_rate = law::rate(kp, e, z);
        }
        let ev = self.valve.evaluate(&vu, &x[..l.n_valve]);
        let mut cu = self.cylinder_inputs;
        cu.q_A = ev.q_A;
        cu.q_B = ev.q_B;
        let ec = cyl_eq::evaluate(&self.cylinder, &self.cylinder_derived, &cu, xc);
        let mut sample = Sample {
            t,
            x_p: ec.x_p,
            v_p: ec.v_p,
            p_A: ec.p_A,
            p_B: ec.p_B,
            q_A: ev.q_A,
            q_B: ev.q_B,
            q_S: ev.q_S,
            p_S: vu.p_S,
            u_cmd: vu.u_cmd,
            x_s: ev.x_s,
            p_P: f64::NAN,
            q_rv: f64::NAN,
        };
        let es = match (l.supply, &self.supply) {
            (Some(k), Some((sp, sd))) => {
                let su = hydraulic_supply::Inputs {
                    q_S: ev.q_S,
                    ..Default::default()
                };
                let es = sup_eq::evaluate(sp, sd, &su, &x[k..k + sup_eq::N]);
                sample.p_P = es.p_P;
                sample.q_rv = es.q_rv;
                Some((k, es))
            }
            _ => None,
        };
        if let Some(dx) = dxdt {
            self.valve.derivatives(&ev, &mut dx[..l.n_valve]);
            cyl_eq::derivatives(&self.cylinder, &ec, &cu, &mut dx[l.cyl..l.cyl + cyl_eq::N]);
            if let (Some((k, es)), Some((sp, sd))) = (es, &self.supply) {
                sup_eq::derivatives(sp, sd, &es, &mut dx[k..k + sup_eq::N]);
            }
            if let Some(k) = l.controller {
                dx[k] = ctrl_rate;
            }
        }
        sample
    }

    /// Why the state is not physical, if it is not.
    pub fn non_physical(&self, l: &Layout, x: &[f64]) -> Option<String> {
        if let Some(k) = x[..l.n].iter().position(|v| !v.is_finite()) {
            return Some(format!("state {k} = {} is not finite", x[k]));
        }
        let xc = &x[l.cyl..l.cyl + cyl_eq::N];
        for (name, p) in [("p_A", xc[cyl_eq::P_A]), ("p_B", xc[cyl_eq::P_B])] {
            if p < self.cylinder.p_vap - 1e5 || p > self.cylinder.p_max {
                return Some(format!("cylinder chamber pressure {name} = {p:e} Pa"));
            }
        }
        None
    }
}

struct Rhs<'a> {
    m: &'a Models,
    l: &'a Layout,
}

impl OdeSystem for Rhs<'_> {
    fn dim(&self) -> usize {
        self.l.n
    }
    fn rhs(&self, t: f64, x: &[f64], dxdt: &mut [f64]) {
        self.m.evaluate(self.l, t, x, Some(dxdt));
    }
    /// Only the controller's reference depends on time.
    fn is_autonomous(&self) -> bool {
        self.m.controller.is_none()
    }
}

/// The monolith's result.
#[derive(Debug, Clone)]
pub struct Run {
    pub samples: Vec<Sample>,
    pub stats: SolverStats,
}

/// The absolute-tolerance scale of every state.
fn scales(m: &Models, l: &Layout) -> [f64; N_MAX] {
    let mut s = [1.0; N_MAX];
    s[..l.n_valve].copy_from_slice(&m.valve.layout.scales()[..l.n_valve]);
    s[l.cyl..l.cyl + 4].copy_from_slice(&[m.cylinder.L_s, 1.0, 1e6, 1e6]);
    if let (Some(k), Some((sp, _))) = (l.supply, &m.supply) {
        s[k..k + 3].copy_from_slice(&hydraulic_supply::supply::scales(sp));
    }
    if let Some(k) = l.controller {
        s[k] = 1e-4;
    }
    s
}

/// Integrates the description's system from 0 to `stop`, sampled every `dt_out`.
pub fn simulate(spec: &Spec) -> Result<Run, SystemError> {
    let (m, mut x, l) = Models::new(spec)?;
    let sc = scales(&m, &l);
    let mut atol = [0.0; N_MAX];
    for k in 0..N_MAX {
        atol[k] = spec.rtol * sc[k];
    }
    let mut solver = Rodas4::new(SolverOptions {
        rtol: spec.rtol,
        atol,
        h_max: spec.dt_out,
        h_min: 1e-14,
        max_steps: servovalve::solver::MAX_STEPS_PER_CALL,
        method: Method::Rodas4,
    });
    let rhs = Rhs { m: &m, l: &l };
    let n_out = (spec.stop / spec.dt_out).round() as usize;
    let mut samples = Vec::with_capacity(n_out + 1);
    let mut t = 0.0;
    samples.push(m.evaluate(&l, t, &x, None));
    for k in 1..=n_out {
        let t_end = k as f64 * spec.dt_out;
        solver
            .advance(&rhs, &mut t, &mut x[..l.n], t_end)
            .map_err(|error| SystemError::Solver { t, error })?;
        if let Some(reason) = m.non_physical(&l, &x) {
            return Err(SystemError::NonPhysical { t, reason });
        }
        samples.push(m.evaluate(&l, t, &x, None));
    }
    Ok(Run {
        samples,
        stats: solver.stats(),
    })
}
