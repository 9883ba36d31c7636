//! Rodas4 (to be written).
use super::{OdeSystem, SolverError, SolverOptions, SolverStats, StepReport};

/// The Rodas4 integrator with its step-size controller state.
#[derive(Debug, Clone, PartialEq)]
pub struct Rodas4 {
    opts: SolverOptions,
    h_next: f64,
    stats: SolverStats,
}

impl Rodas4 {
    pub fn new(opts: SolverOptions) -> Self { Rodas4 { opts, h_next: 0.0, stats: SolverStats::default() } }
    pub fn options(&self) -> &SolverOptions { &self.opts }
    pub fn set_options(&mut self, opts: SolverOptions) { self.opts = opts }
    /// Advances `x` (length `sys.dim()`) from `*t` to exactly `t_end`.
    pub fn advance<S: OdeSystem>(&mut self, sys: &S, t: &mut f64, x: &mut [f64], t_end: f64) -> Result<StepReport, SolverError> { let _ = (sys, t, x, t_end); todo!() }
    /// Call after the inputs changed: the next step starts from a fresh Jacobian.
    pub fn restart(&mut self) {}
    pub fn stats(&self) -> SolverStats { self.stats }
    pub fn set_stats(&mut self, s: SolverStats) { self.stats = s }
    /// The step size the controller proposes for the next step (0: none yet).
    pub fn h_next(&self) -> f64 { self.h_next }
    pub fn set_h_next(&mut self, h: f64) { self.h_next = h }
}
