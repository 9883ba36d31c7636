//! The controller FMU against two findings of the second audit (issue 18) that its other
//! tests do not cover: a step ending with an error integral beyond its limit (not finite,
//! or with an integral action `K_i z` that is not) is discarded with a message naming `z`,
//! never fmi2OK; and the importer's instance name is echoed into the log with its control
//! characters escaped (as `fmuResourceLocation` is, F8).

use fmi_import::*;
use position_controller::variables::{self, vr};

fn fmu() -> Fmu {
    Fmu::load_named("controller_fmu", variables::GUID)
}

/// An instance integrating `e = x_ref - x_p = 20 m` from the start of every step (`K_p = 0`,
/// so the command is never saturated when a step starts) with integral gain `k_i`.
fn integrating<'a>(fmu: &'a Fmu, name: &str, k_i: f64) -> Instance<'a> {
    let inst = fmu.instantiate(name);
    assert_eq!(inst.setup(None, 0.0, None), OK);
    assert_eq!(inst.enter_init(), OK);
    assert_eq!(inst.set_integer(&[vr::ref_mode], &[0]), OK);
    assert_eq!(
        inst.set_real(
            &[vr::K_p, vr::K_i, vr::x_ref, vr::x_p],
            &[0.0, k_i, 10.0, -10.0]
        ),
        OK
    );
    assert_eq!(inst.exit_init(), OK);
    inst
}

#[test]
fn a_step_driving_the_integral_beyond_its_limit_is_discarded_naming_z() {
    let fmu = fmu();
    // (K_i, step, what the message says): the integral action K_i z = 1e9 * 2e299 V
    // overflows (z itself finite, the command saturated at u_max: before the check this
    // was fmi2OK); 20 m for 1e308 s overflows z itself.
    for (k_i, h, says) in [
        (1e9, 1e298, "K_i z = inf"),
        (1.0, 1e308, "error integral z = inf"),
    ] {
        let inst = integrating(&fmu, "z", k_i);
        let (st, mut start) = inst.get_state();
        assert_eq!(st, OK);
        assert_eq!(inst.do_step(0.0, h), DISCARD, "{}", inst.all_messages());
        assert!(
            inst.logs()
                .iter()
                .any(|e| e.status == DISCARD && e.message.contains(says)),
            "K_i = {k_i}, h = {h:e}: {}",
            inst.all_messages()
        );
        // The instance is back at the start of the step, its integral untouched.
        assert_eq!(inst.real_status(LAST_SUCCESSFUL_TIME), (OK, 0.0));
        assert_eq!(inst.get_real(&[vr::z]), (OK, vec![0.0]));
        // After the discard the importer goes on from a saved state (FMI 2.0: DoStep is
        // not allowed in StepFailed): a step of a sensible length, 20 m for 1 ms.
        assert_eq!(inst.set_state(&start), OK, "{}", inst.all_messages());
        assert_eq!(inst.free_state(&mut start), OK);
        assert_eq!(inst.do_step(0.0, 1e-3), OK, "{}", inst.all_messages());
        let z = inst.real(vr::z);
        assert!((z - 0.02).abs() < 1e-15, "{z}");
    }
}

#[test]
fn control_characters_of_the_instance_name_are_escaped_in_the_log() {
    let fmu = fmu();
    let name = "ctl\nfmi2Instantiate: forged\u{1b}[2J";
    let inst = fmu
        .try_instantiate(name, CO_SIMULATION, variables::GUID, None, true)
        .unwrap_or_else(|l| panic!("refused: {l:?}"));
    let logs = inst.logs();
    assert!(
        logs.iter().any(|e| e
            .message
            .contains("instance \"ctl\\nfmi2Instantiate: forged\\u{1b}[2J\" created")),
        "{:?}",
        inst.all_messages()
    );
    assert!(
        logs.iter()
            .all(|e| !e.message.contains('\n') && !e.message.contains('\u{1b}')),
        "{:?}",
        inst.all_messages()
    );
}
