//! A tiny FMI 2.0 co-simulation importer: loads the just-built shared library with
//! libloading and drives it through its C API (instantiate, setup, initialise, doStep loop),
//! so that the cross-check reference result is produced by the exact binary that goes into
//! the archive, through the same entry points an importing tool uses.
//!
//! This is the packager's only FFI layer, hence the only place with `unsafe`. Every call's
//! status is checked; the first failure becomes an error naming the FMI function, and the
//! FMU's own log messages are kept so the error can say why.
//!
//! The C types are written out here from the FMI 2.0 standard's description of them
//! (pointers, `int` booleans and statuses, `double` reals); nothing is generated.

use std::ffi::{c_char, c_int, c_void, CStr, CString};
use std::path::Path;
use std::sync::Mutex;

use libloading::{Library, Symbol};

type Component = *mut c_void;
type Status = c_int;
const OK: Status = 0;
const WARNING: Status = 1;
const CO_SIMULATION: c_int = 1;

/// The logger as the FMU calls it. The standard declares it variadic (a printf format and
/// its arguments); defining a C-variadic function is not stable Rust, and this FMU passes
/// no argument: the message is the format itself, with every `%` doubled (see the fmi2
/// crate's log.rs). So the logger takes the five fixed parameters and prints the format as
/// printf would with no conversion: `%%` read as `%`.
type Logger = extern "C" fn(*mut c_void, *const c_char, Status, *const c_char, *const c_char);

#[repr(C)]
struct CallbackFunctions {
    logger: Logger,
    allocate_memory: unsafe extern "C" fn(usize, usize) -> *mut c_void,
    free_memory: unsafe extern "C" fn(*mut c_void),
    step_finished: Option<extern "C" fn(*mut c_void, Status)>,
    component_environment: *mut c_void,
}

extern "C" {
    fn calloc(n: usize, size: usize) -> *mut c_void;
    fn free(p: *mut c_void);
}

/// Messages the FMU logged through the callback (the logger has no Rust context pointer
/// of its own, so they are collected here; the packager runs one instance at a time).
static LOG: Mutex<Vec<String>> = Mutex::new(Vec::new());

extern "C" fn logger(
    _env: *mut c_void,
    instance: *const c_char,
    status: Status,
    category: *const c_char,
    format: *const c_char,
) {
    let text = |p: *const c_char| {
        if p.is_null() {
            String::new()
        } else {
            // SAFETY: the FMU passes NUL-terminated strings valid for the duration of the call.
            unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
        }
    };
    let message = text(format).replace("%%", "%");
    let line = format!(
        "[{}] {} (status {status}): {message}",
        text(instance),
        text(category)
    );
    if let Ok(mut log) = LOG.lock() {
        log.push(line);
    }
}

type InstantiateFn = unsafe extern "C" fn(
    *const c_char,
    c_int,
    *const c_char,
    *const c_char,
    *const CallbackFunctions,
    c_int,
    c_int,
) -> Component;
type SetupFn = unsafe extern "C" fn(Component, c_int, f64, f64, c_int, f64) -> Status;
type ComponentFn = unsafe extern "C" fn(Component) -> Status;
type FreeFn = unsafe extern "C" fn(Component);
type SetRealFn = unsafe extern "C" fn(Component, *const u32, usize, *const f64) -> Status;
type GetRealFn = unsafe extern "C" fn(Component, *const u32, usize, *mut f64) -> Status;
type GetBoolFn = unsafe extern "C" fn(Component, *const u32, usize, *mut c_int) -> Status;
type DoStepFn = unsafe extern "C" fn(Component, f64, f64, c_int) -> Status;

/// One instance of the FMU, instantiated for co-simulation. Freed on drop.
pub struct Instance {
    // The function pointers below point into `_lib`, which outlives them (dropped last).
    instance: Component,
    setup: SetupFn,
    enter_init: ComponentFn,
    exit_init: ComponentFn,
    set_real: SetRealFn,
    get_real: GetRealFn,
    get_boolean: GetBoolFn,
    do_step: DoStepFn,
    terminate: ComponentFn,
    free_instance: FreeFn,
    _callbacks: Box<CallbackFunctions>,
    _lib: Library,
}

fn symbol<T: Copy>(lib: &Library, name: &str) -> Result<T, String> {
    // SAFETY: the type T given at each call site is the FMI 2.0 signature of `name`.
    let s: Symbol<T> = unsafe { lib.get(name.as_bytes()) }
        .map_err(|e| format!("the library does not export {name}: {e}"))?;
    Ok(*s)
}

fn take_log() -> String {
    let mut log = LOG
        .lock()
        .map(|mut l| std::mem::take(&mut *l))
        .unwrap_or_default();
    log.truncate(5);
    if log.is_empty() {
        String::new()
    } else {
        format!("; FMU log: {}", log.join(" | "))
    }
}

fn check(status: Status, what: &str) -> Result<(), String> {
    if status == OK || status == WARNING {
        Ok(())
    } else {
        Err(format!("{what} returned status {status}{}", take_log()))
    }
}

impl Instance {
    /// Loads `lib` and instantiates it as a co-simulation FMU with this GUID.
    pub fn load(lib: &Path, guid: &str) -> Result<Instance, String> {
        // SAFETY: loading a library runs its initialisers; this is the FMU under test.
        let library = unsafe { Library::new(lib) }
            .map_err(|e| format!("cannot load {}: {e}", lib.display()))?;
        let instantiate: InstantiateFn = symbol(&library, "fmi2Instantiate")?;
        let setup = symbol(&library, "fmi2SetupExperiment")?;
        let enter_init = symbol(&library, "fmi2EnterInitializationMode")?;
        let exit_init = symbol(&library, "fmi2ExitInitializationMode")?;
        let set_real = symbol(&library, "fmi2SetReal")?;
        let get_real = symbol(&library, "fmi2GetReal")?;
        let get_boolean = symbol(&library, "fmi2GetBoolean")?;
        let do_step = symbol(&library, "fmi2DoStep")?;
        let terminate = symbol(&library, "fmi2Terminate")?;
        let free_instance = symbol(&library, "fmi2FreeInstance")?;

        let dir = lib
            .parent()
            .and_then(|d| d.canonicalize().ok())
            .unwrap_or_else(|| ".".into());
        let resources =
            CString::new(format!("file://{}", dir.display())).map_err(|e| e.to_string())?;
        let name = CString::new("fmu-pack").expect("no NUL in a literal");
        let guid_c = CString::new(guid).map_err(|e| e.to_string())?;
        let callbacks = Box::new(CallbackFunctions {
            logger,
            allocate_memory: calloc,
            free_memory: free,
            step_finished: None,
            component_environment: std::ptr::null_mut(),
        });
        take_log();
        // SAFETY: all pointers are valid NUL-terminated strings or a live callback structure
        // that stays alive (boxed, owned by the instance) as long as the instance.
        let instance = unsafe {
            instantiate(
                name.as_ptr(),
                CO_SIMULATION,
                guid_c.as_ptr(),
                resources.as_ptr(),
                &*callbacks,
                0,
                0,
            )
        };
        if instance.is_null() {
            return Err(format!("fmi2Instantiate returned NULL{}", take_log()));
        }
        Ok(Instance {
            instance,
            setup,
            enter_init,
            exit_init,
            set_real,
            get_real,
            get_boolean,
            do_step,
            terminate,
            free_instance,
            _callbacks: callbacks,
            _lib: library,
        })
    }

    /// fmi2SetupExperiment, then fmi2EnterInitializationMode.
    pub fn setup(&mut self, tolerance: f64, start: f64, stop: f64) -> Result<(), String> {
        // SAFETY: live instance of this library.
        check(
            unsafe { (self.setup)(self.instance, 1, tolerance, start, 1, stop) },
            "fmi2SetupExperiment",
        )?;
        check(
            unsafe { (self.enter_init)(self.instance) },
            "fmi2EnterInitializationMode",
        )
    }

    pub fn exit_initialization(&mut self) -> Result<(), String> {
        // SAFETY: live instance of this library.
        check(
            unsafe { (self.exit_init)(self.instance) },
            "fmi2ExitInitializationMode",
        )
    }

    pub fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Result<(), String> {
        assert_eq!(vrs.len(), values.len());
        // SAFETY: both slices hold vrs.len() elements.
        check(
            unsafe { (self.set_real)(self.instance, vrs.as_ptr(), vrs.len(), values.as_ptr()) },
            "fmi2SetReal",
        )
    }

    pub fn get_real(&mut self, vrs: &[u32]) -> Result<Vec<f64>, String> {
        let mut out = vec![0.0; vrs.len()];
        // SAFETY: both buffers hold vrs.len() elements.
        check(
            unsafe { (self.get_real)(self.instance, vrs.as_ptr(), vrs.len(), out.as_mut_ptr()) },
            "fmi2GetReal",
        )?;
        Ok(out)
    }

    pub fn get_boolean(&mut self, vrs: &[u32]) -> Result<Vec<bool>, String> {
        let mut out: Vec<c_int> = vec![0; vrs.len()];
        // SAFETY: both buffers hold vrs.len() elements.
        check(
            unsafe { (self.get_boolean)(self.instance, vrs.as_ptr(), vrs.len(), out.as_mut_ptr()) },
            "fmi2GetBoolean",
        )?;
        Ok(out.into_iter().map(|b| b != 0).collect())
    }

    pub fn do_step(&mut self, t: f64, h: f64) -> Result<(), String> {
        // SAFETY: live instance of this library.
        check(
            unsafe { (self.do_step)(self.instance, t, h, 1) },
            &format!("fmi2DoStep at t = {t}"),
        )
    }

    pub fn terminate(&mut self) -> Result<(), String> {
        // SAFETY: live instance of this library.
        check(unsafe { (self.terminate)(self.instance) }, "fmi2Terminate")
    }
}

impl Drop for Instance {
    fn drop(&mut self) {
        // SAFETY: the instance came from this library's fmi2Instantiate and is freed once,
        // before the library itself is unloaded (fields drop after this body).
        unsafe { (self.free_instance)(self.instance) };
    }
}
