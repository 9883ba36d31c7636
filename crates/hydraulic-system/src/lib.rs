//! hydraulic-system: the monolithic reference of the project's shipped co-simulation
//! systems (`examples/systems/`): the servovalve, the cylinder with its load, the supply
//! and the position controller, each model's own equations (their crates' `evaluate` and
//! `derivatives`, not copies), assembled into **one** ODE and integrated by the project's
//! Rodas4 with no communication step, so every connection holds at every instant.
//!
//! A co-simulation of the four FMUs couples the same equations through held values at a
//! communication step; the difference between the two is the coupling error, which is
//! what the shipped systems' tests measure (`tests/python/test_systems.py`).
//!
//! ```no_run
//! use hydraulic_system::{simulate, Spec};
//! let spec = Spec::from_json(&std::fs::read_to_string("target/systems/servo_position/spec.json").unwrap()).unwrap();
//! let run = simulate(&spec).unwrap();
//! println!("x_p at the end: {} m", run.samples.last().unwrap().x_p);
//! ```
//!
//! The command `system-reference SPEC.json OUT.csv` writes the samples as CSV.
#![forbid(unsafe_code)]
#![allow(non_snake_case)]

pub mod jacobi;
pub mod spec;
pub mod system;

pub use spec::{Spec, SpecError};
pub use system::{simulate, Models, Run, Sample, SystemError};
