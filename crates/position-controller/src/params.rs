//! The controller's parameters: [`check`] tests every value against its declared range.

pub use crate::variables::Parameters;
use crate::variables::VARIABLES;

/// Why a parameter set is refused (the co-simulation core's, shared by the project's
/// models).
pub use cosim::ParamError;

/// Checks every parameter against its declared range.
pub fn check(p: &Parameters) -> Result<(), ParamError> {
    cosim::ranges::check_parameters(p, &VARIABLES)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_defaults_pass_and_ranges_are_refused_by_name() {
        assert!(check(&Parameters::default()).is_ok());
        let mut p = Parameters {
            K_p: -1.0,
            ..Default::default()
        };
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
