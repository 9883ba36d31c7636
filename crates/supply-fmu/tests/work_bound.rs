//! The up-front work bound of a step is the limit the solver stops a run at (issue 18,
//! one rule for the work bound): the supply forms its Jacobian by differences at every
//! internal step, so a run stops at `ode::MAX_DIFFERENCED_STEPS_PER_CALL` (20,000) steps,
//! and a step that needs more than that at its step bound `h_max` is refused before it
//! starts, the message naming that limit (it was checked against the 200,000 of
//! `ode::MAX_STEPS_PER_CALL`, so such a step ran 20,000 internal steps before it failed).

use fmi_import::*;
use hydraulic_supply::variables::{self, vr};

const H: f64 = 1e-4;

fn fmu() -> Fmu {
    Fmu::load_named("supply_fmu", variables::GUID)
}

#[test]
fn a_step_needing_more_steps_than_the_differenced_limit_is_refused_before_it_starts() {
    assert_eq!(hydraulic_supply::MAX_DIFFERENCED_STEPS_PER_CALL, 20_000);
    let fmu = fmu();
    let inst = fmu.instantiate("work");
    inst.initialize();
    assert_eq!(inst.do_step(0.0, H), OK);
    // 1 ms at h_max = 10 ns: 100,000 internal steps, below the step limit, above the
    // differenced-Jacobian one.
    assert_eq!(inst.set_real(&[vr::h_max], &[1e-8]), OK);
    assert_eq!(inst.do_step(H, 1e-3), DISCARD);
    assert!(
        inst.logged(&[
            "discarded before it started",
            "at least 1e5 internal steps",
            "more than the limit of 20000 internal steps per call with the Jacobian by differences",
        ]),
        "{}",
        inst.all_messages()
    );
    assert_eq!(inst.real_status(LAST_SUCCESSFUL_TIME), (OK, H));

    // Within the limit the step runs: 1 ms at h_max = 0.1 us, 10,000 internal steps.
    let inst = fmu.instantiate("within");
    inst.initialize();
    assert_eq!(inst.set_real(&[vr::h_max], &[1e-7]), OK);
    assert_eq!(inst.do_step(0.0, 1e-3), OK, "{}", inst.all_messages());
    assert_eq!(inst.real_status(LAST_SUCCESSFUL_TIME), (OK, 1e-3));
}
