//! Dynamic physics of the model core: gains and signs, balances of mass and energy, the
//! full flapper model's limit, the physical limits, and the solver's determinism.

use servovalve::params::Parameters;
use servovalve::valve::{Inputs, Servovalve};
use test_support::valve_runs::*;

#[test]
fn positive_current_gives_positive_spool_position_and_flow_out_of_a() {
    let mut v = current_driven(Parameters::default());
    run_held(&mut v, mid_load(0.0, 5e-3), 0.03, 1e-4, |_| {});
    let o = v.outputs();
    assert!(o.x_s > 0.0, "x_s = {}", o.x_s);
    assert!(
        o.q_A > 0.0 && o.q_B < 0.0,
        "q_A = {}, q_B = {}",
        o.q_A,
        o.q_B
    );
    assert!(o.theta_f.abs() < 1e-3, "the flapper returns near null");
}

#[test]
fn static_gain_with_ports_blocked_is_km_over_3kr_lre() {
    // model.md: outside the underlap, ports blocked, x_s / i ~= K_m / (3 K_r l_re), about
    // -0.75 % with the defaults.
    let p = Parameters::default();
    let d = servovalve::params::check(&p).unwrap();
    let gain = p.K_m / (3.0 * p.K_r * d.l_re);
    for i in [-10e-3, 5e-3, 15e-3] {
        let mut v = current_driven(p);
        run_blocked(&mut v, 0.0, i, 0.04, 1e-4, |_| {});
        let ratio = v.outputs().x_s / (gain * i);
        assert!(
            (ratio - 1.0).abs() < 0.02,
            "i = {i}: x_s / (K_m i / (3 K_r l_re)) = {ratio}"
        );
    }
}

#[test]
fn command_drive_holds_the_commanded_position() {
    let p = Parameters::default();
    let mut v = Servovalve::new(p).unwrap();
    run_blocked(&mut v, 5.0, 0.0, 0.04, 1e-4, |_| {});
    let err = (v.outputs().x_s - 0.5 * p.x_s_max) / p.x_s_max;
    assert!(err.abs() < 1e-3, "static error {err} of stroke");
}

#[test]
fn mass_balance_at_steady_state() {
    let mut v = Servovalve::new(Parameters::default()).unwrap();
    run_held(&mut v, mid_load(3.0, 0.0), 0.05, 1e-4, |_| {});
    let o = v.outputs();
    let e = v.evaluate();
    assert!(o.q_A > 1e-5, "a real load flow: {}", o.q_A);
    let balance = o.q_S - (o.q_A + o.q_B + o.q_T);
    assert!(
        balance.abs() <= 1e-6 * o.q_S,
        "q_S - q_A - q_B - q_T = {balance} of {}",
        o.q_S
    );
    // And the pilot stage alone: inflow equals nozzle flow equals drain flow.
    assert!((e.Q_SL + e.Q_SR - e.Q_ET).abs() <= 1e-6 * e.Q_ET);
}

#[test]
fn power_balance_over_a_sine_run() {
    // Energy delivered by the sources = energy dissipated in the R elements + change of the
    // energy stored in the C and I elements, with the paper's modulated chamber law's own
    // (small) residual accounted for.
    let p = Parameters::default();
    let mut v = Servovalve::with_energy_audit(p).unwrap();
    v.set_inputs(mid_load(0.0, 0.0)).unwrap();
    v.initialize(0.0);
    let w0 = v.energy().unwrap().stored;
    let h = 1e-5;
    for k in 0..2000 {
        let t = k as f64 * h;
        let u = mid_load(
            4.0 * (2.0 * std::f64::consts::PI * 100.0 * (t + 0.5 * h)).sin(),
            0.0,
        );
        v.set_inputs(u).unwrap();
        v.advance_to(t + h).unwrap();
    }
    let e = v.energy().unwrap();
    let closure = e.delivered - e.dissipated + e.modulated_c - (e.stored - w0);
    assert!(e.dissipated > 1.0, "a real energy flow: {} J", e.dissipated);
    assert!(
        closure.abs() <= 1e-5 * e.dissipated,
        "energy closure {closure} J of {} J dissipated",
        e.dissipated
    );
    assert!(
        e.modulated_c.abs() <= 1e-3 * e.dissipated,
        "the modulated-C residual stays small: {}",
        e.modulated_c
    );
    // Each R element dissipates: the total over the run is positive and below the input.
    assert!(e.dissipated <= e.delivered * 1.01);
}

/// Steady spool position for a current with ports blocked.
fn steady_xs(p: Parameters, i: f64) -> f64 {
    let mut v = current_driven(p);
    run_blocked(&mut v, 0.0, i, 0.04, 1e-4, |_| {});
    v.outputs().x_s
}

#[test]
fn full_flapper_model_converges_to_the_reduced_one_with_its_compliance_term() {
    let base = Parameters::default();
    let i = 10e-3;
    let reduced = steady_xs(base, i);
    // Static gain of the full model is independent of m_f; its m_f -> 0 limit is eq. (10)
    // plus the tube-compliance term, about 6 % below (10) alone (model.md).
    let mut p = base;
    p.m_f = 1e-5;
    let full = steady_xs(p, i);
    let drop = 1.0 - full / reduced;
    assert!(
        drop > 0.03 && drop < 0.09,
        "full model {full} vs reduced {reduced}: {drop}"
    );
    // Dynamics: the step responses of decreasing m_f approach each other.
    let trace = |m_f: f64| {
        let mut p = base;
        p.m_f = m_f;
        let mut v = current_driven(p);
        let mut xs = Vec::new();
        run_held(&mut v, mid_load(0.0, i), 0.005, 1e-4, |v| {
            xs.push(v.outputs().x_s)
        });
        xs
    };
    let (a, b, c) = (trace(1e-3), trace(1e-4), trace(1e-5));
    let dist = |x: &[f64], y: &[f64]| {
        x.iter()
            .zip(y)
            .map(|(p, q)| (p - q).abs())
            .fold(0.0, f64::max)
    };
    let (d1, d2) = (dist(&a, &c), dist(&b, &c));
    assert!(
        d2 < 0.5 * d1,
        "m_f 1e-3 -> 1e-4 -> 1e-5: distances {d1} then {d2}"
    );
}

#[test]
fn pilot_chambers_never_fall_below_vapour_pressure() {
    // An impact: the spool is given 2 m/s toward R; chamber L expands far faster than the
    // inlet orifice can fill it.
    let p = Parameters::default();
    let mut v = current_driven(p);
    let mut rec = v.save();
    rec.x[5] = 2.0;
    v.restore(&rec).unwrap();
    let mut min_p = f64::INFINITY;
    let mut seen = false;
    run_held(&mut v, mid_load(0.0, 0.0), 2e-3, 1e-6, |v| {
        let o = v.outputs();
        min_p = min_p.min(o.p_L).min(o.p_R);
        seen |= o.cavitation;
    });
    assert!(seen, "the cavitation is reported");
    assert!(
        min_p >= p.p_vap - 1.0,
        "lowest chamber pressure {min_p} Pa, vapour pressure {}",
        p.p_vap
    );
}

#[test]
fn flapper_and_spool_stop_at_their_hard_stops() {
    let p = Parameters::default();
    let mut v = current_driven(p);
    let mut min_gap = f64::INFINITY;
    let (mut flapper, mut spool) = (false, false);
    let mut max_xs: f64 = 0.0;
    run_held(&mut v, mid_load(0.0, 0.3), 0.02, 1e-4, |v| {
        let e = v.evaluate();
        min_gap = min_gap.min(e.gap_L).min(e.gap_R);
        flapper |= e.flapper_contact;
        spool |= e.spool_contact;
        max_xs = max_xs.max(e.x_s);
    });
    assert!(
        flapper && spool,
        "contacts reported: flapper {flapper}, spool {spool}"
    );
    assert!(min_gap >= 0.0, "a nozzle gap went negative: {min_gap}");
    assert!(
        max_xs < p.x_s_stop * 1.02,
        "spool at {max_xs}, end cap at {}",
        p.x_s_stop
    );
    let x_f = v.outputs().x_f.abs();
    assert!(
        x_f < p.x_f0 * 1.05,
        "flapper penetrates the nozzle by {} m",
        x_f - p.x_f0
    );
}

/// 200 communication steps of a 50 Hz command from the valve's present time; the spool
/// positions' bit patterns.
fn sine_run(v: &mut Servovalve) -> Vec<u64> {
    let t0 = v.time();
    (0..200)
        .map(|k| {
            let t = t0 + k as f64 * 1e-4;
            v.set_inputs(mid_load(
                8.0 * (2.0 * std::f64::consts::PI * 50.0 * t).sin(),
                0.0,
            ))
            .unwrap();
            v.advance_to(t + 1e-4).unwrap();
            v.outputs().x_s.to_bits()
        })
        .collect()
}

#[test]
fn reruns_are_bit_identical_and_save_restore_continues_exactly() {
    let mut a = Servovalve::new(Parameters::default()).unwrap();
    let mut b = Servovalve::new(Parameters::default()).unwrap();
    assert_eq!(
        sine_run(&mut a),
        sine_run(&mut b),
        "two runs from the same start"
    );
    let saved = a.save();
    let cont_a = sine_run(&mut a);
    let mut c = Servovalve::new(Parameters::default()).unwrap();
    c.restore(&saved).unwrap();
    assert_eq!(
        cont_a,
        sine_run(&mut c),
        "a restored copy continues bit for bit"
    );
    assert_eq!(a.stats(), c.stats(), "and does the same work");
}

#[test]
fn inputs_hold_between_steps_and_time_is_reached_exactly() {
    let mut v = Servovalve::new(Parameters::default()).unwrap();
    v.set_inputs(Inputs {
        u_cmd: 2.0,
        ..mid_load(0.0, 0.0)
    })
    .unwrap();
    let mut t = 0.0;
    for h in [1e-6, 1e-5, 1e-4, 1e-3, 1e-2] {
        t += h;
        v.advance_to(t).unwrap();
        assert_eq!(
            v.time(),
            t,
            "target time reached exactly after a step of {h}"
        );
    }
}
