//! Diagnosis of what the base model leaves out, from measured frequency responses
//! (`spec/effects.md`, workflow steps 4 to 6): `servovalve diagnose`.
//!
//! 1. **Split.** The data set's frequency-response points are split into a training part
//!    and a held-out part ([`Split`]): by default the training part is every point up to
//!    80 % of the measured band in log frequency and the rest is held out (extrapolation to
//!    higher frequencies, where the effects of `effects.md` grow); or up to a given
//!    frequency; or every amplitude but one, which is held out.
//! 2. **Fit.** Each candidate effect ([`EFFECTS`]) has its main parameter(s) fitted to the
//!    training part by Levenberg-Marquardt (the `levenberg-marquardt` crate), on a log scale
//!    `p = p_typ exp(theta)` clamped to the effect's bounds, from the best of a three-point
//!    scan (`p_typ / 4`, `p_typ`, `4 p_typ`). The residuals are the gain errors in dB and the
//!    phase errors in degrees divided by `deg_per_db` (default 10: 1 dB weighs as 10 deg,
//!    about the ratio of a bench's gain and phase noise). The Jacobian is by forward
//!    differences (0.03 in theta) at the start and at the optimum, by secant updates in
//!    between (see `diagnose/fit.rs`); a parameter pushed beyond its bound has a zero column (the
//!    model cannot follow it there). Before, the base model is calibrated (`diagnose/
//!    calibrate.rs`): the metering parameters on the leakage curve (if the data set has
//!    one), then the base parameters the data determine (an identifiability analysis of
//!    the sensitivities: not a fixed list) on the lower part of the training band, then
//!    on all of it; the "no effect" hypothesis is that calibrated base model. Each effect
//!    is fitted jointly with the calibrated base parameters, from the scan's start on the
//!    calibrated base (each effect needs base values of its own: a delay and a sensor
//!    filter alike in phase want different pilot gains); its first Jacobian takes the base
//!    parameters' columns from the calibration's and only the effect's from new
//!    differences. Every other parameter stays at the start set (the
//!    coil's driver at its defaults). The criterion counts the calibrated parameters in
//!    every hypothesis.
//! 3. **Pairs** (`diagnose/pairs.rs`). On the base parameters of the best single effect's
//!    joint fit, pairs of effects: the best single effect with each other one that beats the
//!    base model by the margin (a forward step), and every pair among the [`PAIR_POOL`] best; the best
//!    pair again jointly with the base parameters. The forward step's pairs are screened
//!    first by a score test (what the second effect, at the pair's starts, changes in the
//!    residuals outside the best fit's Jacobian): a pair predicted to gain nothing is not
//!    fitted, and listed as such ([`Diagnosis::pairs_not_fitted`]). A pair is named only
//!    when it beats each of its members by the margin.
//! 4. **Rank.** Each hypothesis, and the base model with no extra parameter, gets an
//!    information criterion on its weighted training residuals, with a noise variance of
//!    its own for each amplitude: `sum_a n_a ln(SSR_a / n_a) + c k` with `n_a` residuals at
//!    amplitude `a`, `k` fitted parameters and `c = ln n` (BIC, default) or 2 (AIC). (A
//!    gain at one amplitude, where hysteresis or friction shows, counts by its ratio there
//!    and is not drowned in the other amplitudes' misfit.) The fitted values get standard
//!    errors from `s^2 (J^T J)^-1`, `s^2 = SSR / (n - k)`, and intervals from the Student-t
//!    quantile (in theta, so the intervals are asymmetric), with `J` from new forward
//!    differences at the optimum: for the hypotheses within [`INTERVAL_MARGINS`] margins of
//!    the best (one batch; a hypothesis rejected by far is reported without them).
//! 5. **Verdict.** The best candidate is named when it beats the base model and the
//!    runner-up by `margin` (default 10, "very strong" on Kass and Raftery's scale); when
//!    the runner-up is within the margin, all within it are reported as explaining the
//!    training data equally well, with the test that would separate them
//!    ([`separating_test`]), ordered by how well they predict the held-out part (the
//!    separating test when that part is the band above or another amplitude): the extended
//!    model is the best of them there, and the verdict says that this choice used the
//!    held-out part. When nothing beats the base model by the margin, no effect is needed.
//!    Then the final estimates of the verdict's pick and of the base model: every base
//!    parameter that matters ([`MIN_SENSITIVITY`]) fitted with the effect, each under a
//!    prior of [`DiagnoseOptions::base_uncertainty`] (5 %) about its start-set value (the
//!    maximum a posteriori values; `fit::fit_with_prior`): the data determine some base
//!    parameters only together with an effect, and held at the start set they bias it
//!    (blind study, hysteresis of 3 % of i_max: w_h +27 % with K_m and K_t alone, +2.5 %
//!    with K_r and B_f under the prior). The ranking is not redone (each hypothesis keeps
//!    its criterion). An effect whose extended model (its final estimate) predicts the
//!    held-out part worse than the base model (its final estimate) is reported as such
//!    ([`Verdict::WorseOnHeldOut`]) and not named: worse in RMS and also in the log score
//!    that weighs each model's errors by its own predictive uncertainty there (an
//!    extension worse only at a point whose prediction hangs on a loosely determined
//!    parameter is kept, and the explanation says so).
//! 6. **Extend.** The extended model is the start set plus the final estimate of the chosen
//!    candidate; [`write_parameter_set`] writes the parameters that differ from the FMU's
//!    start values as JSON, CSV (`name,value,unit`) or an SSP parameter set (`.ssv`).
//! 7. **Gain.** Base and extended model are simulated on the held-out points: the errors
//!    per point and as RMS, before and after, in dB and degrees.
//!
//! Every simulation is a sine test of [`servovalve_bench::frf`] with the data set's supply and tank
//! pressures, run the fast way ([`SineTestConfig::fast`]: the command interpolated
//! linearly between communication points, the test started on the linearised model's
//! periodic orbit and run period by period until it repeats, solver tolerance 1e-4); it
//! gives the converged reference's answer within 1e-3 dB and 0.01 deg
//! (`tests/analysis_sine_fast.rs`, `tools/bench/sine_accuracy.sh`). They run in parallel
//! over (parameter set, point) with rayon, each test on its own, so the results do not
//! depend on the number of threads; the scans of all candidates form one batch, the fits
//! run side by side. `tools/bench/diagnose.sh` measures a 3-amplitude x 13-frequency
//! diagnosis and the shipped data set.
//!
//! `diagnose/fit.rs` holds the least-squares problem, `diagnose/output.rs` the JSON, the
//! summary and the parameter-set files.

mod adequacy;
mod calibrate;
mod catalogue;
mod consider;
mod design;
mod fit;
mod limits;
mod output;
mod pairs;
pub mod tuning;

pub use adequacy::{Closest, Remainder};
pub use calibrate::{BaseSensitivity, Calibration, BASE_CANDIDATES};
pub use catalogue::{
    effect, Effect, EffectId, EffectParameter, Hypothesis, LookAlike, TestKind, DEFAULT_CANDIDATES,
    EFFECTS,
};
pub use limits::DetectionLimit;
pub use pairs::{is_pair, members, pair_id};
use tuning::SCAN;
pub use tuning::{
    ADVICE_WIDTH, BASE_UNCERTAINTY, CALIBRATION_BAND, FIT_RATIO, INTERVAL_MARGINS, MIN_SENSITIVITY,
    NOISE, PAIR_POOL, PAIR_SCREEN,
};

use rayon::prelude::*;

pub use design::{DetectionGain, TestAdvice};
use fit::{fit_candidate, simulate, weighted, Coord, Scanned, Setup};
pub use output::{
    advice_text, calibration_text, differing, off_text, summary, to_json, write_parameter_set,
};
use servovalve::params::Parameters;
use servovalve::variables::by_name;
use servovalve_bench::frf::SineTestConfig;
use servovalve_data::data::{BodePoint, Dataset};

/// The test that would separate hypotheses `a` and `b` (spelled as in the JSON: an
/// effect, a pair `x+y`, or `*` for any other; for pairs, the test between the members they
/// do not share). The typed form is [`Hypothesis::separating_test`].
pub fn separating_test(a: &str, b: &str) -> String {
    let h = |s: &str| Hypothesis::parse(s).unwrap_or(Hypothesis::Base);
    let other = (b != "*").then(|| h(b));
    h(a).separating_test(other).to_string()
}

/// How the points are split into training and held-out parts.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Split {
    /// Train up to `f_min (f_max / f_min)^fraction` (the lower part of the log band).
    BandFraction(f64),
    /// Train up to this frequency (Hz), hold out above.
    TrainUpTo(f64),
    /// Hold out the response at this amplitude (%), train on the others.
    HoldOutAmplitude(f64),
}

impl Split {
    /// The highest training frequency (Hz) of a band measured from `lo` to `hi` Hz; None
    /// when the split is by amplitude (every frequency trains).
    pub fn train_up_to(&self, lo: f64, hi: f64) -> Option<f64> {
        match *self {
            Split::BandFraction(fr) => Some(lo * (hi / lo).powf(fr)),
            Split::TrainUpTo(f) => Some(f),
            Split::HoldOutAmplitude(_) => None,
        }
    }

    /// Whether frequency `f` lies in the training band ending at `up_to` (a relative
    /// 1e-9 slack: a log-spaced grid's point at the boundary trains).
    pub fn in_band(f: f64, up_to: f64) -> bool {
        f <= up_to * (1.0 + 1e-9)
    }
}

/// The information criterion.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Criterion {
    Aic,
    Bic,
}

impl Criterion {
    fn name(self) -> &'static str {
        match self {
            Criterion::Aic => "AIC",
            Criterion::Bic => "BIC",
        }
    }
    fn penalty(self, n: usize) -> f64 {
        match self {
            Criterion::Aic => 2.0,
            Criterion::Bic => (n as f64).ln(),
        }
    }
}

/// Settings of a diagnosis.
#[derive(Debug, Clone, PartialEq)]
pub struct DiagnoseOptions {
    pub split: Split,
    /// Effect ids to try (see [`EFFECTS`]).
    pub candidates: Vec<String>,
    /// Degrees of phase error that weigh as 1 dB of gain error.
    pub deg_per_db: f64,
    pub criterion: Criterion,
    /// Criterion difference that counts as clear.
    pub margin: f64,
    /// Levenberg-Marquardt patience: at most `patience (k + 1)` residual evaluations.
    pub patience: usize,
    /// Confidence level of the intervals.
    pub confidence: f64,
    /// Least settling and fitting periods of each sine test (on top of the 30 ms and 20 ms
    /// that [`SineTestConfig`] asks for).
    pub settle_cycles: usize,
    pub fit_cycles: usize,
    /// Calibrate the spool metering parameters on the data set's leakage curve first (if
    /// it has one), as `compare` does.
    pub use_leakage: bool,
    /// Pairs of effects: the best single effect with each other one that beats the base
    /// model by the margin, and every pair among this many best ones (0: no pairs); see `diagnose/pairs.rs`.
    pub pairs: usize,
    /// Relative uncertainty (1 sd) assumed for each base parameter that is not calibrated,
    /// for the extended model's intervals with the base's uncertainty (`diagnose/
    /// consider.rs`; 0: none).
    pub base_uncertainty: f64,
}

impl Default for DiagnoseOptions {
    fn default() -> Self {
        DiagnoseOptions {
            split: Split::BandFraction(tuning::TRAIN_FRACTION),
            candidates: DEFAULT_CANDIDATES.iter().map(|s| s.to_string()).collect(),
            deg_per_db: tuning::DEG_PER_DB,
            criterion: Criterion::Bic,
            margin: tuning::MARGIN,
            patience: tuning::PATIENCE,
            confidence: tuning::CONFIDENCE,
            settle_cycles: 1,
            fit_cycles: 1,
            use_leakage: true,
            pairs: PAIR_POOL,
            base_uncertainty: BASE_UNCERTAINTY,
        }
    }
}

/// Simulated minus measured at one point.
#[allow(non_snake_case)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PointError {
    pub amplitude_pct: f64,
    /// The supply pressure of the point's test (Pa, absolute).
    pub supply_Pa: f64,
    pub frequency_Hz: f64,
    pub gain_error_dB: f64,
    pub phase_error_deg: f64,
}

/// A fitted effect parameter.
#[derive(Debug, Clone, PartialEq)]
pub struct FittedParameter {
    pub name: String,
    pub unit: String,
    /// Where the fit started (after the scan); for a base parameter, its start-set value.
    pub start: f64,
    pub value: f64,
    /// Standard error (SI, linearised) and the confidence interval; `None` when the data do
    /// not determine the parameter (at a bound, or J^T J singular).
    pub sd: Option<f64>,
    pub ci: Option<(f64, f64)>,
    /// The interval that also includes the uncertainty of the base parameters not
    /// calibrated (`diagnose/consider.rs`; only for the extended model's fit, else None).
    pub ci_with_base: Option<(f64, f64)>,
    pub at_bound: bool,
}

/// One candidate (or the base model) fitted and scored.
#[allow(non_snake_case)]
#[derive(Debug, Clone, PartialEq)]
pub struct CandidateFit {
    /// The hypothesis (displayed as its effect's id, `a+b` for a pair, or "base").
    pub id: Hypothesis,
    pub parameters: Vec<FittedParameter>,
    /// Weighted sum of squares on the training part and the criterion.
    pub ssr: f64,
    pub criterion: f64,
    pub train_rms_dB: f64,
    pub train_rms_deg: f64,
    pub held_rms_dB: f64,
    pub held_rms_deg: f64,
    pub held_out: Vec<PointError>,
    pub evaluations: usize,
    pub termination: String,
    /// The start set with the fitted values.
    pub model: Parameters,
    /// The Jacobian of the weighted training residuals at the fit (columns: the fitted
    /// parameters' log coordinates), and the residuals there.
    pub jacobian: Option<nalgebra::DMatrix<f64>>,
    /// Whether the standard errors and intervals were computed: only for the hypotheses
    /// within [`INTERVAL_MARGINS`] margins of the best one (a sweep per parameter each);
    /// the others are rejected by far and have none.
    pub intervals: bool,
    pub train_residuals: nalgebra::DVector<f64>,
    /// The standard deviations (dB, deg) of the model's prediction at each held-out point
    /// from its parameters' covariance (final estimates only; else empty).
    pub held_sd: Vec<(f64, f64)>,
}

/// What the diagnosis concludes.
#[derive(Debug, Clone, PartialEq)]
pub enum Verdict {
    /// The base model is not beaten by the margin.
    NoEffect,
    /// This effect explains the data clearly better than the base and every other candidate.
    Named(String),
    /// These effects (best first) beat the base model but not each other by the margin.
    Ambiguous(Vec<String>),
    /// This effect fits the training part clearly best, but the extended model predicts the
    /// held-out part worse than the base model: it is not named as the cause (the training
    /// improvement is the effect absorbing something else), and the base model is kept.
    WorseOnHeldOut(String),
    /// The model the ranking picked (the named effect's, or the base model's for "no effect
    /// needed" or "worse on held-out") does not fit to the noise on the training band or
    /// does not predict the held-out band within its predictive uncertainty
    /// (`diagnose/adequacy.rs`): no cause is named; what remains, where, at which
    /// amplitude, and the candidates that came closest.
    PartlyExplained(Box<Remainder>),
}

impl Verdict {
    /// The verdict's kind as in the JSON ("no_effect", "named", ...).
    pub fn kind(&self) -> &'static str {
        match self {
            Verdict::NoEffect => "no_effect",
            Verdict::Named(_) => "named",
            Verdict::Ambiguous(_) => "ambiguous",
            Verdict::WorseOnHeldOut(_) => "worse_on_held_out",
            Verdict::PartlyExplained(_) => "partly_explained",
        }
    }
}

/// The held-out errors of base and extended model at one point.
#[allow(non_snake_case)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HeldOutPoint {
    pub amplitude_pct: f64,
    pub supply_Pa: f64,
    pub frequency_Hz: f64,
    pub base_gain_dB: f64,
    pub base_phase_deg: f64,
    pub extended_gain_dB: f64,
    pub extended_phase_deg: f64,
}

/// The candidates ranked on one amplitude's training points alone (amplitude-dependent
/// effects, hysteresis and friction, show at small amplitude and can be lost when all
/// amplitudes are pooled).
#[derive(Debug, Clone, PartialEq)]
pub struct AmplitudeRanking {
    pub amplitude_pct: f64,
    /// The best candidate on this amplitude ("base" if none beats it) and its criterion
    /// against the calibrated base model there (negative: better).
    pub best: String,
    pub vs_base: f64,
    pub runner_up: Option<String>,
}

/// The result of [`diagnose`].
#[allow(non_snake_case)]
#[derive(Debug, Clone, PartialEq)]
pub struct Diagnosis {
    pub data_name: String,
    pub synthetic: bool,
    pub warnings: Vec<String>,
    /// The split used, in words, and the sizes of both parts (points).
    pub split: String,
    pub n_train: usize,
    pub n_held: usize,
    pub criterion: Criterion,
    pub margin: f64,
    pub deg_per_db: f64,
    /// The relative uncertainty assumed for the uncalibrated base parameters.
    pub base_uncertainty: f64,
    /// Every candidate and the base model, best criterion first.
    pub candidates: Vec<CandidateFit>,
    /// Candidates the model could not run, with why.
    pub failed: Vec<(Hypothesis, String)>,
    /// Pairs of the best single effect not fitted because, to first order, the second
    /// effect is predicted not to improve the criterion at all (id, that predicted gain).
    pub pairs_not_fitted: Vec<(Hypothesis, f64)>,
    pub verdict: Verdict,
    /// The conclusion in one or two sentences.
    pub explanation: String,
    pub separating_test: Option<String>,
    /// Id of the extended model ("base" when no effect is needed).
    pub chosen: String,
    /// The extended model's parameters that differ from the FMU's start values.
    pub parameter_set: Vec<(String, f64)>,
    pub held_out: Vec<HeldOutPoint>,
    /// RMS held-out errors (dB, deg) of the base and the extended model.
    pub held_rms_base: (f64, f64),
    pub held_rms_extended: (f64, f64),
    /// The base model's calibration (identifiability, fitted base parameters, what is off).
    pub calibration: Calibration,
    /// The ranking on each amplitude's training points alone.
    pub per_amplitude: Vec<AmplitudeRanking>,
    /// A further test and the intervals it would give, when an effect parameter of the
    /// extended model is loosely determined (`diagnose/design.rs`).
    pub test_advice: Option<TestAdvice>,
    /// For every candidate effect, the smallest magnitude these data would have shown at
    /// the calibrated base (`diagnose/limits.rs`).
    pub detection_limits: Vec<DetectionLimit>,
    pub elapsed_s: f64,
}

impl Diagnosis {
    /// The candidate with this id (as in the JSON: "delay", "delay+sensor", "base").
    pub fn candidate(&self, id: &str) -> Option<&CandidateFit> {
        let h = Hypothesis::parse(id)?;
        self.candidates.iter().find(|c| c.id == h)
    }
}

/// Why a diagnosis could not be made.
#[derive(Debug, Clone, PartialEq)]
pub enum DiagnoseError {
    BadInput(String),
    Model(String),
}

impl std::fmt::Display for DiagnoseError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            DiagnoseError::BadInput(s) => write!(f, "{s}"),
            DiagnoseError::Model(s) => write!(f, "{s}"),
        }
    }
}

impl std::error::Error for DiagnoseError {}

/// A measured point and the supply pressure it was measured at (Pa, absolute).
#[allow(non_snake_case)]
#[derive(Debug, Clone, Copy)]
struct Point {
    amplitude_pct: f64,
    supply_Pa: f64,
    meas: BodePoint,
}

pub(super) fn criterion_of(c: Criterion, ssr: f64, n: usize, k: usize) -> f64 {
    n as f64 * (ssr.max(1e-300) / n as f64).ln() + c.penalty(n) * k as f64
}

pub(super) fn unit_of(name: &str) -> String {
    by_name(name)
        .and_then(|d| d.unit)
        .unwrap_or("1")
        .to_string()
}

pub(super) fn rms(v: impl Iterator<Item = f64>) -> f64 {
    let (s, n) = v.fold((0.0, 0usize), |(s, n), x| (s + x * x, n + 1));
    if n == 0 {
        f64::NAN
    } else {
        (s / n as f64).sqrt()
    }
}

/// Whether a point is in the training part.
type TrainRule = Box<dyn Fn(&Point) -> bool>;

/// Splits the data set's points; returns (training, held out, description).
fn split_points(
    ds: &Dataset,
    split: Split,
) -> Result<(Vec<Point>, Vec<Point>, String), DiagnoseError> {
    let bad = |s: String| Err(DiagnoseError::BadInput(s));
    let all: Vec<Point> = ds
        .frequency_response
        .iter()
        .flat_map(|r| {
            r.points.iter().map(|&meas| Point {
                amplitude_pct: r.amplitude_pct,
                supply_Pa: r.supply_Pa(ds),
                meas,
            })
        })
        .collect();
    if all.is_empty() {
        return bad(format!(
            "{}: the data set has no frequency response to diagnose",
            servovalve_data::files::shown_path(&ds.dir)
        ));
    }
    let (is_train, text): (TrainRule, String) = match split {
        Split::BandFraction(fr) => {
            if !(fr > 0.0 && fr < 1.0) {
                return bad(format!(
                    "the training fraction of the band must be in (0, 1), not {fr}"
                ));
            }
            let f = |p: &Point| p.meas.frequency_Hz;
            let lo = all.iter().map(f).fold(f64::INFINITY, f64::min);
            let hi = all.iter().map(f).fold(0.0, f64::max);
            let up_to = split.train_up_to(lo, hi).expect("a band split");
            (
                Box::new(move |p: &Point| Split::in_band(p.meas.frequency_Hz, up_to)),
                format!("training on frequencies up to {up_to:.4} Hz ({:.0} % of the measured band {lo} to {hi} Hz in log frequency), holding out the frequencies above", 100.0 * fr),
            )
        }
        Split::TrainUpTo(up_to) => {
            if !(up_to > 0.0 && up_to.is_finite()) {
                return bad(format!(
                    "the training band's upper frequency must be positive, not {up_to}"
                ));
            }
            (
                Box::new(move |p: &Point| Split::in_band(p.meas.frequency_Hz, up_to)),
                format!(
                    "training on frequencies up to {up_to} Hz, holding out the frequencies above"
                ),
            )
        }
        Split::HoldOutAmplitude(a) => {
            let amps: Vec<f64> = ds
                .frequency_response
                .iter()
                .map(|r| r.amplitude_pct)
                .collect();
            if !amps
                .iter()
                .any(|&x| (x - a).abs() <= 1e-9 * a.abs().max(1.0))
            {
                return bad(format!(
                    "no frequency response at {a} % to hold out (the data set has {})",
                    amps.iter()
                        .map(|x| format!("{x} %"))
                        .collect::<Vec<_>>()
                        .join(", ")
                ));
            }
            (
                Box::new(move |p: &Point| (p.amplitude_pct - a).abs() > 1e-9 * a.abs().max(1.0)),
                format!("training on every amplitude but {a} %, holding out the response at {a} %"),
            )
        }
    };
    let (train, held): (Vec<Point>, Vec<Point>) = all.into_iter().partition(|p| is_train(p));
    if held.is_empty() {
        return bad(format!("the split leaves nothing held out ({text})"));
    }
    if train.len() < 3 {
        return bad(format!(
            "the split leaves {} training point(s), too few to fit ({text})",
            train.len()
        ));
    }
    Ok((train, held, text))
}

/// Diagnoses which effect of `effects.md` the data set's frequency responses show, starting
/// from the base parameter set `start` (see the module docs).
pub fn diagnose(
    ds: &Dataset,
    start: &Parameters,
    opts: &DiagnoseOptions,
) -> Result<Diagnosis, DiagnoseError> {
    diagnose_with_log(ds, start, opts, &|_| {})
}

/// [`diagnose`] with progress lines.
pub fn diagnose_with_log(
    ds: &Dataset,
    start: &Parameters,
    opts: &DiagnoseOptions,
    log: &(dyn Fn(&str) + Sync),
) -> Result<Diagnosis, DiagnoseError> {
    let t0 = std::time::Instant::now();
    let effects = checked_effects(start, opts)?;
    let (train, held, split_text) = split_points(ds, opts.split)?;
    let setup = Setup {
        cfg: SineTestConfig {
            settle_cycles: opts.settle_cycles.max(1),
            fit_cycles: opts.fit_cycles.max(1),
            ..SineTestConfig::fast(ds.supply_pressure_Pa, ds.tank_pressure_Pa)
        },
        train: &train,
        deg_per_db: opts.deg_per_db,
    };
    log(&format!(
        "{split_text}: {} training, {} held-out points",
        train.len(),
        held.len()
    ));
    // The metering parameters from the leakage curve first, as `compare` does.
    let (start, leakage_calibrated) = if opts.use_leakage {
        let (p, changed, _) =
            crate::leakage::leakage_calibrated(ds, start, log).map_err(DiagnoseError::BadInput)?;
        (p, changed)
    } else {
        (*start, vec![])
    };
    let start = &start;
    log(&format!(
        "base calibration: {} sweeps of the training points for the sensitivities",
        1 + BASE_CANDIDATES.len()
    ));
    // The base parameters are calibrated on the lower part of the training band, where
    // the effects of effects.md (which grow with frequency) matter least, so that the
    // base does not absorb an effect; the effects are then fitted on the whole band.
    let cal_points = calibration_points(&train);
    let cal_setup = Setup {
        cfg: setup.cfg,
        train: &cal_points,
        deg_per_db: setup.deg_per_db,
    };
    let (mut calibration, base_coords) =
        calibrate::calibrate(&cal_setup, &setup, start, opts, log)?;
    calibration.leakage = leakage_calibrated;
    let calibrated = calibration.fit.model;
    let k_base = base_coords.len();
    log(&format!(
        "{:.1} s: scan, {} sweeps of the training points",
        t0.elapsed().as_secs_f64(),
        SCAN.len() * effects.len()
    ));
    let (scanned, mut failed, scan_runs) = scan(&setup, &calibrated, &effects, opts);
    let detection_limits =
        limits::detection_limits(&scan_runs, &calibration.fit, opts.criterion, opts.margin);
    log(&format!(
        "{:.1} s: fitting {} candidates",
        t0.elapsed().as_secs_f64(),
        scanned.len()
    ));
    // Progress of the fits, with an ETA from the candidates done so far (their work is
    // not known ahead, only bounded by the patience).
    let fitting = servovalve_bench::progress::Progress::with_terminal(
        "fits",
        "candidates",
        scanned.len(),
        false,
    );
    let (t_fit, done) = (
        std::time::Instant::now(),
        std::sync::atomic::AtomicUsize::new(0),
    );
    // Each effect jointly with the calibrated base parameters, from the scan's start and
    // the calibration: the calibrated base may have absorbed part of an effect (on the
    // lower band a lag looks like a lower pilot gain), and each effect needs base values
    // of its own (a delay and a sensor filter that look alike in phase want different
    // pilot gains).
    let mut scanned: Vec<Scanned> = scanned
        .into_iter()
        .map(|s| with_base(&base_coords, &calibration.fit, s))
        .collect();
    fit::seed_jacobians(
        &setup,
        start,
        &mut scanned,
        calibration.fit.jacobian.as_ref(),
    );
    let mut fits: Vec<CandidateFit> = scanned
        .par_iter()
        .map(|s| {
            let mut f = fit_candidate(&setup, start, s, opts, 0, false);
            calibrate::set_start_values(&mut f, start);
            let k = done.fetch_add(1, std::sync::atomic::Ordering::SeqCst) + 1;
            log(&fitting.text(k, t_fit.elapsed()));
            f
        })
        .collect();
    fits.sort_by(|a, b| a.criterion.total_cmp(&b.criterion));
    // Pairs, on the base parameters of the best single effect's (joint) fit: the
    // calibrated base may have absorbed part of an effect.
    // (No single effect could be fitted at all when every scan failed: then no pairs.)
    let mut pairs_skipped = vec![];
    if opts.pairs > 0 {
        // The best single effect's intervals now: its Jacobian screens its pairs.
        if let Some(best) = fits.first_mut() {
            let coords = coords_of_fit(best, &base_coords);
            fit::add_intervals(
                &setup,
                opts,
                coords.map(|c| (best, c.0, c.1)).into_iter().collect(),
            );
        }
    }
    if let Some(best_single) = fits.first().cloned().filter(|_| opts.pairs > 0) {
        let pair_base = base_of(&best_single, &calibrated);
        let (pair_runs, skipped) =
            pairs::pair_starts(&setup, &pair_base, &fits, calibration.fit.criterion, opts);
        if !skipped.is_empty() {
            log(&format!(
                "{:.1} s: pairs not fitted, predicted to gain nothing over {}: {}",
                t0.elapsed().as_secs_f64(),
                best_single.id,
                skipped
                    .iter()
                    .map(|(id, g)| format!("{id} ({g:+.1})"))
                    .collect::<Vec<_>>()
                    .join(", ")
            ));
        }
        pairs_skipped = skipped;
        if !pair_runs.is_empty() {
            log(&format!(
                "{:.1} s: fitting {} pairs ({})",
                t0.elapsed().as_secs_f64(),
                pair_runs.len(),
                pair_runs
                    .iter()
                    .map(|s| s.id.to_string())
                    .collect::<Vec<_>>()
                    .join(", ")
            ));
            let pair_fits: Vec<CandidateFit> = pair_runs
                .par_iter()
                .map(|s| {
                    let mut f = fit_candidate(&setup, &pair_base, s, opts, k_base, false);
                    calibrate::set_start_values(&mut f, start);
                    f
                })
                .collect();
            fits.extend(pair_fits);
            fits.sort_by(|a, b| a.criterion.total_cmp(&b.criterion));
            // If a pair is the best hypothesis: the best PAIR_POOL pairs jointly with the base
            // parameters, and the best pair's look-alike (a member swapped for one of its
            // class), which the data cannot tell from it. On the best single effect's base
            // a pair can be handicapped (that base was bent to make up for the missing
            // member: with a 2 kHz band, the sensor filter's K_r at its bound left the
            // true delay+sensor 80 behind eddy+sensor, and 0.08 against 0.39 in SSR once
            // refitted with the base).
            if let Some(p) = fits.first().filter(|f| f.id.is_pair()).map(|f| f.id) {
                let top: Vec<Hypothesis> = fits
                    .iter()
                    .filter(|q| q.id.is_pair())
                    .take(PAIR_POOL)
                    .map(|q| q.id)
                    .collect();
                let joint: Vec<Scanned> = fits
                    .iter()
                    .filter(|q| top.contains(&q.id) || q.id.look_alike_pair(p))
                    .filter_map(|q| {
                        joint_from(&base_coords, &[q, &best_single, &calibration.fit], q.id)
                    })
                    .collect();
                refit_jointly(&setup, start, opts, &joint, &mut fits, k_base, &t0, log);
            }
        }
    }
    with_intervals(&setup, &base_coords, &mut fits, opts, &t0, log);
    fits.push(calibration.fit.clone());
    log(&format!(
        "{:.1} s: simulating the held-out points",
        t0.elapsed().as_secs_f64()
    ));
    score_held_out(&setup.cfg, &held, &mut fits, &mut failed)?;
    fits.sort_by(|a, b| a.criterion.total_cmp(&b.criterion));
    let decided = order_by_held_out(decide(&fits, opts), &fits, opts);
    // The final estimates of the hypothesis the verdict picks and of the base model, and
    // their held-out errors (the held-out test below compares those).
    let pick = decided.ruling.pick();
    let finals = final_estimates(
        &setup,
        start,
        &fits,
        &[pick, Hypothesis::Base],
        &calibration.sensitivities,
        opts,
        &t0,
        log,
    );
    let models: Vec<Parameters> = finals.iter().map(|f| f.0.model).collect();
    let mut final_coords = vec![];
    for ((mut g, coords), r) in finals.into_iter().zip(simulate(&setup.cfg, &models, &held)) {
        // A final estimate the model cannot run on the held-out points is not used.
        if let (Ok(errs), Some(i)) = (r, fits.iter().position(|f| f.id == g.id)) {
            set_held_out(&mut g, errs);
            final_coords.push((i, coords));
            fits[i] = g;
        }
    }
    // The predictive uncertainties on the held-out points of the pick and the base model:
    // the held-out test below weighs errors by them where the extension is worse in RMS,
    // and the verdict's model is judged against them (`diagnose/adequacy.rs`).
    for (i, coords) in &final_coords {
        fits[*i].held_sd = fit::predictive_sd(&setup, &fits[*i], coords, &held).unwrap_or_default();
    }
    let Decision {
        ruling,
        explanation,
        separating_test,
    } = confirm_on_held_out(decided, &fits, opts);
    // The model the verdict rests on must fit (the noise on the training band, its
    // predictive uncertainty on the held-out band); else the verdict is "partly explained".
    let judged = ruling.pick();
    let (ruling, mut explanation) = match fit_of(&fits, judged) {
        Some(f) => match adequacy::remainder(f, &train, &fits, opts.deg_per_db, ruling.kind()) {
            Some(r) => {
                let e = format!(
                    "{}; the ranking alone said: {explanation}",
                    adequacy::text(&r)
                );
                (Ruling::PartlyExplained(Box::new(r)), e)
            }
            None => {
                let e = format!(
                    "{explanation}; {} fits to the noise (training scatter {:.2} x the noise, held-out errors {:.2} x their predictive uncertainty; at most {FIT_RATIO} each)",
                    if judged.is_base() { "the calibrated base model" } else { "its extended model" },
                    adequacy::train_ratio(f),
                    adequacy::held_ratio(f, opts.deg_per_db)
                );
                (ruling, e)
            }
        },
        None => (ruling, explanation),
    };
    if let Some(f) = final_coords
        .iter()
        .map(|(i, _)| &fits[*i])
        .find(|f| f.id == pick)
    {
        explanation += &format!(
            "; {FINAL} of {} with every base parameter that matters under a {:.0} % prior about the start set: {}",
            f.id,
            100.0 * opts.base_uncertainty,
            describe_values(f)
        );
    }
    let chosen = ruling.extended();
    let chosen_at = fits.iter().position(|f| f.id == chosen);
    let chosen_coords =
        chosen_at.and_then(|i| chosen_coords(&fits[i], i, &final_coords, &base_coords));
    if let (Some(i), Some(coords)) = (chosen_at, &chosen_coords) {
        consider::add_base_uncertainty(&setup, &mut fits[i], coords, opts);
    }
    let test_advice = match (chosen_at, &chosen_coords) {
        (Some(i), Some(coords)) if !chosen.is_base() => {
            advice(&setup, &fits[i], coords, &train, &held)
        }
        _ => None,
    };
    // Every verdict that names no effect gets advice too (issue 17, item 4): look-alikes,
    // the test that tells them apart; else the test that lowers the loosest detection limit.
    let all_points: Vec<Point> = train.iter().chain(&held).copied().collect();
    let test_advice = match (&ruling, test_advice) {
        (_, Some(a)) => Some(a),
        (Ruling::Named(_), None) => None,
        (Ruling::Ambiguous(ids), None) => {
            let fit_of = |id: &Hypothesis| fit_of(&fits, *id);
            match (fit_of(&ids[0]), ids.get(1).and_then(fit_of)) {
                (Some(a), Some(b)) => design::advise_look_alikes(
                    &setup,
                    a,
                    b,
                    &all_points,
                    opts.criterion,
                    opts.margin,
                ),
                _ => None,
            }
        }
        (_, None) => chosen_at.and_then(|i| {
            design::advise_detection(
                &setup,
                &fits[i],
                &detection_limits,
                &all_points,
                opts.criterion,
                opts.margin,
            )
        }),
    };
    if let Some(a) = &test_advice {
        log(&format!(
            "{:.1} s: a further test: {}",
            t0.elapsed().as_secs_f64(),
            a.test
        ));
    }
    let base = base_fit(&fits);
    let ext = fit_of(&fits, chosen).expect("a fit");
    // What of the start set is off: in the chosen model's own fit of the base parameters
    // (a joint fit), else in the calibrated base it was fitted on.
    let joint = ext
        .parameters
        .iter()
        .any(|p| BASE_CANDIDATES.contains(&p.name.as_str()));
    let own = if joint { ext } else { &calibration.fit };
    calibration.off = calibrate::off_in(own, start, true);
    calibration.off_if_others_nominal = calibrate::off_in(own, start, false)
        .into_iter()
        .filter(|o| !calibration.off.iter().any(|p| p.0 == o.0))
        .collect();
    if !calibration.off.is_empty() {
        explanation += &format!(
            "; the start set is off in {} (calibrated; {}: {})",
            calibration
                .off
                .iter()
                .map(|o| o.0.as_str())
                .collect::<Vec<_>>()
                .join(", "),
            if opts.base_uncertainty > 0.0 {
                format!("{:.0} % intervals that include a {:.0} % uncertainty of each uncalibrated base parameter", 100.0 * opts.confidence, 100.0 * opts.base_uncertainty)
            } else {
                format!("{:.0} % intervals", 100.0 * opts.confidence)
            },
            output::off_list(&calibration.off)
        );
    }

    if !calibration.off_if_others_nominal.is_empty() {
        explanation += &format!(
            "; {} would be off if the uncalibrated base parameters were at their start values ({}), but with their assumed {:.0} % uncertainty it may stand in for one of them",
            calibration.off_if_others_nominal.iter().map(|o| o.0.as_str()).collect::<Vec<_>>().join(", "),
            output::off_list(&calibration.off_if_others_nominal),
            100.0 * opts.base_uncertainty
        );
    }

    let per_amplitude = rank_per_amplitude(&train, &fits, opts);
    if !matches!(ruling, Ruling::Named(_)) && !detection_limits.is_empty() {
        explanation += &format!("; {}", limits::text(&detection_limits));
    }
    Ok(Diagnosis {
        detection_limits,
        per_amplitude,
        test_advice,
        data_name: ds.name.clone(),
        synthetic: ds.synthetic,
        warnings: ds.warnings.clone(),
        split: split_text,
        n_train: train.len(),
        n_held: held.len(),
        criterion: opts.criterion,
        margin: opts.margin,
        deg_per_db: opts.deg_per_db,
        base_uncertainty: opts.base_uncertainty,
        held_rms_base: (base.held_rms_dB, base.held_rms_deg),
        held_rms_extended: (ext.held_rms_dB, ext.held_rms_deg),
        parameter_set: differing(&ext.model),
        held_out: before_and_after(base, ext),
        calibration,
        chosen: chosen.to_string(),
        verdict: ruling.verdict(),
        explanation,
        separating_test,
        failed,
        pairs_not_fitted: pairs_skipped,
        candidates: fits,
        elapsed_s: t0.elapsed().as_secs_f64(),
    })
}

/// The coordinates of the extended model's fit `f` (at index `i` of the fits): its final
/// estimate's (`final_coords`, by index; its base set is the sensitive parameters', not the
/// calibration's), else the calibrated base parameters `base` (for the base model) or its
/// fit's with them.
fn chosen_coords(
    f: &CandidateFit,
    i: usize,
    final_coords: &[(usize, Vec<Coord>)],
    base: &[Coord],
) -> Option<Vec<Coord>> {
    match final_coords.iter().find(|(k, _)| *k == i) {
        Some((_, c)) => Some(c.clone()),
        None if f.id.is_base() => Some(base.to_vec()),
        None => coords_of_fit(f, base).map(|c| c.0),
    }
}

/// The further test for the extended model's fit `f` (an effect, coordinates `coords`, its
/// effects' last), from all measured points.
fn advice(
    setup: &Setup,
    f: &CandidateFit,
    coords: &[Coord],
    train: &[Point],
    held: &[Point],
) -> Option<TestAdvice> {
    let k_base = coords.len().checked_sub(f.id.coords().len())?;
    let all: Vec<Point> = train.iter().chain(held).copied().collect();
    design::advise(setup, f, coords, k_base, &all)
}

/// The options checked and the candidates' effects, each once.
fn checked_effects(
    start: &Parameters,
    opts: &DiagnoseOptions,
) -> Result<Vec<&'static Effect>, DiagnoseError> {
    let bad = |s: String| Err(DiagnoseError::BadInput(s));
    if !(opts.deg_per_db > 0.0 && opts.deg_per_db.is_finite()) {
        return bad(format!(
            "the phase weight must be a positive number of degrees per dB, not {}",
            opts.deg_per_db
        ));
    }
    if !(opts.margin >= 0.0 && opts.margin.is_finite()) {
        return bad(format!(
            "the criterion margin must be a non-negative number, not {}",
            opts.margin
        ));
    }
    if !(opts.confidence > 0.0 && opts.confidence < 1.0) {
        return bad(format!(
            "the confidence level must be in (0, 1), not {}",
            opts.confidence
        ));
    }
    if opts.candidates.is_empty() {
        return bad("no candidate effect to try".into());
    }
    let mut effects = vec![];
    for id in &opts.candidates {
        let e = effect(id).ok_or_else(|| {
            DiagnoseError::BadInput(format!(
                "unknown effect '{id}' (known: {})",
                EFFECTS
                    .iter()
                    .map(|e| e.name())
                    .collect::<Vec<_>>()
                    .join(", ")
            ))
        })?;
        if !effects.contains(&e) {
            effects.push(e);
        }
    }
    servovalve::params::check(start)
        .map_err(|e| DiagnoseError::BadInput(format!("start parameters: {e}")))?;
    Ok(effects)
}

/// Candidates the model could not run, with why.
type Failed = Vec<(Hypothesis, String)>;

/// A scanned point: the magnitude at `t`, the `k - 1` shape parameters at typical.
fn scan_theta(t: f64, k: usize) -> Vec<f64> {
    (0..k).map(|i| if i == 0 { t } else { 0.0 }).collect()
}

/// Runs the scan of every candidate in one parallel batch, on top of the (calibrated)
/// base set `start`; returns each candidate's start (its best scanned value) and the
/// candidates the model could not run.
fn scan(
    setup: &Setup,
    start: &Parameters,
    effects: &[&'static Effect],
    opts: &DiagnoseOptions,
) -> (Vec<Scanned>, Failed, Vec<limits::ScanRuns>) {
    let mut sets = vec![];
    for e in effects {
        let c = e.coords();
        sets.extend(
            SCAN.iter()
                .map(|&t| setup.params_at(start, &c, &scan_theta(t, c.len()))),
        );
    }
    let mut runs = simulate(&setup.cfg, &sets, setup.train).into_iter();
    let (mut scanned, mut failed, mut all) = (vec![], vec![], vec![]);
    for e in effects {
        let vals: Vec<(f64, Option<nalgebra::DVector<f64>>)> = SCAN
            .iter()
            .map(|&t| {
                let run = runs.next().expect("one run per scanned value");
                (t, run.ok().map(|errs| weighted(&errs, opts.deg_per_db)))
            })
            .collect();
        let best = vals
            .iter()
            .filter_map(|(t, r)| r.clone().map(|r| (*t, r)))
            .min_by(|a, b| a.1.norm_squared().total_cmp(&b.1.norm_squared()));
        match best {
            Some((t, r0)) => {
                let coords = e.coords();
                scanned.push(Scanned {
                    id: Hypothesis::Single(e.id),
                    theta0: scan_theta(t, coords.len()),
                    coords,
                    r0,
                    j0: None,
                })
            }
            None => failed.push((
                Hypothesis::Single(e.id),
                "the model failed at every scanned value".to_string(),
            )),
        }
        all.push((*e, vals));
    }
    (scanned, failed, all)
}

/// Each candidate's criterion on each amplitude's training points alone, from its training
/// residuals (the effect's own parameters are charged; the calibrated base parameters are
/// common to all and cancel).
fn rank_per_amplitude(
    train: &[Point],
    fits: &[CandidateFit],
    opts: &DiagnoseOptions,
) -> Vec<AmplitudeRanking> {
    let mut amps: Vec<f64> = train.iter().map(|p| p.amplitude_pct).collect();
    amps.sort_by(f64::total_cmp);
    amps.dedup();
    amps.iter()
        .map(|&a| {
            let idx: Vec<usize> = (0..train.len())
                .filter(|&i| train[i].amplitude_pct == a)
                .collect();
            let n = 2 * idx.len();
            let mut scored: Vec<(Hypothesis, f64)> = fits
                .iter()
                .filter(|f| f.train_residuals.len() == 2 * train.len())
                .map(|f| {
                    let ssr: f64 = idx
                        .iter()
                        .map(|&i| {
                            f.train_residuals[2 * i].powi(2) + f.train_residuals[2 * i + 1].powi(2)
                        })
                        .sum();
                    let k = f
                        .parameters
                        .iter()
                        .filter(|p| !BASE_CANDIDATES.contains(&p.name.as_str()))
                        .count();
                    (f.id, criterion_of(opts.criterion, ssr, n, k))
                })
                .collect();
            scored.sort_by(|x, y| x.1.total_cmp(&y.1));
            let base = scored
                .iter()
                .find(|s| s.0.is_base())
                .map_or(f64::NAN, |s| s.1);
            AmplitudeRanking {
                amplitude_pct: a,
                best: scored
                    .first()
                    .map_or(Hypothesis::Base.to_string(), |s| s.0.to_string()),
                vs_base: scored.first().map_or(0.0, |s| s.1 - base),
                runner_up: scored.get(1).map(|s| s.0.to_string()),
            }
        })
        .collect()
}

/// The training points in the lower [`CALIBRATION_BAND`] of the training band (all of
/// them if that leaves fewer than [`tuning::MIN_CALIBRATION_POINTS`]).
fn calibration_points(train: &[Point]) -> Vec<Point> {
    let f = |p: &Point| p.meas.frequency_Hz;
    let lo = train.iter().map(f).fold(f64::INFINITY, f64::min);
    let hi = train.iter().map(f).fold(0.0, f64::max);
    let up_to = lo * (hi / lo).powf(CALIBRATION_BAND) * (1.0 + 1e-9);
    let pts: Vec<Point> = train.iter().copied().filter(|p| f(p) <= up_to).collect();
    if pts.len() < tuning::MIN_CALIBRATION_POINTS {
        train.to_vec()
    } else {
        pts
    }
}

/// A fit's model without its effects: its base values, the effects' parameters as in
/// `calibrated` (off).
fn base_of(fit: &CandidateFit, calibrated: &Parameters) -> Parameters {
    let mut base = fit.model;
    for c in fit.id.coords() {
        if let Some(v) = calibrated.get_real(c.vr) {
            base.set_real(c.vr, v);
        }
    }
    base
}

/// An effect's scanned start (on the calibrated base) as the start of its joint fit with
/// the calibrated base parameters (from their calibrated values; the same residuals).
fn with_base(base: &[Coord], cal: &CandidateFit, s: Scanned) -> Scanned {
    let mut coords = base.to_vec();
    coords.extend(s.coords);
    let mut theta0: Vec<f64> = base
        .iter()
        .map(|c| pairs::found_theta(c, &[cal]).unwrap_or(0.0))
        .collect();
    theta0.extend(s.theta0);
    Scanned {
        id: s.id,
        coords,
        theta0,
        r0: s.r0,
        j0: None,
    }
}

/// Fits the starts `joint` jointly with the base parameters (their coordinates include
/// them) from the start set, and keeps each refit that improves its candidate's criterion.
#[allow(clippy::too_many_arguments)]
fn refit_jointly(
    setup: &Setup,
    start: &Parameters,
    opts: &DiagnoseOptions,
    joint: &[Scanned],
    fits: &mut [CandidateFit],
    k_base: usize,
    t0: &std::time::Instant,
    log: &(dyn Fn(&str) + Sync),
) {
    if joint.is_empty() {
        return;
    }
    log(&format!(
        "{:.1} s: joint fits of {} with the {} base parameters",
        t0.elapsed().as_secs_f64(),
        joint
            .iter()
            .map(|s| s.id.to_string())
            .collect::<Vec<_>>()
            .join(", "),
        k_base
    ));
    let refits: Vec<CandidateFit> = joint
        .par_iter()
        .map(|s| fit_candidate(setup, start, s, opts, 0, false))
        .collect();
    for mut r in refits {
        calibrate::set_start_values(&mut r, start);
        if let Some(f) = fits.iter_mut().find(|f| f.id == r.id) {
            if r.criterion <= f.criterion {
                *f = r;
            }
        }
    }
    fits.sort_by(|a, b| a.criterion.total_cmp(&b.criterion));
}

/// The intervals of the fits within [`INTERVAL_MARGINS`] margins of the best (`fits` sorted
/// best first), in one batch of sweeps. A fit's coordinates follow from its parameters: the
/// calibrated base parameters `base` (jointly fitted; none held) and its effects' (a pair
/// on a fixed base holds the base's).
fn with_intervals(
    setup: &Setup,
    base: &[Coord],
    fits: &mut [CandidateFit],
    opts: &DiagnoseOptions,
    t0: &std::time::Instant,
    log: &(dyn Fn(&str) + Sync),
) {
    let Some(best) = fits.first().map(|f| f.criterion) else {
        return;
    };
    let limit = best + INTERVAL_MARGINS * opts.margin;
    let jobs: Vec<(&mut CandidateFit, Vec<Coord>, usize)> = fits
        .iter_mut()
        .filter(|f| f.criterion <= limit && !f.intervals)
        .filter_map(|f| {
            let (coords, k_held) = coords_of_fit(f, base)?;
            Some((f, coords, k_held))
        })
        .collect();
    log(&format!(
        "{:.1} s: intervals of the {} hypotheses within {} of the best",
        t0.elapsed().as_secs_f64(),
        jobs.len(),
        INTERVAL_MARGINS * opts.margin
    ));
    fit::add_intervals(setup, opts, jobs);
}

/// How a final estimate's termination text starts.
const FINAL: &str = "final estimate";

/// The final estimates of the hypotheses `ids` (the verdict's pick and the base model):
/// every base parameter that matters ([`MIN_SENSITIVITY`]) fitted with the hypothesis's
/// effect parameters, each under a prior of [`DiagnoseOptions::base_uncertainty`] about its
/// start-set value (`fit::fit_with_prior`). The data determine some base parameters only
/// together with an effect (the hysteresis' width trades against the feedback spring,
/// which the base model alone cannot tell from the torque motor's gain), so holding them
/// at the start set biases the effect. The verdict is made on the fits before (the
/// hypotheses compared with the same freedom, each keeping its criterion); the values, the
/// extended model and the held-out errors are the final estimate's.
#[allow(clippy::too_many_arguments)]
fn final_estimates(
    setup: &Setup,
    start: &Parameters,
    fits: &[CandidateFit],
    ids: &[Hypothesis],
    sensitivities: &[BaseSensitivity],
    opts: &DiagnoseOptions,
    t0: &std::time::Instant,
    log: &(dyn Fn(&str) + Sync),
) -> Vec<(CandidateFit, Vec<Coord>)> {
    if opts.base_uncertainty <= 0.0 {
        return vec![];
    }
    // The base parameters that matter at all: a 10 % change moves the training residuals
    // by at least MIN_SENSITIVITY RMS (the others stay at their start values).
    let base: Vec<Coord> = sensitivities
        .iter()
        .filter(|b| b.effect_10pct >= MIN_SENSITIVITY)
        .filter_map(|b| BASE_CANDIDATES.iter().find(|n| **n == b.name))
        .filter(|n| {
            by_name(n)
                .and_then(|d| start.get_real(d.vr))
                .is_some_and(|v| v > 0.0)
        })
        .map(|n| calibrate::base_coord(n, start))
        .collect();
    let mut targets: Vec<&CandidateFit> = vec![];
    for id in ids {
        if let Some(f) = fits
            .iter()
            .find(|f| f.id == *id && !targets.iter().any(|t| t.id == f.id))
        {
            targets.push(f);
        }
    }
    log(&format!(
        "{:.1} s: final estimates of {} with {} under a {:.0} % prior",
        t0.elapsed().as_secs_f64(),
        targets
            .iter()
            .map(|f| f.id.to_string())
            .collect::<Vec<_>>()
            .join(" and "),
        base.iter()
            .map(|c| c.par.name)
            .collect::<Vec<_>>()
            .join(", "),
        100.0 * opts.base_uncertainty
    ));
    targets
        .par_iter()
        .filter_map(|f| {
            let effect = f.id.coords();
            let mut g = fit::fit_with_prior(setup, f, &base, &effect, opts.base_uncertainty, opts);
            calibrate::set_start_values(&mut g, start);
            g.criterion = f.criterion;
            g.termination = format!(
                "{FINAL}, every base parameter that matters under a {:.0} % prior (ranked by the fit before: {}): {}",
                100.0 * opts.base_uncertainty,
                f.termination,
                g.termination
            );
            g.evaluations += f.evaluations;
            let mut coords = base.clone();
            coords.extend(effect);
            Some((g, coords))
        })
        .collect()
}

/// A fit's coordinates, from its parameters, and how many parameters fitted before it
/// holds: the calibrated base parameters `base` when fitted jointly (none held), then its
/// effects' (a pair on a fixed base holds the base's). None for the base model.
fn coords_of_fit(f: &CandidateFit, base: &[Coord]) -> Option<(Vec<Coord>, usize)> {
    let joint = f
        .parameters
        .iter()
        .any(|p| BASE_CANDIDATES.contains(&p.name.as_str()));
    let mut coords = if joint { base.to_vec() } else { vec![] };
    if f.id.is_base() {
        return None;
    }
    coords.extend(f.id.coords());
    (coords.len() == f.parameters.len()).then_some((coords, if joint { 0 } else { base.len() }))
}

/// The joint fit of hypothesis `id` with the base parameters, from the values that the fits
/// `sources` found (the first that has a parameter gives it; a base parameter none has
/// stays at its start); no Jacobian to start with, and the first source's residuals as the
/// start's (right when that fit ran on the same base values).
fn joint_from(base: &[Coord], sources: &[&CandidateFit], id: Hypothesis) -> Option<Scanned> {
    if base.is_empty() || id.is_base() {
        return None;
    }
    let mut coords = base.to_vec();
    coords.extend(id.coords());
    let theta0: Vec<f64> = coords
        .iter()
        .map(|c| pairs::found_theta(c, sources).unwrap_or(0.0))
        .collect();
    let r0 = sources.first()?.train_residuals.clone();
    Some(Scanned {
        id,
        coords,
        theta0,
        r0,
        j0: None,
    })
}

/// Simulates every fitted model on the held-out points (one batch) and fills in their
/// held-out errors; a candidate that fails there is dropped and listed as failed.
fn score_held_out(
    cfg: &SineTestConfig,
    held: &[Point],
    fits: &mut Vec<CandidateFit>,
    failed: &mut Failed,
) -> Result<(), DiagnoseError> {
    let models: Vec<Parameters> = fits.iter().map(|f| f.model).collect();
    for (f, r) in fits.iter_mut().zip(simulate(cfg, &models, held)) {
        match r {
            Ok(errs) => set_held_out(f, errs),
            Err(e) if f.id.is_base() => {
                return Err(DiagnoseError::Model(format!(
                    "the base model on the held-out points: {e}"
                )))
            }
            Err(e) => failed.push((f.id, format!("held-out points: {e}"))),
        }
    }
    fits.retain(|f| !f.held_out.is_empty());
    Ok(())
}

/// A fit's held-out errors and their RMS.
fn set_held_out(f: &mut CandidateFit, errs: Vec<PointError>) {
    f.held_rms_dB = rms(errs.iter().map(|e| e.gain_error_dB));
    f.held_rms_deg = rms(errs.iter().map(|e| e.phase_error_deg));
    f.held_out = errs;
}

/// Base and extended model's errors side by side at each held-out point.
fn before_and_after(base: &CandidateFit, ext: &CandidateFit) -> Vec<HeldOutPoint> {
    base.held_out
        .iter()
        .zip(&ext.held_out)
        .map(|(b, e)| HeldOutPoint {
            amplitude_pct: b.amplitude_pct,
            supply_Pa: b.supply_Pa,
            frequency_Hz: b.frequency_Hz,
            base_gain_dB: b.gain_error_dB,
            base_phase_deg: b.phase_error_deg,
            extended_gain_dB: e.gain_error_dB,
            extended_phase_deg: e.phase_error_deg,
        })
        .collect()
}

pub(super) fn describe_values(f: &CandidateFit) -> String {
    f.parameters
        .iter()
        .map(|p| {
            let sd = match (p.sd, p.at_bound) {
                (_, true) => " (at its bound)".to_string(),
                (Some(sd), _) => format!(" +- {:.1} %", 100.0 * sd / p.value),
                (None, _) if !f.intervals => String::new(),
                (None, _) => " (undetermined)".to_string(),
            };
            let with_base = p.ci_with_base.map_or(String::new(), |(lo, hi)| {
                format!(" [{lo:.4e}, {hi:.4e}] with the base's uncertainty")
            });
            format!("{} = {:.4e} {}{sd}{with_base}", p.name, p.value, p.unit)
        })
        .collect::<Vec<_>>()
        .join(", ")
}

/// The held-out log score of a fit (lower is better): `sum (e^2 / (s^2 + v) + ln(s^2 + v))`
/// over its weighted held-out errors `e`, with `v` its predictive variance there
/// ([`CandidateFit::held_sd`]) and `s^2` its training residuals' variance (the noise it
/// implies); None without predictive variances.
fn log_score(f: &CandidateFit, opts: &DiagnoseOptions) -> Option<f64> {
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
fn held_score(f: &CandidateFit, deg_per_db: f64) -> f64 {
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
    fn new(ruling: Ruling, explanation: String, separating_test: Option<String>) -> Self {
        Decision {
            ruling,
            explanation,
            separating_test,
        }
    }
}

/// The fit of hypothesis `h` among `fits`.
fn fit_of(fits: &[CandidateFit], h: Hypothesis) -> Option<&CandidateFit> {
    fits.iter().find(|f| f.id == h)
}

/// The base model's fit among `fits` (always kept).
fn base_fit(fits: &[CandidateFit]) -> &CandidateFit {
    fit_of(fits, Hypothesis::Base).expect("base is kept")
}

/// Look-alikes the training part cannot tell apart (an ambiguous verdict) are ordered by how
/// well they predict the held-out part, which is what their separating test looks at when the
/// held-out part is the band above the training band (or another amplitude); the extended
/// model is the best of them there, and the explanation says that this choice was made on
/// the held-out part (so that part no longer measures the chosen model independently).
fn order_by_held_out(decided: Decision, fits: &[CandidateFit], opts: &DiagnoseOptions) -> Decision {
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
fn confirm_on_held_out(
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
fn decide(fits: &[CandidateFit], opts: &DiagnoseOptions) -> Decision {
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_candidates_are_the_models_effect_catalogue_and_fit_its_parameters() {
        let ids: Vec<&str> = EFFECTS.iter().map(|e| e.name()).collect();
        let catalogue: Vec<&str> = servovalve::effects::EFFECTS.iter().map(|e| e.id).collect();
        let (mut a, mut b) = (ids.clone(), catalogue.clone());
        a.sort();
        b.sort();
        assert_eq!(a, b, "the diagnosis knows exactly the model's effects");
        let mut d = DEFAULT_CANDIDATES.to_vec();
        d.sort();
        assert_eq!(d, b, "every effect is a default candidate");
        for e in EFFECTS {
            let model = servovalve::effects::effect(e.name()).unwrap();
            for p in e.parameters {
                assert!(
                    model.parameters.contains(&p.name),
                    "{}: {} is not its parameter",
                    e.id,
                    p.name
                );
            }
            assert!(!e.description().is_empty());
        }
    }
    use servovalve::variables::Causality;

    /// A fit of `id` with its parameters at their typical values (strong, see
    /// `pairs::strong`); shared with the pairs' tests.
    pub(super) fn fit(id: &str, criterion: f64) -> CandidateFit {
        let parameters = Hypothesis::parse(id)
            .unwrap()
            .coords()
            .iter()
            .map(|c| FittedParameter {
                name: c.par.name.into(),
                unit: String::new(),
                start: c.par.typical,
                value: c.par.typical,
                sd: None,
                ci: None,
                ci_with_base: None,
                at_bound: false,
            })
            .collect();
        CandidateFit {
            id: Hypothesis::parse(id).unwrap(),
            parameters,
            ssr: 1.0,
            criterion,
            train_rms_dB: 0.0,
            train_rms_deg: 0.0,
            held_rms_dB: 0.0,
            held_rms_deg: 0.0,
            held_out: vec![],
            evaluations: 1,
            termination: String::new(),
            model: Parameters::default(),
            jacobian: None,
            intervals: false,
            train_residuals: nalgebra::DVector::zeros(0),
            held_sd: vec![],
        }
    }

    /// A decision as the boundary spells it: verdict, explanation, separating test.
    fn split(d: Decision) -> (Verdict, String, Option<String>) {
        (d.ruling.verdict(), d.explanation, d.separating_test)
    }

    fn verdict(fits: &[(&str, f64)]) -> (Verdict, Option<String>) {
        let mut f: Vec<CandidateFit> = fits.iter().map(|(i, c)| fit(i, *c)).collect();
        f.sort_by(|a, b| a.criterion.total_cmp(&b.criterion));
        let (v, _, t) = split(decide(&f, &DiagnoseOptions::default()));
        (v, t)
    }

    /// A fit with training residuals of variance 0.01 per entry (ssr 1 over 100 entries, no
    /// parameter) and the given held-out errors (dB, deg) and predictive sds.
    fn held(id: &str, errs: &[(f64, f64)], sd: &[(f64, f64)]) -> CandidateFit {
        let mut f = fit(id, 0.0);
        f.parameters.clear();
        f.ssr = 1.0;
        f.train_residuals = nalgebra::DVector::zeros(100);
        f.held_out = errs
            .iter()
            .map(|&(g, p)| PointError {
                amplitude_pct: 10.0,
                supply_Pa: 211e5,
                frequency_Hz: 500.0,
                gain_error_dB: g,
                phase_error_deg: p,
            })
            .collect();
        f.held_rms_dB = rms(errs.iter().map(|e| e.0));
        f.held_rms_deg = rms(errs.iter().map(|e| e.1));
        f.held_sd = sd.to_vec();
        f
    }

    #[test]
    fn the_log_score_counts_errors_against_the_predictive_variance() {
        let opts = DiagnoseOptions::default();
        // e = 0.3 dB with sd 0.4 dB: v = 0.01 + 0.16; phase 1 deg (0.1 weighted), sd 0.
        let f = held("delay", &[(0.3, 1.0)], &[(0.4, 0.0)]);
        let want = 0.09 / 0.17 + 0.17f64.ln() + 0.01 / 0.01 + 0.01f64.ln();
        assert!((log_score(&f, &opts).unwrap() - want).abs() < 1e-12);
        assert_eq!(log_score(&held("delay", &[(0.3, 1.0)], &[]), &opts), None);
    }

    #[test]
    fn an_extension_worse_only_where_its_prediction_is_uncertain_is_kept() {
        let opts = DiagnoseOptions::default();
        let named = Decision::new(
            Ruling::Named(Hypothesis::Single(EffectId::Delay)),
            String::new(),
            None,
        );
        // The base is off by 2 deg everywhere; the extension is right but at one point, 10 deg
        // off where its own prediction has a 30 deg sd: worse by RMS, better by the log score.
        let base = held("base", &[(0.0, 2.0); 9], &[(0.01, 0.1); 9]);
        let mut errs = [(0.0, 0.1); 9];
        errs[8] = (0.0, 10.0);
        let mut sd = [(0.01, 0.1); 9];
        sd[8] = (0.01, 30.0);
        let ext = held("delay", &errs, &sd);
        assert!(held_score(&ext, opts.deg_per_db) > held_score(&base, opts.deg_per_db));
        let (v, why, _) = split(confirm_on_held_out(
            named.clone(),
            &[ext.clone(), base.clone()],
            &opts,
        ));
        assert_eq!(v, Verdict::Named("delay".into()));
        assert!(
            why.contains("only where its own prediction is uncertain"),
            "{why}"
        );
        // Certain of it there: refused.
        let sure = held("delay", &errs, &[(0.01, 0.1); 9]);
        let (v, _, _) = split(confirm_on_held_out(
            named.clone(),
            &[sure, base.clone()],
            &opts,
        ));
        assert_eq!(v, Verdict::WorseOnHeldOut("delay".into()));
        // Without predictive variances, the RMS decides.
        let plain = held("delay", &errs, &[]);
        let (v, _, _) = split(confirm_on_held_out(named, &[plain, base], &opts));
        assert_eq!(v, Verdict::WorseOnHeldOut("delay".into()));
    }

    #[test]
    fn the_best_is_named_only_when_it_beats_base_and_runner_up_by_the_margin() {
        let (v, t) = verdict(&[("base", 0.0), ("delay", -50.0), ("eddy", -30.0)]);
        assert_eq!(v, Verdict::Named("delay".into()));
        assert!(t.is_none());
        // Within the margin of the base model: nothing is needed.
        let (v, _) = verdict(&[("base", 0.0), ("delay", -9.0), ("eddy", -5.0)]);
        assert_eq!(v, Verdict::NoEffect);
        // Two close candidates that both beat the base: ambiguous, with the separating test.
        let (v, t) = verdict(&[
            ("base", 0.0),
            ("eddy", -50.0),
            ("coil", -45.0),
            ("delay", -20.0),
        ]);
        assert_eq!(v, Verdict::Ambiguous(vec!["eddy".into(), "coil".into()]));
        assert!(t.unwrap().contains("amplitude"));
        // A runner-up close to the best but not clearly better than the base does not count.
        let (v, _) = verdict(&[("base", 0.0), ("delay", -12.0), ("eddy", -5.0)]);
        assert_eq!(v, Verdict::Named("delay".into()));
    }

    #[test]
    fn an_effect_at_a_token_value_is_not_named_and_said_so() {
        let mut token = fit("eddy", -40.0);
        token.parameters[0].value = 1e-5; // below the weak value 3.2e-5 s
        let mut f = vec![fit("base", 0.0), token, fit("friction", -15.0)];
        f.sort_by(|a, b| a.criterion.total_cmp(&b.criterion));
        let (v, why, _) = split(decide(&f, &DiagnoseOptions::default()));
        assert_eq!(v, Verdict::Named("friction".into()), "{why}");
        assert!(
            why.contains("eddy improves the fit only at a token value"),
            "{why}"
        );
    }

    #[test]
    fn an_effect_that_predicts_the_held_out_part_worse_than_the_base_is_not_named() {
        // The case: hysteresis wins the training criterion, but the held-out band
        // goes from 0.33 dB / 3.0 deg (base) to 0.55 dB / 7.8 deg.
        let mut base = fit("base", 0.0);
        (base.held_rms_dB, base.held_rms_deg) = (0.33, 3.0);
        let mut hyst = fit("hysteresis", -60.0);
        (hyst.held_rms_dB, hyst.held_rms_deg) = (0.55, 7.8);
        let fits = vec![hyst.clone(), base.clone()];
        let opts = DiagnoseOptions::default();
        let (v, why, _) = split(confirm_on_held_out(decide(&fits, &opts), &fits, &opts));
        assert_eq!(v, Verdict::WorseOnHeldOut("hysteresis".into()));
        assert!(why.contains("WORSE") && why.contains("7.80"), "{why}");
        // Better on the held-out part: the named effect stands.
        (hyst.held_rms_dB, hyst.held_rms_deg) = (0.1, 1.0);
        let fits = vec![hyst, base];
        let (v, _, _) = split(confirm_on_held_out(decide(&fits, &opts), &fits, &opts));
        assert_eq!(v, Verdict::Named("hysteresis".into()));
    }

    #[test]
    fn the_criterion_charges_for_every_parameter() {
        let n = 28;
        let (a, b) = (
            criterion_of(Criterion::Bic, 1.0, n, 0),
            criterion_of(Criterion::Bic, 1.0, n, 1),
        );
        assert!((b - a - (n as f64).ln()).abs() < 1e-12);
        let (a, b) = (
            criterion_of(Criterion::Aic, 1.0, n, 0),
            criterion_of(Criterion::Aic, 1.0, n, 2),
        );
        assert!((b - a - 4.0).abs() < 1e-12);
        // Halving the sum of squares is worth n ln 2.
        let d = criterion_of(Criterion::Bic, 1.0, n, 0) - criterion_of(Criterion::Bic, 0.5, n, 0);
        assert!((d - n as f64 * 2f64.ln()).abs() < 1e-9);
    }

    #[test]
    fn every_default_candidate_is_an_effect_with_model_parameters_and_sane_bounds() {
        for id in DEFAULT_CANDIDATES {
            let e = effect(id).unwrap();
            for p in e.parameters {
                let d = by_name(p.name).unwrap();
                assert_eq!(d.causality, Causality::Parameter, "{}", p.name);
                assert!(p.min < p.typical && p.typical < p.max, "{}", p.name);
                assert!(
                    d.min.unwrap_or(0.0) <= p.min && p.max <= d.max.unwrap(),
                    "{}",
                    p.name
                );
            }
        }
    }
}
