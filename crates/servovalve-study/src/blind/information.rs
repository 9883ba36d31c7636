//! What a case's data can determine at all: the information limit of its hidden parameters.
//!
//! A parameter whose signature is near the noise cannot be recovered within 10 % by any
//! diagnosis, however good; a case that asks for it tests the data, not the diagnosis. The
//! limit is the posterior standard deviation an ideal estimator would reach at the truth
//! (the Bayesian Cramer-Rao bound, first order): the sensitivities of the training points
//! (the diagnosis' default split) to the hidden parameters and to every perturbed base
//! parameter, by central differences of the fast sine test at the true valve, whitened by
//! the data's noise (0.05 dB, 0.3 deg); each base parameter under a prior of the study's
//! perturbation (its size, 5 % in most cases, the same as the diagnosis assumes); the hidden parameters free:
//!
//! `C = (J^T J + diag(1 / ln(1.05)^2 for the base, 0 for the effects))^-1`.
//!
//! It is a bound, optimistic on purpose: the estimator knows which base parameters are off
//! and nothing else is (the diagnosis does not, and fits fewer of them), and a nonlinear
//! valley (look-alikes traded along a curve) is only seen to first order.

use nalgebra::{DMatrix, DVector};

use super::{perturbation, truth, Case, Grid, GAIN_NOISE_DB, PHASE_NOISE_DEG, P_T};
use servovalve::params::Parameters;
use servovalve::variables::by_name;
use servovalve_bench::frf::{log_space, sweep, SineTestConfig};
use servovalve_ident::diagnose::{DiagnoseOptions, Split};

/// Central-difference step in the logarithm of each parameter.
const STEP: f64 = 0.05;

/// The information limit of one hidden parameter.
#[derive(Debug, Clone, PartialEq)]
pub struct Limit {
    pub parameter: &'static str,
    /// One standard deviation of its relative value (of its logarithm) at the truth.
    pub sd: f64,
}

impl Limit {
    /// The half-width of the 95 % interval, relative (`1.96 sd`).
    pub fn half_width_95(&self) -> f64 {
        1.96 * self.sd
    }
}

/// The posterior standard deviations `sqrt(diag((J^T J + diag(prior))^-1))` for whitened
/// sensitivities `j` (one column per coordinate) and prior precisions `prior` (0: free);
/// None if the problem is singular.
pub fn posterior_sd(j: &DMatrix<f64>, prior: &[f64]) -> Option<Vec<f64>> {
    let mut a = j.transpose() * j;
    for (i, p) in prior.iter().enumerate() {
        a[(i, i)] += p;
    }
    let c = a.cholesky()?.inverse();
    Some((0..c.nrows()).map(|i| c[(i, i)].sqrt()).collect())
}

/// The frequencies of `grid` the diagnosis trains on by default.
fn training_frequencies(grid: &Grid) -> Vec<f64> {
    let all = log_space(grid.f_min_Hz, grid.f_max_Hz, grid.points);
    match DiagnoseOptions::default()
        .split
        .train_up_to(grid.f_min_Hz, grid.f_max_Hz)
    {
        Some(up_to) => all
            .into_iter()
            .filter(|f| Split::in_band(*f, up_to))
            .collect(),
        None => all,
    }
}

/// The whitened responses (gain / noise, phase / noise) of `p` at the training points, at
/// each of the case's supply pressures.
fn responses(
    p: &Parameters,
    case: &Case,
    grid: &Grid,
    freqs: &[f64],
) -> Result<DVector<f64>, String> {
    let mut v = vec![];
    for &p_s in std::iter::once(&case.supply_Pa).chain(case.extra_supplies_Pa) {
        let cfg = SineTestConfig::fast(p_s, P_T);
        let r = sweep(p, &grid.amplitudes_pct, freqs, &cfg, &|_, _| {}).map_err(|(pt, e)| {
            format!(
                "{} % {} Hz at {p_s} Pa: {e}",
                pt.amplitude_pct, pt.frequency_Hz
            )
        })?;
        v.extend(
            r.iter()
                .flat_map(|m| m.points.iter())
                .flat_map(|b| [b.gain_dB / GAIN_NOISE_DB, b.phase_deg / PHASE_NOISE_DEG]),
        );
    }
    Ok(DVector::from_vec(v))
}

/// The information limit of each hidden parameter of `case` on `grid` (see the module docs).
pub fn information_limit(case: &Case, grid: &Grid) -> Result<Vec<Limit>, String> {
    let freqs = training_frequencies(grid);
    let p0 = truth(case, true);
    // The hidden parameters first (free), then the perturbed base parameters (prior).
    let names: Vec<&'static str> = case
        .hidden
        .iter()
        .map(|h| h.parameter)
        .chain(perturbation(case).into_iter().map(|(n, _)| n))
        .collect();
    let prior_precision = 1.0 / case.perturbation.ln_1p().powi(2);
    let prior: Vec<f64> = (0..names.len())
        .map(|i| {
            if i < case.hidden.len() {
                0.0
            } else {
                prior_precision
            }
        })
        .collect();
    let mut columns = vec![];
    for n in &names {
        let vr = by_name(n)
            .ok_or_else(|| format!("{n}: not a model parameter"))?
            .vr;
        let v = p0
            .get_real(vr)
            .ok_or_else(|| format!("{n}: not a real parameter"))?;
        let at = |s: f64| {
            let mut p = p0;
            p.set_real(vr, v * s.exp());
            responses(&p, case, grid, &freqs)
        };
        let (up, down) = (at(STEP)?, at(-STEP)?);
        columns.push((up - down) / (2.0 * STEP));
    }
    let j = DMatrix::from_columns(&columns);
    let sd = posterior_sd(&j, &prior).ok_or_else(|| {
        format!(
            "{}: the hidden parameters are not determined at all",
            case.name
        )
    })?;
    Ok(case
        .hidden
        .iter()
        .zip(sd)
        .map(|(h, sd)| Limit {
            parameter: h.parameter,
            sd,
        })
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two coordinates, the second under a prior: the inverse of a 2 x 2 matrix by hand.
    #[test]
    fn the_posterior_sd_is_the_inverse_of_the_posterior_precision() {
        // J^T J = [[a, b], [b, d]] with J = [[1, 1], [0, 2], [1, 0]]: a = 2, b = 1, d = 5.
        let j = DMatrix::from_row_slice(3, 2, &[1.0, 1.0, 0.0, 2.0, 1.0, 0.0]);
        let (a, b, d): (f64, f64, f64) = (2.0, 1.0, 5.0 + 4.0);
        let det = a * d - b * b;
        let sd = posterior_sd(&j, &[0.0, 4.0]).unwrap();
        assert!((sd[0] - (d / det).sqrt()).abs() < 1e-12, "{sd:?}");
        assert!((sd[1] - (a / det).sqrt()).abs() < 1e-12, "{sd:?}");
        // Collinear columns without a prior: no information to split them.
        let j = DMatrix::from_row_slice(2, 2, &[1.0, 2.0, 2.0, 4.0]);
        assert!(posterior_sd(&j, &[0.0, 0.0]).is_none());
    }
}
