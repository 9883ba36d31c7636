//! First-order input extrapolation (`Servovalve::set_input_derivatives`, the model side of
//! fmi2SetRealInputDerivatives): a ramp given by its derivative is the limit of the same
//! ramp given as many short held steps (midpoint values, second-order accurate); setting
//! the inputs resets the derivatives (FMI 2.0, fmi2SetReal); the outputs' direct
//! feed-through follows the extrapolated inputs; save/restore continues bit for bit; bad
//! rates are refused by name.

use servovalve::params::Parameters;
use servovalve::solver::Method;
use servovalve::valve::{Inputs, ModelError, Servovalve};
use test_support::valve_runs::*;

const H: f64 = 1e-4;

/// A command and port-pressure ramp over one communication step from a settled state.
fn ramp() -> (Inputs, Inputs) {
    let u0 = mid_load(2.0, 0.0);
    let du = Inputs {
        u_cmd: 2e4, // 2 V over the step
        p_A: -2e10, // -20 bar over the step
        p_B: 1e10,
        ..Inputs::ZERO
    };
    (u0, du)
}

fn settled(method: Method) -> Servovalve {
    let p = Parameters {
        rtol: 1e-9,
        ..Default::default()
    };
    let mut v = Servovalve::new(p).unwrap();
    v.set_solver_method(method);
    run_held(&mut v, mid_load(2.0, 0.0), 0.01, H, |_| {});
    v
}

#[test]
fn a_ramp_by_its_derivative_is_the_limit_of_fine_held_steps() {
    for method in [Method::Rodas4, Method::Ros34Pw2, Method::Rodas4Classic] {
        let (u0, du) = ramp();
        let t0 = 0.01;
        let mut a = settled(method);
        a.set_inputs(u0).unwrap();
        a.set_input_derivatives(&du).unwrap();
        a.advance_to(t0 + H).unwrap();

        let mut b = settled(method);
        let m = 2000;
        for k in 0..m {
            let tm = (k as f64 + 0.5) * H / m as f64;
            b.set_inputs(u0.extrapolated(&du, tm)).unwrap();
            b.advance_to(t0 + (k + 1) as f64 * H / m as f64).unwrap();
        }
        // The held ramp differs from the true one by O((H/m)^2) per step; the valve's
        // response to the ramp itself (x_s moves by about 0.3 % of the stroke) is far larger.
        let (sa, sb) = (a.state(), b.state());
        let x_move = (sa[4] - settled(method).state()[4]).abs();
        assert!(x_move > 1e-7, "the ramp moves the spool ({x_move:e} m)");
        for (i, (ya, yb)) in sa.iter().zip(sb).enumerate() {
            let scale = yb.abs().max([1e5, 1e5, 1e-5, 1e-2, 1e-7, 1e-4, 1e-10][i]);
            assert!(
                (ya - yb).abs() <= 1e-6 * scale,
                "{method:?}: state {i}: extrapolated {ya:e} vs fine held steps {yb:e}"
            );
        }
        // At the end of the step the inputs are the ramp's end values.
        let end = a.inputs_now();
        assert!((end.u_cmd - (u0.u_cmd + du.u_cmd * H)).abs() < 1e-12);
        assert!((end.p_A - (u0.p_A + du.p_A * H)).abs() < 1e-6);
    }
}

#[test]
fn set_inputs_resets_the_derivatives() {
    let (u0, du) = ramp();
    let mut a = settled(Method::Rodas4);
    let mut b = settled(Method::Rodas4);
    a.set_inputs(u0).unwrap();
    a.set_input_derivatives(&du).unwrap();
    assert_eq!(a.input_derivatives(), du);
    a.set_inputs(u0).unwrap();
    assert_eq!(a.input_derivatives(), Inputs::ZERO);
    b.set_inputs(u0).unwrap();
    a.advance_to(0.01 + H).unwrap();
    b.advance_to(0.01 + H).unwrap();
    assert_eq!(a.state(), b.state(), "a reset derivative leaves no trace");
}

#[test]
fn outputs_follow_the_extrapolated_port_pressures() {
    let (u0, du) = ramp();
    let mut v = settled(Method::Rodas4);
    v.set_inputs(u0).unwrap();
    v.set_input_derivatives(&du).unwrap();
    v.advance_to(0.01 + H).unwrap();
    let now = v.inputs_now();
    assert_ne!(now, v.inputs());
    // Direct feed-through: the flows at the new time use p_A, p_B at the new time.
    let e = v.assembly().evaluate(&now, v.state());
    let o = v.outputs();
    assert_eq!((o.q_A, o.q_B), (e.q_A, e.q_B));
    let held = v.assembly().evaluate(&v.inputs(), v.state());
    assert!((held.q_A - o.q_A).abs() > 1e-3 * o.q_A.abs().max(1e-9));
}

#[test]
fn save_and_restore_keep_the_derivatives() {
    let (u0, du) = ramp();
    let mut a = settled(Method::Rodas4);
    a.set_inputs(u0).unwrap();
    a.set_input_derivatives(&du).unwrap();
    a.advance_to(0.01 + 0.4 * H).unwrap();
    let rec = a.save();
    assert_eq!(rec.inputs.rates, du);
    a.advance_to(0.01 + H).unwrap();
    let mut b = Servovalve::new(Parameters::default()).unwrap();
    b.restore(&rec).unwrap();
    b.advance_to(0.01 + H).unwrap();
    assert_eq!(a.state(), b.state());
    assert_eq!(a.stats(), b.stats());
}

#[test]
fn a_non_finite_rate_is_refused_by_name() {
    let mut v = Servovalve::new(Parameters::default()).unwrap();
    let bad = Inputs {
        p_B: f64::NAN,
        ..Inputs::ZERO
    };
    match v.set_input_derivatives(&bad) {
        Err(ModelError::NonFiniteInput { name, .. }) => assert_eq!(name, "p_B"),
        other => panic!("expected a refusal naming p_B, got {other:?}"),
    }
    assert_eq!(v.input_derivatives(), Inputs::ZERO);
}
