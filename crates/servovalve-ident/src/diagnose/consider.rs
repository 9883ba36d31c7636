//! Intervals that include the uncertainty of the base parameters the data do not determine
//! (a "consider" covariance, as in Schmidt's consider filter).
//!
//! The intervals of a fit (`s^2 (J^T J)^-1`) hold the base parameters that were not
//! calibrated at their start values. A real valve differs from its nominal set by a few per
//! cent in those too, and the fitted parameters absorb the difference: in the blind study a
//! 5 % lower feedback spring `K_r` (collinear with `K_m` in the data) and four other
//! parameters a few per cent off moved a fitted delay by 20 % with its noise-only interval
//! 10 % wide. To first order a change `du` of the uncalibrated parameters (log
//! coordinates, sensitivities `J_u` of the training residuals) moves the fitted ones by
//! `G du`, `G = -(J^T J)^-1 J^T J_u`; with `du` independent and of relative size `sigma`
//! each, the fitted parameters' covariance becomes `s^2 (J^T J)^-1 + sigma^2 G G^T`.
//! `sigma` is [`DiagnoseOptions::base_uncertainty`] (default 5 %, the size of the blind
//! study's perturbations; an assumption about the valve, not a measured figure).
//!
//! `J_u` from one sensitivity run per point (`fit::tangent_at`) for the extended model's
//! fit, or where that fails one sweep per uncalibrated base parameter, in one batch.

use nalgebra::DMatrix;

use super::calibrate::{base_coord, BASE_CANDIDATES};
use super::fit::{self, Coord, Setup};
use super::{CandidateFit, DiagnoseOptions};
use crate::lsq::{self, t_quantile, Scale};
use servovalve::variables::by_name;

use super::tuning::FD_STEP as FD;

/// Sets the intervals with the base parameters' uncertainty of fit `f` (its coordinates
/// `coords`, its Jacobian from its intervals); nothing when it has no Jacobian, no
/// uncalibrated base parameter is left, or `J^T J` is singular.
pub(super) fn add_base_uncertainty(
    setup: &Setup,
    f: &mut CandidateFit,
    coords: &[Coord],
    opts: &DiagnoseOptions,
) {
    // A final estimate's Jacobian has its prior's rows below the data's (`fit_with_prior`).
    let n = f.train_residuals.len();
    let Some(j) = f.jacobian.clone().filter(|j| j.nrows() >= n) else {
        return;
    };
    let others: Vec<(&'static str, u32)> = BASE_CANDIDATES
        .iter()
        .filter(|n| !f.parameters.iter().any(|p| p.name == **n))
        .filter_map(|n| by_name(n).map(|d| (*n, d.vr)))
        .filter(|&(_, vr)| f.model.get_real(vr).is_some_and(|v| v > 0.0))
        .collect();
    if others.is_empty() || opts.base_uncertainty <= 0.0 || coords.len() != f.parameters.len() {
        return;
    }
    let r0 = &f.train_residuals;
    let mut ju = DMatrix::zeros(j.nrows(), others.len());
    // The prior's rows do not depend on the uncalibrated parameters: zero there.
    let u_coords: Vec<Coord> = others
        .iter()
        .map(|&(name, _)| base_coord(name, &f.model))
        .collect();
    let zero = vec![0.0; others.len()];
    match fit::tangent_at(
        &setup.cfg,
        setup.train,
        setup.deg_per_db,
        &f.model,
        &u_coords,
        &zero,
        &vec![true; others.len()],
    ) {
        Ok((_, jt)) if jt.nrows() == n => ju.view_mut((0, 0), (n, others.len())).copy_from(&jt),
        _ => {
            let sets: Vec<_> = others
                .iter()
                .map(|&(_, vr)| {
                    let mut p = f.model;
                    p.set_real(vr, p.get_real(vr).expect("a real parameter") * FD.exp());
                    p
                })
                .collect();
            for (k, r) in setup.residuals(&sets).into_iter().enumerate() {
                ju.view_mut((0, k), (n, 1)).copy_from(&((r - r0) / FD));
            }
        }
    }
    let Some(total) = covariance_with(&j, &ju, f.ssr, n, opts.base_uncertainty.ln_1p()) else {
        return;
    };
    let tq = t_quantile(opts.confidence, n.saturating_sub(coords.len()).max(1));
    for (i, (p, c)) in f.parameters.iter_mut().zip(coords).enumerate() {
        let v = total[(i, i)];
        if p.at_bound || !(v.is_finite() && v > 0.0) {
            continue;
        }
        let theta = (p.value / c.par.typical).ln();
        p.ci_with_base = Some(lsq::wald_interval(
            Scale::Log,
            c.par.typical,
            theta,
            v.sqrt(),
            tq,
        ));
    }
}

/// The fitted parameters' covariance `s^2 (J^T J)^-1 + sigma^2 G G^T`, `G = -(J^T J)^-1 J^T
/// J_u`, for residuals with Jacobian `j` (fitted; its first `n` rows the data's, any below
/// a prior's) and `ju` (held, each of standard deviation `sigma` in its coordinate; zero in
/// the prior's rows) and the data's sum of squares `ssr`; None if `J^T J` is singular.
fn covariance_with(
    j: &DMatrix<f64>,
    ju: &DMatrix<f64>,
    ssr: f64,
    n: usize,
    sigma: f64,
) -> Option<DMatrix<f64>> {
    let inv = (j.transpose() * j).try_inverse()?;
    let cov = lsq::covariance(j, ssr, n)?;
    let g = -(&inv * j.transpose() * ju);
    Some(cov + (&g * g.transpose()) * sigma.powi(2))
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::DVector;

    /// A linear problem: residuals `r = r0 + J da + J_u du`. Each held parameter moved by
    /// +-sigma (the four sign combinations have covariance sigma^2 I) moves the least-squares
    /// solution (by the SVD, not the normal equations) by `da`; their covariance is the added
    /// part, and the rest is the noise part `s^2 (J^T J)^-1`.
    #[test]
    fn the_held_parameters_add_the_covariance_of_the_refitted_solution() {
        let j = DMatrix::from_row_slice(5, 2, &[1.0, 0.0, 1.0, 1.0, 1.0, 2.0, 1.0, 3.0, 1.0, 4.0]);
        let ju =
            DMatrix::from_row_slice(5, 2, &[1.0, 0.0, 0.0, 1.0, 1.0, 1.0, 0.0, 2.0, 1.0, -1.0]);
        let (ssr, sigma) = (0.3, 0.05);
        let total = covariance_with(&j, &ju, ssr, 5, sigma).unwrap();
        let mut added = DMatrix::zeros(2, 2);
        for (s1, s2) in [(1.0, 1.0), (1.0, -1.0), (-1.0, 1.0), (-1.0, -1.0)] {
            let shift = &ju * DVector::from_vec(vec![s1 * sigma, s2 * sigma]);
            let da = j.clone().svd(true, true).solve(&(-shift), 1e-14).unwrap();
            added += &da * da.transpose() / 4.0;
        }
        let noise = (j.transpose() * &j).try_inverse().unwrap() * (ssr / 3.0);
        assert!((total - noise - added).amax() < 1e-15);
    }

    /// A final estimate: a prior row on the first parameter below the five data rows. The
    /// held parameters move only the data rows; the refitted solution (of the augmented
    /// system, by the SVD) moves by the added part, and the noise part takes the data's
    /// degrees of freedom (5 rows, 2 parameters).
    #[test]
    fn with_a_prior_the_held_parameters_move_the_data_rows_only() {
        let j = DMatrix::from_row_slice(
            6,
            2,
            &[1.0, 0.0, 1.0, 1.0, 1.0, 2.0, 1.0, 3.0, 1.0, 4.0, 2.0, 0.0],
        );
        let mut ju = DMatrix::zeros(6, 1);
        for (i, v) in [1.0, 0.0, 1.0, 2.0, -1.0].iter().enumerate() {
            ju[(i, 0)] = *v;
        }
        let (ssr, sigma) = (0.3, 0.05);
        let total = covariance_with(&j, &ju, ssr, 5, sigma).unwrap();
        let mut added = DMatrix::zeros(2, 2);
        for s in [1.0, -1.0] {
            let shift = &ju * DVector::from_vec(vec![s * sigma]);
            let da = j.clone().svd(true, true).solve(&(-shift), 1e-14).unwrap();
            added += &da * da.transpose() / 2.0;
        }
        let noise = (j.transpose() * &j).try_inverse().unwrap() * (ssr / 3.0);
        assert!((total - noise - added).amax() < 1e-15);
    }
}
