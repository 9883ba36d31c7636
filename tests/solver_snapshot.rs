//! A snapshot of the solver's work on the standard servovalve run, so that an efficiency
//! regression fails: 0.1 s of a 100 Hz sine at 40 % stroke, 210 bar, load ports at their
//! mean, 1e-4 s communication steps, default tolerance (rtol 1e-6), for the default method
//! and for the method before issue 8 (`Method::Rodas4Classic`, kept for comparison).
//!
//! The counts are deterministic (bit-identical reruns), so the snapshot is exact for this
//! code; the bounds allow a modest drift (+10 %) so that an unrelated harmless change does
//! not fail it, while a regression in the step-size control, the restart policy or the
//! Jacobian does. An improvement below the lower bound also fails, to make whoever made it
//! update the snapshot (and the README's figures).

use servovalve::params::Parameters;
use servovalve::solver::{Method, SolverStats};
use servovalve::valve::{Inputs, Servovalve};

/// Work recorded for this run (steps, rejected, rhs evaluations, Jacobians, LUs).
const SNAPSHOT: [(Method, [u64; 5]); 2] = [
    (Method::Rodas4, [10_063, 1_072, 65_739, 10_063, 11_135]),
    (
        Method::Rodas4Classic,
        [9_303, 2_297, 132_425, 9_303, 11_600],
    ),
];

fn standard_run(method: Method) -> SolverStats {
    let mut v = Servovalve::new(Parameters::default()).unwrap();
    v.set_solver_method(method);
    for k in 0..1000 {
        let t = k as f64 * 1e-4;
        let u = Inputs {
            u_cmd: 4.0 * (2.0 * std::f64::consts::PI * 100.0 * t).sin(),
            i_in: 0.0,
            p_S: 211e5,
            p_T: 1e5,
            p_A: 106e5,
            p_B: 106e5,
            ..Inputs::default()
        };
        v.set_inputs(u).unwrap();
        v.advance_to(t + 1e-4).unwrap();
    }
    v.stats()
}

#[test]
fn standard_run_work_matches_the_snapshot() {
    for (method, want) in SNAPSHOT {
        let s = standard_run(method);
        eprintln!("standard run, {method:?}: {s:?}");
        let got = [s.steps, s.rejected, s.rhs_evals, s.jac_evals, s.lu_decomps];
        let names = [
            "steps",
            "rejected",
            "rhs evaluations",
            "Jacobians",
            "LU factorizations",
        ];
        for k in 0..5 {
            let (g, w) = (got[k] as f64, want[k] as f64);
            let ok = if k == 1 {
                // Rejections are few and jumpy: a bound above only.
                g <= w * 1.10 + 10.0
            } else {
                g <= w * 1.10 && g >= w * 0.75
            };
            assert!(
                ok,
                "{method:?}: {} {} vs snapshot {}",
                names[k], got[k], want[k]
            );
        }
    }
}
