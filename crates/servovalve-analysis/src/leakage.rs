//! Identification of the spool's metering parameters from a blocked-port leakage curve.
//!
//! The paper (section 4) calibrates the spool-valve flow parameters on the measured leakage
//! curve. Here: the model's steady blocked-port leakage ([`blocked_port_leakage`], total
//! flow to tank including the pilot flow) is fitted to the measured curve by
//! Levenberg-Marquardt (the `levenberg-marquardt` crate), starting from the given parameter
//! set, in scaled coordinates: a positive parameter `p = p0 exp(theta)` (log scale), a lap
//! `x = x0 + theta max(|x0|, 1 um)` (relative scale, laps may change sign). Residuals are in
//! l/min, the Jacobian is by central differences in theta.
//!
//! Not every parameter can be told apart by one curve: the A-side pair (x_10, x_20) and the
//! B-side pair (x_30, x_40) enter the total leakage symmetrically, and e, delta and k_t can
//! compensate one another. Before the fit, and again at the optimum, the scaled Jacobian's
//! singular values are examined: while the smallest is below `rel_sv_min` of the largest,
//! or a fitted parameter's correlation with another exceeds `max_correlation`, or its
//! standard error in theta exceeds `max_theta_sd`, the parameter that loads the weakest
//! singular direction most is held at its start value (reported with the parameter it cannot
//! be separated from) and the fit is redone. Likewise when two laps that close together fit
//! as well exchanged (a second minimum the local intervals cannot show): the second is held. Confidence intervals come from the covariance
//! `s^2 (J^T J)^-1` at the optimum, `s^2 = SSR / (n - p)`, with a Student-t quantile.

use levenberg_marquardt::{LeastSquaresProblem, LevenbergMarquardt, TerminationReason};
use nalgebra::{storage::Owned, DMatrix, DVector, Dyn};
use rayon::prelude::*;

use servovalve::params::Parameters;
use servovalve::valve::{blocked_port_leakage, ModelError};
use servovalve::variables::by_name;

/// Parameters fitted by default, most important first (a later one is held before an
/// earlier one when the curve cannot separate them).
pub const DEFAULT_FIT: [&str; 6] = ["e", "d_r", "x_10", "x_20", "x_30", "x_40"];

/// The leakage model: total flow to tank (m^3/s) at spool position x_s (m).
pub type LeakageModel = dyn Fn(&Parameters, f64) -> Result<f64, ModelError> + Sync;

/// The model's own blocked-port leakage at supply `p_s` and tank `p_t` (absolute Pa).
pub fn model_leakage(
    p_s: f64,
    p_t: f64,
) -> impl Fn(&Parameters, f64) -> Result<f64, ModelError> + Sync {
    move |p, x| blocked_port_leakage(p, x, p_s, p_t).map(|l| l.q_total)
}

/// Settings of the identification.
#[derive(Debug, Clone, PartialEq)]
pub struct FitOptions {
    pub names: Vec<String>,
    /// Smallest singular value of the scaled Jacobian, relative to the largest, kept.
    pub rel_sv_min: f64,
    pub max_correlation: f64,
    /// Largest standard error of a scaled parameter (on a log one 0.1 is a factor 1.1; on a
    /// lap, a tenth of its start value): a parameter known worse than that is held.
    pub max_theta_sd: f64,
    /// Confidence level of the intervals.
    pub confidence: f64,
}

impl Default for FitOptions {
    fn default() -> Self {
        FitOptions {
            names: DEFAULT_FIT.iter().map(|s| s.to_string()).collect(),
            rel_sv_min: 1e-4,
            max_correlation: 0.995,
            max_theta_sd: 0.1,
            confidence: 0.95,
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
    /// Standard error in the scaled coordinate.
    pub theta_sd: f64,
}

/// A parameter the curve could not determine, held at its start value.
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
    pub held: Vec<Held>,
    /// Correlation matrix of the fitted parameters (in `fitted` order).
    pub correlation: Vec<Vec<f64>>,
    /// Residual figures of the paper (l/min): mean of |error|, max |error|, RMS.
    pub mean_error_lpm: f64,
    pub max_error_lpm: f64,
    pub rms_error_lpm: f64,
    /// Same before the fit (start parameters).
    pub start_mean_error_lpm: f64,
    pub start_max_error_lpm: f64,
    pub x_s: Vec<f64>,
    pub q_measured: Vec<f64>,
    pub q_fitted: Vec<f64>,
    pub q_start: Vec<f64>,
    pub evaluations: usize,
    pub termination: String,
    /// Discrete ambiguities: pairs of laps that fit as well exchanged (their values are
    /// determined, their assignment to ports A and B is not).
    pub ambiguities: Vec<String>,
}

/// Why an identification could not be done.
#[derive(Debug, Clone, PartialEq)]
pub enum FitError {
    BadInput(String),
    Model(ModelError),
    /// The minimizer ended without meeting its convergence tests.
    NotConverged(String),
}

impl std::fmt::Display for FitError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            FitError::BadInput(s) => write!(f, "{s}"),
            FitError::Model(e) => {
                write!(f, "the leakage model failed at the start parameters: {e}")
            }
            FitError::NotConverged(s) => write!(f, "{s}"),
        }
    }
}

impl std::error::Error for FitError {}

#[derive(Debug, Clone, Copy)]
enum Scale {
    Log,
    Linear(f64),
}

#[derive(Debug, Clone)]
struct Coord {
    name: String,
    vr: u32,
    start: f64,
    scale: Scale,
}

impl Coord {
    fn value(&self, theta: f64) -> f64 {
        match self.scale {
            Scale::Log => self.start * theta.exp(),
            Scale::Linear(s) => self.start + theta * s,
        }
    }
}

const LPM: f64 = 60000.0;
const FAILED_RESIDUAL: f64 = 1e6;

struct Problem<'a> {
    model: &'a LeakageModel,
    base: Parameters,
    coords: Vec<Coord>,
    x_s: &'a [f64],
    q: &'a [f64],
    theta: DVector<f64>,
}

impl Problem<'_> {
    fn params_at(&self, theta: &[f64]) -> Parameters {
        let mut p = self.base;
        for (c, &t) in self.coords.iter().zip(theta) {
            p.set_real(c.vr, c.value(t));
        }
        p
    }
    fn curve(&self, theta: &[f64]) -> Option<Vec<f64>> {
        let p = self.params_at(theta);
        self.x_s
            .par_iter()
            .map(|&x| (self.model)(&p, x).ok())
            .collect()
    }
    fn residuals_at(&self, theta: &[f64]) -> Option<DVector<f64>> {
        let c = self.curve(theta)?;
        Some(DVector::from_iterator(
            c.len(),
            c.iter().zip(self.q).map(|(m, q)| (m - q) * LPM),
        ))
    }
    fn jacobian_at(&self, theta: &[f64]) -> Option<DMatrix<f64>> {
        let h = 1e-4;
        let mut j = DMatrix::zeros(self.x_s.len(), theta.len());
        for k in 0..theta.len() {
            let (mut a, mut b) = (theta.to_vec(), theta.to_vec());
            a[k] += h;
            b[k] -= h;
            let (ra, rb) = (self.residuals_at(&a)?, self.residuals_at(&b)?);
            j.set_column(k, &((ra - rb) / (2.0 * h)));
        }
        // A non-finite entry is a failed evaluation, not a direction.
        Some(j).filter(|j| j.iter().all(|v| v.is_finite()))
    }
}

impl LeastSquaresProblem<f64, Dyn, Dyn> for Problem<'_> {
    type ResidualStorage = Owned<f64, Dyn>;
    type JacobianStorage = Owned<f64, Dyn, Dyn>;
    type ParameterStorage = Owned<f64, Dyn>;
    fn set_params(&mut self, x: &DVector<f64>) {
        self.theta.copy_from(x);
    }
    fn params(&self) -> DVector<f64> {
        self.theta.clone()
    }
    fn residuals(&self) -> Option<DVector<f64>> {
        // A parameter set the model refuses is a barrier, not an abort.
        Some(
            self.residuals_at(self.theta.as_slice())
                .unwrap_or_else(|| DVector::from_element(self.x_s.len(), FAILED_RESIDUAL)),
        )
    }
    fn jacobian(&self) -> Option<DMatrix<f64>> {
        self.jacobian_at(self.theta.as_slice())
    }
}

/// Why Levenberg-Marquardt stopped, in words (not the crate's variant names).
pub fn termination_text(t: &TerminationReason) -> String {
    match t {
        TerminationReason::User("jacobian") => {
            "the model could not be evaluated next to a trial parameter set (for the Jacobian)".into()
        }
        TerminationReason::User(_) => {
            "the model could not be evaluated at a trial parameter set".into()
        }
        TerminationReason::Numerical(what) => format!("a non-finite value appeared ({what})"),
        TerminationReason::ResidualsZero => "converged (zero residuals)".into(),
        TerminationReason::Orthogonal => "converged (gradient test)".into(),
        TerminationReason::Converged { .. } => "converged".into(),
        TerminationReason::NoImprovementPossible(what) => {
            format!("no further improvement possible ({what} at machine precision)")
        }
        TerminationReason::LostPatience => "the evaluation budget ran out".into(),
        other => format!("{other:?}"),
    }
}

/// Two-sided Student-t quantile: the `t > 0` with `P(|T| <= t) = confidence` for `dof`
/// degrees of freedom, accurate to about 1e-12 relative for every `dof >= 1` (NaN when
/// `dof == 0` or `confidence` is not in (0, 1)).
///
/// The two-sided tail of Student's t is a regularized incomplete beta function,
/// `P(|T| > t) = I_x(dof/2, 1/2)` with `x = dof / (dof + t^2)` ([`beta_regularized`]); it
/// decreases strictly in `t`, so `t` is found by bracketing (doubling an upper bound) and
/// bisection to the last bits.
pub fn t_quantile(confidence: f64, dof: usize) -> f64 {
    if dof == 0 || !(confidence > 0.0 && confidence < 1.0) {
        return f64::NAN;
    }
    let v = dof as f64;
    let alpha = 1.0 - confidence;
    // x and 1 - x are both formed directly, so neither loses digits near 0.
    let tail = |t: f64| beta_regularized(v / (v + t * t), t * t / (v + t * t), 0.5 * v, 0.5);
    let (mut lo, mut hi) = (0.0f64, 1.0f64);
    while tail(hi) > alpha {
        lo = hi;
        hi *= 2.0;
        if !hi.is_finite() {
            return f64::INFINITY;
        }
    }
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        if tail(mid) > alpha {
            lo = mid
        } else {
            hi = mid
        }
    }
    0.5 * (lo + hi)
}

/// `ln Gamma(z)` for `z > 0`: the recurrence `Gamma(z) = Gamma(z + 1) / z` up to `z >= 10`,
/// then Stirling's series to the `z^-9` term (truncation below 2e-14 there).
fn ln_gamma(z: f64) -> f64 {
    let (mut z, mut shift) = (z, 1.0f64);
    while z < 10.0 {
        shift *= z;
        z += 1.0;
    }
    let w = 1.0 / (z * z);
    let series = (1.0 / 12.0
        + w * (-1.0 / 360.0 + w * (1.0 / 1260.0 + w * (-1.0 / 1680.0 + w * (1.0 / 1188.0)))))
        / z;
    (z - 0.5) * z.ln() - z + 0.5 * (2.0 * std::f64::consts::PI).ln() + series - shift.ln()
}

/// The regularized incomplete beta function `I_x(a, b)` for `a, b > 0`, `0 <= x <= 1`,
/// given `x` and `y = 1 - x`.
///
/// `I_x(a, b) = x^a (1 - x)^b / (a B(a, b)) / (1 + d_1 / (1 + d_2 / (1 + ...)))` with
/// `d_{2m+1} = -(a + m)(a + b + m) x / ((a + 2m)(a + 2m + 1))` and
/// `d_{2m} = m (b - m) x / ((a + 2m - 1)(a + 2m))`, a continued fraction that converges
/// quickly for `x < (a + 1) / (a + b + 2)`; above, `I_x(a, b) = 1 - I_{1-x}(b, a)`. The
/// fraction is evaluated forwards with the modified Lentz method.
fn beta_regularized(x: f64, y: f64, a: f64, b: f64) -> f64 {
    if x <= 0.0 {
        return 0.0;
    }
    if x >= 1.0 {
        return 1.0;
    }
    if x > (a + 1.0) / (a + b + 2.0) {
        return 1.0 - beta_regularized(y, x, b, a);
    }
    let ln_front = a * x.ln() + b * y.ln() - (ln_gamma(a) + ln_gamma(b) - ln_gamma(a + b));
    const TINY: f64 = 1e-300;
    let guard = |v: f64| if v.abs() < TINY { TINY.copysign(v) } else { v };
    // f = 1 / (1 + d_1 / (1 + d_2 / ...)): Lentz on the fraction 1 + d_1 / (1 + ...).
    let (mut c, mut d) = (1.0, 1.0 / guard(1.0 - (a + b) * x / (a + 1.0)));
    let mut f = d;
    for m in 1..100_000 {
        let m = m as f64;
        for coef in [
            m * (b - m) * x / ((a + 2.0 * m - 1.0) * (a + 2.0 * m)),
            -(a + m) * (a + b + m) * x / ((a + 2.0 * m) * (a + 2.0 * m + 1.0)),
        ] {
            d = 1.0 / guard(1.0 + coef * d);
            c = guard(1.0 + coef / c);
            f *= c * d;
        }
        if (c * d - 1.0).abs() < 1e-16 {
            break;
        }
    }
    (ln_front.exp() * f / a).min(1.0)
}

/// Index of the coordinate that loads the weakest singular direction of `j` most, with
/// the ratio of smallest to largest singular value.
fn weakest(j: &DMatrix<f64>) -> (usize, f64) {
    // Bounded: nalgebra's plain svd() iterates without limit and never ends on some
    // non-finite or extreme matrices; one that does not converge counts as singular.
    let svd = j
        .iter()
        .all(|v| v.is_finite())
        .then(|| j.clone().try_svd(false, true, f64::EPSILON, 10_000))
        .flatten();
    let Some(svd) = svd else {
        return (j.ncols().saturating_sub(1), 0.0);
    };
    let v_t = svd.v_t.expect("requested");
    let (mut kmin, mut smin, mut smax) = (0, f64::INFINITY, 0.0f64);
    for (k, &s) in svd.singular_values.iter().enumerate() {
        smax = smax.max(s);
        if s < smin {
            smin = s;
            kmin = k;
        }
    }
    let row = v_t.row(kmin);
    // Ties (identical columns) go to the later parameter: the earlier one is kept.
    let mut best = 0;
    for i in 0..row.len() {
        if row[i].abs() >= row[best].abs() - 1e-9 {
            best = i;
        }
    }
    (best, if smax > 0.0 { smin / smax } else { 0.0 })
}

/// The other column most aligned with column `k` of `j`, with the cosine of their angle.
fn partner(j: &DMatrix<f64>, k: usize) -> Option<(usize, f64)> {
    let ck = j.column(k);
    (0..j.ncols())
        .filter(|&i| i != k)
        .map(|i| {
            let ci = j.column(i);
            let c = ck.dot(&ci) / (ck.norm() * ci.norm()).max(f64::MIN_POSITIVE);
            (i, c)
        })
        .max_by(|a, b| a.1.abs().total_cmp(&b.1.abs()))
}

/// The laps that close together (x_20 and x_40 with +x_s, x_10 and x_30 with -x_s) limit
/// the two leakage paths alike wherever they sit in their path, so a curve may fit as well
/// with them exchanged: a second minimum that the local confidence intervals cannot show.
/// Returns, for each exchange of fitted laps whose sum of squares is within 4 s^2 of the
/// optimum, the second lap of the pair and why: the report then says that the two values
/// may belong to either port.
fn swap_ambiguities(
    model: &LeakageModel,
    p: &Parameters,
    coords: &[Coord],
    x_s: &[f64],
    q: &[f64],
    ssr: f64,
    s2: f64,
) -> Vec<(&'static str, String)> {
    let fitted = |n: &str| coords.iter().any(|c| c.name == n);
    let mut out = vec![];
    for (a, b) in [("x_20", "x_40"), ("x_10", "x_30")] {
        if !(fitted(a) && fitted(b)) {
            continue;
        }
        let (va, vb) = (by_name(a).expect("lap").vr, by_name(b).expect("lap").vr);
        let (xa, xb) = (p.get_real(va).unwrap_or(0.0), p.get_real(vb).unwrap_or(0.0));
        if (xa - xb).abs() <= 1e-3 * xa.abs().max(xb.abs()) {
            continue;
        }
        let mut sw = *p;
        sw.set_real(va, xb);
        sw.set_real(vb, xa);
        let curve: Option<Vec<f64>> = x_s.par_iter().map(|&x| model(&sw, x).ok()).collect();
        if let Some(c) = curve {
            let ssr_sw: f64 = c.iter().zip(q).map(|(m, q)| ((m - q) * LPM).powi(2)).sum();
            if (ssr_sw - ssr) / s2 < 4.0 {
                out.push((b, format!("{a} = {xa:.3e} m and {b} = {xb:.3e} m fit as well exchanged (sum of squares {:+.1} s^2): the curve cannot tell which is which", (ssr_sw - ssr) / s2)));
            }
        }
    }
    out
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
    let mut coords = vec![];
    for name in &opts.names {
        let def = by_name(name).filter(|d| {
            d.causality == servovalve::variables::Causality::Parameter
                && d.ty == servovalve::variables::VarType::Real
        });
        let def = def
            .ok_or_else(|| FitError::BadInput(format!("'{name}' is not a real model parameter")))?;
        let v = start.get_real(def.vr).expect("a real parameter");
        let scale = if name.starts_with("x_") && name.ends_with('0') {
            Scale::Linear(v.abs().max(1e-6))
        } else if v > 0.0 {
            Scale::Log
        } else {
            return Err(FitError::BadInput(format!(
                "parameter {name} = {v} must be positive to be fitted on a log scale"
            )));
        };
        coords.push(Coord {
            name: name.clone(),
            vr: def.vr,
            start: v,
            scale,
        });
    }
    if x_s.len() <= coords.len() {
        return Err(FitError::BadInput(format!(
            "{} points cannot determine {} parameters",
            x_s.len(),
            coords.len()
        )));
    }
    let base = Problem {
        model,
        base: *start,
        coords: vec![],
        x_s,
        q,
        theta: DVector::zeros(0),
    };
    let q_start = base.curve(&[]).ok_or_else(|| {
        FitError::Model(model(start, x_s[0]).err().unwrap_or(ModelError::BadState {
            reason: "leakage model failed".into(),
        }))
    })?;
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
    let mut held: Vec<Held> = vec![];
    let hold =
        |coords: &mut Vec<Coord>, held: &mut Vec<Held>, j: &DMatrix<f64>, k: usize, why: String| {
            let reason = match partner(j, k) {
                Some((i, c)) if c.abs() > 0.9 => format!(
                    "{why}; not separable from {} (column correlation {c:+.3})",
                    coords[i].name
                ),
                _ => why,
            };
            let c = coords.remove(k);
            held.push(Held {
                name: c.name,
                value: c.start,
                reason,
            });
        };
    // Pre-fit: hold what is degenerate at the start point.
    loop {
        if coords.is_empty() {
            return Err(FitError::BadInput(
                "the curve determines none of the parameters".into(),
            ));
        }
        let pr = Problem {
            model,
            base: *start,
            coords: coords.clone(),
            x_s,
            q,
            theta: DVector::zeros(coords.len()),
        };
        let j = pr.jacobian_at(&vec![0.0; coords.len()]).ok_or_else(|| {
            FitError::BadInput("the model fails next to the start parameters".into())
        })?;
        let (k, ratio) = weakest(&j);
        if ratio >= opts.rel_sv_min {
            break;
        }
        hold(
            &mut coords,
            &mut held,
            &j,
            k,
            format!("scaled Jacobian singular value ratio {ratio:.1e} at the start"),
        );
    }
    // Fit, then check the optimum; hold and refit while something is undetermined.
    loop {
        let pr = Problem {
            model,
            base: *start,
            coords: coords.clone(),
            x_s,
            q,
            theta: DVector::zeros(coords.len()),
        };
        let (pr, report) = LevenbergMarquardt::new().with_patience(200).minimize(pr);
        if !report.termination.was_successful() {
            return Err(FitError::NotConverged(format!(
                "Levenberg-Marquardt stopped without converging after {} evaluations: {}",
                report.number_of_evaluations,
                termination_text(&report.termination)
            )));
        }
        let theta = pr.theta.clone();
        let r = pr
            .residuals_at(theta.as_slice())
            .ok_or_else(|| FitError::BadInput("the model fails at the optimum".into()))?;
        let j = pr
            .jacobian_at(theta.as_slice())
            .ok_or_else(|| FitError::BadInput("the model fails next to the optimum".into()))?;
        let (n, np) = (x_s.len(), coords.len());
        let s2 = r.norm_squared() / (n - np) as f64;
        let (k, ratio) = weakest(&j);
        let jtj = j.transpose() * &j;
        let cov = jtj.clone().try_inverse().map(|m| m * s2);
        // What to hold, if anything: (index, reason). A too strong correlation holds the
        // later member of the pair (the fit list is ordered by importance); a singular
        // Jacobian or a too large standard error holds the weakest direction's parameter.
        let problem: Option<(usize, String)> = match &cov {
            _ if ratio < opts.rel_sv_min => Some((
                k,
                format!("scaled Jacobian singular value ratio {ratio:.1e} at the optimum"),
            )),
            None => Some((k, "J^T J is singular at the optimum".to_string())),
            Some(c) => {
                let sd: Vec<f64> = (0..np).map(|i| c[(i, i)].max(0.0).sqrt()).collect();
                let mut worst: Option<(f64, usize, usize)> = None;
                for a in 0..np {
                    for b in a + 1..np {
                        let rho = c[(a, b)] / (sd[a] * sd[b]);
                        if rho.abs() > opts.max_correlation
                            && worst.is_none_or(|w| rho.abs() > w.0.abs())
                        {
                            worst = Some((rho, a, b));
                        }
                    }
                }
                match worst {
                    Some((rho, a, b)) => Some((
                        b,
                        format!(
                            "correlation {rho:+.3} with {} at the optimum",
                            coords[a].name
                        ),
                    )),
                    None => (0..np)
                        .max_by(|&a, &b| sd[a].total_cmp(&sd[b]))
                        .filter(|&i| sd[i] > opts.max_theta_sd)
                        .map(|i| {
                            (
                                i,
                                format!(
                                    "standard error {:.2} in scaled units at the optimum",
                                    sd[i]
                                ),
                            )
                        }),
                }
            }
        };
        if let Some((which, why)) = problem {
            if np == 1 {
                return Err(FitError::BadInput(format!(
                    "the curve does not determine {}: {why}",
                    coords[0].name
                )));
            }
            hold(&mut coords, &mut held, &j, which, why);
            continue;
        }
        let cov = cov.expect("checked above");
        let tq = t_quantile(opts.confidence, n - np);
        if !tq.is_finite() {
            return Err(FitError::BadInput(format!("no confidence interval at confidence {} with {} degrees of freedom (the confidence must be in (0, 1))", opts.confidence, n - np)));
        }
        let sd: Vec<f64> = (0..np).map(|i| cov[(i, i)].sqrt()).collect();
        let fitted = coords
            .iter()
            .enumerate()
            .map(|(i, c)| {
                let (a, b) = (
                    c.value(theta[i] - tq * sd[i]),
                    c.value(theta[i] + tq * sd[i]),
                );
                Fitted {
                    name: c.name.clone(),
                    start: c.start,
                    value: c.value(theta[i]),
                    ci_low: a.min(b),
                    ci_high: a.max(b),
                    theta_sd: sd[i],
                }
            })
            .collect();
        let correlation = (0..np)
            .map(|a| (0..np).map(|b| cov[(a, b)] / (sd[a] * sd[b])).collect())
            .collect();
        let q_fitted = pr.curve(theta.as_slice()).expect("evaluated above");
        let fitted_params = pr.params_at(theta.as_slice());
        // An exchangeable pair of laps is a second, discrete minimum: both values are
        // determined, only their assignment to the ports is not. Keep this optimum (holding
        // one lap at its start would bias the other and give it a narrow, wrong interval)
        // and report the ambiguity.
        let ambiguities: Vec<String> =
            swap_ambiguities(model, &fitted_params, &coords, x_s, q, r.norm_squared(), s2)
                .into_iter()
                .map(|(_, why)| why)
                .collect();
        let (m, mx, rms) = errs(&q_fitted);
        let (m0, mx0, _) = errs(&q_start);
        return Ok(LeakageFit {
            parameters: fitted_params,
            fitted,
            held,
            correlation,
            mean_error_lpm: m,
            max_error_lpm: mx,
            rms_error_lpm: rms,
            start_mean_error_lpm: m0,
            start_max_error_lpm: mx0,
            x_s: x_s.to_vec(),
            q_measured: q.to_vec(),
            q_fitted,
            q_start,
            evaluations: report.number_of_evaluations,
            termination: termination_text(&report.termination),
            ambiguities,
        });
    }
}
