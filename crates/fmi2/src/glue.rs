//! The generic bodies of the 34 FMI 2.0 co-simulation functions, over a [`Slave`].
//!
//! [`crate::export_fmi2!`] exports each as a one-line `#[no_mangle]` adapter. Each body
//! checks its pointers and counts, turns them into Rust values and slices, and runs
//! [`run`]: the call table, then the slave's safe code, all inside `catch_unwind`:
//! - an error (`Err`) is logged ("fmi2X: ...") and returned as `fmi2Error`; the instance
//!   goes to the state `Error`;
//! - a warning or a discard is logged with its reason and returned as such;
//! - a panic never crosses the C boundary: it is logged with status `fmi2Fatal`, the
//!   instance goes to `Fatal` (only `fmi2FreeInstance` is accepted then) and `fmi2Fatal`
//!   is returned.
//!
//! An `fmi2Component` is a `Box<Component<S>>` and an `fmi2FMUstate` a
//! `Box<S::Snapshot>`, both handed out with `Box::into_raw`. The functions are `unsafe`:
//! their contract is the standard's (valid pointers from this FMU, arrays of the stated
//! length, one thread per instance at a time); what can be checked (null pointers, counts)
//! is checked.
//!
//! Test hook (debug builds, or the cargo feature `fmi-test-hooks`; compiled out of the
//! release build without that feature, which is how the FMUs are shipped): if the
//! environment variable [`Slave::TEST_PANIC_ENV`] names an FMI function (e.g.
//! `fmi2DoStep`) when an instance is created, that function panics inside its body for that
//! instance (the FMU's tests/fmi_panic.rs shows that the panic becomes `fmi2Fatal`).

use std::ffi::{c_char, CStr};
use std::panic::{catch_unwind, AssertUnwindSafe};

use crate::ffi::{self, *};
use crate::log::{Category, Logger, CATEGORIES};
use crate::slave::{Done, Experiment, FmiError, Slave};
use crate::state_machine::{Call, State};
use crate::uri;

/// What one FMI instance is, behind the `fmi2Component` pointer.
pub struct Component<S: Slave> {
    state: State,
    /// Instantiated as `fmi2ModelExchange` (else co-simulation).
    model_exchange: bool,
    logger: Logger,
    logging_on_at_instantiation: bool,
    slave: S,
    /// Test builds only: the function that must panic (see the module documentation).
    #[cfg(any(debug_assertions, feature = "fmi-test-hooks"))]
    panic_in: Option<String>,
}

type Outcome = Result<Done, FmiError>;

/// The text of a panic payload.
pub fn panic_text(p: &(dyn std::any::Any + Send)) -> String {
    if let Some(s) = p.downcast_ref::<&str>() {
        s.to_string()
    } else if let Some(s) = p.downcast_ref::<String>() {
        s.clone()
    } else {
        "(no message)".into()
    }
}

/// The table check, the body, and the status and next state of its outcome (everything
/// [`run`] guards).
fn guarded<S: Slave>(
    comp: &mut Component<S>,
    call: Call,
    body: impl FnOnce(&mut Component<S>) -> Outcome,
) -> fmi2Status {
    let wrong_interface = if comp.model_exchange {
        call.is_co_simulation_only()
            .then_some("a co-simulation function, and this is a Model Exchange instance")
    } else {
        call.is_model_exchange_only().then_some(if S::supports_model_exchange() {
            "a Model Exchange function, and this is a co-simulation instance"
        } else {
            "a Model Exchange function, and this FMU supports co-simulation only (its model description declares no <ModelExchange>)"
        })
    };
    if let Some(why) = wrong_interface {
        // Refused whatever the state, as the table refuses a call (the same consequence).
        comp.logger.log(
            fmi2Error,
            Category::StatusError,
            &format!("{} refused: {why}", call.name()),
        );
        if comp.state != State::Fatal {
            comp.state = State::Error;
        }
        return fmi2Error;
    }
    if !call.allowed_in(comp.state) {
        comp.logger.log(
            fmi2Error,
            Category::StatusError,
            &format!("{} called in state {}", call.name(), comp.state.name()),
        );
        if comp.state != State::Fatal {
            comp.state = State::Error;
        }
        return fmi2Error;
    }
    comp.logger.log(fmi2OK, Category::FmiCalls, call.name());
    #[cfg(any(debug_assertions, feature = "fmi-test-hooks"))]
    if comp.panic_in.as_deref() == Some(call.name()) {
        panic!("test hook: {} was asked to panic", call.name());
    }
    match body(comp) {
        Ok(Done::Ok) => {
            comp.state = call.next_state_of(comp.state, comp.model_exchange);
            fmi2OK
        }
        Ok(Done::Warning(msg)) => {
            let text = format!("{}: {msg}", call.name());
            comp.logger.log(fmi2Warning, Category::StatusWarning, &text);
            comp.state = call.next_state_of(comp.state, comp.model_exchange);
            fmi2Warning
        }
        Ok(Done::Discard(msg)) => {
            let text = format!("{}: {msg}", call.name());
            comp.logger.log(fmi2Discard, Category::StatusDiscard, &text);
            if call == Call::DoStep {
                comp.state = State::StepFailed;
            }
            fmi2Discard
        }
        Err(FmiError(msg)) => {
            let text = format!("{}: {msg}", call.name());
            comp.logger.log(fmi2Error, Category::StatusError, &text);
            comp.state = State::Error;
            fmi2Error
        }
    }
}

/// Runs `body` for the instance `c`: the whole of [`guarded`] under `catch_unwind`.
///
/// # Safety
/// `c` is null or a live pointer returned by [`instantiate`] for the same `S`.
pub unsafe fn run<S: Slave>(
    c: fmi2Component,
    call: Call,
    body: impl FnOnce(&mut Component<S>) -> Outcome,
) -> fmi2Status {
    if c.is_null() {
        return fmi2Error;
    }
    // SAFETY: the caller's contract.
    let comp = unsafe { &mut *(c as *mut Component<S>) };
    match catch_unwind(AssertUnwindSafe(|| guarded(comp, call, body))) {
        Ok(status) => status,
        Err(p) => {
            let msg = format!(
                "{}: internal error (panic): {}; the instance cannot be used any more",
                call.name(),
                panic_text(&*p)
            );
            comp.state = State::Fatal;
            // Even the report must not unwind across the boundary.
            let _ = catch_unwind(AssertUnwindSafe(|| {
                comp.logger.log(fmi2Fatal, Category::StatusFatal, &msg)
            }));
            fmi2Fatal
        }
    }
}

/// `n` elements at `p` as a slice (empty when `n == 0`, whatever `p`).
///
/// # Safety
/// If `n > 0` and `p` is non-null, `p` points to `n` valid elements.
pub unsafe fn slice_in<'a, T>(p: *const T, n: usize, what: &str) -> Result<&'a [T], FmiError> {
    if n == 0 {
        return Ok(&[]);
    }
    if p.is_null() {
        return Err(FmiError(format!("{what} is NULL with {n} elements")));
    }
    if n > isize::MAX as usize / std::mem::size_of::<T>().max(1) {
        return Err(FmiError(format!(
            "{what}: {n} elements is not a valid count"
        )));
    }
    // SAFETY: non-null, the caller's contract for the length.
    Ok(unsafe { std::slice::from_raw_parts(p, n) })
}

/// As [`slice_in`], writable.
///
/// # Safety
/// As [`slice_in`], and nothing else refers to the elements during the call.
pub unsafe fn slice_out<'a, T>(p: *mut T, n: usize, what: &str) -> Result<&'a mut [T], FmiError> {
    if n == 0 {
        return Ok(&mut []);
    }
    if p.is_null() {
        return Err(FmiError(format!("{what} is NULL with {n} elements")));
    }
    if n > isize::MAX as usize / std::mem::size_of::<T>().max(1) {
        return Err(FmiError(format!(
            "{what}: {n} elements is not a valid count"
        )));
    }
    // SAFETY: as above.
    Ok(unsafe { std::slice::from_raw_parts_mut(p, n) })
}

/// A C string argument as UTF-8.
///
/// # Safety
/// `p` is null or a NUL-terminated string.
pub unsafe fn str_arg<'a>(p: fmi2String, what: &str) -> Result<&'a str, FmiError> {
    if p.is_null() {
        return Err(FmiError(format!("{what} is NULL")));
    }
    // SAFETY: non-null, NUL-terminated by contract.
    unsafe { CStr::from_ptr(p) }
        .to_str()
        .map_err(|_| FmiError(format!("{what} is not UTF-8")))
}

/// A non-null out-pointer as a reference.
///
/// # Safety
/// `p` is null or valid for writes.
pub unsafe fn out_arg<'a, T>(p: *mut T, what: &str) -> Result<&'a mut T, FmiError> {
    // SAFETY: the caller's contract.
    unsafe { p.as_mut() }.ok_or_else(|| FmiError(format!("{what} is NULL")))
}

// ---- Inquiry and logging ------------------------------------------------------------

/// "default": the standard's default platform types.
pub fn types_platform() -> *const c_char {
    c"default".as_ptr()
}

/// "2.0".
pub fn version() -> *const c_char {
    c"2.0".as_ptr()
}

/// # Safety
/// `c` from [`instantiate`]; `categories` holds `n` C strings.
pub unsafe fn set_debug_logging<S: Slave>(
    c: fmi2Component,
    logging_on: fmi2Boolean,
    n: usize,
    categories: *const fmi2String,
) -> fmi2Status {
    unsafe {
        run::<S>(c, Call::SetDebugLogging, |comp| {
            let ptrs = slice_in(categories, n, "categories")?;
            let names = ptrs
                .iter()
                .map(|p| str_arg(*p, "a category"))
                .collect::<Result<Vec<_>, _>>()?;
            let unknown = comp.logger.set_debug_logging(logging_on != 0, &names);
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

/// The resource folder from `fmuResourceLocation`. The project's FMUs read no resources:
/// a location that cannot be parsed is reported and ignored, never a reason to refuse.
///
/// # Safety
/// `location` is null or NUL-terminated.
unsafe fn resources(location: fmi2String, logger: &Logger) -> Option<std::path::PathBuf> {
    if location.is_null() {
        return None;
    }
    // SAFETY: non-null, NUL-terminated.
    let raw = unsafe { CStr::from_ptr(location) };
    let parsed = raw
        .to_str()
        .map_err(|_| "is not UTF-8".to_string())
        .and_then(uri::resource_path);
    match parsed {
        Ok(p) => Some(p),
        Err(why) => {
            // The importer's text, and the reason that quotes it: control characters escaped
            // (a newline would forge a log line, ESC drive a terminal).
            let shown = uri::escape_controls(&raw.to_string_lossy());
            let why = uri::escape_controls(&why);
            let msg = format!("fmi2Instantiate: fmuResourceLocation \"{shown}\" ignored ({why}); this FMU needs no resources");
            logger.log(fmi2Warning, Category::StatusWarning, &msg);
            None
        }
    }
}

/// Creates an instance; NULL (with a log, when there is a logger) if the arguments are
/// wrong: not co-simulation, wrong GUID, no logger, empty name.
///
/// # Safety
/// String arguments are null or NUL-terminated; `functions` is null or valid.
pub unsafe fn instantiate<S: Slave>(
    instance_name: fmi2String,
    fmu_type: fmi2Type,
    fmu_guid: fmi2String,
    fmu_resource_location: fmi2String,
    functions: *const fmi2CallbackFunctions,
    logging_on: fmi2Boolean,
) -> fmi2Component {
    let made = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: `functions` null or valid by contract; the structure is copied.
        let callbacks = unsafe { functions.as_ref() }?;
        callbacks.logger?;
        // SAFETY: the name is null or NUL-terminated.
        let name = unsafe { str_arg(instance_name, "instanceName") };
        let logger = Logger::new(
            callbacks.logger,
            callbacks.componentEnvironment,
            name.as_deref().unwrap_or("?"),
            logging_on != 0,
        );
        let slave = (|| -> Result<S, FmiError> {
            let name = name?;
            if name.trim().is_empty() {
                return Err(FmiError("instanceName is empty".into()));
            }
            if fmu_type == fmi2ModelExchange && !S::supports_model_exchange() {
                return Err(FmiError(format!("fmuType = {fmu_type} (fmi2ModelExchange): this FMU supports co-simulation (fmi2CoSimulation = {fmi2CoSimulation}) only")));
            }
            if fmu_type != fmi2CoSimulation && fmu_type != fmi2ModelExchange {
                return Err(FmiError(format!("fmuType = {fmu_type} is neither fmi2ModelExchange ({fmi2ModelExchange}) nor fmi2CoSimulation ({fmi2CoSimulation})")));
            }
            // SAFETY: null or NUL-terminated.
            let guid = unsafe { str_arg(fmu_guid, "fmuGUID") }?;
            if guid != S::GUID {
                return Err(FmiError(format!(
                    "fmuGUID {guid} does not match this FMU's GUID {}",
                    S::GUID
                )));
            }
            // SAFETY: null or NUL-terminated.
            let mut slave = S::instantiate(unsafe { resources(fmu_resource_location, &logger) })?;
            slave.set_model_exchange(fmu_type == fmi2ModelExchange);
            Ok(slave)
        })();
        let slave = match slave {
            Ok(s) => s,
            Err(FmiError(msg)) => {
                let text = format!("fmi2Instantiate: {msg}");
                logger.log(fmi2Error, Category::StatusError, &text);
                return None;
            }
        };
        let shown = match slave.resources() {
            Some(p) => format!(
                "resources at {}",
                uri::escape_controls(&p.to_string_lossy())
            ),
            None => "no resource location".into(),
        };
        // The importer's name, control characters escaped as the resource location's are
        // (a newline would forge a log line, ESC drive a terminal).
        let text = format!(
            "fmi2Instantiate: {} instance \"{}\" created, {shown}",
            if fmu_type == fmi2ModelExchange {
                "Model Exchange"
            } else {
                "co-simulation"
            },
            uri::escape_controls(logger.instance_name())
        );
        logger.log(fmi2OK, Category::Events, &text);
        Some(Component {
            state: State::Instantiated,
            model_exchange: fmu_type == fmi2ModelExchange,
            logger,
            logging_on_at_instantiation: logging_on != 0,
            slave,
            #[cfg(any(debug_assertions, feature = "fmi-test-hooks"))]
            panic_in: std::env::var(S::TEST_PANIC_ENV).ok(),
        })
    }));
    match made {
        Ok(Some(comp)) => Box::into_raw(Box::new(comp)) as fmi2Component,
        // A panic here has no instance to report to; the importer gets NULL.
        Ok(None) | Err(_) => std::ptr::null_mut(),
    }
}

/// Releases the instance (null: nothing happens).
///
/// # Safety
/// `c` is null or from [`instantiate`], and not used after this call.
pub unsafe fn free_instance<S: Slave>(c: fmi2Component) {
    if c.is_null() {
        return;
    }
    let _ = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: the caller's contract.
        let comp = unsafe { &mut *(c as *mut Component<S>) };
        if !Call::FreeInstance.allowed_in(comp.state) {
            let text = format!("fmi2FreeInstance called in state {}", comp.state.name());
            comp.logger.log(fmi2Error, Category::StatusError, &text);
            return;
        }
        // SAFETY: from Box::into_raw in `instantiate`; not used again by contract.
        drop(unsafe { Box::from_raw(c as *mut Component<S>) });
    }));
}

/// # Safety
/// `c` from [`instantiate`].
pub unsafe fn setup_experiment<S: Slave>(
    c: fmi2Component,
    tolerance_defined: fmi2Boolean,
    tolerance: fmi2Real,
    start_time: fmi2Real,
    stop_time_defined: fmi2Boolean,
    stop_time: fmi2Real,
) -> fmi2Status {
    unsafe {
        run::<S>(c, Call::SetupExperiment, |comp| {
            let tol = (tolerance_defined != 0).then_some(tolerance);
            let stop = (stop_time_defined != 0).then_some(stop_time);
            comp.slave
                .setup_experiment(Experiment::checked(tol, start_time, stop)?)
        })
    }
}

/// # Safety
/// `c` from [`instantiate`].
pub unsafe fn enter_initialization_mode<S: Slave>(c: fmi2Component) -> fmi2Status {
    unsafe {
        run::<S>(c, Call::EnterInitializationMode, |comp| {
            comp.slave.enter_initialization()
        })
    }
}

/// # Safety
/// `c` from [`instantiate`].
pub unsafe fn exit_initialization_mode<S: Slave>(c: fmi2Component) -> fmi2Status {
    unsafe {
        run::<S>(c, Call::ExitInitializationMode, |comp| {
            let done = comp.slave.exit_initialization()?;
            let text = format!("initialized, t = {} s", comp.slave.time());
            comp.logger.log(fmi2OK, Category::Events, &text);
            Ok(done)
        })
    }
}

/// # Safety
/// `c` from [`instantiate`].
pub unsafe fn terminate<S: Slave>(c: fmi2Component) -> fmi2Status {
    unsafe {
        run::<S>(c, Call::Terminate, |comp| {
            let text = comp.slave.terminate();
            comp.logger.log(fmi2OK, Category::Events, &text);
            Ok(Done::Ok)
        })
    }
}

/// Back to the state of a freshly instantiated instance (same name, callbacks, resource
/// location and logging switches as at instantiation).
///
/// # Safety
/// `c` from [`instantiate`].
pub unsafe fn reset<S: Slave>(c: fmi2Component) -> fmi2Status {
    unsafe {
        run::<S>(c, Call::Reset, |comp| {
            comp.slave = S::instantiate(comp.slave.resources())?;
            comp.slave.set_model_exchange(comp.model_exchange);
            let on = comp.logging_on_at_instantiation;
            comp.logger.set_debug_logging(on, &[]);
            comp.logger.log(fmi2OK, Category::Events, "reset");
            Ok(Done::Ok)
        })
    }
}

// ---- Variable access ----------------------------------------------------------------

/// # Safety
/// `c` from [`instantiate`]; `vr` and `value` hold `nvr` elements.
pub unsafe fn get_real<S: Slave>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Real,
) -> fmi2Status {
    unsafe {
        run::<S>(c, Call::GetReal, |comp| {
            let (vrs, out) = (slice_in(vr, nvr, "vr")?, slice_out(value, nvr, "value")?);
            comp.slave.get_real(comp.state, vrs, out)?;
            Ok(Done::Ok)
        })
    }
}

/// # Safety
/// As [`get_real`].
pub unsafe fn get_integer<S: Slave>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Integer,
) -> fmi2Status {
    unsafe {
        run::<S>(c, Call::GetInteger, |comp| {
            let (vrs, out) = (slice_in(vr, nvr, "vr")?, slice_out(value, nvr, "value")?);
            comp.slave.get_integer(comp.state, vrs, out)?;
            Ok(Done::Ok)
        })
    }
}

/// # Safety
/// As [`get_real`].
pub unsafe fn get_boolean<S: Slave>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    unsafe {
        run::<S>(c, Call::GetBoolean, |comp| {
            let (vrs, out) = (slice_in(vr, nvr, "vr")?, slice_out(value, nvr, "value")?);
            let mut b = vec![false; nvr];
            comp.slave.get_boolean(comp.state, vrs, &mut b)?;
            for (o, v) in out.iter_mut().zip(b) {
                *o = v as fmi2Boolean;
            }
            Ok(Done::Ok)
        })
    }
}

/// # Safety
/// As [`get_real`].
pub unsafe fn get_string<S: Slave>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2String,
) -> fmi2Status {
    unsafe {
        run::<S>(c, Call::GetString, |comp| {
            let (vrs, _) = (slice_in(vr, nvr, "vr")?, slice_out(value, nvr, "value")?);
            match vrs.first() {
                Some(r) => Err(comp.slave.string_variable(*r)),
                None => Ok(Done::Ok),
            }
        })
    }
}

/// # Safety
/// As [`get_real`].
pub unsafe fn set_real<S: Slave>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Real,
) -> fmi2Status {
    unsafe {
        run::<S>(c, Call::SetReal, |comp| {
            let (vrs, vals) = (slice_in(vr, nvr, "vr")?, slice_in(value, nvr, "value")?);
            comp.slave.set_real(comp.state, vrs, vals)
        })
    }
}

/// # Safety
/// As [`get_real`].
pub unsafe fn set_integer<S: Slave>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Integer,
) -> fmi2Status {
    unsafe {
        run::<S>(c, Call::SetInteger, |comp| {
            let (vrs, vals) = (slice_in(vr, nvr, "vr")?, slice_in(value, nvr, "value")?);
            comp.slave.set_integer(comp.state, vrs, vals)
        })
    }
}

/// # Safety
/// As [`get_real`].
pub unsafe fn set_boolean<S: Slave>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Boolean,
) -> fmi2Status {
    unsafe {
        run::<S>(c, Call::SetBoolean, |comp| {
            let (vrs, vals) = (slice_in(vr, nvr, "vr")?, slice_in(value, nvr, "value")?);
            let b: Vec<bool> = vals.iter().map(|v| *v != 0).collect();
            comp.slave.set_boolean(comp.state, vrs, &b)
        })
    }
}

/// # Safety
/// As [`get_real`].
pub unsafe fn set_string<S: Slave>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2String,
) -> fmi2Status {
    unsafe {
        run::<S>(c, Call::SetString, |comp| {
            let (vrs, _) = (slice_in(vr, nvr, "vr")?, slice_in(value, nvr, "value")?);
            match vrs.first() {
                Some(r) => Err(comp.slave.string_variable(*r)),
                None => Ok(Done::Ok),
            }
        })
    }
}

// ---- FMU states ---------------------------------------------------------------------

/// Stores `snap` in `*slot`: a new allocation when `*slot` is NULL, else in place.
///
/// # Safety
/// `*slot` is NULL or an FMU state of this FMU not freed yet.
pub unsafe fn store_state<T>(slot: &mut fmi2FMUstate, snap: T) {
    if slot.is_null() {
        *slot = Box::into_raw(Box::new(snap)) as fmi2FMUstate;
    } else {
        // SAFETY: a live Box<T> by contract.
        unsafe { *(*slot as *mut T) = snap };
    }
}

/// # Safety
/// An FMU state of this FMU, not freed, or null.
pub unsafe fn state_arg<'a, T>(s: fmi2FMUstate) -> Result<&'a T, FmiError> {
    // SAFETY: the caller's contract.
    unsafe { (s as *const T).as_ref() }.ok_or_else(|| FmiError("the FMU state is NULL".into()))
}

/// # Safety
/// `c` from [`instantiate`]; `state` valid, `*state` NULL or a live FMU state.
pub unsafe fn get_fmu_state<S: Slave>(c: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status {
    unsafe {
        run::<S>(c, Call::GetFMUstate, |comp| {
            let slot = out_arg(state, "FMUstate")?;
            store_state(slot, comp.slave.snapshot(comp.state));
            let text = format!("FMU state saved at t = {} s", comp.slave.time());
            comp.logger.log(fmi2OK, Category::Events, &text);
            Ok(Done::Ok)
        })
    }
}

/// # Safety
/// `c` from [`instantiate`]; `state` a live FMU state.
pub unsafe fn set_fmu_state<S: Slave>(c: fmi2Component, state: fmi2FMUstate) -> fmi2Status {
    unsafe {
        run::<S>(c, Call::SetFMUstate, |comp| {
            let snap = state_arg::<S::Snapshot>(state)?;
            comp.state = comp.slave.restore(snap)?;
            let text = format!(
                "FMU state restored: t = {} s, state {}",
                comp.slave.time(),
                comp.state.name()
            );
            comp.logger.log(fmi2OK, Category::Events, &text);
            Ok(Done::Ok)
        })
    }
}

/// Frees `*state` and sets it to NULL (a NULL `*state` is ignored).
///
/// # Safety
/// `c` from [`instantiate`]; `state` valid, `*state` NULL or a live FMU state.
pub unsafe fn free_fmu_state<S: Slave>(c: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status {
    unsafe {
        run::<S>(c, Call::FreeFMUstate, |_| {
            // A NULL pointer, or a pointer to NULL, is nothing to free: the call is ignored.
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
/// `c` from [`instantiate`]; `state` a live FMU state; `size` valid.
pub unsafe fn serialized_fmu_state_size<S: Slave>(
    c: fmi2Component,
    state: fmi2FMUstate,
    size: *mut usize,
) -> fmi2Status {
    unsafe {
        run::<S>(c, Call::SerializedFMUstateSize, |_| {
            let snap = state_arg::<S::Snapshot>(state)?;
            *out_arg(size, "size")? = S::serialize(snap).len();
            Ok(Done::Ok)
        })
    }
}

/// # Safety
/// `c` from [`instantiate`]; `state` a live FMU state; `bytes` holds `size` bytes.
pub unsafe fn serialize_fmu_state<S: Slave>(
    c: fmi2Component,
    state: fmi2FMUstate,
    bytes: *mut fmi2Byte,
    size: usize,
) -> fmi2Status {
    unsafe {
        run::<S>(c, Call::SerializeFMUstate, |_| {
            let data = S::serialize(state_arg::<S::Snapshot>(state)?);
            if size < data.len() {
                return Err(FmiError(format!(
                    "the buffer has {size} bytes, the state needs {} (fmi2SerializedFMUstateSize)",
                    data.len()
                )));
            }
            let out = slice_out(bytes as *mut u8, data.len(), "serializedState")?;
            out.copy_from_slice(&data);
            Ok(Done::Ok)
        })
    }
}

/// # Safety
/// `c` from [`instantiate`]; `bytes` holds `size` bytes; `state` valid, `*state` NULL or a
/// live FMU state.
pub unsafe fn deserialize_fmu_state<S: Slave>(
    c: fmi2Component,
    bytes: *const fmi2Byte,
    size: usize,
    state: *mut fmi2FMUstate,
) -> fmi2Status {
    unsafe {
        run::<S>(c, Call::DeSerializeFMUstate, |_| {
            let data = slice_in(bytes as *const u8, size, "serializedState")?;
            let slot = out_arg(state, "FMUstate")?;
            let snap = S::deserialize(data)
                .map_err(|e| FmiError(format!("serialized FMU state refused: {e}")))?;
            store_state(slot, snap);
            Ok(Done::Ok)
        })
    }
}

// ---- Derivatives ----------------------------------------------------------------------

/// # Safety
/// `c` from [`instantiate`]; the arrays hold the stated numbers of elements.
pub unsafe fn get_directional_derivative<S: Slave>(
    c: fmi2Component,
    v_unknown_ref: *const fmi2ValueReference,
    n_unknown: usize,
    v_known_ref: *const fmi2ValueReference,
    n_known: usize,
    dv_known: *const fmi2Real,
    dv_unknown: *mut fmi2Real,
) -> fmi2Status {
    unsafe {
        run::<S>(c, Call::GetDirectionalDerivative, |comp| {
            let unknown = slice_in(v_unknown_ref, n_unknown, "vUnknown_ref")?;
            let known = slice_in(v_known_ref, n_known, "vKnown_ref")?;
            let dk = slice_in(dv_known, n_known, "dvKnown")?;
            let du = slice_out(dv_unknown, n_unknown, "dvUnknown")?;
            comp.slave
                .directional_derivative(comp.state, unknown, known, dk, du)
        })
    }
}

/// # Safety
/// `c` from [`instantiate`]; the arrays hold `nvr` elements.
pub unsafe fn set_real_input_derivatives<S: Slave>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    order: *const fmi2Integer,
    value: *const fmi2Real,
) -> fmi2Status {
    unsafe {
        run::<S>(c, Call::SetRealInputDerivatives, |comp| {
            let vrs = slice_in(vr, nvr, "vr")?;
            let orders = slice_in(order, nvr, "order")?;
            let values = slice_in(value, nvr, "value")?;
            comp.slave
                .set_input_derivatives(comp.state, vrs, orders, values)
        })
    }
}

/// Not provided by the project's FMUs (`maxOutputDerivativeOrder = 0`): fmi2Error.
///
/// # Safety
/// `c` from [`instantiate`].
pub unsafe fn get_real_output_derivatives<S: Slave>(c: fmi2Component) -> fmi2Status {
    unsafe {
        run::<S>(c, Call::GetRealOutputDerivatives, |_| {
            Err(FmiError(
                "output derivatives are not provided (maxOutputDerivativeOrder = 0)".into(),
            ))
        })
    }
}

// ---- Stepping and status --------------------------------------------------------------

/// Advances from `t` (the current time) by `h`. A step the slave cannot complete returns
/// fmi2Discard with the reason, the model left at its last accepted time
/// (fmi2GetRealStatus with fmi2LastSuccessfulTime).
///
/// # Safety
/// `c` from [`instantiate`].
pub unsafe fn do_step<S: Slave>(c: fmi2Component, t: fmi2Real, h: fmi2Real) -> fmi2Status {
    unsafe {
        run::<S>(c, Call::DoStep, |comp| {
            let done = comp.slave.do_step(t, h)?;
            if !matches!(done, Done::Discard(_)) && comp.logger.is_enabled(Category::Solver) {
                let text = comp.slave.step_log();
                comp.logger.log(fmi2OK, Category::Solver, &text);
            }
            Ok(done)
        })
    }
}

/// Only legal while a step is in progress, which never happens (synchronous slaves): the
/// table refuses it in every state the FMU reaches.
///
/// # Safety
/// `c` from [`instantiate`].
pub unsafe fn cancel_step<S: Slave>(c: fmi2Component) -> fmi2Status {
    unsafe {
        run::<S>(c, Call::CancelStep, |_| {
            Err(FmiError("no asynchronous step to cancel".into()))
        })
    }
}

/// The status kind, checked against the enumeration.
fn status_kind(kind: fmi2StatusKind) -> Result<fmi2StatusKind, FmiError> {
    match kind {
        ffi::fmi2DoStepStatus
        | ffi::fmi2PendingStatus
        | ffi::fmi2LastSuccessfulTime
        | ffi::fmi2Terminated => Ok(kind),
        _ => Err(FmiError(format!("{kind} is not an fmi2StatusKind"))),
    }
}

fn kind_name(kind: fmi2StatusKind) -> &'static str {
    match kind {
        ffi::fmi2DoStepStatus => "fmi2DoStepStatus",
        ffi::fmi2PendingStatus => "fmi2PendingStatus",
        ffi::fmi2LastSuccessfulTime => "fmi2LastSuccessfulTime",
        _ => "fmi2Terminated",
    }
}

/// fmi2Discard: the slave cannot give this status (the standard's answer).
fn no_status(kind: fmi2StatusKind, why: &str) -> Outcome {
    Ok(Done::Discard(format!(
        "no {} status: {why}",
        kind_name(kind)
    )))
}

/// Asynchronous stepping is not supported: fmi2Discard for every kind.
///
/// # Safety
/// `c` from [`instantiate`]; `value` valid.
pub unsafe fn get_status<S: Slave>(
    c: fmi2Component,
    kind: fmi2StatusKind,
    value: *mut fmi2Status,
) -> fmi2Status {
    unsafe {
        run::<S>(c, Call::GetStatus, |_| {
            let kind = status_kind(kind)?;
            out_arg(value, "value")?;
            no_status(
                kind,
                "fmi2DoStep is synchronous and never returns fmi2Pending",
            )
        })
    }
}

/// fmi2LastSuccessfulTime: the end of the last completed step (after a discarded step,
/// the time the model reached). Other kinds: fmi2Discard.
///
/// # Safety
/// `c` from [`instantiate`]; `value` valid.
pub unsafe fn get_real_status<S: Slave>(
    c: fmi2Component,
    kind: fmi2StatusKind,
    value: *mut fmi2Real,
) -> fmi2Status {
    unsafe {
        run::<S>(c, Call::GetRealStatus, |comp| {
            let kind = status_kind(kind)?;
            let out = out_arg(value, "value")?;
            if kind == ffi::fmi2LastSuccessfulTime {
                *out = comp.slave.last_successful_time();
                Ok(Done::Ok)
            } else {
                no_status(kind, "not a Real status")
            }
        })
    }
}

/// No Integer status kinds exist in FMI 2.0: fmi2Discard.
///
/// # Safety
/// `c` from [`instantiate`]; `value` valid.
pub unsafe fn get_integer_status<S: Slave>(
    c: fmi2Component,
    kind: fmi2StatusKind,
    value: *mut fmi2Integer,
) -> fmi2Status {
    unsafe {
        run::<S>(c, Call::GetIntegerStatus, |_| {
            let kind = status_kind(kind)?;
            out_arg(value, "value")?;
            no_status(kind, "not an Integer status")
        })
    }
}

/// fmi2Terminated: always false (the slave never asks to end the simulation; after a
/// discarded step the importer may restore a saved FMU state). Other kinds: fmi2Discard.
///
/// # Safety
/// `c` from [`instantiate`]; `value` valid.
pub unsafe fn get_boolean_status<S: Slave>(
    c: fmi2Component,
    kind: fmi2StatusKind,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    unsafe {
        run::<S>(c, Call::GetBooleanStatus, |_| {
            let kind = status_kind(kind)?;
            let out = out_arg(value, "value")?;
            if kind == ffi::fmi2Terminated {
                *out = fmi2False as fmi2Boolean;
                Ok(Done::Ok)
            } else {
                no_status(kind, "not a Boolean status")
            }
        })
    }
}

/// fmi2PendingStatus: there is never a pending step, so fmi2Discard, as for other kinds.
///
/// # Safety
/// `c` from [`instantiate`]; `value` valid.
pub unsafe fn get_string_status<S: Slave>(
    c: fmi2Component,
    kind: fmi2StatusKind,
    value: *mut fmi2String,
) -> fmi2Status {
    unsafe {
        run::<S>(c, Call::GetStringStatus, |_| {
            let kind = status_kind(kind)?;
            out_arg(value, "value")?;
            no_status(kind, "no asynchronous step is pending")
        })
    }
}

// ---- Model Exchange -------------------------------------------------------------------

/// `fmi2EnterEventMode`: the valve has no discrete states; the mode changes only.
///
/// # Safety
/// `c` from [`instantiate`].
pub unsafe fn enter_event_mode<S: Slave>(c: fmi2Component) -> fmi2Status {
    unsafe { run::<S>(c, Call::EnterEventMode, |_| Ok(Done::Ok)) }
}

/// `fmi2NewDiscreteStates`: no discrete states and no time events, so the event iteration
/// ends at once: every flag false, no next event time.
///
/// # Safety
/// `c` from [`instantiate`]; `info` valid for writes.
pub unsafe fn new_discrete_states<S: Slave>(
    c: fmi2Component,
    info: *mut fmi2EventInfo,
) -> fmi2Status {
    unsafe {
        run::<S>(c, Call::NewDiscreteStates, |_| {
            let info = out_arg(info, "eventInfo")?;
            *info = fmi2EventInfo {
                newDiscreteStatesNeeded: fmi2False as fmi2Boolean,
                terminateSimulation: fmi2False as fmi2Boolean,
                nominalsOfContinuousStatesChanged: fmi2False as fmi2Boolean,
                valuesOfContinuousStatesChanged: fmi2False as fmi2Boolean,
                nextEventTimeDefined: fmi2False as fmi2Boolean,
                nextEventTime: 0.0,
            };
            Ok(Done::Ok)
        })
    }
}

/// # Safety
/// `c` from [`instantiate`].
pub unsafe fn enter_continuous_time_mode<S: Slave>(c: fmi2Component) -> fmi2Status {
    unsafe { run::<S>(c, Call::EnterContinuousTimeMode, |_| Ok(Done::Ok)) }
}

/// # Safety
/// `c` from [`instantiate`]; the two flags valid for writes.
pub unsafe fn completed_integrator_step<S: Slave>(
    c: fmi2Component,
    enter_event_mode: *mut fmi2Boolean,
    terminate_simulation: *mut fmi2Boolean,
) -> fmi2Status {
    unsafe {
        run::<S>(c, Call::CompletedIntegratorStep, |comp| {
            let enter = out_arg(enter_event_mode, "enterEventMode")?;
            let term = out_arg(terminate_simulation, "terminateSimulation")?;
            let (done, e, t) = comp.slave.completed_integrator_step()?;
            *enter = e as fmi2Boolean;
            *term = t as fmi2Boolean;
            Ok(done)
        })
    }
}

/// # Safety
/// `c` from [`instantiate`].
pub unsafe fn set_time<S: Slave>(c: fmi2Component, time: fmi2Real) -> fmi2Status {
    unsafe { run::<S>(c, Call::SetTime, |comp| comp.slave.set_time(time)) }
}

/// # Safety
/// `c` from [`instantiate`]; `x` holds `nx` values.
pub unsafe fn set_continuous_states<S: Slave>(
    c: fmi2Component,
    x: *const fmi2Real,
    nx: usize,
) -> fmi2Status {
    unsafe {
        run::<S>(c, Call::SetContinuousStates, |comp| {
            let x = slice_in(x, nx, "x")?;
            comp.slave.set_continuous_states(x)
        })
    }
}

/// # Safety
/// `c` from [`instantiate`]; `out` holds `n` values.
pub unsafe fn get_derivatives<S: Slave>(
    c: fmi2Component,
    out: *mut fmi2Real,
    n: usize,
) -> fmi2Status {
    unsafe {
        run::<S>(c, Call::GetDerivatives, |comp| {
            let out = slice_out(out, n, "derivatives")?;
            comp.slave.derivatives(comp.state, out)
        })
    }
}

/// # Safety
/// `c` from [`instantiate`]; `out` holds `n` values.
pub unsafe fn get_event_indicators<S: Slave>(
    c: fmi2Component,
    out: *mut fmi2Real,
    n: usize,
) -> fmi2Status {
    unsafe {
        run::<S>(c, Call::GetEventIndicators, |comp| {
            let out = slice_out(out, n, "eventIndicators")?;
            comp.slave.event_indicators(comp.state, out)
        })
    }
}

/// # Safety
/// `c` from [`instantiate`]; `out` holds `n` values.
pub unsafe fn get_continuous_states<S: Slave>(
    c: fmi2Component,
    out: *mut fmi2Real,
    n: usize,
) -> fmi2Status {
    unsafe {
        run::<S>(c, Call::GetContinuousStates, |comp| {
            let out = slice_out(out, n, "x")?;
            comp.slave.continuous_states(comp.state, out)
        })
    }
}

/// # Safety
/// `c` from [`instantiate`]; `out` holds `n` values.
pub unsafe fn get_nominals_of_continuous_states<S: Slave>(
    c: fmi2Component,
    out: *mut fmi2Real,
    n: usize,
) -> fmi2Status {
    unsafe {
        run::<S>(c, Call::GetNominalsOfContinuousStates, |comp| {
            let out = slice_out(out, n, "x_nominal")?;
            comp.slave.nominals(out)
        })
    }
}
