//! Whether a verdict's model is good enough to be called the cause (issue 17, item 1): the
//! criterion, in one place.
//!
//! The ranking only compares hypotheses with each other; the best of a catalogue that does
//! not hold the cause still wins it. So the model a verdict rests on (the named effect's, or
//! the base model's for "no effect needed") must also fit, judged against the noise the
//! diagnosis assumes for a bench ([`NOISE`] per weighted residual: 0.05 dB, or 0.5 deg at
//! 10 deg per dB; the data carry no noise level of their own):
//!
//! - **training band:** its weighted residuals' standard deviation `s = sqrt(SSR / (n - k))`
//!   at most [`FIT_RATIO`] times the noise;
//! - **held-out band:** its held-out errors, each standardised by its predictive
//!   uncertainty `sqrt(NOISE^2 + v)` (`v` the variance of the model's prediction there from
//!   its parameters' covariance, taken at the noise level: `v` scaled by `NOISE^2 / s^2`,
//!   so that a misfit does not widen its own tolerance), have an RMS of at most
//!   [`FIT_RATIO`].
//!
//! Why twice the noise: the bench's noise is known to a factor only (0.3 against 0.5 deg
//! in the project's own figures), and the mean of `n` squared standard-normal residuals
//! exceeds 4 with a probability below 1e-4 for `n >= 8` (chi-square), so a ratio above 2 is
//! model error, not bad luck, while a bench up to twice as noisy as assumed still passes.
//!
//! A verdict whose model fails either test is "partly explained" ([`super::Verdict::
//! PartlyExplained`]): what remains (RMS on both bands), where (the band of the points beyond
//! [`POINT_SIGMAS`] standard deviations), at which amplitude (the worst one), and which
//! candidates came closest.

pub use super::tuning::{CLOSEST, FIT_RATIO, NOISE, POINT_SIGMAS};
use super::{rms, CandidateFit, Hypothesis, Point, PointError};

/// A candidate that came close, with what it leaves.
#[allow(non_snake_case)]
#[derive(Debug, Clone, PartialEq)]
pub struct Closest {
    pub id: Hypothesis,
    /// Its criterion against the calibrated base model (negative: better).
    pub vs_base: f64,
    pub train_rms_dB: f64,
    pub train_rms_deg: f64,
    pub held_rms_dB: f64,
    pub held_rms_deg: f64,
}

/// What the verdict's model leaves unexplained.
#[allow(non_snake_case)]
#[derive(Debug, Clone, PartialEq)]
pub struct Remainder {
    /// The model judged ("base", an effect or a pair): the extended model.
    pub model: Hypothesis,
    /// The verdict the ranking alone gave ("no_effect", "named", "ambiguous",
    /// "worse_on_held_out").
    pub ranking_verdict: String,
    pub train_rms_dB: f64,
    pub train_rms_deg: f64,
    pub held_rms_dB: f64,
    pub held_rms_deg: f64,
    /// Training residual scatter over the noise, and the held-out errors' RMS over their
    /// predictive uncertainty (each fits at most [`FIT_RATIO`]).
    pub train_ratio: f64,
    pub held_ratio: f64,
    /// The frequencies (Hz) between which the points beyond [`POINT_SIGMAS`] lie (both
    /// bands); None when no single point is beyond (a misfit spread thinly).
    pub band_Hz: Option<(f64, f64)>,
    /// The amplitude (%) with the largest RMS error (both bands), and that RMS (dB, deg).
    pub worst_amplitude_pct: f64,
    pub worst_amplitude_rms_dB: f64,
    pub worst_amplitude_rms_deg: f64,
    /// The single worst point (largest standardised error).
    pub worst_point: PointError,
    /// The candidates closest to explaining the data (best criterion first, at most
    /// [`CLOSEST`]; effects and pairs, not the base model).
    pub closest: Vec<Closest>,
}

/// The training residual scatter of `f` over the noise: `sqrt(SSR / (n - k)) / NOISE`.
pub fn train_ratio(f: &CandidateFit) -> f64 {
    let n = f.train_residuals.len();
    (f.ssr / n.saturating_sub(f.parameters.len()).max(1) as f64).sqrt() / NOISE
}

/// Each held-out residual of `f` standardised (gain, phase in units of `deg_per_db`), by its
/// predictive uncertainty at the noise level (see the module docs; without predictive
/// variances, by the noise alone).
fn held_standardised(f: &CandidateFit, deg_per_db: f64) -> Vec<(f64, f64)> {
    let ratio = train_ratio(f).max(1e-12);
    f.held_out
        .iter()
        .enumerate()
        .map(|(i, e)| {
            let (sg, sp) = f.held_sd.get(i).copied().unwrap_or((0.0, 0.0));
            // The prediction's sd at the noise level: scaled by NOISE / s.
            let z = |err: f64, sd: f64| {
                let sd = sd / ratio;
                err / (NOISE * NOISE + sd * sd).sqrt()
            };
            (
                z(e.gain_error_dB, sg),
                z(e.phase_error_deg / deg_per_db, sp / deg_per_db),
            )
        })
        .collect()
}

/// The held-out errors' RMS over their predictive uncertainty.
pub fn held_ratio(f: &CandidateFit, deg_per_db: f64) -> f64 {
    rms(held_standardised(f, deg_per_db)
        .into_iter()
        .flat_map(|(g, p)| [g, p]))
}

/// Whether `f` fits both bands (see the module docs).
pub fn fits(f: &CandidateFit, deg_per_db: f64) -> bool {
    let h = held_ratio(f, deg_per_db);
    train_ratio(f) <= FIT_RATIO && (h.is_nan() || h <= FIT_RATIO)
}

/// What `f` (fitted to the training points `train`) leaves, or None when it fits; `all`
/// the ranked fits (for the closest candidates), `ranking_verdict` what the ranking said.
pub fn remainder(
    f: &CandidateFit,
    train: &[Point],
    all: &[CandidateFit],
    deg_per_db: f64,
    ranking_verdict: &str,
) -> Option<Remainder> {
    if fits(f, deg_per_db) {
        return None;
    }
    // Every point's error (dB, deg) and its standardised size, both bands.
    let r = &f.train_residuals;
    let mut points: Vec<(PointError, f64)> = train
        .iter()
        .enumerate()
        .filter(|(i, _)| 2 * i + 1 < r.len())
        .map(|(i, p)| {
            let e = PointError {
                amplitude_pct: p.amplitude_pct,
                supply_Pa: p.supply_Pa,
                frequency_Hz: p.meas.frequency_Hz,
                gain_error_dB: r[2 * i],
                phase_error_deg: r[2 * i + 1] * deg_per_db,
            };
            (e, r[2 * i].abs().max(r[2 * i + 1].abs()) / NOISE)
        })
        .collect();
    points.extend(
        f.held_out
            .iter()
            .zip(held_standardised(f, deg_per_db))
            .map(|(e, (g, p))| (*e, g.abs().max(p.abs()))),
    );
    let beyond: Vec<f64> = points
        .iter()
        .filter(|(_, z)| *z > POINT_SIGMAS)
        .map(|(e, _)| e.frequency_Hz)
        .collect();
    let band_Hz = (!beyond.is_empty()).then(|| {
        (
            beyond.iter().copied().fold(f64::INFINITY, f64::min),
            beyond.iter().copied().fold(0.0, f64::max),
        )
    });
    let mut amps: Vec<f64> = points.iter().map(|(e, _)| e.amplitude_pct).collect();
    amps.sort_by(f64::total_cmp);
    amps.dedup();
    let at = |a: f64| {
        let sel = || points.iter().filter(move |(e, _)| e.amplitude_pct == a);
        (
            rms(sel().map(|(e, _)| e.gain_error_dB)),
            rms(sel().map(|(e, _)| e.phase_error_deg)),
        )
    };
    let weighted = |(g, p): (f64, f64)| g * g + (p / deg_per_db).powi(2);
    let worst_amp = amps
        .iter()
        .copied()
        .max_by(|a, b| weighted(at(*a)).total_cmp(&weighted(at(*b))))
        .unwrap_or(f64::NAN);
    let (wg, wp) = at(worst_amp);
    let worst_point = points
        .iter()
        .max_by(|a, b| a.1.total_cmp(&b.1))
        .map(|(e, _)| *e)?;
    let base = all.iter().find(|c| c.id.is_base()).map(|b| b.criterion);
    let closest = all
        .iter()
        .filter(|c| !c.id.is_base())
        .take(CLOSEST)
        .map(|c| Closest {
            id: c.id,
            vs_base: base.map_or(f64::NAN, |b| c.criterion - b),
            train_rms_dB: c.train_rms_dB,
            train_rms_deg: c.train_rms_deg,
            held_rms_dB: c.held_rms_dB,
            held_rms_deg: c.held_rms_deg,
        })
        .collect();
    Some(Remainder {
        model: f.id,
        ranking_verdict: ranking_verdict.to_string(),
        train_rms_dB: f.train_rms_dB,
        train_rms_deg: f.train_rms_deg,
        held_rms_dB: f.held_rms_dB,
        held_rms_deg: f.held_rms_deg,
        train_ratio: train_ratio(f),
        held_ratio: held_ratio(f, deg_per_db),
        band_Hz,
        worst_amplitude_pct: worst_amp,
        worst_amplitude_rms_dB: wg,
        worst_amplitude_rms_deg: wp,
        worst_point,
        closest,
    })
}

/// The remainder in words (one sentence, no trailing period).
pub fn text(r: &Remainder) -> String {
    let model = if r.model.is_base() {
        "the calibrated base model".to_string()
    } else {
        format!("the best catalogue model ({})", r.model)
    };
    let band = r.band_Hz.map_or(
        "spread over the band (no single point beyond 3 sd)".to_string(),
        |(lo, hi)| format!("largest between {lo:.0} and {hi:.0} Hz"),
    );
    let closest = r
        .closest
        .iter()
        .map(|c| {
            format!(
                "{} ({:+.1} against the base; train {:.2} dB / {:.1} deg, held-out {:.2} dB / {:.1} deg)",
                c.id, c.vs_base, c.train_rms_dB, c.train_rms_deg, c.held_rms_dB, c.held_rms_deg
            )
        })
        .collect::<Vec<_>>()
        .join(", ");
    format!(
        "partly explained: {model} does not fit to the noise: it leaves RMS {:.3} dB / {:.2} deg on the training band ({:.1} x the noise) and {:.3} dB / {:.2} deg on the held-out band ({:.1} x its predictive uncertainty; each must be at most {FIT_RATIO}), {band}, worst at {} % (RMS {:.3} dB / {:.2} deg; worst point {:.0} Hz: {:+.2} dB / {:+.1} deg); no cause is named; closest candidates: {}",
        r.train_rms_dB,
        r.train_rms_deg,
        r.train_ratio,
        r.held_rms_dB,
        r.held_rms_deg,
        r.held_ratio,
        r.worst_amplitude_pct,
        r.worst_amplitude_rms_dB,
        r.worst_amplitude_rms_deg,
        r.worst_point.frequency_Hz,
        r.worst_point.gain_error_dB,
        r.worst_point.phase_error_deg,
        if closest.is_empty() { "none".to_string() } else { closest }
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::diagnose::tests::fit;

    fn with_residuals(id: &str, s: f64, held: &[(f64, f64)]) -> CandidateFit {
        let mut f = fit(id, 0.0);
        let n = 40;
        // Alternating +-s: a scatter s (with n - k in the denominator: slightly above).
        f.train_residuals = nalgebra::DVector::from_fn(n, |i, _| if i % 2 == 0 { s } else { -s });
        f.ssr = f.train_residuals.norm_squared();
        f.parameters.clear();
        f.held_out = held
            .iter()
            .map(|&(g, p)| PointError {
                amplitude_pct: 10.0,
                supply_Pa: 211e5,
                frequency_Hz: 800.0,
                gain_error_dB: g,
                phase_error_deg: p,
            })
            .collect();
        f.held_sd = vec![];
        f
    }

    /// At the noise on both bands it fits; twice and a bit over the noise on either band
    /// it does not; a predictive uncertainty widens the held-out tolerance.
    #[test]
    fn the_criterion_is_the_noise_on_both_bands() {
        let ok = with_residuals("delay", NOISE, &[(NOISE, 10.0 * NOISE)]);
        assert!((train_ratio(&ok) - 1.0).abs() < 1e-12);
        assert!((held_ratio(&ok, 10.0) - 1.0).abs() < 1e-12);
        assert!(fits(&ok, 10.0));
        let train_off = with_residuals("delay", 2.1 * NOISE, &[(NOISE, 0.0)]);
        assert!(!fits(&train_off, 10.0));
        let held_off = with_residuals("delay", NOISE, &[(3.0 * NOISE, 30.0 * NOISE)]);
        assert!(!fits(&held_off, 10.0));
        // A predictive sd of sqrt(8) noise at the noise level: z = 3 / 3 = 1.
        let mut wide = held_off.clone();
        let sd = 8f64.sqrt() * NOISE;
        wide.held_sd = vec![(sd, 10.0 * sd)];
        assert!((held_ratio(&wide, 10.0) - 1.0).abs() < 1e-12);
        assert!(fits(&wide, 10.0));
    }
}
