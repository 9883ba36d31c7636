//! Detection limits (issue 17, item 4): for every candidate effect, the smallest magnitude
//! these data would have shown at the calibrated base, so that "no effect needed" reads as
//! "nothing above these limits", not "nothing there".
//!
//! The scan already simulates every effect at three magnitudes (`p_typ / 4`, `p_typ`,
//! `4 p_typ`) on the calibrated base. Its signature at each is the change of the weighted
//! training residuals, less the part the calibrated base parameters absorb (the projection
//! off the calibration's Jacobian columns, first order: what a joint fit would leave), in
//! units of the base model's own residual scatter `s = sqrt(SSR / (n - k))` (the noise the
//! criterion sees; a noisier bench gives larger limits). An effect is detected when fitting
//! it would beat the base by the margin: `|signature|^2 / s^2 >= margin + c k` (the
//! criterion's gain `n ln(SSR_0 / SSR_1) ~ dSSR / s^2` against its penalty `c` per
//! parameter). Between the scanned magnitudes the signature is interpolated as a power law;
//! below the smallest it is extrapolated with the slope of the first two, at least
//! 1 (first order: a signature grows at least linearly from an effect switched off, so the
//! extrapolated limit is not optimistic for an effect that grows faster); above the largest,
//! with the slope of the last two, up to the parameter's bound (beyond: not detectable in
//! its range). For the sensor filter (off at a high corner frequency) the magnitude is the
//! inverse of the corner frequency: the limit is the highest corner these data would show.

use nalgebra::{DMatrix, DVector};

use super::{CandidateFit, Criterion, Effect, EffectId};

/// One effect's detection limit.
#[derive(Debug, Clone, PartialEq)]
pub struct DetectionLimit {
    pub effect: EffectId,
    /// The effect's (first) parameter and its unit.
    pub parameter: String,
    pub unit: String,
    /// The limit in the parameter's unit: the smallest value detected (or, for a parameter
    /// whose effect vanishes towards its upper bound, the largest); None: not detectable
    /// within the parameter's bounds, or the model failed at the scanned values.
    pub limit: Option<f64>,
    /// Whether the effect grows as the parameter falls (the sensor's corner frequency).
    pub off_at_max: bool,
    /// The signature at the typical value, in units of the base's residual scatter.
    pub signature_at_typical: f64,
    /// The scanned samples: (theta, magnitude, signature in units of the scatter).
    pub samples: Vec<(f64, f64, f64)>,
}

/// The scanned residuals of one effect: its description and, per scanned `theta` (log of
/// value over typical), the weighted training residuals (None: the model failed).
pub(super) type ScanRuns = (&'static Effect, Vec<(f64, Option<DVector<f64>>)>);

/// The residual part `r` that the columns of `j` cannot absorb (least squares).
fn off_columns(j: Option<&DMatrix<f64>>, r: &DVector<f64>) -> DVector<f64> {
    let Some(j) = j.filter(|j| j.nrows() == r.len() && j.ncols() > 0) else {
        return r.clone();
    };
    let svd = j.clone().svd(true, true);
    match svd.solve(r, 1e-10) {
        Ok(x) => r - j * x,
        Err(_) => r.clone(),
    }
}

/// The detection threshold in units of the residual scatter: `sqrt(margin + c k)`.
pub(super) fn threshold(criterion: Criterion, margin: f64, n: usize, k: usize) -> f64 {
    (margin + criterion.penalty(n) * k as f64).sqrt()
}

/// The smallest magnitude `m` whose signature reaches `t`, from `(m, S)` samples (any
/// order), by the rules of the module docs; `m_max` the bound of the magnitude.
pub(super) fn crossing(samples: &[(f64, f64)], t: f64, m_max: f64) -> Option<f64> {
    let mut s: Vec<(f64, f64)> = samples
        .iter()
        .copied()
        .filter(|(m, v)| *m > 0.0 && m.is_finite() && *v > 0.0 && v.is_finite())
        .collect();
    s.sort_by(|a, b| a.0.total_cmp(&b.0));
    let slope =
        |a: (f64, f64), b: (f64, f64)| (b.1 / a.1).ln() / (b.0 / a.0).ln().max(f64::MIN_POSITIVE);
    let (&first, &last) = (s.first()?, s.last()?);
    if first.1 >= t {
        let a = if s.len() > 1 {
            slope(s[0], s[1]).max(1.0)
        } else {
            1.0
        };
        return Some(first.0 * (t / first.1).powf(1.0 / a));
    }
    for w in s.windows(2) {
        if w[1].1 >= t {
            let a = slope(w[0], w[1]);
            return Some(w[0].0 * (t / w[0].1).powf(1.0 / a));
        }
    }
    if s.len() < 2 {
        return None;
    }
    let a = slope(s[s.len() - 2], last);
    // A NaN slope must fail the check (no limit), which `a <= 0.0` would let through.
    #[allow(clippy::neg_cmp_op_on_partial_ord)]
    if !(a > 0.0) {
        return None;
    }
    let m = last.0 * (t / last.1).powf(1.0 / a);
    (m <= m_max).then_some(m)
}

/// The detection limit of every scanned effect at the calibrated base `base` (its training
/// residuals and Jacobian), see the module docs.
pub(super) fn detection_limits(
    runs: &[ScanRuns],
    base: &CandidateFit,
    criterion: Criterion,
    margin: f64,
) -> Vec<DetectionLimit> {
    let r0 = &base.train_residuals;
    let n = r0.len();
    let s = (base.ssr / n.saturating_sub(base.parameters.len()).max(1) as f64).sqrt();
    runs.iter()
        .map(|(e, vals)| {
            let par = e.parameters[0];
            let k = e.parameters.len();
            let t = threshold(criterion, margin, n, k);
            let magnitude = |v: f64| if par.off_at_max { 1.0 / v } else { v };
            let pts: Vec<(f64, f64, f64)> = vals
                .iter()
                .filter_map(|(theta, r)| {
                    let r = r.as_ref().filter(|r| r.len() == n)?;
                    let sig = off_columns(base.jacobian.as_ref(), &(r - r0)).norm() / s;
                    Some((*theta, magnitude(par.typical * theta.exp()), sig))
                })
                .collect();
            let at_typ = pts.iter().find(|p| p.0 == 0.0).map_or(f64::NAN, |p| p.2);
            let samples: Vec<(f64, f64)> = pts.iter().map(|p| (p.1, p.2)).collect();
            let m_max = if par.off_at_max {
                1.0 / par.min
            } else {
                par.max
            };
            let limit = if s > 0.0 && s.is_finite() {
                crossing(&samples, t, m_max).map(magnitude)
            } else {
                None
            };
            DetectionLimit {
                effect: e.id,
                parameter: par.name.to_string(),
                unit: super::unit_of(par.name),
                limit,
                off_at_max: par.off_at_max,
                signature_at_typical: at_typ,
                samples: pts,
            }
        })
        .collect()
}

/// The limits in words: "these data would have shown delay (tau_d) above 2.1e-5 s, ...".
pub fn text(limits: &[DetectionLimit]) -> String {
    let items: Vec<String> = limits
        .iter()
        .map(|l| match l.limit {
            Some(v) => format!(
                "{} ({}) {} {v:.3e} {}",
                l.effect,
                l.parameter,
                if l.off_at_max { "below" } else { "above" },
                l.unit
            ),
            None => format!("{} ({}): not within its range", l.effect, l.parameter),
        })
        .collect();
    format!(
        "detection limits at the calibrated base: these data would have shown {}",
        items.join(", ")
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A signature S = 2 m (linear): the crossing of t = 4 is m = 2, inside the samples,
    /// below them by the slope-1 extrapolation, and above them by the last slope.
    #[test]
    fn the_crossing_follows_a_power_law_between_and_beyond_the_samples() {
        let lin = [(0.25, 0.5), (1.0, 2.0), (4.0, 8.0)];
        assert!((crossing(&lin, 4.0, 100.0).unwrap() - 2.0).abs() < 1e-12);
        assert!((crossing(&lin, 0.2, 100.0).unwrap() - 0.1).abs() < 1e-12);
        assert!((crossing(&lin, 16.0, 100.0).unwrap() - 8.0).abs() < 1e-12);
        // Beyond the bound: not detectable.
        assert!(crossing(&lin, 16.0, 5.0).is_none());
        // A quadratic signature S = m^2: below the samples with its own slope 2.
        let quad = [(1.0, 1.0), (2.0, 4.0), (4.0, 16.0)];
        assert!((crossing(&quad, 0.25, 100.0).unwrap() - 0.5).abs() < 1e-12);
        // A flat one above the samples: never.
        assert!(crossing(&[(1.0, 1.0), (4.0, 1.0)], 2.0, 100.0).is_none());
    }

    /// What the base's columns can absorb is no signature.
    #[test]
    fn a_change_the_base_absorbs_is_no_signature() {
        let j = DMatrix::from_column_slice(3, 1, &[1.0, 1.0, 0.0]);
        let r = DVector::from_vec(vec![2.0, 2.0, 1.0]);
        let off = off_columns(Some(&j), &r);
        assert!((off - DVector::from_vec(vec![0.0, 0.0, 1.0])).norm() < 1e-12);
    }
}
