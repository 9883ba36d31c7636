//! Error and step-size control, common to every method: the weighted error norm, the
//! controller's constants, and the first step of a call without a proposal.
use crate::options::SolverOptions;
use crate::report::SolverStats;
use crate::system::OdeSystem;

/// Safety factor of the controller.
pub(crate) const SAFETY: f64 = 0.9;
/// Bounds on `h_new / h`.
pub(crate) const FAC_MIN: f64 = 0.2;
pub(crate) const FAC_MAX: f64 = 6.0;

/// Weighted RMS norm of the error estimate `ynew - yemb`, scaled by
/// `atol_i + rtol * max(|y_i|, |ynew_i|)`.
pub(crate) fn error_norm<const N: usize>(
    o: &SolverOptions,
    y: &[f64; N],
    ynew: &[f64; N],
    yemb: &[f64; N],
) -> f64 {
    let n = N;
    let mut sum = 0.0;
    for i in 0..n {
        let sk = o.atol[i] + o.rtol * y[i].abs().max(ynew[i].abs());
        let e = (ynew[i] - yemb[i]) / sk;
        sum += e * e;
    }
    (sum / n as f64).sqrt()
}

/// A first step from a cheap explicit estimate (Hairer, Norsett & Wanner, *Solving ODEs
/// I*, II.4), bounded by the span and `h_max`. Costs one right-hand-side evaluation.
#[allow(clippy::too_many_arguments)]
pub(crate) fn initial_step<S: OdeSystem, const N: usize>(
    o: &SolverOptions,
    sys: &S,
    t: f64,
    y: &[f64; N],
    f0: &[f64; N],
    span: f64,
    work: &mut SolverStats,
) -> f64 {
    let n = N;
    let mut d0 = 0.0;
    let mut d1 = 0.0;
    for i in 0..n {
        let sk = o.atol[i] + o.rtol * y[i].abs();
        d0 += (y[i] / sk).powi(2);
        d1 += (f0[i] / sk).powi(2);
    }
    let (d0, d1) = ((d0 / n as f64).sqrt(), (d1 / n as f64).sqrt());
    let mut h0 = if d0 < 1e-5 || d1 < 1e-5 {
        1e-6
    } else {
        0.01 * d0 / d1
    };
    h0 = h0.min(span).min(o.h_max);
    let mut y1 = [0.0; N];
    for i in 0..n {
        y1[i] = y[i] + h0 * f0[i];
    }
    let mut f1 = [0.0; N];
    sys.rhs(t + h0, &y1[..n], &mut f1[..n]);
    work.rhs_evals += 1;
    let mut d2 = 0.0;
    for i in 0..n {
        let sk = o.atol[i] + o.rtol * y[i].abs();
        d2 += ((f1[i] - f0[i]) / sk).powi(2);
    }
    let d2 = (d2 / n as f64).sqrt() / h0;
    let h = if !d2.is_finite() {
        0.1 * h0
    } else if d1.max(d2) <= 1e-15 {
        (h0 * 1e-3).max(1e-6)
    } else {
        (0.01 / d1.max(d2)).powf(0.2)
    };
    h.min(100.0 * h0).min(span).min(o.h_max)
}
