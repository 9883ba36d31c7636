//! The supply's physics against independent oracles: the relief valve's steady pressure
//! (closed form of the rounded characteristic), a steady state that stays put, the volume
//! balance over a transient, the line's natural frequency (closed form of two volumes
//! joined by an oil column), and a start the pump cannot deliver.

#![allow(non_snake_case)]

use std::f64::consts::PI;

use hydraulic_supply::{Parameters, Supply, SupplyError};

const LPM: f64 = 1.0 / 60000.0;

#[test]
fn with_no_draw_the_whole_pump_flow_passes_the_relief_valve_at_its_closed_form_pressure() {
    let p = Parameters::default();
    let s = Supply::new(p).unwrap();
    let y = s.outputs();
    // K (x + sqrt(x^2 + w^2)) / 2 = q with q = Q_p - C_pl (p_P - p_T): with a = 2 q / K,
    // x = (a^2 - w^2) / (2 a); q depends on p_P weakly, so iterate the closed form.
    let mut p_P = p.p_cr;
    for _ in 0..50 {
        let q = p.Q_p - p.C_pl * (p_P - p.p_T);
        let a = 2.0 * q / p.K_rv;
        p_P = p.p_cr + (a * a - p.dp_rv * p.dp_rv) / (2.0 * a);
    }
    assert!((y.p_P - p_P).abs() < 1e-3, "{} vs {p_P}", y.p_P);
    assert_eq!(y.p_S, y.p_P, "no line flow, no drop");
    assert!((y.q_rv - y.q_pump).abs() < 1e-9 * y.q_pump && y.relief_open);
}

#[test]
fn a_steady_state_for_a_constant_draw_stays_put() {
    let mut s = Supply::new(Parameters::default()).unwrap();
    let mut u = s.inputs();
    u.q_S = 12.0 * LPM;
    s.set_inputs(u).unwrap();
    s.initialize(0.0).unwrap();
    let x0 = *s.state();
    // The line drops R_l q_S between the pump and the outlet.
    assert!((x0[0] - x0[2] - s.derived().R_l * u.q_S).abs() < 1e-6);
    s.advance_to(0.05).unwrap();
    let x1 = *s.state();
    assert!(
        (x1[0] - x0[0]).abs() < 1.0 && (x1[2] - x0[2]).abs() < 1.0,
        "{x0:?} -> {x1:?}"
    );
    assert!((x1[1] - u.q_S).abs() < 1e-9 * u.q_S);
}

#[test]
fn the_volumes_store_what_the_pump_delivers_less_what_the_relief_and_the_consumer_take() {
    let p = Parameters::default();
    let mut s = Supply::new(p).unwrap();
    let mut u = s.inputs();
    u.q_S = 28.0 * LPM; // more than the relief lets by: the pressure falls
    s.set_inputs(u).unwrap();
    let (h, n) = (2e-6, 10_000);
    let y0 = s.outputs();
    let (mut net, mut prev) = (0.0, y0.q_pump - y0.q_rv - u.q_S);
    for k in 1..=n {
        s.advance_to(k as f64 * h).unwrap();
        let y = s.outputs();
        let now = y.q_pump - y.q_rv - u.q_S;
        net += 0.5 * (prev + now) * h;
        prev = now;
    }
    let y1 = s.outputs();
    // Both volumes' stored oil (their pressures stay far above vapour: the law is exact),
    // the line's oil column is incompressible.
    let stored = (p.V_P * (y1.p_P - y0.p_P) + s.derived().V_S * (y1.p_S - y0.p_S)) / p.beta;
    assert!(
        y1.p_S < y0.p_S - 10e5,
        "the draw must lower the pressure: {} -> {}",
        y0.p_S,
        y1.p_S
    );
    assert!(
        (stored - net).abs() < 1e-4 * net.abs(),
        "stored {stored:e} vs net inflow {net:e}"
    );
}

#[test]
fn the_line_rings_at_the_closed_form_frequency_of_two_volumes_on_an_oil_column() {
    let p = Parameters {
        // Relief far above, no leakage, no filter: the pump volume and the outlet volume
        // joined by the inertance, lightly damped by the hose's laminar friction only.
        p_cr: 500e5,
        C_pl: 0.0,
        R_f: 0.0,
        Q_p: 0.0,
        init_mode: 0,
        p_P0: 100e5,
        ..Default::default()
    };
    let mut s = Supply::new(p).unwrap();
    let mut u = s.inputs();
    u.q_S = 5.0 * LPM;
    s.set_inputs(u).unwrap();
    let d = *s.derived();
    let f_expected = (p.beta / d.I_l * (1.0 / p.V_P + 1.0 / d.V_S)).sqrt() / (2.0 * PI);
    // Both volumes drain together at a constant draw; the oil column carries the share
    // V_P / (V_P + V_S) of q_S on average, and the mode makes it oscillate about that share:
    // count the upward crossings of the line flow through it.
    let q_mean = u.q_S * p.V_P / (p.V_P + d.V_S);
    let h = 1e-6;
    let mut crossings = vec![];
    let mut last = s.state()[1] - q_mean;
    for k in 1..=40_000 {
        s.advance_to(k as f64 * h).unwrap();
        let dq = s.state()[1] - q_mean;
        if last < 0.0 && dq >= 0.0 {
            crossings.push(k as f64 * h);
        }
        last = dq;
    }
    assert!(crossings.len() >= 5, "{crossings:?}");
    let periods = (crossings[crossings.len() - 1] - crossings[0]) / (crossings.len() - 1) as f64;
    let f = 1.0 / periods;
    // Light damping shifts the frequency by 1 - zeta^2 / 2 (zeta ~ 0.01 here).
    assert!(
        (f / f_expected - 1.0).abs() < 2e-3,
        "{f} Hz vs {f_expected} Hz"
    );
}

#[test]
fn a_draw_the_pump_cannot_deliver_is_refused_at_the_start_by_name() {
    let mut s = Supply::new(Parameters::default()).unwrap();
    let mut u = s.inputs();
    u.q_S = 60.0 * LPM;
    s.set_inputs(u).unwrap();
    match s.initialize(0.0) {
        Err(SupplyError::Initial(m)) => assert!(m.contains("cannot deliver q_S"), "{m}"),
        other => panic!("{other:?}"),
    }
    u.q_S = f64::NAN;
    assert!(matches!(
        s.set_inputs(u),
        Err(SupplyError::NonFiniteInput { name: "q_S", .. })
    ));
}
