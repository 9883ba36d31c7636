//! FMI 2.0 Model Exchange through the C API (the project's importer, `crates/fmi-import`).
//!
//! Oracles independent of the code checked: the co-simulation FMU (its own Rodas4 at a
//! tight tolerance) against the Model Exchange FMU integrated here by a classical
//! fixed-step Runge-Kutta scheme written in the test; central differences of
//! fmi2GetDerivatives against fmi2GetDirectionalDerivative; the standard's call table
//! (section 3.2.3) for the refusals; the contact law's physics (the stop's spring appears
//! exactly where the event indicator changes sign).

mod common;

use common::importer::*;
use servovalve::variables::{vr, VARIABLES};

const N: usize = 16;
const NZ: usize = 6;
/// The state with index `k` and its derivative (value references 3000 + 2k, 3001 + 2k).
fn state_vr(k: usize) -> u32 {
    3000 + 2 * k as u32
}
fn der_vr(k: usize) -> u32 {
    3001 + 2 * k as u32
}
const X_S: usize = 4;
const V_S: usize = 5;

fn param(name: &str) -> (u32, f64) {
    let v = VARIABLES.iter().find(|v| v.name == name).unwrap();
    (v.vr, v.start.unwrap())
}

/// A Model Exchange instance in Continuous-Time Mode at t = 0 with command `u_cmd`.
fn me_instance<'a>(fmu: &'a Fmu, u_cmd: f64, params: &[(u32, f64)]) -> Instance<'a> {
    let inst = fmu.instantiate_me("me");
    assert_eq!(inst.setup(None, 0.0, None), OK, "{}", inst.all_messages());
    for (r, v) in params {
        assert_eq!(inst.set_real(&[*r], &[*v]), OK, "{}", inst.all_messages());
    }
    assert_eq!(inst.set_real(&[vr::u_cmd], &[u_cmd]), OK);
    assert_eq!(inst.enter_init(), OK, "{}", inst.all_messages());
    assert_eq!(inst.exit_init(), OK, "{}", inst.all_messages());
    let (s, info) = inst.new_discrete_states();
    assert_eq!(s, OK);
    assert_eq!(
        info,
        EventInfo::default(),
        "no discrete states, no time event"
    );
    assert_eq!(
        inst.enter_continuous_time_mode(),
        OK,
        "{}",
        inst.all_messages()
    );
    inst
}

fn f(inst: &Instance, t: f64, x: &[f64]) -> Vec<f64> {
    assert_eq!(inst.set_time(t), OK, "{}", inst.all_messages());
    assert_eq!(inst.set_continuous_states(x), OK, "{}", inst.all_messages());
    let (s, dx) = inst.derivatives(N);
    assert_eq!(s, OK, "{}", inst.all_messages());
    dx
}

/// Classical RK4 with a fixed step `h` from the instance's initial state to each of
/// `times`; the outputs `out` read there.
fn rk4(inst: &Instance, h: f64, times: &[f64], out: &[u32]) -> Vec<Vec<f64>> {
    let (s, mut x) = inst.continuous_states(N);
    assert_eq!(s, OK);
    let mut t = 0.0;
    let mut rows = vec![];
    for &t_end in times {
        while t < t_end - 1e-15 {
            let h = h.min(t_end - t);
            let k1 = f(inst, t, &x);
            let y: Vec<f64> = (0..N).map(|i| x[i] + 0.5 * h * k1[i]).collect();
            let k2 = f(inst, t + 0.5 * h, &y);
            let y: Vec<f64> = (0..N).map(|i| x[i] + 0.5 * h * k2[i]).collect();
            let k3 = f(inst, t + 0.5 * h, &y);
            let y: Vec<f64> = (0..N).map(|i| x[i] + h * k3[i]).collect();
            let k4 = f(inst, t + h, &y);
            for i in 0..N {
                x[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
            }
            t += h;
            assert_eq!(inst.set_time(t), OK);
            assert_eq!(
                inst.set_continuous_states(&x),
                OK,
                "{}",
                inst.all_messages()
            );
            let (s, enter, term) = inst.completed_integrator_step();
            assert_eq!((s, enter, term), (OK, false, false));
        }
        let (s, v) = inst.get_real(out);
        assert_eq!(s, OK, "{}", inst.all_messages());
        rows.push(v);
    }
    rows
}

/// The co-simulation FMU at rtol 1e-9 at each of `times` (steps of 1e-4 s).
fn cs(fmu: &Fmu, u_cmd: f64, params: &[(u32, f64)], times: &[f64], out: &[u32]) -> Vec<Vec<f64>> {
    let inst = fmu.instantiate("cs");
    assert_eq!(inst.setup(None, 0.0, None), OK);
    for (r, v) in params {
        assert_eq!(inst.set_real(&[*r], &[*v]), OK);
    }
    assert_eq!(inst.set_real(&[param("rtol").0], &[1e-9]), OK);
    assert_eq!(inst.set_real(&[vr::u_cmd], &[u_cmd]), OK);
    assert_eq!(inst.enter_init(), OK);
    assert_eq!(inst.exit_init(), OK);
    let mut t = 0.0;
    let mut rows = vec![];
    for &t_end in times {
        while t < t_end - 1e-12 {
            assert_eq!(inst.do_step(t, 1e-4), OK, "{}", inst.all_messages());
            t += 1e-4;
        }
        rows.push(inst.get_real(out).1);
    }
    rows
}

/// The step response (5 V: half stroke) of the ME FMU under the test's RK4 agrees with the
/// CS FMU within 0.1 % of the rated stroke and of the largest flow.
#[test]
fn model_exchange_under_rk4_agrees_with_co_simulation() {
    let fmu = Fmu::load();
    let times: Vec<f64> = (1..=20).map(|k| k as f64 * 5e-4).collect();
    let out = [vr::x_s, vr::q_A, vr::p_L];
    for params in [vec![], vec![(param("L_c").0, 0.05)]] {
        let me = me_instance(&fmu, 5.0, &params);
        let a = rk4(&me, 2e-7, &times, &out);
        let b = cs(&fmu, 5.0, &params, &times, &out);
        let scale: Vec<f64> = (0..out.len())
            .map(|j| b.iter().map(|r| r[j].abs()).fold(0.0, f64::max))
            .collect();
        for (k, (ra, rb)) in a.iter().zip(&b).enumerate() {
            for j in 0..out.len() {
                let err = (ra[j] - rb[j]).abs() / scale[j];
                assert!(
                    err < 1e-3,
                    "t = {} s, output {j}: ME {} vs CS {} ({err:e} of its largest value), params {params:?}",
                    times[k],
                    ra[j],
                    rb[j]
                );
            }
        }
        // The spool moved (the comparison is not of two resting valves).
        assert!(a.last().unwrap()[0] > 0.4 * param("x_s_max").1);
    }
}

/// The states of effects that are off have derivative 0, and the states are the layout's
/// initial values; nominals are the XML's.
#[test]
fn states_nominals_and_the_constant_states_of_effects_that_are_off() {
    let fmu = Fmu::load();
    let inst = me_instance(&fmu, 2.0, &[]);
    let (s, x) = inst.continuous_states(N);
    assert_eq!(s, OK);
    let (s, dx) = inst.derivatives(N);
    assert_eq!(s, OK);
    for k in 7..N {
        assert_eq!(
            (x[k], dx[k]),
            (0.0, 0.0),
            "state {k} of an effect that is off"
        );
    }
    assert!(dx[6] != 0.0, "the command moves the PI integral");
    // fmi2GetReal of the state variables and derivatives agrees.
    let vrs: Vec<u32> = (0..N).flat_map(|k| [state_vr(k), der_vr(k)]).collect();
    let (s, v) = inst.get_real(&vrs);
    assert_eq!(s, OK, "{}", inst.all_messages());
    for k in 0..N {
        assert_eq!((v[2 * k], v[2 * k + 1]), (x[k], dx[k]));
    }
    let (s, nom) = inst.nominals(N);
    assert_eq!(s, OK);
    assert_eq!(nom[0], 1e5);
    assert_eq!(nom[X_S], 1e-5);
    assert!(nom.iter().all(|v| *v > 0.0));
}

/// Directional derivatives of the derivatives along states and inputs equal central
/// differences of fmi2GetDerivatives (base model and with every extension on).
#[test]
fn directional_derivatives_of_the_derivatives_match_central_differences() {
    let fmu = Fmu::load();
    let all_on = vec![
        (param("m_f").0, 2e-4),
        (param("L_c").0, 0.05),
        (param("tau_m").0, 2e-4),
        (param("w_h").0, 1e-4),
        (param("tau_d").0, 1e-4),
        (param("f_sensor").0, 1500.0),
    ];
    for params in [vec![], all_on] {
        let inst = me_instance(&fmu, 4.0, &params);
        // Away from rest: 2 ms of the step response.
        let _ = rk4(&inst, 2e-7, &[2e-3], &[vr::x_s]);
        let (_, x0) = inst.continuous_states(N);
        let (_, nom) = inst.nominals(N);
        let ders: Vec<u32> = (0..N).map(der_vr).collect();
        let t = 2e-3;
        for k in 0..N {
            let (s, dd) = inst.directional_derivative(&ders, &[state_vr(k)], &[1.0]);
            assert_eq!(s, OK, "{}", inst.all_messages());
            let h = 1e-6 * nom[k].max(x0[k].abs());
            let mut xp = x0.clone();
            xp[k] += h;
            let fp = f(&inst, t, &xp);
            let mut xm = x0.clone();
            xm[k] -= h;
            let fm = f(&inst, t, &xm);
            f(&inst, t, &x0);
            for i in 0..N {
                let fd = (fp[i] - fm[i]) / (2.0 * h);
                let scale =
                    fd.abs().max(dd[i].abs()) + 1e-6 * f(&inst, t, &x0)[i].abs() / nom[k] + 1e-12;
                assert!(
                    (dd[i] - fd).abs() <= 1e-4 * scale + 1e-9 * nom[i] / nom[k],
                    "d der({i}) / d x({k}): analytic {} vs differences {fd}, params {params:?}",
                    dd[i]
                );
            }
        }
        // Along inputs: the command and the load pressure p_A.
        for (input, h) in [(vr::u_cmd, 1e-4), (vr::p_A, 10.0)] {
            let (_, u0) = inst.get_real(&[input]);
            let (s, dd) = inst.directional_derivative(&ders, &[input], &[1.0]);
            assert_eq!(s, OK, "{}", inst.all_messages());
            inst.set_real(&[input], &[u0[0] + h]);
            let fp = f(&inst, t, &x0);
            inst.set_real(&[input], &[u0[0] - h]);
            let fm = f(&inst, t, &x0);
            inst.set_real(&[input], &[u0[0]]);
            for i in 0..N {
                let fd = (fp[i] - fm[i]) / (2.0 * h);
                assert!(
                    (dd[i] - fd).abs() <= 1e-4 * fd.abs().max(dd[i].abs()) + 1e-10 * nom[i],
                    "d der({i}) / d input {input}: analytic {} vs differences {fd}",
                    dd[i]
                );
            }
        }
    }
}

/// The spool's stop indicator changes sign at x_s_stop, and exactly there the stop's
/// spring enters the spool's acceleration: -K_stop depth / m_s (the contact law).
#[test]
fn the_stop_indicator_changes_sign_where_the_stop_acts() {
    let fmu = Fmu::load();
    let inst = me_instance(&fmu, 0.0, &[]);
    let (_, x0) = inst.continuous_states(N);
    let (stop, k_stop, m_s) = (param("x_s_stop").1, param("K_stop").1, param("m_s").1);
    let at = |x_s: f64| {
        let mut x = x0.clone();
        x[X_S] = x_s;
        let d = f(&inst, 0.0, &x);
        let (s, z) = inst.event_indicators(NZ);
        assert_eq!(s, OK, "{}", inst.all_messages());
        (z, d[V_S])
    };
    let depth = 1e-7;
    let (z_in, a_in) = at(stop - depth);
    let (z_on, a_on) = at(stop);
    let (z_out, a_out) = at(stop + depth);
    assert!(
        z_in[0] > 0.0 && z_on[0] == 0.0 && z_out[0] < 0.0,
        "{z_in:?} {z_out:?}"
    );
    assert!(z_in[1] > 0.0 && z_out[1] > 0.0, "the lower stop is far");
    // Outside contact the acceleration is smooth (its slope from the feedback spring and
    // flow forces is tiny over 0.1 um); beyond the stop the spring adds -K_stop depth / m_s.
    let smooth = a_on - a_in;
    let jump = (a_out - a_on) - smooth;
    let expect = -k_stop * depth / m_s;
    assert!(
        (jump - expect).abs() < 1e-2 * expect.abs(),
        "the stop's force appears at the indicator's zero: {jump} vs {expect}"
    );
    // At rest (command 0, spool centred) every indicator is positive: no contact, no limit.
    f(&inst, 0.0, &x0);
    let (_, z0) = inst.event_indicators(NZ);
    assert!(z0.iter().all(|z| *z > 0.0), "{z0:?}");
    // With the spool held at the stop and command 0 the PI demand is -K_p x_s (integral
    // zero): the lower current-limit indicator is i_max - K_p x_s, the upper i_max + K_p x_s.
    let (k_p, i_max) = (param("K_p").1, param("i_max").1);
    let x_s = stop - depth;
    assert!((z_in[5] - (i_max - k_p * x_s)).abs() < 1e-9 * i_max.max(k_p * x_s));
    assert!((z_in[4] - (i_max + k_p * x_s)).abs() < 1e-9 * i_max.max(k_p * x_s));
    // Flapper indicators x_f0 +- x_f: positive (the flapper is off both nozzles).
    assert!(z_in[2] > 0.0 && z_in[3] > 0.0);
}

/// Refusals: the standard's table (section 3.2.3) and the interface rules, each with a
/// logged reason; non-finite and non-physical states are never accepted.
#[test]
fn illegal_calls_and_bad_states_are_refused_with_a_reason() {
    let fmu = Fmu::load();
    // ME calls on a co-simulation instance.
    let c = fmu.instantiate("cs");
    c.initialize();
    assert_eq!(c.derivatives(N).0, ERROR);
    assert!(
        c.logged(&["fmi2GetDerivatives refused", "co-simulation instance"]),
        "{}",
        c.all_messages()
    );
    // CS calls on an ME instance, in any state.
    let m = fmu.instantiate_me("me");
    assert_eq!(m.do_step(0.0, 1e-4), ERROR);
    assert!(
        m.logged(&["fmi2DoStep refused", "Model Exchange instance"]),
        "{}",
        m.all_messages()
    );
    let m = me_instance(&fmu, 0.0, &[]);
    assert_eq!(
        m.set_real_input_derivatives(&[vr::u_cmd], &[1], &[1.0]),
        ERROR
    );
    assert!(
        m.logged(&["fmi2SetRealInputDerivatives refused"]),
        "{}",
        m.all_messages()
    );
    // The table: states only in Continuous-Time Mode, discrete update only in Event Mode.
    let m = fmu.instantiate_me("me");
    assert_eq!(m.setup(None, 0.0, None), OK);
    assert_eq!(m.set_continuous_states(&[0.0; N]), ERROR);
    assert!(m.logged(&["fmi2SetContinuousStates called in state Instantiated"]));
    let m = me_instance(&fmu, 0.0, &[]);
    assert_eq!(m.new_discrete_states().0, ERROR);
    assert!(m.logged(&["fmi2NewDiscreteStates called in state ContinuousTimeMode"]));
    let m = me_instance(&fmu, 0.0, &[]);
    assert_eq!(m.enter_event_mode(), OK);
    assert_eq!(m.set_continuous_states(&[0.0; N]), ERROR);
    assert!(m.logged(&["fmi2SetContinuousStates called in state EventMode"]));
    // A tunable parameter in Continuous-Time Mode: refused (Event Mode only).
    let m = me_instance(&fmu, 0.0, &[]);
    assert_eq!(m.set_real(&[param("rtol").0], &[1e-4]), ERROR);
    assert!(
        m.logged(&["Continuous-Time Mode only inputs"]),
        "{}",
        m.all_messages()
    );
    // Wrong lengths, a non-finite state (named), a non-physical one (not stored).
    let m = me_instance(&fmu, 0.0, &[]);
    assert_eq!(m.derivatives(N - 1).0, ERROR);
    assert!(m.logged(&["nx = 15, but this FMU has 16 continuous states"]));
    let m = me_instance(&fmu, 0.0, &[]);
    let (_, x0) = m.continuous_states(N);
    let mut bad = x0.clone();
    bad[X_S] = f64::NAN;
    assert_eq!(m.set_continuous_states(&bad), ERROR);
    assert!(
        m.logged(&["state state.x_s (x[4]) = NaN is not finite"]),
        "{}",
        m.all_messages()
    );
    let m = me_instance(&fmu, 0.0, &[]);
    let mut far = x0.clone();
    far[0] = 1e12; // p_L far above p_max
    assert_eq!(m.set_continuous_states(&far), DISCARD);
    assert!(m.logged(&["not physical", "p_L"]), "{}", m.all_messages());
    assert_eq!(m.continuous_states(N).1, x0, "nothing stored");
    assert_eq!(m.derivatives(N).0, OK);
    // Time before the start.
    assert_eq!(m.set_time(-1.0), ERROR);
    // An FMU state saved in Continuous-Time Mode restores into an ME instance only.
    let m = me_instance(&fmu, 3.0, &[]);
    let (s, mut st) = m.get_state();
    assert_eq!(s, OK, "{}", m.all_messages());
    let (s, bytes) = m.serialize(&st);
    assert_eq!(s, OK);
    assert_eq!(m.set_state(&st), OK, "{}", m.all_messages());
    m.free_state(&mut st);
    let c = fmu.instantiate("cs");
    c.initialize();
    let (s, mut other) = c.deserialize(&bytes);
    assert_eq!(s, OK, "{}", c.all_messages());
    assert_eq!(c.set_state(&other), ERROR);
    assert!(c.logged(&["other interface"]), "{}", c.all_messages());
    c.free_state(&mut other);
}
