//! hydraulics: the bond-graph element laws shared by the project's hydraulic models, so
//! that the cylinder and the supply use them without depending on the valve crate
//! (`servovalve` re-exports them as `servovalve::elements::{chamber, mechanics}`).
//!
//! - [`chamber`]: a C element, the pressure build-up of a chamber (compressibility, a
//!   volume changed by a piston), with the vapour-pressure limit.
//! - [`mechanics`]: I, C and R elements of the mechanical side, the contact of hard stops,
//!   Coulomb friction, and the torque motor's gyrator.
#![forbid(unsafe_code)]

pub mod chamber;
pub mod mechanics;
