//! supply-fmu3: the supply model as an FMI 3.0 co-simulation FMU; this cdylib is the binary
//! of `supply-fmi3.fmu`.
//!
//! The model's side is `supply-fmu-core` (the model as an `fmi2::Model` and its saved state),
//! the same crate the FMI 2.0 FMU `supply-fmu` exports; the FMI 3.0 C API is one line,
//! `fmi3::export_fmi3!(instance::Instance)`. Same model core, same variable store, same
//! step code: the two FMUs give the same numbers for the same call sequence.
#![allow(non_snake_case)]

pub use supply_fmu_core::{deserialize, instance, serialize, state, Snapshot};

fmi3::export_fmi3!(instance::Instance);
