//! servovalve-data: the measured-data set files and their reader, below every analysis
//! crate. Errors: [`DataError`] (file/line/column), [`files::FileError`].
//!
//! - [`defaults`]: the model's default pressures and full-scale command, from the generated
//!   variable table (modelDescription.xml).
//! - [`files`]: safe reading (regular files inside the data-set folder, size limits, no
//!   echo of foreign content), atomic writing, JSON with duplicate keys refused.
//! - [`table`]: numeric CSV reading/writing with file/line/column errors ([`DataError`]).
//! - [`data`]: bench data sets (`dataset.json` + CSV files, `spec/data-formats.md`), checked
//!   completely on reading.
//! - [`oil`]: the data set's oil temperature as the parameter `T_oil` (with an oil grade
//!   set), or a warning that the model's oil is the constants.
#![forbid(unsafe_code)]
#![allow(clippy::needless_range_loop)]
// The spec's names (p_S, Q_LE, K_I, ...) are kept everywhere, case included.
#![allow(non_snake_case)]

pub mod data;
pub mod defaults;
pub mod files;
pub mod oil;
pub mod table;

pub use table::DataError;
