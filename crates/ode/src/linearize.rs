//! The linearization of the system at a point, `f`, `df/dx` and `df/dt`: by the system
//! itself or by forward differences, and the two Jacobian policies that decide when a
//! method forms a new one.
use crate::options::SolverOptions;
use crate::report::{SolverError, SolverStats};
use crate::system::OdeSystem;

/// The Jacobian data of a point, reused by every step attempt from that point, for a
/// system of `N` states.
pub(crate) struct Linearization<const N: usize> {
    pub(crate) f0: [f64; N],
    pub(crate) jac: [[f64; N]; N],
    /// `df/dt`, zero for an autonomous system.
    pub(crate) f_t: [f64; N],
    /// Whether `jac` was formed here by differences (what the work bound counts).
    pub(crate) differenced: bool,
}

/// Where a method takes its linearization from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Source {
    /// [`OdeSystem::linearization`] if the system offers it (one pass), else as
    /// [`Source::JacobianOrDifferences`].
    System,
    /// [`OdeSystem::jacobian`] if the system offers it, else forward differences (`n`
    /// extra evaluations); `df/dt` by one more difference unless the system is autonomous.
    JacobianOrDifferences,
}

/// When a method forms a new Jacobian.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum JacobianPolicy {
    /// A fresh linearization at every accepted point: a Rosenbrock method's order needs the
    /// exact Jacobian.
    FreshPerStep,
    /// One matrix kept over a call, `f` alone evaluated at each accepted point; renewed only
    /// when a step from an older matrix is rejected (a W-method's order holds for any
    /// matrix, so a stale one costs accuracy of the error estimate, never order).
    KeepOverCall,
}

impl JacobianPolicy {
    /// The linearization at a newly reached point `(t, y)`, given the one of the point
    /// before. A non-finite value there rejects the step that reached it.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn at_new_point<S: OdeSystem, const N: usize>(
        self,
        source: Source,
        opts: &SolverOptions,
        sys: &S,
        t: f64,
        y: &[f64; N],
        old: &Linearization<N>,
        work: &mut SolverStats,
    ) -> Result<Linearization<N>, SolverError> {
        match self {
            JacobianPolicy::FreshPerStep => linearize(source, opts, sys, t, y, work),
            JacobianPolicy::KeepOverCall => refresh_f(sys, t, y, old, work),
        }
    }

    /// Whether the Jacobian after an accepted step belongs to the new point.
    pub(crate) fn fresh_after_accept(self) -> bool {
        self == JacobianPolicy::FreshPerStep
    }
}

/// `f`, `df/dx` (from `source`) and `df/dt` at `(t, y)`. A non-finite value here means the
/// point itself is bad.
pub(crate) fn linearize<S: OdeSystem, const N: usize>(
    source: Source,
    opts: &SolverOptions,
    sys: &S,
    t: f64,
    y: &[f64; N],
    work: &mut SolverStats,
) -> Result<Linearization<N>, SolverError> {
    let n = N;
    let mut lin = Linearization {
        f0: [0.0; N],
        jac: [[0.0; N]; N],
        f_t: [0.0; N],
        differenced: false,
    };
    if source == Source::System
        && sys.linearization_rows(
            t,
            &y[..],
            &mut lin.f0[..],
            lin.jac.as_flattened_mut(),
            &mut lin.f_t[..],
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
    let mut f1 = [0.0; N];
    if !sys.jacobian_rows(t, &y[..], lin.jac.as_flattened_mut()) {
        lin.differenced = true;
        let sqrt_eps = f64::EPSILON.sqrt();
        let mut yp = *y;
        for j in 0..n {
            let scale = y[j].abs().max(opts.atol[j] / opts.rtol);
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

/// `f` at a new point with the Jacobian and `df/dt` of `old` kept (the W-method's).
fn refresh_f<S: OdeSystem, const N: usize>(
    sys: &S,
    t: f64,
    y: &[f64; N],
    old: &Linearization<N>,
    work: &mut SolverStats,
) -> Result<Linearization<N>, SolverError> {
    let n = N;
    let mut lin = Linearization {
        f0: [0.0; N],
        jac: old.jac,
        f_t: old.f_t,
        differenced: false,
    };
    sys.rhs(t, &y[..n], &mut lin.f0[..n]);
    work.rhs_evals += 1;
    if all_finite(&lin.f0[..n]) {
        Ok(lin)
    } else {
        Err(SolverError::NonFinite { t })
    }
}

pub(crate) fn all_finite(v: &[f64]) -> bool {
    v.iter().all(|x| x.is_finite())
}
