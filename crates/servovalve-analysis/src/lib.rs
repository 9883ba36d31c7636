//! servovalve-analysis: what turns the model (crate `servovalve`) into answers about a
//! real valve, and the command line `servovalve` (`src/bin/servovalve.rs`).
//!
//! - [`defaults`]: the model's default pressures and full-scale command, from the generated
//!   variable table (modelDescription.xml).
//! - [`files`]: safe reading (regular files inside the data-set folder, size limits, no
//!   echo of foreign content), atomic writing, JSON with duplicate keys refused.
//! - [`table`]: numeric CSV reading/writing with file/line/column errors ([`DataError`]).
//! - [`data`]: bench data sets (`dataset.json` + CSV files, `spec/data-formats.md`), checked
//!   completely on reading.
//! - [`simulate`]: the model's own run of an input file (the reference for the FMU tests).
//! - [`signal`]: sine fit, Welch H1 with coherence, FFT, phase unwrapping, crossings.
//! - [`frf`]: sine tests on the model, parallel over test points (rayon), f_-3dB and f_-90.
//! - [`leakage`]: Levenberg-Marquardt identification of the spool metering parameters from a
//!   blocked-port leakage curve, with confidence intervals and identifiability checks.
//! - [`progress`]: progress lines with elapsed time and ETA (`\r` only on a terminal).
//! - [`lsq`]: least squares shared by the leakage fit and the diagnosis (coordinates,
//!   covariance, Wald intervals, exact t quantiles, LM stop reasons in words).
//! - [`report`] and [`svg`]: the comparison report (Markdown, SVG, JSON).
//! - [`diagnose`]: which extension of `effects.md` the data show: candidates fitted to a
//!   training part, ranked by an information criterion, the gain on held-out data.
//! - [`size`]: `servovalve size`, a parameter set from a datasheet's catalogue figures
//!   (rated flow, rated current, null leakage, -90 deg frequency and damping at 5 % stroke,
//!   supply), refined by re-simulation until every figure is within its tolerance.
//! - [`paramset`]: parameter-set files (.json, .csv, SSP .ssv) written and read back
//!   (`--params FILE` of the CLI).
//! - [`synth`] and [`rng`]: the synthetic data-set generator and its seeded noise.
//! - [`blind`]: the blind study of the diagnosis (hidden effects, data made through another
//!   path than the fit, perturbed base parameters), shared by its example and CI test.
#![forbid(unsafe_code)]
#![allow(clippy::needless_range_loop)]
// The spec's names (p_S, Q_LE, K_I, ...) are kept everywhere, case included.
#![allow(non_snake_case)]

pub mod blind;
pub mod data;
pub mod defaults;
pub mod diagnose;
pub mod files;
pub mod frf;
pub mod leakage;
pub mod lsq;
pub mod paramset;
pub mod progress;
pub mod report;
pub mod rng;
pub mod signal;
pub mod simulate;
pub mod size;
pub mod svg;
pub mod synth;
pub mod table;

pub use table::DataError;
