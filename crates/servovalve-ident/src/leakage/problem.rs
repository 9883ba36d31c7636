//! The least-squares problem of the leakage identification: its coordinates (log scale for
//! positive parameters, linear for laps and for the mean and half-difference of a lap pair),
//! the residuals in l/min, a Jacobian by central differences that survives a model failure
//! on one side, and the Levenberg-Marquardt run with some coordinates fixed (for holds and
//! for profiles).

use levenberg_marquardt::{LeastSquaresProblem, LevenbergMarquardt};
use nalgebra::{storage::Owned, DMatrix, DVector, Dyn};
use rayon::prelude::*;

use super::LeakageModel;
use servovalve::params::Parameters;

pub(super) const LPM: f64 = 60000.0;
const FAILED_RESIDUAL: f64 = 1e6;

/// How a coordinate maps to parameter values ([`crate::lsq::Scale`]); for a linear
/// coordinate each member parameter moves by `theta s weight` from its start.
pub(super) use crate::lsq::Scale;

/// One fitted coordinate: a parameter, or a combination of two laps.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct Coord {
    /// The parameter's name, or the combination, e.g. `(x_10 + x_30)/2`.
    pub label: String,
    pub start: f64,
    pub scale: Scale,
    /// Value references and weights of the parameters it moves.
    pub members: Vec<(u32, f64)>,
    /// A pair's half-difference: its sign is what an exchange of the pair flips.
    pub half_difference: bool,
}

impl Coord {
    pub fn value(&self, theta: f64) -> f64 {
        self.scale.value(self.start, theta)
    }
    /// The coordinate `theta` of a value (inverse of [`Coord::value`]).
    pub fn theta_of(&self, value: f64) -> f64 {
        self.scale.theta_of(self.start, value)
    }
}

/// The parameters at coordinates `theta` (every coordinate, fixed ones included).
pub(super) fn params_at(base: &Parameters, coords: &[Coord], theta: &[f64]) -> Parameters {
    let mut p = *base;
    for (c, &t) in coords.iter().zip(theta) {
        match c.scale {
            Scale::Log => {
                p.set_real(c.members[0].0, c.value(t));
            }
            Scale::Linear(s) => {
                for &(vr, w) in &c.members {
                    let v = p.get_real(vr).expect("a real parameter");
                    p.set_real(vr, v + t * s * w);
                }
            }
        }
    }
    p
}

/// The model's curve (m^3/s) for a parameter set, or None where it fails.
pub(super) fn curve(model: &LeakageModel, p: &Parameters, x_s: &[f64]) -> Option<Vec<f64>> {
    model(p, x_s)
        .ok()
        .filter(|c| c.len() == x_s.len() && c.iter().all(|v| v.is_finite()))
}

/// The residuals' sum of squares ((l/min)^2) of a parameter set.
pub(super) fn ssr_of(model: &LeakageModel, p: &Parameters, x_s: &[f64], q: &[f64]) -> f64 {
    match curve(model, p, x_s) {
        Some(c) => c.iter().zip(q).map(|(m, q)| ((m - q) * LPM).powi(2)).sum(),
        None => f64::INFINITY,
    }
}

/// The problem with the coordinates `fixed[k] = Some(theta)` held there and the others free.
pub(super) struct Problem<'a> {
    pub model: &'a LeakageModel,
    pub base: Parameters,
    pub coords: &'a [Coord],
    pub fixed: Vec<Option<f64>>,
    pub x_s: &'a [f64],
    pub q: &'a [f64],
    /// The free coordinates.
    pub theta: DVector<f64>,
}

impl Problem<'_> {
    /// Every coordinate from the free ones.
    pub fn full(&self, free: &[f64]) -> Vec<f64> {
        let mut it = free.iter();
        self.fixed
            .iter()
            .map(|f| f.unwrap_or_else(|| *it.next().expect("one value per free coordinate")))
            .collect()
    }
    pub fn params(&self, free: &[f64]) -> Parameters {
        params_at(&self.base, self.coords, &self.full(free))
    }
    pub fn residuals_at(&self, free: &[f64]) -> Option<DVector<f64>> {
        let c = curve(self.model, &self.params(free), self.x_s)?;
        // A non-finite residual is a failed evaluation, not a direction.
        Some(DVector::from_iterator(
            c.len(),
            c.iter().zip(self.q).map(|(m, q)| (m - q) * LPM),
        ))
        .filter(|r| r.iter().all(|v| v.is_finite()))
    }
    /// Central differences; one-sided where the model fails on one side, a zero column
    /// where it fails on both (the coordinate cannot move there).
    pub fn jacobian_at(&self, free: &[f64]) -> DMatrix<f64> {
        let h = 1e-4;
        let r0 = || self.residuals_at(free);
        let cols: Vec<Option<DVector<f64>>> = (0..free.len())
            .into_par_iter()
            .map(|k| {
                let (mut a, mut b) = (free.to_vec(), free.to_vec());
                a[k] += h;
                b[k] -= h;
                match (self.residuals_at(&a), self.residuals_at(&b)) {
                    (Some(ra), Some(rb)) => Some((ra - rb) / (2.0 * h)),
                    (Some(ra), None) => r0().map(|r| (ra - r) / h),
                    (None, Some(rb)) => r0().map(|r| (r - rb) / h),
                    (None, None) => None,
                }
            })
            .collect();
        let mut j = DMatrix::zeros(self.x_s.len(), free.len());
        for (k, c) in cols.into_iter().enumerate() {
            if let Some(c) = c {
                j.set_column(k, &c);
            }
        }
        j
    }
}

impl LeastSquaresProblem<f64, Dyn, Dyn> for Problem<'_> {
    type ResidualStorage = Owned<f64, Dyn>;
    type JacobianStorage = Owned<f64, Dyn, Dyn>;
    type ParameterStorage = Owned<f64, Dyn>;
    fn set_params(&mut self, x: &DVector<f64>) {
        self.theta.copy_from(x);
    }
    fn params(&self) -> DVector<f64> {
        self.theta.clone()
    }
    fn residuals(&self) -> Option<DVector<f64>> {
        // A parameter set the model refuses is a barrier, not an abort.
        Some(
            self.residuals_at(self.theta.as_slice())
                .unwrap_or_else(|| DVector::from_element(self.x_s.len(), FAILED_RESIDUAL)),
        )
    }
    fn jacobian(&self) -> Option<DMatrix<f64>> {
        Some(self.jacobian_at(self.theta.as_slice()))
    }
}

pub use crate::lsq::termination_text;

/// A minimisation's outcome: every coordinate, the sum of squares, how it ended.
#[derive(Debug, Clone)]
pub(super) struct Minimum {
    pub theta: Vec<f64>,
    pub ssr: f64,
    pub converged: bool,
    pub termination: String,
    pub evaluations: usize,
}

/// Levenberg-Marquardt from `start` (every coordinate; the fixed ones are taken from
/// `fixed`) with at most `patience (free + 1)` evaluations.
#[allow(clippy::too_many_arguments)] // the problem's data, each a separate input of the fit
pub(super) fn minimize(
    model: &LeakageModel,
    base: &Parameters,
    coords: &[Coord],
    fixed: Vec<Option<f64>>,
    start: &[f64],
    x_s: &[f64],
    q: &[f64],
    patience: usize,
) -> Minimum {
    let free: Vec<f64> = fixed
        .iter()
        .zip(start)
        .filter(|(f, _)| f.is_none())
        .map(|(_, &t)| t)
        .collect();
    let pr = Problem {
        model,
        base: *base,
        coords,
        fixed,
        x_s,
        q,
        theta: DVector::from_vec(free),
    };
    if pr.theta.is_empty() {
        let theta = pr.full(&[]);
        let ssr = ssr_of(model, &pr.params(&[]), x_s, q);
        return Minimum {
            theta,
            ssr,
            converged: true,
            termination: "nothing free".into(),
            evaluations: 1,
        };
    }
    let (pr, report) = LevenbergMarquardt::new()
        .with_patience(patience)
        .minimize(pr);
    let theta = pr.full(pr.theta.as_slice());
    let ssr = ssr_of(model, &params_at(base, coords, &theta), x_s, q);
    Minimum {
        theta,
        ssr,
        converged: report.termination.was_successful(),
        termination: termination_text(&report.termination),
        evaluations: report.number_of_evaluations,
    }
}
