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
//!    differences (0.03 in theta; opt-in, from sensitivity runs: `diagnose/fit.rs`) at the
//!    start and at the optimum, by secant updates in between (see `diagnose/fit.rs`); a parameter pushed beyond its bound has a zero column (the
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
//!    joint fit, pairs of effects: the best single effect with each other one that improves
//!    on the base model (a forward step), each member also swapped for its stand-ins (the
//!    lags stand in for each other inside a pair), and every pair among the [`PAIR_POOL`]
//!    best; the best pair and its look-alike pairs again jointly with the base parameters. The forward step's pairs are screened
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
//! [`diagnose_with_log`] runs these steps as the stages of `diagnose/stages.rs`, one call
//! each; `diagnose/catalogue.rs` is the effect catalogue ([`EFFECTS`], keyed by
//! [`EffectId`]) and the typed [`Hypothesis`]; `diagnose/decide.rs` the decision;
//! `diagnose/tuning.rs` every tuning constant with its reason; `diagnose/fit.rs` the
//! least-squares problem, `diagnose/output.rs` the JSON, the summary and the parameter-set
//! files.

mod adequacy;
mod calibrate;
mod catalogue;
mod consider;
mod decide;
mod design;
mod fit;
mod limits;
mod output;
mod pairs;
mod restart;
mod stages;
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

pub use design::{DetectionGain, TestAdvice};
use fit::{simulate, weighted, Coord, Scanned, Setup};
pub use output::{
    advice_text, calibration_text, differing, off_text, summary, to_json, write_parameter_set,
};
use servovalve::params::Parameters;
use servovalve::variables::by_name;
use servovalve_data::data::{BodePoint, Dataset};
use stages::{Report, Run};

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
    /// The sine tests this diagnosis ran (`fit::counts`), and its sensitivity runs (a sine
    /// test with one more period on a finer grid and the tangent equations along it,
    /// `servovalve_bench::frf::tangent`), counted apart.
    pub sine_tests: usize,
    pub sensitivity_runs: usize,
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

/// [`diagnose`] with progress lines: the pipeline, stage by stage (`diagnose/stages.rs`).
pub fn diagnose_with_log(
    ds: &Dataset,
    start: &Parameters,
    opts: &DiagnoseOptions,
    log: &(dyn Fn(&str) + Sync),
) -> Result<Diagnosis, DiagnoseError> {
    let t0 = std::time::Instant::now();
    let c0 = fit::counts();
    let effects = checked_effects(start, opts)?;
    let (train, held, split) = split_points(ds, opts.split)?;
    log(&format!(
        "{split}: {} training, {} held-out points",
        train.len(),
        held.len()
    ));
    let run = Run {
        setup: stages::setup(ds, opts, &train),
        held: &held,
        opts,
        log,
        t0,
    };
    let base = run.calibrate(ds, start)?;
    let (scanned, mut failed, detection_limits) = run.scan(&base, &effects);
    let mut fits = run.singles(&base, scanned);
    let pairs_not_fitted = run.pairs(&base, &mut fits);
    run.intervals(&base, &mut fits);
    run.held_out(&base, &mut fits, &mut failed)?;
    let ranked = decide::rank(&fits, opts);
    let finals = run.final_estimates(&base, &mut fits, ranked.ruling.pick());
    let decision = run.confirm(ranked, &fits, &finals);
    let chosen = decision.ruling.extended();
    let extended = run.base_uncertainty(&base, &mut fits, chosen, &finals);
    let test_advice = run.advice(&decision.ruling, &fits, extended, &detection_limits);
    let report = Report {
        split,
        failed,
        pairs_not_fitted,
        detection_limits,
        decision,
        chosen,
        test_advice,
    };
    let mut d = run.report(ds, base, fits, report);
    let c1 = fit::counts();
    (d.sine_tests, d.sensitivity_runs) = (c1.0 - c0.0, c1.1 - c0.1);
    log(&format!(
        "{:.1} s: done, {} sine tests, {} sensitivity runs",
        t0.elapsed().as_secs_f64(),
        d.sine_tests,
        d.sensitivity_runs
    ));
    Ok(d)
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

#[cfg(test)]
mod tests {
    use super::decide::{confirm_on_held_out, decide, held_score, log_score, Decision, Ruling};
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
