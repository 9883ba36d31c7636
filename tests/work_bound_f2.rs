//! The audit's finding F2 (issue 18) on the solver's side: with every port a TLM port
//! (`port_mode = 2`) and the inlet orifice at its declared maximum (`d_in` = 5 mm), the
//! audit saw one communication step of 1e-4 s take 68-109 s (200,000 internal steps, each
//! differencing its Jacobian through the four-port solve) before it failed. With the TLM
//! inputs below (the audit's own are not recorded here) the solver's work bound stops the
//! step after a few hundred attempts, with an error that names what happened, at the last
//! accepted point. Deterministic (no timing). The valve side of F2, the analytic mode-2
//! Jacobian that would let such a step succeed, is not done yet.

use servovalve::params::Parameters;
use servovalve::solver::SolverError;
use servovalve::valve::{Inputs, ModelError, Servovalve};

#[test]
fn f2_reproducer_fails_fast_with_a_named_work_bound() {
    let p = Parameters {
        port_mode: 2,
        d_in: 5e-3,
        ..Parameters::default()
    };
    let mut v = Servovalve::new(p).unwrap();
    v.set_inputs(Inputs {
        c_S: 210e5,
        Zc_S: 2e10,
        c_T: 1e5,
        Zc_T: 1e10,
        c_A: 100e5,
        Zc_A: 3e10,
        c_B: 100e5,
        Zc_B: 3e10,
        ..Inputs::default()
    })
    .unwrap();
    v.initialize(0.0);
    let err = v.advance_to(1e-4).unwrap_err();
    let ModelError::Solver(e) = err else {
        panic!("{err}")
    };
    assert!(
        matches!(
            e,
            SolverError::Stagnated { .. }
                | SolverError::NoProgress { .. }
                | SolverError::StepCollapsed { .. }
                | SolverError::TooManyDifferencedSteps { .. }
        ),
        "{e}"
    );
    let s = v.stats();
    assert!(s.steps + s.rejected <= 1_000, "{s:?}");
    assert!(e.time().unwrap() < 1e-4);
}
