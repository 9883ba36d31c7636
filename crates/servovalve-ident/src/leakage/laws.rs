//! The overlap law as a model-form candidate.
//!
//! Near null a blocked-port curve is made by the overlapped lands' flow, and that flow's law
//! is not settled: `model.md` caps the laminar overlap flow at the turbulent flow of the
//! initial opening (a constant cap), the model scales that cap by `x_0 / L_eq(x)` (see
//! [`servovalve::elements::orifice::Metering::flow`]), and a real orifice passes from the
//! laminar to the turbulent law gradually. A curve made by one law is fitted by another with
//! biased values and, where the parameters can mimic the difference, residuals at the
//! noise: only fitting each law shows the spread. The candidates:
//!
//! - [`OverlapLaw::ScaledCap`], the model's own law (the one whose values the model uses):
//!   `q = q_t soft_min1(q_lam / q_t)` with the overlap cap `q_t = C_d_inf w d_0 (x_0 / L_eq)
//!   sqrt(2 |dp| / rho)`;
//! - [`OverlapLaw::ConstantCap`], `model.md` eqs. 14-15 as written: `min(q_lam, q_turb)` on
//!   both sides, the overlap capped at `C_d_inf w d_0 sqrt(2 |dp| / rho)`;
//! - [`OverlapLaw::SmoothTransition`]: `q = q_lam / sqrt(1 + (q_lam / q_turb)^2)` on both
//!   sides (the same laminar and turbulent limits as model.md, the constant cap on the
//!   overlap side; continuous at `x = 0`, where both sides have `d = d_0` and `L_eq = x_0`),
//!   the flow of a laminar and a turbulent resistance blended over a decade of the flow
//!   ratio instead of switched at 1.
//!
//! Each is fitted to the curve with the same parameters and options ([`super::fit_leakage`]),
//! from the given start and again from each other law's optimum (the better kept: the
//! kinks of model.md's `min()` can stop a fit in a local minimum that another law's
//! optimum leads out of; nine fits in all), and the fits are compared by the Bayesian information criterion
//! `BIC = n ln(SSR / n) + (p + 1) ln n` (`p` free coordinates, one more for the noise
//! variance): BIC rather than AICc because the laws have the same parameters (then both
//! rank by the sum of squares) and BIC charges more for a coordinate one law frees and
//! another holds. Laws within [`BIC_MARGIN`] of the best fit equally well (less than
//! "strong" evidence against them, Kass and Raftery 1995). The widened interval of each
//! parameter is the union of its intervals over those laws and the model's own law (whose
//! values the model uses): it covers the spread of the estimates over the laws. The law is
//! in doubt when the curve rejects the model's law (beyond the margin), when laws that fit
//! equally well give values outside each other's intervals, or when no law follows the
//! curve (every fit lacks fit).

use rayon::prelude::*;
use servovalve::elements::orifice::Metering;
use servovalve::params::Parameters;
use servovalve::valve::equations::Assembly;
use servovalve::valve::layout::Layout;
use servovalve::valve::steady::root;
use servovalve::valve::{blocked_port_leakage, ModelError};

use super::{fit_leakage, FitError, FitOptions, LeakageFit, LeakageModel, LPM};

/// BIC difference within which two laws fit equally well.
pub const BIC_MARGIN: f64 = 6.0;

/// A law of the overlapped (and underlapped) metering flow; see the module docs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum OverlapLaw {
    ScaledCap,
    ConstantCap,
    SmoothTransition,
}

impl OverlapLaw {
    pub const ALL: [OverlapLaw; 3] = [
        OverlapLaw::ScaledCap,
        OverlapLaw::ConstantCap,
        OverlapLaw::SmoothTransition,
    ];
    /// The law the model itself uses.
    pub const MODEL: OverlapLaw = OverlapLaw::ScaledCap;

    pub fn name(self) -> &'static str {
        match self {
            OverlapLaw::ScaledCap => "scaled_cap",
            OverlapLaw::ConstantCap => "constant_cap",
            OverlapLaw::SmoothTransition => "smooth_transition",
        }
    }

    pub fn description(self) -> &'static str {
        match self {
            OverlapLaw::ScaledCap => "the model's law: overlap cap scaled by x_0 / L_eq, transition rounded over +-10 %",
            OverlapLaw::ConstantCap => "model.md's law: min(laminar, turbulent), overlap capped at the initial opening's turbulent flow",
            OverlapLaw::SmoothTransition => "a smooth laminar/turbulent transition q_lam / sqrt(1 + (q_lam / q_turb)^2), constant cap",
        }
    }

    /// Metering flow (m^3/s) of one orifice with opening `x` (m) and drop `dp` (Pa).
    pub fn flow(self, m: &Metering, x: f64, dp: f64) -> f64 {
        if self == OverlapLaw::ScaledCap {
            return m.flow(x, dp);
        }
        let adp = dp.abs();
        let turb = m.C_d_inf * m.w * (2.0 * adp / m.rho).sqrt();
        let (q_lam, q_turb) = if x >= 0.0 {
            let d = m.opening(x);
            (4.0 * m.delta * m.delta * m.w * d * d * adp / m.mu, turb * d)
        } else {
            (
                m.w * m.e.powi(3) * adp / (12.0 * m.mu * m.overlap_length(x)),
                turb * m.d_0,
            )
        };
        if q_lam <= 0.0 {
            return 0.0;
        }
        let q = match self {
            OverlapLaw::ConstantCap => q_lam.min(q_turb),
            _ => q_lam / (1.0 + (q_lam / q_turb).powi(2)).sqrt(),
        };
        dp.signum() * q
    }
}

/// The blocked-port leakage model (as [`super::model_leakage`]) with the metering flow of
/// `law`: each port's pressure where its two metering flows balance, the spool's flow to
/// tank, plus the pilot flow at null.
pub fn model_leakage_law(
    law: OverlapLaw,
    p_s: f64,
    p_t: f64,
) -> impl Fn(&Parameters, &[f64]) -> Result<Vec<f64>, ModelError> + Sync {
    let own = super::model_leakage(p_s, p_t);
    move |p, x_s| {
        if law == OverlapLaw::ScaledCap {
            return own(p, x_s);
        }
        if let Some(&x) = x_s.iter().find(|x| !x.is_finite()) {
            return Err(ModelError::NonFiniteInput {
                name: "x_s",
                value: x,
            });
        }
        let q_pilot = blocked_port_leakage(p, 0.0, p_s, p_t)?.q_pilot;
        let d = servovalve::params::check(p)?;
        let asm = Assembly::new(*p, d, Layout::new(p, false));
        let m = &asm.metering;
        let f = |x: f64, dp: f64| law.flow(m, x, dp);
        let tol = 1e-10 * (p_s - p_t).abs().max(1.0);
        let (lo, hi) = (p_t.min(p_s), p_t.max(p_s));
        Ok(x_s
            .iter()
            .map(|&xs| {
                let p_a = root(
                    |pa| f(p.x_10 + xs, p_s - pa) - f(p.x_20 - xs, pa - p_t),
                    lo,
                    hi,
                    tol,
                );
                let p_b = root(
                    |pb| f(p.x_40 - xs, p_s - pb) - f(p.x_30 + xs, pb - p_t),
                    lo,
                    hi,
                    tol,
                );
                f(p.x_20 - xs, p_a - p_t) + f(p.x_30 + xs, p_b - p_t) + q_pilot
            })
            .collect())
    }
}

/// One law's fit and its criterion.
#[derive(Debug, Clone, PartialEq)]
pub struct LawFit {
    pub law: OverlapLaw,
    pub fit: LeakageFit,
    /// Sum of squared residuals ((l/min)^2) and free coordinates.
    pub ssr: f64,
    pub free: usize,
    pub bic: f64,
    /// BIC above the best law's.
    pub delta_bic: f64,
    /// Within [`BIC_MARGIN`] of the best.
    pub equally_good: bool,
    /// The fit was restarted from this law's optimum and reached a lower sum of squares
    /// there than from the given start (held values are then that law's, not the start's).
    pub started_from: Option<OverlapLaw>,
}

/// A parameter (or lap combination) over the laws.
#[derive(Debug, Clone, PartialEq)]
pub struct Widened {
    pub name: String,
    /// The model's law's value (the one the model uses).
    pub value: f64,
    /// The model's law's interval.
    pub ci_low: f64,
    pub ci_high: f64,
    /// The union of the intervals over the laws that fit equally well and the model's law.
    pub widened_low: f64,
    pub widened_high: f64,
    /// Each law's value (laws that fit it).
    pub by_law: Vec<(OverlapLaw, f64)>,
    /// Laws that fit equally well give values outside each other's intervals.
    pub disagree: bool,
}

/// The comparison of the laws on one curve.
#[derive(Debug, Clone, PartialEq)]
pub struct LawComparison {
    /// "BIC".
    pub criterion: &'static str,
    pub margin: f64,
    pub model_law: OverlapLaw,
    pub preferred: OverlapLaw,
    pub fits: Vec<LawFit>,
    /// Laws whose fit failed, with why.
    pub failed: Vec<(OverlapLaw, String)>,
    pub widened: Vec<Widened>,
    pub law_in_doubt: bool,
    /// Why the law is in doubt, or what the comparison found, in words.
    pub findings: Vec<String>,
}

impl LawComparison {
    /// The model's law's fit (always present: its failure is the comparison's error).
    pub fn model_fit(&self) -> &LeakageFit {
        &self
            .fits
            .iter()
            .find(|f| f.law == self.model_law)
            .expect("the model's law is fitted")
            .fit
    }
}

/// Fits every law of [`OverlapLaw::ALL`] to the curve at supply `p_s` and tank `p_t`; see the
/// module docs.
pub fn compare_laws(
    p_s: f64,
    p_t: f64,
    start: &Parameters,
    x_s: &[f64],
    q: &[f64],
    opts: &FitOptions,
) -> Result<LawComparison, FitError> {
    let models: Vec<(OverlapLaw, Box<LeakageModel>)> = OverlapLaw::ALL
        .iter()
        .map(|&l| {
            (
                l,
                Box::new(model_leakage_law(l, p_s, p_t)) as Box<LeakageModel>,
            )
        })
        .collect();
    let refs: Vec<(OverlapLaw, &LeakageModel)> =
        models.iter().map(|(l, m)| (*l, m.as_ref())).collect();
    compare_laws_with(&refs, start, x_s, q, opts)
}

/// [`compare_laws`] with the models given (e.g. wrapped to count evaluations); the list must
/// hold [`OverlapLaw::MODEL`].
pub fn compare_laws_with(
    models: &[(OverlapLaw, &LeakageModel)],
    start: &Parameters,
    x_s: &[f64],
    q: &[f64],
    opts: &FitOptions,
) -> Result<LawComparison, FitError> {
    let model_law = OverlapLaw::MODEL;
    if !models.iter().any(|(l, _)| *l == model_law) {
        return Err(FitError::BadInput(format!(
            "the law comparison needs the model's own law ({})",
            model_law.name()
        )));
    }
    let n = x_s.len();
    let ssr_of = |fit: &LeakageFit| -> f64 {
        fit.q_fitted
            .iter()
            .zip(q)
            .map(|(a, b)| ((a - b) * LPM).powi(2))
            .sum()
    };
    // Round 1: every law from the given start.
    let first: Vec<Result<LeakageFit, FitError>> = models
        .par_iter()
        .map(|&(_, model)| fit_leakage(model, start, x_s, q, opts))
        .collect();
    let mut fits = vec![];
    let mut failed = vec![];
    let mut done: Vec<(OverlapLaw, &LeakageModel, LeakageFit)> = vec![];
    for (&(law, model), r) in models.iter().zip(first) {
        match r {
            Ok(fit) => done.push((law, model, fit)),
            Err(e) if law == model_law => return Err(e),
            Err(e) => failed.push((law, e.to_string())),
        }
    }
    // Round 2: every law again from every other law's optimum; the better fit is kept (a
    // law with kinks, model.md's min(), can stop in a local minimum another law's optimum
    // leads out of).
    let optima: Vec<(OverlapLaw, Parameters)> =
        done.iter().map(|(l, _, f)| (*l, f.parameters)).collect();
    let cross: Vec<(usize, OverlapLaw, LeakageFit)> = done
        .par_iter()
        .enumerate()
        .flat_map_iter(|(k, (law, model, _))| {
            optima
                .iter()
                .filter(move |(m, _)| m != law)
                .filter_map(move |(m, p)| {
                    fit_leakage(*model, p, x_s, q, opts)
                        .ok()
                        .map(|f| (k, *m, f))
                })
        })
        .collect();
    let mut from: Vec<Option<OverlapLaw>> = vec![None; done.len()];
    for (k, m, f) in cross {
        // Better by more than a tenth of a noise variance (not a tie of the same minimum).
        let s2 = done[k].2.residual_sd_lpm.powi(2);
        if ssr_of(&f) < ssr_of(&done[k].2) - 0.1 * s2 {
            let mut f = f;
            let first = &done[k].2;
            // The start the user gave stays the reported start.
            f.q_start = first.q_start.clone();
            f.start_mean_error_lpm = first.start_mean_error_lpm;
            f.start_max_error_lpm = first.start_max_error_lpm;
            for p in &mut f.fitted {
                if let Some(o) = first.fitted.iter().find(|o| o.name == p.name) {
                    p.start = o.start;
                }
            }
            done[k].2 = f;
            from[k] = Some(m);
        }
    }
    for ((law, _, fit), started_from) in done.into_iter().zip(from) {
        let ssr = ssr_of(&fit);
        let free = fit.coordinates.len();
        let nf = n as f64;
        let bic = nf * (ssr.max(f64::MIN_POSITIVE) / nf).ln() + (free as f64 + 1.0) * nf.ln();
        fits.push(LawFit {
            law,
            fit,
            ssr,
            free,
            bic,
            delta_bic: 0.0,
            equally_good: false,
            started_from,
        });
    }
    let best = fits.iter().map(|f| f.bic).fold(f64::INFINITY, f64::min);
    for f in &mut fits {
        f.delta_bic = f.bic - best;
        f.equally_good = f.delta_bic <= BIC_MARGIN;
    }
    let preferred = fits
        .iter()
        .min_by(|a, b| a.bic.total_cmp(&b.bic))
        .expect("the model's law at least")
        .law;
    let model = fits.iter().find(|f| f.law == model_law).expect("fitted");
    let set: Vec<&LawFit> = fits
        .iter()
        .filter(|f| f.equally_good || f.law == model_law)
        .collect();
    // Every quantity the model's law determines: its fitted parameters and combinations.
    type Entry = (String, f64, f64, f64);
    let entries = |fit: &LeakageFit| -> Vec<Entry> {
        fit.fitted
            .iter()
            .map(|p| (p.name.clone(), p.value, p.ci_low, p.ci_high))
            .chain(
                fit.combinations
                    .iter()
                    .map(|c| (c.label.clone(), c.value, c.ci_low, c.ci_high)),
            )
            .collect()
    };
    let mut widened = vec![];
    for (name, value, lo, hi) in entries(&model.fit) {
        let mut w = Widened {
            name: name.clone(),
            value,
            ci_low: lo,
            ci_high: hi,
            widened_low: lo,
            widened_high: hi,
            by_law: vec![],
            disagree: false,
        };
        let mut members: Vec<Entry> = vec![];
        for f in &set {
            if let Some(e) = entries(&f.fit).into_iter().find(|e| e.0 == name) {
                w.by_law.push((f.law, e.1));
                if e.2.is_finite() && e.3.is_finite() {
                    w.widened_low = w.widened_low.min(e.2).min(e.1);
                    w.widened_high = w.widened_high.max(e.3).max(e.1);
                }
                if f.equally_good {
                    members.push(e);
                }
            }
        }
        // One law's value outside another's interval (a NaN end counts as outside).
        let inside = |v: f64, e: &Entry| e.2 <= v && v <= e.3;
        w.disagree = members
            .iter()
            .any(|a| members.iter().any(|b| !inside(a.1, b) || !inside(b.1, a)));
        widened.push(w);
    }
    let mut findings = vec![];
    let pref = fits.iter().find(|f| f.law == preferred).expect("fitted");
    let rejected = !model.equally_good;
    if rejected {
        findings.push(format!(
            "the curve prefers the {} law ({}) to the model's by {:.1} in BIC (margin {BIC_MARGIN}): the model's law does not describe this valve's overlap flow, and its values are biased; the widened intervals cover both",
            preferred.name(),
            preferred.description(),
            model.delta_bic
        ));
    }
    let disagreeing: Vec<&str> = widened
        .iter()
        .filter(|w| w.disagree)
        .map(|w| w.name.as_str())
        .collect();
    if !disagreeing.is_empty() {
        findings.push(format!(
            "laws that fit equally well ({}) give values outside each other's intervals for {}: the curve does not determine the law, and these values depend on it; use the widened intervals",
            set.iter()
                .filter(|f| f.equally_good)
                .map(|f| f.law.name())
                .collect::<Vec<_>>()
                .join(", "),
            disagreeing.join(", ")
        ));
    }
    let none_fits = pref.fit.lack_of_fit;
    if none_fits {
        findings.push(format!(
            "no candidate law follows the curve: even the preferred {} law lacks fit (see its warnings); the values and every interval are conditional on laws the curve rejects",
            preferred.name()
        ));
    }
    let law_in_doubt = rejected || !disagreeing.is_empty() || none_fits;
    if !law_in_doubt {
        let others: Vec<String> = fits
            .iter()
            .filter(|f| f.law != preferred)
            .map(|f| format!("{} {:+.1}", f.law.name(), f.delta_bic))
            .collect();
        findings.push(format!(
            "the curve prefers the {} law (BIC of the others: {}); the laws within the margin agree within their intervals",
            preferred.name(),
            others.join(", ")
        ));
    }
    Ok(LawComparison {
        criterion: "BIC",
        margin: BIC_MARGIN,
        model_law,
        preferred,
        fits,
        failed,
        widened,
        law_in_doubt,
        findings,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn metering() -> Metering {
        let p = Parameters::default();
        let d = servovalve::params::check(&p).unwrap();
        Assembly::new(p, d, Layout::new(&p, false)).metering
    }

    #[test]
    fn every_law_is_continuous_at_null_and_falls_with_the_overlap() {
        // model.md: the flow continuous at x_i = 0 at every pressure drop; each law's
        // metering flow monotonic in the opening. Laminar (1 bar) and far turbulent (210 bar).
        let m = metering();
        for law in OverlapLaw::ALL {
            for dp in [1e5, 210e5] {
                let (below, above) = (law.flow(&m, -1e-12, dp), law.flow(&m, 1e-12, dp));
                assert!(
                    (below / above - 1.0).abs() < 1e-5,
                    "{law:?} at {dp} Pa: {below} vs {above}"
                );
                let mut last = f64::INFINITY;
                for k in 0..200 {
                    let q = law.flow(&m, -(k as f64) * 0.05e-6, dp);
                    assert!(q <= last * (1.0 + 1e-12) && q > 0.0, "{law:?} {dp} {k}");
                    last = q;
                }
                // Odd in the drop.
                assert_eq!(law.flow(&m, -1e-6, -dp), -law.flow(&m, -1e-6, dp));
            }
        }
    }

    #[test]
    fn the_laws_differ_where_the_overlap_is_turbulent_and_agree_where_it_is_laminar() {
        let m = metering();
        let q = |law: OverlapLaw, x: f64, dp: f64| law.flow(&m, x, dp);
        // Laminar (1 bar, deep overlap): all three within 1 %.
        let base = q(OverlapLaw::ConstantCap, -5e-6, 1e5);
        for law in OverlapLaw::ALL {
            assert!((q(law, -5e-6, 1e5) / base - 1.0).abs() < 0.01, "{law:?}");
        }
        // Turbulent (210 bar, just overlapped): the constant cap holds the initial
        // opening's turbulent flow, the scaled one less, the smooth one less again than
        // min(laminar, turbulent) (by 1/sqrt(1 + 1/r^2)).
        let (c, sc, sm) = (
            q(OverlapLaw::ConstantCap, -0.2e-6, 210e5),
            q(OverlapLaw::ScaledCap, -0.2e-6, 210e5),
            q(OverlapLaw::SmoothTransition, -0.2e-6, 210e5),
        );
        let turb = m.C_d_inf * m.w * m.d_0 * (2.0 * 210e5 / m.rho).sqrt();
        assert!((c / turb - 1.0).abs() < 1e-12, "{c} vs {turb}");
        assert!(sc < 0.99 * c && sm < 0.95 * c, "{c} {sc} {sm}");
    }
}
