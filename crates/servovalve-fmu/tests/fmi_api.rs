//! The FMI 2.0 co-simulation interface as an importer sees it: the built cdylib loaded with
//! libloading and called through C function pointers (see tests/common/importer.rs).

mod common;

use common::importer::*;
use servovalve::variables::{vr, Causality, VarType, Variability, GUID, VARIABLES};

const H: f64 = 1e-4;

/// Sets `u_cmd`, then steps from communication point `k0` (t = k H) for `steps` steps: the
/// Real outputs after each step, as bit patterns.
fn run(inst: &Instance, k0: usize, steps: usize, u_cmd: f64) -> Vec<Vec<u64>> {
    let outs: Vec<u32> = VARIABLES
        .iter()
        .filter(|v| v.causality == Causality::Output && v.ty == VarType::Real)
        .map(|v| v.vr)
        .collect();
    assert_eq!(
        inst.set_real(&[vr::u_cmd], &[u_cmd]),
        OK,
        "{}",
        inst.all_messages()
    );
    let mut rows = vec![];
    for k in 0..steps {
        let t = (k0 + k) as f64 * H;
        assert_eq!(inst.do_step(t, H), OK, "step {k}: {}", inst.all_messages());
        let (s, v) = inst.get_real(&outs);
        assert_eq!(s, OK);
        rows.push(v.iter().map(|x| x.to_bits()).collect());
    }
    rows
}

#[test]
fn version_and_platform() {
    let fmu = Fmu::load();
    assert_eq!(fmu.version(), "2.0");
    assert_eq!(fmu.types_platform(), "default");
}

#[test]
fn instantiate_refuses_wrong_type_guid_and_name_with_a_log() {
    let fmu = Fmu::load();
    // Model Exchange is declared (and tested in fmi_me.rs); a type that is neither is not.
    assert!(fmu
        .try_instantiate("a", MODEL_EXCHANGE, GUID, None, false)
        .is_ok());
    let log = fmu
        .try_instantiate("a", 7, GUID, None, false)
        .err()
        .expect("fmuType 7 refused");
    assert!(
        log.iter().any(|e| e.status == ERROR
            && e.message
                .contains("fmuType = 7 is neither fmi2ModelExchange")),
        "{log:?}"
    );
    let log = fmu
        .try_instantiate(
            "a",
            CO_SIMULATION,
            "{00000000-0000-0000-0000-000000000000}",
            None,
            false,
        )
        .err()
        .expect("wrong GUID refused");
    assert!(
        log.iter().any(
            |e| e.message.contains("{00000000-0000-0000-0000-000000000000}")
                && e.message.contains(GUID)
        ),
        "{log:?}"
    );
    let log = fmu
        .try_instantiate("  ", CO_SIMULATION, GUID, None, false)
        .err()
        .expect("blank name refused");
    assert!(
        log.iter().any(|e| e.message.contains("instanceName")),
        "{log:?}"
    );
    // A NULL resource location is fine.
    assert!(fmu
        .try_instantiate("a", CO_SIMULATION, GUID, None, false)
        .is_ok());
}

#[test]
fn a_resource_location_that_cannot_be_read_is_ignored_with_a_warning() {
    // The model reads no resources: what an importer passes there never costs the instance.
    let fmu = Fmu::load();
    for loc in [
        "http://example.com/r",
        "file://C:/fmu/resources",
        "/tmp/fmu/resources",
        "file:///tmp/100%/resources",
        "file:///tmp/x%+1",
    ] {
        let inst = fmu
            .try_instantiate("a", CO_SIMULATION, GUID, Some(loc), false)
            .unwrap_or_else(|l| panic!("{loc}: refused: {l:?}"));
        assert!(
            inst.logs().iter().any(|e| e.status == WARNING
                && e.message.contains(loc)
                && e.message.contains("ignored")),
            "{loc}: {}",
            inst.all_messages()
        );
        inst.initialize();
        assert_eq!(inst.do_step(0.0, H), OK, "{loc}: {}", inst.all_messages());
    }
}

#[test]
fn control_characters_of_a_resource_location_are_escaped_in_the_log() {
    // Issue 18, F8: the location (or its decoded path) was echoed raw into the log.
    let fmu = Fmu::load();
    for (loc, says) in [
        (
            "file:///tmp/a%0Ab%1B[31m/resources",
            "resources at /tmp/a\\nb\\u{1b}[31m/resources",
        ),
        (
            "http://example.com/a\nfmi2Instantiate: forged\u{1b}[2J",
            "fmuResourceLocation \"http://example.com/a\\nfmi2Instantiate: forged\\u{1b}[2J\" ignored",
        ),
    ] {
        let inst = fmu
            .try_instantiate("ctl", CO_SIMULATION, GUID, Some(loc), true)
            .unwrap_or_else(|l| panic!("{loc:?}: {l:?}"));
        let logs = inst.logs();
        assert!(
            logs.iter().any(|e| e.message.contains(says)),
            "{loc:?}: {}",
            inst.all_messages()
        );
        assert!(
            logs.iter()
                .all(|e| !e.message.contains('\n') && !e.message.contains('\u{1b}')),
            "{loc:?}: {:?}",
            inst.all_messages()
        );
    }
}

#[test]
fn every_resource_uri_form_is_decoded_to_the_same_path() {
    let fmu = Fmu::load();
    for uri in [
        "file:/tmp/fmu%20dir/resources",
        "file:///tmp/fmu%20dir/resources",
        "file:////tmp/fmu%20dir/resources",
        "file://localhost/tmp/fmu%20dir/resources",
        "file:/tmp/fmu dir/resources",
    ] {
        let inst = fmu
            .try_instantiate("uri", CO_SIMULATION, GUID, Some(uri), true)
            .unwrap_or_else(|l| panic!("{uri}: {l:?}"));
        assert!(
            inst.logged(&["resources at /tmp/fmu dir/resources"]),
            "{uri}: {}",
            inst.all_messages()
        );
    }
    let inst = fmu
        .try_instantiate("uri", CO_SIMULATION, GUID, None, true)
        .unwrap();
    assert!(
        inst.logged(&["no resource location"]),
        "{}",
        inst.all_messages()
    );
}

#[test]
fn a_percent_in_a_message_is_never_a_conversion() {
    // Every message is passed as the format with each % doubled and no argument: a
    // printf-style logger prints it as it is, and one that prints the format unexpanded
    // still shows the text.
    let fmu = Fmu::load();
    let inst = fmu
        .try_instantiate("pct%d%s%n", CO_SIMULATION, GUID, None, true)
        .unwrap();
    assert_eq!(inst.set_debug_logging(true, &["log%s%n%x"]), WARNING);
    let logs = inst.logs();
    assert!(!logs.is_empty());
    for e in &logs {
        let singles = e.format.replace("%%", "");
        assert!(!singles.contains('%'), "a lone % in the format: {e:?}");
    }
    assert!(logs.iter().all(|e| e.instance == "pct%d%s%n"), "{logs:?}");
    assert!(
        logs.iter().any(|e| e.format.contains("pct%%d%%s%%n")),
        "{logs:?}"
    );
    assert!(
        inst.logged(&["unknown log category \"log%s%n%x\" ignored"]),
        "{}",
        inst.all_messages()
    );
    // The warning left the instance usable.
    assert_eq!(inst.setup(None, 0.0, None), OK, "{}", inst.all_messages());
}

#[test]
fn logging_is_filtered_by_category_but_errors_always_pass() {
    let fmu = Fmu::load();
    let inst = fmu.instantiate("quiet");
    inst.initialize();
    assert_eq!(inst.do_step(0.0, H), OK);
    assert!(
        inst.logs().is_empty(),
        "logging off: {}",
        inst.all_messages()
    );
    assert_eq!(inst.set_debug_logging(true, &["logSolver"]), OK);
    assert_eq!(inst.do_step(H, H), OK);
    let logs = inst.take_logs();
    assert!(
        !logs.is_empty() && logs.iter().all(|e| e.category == "logSolver"),
        "{logs:?}"
    );
    // With everything on, naming categories restricts the output to them.
    assert_eq!(inst.set_debug_logging(true, &[]), OK);
    assert_eq!(inst.do_step(2.0 * H, H), OK);
    let all = inst.take_logs();
    assert!(all.iter().any(|e| e.category == "logFmiCalls"), "{all:?}");
    assert_eq!(inst.set_debug_logging(true, &["logSolver"]), OK);
    inst.take_logs();
    assert_eq!(inst.do_step(3.0 * H, H), OK);
    let logs = inst.take_logs();
    assert!(
        !logs.is_empty() && logs.iter().all(|e| e.category == "logSolver"),
        "only logSolver: {logs:?}"
    );
    let (t0, t_end) = (4.0 * H, H);
    assert_eq!(inst.set_debug_logging(false, &[]), OK);
    let _ = (t0, t_end);
    assert_eq!(inst.do_step(0.5, H), ERROR);
    let logs = inst.logs();
    assert!(
        logs.iter()
            .any(|e| e.status == ERROR && e.category == "logStatusError"),
        "{logs:?}"
    );
}

#[test]
fn start_values_are_readable_in_initialization_mode() {
    let fmu = Fmu::load();
    let inst = fmu.instantiate("start");
    assert_eq!(inst.setup(None, 0.0, None), OK);
    assert_eq!(inst.enter_init(), OK);
    for v in VARIABLES
        .iter()
        .filter(|v| matches!(v.causality, Causality::Input | Causality::Parameter))
    {
        let got = match v.ty {
            VarType::Real => inst.real(v.vr),
            VarType::Integer => inst.get_integer(&[v.vr]).1[0] as f64,
            VarType::Boolean => unreachable!("no Boolean parameters"),
        };
        assert_eq!(got, v.start.unwrap(), "{}", v.name);
    }
    for v in VARIABLES
        .iter()
        .filter(|v| v.causality == Causality::CalculatedParameter)
    {
        assert!(inst.real(v.vr).is_finite(), "{}", v.name);
    }
    let x_s = inst.real(vr::x_s);
    assert!(x_s.abs() < 1e-12, "null equilibrium: x_s = {x_s}");
    let (s, b) = inst.get_boolean(&[vr::cavitation, vr::flapper_contact, vr::spool_contact]);
    assert_eq!((s, b), (OK, vec![0, 0, 0]));
}

#[test]
fn unknown_or_mistyped_value_references_are_errors_naming_them() {
    let fmu = Fmu::load();
    type Case = (
        &'static str,
        Box<dyn Fn(&Instance) -> Status>,
        &'static [&'static str],
    );
    let cases: [Case; 6] = [
        (
            "unknown Real",
            Box::new(|i| i.get_real(&[vr::p_S, 987_654]).0),
            &["987654"],
        ),
        (
            "Integer as Real",
            Box::new(|i| i.get_real(&[vr::drive_mode]).0),
            &["2000", "drive_mode", "Integer"],
        ),
        (
            "set an output",
            Box::new(|i| i.set_real(&[vr::q_A], &[1.0])),
            &["q_A", "output"],
        ),
        (
            "set a calculated parameter",
            Box::new(|i| i.set_real(&[vr::d_0], &[1.0])),
            &["d_0", "calculated"],
        ),
        (
            "set a Boolean output",
            Box::new(|i| i.set_boolean(&[vr::cavitation], &[1])),
            &["cavitation", "output"],
        ),
        (
            "unknown Integer",
            Box::new(|i| i.set_integer(&[5], &[1])),
            &["value reference 5 (p_A)", "Real"],
        ),
    ];
    for (what, call, parts) in cases {
        let inst = fmu.instantiate(what);
        assert_eq!(inst.setup(None, 0.0, None), OK);
        assert_eq!(inst.enter_init(), OK);
        assert_eq!(call(&inst), ERROR, "{what}");
        assert!(inst.logged(parts), "{what}: {}", inst.all_messages());
    }
}

#[test]
fn fixed_parameters_are_refused_after_initialization_and_tunable_ones_accepted() {
    let fmu = Fmu::load();
    let inst = fmu.instantiate("tune");
    inst.initialize();
    let tunable = VARIABLES
        .iter()
        .find(|v| {
            v.causality == Causality::Parameter
                && v.variability == Variability::Tunable
                && v.name == "B_s"
        })
        .unwrap();
    assert_eq!(
        inst.set_real(&[tunable.vr], &[5.0]),
        OK,
        "{}",
        inst.all_messages()
    );
    assert_eq!(inst.real(tunable.vr), 5.0);
    assert_eq!(inst.do_step(0.0, H), OK);
    assert_eq!(inst.set_real(&[vr::rho], &[900.0]), ERROR);
    assert!(
        inst.logged(&["rho", "fixed parameter", "1001"]),
        "{}",
        inst.all_messages()
    );
    let inst = fmu.instantiate("tune2");
    inst.initialize();
    assert_eq!(inst.set_integer(&[vr::drive_mode], &[1]), ERROR);
    assert!(
        inst.logged(&["drive_mode", "fixed parameter"]),
        "{}",
        inst.all_messages()
    );
    // A tunable parameter out of its range is refused after initialization too.
    let inst = fmu.instantiate("tune3");
    inst.initialize();
    assert_eq!(inst.set_real(&[vr::B_s], &[-1.0]), ERROR);
    assert!(inst.logged(&["B_s", "range"]), "{}", inst.all_messages());
}

#[test]
fn non_finite_values_are_refused_by_name_and_not_stored() {
    let fmu = Fmu::load();
    for (name, r, before_init) in [
        ("p_A", vr::p_A, false),
        ("u_cmd", vr::u_cmd, true),
        ("K_p", vr::K_p, false),
        ("beta", vr::beta, true),
    ] {
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            let inst = fmu.instantiate(name);
            if before_init {
                assert_eq!(inst.setup(None, 0.0, None), OK);
                assert_eq!(inst.enter_init(), OK);
            } else {
                inst.initialize();
            }
            let old = inst.real(r);
            // Set together with a good value: neither is stored.
            assert_eq!(
                inst.set_real(&[vr::p_T, r], &[2e5, bad]),
                ERROR,
                "{name} = {bad}"
            );
            assert!(
                inst.logged(&[name, "not finite"]),
                "{name}: {}",
                inst.all_messages()
            );
            // Readable in Error (for diagnosis): unchanged.
            assert_eq!(inst.real(r).to_bits(), old.to_bits(), "{name} was stored");
            assert_eq!(
                inst.real(vr::p_T),
                1e5,
                "the good value of the same call was stored"
            );
        }
    }
}

#[test]
fn out_of_range_parameters_are_refused_at_initialization_with_name_and_range() {
    let fmu = Fmu::load();
    let inst = fmu.instantiate("range");
    assert_eq!(inst.setup(None, 0.0, None), OK);
    // A value outside its declared range is refused when it is set, with name and range.
    assert_eq!(inst.set_real(&[vr::rho], &[5000.0]), ERROR);
    assert!(
        inst.logged(&["rho", "5e3", "1.5e3", "not stored"]),
        "{}",
        inst.all_messages()
    );
    assert_eq!(inst.real(vr::rho), 850.0, "nothing was stored");
    // A combination that no range can express is refused on leaving initialization mode.
    let inst = fmu.instantiate("range2");
    assert_eq!(inst.setup(None, 0.0, None), OK);
    assert_eq!(inst.enter_init(), OK);
    assert_eq!(inst.set_real(&[vr::l_t], &[20e-3]), OK);
    assert_eq!(inst.exit_init(), ERROR);
    assert!(
        inst.logged(&["l_f", "l_t", "pivot"]),
        "{}",
        inst.all_messages()
    );
    // And one set inside initialization mode outside its range, at once.
    let inst = fmu.instantiate("range3");
    assert_eq!(inst.enter_init(), OK);
    assert_eq!(inst.set_real(&[vr::d_n], &[1.0]), ERROR);
    assert!(inst.logged(&["d_n", "range"]), "{}", inst.all_messages());
    // A tolerance outside rtol's range is brought into it, with a warning.
    let inst = fmu.instantiate("tol");
    assert_eq!(inst.setup(Some(0.5), 0.0, None), WARNING);
    assert!(
        inst.logged(&["tolerance", "rtol = 1e-2"]),
        "{}",
        inst.all_messages()
    );
    assert_eq!(inst.enter_init(), OK);
    assert_eq!(inst.real(vr::rtol), 1e-2);
    // A parameter combination is judged when it is complete: in Initialization Mode the
    // importer may set x_s_max beyond x_s_stop, read it back, then move x_s_stop.
    let inst = fmu.instantiate("pair");
    assert_eq!(inst.setup(None, 0.0, None), OK);
    assert_eq!(inst.enter_init(), OK);
    assert_eq!(inst.set_real(&[vr::x_s_max], &[0.6e-3]), OK);
    assert_eq!(inst.real(vr::x_s_max), 0.6e-3, "{}", inst.all_messages());
    assert_eq!(inst.set_real(&[vr::x_s_stop], &[0.7e-3]), OK);
    assert_eq!(inst.exit_init(), OK, "{}", inst.all_messages());
}

#[test]
fn setup_experiment_sets_start_stop_and_tolerance() {
    let fmu = Fmu::load();
    let inst = fmu.instantiate("exp");
    assert_eq!(inst.setup(Some(1e-8), 0.25, Some(0.25 + 3.0 * H)), OK);
    assert_eq!(inst.enter_init(), OK);
    assert_eq!(inst.real(vr::rtol), 1e-8);
    assert_eq!(inst.exit_init(), OK);
    assert_eq!(inst.do_step(0.0, H), ERROR, "t must be the start time");
    assert!(
        inst.logged(&["currentCommunicationPoint"]),
        "{}",
        inst.all_messages()
    );
    let inst = fmu.instantiate("exp2");
    assert_eq!(inst.setup(None, 0.25, Some(0.25 + 3.0 * H)), OK);
    assert_eq!(inst.enter_init(), OK);
    assert_eq!(inst.exit_init(), OK);
    let mut t = 0.25;
    for _ in 0..3 {
        assert_eq!(inst.do_step(t, H), OK, "{}", inst.all_messages());
        t += H;
    }
    assert_eq!(inst.do_step(t, H), ERROR, "a step past the stop time");
    assert!(inst.logged(&["stop time"]), "{}", inst.all_messages());
}

#[test]
fn do_step_checks_time_and_step_size() {
    let fmu = Fmu::load();
    for (t, h, part) in [
        (0.0, 0.0, "positive"),
        (0.0, -1e-3, "positive"),
        (1e-3, H, "not the instance's time"),
        (0.0, f64::NAN, "finite"),
    ] {
        let inst = fmu.instantiate("dostep");
        inst.initialize();
        assert_eq!(inst.do_step(t, h), ERROR, "t = {t}, h = {h}");
        assert!(inst.logged(&[part]), "{}", inst.all_messages());
    }
    // Communication points off by rounding only (the importer computes k h, the instance
    // adds h) are accepted.
    let inst = fmu.instantiate("dostep2");
    inst.initialize();
    let h = 1e-3 / 3.0;
    let mut sum = 0.0;
    let mut differ = 0;
    for k in 0..12 {
        let t = k as f64 * h;
        differ += (t != sum) as usize;
        assert_eq!(inst.do_step(t, h), OK, "k = {k}: {}", inst.all_messages());
        sum += h;
    }
    assert!(differ > 0, "the test must exercise rounding differences");
}

#[test]
fn a_solver_failure_is_a_discard_with_the_last_successful_time() {
    let fmu = Fmu::load();
    let inst = fmu.instantiate("discard");
    inst.initialize();
    assert_eq!(inst.set_debug_logging(true, &["logStatusDiscard"]), OK);
    assert_eq!(inst.do_step(0.0, H), OK);
    // An internal step bound so small that the step needs more than the solver's limit.
    assert_eq!(inst.set_real(&[vr::h_max], &[1e-12]), OK);
    assert_eq!(inst.do_step(H, 1e-3), DISCARD, "{}", inst.all_messages());
    assert!(
        inst.logged(&["discarded", "last successful time"]),
        "{}",
        inst.all_messages()
    );
    let (s, t_last) = inst.real_status(LAST_SUCCESSFUL_TIME);
    assert_eq!(s, OK);
    assert!(
        (H..H + 1e-3).contains(&t_last),
        "last successful time {t_last}"
    );
    assert_eq!(inst.boolean_status(TERMINATED), (OK, 0));
    assert_eq!(inst.status(DO_STEP_STATUS).0, DISCARD);
    // StepFailed: no further step...
    let saved = inst.get_state();
    assert_eq!(saved.0, OK, "a state can be saved in StepFailed");
    assert_eq!(inst.do_step(t_last, H), ERROR);
    assert!(
        inst.logged(&["fmi2DoStep called in state StepFailed"]),
        "{}",
        inst.all_messages()
    );
    // ...but Terminate is fine (back in StepFailed through the saved state first, since the
    // refused step put the instance in Error).
    assert_eq!(inst.set_state(&saved.1), OK, "{}", inst.all_messages());
    assert_eq!(inst.terminate(), OK, "{}", inst.all_messages());
}

#[test]
fn unsupported_derivative_functions_return_error_with_a_log() {
    // (Input derivatives are supported: see fmi_input_derivatives.rs; directional
    // derivatives too: fmi_directional_derivatives.rs.)
    let fmu = Fmu::load();
    let inst = fmu.instantiate("deriv");
    inst.initialize();
    let api = inst.api();
    let (vrs, mut out, order) = ([vr::q_A], [0.0f64], [1i32]);
    let s = unsafe {
        (api.get_real_output_derivatives)(inst.c, vrs.as_ptr(), 1, order.as_ptr(), out.as_mut_ptr())
    };
    assert_eq!(s, ERROR);
    assert!(
        inst.logged(&["maxOutputDerivativeOrder"]),
        "{}",
        inst.all_messages()
    );
}

#[test]
fn reset_gives_a_fresh_instance_bit_for_bit() {
    let fmu = Fmu::load();
    let a = fmu.instantiate("a");
    a.initialize();
    assert_eq!(a.set_real(&[vr::p_A, vr::B_s], &[9e6, 7.0]), OK);
    run(&a, 0, 10, 3.0);
    assert_eq!(a.terminate(), OK);
    assert_eq!(a.reset(), OK);
    let b = fmu.instantiate("a");
    // The saved states of the reset and of the fresh instance are the same bytes.
    let (sa, mut fa) = a.get_state();
    let (sb, mut fb) = b.get_state();
    assert_eq!((sa, sb), (OK, OK));
    assert_eq!(
        a.serialize(&fa).1,
        b.serialize(&fb).1,
        "reset state differs from a fresh one"
    );
    a.free_state(&mut fa);
    b.free_state(&mut fb);
    a.initialize();
    b.initialize();
    assert_eq!(run(&a, 0, 20, 5.0), run(&b, 0, 20, 5.0));
}

#[test]
fn fmu_state_round_trip_continues_bit_for_bit() {
    let fmu = Fmu::load();
    let inst = fmu.instantiate("rt");
    inst.initialize();
    run(&inst, 0, 5, 4.0);
    let (s, mut saved) = inst.get_state();
    assert_eq!(s, OK);
    let first = run(&inst, 5, 15, -2.0);
    assert_eq!(inst.set_state(&saved), OK, "{}", inst.all_messages());
    let again = run(&inst, 5, 15, -2.0);
    assert_eq!(first, again);
    // In place: a non-NULL *state is reused and overwritten with the present (later) state;
    // restoring it continues from there, not from the old one.
    let before = saved.0;
    assert_eq!(inst.get_state_into(&mut saved), OK);
    assert_eq!(saved.0, before);
    let later = run(&inst, 20, 10, 1.0);
    assert_eq!(inst.set_state(&saved), OK, "{}", inst.all_messages());
    assert_eq!(
        run(&inst, 20, 10, 1.0),
        later,
        "the overwritten state is the later one"
    );
    assert_eq!(inst.free_state(&mut saved), OK);
    assert!(saved.0.is_null());
}

#[test]
fn serialized_state_continues_bit_for_bit_in_another_instance() {
    let fmu = Fmu::load();
    let a = fmu.instantiate("ser-a");
    a.initialize();
    assert_eq!(a.set_real(&[vr::p_B], &[8e6]), OK);
    run(&a, 0, 8, 6.0);
    let (_, mut st) = a.get_state();
    let (s, bytes) = a.serialize(&st);
    assert_eq!(s, OK);
    let expected = run(&a, 8, 12, -6.0);
    let b = fmu.instantiate("ser-b");
    let (s, mut st_b) = b.deserialize(&bytes);
    assert_eq!(s, OK, "{}", b.all_messages());
    assert_eq!(b.set_state(&st_b), OK, "{}", b.all_messages());
    assert_eq!(b.real(vr::p_B), 8e6);
    assert_eq!(run(&b, 8, 12, -6.0), expected);
    a.free_state(&mut st);
    b.free_state(&mut st_b);
}

#[test]
fn corrupted_truncated_and_foreign_states_are_refused_with_a_clear_log() {
    let fmu = Fmu::load();
    let a = fmu.instantiate("src");
    a.initialize();
    run(&a, 0, 3, 1.0);
    let (_, mut st) = a.get_state();
    let (_, good) = a.serialize(&st);
    a.free_state(&mut st);
    let guid_at = 16;
    let mut flipped = good.clone();
    let n = flipped.len();
    flipped[n - 20] ^= 0x10;
    let mut foreign = good.clone();
    foreign[guid_at + 1] = b'0';
    let mut version = good.clone();
    version[8] = 1; // the previous format version
    let cases: [(&str, Vec<u8>, &str); 6] = [
        ("corrupted", flipped, "checksum"),
        ("truncated", good[..good.len() - 1].to_vec(), "truncated"),
        ("padded", [good.clone(), vec![0]].concat(), "padded"),
        ("header only", good[..12].to_vec(), "truncated"),
        ("other GUID", foreign, "GUID"),
        ("other version", version, "version"),
    ];
    for (what, bytes, part) in cases {
        let b = fmu.instantiate(what);
        let (s, st) = b.deserialize(&bytes);
        assert_eq!(s, ERROR, "{what}");
        assert!(st.0.is_null(), "{what}: a state was created");
        assert!(
            b.logged(&["serialized FMU state refused", part]),
            "{what}: {}",
            b.all_messages()
        );
    }
    // A serialization buffer that is too small.
    let (_, mut st) = a.get_state();
    let mut small = vec![0u8; 10];
    let s = unsafe {
        (a.api().serialize_fmu_state)(
            a.c,
            st.0,
            small.as_mut_ptr() as *mut std::ffi::c_char,
            small.len(),
        )
    };
    assert_eq!(s, ERROR);
    assert!(a.logged(&["10 bytes"]), "{}", a.all_messages());
    a.free_state(&mut st);
}

#[test]
fn after_an_error_a_saved_state_brings_the_instance_back() {
    let fmu = Fmu::load();
    let inst = fmu.instantiate("recover");
    inst.initialize();
    run(&inst, 0, 4, 2.0);
    let (_, mut st) = inst.get_state();
    let expected = run(&inst, 4, 6, 2.0);
    assert_eq!(inst.set_state(&st), OK);
    assert_eq!(inst.do_step(1.0, H), ERROR);
    assert_eq!(inst.do_step(4.0 * H, H), ERROR);
    assert!(
        inst.logged(&["fmi2DoStep called in state Error"]),
        "{}",
        inst.all_messages()
    );
    assert_eq!(inst.set_state(&st), OK, "{}", inst.all_messages());
    assert_eq!(run(&inst, 4, 6, 2.0), expected);
    inst.free_state(&mut st);
}

#[test]
fn interleaved_instances_are_independent() {
    let fmu = Fmu::load();
    let (a, b) = (fmu.instantiate("a"), fmu.instantiate("b"));
    a.initialize();
    b.initialize();
    let mut ra = vec![];
    let mut rb = vec![];
    for k in 0..10 {
        ra.extend(run(&a, 2 * k, 2, 5.0));
        rb.extend(run(&b, 2 * k, 2, -3.0));
    }
    let alone = |u: f64| {
        let i = fmu.instantiate("alone");
        i.initialize();
        run(&i, 0, 20, u)
    };
    assert_eq!(ra, alone(5.0));
    assert_eq!(rb, alone(-3.0));
    assert_ne!(ra, rb);
}

#[test]
fn instances_in_parallel_threads_are_independent() {
    let fmu = Fmu::load();
    let commands = [4.0, -4.0, 8.0, 1.0];
    let alone: Vec<_> = commands
        .iter()
        .map(|u| {
            let i = fmu.instantiate("seq");
            i.initialize();
            run(&i, 0, 15, *u)
        })
        .collect();
    let parallel: Vec<_> = std::thread::scope(|s| {
        let handles: Vec<_> = commands
            .iter()
            .map(|u| {
                let fmu = &fmu;
                s.spawn(move || {
                    let i = fmu.instantiate("par");
                    i.initialize();
                    run(&i, 0, 15, *u)
                })
            })
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    assert_eq!(parallel, alone);
}

#[test]
fn freeing_a_null_fmu_state_is_ignored() {
    let fmu = Fmu::load();
    let inst = fmu.instantiate("free");
    inst.initialize();
    // SAFETY: the FMI call with a NULL pointer and with a pointer to NULL.
    assert_eq!(
        unsafe { (inst.api().free_fmu_state)(inst.c, std::ptr::null_mut()) },
        OK,
        "{}",
        inst.all_messages()
    );
    let mut none: *mut std::ffi::c_void = std::ptr::null_mut();
    assert_eq!(
        unsafe { (inst.api().free_fmu_state)(inst.c, &mut none) },
        OK
    );
    assert_eq!(inst.do_step(0.0, H), OK, "the instance is still usable");
}
