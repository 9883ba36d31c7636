//! ROS34PW2, the Rosenbrock-W method of Rang & Angermann, "New Rosenbrock W-methods of
//! order 3 for partial differential algebraic equations of index 1", BIT 45 (2005) 761-787:
//! four stages, order 3 for *any* matrix `W` in place of the Jacobian (embedded order 2),
//! stiffly accurate and L-stable, `gamma = 0.4358665215084590` (the L-stable root of the
//! SDIRK3 polynomial).
//!
//! Because its order conditions hold for any `W`, the integrator may keep one Jacobian over
//! many steps. The published `(alpha, Gamma, b, b_hat)` form is turned here into the
//! transformed form of Hairer & Wanner (*Solving ODEs II*, IV.7, eq. 7.17 ff.) that Rodas4
//! uses, with one LU of `E = I / (gamma h) - W` per step:
//!
//! ```text
//! E u_i = f(t + alpha_i h, y + sum_{j<i} a_ij u_j) + sum_{j<i} (c_ij / h) u_j + h gamma_i f_t
//! y_new = y + sum m_i u_i,  y_emb = y + sum m_hat_i u_i,
//! a = alpha Gamma^-1, c = diag(1/gamma) - Gamma^-1, m = b Gamma^-1, m_hat = b_hat Gamma^-1.
//! ```
//!
//! The conversion ([`transformed`], a few dozen operations) runs once per `advance` call;
//! `crates/ode/tests/solver_rosw.rs` checks the W-method order conditions on the published
//! table and the observed orders.
//!
//! The method's policies: one Jacobian ([`OdeSystem::jacobian`] or differences) kept over a
//! call, renewed only after a rejection from an older point; equal steps to the end of a
//! call, the first step's proposal handed on. This module is public as `ode::rosw` for its
//! published coefficients.
use crate::linearize::{all_finite, JacobianPolicy, Linearization, Source};
use crate::lu::solve;
use crate::report::SolverStats;
use crate::scheme::{factor_iteration_matrix, Attempt, Handover, Landing, Policy, Scheme};
use crate::system::OdeSystem;

/// Number of stages.
pub const STAGES: usize = 4;
/// The diagonal of Gamma.
#[allow(clippy::excessive_precision)]
pub const GAMMA: f64 = 4.3586652150845900e-01;
/// Stage argument coefficients `alpha_ij` (strictly lower triangular).
#[allow(clippy::excessive_precision)]
pub const ALPHA: [[f64; 4]; 4] = [
    [0.0; 4],
    [8.7173304301691801e-01, 0.0, 0.0, 0.0],
    [8.4457060015369423e-01, -1.1299064236484185e-01, 0.0, 0.0],
    [0.0, 0.0, 1.0, 0.0],
];
/// The coupling `gamma_ij` of Gamma below its diagonal.
#[allow(clippy::excessive_precision)]
pub const GAMMA_IJ: [[f64; 4]; 4] = [
    [0.0; 4],
    [-8.7173304301691801e-01, 0.0, 0.0, 0.0],
    [-9.0338057013044082e-01, 5.4180672388095326e-02, 0.0, 0.0],
    [
        2.4212380706095346e-01,
        -1.2232505839045147e+00,
        5.4526025533510214e-01,
        0.0,
    ],
];
/// Weights of the order-3 solution.
#[allow(clippy::excessive_precision)]
pub const B: [f64; 4] = [
    2.4212380706095346e-01,
    -1.2232505839045147e+00,
    1.5452602553351020e+00,
    4.3586652150845900e-01,
];
/// Weights of the embedded order-2 solution.
#[allow(clippy::excessive_precision)]
pub const B_HAT: [f64; 4] = [
    3.7810903145819369e-01,
    -9.6042292212423178e-02,
    5.0000000000000000e-01,
    2.1793326075422950e-01,
];

/// The method in the transformed form.
pub struct Transformed {
    /// `a = alpha Gamma^-1`.
    pub a: [[f64; 4]; 4],
    /// `c_ij`, `j < i`, of `diag(1/gamma) - Gamma^-1`.
    pub c: [[f64; 4]; 4],
    /// `m = b Gamma^-1`, `m_hat = b_hat Gamma^-1`.
    pub m: [f64; 4],
    pub m_hat: [f64; 4],
    /// Stage times `alpha_i = sum_j alpha_ij` and `df/dt` weights `gamma_i = sum_j Gamma_ij`.
    pub alpha: [f64; 4],
    pub gamma: [f64; 4],
}

/// The transformed coefficients.
pub fn transformed() -> Transformed {
    // Full Gamma, then its inverse G (lower triangular, forward substitution by columns).
    let mut g_full = [[0.0; 4]; 4];
    let mut i = 0;
    while i < 4 {
        let mut j = 0;
        while j < i {
            g_full[i][j] = GAMMA_IJ[i][j];
            j += 1;
        }
        g_full[i][i] = GAMMA;
        i += 1;
    }
    let mut inv = [[0.0; 4]; 4];
    let mut j = 0;
    while j < 4 {
        inv[j][j] = 1.0 / GAMMA;
        let mut i = j + 1;
        while i < 4 {
            let mut s = 0.0;
            let mut k = j;
            while k < i {
                s += g_full[i][k] * inv[k][j];
                k += 1;
            }
            inv[i][j] = -s / GAMMA;
            i += 1;
        }
        j += 1;
    }
    let mut t = Transformed {
        a: [[0.0; 4]; 4],
        c: [[0.0; 4]; 4],
        m: [0.0; 4],
        m_hat: [0.0; 4],
        alpha: [0.0; 4],
        gamma: [0.0; 4],
    };
    let mut i = 0;
    while i < 4 {
        let mut j = 0;
        while j < 4 {
            let mut s = 0.0;
            let mut k = 0;
            while k < 4 {
                s += ALPHA[i][k] * inv[k][j];
                k += 1;
            }
            t.a[i][j] = s;
            if j < i {
                t.c[i][j] = -inv[i][j];
            }
            t.m[j] += B[i] * inv[i][j];
            t.m_hat[j] += B_HAT[i] * inv[i][j];
            t.alpha[i] += ALPHA[i][j];
            t.gamma[i] += g_full[i][j];
            j += 1;
        }
        i += 1;
    }
    t
}

/// ROS34PW2 run as [`crate::Method::Ros34Pw2`], with its transformed coefficients.
pub(crate) struct Ros34Pw2Method(pub(crate) Transformed);

impl Scheme for Ros34Pw2Method {
    const POLICY: Policy = Policy {
        jacobian: JacobianPolicy::KeepOverCall,
        source: Source::JacobianOrDifferences,
        landing: Landing::EvenSplit,
        handover: Handover::CappedByFirstStep,
    };
    const EXPONENT: f64 = 1.0 / 3.0;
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
        step(&self.0, sys, t, y, h, lin, ynew, yemb, work)
    }
}

/// One ROS34PW2 step of size `h` from `(t, y)` with the matrix `lin.jac` (any W) and
/// `f(t, y) = lin.f0`: the order-3 solution in `ynew`, the embedded one in `yemb`.
#[allow(clippy::too_many_arguments)]
fn step<S: OdeSystem, const N: usize>(
    tr: &Transformed,
    sys: &S,
    t: f64,
    y: &[f64; N],
    h: f64,
    lin: &Linearization<N>,
    ynew: &mut [f64; N],
    yemb: &mut [f64; N],
    work: &mut SolverStats,
) -> Result<(), Attempt> {
    let n = N;
    let (e, piv) = factor_iteration_matrix(&lin.jac, GAMMA * h, work)?;

    let mut u = [[0.0; N]; STAGES];
    let mut arg = [0.0; N];
    let mut rhs = [0.0; N];
    for s in 0..STAGES {
        if s == 0 {
            rhs = lin.f0;
        } else {
            for i in 0..n {
                let mut v = y[i];
                for j in 0..s {
                    v += tr.a[s][j] * u[j][i];
                }
                arg[i] = v;
            }
            sys.rhs(t + tr.alpha[s] * h, &arg[..n], &mut rhs[..n]);
            work.rhs_evals += 1;
            if !all_finite(&rhs[..n]) {
                return Err(Attempt::NonFinite);
            }
        }
        let hg = h * tr.gamma[s];
        for i in 0..n {
            let mut v = rhs[i] + hg * lin.f_t[i];
            for j in 0..s {
                v += (tr.c[s][j] / h) * u[j][i];
            }
            rhs[i] = v;
        }
        solve(&e, &piv, &mut rhs);
        u[s] = rhs;
    }
    for i in 0..n {
        let (mut a, mut b) = (y[i], y[i]);
        for s in 0..STAGES {
            a += tr.m[s] * u[s][i];
            b += tr.m_hat[s] * u[s][i];
        }
        ynew[i] = a;
        yemb[i] = b;
    }
    if !all_finite(&ynew[..n]) {
        return Err(Attempt::NonFinite);
    }
    Ok(())
}
