//! The analysis layer: what turns the model into answers about a real valve.
//!
//! - [`table`]: numeric CSV reading/writing with file/line/column errors.
//! - [`simulate`]: the model's own run of an input file (the reference for FMU tests).
pub mod data;
pub mod frf;
pub mod leakage;
pub mod report;
pub mod rng;
pub mod signal;
pub mod svg;
pub mod synth;
pub mod simulate;
pub mod table;

pub use table::DataError;
