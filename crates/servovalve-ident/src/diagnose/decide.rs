//! The decision (issue 17, item 7): from the ranked fits, what the criterion says
//! ([`decide`]: no effect, named, ambiguous), the look-alikes ordered by the held-out part
//! ([`rank`]), and the held-out check of the named effect ([`confirm_on_held_out`]). Typed:
//! a [`Decision`] holds a [`Ruling`] over [`Hypothesis`] values; the boundary's
//! [`Verdict`] spells them as strings ([`Ruling::verdict`]).

use super::{
    describe_values, pairs, CandidateFit, DiagnoseOptions, Hypothesis, Remainder, Verdict,
};

/// The decision of the ranking: [`decide`], then the look-alikes ordered by how well they
/// predict the held-out part ([`order_by_held_out`]).
pub(super) fn rank(fits: &[CandidateFit], opts: &DiagnoseOptions) -> Decision {
    order_by_held_out(decide(fits, opts), fits, opts)
}

/// The held-out log score of a fit (lower is better): `sum (e^2 / (s^2 + v) + ln(s^2 + v))`
/// over its weighted held-out errors `e`, with `v` its predictive variance there
/// ([`CandidateFit::held_sd`]) and `s^2` its training residuals' variance (the noise it
/// implies); None without predictive variances.
pub(super) fn log_score(f: &CandidateFit, opts: &DiagnoseOptions) -> Option<f64> {
    if f.held_sd.is_empty() || f.held_sd.len() != f.held_out.len() {
        return None;
    }
    let n = f.train_residuals.len();
    let s2 = f.ssr / n.saturating_sub(f.parameters.len()).max(1) as f64;
    let term = |e: f64, sd: f64| {
        let v = s2 + sd * sd;
        e * e / v + v.ln()
    };
    Some(
        f.held_out
            .iter()
            .zip(&f.held_sd)
            .map(|(e, (sg, sp))| {
                term(e.gain_error_dB, *sg)
                    + term(e.phase_error_deg / opts.deg_per_db, sp / opts.deg_per_db)
            })
            .sum(),
    )
}

/// Weighted held-out RMS of a fit (dB, with the phase in units of `deg_per_db`).
pub(super) fn held_score(f: &CandidateFit, deg_per_db: f64) -> f64 {
    (f.held_rms_dB.powi(2) + (f.held_rms_deg / deg_per_db).powi(2)).sqrt()
}

/// What the ranking, the held-out check and the adequacy test conclude, typed: the
/// boundary's [`Verdict`] spells its hypotheses as strings ([`Ruling::verdict`]).
#[derive(Debug, Clone, PartialEq)]
pub(super) enum Ruling {
    NoEffect,
    Named(Hypothesis),
    /// Best first.
    Ambiguous(Vec<Hypothesis>),
    WorseOnHeldOut(Hypothesis),
    /// The model judged (the extended model) and what it leaves.
    PartlyExplained(Box<Remainder>),
}

impl Ruling {
    /// The hypothesis the ruling rests on: the named one, the best of the look-alikes, else
    /// the base model.
    pub(super) fn pick(&self) -> Hypothesis {
        match self {
            Ruling::Named(h) => *h,
            Ruling::Ambiguous(hs) => hs[0],
            _ => Hypothesis::Base,
        }
    }

    /// The extended model: the pick, the judged model of "partly explained", the base model
    /// for "no effect" and "worse on held-out".
    pub(super) fn extended(&self) -> Hypothesis {
        match self {
            Ruling::PartlyExplained(r) => r.model,
            r => r.pick(),
        }
    }

    /// The verdict as the boundary spells it.
    pub(super) fn verdict(self) -> Verdict {
        match self {
            Ruling::NoEffect => Verdict::NoEffect,
            Ruling::Named(h) => Verdict::Named(h.to_string()),
            Ruling::Ambiguous(hs) => Verdict::Ambiguous(hs.iter().map(|h| h.to_string()).collect()),
            Ruling::WorseOnHeldOut(h) => Verdict::WorseOnHeldOut(h.to_string()),
            Ruling::PartlyExplained(r) => Verdict::PartlyExplained(r),
        }
    }

    /// The verdict's kind as in the JSON.
    pub(super) fn kind(&self) -> &'static str {
        match self {
            Ruling::NoEffect => "no_effect",
            Ruling::Named(_) => "named",
            Ruling::Ambiguous(_) => "ambiguous",
            Ruling::WorseOnHeldOut(_) => "worse_on_held_out",
            Ruling::PartlyExplained(_) => "partly_explained",
        }
    }
}

/// A decision: the ruling, its explanation, the test that would separate look-alikes.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct Decision {
    pub ruling: Ruling,
    pub explanation: String,
    pub separating_test: Option<String>,
}

impl Decision {
    pub(super) fn new(
        ruling: Ruling,
        explanation: String,
        separating_test: Option<String>,
    ) -> Self {
        Decision {
            ruling,
            explanation,
            separating_test,
        }
    }
}

/// The fit of hypothesis `h` among `fits`.
pub(super) fn fit_of(fits: &[CandidateFit], h: Hypothesis) -> Option<&CandidateFit> {
    fits.iter().find(|f| f.id == h)
}

/// The base model's fit among `fits` (always kept).
pub(super) fn base_fit(fits: &[CandidateFit]) -> &CandidateFit {
    fit_of(fits, Hypothesis::Base).expect("base is kept")
}

/// Look-alikes the training part cannot tell apart (an ambiguous verdict) are ordered by how
/// well they predict the held-out part, which is what their separating test looks at when the
/// held-out part is the band above the training band (or another amplitude); the extended
/// model is the best of them there, and the explanation says that this choice was made on
/// the held-out part (so that part no longer measures the chosen model independently).
pub(super) fn order_by_held_out(
    decided: Decision,
    fits: &[CandidateFit],
    opts: &DiagnoseOptions,
) -> Decision {
    let Ruling::Ambiguous(ids) = &decided.ruling else {
        return decided;
    };
    let score =
        |id: Hypothesis| fit_of(fits, id).map_or(f64::INFINITY, |f| held_score(f, opts.deg_per_db));
    let mut ordered = ids.clone();
    ordered.sort_by(|a, b| score(*a).total_cmp(&score(*b)));
    let rms = |id: Hypothesis| {
        fit_of(fits, id).map_or(String::new(), |f| {
            format!("{id} {:.3} dB / {:.2} deg", f.held_rms_dB, f.held_rms_deg)
        })
    };
    let why = format!(
        "{}; on the held-out part they predict RMS {}: the extended model uses {}, chosen on the held-out part among the look-alikes (its held-out errors below are therefore not an independent check)",
        decided.explanation,
        ordered.iter().map(|i| rms(*i)).collect::<Vec<_>>().join(", "),
        ordered[0]
    );
    Decision::new(Ruling::Ambiguous(ordered), why, decided.separating_test)
}

/// A named (or ambiguous-best) effect whose extended model predicts the held-out part worse
/// than the base model is not the cause: the verdict says so and keeps the base model.
pub(super) fn confirm_on_held_out(
    decided: Decision,
    fits: &[CandidateFit],
    opts: &DiagnoseOptions,
) -> Decision {
    let id = match &decided.ruling {
        Ruling::Named(_) | Ruling::Ambiguous(_) => decided.ruling.pick(),
        _ => return decided,
    };
    let base = base_fit(fits);
    let Some(ext) = fit_of(fits, id) else {
        return decided;
    };
    let (b, e) = (
        held_score(base, opts.deg_per_db),
        held_score(ext, opts.deg_per_db),
    );
    // A NaN score must not count as worse (the decision stays), which `e <= b` would not do.
    #[allow(clippy::neg_cmp_op_on_partial_ord)]
    if !(e > b) {
        return decided;
    }
    // Worse by RMS; but where the extension's own prediction is uncertain (a point that
    // hangs on a parameter the training part determines loosely) its errors count less:
    // the log score with each model's predictive variance decides.
    if let (Some(lb), Some(le)) = (log_score(base, opts), log_score(ext, opts)) {
        if le < lb {
            let mut d = decided;
            d.explanation += &format!(
                "; its held-out RMS is worse than the base model's ({:.3} dB / {:.2} deg against {:.3} dB / {:.2} deg), but only where its own prediction is uncertain: with each model's predictive uncertainty it predicts the held-out part better (log score {le:.1} against {lb:.1})",
                ext.held_rms_dB, ext.held_rms_deg, base.held_rms_dB, base.held_rms_deg
            );
            return d;
        }
    }
    Decision::new(
        Ruling::WorseOnHeldOut(id),
        format!(
            "{id} fits the training part best ({}), but the extended model predicts the held-out part WORSE than the base model (RMS {:.3} dB / {:.2} deg against {:.3} dB / {:.2} deg): it is not named as the cause and the base model is kept; the training gain came from the effect absorbing something the candidates do not describe (a base parameter off, or another effect)",
            decided.explanation, ext.held_rms_dB, ext.held_rms_deg, base.held_rms_dB, base.held_rms_deg
        ),
        decided.separating_test,
    )
}

/// The decision from the ranked fits (best first): the ruling, its explanation and the
/// separating test.
pub(super) fn decide(fits: &[CandidateFit], opts: &DiagnoseOptions) -> Decision {
    let name = opts.criterion.name();
    let base = base_fit(fits);
    // An effect at a token value does not count, nor a pair that does not beat each of its
    // members by the margin (`pairs::eligible`).
    let effects: Vec<&CandidateFit> = fits
        .iter()
        .filter(|f| !f.id.is_base() && pairs::eligible(f, fits, opts.margin))
        .collect();
    let token: Vec<String> = fits
        .iter()
        .filter(|f| {
            pairs::single(f).is_some()
                && f.criterion <= base.criterion - opts.margin
                && !pairs::eligible(f, fits, opts.margin)
        })
        .map(|f| f.id.to_string())
        .collect();
    let token = if token.is_empty() {
        String::new()
    } else {
        format!(
            "; {} {} the fit only at a token value (beyond the weak value: absorbing what the calibrated base leaves, not a cause; not counted)",
            token.join(", "),
            if token.len() == 1 { "improves" } else { "improve" }
        )
    };
    let Some(best) = effects
        .first()
        .filter(|b| b.criterion <= base.criterion - opts.margin)
    else {
        let by = effects
            .first()
            .map(|b| {
                format!(
                    " (best candidate {}: {name} {:+.1} against the base)",
                    b.id,
                    b.criterion - base.criterion
                )
            })
            .unwrap_or_default();
        return Decision::new(
            Ruling::NoEffect,
            format!("no effect needed: no candidate improves the {name} of the base model by the margin {}{by}{token}", opts.margin),
            None,
        );
    };
    let close: Vec<&&CandidateFit> = effects[1..]
        .iter()
        .filter(|f| {
            f.criterion < best.criterion + opts.margin
                && f.criterion <= base.criterion - opts.margin
        })
        .collect();
    if close.is_empty() {
        let runner = effects
            .get(1)
            .map(|r| {
                format!(
                    " and the runner-up {} by {:.1}",
                    r.id,
                    r.criterion - best.criterion
                )
            })
            .unwrap_or_default();
        let d = best.id.description();
        return Decision::new(
            Ruling::Named(best.id),
            format!(
                "the cause is {} ({d}): {}; it beats the base model by {:.1} in {name}{runner}{token}",
                best.id,
                describe_values(best),
                base.criterion - best.criterion
            ),
            None,
        );
    }
    let mut ids = vec![best.id];
    ids.extend(close.iter().map(|f| f.id));
    let test = best.id.separating_test(Some(close[0].id)).to_string();
    Decision::new(
        Ruling::Ambiguous(ids.clone()),
        format!(
            "{} explain the data equally well (within {} in {name}; best {}: {}){token}",
            ids.iter()
                .map(|h| h.to_string())
                .collect::<Vec<_>>()
                .join(" and "),
            opts.margin,
            best.id,
            describe_values(best),
        ),
        Some(test),
    )
}
