//! servovalve-bench: the virtual test bench - what the model is run through to give what a
//! bench measures. Depends on servovalve-data. Errors: [`frf::SineTestError`],
//! [`simulate::RunError`] (and the data crate's `DataError` for the files it reads).
//!
//! - [`simulate`]: the model's own run of an input file (the reference for the FMU tests).
//! - [`signal`]: sine fit, Welch H1 with coherence, FFT, phase unwrapping, crossings.
//! - [`frf`]: sine tests on the model, parallel over test points (rayon), f_-3dB and f_-90;
//!   [`frf::periodic`], the linearised model's periodic orbit the fast test starts on.
//! - [`synth`] and [`rng`]: the synthetic data-set generator and its seeded noise.
//! - [`linear`]: the linear state-space model at a steady operating point (`linearize`).
//! - [`paramset`]: parameter-set files (.json, .csv, SSP .ssv) written and read back
//!   (`--params FILE` of the CLI).
//! - [`progress`]: progress lines with elapsed time and ETA (`\r` only on a terminal).
#![forbid(unsafe_code)]
#![allow(clippy::needless_range_loop)]
// The spec's names (p_S, Q_LE, K_I, ...) are kept everywhere, case included.
#![allow(non_snake_case)]

pub mod frf;
pub mod linear;
pub mod paramset;
pub mod progress;
pub mod rng;
pub mod signal;
pub mod simulate;
pub mod synth;
