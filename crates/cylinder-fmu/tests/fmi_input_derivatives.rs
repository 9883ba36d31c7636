//! First-order input interpolation of the cylinder FMU through its C API
//! (`canInterpolateInputs = true`, `fmi2SetRealInputDerivatives` with order 1): a flow
//! ramp into a blocked chamber against its exact pressure rise
//! `(beta / V_A) (q0 t + a t^2 / 2)` (constant bulk modulus; the piston held by the
//! heaviest mass the range allows, chambers balanced at the start), with the derivative
//! set at every communication point or once during initialization; held inputs unchanged
//! bit for bit; the refusals; FMU states mid-ramp; a TLM impedance extrapolated to zero.

use cylinder::variables::{self, vr};
use fmi_import::*;

const H: f64 = 1e-4;
const Q0: f64 = 5e-6; // m^3/s
const RAMP: f64 = 1e-2; // m^3/s^2
const BETA: f64 = 1.2e9; // Pa, set in `blocked`

fn fmu() -> Fmu {
    Fmu::load_named("cylinder_fmu", variables::GUID)
}

fn set_rate(inst: &Instance, r: u32, order: i32, rate: f64) -> Status {
    inst.set_real_input_derivatives(&[r], &[order], &[rate])
}

/// An instance in initialization mode with chamber A blocked: no leakage, no friction,
/// m = 1e9 kg, chamber B balancing 50 bar in A, q_A = Q0.
fn blocked<'a>(fmu: &'a Fmu, name: &str) -> Instance<'a> {
    let inst = fmu.instantiate(name);
    assert_eq!(inst.setup(None, 0.0, None), OK);
    assert_eq!(inst.enter_init(), OK);
    assert_eq!(inst.set_integer(&[vr::init_mode], &[1]), OK);
    let (names, values) = (
        [
            vr::p_A0,
            vr::m,
            vr::B_v,
            vr::F_c,
            vr::C_int,
            vr::C_ext,
            vr::beta,
            vr::rtol,
            vr::q_A,
        ],
        [50e5, 1e9, 0.0, 0.0, 0.0, 0.0, BETA, 1e-9, Q0],
    );
    assert_eq!(
        inst.set_real(&names, &values),
        OK,
        "{}",
        inst.all_messages()
    );
    inst
}

/// p_A - p_A0 after each of ten steps, and V_A at the start.
fn ramp(inst: &Instance, per_step: bool) -> (Vec<f64>, f64) {
    let (p0, v) = (inst.real(vr::p_A), inst.real(vr::V_A));
    let mut rise = vec![];
    for k in 0..10 {
        let t = k as f64 * H;
        if per_step {
            assert_eq!(inst.set_real(&[vr::q_A], &[Q0 + RAMP * t]), OK);
            assert_eq!(
                set_rate(inst, vr::q_A, 1, RAMP),
                OK,
                "{}",
                inst.all_messages()
            );
        }
        assert_eq!(inst.do_step(t, H), OK, "{}", inst.all_messages());
        rise.push(inst.real(vr::p_A) - p0);
    }
    (rise, v)
}

fn check_exact(rise: &[f64], v: f64, what: &str) {
    for (k, dp) in rise.iter().enumerate() {
        let t = (k + 1) as f64 * H;
        let exact = BETA / v * (Q0 * t + RAMP * t * t / 2.0);
        assert!(
            (dp - exact).abs() <= 5e-9 * exact,
            "{what}, t = {t}: {dp} Pa against {exact} Pa"
        );
    }
}

#[test]
fn a_flow_ramp_into_a_blocked_chamber_gives_the_exact_pressure_rise() {
    let fmu = fmu();
    let inst = blocked(&fmu, "per-step");
    assert_eq!(inst.exit_init(), OK, "{}", inst.all_messages());
    let (rise, v) = ramp(&inst, true);
    check_exact(&rise, v, "set at every communication point");
    // The derivative set during initialization holds from the start time on.
    let inst = blocked(&fmu, "at-init");
    assert_eq!(
        set_rate(&inst, vr::q_A, 1, RAMP),
        OK,
        "{}",
        inst.all_messages()
    );
    assert_eq!(inst.exit_init(), OK, "{}", inst.all_messages());
    let (rise, v) = ramp(&inst, false);
    check_exact(&rise, v, "set during initialization");
    // Without the derivative the same ramp lags (the check can fail).
    let inst = blocked(&fmu, "held");
    assert_eq!(inst.exit_init(), OK);
    let (p0, v) = (inst.real(vr::p_A), inst.real(vr::V_A));
    for k in 0..10 {
        let t = k as f64 * H;
        assert_eq!(inst.set_real(&[vr::q_A], &[Q0 + RAMP * t]), OK);
        assert_eq!(inst.do_step(t, H), OK);
    }
    let t = 10.0 * H;
    let exact = BETA / v * (Q0 * t + RAMP * t * t / 2.0);
    assert!(
        exact - (inst.real(vr::p_A) - p0) > 1e-2 * exact,
        "held inputs would pass too"
    );
}

/// Every Real output after 20 steps of 2e-5 m^3/s into A against a load, as bits.
fn outputs_bits(inst: &Instance) -> Vec<u64> {
    let outs = [
        vr::x_p,
        vr::v_p,
        vr::p_A,
        vr::p_B,
        vr::q_A_tlm,
        vr::F_p,
        vr::V_A,
    ];
    let mut bits = vec![];
    for k in 0..20 {
        assert_eq!(inst.do_step(k as f64 * H, H), OK, "{}", inst.all_messages());
        bits.extend(inst.get_real(&outs).1.iter().map(|x| x.to_bits()));
    }
    bits
}

#[test]
fn a_held_input_is_unchanged_bit_for_bit_by_zero_or_reset_derivatives() {
    let fmu = fmu();
    let start = |name: &str| {
        let inst = fmu.instantiate(name);
        inst.initialize();
        assert_eq!(inst.set_real(&[vr::q_A, vr::F_L], &[2e-5, 500.0]), OK);
        inst
    };
    let held = start("held");
    let zero = start("zero");
    assert_eq!(set_rate(&zero, vr::q_A, 1, 0.0), OK);
    let reset = start("reset");
    assert_eq!(set_rate(&reset, vr::q_A, 1, 1e-2), OK);
    assert_eq!(set_rate(&reset, vr::F_L, 1, 1e5), OK);
    assert_eq!(
        reset.set_real(&[vr::q_A], &[2e-5]),
        OK,
        "the same value, set again"
    );
    let reference = outputs_bits(&held);
    assert_eq!(outputs_bits(&zero), reference, "a zero derivative");
    assert_eq!(
        outputs_bits(&reset),
        reference,
        "fmi2SetReal resets every derivative"
    );
}

#[test]
fn wrong_orders_variables_and_rates_are_refused_by_name() {
    let fmu = fmu();
    for (r, order, rate, part) in [
        (vr::q_A, 2, 1.0, "first order"),
        (vr::q_A, 0, 1.0, "first order"),
        (vr::p_A, 1, 1.0, "not an input"),
        (vr::beta, 1, 1.0, "not an input"),
        (vr::F_L, 1, f64::NAN, "not finite"),
    ] {
        let inst = fmu.instantiate("bad-rate");
        inst.initialize();
        assert_eq!(set_rate(&inst, r, order, rate), ERROR, "{part}");
        assert!(inst.logged(&[part]), "{part}: {}", inst.all_messages());
    }
}

#[test]
fn an_fmu_state_saved_mid_ramp_continues_bit_for_bit() {
    let fmu = fmu();
    let inst = blocked(&fmu, "state");
    assert_eq!(inst.exit_init(), OK);
    assert_eq!(set_rate(&inst, vr::q_A, 1, RAMP), OK);
    for k in 0..3 {
        assert_eq!(inst.do_step(k as f64 * H, H), OK);
    }
    let (_, mut st) = inst.get_state();
    let (_, bytes) = inst.serialize(&st);
    let run = |i: &Instance| -> Vec<u64> {
        (3..6)
            .map(|k| {
                assert_eq!(i.do_step(k as f64 * H, H), OK, "{}", i.all_messages());
                i.real(vr::p_A).to_bits()
            })
            .collect()
    };
    let first = run(&inst);
    assert_eq!(inst.set_state(&st), OK);
    assert_eq!(run(&inst), first, "restored in place");
    let other = fmu.instantiate("other");
    let (s, mut de) = other.deserialize(&bytes);
    assert_eq!(s, OK, "{}", other.all_messages());
    assert_eq!(other.set_state(&de), OK, "{}", other.all_messages());
    assert_eq!(run(&other), first, "deserialized in another instance");
    other.free_state(&mut de);
    inst.free_state(&mut st);
}

/// Issue 18, F3: with TLM ports an impedance extrapolated towards zero is clamped at its
/// declared minimum (1e3 Pa s/m3, the XML's), as fmi2SetReal clamps a value set out of
/// range: the step in which it leaves the range returns fmi2Warning naming it, the next
/// one fmi2OK, and every output stays finite.
#[test]
fn a_tlm_impedance_extrapolated_out_of_its_range_is_clamped_with_a_warning() {
    let fmu = fmu();
    let inst = fmu.instantiate("tlm");
    assert_eq!(inst.set_integer(&[vr::port_mode], &[1]), OK);
    assert_eq!(inst.set_real(&[vr::Zc_A, vr::Zc_B], &[1e10, 1e10]), OK);
    inst.initialize();
    assert_eq!(set_rate(&inst, vr::Zc_A, 1, -1e13), OK); // zero at t = 1 ms
    assert_eq!(inst.do_step(0.0, 5.0 * H), OK, "{}", inst.all_messages());
    assert_eq!(
        inst.do_step(5.0 * H, 10.0 * H),
        WARNING,
        "{}",
        inst.all_messages()
    );
    assert!(
        inst.logged(&["Zc_A", "declared range", "clamped to 1e3"]),
        "{}",
        inst.all_messages()
    );
    assert_eq!(
        inst.do_step(15.0 * H, 10.0 * H),
        OK,
        "{}",
        inst.all_messages()
    );
    assert!(inst.real(vr::p_A).is_finite() && inst.real(vr::q_A_tlm).is_finite());
}
