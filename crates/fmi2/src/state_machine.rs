//! The co-simulation state machine of FMI 2.0 (standard, section 4.2.4): which function may
//! be called in which state, in ONE table, and where a successful call leads.
//!
//! The slave is synchronous (`canRunAsynchronuously = false`): `fmi2DoStep` never returns
//! `fmi2Pending`, so `StepInProgress` and `StepCanceled` are never entered; they are kept in
//! the table so that it reads like the standard's and so that `fmi2CancelStep` is refused
//! for the right reason.
//!
//! Two rules sit on top of the table (they are applied in `glue.rs`):
//! - a call the table does not allow logs "fmi2X called in state Y" and returns
//!   `fmi2Error`;
//! - every `fmi2Error` puts the instance in `Error`, every `fmi2Fatal` in `Fatal` (the
//!   standard: after `fmi2Error` the simulation can only be resumed from a saved FMU state,
//!   or the instance reset or freed).
//!
//! Where the table says "some variables" (the standard's footnotes), the per-variable rule
//! is in [`crate::vars`] (`check_settable`) and the FMU's own instance.
//!
//! Lookups never fail: a state's column is its discriminant, a call's row its discriminant
//! (a test checks that every row sits at its call's index).

/// The states of a co-simulation slave (`StartAndEnd` is "no instance").
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum State {
    StartAndEnd = 0,
    Instantiated = 1,
    InitializationMode = 2,
    StepComplete = 3,
    StepInProgress = 4,
    StepFailed = 5,
    StepCanceled = 6,
    Terminated = 7,
    Error = 8,
    Fatal = 9,
    /// Model Exchange only (standard, section 3.2.3).
    EventMode = 10,
    /// Model Exchange only.
    ContinuousTimeMode = 11,
}

impl State {
    /// The states of a Model Exchange instance (section 3.2.3), in column order.
    pub const MODEL_EXCHANGE: [State; 8] = [
        State::StartAndEnd,
        State::Instantiated,
        State::InitializationMode,
        State::Terminated,
        State::Error,
        State::Fatal,
        State::EventMode,
        State::ContinuousTimeMode,
    ];

    /// Whether only a Model Exchange instance is ever in this state.
    pub fn is_model_exchange_only(self) -> bool {
        matches!(self, State::EventMode | State::ContinuousTimeMode)
    }

    /// Whether only a co-simulation instance is ever in this state.
    pub fn is_co_simulation_only(self) -> bool {
        matches!(
            self,
            State::StepComplete | State::StepInProgress | State::StepFailed | State::StepCanceled
        )
    }

    /// Every co-simulation state, in the column order of [`TABLE`] (the Model Exchange
    /// states `EventMode` and `ContinuousTimeMode` are the two columns after these).
    pub const ALL: [State; 10] = [
        State::StartAndEnd,
        State::Instantiated,
        State::InitializationMode,
        State::StepComplete,
        State::StepInProgress,
        State::StepFailed,
        State::StepCanceled,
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
            State::InitializationMode => "InitializationMode",
            State::StepComplete => "StepComplete",
            State::StepInProgress => "StepInProgress",
            State::StepFailed => "StepFailed",
            State::StepCanceled => "StepCanceled",
            State::Terminated => "Terminated",
            State::Error => "Error",
            State::Fatal => "Fatal",
            State::EventMode => "EventMode",
            State::ContinuousTimeMode => "ContinuousTimeMode",
        }
    }
}

/// The 34 functions of the FMI 2.0 common and co-simulation interface, then the 10 of
/// Model Exchange (rows of [`ME_TABLE`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Call {
    GetTypesPlatform,
    GetVersion,
    SetDebugLogging,
    Instantiate,
    FreeInstance,
    SetupExperiment,
    EnterInitializationMode,
    ExitInitializationMode,
    Terminate,
    Reset,
    GetReal,
    GetInteger,
    GetBoolean,
    GetString,
    SetReal,
    SetInteger,
    SetBoolean,
    SetString,
    GetFMUstate,
    SetFMUstate,
    FreeFMUstate,
    SerializedFMUstateSize,
    SerializeFMUstate,
    DeSerializeFMUstate,
    GetDirectionalDerivative,
    SetRealInputDerivatives,
    GetRealOutputDerivatives,
    DoStep,
    CancelStep,
    GetStatus,
    GetRealStatus,
    GetIntegerStatus,
    GetBooleanStatus,
    GetStringStatus,
    EnterEventMode,
    NewDiscreteStates,
    EnterContinuousTimeMode,
    CompletedIntegratorStep,
    SetTime,
    SetContinuousStates,
    GetEventIndicators,
    GetContinuousStates,
    GetDerivatives,
    GetNominalsOfContinuousStates,
}

const X: bool = true;
const O: bool = false;

/// One row of the call table: the function, its C name, and whether it may be called in
/// each state (columns in the order of [`State::ALL`]).
pub struct Row {
    pub call: Call,
    pub name: &'static str,
    pub allowed: [bool; 12],
}

const fn row(call: Call, name: &'static str, allowed: [bool; 12]) -> Row {
    Row {
        call,
        name,
        allowed,
    }
}

/// The call table, one row per call in the order of [`Call`]. Footnotes (the per-variable
/// rules, in [`crate::vars`] and the FMU's instance):
/// - (a) Get: in `InitializationMode` outputs, calculated parameters, inputs and parameters
///   (the initial unknowns and what they depend on); in `StepFailed` and `Error` the values
///   are for diagnosis only.
/// - (b) Set in `Instantiated` and `InitializationMode`: inputs and parameters (all have
///   `initial = exact`); in `StepComplete`: inputs and tunable parameters only.
/// - (c) Free/Serialize/DeSerialize in `Error` only touch saved states, never the instance's
///   own (possibly inconsistent) state; `fmi2GetFMUstate` is therefore refused in `Error`,
///   and `fmi2SetFMUstate` is the way out of it.
/// - (d) `fmi2FreeInstance` is accepted in `Fatal` too, so that the importer can release
///   the memory (the standard forbids every call after `fmi2Fatal`; freeing is harmless).
#[rustfmt::skip]
pub static TABLE: [Row; 34] = [
    //                                                         S&E Inst Init Cmpl Prog Fail Canc Term Err  Fatal Evnt Cont
    row(Call::GetTypesPlatform,        "fmi2GetTypesPlatform",        [X,  X,   X,   X,   X,   X,   X,   X,   X,   X,   X,   X]),
    row(Call::GetVersion,              "fmi2GetVersion",              [X,  X,   X,   X,   X,   X,   X,   X,   X,   X,   X,   X]),
    row(Call::SetDebugLogging,         "fmi2SetDebugLogging",         [O,  X,   X,   X,   X,   X,   X,   X,   X,   O,   X,   X]),
    row(Call::Instantiate,             "fmi2Instantiate",             [X,  O,   O,   O,   O,   O,   O,   O,   O,   O,   O,   O]),
    row(Call::FreeInstance,            "fmi2FreeInstance",            [O,  X,   X,   X,   O,   X,   X,   X,   X,   X,   X,   X]), // (d)
    row(Call::SetupExperiment,         "fmi2SetupExperiment",         [O,  X,   O,   O,   O,   O,   O,   O,   O,   O,   O,   O]),
    row(Call::EnterInitializationMode, "fmi2EnterInitializationMode", [O,  X,   O,   O,   O,   O,   O,   O,   O,   O,   O,   O]),
    row(Call::ExitInitializationMode,  "fmi2ExitInitializationMode",  [O,  O,   X,   O,   O,   O,   O,   O,   O,   O,   O,   O]),
    row(Call::Terminate,               "fmi2Terminate",               [O,  O,   O,   X,   O,   X,   X,   O,   O,   O,   X,   X]),
    row(Call::Reset,                   "fmi2Reset",                   [O,  X,   X,   X,   O,   X,   X,   X,   X,   O,   X,   X]),
    row(Call::GetReal,                 "fmi2GetReal",                 [O,  O,   X,   X,   O,   X,   X,   X,   X,   O,   X,   X]), // (a)
    row(Call::GetInteger,              "fmi2GetInteger",              [O,  O,   X,   X,   O,   X,   X,   X,   X,   O,   X,   X]), // (a)
    row(Call::GetBoolean,              "fmi2GetBoolean",              [O,  O,   X,   X,   O,   X,   X,   X,   X,   O,   X,   X]), // (a)
    row(Call::GetString,               "fmi2GetString",               [O,  O,   X,   X,   O,   X,   X,   X,   X,   O,   X,   X]), // (a)
    row(Call::SetReal,                 "fmi2SetReal",                 [O,  X,   X,   X,   O,   O,   O,   O,   O,   O,   X,   X]), // (b)
    row(Call::SetInteger,              "fmi2SetInteger",              [O,  X,   X,   X,   O,   O,   O,   O,   O,   O,   X,   O]), // (b)
    row(Call::SetBoolean,              "fmi2SetBoolean",              [O,  X,   X,   X,   O,   O,   O,   O,   O,   O,   X,   O]), // (b)
    row(Call::SetString,               "fmi2SetString",               [O,  X,   X,   X,   O,   O,   O,   O,   O,   O,   X,   O]), // (b)
    row(Call::GetFMUstate,             "fmi2GetFMUstate",             [O,  X,   X,   X,   O,   X,   X,   X,   O,   O,   X,   X]), // (c)
    row(Call::SetFMUstate,             "fmi2SetFMUstate",             [O,  X,   X,   X,   O,   X,   X,   X,   X,   O,   X,   X]),
    row(Call::FreeFMUstate,            "fmi2FreeFMUstate",            [O,  X,   X,   X,   O,   X,   X,   X,   X,   O,   X,   X]), // (c)
    row(Call::SerializedFMUstateSize,  "fmi2SerializedFMUstateSize",  [O,  X,   X,   X,   O,   X,   X,   X,   X,   O,   X,   X]), // (c)
    row(Call::SerializeFMUstate,       "fmi2SerializeFMUstate",       [O,  X,   X,   X,   O,   X,   X,   X,   X,   O,   X,   X]), // (c)
    row(Call::DeSerializeFMUstate,     "fmi2DeSerializeFMUstate",     [O,  X,   X,   X,   O,   X,   X,   X,   X,   O,   X,   X]), // (c)
    row(Call::GetDirectionalDerivative,"fmi2GetDirectionalDerivative",[O,  O,   X,   X,   O,   X,   X,   X,   X,   O,   X,   X]),
    row(Call::SetRealInputDerivatives, "fmi2SetRealInputDerivatives", [O,  X,   X,   X,   O,   O,   O,   O,   O,   O,   O,   O]),
    row(Call::GetRealOutputDerivatives,"fmi2GetRealOutputDerivatives",[O,  O,   O,   X,   O,   X,   X,   X,   X,   O,   O,   O]),
    row(Call::DoStep,                  "fmi2DoStep",                  [O,  O,   O,   X,   O,   O,   O,   O,   O,   O,   O,   O]),
    row(Call::CancelStep,              "fmi2CancelStep",              [O,  O,   O,   O,   X,   O,   O,   O,   O,   O,   O,   O]),
    row(Call::GetStatus,               "fmi2GetStatus",               [O,  O,   O,   X,   X,   X,   O,   X,   O,   O,   O,   O]),
    row(Call::GetRealStatus,           "fmi2GetRealStatus",           [O,  O,   O,   X,   X,   X,   O,   X,   O,   O,   O,   O]),
    row(Call::GetIntegerStatus,        "fmi2GetIntegerStatus",        [O,  O,   O,   X,   X,   X,   O,   X,   O,   O,   O,   O]),
    row(Call::GetBooleanStatus,        "fmi2GetBooleanStatus",        [O,  O,   O,   X,   X,   X,   O,   X,   O,   O,   O,   O]),
    row(Call::GetStringStatus,         "fmi2GetStringStatus",         [O,  O,   O,   X,   X,   X,   O,   X,   O,   O,   O,   O]),
];

/// The Model Exchange functions (standard, section 3.2.3), rows in the order of [`Call`]
/// after the 34 of [`TABLE`]; the columns as there. Footnotes:
/// - (e) fmi2GetDerivatives and fmi2GetEventIndicators in `InitializationMode` give the
///   initial values (the derivatives are initial unknowns), as fmi2GetReal of them does.
/// - (f) The Model Exchange functions are refused for a co-simulation instance whatever
///   its state (`Call::is_model_exchange_only`), and the co-simulation functions
///   (stepping, status, input and output derivatives) for a Model Exchange instance.
#[rustfmt::skip]
pub static ME_TABLE: [Row; 10] = [
    //                                                                          S&E Inst Init Cmpl Prog Fail Canc Term Err  Fatal Evnt Cont
    row(Call::EnterEventMode,                "fmi2EnterEventMode",                [O,  O,   O,   O,   O,   O,   O,   O,   O,   O,   X,   X]),
    row(Call::NewDiscreteStates,             "fmi2NewDiscreteStates",             [O,  O,   O,   O,   O,   O,   O,   O,   O,   O,   X,   O]),
    row(Call::EnterContinuousTimeMode,       "fmi2EnterContinuousTimeMode",       [O,  O,   O,   O,   O,   O,   O,   O,   O,   O,   X,   O]),
    row(Call::CompletedIntegratorStep,       "fmi2CompletedIntegratorStep",       [O,  O,   O,   O,   O,   O,   O,   O,   O,   O,   O,   X]),
    row(Call::SetTime,                       "fmi2SetTime",                       [O,  O,   O,   O,   O,   O,   O,   O,   O,   O,   X,   X]),
    row(Call::SetContinuousStates,           "fmi2SetContinuousStates",           [O,  O,   O,   O,   O,   O,   O,   O,   O,   O,   O,   X]),
    row(Call::GetEventIndicators,            "fmi2GetEventIndicators",            [O,  O,   X,   O,   O,   O,   O,   X,   X,   O,   X,   X]), // (e)
    row(Call::GetContinuousStates,           "fmi2GetContinuousStates",           [O,  O,   X,   O,   O,   O,   O,   X,   X,   O,   X,   X]),
    row(Call::GetDerivatives,                "fmi2GetDerivatives",                [O,  O,   X,   O,   O,   O,   O,   X,   X,   O,   X,   X]), // (e)
    row(Call::GetNominalsOfContinuousStates, "fmi2GetNominalsOfContinuousStates", [O,  X,   O,   O,   O,   O,   O,   X,   X,   O,   X,   X]),
];

impl Call {
    fn row(self) -> &'static Row {
        let i = self as usize;
        if i < TABLE.len() {
            &TABLE[i]
        } else {
            &ME_TABLE[i - TABLE.len()]
        }
    }

    /// A Model Exchange function (a row of [`ME_TABLE`]).
    pub fn is_model_exchange_only(self) -> bool {
        self as usize >= TABLE.len()
    }

    /// A co-simulation function that a Model Exchange instance refuses in every state.
    pub fn is_co_simulation_only(self) -> bool {
        matches!(
            self,
            Call::SetRealInputDerivatives
                | Call::GetRealOutputDerivatives
                | Call::DoStep
                | Call::CancelStep
                | Call::GetStatus
                | Call::GetRealStatus
                | Call::GetIntegerStatus
                | Call::GetBooleanStatus
                | Call::GetStringStatus
        )
    }

    /// The function's C name.
    pub fn name(self) -> &'static str {
        self.row().name
    }

    /// Whether the table allows this call in `state`.
    pub fn allowed_in(self, state: State) -> bool {
        self.row().allowed[state.column()]
    }

    /// The state after a successful (`fmi2OK` or `fmi2Warning`) call made in `from` by a
    /// co-simulation instance; see [`Call::next_state_of`].
    pub fn next_state(self, from: State) -> State {
        self.next_state_of(from, false)
    }

    /// The state after a successful (`fmi2OK` or `fmi2Warning`) call made in `from`, by a
    /// Model Exchange instance if `model_exchange`. `fmi2SetFMUstate` goes to the state
    /// saved with the FMU state, which the caller knows; `fmi2DoStep` returning
    /// `fmi2Discard` goes to [`State::StepFailed`].
    pub fn next_state_of(self, from: State, model_exchange: bool) -> State {
        match self {
            Call::Instantiate | Call::Reset => State::Instantiated,
            Call::EnterInitializationMode => State::InitializationMode,
            Call::ExitInitializationMode if model_exchange => State::EventMode,
            Call::EnterEventMode => State::EventMode,
            Call::EnterContinuousTimeMode => State::ContinuousTimeMode,
            Call::ExitInitializationMode | Call::DoStep => State::StepComplete,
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
    fn every_row_sits_at_its_calls_index_and_every_column_at_its_states() {
        for (i, r) in TABLE.iter().chain(ME_TABLE.iter()).enumerate() {
            assert_eq!(r.call as usize, i, "{} is not at index {i}", r.name);
        }
        for (i, s) in State::ALL.iter().enumerate() {
            assert_eq!(s.column(), i, "{}", s.name());
        }
        assert_eq!(State::EventMode.column(), 10);
        assert_eq!(State::ContinuousTimeMode.column(), 11);
        for r in ME_TABLE.iter() {
            assert!(r.call.is_model_exchange_only() && !r.call.is_co_simulation_only());
        }
    }

    #[test]
    fn the_model_exchange_calls_follow_the_standards_table() {
        use State::*;
        // Section 3.2.3: (function, the states in which it may be called).
        let expect: [(Call, &[State]); 10] = [
            (Call::EnterEventMode, &[EventMode, ContinuousTimeMode]),
            (Call::NewDiscreteStates, &[EventMode]),
            (Call::EnterContinuousTimeMode, &[EventMode]),
            (Call::CompletedIntegratorStep, &[ContinuousTimeMode]),
            (Call::SetTime, &[EventMode, ContinuousTimeMode]),
            (Call::SetContinuousStates, &[ContinuousTimeMode]),
            (
                Call::GetEventIndicators,
                &[
                    InitializationMode,
                    EventMode,
                    ContinuousTimeMode,
                    Terminated,
                    Error,
                ],
            ),
            (
                Call::GetContinuousStates,
                &[
                    InitializationMode,
                    EventMode,
                    ContinuousTimeMode,
                    Terminated,
                    Error,
                ],
            ),
            (
                Call::GetDerivatives,
                &[
                    InitializationMode,
                    EventMode,
                    ContinuousTimeMode,
                    Terminated,
                    Error,
                ],
            ),
            (
                Call::GetNominalsOfContinuousStates,
                &[
                    Instantiated,
                    EventMode,
                    ContinuousTimeMode,
                    Terminated,
                    Error,
                ],
            ),
        ];
        for (call, states) in expect {
            for s in State::MODEL_EXCHANGE {
                assert_eq!(
                    call.allowed_in(s),
                    states.contains(&s),
                    "{} in {}",
                    call.name(),
                    s.name()
                );
            }
        }
        // Common functions in the two Model Exchange states.
        for (call, ev, ct) in [
            (Call::SetReal, true, true),
            (Call::SetInteger, true, false),
            (Call::GetReal, true, true),
            (Call::Terminate, true, true),
            (Call::DoStep, false, false),
            (Call::ExitInitializationMode, false, false),
        ] {
            assert_eq!(call.allowed_in(EventMode), ev, "{}", call.name());
            assert_eq!(call.allowed_in(ContinuousTimeMode), ct, "{}", call.name());
        }
        assert_eq!(
            Call::ExitInitializationMode.next_state_of(InitializationMode, true),
            EventMode
        );
        assert_eq!(
            Call::ExitInitializationMode.next_state_of(InitializationMode, false),
            StepComplete
        );
        assert_eq!(
            Call::EnterContinuousTimeMode.next_state_of(EventMode, true),
            ContinuousTimeMode
        );
    }

    #[test]
    fn every_call_has_exactly_one_row_with_an_fmi2_name() {
        for (i, r) in TABLE.iter().enumerate() {
            assert_eq!(
                TABLE.iter().filter(|o| o.call == r.call).count(),
                1,
                "{} twice",
                r.name
            );
            assert!(
                TABLE.iter().skip(i + 1).all(|o| o.name != r.name),
                "{} twice",
                r.name
            );
            assert!(r.name.starts_with("fmi2"));
        }
    }

    #[test]
    fn a_step_is_only_possible_after_initialization() {
        for s in State::ALL {
            assert_eq!(
                Call::DoStep.allowed_in(s),
                s == State::StepComplete,
                "{}",
                s.name()
            );
        }
        assert_eq!(
            Call::ExitInitializationMode.next_state(State::InitializationMode),
            State::StepComplete
        );
    }

    #[test]
    fn after_an_error_only_recovery_release_and_inquiry_are_accepted() {
        let allowed: Vec<&str> = TABLE
            .iter()
            .filter(|r| r.allowed[State::Error.column()])
            .map(|r| r.name)
            .collect();
        for must in [
            "fmi2Reset",
            "fmi2SetFMUstate",
            "fmi2FreeInstance",
            "fmi2GetReal",
        ] {
            assert!(allowed.contains(&must), "{must} must be allowed in Error");
        }
        for never in [
            "fmi2DoStep",
            "fmi2SetReal",
            "fmi2GetFMUstate",
            "fmi2Terminate",
            "fmi2EnterInitializationMode",
        ] {
            assert!(
                !allowed.contains(&never),
                "{never} must not be allowed in Error"
            );
        }
    }
}
