//! The valve's TLM ports (`port_mode = 1`): the port pressures solve `p = c + Zc q` with the
//! metering laws of the pressure-input causality, checked against that causality itself
//! (an independent path: the default mode, whose laws the other tests check), and the
//! default mode is untouched by the TLM inputs.

use servovalve::params::Parameters;
use servovalve::valve::{Inputs, Servovalve};

fn tlm_valve(u: Inputs) -> Servovalve {
    let p = Parameters {
        port_mode: 1,
        ..Parameters::default()
    };
    let mut v = Servovalve::new(p).unwrap();
    v.set_inputs(u).unwrap();
    v.initialize(0.0);
    v
}

#[test]
fn tlm_port_pressures_satisfy_the_boundary_relation_with_the_valves_own_flows() {
    // Half stroke, lines of a few cm3 at 80 and 120 bar.
    let u = Inputs {
        u_cmd: 5.0,
        c_A: 80e5,
        Zc_A: 3e10,
        c_B: 120e5,
        Zc_B: 5e10,
        ..Inputs::default()
    };
    let mut v = tlm_valve(u);
    for k in 1..=50 {
        v.advance_to(k as f64 * 1e-4).unwrap();
        let y = v.outputs();
        // p = c + Zc q, q positive out of the valve (= q_A), to round-off.
        assert!((u.c_A + u.Zc_A * y.q_A_tlm - y.p_A_tlm).abs() <= 1e-9 * y.p_A_tlm, "A at step {k}");
        assert!((u.c_B + u.Zc_B * y.q_B_tlm - y.p_B_tlm).abs() <= 1e-9 * y.p_B_tlm, "B at step {k}");
        assert_eq!((y.q_A_tlm, y.q_B_tlm), (y.q_A, y.q_B));
    }
    let y = v.outputs();
    // Flow out of A into the line raises its pressure above the wave, B draws it down.
    assert!(y.q_A > 1e-5 && y.p_A_tlm > u.c_A, "{y:?}");
    assert!(y.q_B < -1e-5 && y.p_B_tlm < u.c_B, "{y:?}");
    // The same state with the solved pressures as inputs of the default causality gives
    // the same flows: the TLM ports use the valve's own metering laws.
    let mut rec = v.save();
    rec.parameters.port_mode = 0;
    rec.inputs.p_A = y.p_A_tlm;
    rec.inputs.p_B = y.p_B_tlm;
    let mut w = Servovalve::new(Parameters::default()).unwrap();
    w.restore(&rec).unwrap();
    let z = w.outputs();
    assert!((z.q_A - y.q_A).abs() <= 1e-12 * y.q_A.abs(), "{} against {}", z.q_A, y.q_A);
    assert!((z.q_B - y.q_B).abs() <= 1e-12 * y.q_B.abs(), "{} against {}", z.q_B, y.q_B);
    assert!((z.F_flow - y.F_flow).abs() <= 1e-9 * y.F_flow.abs());
}

#[test]
fn a_small_impedance_makes_the_port_an_ideal_pressure_source_and_a_large_one_blocks_it() {
    let u = Inputs {
        u_cmd: 5.0,
        c_A: 80e5,
        c_B: 120e5,
        ..Inputs::default()
    };
    let mut stiff = tlm_valve(Inputs { Zc_A: 1e3, Zc_B: 1e3, ..u });
    let mut plain = Servovalve::new(Parameters::default()).unwrap();
    plain.set_inputs(Inputs { p_A: u.c_A, p_B: u.c_B, ..u }).unwrap();
    plain.initialize(0.0);
    let mut blocked = tlm_valve(Inputs { Zc_A: 1e16, Zc_B: 1e16, ..u });
    for k in 1..=30 {
        let t = k as f64 * 1e-4;
        stiff.advance_to(t).unwrap();
        plain.advance_to(t).unwrap();
        blocked.advance_to(t).unwrap();
    }
    let (s, p, b) = (stiff.outputs(), plain.outputs(), blocked.outputs());
    assert!((s.q_A / p.q_A - 1.0).abs() < 1e-5, "{} against {}", s.q_A, p.q_A);
    assert!((s.p_A_tlm - u.c_A).abs() < 1.0);
    // A huge impedance: the port carries (almost) no flow, at a pressure between tank and supply.
    assert!(b.q_A.abs() < 1e-4 * p.q_A.abs() && b.q_B.abs() < 1e-4 * p.q_B.abs(), "{} {}", b.q_A, b.q_B);
    assert!(b.p_A_tlm > 1e5 && b.p_A_tlm < u.p_S);
}

#[test]
fn the_default_port_mode_reports_the_pressure_inputs_and_ignores_the_tlm_inputs() {
    let u = Inputs {
        u_cmd: 3.0,
        ..Inputs::default()
    };
    let mut a = Servovalve::new(Parameters::default()).unwrap();
    a.set_inputs(u).unwrap();
    let mut b = a.clone();
    b.set_inputs(Inputs { c_A: 1e7, Zc_A: 1e4, c_B: -1e7, Zc_B: 1e15, ..u }).unwrap();
    for k in 1..=20 {
        a.advance_to(k as f64 * 1e-4).unwrap();
        b.advance_to(k as f64 * 1e-4).unwrap();
    }
    assert_eq!(a.state(), b.state(), "bit for bit");
    let y = a.outputs();
    assert_eq!((y.p_A_tlm, y.p_B_tlm, y.q_A_tlm), (u.p_A, u.p_B, y.q_A));
}
