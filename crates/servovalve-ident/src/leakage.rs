//! Identification of the spool's metering parameters from a blocked-port leakage curve.
//!
//! The paper (section 4) calibrates the spool-valve flow parameters on the measured leakage
//! curve. Here the model's steady blocked-port leakage ([`blocked_port_leakage`], total flow
//! to tank including the pilot flow) is fitted to the measured curve by Levenberg-Marquardt
//! (the `levenberg-marquardt` crate) from the given parameter set, and the result says what
//! the curve determines, how well, and whether the model can follow the curve at all. It
//! always gives a result for a readable curve; only bad input, or a model that fails at the
//! start parameters, is an error.
//!
//! 1. **Coordinates** (`leakage/coords.rs`): a positive parameter on a log scale
//!    `p = p0 exp(theta)`; a lap `x = x0 + theta max(|x0|, 1 um)`; a pair of laps that close
//!    together (x_10 and x_30, x_20 and x_40) as its mean and half-difference (1 um per unit).
//!    Residuals in l/min, Jacobian by central differences (one-sided where the model refuses
//!    a side).
//! 2. **Noise** (`leakage/structure.rs`): the curve's own noise SD before any fit, from the
//!    raw scatter of its repeat measurements (equal spool positions) where they give 10
//!    degrees of freedom, else from differences of neighbouring points ([`noise_sd`], each
//!    point against the quadratic through its four neighbours; said so: those may be
//!    inflated by the curve's bends).
//! 3. **Multi-start**: the fit is run from every sign pattern of the pairs' half-differences
//!    (a symmetric start would leave them undetermined), in parallel; the best minimum is
//!    kept and the others are compared with it (step 6).
//! 4. **What is determined**: at the optimum, while the scaled Jacobian's singular values
//!    have a ratio below `rel_sv_min`, or two coordinates correlate beyond
//!    `max_correlation`, or one's standard error exceeds `max_theta_sd`, that coordinate is
//!    held at its start value (reported with what it cannot be separated from) and the fit
//!    is redone. A held half-difference leaves the pair's mean fitted: the laps are then
//!    reported as held and the mean as what the curve determines.
//! 5. **Intervals**: `s^2 (J^T J)^-1` with `s^2 = SSR / (n - p)` and a Student-t quantile
//!    (Wald), checked against the profile likelihood at both ends and replaced by the
//!    profile's end where they disagree by more than 20 % (`leakage/profile.rs`). A lap of a
//!    fitted pair gets the box of its pair's mean and half-difference intervals
//!    (`a = m + h`, `b = m - h`).
//! 6. **Mirrors**: exchanging ports A and B gives the same curve exactly, so the laps are
//!    determined as two pairs, not which pair is A's; another minimum of the multi-start
//!    within `t_q^2 s^2` of the best (one pair's half-difference reversed) makes the
//!    relative sign undetermined too. Both are reported as ambiguities, and the
//!    combinations that do not depend on the assignment (each pair's mean and half-spread)
//!    are reported with intervals covering every equivalent minimum.
//! 7. **Lack of fit** (`leakage/structure.rs`): from the residual's structure, ordered by
//!    spool position: a runs test on the signs (too few runs) and the lag-1 autocovariance
//!    against the noise of step 2, each at `structure_alpha` (default 0.01: a fit that
//!    follows the curve is flagged with probability at most about 2 %); and the residual SD
//!    over the noise SD above `lack_of_fit_ratio` (default 1.5). Any of them sets
//!    `lack_of_fit`: a warning says which test failed, where the misfit is largest, and the
//!    intervals are marked untrustworthy (they describe the model curve nearest to the data,
//!    not the valve). A misfit spread over the curve at the noise level (a model-form
//!    difference the parameters half absorb) fails the structure tests long before the
//!    ratio; a mismatch that the parameters mimic fully leaves residuals at the noise and
//!    biased values, and no test on one law can see it.
//! 8. **The law** (`leakage/laws.rs`, [`compare_laws`]): the overlap law is itself a
//!    model-form candidate. model.md's constant cap, the model's scaled cap and a smooth
//!    laminar/turbulent transition are each fitted and compared by BIC; the comparison says
//!    which law the curve prefers, widens each interval over the laws that fit equally well
//!    (and the model's own), and says when the law is in doubt. Every interval of a single
//!    fit is conditional on the model's laws and on the parameters not fitted.

mod coords;
mod dataset;
pub mod laws;
mod noise;
mod problem;
mod profile;
pub mod structure;

use nalgebra::DMatrix;
use rayon::prelude::*;

pub use crate::lsq::t_quantile;
use coords::{Limits, PAIRS};
pub use dataset::leakage_calibrated;
pub use laws::{compare_laws, compare_laws_with, model_leakage_law, LawComparison, OverlapLaw};
pub use noise::noise_sd;
pub use problem::termination_text;
use problem::{curve, minimize, params_at, ssr_of, Coord, Minimum, Problem, Scale, LPM};
use profile::ProfileSetup;
use servovalve::params::Parameters;
use servovalve::valve::equations::Assembly;
use servovalve::valve::layout::Layout;
use servovalve::valve::{blocked_port_leakage, steady, ModelError};
pub use structure::{NoiseEstimate, NoiseSource, Structure};

/// Parameters fitted by default, most important first (a later one is held before an
/// earlier one when the curve cannot separate them).
pub const DEFAULT_FIT: [&str; 6] = ["e", "d_r", "x_10", "x_20", "x_30", "x_40"];

/// The leakage model: total flow to tank (m^3/s) at each spool position `x_s` (m).
pub type LeakageModel = dyn Fn(&Parameters, &[f64]) -> Result<Vec<f64>, ModelError> + Sync;

/// The model's own blocked-port leakage at supply `p_s` and tank `p_t` (absolute Pa): the
/// spool's metering flow at each position ([`steady::spool_leakage`]) plus the pilot flow
/// solved once per curve at `x_s = 0` (the pilot flow of [`blocked_port_leakage`] moves with
/// the spool only through the flapper offset that balances the spool's forces: by 2e-6
/// l/min over the stroke with the defaults, against a bench noise of 0.004 l/min; the test
/// `the_fast_curve_is_the_models_blocked_port_leakage` bounds it). One pilot solve instead
/// of one per point makes a curve about 40 times cheaper.
pub fn model_leakage(
    p_s: f64,
    p_t: f64,
) -> impl Fn(&Parameters, &[f64]) -> Result<Vec<f64>, ModelError> + Sync {
    move |p, x_s| {
        if let Some(&x) = x_s.iter().find(|x| !x.is_finite()) {
            return Err(ModelError::NonFiniteInput {
                name: "x_s",
                value: x,
            });
        }
        let q_pilot = blocked_port_leakage(p, 0.0, p_s, p_t)?.q_pilot;
        let d = servovalve::params::check(p)?;
        let asm = Assembly::new(*p, d, Layout::new(p, false));
        Ok(x_s
            .iter()
            .map(|&x| steady::spool_leakage(&asm, x, p_s, p_t).0 + q_pilot)
            .collect())
    }
}

/// Settings of the identification.
#[derive(Debug, Clone, PartialEq)]
pub struct FitOptions {
    pub names: Vec<String>,
    /// Smallest singular value of the scaled Jacobian, relative to the largest, kept.
    pub rel_sv_min: f64,
    pub max_correlation: f64,
    /// Largest standard error of a scaled coordinate (on a log one 1 is a factor 2.7; on a
    /// lap, its start value or 1 um) for which it is fitted; a coordinate known worse is held
    /// (a pair's half-difference never is: see `leakage/coords.rs`).
    pub max_theta_sd: f64,
    /// Confidence level of the intervals.
    pub confidence: f64,
    /// Residual SD over the curve's noise SD above which the model does not follow it.
    pub lack_of_fit_ratio: f64,
    /// Significance of each structure test of the residuals (runs, lag-1; see
    /// `leakage/structure.rs`): a fit that follows the curve fails either with probability
    /// at most about `2 alpha`.
    pub structure_alpha: f64,
    /// Check the Wald intervals against the profile likelihood (and use the profile's).
    pub profile: bool,
}

impl Default for FitOptions {
    fn default() -> Self {
        FitOptions {
            names: DEFAULT_FIT.iter().map(|s| s.to_string()).collect(),
            rel_sv_min: 1e-4,
            max_correlation: 0.995,
            max_theta_sd: 1.0,
            confidence: 0.95,
            lack_of_fit_ratio: 1.5,
            structure_alpha: 0.01,
            profile: true,
        }
    }
}

/// How an interval was obtained.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum IntervalMethod {
    /// Linearised at the optimum.
    Wald,
    /// At least one end from the profile likelihood.
    Profile,
}

impl IntervalMethod {
    pub fn name(self) -> &'static str {
        match self {
            IntervalMethod::Wald => "wald",
            IntervalMethod::Profile => "profile",
        }
    }
}

/// A fitted parameter with its confidence interval (SI units).
#[derive(Debug, Clone, PartialEq)]
pub struct Fitted {
    pub name: String,
    pub start: f64,
    pub value: f64,
    pub ci_low: f64,
    pub ci_high: f64,
    /// Standard error in the scaled coordinate (linearised).
    pub theta_sd: f64,
    pub method: IntervalMethod,
    /// An end the profile did not reach within its search range (the interval is open
    /// there; the bound given is the search limit).
    pub open_low: bool,
    pub open_high: bool,
    /// A lap whose assignment to a port the curve does not determine (see `ambiguities`):
    /// its value and interval hold for the reported assignment only.
    pub assignment_open: bool,
}

/// A combination of laps the curve determines whatever the assignment of the laps to the
/// ports: a pair's mean, or its half-spread `|a - b| / 2`.
#[derive(Debug, Clone, PartialEq)]
pub struct Combination {
    pub label: String,
    pub value: f64,
    pub ci_low: f64,
    pub ci_high: f64,
    pub method: IntervalMethod,
}

/// A parameter (or combination) the curve could not determine, held at its start value.
#[derive(Debug, Clone, PartialEq)]
pub struct Held {
    pub name: String,
    pub value: f64,
    pub reason: String,
}

/// The result of an identification.
#[derive(Debug, Clone, PartialEq)]
pub struct LeakageFit {
    pub parameters: Parameters,
    pub fitted: Vec<Fitted>,
    pub combinations: Vec<Combination>,
    pub held: Vec<Held>,
    /// The fitted coordinates (parameters and lap combinations) in the correlation's order.
    pub coordinates: Vec<String>,
    pub correlation: Vec<Vec<f64>>,
    /// Residual figures of the paper (l/min): mean of |error|, max |error|, RMS.
    pub mean_error_lpm: f64,
    pub max_error_lpm: f64,
    pub rms_error_lpm: f64,
    /// Same before the fit (start parameters).
    pub start_mean_error_lpm: f64,
    pub start_max_error_lpm: f64,
    /// The curve's noise SD (l/min) from its repeats or, without enough, differences of
    /// neighbouring points (see `noise_source`), when it has enough points; the residual SD
    /// `sqrt(SSR / (n - p))`; their ratio.
    pub noise_lpm: Option<f64>,
    /// Where `noise_lpm` comes from (a difference-based noise may be inflated by the
    /// curve's bends).
    pub noise_source: Option<NoiseSource>,
    pub residual_sd_lpm: f64,
    pub noise_ratio: Option<f64>,
    /// The structure tests of the residuals ordered by spool position (runs test, lag-1
    /// autocovariance against `noise_lpm`), at `structure_alpha` each.
    pub structure: Structure,
    /// The model cannot follow the curve: a structure test fails, or the residual SD is
    /// above `lack_of_fit_ratio` noise SDs.
    pub lack_of_fit: bool,
    /// The intervals mean what they say: no lack of fit and a converged minimizer.
    pub intervals_trustworthy: bool,
    pub converged: bool,
    /// What the user must know before using the values (lack of fit, no convergence).
    pub warnings: Vec<String>,
    /// Assignments the curve does not determine (ports exchanged, a pair reversed).
    pub ambiguities: Vec<String>,
    pub x_s: Vec<f64>,
    pub q_measured: Vec<f64>,
    pub q_fitted: Vec<f64>,
    pub q_start: Vec<f64>,
    pub evaluations: usize,
    pub termination: String,
}

/// Why an identification could not be done.
#[derive(Debug, Clone, PartialEq)]
pub enum FitError {
    BadInput(String),
    Model(ModelError),
}

impl std::fmt::Display for FitError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            FitError::BadInput(s) => write!(f, "{s}"),
            FitError::Model(e) => {
                write!(f, "the leakage model failed at the start parameters: {e}")
            }
        }
    }
}

impl std::error::Error for FitError {}

/// The optimum's linearisation: Jacobian and covariance of the free coordinates.
struct Linearised {
    free: Vec<usize>,
    j: DMatrix<f64>,
    cov: Option<DMatrix<f64>>,
    s2: f64,
}

fn linearise(pr: &Problem, m: &Minimum, held: &[Option<f64>], n: usize) -> Linearised {
    let free: Vec<usize> = (0..held.len()).filter(|&i| held[i].is_none()).collect();
    let th: Vec<f64> = free.iter().map(|&i| m.theta[i]).collect();
    let j = pr.jacobian_at(&th);
    let s2 = m.ssr / n.saturating_sub(free.len()).max(1) as f64;
    let cov = crate::lsq::covariance(&j, m.ssr, n);
    Linearised { free, j, cov, s2 }
}

/// Identifies the parameters in `opts.names` from the curve `q` (m^3/s) at spool positions
/// `x_s` (m); see the module docs.
pub fn fit_leakage(
    model: &LeakageModel,
    start: &Parameters,
    x_s: &[f64],
    q: &[f64],
    opts: &FitOptions,
) -> Result<LeakageFit, FitError> {
    if x_s.len() != q.len() {
        return Err(FitError::BadInput(format!(
            "{} positions but {} leakage values",
            x_s.len(),
            q.len()
        )));
    }
    if let Some(i) = (0..x_s.len()).find(|&i| !(x_s[i].is_finite() && q[i].is_finite())) {
        return Err(FitError::BadInput(format!(
            "point {} of the curve is not finite (x_s = {}, q = {})",
            i + 1,
            x_s[i],
            q[i]
        )));
    }
    if !(opts.confidence > 0.0 && opts.confidence < 1.0) {
        return Err(FitError::BadInput(format!(
            "the confidence must be in (0, 1), not {}",
            opts.confidence
        )));
    }
    if !(opts.structure_alpha > 0.0 && opts.structure_alpha < 1.0) {
        return Err(FitError::BadInput(format!(
            "the significance of the structure tests (structure_alpha) must be in (0, 1), not {}",
            opts.structure_alpha
        )));
    }
    let coords = coords::build(&opts.names, start)?;
    let n = x_s.len();
    if n <= coords.len() {
        return Err(FitError::BadInput(format!(
            "{n} points cannot determine {} parameters",
            coords.len()
        )));
    }
    let q_start = model(start, x_s).map_err(FitError::Model)?;
    if let Some(i) = (0..n).find(|&i| {
        !(q_start
            .get(i)
            .is_some_and(|v| ((v - q[i]) * LPM).is_finite()))
    }) {
        return Err(FitError::BadInput(format!(
            "the leakage model gives no finite residual at the start parameters (point {}, x_s = {:e} m): nothing to fit from",
            i + 1,
            x_s[i]
        )));
    }
    let lim = Limits {
        rel_sv_min: opts.rel_sv_min,
        max_correlation: opts.max_correlation,
        max_theta_sd: opts.max_theta_sd,
    };
    let problem = |held: &[Option<f64>]| Problem {
        model,
        base: *start,
        coords: &coords,
        fixed: held.to_vec(),
        x_s,
        q,
        theta: nalgebra::DVector::zeros(0),
    };
    let mut held_at: Vec<Option<f64>> = vec![None; coords.len()];
    let mut held: Vec<Held> = vec![];
    let mut hold = |held_at: &mut Vec<Option<f64>>,
                    j: &DMatrix<f64>,
                    free: &[usize],
                    k: usize,
                    why: String| {
        let reason = match coords::partner(j, k) {
            Some((i, c)) if c.abs() > 0.9 => format!(
                "{why}; not separable from {} (column correlation {c:+.3})",
                coords[free[i]].label
            ),
            _ => why,
        };
        let c = &coords[free[k]];
        held_at[free[k]] = Some(0.0);
        held.push(Held {
            name: c.label.clone(),
            value: c.start,
            reason,
        });
    };
    // Before the fit: hold what is degenerate at the first start point.
    loop {
        let free: Vec<usize> = (0..coords.len())
            .filter(|&i| held_at[i].is_none())
            .collect();
        if free.is_empty() {
            break;
        }
        let t0 = &coords::starts(&coords, &held_at)[0];
        let th: Vec<f64> = free.iter().map(|&i| t0[i]).collect();
        let j = problem(&held_at).jacobian_at(&th);
        let (k, ratio) = coords::weakest(&j);
        if ratio >= opts.rel_sv_min {
            break;
        }
        hold(
            &mut held_at,
            &j,
            &free,
            k,
            format!("scaled Jacobian singular value ratio {ratio:.1e} at the start"),
        );
    }
    let mut evaluations = 0;
    let run_starts = |held_at: &[Option<f64>], extra: Option<Vec<f64>>| -> Vec<Minimum> {
        let mut s = coords::starts(&coords, held_at);
        s.extend(extra);
        let mut m: Vec<Minimum> = s
            .par_iter()
            .map(|t| minimize(model, start, &coords, held_at.to_vec(), t, x_s, q, 200))
            .collect();
        m.sort_by(|a, b| a.ssr.total_cmp(&b.ssr));
        m
    };
    // Fit, check the optimum, hold and refit while something is undetermined.
    let (minima, lin) = loop {
        let minima = run_starts(&held_at, None);
        evaluations += minima.iter().map(|m| m.evaluations).sum::<usize>();
        let lin = linearise(&problem(&held_at), &minima[0], &held_at, n);
        if lin.free.is_empty() {
            break (minima, lin);
        }
        let labels: Vec<&str> = lin.free.iter().map(|&i| coords[i].label.as_str()).collect();
        let halves: Vec<bool> = lin
            .free
            .iter()
            .map(|&i| coords[i].half_difference)
            .collect();
        match coords::undetermined(&lin.j, lin.cov.as_ref(), &labels, &halves, &lim) {
            Some((k, why)) => hold(&mut held_at, &lin.j, &lin.free.clone(), k, why),
            None => break (minima, lin),
        }
    };
    let tq = t_quantile(opts.confidence, (n - lin.free.len()).max(1));
    // Profiles; a better point found on the way restarts the fit from there, once.
    let (minima, lin, ends) = {
        let ends = profile_ends(
            model, start, &coords, &held_at, &minima[0], &lin, tq, x_s, q, opts,
        );
        match ends.1 {
            Some(better) => {
                let minima = run_starts(&held_at, Some(better));
                evaluations += minima.iter().map(|m| m.evaluations).sum::<usize>();
                let lin = linearise(&problem(&held_at), &minima[0], &held_at, n);
                let ends = profile_ends(
                    model, start, &coords, &held_at, &minima[0], &lin, tq, x_s, q, opts,
                );
                (minima, lin, ends.0)
            }
            None => (minima, lin, ends.0),
        }
    };
    let best = &minima[0];
    let fitted_params = params_at(start, &coords, &best.theta);
    let q_fitted = curve(model, &fitted_params, x_s).unwrap_or_else(|| q_start.clone());
    let report = Assembled::new(
        &coords, &held_at, best, &minima, &lin, &ends, tq, model, start, x_s, q,
    );
    let errs = |m: &[f64]| {
        let e: Vec<f64> = m
            .iter()
            .zip(q)
            .map(|(a, b)| ((a - b) * LPM).abs())
            .collect();
        (
            e.iter().sum::<f64>() / e.len() as f64,
            e.iter().fold(0.0f64, |a, &b| a.max(b)),
            (e.iter().map(|x| x * x).sum::<f64>() / e.len() as f64).sqrt(),
        )
    };
    let (m, mx, rms) = errs(&q_fitted);
    let (m0, mx0, _) = errs(&q_start);
    let noise = structure::curve_noise(x_s, q);
    let noise_lpm = noise.map(|n| n.sd * LPM);
    let noise_source = noise.map(|n| n.source);
    let residual_sd_lpm = lin.s2.sqrt();
    let noise_ratio = noise_lpm.filter(|&s| s > 0.0).map(|s| residual_sd_lpm / s);
    let residuals: Vec<f64> = q_fitted.iter().zip(q).map(|(a, b)| (a - b) * LPM).collect();
    let structure = Structure::of(
        x_s,
        &residuals,
        noise_lpm.filter(|&s| s > 0.0),
        opts.structure_alpha,
    );
    let ratio_fails = noise_ratio.is_some_and(|r| r > opts.lack_of_fit_ratio);
    let lack_of_fit = ratio_fails || structure.fails();
    let noise_words = match noise_source {
        Some(NoiseSource::Repeats) => "from the raw scatter of its repeat measurements",
        _ => "from differences of neighbouring points, no repeats: may be inflated by the curve's bends, which makes the tests against it conservative",
    };
    let mut warnings = vec![];
    if lack_of_fit {
        let worst = (0..n)
            .max_by(|&a, &b| residuals[a].abs().total_cmp(&residuals[b].abs()))
            .expect("points");
        let mut why = vec![];
        if ratio_fails {
            why.push(format!(
                "the residual SD {residual_sd_lpm:.4} l/min is {:.1} times the curve's own noise",
                noise_ratio.unwrap_or(f64::NAN)
            ));
        }
        if let Some(t) = structure.runs.filter(|_| structure.runs_fail()) {
            why.push(format!(
                "the residuals ordered by spool position change sign {} times where {:.1} +- {:.1} are expected of noise (runs test p = {:.1e} < {})",
                t.runs - 1,
                t.expected - 1.0,
                t.sd,
                t.p_value,
                opts.structure_alpha
            ));
        }
        if let Some(t) = structure.lag1.filter(|_| structure.lag1_fail()) {
            why.push(format!(
                "neighbouring residuals correlate (lag-1 autocorrelation {:.2}; autocovariance {:.1} SDs above zero against the noise, p = {:.1e} < {})",
                t.autocorrelation, t.z, t.p_value, opts.structure_alpha
            ));
        }
        warnings.push(format!(
            "lack of fit: {}; the curve's noise is {:.4} l/min ({noise_words}); the model cannot follow this curve (largest misfit {:+.4} l/min = {:.1} noise SDs at x_s = {:.3e} m), so the values describe the nearest curve the model can make and their intervals are not trustworthy",
            why.join("; "),
            noise_lpm.unwrap_or(f64::NAN),
            residuals[worst],
            residuals[worst].abs() / noise_lpm.unwrap_or(f64::NAN),
            x_s[worst]
        ));
    }
    if !best.converged {
        warnings.push(format!(
            "Levenberg-Marquardt stopped without meeting its convergence tests ({}): the values are the best point found, the intervals are not trustworthy",
            best.termination
        ));
    }
    if noise_lpm.is_none() {
        warnings.push(
            "the curve has too few distinct points to estimate its noise: of the lack-of-fit tests only the runs test is made"
                .into(),
        );
    }
    held.extend(report.held);
    Ok(LeakageFit {
        parameters: fitted_params,
        fitted: report.fitted,
        combinations: report.combinations,
        held,
        coordinates: lin.free.iter().map(|&i| coords[i].label.clone()).collect(),
        correlation: report.correlation,
        mean_error_lpm: m,
        max_error_lpm: mx,
        rms_error_lpm: rms,
        start_mean_error_lpm: m0,
        start_max_error_lpm: mx0,
        noise_lpm,
        noise_source,
        residual_sd_lpm,
        noise_ratio,
        structure,
        lack_of_fit,
        intervals_trustworthy: !lack_of_fit && best.converged,
        converged: best.converged,
        warnings,
        ambiguities: report.ambiguities,
        x_s: x_s.to_vec(),
        q_measured: q.to_vec(),
        q_fitted,
        q_start,
        evaluations,
        termination: best.termination.clone(),
    })
}

/// The interval ends of every free coordinate (theta; Wald, or the profile's where they
/// disagree), and a better point if a profile found one.
#[allow(clippy::too_many_arguments)]
fn profile_ends(
    model: &LeakageModel,
    start: &Parameters,
    coords: &[Coord],
    held_at: &[Option<f64>],
    best: &Minimum,
    lin: &Linearised,
    tq: f64,
    x_s: &[f64],
    q: &[f64],
    opts: &FitOptions,
) -> (Vec<(profile::End, profile::End)>, Option<Vec<f64>>) {
    let Some(cov) = &lin.cov else {
        return (vec![], None);
    };
    let wald = |k: usize| {
        let sd = cov[(k, k)].max(0.0).sqrt();
        let i = lin.free[k];
        let end = |d: f64| profile::End {
            theta: best.theta[i] + d * tq * sd,
            profiled: false,
            open: false,
        };
        (end(-1.0), end(1.0))
    };
    if !opts.profile {
        return ((0..lin.free.len()).map(wald).collect(), None);
    }
    let setup = ProfileSetup {
        model,
        base: start,
        coords,
        held: held_at,
        theta: &best.theta,
        ssr: best.ssr,
        cov,
        s2: lin.s2,
        tq,
        x_s,
        q,
    };
    let res: Vec<_> = lin.free.par_iter().map(|&i| setup.interval(i)).collect();
    let better = res.iter().find_map(|r| r.1.clone());
    (res.into_iter().map(|r| r.0).collect(), better)
}

/// The reported values assembled from the optimum: per parameter, per combination, the
/// ambiguities and the correlation.
struct Assembled {
    fitted: Vec<Fitted>,
    combinations: Vec<Combination>,
    held: Vec<Held>,
    ambiguities: Vec<String>,
    correlation: Vec<Vec<f64>>,
}

impl Assembled {
    #[allow(clippy::too_many_arguments)]
    fn new(
        coords: &[Coord],
        held_at: &[Option<f64>],
        best: &Minimum,
        minima: &[Minimum],
        lin: &Linearised,
        ends: &[(profile::End, profile::End)],
        tq: f64,
        model: &LeakageModel,
        start: &Parameters,
        x_s: &[f64],
        q: &[f64],
    ) -> Assembled {
        let np = lin.free.len();
        let cov = lin.cov.clone().unwrap_or_else(|| DMatrix::zeros(np, np));
        let sd: Vec<f64> = (0..np).map(|k| cov[(k, k)].max(0.0).sqrt()).collect();
        let correlation = (0..np)
            .map(|a| (0..np).map(|b| cov[(a, b)] / (sd[a] * sd[b])).collect())
            .collect();
        let free_index = |i: usize| lin.free.iter().position(|&j| j == i);
        let p_best = params_at(start, coords, &best.theta);
        let value_of = |p: &Parameters, vr: u32| p.get_real(vr).expect("a real parameter");
        let method = |k: usize| {
            if ends.get(k).is_some_and(|(a, b)| a.profiled || b.profiled) {
                IntervalMethod::Profile
            } else {
                IntervalMethod::Wald
            }
        };
        // Ambiguities: the exact port exchange, and other minima as good as the best.
        let mut ambiguities = vec![];
        let halves: Vec<usize> = (0..coords.len())
            .filter(|&i| coords[i].half_difference && held_at[i].is_none())
            .collect();
        let resolved = |i: usize| {
            free_index(i).is_some_and(|k| coords[i].value(best.theta[i]).abs() > 2.0 * sd[k] * 1e-6)
        };
        let mirror = |theta: &[f64]| {
            let mut m = theta.to_vec();
            for &i in &halves {
                m[i] = coords[i].theta_of(-coords[i].value(theta[i]));
            }
            m
        };
        let mirrored = mirror(&best.theta);
        // Exact up to the root solves' tolerance: far below the noise.
        let exact_mirror = halves
            .iter()
            .any(|&i| coords[i].value(best.theta[i]).abs() > 1e-9)
            && (ssr_of(model, &params_at(start, coords, &mirrored), x_s, q) - best.ssr).abs()
                <= 0.01 * lin.s2;
        if exact_mirror {
            ambiguities.push("exchanging ports A and B ((x_10, x_20) <-> (x_30, x_40)) gives the same curve exactly: a blocked-port curve determines the laps as two pairs, not which pair is port A's; the laps are reported in one assignment, the pairs' means and half-spreads in either".to_string());
        }
        let distinct = |a: &[f64], b: &[f64]| {
            lin.free
                .iter()
                .enumerate()
                .any(|(k, &i)| (a[i] - b[i]).abs() > 3.0 * sd[k].max(1e-3))
        };
        let mut alternatives: Vec<&Minimum> = vec![];
        for m in &minima[1..] {
            let near = (m.ssr - best.ssr) / lin.s2 < tq * tq;
            let new = distinct(&m.theta, &best.theta)
                && distinct(&m.theta, &mirrored)
                && alternatives
                    .iter()
                    .all(|a| distinct(&m.theta, &a.theta) && distinct(&m.theta, &mirror(&a.theta)));
            if near && new && m.ssr.is_finite() {
                alternatives.push(m);
            }
        }
        for m in &alternatives {
            let p = params_at(start, coords, &m.theta);
            let flipped: Vec<&str> = halves
                .iter()
                .filter(|&&i| {
                    coords[i].value(m.theta[i]).signum() != coords[i].value(best.theta[i]).signum()
                })
                .map(|&i| coords[i].label.as_str())
                .collect();
            let laps: Vec<String> = ["x_10", "x_20", "x_30", "x_40"]
                .iter()
                .filter_map(|n| servovalve::variables::by_name(n).map(|d| (n, d.vr)))
                .map(|(n, vr)| format!("{n} = {:.3e} m", value_of(&p, vr)))
                .collect();
            let what = if flipped.is_empty() {
                "another minimum".to_string()
            } else {
                format!("{} reversed", flipped.join(" and "))
            };
            ambiguities.push(format!(
                "the curve fits as well with {what} (sum of squares {:+.1} s^2, within the {:.1} of the confidence level): {}; the sign of each pair's difference relative to the other's is not determined, and the pairs' laps may be exchanged",
                (m.ssr - best.ssr) / lin.s2,
                tq * tq,
                laps.join(", ")
            ));
        }
        let open_pairs: Vec<usize> = halves
            .iter()
            .copied()
            .filter(|&i| exact_mirror || !alternatives.is_empty() || !resolved(i))
            .collect();
        let interval_of = |i: usize| -> Option<(f64, f64, IntervalMethod, bool, bool)> {
            let k = free_index(i)?;
            let (lo, hi) = ends.get(k)?;
            let (a, b) = (coords[i].value(lo.theta), coords[i].value(hi.theta));
            Some((a.min(b), a.max(b), method(k), lo.open, hi.open))
        };
        // The covariance at each equivalent minimum: the intervals cover them all.
        let alt_lin: Vec<Option<DMatrix<f64>>> = alternatives
            .iter()
            .map(|m| {
                let pr = Problem {
                    model,
                    base: *start,
                    coords,
                    fixed: held_at.to_vec(),
                    x_s,
                    q,
                    theta: nalgebra::DVector::zeros(0),
                };
                let th: Vec<f64> = lin.free.iter().map(|&i| m.theta[i]).collect();
                let j = pr.jacobian_at(&th);
                (j.transpose() * &j).try_inverse().map(|c| c * lin.s2)
            })
            .collect();
        // Per parameter.
        let mut fitted = vec![];
        let mut held = vec![];
        for (ci, c) in coords.iter().enumerate() {
            let Some(k) = free_index(ci) else { continue };
            if c.half_difference {
                continue;
            }
            if c.members.len() == 1 {
                let (mut lo, mut hi, m, ol, oh) = interval_of(ci).unwrap_or((
                    f64::NAN,
                    f64::NAN,
                    IntervalMethod::Wald,
                    false,
                    false,
                ));
                for (alt, cv) in alternatives.iter().zip(&alt_lin) {
                    if let Some(cv) = cv {
                        let d = tq * cv[(k, k)].max(0.0).sqrt();
                        let (a, b) = (c.value(alt.theta[ci] - d), c.value(alt.theta[ci] + d));
                        lo = lo.min(a.min(b));
                        hi = hi.max(a.max(b));
                    }
                }
                fitted.push(Fitted {
                    name: c.label.clone(),
                    start: c.start,
                    value: c.value(best.theta[ci]),
                    ci_low: lo,
                    ci_high: hi,
                    theta_sd: sd[k],
                    method: m,
                    open_low: ol,
                    open_high: oh,
                    assignment_open: false,
                });
                continue;
            }
            // A pair's mean: the laps, with their linear intervals, when the half-difference is
            // fitted too; else the laps are held (only the mean is determined).
            let (a, b) = PAIRS
                .iter()
                .find(|(a, _)| c.label.starts_with(&format!("({a}")))
                .copied()
                .expect("a pair's mean");
            let h = (0..coords.len())
                .find(|&j| {
                    coords[j].half_difference && coords[j].label.starts_with(&format!("({a}"))
                })
                .expect("the pair's half-difference");
            let (va, vb) = (c.members[0].0, c.members[1].0);
            let s_m = match c.scale {
                Scale::Linear(s) => s,
                Scale::Log => 1.0,
            };
            let s_h = 1e-6;
            let open = open_pairs.contains(&h);
            match free_index(h) {
                Some(kh) => {
                    // a = m + h, b = m - h: the box of the two coordinates' intervals (the
                    // half-difference's may come from its profile, where the linearisation
                    // through a weakly determined difference would be far too wide).
                    let (m_lo, m_hi, m_method, _, _) = interval_of(ci).expect("a free mean");
                    let (h_lo, h_hi, h_method, _, _) =
                        interval_of(h).expect("a free half-difference");
                    let method = m_method.max_with(h_method);
                    for (name, vr, sign) in [(a, va, 1.0), (b, vb, -1.0)] {
                        let var = s_m * s_m * cov[(k, k)]
                            + s_h * s_h * cov[(kh, kh)]
                            + 2.0 * sign * s_m * s_h * cov[(k, kh)];
                        let v = value_of(&p_best, vr);
                        let (lo, hi) = if sign > 0.0 {
                            (m_lo + h_lo, m_hi + h_hi)
                        } else {
                            (m_lo - h_hi, m_hi - h_lo)
                        };
                        fitted.push(Fitted {
                            name: name.to_string(),
                            start: value_of(start, vr),
                            value: v,
                            ci_low: lo.min(v),
                            ci_high: hi.max(v),
                            theta_sd: var.max(0.0).sqrt() / value_of(start, vr).abs().max(1e-6),
                            method,
                            open_low: false,
                            open_high: false,
                            assignment_open: open,
                        });
                    }
                }
                None => {
                    for (name, vr) in [(a, va), (b, vb)] {
                        held.push(Held {
                            name: name.to_string(),
                            value: value_of(&p_best, vr),
                            reason: format!(
                                "only the mean ({a} + {b})/2 is determined (see the combinations); their difference is held at the start's {:.3e} m",
                                value_of(start, va) - value_of(start, vb)
                            ),
                        });
                    }
                }
            }
        }
        // The combinations, over every equivalent minimum.
        let mut combinations = vec![];
        for (ci, c) in coords.iter().enumerate() {
            if c.members.len() != 2 || free_index(ci).is_none() {
                continue;
            }
            let Some((mut lo, mut hi, mut method, _, _)) = interval_of(ci) else {
                continue;
            };
            let mut value = c.value(best.theta[ci]);
            if c.half_difference {
                // The half-spread |a - b| / 2: the interval of the half-difference folded at 0.
                let fold = |lo: f64, hi: f64| {
                    if lo <= 0.0 && hi >= 0.0 {
                        (0.0, lo.abs().max(hi.abs()))
                    } else {
                        (lo.abs().min(hi.abs()), lo.abs().max(hi.abs()))
                    }
                };
                (lo, hi) = fold(lo, hi);
                value = value.abs();
            }
            let k = free_index(ci).expect("free");
            for (m, cv) in alternatives.iter().zip(&alt_lin) {
                let Some(cv) = cv else { continue };
                let v = c.value(m.theta[ci]);
                let scale = match c.scale {
                    Scale::Linear(s) => s,
                    Scale::Log => f64::NAN,
                };
                let half = tq * cv[(k, k)].max(0.0).sqrt() * scale;
                let (a, b) = if c.half_difference {
                    let (a, b) = (v - half, v + half);
                    if a <= 0.0 && b >= 0.0 {
                        (0.0, a.abs().max(b.abs()))
                    } else {
                        (a.abs().min(b.abs()), a.abs().max(b.abs()))
                    }
                } else {
                    (v - half, v + half)
                };
                lo = lo.min(a);
                hi = hi.max(b);
                method = IntervalMethod::Wald.max_with(method);
            }
            let label = if c.half_difference {
                let inner = c
                    .label
                    .trim_start_matches('(')
                    .split(")/2")
                    .next()
                    .unwrap_or("");
                format!("|{inner}|/2")
            } else {
                c.label.clone()
            };
            combinations.push(Combination {
                label,
                value,
                ci_low: lo,
                ci_high: hi,
                method,
            });
        }
        Assembled {
            fitted,
            combinations,
            held,
            ambiguities,
            correlation,
        }
    }
}

impl IntervalMethod {
    /// Profile if either is.
    fn max_with(self, other: IntervalMethod) -> IntervalMethod {
        if self == IntervalMethod::Profile || other == IntervalMethod::Profile {
            IntervalMethod::Profile
        } else {
            IntervalMethod::Wald
        }
    }
}
