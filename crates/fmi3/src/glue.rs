//! The generic bodies of the FMI 3.0 common and Co-Simulation functions, over an FMI 2.0
//! [`Slave`] (the project's FMUs: [`fmi2::Store`]).
//!
//! [`crate::export_fmi3!`] exports each as a one-line `#[no_mangle]` adapter. The pattern is
//! fmi2's ([`fmi2::glue`], whose pointer, slice and FMU-state helpers are used here): each
//! body checks its pointers and counts and runs [`run`]: the FMI 3.0 call table
//! ([`crate::state_machine`]), then the slave's safe code, all inside `catch_unwind`:
//! an `Err` is logged ("fmi3X: ...") and returned as `fmi3Error` (instance in `Error`), a
//! warning or discard is logged with its reason, a panic becomes `fmi3Fatal` (instance in
//! `Fatal`: only `fmi3FreeInstance` is accepted then) and never crosses the C boundary.
//!
//! What FMI 3.0 changes against 2.0, and how it maps onto the slave:
//! - `fmi3EnterInitializationMode` carries the experiment (FMI 2.0's
//!   `fmi2SetupExperiment`); `fmi3ExitInitializationMode` leads to Step Mode;
//! - the instantiation token is FMI 2.0's GUID; `resourcePath` is a native path, not a URI;
//!   `eventModeUsed` must be false and no intermediate variables may be required (the
//!   FMU declares `hasEventMode = false` and no intermediate update);
//! - values are typed `Float64`, `Int32`, `Boolean` (FMI 2.0's Real, Integer, Boolean);
//!   every variable is a scalar, so `nValues` must equal `nvr`; the independent variable
//!   `time` (value reference [`crate::md::TIME_VR`]) reads the instance's time;
//! - `fmi3DoStep` returns `eventHandlingNeeded = terminateSimulation = earlyReturn = false`
//!   and `lastSuccessfulTime`; a discarded step leaves the instance in Step Mode at its
//!   last successful time (FMI 3.0 has no StepFailed state);
//! - input derivatives do not exist in FMI 3.0 Co-Simulation: inputs are held over a step.
//!
//! Test hook: as fmi2's (debug builds, or the feature `fmi-test-hooks`), with the FMI 3.0
//! function's name in the slave's `TEST_PANIC_ENV`.

use std::ffi::{c_char, CStr};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::PathBuf;

use fmi2::glue::{out_arg, panic_text, slice_in, slice_out, state_arg, store_state, str_arg};
use fmi2::log::{Category, CATEGORIES};
use fmi2::{Done, Experiment, FmiError, Slave};

use crate::ffi::*;
use crate::log::Logger;
use crate::md::TIME_VR;
use crate::state_machine::{Call, State};

/// What one FMI 3.0 instance is, behind the `fmi3Instance` pointer.
pub struct Instance<S: Slave> {
    state: State,
    logger: Logger,
    logging_on_at_instantiation: bool,
    slave: S,
    /// The start time of fmi3EnterInitializationMode: the value of `time` in
    /// Initialization Mode (the model is built at it only when initialization needs it).
    start_time: f64,
    /// Test builds only: the function that must panic.
    #[cfg(any(debug_assertions, feature = "fmi-test-hooks"))]
    panic_in: Option<String>,
}

type Outcome = Result<Done, FmiError>;

/// The table check, the body, and the status and next state of its outcome.
fn guarded<S: Slave>(
    inst: &mut Instance<S>,
    call: Call,
    body: impl FnOnce(&mut Instance<S>) -> Outcome,
) -> fmi3Status {
    if !call.allowed_in(inst.state) {
        inst.logger.log(
            fmi3Error,
            Category::StatusError,
            &format!("{} called in state {}", call.name(), inst.state.name()),
        );
        if inst.state != State::Fatal {
            inst.state = State::Error;
        }
        return fmi3Error;
    }
    inst.logger.log(fmi3OK, Category::FmiCalls, call.name());
    #[cfg(any(debug_assertions, feature = "fmi-test-hooks"))]
    if inst.panic_in.as_deref() == Some(call.name()) {
        panic!("test hook: {} was asked to panic", call.name());
    }
    match body(inst) {
        Ok(Done::Ok) => {
            inst.state = call.next_state(inst.state);
            fmi3OK
        }
        Ok(Done::Warning(msg)) => {
            let text = format!("{}: {msg}", call.name());
            inst.logger.log(fmi3Warning, Category::StatusWarning, &text);
            inst.state = call.next_state(inst.state);
            fmi3Warning
        }
        Ok(Done::Discard(msg)) => {
            let text = format!("{}: {msg}", call.name());
            inst.logger.log(fmi3Discard, Category::StatusDiscard, &text);
            fmi3Discard
        }
        Err(FmiError(msg)) => {
            let text = format!("{}: {msg}", call.name());
            inst.logger.log(fmi3Error, Category::StatusError, &text);
            inst.state = State::Error;
            fmi3Error
        }
    }
}

/// Runs `body` for the instance `c`: the whole of [`guarded`] under `catch_unwind`.
///
/// # Safety
/// `c` is null or a live pointer returned by [`instantiate_co_simulation`] for the same `S`.
pub unsafe fn run<S: Slave>(
    c: fmi3Instance,
    call: Call,
    body: impl FnOnce(&mut Instance<S>) -> Outcome,
) -> fmi3Status {
    if c.is_null() {
        return fmi3Error;
    }
    // SAFETY: the caller's contract.
    let inst = unsafe { &mut *(c as *mut Instance<S>) };
    match catch_unwind(AssertUnwindSafe(|| guarded(inst, call, body))) {
        Ok(status) => status,
        Err(p) => {
            let msg = format!(
                "{}: internal error (panic): {}; the instance cannot be used any more",
                call.name(),
                panic_text(&*p)
            );
            inst.state = State::Fatal;
            let _ = catch_unwind(AssertUnwindSafe(|| {
                inst.logger.log(fmi3Fatal, Category::StatusFatal, &msg)
            }));
            fmi3Fatal
        }
    }
}

/// `nValues` against `nvr`: every variable of the project's FMUs is a scalar.
fn scalars(nvr: usize, n_values: usize) -> Result<(), FmiError> {
    if n_values != nvr {
        return Err(FmiError(format!(
            "nValues = {n_values} with nvr = {nvr}: every variable of this FMU is a scalar, so the two must be equal"
        )));
    }
    Ok(())
}

// ---- Inquiry and logging ------------------------------------------------------------

/// "3.0".
pub fn version() -> *const c_char {
    c"3.0".as_ptr()
}

/// # Safety
/// `c` from [`instantiate_co_simulation`]; `categories` holds `n` C strings.
pub unsafe fn set_debug_logging<S: Slave>(
    c: fmi3Instance,
    logging_on: fmi3Boolean,
    n: usize,
    categories: *const fmi3String,
) -> fmi3Status {
    unsafe {
        run::<S>(c, Call::SetDebugLogging, |inst| {
            let ptrs = slice_in(categories, n, "categories")?;
            let names = ptrs
                .iter()
                .map(|p| str_arg(*p, "a category"))
                .collect::<Result<Vec<_>, _>>()?;
            let unknown = inst.logger.set_debug_logging(logging_on, &names);
            if unknown.is_empty() {
                return Ok(Done::Ok);
            }
            let names: Vec<String> = unknown.iter().map(|u| format!("\"{u}\"")).collect();
            Ok(Done::Warning(format!(
                "unknown log categor{} {} ignored (known: {})",
                if unknown.len() == 1 { "y" } else { "ies" },
                names.join(", "),
                CATEGORIES.join(", ")
            )))
        })
    }
}

// ---- Life cycle ---------------------------------------------------------------------

/// The resource folder from `resourcePath` (FMI 3.0: a native absolute path). The
/// project's FMUs read no resources: a path that is not UTF-8 is reported and ignored.
///
/// # Safety
/// `path` is null or NUL-terminated.
unsafe fn resources(path: fmi3String, logger: &Logger) -> Option<PathBuf> {
    if path.is_null() {
        return None;
    }
    // SAFETY: non-null, NUL-terminated.
    let raw = unsafe { CStr::from_ptr(path) };
    match raw.to_str() {
        Ok(p) => Some(PathBuf::from(p)),
        Err(_) => {
            let shown = fmi2::uri::escape_controls(&raw.to_string_lossy());
            let msg = format!("fmi3InstantiateCoSimulation: resourcePath \"{shown}\" ignored (not UTF-8); this FMU needs no resources");
            logger.log(fmi3Warning, Category::StatusWarning, &msg);
            None
        }
    }
}

/// Creates a Co-Simulation instance; NULL (with a log, when there is a callback) if the
/// arguments are wrong: wrong instantiation token, empty name, Event Mode asked for,
/// intermediate variables required.
///
/// # Safety
/// String arguments are null or NUL-terminated; `required` holds `n_required` elements.
#[allow(clippy::too_many_arguments)]
pub unsafe fn instantiate_co_simulation<S: Slave>(
    instance_name: fmi3String,
    token: fmi3String,
    resource_path: fmi3String,
    logging_on: fmi3Boolean,
    event_mode_used: fmi3Boolean,
    required: *const fmi3ValueReference,
    n_required: usize,
    environment: fmi3InstanceEnvironment,
    log_message: fmi3LogMessageCallback,
) -> fmi3Instance {
    let made = catch_unwind(AssertUnwindSafe(|| {
        let logger = Logger::new(log_message, environment, logging_on);
        let slave = (|| -> Result<S, FmiError> {
            // SAFETY: null or NUL-terminated.
            let name = unsafe { str_arg(instance_name, "instanceName") }?;
            if name.trim().is_empty() {
                return Err(FmiError("instanceName is empty".into()));
            }
            // SAFETY: null or NUL-terminated.
            let token = unsafe { str_arg(token, "instantiationToken") }?;
            if token != S::GUID {
                return Err(FmiError(format!(
                    "instantiationToken {token} does not match this FMU's {}",
                    S::GUID
                )));
            }
            if event_mode_used {
                return Err(FmiError(
                    "eventModeUsed = true, but this FMU has no Event Mode (hasEventMode = false)"
                        .into(),
                ));
            }
            // SAFETY: the caller's contract for the length.
            let required =
                unsafe { slice_in(required, n_required, "requiredIntermediateVariables") }?;
            if let Some(r) = required.first() {
                return Err(FmiError(format!(
                    "requiredIntermediateVariables lists value reference {r}, but no variable of this FMU has intermediateUpdate = true"
                )));
            }
            // SAFETY: null or NUL-terminated.
            S::instantiate(unsafe { resources(resource_path, &logger) })
        })();
        let slave = match slave {
            Ok(s) => s,
            Err(FmiError(msg)) => {
                let text = format!("fmi3InstantiateCoSimulation: {msg}");
                logger.log(fmi3Error, Category::StatusError, &text);
                return None;
            }
        };
        let shown = match slave.resources() {
            Some(p) => format!(
                "resources at {}",
                fmi2::uri::escape_controls(&p.to_string_lossy())
            ),
            None => "no resource path".into(),
        };
        logger.log(
            fmi3OK,
            Category::Events,
            &format!("fmi3InstantiateCoSimulation: instance created, {shown}"),
        );
        Some(Instance {
            state: State::Instantiated,
            logger,
            logging_on_at_instantiation: logging_on,
            slave,
            start_time: 0.0,
            #[cfg(any(debug_assertions, feature = "fmi-test-hooks"))]
            panic_in: std::env::var(S::TEST_PANIC_ENV).ok(),
        })
    }));
    match made {
        Ok(Some(inst)) => Box::into_raw(Box::new(inst)) as fmi3Instance,
        Ok(None) | Err(_) => std::ptr::null_mut(),
    }
}

/// The interface types this FMU does not declare (Model Exchange, Scheduled Execution):
/// NULL, with the reason given to the importer's callback.
pub fn instantiate_unsupported(
    call: Call,
    interface: &str,
    environment: fmi3InstanceEnvironment,
    log_message: fmi3LogMessageCallback,
) -> fmi3Instance {
    let _ = catch_unwind(AssertUnwindSafe(|| {
        let logger = Logger::new(log_message, environment, false);
        let text = format!(
            "{}: this FMU supports Co-Simulation only, not {interface} (modelDescription.xml declares <CoSimulation> only)",
            call.name()
        );
        logger.log(fmi3Error, Category::StatusError, &text);
    }));
    std::ptr::null_mut()
}

/// Releases the instance (null: nothing happens).
///
/// # Safety
/// `c` is null or from [`instantiate_co_simulation`], and not used after this call.
pub unsafe fn free_instance<S: Slave>(c: fmi3Instance) {
    if c.is_null() {
        return;
    }
    let _ = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: from Box::into_raw in `instantiate_co_simulation`; not used again.
        drop(unsafe { Box::from_raw(c as *mut Instance<S>) });
    }));
}

/// The experiment (FMI 2.0's fmi2SetupExperiment), then Initialization Mode.
///
/// # Safety
/// `c` from [`instantiate_co_simulation`].
pub unsafe fn enter_initialization_mode<S: Slave>(
    c: fmi3Instance,
    tolerance_defined: fmi3Boolean,
    tolerance: fmi3Float64,
    start_time: fmi3Float64,
    stop_time_defined: fmi3Boolean,
    stop_time: fmi3Float64,
) -> fmi3Status {
    unsafe {
        run::<S>(c, Call::EnterInitializationMode, |inst| {
            let tol = tolerance_defined.then_some(tolerance);
            let stop = stop_time_defined.then_some(stop_time);
            let set_up = inst
                .slave
                .setup_experiment(Experiment::checked(tol, start_time, stop)?)?;
            let entered = inst.slave.enter_initialization()?;
            inst.start_time = start_time;
            Ok(if matches!(set_up, Done::Warning(_)) {
                set_up
            } else {
                entered
            })
        })
    }
}

/// # Safety
/// `c` from [`instantiate_co_simulation`].
pub unsafe fn exit_initialization_mode<S: Slave>(c: fmi3Instance) -> fmi3Status {
    unsafe {
        run::<S>(c, Call::ExitInitializationMode, |inst| {
            let done = inst.slave.exit_initialization()?;
            let text = format!("initialized, t = {} s; Step Mode", inst.slave.time());
            inst.logger.log(fmi3OK, Category::Events, &text);
            Ok(done)
        })
    }
}

/// # Safety
/// `c` from [`instantiate_co_simulation`].
pub unsafe fn terminate<S: Slave>(c: fmi3Instance) -> fmi3Status {
    unsafe {
        run::<S>(c, Call::Terminate, |inst| {
            let text = inst.slave.terminate();
            inst.logger.log(fmi3OK, Category::Events, &text);
            Ok(Done::Ok)
        })
    }
}

/// Back to the state of a freshly instantiated instance (same callback, resource path and
/// logging switches as at instantiation).
///
/// # Safety
/// `c` from [`instantiate_co_simulation`].
pub unsafe fn reset<S: Slave>(c: fmi3Instance) -> fmi3Status {
    unsafe {
        run::<S>(c, Call::Reset, |inst| {
            inst.slave = S::instantiate(inst.slave.resources())?;
            inst.start_time = 0.0;
            let on = inst.logging_on_at_instantiation;
            inst.logger.set_debug_logging(on, &[]);
            inst.logger.log(fmi3OK, Category::Events, "reset");
            Ok(Done::Ok)
        })
    }
}

// ---- Variable access ----------------------------------------------------------------

/// Float64 (FMI 2.0 Real) values; the independent variable `time` is the instance's time.
///
/// # Safety
/// `c` from [`instantiate_co_simulation`]; `vr` holds `nvr`, `values` `n_values` elements.
pub unsafe fn get_float64<S: Slave>(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    values: *mut fmi3Float64,
    n_values: usize,
) -> fmi3Status {
    unsafe {
        run::<S>(c, Call::GetFloat64, |inst| {
            scalars(nvr, n_values)?;
            let (vrs, out) = (slice_in(vr, nvr, "vr")?, slice_out(values, nvr, "values")?);
            let state = inst.state.as_fmi2();
            if !vrs.contains(&TIME_VR) {
                inst.slave.get_real(state, vrs, out)?;
                return Ok(Done::Ok);
            }
            // In Initialization Mode the time is the start time, afterwards the instance's.
            let now = if inst.state == State::InitializationMode {
                inst.start_time
            } else {
                inst.slave.time()
            };
            for (r, o) in vrs.iter().zip(out.iter_mut()) {
                if *r == TIME_VR {
                    *o = now;
                } else {
                    inst.slave
                        .get_real(state, std::slice::from_ref(r), std::slice::from_mut(o))?;
                }
            }
            Ok(Done::Ok)
        })
    }
}

/// # Safety
/// As [`get_float64`].
pub unsafe fn set_float64<S: Slave>(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    values: *const fmi3Float64,
    n_values: usize,
) -> fmi3Status {
    unsafe {
        run::<S>(c, Call::SetFloat64, |inst| {
            scalars(nvr, n_values)?;
            let (vrs, vals) = (slice_in(vr, nvr, "vr")?, slice_in(values, nvr, "values")?);
            if vrs.contains(&TIME_VR) {
                return Err(FmiError(format!(
                    "time (value reference {TIME_VR}) is the independent variable: it cannot be set (the time advances with fmi3DoStep)"
                )));
            }
            inst.slave.set_real(inst.state.as_fmi2(), vrs, vals)
        })
    }
}

/// Int32 (FMI 2.0 Integer) values.
///
/// # Safety
/// As [`get_float64`].
pub unsafe fn get_int32<S: Slave>(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    values: *mut fmi3Int32,
    n_values: usize,
) -> fmi3Status {
    unsafe {
        run::<S>(c, Call::GetInt32, |inst| {
            scalars(nvr, n_values)?;
            let (vrs, out) = (slice_in(vr, nvr, "vr")?, slice_out(values, nvr, "values")?);
            inst.slave.get_integer(inst.state.as_fmi2(), vrs, out)?;
            Ok(Done::Ok)
        })
    }
}

/// # Safety
/// As [`get_float64`].
pub unsafe fn set_int32<S: Slave>(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    values: *const fmi3Int32,
    n_values: usize,
) -> fmi3Status {
    unsafe {
        run::<S>(c, Call::SetInt32, |inst| {
            scalars(nvr, n_values)?;
            let (vrs, vals) = (slice_in(vr, nvr, "vr")?, slice_in(values, nvr, "values")?);
            inst.slave.set_integer(inst.state.as_fmi2(), vrs, vals)
        })
    }
}

/// # Safety
/// As [`get_float64`].
pub unsafe fn get_boolean<S: Slave>(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    values: *mut fmi3Boolean,
    n_values: usize,
) -> fmi3Status {
    unsafe {
        run::<S>(c, Call::GetBoolean, |inst| {
            scalars(nvr, n_values)?;
            let (vrs, out) = (slice_in(vr, nvr, "vr")?, slice_out(values, nvr, "values")?);
            inst.slave.get_boolean(inst.state.as_fmi2(), vrs, out)?;
            Ok(Done::Ok)
        })
    }
}

/// # Safety
/// As [`get_float64`].
pub unsafe fn set_boolean<S: Slave>(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    values: *const fmi3Boolean,
    n_values: usize,
) -> fmi3Status {
    unsafe {
        run::<S>(c, Call::SetBoolean, |inst| {
            scalars(nvr, n_values)?;
            let (vrs, vals) = (slice_in(vr, nvr, "vr")?, slice_in(values, nvr, "values")?);
            inst.slave.set_boolean(inst.state.as_fmi2(), vrs, vals)
        })
    }
}

/// A type of which the FMU has no variable (String: the slave names the value
/// reference; Float32, the other integer types, Binary, Clock): no value reference is
/// valid, an empty call is.
///
/// # Safety
/// `c` from [`instantiate_co_simulation`]; `vr` holds `nvr` elements.
pub unsafe fn absent_type<S: Slave>(
    c: fmi3Instance,
    call: Call,
    vr: *const fmi3ValueReference,
    nvr: usize,
) -> fmi3Status {
    unsafe {
        run::<S>(c, call, |inst| {
            let vrs = slice_in(vr, nvr, "vr")?;
            let Some(r) = vrs.first() else {
                return Ok(Done::Ok);
            };
            if matches!(call, Call::GetString | Call::SetString) {
                return Err(inst.slave.string_variable(*r));
            }
            let ty = call
                .name()
                .trim_start_matches("fmi3Get")
                .trim_start_matches("fmi3Set");
            Err(FmiError(format!(
                "value reference {r}: this FMU has no {ty} variable (its variables are Float64, Int32 and Boolean)"
            )))
        })
    }
}

// ---- FMU states ---------------------------------------------------------------------

/// # Safety
/// `c` from [`instantiate_co_simulation`]; `state` valid, `*state` NULL or a live FMU state.
pub unsafe fn get_fmu_state<S: Slave>(c: fmi3Instance, state: *mut fmi3FMUState) -> fmi3Status {
    unsafe {
        run::<S>(c, Call::GetFMUState, |inst| {
            let slot = out_arg(state, "FMUState")?;
            store_state(slot, inst.slave.snapshot(inst.state.as_fmi2()));
            let text = format!("FMU state saved at t = {} s", inst.slave.time());
            inst.logger.log(fmi3OK, Category::Events, &text);
            Ok(Done::Ok)
        })
    }
}

/// # Safety
/// `c` from [`instantiate_co_simulation`]; `state` a live FMU state.
pub unsafe fn set_fmu_state<S: Slave>(c: fmi3Instance, state: fmi3FMUState) -> fmi3Status {
    unsafe {
        run::<S>(c, Call::SetFMUState, |inst| {
            let snap = state_arg::<S::Snapshot>(state)?;
            inst.state = State::from_fmi2(inst.slave.restore(snap)?);
            let text = format!(
                "FMU state restored: t = {} s, state {}",
                inst.slave.time(),
                inst.state.name()
            );
            inst.logger.log(fmi3OK, Category::Events, &text);
            Ok(Done::Ok)
        })
    }
}

/// Frees `*state` and sets it to NULL (a NULL `*state` is ignored).
///
/// # Safety
/// `c` from [`instantiate_co_simulation`]; `state` valid, `*state` NULL or a live FMU state.
pub unsafe fn free_fmu_state<S: Slave>(c: fmi3Instance, state: *mut fmi3FMUState) -> fmi3Status {
    unsafe {
        run::<S>(c, Call::FreeFMUState, |_| {
            let Some(slot) = state.as_mut() else {
                return Ok(Done::Ok);
            };
            if !slot.is_null() {
                // SAFETY: from Box::into_raw in `store_state`, not freed yet by contract.
                drop(Box::from_raw(*slot as *mut S::Snapshot));
                *slot = std::ptr::null_mut();
            }
            Ok(Done::Ok)
        })
    }
}

/// # Safety
/// `c` from [`instantiate_co_simulation`]; `state` a live FMU state; `size` valid.
pub unsafe fn serialized_fmu_state_size<S: Slave>(
    c: fmi3Instance,
    state: fmi3FMUState,
    size: *mut usize,
) -> fmi3Status {
    unsafe {
        run::<S>(c, Call::SerializedFMUStateSize, |_| {
            let snap = state_arg::<S::Snapshot>(state)?;
            *out_arg(size, "size")? = S::serialize(snap).len();
            Ok(Done::Ok)
        })
    }
}

/// # Safety
/// `c` from [`instantiate_co_simulation`]; `state` a live FMU state; `bytes` holds `size`.
pub unsafe fn serialize_fmu_state<S: Slave>(
    c: fmi3Instance,
    state: fmi3FMUState,
    bytes: *mut fmi3Byte,
    size: usize,
) -> fmi3Status {
    unsafe {
        run::<S>(c, Call::SerializeFMUState, |_| {
            let data = S::serialize(state_arg::<S::Snapshot>(state)?);
            if size < data.len() {
                return Err(FmiError(format!(
                    "the buffer has {size} bytes, the state needs {} (fmi3SerializedFMUStateSize)",
                    data.len()
                )));
            }
            slice_out(bytes, data.len(), "serializedState")?.copy_from_slice(&data);
            Ok(Done::Ok)
        })
    }
}

/// # Safety
/// `c` from [`instantiate_co_simulation`]; `bytes` holds `size` bytes; `state` valid,
/// `*state` NULL or a live FMU state.
pub unsafe fn deserialize_fmu_state<S: Slave>(
    c: fmi3Instance,
    bytes: *const fmi3Byte,
    size: usize,
    state: *mut fmi3FMUState,
) -> fmi3Status {
    unsafe {
        run::<S>(c, Call::DeserializeFMUState, |_| {
            let data = slice_in(bytes, size, "serializedState")?;
            let slot = out_arg(state, "FMUState")?;
            let snap = S::deserialize(data)
                .map_err(|e| FmiError(format!("serialized FMU state refused: {e}")))?;
            store_state(slot, snap);
            Ok(Done::Ok)
        })
    }
}

// ---- Derivatives --------------------------------------------------------------------

/// The outputs' derivatives along a direction of the inputs (the slave's rules: unknowns
/// are outputs, knowns inputs, the state held).
///
/// # Safety
/// `c` from [`instantiate_co_simulation`]; the arrays hold the stated numbers of elements.
#[allow(clippy::too_many_arguments)]
pub unsafe fn get_directional_derivative<S: Slave>(
    c: fmi3Instance,
    unknowns: *const fmi3ValueReference,
    n_unknowns: usize,
    knowns: *const fmi3ValueReference,
    n_knowns: usize,
    seed: *const fmi3Float64,
    n_seed: usize,
    sensitivity: *mut fmi3Float64,
    n_sensitivity: usize,
) -> fmi3Status {
    unsafe {
        run::<S>(c, Call::GetDirectionalDerivative, |inst| {
            if n_seed != n_knowns || n_sensitivity != n_unknowns {
                return Err(FmiError(format!(
                    "nSeed = {n_seed} with nKnowns = {n_knowns}, nSensitivity = {n_sensitivity} with nUnknowns = {n_unknowns}: every variable of this FMU is a scalar, so each pair must be equal"
                )));
            }
            let unknown = slice_in(unknowns, n_unknowns, "unknowns")?;
            let known = slice_in(knowns, n_knowns, "knowns")?;
            let dk = slice_in(seed, n_seed, "seed")?;
            let du = slice_out(sensitivity, n_sensitivity, "sensitivity")?;
            inst.slave
                .directional_derivative(inst.state.as_fmi2(), unknown, known, dk, du)
        })
    }
}

// ---- What the FMU does not support ----------------------------------------------------

/// Why `call` is not supported by the project's FMUs.
pub fn why_unsupported(call: Call) -> &'static str {
    match call {
        Call::EnterEventMode | Call::EvaluateDiscreteStates | Call::UpdateDiscreteStates => {
            "this FMU has no Event Mode (hasEventMode = false; instantiated with eventModeUsed = false)"
        }
        Call::EnterConfigurationMode | Call::ExitConfigurationMode => {
            "this FMU has no structural parameters, so no Configuration Mode"
        }
        Call::GetNumberOfVariableDependencies | Call::GetVariableDependencies => {
            "variable dependencies are not given at run time (providesPerElementDependencies = false); modelDescription.xml's ModelStructure lists them"
        }
        Call::GetAdjointDerivative => {
            "adjoint derivatives are not provided (providesAdjointDerivatives = false); fmi3GetDirectionalDerivative is"
        }
        Call::GetOutputDerivatives => {
            "output derivatives are not provided (maxOutputDerivativeOrder = 0)"
        }
        Call::GetIntervalDecimal
        | Call::GetIntervalFraction
        | Call::GetShiftDecimal
        | Call::GetShiftFraction
        | Call::SetIntervalDecimal
        | Call::SetIntervalFraction
        | Call::SetShiftDecimal
        | Call::SetShiftFraction
        | Call::GetClock
        | Call::SetClock => "this FMU has no clocks",
        Call::EnterContinuousTimeMode
        | Call::CompletedIntegratorStep
        | Call::SetTime
        | Call::SetContinuousStates
        | Call::GetContinuousStateDerivatives
        | Call::GetEventIndicators
        | Call::GetContinuousStates
        | Call::GetNominalsOfContinuousStates
        | Call::GetNumberOfEventIndicators
        | Call::GetNumberOfContinuousStates => {
            "a Model Exchange function: this FMU supports Co-Simulation only"
        }
        Call::ActivateModelPartition => {
            "a Scheduled Execution function: this FMU supports Co-Simulation only"
        }
        _ => "not supported by this FMU",
    }
}

/// A function the FMU does not support: fmi3Error with the reason in the log (after the
/// call table's check, so a call in a wrong state is refused for that).
///
/// # Safety
/// `c` from [`instantiate_co_simulation`].
pub unsafe fn unsupported<S: Slave>(c: fmi3Instance, call: Call) -> fmi3Status {
    unsafe { run::<S>(c, call, |_| Err(FmiError(why_unsupported(call).into()))) }
}

// ---- Stepping -----------------------------------------------------------------------

/// Advances from `t` (the current time) by `h`, the inputs held. The out-arguments are set
/// whatever the outcome (when non-null): no event, no termination, no early return, and
/// the last successful time (after a discarded step the time the instance reached).
///
/// # Safety
/// `c` from [`instantiate_co_simulation`]; the out-pointers valid for writes.
#[allow(clippy::too_many_arguments)]
pub unsafe fn do_step<S: Slave>(
    c: fmi3Instance,
    t: fmi3Float64,
    h: fmi3Float64,
    event_handling_needed: *mut fmi3Boolean,
    terminate_simulation: *mut fmi3Boolean,
    early_return: *mut fmi3Boolean,
    last_successful_time: *mut fmi3Float64,
) -> fmi3Status {
    unsafe {
        run::<S>(c, Call::DoStep, |inst| {
            let event = out_arg(event_handling_needed, "eventHandlingNeeded")?;
            let terminate = out_arg(terminate_simulation, "terminateSimulation")?;
            let early = out_arg(early_return, "earlyReturn")?;
            let last = out_arg(last_successful_time, "lastSuccessfulTime")?;
            let done = inst.slave.do_step(t, h);
            (*event, *terminate, *early) = (false, false, false);
            *last = inst.slave.last_successful_time();
            let done = done?;
            if !matches!(done, Done::Discard(_)) && inst.logger.is_enabled(Category::Solver) {
                let text = inst.slave.step_log();
                inst.logger.log(fmi3OK, Category::Solver, &text);
            }
            Ok(done)
        })
    }
}
