//! The model's defaults as the analysis uses them, read from the generated variable table
//! (`servovalve::variables`, i.e. modelDescription.xml), never written again by hand.
//!
//! - [`supply_pressure_Pa`] and [`tank_pressure_Pa`]: the start values of the inputs p_S
//!   and p_T (211e5 Pa and 1e5 Pa absolute today): the default sine-test pressures of
//!   `servovalve bode`, and the atmosphere added to gauge pressures by the data reader.
//! - [`U_FULL_SCALE`]: the command for the rated stroke (10 V), the model's own constant,
//!   which is also the declared maximum of the input u_cmd.

use servovalve::variables::by_name;

pub use servovalve::valve::electronics::U_FULL_SCALE;

/// The start value of the variable `name` in modelDescription.xml. Panics for a name the
/// table does not have or without a start value: the names used here are fixed, and the
/// tests check each of them.
pub fn declared_start(name: &str) -> f64 {
    by_name(name)
        .and_then(|v| v.start)
        .unwrap_or_else(|| panic!("modelDescription.xml gives no start value of {name}"))
}

/// The declared maximum of the variable `name` (panics as [`declared_start`]).
pub fn declared_max(name: &str) -> f64 {
    by_name(name)
        .and_then(|v| v.max)
        .unwrap_or_else(|| panic!("modelDescription.xml gives no maximum of {name}"))
}

/// The default absolute supply pressure (Pa): the start value of p_S.
pub fn supply_pressure_Pa() -> f64 {
    declared_start("p_S")
}

/// The default absolute tank pressure (Pa): the start value of p_T.
pub fn tank_pressure_Pa() -> f64 {
    declared_start("p_T")
}
