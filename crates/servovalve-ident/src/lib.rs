//! servovalve-ident: identification from bench data - least squares, the leakage fit and
//! calibration, the diagnosis of effects. Depends on servovalve-bench and servovalve-data.
//! Errors: [`leakage::FitError`], [`diagnose::DiagnoseError`].
//!
//! - [`lsq`]: least squares shared by the leakage fit and the diagnosis (coordinates,
//!   covariance, Wald intervals, exact t quantiles, LM stop reasons in words).
//! - [`leakage`]: Levenberg-Marquardt identification of the spool metering parameters from a
//!   blocked-port leakage curve, with confidence intervals and identifiability checks;
//!   [`leakage::leakage_calibrated`], a data set's leakage calibration.
//! - [`diagnose`]: which extension of `effects.md` the data show: candidates fitted to a
//!   training part, ranked by an information criterion, the gain on held-out data.
#![forbid(unsafe_code)]
#![allow(clippy::needless_range_loop)]
// The spec's names (p_S, Q_LE, K_I, ...) are kept everywhere, case included.
#![allow(non_snake_case)]

pub mod diagnose;
pub mod leakage;
pub mod lsq;
