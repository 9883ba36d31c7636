//! First-order input interpolation through the C API (`canInterpolateInputs = true`,
//! `fmi2SetRealInputDerivatives` with order 1): a ramp given by its derivative over
//! 1e-4 s communication steps against the same ramp as a staircase of 100 times finer
//! held steps (another path through the same FMU: the staircase converges to the ramp as
//! its steps shrink), the reset by fmi2SetReal, the refusals, and FMU states mid-ramp.

mod common;

use common::importer::*;
use servovalve::variables::vr;

const H: f64 = 1e-4;
const RATE: f64 = 2000.0; // V/s: 0 to 2 V in 1 ms

fn set_rate(inst: &Instance, r: u32, order: i32, rate: f64) -> Status {
    inst.set_real_input_derivatives(&[r], &[order], &[rate])
}

/// x_s after each of ten 1e-4 s steps of the ramp given by its derivative.
fn by_derivative(fmu: &Fmu) -> Vec<f64> {
    let inst = fmu.instantiate("ramp");
    inst.initialize();
    let mut xs = vec![];
    for k in 0..10 {
        let t = k as f64 * H;
        assert_eq!(inst.set_real(&[vr::u_cmd], &[RATE * t]), OK);
        assert_eq!(
            set_rate(&inst, vr::u_cmd, 1, RATE),
            OK,
            "{}",
            inst.all_messages()
        );
        assert_eq!(inst.do_step(t, H), OK, "{}", inst.all_messages());
        xs.push(inst.real(vr::x_s));
    }
    xs
}

/// The same ramp as held values at the midpoints of 1e-6 s steps.
fn by_staircase(fmu: &Fmu) -> Vec<f64> {
    let inst = fmu.instantiate("stairs");
    inst.initialize();
    let h = H / 100.0;
    let mut xs = vec![];
    for k in 0..1000 {
        let t = k as f64 * h;
        assert_eq!(inst.set_real(&[vr::u_cmd], &[RATE * (t + 0.5 * h)]), OK);
        assert_eq!(inst.do_step(t, h), OK);
        if (k + 1) % 100 == 0 {
            xs.push(inst.real(vr::x_s));
        }
    }
    xs
}

#[test]
fn a_ramp_given_by_its_derivative_is_the_limit_of_fine_held_steps() {
    let fmu = Fmu::load();
    let (d, s) = (by_derivative(&fmu), by_staircase(&fmu));
    let scale = s.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    assert!(scale > 1e-6, "the spool moved: {scale}");
    for (k, (a, b)) in d.iter().zip(&s).enumerate() {
        assert!(
            (a - b).abs() <= 2e-3 * scale,
            "step {k}: {a} vs {b} (scale {scale})"
        );
    }
    // Held over each 1e-4 s step instead, the response lags visibly: the check can fail.
    let inst = fmu.instantiate("held");
    inst.initialize();
    let mut worst = 0.0f64;
    for (k, s_k) in s[..10].iter().enumerate() {
        let t = k as f64 * H;
        assert_eq!(inst.set_real(&[vr::u_cmd], &[RATE * t]), OK);
        assert_eq!(inst.do_step(t, H), OK);
        worst = worst.max((inst.real(vr::x_s) - s_k).abs());
    }
    assert!(worst > 2e-2 * scale, "held inputs would pass too: {worst}");
}

#[test]
fn setting_an_input_resets_its_derivative() {
    let fmu = Fmu::load();
    let a = fmu.instantiate("reset");
    let b = fmu.instantiate("never");
    for inst in [&a, &b] {
        inst.initialize();
        assert_eq!(inst.set_real(&[vr::u_cmd], &[1.0]), OK);
    }
    assert_eq!(set_rate(&a, vr::u_cmd, 1, RATE), OK);
    assert_eq!(
        a.set_real(&[vr::u_cmd], &[1.0]),
        OK,
        "the same value, set again"
    );
    for inst in [&a, &b] {
        assert_eq!(inst.do_step(0.0, H), OK);
    }
    assert_eq!(a.real(vr::x_s).to_bits(), b.real(vr::x_s).to_bits());
}

#[test]
fn wrong_orders_variables_and_rates_are_refused_by_name() {
    let fmu = Fmu::load();
    for (r, order, rate, part) in [
        (vr::u_cmd, 2, 1.0, "first order"),
        (vr::u_cmd, 0, 1.0, "first order"),
        (vr::q_A, 1, 1.0, "not an input"),
        (vr::B_s, 1, 1.0, "not an input"),
        (vr::p_A, 1, f64::NAN, "not finite"),
    ] {
        let inst = fmu.instantiate("bad-rate");
        inst.initialize();
        assert_eq!(set_rate(&inst, r, order, rate), ERROR, "{part}");
        assert!(inst.logged(&[part]), "{part}: {}", inst.all_messages());
    }
}

#[test]
fn an_fmu_state_saved_mid_ramp_continues_bit_for_bit() {
    let fmu = Fmu::load();
    let inst = fmu.instantiate("state");
    inst.initialize();
    assert_eq!(set_rate(&inst, vr::u_cmd, 1, RATE), OK);
    for k in 0..3 {
        assert_eq!(inst.do_step(k as f64 * H, H), OK);
    }
    let (_, mut st) = inst.get_state();
    let (_, bytes) = inst.serialize(&st);
    let run = |i: &Instance| -> Vec<u64> {
        (3..6)
            .map(|k| {
                assert_eq!(i.do_step(k as f64 * H, H), OK);
                i.real(vr::x_s).to_bits()
            })
            .collect()
    };
    let first = run(&inst);
    assert_eq!(inst.set_state(&st), OK);
    assert_eq!(run(&inst), first, "restored in place");
    let other = fmu.instantiate("other");
    let (s, mut de) = other.deserialize(&bytes);
    assert_eq!(s, OK, "{}", other.all_messages());
    assert_eq!(other.set_state(&de), OK);
    assert_eq!(run(&other), first, "deserialized in another instance");
    other.free_state(&mut de);
    inst.free_state(&mut st);
}
