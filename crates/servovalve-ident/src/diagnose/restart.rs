//! Global fits of the single effects (issue 17, item 3): a joint fit of an effect with the
//! calibrated base parameters can stop in a local minimum with base parameters far off (in
//! the issue, a true 0.25 ms delay on a valve 12 % off its nominal set stopped with K_m
//! 15 % and K_t 23 %, on its bound, off; its held-out band was then missed and it lost to
//! pairs). Such a fit is fitted again from two more starts, and the best of the three is
//! kept:
//!
//! - **continued from the effect switched off**: the calibrated base (the base model's
//!   optimum with every effect off) with the effect at the value the first fit found; the
//!   first fit started from the calibrated base too, but at the scan's value of the
//!   effect, and the base parameters wandered while the effect moved there;
//! - **from the start set**: every calibrated base parameter at its start-set value (the
//!   calibration may have bent the base to make up for the effect: a lag looks like a lower
//!   pilot gain on the lower band), the effect at its fitted value.
//!
//! To stay economical (each restart is a fit: up to `patience (k + 1)` sweeps of the
//! training points), only fits that matter and look stuck are restarted ([`needs_restart`]):
//! those that beat the base model by the margin and end with a base parameter on its bound
//! within [`RESTART_MARGINS`] margins of the best single effect, or with a training scatter
//! above [`FIT_RATIO`] times the noise within one margin of it (when a pair is the truth,
//! every single effect is far from the noise).

use nalgebra::DVector;

use super::adequacy::train_ratio;
use super::fit::{Coord, Scanned};
use super::tuning::{FIT_RATIO, RESTART_MARGINS};
use super::CandidateFit;

/// Why fit `f` (a single effect's joint fit with the base coordinates `base`) is fitted
/// again (None: it is not): it beats the base model's criterion `base_criterion` by the
/// margin, is within [`RESTART_MARGINS`] margins of the best single effect's criterion
/// `best`, and ends with a base parameter on its bound or far from the noise.
pub(super) fn needs_restart(
    f: &CandidateFit,
    base: &[Coord],
    base_criterion: f64,
    best: f64,
    margin: f64,
) -> Option<String> {
    // Without calibrated base parameters both restarts would start where the fit ended.
    if base.is_empty()
        || f.id.is_base()
        || f.id.is_pair()
        || f.parameters.len() != base.len() + f.id.coords().len()
    {
        return None;
    }
    if !(f.criterion <= base_criterion - margin && f.criterion <= best + RESTART_MARGINS * margin) {
        return None;
    }
    // Far from the noise only counts for the fits that compete for the verdict among the
    // single effects (within one margin of the best): when a pair is the truth every single
    // effect is far from the noise, and restarting each would buy nothing.
    let competing = f.criterion <= best + margin;
    let at_bound: Vec<&str> = f.parameters[..base.len()]
        .iter()
        .filter(|p| p.at_bound)
        .map(|p| p.name.as_str())
        .collect();
    if !at_bound.is_empty() {
        return Some(format!("{} on its bound", at_bound.join(", ")));
    }
    let ratio = train_ratio(f);
    (competing && ratio > FIT_RATIO).then(|| format!("training scatter {ratio:.1} x the noise"))
}

/// The restarts of fit `f` (coordinates: the base's `base`, then its effect's): the
/// calibrated base values `calibrated` (theta of each base coordinate) with the effect at
/// its fitted value, and the start set (theta 0) with the effect at its fitted value.
pub(super) fn restart_thetas(
    f: &CandidateFit,
    base: &[Coord],
    calibrated: &[f64],
) -> [Vec<f64>; 2] {
    let coords = f.id.coords();
    let effect: Vec<f64> = coords
        .iter()
        .map(|c| {
            let v = f
                .parameters
                .iter()
                .find(|p| p.name == c.par.name)
                .map_or(c.par.typical, |p| p.value);
            (v / c.par.typical).ln()
        })
        .collect();
    let from = |b: Vec<f64>| -> Vec<f64> { b.into_iter().chain(effect.iter().copied()).collect() };
    [from(calibrated.to_vec()), from(vec![0.0; base.len()])]
}

/// The starts of the restarts, as the fits take them: `f`'s id and coordinates `coords`,
/// each start's theta and residuals (the model failed: dropped).
pub(super) fn starts(
    f: &CandidateFit,
    coords: &[Coord],
    thetas: Vec<Vec<f64>>,
    runs: Vec<Option<DVector<f64>>>,
) -> Vec<Scanned> {
    thetas
        .into_iter()
        .zip(runs)
        .filter_map(|(theta0, r)| {
            r.map(|r0| Scanned {
                id: f.id,
                coords: coords.to_vec(),
                theta0,
                r0,
                j0: None,
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::diagnose::{calibrate::base_coord, FittedParameter};
    use servovalve::params::Parameters;

    fn fp(name: &str, value: f64, at_bound: bool) -> FittedParameter {
        FittedParameter {
            name: name.into(),
            unit: String::new(),
            start: value,
            value,
            sd: None,
            ci: None,
            ci_with_base: None,
            at_bound,
        }
    }

    #[test]
    fn a_fit_is_restarted_when_it_matters_and_ends_on_a_base_bound_or_far_from_the_noise() {
        let start = Parameters::default();
        let base = vec![base_coord("K_m", &start), base_coord("K_t", &start)];
        let mut f = crate::diagnose::tests::fit("delay", -300.0);
        // The noise exactly: SSR / (n - k) = 0.05^2 with n = 20 residuals, k = 3.
        f.train_residuals = DVector::from_element(20, 0.0);
        f.ssr = 17.0 * 0.05f64.powi(2);
        f.parameters = vec![
            fp("K_m", 0.9, false),
            fp("K_t", 1.2e5, true),
            fp("tau_d", 2e-4, false),
        ];
        let why = needs_restart(&f, &base, 0.0, -300.0, 10.0);
        assert_eq!(why.as_deref(), Some("K_t on its bound"));
        // Not when it does not beat the base by the margin, or is far behind the best.
        assert!(needs_restart(&f, &base, -295.0, -300.0, 10.0).is_none());
        assert!(needs_restart(&f, &base, 0.0, -400.0, 10.0).is_none());
        // Off its bound and at the noise: not restarted; three times the noise: restarted.
        f.parameters[1].at_bound = false;
        assert!(needs_restart(&f, &base, 0.0, -300.0, 10.0).is_none());
        f.ssr *= 9.0;
        let why = needs_restart(&f, &base, 0.0, -305.0, 10.0).unwrap();
        assert!(why.contains("3.0 x the noise"), "{why}");
        // Far from the noise but more than a margin behind the best single effect: not.
        assert!(needs_restart(&f, &base, 0.0, -311.0, 10.0).is_none());
        f.parameters[1].at_bound = true;
        assert!(needs_restart(&f, &base, 0.0, -311.0, 10.0).is_some());
        f.parameters[1].at_bound = false;
        // Nothing calibrated: the restarts would start at the fit's end; none.
        let mut g = f.clone();
        g.parameters.drain(..2);
        assert!(needs_restart(&g, &[], 0.0, -305.0, 10.0).is_none());
        // The starts: the calibrated base, then the start set, each with the fitted delay.
        let [a, b] = restart_thetas(&f, &base, &[0.1, -0.2]);
        let d = (2e-4f64 / 1e-4).ln();
        assert!((a[0] - 0.1).abs() < 1e-12 && (a[1] + 0.2).abs() < 1e-12);
        assert!((a[2] - d).abs() < 1e-12 && (b[2] - d).abs() < 1e-12);
        assert_eq!(&b[..2], &[0.0, 0.0]);
    }
}
