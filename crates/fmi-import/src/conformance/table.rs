//! The FMI 2.0 standard's co-simulation call table (FMI 2.0.4, section 4.2.4, "State
//! Machine of Calling Sequence from Master to Slave"), encoded from the standard's text,
//! independently of the FMI layer's own table (`crates/fmi2/src/state_machine.rs`, the code
//! under test): which function may be called in which state of a slave.

/// The states of a co-simulation slave, in the table's column order.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum State {
    StartAndEnd,
    Instantiated,
    InitializationMode,
    StepComplete,
    StepInProgress,
    StepFailed,
    StepCanceled,
    Terminated,
    Error,
    Fatal,
}

/// The standard's table, state columns: StartAndEnd, Instantiated, InitializationMode,
/// StepComplete, StepInProgress, StepFailed, StepCanceled, Terminated, Error, Fatal.
/// `x`: allowed (with or without one of the standard's footnotes), `.`: not allowed.
#[rustfmt::skip]
pub const STANDARD: [(&str, &str); 34] = [
    ("fmi2GetTypesPlatform",          "xxxxxxxxxx"),
    ("fmi2GetVersion",                "xxxxxxxxxx"),
    ("fmi2SetDebugLogging",           ".xxxxxxxx."),
    ("fmi2Instantiate",               "x........."),
    ("fmi2FreeInstance",              ".xxx.xxxx."),
    ("fmi2SetupExperiment",           ".x........"),
    ("fmi2EnterInitializationMode",   ".x........"),
    ("fmi2ExitInitializationMode",    "..x......."),
    ("fmi2Terminate",                 "...x.xx..."),
    ("fmi2Reset",                     ".xxx.xxxx."),
    ("fmi2GetReal",                   "..xx.xxxx."),
    ("fmi2GetInteger",                "..xx.xxxx."),
    ("fmi2GetBoolean",                "..xx.xxxx."),
    ("fmi2GetString",                 "..xx.xxxx."),
    ("fmi2SetReal",                   ".xxx......"),
    ("fmi2SetInteger",                ".xxx......"),
    ("fmi2SetBoolean",                ".xxx......"),
    ("fmi2SetString",                 ".xxx......"),
    ("fmi2GetFMUstate",               ".xxx.xxxx."),
    ("fmi2SetFMUstate",               ".xxx.xxxx."),
    ("fmi2FreeFMUstate",              ".xxx.xxxx."),
    ("fmi2SerializedFMUstateSize",    ".xxx.xxxx."),
    ("fmi2SerializeFMUstate",         ".xxx.xxxx."),
    ("fmi2DeSerializeFMUstate",       ".xxx.xxxx."),
    ("fmi2GetDirectionalDerivative",  "..xx.xxxx."),
    ("fmi2SetRealInputDerivatives",   ".xxx......"),
    ("fmi2GetRealOutputDerivatives",  "...x.xxxx."),
    ("fmi2DoStep",                    "...x......"),
    ("fmi2CancelStep",                "....x....."),
    ("fmi2GetStatus",                 "...xxx.x.."),
    ("fmi2GetRealStatus",             "...xxx.x.."),
    ("fmi2GetIntegerStatus",          "...xxx.x.."),
    ("fmi2GetBooleanStatus",          "...xxx.x.."),
    ("fmi2GetStringStatus",           "...xxx.x.."),
];

/// Whether the standard allows `name` (an FMI function, `fmi2DoStep`) in the state of
/// column `column` (0 to 9, in [`State`]'s order); panics on a name not in the table.
pub fn allowed_at(name: &str, column: usize) -> bool {
    let (_, row) = STANDARD
        .iter()
        .find(|(n, _)| *n == name)
        .unwrap_or_else(|| panic!("{name} is not an FMI 2.0 co-simulation function"));
    row.as_bytes()[column] == b'x'
}

/// Whether the standard allows `name` in `state`.
pub fn allowed(name: &str, state: State) -> bool {
    allowed_at(name, state as usize)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_table_has_every_function_once_and_a_column_per_state() {
        let mut names: Vec<&str> = STANDARD.iter().map(|(n, _)| *n).collect();
        // The co-simulation table: the importer's first 34 names (the 10 after them are
        // Model Exchange's, section 3.2.3, which this table does not cover).
        let mut api = crate::api::NAMES[..34].to_vec();
        assert!(crate::api::NAMES[34..].iter().all(|n| !names.contains(n)));
        names.sort_unstable();
        api.sort_unstable();
        assert_eq!(names, api);
        assert!(STANDARD
            .iter()
            .all(|(_, r)| r.len() == 10 && r.bytes().all(|b| b == b'x' || b == b'.')));
        // Spot checks against the standard's text.
        assert!(allowed("fmi2DoStep", State::StepComplete));
        assert!(!allowed("fmi2DoStep", State::InitializationMode));
        assert!(allowed("fmi2SetupExperiment", State::Instantiated));
        assert!(!allowed("fmi2SetReal", State::Terminated));
        assert!(allowed("fmi2GetFMUstate", State::Terminated));
        assert!(allowed("fmi2CancelStep", State::StepInProgress));
    }
}
