//! Reproducers of the second fuzz audit's findings (issue 18) through the C API (F1, a
//! state saved after fmi2SetupExperiment and before initialization, is in the conformance
//! suite, `tests/conformance.rs`): F3 (an input extrapolated
//! with its derivative is clamped into its declared range with fmi2Warning, as fmi2SetReal
//! clamps a value; a non-physical state never comes with fmi2OK).

mod common;

use common::importer::*;
use servovalve::variables::{vr, VARIABLES};

const H: f64 = 1e-4;

fn set_rate(inst: &Instance, r: u32, rate: f64) -> Status {
    inst.set_real_input_derivatives(&[r], &[1], &[rate])
}

fn declared(name: &str) -> (f64, f64) {
    let d = VARIABLES.iter().find(|d| d.name == name).unwrap();
    (d.min.unwrap(), d.max.unwrap())
}

#[test]
fn f3_an_extrapolated_input_leaving_its_range_is_clamped_with_one_warning() {
    let fmu = Fmu::load();
    let inst = fmu.instantiate("f3");
    inst.initialize();
    let (p_t_min, _) = declared("p_T");
    assert_eq!(p_t_min, 0.0);
    // p_T = 1 bar falling at 1e10 Pa/s reaches its declared minimum 0 at t = 1e-5 s.
    assert_eq!(
        set_rate(&inst, vr::p_T, -1e10),
        OK,
        "{}",
        inst.all_messages()
    );
    assert_eq!(inst.do_step(0.0, H), WARNING, "{}", inst.all_messages());
    assert!(
        inst.logged(&["p_T", "declared range", "clamped to 0e0"]),
        "{}",
        inst.all_messages()
    );
    // The model sees the clamped value (the tank port's pressure output is the input).
    assert_eq!(inst.real(vr::p_T_tlm), p_t_min);
    // Once clamped, the next step says nothing more.
    assert_eq!(inst.do_step(H, H), OK, "{}", inst.all_messages());
    assert_eq!(inst.real(vr::p_T_tlm), p_t_min);
}

#[test]
fn f3_a_huge_wave_variable_rate_in_mode_2_never_returns_ok() {
    let fmu = Fmu::load();
    let inst = fmu.instantiate("f3 mode 2");
    assert_eq!(inst.set_integer(&[vr::port_mode], &[2]), OK);
    inst.initialize();
    let (_, c_max) = declared("c_S");
    assert_eq!(
        set_rate(&inst, vr::c_S, 1e300),
        OK,
        "{}",
        inst.all_messages()
    );
    let st = inst.do_step(0.0, H);
    // Before issue 18: fmi2OK with p_S = 1e297 Pa. Now the input stops at its declared
    // maximum (a warning) or the step ends non-physical (a discard).
    assert!(
        st == WARNING || st == DISCARD,
        "{st}: {}",
        inst.all_messages()
    );
    if st == WARNING {
        let p = inst.real(vr::p_S_tlm);
        assert!(p.is_finite() && p <= c_max * 10.0, "{p:e}");
    } else {
        assert!(inst.logged(&["discarded"]), "{}", inst.all_messages());
    }
}
