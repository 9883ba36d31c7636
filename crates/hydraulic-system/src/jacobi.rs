//! The shipped position servo (`examples/systems/servo_position`) as a co-simulation of the
//! four model crates, coupled by held values at a fixed communication step (Jacobi: every
//! input is an output of the previous communication point), with each model's solver
//! tolerance given. It is a second path to the system beside the monolith ([`simulate`]:
//! one ODE, no communication step), used by the monolith's convergence test and by the
//! fidelity budget of the cylinder's and supply's default tolerance
//! (`examples/system_budget.rs`).
//!
//! [`simulate`]: crate::simulate

/// The shipped system's start values (its parameter sets' `.ssv`; the pressures are the
/// steady state at x_p = 0.1 m under the 3 kN load, from the cylinder's and supply's
/// `init_mode = 1`).
pub mod shipped {
    /// Supply pressure at the start (Pa).
    pub const P_S: f64 = 21054638.0975;
    /// Chamber A's pressure at the start (Pa).
    pub const P_A: f64 = 10600000.0;
    /// Chamber B's pressure at the start (Pa).
    pub const P_B: f64 = 10950234.471495427;
    /// The supply's delivery at the start (m^3/s).
    pub const Q_S: f64 = 1.7804843681634427e-05;
    /// The load force (N).
    pub const F_L: f64 = 3000.0;
    /// The piston's start and the controller's reference position (m).
    pub const X_0: f64 = 0.1;
    /// The controller's integral gain.
    pub const K_I: f64 = 5000.0;

    /// The same system as the monolith's description ([`crate::Spec::from_json`]): these
    /// start values, the shipped connections, `stop` s sampled every `dt_out` at `rtol`.
    pub fn spec_json(stop: f64, dt_out: f64, rtol: f64) -> String {
        format!(
            r#"{{"components": {{
  "valve": {{"p_T": 1e5, "u_cmd": 0.0, "p_S": {P_S:?}, "p_A": {P_A:?}, "p_B": {P_B:?}}},
  "cylinder": {{"x_0": {X_0:?}, "p_A0": {P_A:?}, "init_mode": 1, "F_L": {F_L:?}}},
  "supply": {{"init_mode": 1, "q_S": {Q_S:?}}},
  "controller": {{"K_p": 1000.0, "K_i": {K_I:?}, "x_p": {X_0:?}}}}},
 "connections": [["valve","q_A","cylinder","q_A"],["valve","q_B","cylinder","q_B"],["cylinder","p_A","valve","p_A"],
   ["cylinder","p_B","valve","p_B"],["valve","q_S","supply","q_S"],["supply","p_S","valve","p_S"],
   ["cylinder","x_p","controller","x_p"],["controller","u_cmd","valve","u_cmd"]],
 "stop": {stop:?}, "dt_out": {dt_out:?}, "rtol": {rtol:?}}}"#
        )
    }
}

/// Each model's relative solver tolerance.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tolerances {
    pub valve: f64,
    pub cylinder: f64,
    pub supply: f64,
}

impl Tolerances {
    /// The same tolerance for all three.
    pub fn all(rtol: f64) -> Self {
        Tolerances {
            valve: rtol,
            cylinder: rtol,
            supply: rtol,
        }
    }
}

/// One communication point: t, x_p, p_A, p_B, p_S.
pub type Point = [f64; 5];

/// A co-simulation run: its points (every 1e-4 s) and each model's internal steps.
#[derive(Debug, Clone)]
pub struct CosimRun {
    pub points: Vec<Point>,
    /// Internal solver steps (accepted) of the valve, the cylinder and the supply.
    pub steps: [u64; 3],
    /// Communication steps taken.
    pub calls: u64,
}

/// The shipped system co-simulated for `stop` s at step `h` (a divisor of 1e-4 s), with
/// the models' tolerances `tol`, sampled every 1e-4 s.
///
/// # Panics
/// If a model refuses the shipped parameters or a step (the shipped system runs).
pub fn cosimulate(stop: f64, h: f64, tol: Tolerances) -> CosimRun {
    use self::shipped::*;
    let vp = servovalve::params::Parameters {
        rtol: tol.valve,
        ..Default::default()
    };
    let mut valve = servovalve::valve::Servovalve::new(vp).expect("the valve's set is valid");
    let mut vu = valve.inputs();
    vu.p_S = P_S;
    vu.p_A = P_A;
    vu.p_B = P_B;
    valve.set_inputs(vu).expect("inputs in range");
    valve.initialize(0.0);
    let cp = cylinder::Parameters {
        p_A0: P_A,
        rtol: tol.cylinder,
        ..Default::default()
    };
    let mut cyl = cylinder::Cylinder::new(cp).expect("the cylinder's set is valid");
    let mut cu = cyl.inputs();
    cu.F_L = F_L;
    cyl.set_inputs(cu).expect("inputs in range");
    cyl.initialize(0.0).expect("the cylinder initializes");
    let sp = hydraulic_supply::Parameters {
        rtol: tol.supply,
        ..Default::default()
    };
    let mut sup = hydraulic_supply::Supply::new(sp).expect("the supply's set is valid");
    sup.set_inputs(hydraulic_supply::Inputs {
        q_S: Q_S,
        ..Default::default()
    })
    .expect("inputs in range");
    sup.initialize(0.0).expect("the supply initializes");
    let kp = position_controller::Parameters {
        K_i: K_I,
        ..Default::default()
    };
    let mut ctl = position_controller::PositionController::new(kp).expect("valid gains");
    ctl.initialize(0.0);
    let n = (stop / h).round() as usize;
    let every = (1e-4 / h).round() as usize;
    let mut points = vec![];
    for k in 0..=n {
        let (yv, yc, ys) = (valve.outputs(), cyl.outputs(), sup.outputs());
        let mut ku = ctl.inputs();
        ku.x_p = yc.x_p;
        let u_cmd = ctl.outputs().u_cmd;
        if k % every == 0 {
            points.push([k as f64 * h, yc.x_p, yc.p_A, yc.p_B, ys.p_S]);
        }
        if k == n {
            break;
        }
        let mut vu = valve.inputs();
        vu.u_cmd = u_cmd;
        vu.p_S = ys.p_S;
        vu.p_A = yc.p_A;
        vu.p_B = yc.p_B;
        valve.set_inputs(vu).expect("inputs in range");
        let mut cu = cyl.inputs();
        cu.q_A = yv.q_A;
        cu.q_B = yv.q_B;
        cyl.set_inputs(cu).expect("inputs in range");
        sup.set_inputs(hydraulic_supply::Inputs {
            q_S: yv.q_S,
            ..Default::default()
        })
        .expect("inputs in range");
        ctl.set_inputs(ku).expect("inputs in range");
        let t = (k + 1) as f64 * h;
        valve.advance_to(t).expect("the valve steps");
        cyl.advance_to(t).expect("the cylinder steps");
        sup.advance_to(t).expect("the supply steps");
        ctl.advance_to(t).expect("the controller steps");
    }
    CosimRun {
        points,
        steps: [valve.stats().steps, cyl.stats().steps, sup.stats().steps],
        calls: n as u64,
    }
}
