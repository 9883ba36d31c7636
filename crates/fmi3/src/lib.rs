//! fmi3: the FMI 3.0 Co-Simulation layer of the project's FMUs, beside the FMI 2.0 layer
//! (crate `fmi2`) and over the same model interface.
//!
//! An FMU crate whose `lib.rs` says `fmi3::export_fmi3!(fmi2::Store<MyModel>);` exports
//! the FMI 3.0 functions (all 75 of the standard: importers such as fmpy load every one;
//! the Model Exchange and Scheduled Execution ones refuse the call). Everything below the C API is fmi2's and FMI-version-independent: the
//! variable store [`fmi2::Store`] (lookup, causality dispatch, clamping policy, time
//! checks, work bound, directional derivatives), the [`fmi2::Slave`] and [`fmi2::Model`]
//! traits, the FMU-state byte format ([`fmi2::snapshot`], [`fmi2::codec`]), the log
//! categories and switches ([`fmi2::log`]) and the pointer helpers of [`fmi2::glue`]. What
//! is FMI 3.0's lives here:
//!
//! - [`ffi`]: bindgen over the project's own `src/fmi3.h` (written from the standard's
//!   function list; `tests/fmi3_header.rs` checks it against the standard's headers);
//! - [`state_machine`]: the FMI 3.0 Co-Simulation call table;
//! - [`glue`]: the generic bodies (`catch_unwind` around each), [`export_fmi3!`] the
//!   one-line adapters, [`log`] the FMI 3.0 logger callback;
//! - [`md`]: the FMI 3.0 modelDescription.xml written from the model's variable table.
//!
//! Supported: Co-Simulation without Event Mode, Float64, Int32 and Boolean variables,
//! FMU states (get, set, serialize), directional derivatives (outputs by inputs).
//! Refused with fmi3Error and a log line saying why: Event Mode, clocks, Configuration
//! Mode, adjoint derivatives, output derivatives, run-time variable dependencies, and any
//! value reference of a type the FMU has none of, and every Model Exchange and Scheduled
//! Execution function (`fmi3InstantiateModelExchange` and
//! `fmi3InstantiateScheduledExecution` return NULL with a log line).
#![allow(non_snake_case)]

pub mod ffi;
pub mod glue;
pub mod log;
mod macros;
pub mod md;
pub mod state_machine;

pub use state_machine::{Call, State};
