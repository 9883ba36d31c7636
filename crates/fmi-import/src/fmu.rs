//! The loaded FMU binary ([`Fmu`]) and its instances ([`Instance`]) with the raw calls:
//! each returns the FMU's status as it is (the checked calls are in `checked.rs`).

use std::ffi::{c_char, c_int, c_uint, c_void, CStr, CString};
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use crate::api::*;
use crate::Error;

/// The path of the cdylib `lib<stem>.so` (`<stem>.dll` on Windows) that `cargo test` built
/// with the calling test. `cargo test` builds the library (cdylib and rlib) into
/// `target/<profile>/deps/`, next to the test binary, and does not copy it up to
/// `target/<profile>/` (only `cargo build` does); so the test binary's own folder comes
/// first, then its parent, then `target/debug` of the workspace.
pub fn library_path_of(stem: &str) -> PathBuf {
    let name = libloading::library_filename(stem);
    let exe = std::env::current_exe().expect("test binary path");
    let deps = exe.parent().expect("target/<profile>/deps").to_path_buf();
    let mut candidates = vec![deps.join(&name)];
    if let Some(profile_dir) = deps.parent() {
        candidates.push(profile_dir.join(&name));
    }
    candidates.push(
        PathBuf::from(env!("CARGO_MANIFEST_DIR"))
            .join("../../target")
            .join("debug")
            .join(&name),
    );
    candidates
        .iter()
        .find(|p| p.exists())
        .cloned()
        .unwrap_or_else(|| panic!("the FMU binary is in none of {candidates:?}"))
}

/// The loaded FMU binary.
pub struct Fmu {
    pub api: Api,
    /// The GUID [`Fmu::instantiate`] passes.
    pub guid: String,
    // Dropped last: the function pointers in `api` point into it.
    _lib: libloading::Library,
}

impl Fmu {
    /// Loads the FMU binary at `path`, whose GUID is `guid`, and looks up its 44 functions.
    pub fn open(path: &Path, guid: &str) -> Result<Fmu, Error> {
        // SAFETY: loading a library runs its initialisers; this is the FMU to be imported,
        // whose initialisers (Rust's std runtime) do nothing unusual.
        let lib = unsafe { libloading::Library::new(path) }.map_err(|e| Error::Load {
            path: path.to_path_buf(),
            reason: e.to_string(),
        })?;
        let api = Api::load(&lib).map_err(|(names, reason)| Error::Missing { names, reason })?;
        Ok(Fmu {
            api,
            guid: guid.to_string(),
            _lib: lib,
        })
    }

    /// The FMU binary `lib<stem>.so` built with the tests ([`library_path_of`]), whose GUID
    /// is `guid`; panics if it does not load.
    pub fn load_named(stem: &str, guid: &str) -> Fmu {
        let path = library_path_of(stem);
        Fmu::open(&path, guid).unwrap_or_else(|e| panic!("{e}"))
    }

    pub fn types_platform(&self) -> String {
        // SAFETY: the FMU returns a static NUL-terminated string.
        unsafe { CStr::from_ptr((self.api.get_types_platform)()) }
            .to_string_lossy()
            .into_owned()
    }

    pub fn version(&self) -> String {
        // SAFETY: the FMU returns a static NUL-terminated string.
        unsafe { CStr::from_ptr((self.api.get_version)()) }
            .to_string_lossy()
            .into_owned()
    }

    /// Instantiates a co-simulation instance with the right GUID; panics on NULL.
    pub fn instantiate(&self, name: &str) -> Instance<'_> {
        self.try_instantiate(name, CO_SIMULATION, &self.guid, None, false)
            .expect("fmi2Instantiate returned NULL")
    }

    /// Instantiates a Model Exchange instance with the right GUID; panics on NULL.
    pub fn instantiate_me(&self, name: &str) -> Instance<'_> {
        self.try_instantiate(name, MODEL_EXCHANGE, &self.guid, None, false)
            .expect("fmi2Instantiate (fmi2ModelExchange) returned NULL")
    }

    /// Instantiates with the given arguments; Err(log) if fmi2Instantiate returned NULL.
    /// The callback structure is dropped right after the call (the standard lets the FMU
    /// keep its own copy, and the tests show that it does); no memory functions are given
    /// (the project's FMUs allocate with Rust's allocator).
    pub fn try_instantiate(
        &self,
        name: &str,
        fmu_type: c_uint,
        guid: &str,
        resources: Option<&str>,
        logging_on: bool,
    ) -> Result<Instance<'_>, Vec<LogEntry>> {
        let log = Box::new(Mutex::new(Vec::new()));
        let callbacks = Box::new(CallbackFunctions {
            logger: Some(record_log),
            allocate_memory: None,
            free_memory: None,
            step_finished: None,
            component_environment: &*log as *const Mutex<Vec<LogEntry>> as *mut c_void,
        });
        let c_string = |s: &str| CString::new(s).expect("an argument without NUL");
        let name_c = c_string(name);
        let guid_c = c_string(guid);
        let res_c = resources.map(c_string);
        // SAFETY: valid NUL-terminated strings (or NULL) and a live callback structure; the
        // logger's environment is the boxed log, which lives as long as the instance.
        let c = unsafe {
            (self.api.instantiate)(
                name_c.as_ptr(),
                fmu_type,
                guid_c.as_ptr(),
                res_c.as_ref().map_or(std::ptr::null(), |r| r.as_ptr()),
                &*callbacks,
                0,
                logging_on as c_int,
            )
        };
        drop(callbacks);
        if c.is_null() {
            return Err(log.into_inner().unwrap_or_else(|e| e.into_inner()));
        }
        Ok(Instance { fmu: self, c, log })
    }
}

/// One logger call.
#[derive(Debug, Clone, PartialEq)]
pub struct LogEntry {
    pub instance: String,
    pub status: Status,
    pub category: String,
    /// The format string as passed.
    pub format: String,
    /// The message: the format as printf prints it with no argument (`%%` read as `%`).
    pub message: String,
}

impl std::fmt::Display for LogEntry {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "[{}] {} (status {}): {}",
            self.instance, self.category, self.status, self.message
        )
    }
}

/// # Safety
/// `p` is null or NUL-terminated.
unsafe fn text(p: *const c_char) -> String {
    if p.is_null() {
        "(NULL)".into()
    } else {
        // SAFETY: non-null and NUL-terminated by contract.
        unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
    }
}

/// The logger: appends the entry to the instance's log, the `env` pointer.
unsafe extern "C" fn record_log(
    env: C,
    instance: *const c_char,
    status: Status,
    category: *const c_char,
    format: *const c_char,
) {
    // SAFETY: the FMU passes NUL-terminated strings valid for the duration of the call.
    let (instance, category, format) = unsafe { (text(instance), text(category), text(format)) };
    let entry = LogEntry {
        instance,
        status,
        category,
        message: format.replace("%%", "%"),
        format,
    };
    // SAFETY: `env` is the instance's boxed log (try_instantiate), alive while the FMU
    // may call back.
    let log = unsafe { &*(env as *const Mutex<Vec<LogEntry>>) };
    log.lock().unwrap_or_else(|e| e.into_inner()).push(entry);
}

/// A live FMU instance; freed on drop.
pub struct Instance<'a> {
    fmu: &'a Fmu,
    pub c: C,
    log: Box<Mutex<Vec<LogEntry>>>,
}

// SAFETY: an instance is used by one thread at a time (it is moved, never shared).
unsafe impl Send for Instance<'_> {}

/// A saved FMU state of an instance (freed by the caller through the instance).
pub struct FmuState(pub *mut c_void);

// Every `unsafe` block below calls one FMI function of this instance's library with the
// live instance pointer and buffers of the lengths passed.
impl Instance<'_> {
    pub fn api(&self) -> &Api {
        &self.fmu.api
    }

    pub fn logs(&self) -> Vec<LogEntry> {
        self.log.lock().unwrap_or_else(|e| e.into_inner()).clone()
    }

    pub fn take_logs(&self) -> Vec<LogEntry> {
        std::mem::take(&mut *self.log.lock().unwrap_or_else(|e| e.into_inner()))
    }

    /// Whether a logged message contains every one of `parts`.
    pub fn logged(&self, parts: &[&str]) -> bool {
        self.logs()
            .iter()
            .any(|e| parts.iter().all(|p| e.message.contains(p)))
    }

    pub fn all_messages(&self) -> String {
        self.logs()
            .iter()
            .map(|e| format!("[{} {}] {}", e.status, e.category, e.message))
            .collect::<Vec<_>>()
            .join("\n")
    }

    pub fn set_debug_logging(&self, on: bool, categories: &[&str]) -> Status {
        let cs: Vec<CString> = categories
            .iter()
            .map(|c| CString::new(*c).expect("a category without NUL"))
            .collect();
        let ps: Vec<*const c_char> = cs.iter().map(|c| c.as_ptr()).collect();
        unsafe { (self.api().set_debug_logging)(self.c, on as c_int, ps.len(), ps.as_ptr()) }
    }

    pub fn setup(&self, tolerance: Option<f64>, start: f64, stop: Option<f64>) -> Status {
        unsafe {
            (self.api().setup_experiment)(
                self.c,
                tolerance.is_some() as c_int,
                tolerance.unwrap_or(0.0),
                start,
                stop.is_some() as c_int,
                stop.unwrap_or(0.0),
            )
        }
    }

    pub fn enter_init(&self) -> Status {
        unsafe { (self.api().enter_initialization_mode)(self.c) }
    }

    pub fn exit_init(&self) -> Status {
        unsafe { (self.api().exit_initialization_mode)(self.c) }
    }

    /// Setup at t0 = 0, enter and exit initialization; panics unless all are OK.
    pub fn initialize(&self) {
        assert_eq!(self.setup(None, 0.0, None), OK, "{}", self.all_messages());
        assert_eq!(self.enter_init(), OK, "{}", self.all_messages());
        assert_eq!(self.exit_init(), OK, "{}", self.all_messages());
    }

    pub fn terminate(&self) -> Status {
        unsafe { (self.api().terminate)(self.c) }
    }

    pub fn reset(&self) -> Status {
        unsafe { (self.api().reset)(self.c) }
    }

    /// fmi2DoStep with noSetFMUStatePriorToCurrentPoint = false.
    pub fn do_step(&self, t: f64, h: f64) -> Status {
        unsafe { (self.api().do_step)(self.c, t, h, 0) }
    }

    pub fn get_real(&self, vrs: &[u32]) -> (Status, Vec<f64>) {
        let mut v = vec![f64::NAN; vrs.len()];
        let s = unsafe { (self.api().get_real)(self.c, vrs.as_ptr(), vrs.len(), v.as_mut_ptr()) };
        (s, v)
    }

    /// The one real `vr`; panics unless fmi2GetReal returns OK.
    pub fn real(&self, vr: u32) -> f64 {
        let (s, v) = self.get_real(&[vr]);
        assert_eq!(s, OK, "fmi2GetReal({vr}): {}", self.all_messages());
        v[0]
    }

    /// fmi2GetDirectionalDerivative: `dv_unknown = J dv_known`.
    pub fn directional_derivative(
        &self,
        unknown: &[u32],
        known: &[u32],
        dv_known: &[f64],
    ) -> (Status, Vec<f64>) {
        assert_eq!(known.len(), dv_known.len());
        let mut out = vec![f64::NAN; unknown.len()];
        let s = unsafe {
            (self.api().get_directional_derivative)(
                self.c,
                unknown.as_ptr(),
                unknown.len(),
                known.as_ptr(),
                known.len(),
                dv_known.as_ptr(),
                out.as_mut_ptr(),
            )
        };
        (s, out)
    }

    pub fn set_real(&self, vrs: &[u32], values: &[f64]) -> Status {
        assert_eq!(vrs.len(), values.len());
        unsafe { (self.api().set_real)(self.c, vrs.as_ptr(), vrs.len(), values.as_ptr()) }
    }

    /// fmi2SetRealInputDerivatives: the derivatives of `orders` of the inputs `vrs`.
    pub fn set_real_input_derivatives(
        &self,
        vrs: &[u32],
        orders: &[i32],
        values: &[f64],
    ) -> Status {
        assert!(vrs.len() == orders.len() && orders.len() == values.len());
        unsafe {
            (self.api().set_real_input_derivatives)(
                self.c,
                vrs.as_ptr(),
                vrs.len(),
                orders.as_ptr(),
                values.as_ptr(),
            )
        }
    }

    pub fn get_integer(&self, vrs: &[u32]) -> (Status, Vec<i32>) {
        let mut v = vec![i32::MIN; vrs.len()];
        let s =
            unsafe { (self.api().get_integer)(self.c, vrs.as_ptr(), vrs.len(), v.as_mut_ptr()) };
        (s, v)
    }

    pub fn set_integer(&self, vrs: &[u32], values: &[i32]) -> Status {
        assert_eq!(vrs.len(), values.len());
        unsafe { (self.api().set_integer)(self.c, vrs.as_ptr(), vrs.len(), values.as_ptr()) }
    }

    pub fn get_boolean(&self, vrs: &[u32]) -> (Status, Vec<i32>) {
        let mut v = vec![-1; vrs.len()];
        let s =
            unsafe { (self.api().get_boolean)(self.c, vrs.as_ptr(), vrs.len(), v.as_mut_ptr()) };
        (s, v)
    }

    pub fn set_boolean(&self, vrs: &[u32], values: &[i32]) -> Status {
        assert_eq!(vrs.len(), values.len());
        unsafe { (self.api().set_boolean)(self.c, vrs.as_ptr(), vrs.len(), values.as_ptr()) }
    }

    pub fn get_state(&self) -> (Status, FmuState) {
        let mut p = std::ptr::null_mut();
        let s = unsafe { (self.api().get_fmu_state)(self.c, &mut p) };
        (s, FmuState(p))
    }

    /// Saves into an existing state (the standard's in-place form).
    pub fn get_state_into(&self, state: &mut FmuState) -> Status {
        unsafe { (self.api().get_fmu_state)(self.c, &mut state.0) }
    }

    pub fn set_state(&self, state: &FmuState) -> Status {
        unsafe { (self.api().set_fmu_state)(self.c, state.0) }
    }

    pub fn free_state(&self, state: &mut FmuState) -> Status {
        unsafe { (self.api().free_fmu_state)(self.c, &mut state.0) }
    }

    pub fn serialize(&self, state: &FmuState) -> (Status, Vec<u8>) {
        let mut size = 0usize;
        let s = unsafe { (self.api().serialized_fmu_state_size)(self.c, state.0, &mut size) };
        if s != OK {
            return (s, vec![]);
        }
        let mut buf = vec![0u8; size];
        let s = unsafe {
            (self.api().serialize_fmu_state)(self.c, state.0, buf.as_mut_ptr() as *mut c_char, size)
        };
        (s, buf)
    }

    pub fn deserialize(&self, bytes: &[u8]) -> (Status, FmuState) {
        let mut p = std::ptr::null_mut();
        let s = unsafe {
            (self.api().deserialize_fmu_state)(
                self.c,
                bytes.as_ptr() as *const c_char,
                bytes.len(),
                &mut p,
            )
        };
        (s, FmuState(p))
    }

    pub fn real_status(&self, kind: c_uint) -> (Status, f64) {
        let mut v = f64::NAN;
        let s = unsafe { (self.api().get_real_status)(self.c, kind, &mut v) };
        (s, v)
    }

    pub fn boolean_status(&self, kind: c_uint) -> (Status, i32) {
        let mut v = -1;
        let s = unsafe { (self.api().get_boolean_status)(self.c, kind, &mut v) };
        (s, v)
    }

    pub fn status(&self, kind: c_uint) -> (Status, Status) {
        let mut v = 99;
        let s = unsafe { (self.api().get_status)(self.c, kind, &mut v) };
        (s, v)
    }

    // ---- Model Exchange (section 3.2) ----

    pub fn enter_event_mode(&self) -> Status {
        unsafe { (self.api().enter_event_mode)(self.c) }
    }

    /// fmi2NewDiscreteStates: the status and the event info (NaN time where not set).
    pub fn new_discrete_states(&self) -> (Status, EventInfo) {
        let mut info = EventInfo {
            new_discrete_states_needed: 99,
            terminate_simulation: 99,
            nominals_of_continuous_states_changed: 99,
            values_of_continuous_states_changed: 99,
            next_event_time_defined: 99,
            next_event_time: f64::NAN,
        };
        let s = unsafe { (self.api().new_discrete_states)(self.c, &mut info) };
        (s, info)
    }

    pub fn enter_continuous_time_mode(&self) -> Status {
        unsafe { (self.api().enter_continuous_time_mode)(self.c) }
    }

    /// fmi2CompletedIntegratorStep: (status, enterEventMode, terminateSimulation).
    pub fn completed_integrator_step(&self) -> (Status, bool, bool) {
        let (mut e, mut t) = (99, 99);
        let s = unsafe { (self.api().completed_integrator_step)(self.c, 1, &mut e, &mut t) };
        (s, e != 0, t != 0)
    }

    pub fn set_time(&self, t: f64) -> Status {
        unsafe { (self.api().set_time)(self.c, t) }
    }

    pub fn set_continuous_states(&self, x: &[f64]) -> Status {
        unsafe { (self.api().set_continuous_states)(self.c, x.as_ptr(), x.len()) }
    }

    /// fmi2GetDerivatives for `n` states.
    pub fn derivatives(&self, n: usize) -> (Status, Vec<f64>) {
        let mut v = vec![f64::NAN; n];
        let s = unsafe { (self.api().get_derivatives)(self.c, v.as_mut_ptr(), n) };
        (s, v)
    }

    /// fmi2GetEventIndicators for `n` indicators.
    pub fn event_indicators(&self, n: usize) -> (Status, Vec<f64>) {
        let mut v = vec![f64::NAN; n];
        let s = unsafe { (self.api().get_event_indicators)(self.c, v.as_mut_ptr(), n) };
        (s, v)
    }

    /// fmi2GetContinuousStates for `n` states.
    pub fn continuous_states(&self, n: usize) -> (Status, Vec<f64>) {
        let mut v = vec![f64::NAN; n];
        let s = unsafe { (self.api().get_continuous_states)(self.c, v.as_mut_ptr(), n) };
        (s, v)
    }

    /// fmi2GetNominalsOfContinuousStates for `n` states.
    pub fn nominals(&self, n: usize) -> (Status, Vec<f64>) {
        let mut v = vec![f64::NAN; n];
        let s =
            unsafe { (self.api().get_nominals_of_continuous_states)(self.c, v.as_mut_ptr(), n) };
        (s, v)
    }
}

impl Drop for Instance<'_> {
    fn drop(&mut self) {
        // SAFETY: the instance came from this library's fmi2Instantiate and is freed once;
        // the library outlives it (the instance borrows the Fmu).
        unsafe { (self.fmu.api.free_instance)(self.c) }
    }
}
