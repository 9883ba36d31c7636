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
}

impl State {
    /// Every state, in the column order of [`TABLE`].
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
        }
    }
}

/// The 34 functions of the FMI 2.0 common and co-simulation interface.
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
}

const X: bool = true;
const O: bool = false;

/// One row of the call table: the function, its C name, and whether it may be called in
/// each state (columns in the order of [`State::ALL`]).
pub struct Row {
    pub call: Call,
    pub name: &'static str,
    pub allowed: [bool; 10],
}

const fn row(call: Call, name: &'static str, allowed: [bool; 10]) -> Row {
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
    //                                                         S&E Inst Init Cmpl Prog Fail Canc Term Err  Fatal
    row(Call::GetTypesPlatform,        "fmi2GetTypesPlatform",        [X,  X,   X,   X,   X,   X,   X,   X,   X,   X]),
    row(Call::GetVersion,              "fmi2GetVersion",              [X,  X,   X,   X,   X,   X,   X,   X,   X,   X]),
    row(Call::SetDebugLogging,         "fmi2SetDebugLogging",         [O,  X,   X,   X,   X,   X,   X,   X,   X,   O]),
    row(Call::Instantiate,             "fmi2Instantiate",             [X,  O,   O,   O,   O,   O,   O,   O,   O,   O]),
    row(Call::FreeInstance,            "fmi2FreeInstance",            [O,  X,   X,   X,   O,   X,   X,   X,   X,   X]), // (d)
    row(Call::SetupExperiment,         "fmi2SetupExperiment",         [O,  X,   O,   O,   O,   O,   O,   O,   O,   O]),
    row(Call::EnterInitializationMode, "fmi2EnterInitializationMode", [O,  X,   O,   O,   O,   O,   O,   O,   O,   O]),
    row(Call::ExitInitializationMode,  "fmi2ExitInitializationMode",  [O,  O,   X,   O,   O,   O,   O,   O,   O,   O]),
    row(Call::Terminate,               "fmi2Terminate",               [O,  O,   O,   X,   O,   X,   X,   O,   O,   O]),
    row(Call::Reset,                   "fmi2Reset",                   [O,  X,   X,   X,   O,   X,   X,   X,   X,   O]),
    row(Call::GetReal,                 "fmi2GetReal",                 [O,  O,   X,   X,   O,   X,   X,   X,   X,   O]), // (a)
    row(Call::GetInteger,              "fmi2GetInteger",              [O,  O,   X,   X,   O,   X,   X,   X,   X,   O]), // (a)
    row(Call::GetBoolean,              "fmi2GetBoolean",              [O,  O,   X,   X,   O,   X,   X,   X,   X,   O]), // (a)
    row(Call::GetString,               "fmi2GetString",               [O,  O,   X,   X,   O,   X,   X,   X,   X,   O]), // (a)
    row(Call::SetReal,                 "fmi2SetReal",                 [O,  X,   X,   X,   O,   O,   O,   O,   O,   O]), // (b)
    row(Call::SetInteger,              "fmi2SetInteger",              [O,  X,   X,   X,   O,   O,   O,   O,   O,   O]), // (b)
    row(Call::SetBoolean,              "fmi2SetBoolean",              [O,  X,   X,   X,   O,   O,   O,   O,   O,   O]), // (b)
    row(Call::SetString,               "fmi2SetString",               [O,  X,   X,   X,   O,   O,   O,   O,   O,   O]), // (b)
    row(Call::GetFMUstate,             "fmi2GetFMUstate",             [O,  X,   X,   X,   O,   X,   X,   X,   O,   O]), // (c)
    row(Call::SetFMUstate,             "fmi2SetFMUstate",             [O,  X,   X,   X,   O,   X,   X,   X,   X,   O]),
    row(Call::FreeFMUstate,            "fmi2FreeFMUstate",            [O,  X,   X,   X,   O,   X,   X,   X,   X,   O]), // (c)
    row(Call::SerializedFMUstateSize,  "fmi2SerializedFMUstateSize",  [O,  X,   X,   X,   O,   X,   X,   X,   X,   O]), // (c)
    row(Call::SerializeFMUstate,       "fmi2SerializeFMUstate",       [O,  X,   X,   X,   O,   X,   X,   X,   X,   O]), // (c)
    row(Call::DeSerializeFMUstate,     "fmi2DeSerializeFMUstate",     [O,  X,   X,   X,   O,   X,   X,   X,   X,   O]), // (c)
    row(Call::GetDirectionalDerivative,"fmi2GetDirectionalDerivative",[O,  O,   X,   X,   O,   X,   X,   X,   X,   O]),
    row(Call::SetRealInputDerivatives, "fmi2SetRealInputDerivatives", [O,  X,   X,   X,   O,   O,   O,   O,   O,   O]),
    row(Call::GetRealOutputDerivatives,"fmi2GetRealOutputDerivatives",[O,  O,   O,   X,   O,   X,   X,   X,   X,   O]),
    row(Call::DoStep,                  "fmi2DoStep",                  [O,  O,   O,   X,   O,   O,   O,   O,   O,   O]),
    row(Call::CancelStep,              "fmi2CancelStep",              [O,  O,   O,   O,   X,   O,   O,   O,   O,   O]),
    row(Call::GetStatus,               "fmi2GetStatus",               [O,  O,   O,   X,   X,   X,   O,   X,   O,   O]),
    row(Call::GetRealStatus,           "fmi2GetRealStatus",           [O,  O,   O,   X,   X,   X,   O,   X,   O,   O]),
    row(Call::GetIntegerStatus,        "fmi2GetIntegerStatus",        [O,  O,   O,   X,   X,   X,   O,   X,   O,   O]),
    row(Call::GetBooleanStatus,        "fmi2GetBooleanStatus",        [O,  O,   O,   X,   X,   X,   O,   X,   O,   O]),
    row(Call::GetStringStatus,         "fmi2GetStringStatus",         [O,  O,   O,   X,   X,   X,   O,   X,   O,   O]),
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

    /// The state after a successful (`fmi2OK` or `fmi2Warning`) call made in `from`.
    /// `fmi2SetFMUstate` goes to the state saved with the FMU state, which the caller
    /// knows; `fmi2DoStep` returning `fmi2Discard` goes to [`State::StepFailed`].
    pub fn next_state(self, from: State) -> State {
        match self {
            Call::Instantiate | Call::Reset => State::Instantiated,
            Call::EnterInitializationMode => State::InitializationMode,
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
        for (i, r) in TABLE.iter().enumerate() {
            assert_eq!(r.call as usize, i, "{} is not at index {i}", r.name);
        }
        for (i, s) in State::ALL.iter().enumerate() {
            assert_eq!(s.column(), i, "{}", s.name());
        }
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
