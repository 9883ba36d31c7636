//! The linear state-space model (`servovalve_bench::linear`) against oracles it does not
//! compute itself:
//!
//! - the small-amplitude sine test (a nonlinear time simulation, `frf::sine_test` at
//!   0.25 % stroke, 1 um, inside the 2 um laps): the spool-position Bode plot of
//!   `C (sI - A)^-1 B + D` within 0.01 dB and 0.1 deg from 10 Hz to 800 Hz (measured:
//!   0.002 dB, 0.02 deg; at 1 % stroke, beyond the laps, the nonlinear valve is 0.06 dB
//!   lower: the linear model is a small-signal model);
//! - exact steady-state physics: the PI position loop tracks the command without error, so
//!   the static gain from `u_cmd` to `x_s` is `x_s_max / 10 V`; at steady state the oil is
//!   conserved, `q_S = q_A + q_B + q_T`, so the static gains of `q_S - q_A - q_B - q_T` to
//!   every input vanish; a higher pressure at port A lowers the flow out of A;
//! - the refusal of a TLM port mode, named.

use servovalve::params::Parameters;
use servovalve::valve::Inputs;
use servovalve_bench::frf::{sine_test, SineTestConfig};
use servovalve_bench::linear::{self, LinearError, StateSpace};

const U_FULL_SCALE: f64 = 10.0;

fn static_gain(ss: &StateSpace, input: &str, output: &str) -> f64 {
    // At zero frequency: -C A^-1 B + D (real up to the complex solve's round-off).
    ss.frequency_response(0.0, input, output).unwrap().re
}

#[test]
fn the_spool_position_bode_plot_matches_the_small_amplitude_sine_test() {
    let p = Parameters::default();
    let cfg = SineTestConfig::new(21.1e6, 1e5);
    let u = Inputs {
        u_cmd: 0.0,
        p_S: cfg.p_S,
        p_T: cfg.p_T,
        p_A: cfg.p_A,
        p_B: cfg.p_B,
        ..Inputs::default()
    };
    let ss = linear::linearize(&p, &u).unwrap();
    for f in [10.0, 50.0, 100.0, 200.0, 400.0, 800.0] {
        let g = ss.frequency_response(f, "u_cmd", "x_s").unwrap() * (U_FULL_SCALE / p.x_s_max);
        let (gain, phase) = (20.0 * g.norm().log10(), g.arg().to_degrees());
        let (pt, _) = sine_test(&p, 0.25, f, &cfg, false).unwrap();
        let dphase = (phase - pt.phase_deg + 540.0).rem_euclid(360.0) - 180.0;
        eprintln!(
            "{f:6.0} Hz: linear {gain:+.3} dB {phase:+.2} deg, sine test {:+.3} dB {:+.2} deg",
            pt.gain_dB, pt.phase_deg
        );
        assert!(
            (gain - pt.gain_dB).abs() < 0.01,
            "{f} Hz: gain {gain} against {}",
            pt.gain_dB
        );
        assert!(
            dphase.abs() < 0.1,
            "{f} Hz: phase {phase} against {}",
            pt.phase_deg
        );
    }
}

#[test]
fn static_gains_obey_tracking_and_continuity() {
    let p = Parameters::default();
    // Off null, with a load: 50 % command, A above B.
    let u = Inputs {
        u_cmd: 5.0,
        p_S: 21.1e6,
        p_T: 1e5,
        p_A: 14e6,
        p_B: 6e6,
        ..Inputs::default()
    };
    let ss = linear::linearize(&p, &u).unwrap();
    assert!(ss.residual < 1e-6, "{}", ss.residual);
    let x_s = ss.y0[ss.lin.outputs.iter().position(|o| o.0 == "x_s").unwrap()];
    assert!(
        (x_s / p.x_s_max - 0.5).abs() < 1e-6,
        "the operating point tracks: {x_s}"
    );
    let k = static_gain(&ss, "u_cmd", "x_s");
    let exact = p.x_s_max / U_FULL_SCALE;
    assert!(
        (k / exact - 1.0).abs() < 1e-6,
        "x_s/u_cmd = {k}, exact {exact}"
    );
    for (input, _) in ss.lin.inputs.clone() {
        let g = |o: &str| static_gain(&ss, input, o);
        let (s, a, b, t) = (g("q_S"), g("q_A"), g("q_B"), g("q_T"));
        let scale = s.abs().max(a.abs()).max(b.abs()).max(t.abs());
        assert!(scale > 0.0, "{input}: no flow responds");
        assert!(
            (s - a - b - t).abs() <= 1e-6 * scale,
            "{input}: q_S - q_A - q_B - q_T = {:e} of {scale:e}",
            s - a - b - t
        );
    }
    assert!(
        static_gain(&ss, "p_A", "q_A") < 0.0,
        "more pressure at A, less flow out of A"
    );
    // The poles: a stable valve, every eigenvalue in the left half plane.
    let poles = ss.poles();
    assert_eq!(poles.len(), ss.x0.len());
    assert!(poles.iter().all(|p| p.re < 0.0), "{poles:?}");
    // The files name every row and column.
    let csv = ss.to_csv();
    assert!(
        csv.contains("A,x_s,v_s,") && csv.contains("D,q_A,p_A,") && csv.contains("x0,z_I,value,")
    );
    let js = ss.to_json();
    assert_eq!(js["A"].as_array().unwrap().len(), ss.x0.len());
    assert_eq!(js["states"][4]["name"], "x_s");
    assert_eq!(js["states"][4]["unit"], "m");
}

#[test]
fn tlm_port_modes_are_refused_by_name() {
    let p = Parameters {
        port_mode: 1,
        ..Parameters::default()
    };
    match linear::linearize(&p, &Inputs::default()) {
        Err(LinearError::Unsupported(m)) => assert!(m.contains("port_mode = 1"), "{m}"),
        other => panic!("expected a refusal, got {other:?}"),
    }
}
