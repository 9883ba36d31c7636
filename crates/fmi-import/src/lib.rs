//! fmi-import: the project's own FMI 2.0 co-simulation importer, for its tests and tools.
//!
//! It loads an FMU's binary (`.so` or `.dll`) with libloading, as a simulation tool loads
//! it, and calls it through its own declarations of the 44 functions ([`api`], written from
//! the standard's text and independent of the fmi2 crate's `fmi2.h`, so that the two are
//! checked against each other). Two layers over the same instance:
//!
//! - the raw calls ([`Instance::do_step`], [`Instance::get_real`], ...) return the FMU's
//!   status as it is, for the conformance tests that check every status;
//! - the checked calls ([`Instance::try_do_step`], ..., in `checked.rs`) turn fmi2Discard,
//!   fmi2Error and fmi2Fatal into an [`Error`] naming the function and carrying the FMU's
//!   log, for tools that drive an FMU through a run (fmu-pack's cross-check reference, the
//!   win64 check under wine in `src/bin/fmu-check.rs`).
//!
//! [`crosscheck`] holds the cross-check experiment's procedure (inputs sampled from the
//! table, the call sequence, the recorded outputs) that fmu-pack uses to write the
//! reference and fmu-check uses to reproduce it; [`description`] reads what an importer
//! needs from a modelDescription.xml.
//!
//! `unsafe` is allowed here, as in the other FFI crates: the calls into the loaded library
//! and the logger callback. Each block says what makes it sound; everything that is not
//! a foreign call is safe code.

pub mod api;
mod checked;
pub mod conformance;
pub mod crosscheck;
pub mod description;
mod fmu;
pub mod uri;

pub use api::*;
pub use checked::Error;
pub use fmu::*;
