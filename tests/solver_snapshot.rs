//! A snapshot of the solver's work on the standard servovalve run, so that an efficiency
//! regression fails: 0.1 s of a 100 Hz sine at 40 % stroke, 210 bar, load ports at their
//! mean, 1e-4 s communication steps, default tolerance (rtol 1e-6).
//!
//! The counts are deterministic (bit-identical reruns), so the snapshot is exact for this
//! code; the bounds allow a modest drift (+10 %) so that an unrelated harmless change does
//! not fail it, while a regression in the step-size control or the restart policy does.
//! An improvement below the lower bound also fails, to make whoever made it update the
//! snapshot (and the README's figures).

use servovalve::params::Parameters;
use servovalve::valve::{Inputs, Servovalve};

/// Work recorded for this run (steps, rejected, rhs evaluations).
const SNAPSHOT: (u64, u64, u64) = (9_441, 2_295, 134_209);

#[test]
fn standard_run_work_matches_the_snapshot() {
    let mut v = Servovalve::new(Parameters::default()).unwrap();
    for k in 0..1000 {
        let t = k as f64 * 1e-4;
        let u = Inputs {
            u_cmd: 4.0 * (2.0 * std::f64::consts::PI * 100.0 * t).sin(),
            i_in: 0.0,
            p_S: 211e5,
            p_T: 1e5,
            p_A: 106e5,
            p_B: 106e5,
        };
        v.set_inputs(u).unwrap();
        v.advance_to(t + 1e-4).unwrap();
    }
    let s = v.stats();
    eprintln!("standard run: {s:?}");
    let within = |got: u64, want: u64| {
        (got as f64) <= want as f64 * 1.10 && (got as f64) >= want as f64 * 0.75
    };
    assert!(
        within(s.steps, SNAPSHOT.0),
        "steps {} vs snapshot {}",
        s.steps,
        SNAPSHOT.0
    );
    assert!(
        within(s.rhs_evals, SNAPSHOT.2),
        "rhs evaluations {} vs snapshot {}",
        s.rhs_evals,
        SNAPSHOT.2
    );
    assert!(
        s.rejected as f64 <= SNAPSHOT.1 as f64 * 1.10 + 10.0,
        "rejected {} vs snapshot {}",
        s.rejected,
        SNAPSHOT.1
    );
}
