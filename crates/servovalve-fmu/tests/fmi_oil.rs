//! The oil parameters through the FMI 2.0 API: `oil_grade` and `T_oil` are set before
//! initialization like any fixed parameter; `GetReal` of `rho`, `mu` keeps the values as
//! given; a colder ISO VG 32 changes the outputs; an unknown grade is refused at
//! initialization with a message naming it; VG 32 at 40 C steps exactly as the default;
//! the calculated parameters `rho_oil`, `mu_oil` give the oil in force.

mod common;

use common::importer::*;
use servovalve::variables::vr;

const H: f64 = 1e-4;

/// A valve instance with the oil set (`None`: the default), initialized, stepped 2 ms with a
/// +5 V command; returns the outputs q_A, q_T, x_s and the GetReal of rho, mu.
fn run(fmu: &Fmu, oil: Option<(i32, f64)>) -> Vec<f64> {
    let inst = fmu.instantiate("oil");
    assert_eq!(inst.setup(None, 0.0, None), OK);
    if let Some((grade, t)) = oil {
        assert_eq!(inst.set_integer(&[vr::oil_grade], &[grade]), OK);
        assert_eq!(inst.set_real(&[vr::T_oil], &[t]), OK);
    }
    assert_eq!(inst.enter_init(), OK);
    assert_eq!(inst.exit_init(), OK, "{}", inst.all_messages());
    assert_eq!(inst.set_real(&[vr::u_cmd], &[5.0]), OK);
    for k in 0..20 {
        assert_eq!(inst.do_step(k as f64 * H, H), OK, "{}", inst.all_messages());
    }
    let (s, y) = inst.get_real(&[
        vr::q_A,
        vr::q_T,
        vr::x_s,
        vr::rho,
        vr::mu,
        vr::rho_oil,
        vr::mu_oil,
    ]);
    assert_eq!(s, OK);
    y
}

#[test]
fn the_oil_parameters_work_through_the_api() {
    let fmu = Fmu::load();
    let default = run(&fmu, None);
    // VG 32 at 40 C is the default oil, to the bit.
    let vg32_40 = run(&fmu, Some((32, 313.15)));
    assert_eq!(
        default.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
        vg32_40.iter().map(|v| v.to_bits()).collect::<Vec<_>>()
    );
    // At 20 C: GetReal keeps the parameters as given, the flows change.
    let cold = run(&fmu, Some((32, 293.15)));
    assert_eq!((cold[3], cold[4]), (850.0, 0.0272));
    // The oil in force, as calculated parameters: denser and more viscous at 20 C.
    assert_eq!((default[5], default[6]), (850.0, 0.0272));
    assert!(cold[5] > 850.0 && cold[6] > 2.0 * 0.0272, "{cold:?}");
    assert_ne!(cold[1], default[1], "q_T unchanged by a colder oil");
    // T_oil is declared with a range; outside it SetReal refuses and names it.
    let inst = fmu.instantiate("range");
    assert_eq!(inst.setup(None, 0.0, None), OK);
    assert_eq!(inst.set_real(&[vr::T_oil], &[500.0]), ERROR);
    assert!(inst.logged(&["T_oil"]), "{}", inst.all_messages());
}

#[test]
fn an_unknown_grade_is_refused_at_initialization_by_name() {
    let fmu = Fmu::load();
    let inst = fmu.instantiate("grade");
    assert_eq!(inst.setup(None, 0.0, None), OK);
    // 33 lies within the declared 0..46, so SetInteger takes it; the check of the whole
    // set at initialization refuses it.
    let s = inst.set_integer(&[vr::oil_grade], &[33]);
    let refused = if s == OK {
        inst.enter_init() != OK || inst.exit_init() != OK
    } else {
        true
    };
    assert!(refused, "oil_grade = 33 accepted");
    assert!(inst.logged(&["oil_grade", "33"]), "{}", inst.all_messages());
}

#[test]
fn a_grade_too_viscous_at_its_temperature_is_refused_at_initialization_naming_the_limit() {
    // VG 46 at -15 C: T_oil lies in its declared range (from -20 C), so SetReal takes it;
    // the law's viscosity there (about 2 Pa s) is above mu's declared 1 Pa s, so the whole
    // set's check at initialization refuses it and names the coldest accepted temperature.
    let fmu = Fmu::load();
    let inst = fmu.instantiate("cold");
    assert_eq!(inst.setup(None, 0.0, None), OK);
    assert_eq!(inst.set_integer(&[vr::oil_grade], &[46]), OK);
    assert_eq!(inst.set_real(&[vr::T_oil], &[258.15]), OK);
    let refused = inst.enter_init() != OK || inst.exit_init() != OK;
    assert!(refused, "VG 46 at -15 C accepted");
    assert!(
        inst.logged(&["T_oil", "coldest"]),
        "{}",
        inst.all_messages()
    );
}
