//! The controller's parameters: [`check`] tests every value against its declared range.

pub use crate::variables::Parameters;
use crate::variables::{Causality, VarType, VARIABLES};

/// Why a parameter set is refused.
#[derive(Debug, Clone, PartialEq)]
pub enum ParamError {
    /// A value outside its declared range (or not finite).
    OutOfRange {
        name: &'static str,
        value: f64,
        min: f64,
        max: f64,
    },
}

impl std::fmt::Display for ParamError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ParamError::OutOfRange {
                name,
                value,
                min,
                max,
            } => write!(
                f,
                "parameter {name} = {value:e} is outside its allowed range [{min:e}, {max:e}]"
            ),
        }
    }
}

impl std::error::Error for ParamError {}

/// Checks every parameter against its declared range.
pub fn check(p: &Parameters) -> Result<(), ParamError> {
    for (vr, value) in p.values() {
        let def = VARIABLES
            .iter()
            .find(|d| d.vr == vr && d.causality == Causality::Parameter && d.ty != VarType::Boolean)
            .expect("every parameter is in the variable table");
        let (min, max) = (
            def.min.unwrap_or(f64::NEG_INFINITY),
            def.max.unwrap_or(f64::INFINITY),
        );
        if !value.is_finite() || value < min || value > max {
            return Err(ParamError::OutOfRange {
                name: def.name,
                value,
                min,
                max,
            });
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_defaults_pass_and_ranges_are_refused_by_name() {
        assert!(check(&Parameters::default()).is_ok());
        let mut p = Parameters::default();
        p.K_p = -1.0;
        assert!(check(&p)
            .unwrap_err()
            .to_string()
            .contains("parameter K_p = -1e0"));
        p = Parameters::default();
        p.ref_mode = 2;
        assert!(check(&p).unwrap_err().to_string().contains("ref_mode"));
        p = Parameters::default();
        p.T_ref = f64::NAN;
        assert!(check(&p).unwrap_err().to_string().contains("T_ref"));
    }
}
