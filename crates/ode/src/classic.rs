//! Rodas4 as it was run before issue 8 ([`crate::Method::Rodas4Classic`]): the same tableau
//! and step as [`crate::rodas4`], with the old policies: the Jacobian by forward differences
//! at every step (the system's one-pass linearization is not asked for;
//! [`OdeSystem::jacobian`] is used if offered), the last step of a call clipped to its end,
//! and the next call starting from the unclipped proposal.
//!
//! It stays because the solver snapshot (`tests/solver_snapshot.rs` in the root crate) pins
//! its work on the standard valve run and `benches/servovalve_bench.rs` compares the
//! methods against it: it is the measured baseline of the other two.
use crate::linearize::{JacobianPolicy, Linearization, Source};
use crate::report::SolverStats;
use crate::rodas4;
use crate::scheme::{Attempt, Handover, Landing, Policy, Scheme};
use crate::system::OdeSystem;

/// Rodas4 run as [`crate::Method::Rodas4Classic`].
pub(crate) struct ClassicMethod;

impl Scheme for ClassicMethod {
    const POLICY: Policy = Policy {
        jacobian: JacobianPolicy::FreshPerStep,
        source: Source::JacobianOrDifferences,
        landing: Landing::Clip,
        handover: Handover::LastProposal,
    };
    const EXPONENT: f64 = 0.25;
    fn attempt<S: OdeSystem, const N: usize>(
        &self,
        sys: &S,
        t: f64,
        y: &[f64; N],
        h: f64,
        lin: &Linearization<N>,
        ynew: &mut [f64; N],
        yemb: &mut [f64; N],
        work: &mut SolverStats,
    ) -> Result<(), Attempt> {
        rodas4::step(sys, t, y, h, lin, ynew, yemb, work)
    }
}
