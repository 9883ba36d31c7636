//! The catalogue checks of `parameters.md` that need a time integration, on the default
//! parameters: 0-100 % step, small-signal bandwidth, static error at rated flow. (Rated flow,
//! null leakage and pilot null pressures are in `physics_static.rs`.)

use servovalve::params::Parameters;
use servovalve::valve::{Inputs, Servovalve};
use servovalve_bench::frf::{sweep, SineTestConfig};
use test_support::valve_runs::*;

#[test]
fn full_step_with_ports_blocked_meets_t90_and_overshoot() {
    let p = Parameters::default();
    let mut v = Servovalve::new(p).unwrap();
    let h = 2e-5;
    let mut trace = Vec::new();
    run_blocked(&mut v, 10.0, 0.0, 0.015, h, |v| {
        trace.push((v.time(), v.outputs().x_s))
    });
    let t90 = trace
        .iter()
        .find(|(_, x)| *x >= 0.9 * p.x_s_max)
        .map(|(t, _)| *t)
        .expect("reaches 90 %");
    let peak = trace.iter().map(|(_, x)| *x).fold(f64::MIN, f64::max);
    let overshoot = (peak - p.x_s_max) / p.x_s_max;
    eprintln!(
        "step: t90 = {:.3} ms, overshoot = {:.2} %",
        t90 * 1e3,
        overshoot * 100.0
    );
    assert!(t90 <= 5e-3, "t90 = {t90} s, catalogue at most 5 ms");
    assert!(overshoot <= 0.10, "overshoot {overshoot}, at most 10 %");
    // parameters.md's independent implementation: t90 3.4 ms, overshoot 0.2 %.
    assert!(
        t90 > 1e-3,
        "a step faster than 1 ms would mean a missing limit: {t90}"
    );
}

#[test]
fn small_signal_bandwidth_at_5_percent_is_above_500_hz() {
    let p = Parameters::default();
    let freqs = [100.0, 300.0, 500.0, 700.0, 1000.0, 1400.0];
    let resp = sweep(&p, &[5.0], &freqs, &SineTestConfig::default(), &|_, _| {}).unwrap();
    let r = &resp[0];
    for b in &r.points {
        eprintln!(
            "5 %: {:7.1} Hz {:7.2} dB {:8.1} deg",
            b.frequency_Hz, b.gain_dB, b.phase_deg
        );
    }
    let at500 = r.points.iter().find(|b| b.frequency_Hz == 500.0).unwrap();
    assert!(at500.gain_dB > -3.0, "gain at 500 Hz {} dB", at500.gain_dB);
    assert!(
        at500.phase_deg > -90.0,
        "phase at 500 Hz {} deg",
        at500.phase_deg
    );
    // A real roll-off exists within the swept band (the test would pass vacuously on a
    // model with no dynamics).
    let last = r.points.last().unwrap();
    assert!(
        last.phase_deg < -90.0,
        "phase at {} Hz is {} deg",
        last.frequency_Hz,
        last.phase_deg
    );
    if let Some(f) = r.f_3dB {
        assert!(f > 500.0, "f_-3dB = {f}");
    }
    assert!(r.f_90.unwrap() > 500.0, "f_-90 = {:?}", r.f_90);
}

#[test]
fn static_error_at_rated_flow_is_below_one_percent() {
    let p = Parameters::default();
    let mut v = Servovalve::new(p).unwrap();
    // 70 bar valve drop, A joined to B: the load ports sit at the mean pressure.
    let u = Inputs {
        u_cmd: 10.0,
        i_in: 0.0,
        p_S: 71e5,
        p_T: 1e5,
        p_A: 36e5,
        p_B: 36e5,
        ..Inputs::default()
    };
    v.set_inputs(u).unwrap();
    v.initialize(0.0);
    run_held(&mut v, u, 0.05, 1e-4, |_| {});
    let o = v.outputs();
    let err = (p.x_s_max - o.x_s) / p.x_s_max;
    assert!(err.abs() < 0.01, "static error {err} of stroke");
    assert!(
        (o.q_A / LPM - 19.0).abs() < 1.9,
        "rated flow {} l/min",
        o.q_A / LPM
    );
}
