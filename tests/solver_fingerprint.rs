//! Bit fingerprint of the valve's integration for every solver method and port mode (the
//! analytic one-pass linearization of the default mode, the differenced Jacobian through
//! the four-port solve of `port_mode = 2`): every bit of the spool position, the state and
//! the counters after each co-simulation step folded into one hash per run.
//!
//! The expected values were recorded by running this file against the solver as it was
//! before its layering (commit 36da819), not against the code it checks, and re-recorded
//! where a change moved the last bits on purpose (see `RECORDED`); the solver-only
//! fingerprint is `crates/ode/tests/fingerprint.rs`. Deterministic: no timing, no threads.

use servovalve::params::Parameters;
use servovalve::solver::Method;
use servovalve::valve::{Inputs, Servovalve};

use test_support::fingerprint::Fnv;

/// 200 steps of 1e-4 s of a 100 Hz sine command at 40 % stroke; returns the hash and the
/// counters (steps, rejected, rhs, Jacobians, LUs).
fn run(method: Method, port_mode: i32) -> (u64, [u64; 5]) {
    let p = Parameters {
        port_mode,
        // The tolerance the values were recorded at (the default then; now 1e-3).
        rtol: 1e-6,
        ..Parameters::default()
    };
    let mut v = Servovalve::new(p).unwrap();
    v.set_solver_method(method);
    let mut h = Fnv::default();
    for k in 0..200 {
        let t = k as f64 * 1e-4;
        let u = Inputs {
            u_cmd: 4.0 * (2.0 * std::f64::consts::PI * 100.0 * t).sin(),
            i_in: 0.0,
            p_S: 211e5,
            p_T: 1e5,
            p_A: 106e5,
            p_B: 106e5,
            c_A: 100e5,
            Zc_A: 3e10,
            c_B: 110e5,
            Zc_B: 4e10,
            c_S: 212e5,
            Zc_S: 2e10,
            c_T: 1e5,
            Zc_T: 1e10,
        };
        v.set_inputs(u).unwrap();
        let r = v.advance_to(t + 1e-4).unwrap();
        h.f(r.h_min_used);
        h.f(r.h_max_used);
        h.f(v.outputs().x_s);
        for x in v.state() {
            h.f(*x);
        }
    }
    let s = v.stats();
    (
        h.0,
        [s.steps, s.rejected, s.rhs_evals, s.jac_evals, s.lu_decomps],
    )
}

/// Method, port mode, hash, counters. Recorded from commit 36da819 (the solver before its
/// layering) up to issue 20: Rodas4 in `port_mode = 2` had used the analytic Jacobian
/// through the four-port solve since f9780ce (issue 18, F2), its right-hand-side count
/// halved (26 804 to 12 867), same steps, rejections, Jacobians and LUs. Re-recorded for
/// issue 20 (item 2, per-step cost), where the drain pressure's Newton solve starts from
/// the closed-form root of the unregularized orifice laws (two corrections instead of
/// three; `Assembly::drain_pressure`, checked within 16 ulps of a bisected root by its own
/// test): P_E moves by a few ulps, so every run's last bits moved. Compared with the runs
/// of the build before (the integrator's fixed-size rewrite of the same issue, itself
/// bit-identical to 36da819 + f9780ce) state by state over the 200 steps: Rodas4 and
/// ROS34PW2 (modes 0 and 2) with the same counters and states within 2.1e-12 of their
/// scales, P_E within 7.5e-15 relative; Rodas4Classic's difference Jacobian turns the ulps
/// into one rejection more (mode 0: 455 to 456, 26 495 to 26 500 rhs) or fewer (mode 2:
/// 449 to 448), a different step sequence, so its states differ within its tolerance
/// (1.5e-6 of their scales at rtol 1e-6).
const RECORDED: &[(Method, i32, u64, [u64; 5])] = &[
    (
        Method::Rodas4,
        0,
        0x694ad72db4d5a450,
        [2013, 206, 13109, 2013, 2219],
    ),
    (
        Method::Rodas4,
        2,
        0x70ec3da4c1141645,
        [1991, 184, 12867, 1991, 2175],
    ),
    (
        Method::Ros34Pw2,
        0,
        0xd57aedab40d840d0,
        [5012, 81, 22260, 271, 5093],
    ),
    (
        Method::Ros34Pw2,
        2,
        0x7525a1ce5995c9ea,
        [4980, 85, 22176, 275, 5065],
    ),
    (
        Method::Rodas4Classic,
        0,
        0x39b80f4b29045679,
        [1863, 456, 26500, 1863, 2319],
    ),
    (
        Method::Rodas4Classic,
        2,
        0x986ef25e85e65fc3,
        [1826, 448, 25979, 1826, 2274],
    ),
];

#[test]
fn valve_integration_reproduces_the_recorded_results_bit_for_bit() {
    let mut table = String::new();
    let mut got = Vec::new();
    for method in [Method::Rodas4, Method::Ros34Pw2, Method::Rodas4Classic] {
        for port_mode in [0, 2] {
            let (hash, c) = run(method, port_mode);
            table += &format!("    (Method::{method:?}, {port_mode}, {hash:#018x}, {c:?}),\n");
            got.push((method, port_mode, hash, c));
        }
    }
    if let Ok(path) = std::env::var("VALVE_FINGERPRINT_OUT") {
        std::fs::write(path, &table).unwrap();
    }
    eprintln!("{table}");
    assert_eq!(got.len(), RECORDED.len(), "number of runs");
    for (g, w) in got.iter().zip(RECORDED) {
        assert_eq!((g.0, g.1), (w.0, w.1));
        assert_eq!(g.3, w.3, "{:?} port_mode {}: counters", g.0, g.1);
        assert_eq!(g.2, w.2, "{:?} port_mode {}: hash of every step", g.0, g.1);
    }
}
