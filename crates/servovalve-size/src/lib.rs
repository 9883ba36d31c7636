//! servovalve-size: `servovalve size`, a parameter set from a datasheet's catalogue figures
//! (rated flow, rated current, null leakage, -90 deg frequency and damping at 5 % stroke,
//! supply), refined by re-simulation until every figure is within its tolerance. Depends on
//! servovalve-ident (least squares), servovalve-bench and servovalve-data. Errors:
//! [`size::SizeError`], [`size::datasheet::DatasheetError`].
#![forbid(unsafe_code)]
#![allow(clippy::needless_range_loop)]
// The spec's names (p_S, Q_LE, K_I, ...) are kept everywhere, case included.
#![allow(non_snake_case)]

pub mod size;
