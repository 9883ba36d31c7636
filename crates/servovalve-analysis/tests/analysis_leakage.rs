//! Leakage identification: recovers known metering parameters from noisy synthetic curves
//! within its own confidence intervals, over several seeds, and holds what a curve cannot
//! determine instead of reporting it.

use servovalve_analysis::leakage::{fit_leakage, model_leakage, FitOptions};
use servovalve_analysis::rng::Rng;
use servovalve::params::Parameters;
use servovalve::valve::ModelError;

const P_S: f64 = 211e5;
const P_T: f64 = 1e5;

fn positions() -> Vec<f64> {
    let mut x: Vec<f64> = (0..61)
        .map(|k| -20e-6 + 40e-6 * k as f64 / 60.0)
        .chain((0..21).map(|k| -400e-6 + 40e-6 * k as f64))
        .collect();
    x.sort_by(f64::total_cmp);
    x.dedup_by(|a, b| (*a - *b).abs() < 1e-12);
    x
}

#[test]
fn recovers_known_parameters_within_its_confidence_intervals_over_several_seeds() {
    let start = Parameters::default();
    // The truth: e and d_r perturbed (the paper identifies the parameters of eqs. 11-12:
    // e, d_r and the laps). The laps stay at their start values: a curve
    // cannot tell the members of the pairs (x_10, x_30) and (x_20, x_40) apart (they fit as
    // well exchanged, and near symmetry their Jacobian columns coincide), so one of each
    // pair is held at its start value, which must then be the truth.
    let mut truth = start;
    truth.e = 1.70e-6;
    truth.d_r = 5.0e-6;
    let model = model_leakage(P_S, P_T);
    let x = positions();
    let clean: Vec<f64> = x.iter().map(|&x| model(&truth, x).unwrap()).collect();
    // 4 seeds x up to 4 fitted parameters = at most 16 interval checks. At the reported 95 % level about
    // one may miss by chance: allow at most 3 misses there; at 99.8 % (1 - 0.05/16,
    // Bonferroni) every one must hold.
    let opts = FitOptions {
        confidence: 0.998,
        ..FitOptions::default()
    };
    let opts95 = FitOptions::default();
    assert_eq!(opts95.confidence, 0.95, "the default report is at 95 %");
    let mut misses95 = 0;
    for seed in [1, 2, 3, 4] {
        let mut rng = Rng::new(seed);
        let noisy: Vec<f64> = clean
            .iter()
            .map(|q| q + 0.005 / 60000.0 * rng.normal())
            .collect();
        let fit = fit_leakage(&model, &start, &x, &noisy, &opts).unwrap();
        assert!(
            fit.mean_error_lpm < 0.006 && fit.max_error_lpm < 0.02,
            "seed {seed}: residuals {} / {} l/min",
            fit.mean_error_lpm,
            fit.max_error_lpm
        );
        assert!(
            fit.start_max_error_lpm > 3.0 * fit.max_error_lpm,
            "seed {seed}: the fit must improve on the start"
        );
        for h in &fit.held {
            let t = truth
                .get_real(servovalve::variables::by_name(&h.name).unwrap().vr)
                .unwrap();
            assert_eq!(
                h.value, t,
                "seed {seed}: {} held at {} but the truth is {t}",
                h.name, h.value
            );
        }
        for p in &fit.fitted {
            let t = truth
                .get_real(servovalve::variables::by_name(&p.name).unwrap().vr)
                .unwrap();
            assert!(
                p.ci_low <= t && t <= p.ci_high,
                "seed {seed}: {} = {:e}, interval [{:e}, {:e}], truth {t:e}",
                p.name,
                p.value,
                p.ci_low,
                p.ci_high
            );
        }
        let fit95 = fit_leakage(&model, &start, &x, &noisy, &opts95).unwrap();
        for p in &fit95.fitted {
            let t = truth
                .get_real(servovalve::variables::by_name(&p.name).unwrap().vr)
                .unwrap();
            assert!(
                p.ci_high - p.ci_low < 0.5 * t.abs(),
                "seed {seed}: the 95 % interval of {} is too wide to mean anything",
                p.name
            );
            if !(p.ci_low <= t && t <= p.ci_high) {
                misses95 += 1;
            }
        }
        for name in ["e", "d_r"] {
            assert!(
                fit.fitted.iter().any(|p| p.name == name),
                "seed {seed}: {name} should be identified"
            );
        }
    }
    assert!(
        misses95 <= 3,
        "{misses95} of 16 truths outside their 95 % intervals"
    );
}

#[test]
fn a_parameter_pair_the_curve_cannot_separate_is_held_and_named() {
    // q = a * b * (1 + (x/s)^2): only the product a*b is determined.
    let model = |p: &Parameters, x: f64| -> Result<f64, ModelError> {
        Ok(
            1e-5 * (p.delta / 0.2) * (p.k_t / 1.0) * (1.0 + (x / 1e-5).powi(2))
                + 1e-6 * p.e / 1.5e-6,
        )
    };
    let start = Parameters::default();
    let x: Vec<f64> = (0..30).map(|k| -3e-5 + 2e-6 * k as f64).collect();
    let mut truth = start;
    truth.delta = 0.25;
    truth.e = 1.7e-6;
    let q: Vec<f64> = x.iter().map(|&x| model(&truth, x).unwrap()).collect();
    let opts = FitOptions {
        names: vec!["e".into(), "delta".into(), "k_t".into()],
        ..FitOptions::default()
    };
    let fit = fit_leakage(&model, &start, &x, &q, &opts).unwrap();
    assert_eq!(fit.held.len(), 1, "{:?}", fit.held);
    assert_eq!(fit.held[0].name, "k_t");
    assert!(
        fit.held[0].reason.contains("delta"),
        "the reason names the partner: {}",
        fit.held[0].reason
    );
    let d = fit.fitted.iter().find(|p| p.name == "delta").unwrap();
    assert!((d.value - 0.25).abs() < 1e-6, "delta {}", d.value);
}

#[test]
fn bad_fit_requests_are_refused() {
    let model = model_leakage(P_S, P_T);
    let x = positions();
    let q = vec![1e-5; x.len()];
    let opts = FitOptions {
        names: vec!["no_such".into()],
        ..FitOptions::default()
    };
    assert!(fit_leakage(&model, &Parameters::default(), &x, &q, &opts)
        .unwrap_err()
        .to_string()
        .contains("no_such"));
    assert!(fit_leakage(
        &model,
        &Parameters::default(),
        &x[..3],
        &q,
        &FitOptions::default()
    )
    .is_err());
}

#[test]
fn exchangeable_closing_laps_are_reported_as_ambiguous_with_their_values_recovered() {
    let start = Parameters::default();
    let mut truth = start;
    truth.x_20 = 1.6e-6;
    truth.x_40 = 2.4e-6;
    let model = model_leakage(P_S, P_T);
    let x = positions();
    let mut rng = Rng::new(5);
    let q: Vec<f64> = x
        .iter()
        .map(|&x| model(&truth, x).unwrap() + 0.005 / 60000.0 * rng.normal())
        .collect();
    let opts = FitOptions {
        names: vec!["x_20".into(), "x_40".into()],
        ..FitOptions::default()
    };
    let fit = fit_leakage(&model, &start, &x, &q, &opts).unwrap();
    // The exchange fits as well: both laps stay fitted (holding one would bias the other),
    // and the report says that their assignment to the ports is open.
    assert!(fit.held.is_empty(), "held: {:?}", fit.held);
    assert_eq!(fit.ambiguities.len(), 1, "{:?}", fit.ambiguities);
    assert!(
        fit.ambiguities[0].contains("exchanged")
            && fit.ambiguities[0].contains("x_20")
            && fit.ambiguities[0].contains("x_40")
    );
    // The pair of values is recovered, in one order or the other, within the intervals.
    let mut got: Vec<_> = fit
        .fitted
        .iter()
        .map(|f| (f.value, f.ci_low, f.ci_high))
        .collect();
    got.sort_by(|a, b| a.0.total_cmp(&b.0));
    for ((v, lo, hi), t) in got.iter().zip([1.6e-6, 2.4e-6]) {
        assert!(
            *lo <= t && t <= *hi,
            "truth {t:e} outside [{lo:e}, {hi:e}] (value {v:e})"
        );
    }
}
