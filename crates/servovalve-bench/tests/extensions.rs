//! The extensions of `effects.md`, each behind parameters whose defaults switch it off:
//! off, the base model is exactly the paper's (no extra state); on, each shows the
//! signature that `effects.md` says identifies it in measured data.

use std::f64::consts::PI;

use servovalve::elements::chamber::effective_bulk_modulus;
use servovalve::params::Parameters;
use servovalve::valve::layout::{Layout, N_BASE};
use servovalve::valve::Servovalve;
use servovalve_bench::signal::sine_response;
use test_support::valve_runs::*;

#[test]
fn by_default_every_extension_is_off_and_the_model_has_the_papers_seven_states() {
    let p = Parameters::default();
    let l = Layout::new(&p, false);
    assert_eq!(l.n, N_BASE);
    assert!(
        l.coil.is_none()
            && l.eddy.is_none()
            && l.hysteresis.is_none()
            && l.delay.is_none()
            && l.sensor.is_none()
            && l.x_fg.is_none()
    );
    assert_eq!((p.F_c, p.air_fraction), (0.0, 0.0));
    let mut on = p;
    (on.L_c, on.tau_m, on.w_h, on.tau_d, on.f_sensor) = (0.05, 2e-4, 4e-4, 1e-4, 1500.0);
    assert_eq!(Layout::new(&on, false).n, N_BASE + 1 + 1 + 1 + 2 + 2);
}

/// Current drive from rest at i_in = 0, then a step to `i` at t = 0; returns (t, i_tm).
fn current_step(p: Parameters, i: f64, t_end: f64, h: f64) -> (Servovalve, Vec<(f64, f64)>) {
    let mut v = current_driven(p);
    let mut trace = vec![];
    run_held(&mut v, mid_load(0.0, i), t_end, h, |v| {
        trace.push((v.time(), v.outputs().i_tm))
    });
    (v, trace)
}

fn coil() -> Parameters {
    Parameters {
        L_c: 0.05,
        ..Default::default()
    }
}

#[test]
fn coil_and_driver_lag_the_current_with_their_corner_frequency() {
    let p = coil();
    let tau = p.L_c / (p.R_c + p.K_drv); // 80 us: the 2 kHz corner of effects.md
    let (_, trace) = current_step(p, 5e-3, 2e-3, 2e-6);
    let i_end = trace.last().unwrap().1;
    // The proportional driver leaves a static error K_drv / (R_c + K_drv).
    let i_ss = 5e-3 * p.K_drv / (p.R_c + p.K_drv);
    assert!(
        (i_end / i_ss - 1.0).abs() < 0.02,
        "steady coil current {i_end} vs {i_ss}"
    );
    let at_tau = trace.iter().find(|(t, _)| *t >= tau).unwrap().1;
    let frac = at_tau / i_end;
    assert!(
        (frac - (1.0 - (-1.0f64).exp())).abs() < 0.05,
        "after one time constant {frac:.3} of the final current"
    );
}

#[test]
fn the_drivers_voltage_limit_slews_a_large_step() {
    let p = coil();
    let (_, trace) = current_step(p, 0.08, 1e-4, 2e-6);
    // Saturated: di/dt = (V_max - R_c i) / L_c, about 480 A/s at the start.
    let at = trace.iter().find(|(t, _)| *t >= 20e-6 - 1e-12).unwrap();
    let slew = p.V_max / p.L_c * at.0;
    assert!(
        (at.1 / slew - 1.0).abs() < 0.05,
        "i = {} A at {} s, slew limit predicts {slew}",
        at.1,
        at.0
    );
    // Without the limit the same step follows the driver's exponential, far faster.
    let mut fast = p;
    fast.V_max = 1000.0;
    let (_, tr) = current_step(fast, 0.08, 1e-4, 2e-6);
    let (t, i) = *tr.iter().find(|(t, _)| *t >= 20e-6 - 1e-12).unwrap();
    let tau = p.L_c / (p.R_c + p.K_drv);
    let exponential = 0.08 * p.K_drv / (p.R_c + p.K_drv) * (1.0 - (-t / tau).exp());
    assert!(
        (i / exponential - 1.0).abs() < 0.05,
        "unlimited: {i} A vs {exponential} A"
    );
    assert!(
        i > 1.4 * at.1,
        "the limit slows the step: {} A vs {i} A",
        at.1
    );
}

#[test]
fn eddy_currents_lag_the_torque_by_their_time_constant() {
    let p = Parameters {
        tau_m: 2e-4,
        ..Default::default()
    };
    let mut v = current_driven(p);
    let mut trace = vec![];
    run_held(&mut v, mid_load(0.0, 5e-3), 1e-3, 2e-6, |v| {
        let e = v.evaluate();
        trace.push((v.time(), e.T_m, e.T_static));
    });
    let (_, t_m, t_s) = *trace.iter().find(|(t, _, _)| *t >= p.tau_m).unwrap();
    assert!(
        (t_m / t_s - (1.0 - (-1.0f64).exp())).abs() < 0.03,
        "T_m / T_static = {} after tau_m",
        t_m / t_s
    );
    assert!(
        t_s < 0.0,
        "positive current, negative torque (T_m = -K_m i)"
    );
}

#[test]
fn hysteresis_opens_a_loop_of_its_width_between_rising_and_falling_current() {
    let p = Parameters {
        w_h: 2e-3,
        ..Default::default()
    };
    let mut v = current_driven(p);
    let h = 1e-4;
    let (mut up, mut down) = (None, None);
    // A slow triangle 0 -> 20 mA -> 0 over 0.2 s: far below the operator's corner.
    for k in 1..=2000 {
        let t = k as f64 * h;
        let i = if t <= 0.1 { 0.2 * t } else { 0.2 * (0.2 - t) };
        v.set_inputs(mid_load(0.0, i)).unwrap();
        v.advance_to(t).unwrap();
        let e = v.evaluate();
        if up.is_none() && t >= 0.05 {
            up = Some((e.i_tm, e.i_mag));
        }
        if down.is_none() && t >= 0.15 {
            down = Some((e.i_tm, e.i_mag));
        }
    }
    let ((iu, mu), (id, md)) = (up.unwrap(), down.unwrap());
    assert!(
        (iu - id).abs() < 1e-6,
        "the same current on both branches: {iu}, {id}"
    );
    let width = md - mu;
    assert!(
        (width / p.w_h - 1.0).abs() < 0.05,
        "loop width {width} A, w_h = {}",
        p.w_h
    );
}

#[test]
fn the_electronics_delay_lags_the_phase_linearly_in_frequency_without_gain_change() {
    for (tau, f) in [(1e-4, 200.0), (2e-4, 300.0)] {
        let mut responses = vec![];
        for delay in [0.0, tau] {
            let p = Parameters {
                tau_d: delay,
                ..Default::default()
            };
            let mut v = current_driven(p);
            // 1000 steps per period: the held input's staircase, read at the end of each step
            // through the delay's direct feed-through, then lags by at most 0.2 deg.
            let h = 1.0 / (f * 1000.0);
            let (mut t_fit, mut i_in, mut i_tm) = (vec![], vec![], vec![]);
            for k in 0..(1000 * 20) {
                let t = k as f64 * h;
                let u = 5e-3 * (2.0 * PI * f * (t + 0.5 * h)).sin();
                v.set_inputs(mid_load(0.0, u)).unwrap();
                v.advance_to(t + h).unwrap();
                if k >= 1000 * 10 {
                    t_fit.push(t + h);
                    i_in.push(5e-3 * (2.0 * PI * f * (t + h)).sin());
                    i_tm.push(v.outputs().i_tm);
                }
            }
            responses.push(sine_response(&t_fit, &i_in, &i_tm, f).unwrap());
        }
        // The delay's own response: the run with the delay over the same run without it, which
        // cancels the sampling's own (small) phase.
        let r = responses[1].div(responses[0]);
        let phase = r.arg().to_degrees();
        let expected = -360.0 * f * tau;
        assert!(
            (phase - expected).abs() < 0.5,
            "tau {tau}, {f} Hz: phase {phase} deg, delay {expected} deg"
        );
        assert!((r.abs() - 1.0).abs() < 0.005, "gain {}", r.abs());
    }
}

#[test]
fn the_position_sensor_filters_what_the_controller_and_the_output_see() {
    let p = Parameters {
        f_sensor: 1500.0,
        ..Default::default()
    };
    let mut v = Servovalve::new(p).unwrap();
    // Steady: the measurement equals the position.
    run_held(&mut v, mid_load(4.0, 0.0), 0.03, 1e-4, |_| {});
    let o = v.outputs();
    assert!(
        (o.x_s_meas / o.x_s - 1.0).abs() < 1e-4,
        "steady x_s_meas {} vs x_s {}",
        o.x_s_meas,
        o.x_s
    );
    // At the sensor's natural frequency: -90 deg and a gain of 1 / (2 zeta).
    let f = p.f_sensor;
    let h = 1.0 / (f * 40.0);
    let (mut t_fit, mut xs, mut xm) = (vec![], vec![], vec![]);
    for k in 0..(40 * 30) {
        let t = v.time();
        v.set_inputs(mid_load(0.5 * (2.0 * PI * f * t).sin(), 0.0))
            .unwrap();
        v.advance_to(t + h).unwrap();
        if k >= 40 * 20 {
            let o = v.outputs();
            t_fit.push(v.time());
            xs.push(o.x_s);
            xm.push(o.x_s_meas);
        }
    }
    let r = sine_response(&t_fit, &xs, &xm, f).unwrap();
    assert!(
        (r.arg().to_degrees() + 90.0).abs() < 2.0,
        "phase {} deg",
        r.arg().to_degrees()
    );
    assert!(
        (r.abs() - 1.0 / (2.0 * p.zeta_sensor)).abs() < 0.02,
        "gain {}",
        r.abs()
    );
}

#[test]
fn coil_and_friction_keep_the_energy_balance_and_friction_dissipates() {
    let p = Parameters {
        L_c: 0.05,
        F_c: 5.0,
        ..Default::default()
    };
    let mut v = Servovalve::with_energy_audit(p).unwrap();
    v.set_inputs(mid_load(0.0, 0.0)).unwrap();
    v.initialize(0.0);
    let w0 = v.energy().unwrap().stored;
    let h = 1e-5;
    let mut friction = 0.0;
    for k in 0..2000 {
        let t = k as f64 * h;
        v.set_inputs(mid_load(
            4.0 * (2.0 * PI * 100.0 * (t + 0.5 * h)).sin(),
            0.0,
        ))
        .unwrap();
        v.advance_to(t + h).unwrap();
        let e = v.evaluate();
        friction += -e.F_fric * e.v_s * h;
    }
    let e = v.energy().unwrap();
    let closure = e.delivered - e.dissipated + e.modulated_c - (e.stored - w0);
    assert!(
        closure.abs() <= 1e-5 * e.dissipated,
        "energy closure {closure} J of {} J",
        e.dissipated
    );
    assert!(friction > 1e-4, "friction dissipated {friction} J");
}

#[test]
fn entrained_air_softens_the_oil_at_low_pressure_only() {
    let (beta, eps) = (1.5e9, 0.01);
    assert_eq!(effective_bulk_modulus(beta, 0.0, 2e5, 3e3), beta);
    let low = effective_bulk_modulus(beta, eps, 2e5, 3e3);
    let high = effective_bulk_modulus(beta, eps, 200e5, 3e3);
    assert!(low < 0.05 * beta, "at 2 bar: {low:e}");
    assert!(high > 0.7 * beta && high < beta, "at 200 bar: {high:e}");
    // In the valve: the air's effect depends on the supply pressure, the signature that
    // separates it from the other effects (effects.md). At 11 bar the small-signal response
    // at 1 kHz lags clearly more with 5 % air; at 211 bar hardly at all.
    let phase_at = |air: f64, p_s: f64| {
        let p = Parameters {
            air_fraction: air,
            ..Default::default()
        };
        let cfg = servovalve_bench::frf::SineTestConfig::new(p_s, 1e5);
        servovalve_bench::frf::sine_test(&p, 5.0, 1000.0, &cfg, false)
            .unwrap()
            .0
            .phase_deg
    };
    let extra_lag =
        |p_s: f64| servovalve_bench::signal::phase_error(phase_at(0.05, p_s), phase_at(0.0, p_s));
    let (low, high) = (extra_lag(11e5), extra_lag(211e5));
    assert!(low < -5.0, "extra phase at 11 bar: {low} deg");
    assert!(
        high.abs() < 1.0 && high.abs() < 0.2 * low.abs(),
        "extra phase at 211 bar: {high} deg"
    );
}
