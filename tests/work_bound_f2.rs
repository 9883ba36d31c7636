//! The audit's finding F2 (issue 18) on the solver's side: with every port a TLM port
//! (`port_mode = 2`) and the inlet orifice at its declared maximum (`d_in` = 5 mm), the
//! audit saw one communication step of 1e-4 s take 68-109 s (200,000 internal steps, each
//! differencing its Jacobian through the four-port solve) before it failed. With the TLM
//! inputs below (the audit's own are not recorded here) the solver's work bound first
//! stopped the step after a few hundred attempts with an error naming what happened; since
//! the four-port solve converges at the metering edges and mode 2's Jacobian is analytic
//! (`tests/tlm_ports.rs`), the same step succeeds, and its work stays far inside the bound.
//! The work bound itself is tested on problems built to trigger it
//! (`crates/ode/tests/work_bound.rs`). Deterministic (no timing).

use servovalve::params::Parameters;
use servovalve::valve::{Inputs, Servovalve};

#[test]
fn f2_reproducer_with_these_tlm_inputs_succeeds_far_inside_the_work_bound() {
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
    let r = v.advance_to(1e-4);
    let s = v.stats();
    assert!(r.is_ok(), "{r:?} after {s:?}");
    // The solver's window of attempts is 256 (ode::WorkBound); a physical step count is a
    // few tens (the pilot chambers settle onto the supply line in about 2 us).
    assert!(s.steps + s.rejected <= 256, "{s:?}");
}
