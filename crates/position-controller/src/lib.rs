//! position-controller: the outer position loop of a valve-controlled cylinder, the model
//! core of the project's controller FMU (`crates/controller-fmu`, `controller.fmu`).
//!
//! A PI controller on the piston position error with the command saturated at `+-u_max`
//! (the servovalve's +-10 V) and conditional-integration anti-windup ([`law`]); the
//! reference is the input `x_ref` or a built-in smooth step (`ref_mode = 1`: from `x_ref0`
//! by `dx_ref`, starting at `t_ref`, lasting `T_ref`). Connect the cylinder's `x_p` to the
//! input `x_p` and the output `u_cmd` to the servovalve's `u_cmd`.
//!
//! ```
//! use position_controller::{Parameters, PositionController};
//!
//! let mut c = PositionController::new(Parameters::default()).unwrap();
//! let mut u = c.inputs();
//! u.x_p = 0.1; // at the start of the reference
//! c.set_inputs(u).unwrap();
//! c.advance_to(0.02).unwrap(); // half-way up the default 20 mm smooth step
//! let y = c.outputs();
//! assert!((y.x_set - 0.11).abs() < 1e-12);
//! assert!((y.u_cmd - 10.0).abs() < 1e-9, "10 mm at 1 V/mm");
//! ```
//!
//! The gains are a starting point sized for the project's default valve and cylinder
//! (a position-loop gain of about 40 1/s, well below the hydraulic natural frequency), not
//! a tuned design.
#![forbid(unsafe_code)]
#![allow(non_snake_case)]

pub mod controller;
pub mod law;
pub mod params;
pub mod variables;

pub use controller::{ControllerError, PositionController, StateRecord};
/// The co-simulation core's record of the held inputs (crate cosim).
pub use cosim::HeldRecord;
pub use params::{ParamError, Parameters};
pub use variables::{Inputs, Outputs};
