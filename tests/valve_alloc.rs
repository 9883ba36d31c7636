//! The servovalve's co-simulation step allocates nothing: a counting global allocator
//! watches many `set_inputs` + `advance_to` + `outputs` calls after a warm-up.
//!
//! The count is per thread: the test harness's own threads (and any other test running in
//! parallel) allocate while this one measures, and must not be counted.

use servovalve::params::Parameters;
use servovalve::solver::Method;
use servovalve::valve::{Inputs, Servovalve};

use test_support::alloc::{allocations, Counting};

#[global_allocator]
static GLOBAL: Counting = Counting;

fn step(v: &mut Servovalve, k: usize, interpolate: bool) -> f64 {
    let u_cmd = |t: f64| 6.0 * (2.0 * std::f64::consts::PI * 80.0 * t).sin();
    let t = k as f64 * 1e-4;
    let u = Inputs {
        u_cmd: u_cmd(t),
        i_in: 0.0,
        p_S: 211e5,
        p_T: 1e5,
        p_A: 100e5,
        p_B: 110e5,
        ..Inputs::default()
    };
    v.set_inputs(u).unwrap();
    if interpolate {
        let du = Inputs {
            u_cmd: (u_cmd(t + 1e-4) - u.u_cmd) / 1e-4,
            ..Inputs::ZERO
        };
        v.set_input_derivatives(&du).unwrap();
    }
    v.advance_to(t + 1e-4).unwrap();
    v.outputs().q_A
}

#[test]
fn co_simulation_steps_allocate_nothing() {
    let methods = [Method::Rodas4, Method::Ros34Pw2, Method::Rodas4Classic];
    for (m_f, method, interpolate) in [
        (0.0, methods[0], false),
        (1e-4, methods[0], false),
        (0.0, methods[0], true),
        (0.0, methods[1], true),
        (0.0, methods[2], false),
    ] {
        let p = Parameters {
            m_f,
            ..Default::default()
        };
        let mut v = Servovalve::new(p).unwrap();
        v.set_solver_method(method);
        let mut sum = 0.0;
        for k in 0..10 {
            sum += step(&mut v, k, interpolate);
        }
        let before = allocations();
        for k in 10..1010 {
            sum += step(&mut v, k, interpolate);
        }
        let after = allocations();
        assert!(sum.is_finite());
        assert_eq!(
            after - before,
            0,
            "m_f = {m_f}, {method:?}, interpolated {interpolate}: {} allocations in 1000 steps",
            after - before
        );
        assert!(v.stats().steps > 1000, "the solver really worked");
    }
}
