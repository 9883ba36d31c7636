//! A snapshot of the solver's work on the standard servovalve run, so that an efficiency
//! regression fails: 0.1 s of a 100 Hz sine at 40 % stroke, 210 bar, load ports at their
//! mean, 1e-4 s communication steps, at rtol 1e-6 (the default before the fidelity budget)
//! for the default method and for the method before issue 8 (`Method::Rodas4Classic`, kept
//! for comparison), and at the default tolerance (rtol 1e-3, chosen by the fidelity budget,
//! `tools/bench/fidelity_budget.sh`) for the default method, where the budget's target of at
//! most 1.5 internal steps per communication step is checked as well.
//!
//! The counts are deterministic (bit-identical reruns), so the snapshot is exact for this
//! code; the bounds allow a modest drift (+10 %) so that an unrelated harmless change does
//! not fail it, while a regression in the step-size control, the restart policy or the
//! Jacobian does. An improvement below the lower bound also fails, to make whoever made it
//! update the snapshot (and the README's figures).

use servovalve::params::Parameters;
use servovalve::solver::{Method, SolverStats};
use servovalve::valve::{Inputs, Servovalve};

/// Work recorded for this run at a tolerance (None: the parameter set's default): steps,
/// rejected, rhs evaluations, Jacobians, LUs.
const SNAPSHOT: [(Method, Option<f64>, [u64; 5]); 3] = [
    (
        Method::Rodas4,
        Some(1e-6),
        [10_063, 1_072, 65_739, 10_063, 11_135],
    ),
    // Rodas4Classic's difference Jacobian turns the few-ulp change of the drain pressure's
    // start (issue 20, item 2) into 3 steps and 3 rejections more (was 9 303, 2 297,
    // 132 425, 9 303, 11 600); Rodas4's counts did not move.
    (
        Method::Rodas4Classic,
        Some(1e-6),
        [9_306, 2_300, 132_479, 9_306, 11_606],
    ),
    (Method::Rodas4, None, [1_119, 20, 6_815, 1_119, 1_139]),
];

fn standard_run(method: Method, rtol: Option<f64>) -> SolverStats {
    let mut p = Parameters::default();
    if let Some(rtol) = rtol {
        p.rtol = rtol;
    }
    let mut v = Servovalve::new(p).unwrap();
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
    for (method, rtol, want) in SNAPSHOT {
        let s = standard_run(method, rtol);
        eprintln!("standard run, {method:?} at rtol {rtol:?}: {s:?}");
        if rtol.is_none() {
            // The fidelity budget's target at the default tolerance (issue 20).
            assert!(
                s.steps as f64 <= 1.5 * 1000.0,
                "{} internal steps for 1000 communication steps at the default tolerance",
                s.steps
            );
        }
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
                "{method:?} at rtol {rtol:?}: {} {} vs snapshot {}",
                names[k], got[k], want[k]
            );
        }
    }
}
