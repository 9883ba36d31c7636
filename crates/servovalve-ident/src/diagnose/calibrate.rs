//! Calibration of the base model before (and jointly with) the effects (issue 10, item 2).
//!
//! A real valve differs from its nominal set by a few per cent; held at the start set,
//! those differences are pushed into an effect's parameter or left as error. So the
//! diagnosis first asks which base parameters the data at hand determine, and fits those:
//!
//! 1. **Sensitivities.** For each base candidate ([`BASE_CANDIDATES`]) the weighted training
//!    residuals' change for a 3 % change (forward difference in `ln p`): one sweep each,
//!    in one parallel batch. Column `k` of `J` is the residual change per unit of `ln p_k`.
//! 2. **Identifiability.** Column-pivoted Gram-Schmidt on `J`: the parameter whose column
//!    has the largest part not explained by the ones already chosen is taken next, while
//!    (a) the data determine it to [`MAX_REL_SD`]: with a bench's noise [`NOISE`] per
//!    weighted residual, the standard error of `ln p` from the independent part alone,
//!    `NOISE / |J_perp|`, is at most that; and (b) it is
//!    at least [`MIN_INDEPENDENCE`] of the column's own norm: it is not a combination of the
//!    others (collinear parameters are reported as such, with the one they go with). At
//!    most [`MAX_CALIBRATED`]. The singular values of the column-normalised `J` are reported
//!    as well (their spread is the collinearity of the whole set).
//! 3. **Calibration.** Levenberg-Marquardt on the chosen parameters (log coordinates,
//!    bounds [`BASE_RANGE`] each way, the sensitivities as the first Jacobian). All this
//!    on the lower part of the training band (the parent module's `CALIBRATION_BAND`),
//!    where the effects matter least, so that the base does not absorb one. The "no
//!    effect" hypothesis is this calibrated base model, scored on the whole training
//!    part; every effect is fitted jointly with the calibrated parameters, from there (see
//!    the parent module; the lower band still carries part of a lag, which the calibration
//!    takes as a lower pilot gain, so the effects need base values of their own).
//!
//! A calibrated parameter whose interval excludes its start value is "off", by the
//! fitted change in per cent: that is also what the simulation gets wrong.

use nalgebra::{DMatrix, DVector};

use super::fit::{self, fit_candidate, Coord, Scanned, Setup};
use super::{CandidateFit, DiagnoseError, DiagnoseOptions, EffectParameter, Hypothesis};
use servovalve::params::Parameters;
use servovalve::variables::by_name;

use super::tuning::FD_STEP as FD;
pub use super::tuning::{BASE_RANGE, MAX_CALIBRATED, MAX_REL_SD, MIN_INDEPENDENCE, NOISE};

/// The base parameters the calibration may fit: the torque motor's gain, the flexure
/// tube's stiffness, the armature's damping and inertia, the spool's mass and friction, the
/// feedback spring and the oil's bulk modulus (the dynamics of `spec/model.md`; the
/// metering parameters come from the leakage curve).
pub const BASE_CANDIDATES: [&str; 8] = ["K_m", "K_t", "B_f", "J_f", "m_s", "B_s", "K_r", "beta"];

/// What the identifiability analysis found for one base parameter.
#[derive(Debug, Clone, PartialEq)]
pub struct BaseSensitivity {
    pub name: String,
    /// RMS change of the weighted training residuals for a 10 % change (weighted dB).
    pub effect_10pct: f64,
    /// The fraction of its sensitivity independent of the parameters chosen before it (or
    /// of all the chosen ones, if it was not chosen).
    pub independence: f64,
    pub chosen: bool,
    /// Why it is or is not calibrated, in words.
    pub reason: String,
}

/// The calibration of the base model.
#[derive(Debug, Clone, PartialEq)]
pub struct Calibration {
    pub sensitivities: Vec<BaseSensitivity>,
    /// Singular values of the column-normalised sensitivity matrix, largest first.
    pub singular_values: Vec<f64>,
    /// The calibrated base model ("base"): its fitted parameters with intervals.
    pub fit: CandidateFit,
    /// The base parameters of the chosen model (the calibrated base, or the extended
    /// model's joint fit) whose interval excludes the start value: (name, change in per
    /// cent, interval of the change in per cent).
    pub off: Vec<(String, f64, (f64, f64))>,
    /// Those that are off only if the uncalibrated base parameters are at their start values
    /// (the noise-only interval excludes the start value, the one with the base's
    /// uncertainty does not): same figures, the noise-only interval.
    pub off_if_others_nominal: Vec<(String, f64, (f64, f64))>,
    /// The metering parameters taken from the leakage curve before (name, value).
    pub leakage: Vec<(String, f64)>,
}

/// A base parameter as a fitted coordinate about its start value.
pub(super) fn base_coord(name: &'static str, start: &Parameters) -> Coord {
    let vr = by_name(name).expect("a model parameter").vr;
    let v = start.get_real(vr).expect("a real parameter");
    Coord {
        vr,
        par: EffectParameter {
            name,
            typical: v,
            min: v / BASE_RANGE,
            max: v * BASE_RANGE,
            off_at_max: false,
        },
    }
}

/// The weighted residuals of `start` and their forward differences in the coordinates
/// `all` (one sweep per parameter).
fn differences(
    setup: &Setup,
    start: &Parameters,
    all: &[Coord],
) -> Result<(DVector<f64>, DMatrix<f64>), DiagnoseError> {
    let mut sets = vec![*start];
    for k in 0..all.len() {
        let mut t = vec![0.0; all.len()];
        t[k] = FD;
        sets.push(setup.params_at(start, all, &t));
    }
    let mut runs = setup.try_residuals(&sets).into_iter();
    let r0 = runs
        .next()
        .expect("the base run")
        .map_err(|e| DiagnoseError::Model(format!("the base model: {e}")))?;
    let n = r0.len();
    let mut j = DMatrix::zeros(n, all.len());
    for k in 0..all.len() {
        // A base parameter the model cannot run 3 % off gets no column (never chosen).
        if let Ok(r) = runs.next().expect("one run per parameter") {
            j.set_column(k, &((r - &r0) / FD));
        }
    }
    Ok((r0, j))
}

/// Sensitivities, identifiability, and the fit of the identifiable base parameters.
/// Returns the calibration and the calibrated coordinates (for the joint fits).
pub(super) fn calibrate(
    setup: &Setup,
    full: &Setup,
    start: &Parameters,
    opts: &DiagnoseOptions,
    log: &(dyn Fn(&str) + Sync),
) -> Result<(Calibration, Vec<Coord>), DiagnoseError> {
    let all: Vec<Coord> = BASE_CANDIDATES
        .iter()
        .filter(|n| {
            start
                .get_real(by_name(n).unwrap().vr)
                .is_some_and(|v| v > 0.0)
        })
        .map(|n| base_coord(n, start))
        .collect();
    // The sensitivities from one sensitivity run per point (`fit::tangent_at`), or where
    // that fails by forward differences (one sweep per parameter).
    let zero = vec![0.0; all.len()];
    let tangent = fit::tangent_at(
        &setup.cfg,
        setup.train,
        setup.deg_per_db,
        start,
        &all,
        &zero,
        &vec![true; all.len()],
    );
    let (r0, j) = match tangent {
        Ok(rj) => rj,
        Err(_) => differences(setup, start, &all)?,
    };
    let n = r0.len();
    let (chosen, sensitivities) = identifiable(&j, &all);
    let singular_values = normalised_singular_values(&j);
    log(&format!(
        "identifiability: calibrating {} of the base parameters ({})",
        chosen.len(),
        chosen
            .iter()
            .map(|&k| all[k].par.name)
            .collect::<Vec<_>>()
            .join(", ")
    ));
    let coords: Vec<Coord> = chosen.iter().map(|&k| all[k]).collect();
    let fit = if coords.is_empty() {
        base_only(setup, start, opts, &r0)
    } else {
        let s = Scanned {
            id: Hypothesis::Base,
            theta0: vec![0.0; coords.len()],
            coords: coords.clone(),
            r0: r0.clone(),
            j0: Some(DMatrix::from_fn(n, chosen.len(), |i, c| j[(i, chosen[c])])),
        };
        let mut f = fit_candidate(setup, start, &s, opts, 0, false);
        f.termination = format!("base calibrated: {}", f.termination);
        f
    };
    // Then polished on the whole training part, from there: the "no effect" hypothesis
    // gets the same freedom as the joint fits of the effects with the base parameters.
    let fit = if std::ptr::eq(setup.train, full.train) {
        fit
    } else {
        let r = full
            .try_residuals(&[fit.model])
            .remove(0)
            .map_err(|e| DiagnoseError::Model(format!("the calibrated base model: {e}")))?;
        if coords.is_empty() {
            base_only(full, &fit.model, opts, &r)
        } else {
            let s = Scanned {
                id: Hypothesis::Base,
                theta0: fit
                    .parameters
                    .iter()
                    .zip(&coords)
                    .map(|(p, c)| (p.value / c.par.typical).ln())
                    .collect(),
                coords: coords.clone(),
                r0: r.clone(),
                j0: None,
            };
            let mut f = fit_candidate(full, start, &s, opts, 0, true);
            f.termination = format!(
                "base calibrated on the lower band, then on all: {}",
                f.termination
            );
            f.evaluations += fit.evaluations;
            f
        }
    };
    let mut fit = fit;
    set_start_values(&mut fit, start);
    let off = off_in(&fit, start, true);
    Ok((
        Calibration {
            sensitivities,
            singular_values,
            fit,
            off,
            off_if_others_nominal: vec![],
            leakage: vec![],
        },
        coords,
    ))
}

/// The base parameters of a fit whose interval excludes their value in `start`: (name,
/// change in per cent, interval of the change in per cent). With `with_base`, the interval
/// with the uncalibrated base parameters' uncertainty where the fit has it (a parameter
/// that may only stand in for an uncalibrated one is not called off); else the noise-only
/// one (off if the uncalibrated ones are at their start values).
pub(super) fn off_in(
    fit: &CandidateFit,
    start: &Parameters,
    with_base: bool,
) -> Vec<(String, f64, (f64, f64))> {
    fit.parameters
        .iter()
        .filter(|p| BASE_CANDIDATES.contains(&p.name.as_str()))
        .filter_map(|p| {
            let (lo, hi) = if with_base {
                p.ci_with_base.or(p.ci)
            } else {
                p.ci
            }?;
            let s = start.get_real(by_name(&p.name)?.vr)?;
            let pct = |v: f64| 100.0 * (v / s - 1.0);
            (lo > s || hi < s).then(|| (p.name.clone(), pct(p.value), (pct(lo), pct(hi))))
        })
        .collect()
}

/// Gives a fit's base parameters their start-set value as `start` (what "off" is
/// measured from).
pub(super) fn set_start_values(fit: &mut CandidateFit, start: &Parameters) {
    for p in fit.parameters.iter_mut() {
        if BASE_CANDIDATES.contains(&p.name.as_str()) {
            if let Some(v) = by_name(&p.name).and_then(|d| start.get_real(d.vr)) {
                p.start = v;
            }
        }
    }
}

/// The base model with nothing fitted.
fn base_only(
    setup: &Setup,
    start: &Parameters,
    opts: &DiagnoseOptions,
    r0: &DVector<f64>,
) -> CandidateFit {
    let n = r0.len();
    let ssr = r0.norm_squared();
    let g = (0..n / 2).map(|i| r0[2 * i]);
    let ph = (0..n / 2).map(|i| r0[2 * i + 1] * setup.deg_per_db);
    CandidateFit {
        id: Hypothesis::Base,
        parameters: vec![],
        ssr,
        criterion: setup.criterion(opts.criterion, r0, 0),
        train_rms_dB: super::rms(g),
        train_rms_deg: super::rms(ph),
        held_rms_dB: f64::NAN,
        held_rms_deg: f64::NAN,
        held_out: vec![],
        evaluations: 1,
        termination: "no parameter".into(),
        model: *start,
        jacobian: None,
        intervals: true,
        train_residuals: r0.clone(),
        held_sd: vec![],
    }
}

/// Column-pivoted Gram-Schmidt: the chosen columns (in the order chosen) and each
/// parameter's figures.
fn identifiable(j: &DMatrix<f64>, coords: &[Coord]) -> (Vec<usize>, Vec<BaseSensitivity>) {
    let n = j.nrows().max(1) as f64;
    let rms10 = |v: &DVector<f64>| 0.1 * v.norm() / n.sqrt();
    let sd = |v: &DVector<f64>| NOISE / v.norm().max(f64::MIN_POSITIVE);
    let mut basis: Vec<DVector<f64>> = vec![];
    let mut chosen = vec![];
    let mut rest: Vec<DVector<f64>> = (0..j.ncols()).map(|k| j.column(k).into_owned()).collect();
    let norms: Vec<f64> = rest.iter().map(|c| c.norm()).collect();
    let mut stop_reason = vec![String::new(); j.ncols()];
    loop {
        let best = (0..rest.len())
            .filter(|k| !chosen.contains(k))
            .max_by(|&a, &b| rest[a].norm().total_cmp(&rest[b].norm()));
        let Some(k) = best else { break };
        let indep = rest[k].norm() / norms[k].max(f64::MIN_POSITIVE);
        if chosen.len() >= MAX_CALIBRATED {
            stop_reason[k] =
                format!("not calibrated: at most {MAX_CALIBRATED} base parameters at once");
            break;
        }
        if sd(&rest[k]) > MAX_REL_SD {
            break;
        }
        if indep < MIN_INDEPENDENCE {
            break;
        }
        let q = &rest[k] / rest[k].norm();
        for r in rest.iter_mut() {
            let c = q.dot(r);
            *r -= &q * c;
        }
        basis.push(q);
        chosen.push(k);
    }
    let sens = (0..j.ncols())
        .map(|k| {
            let col = j.column(k).into_owned();
            let indep = if chosen.contains(&k) {
                // Independent of those chosen before it.
                let pos = chosen.iter().position(|&c| c == k).unwrap();
                let mut r = col.clone();
                for q in &basis[..pos] {
                    let c = q.dot(&r);
                    r -= q * c;
                }
                r.norm() / norms[k].max(f64::MIN_POSITIVE)
            } else {
                rest[k].norm() / norms[k].max(f64::MIN_POSITIVE)
            };
            let effect = rms10(&col);
            let reason = if chosen.contains(&k) {
                "calibrated".to_string()
            } else if !stop_reason[k].is_empty() {
                stop_reason[k].clone()
            } else if sd(&col) > MAX_REL_SD {
                format!(
                    "not determined: predicted standard error {:.0} % (> {:.0} %)",
                    100.0 * sd(&col),
                    100.0 * MAX_REL_SD
                )
            } else if indep < MIN_INDEPENDENCE {
                let partner = chosen
                    .iter()
                    .max_by(|&&a, &&b| {
                        let c = |i: usize| (col.dot(&j.column(i)) / (norms[i] * norms[k])).abs();
                        c(a).total_cmp(&c(b))
                    })
                    .map(|&i| coords[i].par.name)
                    .unwrap_or("-");
                format!(
                    "collinear: only {:.0} % of its effect is independent of the calibrated ones (mostly {partner})",
                    100.0 * indep
                )
            } else {
                format!(
                    "not determined once the others are calibrated (predicted standard error {:.0} %)",
                    100.0 * sd(&rest[k])
                )
            };
            BaseSensitivity {
                name: coords[k].par.name.to_string(),
                effect_10pct: effect,
                independence: indep,
                chosen: chosen.contains(&k),
                reason,
            }
        })
        .collect();
    (chosen, sens)
}

/// Singular values of `J` with each column scaled to unit norm (zero columns dropped).
fn normalised_singular_values(j: &DMatrix<f64>) -> Vec<f64> {
    let cols: Vec<DVector<f64>> = (0..j.ncols())
        .map(|k| j.column(k).into_owned())
        .filter(|c| c.norm() > 0.0)
        .map(|c| {
            let n = c.norm();
            c / n
        })
        .collect();
    if cols.is_empty() {
        return vec![];
    }
    let m = DMatrix::from_columns(&cols);
    let mut sv: Vec<f64> = m
        .svd(false, false)
        .singular_values
        .iter()
        .copied()
        .collect();
    sv.sort_by(|a, b| b.total_cmp(a));
    sv
}

#[cfg(test)]
mod tests {
    use super::*;

    fn coords(names: &[&'static str]) -> Vec<Coord> {
        names
            .iter()
            .map(|n| base_coord(n, &Parameters::default()))
            .collect()
    }

    #[test]
    fn collinear_and_insensitive_parameters_are_not_calibrated_and_say_why() {
        // 40 residuals: K_m moves them strongly, K_t almost as K_m does (collinear: 2 % of
        // its column is independent), B_f independently but far below the noise.
        let n = 40;
        let a = DVector::from_fn(n, |i, _| ((i as f64) * 0.3).sin());
        let b = DVector::from_fn(n, |i, _| ((i as f64) * 0.7).cos());
        let mut j = DMatrix::zeros(n, 3);
        j.set_column(0, &(&a * 2.0));
        j.set_column(1, &(&a * 1.5 + &b * 0.03));
        j.set_column(2, &(&b * 1e-3));
        let (chosen, sens) = identifiable(&j, &coords(&["K_m", "K_t", "B_f"]));
        assert_eq!(chosen, vec![0]);
        assert!(sens[0].chosen && sens[0].reason == "calibrated");
        assert!(
            sens[1].reason.contains("collinear") && sens[1].reason.contains("K_m"),
            "{}",
            sens[1].reason
        );
        assert!(sens[1].independence < MIN_INDEPENDENCE);
        assert!(
            sens[2].reason.contains("not determined"),
            "{}",
            sens[2].reason
        );
        // Two independent, well-determined parameters are both calibrated, and the
        // normalised singular values of orthogonal columns are all 1.
        let mut j = DMatrix::zeros(n, 2);
        j.set_column(0, &a);
        let b_perp = &b - &a * (a.dot(&b) / a.norm_squared());
        j.set_column(1, &b_perp);
        let (chosen, _) = identifiable(&j, &coords(&["K_m", "K_t"]));
        assert_eq!(chosen.len(), 2);
        for s in normalised_singular_values(&j) {
            assert!((s - 1.0).abs() < 1e-12, "{s}");
        }
    }
}
