//! servovalve-fmu: the servovalve model (crate `servovalve`) as an FMI 2.0 co-simulation
//! FMU; this cdylib is the FMU's binary.
//!
//! The FMI layer is the shared crate `fmi2` (C types, call table, logging, the generic
//! bodies of the 34 exports); this crate exports, from `servovalve-fmu-core` (shared with the FMI 3.0 FMU), what is
//! the servovalve's:
//! - [`instance`]: [`servovalve::valve::Servovalve`] as an [`fmi2::Model`] (the model's
//!   calls only); the instance is `fmi2::Store<Valve>`, the FMI layer's variable store,
//!   which applies the per-variable rules, the input clamping policy, the time checks and
//!   the FMU-state format to the model's own table;
//! - [`state`]: the model record's part of a saved FMU state (versioned, checksummed,
//!   every field validated); [`Snapshot`], [`serialize`] and [`deserialize`] are the whole
//!   state's (`instance` uses `state`, never the other way).
//!
//! The exports themselves are one line: `fmi2::export_fmi2!(instance::Instance)`.
//!
//! There is no global mutable state: each instance owns everything it uses, so instances
//! in one process, on one thread or many, are independent.
#![allow(non_snake_case)]

pub use servovalve_fmu_core::{deserialize, instance, serialize, state, Snapshot};

fmi2::export_fmi2!(instance::Instance);
