//! The overlap law as a model-form candidate, on curves made by each law.
//!
//! The "measured" curves come from a transcription, in this file and not through the fit's
//! model functions, of `spec/model.md` eqs. 11-18 (rounded-edge opening, laminar and
//! turbulent law, overlap law with x_0 and k_I from eqs. 17-18) with three overlap laws:
//!
//! - `Scaled`: the model's own (README): the transition rounded over +-10 % of the flow
//!   ratio, the overlap cap scaled by `x_0 / L_eq`;
//! - `Constant`: model.md as written: `min(laminar, turbulent)` on both sides, the overlap
//!   flow capped at `C_d_inf w d_0 sqrt(2 dp / rho)`;
//! - `Smooth`: `q_lam / sqrt(1 + (q_lam / q_turb)^2)` on both sides with the constant cap.
//!
//! Each port's pressure by bisection, plus the pilot flow of eqs. 1-5 at null (nested
//! bisections), noise 0.004 l/min (seeded). The fit must prefer the law that made the curve
//! where the laws differ clearly, must not pass the model's law silently on a constant-cap
//! curve (lack of fit or the law in doubt), and its widened intervals must cover the truth.

use servovalve::params::Parameters;
use servovalve_bench::rng::Rng;
use servovalve_ident::leakage::{compare_laws, FitOptions, LawComparison, OverlapLaw};

const P_S: f64 = 211e5;
const P_T: f64 = 1e5;
const LPM: f64 = 60000.0;
const NOISE_LPM: f64 = 0.004;

#[derive(Clone, Copy, PartialEq, Debug)]
enum Law {
    Scaled,
    Constant,
    Smooth,
}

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

/// One orifice's flow for `dp >= 0` by model.md eqs. 11-18 and the law.
fn metering_flow(p: &Parameters, x: f64, dp: f64, law: Law) -> f64 {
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
        let cap = if law == Law::Scaled { x_0 / l_eq } else { 1.0 };
        (w * e.powi(3) * dp / (12.0 * p.mu * l_eq), turb * d_0 * cap)
    };
    if q_lam <= 0.0 {
        return 0.0;
    }
    match law {
        Law::Constant => q_lam.min(q_turb),
        Law::Smooth => q_lam / (1.0 + (q_lam / q_turb).powi(2)).sqrt(),
        Law::Scaled => {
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
    }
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

fn curve(p: &Parameters, x: &[f64], law: Law) -> Vec<f64> {
    let pilot = pilot_flow(p);
    let f = |x, dp: f64| metering_flow(p, x, dp.max(0.0), law);
    x.iter()
        .map(|&xs| {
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

/// The true value of a reported quantity.
fn true_value(name: &str, t: &Parameters) -> Option<f64> {
    Some(match name {
        "e" => t.e,
        "d_r" => t.d_r,
        "(x_10 + x_30)/2" => (t.x_10 + t.x_30) / 2.0,
        "(x_20 + x_40)/2" => (t.x_20 + t.x_40) / 2.0,
        "|x_10 - x_30|/2" => (t.x_10 - t.x_30).abs() / 2.0,
        "|x_20 - x_40|/2" => (t.x_20 - t.x_40).abs() / 2.0,
        _ => return None,
    })
}

fn describe(c: &LawComparison) -> String {
    let mut s = format!(
        "preferred {}, in doubt {}, findings {:?}\n",
        c.preferred.name(),
        c.law_in_doubt,
        c.findings
    );
    for f in &c.fits {
        s += &format!(
            "  {}: BIC {:+.1} (ssr {:.3e}, {} free, from {:?}), lack of fit {}, noise ratio {:?}, runs p {:?}, lag1 p {:?}\n",
            f.law.name(),
            f.delta_bic,
            f.ssr,
            f.free,
            f.started_from,
            f.fit.lack_of_fit,
            f.fit.noise_ratio,
            f.fit.structure.runs.map(|t| t.p_value),
            f.fit.structure.lag1.map(|t| t.p_value),
        );
    }
    for w in &c.widened {
        s += &format!(
            "  {} {:.4e} [{:.4e}, {:.4e}] widened [{:.4e}, {:.4e}] {:?}{}\n",
            w.name,
            w.value,
            w.ci_low,
            w.ci_high,
            w.widened_low,
            w.widened_high,
            w.by_law
                .iter()
                .map(|(l, v)| format!("{} {v:.4e}", l.name()))
                .collect::<Vec<_>>(),
            if w.disagree { " DISAGREE" } else { "" }
        );
    }
    s
}

/// Every quantity the model's law determines whose truth is known lies in its widened
/// interval; the misses, with the comparison.
fn widened_misses(c: &LawComparison, t: &Parameters) -> Vec<String> {
    c.widened
        .iter()
        .filter_map(|w| true_value(&w.name, t).map(|v| (w, v)))
        .filter(|(w, v)| !(w.widened_low <= *v && *v <= w.widened_high))
        .map(|(w, v)| {
            format!(
                "{}: truth {v:e} outside [{:e}, {:e}]",
                w.name, w.widened_low, w.widened_high
            )
        })
        .collect()
}

/// The three laws compared on the curve `q` at `x` from the default parameters (the
/// comparison every test here makes).
fn compare(x: &[f64], q: &[f64]) -> LawComparison {
    compare_laws(
        P_S,
        P_T,
        &Parameters::default(),
        x,
        q,
        &FitOptions::default(),
    )
    .unwrap()
}

fn fit_of(c: &LawComparison, law: OverlapLaw) -> &servovalve_ident::leakage::laws::LawFit {
    c.fits.iter().find(|f| f.law == law).expect("fitted")
}

const UNDERLAPPED: (f64, f64, [f64; 4]) = (1.6e-6, 4.4e-6, [1.5e-6, 1.8e-6, 2.6e-6, 2.2e-6]);
const MIXED: (f64, f64, [f64; 4]) = (1.7e-6, 5.0e-6, [3.0e-6, -1.0e-6, 1.0e-6, 2.5e-6]);
const OVERLAPPED: (f64, f64, [f64; 4]) = (1.4e-6, 3.6e-6, [-1.5e-6, -2.0e-6, -2.5e-6, -1.0e-6]);

#[test]
fn the_law_that_made_the_curve_is_preferred_where_the_laws_differ_clearly() {
    // An underlapped spool: over most of the stroke one land of each pair is overlapped at
    // nearly the full supply drop (far into the turbulent range near null), where the three
    // laws differ by up to 30 % of the land's flow.
    let x = positions();
    let t = truth(UNDERLAPPED.0, UNDERLAPPED.1, UNDERLAPPED.2);
    for (k, (law, ours)) in [
        (Law::Scaled, OverlapLaw::ScaledCap),
        (Law::Constant, OverlapLaw::ConstantCap),
        (Law::Smooth, OverlapLaw::SmoothTransition),
    ]
    .into_iter()
    .enumerate()
    {
        let q = noisy(&curve(&t, &x, law), 10 + k as u64);
        let c = compare(&x, &q);
        let text = describe(&c);
        assert_eq!(c.criterion, "BIC");
        assert_eq!(c.preferred, ours, "{law:?}: {text}");
        // Clearly: every other law beyond the margin.
        for f in c.fits.iter().filter(|f| f.law != ours) {
            assert!(f.delta_bic > c.margin, "{law:?}: {text}");
        }
        // The true law follows the curve; the widened intervals hold the truth.
        assert!(!fit_of(&c, ours).fit.lack_of_fit, "{law:?}: {text}");
        let miss = widened_misses(&c, &t);
        assert!(miss.is_empty(), "{law:?}: {miss:?}\n{text}");
        // The model's law on its own curve is not in doubt; on the others' it is, and the
        // finding names the preferred law.
        assert_eq!(
            c.law_in_doubt,
            ours != OverlapLaw::ScaledCap,
            "{law:?}: {text}"
        );
        assert!(
            c.findings.iter().any(|f| f.contains(ours.name())),
            "{law:?}: {text}"
        );
    }
}

#[test]
fn on_a_constant_cap_curve_the_models_law_is_flagged_and_the_widened_intervals_cover_the_truth() {
    // Laps of both signs (the hidden-curve case: model.md's constant cap, the
    // model's scaled cap fitted).
    let x = positions();
    let t = truth(MIXED.0, MIXED.1, MIXED.2);
    let q = noisy(&curve(&t, &x, Law::Constant), 21);
    let c = compare(&x, &q);
    let text = describe(&c);
    let model = c.model_fit();
    assert!(model.lack_of_fit || c.law_in_doubt, "{text}");
    assert!(c.law_in_doubt, "{text}");
    assert!(!model.intervals_trustworthy || c.law_in_doubt, "{text}");
    assert_eq!(c.preferred, OverlapLaw::ConstantCap, "{text}");
    let miss = widened_misses(&c, &t);
    assert!(miss.is_empty(), "{miss:?}\n{text}");
    // The widened interval is wider than the model's law's own where the laws disagree.
    let e = c.widened.iter().find(|w| w.name == "e").expect("e");
    assert!(
        e.widened_high - e.widened_low >= e.ci_high - e.ci_low,
        "{text}"
    );
}

#[test]
fn a_curve_that_cannot_tell_the_laws_apart_puts_the_law_in_doubt_and_widens_over_them() {
    // A fully overlapped spool: near null every land is overlapped and the curve's peak is
    // fitted by each law with its own e and laps, all at the noise.
    let x = positions();
    let t = truth(OVERLAPPED.0, OVERLAPPED.1, OVERLAPPED.2);
    let q = noisy(&curve(&t, &x, Law::Constant), 11);
    let c = compare(&x, &q);
    let text = describe(&c);
    assert!(c.fits.iter().all(|f| f.equally_good), "{text}");
    assert!(c.fits.iter().all(|f| !f.fit.lack_of_fit), "{text}");
    assert!(c.law_in_doubt, "{text}");
    assert!(c.widened.iter().any(|w| w.disagree), "{text}");
    let miss = widened_misses(&c, &t);
    assert!(miss.is_empty(), "{miss:?}\n{text}");
}

#[test]
fn each_laws_model_is_the_independent_transcription() {
    use servovalve_ident::leakage::model_leakage_law;
    let x = positions();
    for p in [
        Parameters::default(),
        truth(1.6e-6, 4.4e-6, [1.5e-6, 1.8e-6, 2.6e-6, 2.2e-6]),
        truth(1.7e-6, 5.0e-6, [3.0e-6, -1.0e-6, 1.0e-6, 2.5e-6]),
    ] {
        for (law, ours) in [
            (Law::Scaled, OverlapLaw::ScaledCap),
            (Law::Constant, OverlapLaw::ConstantCap),
            (Law::Smooth, OverlapLaw::SmoothTransition),
        ] {
            let a = curve(&p, &x, law);
            let b = model_leakage_law(ours, P_S, P_T)(&p, &x).unwrap();
            let worst = a
                .iter()
                .zip(&b)
                .map(|(a, b)| ((a - b) * LPM).abs())
                .fold(0.0, f64::max);
            assert!(worst < 2e-4, "{law:?}: {worst} l/min");
        }
    }
}

#[test]
fn with_repeat_measurements_the_noise_is_their_scatter_and_judges_the_residual() {
    use servovalve_ident::leakage::{fit_leakage, model_leakage, NoiseSource};
    // Each position measured twice (independent noise): the noise from the repeats, 82
    // degrees of freedom (its SD known to about 8 %).
    let x1 = positions();
    let x: Vec<f64> = x1.iter().flat_map(|&x| [x, x]).collect();
    let model = model_leakage(P_S, P_T);
    let t = truth(MIXED.0, MIXED.1, MIXED.2);
    for (law, seed) in [(Law::Scaled, 31), (Law::Constant, 32)] {
        let q = noisy(&curve(&t, &x, law), seed);
        let fit = fit_leakage(
            &model,
            &Parameters::default(),
            &x,
            &q,
            &FitOptions::default(),
        )
        .unwrap();
        assert_eq!(fit.noise_source, Some(NoiseSource::Repeats), "{law:?}");
        let noise = fit.noise_lpm.unwrap();
        assert!((noise / NOISE_LPM - 1.0).abs() < 0.25, "{law:?}: {noise}");
        // The model's own law follows its curve; model.md's constant cap leaves a residual
        // with structure, flagged.
        assert_eq!(
            fit.lack_of_fit,
            law == Law::Constant,
            "{law:?}: {:?} {:?}",
            fit.structure,
            fit.warnings
        );
        if law == Law::Constant {
            assert!(
                fit.warnings
                    .iter()
                    .any(|w| w.contains("repeat measurements")),
                "{:?}",
                fit.warnings
            );
        }
    }
}

#[test]
fn a_curve_no_law_follows_puts_the_law_in_doubt() {
    // A clearance path from supply to tank that no law has (0.03 l/min, 7.5 noise SDs, at
    // every position) on the model's own law.
    let x = positions();
    let t = truth(UNDERLAPPED.0, UNDERLAPPED.1, UNDERLAPPED.2);
    let clean: Vec<f64> = curve(&t, &x, Law::Scaled)
        .iter()
        .map(|q| q + 0.03 / LPM)
        .collect();
    let q = noisy(&clean, 41);
    let c = compare(&x, &q);
    let text = describe(&c);
    assert!(c.fits.iter().all(|f| f.fit.lack_of_fit), "{text}");
    assert!(c.law_in_doubt, "{text}");
    assert!(
        c.findings
            .iter()
            .any(|f| f.contains("no candidate law follows")),
        "{text}"
    );
    assert!(!c.model_fit().intervals_trustworthy, "{text}");
}
