//! Static physics of the model core: the constitutive laws' continuity, symmetry, the
//! derived constants, and the catalogue figures that need no time integration.

use servovalve::elements::orifice::{soft_min1, sqrt_pm, Metering, DP_REG, TRANSITION_BAND};
use servovalve::params::{check, ParamError, Parameters};
use servovalve::valve::{blocked_port_leakage, steady, Inputs, Servovalve};

const BAR: f64 = 1e5;
const LPM: f64 = 1.0 / 60000.0;

fn metering(p: &Parameters) -> Metering {
    let v = Servovalve::new(*p).unwrap();
    v.assembly().metering
}

/// Value and one-sided slopes of f at x, by differences of step h.
fn one_sided(f: impl Fn(f64) -> f64, x: f64, h: f64) -> (f64, f64, f64, f64) {
    let left = (f(x) - f(x - h)) / h;
    let right = (f(x + h) - f(x)) / h;
    (f(x - h * 1e-6), f(x + h * 1e-6), left, right)
}

#[test]
fn derived_constants_match_the_continuity_conditions() {
    let p = Parameters::default();
    let d = check(&p).unwrap();
    let d0 = ((p.d_r.powi(2) + (p.d_r + 2.0 * p.e).powi(2)).sqrt() - p.d_r) / 2.0;
    assert!((d.d_0 - d0).abs() < 1e-18);
    assert!((d.x_0 - p.e.powi(3) / (48.0 * p.delta.powi(2) * d0 * d0)).abs() < 1e-18);
    // model.md: k_I is about -1.6 um with the defaults.
    assert!(d.k_I < -1.4e-6 && d.k_I > -1.8e-6, "k_I = {}", d.k_I);
    assert!((d.L_t - p.k_t * d0).abs() < 1e-18);
}

#[test]
fn metering_flow_is_c0_and_c1_at_zero_opening_in_the_laminar_regime() {
    let m = metering(&Parameters::default());
    for dp in [0.5 * BAR, 5.0 * BAR, 30.0 * BAR] {
        let f = |x: f64| m.flow(x, dp);
        let h = 1e-10;
        let (below, above, left, right) = one_sided(f, 0.0, h);
        assert!(
            (below - above).abs() <= 1e-6 * above.abs(),
            "C0 at dp = {dp}: {below} vs {above}"
        );
        // Slopes from both sides agree to the first-order difference error.
        assert!(
            (left - right).abs() <= 2e-3 * right.abs(),
            "C1 at dp = {dp}: {left} vs {right}"
        );
        assert!(right > 0.0, "flow grows with the opening");
    }
}

#[test]
fn metering_flow_value_is_continuous_at_zero_opening_at_high_pressure() {
    let m = metering(&Parameters::default());
    for dp in [61.0 * BAR, 105.0 * BAR, 210.0 * BAR] {
        let below = m.flow(-1e-15, dp);
        let above = m.flow(0.0, dp);
        assert!(
            (below - above).abs() <= 1e-6 * above,
            "dp = {dp}: {below} vs {above}"
        );
    }
}

#[test]
fn laminar_turbulent_transition_is_c0_and_c1_in_pressure_and_opening() {
    let p = Parameters::default();
    let m = metering(&p);
    let x = 20e-6;
    let d = m.opening(x);
    // Transition: laminar flow = turbulent flow.
    let c = 4.0 * p.delta.powi(2) * d / p.mu / (p.C_d_inf * (2.0 / p.rho).sqrt());
    let dp_t = 1.0 / (c * c);
    for dp in [
        dp_t * (1.0 - TRANSITION_BAND),
        dp_t,
        dp_t * (1.0 + TRANSITION_BAND).powi(2),
    ] {
        let h = dp * 1e-6;
        let (below, above, left, right) = one_sided(|q| m.flow(x, q), dp, h);
        assert!((below - above).abs() <= 1e-8 * above);
        assert!(
            (left - right).abs() <= 1e-4 * right,
            "slope in dp at {dp}: {left} vs {right}"
        );
    }
    // And in the opening, at the pressure where this opening is at its transition.
    let hx = 1e-12;
    let (below, above, left, right) = one_sided(|xx| m.flow(xx, dp_t), x, hx);
    assert!((below - above).abs() <= 1e-8 * above);
    assert!((left - right).abs() <= 1e-4 * right.abs());
    // The rounding is bounded: within the band at most band/4 off min(r, 1), outside exact.
    assert_eq!(soft_min1(0.5), 0.5);
    assert_eq!(soft_min1(2.0), 1.0);
    assert!((soft_min1(1.0) - (1.0 - TRANSITION_BAND / 4.0)).abs() < 1e-15);
}

#[test]
fn square_root_regularization_is_bounded() {
    for dp in [1.0 * BAR, 10.0 * BAR, 100.0 * BAR] {
        let rel = (sqrt_pm(dp) - dp.sqrt()).abs() / dp.sqrt();
        assert!(
            rel <= (DP_REG / dp).powi(2) / 4.0 * 1.01,
            "dp = {dp}: {rel}"
        );
        assert_eq!(sqrt_pm(-dp), -sqrt_pm(dp));
    }
}

#[test]
fn null_is_symmetric_and_flows_are_odd_in_spool_position() {
    let p = Parameters::default();
    let v = Servovalve::new(p).unwrap();
    let asm = v.assembly();
    let (p_l, p_r, _) = steady::pilot_at_rest(asm, 0.0, Inputs::default().p_S, 1e5);
    assert!((p_l - p_r).abs() <= 1e-9 * p_l, "p_L = {p_l}, p_R = {p_r}");
    let leak = blocked_port_leakage(&p, 0.0, 211e5, 1e5).unwrap();
    assert!((leak.p_A - leak.p_B).abs() <= 1e-6 * leak.p_A);
    let mid = 0.5 * (211e5 + 1e5);
    let u = Inputs {
        p_S: 211e5,
        p_T: 1e5,
        p_A: mid,
        p_B: mid,
        ..Inputs::default()
    };
    let mut x = v.state().to_vec();
    x.resize(16, 0.0);
    let e0 = asm.evaluate(&u, &x);
    assert!(
        e0.q_A.abs() < 1e-15 && e0.q_B.abs() < 1e-15,
        "q_A = {}, q_B = {}",
        e0.q_A,
        e0.q_B
    );
    for xs in [1e-6, 1e-5, 2e-4] {
        let mut xp = x.clone();
        xp[4] = xs;
        let mut xm = x.clone();
        xm[4] = -xs;
        let (ep, em) = (asm.evaluate(&u, &xp), asm.evaluate(&u, &xm));
        assert!(ep.q_A > 0.0, "positive spool position gives flow out of A");
        assert!(
            (ep.q_A + em.q_A).abs() <= 1e-12 * ep.q_A.abs(),
            "q_A odd at {xs}"
        );
        assert!(
            (ep.q_B + em.q_B).abs() <= 1e-12 * ep.q_B.abs(),
            "q_B odd at {xs}"
        );
        assert!(
            (ep.q_A + ep.q_B).abs() <= 1e-12 * ep.q_A.abs(),
            "q_A = -q_B for a symmetric load"
        );
        assert!(
            (ep.F_flow + em.F_flow).abs() <= 1e-9 * ep.F_flow.abs(),
            "flow force odd"
        );
        assert!(ep.F_flow < 0.0, "flow forces centre the spool");
    }
}

#[test]
fn catalogue_rated_flow_at_70_bar_valve_drop() {
    // Full stroke (the PI loop holds x_s = x_s_max exactly at steady state), A joined to B:
    // each metering land drops half of p_S - p_T = 70 bar.
    let p = Parameters::default();
    let v = Servovalve::new(p).unwrap();
    let (p_t, p_s) = (1e5, 71e5);
    let mid = 0.5 * (p_s + p_t);
    let u = Inputs {
        p_S: p_s,
        p_T: p_t,
        p_A: mid,
        p_B: mid,
        ..Inputs::default()
    };
    let mut x = v.state().to_vec();
    x.resize(16, 0.0);
    x[4] = p.x_s_max;
    let e = v.assembly().evaluate(&u, &x);
    let q = e.q_A / LPM;
    assert!(
        (17.1..=20.9).contains(&q),
        "rated flow {q} l/min, catalogue 19 +-10 %"
    );
    assert!(
        (e.q_A + e.q_B).abs() < 1e-12,
        "A joined to B: what leaves A returns by B"
    );
}

#[test]
fn catalogue_null_leakage_and_pilot_pressures() {
    let p = Parameters::default();
    let leak = blocked_port_leakage(&p, 0.0, 211e5, 1e5).unwrap();
    let total = leak.q_total / LPM;
    let pilot = leak.q_pilot / LPM;
    assert!((0.4..=1.2).contains(&total), "null leakage {total} l/min");
    assert!(
        (0.35..=0.65).contains(&pilot),
        "pilot flow {pilot} l/min, about 0.5"
    );
    let v = Servovalve::new(p).unwrap();
    let (p_l, p_r, p_e) = steady::pilot_at_rest(v.assembly(), 0.0, 211e5, 1e5);
    assert!(p_l == p_r);
    let ratio = p_l / 211e5;
    assert!((0.4..=0.6).contains(&ratio), "p_L / p_S = {ratio}");
    assert!(
        p_e > 1e5 && p_e < p_l,
        "drain between tank and chambers: {p_e}"
    );
}

#[test]
fn leakage_curve_peaks_at_null_and_is_symmetric() {
    let p = Parameters::default();
    let q = |xs: f64| blocked_port_leakage(&p, xs, 211e5, 1e5).unwrap().q_spool;
    let q0 = q(0.0);
    for xs in [2e-6, 5e-6, 2e-5] {
        assert!(q(xs) < q0 && q(-xs) < q0, "leakage falls away from null");
        assert!(
            (q(xs) - q(-xs)).abs() <= 1e-3 * q0,
            "symmetric laps give a symmetric curve"
        );
    }
}

#[test]
fn leakage_falls_monotonically_away_from_null_at_every_supply() {
    // A blocked-port leakage curve peaks at null and falls on both sides; a plateau in the
    // overlap law would make it rise again where an edge starts to overlap.
    let p = Parameters::default();
    for p_s in [21e5, 71e5, 141e5, 211e5, 311e5] {
        let mut last = f64::INFINITY;
        for k in 0..=200 {
            let xs = k as f64 * 0.1e-6;
            let q = blocked_port_leakage(&p, xs, p_s, 1e5).unwrap().q_spool;
            assert!(
                q < last || k == 0,
                "p_S = {p_s}: leakage rises at x_s = {xs} ({q} after {last})"
            );
            last = q;
        }
    }
}

#[test]
fn every_metering_flow_is_monotonic_in_its_opening() {
    let m = metering(&Parameters::default());
    for dp in [1.0 * BAR, 35.0 * BAR, 105.0 * BAR, 210.0 * BAR] {
        let mut last = 0.0;
        for k in 0..=400 {
            let x = -10e-6 + k as f64 * 0.05e-6;
            let q = m.flow(x, dp);
            assert!(q > last, "dp = {dp}: flow {q} at x = {x} not above {last}");
            last = q;
        }
    }
}

#[test]
fn out_of_range_parameters_are_named() {
    let p = Parameters {
        beta: -1.0,
        ..Default::default()
    };
    match check(&p) {
        Err(ParamError::OutOfRange { name, min, .. }) => {
            assert_eq!(name, "beta");
            assert!(min > 0.0);
        }
        other => panic!("expected beta out of range, got {other:?}"),
    }
    let p = Parameters {
        rho: f64::NAN,
        ..Default::default()
    };
    let msg = check(&p).unwrap_err().to_string();
    assert!(msg.contains("rho"), "{msg}");
    let mut p = Parameters::default();
    p.l_t = 2.0 * p.l_f + 1e-3;
    assert!(matches!(check(&p), Err(ParamError::Inconsistent { .. })));
    assert!(Servovalve::new(p).is_err());
}

#[test]
fn non_finite_inputs_are_refused_by_name() {
    let mut v = Servovalve::new(Parameters::default()).unwrap();
    let before = v.inputs();
    let err = v
        .set_inputs(Inputs {
            p_A: f64::NAN,
            ..before
        })
        .unwrap_err();
    assert!(err.to_string().contains("p_A"), "{err}");
    assert_eq!(v.inputs(), before, "nothing changed");
}
