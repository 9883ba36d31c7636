//! The supply FMU through its C API, loaded as an importer loads it (the project's
//! importer, `crates/fmi-import`): its own GUID, the steady start for the start draw, clamping
//! with a warning, a step that ends above p_max discarded with a message, and FMU states
//! that continue bit for bit from bytes in another instance.

use fmi_import::*;
use hydraulic_supply::variables::{self, vr};

const H: f64 = 1e-4;

fn fmu() -> Fmu {
    Fmu::load_named("supply_fmu", variables::GUID)
}

#[test]
fn the_supply_starts_steady_for_its_start_draw_and_only_its_own_guid_is_accepted() {
    let fmu = fmu();
    assert!(fmu
        .try_instantiate("x", CO_SIMULATION, servovalve::variables::GUID, None, false)
        .is_err());
    let inst = fmu.instantiate("steady");
    assert_eq!(inst.set_real(&[vr::q_S], &[10.0 / 60000.0]), OK);
    inst.initialize();
    let p0 = inst.real(vr::p_S);
    for k in 0..100 {
        assert_eq!(inst.do_step(k as f64 * H, H), OK, "{}", inst.all_messages());
    }
    assert!(
        (inst.real(vr::p_S) - p0).abs() < 10.0,
        "{p0} -> {}",
        inst.real(vr::p_S)
    );
    assert!((inst.real(vr::q_l) - 10.0 / 60000.0).abs() < 1e-12);
}

#[test]
fn an_input_outside_its_range_is_clamped_with_a_warning_and_nan_refused() {
    let fmu = fmu();
    let inst = fmu.instantiate("clamp");
    inst.initialize();
    assert_eq!(inst.set_real(&[vr::q_S], &[3.0]), WARNING);
    assert!(
        inst.logged(&["q_S", "declared range", "clamped"]),
        "{}",
        inst.all_messages()
    );
    assert_eq!(inst.real(vr::q_S), 1.0);
    assert_eq!(inst.set_real(&[vr::q_S], &[f64::NAN]), ERROR);
}

#[test]
fn a_step_that_ends_above_p_max_is_discarded_with_a_message_and_the_instance_stays() {
    let fmu = fmu();
    let inst = fmu.instantiate("discard");
    assert_eq!(inst.setup(None, 0.0, None), OK);
    assert_eq!(inst.enter_init(), OK);
    // A relief valve that cannot open (cracking at 1000 bar, the smallest gradient) and a
    // pump at 0.5 m3/s into 100 cm3: p_P passes p_max within the step.
    assert_eq!(
        inst.set_real(&[vr::p_cr, vr::K_rv, vr::Q_p], &[1e8 * 9.99, 1e-14, 0.5]),
        OK
    );
    assert_eq!(inst.set_integer(&[vr::init_mode], &[0]), OK);
    assert_eq!(inst.exit_init(), OK, "{}", inst.all_messages());
    let before = inst.real(vr::p_P);
    assert_eq!(inst.do_step(0.0, H), DISCARD, "{}", inst.all_messages());
    assert!(
        inst.logged(&["discarded", "p_P", "p_max"]),
        "{}",
        inst.all_messages()
    );
    assert_eq!(inst.real_status(LAST_SUCCESSFUL_TIME), (OK, 0.0));
    assert_eq!(inst.real(vr::p_P), before);
}

#[test]
fn a_serialized_state_continues_bit_for_bit_in_another_instance() {
    let fmu = fmu();
    let a = fmu.instantiate("a");
    a.initialize();
    assert_eq!(a.set_real(&[vr::q_S], &[25.0 / 60000.0]), OK);
    for k in 0..20 {
        assert_eq!(a.do_step(k as f64 * H, H), OK);
    }
    let (st, state) = a.get_state();
    assert_eq!(st, OK);
    let (st, bytes) = a.serialize(&state);
    assert_eq!(st, OK);
    let b = fmu.instantiate("b");
    b.initialize();
    let (st, restored) = b.deserialize(&bytes);
    assert_eq!(st, OK);
    assert_eq!(b.set_state(&restored), OK, "{}", b.all_messages());
    for k in 20..60 {
        assert_eq!(a.do_step(k as f64 * H, H), OK);
        assert_eq!(b.do_step(k as f64 * H, H), OK);
        assert_eq!(
            a.real(vr::p_S).to_bits(),
            b.real(vr::p_S).to_bits(),
            "step {k}"
        );
    }
}
