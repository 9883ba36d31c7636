//! cylinder: a double-acting differential hydraulic cylinder driving a mass load, the
//! model core of the project's second FMU (`crates/cylinder-fmu`, `cylinder.fmu`).
//!
//! What it models ([`equations`] reads element by element): two chambers with bulk modulus
//! `beta` and a vapour-pressure floor (the servovalve's chamber law), dead volumes `V_A0`,
//! `V_B0`, piston area `A_A = pi d_p^2 / 4` and annulus `A_B = pi (d_p^2 - d_r^2) / 4`,
//! stroke `L_s`; the moving mass `m` with viscous (`B_v`) and regularised Coulomb
//! (`F_c tanh(v / v_c)`) friction; stiff damped end stops at `x_p = 0` and `x_p = L_s`; an
//! external load force `F_L` (positive against extension, so that at rest
//! `p_A A_A - p_B A_B = F_L`); internal leakage `C_int (p_A - p_B)` and external rod-seal
//! leakage `C_ext (p_B - p_amb)`.
//!
//! Ports ([`ports`], parameter `port_mode`): 0 = flows in (`q_A`, `q_B`, positive into the
//! chambers, i.e. the servovalve's outputs as they are), pressures out; 1 = TLM ports in
//! Hopsan's convention (`c`, `Zc` in; `p`, `q` out with `p = c + Zc q`, `q` positive out of
//! the cylinder), the boundary relation solved inside the stiff solver.
//!
//! ```
//! use cylinder::{Cylinder, Parameters};
//!
//! // The default 40/20 mm cylinder at mid-stroke, chambers balanced (init_mode = 1);
//! // 2 l/min into chamber A and out of chamber B for 50 ms: the piston extends.
//! let mut c = Cylinder::new(Parameters::default()).unwrap();
//! let mut u = c.inputs();
//! u.q_A = 2.0 / 60000.0;
//! u.q_B = -u.q_A * c.derived().A_B / c.derived().A_A;
//! c.set_inputs(u).unwrap();
//! c.advance_to(0.05).unwrap();
//! assert!(c.outputs().v_p > 0.0 && c.outputs().x_p > 0.1);
//! ```
//!
//! Inputs are held between calls, or extrapolated to first order with
//! [`Cylinder::set_input_derivatives`] (`u(t) = u + du (t - t_c)` from the communication
//! point `t_c`, until [`Cylinder::set_inputs`] resets them), in the right-hand side and in
//! the port flows' feed-through; [`StateRecord`] carries them.
//!
//! [`monitor`] watches the chamber pressures from one communication step to the next and
//! names an unstable explicit coupling (the FMU reports it with fmi2Warning).
//!
//! The solver is the project's Rodas4 (the crate `ode`), the element laws the ones the
//! servovalve uses too (the crate `hydraulics`); the variable table is generated from
//! `modelDescription/modelDescription.xml` by the shared `md-codegen`.
#![forbid(unsafe_code)]
// The spec's names (p_A, A_B, F_L, ...) are kept, case included.
#![allow(non_snake_case)]

pub mod cylinder;
pub mod equations;
pub mod monitor;
pub mod params;
pub mod ports;
pub mod variables;

/// The co-simulation core's records of the inputs and of the integrator (crate cosim).
pub use cosim::{HeldRecord, SolverRecord};
pub use cylinder::{Cylinder, CylinderError, StateRecord};
/// The solver's types that the cylinder's API returns (the solver is the project's, the
/// crate `ode`).
pub use ode::{SolverError, SolverStats, StepReport, MAX_STEPS_PER_CALL};
pub use params::{Derived, ParamError, Parameters, PortMode};
pub use variables::{Inputs, Outputs};
