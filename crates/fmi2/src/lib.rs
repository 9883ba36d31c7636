//! fmi2: the FMI 2.0 co-simulation layer that the project's FMUs share.
//!
//! An FMU of this project is a model in safe Rust plus one line:
//!
//! ```ignore
//! // in the FMU crate (a cdylib): MyInstance implements fmi2::Slave
//! fmi2::export_fmi2!(MyInstance);
//! ```
//!
//! [`export_fmi2!`] writes the 34 `#[no_mangle]` functions of FMI 2.0 co-simulation as
//! one-line adapters over the generic bodies of [`glue`], and checks each against its
//! typedef in the project's own `fmi2.h`. The bodies do everything that does not depend on
//! the model:
//! - pointer and count checks, C strings to `&str`, arrays to slices;
//! - the standard's call table ([`state_machine`]): a call not allowed in the instance's
//!   state is refused with `fmi2Error` and a message naming the call and the state;
//! - `catch_unwind` around the whole body, table check and logging included: a panic
//!   never crosses the C boundary, it becomes `fmi2Fatal` and the instance is then only
//!   freed;
//! - statuses: an `Err` is `fmi2Error` (instance in `Error`), a warning `fmi2Warning`, a
//!   discarded step `fmi2Discard` (instance in `StepFailed`), each with its reason given to
//!   the importer's logger whenever there is one ([`log`]);
//! - FMU states as boxed snapshots of the slave, their (de)serialization through the
//!   slave's codec, with [`codec`] providing the checked, versioned byte format;
//! - the resource-location URI ([`uri`]) and the status inquiries.
//!
//! What is the model's is the [`Slave`] trait: variables (with the per-variable rules of
//! [`vars`]), initialization, the step, snapshots, derivatives.
//!
//! `unsafe` lives here (the C boundary) and in the adapters the macro writes; the model
//! crates forbid it.
#![allow(non_snake_case)]

pub mod codec;
pub mod ffi;
pub mod glue;
pub mod log;
mod macros;
pub mod slave;
pub mod state_machine;
pub mod uri;
pub mod vars;

pub use slave::{Done, Experiment, FmiError, Slave};
pub use state_machine::{Call, State};
