//! hydraulic-supply: a pump with a relief valve behind a pressure line, the model core of
//! the project's supply FMU (`crates/supply-fmu`, `supply.fmu`), so that the servovalve's
//! supply pressure `p_S` is not an ideal constant in a system.
//!
//! What it models ([`equations`] reads element by element): a fixed-displacement pump
//! (`Q_p`, internal leakage `C_pl`) into the pump volume `V_P`; a relief valve to tank with
//! a linear pressure override (`p_cr`, `K_rv`, rounded over `dp_rv`); a pressure line of
//! length `L_l` and bore `d_l` as one lumped segment (laminar friction plus a filter's
//! `R_f`, the oil column's inertance `rho L_l / A_l`) ending in the outlet volume (the
//! line's own oil plus `V_S0`), where the consumer draws `q_S`. Output: the outlet pressure
//! `p_S` (and `p_P`, the line flow, the relief flow). Causality: flow in, pressure out (the
//! complement of the servovalve's supply port: valve `q_S` -> supply `q_S`, supply `p_S`
//! -> valve `p_S`).
//!
//! ```
//! use hydraulic_supply::{Parameters, Supply};
//!
//! // The default 30 l/min pump, relief cracking at 200 bar (gauge), at rest with no draw:
//! // the pump's whole flow goes over the relief valve, 10 bar above cracking.
//! let mut s = Supply::new(Parameters::default()).unwrap();
//! let y = s.outputs();
//! assert!((y.p_S - 211e5).abs() < 0.1e5 && y.relief_open);
//! // 20 l/min drawn for 50 ms: the relief valve passes less, the pressure falls a little.
//! let mut u = s.inputs();
//! u.q_S = 20.0 / 60000.0;
//! s.set_inputs(u).unwrap();
//! s.advance_to(0.05).unwrap();
//! assert!(s.outputs().p_S < y.p_S - 5e5);
//! ```
//!
//! What is **estimated**: every default (a generic 30 l/min power unit with a 1 m, 10 mm
//! hose); the line is one lumped R-I-C segment, so wave propagation (the quarter-wave
//! resonance of a long line) is not modelled. The solver is the project's Rodas4
//! (the crate `ode`), the chamber law the servovalve's.
#![forbid(unsafe_code)]
// The spec's names (p_S, Q_p, ...) are kept, case included.
#![allow(non_snake_case)]

pub mod equations;
pub mod params;
pub mod supply;
pub mod variables;

/// The co-simulation core's records of the input and of the integrator (crate cosim).
pub use cosim::{HeldRecord, SolverRecord};
pub use ode::{
    SolverError, SolverStats, StepLimit, StepReport, MAX_DIFFERENCED_STEPS_PER_CALL,
    MAX_STEPS_PER_CALL,
};
pub use params::{Derived, ParamError, Parameters};
pub use supply::{StateRecord, Supply, SupplyError};
pub use variables::{Inputs, Outputs};
