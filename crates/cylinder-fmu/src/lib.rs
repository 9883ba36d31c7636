//! cylinder-fmu: the cylinder/load model (crate `cylinder`) as an FMI 2.0 co-simulation
//! FMU; this cdylib is `cylinder.fmu`'s binary (`binaries/linux64/cylinder.so`).
//!
//! The FMI layer is the shared crate `fmi2` (the same as the servovalve FMU's); this crate
//! exports, from `cylinder-fmu-core` (shared with the FMI 3.0 FMU), what is the cylinder's:
//! - [`instance`]: [`cylinder::Cylinder`] and its coupling monitor as an [`fmi2::Model`]
//!   (the model's calls only); the instance is `fmi2::Store<CylinderModel>`, the FMI
//!   layer's variable store, with the project's input policy (outside the declared range:
//!   clamped, fmi2Warning; non-finite: refused) and step policy (a step that ends in a
//!   non-physical state, or that the solver cannot complete, is discarded with a message
//!   and the instance stays at the start of the step);
//! - [`state`]: the model record's part of a saved FMU state (with the monitor), its
//!   byte form through `fmi2::snapshot` and `fmi2::codec`; [`Snapshot`], [`serialize`]
//!   and [`deserialize`] are the whole state's (`instance` uses `state`, never the other
//!   way).
//!
//! The exports are one line: `fmi2::export_fmi2!(instance::Instance)`.
#![allow(non_snake_case)]

pub use cylinder_fmu_core::{deserialize, instance, serialize, state, Snapshot};

fmi2::export_fmi2!(instance::Instance);
