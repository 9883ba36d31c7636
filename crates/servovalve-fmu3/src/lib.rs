//! servovalve-fmu3: the servovalve model (crate `servovalve`) as an FMI 3.0 co-simulation
//! FMU; this cdylib is the binary of `servovalve-fmi3.fmu`.
//!
//! The model's side is the FMI 2.0 FMU's, from the same source files: `instance.rs` (the
//! valve as an [`fmi2::Model`]) and `state.rs` (its saved record) of
//! crates/servovalve-fmu, compiled into this crate with `#[path]` (not linked from that
//! crate, whose cdylib exports the FMI 2.0 functions). The FMI 3.0 C API is one line,
//! `fmi3::export_fmi3!(instance::Instance)`. Same model core, same variable store, same
//! step code: the two FMUs give the same numbers for the same call sequence.

#![allow(non_snake_case)]

#[path = "../../servovalve-fmu/src/instance.rs"]
pub mod instance;
#[path = "../../servovalve-fmu/src/state.rs"]
pub mod state;

fmi3::export_fmi3!(instance::Instance);

/// A saved instance state of the valve FMU (the FMI 2.0 FMU's format).
pub type Snapshot = fmi2::Snapshot<instance::Valve>;

/// The serialized form of `s`.
pub fn serialize(s: &Snapshot) -> Vec<u8> {
    fmi2::snapshot::serialize(s)
}

/// Reads a serialized state; the error says what is wrong.
pub fn deserialize(bytes: &[u8]) -> Result<Snapshot, String> {
    fmi2::snapshot::deserialize(bytes)
}
