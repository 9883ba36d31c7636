//! Rodas4: the stiffly accurate, L-stable Rosenbrock method of order 4 (embedded order 3)
//! of Hairer & Wanner, *Solving ODEs II*, 2nd ed., sec. IV.7 (the coefficients of their
//! RODAS code, `METH = 1`), in the transformed form with `gamma = 1/4`.
//!
//! One step from `(t, y)` with size `h`, `J = df/dx(t, y)`, `f_t = df/dt(t, y)` and
//! `E = I / (gamma h) - J`, solves six linear systems with the one LU of `E`:
//!
//! ```text
//! E k_i = f(t + c_i h, y + sum_{j<i} a_ij k_j) + sum_{j<i} (c_ij / h) k_j + h d_i f_t
//! ```
//!
//! The argument of stage 6 is the embedded (order 3) solution `y + sum a_5j k_j + k_5`,
//! the new solution is that plus `k_6`, so `k_6` is the local error estimate. Stages 5 and 6
//! sit at `t + h` (stiff accuracy), which is what makes the method L-stable and free of
//! order reduction on strongly damped modes.
//!
//! Everything lives on the stack in arrays of exactly `sys.dim()` states (`N`, a
//! compile-time size: one compiled copy per state count).
//!
//! The method's policies: a fresh linearization at every step (the system's own if it has
//! one), equal steps to the end of a call, the first step's proposal handed on.
use crate::linearize::{all_finite, JacobianPolicy, Linearization, Source};
use crate::lu::solve;
use crate::report::SolverStats;
use crate::scheme::{factor_iteration_matrix, Attempt, Handover, Landing, Policy, Scheme};
use crate::system::OdeSystem;

const GAMMA: f64 = 0.25;
/// Stage times as fractions of the step.
const C: [f64; 6] = [0.0, 0.386, 0.21, 0.63, 1.0, 1.0];
/// `h d_i f_t` weights (the row sums of the Gamma matrix): zero for the stiffly accurate
/// stages 5 and 6.
#[allow(clippy::excessive_precision)]
const D: [f64; 6] = [0.25, -0.1043, 0.1035, -0.3620000000000023e-01, 0.0, 0.0];
// The tables keep the published 16-digit form (trailing zeros included) so that they can be
// checked digit by digit against the reference.
/// Stage argument coefficients `a_ij` (row i, columns j < i). Row 6 equals row 5 plus
/// `a_65 = 1`.
#[allow(clippy::excessive_precision)]
const A: [[f64; 5]; 6] = [
    [0.0; 5],
    [0.1544000000000000e+01, 0.0, 0.0, 0.0, 0.0],
    [
        0.9466785280815826e+00,
        0.2557011698983284e+00,
        0.0,
        0.0,
        0.0,
    ],
    [
        0.3314825187068521e+01,
        0.2896124015972201e+01,
        0.9986419139977817e+00,
        0.0,
        0.0,
    ],
    [
        0.1221224509226641e+01,
        0.6019134481288629e+01,
        0.1253708332932087e+02,
        -0.6878860361058950e+00,
        0.0,
    ],
    [
        0.1221224509226641e+01,
        0.6019134481288629e+01,
        0.1253708332932087e+02,
        -0.6878860361058950e+00,
        1.0,
    ],
];
/// Transformed coupling coefficients `c_ij` (divided by h when used).
#[allow(clippy::excessive_precision)]
const CC: [[f64; 5]; 6] = [
    [0.0; 5],
    [-0.5668800000000000e+01, 0.0, 0.0, 0.0, 0.0],
    [
        -0.2430093356833875e+01,
        -0.2063599157091915e+00,
        0.0,
        0.0,
        0.0,
    ],
    [
        -0.1073529058151375e+00,
        -0.9594562251023355e+01,
        -0.2047028614809616e+02,
        0.0,
        0.0,
    ],
    [
        0.7496443313967647e+01,
        -0.1024680431464352e+02,
        -0.3399990352819905e+02,
        0.1170890893206160e+02,
        0.0,
    ],
    [
        0.8083246795921522e+01,
        -0.7981132988064893e+01,
        -0.3152159432874371e+02,
        0.1631930543123136e+02,
        -0.6058818238834054e+01,
    ],
];

/// Rodas4 run as [`crate::Method::Rodas4`].
pub(crate) struct Rodas4Method;

impl Scheme for Rodas4Method {
    const POLICY: Policy = Policy {
        jacobian: JacobianPolicy::FreshPerStep,
        source: Source::System,
        landing: Landing::EvenSplit,
        handover: Handover::CappedByFirstStep,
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
        step(sys, t, y, h, lin, ynew, yemb, work)
    }
}

/// One Rodas4 step of size `h`: the new solution in `ynew`, the embedded one in `yemb`.
#[allow(clippy::too_many_arguments)]
pub(crate) fn step<S: OdeSystem, const N: usize>(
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

    let mut k = [[0.0; N]; 6];
    let mut arg = [0.0; N];
    let mut rhs = [0.0; N];
    for s in 0..6 {
        if s == 0 {
            rhs = lin.f0;
        } else {
            for i in 0..n {
                let mut v = y[i];
                for j in 0..s {
                    v += A[s][j] * k[j][i];
                }
                arg[i] = v;
            }
            sys.rhs(t + C[s] * h, &arg[..n], &mut rhs[..n]);
            work.rhs_evals += 1;
            if !all_finite(&rhs[..n]) {
                return Err(Attempt::NonFinite);
            }
        }
        let hd = h * D[s];
        for i in 0..n {
            let mut v = rhs[i] + hd * lin.f_t[i];
            for j in 0..s {
                v += (CC[s][j] / h) * k[j][i];
            }
            rhs[i] = v;
        }
        solve(&e, &piv, &mut rhs);
        k[s] = rhs;
    }
    // `arg` is now the stage-6 argument: the embedded solution.
    for i in 0..n {
        yemb[i] = arg[i];
        ynew[i] = arg[i] + k[5][i];
    }
    if !all_finite(&ynew[..n]) {
        return Err(Attempt::NonFinite);
    }
    Ok(())
}
