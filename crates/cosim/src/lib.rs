//! cosim: the co-simulation core that the project's four models share (the valve, the
//! cylinder, the supply and the position controller), below the FMI layer and free of it.
//!
//! - [`HeldInputs`] ([`held`]): the inputs set at a communication point, held or
//!   extrapolated to first order with their rates, clamped into their declared ranges
//!   (the variable table's `min`/`max`), with the sentence for an extrapolation that
//!   leaves its range, a canonical save and a validated restore.
//! - [`Stepper`] ([`stepper`]): the stiff integrator with its options (tolerances from
//!   state scales, the step bound), the up-front work bound of a call
//!   ([`Stepper::step_limit`]: the limit the integrator stops a run at), and its
//!   [`SolverRecord`].
//! - [`ModelError`] and [`ParamError`] ([`error`]): why a model cannot go on, one enum for
//!   all four; [`ranges`]: every parameter against its declared range.
//! - [`monitor`]: the signature of an unstable explicit coupling in a port's pressure
//!   (the cylinder's and the valve's coupling monitors word their reports from it).
//!
//! A model holds a `HeldInputs<Inputs>` and a `Stepper`, gives the stepper an
//! [`ode::OdeSystem`] that reads its inputs through [`HeldInputs::at`], and saves both in
//! its record ([`HeldRecord`], [`SolverRecord`]); the FMI layer writes and reads those
//! records in one codec (`fmi2::snapshot::{write_held, read_held, write_solver,
//! read_solver}`).
#![forbid(unsafe_code)]

pub mod error;
pub mod held;
pub mod monitor;
pub mod ranges;
pub mod stepper;

pub use error::{ModelError, ParamError};
pub use held::{HeldInputs, HeldRecord};
/// The up-front work bound's limit (crate ode), what [`Stepper::step_limit`] returns.
pub use ode::StepLimit;
pub use stepper::{SolverRecord, Stepper};
