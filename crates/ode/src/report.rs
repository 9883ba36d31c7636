//! What the integrator reports: its work counters, the account of one call, and why a call
//! failed.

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

impl SolverStats {
    /// Adds the counters of `w` to these.
    pub(crate) fn add(&mut self, w: &SolverStats) {
        self.steps += w.steps;
        self.rejected += w.rejected;
        self.rhs_evals += w.rhs_evals;
        self.jac_evals += w.jac_evals;
        self.lu_decomps += w.lu_decomps;
    }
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
    /// Step-size collapse: the step `h` fell below `floor = h_min_rel * |t|`
    /// ([`WorkBound::h_min_rel`](crate::WorkBound::h_min_rel)).
    StepCollapsed { t: f64, h: f64, floor: f64 },
    /// Stagnation: `rejected` of the last `attempts` step attempts were rejected (all of
    /// them: [`WorkBound::max_rejected_in_row`](crate::WorkBound::max_rejected_in_row);
    /// half or more of a window: [`WorkBound::stagnation_window`](crate::WorkBound::stagnation_window)).
    Stagnated {
        t: f64,
        rejected: u64,
        attempts: u64,
    },
    /// No progress: a window of `attempts` step attempts
    /// ([`WorkBound::stagnation_window`](crate::WorkBound::stagnation_window)) advanced `t`
    /// by only `advanced` seconds, less than 1e-4 of the pace the steps left need, with the
    /// step size not growing.
    NoProgress {
        t: f64,
        advanced: f64,
        attempts: u64,
    },
    /// More than `limit` Jacobians formed by differences in one call
    /// ([`WorkBound::max_differenced_jacobians`](crate::WorkBound::max_differenced_jacobians)).
    TooManyDifferencedSteps { t: f64, limit: u64 },
}

impl SolverError {
    /// The time of the last accepted point, which the state passed in holds (`None` for
    /// [`SolverError::InvalidArgument`], which leaves both untouched).
    pub fn time(&self) -> Option<f64> {
        match *self {
            SolverError::StepTooSmall { t, .. }
            | SolverError::TooManySteps { t, .. }
            | SolverError::NonFinite { t }
            | SolverError::Singular { t }
            | SolverError::StepCollapsed { t, .. }
            | SolverError::Stagnated { t, .. }
            | SolverError::NoProgress { t, .. }
            | SolverError::TooManyDifferencedSteps { t, .. } => Some(t),
            SolverError::InvalidArgument { .. } => None,
        }
    }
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
            SolverError::StepCollapsed { t, h, floor } => write!(
                f,
                "step size collapsed to {h:e} s, below {floor:e} s (the floor relative to the time) at t = {t} s"
            ),
            SolverError::Stagnated {
                t,
                rejected,
                attempts,
            } => write!(
                f,
                "stagnation: {rejected} of the last {attempts} step attempts rejected at t = {t} s"
            ),
            SolverError::NoProgress {
                t,
                advanced,
                attempts,
            } => write!(
                f,
                "no progress: {attempts} step attempts advanced only {advanced:e} s at t = {t} s"
            ),
            SolverError::TooManyDifferencedSteps { t, limit } => write!(
                f,
                "more than {limit} Jacobians by differences in one call, stopped at t = {t} s"
            ),
        }
    }
}

impl std::error::Error for SolverError {}
