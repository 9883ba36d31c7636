//! The servovalve runs shared by the model crate's tests and servovalve-bench's (feature
//! `valve`): the standard pressures, a symmetric load at rest, blocked ports, held inputs,
//! and a valve in direct-current drive at its null equilibrium.

use servovalve::params::Parameters;
use servovalve::valve::{blocked_port_leakage, Inputs, Servovalve};

pub const P_S: f64 = 211e5;
pub const P_T: f64 = 1e5;
pub const LPM: f64 = 1.0 / 60000.0;

/// Inputs with the load ports at their mean pressure (a symmetric load at rest).
pub fn mid_load(u_cmd: f64, i_in: f64) -> Inputs {
    let mid = 0.5 * (P_S + P_T);
    Inputs {
        u_cmd,
        i_in,
        p_S: P_S,
        p_T: P_T,
        p_A: mid,
        p_B: mid,
        ..Inputs::default()
    }
}

/// Runs `valve` to `t_end` in communication steps `h` with ports blocked: before each step
/// the port pressures are set to those at which the ports carry no flow at the present
/// spool position (a blocked port with no line volume).
pub fn run_blocked(
    valve: &mut Servovalve,
    u_cmd: f64,
    i_in: f64,
    t_end: f64,
    h: f64,
    mut each: impl FnMut(&Servovalve),
) {
    let p = *valve.parameters();
    let n = ((t_end - valve.time()) / h).round() as usize;
    let t0 = valve.time();
    for k in 1..=n {
        let x_s = valve.outputs().x_s;
        let leak = blocked_port_leakage(&p, x_s, P_S, P_T).unwrap();
        valve
            .set_inputs(Inputs {
                u_cmd,
                i_in,
                p_S: P_S,
                p_T: P_T,
                p_A: leak.p_A,
                p_B: leak.p_B,
                ..Inputs::default()
            })
            .unwrap();
        valve.advance_to(t0 + k as f64 * h).unwrap();
        each(valve);
    }
}

/// Runs with inputs held, in communication steps `h`.
pub fn run_held(
    valve: &mut Servovalve,
    u: Inputs,
    t_end: f64,
    h: f64,
    mut each: impl FnMut(&Servovalve),
) {
    valve.set_inputs(u).unwrap();
    let n = ((t_end - valve.time()) / h).round() as usize;
    let t0 = valve.time();
    for k in 1..=n {
        valve.advance_to(t0 + k as f64 * h).unwrap();
        each(valve);
    }
}

/// A valve in direct-current drive with these parameters, at its null equilibrium.
pub fn current_driven(mut p: Parameters) -> Servovalve {
    p.drive_mode = 1;
    let mut v = Servovalve::new(p).unwrap();
    v.set_inputs(mid_load(0.0, 0.0)).unwrap();
    v.initialize(0.0);
    v
}
