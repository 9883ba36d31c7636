//! Every FMI function with an instance argument, called in every state the FMU can reach,
//! against the FMI 2.0 standard's co-simulation call table (section 4.2.4), encoded here
//! from the standard's text independently of the FMI layer's own table (`fmi2::state_machine`),
//! with the FMU's two documented deviations listed: a call the standard forbids returns
//! fmi2Error with "fmi2X called in state Y" and leaves the instance in Error; a call it
//! allows is not refused for its state.
//!
//! States reached: Instantiated, InitializationMode, StepComplete, StepFailed (a discarded
//! step, reproduced by restoring a saved state), Terminated, Error. StepInProgress and
//! StepCanceled cannot be reached (synchronous slave); Fatal is covered by fmi_panic.rs.

mod common;

use std::ffi::{c_char, c_int, c_void};

use common::importer::*;
use common::standard::allowed;
use fmi2::state_machine::State;
use fmi_import::conformance::table::STANDARD;
use servovalve::variables::vr;

const H: f64 = 1e-4;

/// Brings a fresh instance into `state`. `failed` is a saved state taken in StepFailed.
fn reach(inst: &Instance, state: State, failed: &FmuState) {
    let ok = |s: Status, what: &str| assert!(s == OK, "{what} -> {s}: {}", inst.all_messages());
    match state {
        State::Instantiated => {}
        State::InitializationMode => {
            ok(inst.setup(None, 0.0, None), "setup");
            ok(inst.enter_init(), "enter");
        }
        State::StepComplete => inst.initialize(),
        State::StepFailed => ok(inst.set_state(failed), "set StepFailed state"),
        State::Terminated => {
            inst.initialize();
            ok(inst.terminate(), "terminate");
        }
        State::Error => assert_eq!(inst.do_step(0.0, H), ERROR, "DoStep in Instantiated"),
        other => panic!("{other:?} is not reachable"),
    }
    inst.take_logs();
}

/// Calls function `name` with valid, harmless arguments (empty arrays where it takes
/// arrays); `saved` is a valid FMU state and `bytes` its serialized form.
fn call(inst: &Instance, name: &str, saved: &FmuState, bytes: &[u8]) -> Status {
    let api = inst.api();
    let c = inst.c;
    let (vr0, none): (*const u32, usize) = (std::ptr::null(), 0);
    let mut r = [0.0f64; 1];
    let mut i = [0 as c_int; 1];
    let mut st: Status = 0;
    let mut s_ptr: *const c_char = std::ptr::null();
    let mut new_state: *mut c_void = std::ptr::null_mut();
    let mut size = 0usize;
    let mut buf = vec![0u8; bytes.len()];
    let status = unsafe {
        match name {
            "fmi2SetDebugLogging" => (api.set_debug_logging)(c, 0, 0, std::ptr::null()),
            "fmi2SetupExperiment" => (api.setup_experiment)(c, 0, 0.0, 0.0, 0, 0.0),
            "fmi2EnterInitializationMode" => (api.enter_initialization_mode)(c),
            "fmi2ExitInitializationMode" => (api.exit_initialization_mode)(c),
            "fmi2Terminate" => (api.terminate)(c),
            "fmi2Reset" => (api.reset)(c),
            "fmi2GetReal" => (api.get_real)(c, [vr::p_S].as_ptr(), 1, r.as_mut_ptr()),
            "fmi2GetInteger" => (api.get_integer)(c, [vr::drive_mode].as_ptr(), 1, i.as_mut_ptr()),
            "fmi2GetBoolean" => (api.get_boolean)(c, vr0, none, i.as_mut_ptr()),
            "fmi2GetString" => (api.get_string)(c, vr0, none, &mut s_ptr),
            "fmi2SetReal" => (api.set_real)(c, [vr::p_S].as_ptr(), 1, [2.0e7].as_ptr()),
            "fmi2SetInteger" => (api.set_integer)(c, vr0, none, i.as_ptr()),
            "fmi2SetBoolean" => (api.set_boolean)(c, vr0, none, i.as_ptr()),
            "fmi2SetString" => (api.set_string)(c, vr0, none, std::ptr::null()),
            "fmi2GetFMUstate" => {
                let s = (api.get_fmu_state)(c, &mut new_state);
                if !new_state.is_null() {
                    (api.free_fmu_state)(c, &mut new_state);
                }
                s
            }
            "fmi2SetFMUstate" => (api.set_fmu_state)(c, saved.0),
            "fmi2FreeFMUstate" => (api.free_fmu_state)(c, &mut new_state),
            "fmi2SerializedFMUstateSize" => (api.serialized_fmu_state_size)(c, saved.0, &mut size),
            "fmi2SerializeFMUstate" => {
                (api.serialize_fmu_state)(c, saved.0, buf.as_mut_ptr() as *mut c_char, buf.len())
            }
            "fmi2DeSerializeFMUstate" => {
                let s = (api.deserialize_fmu_state)(
                    c,
                    bytes.as_ptr() as *const c_char,
                    bytes.len(),
                    &mut new_state,
                );
                if !new_state.is_null() {
                    (api.free_fmu_state)(c, &mut new_state);
                }
                s
            }
            "fmi2GetDirectionalDerivative" => (api.get_directional_derivative)(
                c,
                vr0,
                0,
                vr0,
                0,
                std::ptr::null(),
                r.as_mut_ptr(),
            ),
            "fmi2SetRealInputDerivatives" => {
                (api.set_real_input_derivatives)(c, vr0, 0, i.as_ptr(), r.as_ptr())
            }
            "fmi2GetRealOutputDerivatives" => {
                (api.get_real_output_derivatives)(c, vr0, 0, i.as_ptr(), r.as_mut_ptr())
            }
            "fmi2DoStep" => (api.do_step)(c, 0.0, H, 0),
            "fmi2CancelStep" => (api.cancel_step)(c),
            "fmi2GetStatus" => (api.get_status)(c, DO_STEP_STATUS, &mut st),
            "fmi2GetRealStatus" => (api.get_real_status)(c, LAST_SUCCESSFUL_TIME, r.as_mut_ptr()),
            "fmi2GetIntegerStatus" => (api.get_integer_status)(c, DO_STEP_STATUS, i.as_mut_ptr()),
            "fmi2GetBooleanStatus" => (api.get_boolean_status)(c, TERMINATED, i.as_mut_ptr()),
            "fmi2GetStringStatus" => (api.get_string_status)(c, PENDING_STATUS, &mut s_ptr),
            other => panic!("no call for {other}"),
        }
    };
    status
}

/// A saved state in StepFailed: a step discarded because the internal step bound makes it
/// need more steps than the solver's limit.
fn failed_state(fmu: &Fmu) -> FmuState {
    let inst = fmu.instantiate("failing");
    inst.initialize();
    assert_eq!(inst.set_real(&[vr::h_max], &[1e-12]), OK);
    assert_eq!(inst.do_step(0.0, 1e-3), DISCARD, "{}", inst.all_messages());
    let (s, st) = inst.get_state();
    assert_eq!(s, OK);
    // The state outlives the instance that made it (it belongs to the FMU, not to it).
    st
}

#[test]
fn every_function_in_every_reachable_state_follows_the_table() {
    let fmu = Fmu::load();
    let failed = failed_state(&fmu);
    let helper = fmu.instantiate("helper");
    helper.initialize();
    let (_, saved) = helper.get_state();
    let (_, bytes) = helper.serialize(&saved);
    let states = [
        State::Instantiated,
        State::InitializationMode,
        State::StepComplete,
        State::StepFailed,
        State::Terminated,
        State::Error,
    ];
    let no_instance = [
        "fmi2GetTypesPlatform",
        "fmi2GetVersion",
        "fmi2Instantiate",
        "fmi2FreeInstance",
    ];
    let mut checked = 0;
    for (name, _) in STANDARD.iter().filter(|(n, _)| !no_instance.contains(n)) {
        for state in states {
            let inst = fmu.instantiate("table");
            reach(&inst, state, &failed);
            let allowed = allowed(name, state);
            let status = call(&inst, name, &saved, &bytes);
            let refusal = format!("{name} called in state {}", state.name());
            let refused = inst.logged(&[&refusal]);
            if allowed {
                assert!(
                    !refused,
                    "{refusal}: the table allows it\n{}",
                    inst.all_messages()
                );
                assert!(
                    status != FATAL,
                    "{name} in {}: fatal\n{}",
                    state.name(),
                    inst.all_messages()
                );
            } else {
                assert_eq!(status, ERROR, "{refusal}: must be fmi2Error");
                assert!(refused, "{refusal}: no such log\n{}", inst.all_messages());
                // The instance is now in Error: a step is refused as such.
                assert_eq!(inst.do_step(0.0, H), ERROR);
                if state != State::Error {
                    assert!(
                        inst.logged(&["fmi2DoStep called in state Error"]),
                        "{}",
                        inst.all_messages()
                    );
                }
            }
            checked += 1;
        }
    }
    assert_eq!(checked, 30 * states.len());
    // And the FMI layer's own table says the same everywhere (it is what the exports use).
    for row in fmi2::state_machine::TABLE.iter() {
        for s in State::ALL {
            assert_eq!(
                row.call.allowed_in(s),
                allowed(row.name, s),
                "{} in {}",
                row.name,
                s.name()
            );
        }
    }
    let mut failed = failed;
    let mut saved = saved;
    helper.free_state(&mut saved);
    helper.free_state(&mut failed);
}

#[test]
fn allowed_calls_give_the_status_the_standard_asks_for() {
    let fmu = Fmu::load();
    let inst = fmu.instantiate("status");
    inst.initialize();
    // Status queries: no asynchronous step, so fmi2Discard except where there is an answer.
    assert_eq!(inst.status(DO_STEP_STATUS).0, DISCARD);
    assert_eq!(inst.real_status(LAST_SUCCESSFUL_TIME), (OK, 0.0));
    assert_eq!(inst.boolean_status(TERMINATED), (OK, 0));
    assert_eq!(inst.real_status(TERMINATED).0, DISCARD);
    assert_eq!(inst.do_step(0.0, H), OK);
    assert_eq!(inst.real_status(LAST_SUCCESSFUL_TIME), (OK, H));
    // An fmi2StatusKind outside the enumeration is an error.
    assert_eq!(inst.status(17).0, ERROR);
    assert!(
        inst.logged(&["17 is not an fmi2StatusKind"]),
        "{}",
        inst.all_messages()
    );
    // Null pointers with a non-zero count are refused, not dereferenced.
    let inst = fmu.instantiate("nulls");
    inst.initialize();
    let s = unsafe { (inst.api().get_real)(inst.c, std::ptr::null(), 3, std::ptr::null_mut()) };
    assert_eq!(s, ERROR);
    assert!(
        inst.logged(&["vr is NULL with 3 elements"]),
        "{}",
        inst.all_messages()
    );
    // A NULL instance is refused quietly (there is no logger to tell).
    assert_eq!(
        unsafe { (inst.api().do_step)(std::ptr::null_mut(), 0.0, H, 0) },
        ERROR
    );
    unsafe { (inst.api().free_instance)(std::ptr::null_mut()) };
}
