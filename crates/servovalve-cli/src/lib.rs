//! servovalve-cli: the command line `servovalve` (`src/bin/servovalve.rs`) and its
//! comparison report, on top of servovalve-size, servovalve-ident, servovalve-bench and
//! servovalve-data.
//!
//! - [`report`] and [`svg`]: the comparison report (Markdown, SVG, JSON).
#![forbid(unsafe_code)]
#![allow(clippy::needless_range_loop)]
// The spec's names (p_S, Q_LE, K_I, ...) are kept everywhere, case included.
#![allow(non_snake_case)]

pub mod report;
pub mod svg;
