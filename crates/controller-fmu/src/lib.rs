//! controller-fmu: the position controller (crate `position-controller`) as an FMI 2.0
//! co-simulation FMU; this cdylib is `controller.fmu`'s binary (`binaries/linux64/controller.so`).
//!
//! The FMI layer is the shared crate `fmi2`; this crate exports, from its `-fmu-core` crate (shared with the FMI 3.0 FMU), what is the controller's, in
//! the shape of the cylinder FMU's (`crates/cylinder-fmu`):
//! - [`instance`]: [`position_controller::PositionController`] as an [`fmi2::Model`] (the
//!   model's calls only); the instance is `fmi2::Store<ControllerModel>`, the FMI layer's
//!   variable store, with the project's input policy (outside the declared range: clamped,
//!   fmi2Warning; non-finite: refused);
//! - [`state`]: the model record's part of a saved FMU state, its byte form through
//!   `fmi2::snapshot` and `fmi2::codec`; [`Snapshot`], [`serialize`] and [`deserialize`]
//!   are the whole state's (`instance` uses `state`, never the other way).
//!
//! The exports are one line: `fmi2::export_fmi2!(instance::Instance)`.
#![allow(non_snake_case)]

pub use controller_fmu_core::{deserialize, instance, serialize, state, Snapshot};

fmi2::export_fmi2!(instance::Instance);
