//! What a method gives the core: one step attempt with its tableau, the exponent of its
//! step-size controller, and its policies. The core ([`crate::integrator`]) knows no
//! tableau; a method knows no step loop.
use crate::linearize::{JacobianPolicy, Linearization, Source};
use crate::lu::factor;
use crate::report::SolverStats;
use crate::system::OdeSystem;

/// One Rosenbrock method: a tableau and the policies it is run with.
pub(crate) trait Scheme {
    /// How it forms its Jacobian and lands on the end of a call.
    const POLICY: Policy;
    /// `1/q` of the controller `h_new = h * 0.9 err^(-1/q)`, `q` the order of the embedded
    /// solution plus one.
    const EXPONENT: f64;
    /// One step of size `h` from `(t, y)` with the linearization `lin` of that point (or, for
    /// a W-method, of an earlier one): the new solution in `ynew`, the embedded one in `yemb`.
    /// `N` is the system's `dim()`.
    #[allow(clippy::too_many_arguments)]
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
    ) -> Result<(), Attempt>;
}

/// The policies a method runs with.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Policy {
    /// When a new Jacobian is formed.
    pub(crate) jacobian: JacobianPolicy,
    /// Where it comes from.
    pub(crate) source: Source,
    /// How a call's last steps reach its end.
    pub(crate) landing: Landing,
    /// What step the next call starts from.
    pub(crate) handover: Handover,
}

/// How a call lands on its end time exactly.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Landing {
    /// What is left of the call is divided into equal steps no longer than the proposal (a
    /// short last step costs as much as a full one).
    EvenSplit,
    /// The step that would pass the end is clipped to it.
    Clip,
}

/// What step size a call hands the next one.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Handover {
    /// The last unclipped proposal, capped by what the call's *first* step proposed (the
    /// first step of a call meets the transient of the new inputs).
    CappedByFirstStep,
    /// The last unclipped proposal.
    LastProposal,
}

/// Why one step attempt failed.
pub(crate) enum Attempt {
    /// The iteration matrix was singular for this h.
    Singular,
    /// A stage produced NaN or infinity.
    NonFinite,
}

/// Forms and factors the iteration matrix `E = I / (gamma h) - J` of a Rosenbrock step,
/// counting the factorization. Returns the factors and the pivots.
pub(crate) fn factor_iteration_matrix<const N: usize>(
    jac: &[[f64; N]; N],
    gamma_h: f64,
    work: &mut SolverStats,
) -> Result<([[f64; N]; N], [usize; N]), Attempt> {
    let diag = 1.0 / gamma_h;
    let mut e = *jac;
    for i in 0..N {
        for j in 0..N {
            e[i][j] = -e[i][j];
        }
        e[i][i] += diag;
    }
    let mut piv = [0usize; N];
    work.lu_decomps += 1;
    factor(&mut e, &mut piv).map_err(|_| Attempt::Singular)?;
    Ok((e, piv))
}
