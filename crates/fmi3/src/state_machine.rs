//! The Co-Simulation state machine of FMI 3.0 (standard, section 4.2 and the common states
//! of section 2.3), for an FMU that declares `hasEventMode = false`, no clocks, no
//! structural parameters and no intermediate update: which function may be called in which
//! state, in ONE table, and where a successful call leads.
//!
//! With `eventModeUsed = false` (the only choice such an FMU accepts at instantiation)
//! `fmi3ExitInitializationMode` leads straight to Step Mode; Event Mode and Configuration
//! Mode are never entered, but their columns are kept so that the table reads like the
//! standard's and `fmi3EnterStepMode` (legal in Event Mode only) is refused for the right
//! reason. Intermediate Update Mode and Reconfiguration Mode are left out: without
//! intermediate update callbacks and clocks nothing can lead there.
//!
//! The rules on top of the table are fmi2's (applied in `glue.rs`): a call the table does
//! not allow logs "fmi3X called in state Y" and returns `fmi3Error`; every `fmi3Error` puts
//! the instance in `Error`, every `fmi3Fatal` in `Fatal`. Functions the FMU does not
//! support (clocks, configuration, adjoint derivatives, ...) are allowed in every live
//! state by the table and refused by their body with `fmi3Error` and a log line saying
//! why, so the message is always the true reason.
//!
//! Below the C API the instance is an FMI 2.0 [`fmi2::Slave`] (the variable store); each
//! state has the FMI 2.0 state whose per-variable rules are the same ([`State::as_fmi2`]).

/// The states of an FMI 3.0 Co-Simulation instance (`StartAndEnd` is "no instance").
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum State {
    StartAndEnd = 0,
    Instantiated = 1,
    ConfigurationMode = 2,
    InitializationMode = 3,
    EventMode = 4,
    StepMode = 5,
    Terminated = 6,
    Error = 7,
    Fatal = 8,
}

impl State {
    /// Every state, in the column order of [`TABLE`].
    pub const ALL: [State; 9] = [
        State::StartAndEnd,
        State::Instantiated,
        State::ConfigurationMode,
        State::InitializationMode,
        State::EventMode,
        State::StepMode,
        State::Terminated,
        State::Error,
        State::Fatal,
    ];

    fn column(self) -> usize {
        self as usize
    }

    /// The state's name as the standard writes it, for log messages.
    pub fn name(self) -> &'static str {
        match self {
            State::StartAndEnd => "StartAndEnd",
            State::Instantiated => "Instantiated",
            State::ConfigurationMode => "ConfigurationMode",
            State::InitializationMode => "InitializationMode",
            State::EventMode => "EventMode",
            State::StepMode => "StepMode",
            State::Terminated => "Terminated",
            State::Error => "Error",
            State::Fatal => "Fatal",
        }
    }

    /// The FMI 2.0 state with the same per-variable rules (what may be set and read), for
    /// the variable store: Step Mode (and Event Mode) is StepComplete.
    pub fn as_fmi2(self) -> fmi2::State {
        match self {
            State::StartAndEnd => fmi2::State::StartAndEnd,
            State::Instantiated | State::ConfigurationMode => fmi2::State::Instantiated,
            State::InitializationMode => fmi2::State::InitializationMode,
            State::EventMode | State::StepMode => fmi2::State::StepComplete,
            State::Terminated => fmi2::State::Terminated,
            State::Error => fmi2::State::Error,
            State::Fatal => fmi2::State::Fatal,
        }
    }

    /// The state of a restored FMU state saved in FMI 2.0 state `s` (the store records
    /// that one): a state saved after a step is in Step Mode.
    pub fn from_fmi2(s: fmi2::State) -> State {
        match s {
            fmi2::State::StartAndEnd | fmi2::State::Instantiated => State::Instantiated,
            fmi2::State::InitializationMode => State::InitializationMode,
            fmi2::State::StepComplete
            | fmi2::State::StepInProgress
            | fmi2::State::StepFailed
            | fmi2::State::StepCanceled => State::StepMode,
            fmi2::State::Terminated => State::Terminated,
            fmi2::State::Error => State::Error,
            fmi2::State::Fatal => State::Fatal,
            // Model Exchange states: never those of an FMI 3.0 co-simulation instance (its
            // store refuses an FMU state saved by a Model Exchange instance).
            fmi2::State::EventMode | fmi2::State::ContinuousTimeMode => State::Error,
        }
    }
}

/// The functions of FMI 3.0: the common and Co-Simulation ones, then the Model Exchange
/// and Scheduled Execution ones (exported too, since importers such as fmpy load every
/// function, and refused: the FMU declares Co-Simulation only).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Call {
    GetVersion,
    SetDebugLogging,
    InstantiateModelExchange,
    InstantiateCoSimulation,
    InstantiateScheduledExecution,
    FreeInstance,
    EnterInitializationMode,
    ExitInitializationMode,
    EnterEventMode,
    Terminate,
    Reset,
    GetFloat32,
    GetFloat64,
    GetInt8,
    GetUInt8,
    GetInt16,
    GetUInt16,
    GetInt32,
    GetUInt32,
    GetInt64,
    GetUInt64,
    GetBoolean,
    GetString,
    GetBinary,
    GetClock,
    SetFloat32,
    SetFloat64,
    SetInt8,
    SetUInt8,
    SetInt16,
    SetUInt16,
    SetInt32,
    SetUInt32,
    SetInt64,
    SetUInt64,
    SetBoolean,
    SetString,
    SetBinary,
    SetClock,
    GetNumberOfVariableDependencies,
    GetVariableDependencies,
    GetFMUState,
    SetFMUState,
    FreeFMUState,
    SerializedFMUStateSize,
    SerializeFMUState,
    DeserializeFMUState,
    GetDirectionalDerivative,
    GetAdjointDerivative,
    EnterConfigurationMode,
    ExitConfigurationMode,
    GetIntervalDecimal,
    GetIntervalFraction,
    GetShiftDecimal,
    GetShiftFraction,
    SetIntervalDecimal,
    SetIntervalFraction,
    SetShiftDecimal,
    SetShiftFraction,
    EvaluateDiscreteStates,
    UpdateDiscreteStates,
    EnterStepMode,
    GetOutputDerivatives,
    DoStep,
    EnterContinuousTimeMode,
    CompletedIntegratorStep,
    SetTime,
    SetContinuousStates,
    GetContinuousStateDerivatives,
    GetEventIndicators,
    GetContinuousStates,
    GetNominalsOfContinuousStates,
    GetNumberOfEventIndicators,
    GetNumberOfContinuousStates,
    ActivateModelPartition,
}

/// One row of the call table: the function, its C name, and whether it may be called in
/// each state (columns in the order of [`State::ALL`]).
pub struct Row {
    pub call: Call,
    pub name: &'static str,
    pub allowed: [bool; 9],
}

const X: bool = true;
const O: bool = false;

//                           S&E Inst Conf Init Evnt Step Term Err  Fatal
const ANY: [bool; 9] = [X, X, X, X, X, X, X, X, X];
/// Every state with a usable instance.
const LIVE: [bool; 9] = [O, X, X, X, X, X, X, X, O];
const NONE: [bool; 9] = [X, O, O, O, O, O, O, O, O];
/// Getting values: the initial unknowns in Initialization Mode, everything after; in
/// Error for diagnosis only.
const GET: [bool; 9] = [O, O, O, X, X, X, X, X, O];
/// Setting values: inputs and parameters before and during initialization, inputs and
/// tunable parameters in Step Mode (the per-variable rule is fmi2's `vars`).
const SET: [bool; 9] = [O, X, X, X, X, X, O, O, O];
/// Saved states: taking one needs a consistent instance (not in Error) ...
const SAVE: [bool; 9] = [O, X, O, X, X, X, X, O, O];
/// ... restoring, freeing and (de)serializing touch saved states only, so Error is fine.
const STATES: [bool; 9] = [O, X, O, X, X, X, X, X, O];

const fn row(call: Call, name: &'static str, allowed: [bool; 9]) -> Row {
    Row {
        call,
        name,
        allowed,
    }
}

/// The call table, one row per call in the order of [`Call`].
#[rustfmt::skip]
pub static TABLE: [Row; 75] = [
    row(Call::GetVersion,                      "fmi3GetVersion",                      ANY),
    row(Call::SetDebugLogging,                 "fmi3SetDebugLogging",                 LIVE),
    row(Call::InstantiateModelExchange,        "fmi3InstantiateModelExchange",        NONE),
    row(Call::InstantiateCoSimulation,         "fmi3InstantiateCoSimulation",         NONE),
    row(Call::InstantiateScheduledExecution,   "fmi3InstantiateScheduledExecution",   NONE),
    //                                                                                 S&E Inst Conf Init Evnt Step Term Err  Fatal
    row(Call::FreeInstance,                    "fmi3FreeInstance",                    [O,  X,   X,   X,   X,   X,   X,   X,   X]),
    row(Call::EnterInitializationMode,         "fmi3EnterInitializationMode",         [O,  X,   O,   O,   O,   O,   O,   O,   O]),
    row(Call::ExitInitializationMode,          "fmi3ExitInitializationMode",          [O,  O,   O,   X,   O,   O,   O,   O,   O]),
    row(Call::EnterEventMode,                  "fmi3EnterEventMode",                  [O,  O,   O,   O,   O,   X,   O,   O,   O]),
    row(Call::Terminate,                       "fmi3Terminate",                       [O,  O,   O,   O,   X,   X,   O,   O,   O]),
    row(Call::Reset,                           "fmi3Reset",                           LIVE),
    row(Call::GetFloat32,                      "fmi3GetFloat32",                      GET),
    row(Call::GetFloat64,                      "fmi3GetFloat64",                      GET),
    row(Call::GetInt8,                         "fmi3GetInt8",                         GET),
    row(Call::GetUInt8,                        "fmi3GetUInt8",                        GET),
    row(Call::GetInt16,                        "fmi3GetInt16",                        GET),
    row(Call::GetUInt16,                       "fmi3GetUInt16",                       GET),
    row(Call::GetInt32,                        "fmi3GetInt32",                        GET),
    row(Call::GetUInt32,                       "fmi3GetUInt32",                       GET),
    row(Call::GetInt64,                        "fmi3GetInt64",                        GET),
    row(Call::GetUInt64,                       "fmi3GetUInt64",                       GET),
    row(Call::GetBoolean,                      "fmi3GetBoolean",                      GET),
    row(Call::GetString,                       "fmi3GetString",                       GET),
    row(Call::GetBinary,                       "fmi3GetBinary",                       GET),
    row(Call::GetClock,                        "fmi3GetClock",                        LIVE),
    row(Call::SetFloat32,                      "fmi3SetFloat32",                      SET),
    row(Call::SetFloat64,                      "fmi3SetFloat64",                      SET),
    row(Call::SetInt8,                         "fmi3SetInt8",                         SET),
    row(Call::SetUInt8,                        "fmi3SetUInt8",                        SET),
    row(Call::SetInt16,                        "fmi3SetInt16",                        SET),
    row(Call::SetUInt16,                       "fmi3SetUInt16",                       SET),
    row(Call::SetInt32,                        "fmi3SetInt32",                        SET),
    row(Call::SetUInt32,                       "fmi3SetUInt32",                       SET),
    row(Call::SetInt64,                        "fmi3SetInt64",                        SET),
    row(Call::SetUInt64,                       "fmi3SetUInt64",                       SET),
    row(Call::SetBoolean,                      "fmi3SetBoolean",                      SET),
    row(Call::SetString,                       "fmi3SetString",                       SET),
    row(Call::SetBinary,                       "fmi3SetBinary",                       SET),
    row(Call::SetClock,                        "fmi3SetClock",                        LIVE),
    row(Call::GetNumberOfVariableDependencies, "fmi3GetNumberOfVariableDependencies", LIVE),
    row(Call::GetVariableDependencies,         "fmi3GetVariableDependencies",         LIVE),
    row(Call::GetFMUState,                     "fmi3GetFMUState",                     SAVE),
    row(Call::SetFMUState,                     "fmi3SetFMUState",                     STATES),
    row(Call::FreeFMUState,                    "fmi3FreeFMUState",                    STATES),
    row(Call::SerializedFMUStateSize,          "fmi3SerializedFMUStateSize",          STATES),
    row(Call::SerializeFMUState,               "fmi3SerializeFMUState",               STATES),
    row(Call::DeserializeFMUState,             "fmi3DeserializeFMUState",             STATES),
    row(Call::GetDirectionalDerivative,        "fmi3GetDirectionalDerivative",        GET),
    row(Call::GetAdjointDerivative,            "fmi3GetAdjointDerivative",            LIVE),
    row(Call::EnterConfigurationMode,          "fmi3EnterConfigurationMode",          LIVE),
    row(Call::ExitConfigurationMode,           "fmi3ExitConfigurationMode",           [O,  O,   X,   O,   O,   O,   O,   O,   O]),
    row(Call::GetIntervalDecimal,              "fmi3GetIntervalDecimal",              LIVE),
    row(Call::GetIntervalFraction,             "fmi3GetIntervalFraction",             LIVE),
    row(Call::GetShiftDecimal,                 "fmi3GetShiftDecimal",                 LIVE),
    row(Call::GetShiftFraction,                "fmi3GetShiftFraction",                LIVE),
    row(Call::SetIntervalDecimal,              "fmi3SetIntervalDecimal",              LIVE),
    row(Call::SetIntervalFraction,             "fmi3SetIntervalFraction",             LIVE),
    row(Call::SetShiftDecimal,                 "fmi3SetShiftDecimal",                 LIVE),
    row(Call::SetShiftFraction,                "fmi3SetShiftFraction",                LIVE),
    row(Call::EvaluateDiscreteStates,          "fmi3EvaluateDiscreteStates",          LIVE),
    row(Call::UpdateDiscreteStates,            "fmi3UpdateDiscreteStates",            LIVE),
    row(Call::EnterStepMode,                   "fmi3EnterStepMode",                   [O,  O,   O,   O,   X,   O,   O,   O,   O]),
    row(Call::GetOutputDerivatives,            "fmi3GetOutputDerivatives",            LIVE),
    row(Call::DoStep,                          "fmi3DoStep",                          [O,  O,   O,   O,   O,   X,   O,   O,   O]),
    // Model Exchange and Scheduled Execution: exported (importers load every function),
    // refused by their bodies.
    row(Call::EnterContinuousTimeMode,         "fmi3EnterContinuousTimeMode",          LIVE),
    row(Call::CompletedIntegratorStep,         "fmi3CompletedIntegratorStep",          LIVE),
    row(Call::SetTime,                         "fmi3SetTime",                          LIVE),
    row(Call::SetContinuousStates,             "fmi3SetContinuousStates",              LIVE),
    row(Call::GetContinuousStateDerivatives,   "fmi3GetContinuousStateDerivatives",    LIVE),
    row(Call::GetEventIndicators,              "fmi3GetEventIndicators",               LIVE),
    row(Call::GetContinuousStates,             "fmi3GetContinuousStates",              LIVE),
    row(Call::GetNominalsOfContinuousStates,   "fmi3GetNominalsOfContinuousStates",    LIVE),
    row(Call::GetNumberOfEventIndicators,      "fmi3GetNumberOfEventIndicators",       LIVE),
    row(Call::GetNumberOfContinuousStates,     "fmi3GetNumberOfContinuousStates",      LIVE),
    row(Call::ActivateModelPartition,          "fmi3ActivateModelPartition",           LIVE),
];

impl Call {
    fn row(self) -> &'static Row {
        &TABLE[self as usize]
    }

    /// The function's C name.
    pub fn name(self) -> &'static str {
        self.row().name
    }

    /// Whether the table allows this call in `state`.
    pub fn allowed_in(self, state: State) -> bool {
        self.row().allowed[state.column()]
    }

    /// The state after a successful (`fmi3OK` or `fmi3Warning`) call made in `from`.
    /// `fmi3SetFMUState` goes to the state saved with the FMU state, which the caller
    /// knows.
    pub fn next_state(self, from: State) -> State {
        match self {
            Call::InstantiateModelExchange
            | Call::InstantiateCoSimulation
            | Call::InstantiateScheduledExecution
            | Call::Reset
            | Call::ExitConfigurationMode => State::Instantiated,
            Call::EnterInitializationMode => State::InitializationMode,
            // eventModeUsed = false: straight to Step Mode.
            Call::ExitInitializationMode | Call::EnterStepMode => State::StepMode,
            Call::EnterEventMode => State::EventMode,
            Call::EnterConfigurationMode => State::ConfigurationMode,
            Call::Terminate => State::Terminated,
            Call::FreeInstance => State::StartAndEnd,
            _ => from,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_row_sits_at_its_calls_index_and_names_are_unique_fmi3_names() {
        for (i, r) in TABLE.iter().enumerate() {
            assert_eq!(r.call as usize, i, "{} is not at index {i}", r.name);
            assert!(r.name.starts_with("fmi3"), "{}", r.name);
            assert!(
                TABLE.iter().skip(i + 1).all(|o| o.name != r.name),
                "{} twice",
                r.name
            );
            // The C name is the variant's name with the prefix.
            assert_eq!(format!("fmi3{:?}", r.call), r.name);
        }
        for (i, s) in State::ALL.iter().enumerate() {
            assert_eq!(s.column(), i, "{}", s.name());
        }
    }

    #[test]
    fn a_step_is_only_possible_in_step_mode_which_initialization_leads_to() {
        for s in State::ALL {
            assert_eq!(
                Call::DoStep.allowed_in(s),
                s == State::StepMode,
                "{}",
                s.name()
            );
        }
        assert_eq!(
            Call::ExitInitializationMode.next_state(State::InitializationMode),
            State::StepMode
        );
        // fmi3EnterStepMode leaves Event Mode only (FMI 3.0, 4.2): never in Step Mode.
        assert!(!Call::EnterStepMode.allowed_in(State::StepMode));
        assert!(Call::EnterStepMode.allowed_in(State::EventMode));
    }

    #[test]
    fn after_an_error_only_recovery_release_and_inquiry_are_accepted() {
        let allowed = |name: &str| {
            TABLE.iter().find(|r| r.name == name).unwrap().allowed[State::Error.column()]
        };
        for must in [
            "fmi3Reset",
            "fmi3SetFMUState",
            "fmi3FreeInstance",
            "fmi3GetFloat64",
        ] {
            assert!(allowed(must), "{must} must be allowed in Error");
        }
        for never in [
            "fmi3DoStep",
            "fmi3SetFloat64",
            "fmi3GetFMUState",
            "fmi3Terminate",
            "fmi3EnterInitializationMode",
        ] {
            assert!(!allowed(never), "{never} must not be allowed in Error");
        }
        // In Fatal only the release is.
        let in_fatal: Vec<&str> = TABLE
            .iter()
            .filter(|r| r.allowed[State::Fatal.column()])
            .map(|r| r.name)
            .collect();
        assert_eq!(in_fatal, ["fmi3GetVersion", "fmi3FreeInstance"]);
        // Instantiation has no instance: never in a state of one.
        for r in &TABLE[2..5] {
            assert!(r.name.starts_with("fmi3Instantiate"));
            assert_eq!(r.allowed, NONE);
        }
    }

    #[test]
    fn the_fmi2_states_behind_give_the_same_variable_rules_and_come_back() {
        for s in [
            State::Instantiated,
            State::InitializationMode,
            State::StepMode,
            State::Terminated,
            State::Error,
        ] {
            assert_eq!(State::from_fmi2(s.as_fmi2()), s, "{}", s.name());
        }
        assert_eq!(State::StepMode.as_fmi2(), fmi2::State::StepComplete);
    }
}
