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
//!   over a whole call (see [`ros34pw2`], also reachable as `ode::rosw`).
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
//! `h_min` and `max_steps` bound the work of one call, and so does a [`WorkBound`] checked
//! as the steps go (a comparison per step): a step collapsing below a floor relative to
//! `t`, attempts rejected many times in a row or half of a window of them (stagnation), and
//! a lower limit on the Jacobians formed by differences; each fails with its own
//! [`SolverError`] variant at the last accepted point.
//!
//! **Layout** (each layer uses only the ones above it; no module imports the core back):
//!
//! - `system.rs`: [`OdeSystem`], [`N_MAX`], [`Vector`], [`Matrix`]; `options.rs`:
//!   [`SolverOptions`], [`Method`]; `report.rs`: [`SolverStats`], [`StepReport`],
//!   [`SolverError`]; `lu.rs`: the pivoted LU.
//! - `linearize.rs`: the Jacobian policy as types: where a linearization comes from (the
//!   system's one pass, its `jacobian`, or forward differences) and when a method forms a
//!   new one (fresh at every step, or kept over a call as a W-method may).
//! - `control.rs`: the error norm, the controller's constants, the initial step.
//! - `scheme.rs`: the `Scheme` trait a method implements (its step attempt with its tableau,
//!   its controller exponent, its policies) and the iteration matrix they share.
//! - one file per method with its tableau: `rodas4.rs` (Rodas4), `ros34pw2.rs` (ROS34PW2),
//!   `classic.rs` (Rodas4 with the policies before issue 8).
//! - `integrator.rs`: the one Rosenbrock core, [`Rosenbrock`] (alias [`Rodas4`]): the step
//!   loop, error test and step-size control, the hand-over between calls, the work bounds.
#![forbid(unsafe_code)]
#![allow(clippy::needless_range_loop)]

mod classic;
mod control;
mod integrator;
mod linearize;
mod lu;
mod options;
mod report;
mod rodas4;
pub mod ros34pw2;
mod scheme;
mod system;

pub use integrator::{Rodas4, Rosenbrock};
pub use lu::{lu_factor, lu_solve, LuError};
pub use options::{Method, SolverOptions, StepLimit, WorkBound};
pub use report::{SolverError, SolverStats, StepReport};
/// The ROS34PW2 coefficients under their former module name.
pub use ros34pw2 as rosw;
pub use system::{Matrix, OdeSystem, Vector, N_MAX};

/// The models' bound on the internal steps of one `advance` (their `max_steps`): a call that
/// needs more fails, and a co-simulation step can check it before it starts (with the
/// differenced-Jacobian limit below: [`Rosenbrock::step_limit`] says which applies).
pub const MAX_STEPS_PER_CALL: u64 = 200_000;

/// The default of [`WorkBound::max_differenced_jacobians`]: a tenth of
/// [`MAX_STEPS_PER_CALL`], since a step whose Jacobian is by differences costs `dim()` extra
/// evaluations of `f` (the valve's 7 when its four-port solve is not differentiated).
pub const MAX_DIFFERENCED_STEPS_PER_CALL: u64 = MAX_STEPS_PER_CALL / 10;
