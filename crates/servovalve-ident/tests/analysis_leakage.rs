//! Leakage identification on curves the fit's model did not make.
//!
//! The "measured" curves come from an independent transcription, in this file, of
//! `spec/model.md` eqs. 11-18 (rounded-edge opening, laminar/turbulent law, overlap law with
//! x_0 and k_I from eqs. 17-18) with the two laws the README documents as the model's own
//! (the transition rounded over +-10 % of the flow ratio, the overlap cap scaled by
//! x_0 / L_eq), each port's pressure by bisection, plus the pilot flow of eqs. 1-5 at null
//! (nested bisections). With the same parameters it agrees with the model's curve to
//! 2e-4 l/min (checked below), far below the 0.004 l/min noise. The model-form mismatch is
//! a clearance path from supply to tank that the model lacks (a constant extra leakage): the
//! model cannot follow that curve. (Two other mismatches were tried and are kept as
//! [`Form`] variants: a smooth blend of the laminar and turbulent laws, and the overlap flow
//! of an eccentric spool. The fit absorbs both into e, d_r and the laps, with residuals at the
//! noise level and biased values: one curve cannot reveal a mismatch its parameters can
//! mimic, which the module docs of `leakage` say.)
//!
//! Each curve has laps of both signs or one sign, and different ports: the fit must
//! recover what it reports as determined (the pairs' means and half-spreads, e, d_r) within
//! its intervals, flag the exchange of ports A and B, and flag a lack of fit when the model
//! cannot follow the curve.

use servovalve::params::Parameters;
use servovalve::valve::{blocked_port_leakage, ModelError};
use servovalve_bench::rng::Rng;
use servovalve_ident::leakage::{fit_leakage, model_leakage, FitOptions, LeakageFit};

const P_S: f64 = 211e5;
const P_T: f64 = 1e5;
const LPM: f64 = 60000.0;
const NOISE_LPM: f64 = 0.004;

/// The data-formats sampling: 61 points within +-20 um, 21 over the stroke.
fn positions() -> Vec<f64> {
    let mut x: Vec<f64> = (0..61)
        .map(|k| -20e-6 + 40e-6 * k as f64 / 60.0)
        .chain((0..21).map(|k| -400e-6 + 40e-6 * k as f64))
        .collect();
    x.sort_by(f64::total_cmp);
    x.dedup_by(|a, b| (*a - *b).abs() < 1e-12);
    x
}

/// Bisection for an increasing-minus-decreasing balance `f` on `[lo, hi]` (f(lo) > 0 > f(hi)).
fn bisect(f: impl Fn(f64) -> f64, mut lo: f64, mut hi: f64) -> f64 {
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if f(mid) > 0.0 {
            lo = mid
        } else {
            hi = mid
        }
    }
    0.5 * (lo + hi)
}

/// Metering flow of model.md eqs. 11-18 (independent transcription); `blend` selects the
/// mismatched transition law.
#[derive(Clone, Copy, PartialEq)]
enum Form {
    /// The model's laws.
    Model,
    /// The transition as a smooth harmonic blend (the fit can absorb it: see the module docs).
    Blend,
    /// The overlap flow of a fully eccentric spool (2.5 times the concentric one).
    Eccentric,
    /// A clearance path from supply to tank that the model lacks (m^3/s).
    LandLeak(f64),
}

fn metering_flow(p: &Parameters, x: f64, dp: f64, form: Form) -> f64 {
    let (e, d_r, delta, w) = (p.e, p.d_r, p.delta, p.w);
    let opening = |x: f64| {
        if x >= -d_r / 2.0 {
            (((d_r + 2.0 * x).powi(2) + (d_r + 2.0 * e).powi(2)).sqrt() - d_r) / 2.0
        } else {
            e
        }
    };
    let d_0 = opening(0.0);
    let x_0 = e.powi(3) / (48.0 * delta * delta * d_0 * d_0);
    let k_i =
        p.k_t * (e.powi(3) * d_r / (24.0 * delta * delta * d_0 * d_0 * (2.0 * d_0 + d_r)) - d_0);
    let l_t = p.k_t * d_0;
    let turb = p.C_d_inf * w * (2.0 * dp / p.rho).sqrt();
    let (q_lam, q_turb) = if x >= 0.0 {
        let d = opening(x);
        (4.0 * delta * delta * w * d * d * dp / p.mu, turb * d)
    } else {
        let l_eq = x_0 - x + k_i * (-x / l_t).tanh();
        let ecc = if form == Form::Eccentric { 2.5 } else { 1.0 };
        (
            ecc * w * e.powi(3) * dp / (12.0 * p.mu * l_eq),
            turb * d_0 * x_0 / l_eq,
        )
    };
    if q_lam <= 0.0 {
        return 0.0;
    }
    if form == Form::Blend {
        return (q_lam.powi(-2) + q_turb.powi(-2)).powf(-0.5);
    }
    let r = q_lam / q_turb;
    let soft = if r <= 0.9 {
        r
    } else if r >= 1.1 {
        1.0
    } else {
        r - (r - 0.9).powi(2) / 0.4
    };
    q_turb * soft
}

/// Pilot flow of eqs. 1-5 at null (flapper centred, both chambers alike).
fn pilot_flow(p: &Parameters) -> f64 {
    let a_in = p.C_d0 * std::f64::consts::PI * p.d_in * p.d_in / 4.0;
    let a_n = p.C_df * std::f64::consts::PI * p.d_n * p.x_f0;
    let a_d = p.C_dd * std::f64::consts::PI * p.d_d * p.d_d / 4.0;
    let q = |dp: f64, a: f64| a * (2.0 * dp.max(0.0) / p.rho).sqrt();
    let chamber = |p_e: f64| bisect(|pl| q(P_S - pl, a_in) - q(pl - p_e, a_n), p_e, P_S);
    let p_e = bisect(
        |pe| 2.0 * q(chamber(pe) - pe, a_n) - q(pe - P_T, a_d),
        P_T,
        P_S,
    );
    2.0 * q(P_S - chamber(p_e), a_in)
}

/// Total blocked-port leakage (m^3/s) by the independent transcription.
fn independent_curve(p: &Parameters, x: &[f64], form: Form) -> Vec<f64> {
    let pilot = pilot_flow(p) + if let Form::LandLeak(q) = form { q } else { 0.0 };
    x.iter()
        .map(|&xs| {
            let f = |x, dp| metering_flow(p, x, dp, form);
            let p_a = bisect(
                |pa| f(p.x_10 + xs, P_S - pa) - f(p.x_20 - xs, pa - P_T),
                P_T,
                P_S,
            );
            let p_b = bisect(
                |pb| f(p.x_40 - xs, P_S - pb) - f(p.x_30 + xs, pb - P_T),
                P_T,
                P_S,
            );
            f(p.x_20 - xs, p_a - P_T) + f(p.x_30 + xs, p_b - P_T) + pilot
        })
        .collect()
}

fn noisy(clean: &[f64], seed: u64) -> Vec<f64> {
    let mut rng = Rng::new(seed);
    clean
        .iter()
        .map(|q| q + NOISE_LPM / LPM * rng.normal())
        .collect()
}

fn truth(e: f64, d_r: f64, laps: [f64; 4]) -> Parameters {
    let mut p = Parameters {
        e,
        d_r,
        ..Default::default()
    };
    (p.x_10, p.x_20, p.x_30, p.x_40) = (laps[0], laps[1], laps[2], laps[3]);
    p
}

#[test]
fn the_independent_curve_and_the_models_agree_far_below_the_noise() {
    let x = positions();
    let model = model_leakage(P_S, P_T);
    for p in [
        Parameters::default(),
        truth(1.6e-6, 4.4e-6, [1.5e-6, 1.8e-6, 2.6e-6, 2.2e-6]),
        truth(1.4e-6, 3.6e-6, [-1.5e-6, -2.0e-6, -2.5e-6, -1.0e-6]),
    ] {
        let ours = independent_curve(&p, &x, Form::Model);
        let fast = model(&p, &x).unwrap();
        for (k, &xs) in x.iter().enumerate() {
            let full = blocked_port_leakage(&p, xs, P_S, P_T).unwrap().q_total;
            assert!(
                (ours[k] - full).abs() * LPM < 2e-4,
                "x_s = {xs:e}: independent {} vs model {} l/min",
                ours[k] * LPM,
                full * LPM
            );
            // The fit's curve (pilot solved once per curve) is the model's blocked-port leakage.
            assert!((fast[k] - full).abs() * LPM < 2e-5, "x_s = {xs:e}");
        }
    }
}

/// Whether `t` lies in `[lo, hi]`, with a message.
fn inside(what: &str, t: f64, lo: f64, hi: f64) -> Result<(), String> {
    if lo <= t && t <= hi {
        Ok(())
    } else {
        Err(format!("{what}: truth {t:e} outside [{lo:e}, {hi:e}]"))
    }
}

/// Every quantity the fit reports as determined covers the truth.
fn check_recovered(fit: &LeakageFit, t: &Parameters) -> Vec<String> {
    let mut bad = vec![];
    let mut check = |r: Result<(), String>| {
        if let Err(e) = r {
            bad.push(e)
        }
    };
    for f in fit
        .fitted
        .iter()
        .filter(|f| f.name == "e" || f.name == "d_r")
    {
        let v = if f.name == "e" { t.e } else { t.d_r };
        check(inside(&f.name, v, f.ci_low, f.ci_high));
    }
    for c in &fit.combinations {
        let v = match c.label.as_str() {
            "(x_10 + x_30)/2" => (t.x_10 + t.x_30) / 2.0,
            "(x_20 + x_40)/2" => (t.x_20 + t.x_40) / 2.0,
            "|x_10 - x_30|/2" => (t.x_10 - t.x_30).abs() / 2.0,
            "|x_20 - x_40|/2" => (t.x_20 - t.x_40).abs() / 2.0,
            other => panic!("unexpected combination {other}"),
        };
        check(inside(&c.label, v, c.ci_low, c.ci_high));
    }
    bad
}

fn describe(fit: &LeakageFit) -> String {
    let mut s = format!(
        "ratio {:?}, lack of fit {}, warnings {:?}\n",
        fit.noise_ratio, fit.lack_of_fit, fit.warnings
    );
    for f in &fit.fitted {
        s += &format!(
            "  {} {:e} [{:e}, {:e}]\n",
            f.name, f.value, f.ci_low, f.ci_high
        );
    }
    for c in &fit.combinations {
        s += &format!(
            "  {} {:e} [{:e}, {:e}]\n",
            c.label, c.value, c.ci_low, c.ci_high
        );
    }
    for h in &fit.held {
        s += &format!("  held {}: {}\n", h.name, h.reason);
    }
    s
}

#[test]
fn hidden_curves_without_mismatch_are_recovered_within_the_reported_intervals() {
    let x = positions();
    let model = model_leakage(P_S, P_T);
    let start = Parameters::default();
    let cases = [
        (
            "underlapped, asymmetric",
            truth(1.6e-6, 4.4e-6, [1.5e-6, 1.8e-6, 2.6e-6, 2.2e-6]),
            3,
        ),
        (
            "overlapped",
            truth(1.4e-6, 3.6e-6, [-1.5e-6, -2.0e-6, -2.5e-6, -1.0e-6]),
            4,
        ),
        (
            "mixed signs",
            truth(1.7e-6, 5.0e-6, [3.0e-6, -1.0e-6, 1.0e-6, 2.5e-6]),
            5,
        ),
        ("symmetric", truth(1.7e-6, 5.0e-6, [2.0e-6; 4]), 6),
    ];
    for (name, t, seed) in cases {
        let q = noisy(&independent_curve(&t, &x, Form::Model), seed);
        let fit = fit_leakage(&model, &start, &x, &q, &FitOptions::default()).unwrap();
        let text = describe(&fit);
        assert!(
            !fit.lack_of_fit && fit.intervals_trustworthy,
            "{name}: {text}"
        );
        let ratio = fit.noise_ratio.unwrap();
        assert!(
            (0.6..1.5).contains(&ratio),
            "{name}: residual/noise {ratio}"
        );
        let noise = fit.noise_lpm.unwrap();
        assert!(
            (noise / NOISE_LPM - 1.0).abs() < 0.35,
            "{name}: noise {noise} l/min"
        );
        let bad = check_recovered(&fit, &t);
        assert!(bad.is_empty(), "{name}: {bad:?}\n{text}");
        // With an edge open at null, what is determined is determined usefully: e within a
        // few per cent, the means within a micrometre or so. Fully overlapped, the peak's
        // height and width trade e against the overlaps and d_r (laminar flow e^3 / L_eq):
        // the intervals are wide, and must still hold the truth (checked above).
        let e = fit.fitted.iter().find(|f| f.name == "e").expect("e fitted");
        if name != "overlapped" {
            assert!(e.ci_high - e.ci_low < 0.1 * t.e, "{name}: {text}");
            for c in fit.combinations.iter().filter(|c| c.label.contains('+')) {
                assert!(c.ci_high - c.ci_low < 1.5e-6, "{name}: {text}");
            }
        }
        // Two pairs of laps that differ: the exchange of ports A and B is flagged, and the
        // laps are marked as given in one assignment only.
        if (t.x_10 - t.x_30).abs() > 0.5e-6 {
            assert!(
                fit.ambiguities.iter().any(|a| a.contains("ports A and B")),
                "{name}: {:?}",
                fit.ambiguities
            );
            assert!(fit
                .fitted
                .iter()
                .filter(|f| f.name.starts_with("x_"))
                .all(|f| f.assignment_open));
        }
    }
}

#[test]
fn a_curve_the_model_cannot_follow_is_flagged_and_its_intervals_are_not_trusted() {
    let x = positions();
    let model = model_leakage(P_S, P_T);
    let start = Parameters::default();
    let under = truth(1.6e-6, 4.4e-6, [1.5e-6, 1.8e-6, 2.6e-6, 2.2e-6]);
    let over = truth(1.4e-6, 3.6e-6, [-1.5e-6, -2.0e-6, -2.5e-6, -1.0e-6]);
    for (name, t, form, seed) in [
        ("underlapped", under, Form::LandLeak(0.03 / LPM), 7),
        ("overlapped", over, Form::LandLeak(0.05 / LPM), 8),
    ] {
        let q = noisy(&independent_curve(&t, &x, form), seed);
        let fit = fit_leakage(&model, &start, &x, &q, &FitOptions::default()).unwrap();
        let text = describe(&fit);
        if fit.lack_of_fit {
            assert!(!fit.intervals_trustworthy, "{name}: {text}");
            assert!(
                fit.warnings
                    .iter()
                    .any(|w| w.contains("lack of fit") && w.contains("not trustworthy")),
                "{name}: {text}"
            );
            // Flagged by the residual's size or by its structure.
            assert!(fit.noise_ratio.unwrap() > 1.5 || fit.structure.fails());
        } else {
            // Not flagged: then the model followed the curve and what it reports holds.
            let bad = check_recovered(&fit, &t);
            assert!(
                bad.is_empty(),
                "{name}: neither flagged nor recovered: {bad:?}\n{text}"
            );
        }
        // A land leak of 7 to 12 noise SDs: the tails cannot rise without spoiling the
        // peak, so these must be flagged.
        assert!(
            fit.lack_of_fit && fit.noise_ratio.unwrap() > 2.5,
            "{name}: {text}"
        );
    }
}

#[test]
fn a_parameter_pair_the_curve_cannot_separate_is_held_and_named() {
    // q = a * b * (1 + (x/s)^2): only the product a*b is determined.
    let model = |p: &Parameters, x: &[f64]| -> Result<Vec<f64>, ModelError> {
        Ok(x.iter()
            .map(|&x| {
                1e-5 * (p.delta / 0.2) * (p.k_t / 1.0) * (1.0 + (x / 1e-5).powi(2))
                    + 1e-6 * p.e / 1.5e-6
            })
            .collect())
    };
    let start = Parameters::default();
    let x: Vec<f64> = (0..30).map(|k| -3e-5 + 2e-6 * k as f64).collect();
    let mut truth = start;
    truth.delta = 0.25;
    truth.e = 1.7e-6;
    let q = model(&truth, &x).unwrap();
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
fn a_curve_that_determines_nothing_still_gives_a_result() {
    // A flat curve: no parameter moves it. The fit holds each, says why, and returns.
    let model =
        |_: &Parameters, x: &[f64]| -> Result<Vec<f64>, ModelError> { Ok(vec![1e-5; x.len()]) };
    let x: Vec<f64> = (0..20).map(|k| k as f64 * 1e-6).collect();
    let q: Vec<f64> = x
        .iter()
        .enumerate()
        .map(|(k, _)| 1e-5 + 1e-9 * (k % 3) as f64)
        .collect();
    let fit = fit_leakage(
        &model,
        &Parameters::default(),
        &x,
        &q,
        &FitOptions::default(),
    )
    .unwrap();
    assert!(fit.fitted.is_empty() && fit.combinations.is_empty());
    assert_eq!(
        fit.held.len(),
        6,
        "e, d_r, two means, two half-differences: {:?}",
        fit.held
    );
    assert!(fit.held.iter().all(|h| !h.reason.is_empty()));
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
    let e = fit_leakage(&model, &Parameters::default(), &x, &q, &opts)
        .unwrap_err()
        .to_string();
    assert!(e.contains("no_such"), "{e}");
    assert!(fit_leakage(
        &model,
        &Parameters::default(),
        &x[..3],
        &q,
        &FitOptions::default()
    )
    .is_err());
    let mut bad = q.clone();
    bad[4] = f64::NAN;
    let e = fit_leakage(
        &model,
        &Parameters::default(),
        &x,
        &bad,
        &FitOptions::default(),
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("point 5"), "{e}");
    for alpha in [0.0, 1.0, f64::NAN] {
        let opts = FitOptions {
            structure_alpha: alpha,
            ..FitOptions::default()
        };
        let e = fit_leakage(&model, &Parameters::default(), &x, &q, &opts)
            .unwrap_err()
            .to_string();
        assert!(e.contains("structure_alpha"), "{e}");
    }
}

#[test]
fn two_laps_fitted_alone_are_recovered_as_a_pair_with_their_exchange_flagged() {
    // x_10 = x_30 at their start: exchanging x_20 and x_40 alone is then the exchange of the
    // ports, exact.
    let start = Parameters::default();
    let mut t = start;
    t.x_20 = 1.6e-6;
    t.x_40 = 2.4e-6;
    let x = positions();
    let q = noisy(&independent_curve(&t, &x, Form::Model), 5);
    let opts = FitOptions {
        names: vec!["x_20".into(), "x_40".into()],
        ..FitOptions::default()
    };
    let fit = fit_leakage(&model_leakage(P_S, P_T), &start, &x, &q, &opts).unwrap();
    assert!(fit.held.is_empty(), "held: {:?}", fit.held);
    assert!(
        fit.ambiguities.iter().any(|a| a.contains("ports A and B")),
        "{:?}",
        fit.ambiguities
    );
    let mut got: Vec<_> = fit
        .fitted
        .iter()
        .map(|f| (f.value, f.ci_low, f.ci_high))
        .collect();
    got.sort_by(|a, b| a.0.total_cmp(&b.0));
    for ((v, lo, hi), want) in got.iter().zip([1.6e-6, 2.4e-6]) {
        assert!(
            *lo <= want && want <= *hi,
            "truth {want:e} outside [{lo:e}, {hi:e}] (value {v:e})"
        );
    }
}
