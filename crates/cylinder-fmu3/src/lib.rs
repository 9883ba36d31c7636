//! cylinder-fmu3: the cylinder (crate `cylinder`) as an FMI 3.0 co-simulation FMU, as
//! crates/servovalve-fmu3 is the valve's: the model side is the FMI 2.0 FMU's own source
//! (`instance.rs`, `state.rs` of crates/cylinder-fmu, compiled in with `#[path]`: linking that
//! crate would export its FMI 2.0 functions too), the C API one line.

#![allow(non_snake_case)]

#[path = "../../cylinder-fmu/src/instance.rs"]
pub mod instance;
#[path = "../../cylinder-fmu/src/state.rs"]
pub mod state;

fmi3::export_fmi3!(instance::Instance);

/// A saved instance state (the FMI 2.0 FMU's format).
pub type Snapshot = fmi2::Snapshot<instance::CylinderModel>;

/// The serialized form of `s`.
pub fn serialize(s: &Snapshot) -> Vec<u8> {
    fmi2::snapshot::serialize(s)
}

/// Reads a serialized state; the error says what is wrong.
pub fn deserialize(bytes: &[u8]) -> Result<Snapshot, String> {
    fmi2::snapshot::deserialize(bytes)
}
