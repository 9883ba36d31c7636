//! The least-squares side of the diagnosis: sine tests of many parameter sets at once, and
//! the Levenberg-Marquardt fit of one candidate's parameters (see the parent module's docs
//! for the coordinates, weights and bounds).
//!
//! The minimizer sees forward-difference Jacobians at its start and a rank-one secant
//! (Broyden) update of the last Jacobian at each later point (about half the sweeps of new
//! differences each time); the uncertainty at the optimum comes from new differences.
//!
//! Opt-in ([`SENSITIVITIES_ENV`] = `tangent`): every such Jacobian (and the calibration's
//! and the consider covariance's sensitivities) from sensitivity runs instead
//! ([`tangent_at`]: per point the sine test, its last period again on a finer grid where it
//! touches a contact or a limit, and the tangent equations along it,
//! [`servovalve_bench::frf::tangent`]), one run per point whatever the number of
//! parameters, where forward differences take one sine test per point and parameter;
//! where a run fails, forward differences ([`FD_STEP`]) as before. Every parameter the
//! diagnosis fits is a parameter of the right-hand side (the delay is a Pade state, the
//! hysteresis a play operator's state), so none needs differences.
//!
//! The sine tests and sensitivity runs are counted process-wide ([`counts`]).

use std::cell::{Cell, RefCell};
use std::sync::atomic::{AtomicUsize, Ordering};

use levenberg_marquardt::{LeastSquaresProblem, LevenbergMarquardt};
use nalgebra::{storage::Owned, DMatrix, DVector, Dyn};
use rayon::prelude::*;

use super::tuning::{FAILED_RESIDUAL, FD_STEP, SECANT_MIN_STEP, TANGENT_RHS_STEP};
use super::{
    criterion_of, rms, unit_of, CandidateFit, Criterion, DiagnoseOptions, EffectParameter,
    FittedParameter, Hypothesis, Point, PointError,
};
use crate::lsq::{self, t_quantile, Scale};
use servovalve::params::Parameters;
use servovalve_bench::frf::tangent::{sine_test_tangent, Direction};
use servovalve_bench::frf::{sine_test, SineTestConfig};
use servovalve_bench::signal::phase_error;

/// With this environment variable set to `tangent`, the Jacobians come from sensitivity
/// runs ([`tangent_at`]); without it (the default), from forward differences as before.
/// Opt-in: on the blind study's CI cases the sensitivity runs first changed two verdicts;
/// the sensor filter at 1.1 kHz (f_sensor +185 %, "partly explained") came from orbits
/// whose tangent is unstable, now refused (`frf::tangent`: spectral radius of the monodromy
/// matrix), and passes; the small hysteresis still comes out "partly explained" (w_h +3.9 %
/// inside its interval), not yet understood (a guess: the held-out predictive sds, where
/// the hysteresis' two periodic branches make differences large and the tangent small). On
/// the shipped data set the verdict is the same (`tools/bench/diagnose_sensitivities.sh`).
pub const SENSITIVITIES_ENV: &str = "SERVOVALVE_DIAGNOSE_SENSITIVITIES";

/// Sine tests run by the diagnosis (in this process, every thread).
static SINE_TESTS: AtomicUsize = AtomicUsize::new(0);
/// Sensitivity runs (a sine test with its tangent equations, [`tangent_at`]).
static TANGENT_RUNS: AtomicUsize = AtomicUsize::new(0);

/// The sine tests and the sensitivity runs made so far in this process (by every
/// diagnosis in it: a difference of two readings counts one diagnosis exactly when no other
/// runs at the same time, as in the command line).
pub fn counts() -> (usize, usize) {
    (
        SINE_TESTS.load(Ordering::Relaxed),
        TANGENT_RUNS.load(Ordering::Relaxed),
    )
}

/// Sine tests of every set at every point, in parallel; per set, the errors at each point
/// or the first failure.
pub(super) fn simulate(
    cfg: &SineTestConfig,
    sets: &[Parameters],
    pts: &[Point],
) -> Vec<Result<Vec<PointError>, String>> {
    let mut jobs: Vec<(usize, usize)> = (0..sets.len())
        .flat_map(|s| (0..pts.len()).map(move |k| (s, k)))
        .collect();
    // Longest runs (low frequency) first, so the pool stays busy to the end.
    jobs.sort_by(|a, b| {
        pts[a.1]
            .meas
            .frequency_Hz
            .total_cmp(&pts[b.1].meas.frequency_Hz)
    });
    let results: Vec<((usize, usize), Result<PointError, String>)> = jobs
        .par_iter()
        .map(|&(s, k)| {
            let p = pts[k];
            let at = cfg.at_supply(p.supply_Pa);
            SINE_TESTS.fetch_add(1, Ordering::Relaxed);
            let r = sine_test(&sets[s], p.amplitude_pct, p.meas.frequency_Hz, &at, false)
                .map(|(sim, _)| PointError {
                    amplitude_pct: p.amplitude_pct,
                    supply_Pa: p.supply_Pa,
                    frequency_Hz: p.meas.frequency_Hz,
                    gain_error_dB: sim.gain_dB - p.meas.gain_dB,
                    phase_error_deg: phase_error(sim.phase_deg, p.meas.phase_deg),
                })
                .map_err(|e| {
                    format!(
                        "model failed at {} % and {} Hz: {e}",
                        p.amplitude_pct, p.meas.frequency_Hz
                    )
                });
            ((s, k), r)
        })
        .collect();
    let mut out: Vec<Result<Vec<Option<PointError>>, String>> =
        vec![Ok(vec![None; pts.len()]); sets.len()];
    for ((s, k), r) in results {
        match (r, &mut out[s]) {
            (Ok(e), Ok(v)) => v[k] = Some(e),
            (Err(m), o @ Ok(_)) => *o = Err(m),
            (_, Err(_)) => {}
        }
    }
    out.into_iter()
        .map(|r| r.map(|v| v.into_iter().map(|e| e.expect("every job ran")).collect()))
        .collect()
}

/// Weighted residuals: gain errors in dB, phase errors in units of `deg_per_db`.
pub(super) fn weighted(errs: &[PointError], deg_per_db: f64) -> DVector<f64> {
    DVector::from_iterator(
        2 * errs.len(),
        errs.iter()
            .flat_map(|e| [e.gain_error_dB, e.phase_error_deg / deg_per_db]),
    )
}

/// The weighted residuals at the points `pts` of the set `start` with coordinates
/// `coords` at `theta` (clamped to their bounds), and their Jacobian in those coordinates
/// from sensitivity runs ([`sine_test_tangent`], one per point, in parallel); a column is
/// zero where `active` is false. The right-hand side's derivative by central differences
/// of [`TANGENT_RHS_STEP`] in theta (one-sided towards the inside at a bound). An error
/// when a point's run fails (the caller falls back to differences).
pub(super) fn tangent_at(
    cfg: &SineTestConfig,
    pts: &[Point],
    deg_per_db: f64,
    start: &Parameters,
    coords: &[Coord],
    theta: &[f64],
    active: &[bool],
) -> Result<(DVector<f64>, DMatrix<f64>), String> {
    if std::env::var(SENSITIVITIES_ENV).as_deref() != Ok("tangent") {
        return Err(format!(
            "forward differences ({SENSITIVITIES_ENV} is not \"tangent\")"
        ));
    }
    let key: Vec<f64> = coords.iter().zip(theta).map(|(c, &t)| c.clamp(t)).collect();
    let mut base = *start;
    for (c, &t) in coords.iter().zip(&key) {
        base.set_real(c.vr, c.value(t));
    }
    let d = TANGENT_RHS_STEP;
    let cols: Vec<usize> = (0..coords.len()).filter(|&k| active[k]).collect();
    let dirs: Vec<Direction> = cols
        .iter()
        .map(|&k| {
            let c = &coords[k];
            let (lo, hi) = c.bounds();
            let (up, down) = if key[k] + d > hi {
                (0.0, -2.0 * d)
            } else if key[k] - d < lo {
                (2.0 * d, 0.0)
            } else {
                (d, -d)
            };
            let v = c.value(key[k]);
            let at = |e: f64| {
                let mut p = base;
                p.set_real(c.vr, v * e.exp());
                p
            };
            Direction {
                plus: at(up),
                minus: at(down),
                span: up - down,
            }
        })
        .collect();
    let mut order: Vec<usize> = (0..pts.len()).collect();
    order.sort_by(|&a, &b| {
        pts[a]
            .meas
            .frequency_Hz
            .total_cmp(&pts[b].meas.frequency_Hz)
    });
    let runs: Vec<(usize, Result<_, String>)> = order
        .par_iter()
        .map(|&i| {
            let p = pts[i];
            TANGENT_RUNS.fetch_add(1, Ordering::Relaxed);
            let at = cfg.at_supply(p.supply_Pa);
            let r = sine_test_tangent(&base, p.amplitude_pct, p.meas.frequency_Hz, &at, &dirs)
                .map_err(|e| {
                    format!(
                        "sensitivities at {} % and {} Hz: {e}",
                        p.amplitude_pct, p.meas.frequency_Hz
                    )
                });
            (i, r)
        })
        .collect();
    let mut r = DVector::zeros(2 * pts.len());
    let mut j = DMatrix::zeros(2 * pts.len(), coords.len());
    for (i, run) in runs {
        let t = run?;
        let p = pts[i];
        r[2 * i] = t.point.gain_dB - p.meas.gain_dB;
        r[2 * i + 1] = phase_error(t.point.phase_deg, p.meas.phase_deg) / deg_per_db;
        for (c, &k) in cols.iter().enumerate() {
            j[(2 * i, k)] = t.d_gain_dB[c];
            j[(2 * i + 1, k)] = t.d_phase_deg[c] / deg_per_db;
        }
    }
    if !(r.iter().chain(j.iter()).all(|v| v.is_finite())) {
        return Err("a sensitivity run gave a value that is not finite".into());
    }
    Ok((r, j))
}

/// Whether each coordinate of `theta` is inside its bounds (a column of the Jacobian; beyond
/// a bound the model cannot follow it, the column is zero).
fn inside(coords: &[Coord], theta: &[f64]) -> Vec<bool> {
    coords
        .iter()
        .zip(theta)
        .map(|(c, &t)| {
            let (lo, hi) = c.bounds();
            t >= lo && t <= hi
        })
        .collect()
}

/// A fitted effect parameter in the fit's coordinates.
#[derive(Debug, Clone, Copy)]
pub(super) struct Coord {
    pub vr: u32,
    pub par: EffectParameter,
}

impl Coord {
    pub fn bounds(&self) -> (f64, f64) {
        (
            (self.par.min / self.par.typical).ln(),
            (self.par.max / self.par.typical).ln(),
        )
    }
    fn clamp(&self, theta: f64) -> f64 {
        let (lo, hi) = self.bounds();
        theta.clamp(lo, hi)
    }
    pub fn value(&self, theta: f64) -> f64 {
        Scale::Log.value(self.par.typical, self.clamp(theta))
    }
}

/// Everything a fit needs to simulate.
pub(super) struct Setup<'a> {
    pub cfg: SineTestConfig,
    pub train: &'a [Point],
    pub deg_per_db: f64,
}

impl Setup<'_> {
    pub fn params_at(&self, start: &Parameters, coords: &[Coord], theta: &[f64]) -> Parameters {
        let mut p = *start;
        for (c, &t) in coords.iter().zip(theta) {
            p.set_real(c.vr, c.value(t));
        }
        p
    }
    /// Weighted residuals of each set, or why the model failed.
    pub fn try_residuals(&self, sets: &[Parameters]) -> Vec<Result<DVector<f64>, String>> {
        simulate(&self.cfg, sets, self.train)
            .into_iter()
            .map(|r| r.map(|e| weighted(&e, self.deg_per_db)))
            .collect()
    }
    /// The information criterion of weighted residuals `r` over the training points, with
    /// `k` fitted parameters: each amplitude (at each supply pressure) has a noise variance of its own (a bench's
    /// relative noise and a model's misfit differ between amplitudes), so the Gaussian
    /// log-likelihood profiled over those variances gives `sum_a n_a ln(SSR_a / n_a)`, plus
    /// the parameters' charge on all `n` residuals. With one amplitude it is
    /// `n ln(SSR / n) + c k`. A gain at one amplitude (where hysteresis or friction shows)
    /// counts by its ratio there, not drowned in the others' misfit.
    pub fn criterion(&self, c: Criterion, r: &DVector<f64>, k: usize) -> f64 {
        let mut groups: Vec<((f64, f64), f64, usize)> = vec![];
        for (i, p) in self.train.iter().enumerate() {
            let ssr = r[2 * i].powi(2) + r[2 * i + 1].powi(2);
            let key = (p.amplitude_pct, p.supply_Pa);
            match groups.iter_mut().find(|g| g.0 == key) {
                Some(g) => (g.1, g.2) = (g.1 + ssr, g.2 + 2),
                None => groups.push((key, ssr, 2)),
            }
        }
        let n = r.len();
        groups
            .iter()
            .map(|&(_, ssr, m)| criterion_of(c, ssr, m, 0))
            .sum::<f64>()
            + c.penalty(n) * k as f64
    }
    pub fn residuals(&self, sets: &[Parameters]) -> Vec<DVector<f64>> {
        simulate(&self.cfg, sets, self.train)
            .into_iter()
            .map(|r| match r {
                Ok(e) => weighted(&e, self.deg_per_db),
                Err(_) => DVector::from_element(2 * self.train.len(), FAILED_RESIDUAL),
            })
            .collect()
    }
}

/// The least-squares problem of one candidate, with a cache of the last residuals (the
/// Jacobian's forward differences start from them, the minimizer returns to its best
/// point), of the last Jacobian, and of the point
/// where the last Jacobian was made (for the secant update).
struct Fit<'a> {
    setup: &'a Setup<'a>,
    start: Parameters,
    coords: Vec<Coord>,
    theta: DVector<f64>,
    /// The last few residual evaluations (the minimizer returns to earlier points).
    cache: RefCell<Vec<(Vec<f64>, DVector<f64>)>>,
    last_j: RefCell<Option<(Vec<f64>, DMatrix<f64>)>>,
    anchor: RefCell<Option<Anchor>>,
    sweeps: Cell<usize>,
    /// Per coordinate the weight of a prior residual `w theta` appended to the data's (0:
    /// none; see [`fit_with_prior`]).
    prior: Vec<f64>,
}

/// Where the last Jacobian was made: theta, residuals, Jacobian.
type Anchor = (Vec<f64>, DVector<f64>, DMatrix<f64>);

impl Fit<'_> {
    fn clamped(&self, theta: &[f64]) -> Vec<f64> {
        self.coords
            .iter()
            .zip(theta)
            .map(|(c, &t)| c.clamp(t))
            .collect()
    }
    fn residuals_at(&self, theta: &[f64]) -> DVector<f64> {
        let key = self.clamped(theta);
        if let Some((_, r)) = self.cache.borrow().iter().find(|(k, _)| *k == key) {
            return r.clone();
        }
        let p = self.setup.params_at(&self.start, &self.coords, &key);
        self.sweeps.set(self.sweeps.get() + 1);
        let r = self.with_prior(&key, self.setup.residuals(&[p]).remove(0));
        let mut c = self.cache.borrow_mut();
        if c.len() >= 8 {
            c.remove(0);
        }
        c.push((key, r.clone()));
        r
    }
    /// The Jacobian the minimizer sees: at a new point a rank-one secant (Broyden) update of
    /// the last one when the step from it is long enough to measure a difference, else
    /// forward differences. Columns of parameters beyond their bounds are zero.
    fn jacobian_at(&self, theta: &[f64]) -> DMatrix<f64> {
        if let Some((k, j)) = &*self.last_j.borrow() {
            if k.as_slice() == theta {
                return j.clone();
            }
        }
        let r = self.residuals_at(theta);
        let key = self.clamped(theta);
        let secant = self.anchor.borrow().as_ref().and_then(|(ta, ra, ja)| {
            let dt = DVector::from_iterator(key.len(), key.iter().zip(ta).map(|(a, b)| a - b));
            (dt.amax() >= SECANT_MIN_STEP).then(|| {
                let mut j = ja + (&r - ra - ja * &dt) * dt.transpose() / dt.norm_squared();
                for (k, (c, &t)) in self.coords.iter().zip(theta).enumerate() {
                    let (lo, hi) = c.bounds();
                    if t < lo || t > hi {
                        j.column_mut(k).fill(0.0);
                    }
                }
                j
            })
        });
        let j = match secant {
            Some(j) => j,
            None => self.differences_at(theta),
        };
        *self.anchor.borrow_mut() = Some((key, r, j.clone()));
        *self.last_j.borrow_mut() = Some((theta.to_vec(), j.clone()));
        j
    }

    /// The Jacobian from sensitivity runs ([`tangent_at`]; their residuals join the cache),
    /// or by forward differences (towards the inside at a bound) where those fail.
    fn differences_at(&self, theta: &[f64]) -> DMatrix<f64> {
        let key = self.clamped(theta);
        let s = self.setup;
        let active = inside(&self.coords, theta);
        if let Ok((r, j)) = tangent_at(
            &s.cfg,
            s.train,
            s.deg_per_db,
            &self.start,
            &self.coords,
            &key,
            &active,
        ) {
            self.sweeps.set(self.sweeps.get() + 1);
            let r = self.with_prior(&key, r);
            let mut c = self.cache.borrow_mut();
            if !c.iter().any(|(k, _)| *k == key) {
                if c.len() >= 8 {
                    c.remove(0);
                }
                c.push((key.clone(), r));
            }
            return self.with_prior_columns(j, &active);
        }
        let r0 = self.residuals_at(theta);
        let (steps, sets) = self.difference_sets(theta);
        self.sweeps.set(self.sweeps.get() + 1);
        let stepped = steps.iter().enumerate().filter_map(|(k, h)| {
            h.map(|h| {
                let mut t = key.clone();
                t[k] += h;
                t
            })
        });
        let runs = self
            .setup
            .residuals(&sets)
            .into_iter()
            .zip(stepped)
            .map(|(r, t)| self.with_prior(&t, r))
            .collect();
        difference_columns(&r0, &steps, runs)
    }

    /// The data's Jacobian `j` with the prior residuals' rows appended (if any): `w` in its
    /// coordinate's column where that column is active.
    fn with_prior_columns(&self, j: DMatrix<f64>, active: &[bool]) -> DMatrix<f64> {
        let rows: Vec<(usize, f64)> = self
            .prior
            .iter()
            .enumerate()
            .filter(|(_, w)| **w > 0.0)
            .map(|(k, w)| (k, *w))
            .collect();
        if rows.is_empty() {
            return j;
        }
        let n = j.nrows();
        let mut out = j.resize_vertically(n + rows.len(), 0.0);
        for (i, (k, w)) in rows.into_iter().enumerate() {
            if active[k] {
                out[(n + i, k)] = w;
            }
        }
        out
    }

    /// The data's residuals `r` at `theta` with the prior residuals appended (if any).
    fn with_prior(&self, theta: &[f64], r: DVector<f64>) -> DVector<f64> {
        let extra: Vec<f64> = self
            .prior
            .iter()
            .zip(theta)
            .filter(|(w, _)| **w > 0.0)
            .map(|(w, t)| w * t)
            .collect();
        if extra.is_empty() {
            return r;
        }
        let mut v: Vec<f64> = r.iter().copied().collect();
        v.extend(extra);
        DVector::from_vec(v)
    }

    /// The forward-difference steps at `theta` and the parameter sets they need.
    fn difference_sets(&self, theta: &[f64]) -> (Vec<Option<f64>>, Vec<Parameters>) {
        difference_sets(self.setup, &self.start, &self.coords, theta)
    }
}

/// The forward-difference steps at `theta` in coordinates `coords` about `start` (per
/// column: None beyond a bound, else a step towards the inside) and the parameter sets they
/// need.
fn difference_sets(
    setup: &Setup,
    start: &Parameters,
    coords: &[Coord],
    theta: &[f64],
) -> (Vec<Option<f64>>, Vec<Parameters>) {
    let key: Vec<f64> = coords.iter().zip(theta).map(|(c, &t)| c.clamp(t)).collect();
    let steps: Vec<Option<f64>> = coords
        .iter()
        .zip(theta)
        .map(|(c, &t)| {
            let (lo, hi) = c.bounds();
            if t < lo || t > hi {
                None
            } else if t + FD_STEP <= hi {
                Some(FD_STEP)
            } else {
                Some(-FD_STEP)
            }
        })
        .collect();
    let sets = steps
        .iter()
        .enumerate()
        .filter_map(|(k, s)| {
            s.map(|h| {
                let mut t = key.clone();
                t[k] += h;
                setup.params_at(start, coords, &t)
            })
        })
        .collect();
    (steps, sets)
}

/// The Jacobian's columns from the residuals `r0` at the point and those of the sets of
/// [`Fit::difference_sets`] (zero where a column has no step).
fn difference_columns(
    r0: &DVector<f64>,
    steps: &[Option<f64>],
    runs: Vec<DVector<f64>>,
) -> DMatrix<f64> {
    let mut rs = runs.into_iter();
    let mut j = DMatrix::zeros(r0.len(), steps.len());
    for (k, s) in steps.iter().enumerate() {
        if let Some(h) = s {
            let r = rs.next().expect("one run per step");
            j.set_column(k, &((r - r0) / *h));
        }
    }
    j
}

impl LeastSquaresProblem<f64, Dyn, Dyn> for Fit<'_> {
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
        Some(self.residuals_at(self.theta.as_slice()))
    }
    fn jacobian(&self) -> Option<DMatrix<f64>> {
        Some(self.jacobian_at(self.theta.as_slice()))
    }
}

/// A candidate after the scan: where its fit starts, and (if known) the Jacobian there.
pub(super) struct Scanned {
    pub id: Hypothesis,
    pub coords: Vec<Coord>,
    pub theta0: Vec<f64>,
    pub r0: DVector<f64>,
    pub j0: Option<DMatrix<f64>>,
}

/// The first Jacobians of several starts: every column from a sensitivity run at each
/// start ([`tangent_at`], one run per point and start, whatever the number of columns).
/// Where that fails, in one batch of sweeps: the columns of the calibrated base
/// parameters (the first `known.ncols()` coordinates of each start) from `known`, the
/// calibration's Jacobian at the calibrated base (an effect changes them little, and the
/// secant updates mend the rest), the others (the effect's) by new forward differences at
/// each start.
pub(super) fn seed_jacobians(
    setup: &Setup,
    start: &Parameters,
    starts: &mut [Scanned],
    known: Option<&DMatrix<f64>>,
) {
    let mut rest: Vec<&mut Scanned> = vec![];
    for s in starts.iter_mut() {
        let active = inside(&s.coords, &s.theta0);
        match tangent_at(
            &setup.cfg,
            setup.train,
            setup.deg_per_db,
            start,
            &s.coords,
            &s.theta0,
            &active,
        ) {
            Ok((_, j)) if j.nrows() == s.r0.len() => s.j0 = Some(j),
            _ => rest.push(s),
        }
    }
    let k_known = known.map_or(0, |j| j.ncols());
    let mut plans = vec![];
    let mut sets = vec![];
    for s in rest.iter() {
        let (mut steps, mut s_sets) = difference_sets(setup, start, &s.coords, &s.theta0);
        // Drop the known columns' runs (they come first).
        let k = k_known.min(steps.len());
        let known_runs = steps[..k].iter().flatten().count();
        s_sets.drain(..known_runs);
        steps[..k].iter_mut().for_each(|h| *h = None);
        sets.extend(s_sets);
        plans.push(steps);
    }
    let mut runs = setup.residuals(&sets).into_iter();
    for (s, steps) in rest.into_iter().zip(plans) {
        let mine: Vec<DVector<f64>> = runs.by_ref().take(steps.iter().flatten().count()).collect();
        let mut j = difference_columns(&s.r0, &steps, mine);
        if let Some(kj) = known.filter(|kj| kj.nrows() == j.nrows() && k_known <= j.ncols()) {
            j.columns_mut(0, k_known).copy_from(kj);
        }
        s.j0 = Some(j);
    }
}

/// Fits one candidate from its scanned start; returns the fit without held-out figures.
/// `k_held` parameters fitted before on the same data (the base calibration) count in the
/// criterion too. With `intervals`, the standard errors and intervals from new forward
/// differences at the optimum (one sweep per parameter); without, none yet (see
/// [`add_intervals`]).
pub(super) fn fit_candidate(
    setup: &Setup,
    start: &Parameters,
    s: &Scanned,
    opts: &DiagnoseOptions,
    k_held: usize,
    intervals: bool,
) -> CandidateFit {
    fit_impl(
        setup,
        start,
        s,
        opts,
        k_held,
        intervals,
        vec![0.0; s.coords.len()],
    )
}

/// The final estimate of a fit `f` (its model, its training residuals): every base
/// parameter of `base` fitted with its effect's parameters `effect`, each base parameter
/// under a prior of relative size `sigma` about its start-set value (the coordinates'
/// typical values): a prior residual `s theta / ln(1 + sigma)` per base parameter, with `s`
/// the RMS of `f`'s weighted residuals (so the prior weighs as a measurement of that
/// noise). The maximum a posteriori values; the intervals from the posterior precision
/// (the data's and the prior's). The criterion is the data's alone, with every parameter
/// charged.
pub(super) fn fit_with_prior(
    setup: &Setup,
    f: &CandidateFit,
    base: &[Coord],
    effect: &[Coord],
    sigma: f64,
    opts: &DiagnoseOptions,
) -> CandidateFit {
    let mut coords = base.to_vec();
    coords.extend_from_slice(effect);
    let theta0: Vec<f64> = coords
        .iter()
        .map(|c| {
            let v = f.model.get_real(c.vr).unwrap_or(c.par.typical);
            c.clamp((v / c.par.typical).ln())
        })
        .collect();
    let n = f.train_residuals.len();
    let s_noise = (f.ssr / n.saturating_sub(f.parameters.len()).max(1) as f64).sqrt();
    let w = s_noise / sigma.ln_1p();
    let prior = coords
        .iter()
        .enumerate()
        .map(|(i, _)| if i < base.len() { w } else { 0.0 })
        .collect();
    let s = Scanned {
        id: f.id,
        coords,
        theta0,
        r0: f.train_residuals.clone(),
        j0: None,
    };
    fit_impl(setup, &f.model, &s, opts, 0, true, prior)
}

/// [`fit_candidate`] with prior weights per coordinate (see [`fit_with_prior`]; zeros:
/// none). `s.r0` are the data's residuals at the start.
fn fit_impl(
    setup: &Setup,
    start: &Parameters,
    s: &Scanned,
    opts: &DiagnoseOptions,
    k_held: usize,
    intervals: bool,
    prior: Vec<f64>,
) -> CandidateFit {
    let seed = s.j0.as_ref().map(|j| (s.theta0.clone(), j.clone()));
    let mut fit = Fit {
        setup,
        start: *start,
        coords: s.coords.clone(),
        theta: DVector::from_vec(s.theta0.clone()),
        cache: RefCell::new(vec![]),
        last_j: RefCell::new(seed.clone()),
        anchor: RefCell::new(None),
        sweeps: Cell::new(0),
        prior,
    };
    let r0 = fit.with_prior(&fit.clamped(&s.theta0), s.r0.clone());
    fit.cache = RefCell::new(vec![(s.theta0.clone(), r0.clone())]);
    fit.anchor = RefCell::new(seed.map(|(t, j)| (t, r0, j)));
    let (fit, report) = LevenbergMarquardt::new()
        .with_patience(opts.patience.max(1))
        .with_ftol(1e-2)
        .with_xtol(1e-3)
        .minimize(fit);
    let theta = fit.clamped(fit.theta.as_slice());
    let n_data = 2 * setup.train.len();
    let r = fit.residuals_at(&theta).rows(0, n_data).into_owned();
    let g = (0..r.len() / 2).map(|i| r[2 * i]);
    let ph = (0..r.len() / 2).map(|i| r[2 * i + 1] * opts.deg_per_db);
    let mut out = CandidateFit {
        id: s.id,
        parameters: s
            .coords
            .iter()
            .zip(&theta)
            .zip(&s.theta0)
            .map(|((c, &t), &t0)| {
                let (lo, hi) = c.bounds();
                FittedParameter {
                    name: c.par.name.to_string(),
                    unit: unit_of(c.par.name),
                    start: c.value(t0),
                    value: c.value(t),
                    sd: None,
                    ci: None,
                    ci_with_base: None,
                    at_bound: t <= lo + 1e-9 || t >= hi - 1e-9,
                }
            })
            .collect(),
        ssr: r.norm_squared(),
        criterion: setup.criterion(opts.criterion, &r, s.coords.len() + k_held),
        train_rms_dB: rms(g),
        train_rms_deg: rms(ph),
        held_rms_dB: f64::NAN,
        held_rms_deg: f64::NAN,
        held_out: vec![],
        evaluations: 0,
        termination: lsq::termination_text(&report.termination),
        model: setup.params_at(start, &s.coords, &theta),
        jacobian: None,
        intervals: false,
        train_residuals: r,
        held_sd: vec![],
    };
    if intervals {
        // The uncertainty from a new Jacobian, not from the secant estimate.
        let j = fit.differences_at(&theta);
        set_intervals(&mut out, &s.coords, &theta, j, opts, k_held);
    }
    out.evaluations = fit.sweeps.get();
    out
}

/// Standard errors and intervals of `out`'s parameters (coordinates `coords` at `theta`)
/// from the Jacobian `j` of its training residuals there.
fn set_intervals(
    out: &mut CandidateFit,
    coords: &[Coord],
    theta: &[f64],
    j: DMatrix<f64>,
    opts: &DiagnoseOptions,
    k_held: usize,
) {
    let n = out.train_residuals.len();
    let cov = lsq::covariance(&j, out.ssr, n);
    let tq = t_quantile(
        opts.confidence,
        n.saturating_sub(coords.len() + k_held).max(1),
    );
    for (i, (p, c)) in out.parameters.iter_mut().zip(coords).enumerate() {
        let sd_theta = cov
            .as_ref()
            .map(|m| m[(i, i)])
            .filter(|v| v.is_finite() && *v > 0.0 && !p.at_bound)
            .map(f64::sqrt);
        p.sd = sd_theta.map(|sd| sd * p.value);
        p.ci = sd_theta.map(|sd| lsq::wald_interval(Scale::Log, c.par.typical, theta[i], sd, tq));
    }
    out.jacobian = Some(j);
    out.intervals = true;
}

/// The intervals of several fits (each with its coordinates and the number of parameters
/// fitted before on the same data), from a new Jacobian at each optimum: sensitivity runs
/// ([`tangent_at`]), or where those fail new forward differences (one batch of sweeps).
pub(super) fn add_intervals(
    setup: &Setup,
    opts: &DiagnoseOptions,
    jobs: Vec<(&mut CandidateFit, Vec<Coord>, usize)>,
) {
    let mut plans = vec![];
    let mut sets = vec![];
    for (f, coords, k_held) in jobs {
        let theta = theta_of(f, &coords);
        if let Some(j) = tangent_jacobian(setup, f, &coords, &theta) {
            f.evaluations += 1;
            set_intervals(f, &coords, &theta, j, opts, k_held);
            continue;
        }
        let (steps, s) = difference_sets(setup, &f.model, &coords, &theta);
        sets.extend(s);
        plans.push((f, coords, theta, steps, k_held));
    }
    let mut runs = setup.residuals(&sets).into_iter();
    for (f, coords, theta, steps, k_held) in plans {
        let mine: Vec<DVector<f64>> = runs.by_ref().take(steps.iter().flatten().count()).collect();
        let j = difference_columns(&f.train_residuals, &steps, mine);
        f.evaluations += 1;
        set_intervals(f, &coords, &theta, j, opts, k_held);
    }
}

/// A fit's values in its coordinates.
fn theta_of(f: &CandidateFit, coords: &[Coord]) -> Vec<f64> {
    f.parameters
        .iter()
        .zip(coords)
        .map(|(p, c)| (p.value / c.par.typical).ln())
        .collect()
}

/// The Jacobian of the weighted residuals at `at`'s points to fit `f`'s coordinates
/// `coords` at `theta` from sensitivity runs; None where they fail.
fn tangent_jacobian(
    at: &Setup,
    f: &CandidateFit,
    coords: &[Coord],
    theta: &[f64],
) -> Option<DMatrix<f64>> {
    let active = inside(coords, theta);
    tangent_at(
        &at.cfg,
        at.train,
        at.deg_per_db,
        &f.model,
        coords,
        theta,
        &active,
    )
    .ok()
    .map(|(_, j)| j)
}

/// The sensitivities of the weighted residuals at `at`'s points (its `train`, with its
/// configuration) to fit `f`'s coordinates `coords`: from sensitivity runs (one per
/// point), or where those fail by forward differences from the residuals `r0` of `f`'s
/// model there (one sweep of the points per parameter).
pub(super) fn sensitivities(
    at: &Setup,
    f: &CandidateFit,
    coords: &[Coord],
    r0: &DVector<f64>,
) -> DMatrix<f64> {
    let theta = theta_of(f, coords);
    if let Some(j) = tangent_jacobian(at, f, coords, &theta) {
        return j;
    }
    let (steps, sets) = difference_sets(at, &f.model, coords, &theta);
    difference_columns(r0, &steps, at.residuals(&sets))
}

/// The standard deviations (dB, deg) of a fit's prediction at the points `pts` where its
/// errors `f.held_out` are known: `diag(H C H^T)` with `H` the points' weighted residuals'
/// forward differences in the fit's coordinates `coords` (one sweep of `pts` per parameter)
/// and `C` the parameters' covariance from the fit's Jacobian. None without a Jacobian or
/// when `J^T J` is singular.
pub(super) fn predictive_sd(
    setup: &Setup,
    f: &CandidateFit,
    coords: &[Coord],
    pts: &[Point],
) -> Option<Vec<(f64, f64)>> {
    let j = f.jacobian.as_ref()?;
    let cov = lsq::covariance(j, f.ssr, f.train_residuals.len())?;
    if coords.len() != cov.ncols() || f.held_out.len() != pts.len() {
        return None;
    }
    let held = Setup {
        cfg: setup.cfg,
        train: pts,
        deg_per_db: setup.deg_per_db,
    };
    let h = sensitivities(&held, f, coords, &weighted(&f.held_out, setup.deg_per_db));
    let v = (&h * cov * h.transpose()).diagonal();
    Some(
        (0..pts.len())
            .map(|i| {
                (
                    v[2 * i].max(0.0).sqrt(),
                    v[2 * i + 1].max(0.0).sqrt() * setup.deg_per_db,
                )
            })
            .collect(),
    )
}
