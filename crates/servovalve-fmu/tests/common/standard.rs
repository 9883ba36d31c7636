//! The FMI 2.0 standard's co-simulation call table (section 4.2.4, encoded from the
//! standard's text in `fmi_import::conformance::table`, independently of the FMI layer's
//! own table) and the FMU's documented deviations from it.
#![allow(dead_code)]

use fmi2::state_machine::State;

/// Where the FMU deliberately differs from `fmi_import::conformance::table::STANDARD` (README and `fmi2::state_machine`):
/// fmi2GetFMUstate in Error would save a possibly inconsistent state (the standard allows
/// it "for debugging only"): refused; fmi2FreeInstance after fmi2Fatal releases memory
/// (the standard forbids every call): accepted.
pub const DEVIATIONS: [(&str, State, bool); 2] = [
    ("fmi2GetFMUstate", State::Error, false),
    ("fmi2FreeInstance", State::Fatal, true),
];

/// Whether the FMU must accept `name` in `state`.
pub fn allowed(name: &str, state: State) -> bool {
    if let Some((_, _, a)) = DEVIATIONS
        .iter()
        .find(|(n, s, _)| *n == name && *s == state)
    {
        return *a;
    }
    // fmi2's State has the table's column order (its discriminants are the columns).
    fmi_import::conformance::table::allowed_at(name, state as usize)
}
