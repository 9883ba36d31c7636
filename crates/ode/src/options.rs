//! The integrator's settings: tolerances, step bounds, and which method it runs.
use crate::system::{Vector, N_MAX};

/// Which Rosenbrock method the integrator runs. Each is one file with its tableau and its
/// policies: how it forms its Jacobian, how it lands on the end of a call and what step it
/// hands the next call. All share one core (the step loop, error and step-size control).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Method {
    /// Rodas4 (`rodas4.rs`) with a fresh linearization at every step: the system's own
    /// ([`OdeSystem::linearization`](crate::OdeSystem::linearization), else
    /// [`OdeSystem::jacobian`](crate::OdeSystem::jacobian), else differences). A call of
    /// several steps hands the next call the step its *first* step proposed (if smaller than
    /// the last proposal): in a co-simulation the inputs change at every call boundary, and
    /// the first step of a call is the one that meets the new transient, so the next call's
    /// first step is then rarely rejected.
    #[default]
    Rodas4,
    /// The Rosenbrock-W method ROS34PW2 of Rang & Angermann (2005) (`ros34pw2.rs`): four
    /// stages, order 3 with any matrix in place of the Jacobian (embedded order 2), stiffly
    /// accurate and L-stable. Its Jacobian ([`OdeSystem::jacobian`](crate::OdeSystem::jacobian)
    /// or differences) is formed once per call, and again only after a rejected step from an
    /// older one; every other step costs four evaluations of `f` and one LU. Step-size
    /// hand-over as [`Method::Rodas4`].
    Ros34Pw2,
    /// The method before issue 8 (`classic.rs`), kept for comparison: Rodas4 with the
    /// Jacobian by forward differences at every step (even if the system offers its
    /// linearization; [`OdeSystem::jacobian`](crate::OdeSystem::jacobian) alone is used if
    /// offered), `df/dt` by one more difference, the last step of a call clipped, and the
    /// next call starting from the unclipped step proposal.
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
    /// The method: its Jacobian policy and its step-size hand-over between calls.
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

/// The bounds on the work of one `advance` call besides [`SolverOptions::max_steps`], each
/// checked as the steps go, at the cost of a comparison per step, so that no legal input
/// makes a call run long before it fails: a step size that collapses relative to the time,
/// step attempts that keep failing, and a lower limit on the steps whose Jacobian is formed
/// by differences (each costs `dim()` extra evaluations of `f`). Set with
/// [`Rosenbrock::set_work_bound`](crate::Rosenbrock::set_work_bound); every integrator
/// starts with [`WorkBound::default`]. None of them changes a call that stays within it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WorkBound {
    /// Step-size collapse: a step (other than the one landing on the end of the call)
    /// shorter than `h_min_rel * |t|` fails with
    /// [`SolverError::StepCollapsed`](crate::SolverError::StepCollapsed). Default
    /// `1024 * f64::EPSILON` (about 2.3e-13): below it the stage times `t + c_i h` are
    /// rounded by more than a thousandth of the step. `0` turns the check off (the absolute
    /// [`SolverOptions::h_min`] and `t + h == t` still hold).
    pub h_min_rel: f64,
    /// Stagnation: this many step attempts rejected in a row (error test, non-finite stage,
    /// singular matrix) fail with [`SolverError::Stagnated`](crate::SolverError::Stagnated).
    /// Default 32: each rejection shrinks the step by at least a tenth, and a transient that
    /// meets a too-long step needs a handful.
    pub max_rejected_in_row: u64,
    /// Stagnation over a window: in each run of this many consecutive attempts (counted from
    /// the start of the call), half or more rejected fails with
    /// [`SolverError::Stagnated`](crate::SolverError::Stagnated): the step size then cycles
    /// (a discontinuous right-hand side chattering) instead of making progress. At the end
    /// of each window, one that advanced `t` by less than 1e-4 of the pace the remaining
    /// steps need to reach the end, with the step size not growing, fails with
    /// [`SolverError::NoProgress`](crate::SolverError::NoProgress). Default 256.
    pub stagnation_window: u64,
    /// The lower step limit when the Jacobian is by differences: a call that forms more
    /// than this many Jacobians by differences (one per step for the methods that renew it
    /// at every step, one per call and rejection for the W-method) fails with
    /// [`SolverError::TooManyDifferencedSteps`](crate::SolverError::TooManyDifferencedSteps).
    /// Default [`MAX_DIFFERENCED_STEPS_PER_CALL`](crate::MAX_DIFFERENCED_STEPS_PER_CALL), a
    /// tenth of the models' step limit.
    pub max_differenced_jacobians: u64,
}

impl Default for WorkBound {
    fn default() -> Self {
        WorkBound {
            h_min_rel: 1024.0 * f64::EPSILON,
            max_rejected_in_row: 32,
            stagnation_window: 256,
            max_differenced_jacobians: crate::MAX_DIFFERENCED_STEPS_PER_CALL,
        }
    }
}

/// What stops a call that needs many internal steps, and after how many accepted steps:
/// the one rule for a co-simulation step's up-front work bound
/// ([`Rosenbrock::step_limit`](crate::Rosenbrock::step_limit)). A step that needs more
/// internal steps than `steps` at its step bound `h_max` fails after doing that much work,
/// so it can be refused before it starts.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct StepLimit {
    /// The most accepted internal steps one call can take.
    pub steps: u64,
    /// Which limit it is, for a message (the option or bound that sets it).
    pub name: &'static str,
}

impl StepLimit {
    /// The name of the limit [`SolverOptions::max_steps`] sets.
    pub const MAX_STEPS: &'static str = "internal steps per call (SolverOptions::max_steps)";
    /// The name of the limit [`WorkBound::max_differenced_jacobians`] sets.
    pub const DIFFERENCED: &'static str =
        "internal steps per call with the Jacobian by differences (WorkBound::max_differenced_jacobians)";
}

impl std::fmt::Display for StepLimit {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{} {}", self.steps, self.name)
    }
}
