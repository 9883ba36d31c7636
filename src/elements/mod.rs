//! The bond-graph elements of the servovalve, each with its constitutive law.
//!
//! Every element works on bonds carrying an effort and a flow whose product is power:
//! pressure (Pa) and volume flow (m^3/s) on hydraulic bonds, force (N) and velocity (m/s) or
//! torque (N m) and angular velocity (rad/s) on mechanical ones. Each function states its
//! sign convention; the servovalve ([`crate::valve`]) joins them at 0- and 1-junctions as in
//! figures 2, 3, 5, 6 and 7 of the paper.
//!
//! - [`orifice`]: R elements of the hydraulics: the fixed inlet and drain orifices, the
//!   nozzle/flapper curtain (a modulated 2-port R with its jet force) and the spool's
//!   metering orifices (rounded edges, laminar/turbulent law, overlap leakage, flow force).
//! - [`chamber`] (crate `hydraulics`): the pilot chambers, a 2-port C element (compressibility, volume changed by
//!   the spool through the TF of area A_s), with the vapour-pressure limit.
//! - [`mechanics`] (crate `hydraulics`): I, C and R elements of the mechanical side, the contact of hard stops,
//!   the spool's Coulomb friction, and the torque motor's gyrator.
//! - [`oil`]: the oil's density and viscosity against temperature (ISO VG 32 and 46,
//!   Walther's equation), used when the parameter `oil_grade` is set.
//! - [`torque_motor`]: the extensions of the torque motor: coil and driver, magnetic
//!   hysteresis, eddy-current lag.

/// The chamber and mechanics laws live in the crate `hydraulics`, shared with the cylinder
/// and the supply; these paths stay.
pub use hydraulics::{chamber, mechanics};
pub mod oil;
pub mod orifice;
pub mod torque_motor;
