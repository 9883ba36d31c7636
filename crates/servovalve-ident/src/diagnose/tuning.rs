//! Every tuning constant of the diagnosis, in one place, each with its reason (issue 17,
//! item 7). The leakage fit (`crate::leakage`) keeps its own constants.
//!
//! Two values were restated differently in the code before and are settled here:
//!
//! - **The bench's noise.** The diagnosis assumes one noise per weighted residual,
//!   [`NOISE`] = 0.05 (a gain error in dB, a phase error in degrees divided by
//!   [`DEG_PER_DB`]): 0.05 dB and **0.5 deg** at the default 10 deg per dB. The project's
//!   synthetic data and the blind study are made with 0.05 dB / 0.3 deg
//!   (`servovalve_study::blind::PHASE_NOISE_DEG`, the shipped data set's
//!   `phase_noise_deg`): that is the truth of those data, which the diagnosis is not told.
//!   The diagnosis keeps 0.5 deg: the weighted residual has a single scale, so 0.3 deg
//!   would need a phase weight of 6 deg per dB and change every criterion; a bench's phase
//!   noise is known to a factor only, the adequacy test allows [`FIT_RATIO`] = 2 times the
//!   assumed noise, and an assumed noise above the true one makes the calibration's
//!   identifiability analysis (predicted standard errors against [`MAX_REL_SD`]) cautious,
//!   not bold. Unchanged from before: no result moves.
//! - **The residual of a failed simulation.** The diagnosis uses [`FAILED_RESIDUAL`] =
//!   1e3 per weighted residual (fit.rs, as before); the leakage fit's 1e6
//!   (`leakage/problem.rs`) is a flow residual in its own units and stays there. In the
//!   diagnosis 1e3 weighted dB is 20 000 times the noise, far beyond any model that runs,
//!   so the fit turns away from it; a larger value would only make the secant (Broyden)
//!   updates after a failed step worse conditioned. [`FAILED_SENSITIVITY`] (design.rs) is
//!   set from it: a difference quotient of a barrier residual, 1e3 / [`FD_STEP`] ~ 3e4,
//!   exceeds it, no real sensitivity does. Unchanged from before: no result moves.

/// The default training share of the band, in log frequency from its lowest frequency
/// (`Split::BandFraction`): the top 20 % are held out, where the effects of `effects.md`
/// grow with frequency, so the held-out band tests extrapolation.
pub const TRAIN_FRACTION: f64 = 0.8;

/// Degrees of phase error that weigh as 1 dB of gain error (the default of
/// `DiagnoseOptions::deg_per_db`): about the ratio of a bench's phase and gain noise.
pub const DEG_PER_DB: f64 = 10.0;

/// The default criterion difference that counts as clear (`DiagnoseOptions::margin`): 10,
/// "very strong" on Kass and Raftery's scale.
pub const MARGIN: f64 = 10.0;

/// Levenberg-Marquardt patience (`DiagnoseOptions::patience`): at most `patience (k + 1)`
/// residual evaluations per fit of `k` parameters; each is a sweep of sine tests, and
/// beyond about six per parameter the fits gain nothing in the benchmarks.
pub const PATIENCE: usize = 6;

/// The default confidence level of the intervals.
pub const CONFIDENCE: f64 = 0.95;

/// A bench's noise per weighted residual (0.05 dB, or 0.5 deg at [`DEG_PER_DB`]): what the
/// identifiability analysis assumes before anything is fitted, and what the adequacy test
/// judges a verdict's model against (see the module docs for 0.5 against 0.3 deg).
pub const NOISE: f64 = 0.05;

/// Largest ratio of a model's residual scatter to the noise (training band) or to its
/// predictive uncertainty (held-out band) that counts as fitting (`adequacy.rs`: the mean
/// of `n >= 8` squared standard-normal residuals exceeds 4 with a probability below 1e-4,
/// and a bench twice as noisy as assumed still passes).
pub const FIT_RATIO: f64 = 2.0;

/// A point whose gain or phase error (standardised) exceeds this many standard deviations
/// marks where the misfit is (a point of pure noise does so with a probability of 0.3 %).
pub const POINT_SIGMAS: f64 = 3.0;

/// How many candidates closest to explaining the data are listed (a "partly explained"
/// verdict): enough to show the look-alikes, few enough to read.
pub const CLOSEST: usize = 3;

/// Largest predicted relative standard error of a calibrated base parameter: a parameter
/// the data determine more loosely would wander and absorb effects.
pub const MAX_REL_SD: f64 = 0.05;

/// Least fraction of a base parameter's sensitivity not explained by the parameters chosen
/// before it: below, it is a combination of those (not identifiable apart).
pub const MIN_INDEPENDENCE: f64 = 0.1;

/// Most base parameters calibrated at once: more free base parameters let the base model
/// stand in for an effect.
pub const MAX_CALIBRATED: usize = 5;

/// A calibrated base parameter stays within this factor of its start value (a real valve
/// differs from its nominal set by a few per cent; 30 % leaves room without letting a base
/// parameter stand in for an effect).
pub const BASE_RANGE: f64 = 1.3;

/// The share of the training band (in log frequency, from its lowest frequency) on which
/// the base parameters are calibrated: the lower part, where the effects (which grow with
/// frequency) matter least, so that the base does not absorb an effect.
pub const CALIBRATION_BAND: f64 = 0.6;

/// Fewest points of the calibration band; with fewer, the base is calibrated on the whole
/// training band (a handful of points cannot determine several base parameters).
pub const MIN_CALIBRATION_POINTS: usize = 6;

/// The default relative uncertainty of the base parameters that are not calibrated: 5 %,
/// how far a real valve's parameters may differ from a nominal set (an assumption).
pub const BASE_UNCERTAINTY: f64 = 0.05;

/// Forward-difference step in the log coordinates (`ln p`) of the Jacobians: the fits',
/// the calibration's sensitivities and the uncalibrated parameters' (`consider.rs`). 3 %
/// is well above the fast sine test's accuracy (1e-3 dB, 0.01 deg) and small against the
/// curvature of the responses.
pub const FD_STEP: f64 = 0.03;

/// The step in theta of the right-hand side's central differences in a sensitivity run
/// (`fit::tangent_at`): only the equations are evaluated at the stepped sets, never a sine
/// test, so the step can be small; 1e-4 leaves a truncation error of about 1e-8 relative
/// and a round-off of about 1e-12 relative (double precision over 2e-4).
pub const TANGENT_RHS_STEP: f64 = 1e-4;

/// The least step (max norm, in theta) between two Jacobians for which the secant
/// (Broyden) update replaces new differences: below, the update is noise.
pub const SECANT_MIN_STEP: f64 = 0.01;

/// Weighted residual of a failed simulation: a barrier, not an abort (see the module docs
/// for 1e3 against the leakage fit's 1e6).
pub const FAILED_RESIDUAL: f64 = 1e3;

/// A sensitivity (weighted dB per unit of a log coordinate) no test point reaches; the
/// difference of a failed simulation's barrier residual ([`FAILED_RESIDUAL`] /
/// [`FD_STEP`]) does.
pub const FAILED_SENSITIVITY: f64 = 1e4;

/// The scan's values of each effect's magnitude (its first parameter), in theta: a quarter,
/// once and four times typical (shape parameters stay at typical). Three points two octaves
/// apart cover the typical range of `effects.md`, and the fit starts from the best.
pub const SCAN: [f64; 3] = [
    -std::f64::consts::LN_2 * 2.0,
    0.0,
    std::f64::consts::LN_2 * 2.0,
];

/// A weak value of an effect's magnitude is this share of the way (in log) from its typical
/// value to the bound where it vanishes: halfway, a token of the effect (`pairs.rs`: a
/// fitted value beyond it towards "off" is not named, and a pair's start puts a member
/// there).
pub const WEAK_SHARE: f64 = 0.5;

/// Among how many best single effects every pair is tried by default (3: three pairs, on
/// top of the best one's pairs with every effect that beats the base by the margin).
pub const PAIR_POOL: usize = 3;

/// A pair of the best single effect is fitted when the screen predicts it to improve the
/// criterion by more than this over the best single effect. Zero, not a share of the
/// margin: the linear prediction falls far short for look-alikes (blind delay+sensor: +2
/// predicted, +52 fitted), so only pairs that cannot improve at all are left out.
pub const PAIR_SCREEN: f64 = 0.0;

/// A single effect's joint fit is fitted again from more starts (`restart.rs`, issue 17's
/// global fits) only within this many margins of the best single effect: one farther
/// behind would need a gain of that much to matter at all, and each restart costs a fit.
/// 5, as [`INTERVAL_MARGINS`]: the hypotheses that get intervals are the ones in play.
pub const RESTART_MARGINS: f64 = 5.0;

/// Standard errors and intervals are computed for the hypotheses within this many margins
/// of the best one (they cost a sweep per parameter each; a hypothesis farther off is
/// rejected by far, and its fitted values are reported without them).
pub const INTERVAL_MARGINS: f64 = 5.0;

/// Least RMS change of the weighted training residuals (weighted dB) for a 10 % change of a
/// base parameter for it to be fitted in the final estimates (2 % of a bench's noise).
pub const MIN_SENSITIVITY: f64 = 1e-3;

/// An effect parameter known to worse than this (relative 95 % half-width) gets advice.
pub const ADVICE_WIDTH: f64 = 0.10;

/// How many of the loosest detection limits are tried for a test that lowers one.
pub const DETECTION_TRIES: usize = 3;
