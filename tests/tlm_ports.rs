//! The valve's TLM ports (`port_mode = 1`: A and B; `port_mode = 2`: all four ports): the port
//! pressures solve `p = c + Zc q` with the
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
        assert!(
            (u.c_A + u.Zc_A * y.q_A_tlm - y.p_A_tlm).abs() <= 1e-9 * y.p_A_tlm,
            "A at step {k}"
        );
        assert!(
            (u.c_B + u.Zc_B * y.q_B_tlm - y.p_B_tlm).abs() <= 1e-9 * y.p_B_tlm,
            "B at step {k}"
        );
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
    rec.inputs.values.p_A = y.p_A_tlm;
    rec.inputs.values.p_B = y.p_B_tlm;
    let mut w = Servovalve::new(Parameters::default()).unwrap();
    w.restore(&rec).unwrap();
    let z = w.outputs();
    assert!(
        (z.q_A - y.q_A).abs() <= 1e-12 * y.q_A.abs(),
        "{} against {}",
        z.q_A,
        y.q_A
    );
    assert!(
        (z.q_B - y.q_B).abs() <= 1e-12 * y.q_B.abs(),
        "{} against {}",
        z.q_B,
        y.q_B
    );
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
    let mut stiff = tlm_valve(Inputs {
        Zc_A: 1e3,
        Zc_B: 1e3,
        ..u
    });
    let mut plain = Servovalve::new(Parameters::default()).unwrap();
    plain
        .set_inputs(Inputs {
            p_A: u.c_A,
            p_B: u.c_B,
            ..u
        })
        .unwrap();
    plain.initialize(0.0);
    let mut blocked = tlm_valve(Inputs {
        Zc_A: 1e16,
        Zc_B: 1e16,
        ..u
    });
    for k in 1..=30 {
        let t = k as f64 * 1e-4;
        stiff.advance_to(t).unwrap();
        plain.advance_to(t).unwrap();
        blocked.advance_to(t).unwrap();
    }
    let (s, p, b) = (stiff.outputs(), plain.outputs(), blocked.outputs());
    assert!(
        (s.q_A / p.q_A - 1.0).abs() < 1e-5,
        "{} against {}",
        s.q_A,
        p.q_A
    );
    assert!((s.p_A_tlm - u.c_A).abs() < 1.0);
    // A huge impedance: the port carries (almost) no flow, at a pressure between tank and supply.
    assert!(
        b.q_A.abs() < 1e-4 * p.q_A.abs() && b.q_B.abs() < 1e-4 * p.q_B.abs(),
        "{} {}",
        b.q_A,
        b.q_B
    );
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
    b.set_inputs(Inputs {
        c_A: 1e7,
        Zc_A: 1e4,
        c_B: -1e7,
        Zc_B: 1e15,
        c_S: 3e7,
        Zc_S: 1e4,
        c_T: 5e6,
        Zc_T: 1e14,
        ..u
    })
    .unwrap();
    for k in 1..=20 {
        a.advance_to(k as f64 * 1e-4).unwrap();
        b.advance_to(k as f64 * 1e-4).unwrap();
    }
    assert_eq!(a.state(), b.state(), "bit for bit");
    let y = a.outputs();
    assert_eq!((y.p_A_tlm, y.p_B_tlm, y.q_A_tlm), (u.p_A, u.p_B, y.q_A));
    assert_eq!((y.p_S_tlm, y.p_T_tlm, y.q_S_tlm), (u.p_S, u.p_T, -y.q_S));
}

// ---- All four ports TLM (port_mode = 2) ----

fn all_tlm_valve(u: Inputs) -> Servovalve {
    let p = Parameters {
        port_mode: 2,
        ..Parameters::default()
    };
    let mut v = Servovalve::new(p).unwrap();
    v.set_inputs(u).unwrap();
    v.initialize(0.0);
    v
}

/// Half stroke; a supply line of 2e10 Pa s/m3 (about 10 m of 1/2" hose) behind a 215 bar
/// wave, a tank line, load lines at 80 and 120 bar.
fn four_lines() -> Inputs {
    Inputs {
        u_cmd: 5.0,
        c_S: 215e5,
        Zc_S: 2e10,
        c_T: 2e5,
        Zc_T: 1e10,
        c_A: 80e5,
        Zc_A: 3e10,
        c_B: 120e5,
        Zc_B: 5e10,
        ..Inputs::default()
    }
}

#[test]
fn four_tlm_ports_satisfy_every_boundary_relation_and_the_default_causality_agrees() {
    let u = four_lines();
    let mut v = all_tlm_valve(u);
    for k in 1..=50 {
        v.advance_to(k as f64 * 1e-4).unwrap();
        let y = v.outputs();
        // p = c + Zc q at each port, q positive out of the valve, to round-off.
        let rel = |c: f64, zc: f64, q: f64, p: f64| (c + zc * q - p).abs() / p.abs();
        assert!(
            rel(u.c_S, u.Zc_S, y.q_S_tlm, y.p_S_tlm) <= 1e-12,
            "S at step {k}: {y:?}"
        );
        assert!(
            rel(u.c_T, u.Zc_T, y.q_T_tlm, y.p_T_tlm) <= 1e-12,
            "T at step {k}: {y:?}"
        );
        assert!(
            rel(u.c_A, u.Zc_A, y.q_A_tlm, y.p_A_tlm) <= 1e-12,
            "A at step {k}: {y:?}"
        );
        assert!(
            rel(u.c_B, u.Zc_B, y.q_B_tlm, y.p_B_tlm) <= 1e-12,
            "B at step {k}: {y:?}"
        );
        assert_eq!((y.q_S_tlm, y.q_T_tlm), (-y.q_S, y.q_T));
    }
    let y = v.outputs();
    // The valve draws from supply (flow into the valve: q_S_tlm < 0), so the supply port
    // sits below its wave by Zc_S |q_S|; it delivers to tank, which rises above its wave.
    assert!(y.q_S_tlm < -1e-5 && y.p_S_tlm < u.c_S, "{y:?}");
    assert!(y.q_T_tlm > 1e-5 && y.p_T_tlm > u.c_T, "{y:?}");
    // The same state with the four solved pressures as inputs of the default causality
    // gives the same flows and forces: the solve uses the valve's own laws.
    let mut rec = v.save();
    rec.parameters.port_mode = 0;
    rec.inputs.values.p_S = y.p_S_tlm;
    rec.inputs.values.p_T = y.p_T_tlm;
    rec.inputs.values.p_A = y.p_A_tlm;
    rec.inputs.values.p_B = y.p_B_tlm;
    let mut w = Servovalve::new(Parameters::default()).unwrap();
    w.restore(&rec).unwrap();
    let z = w.outputs();
    for (name, a, b) in [
        ("q_S", z.q_S, y.q_S),
        ("q_T", z.q_T, y.q_T),
        ("q_A", z.q_A, y.q_A),
        ("q_B", z.q_B, y.q_B),
        ("p_E", z.p_E, y.p_E),
        ("F_flow", z.F_flow, y.F_flow),
    ] {
        assert!((a - b).abs() <= 1e-9 * b.abs(), "{name}: {a} against {b}");
    }
}

#[test]
fn with_stiff_supply_and_tank_lines_the_four_port_mode_is_the_load_port_mode() {
    // Zc_S, Zc_T at their minimum (1e3 Pa s/m3: a drop of about 1 Pa at these flows): the
    // supply and tank ports are ideal pressure sources at c_S and c_T, which is port_mode 1
    // with p_S = c_S, p_T = c_T. Compared along a 5 ms run through a command step.
    let u2 = Inputs {
        Zc_S: 1e3,
        Zc_T: 1e3,
        ..four_lines()
    };
    let u1 = Inputs {
        p_S: u2.c_S,
        p_T: u2.c_T,
        ..u2
    };
    let mut a = all_tlm_valve(Inputs { u_cmd: 0.0, ..u2 });
    let mut b = tlm_valve(Inputs { u_cmd: 0.0, ..u1 });
    a.set_inputs(u2).unwrap();
    b.set_inputs(u1).unwrap();
    for k in 1..=50 {
        a.advance_to(k as f64 * 1e-4).unwrap();
        b.advance_to(k as f64 * 1e-4).unwrap();
        let (ya, yb) = (a.outputs(), b.outputs());
        assert!(
            (ya.x_s - yb.x_s).abs() <= 1e-6 * yb.x_s.abs() + 1e-12,
            "x_s at step {k}"
        );
        for (name, p, q) in [
            ("q_A", ya.q_A, yb.q_A),
            ("q_B", ya.q_B, yb.q_B),
            ("q_S", ya.q_S, yb.q_S),
        ] {
            assert!(
                (p - q).abs() <= 1e-5 * q.abs() + 1e-9,
                "{name} at step {k}: {p} against {q}"
            );
        }
        assert!((ya.p_S_tlm - u2.c_S).abs() < 10.0 && (ya.p_T_tlm - u2.c_T).abs() < 10.0);
    }
}

#[test]
fn a_supply_line_impedance_costs_the_flow_its_pressure_drop() {
    // The valve at half stroke on a supply line: in the steady flow state the supply port
    // pressure is c_S - Zc_S |q_S| (the line's drop), and a valve fed with that pressure as
    // an ideal source delivers the same flow; a softer line (larger Zc_S) gives less
    // pressure and less flow, monotonically.
    let mut last = (f64::INFINITY, f64::INFINITY);
    for zc_s in [1e9, 1e10, 4e10] {
        let u = Inputs {
            Zc_S: zc_s,
            ..four_lines()
        };
        let mut v = all_tlm_valve(Inputs { u_cmd: 0.0, ..u });
        v.set_inputs(u).unwrap();
        for k in 1..=200 {
            v.advance_to(k as f64 * 1e-4).unwrap();
        }
        let y = v.outputs();
        let drop = u.c_S - y.p_S_tlm;
        assert!(
            (drop - zc_s * y.q_S).abs() <= 1e-9 * drop,
            "Zc_S {zc_s:e}: drop {drop} against {}",
            zc_s * y.q_S
        );
        assert!(y.p_S_tlm < last.0 && y.q_S < last.1, "Zc_S {zc_s:e}: {y:?}");
        last = (y.p_S_tlm, y.q_S);
    }
}

#[test]
fn a_negative_line_impedance_is_refused_by_name_and_nothing_changes() {
    let mut v = all_tlm_valve(four_lines());
    v.advance_to(1e-4).unwrap();
    let before = v.inputs();
    for name in ["Zc_A", "Zc_B", "Zc_S", "Zc_T"] {
        let mut u = four_lines();
        match name {
            "Zc_A" => u.Zc_A = -1e9,
            "Zc_B" => u.Zc_B = -1e9,
            "Zc_S" => u.Zc_S = -1e9,
            _ => u.Zc_T = -1e9,
        }
        let e = v.set_inputs(u).unwrap_err().to_string();
        assert!(e.contains(name) && e.contains("negative"), "{name}: {e}");
        assert_eq!(v.inputs(), before, "{name}: the inputs changed");
    }
}

/// Audit finding F2 at the model level: with every port a TLM port and the inlet orifices
/// at their declared maximum diameter (5 mm), one 1e-4 s step from the rest state (what
/// `fmi2DoStep(0, 1e-4)` does after initialisation at the default inputs) took the solver
/// 200,000 internal steps and failed at t = 4.7e-6 s: the four-port solve oscillated
/// around a metering edge at zero drop instead of converging, so the right-hand side was
/// noisy and the differenced Jacobian with it. It now takes 17 (13 accepted, 4 rejected)
/// at rest and 18 at full command; the bound pinned here is 60.
///
/// Why a few tens is the physical count: the same valve with ideal sources at the waves
/// (`port_mode = 0`, p_S = c_S, p_T = c_T) takes 1 step at rest and 9 at full command
/// (checked below). What mode 2 adds is one transient: the pilot chambers start at rest for
/// p_S = c_S, but the valve draws flow from the line, so the supply port falls by
/// Zc_S q_S, and with 5 mm inlets the chambers follow it with the time constant of their
/// capacitance against the line, about 2 (V_0 / beta) Zc_S = 2e-6 s. Resolving one such
/// decay to rtol = 1e-6 with steps that grow from 1e-6 s costs a dozen or two steps, not
/// hundreds.
#[test]
fn f2_a_large_inlet_with_four_tlm_ports_takes_a_physical_number_of_steps() {
    let d_in = 5e-3;
    for (u_cmd, ideal_bound) in [(0.0, 2), (10.0, 15)] {
        // The ideal-source reference (port_mode = 0) at the same conditions.
        let u0 = Inputs::default();
        let ideal = Inputs {
            u_cmd,
            p_S: u0.c_S,
            p_T: u0.c_T,
            ..u0
        };
        let mut v0 = Servovalve::new(Parameters {
            d_in,
            ..Parameters::default()
        })
        .unwrap();
        v0.set_inputs(ideal).unwrap();
        v0.initialize(0.0);
        v0.advance_to(1e-4).unwrap();
        let s0 = v0.stats();
        assert!(
            s0.steps + s0.rejected <= ideal_bound,
            "port_mode 0, u_cmd {u_cmd}: {s0:?}"
        );

        let u = Inputs { u_cmd, ..u0 };
        let mut v = Servovalve::new(Parameters {
            port_mode: 2,
            d_in,
            ..Parameters::default()
        })
        .unwrap();
        v.set_inputs(u).unwrap();
        v.initialize(0.0);
        let r = v.advance_to(1e-4);
        let s = v.stats();
        assert!(r.is_ok(), "u_cmd {u_cmd}: {r:?} after {s:?}");
        assert!(s.steps + s.rejected <= 60, "u_cmd {u_cmd}: {s:?}");
        // And it arrived where the physics says: the supply port one line drop below its
        // wave, the pilot chambers (fed through 5 mm inlets) within 1 bar of it.
        let y = v.outputs();
        assert!((u.c_S + u.Zc_S * y.q_S_tlm - y.p_S_tlm).abs() <= 1e-9 * y.p_S_tlm);
        assert!(y.q_S_tlm < 0.0 && y.p_S_tlm < u.c_S, "{y:?}");
        let x = v.state();
        assert!(
            (x[0] - y.p_S_tlm).abs() < 1e5 && (x[1] - y.p_S_tlm).abs() < 1e5,
            "{x:?}"
        );
    }
}

/// The four-port solve converges where a metering edge sits near zero drop and the edge's
/// law behaves like sign(dp) sqrt|dp| (its full Newton step jumps to the mirror point):
/// at this state (flapper on the left nozzle, edge 1 at about 1e4 Pa, 3.8 mm inlets) it
/// used to stop after 60 oscillating iterations with the supply residual at 8e4 Pa and the
/// A residual at 7e5 Pa. The oracle: the boundary relations p = c + Zc q themselves, with
/// the valve's own flows.
#[test]
fn the_four_port_solve_converges_at_an_edge_near_zero_drop() {
    let v = Servovalve::new(Parameters {
        port_mode: 2,
        d_in: 3.8e-3,
        ..Parameters::default()
    })
    .unwrap();
    let asm = *v.assembly();
    let x = [
        1875911.72562412,
        6510324.954063578,
        -0.006412718227736862,
        -1.835632894693576,
        0.00028158541983193885,
        -0.07170634533832018,
        -1.2466841900274613e-7,
    ];
    let u = Inputs {
        c_A: 13649885.911696455,
        Zc_A: 51443851459.33199,
        c_B: 17153342.169171285,
        Zc_B: 10382348748.231295,
        c_S: 29040979.584874965,
        Zc_S: 5731537036.346602,
        c_T: 439327.0820273654,
        Zc_T: 2069331212.3391485,
        ..Inputs::default()
    };
    let e = asm.evaluate(&u, &x);
    // The edge is in the regime the test is about.
    assert!(e.dp_i[0].abs() < 1e5, "{:?}", e.dp_i);
    let scale = u.c_S;
    for (name, r) in [
        ("S", e.p_S - u.c_S + u.Zc_S * e.q_S),
        ("T", e.p_T - u.c_T - u.Zc_T * e.q_T),
        ("A", e.p_A - u.c_A - u.Zc_A * e.q_A),
        ("B", e.p_B - u.c_B - u.Zc_B * e.q_B),
    ] {
        assert!(r.abs() <= 1e-12 * scale, "{name}: residual {r:e} Pa");
    }
}
