//! servovalve: a two-stage electro-hydraulic servovalve (Xu et al. 2010) as an FMI 2.0
//! co-simulation FMU.
#![allow(clippy::needless_range_loop)]

pub mod params;
pub mod solver;
pub mod valve;
pub mod variables;
