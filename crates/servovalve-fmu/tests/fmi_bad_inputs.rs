//! Absurd and out-of-range inputs, wrong Integer parameters and wrong step times, through
//! the C API (issue 9's findings): the policy of `instance.rs` is that an input outside its
//! declared range is clamped into it with fmi2Warning and a message, a parameter outside
//! its range is refused at the call, and no output is ever non-finite with fmi2OK.
//!
//! The oracle is modelDescription.xml's declared ranges and the standard's statuses, not
//! the code under test: every case below was accepted silently before.

mod common;

use common::importer::*;
use servovalve::variables::{self, vr, Causality, VarType, VARIABLES};

const H: f64 = 1e-4;

fn range(name: &str) -> (f64, f64) {
    let d = variables::by_name(name).unwrap();
    (d.min.unwrap(), d.max.unwrap())
}

/// Every Real output is finite.
fn outputs_finite(inst: &Instance) -> Result<(), String> {
    for v in VARIABLES
        .iter()
        .filter(|v| v.causality == Causality::Output && v.ty == VarType::Real)
    {
        let (s, x) = inst.get_real(&[v.vr]);
        if s != OK || !x[0].is_finite() {
            return Err(format!("{} = {} (status {s})", v.name, x[0]));
        }
    }
    Ok(())
}

#[test]
fn absurd_finite_inputs_are_clamped_with_a_warning_and_the_outputs_stay_finite() {
    let fmu = Fmu::load();
    // After initialization, by direct feed-through.
    let inst = fmu.instantiate("absurd");
    inst.initialize();
    let s = inst.set_real(&[vr::p_S, vr::p_A], &[1e308, -1e308]);
    assert_eq!(s, WARNING, "{}", inst.all_messages());
    assert!(
        inst.logged(&["p_S", "1e308", "declared range", "clamped"])
            && inst.logged(&["p_A", "-1e308", "clamped"]),
        "the warning names each input, its value and the range\n{}",
        inst.all_messages()
    );
    let (p_max, p_min) = (range("p_S").1, range("p_A").0);
    assert_eq!(inst.real(vr::p_S), p_max, "read back: the value in use");
    assert_eq!(inst.real(vr::p_A), p_min);
    outputs_finite(&inst).unwrap();
    let st = inst.do_step(0.0, H);
    // p_A clamped to 0 Pa is below the oil's vapour pressure: the coupling monitor warns.
    assert!(
        st == WARNING || st == DISCARD,
        "{st}: {}",
        inst.all_messages()
    );
    if st == WARNING {
        assert!(
            inst.logged(&["p_A = 0", "p_vap"]),
            "the warning names the port pressure\n{}",
            inst.all_messages()
        );
    }
    outputs_finite(&inst).unwrap();

    // Before initialization: ExitInitializationMode then works on the clamped values.
    let inst = fmu.instantiate("absurd-early");
    assert_eq!(inst.setup(None, 0.0, None), OK);
    assert_eq!(
        inst.set_real(&[vr::p_S, vr::p_A], &[1e308, -1e308]),
        WARNING
    );
    assert_eq!(inst.enter_init(), OK);
    assert_eq!(inst.exit_init(), OK, "{}", inst.all_messages());
    outputs_finite(&inst).unwrap();
}

#[test]
fn inputs_outside_their_declared_range_are_reported_and_clamped() {
    let fmu = Fmu::load();
    let inst = fmu.instantiate("ranges");
    inst.initialize();
    for (r, name, value) in [
        (vr::u_cmd, "u_cmd", 12.0),
        (vr::p_A, "p_A", -100e5),
        (vr::i_in, "i_in", -1e5),
    ] {
        inst.take_logs();
        assert_eq!(inst.set_real(&[r], &[value]), WARNING, "{name} = {value}");
        assert!(
            inst.logged(&[name, "declared range"]),
            "{}",
            inst.all_messages()
        );
        let (lo, hi) = range(name);
        assert_eq!(inst.real(r), value.clamp(lo, hi), "{name}");
    }
    // In range: no warning.
    assert_eq!(inst.set_real(&[vr::u_cmd], &[10.0]), OK);
}

#[test]
fn an_extreme_current_drive_is_bounded_work_not_seconds_per_step() {
    // i_in = -1e5 A took 5-7 s per 0.1 ms step at 1e-9 s internal steps: now clamped to
    // the declared range, and each step's work stays that of an ordinary step (counted in
    // solver steps, not timed).
    let fmu = Fmu::load();
    let inst = fmu.instantiate("current");
    assert_eq!(inst.setup(None, 0.0, None), OK);
    assert_eq!(inst.set_integer(&[vr::drive_mode], &[1]), OK);
    assert_eq!(inst.enter_init(), OK);
    assert_eq!(inst.exit_init(), OK);
    assert_eq!(inst.set_real(&[vr::i_in], &[-1e5]), WARNING);
    inst.set_debug_logging(true, &["logSolver"]);
    for k in 0..20 {
        let st = inst.do_step(k as f64 * H, H);
        assert_eq!(st, OK, "step {k}: {}", inst.all_messages());
    }
    // The logSolver lines give each step's internal steps.
    let most = inst
        .logs()
        .iter()
        .filter_map(|l| {
            let m = &l.message;
            let i = m.find(" s: ")?;
            m[i + 4..].split(' ').next()?.parse::<u64>().ok()
        })
        .max()
        .expect("logSolver lines");
    assert!(most < 5_000, "a step took {most} internal steps");
    outputs_finite(&inst).unwrap();
}

#[test]
fn an_integer_parameter_outside_its_range_is_refused_at_the_call() {
    let fmu = Fmu::load();
    for bad in [2, -1, i32::MAX] {
        let inst = fmu.instantiate("drive");
        assert_eq!(inst.set_integer(&[vr::drive_mode], &[bad]), ERROR, "{bad}");
        assert!(
            inst.logged(&["drive_mode", "declared range", "not stored"]),
            "{}",
            inst.all_messages()
        );
    }
    let inst = fmu.instantiate("drive-ok");
    assert_eq!(inst.set_integer(&[vr::drive_mode], &[1]), OK);
}

#[test]
fn a_step_from_the_wrong_time_is_refused_whatever_its_size() {
    let fmu = Fmu::load();
    let inst = fmu.instantiate("time");
    inst.initialize();
    assert_eq!(inst.do_step(0.0, H), OK);
    // DoStep(now + 5, 1e13) was accepted: the time check scaled with the step size.
    assert_eq!(inst.do_step(H + 5.0, 1e13), ERROR);
    assert!(
        inst.logged(&["is not the instance's time"]),
        "{}",
        inst.all_messages()
    );
}

#[test]
fn a_discarded_step_gives_its_reason_to_the_logger_with_logging_off() {
    let fmu = Fmu::load();
    let inst = fmu.instantiate("discard"); // loggingOn = false
    inst.initialize();
    assert_eq!(inst.set_real(&[vr::h_max], &[1e-12]), OK);
    assert_eq!(inst.do_step(0.0, 1e-3), DISCARD);
    assert!(
        inst.logs()
            .iter()
            .any(|l| l.status == DISCARD && l.message.contains("discarded")),
        "no reason given: {}",
        inst.all_messages()
    );
}

#[test]
fn a_step_that_cannot_finish_within_the_work_limit_is_discarded_before_it_starts() {
    // h_max = 1e-12 s made one 1e-3 s step run the solver's 200,000 internal steps (about
    // a second or more) before fmi2Discard; now the bound is checked first.
    let fmu = Fmu::load();
    let inst = fmu.instantiate("work");
    inst.initialize();
    inst.set_debug_logging(true, &["logEvents"]);
    assert_eq!(inst.do_step(0.0, H), OK);
    assert_eq!(inst.set_real(&[vr::h_max], &[1e-12]), OK);
    assert_eq!(inst.do_step(H, 1e-3), DISCARD);
    assert!(
        inst.logged(&["discarded before it started", "h_max", "internal steps"]),
        "{}",
        inst.all_messages()
    );
    assert_eq!(inst.real_status(LAST_SUCCESSFUL_TIME), (OK, H));
    // It did no work: the solver's cumulative count at Terminate is that of the one
    // ordinary step before it (a few tens), not the limit's 200,000.
    assert_eq!(inst.terminate(), OK);
    let line = inst
        .logs()
        .iter()
        .find(|l| l.message.starts_with("terminated at"))
        .map(|l| l.message.clone())
        .expect("the Terminate line");
    let steps: u64 = line
        .split('(')
        .nth(1)
        .and_then(|r| r.split(' ').next())
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("no step count in {line}"));
    assert!(steps < 1_000, "{line}");
}

#[test]
fn after_a_discarded_step_the_master_can_roll_back_and_retry() {
    // The standard allows fmi2SetFMUstate in stepFailed (the state after fmi2Discard) but
    // not fmi2DoStep: a master rolls back to a state saved before the step and retries.
    // The retried step must be the one a run that never failed makes, bit for bit.
    let fmu = Fmu::load();
    let reference = fmu.instantiate("reference");
    reference.initialize();
    assert_eq!(reference.set_real(&[vr::u_cmd], &[2.0]), OK);
    assert_eq!(reference.do_step(0.0, H), OK);
    assert_eq!(reference.do_step(H, H), OK);

    let inst = fmu.instantiate("rollback");
    inst.initialize();
    assert_eq!(inst.set_real(&[vr::u_cmd], &[2.0]), OK);
    assert_eq!(inst.do_step(0.0, H), OK);
    let (status, saved) = inst.get_state();
    assert_eq!(status, OK);
    assert_eq!(inst.set_real(&[vr::h_max], &[1e-12]), OK);
    assert_eq!(inst.do_step(H, H), DISCARD);
    // In stepFailed a new step is refused, and a rollback is accepted.
    assert_eq!(inst.do_step(H, H), ERROR, "{}", inst.all_messages());
    assert_eq!(inst.set_state(&saved), OK, "{}", inst.all_messages());
    // The saved state carries the parameters of its time (the ordinary h_max) and its
    // mode (step complete): the retry runs.
    assert_eq!(inst.do_step(H, H), OK, "{}", inst.all_messages());
    for r in [vr::x_s, vr::q_A, vr::p_L, vr::theta_f] {
        assert_eq!(
            inst.real(r).to_bits(),
            reference.real(r).to_bits(),
            "vr {r}"
        );
    }
}
