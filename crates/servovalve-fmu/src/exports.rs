//! The 34 exported C functions of FMI 2.0 co-simulation: the FFI layer.
//!
//! Each function checks its pointers and counts, turns them into Rust values and slices,
//! checks the call against the state machine's table, and runs the safe code of
//! `instance.rs` inside `catch_unwind`:
//! - an error (`Err`) is logged ("fmi2X: ...") and returned as `fmi2Error`; the instance
//!   goes to the state `Error`;
//! - a panic never crosses the C boundary: it is logged with status `fmi2Fatal`, the
//!   instance goes to `Fatal` (only `fmi2FreeInstance` is accepted then) and `fmi2Fatal`
//!   is returned.
//!
//! An `fmi2Component` is a `Box<Component>` and an `fmi2FMUstate` a `Box<Snapshot>`, both
//! handed out with `Box::into_raw`. The functions are `unsafe extern "C"`: their contract is
//! the standard's (valid pointers from this FMU, arrays of the stated length, one thread per
//! instance at a time); what can be checked (null pointers, counts) is checked.
//!
//! Test hook (debug builds, or the cargo feature `fmi-test-hooks`; compiled out of the
//! release build without that feature, which is how the FMU is shipped): if the
//! environment variable `SERVOVALVE_FMI_TEST_PANIC` names an FMI function (e.g.
//! `fmi2DoStep`) when an instance is created, that function panics inside its body for that
//! instance. tests/fmi_panic.rs uses it to show that a panic becomes `fmi2Fatal`;
//! tools/test.sh runs it with the feature in the release build.

use std::ffi::{c_char, CStr};
use std::panic::{catch_unwind, AssertUnwindSafe};

use crate::ffi::{self, *};
use crate::instance::{FmiError, Instance, StepOutcome};
use crate::log::{Category, Logger};
use crate::state::{self, Snapshot};
use crate::state_machine::{Call, State};
use crate::uri;
use servovalve::variables::GUID;

/// What one FMI instance is, behind the `fmi2Component` pointer.
pub struct Component {
    state: State,
    logger: Logger,
    logging_on_at_instantiation: bool,
    instance: Instance,
    /// Test builds only: the function that must panic (see the module documentation).
    #[cfg(any(debug_assertions, feature = "fmi-test-hooks"))]
    panic_in: Option<String>,
}

/// How a successful body ended.
enum Done {
    Ok,
    /// `fmi2Warning`: done, with something the importer should know (logged here).
    Warning(String),
    /// `fmi2Discard` (already logged by the body).
    Discard,
}

type Outcome = Result<Done, FmiError>;

/// The text of a panic payload.
fn panic_text(p: &(dyn std::any::Any + Send)) -> String {
    if let Some(s) = p.downcast_ref::<&str>() {
        s.to_string()
    } else if let Some(s) = p.downcast_ref::<String>() {
        s.clone()
    } else {
        "(no message)".into()
    }
}

/// Runs `body` for the instance `c`: table check, `catch_unwind`, status and next state.
///
/// # Safety
/// `c` is null or a live pointer returned by `fmi2Instantiate`.
unsafe fn run(
    c: fmi2Component,
    call: Call,
    body: impl FnOnce(&mut Component) -> Outcome,
) -> fmi2Status {
    if c.is_null() {
        return fmi2Error;
    }
    // SAFETY: the caller's contract.
    let comp = unsafe { &mut *(c as *mut Component) };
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
    let result = catch_unwind(AssertUnwindSafe(|| {
        #[cfg(any(debug_assertions, feature = "fmi-test-hooks"))]
        if comp.panic_in.as_deref() == Some(call.name()) {
            panic!("test hook: {} was asked to panic", call.name());
        }
        body(comp)
    }));
    match result {
        Ok(Ok(Done::Ok)) => {
            comp.state = call.next_state(comp.state);
            fmi2OK
        }
        Ok(Ok(Done::Warning(msg))) => {
            comp.logger.log(
                fmi2Warning,
                Category::StatusWarning,
                &format!("{}: {msg}", call.name()),
            );
            comp.state = call.next_state(comp.state);
            fmi2Warning
        }
        Ok(Ok(Done::Discard)) => {
            if call == Call::DoStep {
                comp.state = State::StepFailed;
            }
            fmi2Discard
        }
        Ok(Err(FmiError(msg))) => {
            comp.logger.log(
                fmi2Error,
                Category::StatusError,
                &format!("{}: {msg}", call.name()),
            );
            comp.state = State::Error;
            fmi2Error
        }
        Err(p) => {
            let msg = format!(
                "{}: internal error (panic): {}; the instance cannot be used any more",
                call.name(),
                panic_text(&*p)
            );
            comp.logger.log(fmi2Fatal, Category::StatusFatal, &msg);
            comp.state = State::Fatal;
            fmi2Fatal
        }
    }
}

/// `n` elements at `p` as a slice (empty when `n == 0`, whatever `p`).
///
/// # Safety
/// If `n > 0` and `p` is non-null, `p` points to `n` valid elements.
unsafe fn slice_in<'a, T>(p: *const T, n: usize, what: &str) -> Result<&'a [T], FmiError> {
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
unsafe fn slice_out<'a, T>(p: *mut T, n: usize, what: &str) -> Result<&'a mut [T], FmiError> {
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
unsafe fn str_arg<'a>(p: fmi2String, what: &str) -> Result<&'a str, FmiError> {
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
unsafe fn out_arg<'a, T>(p: *mut T, what: &str) -> Result<&'a mut T, FmiError> {
    // SAFETY: the caller's contract.
    unsafe { p.as_mut() }.ok_or_else(|| FmiError(format!("{what} is NULL")))
}

// ---- Inquiry and logging ------------------------------------------------------------

/// Returns "default": the FMU uses the standard's default platform types.
#[no_mangle]
pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
    c"default".as_ptr()
}

/// Returns "2.0".
#[no_mangle]
pub extern "C" fn fmi2GetVersion() -> *const c_char {
    c"2.0".as_ptr()
}

/// # Safety
/// `c` from `fmi2Instantiate`; `categories` holds `n` C strings.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetDebugLogging(
    c: fmi2Component,
    logging_on: fmi2Boolean,
    n: usize,
    categories: *const fmi2String,
) -> fmi2Status {
    unsafe {
        run(c, Call::SetDebugLogging, |comp| {
            let ptrs = slice_in(categories, n, "categories")?;
            let names = ptrs
                .iter()
                .map(|p| str_arg(*p, "a category"))
                .collect::<Result<Vec<_>, _>>()?;
            let unknown = comp.logger.set_debug_logging(logging_on != 0, &names);
            if unknown.is_empty() {
                Ok(Done::Ok)
            } else {
                Ok(Done::Warning(format!(
                    "unknown log categor{} {} ignored (known: {})",
                    if unknown.len() == 1 { "y" } else { "ies" },
                    unknown
                        .iter()
                        .map(|u| format!("\"{u}\""))
                        .collect::<Vec<_>>()
                        .join(", "),
                    crate::log::CATEGORIES.join(", ")
                )))
            }
        })
    }
}

// ---- Life cycle ---------------------------------------------------------------------

/// Creates an instance; NULL (with a log, when there is a logger) if the arguments are
/// wrong: not co-simulation, wrong GUID, no logger, bad resource location.
///
/// # Safety
/// String arguments are null or NUL-terminated; `functions` is null or valid.
#[no_mangle]
pub unsafe extern "C" fn fmi2Instantiate(
    instance_name: fmi2String,
    fmu_type: fmi2Type,
    fmu_guid: fmi2String,
    fmu_resource_location: fmi2String,
    functions: *const fmi2CallbackFunctions,
    _visible: fmi2Boolean,
    logging_on: fmi2Boolean,
) -> fmi2Component {
    // SAFETY: `functions` null or valid by contract; the structure is copied.
    let Some(callbacks) = (unsafe { functions.as_ref() }) else {
        return std::ptr::null_mut();
    };
    if callbacks.logger.is_none() {
        return std::ptr::null_mut();
    }
    // SAFETY: the name is null or NUL-terminated.
    let name = unsafe { str_arg(instance_name, "instanceName") };
    let logger = Logger::new(
        callbacks.logger,
        callbacks.componentEnvironment,
        name.as_deref().unwrap_or("?"),
        logging_on != 0,
    );
    let made = catch_unwind(AssertUnwindSafe(|| -> Result<Instance, FmiError> {
        let name = name?;
        if name.trim().is_empty() {
            return Err(FmiError("instanceName is empty".into()));
        }
        if fmu_type != fmi2CoSimulation {
            return Err(FmiError(format!("fmuType = {fmu_type}: this FMU supports co-simulation (fmi2CoSimulation = {fmi2CoSimulation}) only")));
        }
        // SAFETY: null or NUL-terminated.
        let guid = unsafe { str_arg(fmu_guid, "fmuGUID") }?;
        if guid != GUID {
            return Err(FmiError(format!(
                "fmuGUID {guid} does not match this FMU's GUID {GUID}"
            )));
        }
        // The model reads no resources: a location it cannot parse (a plain path, a Windows
        // drive URI, an unescaped '%', a non-UTF-8 path) is reported and ignored, never a
        // reason to refuse the instance.
        let resources = if fmu_resource_location.is_null() {
            None
        } else {
            // SAFETY: non-null, NUL-terminated.
            let raw = unsafe { CStr::from_ptr(fmu_resource_location) };
            match raw
                .to_str()
                .map_err(|_| FmiError("is not UTF-8".into()))
                .and_then(|t| uri::resource_path(t).map_err(FmiError::from))
            {
                Ok(p) => Some(p),
                Err(FmiError(why)) => {
                    let shown = raw.to_string_lossy();
                    logger.log(fmi2Warning, Category::StatusWarning, &format!("fmi2Instantiate: fmuResourceLocation \"{shown}\" ignored ({why}); this FMU needs no resources"));
                    None
                }
            }
        };
        Instance::new(resources)
    }));
    let instance = match made {
        Ok(Ok(i)) => i,
        Ok(Err(FmiError(msg))) => {
            logger.log(
                fmi2Error,
                Category::StatusError,
                &format!("fmi2Instantiate: {msg}"),
            );
            return std::ptr::null_mut();
        }
        Err(p) => {
            logger.log(
                fmi2Fatal,
                Category::StatusFatal,
                &format!(
                    "fmi2Instantiate: internal error (panic): {}",
                    panic_text(&*p)
                ),
            );
            return std::ptr::null_mut();
        }
    };
    let resources = match instance.resources() {
        Some(p) => format!("resources at {}", p.display()),
        None => "no resource location".into(),
    };
    logger.log(
        fmi2OK,
        Category::Events,
        &format!(
            "fmi2Instantiate: instance \"{}\" created, {resources}",
            logger.instance_name()
        ),
    );
    let comp = Component {
        state: State::Instantiated,
        logger,
        logging_on_at_instantiation: logging_on != 0,
        instance,
        #[cfg(any(debug_assertions, feature = "fmi-test-hooks"))]
        panic_in: std::env::var("SERVOVALVE_FMI_TEST_PANIC").ok(),
    };
    Box::into_raw(Box::new(comp)) as fmi2Component
}

/// Releases the instance (null: nothing happens).
///
/// # Safety
/// `c` is null or from `fmi2Instantiate`, and not used after this call.
#[no_mangle]
pub unsafe extern "C" fn fmi2FreeInstance(c: fmi2Component) {
    if c.is_null() {
        return;
    }
    // SAFETY: the caller's contract.
    let comp = unsafe { &mut *(c as *mut Component) };
    if !Call::FreeInstance.allowed_in(comp.state) {
        comp.logger.log(
            fmi2Error,
            Category::StatusError,
            &format!("fmi2FreeInstance called in state {}", comp.state.name()),
        );
        return;
    }
    // SAFETY: from Box::into_raw in fmi2Instantiate; not used again by contract.
    let boxed = unsafe { Box::from_raw(c as *mut Component) };
    // Dropping holds no code that panics; the guard is there so that none could escape.
    let _ = catch_unwind(AssertUnwindSafe(move || drop(boxed)));
}

/// # Safety
/// `c` from `fmi2Instantiate`.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetupExperiment(
    c: fmi2Component,
    tolerance_defined: fmi2Boolean,
    tolerance: fmi2Real,
    start_time: fmi2Real,
    stop_time_defined: fmi2Boolean,
    stop_time: fmi2Real,
) -> fmi2Status {
    unsafe {
        run(c, Call::SetupExperiment, |comp| {
            let tol = (tolerance_defined != 0).then_some(tolerance);
            let stop = (stop_time_defined != 0).then_some(stop_time);
            Ok(
                match comp.instance.setup_experiment(tol, start_time, stop)? {
                    None => Done::Ok,
                    Some(note) => Done::Warning(note),
                },
            )
        })
    }
}

/// # Safety
/// `c` from `fmi2Instantiate`.
#[no_mangle]
pub unsafe extern "C" fn fmi2EnterInitializationMode(c: fmi2Component) -> fmi2Status {
    unsafe {
        run(c, Call::EnterInitializationMode, |comp| {
            comp.instance.enter_initialization()?;
            Ok(Done::Ok)
        })
    }
}

/// # Safety
/// `c` from `fmi2Instantiate`.
#[no_mangle]
pub unsafe extern "C" fn fmi2ExitInitializationMode(c: fmi2Component) -> fmi2Status {
    unsafe {
        run(c, Call::ExitInitializationMode, |comp| {
            comp.instance.exit_initialization()?;
            let t = comp.instance.time();
            comp.logger.log(
                fmi2OK,
                Category::Events,
                &format!("initialized at the null equilibrium, t = {t} s"),
            );
            Ok(Done::Ok)
        })
    }
}

/// # Safety
/// `c` from `fmi2Instantiate`.
#[no_mangle]
pub unsafe extern "C" fn fmi2Terminate(c: fmi2Component) -> fmi2Status {
    unsafe {
        run(c, Call::Terminate, |comp| {
            let s = comp.instance.model().stats();
            comp.logger.log(
                fmi2OK,
                Category::Events,
                &format!(
                    "terminated at t = {} s ({} steps, {} rejected)",
                    comp.instance.time(),
                    s.steps,
                    s.rejected
                ),
            );
            Ok(Done::Ok)
        })
    }
}

/// Back to the state of a freshly instantiated instance (same name, callbacks, resource
/// location and logging switches as at instantiation).
///
/// # Safety
/// `c` from `fmi2Instantiate`.
#[no_mangle]
pub unsafe extern "C" fn fmi2Reset(c: fmi2Component) -> fmi2Status {
    unsafe {
        run(c, Call::Reset, |comp| {
            comp.instance = Instance::new(comp.instance.resources().cloned())?;
            comp.logger
                .set_debug_logging(comp.logging_on_at_instantiation, &[]);
            comp.logger.log(fmi2OK, Category::Events, "reset");
            Ok(Done::Ok)
        })
    }
}

// ---- Variable access ----------------------------------------------------------------

/// # Safety
/// `c` from `fmi2Instantiate`; `vr` and `value` hold `nvr` elements.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetReal(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Real,
) -> fmi2Status {
    unsafe {
        run(c, Call::GetReal, |comp| {
            let (vrs, out) = (slice_in(vr, nvr, "vr")?, slice_out(value, nvr, "value")?);
            comp.instance.get_real(comp.state, vrs, out)?;
            Ok(Done::Ok)
        })
    }
}

/// # Safety
/// As [`fmi2GetReal`].
#[no_mangle]
pub unsafe extern "C" fn fmi2GetInteger(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Integer,
) -> fmi2Status {
    unsafe {
        run(c, Call::GetInteger, |comp| {
            let (vrs, out) = (slice_in(vr, nvr, "vr")?, slice_out(value, nvr, "value")?);
            comp.instance.get_integer(comp.state, vrs, out)?;
            Ok(Done::Ok)
        })
    }
}

/// # Safety
/// As [`fmi2GetReal`].
#[no_mangle]
pub unsafe extern "C" fn fmi2GetBoolean(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    unsafe {
        run(c, Call::GetBoolean, |comp| {
            let (vrs, out) = (slice_in(vr, nvr, "vr")?, slice_out(value, nvr, "value")?);
            let mut b = vec![false; nvr];
            comp.instance.get_boolean(comp.state, vrs, &mut b)?;
            for (o, v) in out.iter_mut().zip(b) {
                *o = if v { 1 } else { 0 };
            }
            Ok(Done::Ok)
        })
    }
}

/// The FMU has no String variables: an error for any value reference.
///
/// # Safety
/// As [`fmi2GetReal`].
#[no_mangle]
pub unsafe extern "C" fn fmi2GetString(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2String,
) -> fmi2Status {
    unsafe {
        run(c, Call::GetString, |comp| {
            let (vrs, _) = (slice_in(vr, nvr, "vr")?, slice_out(value, nvr, "value")?);
            match vrs.first() {
                Some(r) => Err(comp.instance.string_variable(*r)),
                None => Ok(Done::Ok),
            }
        })
    }
}

/// # Safety
/// As [`fmi2GetReal`].
#[no_mangle]
pub unsafe extern "C" fn fmi2SetReal(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Real,
) -> fmi2Status {
    unsafe {
        run(c, Call::SetReal, |comp| {
            let (vrs, vals) = (slice_in(vr, nvr, "vr")?, slice_in(value, nvr, "value")?);
            comp.instance.set_real(comp.state, vrs, vals)?;
            Ok(Done::Ok)
        })
    }
}

/// # Safety
/// As [`fmi2GetReal`].
#[no_mangle]
pub unsafe extern "C" fn fmi2SetInteger(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Integer,
) -> fmi2Status {
    unsafe {
        run(c, Call::SetInteger, |comp| {
            let (vrs, vals) = (slice_in(vr, nvr, "vr")?, slice_in(value, nvr, "value")?);
            comp.instance.set_integer(comp.state, vrs, vals)?;
            Ok(Done::Ok)
        })
    }
}

/// The FMU has no Boolean inputs or parameters: an error naming the variable.
///
/// # Safety
/// As [`fmi2GetReal`].
#[no_mangle]
pub unsafe extern "C" fn fmi2SetBoolean(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Boolean,
) -> fmi2Status {
    unsafe {
        run(c, Call::SetBoolean, |comp| {
            let (vrs, _) = (slice_in(vr, nvr, "vr")?, slice_in(value, nvr, "value")?);
            comp.instance.set_boolean(comp.state, vrs)?;
            Ok(Done::Ok)
        })
    }
}

/// The FMU has no String variables: an error for any value reference.
///
/// # Safety
/// As [`fmi2GetReal`].
#[no_mangle]
pub unsafe extern "C" fn fmi2SetString(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2String,
) -> fmi2Status {
    unsafe {
        run(c, Call::SetString, |comp| {
            let (vrs, _) = (slice_in(vr, nvr, "vr")?, slice_in(value, nvr, "value")?);
            match vrs.first() {
                Some(r) => Err(comp.instance.string_variable(*r)),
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
unsafe fn store_state(slot: &mut fmi2FMUstate, snap: Snapshot) {
    if slot.is_null() {
        *slot = Box::into_raw(Box::new(snap)) as fmi2FMUstate;
    } else {
        // SAFETY: a live Box<Snapshot> by contract.
        unsafe { *(*slot as *mut Snapshot) = snap };
    }
}

/// # Safety
/// An FMU state of this FMU, not freed, or null.
unsafe fn state_arg<'a>(s: fmi2FMUstate) -> Result<&'a Snapshot, FmiError> {
    // SAFETY: the caller's contract.
    unsafe { (s as *const Snapshot).as_ref() }
        .ok_or_else(|| FmiError("the FMU state is NULL".into()))
}

/// # Safety
/// `c` from `fmi2Instantiate`; `state` valid, `*state` NULL or a live FMU state.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetFMUstate(c: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status {
    unsafe {
        run(c, Call::GetFMUstate, |comp| {
            let slot = out_arg(state, "FMUstate")?;
            store_state(slot, comp.instance.snapshot(comp.state));
            comp.logger.log(
                fmi2OK,
                Category::Events,
                &format!("FMU state saved at t = {} s", comp.instance.time()),
            );
            Ok(Done::Ok)
        })
    }
}

/// # Safety
/// `c` from `fmi2Instantiate`; `state` a live FMU state.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetFMUstate(c: fmi2Component, state: fmi2FMUstate) -> fmi2Status {
    unsafe {
        run(c, Call::SetFMUstate, |comp| {
            let snap = state_arg(state)?;
            comp.state = comp.instance.restore(snap)?;
            comp.logger.log(
                fmi2OK,
                Category::Events,
                &format!(
                    "FMU state restored: t = {} s, state {}",
                    comp.instance.time(),
                    comp.state.name()
                ),
            );
            Ok(Done::Ok)
        })
    }
}

/// Frees `*state` and sets it to NULL (a NULL `*state` is ignored).
///
/// # Safety
/// `c` from `fmi2Instantiate`; `state` valid, `*state` NULL or a live FMU state.
#[no_mangle]
pub unsafe extern "C" fn fmi2FreeFMUstate(
    c: fmi2Component,
    state: *mut fmi2FMUstate,
) -> fmi2Status {
    unsafe {
        run(c, Call::FreeFMUstate, |_| {
            // A NULL pointer, or a pointer to NULL, is nothing to free: the call is ignored.
            let Some(slot) = state.as_mut() else {
                return Ok(Done::Ok);
            };
            if !slot.is_null() {
                // SAFETY: from Box::into_raw in this file, not freed yet by contract.
                drop(Box::from_raw(*slot as *mut Snapshot));
                *slot = std::ptr::null_mut();
            }
            Ok(Done::Ok)
        })
    }
}

/// # Safety
/// `c` from `fmi2Instantiate`; `state` a live FMU state; `size` valid.
#[no_mangle]
pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
    c: fmi2Component,
    state: fmi2FMUstate,
    size: *mut usize,
) -> fmi2Status {
    unsafe {
        run(c, Call::SerializedFMUstateSize, |_| {
            let snap = state_arg(state)?;
            *out_arg(size, "size")? = state::serialize(snap).len();
            Ok(Done::Ok)
        })
    }
}

/// # Safety
/// `c` from `fmi2Instantiate`; `state` a live FMU state; `bytes` holds `size` bytes.
#[no_mangle]
pub unsafe extern "C" fn fmi2SerializeFMUstate(
    c: fmi2Component,
    state: fmi2FMUstate,
    bytes: *mut fmi2Byte,
    size: usize,
) -> fmi2Status {
    unsafe {
        run(c, Call::SerializeFMUstate, |_| {
            let data = state::serialize(state_arg(state)?);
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
/// `c` from `fmi2Instantiate`; `bytes` holds `size` bytes; `state` valid, `*state` NULL or a
/// live FMU state.
#[no_mangle]
pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
    c: fmi2Component,
    bytes: *const fmi2Byte,
    size: usize,
    state: *mut fmi2FMUstate,
) -> fmi2Status {
    unsafe {
        run(c, Call::DeSerializeFMUstate, |_| {
            let data = slice_in(bytes as *const u8, size, "serializedState")?;
            let slot = out_arg(state, "FMUstate")?;
            let snap = state::deserialize(data)
                .map_err(|e| FmiError(format!("serialized FMU state refused: {e}")))?;
            store_state(slot, snap);
            Ok(Done::Ok)
        })
    }
}

// ---- Derivatives (not provided) -----------------------------------------------------

/// Not provided (`providesDirectionalDerivative = false`): fmi2Error.
///
/// # Safety
/// `c` from `fmi2Instantiate`.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetDirectionalDerivative(
    c: fmi2Component,
    _v_unknown_ref: *const fmi2ValueReference,
    _n_unknown: usize,
    _v_known_ref: *const fmi2ValueReference,
    _n_known: usize,
    _dv_known: *const fmi2Real,
    _dv_unknown: *mut fmi2Real,
) -> fmi2Status {
    unsafe {
        run(c, Call::GetDirectionalDerivative, |_| {
            Err(FmiError(
                "not provided by this FMU (providesDirectionalDerivative = false)".into(),
            ))
        })
    }
}

/// Not supported (`canInterpolateInputs = false`): fmi2Error.
///
/// # Safety
/// `c` from `fmi2Instantiate`.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetRealInputDerivatives(
    c: fmi2Component,
    _vr: *const fmi2ValueReference,
    _nvr: usize,
    _order: *const fmi2Integer,
    _value: *const fmi2Real,
) -> fmi2Status {
    unsafe {
        run(c, Call::SetRealInputDerivatives, |_| {
            Err(FmiError(
                "input derivatives are not supported (canInterpolateInputs = false)".into(),
            ))
        })
    }
}

/// Not provided (`maxOutputDerivativeOrder = 0`): fmi2Error.
///
/// # Safety
/// `c` from `fmi2Instantiate`.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(
    c: fmi2Component,
    _vr: *const fmi2ValueReference,
    _nvr: usize,
    _order: *const fmi2Integer,
    _value: *mut fmi2Real,
) -> fmi2Status {
    unsafe {
        run(c, Call::GetRealOutputDerivatives, |_| {
            Err(FmiError(
                "output derivatives are not provided (maxOutputDerivativeOrder = 0)".into(),
            ))
        })
    }
}

// ---- Stepping and status --------------------------------------------------------------

/// Advances from `t` (the current time) by `h`. A step the solver cannot complete returns
/// fmi2Discard, the model left at its last accepted time (fmi2GetRealStatus with
/// fmi2LastSuccessfulTime).
///
/// # Safety
/// `c` from `fmi2Instantiate`.
#[no_mangle]
pub unsafe extern "C" fn fmi2DoStep(
    c: fmi2Component,
    t: fmi2Real,
    h: fmi2Real,
    _no_set_fmu_state_prior: fmi2Boolean,
) -> fmi2Status {
    unsafe {
        run(c, Call::DoStep, |comp| {
            match comp.instance.do_step(t, h)? {
                StepOutcome::Complete(r) => {
                    if comp.logger.is_enabled(Category::Solver) {
                        let w = r.work;
                        let msg = format!(
                        "step to t = {} s: {} steps, {} rejected, {} rhs, {} Jacobians, h in [{:e}, {:e}] s",
                        r.t, w.steps, w.rejected, w.rhs_evals, w.jac_evals, r.h_min_used, r.h_max_used
                    );
                        comp.logger.log(fmi2OK, Category::Solver, &msg);
                    }
                    Ok(Done::Ok)
                }
                StepOutcome::Discarded { t: last, reason } => {
                    let msg = format!("fmi2DoStep: step from t = {t} s by {h:e} s discarded: {reason}; last successful time {last} s");
                    comp.logger.log(fmi2Discard, Category::StatusDiscard, &msg);
                    Ok(Done::Discard)
                }
            }
        })
    }
}

/// Only legal while a step is in progress, which never happens (synchronous slave): the
/// table refuses it in every state this FMU reaches.
///
/// # Safety
/// `c` from `fmi2Instantiate`.
#[no_mangle]
pub unsafe extern "C" fn fmi2CancelStep(c: fmi2Component) -> fmi2Status {
    unsafe {
        run(c, Call::CancelStep, |_| {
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

/// fmi2Discard, logged: the slave cannot give this status (the standard's answer).
fn no_status(comp: &Component, call: Call, kind: fmi2StatusKind, why: &str) -> Outcome {
    comp.logger.log(
        fmi2Discard,
        Category::StatusDiscard,
        &format!("{}: no {} status: {why}", call.name(), kind_name(kind)),
    );
    Ok(Done::Discard)
}

/// Asynchronous stepping is not supported: fmi2Discard for every kind.
///
/// # Safety
/// `c` from `fmi2Instantiate`; `value` valid.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetStatus(
    c: fmi2Component,
    kind: fmi2StatusKind,
    value: *mut fmi2Status,
) -> fmi2Status {
    unsafe {
        run(c, Call::GetStatus, |comp| {
            let kind = status_kind(kind)?;
            out_arg(value, "value")?;
            no_status(
                comp,
                Call::GetStatus,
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
/// `c` from `fmi2Instantiate`; `value` valid.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetRealStatus(
    c: fmi2Component,
    kind: fmi2StatusKind,
    value: *mut fmi2Real,
) -> fmi2Status {
    unsafe {
        run(c, Call::GetRealStatus, |comp| {
            let kind = status_kind(kind)?;
            let out = out_arg(value, "value")?;
            if kind == ffi::fmi2LastSuccessfulTime {
                *out = comp.instance.last_successful_time();
                Ok(Done::Ok)
            } else {
                no_status(comp, Call::GetRealStatus, kind, "not a Real status")
            }
        })
    }
}

/// No Integer status kinds exist in FMI 2.0: fmi2Discard.
///
/// # Safety
/// `c` from `fmi2Instantiate`; `value` valid.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetIntegerStatus(
    c: fmi2Component,
    kind: fmi2StatusKind,
    value: *mut fmi2Integer,
) -> fmi2Status {
    unsafe {
        run(c, Call::GetIntegerStatus, |comp| {
            let kind = status_kind(kind)?;
            out_arg(value, "value")?;
            no_status(comp, Call::GetIntegerStatus, kind, "not an Integer status")
        })
    }
}

/// fmi2Terminated: always false (the slave never asks to end the simulation; after a
/// discarded step the importer may restore a saved FMU state). Other kinds: fmi2Discard.
///
/// # Safety
/// `c` from `fmi2Instantiate`; `value` valid.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetBooleanStatus(
    c: fmi2Component,
    kind: fmi2StatusKind,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    unsafe {
        run(c, Call::GetBooleanStatus, |comp| {
            let kind = status_kind(kind)?;
            let out = out_arg(value, "value")?;
            if kind == ffi::fmi2Terminated {
                *out = fmi2False as fmi2Boolean;
                Ok(Done::Ok)
            } else {
                no_status(comp, Call::GetBooleanStatus, kind, "not a Boolean status")
            }
        })
    }
}

/// fmi2PendingStatus: there is never a pending step, so fmi2Discard, as for other kinds.
///
/// # Safety
/// `c` from `fmi2Instantiate`; `value` valid.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetStringStatus(
    c: fmi2Component,
    kind: fmi2StatusKind,
    value: *mut fmi2String,
) -> fmi2Status {
    unsafe {
        run(c, Call::GetStringStatus, |comp| {
            let kind = status_kind(kind)?;
            out_arg(value, "value")?;
            no_status(
                comp,
                Call::GetStringStatus,
                kind,
                "no asynchronous step is pending",
            )
        })
    }
}

// ---- Every export checked against its typedef in fmi2.h -----------------------------

const _: fmi2GetTypesPlatformTYPE = Some(fmi2GetTypesPlatform);
const _: fmi2GetVersionTYPE = Some(fmi2GetVersion);
const _: fmi2SetDebugLoggingTYPE = Some(fmi2SetDebugLogging);
const _: fmi2InstantiateTYPE = Some(fmi2Instantiate);
const _: fmi2FreeInstanceTYPE = Some(fmi2FreeInstance);
const _: fmi2SetupExperimentTYPE = Some(fmi2SetupExperiment);
const _: fmi2EnterInitializationModeTYPE = Some(fmi2EnterInitializationMode);
const _: fmi2ExitInitializationModeTYPE = Some(fmi2ExitInitializationMode);
const _: fmi2TerminateTYPE = Some(fmi2Terminate);
const _: fmi2ResetTYPE = Some(fmi2Reset);
const _: fmi2GetRealTYPE = Some(fmi2GetReal);
const _: fmi2GetIntegerTYPE = Some(fmi2GetInteger);
const _: fmi2GetBooleanTYPE = Some(fmi2GetBoolean);
const _: fmi2GetStringTYPE = Some(fmi2GetString);
const _: fmi2SetRealTYPE = Some(fmi2SetReal);
const _: fmi2SetIntegerTYPE = Some(fmi2SetInteger);
const _: fmi2SetBooleanTYPE = Some(fmi2SetBoolean);
const _: fmi2SetStringTYPE = Some(fmi2SetString);
const _: fmi2GetFMUstateTYPE = Some(fmi2GetFMUstate);
const _: fmi2SetFMUstateTYPE = Some(fmi2SetFMUstate);
const _: fmi2FreeFMUstateTYPE = Some(fmi2FreeFMUstate);
const _: fmi2SerializedFMUstateSizeTYPE = Some(fmi2SerializedFMUstateSize);
const _: fmi2SerializeFMUstateTYPE = Some(fmi2SerializeFMUstate);
const _: fmi2DeSerializeFMUstateTYPE = Some(fmi2DeSerializeFMUstate);
const _: fmi2GetDirectionalDerivativeTYPE = Some(fmi2GetDirectionalDerivative);
const _: fmi2SetRealInputDerivativesTYPE = Some(fmi2SetRealInputDerivatives);
const _: fmi2GetRealOutputDerivativesTYPE = Some(fmi2GetRealOutputDerivatives);
const _: fmi2DoStepTYPE = Some(fmi2DoStep);
const _: fmi2CancelStepTYPE = Some(fmi2CancelStep);
const _: fmi2GetStatusTYPE = Some(fmi2GetStatus);
const _: fmi2GetRealStatusTYPE = Some(fmi2GetRealStatus);
const _: fmi2GetIntegerStatusTYPE = Some(fmi2GetIntegerStatus);
const _: fmi2GetBooleanStatusTYPE = Some(fmi2GetBooleanStatus);
const _: fmi2GetStringStatusTYPE = Some(fmi2GetStringStatus);
