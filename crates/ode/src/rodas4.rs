//! Rodas4: the stiffly accurate, L-stable Rosenbrock method of order 4 (embedded order 3)
//! of Hairer & Wanner, *Solving ODEs II*, 2nd ed., sec. IV.7 (the coefficients of their
//! RODAS code, `METH = 1`), in the transformed form with `gamma = 1/4`.
//!
//! One step from `(t, y)` with size `h`, `J = df/dx(t, y)`, `f_t = df/dt(t, y)` and
//! `E = I / (gamma h) - J`, solves six linear systems with the one LU of `E`:
//!
//! ```text
//! E k_i = f(t + c_i h, y + sum_{j<i} a_ij k_j) + sum_{j<i} (c_ij / h) k_j + h d_i f_t
//! ```
//!
//! The argument of stage 6 is the embedded (order 3) solution `y + sum a_5j k_j + k_5`,
//! the new solution is that plus `k_6`, so `k_6` is the local error estimate. Stages 5 and 6
//! sit at `t + h` (stiff accuracy), which is what makes the method L-stable and free of
//! order reduction on strongly damped modes.
//!
//! Everything lives on the stack in arrays of [`N_MAX`]; loops run over `sys.dim()` only.
//! The integrator's whole state is `(options, h_next, stats)`; a clone continues bit for bit.
use super::lu::{lu_factor, lu_solve};
use super::rosw;
use super::{
    Matrix, Method, OdeSystem, SolverError, SolverOptions, SolverStats, StepReport, Vector, N_MAX,
};

const GAMMA: f64 = 0.25;
/// Stage times as fractions of the step.
const C: [f64; 6] = [0.0, 0.386, 0.21, 0.63, 1.0, 1.0];
/// `h d_i f_t` weights (the row sums of the Gamma matrix): zero for the stiffly accurate
/// stages 5 and 6.
#[allow(clippy::excessive_precision)]
const D: [f64; 6] = [0.25, -0.1043, 0.1035, -0.3620000000000023e-01, 0.0, 0.0];
// The tables keep the published 16-digit form (trailing zeros included) so that they can be
// checked digit by digit against the reference.
/// Stage argument coefficients `a_ij` (row i, columns j < i). Row 6 equals row 5 plus
/// `a_65 = 1`.
#[allow(clippy::excessive_precision)]
const A: [[f64; 5]; 6] = [
    [0.0; 5],
    [0.1544000000000000e+01, 0.0, 0.0, 0.0, 0.0],
    [
        0.9466785280815826e+00,
        0.2557011698983284e+00,
        0.0,
        0.0,
        0.0,
    ],
    [
        0.3314825187068521e+01,
        0.2896124015972201e+01,
        0.9986419139977817e+00,
        0.0,
        0.0,
    ],
    [
        0.1221224509226641e+01,
        0.6019134481288629e+01,
        0.1253708332932087e+02,
        -0.6878860361058950e+00,
        0.0,
    ],
    [
        0.1221224509226641e+01,
        0.6019134481288629e+01,
        0.1253708332932087e+02,
        -0.6878860361058950e+00,
        1.0,
    ],
];
/// Transformed coupling coefficients `c_ij` (divided by h when used).
#[allow(clippy::excessive_precision)]
const CC: [[f64; 5]; 6] = [
    [0.0; 5],
    [-0.5668800000000000e+01, 0.0, 0.0, 0.0, 0.0],
    [
        -0.2430093356833875e+01,
        -0.2063599157091915e+00,
        0.0,
        0.0,
        0.0,
    ],
    [
        -0.1073529058151375e+00,
        -0.9594562251023355e+01,
        -0.2047028614809616e+02,
        0.0,
        0.0,
    ],
    [
        0.7496443313967647e+01,
        -0.1024680431464352e+02,
        -0.3399990352819905e+02,
        0.1170890893206160e+02,
        0.0,
    ],
    [
        0.8083246795921522e+01,
        -0.7981132988064893e+01,
        -0.3152159432874371e+02,
        0.1631930543123136e+02,
        -0.6058818238834054e+01,
    ],
];

/// Controller constants: safety factor and bounds on `h_new / h`.
const SAFETY: f64 = 0.9;
const FAC_MIN: f64 = 0.2;
const FAC_MAX: f64 = 6.0;
/// Consecutive singular iteration matrices tolerated (halving h each time) before failing.
const MAX_SINGULAR: u32 = 5;

/// Why one step attempt failed (internal).
pub(super) enum Attempt {
    /// `E` was singular for this h.
    Singular,
    /// A stage produced NaN or infinity.
    NonFinite,
}

/// The Jacobian data of the current point, reused by every attempt from that point.
pub(super) struct Linearization {
    pub(super) f0: Vector,
    pub(super) jac: Matrix,
    /// `df/dt`, zero for an autonomous system.
    pub(super) f_t: Vector,
}

/// The Rodas4 integrator with its step-size controller state.
#[derive(Debug, Clone, PartialEq)]
pub struct Rodas4 {
    opts: SolverOptions,
    h_next: f64,
    stats: SolverStats,
}

impl Rodas4 {
    pub fn new(opts: SolverOptions) -> Self {
        Rodas4 {
            opts,
            h_next: 0.0,
            stats: SolverStats::default(),
        }
    }
    pub fn options(&self) -> &SolverOptions {
        &self.opts
    }
    pub fn set_options(&mut self, opts: SolverOptions) {
        self.opts = opts
    }

    /// Advances `x` (length `sys.dim()`) from `*t` to exactly `t_end`.
    ///
    /// `sys.rhs` is called with the true stage times, so a non-autonomous system is
    /// integrated as such (its `df/dt` enters each step); a system whose
    /// [`OdeSystem::is_autonomous`] is true saves that one evaluation per step. On success
    /// `*t == t_end` bit for bit. On error `x` and `*t` hold the last accepted point, and the
    /// work done so far is still added to [`Rodas4::stats`].
    pub fn advance<S: OdeSystem>(
        &mut self,
        sys: &S,
        t: &mut f64,
        x: &mut [f64],
        t_end: f64,
    ) -> Result<StepReport, SolverError> {
        let n = sys.dim();
        self.check_arguments(n, *t, x, t_end)?;
        let mut work = SolverStats::default();
        let result = self.integrate(sys, n, t, x, t_end, &mut work);
        add_stats(&mut self.stats, &work);
        result.map(|(h_min_used, h_max_used)| StepReport {
            t: *t,
            work,
            h_min_used,
            h_max_used,
        })
    }

    /// Call after the inputs changed.
    ///
    /// Every step forms a fresh Jacobian and the controller keeps no history besides
    /// `h_next`, so nothing stale survives an input change; the error test of the first step
    /// after it rejects and shrinks a step that is too long for the new transient. Restart
    /// therefore only caps `h_next` at `h_max` (the options may have changed) and keeps it
    /// otherwise, so that an importer changing inputs every communication step pays nothing.
    pub fn restart(&mut self) {
        if self.h_next > self.opts.h_max {
            self.h_next = self.opts.h_max;
        }
    }

    pub fn stats(&self) -> SolverStats {
        self.stats
    }
    pub fn set_stats(&mut self, s: SolverStats) {
        self.stats = s
    }
    /// The step size the controller proposes for the next step (0: none yet).
    pub fn h_next(&self) -> f64 {
        self.h_next
    }
    pub fn set_h_next(&mut self, h: f64) {
        self.h_next = h
    }

    /// One step of exactly `h` from `(t, x)` without error control, writing the order-4
    /// solution to `y4` and the embedded order-3 solution to `y3` (both of length `dim()`;
    /// orders 3 and 2 with [`Method::Ros34Pw2`]).
    /// For order-of-convergence tests; counts its work in `stats` but leaves `h_next` alone.
    #[doc(hidden)]
    pub fn fixed_step<S: OdeSystem>(
        &mut self,
        sys: &S,
        t: f64,
        x: &[f64],
        h: f64,
        y4: &mut [f64],
        y3: &mut [f64],
    ) -> Result<(), SolverError> {
        let n = sys.dim();
        if !(h > 0.0 && h.is_finite()) {
            return Err(SolverError::InvalidArgument {
                what: "fixed step size must be positive and finite",
            });
        }
        if y4.len() < n || y3.len() < n {
            return Err(SolverError::InvalidArgument {
                what: "output slice shorter than dim()",
            });
        }
        self.check_arguments(n, t, x, t + h)?;
        let mut work = SolverStats::default();
        let mut xs = [0.0; N_MAX];
        xs[..n].copy_from_slice(&x[..n]);
        let result = self.linearize(sys, n, t, &xs, &mut work).and_then(|lin| {
            let mut ynew = [0.0; N_MAX];
            let mut yemb = [0.0; N_MAX];
            let outcome = if self.opts.method == Method::Ros34Pw2 {
                rosw::attempt(
                    &rosw::transformed(),
                    sys,
                    n,
                    t,
                    &xs,
                    h,
                    &lin,
                    &mut ynew,
                    &mut yemb,
                    &mut work,
                )
            } else {
                self.attempt(sys, n, t, &xs, h, &lin, &mut ynew, &mut yemb, &mut work)
            };
            match outcome {
                Ok(()) => {
                    y4[..n].copy_from_slice(&ynew[..n]);
                    y3[..n].copy_from_slice(&yemb[..n]);
                    Ok(())
                }
                Err(Attempt::Singular) => Err(SolverError::Singular { t }),
                Err(Attempt::NonFinite) => Err(SolverError::NonFinite { t }),
            }
        });
        add_stats(&mut self.stats, &work);
        result
    }

    /// Rejects what cannot be integrated, naming the offending argument.
    fn check_arguments(&self, n: usize, t: f64, x: &[f64], t_end: f64) -> Result<(), SolverError> {
        let bad = |what| Err(SolverError::InvalidArgument { what });
        let o = &self.opts;
        if n > N_MAX {
            return bad("dim() exceeds N_MAX");
        }
        if x.len() < n {
            return bad("state slice shorter than dim()");
        }
        if !t.is_finite() {
            return bad("current time is NaN or infinite");
        }
        if !t_end.is_finite() {
            return bad("target time is NaN or infinite");
        }
        if t_end < t {
            return bad("target time lies before the current time");
        }
        if !(o.rtol > 0.0 && o.rtol.is_finite()) {
            return bad("rtol must be positive and finite");
        }
        if o.atol[..n].iter().any(|&a| !(a > 0.0 && a.is_finite())) {
            return bad("atol must be positive and finite for every state");
        }
        if o.h_max.is_nan() || o.h_max <= 0.0 {
            return bad("h_max must be positive");
        }
        if !(o.h_min >= 0.0 && o.h_min.is_finite() && o.h_min <= o.h_max) {
            return bad("h_min must be finite, non-negative and at most h_max");
        }
        if o.max_steps == 0 {
            return bad("max_steps must be at least 1");
        }
        if !(self.h_next >= 0.0 && self.h_next.is_finite()) {
            return bad("h_next must be non-negative and finite");
        }
        if x[..n].iter().any(|v| !v.is_finite()) {
            return bad("state contains NaN or infinity");
        }
        Ok(())
    }

    /// The step loop of [`Rodas4::advance`]; returns the smallest and largest accepted step.
    fn integrate<S: OdeSystem>(
        &mut self,
        sys: &S,
        n: usize,
        t: &mut f64,
        x: &mut [f64],
        t_end: f64,
        work: &mut SolverStats,
    ) -> Result<(f64, f64), SolverError> {
        if t_end == *t || n == 0 {
            *t = t_end;
            return Ok((0.0, 0.0));
        }
        let o = self.opts;
        let mut y = [0.0; N_MAX];
        y[..n].copy_from_slice(&x[..n]);
        let mut lin = self.linearize(sys, n, *t, &y, work)?;
        let w_method = o.method == Method::Ros34Pw2;
        let w_table = rosw::transformed();
        let exponent = if w_method { 1.0 / 3.0 } else { 0.25 };
        // Whether `lin.jac` belongs to the current point (the W-method's may be older).
        let mut jac_fresh = true;
        let mut h = if self.h_next > 0.0 {
            self.h_next
        } else {
            self.initial_step(sys, n, *t, &y, &lin.f0, t_end - *t, work)
        };
        h = h.min(o.h_max);
        let (mut h_lo, mut h_hi) = (f64::INFINITY, 0.0f64);
        let mut rejected_since_accept = false;
        // The proposal after the first accepted step of this call (see Method::Rodas4).
        let mut h_first_new = f64::INFINITY;
        let mut singular_count = 0;
        let mut ynew = [0.0; N_MAX];
        let mut yemb = [0.0; N_MAX];
        loop {
            let fail = |this: &mut Self, e: SolverError, h: f64| {
                this.h_next = h;
                Err(e)
            };
            if work.steps + work.rejected >= o.max_steps {
                return fail(
                    self,
                    SolverError::TooManySteps {
                        t: *t,
                        steps: o.max_steps,
                    },
                    h,
                );
            }
            // Clip the step to land on t_end exactly; a step within 0.01 % of the remaining
            // span is stretched to it rather than leaving a sliver.
            let h_opt = h;
            if o.method != Method::Rodas4Classic {
                // Divide what is left of the call evenly rather than leave a sliver: a
                // short last step costs as much as a full one.
                let steps_left = ((t_end - *t) / h).ceil();
                if steps_left > 1.0 && steps_left < 1e6 {
                    h = (t_end - *t) / steps_left;
                }
            }
            let last = *t + 1.0001 * h >= t_end;
            if last {
                h = t_end - *t;
            } else {
                if h < o.h_min || *t + h == *t {
                    return fail(self, SolverError::StepTooSmall { t: *t, h }, h);
                }
                h = (*t + h) - *t;
            }
            let outcome = if w_method {
                rosw::attempt(
                    &w_table, sys, n, *t, &y, h, &lin, &mut ynew, &mut yemb, work,
                )
            } else {
                self.attempt(sys, n, *t, &y, h, &lin, &mut ynew, &mut yemb, work)
            };
            let err = match outcome {
                Ok(()) => {
                    singular_count = 0;
                    error_norm(&o, n, &y, &ynew, &yemb)
                }
                Err(Attempt::NonFinite) => f64::INFINITY,
                Err(Attempt::Singular) => {
                    singular_count += 1;
                    work.rejected += 1;
                    if singular_count > MAX_SINGULAR {
                        return fail(self, SolverError::Singular { t: *t }, h);
                    }
                    h *= 0.5;
                    rejected_since_accept = true;
                    continue;
                }
            };
            // err is NaN-free here: a non-finite stage or estimate counts as infinite error.
            let err = if err.is_finite() { err } else { f64::INFINITY };
            let raw = if err == 0.0 {
                f64::INFINITY
            } else {
                SAFETY * err.powf(-exponent)
            };
            let mut h_new = h * raw.clamp(FAC_MIN, FAC_MAX);
            // Linearize at the new point before committing to it: a non-finite f or Jacobian
            // there (a state outside the model's domain) rejects the step like a bad stage.
            // The W-method keeps its Jacobian and needs only f there.
            let mut next_lin = None;
            if err <= 1.0 && !last {
                let next = if w_method {
                    self.refresh_f(sys, n, *t + h, &ynew, &lin, work)
                } else {
                    self.linearize(sys, n, *t + h, &ynew, work)
                };
                match next {
                    Ok(l) => next_lin = Some(l),
                    Err(_) => h_new = h * FAC_MIN,
                }
            }
            let accepted = err <= 1.0 && (last || next_lin.is_some());
            if accepted {
                let after_reject = rejected_since_accept;
                if after_reject {
                    h_new = h_new.min(h);
                }
                rejected_since_accept = false;
                work.steps += 1;
                h_lo = h_lo.min(h);
                h_hi = h_hi.max(h);
                y[..n].copy_from_slice(&ynew[..n]);
                x[..n].copy_from_slice(&ynew[..n]);
                if last {
                    *t = t_end;
                    // A step clipped to land on t_end says little about the step the
                    // solution allows, and its bounded growth would pin h_next to a few
                    // co-simulation steps. Keep the unclipped proposal, grown by what this
                    // step's error allows (at most FAC_MAX per call), unless the error asks
                    // for less or the call saw a rejection.
                    let mut keep = if after_reject || raw < 1.0 {
                        h_new
                    } else {
                        h_opt.max((h * raw).min(h_opt * FAC_MAX))
                    };
                    if o.method != Method::Rodas4Classic {
                        keep = keep.min(h_first_new);
                    }
                    self.h_next = keep.min(o.h_max);
                    return Ok((h_lo, h_hi));
                }
                if work.steps == 1 {
                    h_first_new = h_new;
                }
                *t += h;
                h = h_new.min(o.h_max);
                if let Some(l) = next_lin {
                    lin = l;
                    jac_fresh = !w_method;
                }
            } else {
                work.rejected += 1;
                rejected_since_accept = true;
                h = h_new;
                if !jac_fresh {
                    // The W-method's Jacobian is from an earlier point: renew it before the
                    // retry, in case it is what failed (a contact closing, a saturation).
                    lin = self.linearize(sys, n, *t, &y, work)?;
                    jac_fresh = true;
                }
                if h < o.h_min {
                    return fail(self, SolverError::StepTooSmall { t: *t, h }, h);
                }
            }
        }
    }

    /// `f`, `df/dx` (analytic if the system offers it, else forward differences) and `df/dt`
    /// at `(t, y)`. A non-finite value here means the accepted state itself is bad.
    fn linearize<S: OdeSystem>(
        &self,
        sys: &S,
        n: usize,
        t: f64,
        y: &Vector,
        work: &mut SolverStats,
    ) -> Result<Linearization, SolverError> {
        let mut lin = Linearization {
            f0: [0.0; N_MAX],
            jac: [[0.0; N_MAX]; N_MAX],
            f_t: [0.0; N_MAX],
        };
        if self.opts.method == Method::Rodas4
            && sys.linearization(
                t,
                &y[..n],
                &mut lin.f0[..n],
                &mut lin.jac,
                &mut lin.f_t[..n],
            )
        {
            work.rhs_evals += 1;
            work.jac_evals += 1;
            let finite = all_finite(&lin.f0[..n])
                && all_finite(&lin.f_t[..n])
                && lin.jac[..n].iter().all(|row| all_finite(&row[..n]));
            return if finite {
                Ok(lin)
            } else {
                Err(SolverError::NonFinite { t })
            };
        }
        sys.rhs(t, &y[..n], &mut lin.f0[..n]);
        work.rhs_evals += 1;
        if !all_finite(&lin.f0[..n]) {
            return Err(SolverError::NonFinite { t });
        }
        work.jac_evals += 1;
        let mut f1 = [0.0; N_MAX];
        if !sys.jacobian(t, &y[..n], &mut lin.jac) {
            let sqrt_eps = f64::EPSILON.sqrt();
            let mut yp = *y;
            for j in 0..n {
                let scale = y[j].abs().max(self.opts.atol[j] / self.opts.rtol);
                let yj = y[j] + sqrt_eps * scale;
                let delta = yj - y[j];
                yp[j] = yj;
                sys.rhs(t, &yp[..n], &mut f1[..n]);
                work.rhs_evals += 1;
                yp[j] = y[j];
                let inv = 1.0 / delta;
                for i in 0..n {
                    lin.jac[i][j] = (f1[i] - lin.f0[i]) * inv;
                }
            }
        }
        if lin.jac[..n].iter().any(|row| !all_finite(&row[..n])) {
            return Err(SolverError::NonFinite { t });
        }
        if !sys.is_autonomous() {
            let tp = t + (f64::EPSILON * t.abs().max(1e-5)).sqrt();
            let inv = 1.0 / (tp - t);
            sys.rhs(tp, &y[..n], &mut f1[..n]);
            work.rhs_evals += 1;
            for i in 0..n {
                lin.f_t[i] = (f1[i] - lin.f0[i]) * inv;
            }
            if !all_finite(&lin.f_t[..n]) {
                return Err(SolverError::NonFinite { t });
            }
        }
        Ok(lin)
    }

    /// `f` at a new point with the Jacobian and `df/dt` of `old` kept (the W-method).
    fn refresh_f<S: OdeSystem>(
        &self,
        sys: &S,
        n: usize,
        t: f64,
        y: &Vector,
        old: &Linearization,
        work: &mut SolverStats,
    ) -> Result<Linearization, SolverError> {
        let mut lin = Linearization {
            f0: [0.0; N_MAX],
            jac: old.jac,
            f_t: old.f_t,
        };
        sys.rhs(t, &y[..n], &mut lin.f0[..n]);
        work.rhs_evals += 1;
        if all_finite(&lin.f0[..n]) {
            Ok(lin)
        } else {
            Err(SolverError::NonFinite { t })
        }
    }

    /// One Rodas4 step of size `h`: the new solution in `ynew`, the embedded one in `yemb`.
    #[allow(clippy::too_many_arguments)]
    fn attempt<S: OdeSystem>(
        &self,
        sys: &S,
        n: usize,
        t: f64,
        y: &Vector,
        h: f64,
        lin: &Linearization,
        ynew: &mut Vector,
        yemb: &mut Vector,
        work: &mut SolverStats,
    ) -> Result<(), Attempt> {
        let mut e = [[0.0; N_MAX]; N_MAX];
        let mut piv = [0usize; N_MAX];
        factor_iteration_matrix(&lin.jac, n, GAMMA * h, &mut e, &mut piv, work)?;

        let mut k = [[0.0; N_MAX]; 6];
        let mut arg = [0.0; N_MAX];
        let mut rhs = [0.0; N_MAX];
        for s in 0..6 {
            if s == 0 {
                rhs[..n].copy_from_slice(&lin.f0[..n]);
            } else {
                for i in 0..n {
                    let mut v = y[i];
                    for j in 0..s {
                        v += A[s][j] * k[j][i];
                    }
                    arg[i] = v;
                }
                sys.rhs(t + C[s] * h, &arg[..n], &mut rhs[..n]);
                work.rhs_evals += 1;
                if !all_finite(&rhs[..n]) {
                    return Err(Attempt::NonFinite);
                }
            }
            let hd = h * D[s];
            for i in 0..n {
                let mut v = rhs[i] + hd * lin.f_t[i];
                for j in 0..s {
                    v += (CC[s][j] / h) * k[j][i];
                }
                rhs[i] = v;
            }
            lu_solve(&e, n, &piv, &mut rhs);
            k[s] = rhs;
        }
        // `arg` is now the stage-6 argument: the embedded solution.
        for i in 0..n {
            yemb[i] = arg[i];
            ynew[i] = arg[i] + k[5][i];
        }
        if !all_finite(&ynew[..n]) {
            return Err(Attempt::NonFinite);
        }
        Ok(())
    }

    /// A first step from a cheap explicit estimate (Hairer, Norsett & Wanner, *Solving ODEs
    /// I*, II.4), bounded by the span and `h_max`. Costs one right-hand-side evaluation.
    #[allow(clippy::too_many_arguments)]
    fn initial_step<S: OdeSystem>(
        &self,
        sys: &S,
        n: usize,
        t: f64,
        y: &Vector,
        f0: &Vector,
        span: f64,
        work: &mut SolverStats,
    ) -> f64 {
        let o = &self.opts;
        let mut d0 = 0.0;
        let mut d1 = 0.0;
        for i in 0..n {
            let sk = o.atol[i] + o.rtol * y[i].abs();
            d0 += (y[i] / sk).powi(2);
            d1 += (f0[i] / sk).powi(2);
        }
        let (d0, d1) = ((d0 / n as f64).sqrt(), (d1 / n as f64).sqrt());
        let mut h0 = if d0 < 1e-5 || d1 < 1e-5 {
            1e-6
        } else {
            0.01 * d0 / d1
        };
        h0 = h0.min(span).min(o.h_max);
        let mut y1 = [0.0; N_MAX];
        for i in 0..n {
            y1[i] = y[i] + h0 * f0[i];
        }
        let mut f1 = [0.0; N_MAX];
        sys.rhs(t + h0, &y1[..n], &mut f1[..n]);
        work.rhs_evals += 1;
        let mut d2 = 0.0;
        for i in 0..n {
            let sk = o.atol[i] + o.rtol * y[i].abs();
            d2 += ((f1[i] - f0[i]) / sk).powi(2);
        }
        let d2 = (d2 / n as f64).sqrt() / h0;
        let h = if !d2.is_finite() {
            0.1 * h0
        } else if d1.max(d2) <= 1e-15 {
            (h0 * 1e-3).max(1e-6)
        } else {
            (0.01 / d1.max(d2)).powf(0.2)
        };
        h.min(100.0 * h0).min(span).min(o.h_max)
    }
}

/// Weighted RMS norm of the error estimate `ynew - yemb`, scaled by
/// `atol_i + rtol * max(|y_i|, |ynew_i|)`.
fn error_norm(o: &SolverOptions, n: usize, y: &Vector, ynew: &Vector, yemb: &Vector) -> f64 {
    let mut sum = 0.0;
    for i in 0..n {
        let sk = o.atol[i] + o.rtol * y[i].abs().max(ynew[i].abs());
        let e = (ynew[i] - yemb[i]) / sk;
        sum += e * e;
    }
    (sum / n as f64).sqrt()
}

/// Forms and factors the iteration matrix `E = I / (gamma h) - J` of a Rosenbrock step
/// (Rodas4's and ROS34PW2's alike), counting the factorization.
pub(super) fn factor_iteration_matrix(
    jac: &Matrix,
    n: usize,
    gamma_h: f64,
    e: &mut Matrix,
    piv: &mut [usize; N_MAX],
    work: &mut SolverStats,
) -> Result<(), Attempt> {
    let diag = 1.0 / gamma_h;
    for i in 0..n {
        for j in 0..n {
            e[i][j] = -jac[i][j];
        }
        e[i][i] += diag;
    }
    work.lu_decomps += 1;
    lu_factor(e, n, piv).map_err(|_| Attempt::Singular)
}

pub(super) fn all_finite(v: &[f64]) -> bool {
    v.iter().all(|x| x.is_finite())
}

fn add_stats(total: &mut SolverStats, w: &SolverStats) {
    total.steps += w.steps;
    total.rejected += w.rejected;
    total.rhs_evals += w.rhs_evals;
    total.jac_evals += w.jac_evals;
    total.lu_decomps += w.lu_decomps;
}
