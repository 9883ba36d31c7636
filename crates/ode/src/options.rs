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
