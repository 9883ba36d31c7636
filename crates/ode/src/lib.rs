//! ode: the stiff integrators: Rosenbrock methods on fixed-size stack arrays, with their own
//! partially pivoted LU. See ARCHITECTURE.md for why they are hand-written.
//!
//! An integrator advances a system `dx/dt = f(t, x)` exactly to a requested time (one
//! co-simulation step), restarts cheaply after an input change, allocates nothing, is
//! deterministic, and reports what it did. [`SolverOptions::method`] selects:
//!
//! - [`Method::Rodas4`] (default): Rodas4 (Hairer & Wanner, *Solving ODEs II*, 2nd ed.,
//!   IV.7), six stages, order 4 with an embedded order-3 estimate, stiffly accurate and
//!   L-stable, with the system's own linearization ([`OdeSystem::linearization`]: `f`,
//!   `df/dx` and `df/dt` in one pass; the valve's is analytic) at every step.
//! - [`Method::Ros34Pw2`]: the Rosenbrock-W method ROS34PW2 (Rang & Angermann 2005), four
//!   stages, order 3 with any matrix in place of the Jacobian, which it therefore keeps
//!   over a whole call (see [`rosw`]).
//! - [`Method::Rodas4Classic`]: Rodas4 as it was before issue 8, for comparison.
//!
//! **Method.** Rodas4 in the transformed form with `gamma = 1/4` needs one LU of
//! `I/(gamma h) - J` per step and six solves; being linearly implicit, it needs no Newton
//! iteration, but it needs a good Jacobian. Without a system linearization, `J` is formed
//! by forward differences column by column (`n` extra evaluations, increment
//! `sqrt(eps) * max(|x_j|, atol_j / rtol)`) unless [`OdeSystem::jacobian`] supplies it, and
//! `df/dt` by one more difference (skipped if [`OdeSystem::is_autonomous`]); a rejected
//! step reuses the linearization and only refactors. **Control.** The weighted RMS norm
//! uses `atol_i + rtol * max(|x_i|, |x_new_i|)`; `h_new = h * clamp(0.9 err^(-1/q), 0.2, 6)`
//! (`q` = 4, 3 for ROS34PW2), no growth right after a rejection; a step with a non-finite
//! stage, or ending where `f` or `J` is non-finite, counts as rejected (the end point of a
//! call's last step is first evaluated by the next call, which then reports `NonFinite`); a
//! singular iteration matrix halves h (five times at most). A call lands on `t_end`
//! exactly: the new methods divide what is left of it into equal steps no longer than the
//! proposal (a sliver would cost a full step), the classic one clips the last step. The
//! unclipped proposal is kept in `h_next`, so many short co-simulation steps do not ratchet
//! the step size down; the new methods hand the next call the smaller of that and what the
//! call's *first* step proposed, since in a co-simulation the inputs change at every call
//! boundary and the first step is the one that meets the new transient. **Restarts.** The
//! only state carried between calls is `h_next` (plus options and counters), so
//! `restart()` merely caps `h_next` at `h_max`. **Limits.** A finite-difference Jacobian is
//! accurate to about `sqrt(eps)` relative; a Rosenbrock method (not a W-method) loses order
//! with an inexact Jacobian, so below `rtol ~ 1e-8` the error control still holds but pays
//! in steps and rejections; supply [`OdeSystem::linearization`] or
//! [`OdeSystem::jacobian`] for tight tolerances (the order tests do). Discontinuities of
//! `f` inside a call (contacts, saturations) are handled only by step rejection, not
//! located; a right-hand side that is not Lipschitz costs small steps near the kink.
//! `h_min` and `max_steps` bound the work of one call.
#![forbid(unsafe_code)]
#![allow(clippy::needless_range_loop)]

mod lu;
mod rodas4;
pub mod rosw;

pub use lu::{lu_factor, lu_solve, LuError};
pub use rodas4::Rodas4;

/// Largest number of states the integrator handles (the servovalve uses fewer; the rest is
/// room for the extensions of `effects.md`).
pub const N_MAX: usize = 16;

/// The models' bound on the internal steps of one `advance` (their `max_steps`): a call that
/// needs more fails, and a co-simulation step can check it before it starts.
pub const MAX_STEPS_PER_CALL: u64 = 200_000;

/// A state-sized stack vector.
pub type Vector = [f64; N_MAX];
/// A state-sized stack matrix, row major: `m[row][col]`.
pub type Matrix = [[f64; N_MAX]; N_MAX];

/// A system of ordinary differential equations `dx/dt = f(t, x)`.
pub trait OdeSystem {
    /// Number of active states, at most [`N_MAX`]. Only the first `dim()` entries of the
    /// slices passed to [`OdeSystem::rhs`] are meaningful.
    fn dim(&self) -> usize;
    /// Writes `f(t, x)` into `dxdt` (both of length `dim()`).
    fn rhs(&self, t: f64, x: &[f64], dxdt: &mut [f64]);
    /// True if `f` does not depend on `t` (e.g. the valve with its inputs held during a
    /// call). The integrator then skips the one evaluation per step that estimates `df/dt`.
    /// The default, `false`, is always correct.
    fn is_autonomous(&self) -> bool {
        false
    }
    /// Writes the exact Jacobian `df/dx` into the leading `dim() x dim()` block of `jac`
    /// (`jac[i][j] = df_i/dx_j`) and returns true, or returns false (the default) to let the
    /// integrator form it by forward differences.
    fn jacobian(&self, t: f64, x: &[f64], jac: &mut Matrix) -> bool {
        let _ = (t, x, jac);
        false
    }
    /// Writes `f(t, x)` into `dxdt`, the exact `df/dx` into `jac` and the exact `df/dt`
    /// into `f_t` (zeros for an autonomous system) in one pass, and returns true; or
    /// returns false (the default), writing nothing, to let the integrator use
    /// [`OdeSystem::rhs`], [`OdeSystem::jacobian`] and differences. A system whose
    /// Jacobian shares most of its work with `f` (the valve's) saves that work here.
    fn linearization(
        &self,
        t: f64,
        x: &[f64],
        dxdt: &mut [f64],
        jac: &mut Matrix,
        f_t: &mut [f64],
    ) -> bool {
        let _ = (t, x, dxdt, jac, f_t);
        false
    }
}

/// How the integrator forms its Jacobian and carries its step size from one call to the
/// next. Both run the same Rodas4 step and error estimate.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Method {
    /// The system's own linearization ([`OdeSystem::linearization`], else
    /// [`OdeSystem::jacobian`], else differences). A call of several steps hands the next
    /// call the step its *first* step proposed (if smaller than the last proposal): in a
    /// co-simulation the inputs change at every call boundary, and the first step of a
    /// call is the one that meets the new transient, so the next call's first step is then
    /// rarely rejected.
    #[default]
    Rodas4,
    /// The Rosenbrock-W method ROS34PW2 of Rang & Angermann (2005): four stages, order 3
    /// with any matrix in place of the Jacobian (embedded order 2), stiffly accurate and
    /// L-stable. Its Jacobian is formed once per call (and again only after a rejected step
    /// from an older one); every other step costs four evaluations of `f` and one LU.
    /// Step-size hand-over as [`Method::Rodas4`].
    Ros34Pw2,
    /// The method before issue 8, kept for comparison: the Jacobian by forward differences
    /// at every step (even if the system offers it; [`OdeSystem::jacobian`] alone is used
    /// if offered), `df/dt` by one more difference, and the next call starts from the
    /// unclipped step proposal.
    Rodas4Classic,
}

/// Integrator settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SolverOptions {
    /// Relative tolerance.
    pub rtol: f64,
    /// Absolute tolerance per state (only the first `dim()` entries are used).
    pub atol: Vector,
    /// Largest internal step (s); `f64::INFINITY` for none.
    pub h_max: f64,
    /// Smallest internal step (s) before the integrator gives up.
    pub h_min: f64,
    /// Largest number of internal steps (accepted + rejected) in one `advance` call.
    pub max_steps: u64,
    /// Jacobian source and step-size hand-over between calls.
    pub method: Method,
}

impl Default for SolverOptions {
    fn default() -> Self {
        SolverOptions {
            rtol: 1e-6,
            atol: [1e-9; N_MAX],
            h_max: f64::INFINITY,
            h_min: 1e-14,
            max_steps: 100_000,
            method: Method::default(),
        }
    }
}

/// Cumulative work counters.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct SolverStats {
    /// Accepted steps.
    pub steps: u64,
    /// Rejected steps (error test failed or non-finite stage).
    pub rejected: u64,
    /// Right-hand-side evaluations, including those for the finite-difference Jacobian.
    pub rhs_evals: u64,
    /// Jacobian evaluations.
    pub jac_evals: u64,
    /// LU decompositions.
    pub lu_decomps: u64,
}

/// What one `advance` call did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepReport {
    /// The time reached (equal to the requested time on success).
    pub t: f64,
    /// Work done in this call alone.
    pub work: SolverStats,
    /// Smallest and largest accepted internal step in this call (s).
    pub h_min_used: f64,
    pub h_max_used: f64,
}

/// The one-line account of a call's work (the FMUs' logSolver line).
impl std::fmt::Display for StepReport {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let w = self.work;
        write!(
            f,
            "step to t = {} s: {} steps, {} rejected, {} rhs, {} Jacobians, h in [{:e}, {:e}] s",
            self.t, w.steps, w.rejected, w.rhs_evals, w.jac_evals, self.h_min_used, self.h_max_used
        )
    }
}

/// Why an `advance` call failed. The state passed in holds the last accepted point, whose
/// time is `t` in each variant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SolverError {
    /// The step size fell below `h_min`.
    StepTooSmall { t: f64, h: f64 },
    /// More than `max_steps` internal steps in one call.
    TooManySteps { t: f64, steps: u64 },
    /// The right-hand side returned NaN or infinity at the last accepted state.
    NonFinite { t: f64 },
    /// The iteration matrix `I - gamma h J` was singular.
    Singular { t: f64 },
    /// Invalid arguments (target time before the current time, NaN, bad options).
    InvalidArgument { what: &'static str },
}

impl std::fmt::Display for SolverError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            SolverError::StepTooSmall { t, h } => {
                write!(f, "step size {h:e} s below the minimum at t = {t} s")
            }
            SolverError::TooManySteps { t, steps } => {
                write!(f, "more than {steps} internal steps, stopped at t = {t} s")
            }
            SolverError::NonFinite { t } => write!(f, "non-finite derivative at t = {t} s"),
            SolverError::Singular { t } => write!(f, "singular iteration matrix at t = {t} s"),
            SolverError::InvalidArgument { what } => write!(f, "invalid solver argument: {what}"),
        }
    }
}

impl std::error::Error for SolverError {}
