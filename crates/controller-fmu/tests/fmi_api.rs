//! The controller FMU through its C API (the project's importer,
//! `crates/fmi-import`): the
//! command follows the built-in reference and the measured position with the declared
//! feed-through, saturates at u_max, the integral runs exactly, and an FMU state continues
//! bit for bit from bytes in another instance.

use fmi_import::*;
use position_controller::variables::{self, vr};

const H: f64 = 1e-4;

fn fmu() -> Fmu {
    Fmu::load_named("controller_fmu", variables::GUID)
}

#[test]
fn the_command_is_k_p_times_the_error_to_the_reference_and_saturates() {
    let fmu = fmu();
    let inst = fmu.instantiate("p");
    inst.initialize();
    // The default 20 mm smooth step from 10 ms over 20 ms; x_p held at the start value.
    for k in 0..200 {
        assert_eq!(inst.do_step(k as f64 * H, H), OK, "{}", inst.all_messages());
    }
    // At 20 ms the reference is half-way (110 mm): 10 mm at 1 V/mm = 10 V, at the limit.
    let (st, y) = inst.get_real(&[vr::x_set, vr::e, vr::u_cmd]);
    assert_eq!(st, OK);
    assert!(
        (y[0] - 0.11).abs() < 1e-12 && (y[1] - 0.01).abs() < 1e-12,
        "{y:?}"
    );
    assert!((y[2] - 10.0).abs() < 1e-9, "{y:?}");
    // Feed-through: a new measured position changes the command at once.
    assert_eq!(inst.set_real(&[vr::x_p], &[0.108]), OK);
    assert!(
        (inst.real(vr::u_cmd) - 2.0).abs() < 1e-9,
        "{}",
        inst.real(vr::u_cmd)
    );
    let (_, sat) = inst.get_boolean(&[vr::saturated]);
    assert_eq!(sat, vec![0]);
}

#[test]
fn the_integral_is_exact_with_the_position_held() {
    let fmu = fmu();
    let inst = fmu.instantiate("i");
    assert_eq!(inst.setup(None, 0.0, None), OK);
    assert_eq!(inst.enter_init(), OK);
    assert_eq!(inst.set_integer(&[vr::ref_mode], &[0]), OK);
    assert_eq!(
        inst.set_real(&[vr::K_i, vr::x_ref, vr::x_p], &[100.0, 0.102, 0.1]),
        OK
    );
    assert_eq!(inst.exit_init(), OK);
    for k in 0..50 {
        assert_eq!(inst.do_step(k as f64 * 2e-3, 2e-3), OK);
    }
    // 2 mm for 0.1 s: z = 2e-4 m s; u = 1000 * 0.002 + 100 * 2e-4 = 2.02 V.
    assert!(
        (inst.real(vr::z) - 2e-4).abs() < 1e-15,
        "{}",
        inst.real(vr::z)
    );
    assert!((inst.real(vr::u_cmd) - 2.02).abs() < 1e-12);
}

#[test]
fn a_serialized_state_continues_bit_for_bit_in_another_instance() {
    let fmu = fmu();
    let a = fmu.instantiate("a");
    assert_eq!(a.set_real(&[vr::K_i], &[500.0]), OK);
    a.initialize();
    for k in 0..150 {
        assert_eq!(a.do_step(k as f64 * H, H), OK);
    }
    let (_, state) = a.get_state();
    let (_, bytes) = a.serialize(&state);
    let b = fmu.instantiate("b");
    b.initialize();
    let (st, restored) = b.deserialize(&bytes);
    assert_eq!(st, OK);
    assert_eq!(b.set_state(&restored), OK, "{}", b.all_messages());
    for k in 150..300 {
        let x = 0.1 + 1e-4 * k as f64 / 300.0;
        assert_eq!(a.set_real(&[vr::x_p], &[x]), OK);
        assert_eq!(b.set_real(&[vr::x_p], &[x]), OK);
        assert_eq!(a.do_step(k as f64 * H, H), OK);
        assert_eq!(b.do_step(k as f64 * H, H), OK);
        assert_eq!(
            a.real(vr::u_cmd).to_bits(),
            b.real(vr::u_cmd).to_bits(),
            "step {k}"
        );
    }
}
