//! The FMI 2.0 C declarations as an importer needs them: the status and kind constants, the
//! callback and event-info structures and the 44 functions' signatures (the 34 common and
//! co-simulation ones, then the 10 of Model Exchange, which every FMU of the project
//! exports: the co-simulation-only ones refuse them), written from the standard's text
//! (sections 2.1, 3.2 and 4.2).
//!
//! The logger. In C it is variadic, `logger(env, name, status, category, format, ...)`.
//! Defining a C-variadic function is not stable Rust, so the callback here takes the five
//! fixed parameters only and never reads a variadic argument. That suffices for the
//! project's FMUs, which pass each message as the format itself with every `%` doubled and
//! no argument (a test checks it): the recorded message is the format with `%%` read as
//! `%`, as printf would print it.

use std::ffi::{c_char, c_int, c_uint, c_void};

/// fmi2Status (a C enum: `unsigned int` on both platforms).
pub type Status = c_uint;
pub const OK: Status = 0;
pub const WARNING: Status = 1;
pub const DISCARD: Status = 2;
pub const ERROR: Status = 3;
pub const FATAL: Status = 4;

/// fmi2Type.
pub const MODEL_EXCHANGE: c_uint = 0;
pub const CO_SIMULATION: c_uint = 1;

/// fmi2StatusKind.
pub const DO_STEP_STATUS: c_uint = 0;
pub const PENDING_STATUS: c_uint = 1;
pub const LAST_SUCCESSFUL_TIME: c_uint = 2;
pub const TERMINATED: c_uint = 3;

/// fmi2Component.
pub type C = *mut c_void;
type Vr = c_uint;

/// The logger as declared here (see the module documentation).
pub type Logger = unsafe extern "C" fn(C, *const c_char, Status, *const c_char, *const c_char);

/// fmi2CallbackFunctions.
#[repr(C)]
pub struct CallbackFunctions {
    pub logger: Option<Logger>,
    pub allocate_memory: Option<unsafe extern "C" fn(usize, usize) -> *mut c_void>,
    pub free_memory: Option<unsafe extern "C" fn(*mut c_void)>,
    pub step_finished: Option<unsafe extern "C" fn(C, Status)>,
    pub component_environment: C,
}

/// fmi2EventInfo (fmi2NewDiscreteStates).
#[repr(C)]
#[derive(Debug, Default, Clone, Copy, PartialEq)]
pub struct EventInfo {
    pub new_discrete_states_needed: c_int,
    pub terminate_simulation: c_int,
    pub nominals_of_continuous_states_changed: c_int,
    pub values_of_continuous_states_changed: c_int,
    pub next_event_time_defined: c_int,
    pub next_event_time: f64,
}

macro_rules! api {
    ($($field:ident : $name:literal => fn($($arg:ty),*) $(-> $ret:ty)?;)*) => {
        /// The 44 functions, looked up by name.
        pub struct Api { $(pub $field: unsafe extern "C" fn($($arg),*) $(-> $ret)?,)* }
        impl Api {
            /// Looks up the 44 functions; Err(the names missing, the loader's reason for
            /// the first) unless all are there.
            pub(crate) fn load(lib: &libloading::Library) -> Result<Api, (Vec<&'static str>, String)> {
                let mut missing = Vec::new();
                let mut reason = String::new();
                for name in NAMES {
                    // SAFETY: only looks the symbol up (as a plain address, never called).
                    let found = unsafe { lib.get::<*const c_void>(format!("{name}\0").as_bytes()) };
                    if let Err(e) = found {
                        if missing.is_empty() {
                            reason = e.to_string();
                        }
                        missing.push(*name);
                    }
                }
                if !missing.is_empty() {
                    return Err((missing, reason));
                }
                // SAFETY: each symbol is the FMI function of that name, whose C signature
                // is the one written beside it (the standard's).
                unsafe {
                    Ok(Api { $($field: *lib
                        .get::<unsafe extern "C" fn($($arg),*) $(-> $ret)?>(concat!($name, "\0").as_bytes())
                        .map_err(|e| (vec![$name], e.to_string()))?,)* })
                }
            }
        }
        /// The C names of the 44 functions.
        pub const NAMES: &[&str] = &[$($name),*];
    };
}

api! {
    get_types_platform: "fmi2GetTypesPlatform" => fn() -> *const c_char;
    get_version: "fmi2GetVersion" => fn() -> *const c_char;
    set_debug_logging: "fmi2SetDebugLogging" => fn(C, c_int, usize, *const *const c_char) -> Status;
    instantiate: "fmi2Instantiate" => fn(*const c_char, c_uint, *const c_char, *const c_char, *const CallbackFunctions, c_int, c_int) -> C;
    free_instance: "fmi2FreeInstance" => fn(C);
    setup_experiment: "fmi2SetupExperiment" => fn(C, c_int, f64, f64, c_int, f64) -> Status;
    enter_initialization_mode: "fmi2EnterInitializationMode" => fn(C) -> Status;
    exit_initialization_mode: "fmi2ExitInitializationMode" => fn(C) -> Status;
    terminate: "fmi2Terminate" => fn(C) -> Status;
    reset: "fmi2Reset" => fn(C) -> Status;
    get_real: "fmi2GetReal" => fn(C, *const Vr, usize, *mut f64) -> Status;
    get_integer: "fmi2GetInteger" => fn(C, *const Vr, usize, *mut c_int) -> Status;
    get_boolean: "fmi2GetBoolean" => fn(C, *const Vr, usize, *mut c_int) -> Status;
    get_string: "fmi2GetString" => fn(C, *const Vr, usize, *mut *const c_char) -> Status;
    set_real: "fmi2SetReal" => fn(C, *const Vr, usize, *const f64) -> Status;
    set_integer: "fmi2SetInteger" => fn(C, *const Vr, usize, *const c_int) -> Status;
    set_boolean: "fmi2SetBoolean" => fn(C, *const Vr, usize, *const c_int) -> Status;
    set_string: "fmi2SetString" => fn(C, *const Vr, usize, *const *const c_char) -> Status;
    get_fmu_state: "fmi2GetFMUstate" => fn(C, *mut *mut c_void) -> Status;
    set_fmu_state: "fmi2SetFMUstate" => fn(C, *mut c_void) -> Status;
    free_fmu_state: "fmi2FreeFMUstate" => fn(C, *mut *mut c_void) -> Status;
    serialized_fmu_state_size: "fmi2SerializedFMUstateSize" => fn(C, *mut c_void, *mut usize) -> Status;
    serialize_fmu_state: "fmi2SerializeFMUstate" => fn(C, *mut c_void, *mut c_char, usize) -> Status;
    deserialize_fmu_state: "fmi2DeSerializeFMUstate" => fn(C, *const c_char, usize, *mut *mut c_void) -> Status;
    get_directional_derivative: "fmi2GetDirectionalDerivative" => fn(C, *const Vr, usize, *const Vr, usize, *const f64, *mut f64) -> Status;
    set_real_input_derivatives: "fmi2SetRealInputDerivatives" => fn(C, *const Vr, usize, *const c_int, *const f64) -> Status;
    get_real_output_derivatives: "fmi2GetRealOutputDerivatives" => fn(C, *const Vr, usize, *const c_int, *mut f64) -> Status;
    do_step: "fmi2DoStep" => fn(C, f64, f64, c_int) -> Status;
    cancel_step: "fmi2CancelStep" => fn(C) -> Status;
    get_status: "fmi2GetStatus" => fn(C, c_uint, *mut Status) -> Status;
    get_real_status: "fmi2GetRealStatus" => fn(C, c_uint, *mut f64) -> Status;
    get_integer_status: "fmi2GetIntegerStatus" => fn(C, c_uint, *mut c_int) -> Status;
    get_boolean_status: "fmi2GetBooleanStatus" => fn(C, c_uint, *mut c_int) -> Status;
    get_string_status: "fmi2GetStringStatus" => fn(C, c_uint, *mut *const c_char) -> Status;
    enter_event_mode: "fmi2EnterEventMode" => fn(C) -> Status;
    new_discrete_states: "fmi2NewDiscreteStates" => fn(C, *mut EventInfo) -> Status;
    enter_continuous_time_mode: "fmi2EnterContinuousTimeMode" => fn(C) -> Status;
    completed_integrator_step: "fmi2CompletedIntegratorStep" => fn(C, c_int, *mut c_int, *mut c_int) -> Status;
    set_time: "fmi2SetTime" => fn(C, f64) -> Status;
    set_continuous_states: "fmi2SetContinuousStates" => fn(C, *const f64, usize) -> Status;
    get_derivatives: "fmi2GetDerivatives" => fn(C, *mut f64, usize) -> Status;
    get_event_indicators: "fmi2GetEventIndicators" => fn(C, *mut f64, usize) -> Status;
    get_continuous_states: "fmi2GetContinuousStates" => fn(C, *mut f64, usize) -> Status;
    get_nominals_of_continuous_states: "fmi2GetNominalsOfContinuousStates" => fn(C, *mut f64, usize) -> Status;
}
