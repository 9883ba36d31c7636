//! The fast sine test of the analysis (linear hold, periodic start, settling to
//! convergence, rtol 1e-4) gives the converged reference's answer to 1e-3 dB and 0.01 deg
//! (issue 10, item 5). The oracle is the same model run the slow way: fixed settling of
//! 0.2 s, the parameter set's tolerance, and for the hold the midpoint hold at a ten times
//! finer step. A reduced grid here; the full grid (every effect, 3 x 8 points) in
//! `tools/bench/sine_accuracy.sh`.

use servovalve::params::Parameters;
use servovalve_bench::frf::{Hold, SineTestConfig};
use servovalve_study::accuracy::{compare, converged_reference, loop_is_stable};

const P_S: f64 = 211e5;
const P_T: f64 = 1e5;

fn within(what: &str, d: &servovalve_study::accuracy::Deviation) {
    assert!(
        d.gain_dB <= 1e-3 && d.phase_deg <= 1e-2,
        "{what}: {:.2e} dB, {:.2e} deg (worst at {} %, {} Hz)",
        d.gain_dB,
        d.phase_deg,
        d.worst.0,
        d.worst.1
    );
}

#[test]
fn the_fast_sine_test_gives_the_converged_references_answer() {
    let fast = SineTestConfig::fast(P_S, P_T);
    let reference = converged_reference(P_S, P_T);
    // The base model, the full flapper model (a second mechanical mode), hysteresis (a
    // memory, rate-independent) and a slow eddy lag (5 ms, the slowest decay of the
    // candidates' ranges); a small amplitude and the saturated full stroke; low, mid and
    // high frequency.
    let with = |f: fn(&mut Parameters)| {
        let mut p = Parameters::default();
        f(&mut p);
        p
    };
    let sets = [
        ("base", Parameters::default()),
        ("m_f", with(|p| p.m_f = 0.01)),
        ("w_h", with(|p| p.w_h = 4e-4)),
        ("tau_m", with(|p| p.tau_m = 5e-3)),
    ];
    for (name, p) in &sets {
        assert!(loop_is_stable(p), "{name}");
        let d = compare(p, &[5.0, 100.0], &[3.0, 100.0, 600.0], &fast, &reference).unwrap();
        within(name, &d);
    }
}

#[test]
fn the_linear_hold_is_the_limit_of_a_finer_step_and_the_midpoint_hold_is_not() {
    let reference = converged_reference(P_S, P_T);
    let fine = SineTestConfig {
        hold: Hold::Midpoint,
        step_division: 10,
        ..reference
    };
    let p = Parameters::default();
    let freqs = [3.0, 1000.0];
    let d = compare(&p, &[40.0], &freqs, &reference, &fine).unwrap();
    within("linear hold", &d);
    // The oracle tells holds apart: the midpoint hold at the normal step (the data sets'
    // generator) is off by more than the tolerance (0.08 deg at 3 Hz, 1.4e-3 dB at 1 kHz).
    let mid = SineTestConfig {
        hold: Hold::Midpoint,
        ..reference
    };
    let d = compare(&p, &[40.0], &freqs, &mid, &fine).unwrap();
    assert!(
        d.gain_dB > 1e-3 || d.phase_deg > 1e-2,
        "{} dB {} deg",
        d.gain_dB,
        d.phase_deg
    );
}

#[test]
fn a_test_whose_linearised_loop_is_unstable_is_told_apart() {
    // A 2 ms electronics delay destabilises the position loop: no periodic response to
    // compare (the full check skips such sets and says so).
    let p = Parameters {
        tau_d: 2e-3,
        ..Default::default()
    };
    assert!(!loop_is_stable(&p));
    assert!(loop_is_stable(&Parameters::default()));
}
