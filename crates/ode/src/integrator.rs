//! The Rosenbrock core: one integrator for every method. It owns the step loop (landing on
//! the end of a call exactly), the error test and step-size control ([`crate::control`]),
//! the linearization at each accepted point as the method's [`JacobianPolicy`] asks
//! ([`crate::linearize`]), the hand-over of the step size to the next call, and the work
//! counters. The method ([`SolverOptions::method`]) is chosen once per call and supplies the
//! step attempt with its tableau and its policies ([`Scheme`]); the loop is compiled once
//! per method.
//!
//! Everything lives on the stack in arrays of exactly `sys.dim()` states: the loop is
//! compiled once per method and state count `N` (1 to [`N_MAX`], chosen at the call from
//! `dim()`), so a 7-state system's iteration matrix is 7 x 7, with no padding to zero, copy
//! or loop over.
//! The integrator's whole state is `(options, work bound, h_next, stats)`; a clone continues
//! bit for bit.
use crate::classic::ClassicMethod;
use crate::control::{error_norm, initial_step, FAC_MAX, FAC_MIN, SAFETY};
use crate::linearize::{linearize, JacobianPolicy, Source};
use crate::options::{Method, SolverOptions, StepLimit, WorkBound};
use crate::report::{SolverError, SolverStats, StepReport};
use crate::rodas4::Rodas4Method;
use crate::ros34pw2::{transformed, Ros34Pw2Method};
use crate::scheme::{Attempt, Handover, Landing, Scheme};
use crate::system::{OdeSystem, N_MAX};

/// Calls `$body` with the const `$n_const` bound to the run-time state count `$n`
/// (1..=N_MAX; the caller has checked the range).
macro_rules! with_dim {
    ($n:expr, $n_const:ident => $body:expr) => {
        match $n {
            1 => {
                const $n_const: usize = 1;
                $body
            }
            2 => {
                const $n_const: usize = 2;
                $body
            }
            3 => {
                const $n_const: usize = 3;
                $body
            }
            4 => {
                const $n_const: usize = 4;
                $body
            }
            5 => {
                const $n_const: usize = 5;
                $body
            }
            6 => {
                const $n_const: usize = 6;
                $body
            }
            7 => {
                const $n_const: usize = 7;
                $body
            }
            8 => {
                const $n_const: usize = 8;
                $body
            }
            9 => {
                const $n_const: usize = 9;
                $body
            }
            10 => {
                const $n_const: usize = 10;
                $body
            }
            11 => {
                const $n_const: usize = 11;
                $body
            }
            12 => {
                const $n_const: usize = 12;
                $body
            }
            13 => {
                const $n_const: usize = 13;
                $body
            }
            14 => {
                const $n_const: usize = 14;
                $body
            }
            15 => {
                const $n_const: usize = 15;
                $body
            }
            _ => {
                const $n_const: usize = N_MAX;
                $body
            }
        }
    };
}

/// Consecutive singular iteration matrices tolerated (halving h each time) before failing.
const MAX_SINGULAR: u32 = 5;
/// A window of attempts (`WorkBound::stagnation_window`) makes no progress if it advances
/// `t` by less than this fraction of what the steps left need on average (and the step size
/// did not grow over it): at that pace the call would need ten thousand times its
/// `max_steps`.
const NO_PROGRESS: f64 = 1e-4;

/// The integrator: its options, the step size it proposes for the next call, and its work
/// counters. It runs the method of [`SolverOptions::method`].
#[derive(Debug, Clone, PartialEq)]
pub struct Rosenbrock {
    opts: SolverOptions,
    bound: WorkBound,
    h_next: f64,
    stats: SolverStats,
}

/// The integrator's historical name (it ran Rodas4 alone), kept for its users.
pub type Rodas4 = Rosenbrock;

impl Rosenbrock {
    pub fn new(opts: SolverOptions) -> Self {
        Rosenbrock {
            opts,
            bound: WorkBound::default(),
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
    /// The bounds on a call's work besides `max_steps` ([`WorkBound::default`] unless set).
    pub fn work_bound(&self) -> &WorkBound {
        &self.bound
    }
    pub fn set_work_bound(&mut self, bound: WorkBound) {
        self.bound = bound
    }

    /// The most accepted steps one [`Rosenbrock::advance`] can take before a limit stops
    /// it, for a system that offers [`OdeSystem::linearization`] (`offers_linearization`)
    /// and [`OdeSystem::jacobian`] (`offers_jacobian`) or not: [`SolverOptions::max_steps`]
    /// (it counts rejected attempts too, so it bounds the accepted steps), and, for a method
    /// that forms a fresh Jacobian at every accepted point (Rodas4, Rodas4Classic) when that
    /// Jacobian comes from differences, the work bound's
    /// [`WorkBound::max_differenced_jacobians`] (one per accepted step: the one at the start
    /// of the call and one at each point reached before the end), whichever is lower. A
    /// W-method (ROS34PW2) forms one per call and per rejection, which does not bound its
    /// steps. The one rule for a co-simulation step's up-front check: a call that needs
    /// more steps than this under its step bound `h_max` fails after doing that much work.
    pub fn step_limit(&self, offers_linearization: bool, offers_jacobian: bool) -> StepLimit {
        let policy = match self.opts.method {
            Method::Rodas4 => Rodas4Method::POLICY,
            Method::Ros34Pw2 => Ros34Pw2Method::POLICY,
            Method::Rodas4Classic => ClassicMethod::POLICY,
        };
        let differenced = match policy.source {
            Source::System => !(offers_linearization || offers_jacobian),
            Source::JacobianOrDifferences => !offers_jacobian,
        };
        let steps = StepLimit {
            steps: self.opts.max_steps,
            name: StepLimit::MAX_STEPS,
        };
        if differenced
            && policy.jacobian == JacobianPolicy::FreshPerStep
            && self.bound.max_differenced_jacobians < steps.steps
        {
            StepLimit {
                steps: self.bound.max_differenced_jacobians,
                name: StepLimit::DIFFERENCED,
            }
        } else {
            steps
        }
    }

    /// Advances `x` (length `sys.dim()`) from `*t` to exactly `t_end`.
    ///
    /// `sys.rhs` is called with the true stage times, so a non-autonomous system is
    /// integrated as such (its `df/dt` enters each step); a system whose
    /// [`OdeSystem::is_autonomous`] is true saves that one evaluation per step. On success
    /// `*t == t_end` bit for bit. On error `x` and `*t` hold the last accepted point, and the
    /// work done so far is still added to [`Rosenbrock::stats`].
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
        let result = if t_end == *t || n == 0 {
            *t = t_end;
            Ok((0.0, 0.0))
        } else {
            const _: () = assert!(N_MAX == 16, "with_dim! lists the sizes 1..=16");
            with_dim!(n, N => match self.opts.method {
                Method::Rodas4 => {
                    self.integrate::<_, _, N>(&Rodas4Method, sys, t, x, t_end, &mut work)
                }
                Method::Ros34Pw2 => {
                    let method = Ros34Pw2Method(transformed());
                    self.integrate::<_, _, N>(&method, sys, t, x, t_end, &mut work)
                }
                Method::Rodas4Classic => {
                    self.integrate::<_, _, N>(&ClassicMethod, sys, t, x, t_end, &mut work)
                }
            })
        };
        self.stats.add(&work);
        result.map(|(h_min_used, h_max_used)| StepReport {
            t: *t,
            work,
            h_min_used,
            h_max_used,
        })
    }

    /// Call after the inputs changed.
    ///
    /// Every step forms a fresh Jacobian (a W-method one per call) and the controller keeps
    /// no history besides `h_next`, so nothing stale survives an input change; the error
    /// test of the first step after it rejects and shrinks a step that is too long for the
    /// new transient. Restart therefore only caps `h_next` at `h_max` (the options may have
    /// changed) and keeps it otherwise, so that an importer changing inputs every
    /// communication step pays nothing.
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
        if n == 0 {
            return Ok(());
        }
        let mut work = SolverStats::default();
        let result = with_dim!(n, N => match self.opts.method {
            Method::Rodas4 => {
                self.one_step::<_, _, N>(&Rodas4Method, sys, t, x, h, y4, y3, &mut work)
            }
            Method::Ros34Pw2 => {
                let method = Ros34Pw2Method(transformed());
                self.one_step::<_, _, N>(&method, sys, t, x, h, y4, y3, &mut work)
            }
            Method::Rodas4Classic => {
                self.one_step::<_, _, N>(&ClassicMethod, sys, t, x, h, y4, y3, &mut work)
            }
        });
        self.stats.add(&work);
        result
    }

    /// The body of [`Rosenbrock::fixed_step`] for one method.
    #[allow(clippy::too_many_arguments)]
    fn one_step<M: Scheme, S: OdeSystem, const N: usize>(
        &self,
        method: &M,
        sys: &S,
        t: f64,
        x: &[f64],
        h: f64,
        y4: &mut [f64],
        y3: &mut [f64],
        work: &mut SolverStats,
    ) -> Result<(), SolverError> {
        let n = N;
        let mut xs = [0.0; N];
        xs.copy_from_slice(&x[..n]);
        let lin = linearize(M::POLICY.source, &self.opts, sys, t, &xs, work)?;
        let mut ynew = [0.0; N];
        let mut yemb = [0.0; N];
        match method.attempt(sys, t, &xs, h, &lin, &mut ynew, &mut yemb, work) {
            Ok(()) => {
                y4[..n].copy_from_slice(&ynew[..n]);
                y3[..n].copy_from_slice(&yemb[..n]);
                Ok(())
            }
            Err(Attempt::Singular) => Err(SolverError::Singular { t }),
            Err(Attempt::NonFinite) => Err(SolverError::NonFinite { t }),
        }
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
        let b = &self.bound;
        if !(b.h_min_rel >= 0.0 && b.h_min_rel < 1.0) {
            return bad("h_min_rel must be in [0, 1)");
        }
        if b.max_rejected_in_row == 0 {
            return bad("max_rejected_in_row must be at least 1");
        }
        if b.stagnation_window < 2 {
            return bad("stagnation_window must be at least 2");
        }
        if b.max_differenced_jacobians == 0 {
            return bad("max_differenced_jacobians must be at least 1");
        }
        if !(self.h_next >= 0.0 && self.h_next.is_finite()) {
            return bad("h_next must be non-negative and finite");
        }
        if x[..n].iter().any(|v| !v.is_finite()) {
            return bad("state contains NaN or infinity");
        }
        Ok(())
    }

    /// The step loop of [`Rosenbrock::advance`] for one method and `N = sys.dim()` states
    /// (`*t < t_end`); returns the smallest and largest accepted step.
    #[allow(clippy::too_many_arguments)]
    fn integrate<M: Scheme, S: OdeSystem, const N: usize>(
        &mut self,
        method: &M,
        sys: &S,
        t: &mut f64,
        x: &mut [f64],
        t_end: f64,
        work: &mut SolverStats,
    ) -> Result<(f64, f64), SolverError> {
        let n = N;
        let o = self.opts;
        let b = self.bound;
        let policy = M::POLICY;
        let mut y = [0.0; N];
        y.copy_from_slice(&x[..n]);
        let mut lin = linearize(policy.source, &o, sys, *t, &y, work)?;
        // The work bound's counters (WorkBound): Jacobians by differences in this call,
        // rejections since the last acceptance, attempts and rejections in this window.
        let mut differenced = lin.differenced as u64;
        let mut rejected_in_row = 0u64;
        let (mut window_attempts, mut window_rejected) = (0u64, 0u64);
        let (mut window_t0, mut window_h0) = (*t, f64::NAN);
        // Whether `lin.jac` belongs to the current point (a kept one may be older).
        let mut jac_fresh = true;
        let mut h = if self.h_next > 0.0 {
            self.h_next
        } else {
            initial_step(&o, sys, *t, &y, &lin.f0, t_end - *t, work)
        };
        h = h.min(o.h_max);
        let (mut h_lo, mut h_hi) = (f64::INFINITY, 0.0f64);
        let mut rejected_since_accept = false;
        // The proposal after the first accepted step of this call (see Handover).
        let mut h_first_new = f64::INFINITY;
        let mut singular_count = 0;
        let mut ynew = [0.0; N];
        let mut yemb = [0.0; N];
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
            if differenced > b.max_differenced_jacobians {
                return fail(
                    self,
                    SolverError::TooManyDifferencedSteps {
                        t: *t,
                        limit: b.max_differenced_jacobians,
                    },
                    h,
                );
            }
            if window_attempts == b.stagnation_window {
                if 2 * window_rejected >= window_attempts {
                    return fail(
                        self,
                        SolverError::Stagnated {
                            t: *t,
                            rejected: window_rejected,
                            attempts: window_attempts,
                        },
                        h,
                    );
                }
                // No progress: the window advanced t by less than NO_PROGRESS of what the
                // steps left need on average to reach t_end, and the step size did not grow
                // over it (a transient being resolved grows it).
                let left = o.max_steps - (work.steps + work.rejected);
                let advanced = *t - window_t0;
                let pace_needed = (t_end - *t) / left as f64;
                if advanced < NO_PROGRESS * pace_needed * window_attempts as f64 && h <= window_h0 {
                    return fail(
                        self,
                        SolverError::NoProgress {
                            t: *t,
                            advanced,
                            attempts: window_attempts,
                        },
                        h,
                    );
                }
                (window_attempts, window_rejected) = (0, 0);
            }
            if window_attempts == 0 {
                (window_t0, window_h0) = (*t, h);
            }
            // Land on t_end exactly; a step within 0.01 % of the remaining span is stretched
            // to it rather than leaving a sliver.
            let h_opt = h;
            if policy.landing == Landing::EvenSplit {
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
                let floor = b.h_min_rel * t.abs();
                if h < floor {
                    return fail(self, SolverError::StepCollapsed { t: *t, h, floor }, h);
                }
                h = (*t + h) - *t;
            }
            window_attempts += 1;
            let outcome = method.attempt(sys, *t, &y, h, &lin, &mut ynew, &mut yemb, work);
            let err = match outcome {
                Ok(()) => {
                    singular_count = 0;
                    error_norm(&o, &y, &ynew, &yemb)
                }
                Err(Attempt::NonFinite) => f64::INFINITY,
                Err(Attempt::Singular) => {
                    singular_count += 1;
                    work.rejected += 1;
                    window_rejected += 1;
                    rejected_in_row += 1;
                    if singular_count > MAX_SINGULAR {
                        return fail(self, SolverError::Singular { t: *t }, h);
                    }
                    if rejected_in_row >= b.max_rejected_in_row {
                        let e = SolverError::Stagnated {
                            t: *t,
                            rejected: rejected_in_row,
                            attempts: rejected_in_row,
                        };
                        return fail(self, e, h);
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
                SAFETY * err.powf(-M::EXPONENT)
            };
            let mut h_new = h * raw.clamp(FAC_MIN, FAC_MAX);
            // Linearize at the new point before committing to it (as the Jacobian policy
            // asks: a kept Jacobian needs only f there): a non-finite f or Jacobian there (a
            // state outside the model's domain) rejects the step like a bad stage.
            let mut next_lin = None;
            if err <= 1.0 && !last {
                let next =
                    policy
                        .jacobian
                        .at_new_point(policy.source, &o, sys, *t + h, &ynew, &lin, work);
                match next {
                    Ok(l) => {
                        differenced += l.differenced as u64;
                        next_lin = Some(l)
                    }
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
                rejected_in_row = 0;
                work.steps += 1;
                h_lo = h_lo.min(h);
                h_hi = h_hi.max(h);
                y = ynew;
                x[..n].copy_from_slice(&ynew);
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
                    if policy.handover == Handover::CappedByFirstStep {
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
                    jac_fresh = policy.jacobian.fresh_after_accept();
                }
            } else {
                work.rejected += 1;
                window_rejected += 1;
                rejected_in_row += 1;
                rejected_since_accept = true;
                h = h_new;
                if !jac_fresh {
                    // The kept Jacobian is from an earlier point: renew it before the retry,
                    // in case it is what failed (a contact closing, a saturation).
                    lin = linearize(policy.source, &o, sys, *t, &y, work)?;
                    differenced += lin.differenced as u64;
                    jac_fresh = true;
                }
                if h < o.h_min {
                    return fail(self, SolverError::StepTooSmall { t: *t, h }, h);
                }
                let floor = b.h_min_rel * t.abs();
                if h < floor {
                    return fail(self, SolverError::StepCollapsed { t: *t, h, floor }, h);
                }
                if rejected_in_row >= b.max_rejected_in_row {
                    let e = SolverError::Stagnated {
                        t: *t,
                        rejected: rejected_in_row,
                        attempts: rejected_in_row,
                    };
                    return fail(self, e, h);
                }
            }
        }
    }
}
