//! Least squares shared by the leakage identification ([`crate::leakage`]) and the
//! diagnosis ([`crate::diagnose`]): the coordinates a parameter is fitted in, the
//! Levenberg-Marquardt stop reasons in words, the covariance of a fit and its Wald
//! intervals with the exact Student-t quantile ([`stats`]). Each fit keeps its own
//! residuals and its own safeguards (profiles for the leakage, bounds and secant Jacobians
//! for the diagnosis); what both need is here once.
//!
//! ```
//! use servovalve_ident::lsq::{covariance, Scale};
//! use nalgebra::DMatrix;
//!
//! // A positive parameter fitted in log coordinates: theta = ln(p / start).
//! let s = Scale::Log;
//! assert!((s.value(2.0, s.theta_of(2.0, 5.0)) - 5.0).abs() < 1e-12);
//! // Straight-line fit y = a + b x through (0, 0), (1, 1), (2, 2.2): J is [1 x].
//! let j = DMatrix::from_row_slice(3, 2, &[1.0, 0.0, 1.0, 1.0, 1.0, 2.0]);
//! let cov = covariance(&j, 0.02, 3).unwrap();
//! assert!(cov[(0, 0)] > 0.0 && cov[(1, 1)] > 0.0);
//! ```

pub mod stats;

use levenberg_marquardt::TerminationReason;
use nalgebra::DMatrix;

pub use stats::t_quantile;

/// How a fitted coordinate `theta` maps to a parameter value, from its start value.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Scale {
    /// `p = start exp(theta)`: a positive parameter, fitted in relative terms.
    Log,
    /// `p = start + theta s`: a signed parameter (a lap), with the scale `s`.
    Linear(f64),
}

impl Scale {
    /// The value at coordinate `theta`.
    pub fn value(&self, start: f64, theta: f64) -> f64 {
        match *self {
            Scale::Log => start * theta.exp(),
            Scale::Linear(s) => start + theta * s,
        }
    }
    /// The coordinate of `value` (the inverse of [`Scale::value`]).
    pub fn theta_of(&self, start: f64, value: f64) -> f64 {
        match *self {
            Scale::Log => (value / start).ln(),
            Scale::Linear(s) => (value - start) / s,
        }
    }
}

/// The covariance of the fitted coordinates, `s^2 (J^T J)^-1` with `s^2 = ssr / (n - k)`
/// (`k` the columns of `J`); None when `J^T J` is singular.
pub fn covariance(j: &DMatrix<f64>, ssr: f64, n: usize) -> Option<DMatrix<f64>> {
    let s2 = ssr / n.saturating_sub(j.ncols()).max(1) as f64;
    (j.transpose() * j).try_inverse().map(|c| c * s2)
}

/// The Wald interval `theta +- t sd` mapped through `scale` (a log coordinate gives an
/// interval that is not symmetric about the value).
pub fn wald_interval(scale: Scale, start: f64, theta: f64, sd: f64, t: f64) -> (f64, f64) {
    let (a, b) = (
        scale.value(start, theta - t * sd),
        scale.value(start, theta + t * sd),
    );
    (a.min(b), a.max(b))
}

/// Why Levenberg-Marquardt stopped, in words (not the crate's variant names).
pub fn termination_text(t: &TerminationReason) -> String {
    match t {
        TerminationReason::User("jacobian") => {
            "the model could not be evaluated next to a trial parameter set (for the Jacobian)"
                .into()
        }
        TerminationReason::User(_) => {
            "the model could not be evaluated at a trial parameter set".into()
        }
        TerminationReason::Numerical(what) => format!("a non-finite value appeared ({what})"),
        TerminationReason::ResidualsZero => "converged (zero residuals)".into(),
        TerminationReason::Orthogonal => "converged (gradient test)".into(),
        TerminationReason::Converged { .. } => "converged".into(),
        TerminationReason::NoImprovementPossible(what) => {
            format!("no further improvement possible ({what} at machine precision)")
        }
        TerminationReason::LostPatience => "the evaluation budget ran out".into(),
        TerminationReason::NoParameters => "there is no parameter to fit".into(),
        TerminationReason::NoResiduals => "there are no residuals to fit".into(),
        TerminationReason::WrongDimensions(what) => {
            format!("the problem's dimensions do not agree ({what})")
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_covariance_of_a_straight_line_fit_is_the_textbook_one() {
        // y = a + b x at x = 0, 1, 2, 3: (J^T J)^-1 = [[7, -3], [-3, 2]] / 10.
        let j = DMatrix::from_row_slice(4, 2, &[1.0, 0.0, 1.0, 1.0, 1.0, 2.0, 1.0, 3.0]);
        let c = covariance(&j, 2.0, 4).unwrap(); // s^2 = 2 / (4 - 2) = 1
        for (got, want) in c.iter().zip([0.7, -0.3, -0.3, 0.2]) {
            assert!((got - want).abs() < 1e-12, "{got} vs {want}");
        }
        let singular = DMatrix::from_row_slice(2, 2, &[1.0, 2.0, 2.0, 4.0]);
        assert!(covariance(&singular, 1.0, 3).is_none());
    }

    #[test]
    fn a_log_coordinate_gives_a_positive_asymmetric_interval() {
        let (lo, hi) = wald_interval(Scale::Log, 2.0, 0.0, 0.5, 2.0);
        assert!(
            (lo - 2.0 * (-1.0f64).exp()).abs() < 1e-12 && (hi - 2.0 * 1.0f64.exp()).abs() < 1e-12
        );
        let (lo, hi) = wald_interval(Scale::Linear(-1e-6), 1e-6, 0.0, 1.0, 2.0);
        assert!(
            (lo + 1e-6).abs() < 1e-18 && (hi - 3e-6).abs() < 1e-18,
            "{lo} {hi}"
        );
    }

    #[test]
    fn stop_reasons_are_words_not_variant_names() {
        let t = termination_text(&TerminationReason::User("jacobian"));
        assert!(!t.contains("User") && t.contains("Jacobian"), "{t}");
    }
}
