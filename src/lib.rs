//! servovalve: a two-stage electro-hydraulic servovalve (Xu et al. 2010) as an FMI 2.0
//! co-simulation FMU.
#![allow(clippy::needless_range_loop)]
// The spec's names (p_S, Q_LE, K_I, ...) are kept everywhere, case included.
#![allow(non_snake_case)]

pub mod analysis;
pub mod elements;
pub mod fmi;
pub mod params;
pub mod solver;
pub mod valve;
pub mod variables;
