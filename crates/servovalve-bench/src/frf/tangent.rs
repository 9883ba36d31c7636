//! Sensitivities of a sine test's result (gain in dB and phase in degrees of the
//! fundamental) to parameters, from the tangent (variational) equations along the test's
//! periodic orbit instead of one more sine test per parameter.
//!
//! Along the orbit `x(t)` of the fitted window (one period for [`Settling::Periodic`], the
//! fitted periods for [`Settling::Fixed`]) the sensitivity `S = dx/dtheta` obeys
//! `S' = J(t) S + g(t)`, with `J = df/dx` the valve's analytic state Jacobian
//! ([`servovalve::valve::equations::Assembly::jacobian`]) and `g = df/dtheta` the central
//! difference of the right-hand side alone between the two parameter sets of a
//! [`Direction`] at the same state and inputs (cheap against a sine test). The orbit is
//! periodic, and so is its sensitivity: `S(T) = S(0)`. The test's last period is the
//! window (its states kept at every communication point); where it touches a contact, the
//! current limit or cavitation, one more period is run on a grid
//! [`super::WINDOW_DIVISION`] times finer and is the window instead. The equations are
//! integrated on the window's grid, each step by implicit Euler in two half steps (the
//! midpoint's Jacobian the mean of the ends') and in one, extrapolated (second order and
//! L-stable: the pilot pressures' and the contacts' fast modes are damped, where the
//! trapezoidal rule carries them along, measured 2 to 3 times further off). From `S(0) = 0` the end gives `S(T) = Phi S(0) + P` with the
//! monodromy matrix
//! `Phi` propagated alongside, so `S(0) = (I - Phi)^-1
//! P` (a least-squares solution in the states' typical scales when `I - Phi` is singular,
//! a neutral mode such as a play operator that never engages). The recorded output
//! `x_s_meas` is a state (the spool position or the sensor's), and the fit of the
//! fundamental ([`crate::signal::sine_fit`]) is linear in the samples, so its derivative
//! is the same fit of the output's sensitivity; gain and phase follow by the chain rule
//! (the reference amplitude `x_s_max U / 10 V` included).
//!
//! What the tangent leaves out: the solver's own error (the orbit is the solver's, to its
//! tolerance) and the jump of a state at an event (there is none: every element of the
//! model is continuous; contacts and friction are stiff but smooth). Its error against
//! central differences of the sine test itself is measured in `tests/tangent.rs`.
//!
//! [`Settling::Periodic`]: super::Settling::Periodic
//! [`Settling::Fixed`]: super::Settling::Fixed

use nalgebra::DMatrix;

use super::{sine_test_impl, Hold, SinePoint, SineTestConfig, SineTestError, Window};
use crate::signal::sine_fit;
use servovalve::params::Parameters;
use servovalve::solver::N_MAX;
use servovalve::valve::{layout, Inputs, ModelError, Servovalve};

/// A direction in parameter space: the sets a small step above and below the point, and
/// the step's length between them (`span`), so that a derivative is `(q(plus) -
/// q(minus)) / span` in the limit of a small step. Only the right-hand side (and the
/// reference amplitude's `x_s_max`) is evaluated at these sets, never a sine test.
#[derive(Debug, Clone, Copy)]
pub struct Direction {
    pub plus: Parameters,
    pub minus: Parameters,
    pub span: f64,
}

/// A sine test's result with its sensitivities, one per [`Direction`].
#[derive(Debug, Clone, PartialEq)]
pub struct TangentPoint {
    pub point: SinePoint,
    /// d gain_dB / d direction.
    pub d_gain_dB: Vec<f64>,
    /// d phase_deg / d direction.
    pub d_phase_deg: Vec<f64>,
}

/// Runs one sine test and gives its result's sensitivities along `dirs` from the tangent
/// equations (see the module's docs). Errors as [`super::sine_test`], and a model error
/// when a direction's sets are refused by the model or change its states' layout (an
/// extension switched on or off).
pub fn sine_test_tangent(
    params: &Parameters,
    amplitude_pct: f64,
    f: f64,
    cfg: &SineTestConfig,
    dirs: &[Direction],
) -> Result<TangentPoint, SineTestError> {
    let (point, _, win) = sine_test_impl(params, amplitude_pct, f, cfg, false, true)?;
    let win = win.expect("a window was asked for");
    let (d_gain_dB, d_phase_deg) = sensitivities(&win, cfg.hold, f, dirs)?;
    Ok(TangentPoint {
        point,
        d_gain_dB,
        d_phase_deg,
    })
}

/// Whether a window stays where the model is smooth: no contact, the driver's current
/// within its limit, no cavitation at any of its points (else the tangent equations need a
/// finer grid, [`super::WINDOW_DIVISION`]).
pub(crate) fn is_smooth(win: &Window) -> bool {
    let Ok(v) = Servovalve::new(win.params) else {
        return false;
    };
    let asm = v.assembly();
    win.x.iter().zip(&win.t).all(|(x, &t)| {
        let mut u = win.inputs;
        u.u_cmd = win.u_applied * (win.w * t).sin();
        let e = asm.evaluate(&u, x);
        e.i_dem.abs() <= asm.p.i_max && !e.flapper_contact && !e.spool_contact && !e.cavitation
    })
}

/// The valve at a direction's end, as the test simulates it (command drive, its tolerance).
fn valve_at(p: &Parameters, like: &Parameters) -> Result<Servovalve, ModelError> {
    let mut q = *p;
    q.drive_mode = like.drive_mode;
    q.rtol = like.rtol;
    Servovalve::new(q)
}

fn sensitivities(
    win: &Window,
    hold: Hold,
    f: f64,
    dirs: &[Direction],
) -> Result<(Vec<f64>, Vec<f64>), SineTestError> {
    let base = Servovalve::new(win.params)?;
    let asm = base.assembly();
    let n = asm.layout.n;
    let m = dirs.len();
    let ends: Vec<(Servovalve, Servovalve)> = dirs
        .iter()
        .map(|d| {
            Ok((
                valve_at(&d.plus, &win.params)?,
                valve_at(&d.minus, &win.params)?,
            ))
        })
        .collect::<Result<_, ModelError>>()?;
    if ends
        .iter()
        .any(|(a, b)| a.assembly().layout.n != n || b.assembly().layout.n != n)
    {
        return Err(SineTestError::Tangent(
            "a parameter step changes the model's states (an extension switched on or off)".into(),
        ));
    }
    if hold != Hold::Linear {
        return Err(SineTestError::Tangent(
            "sensitivities are made for the linear hold only".into(),
        ));
    }
    let s = asm.layout.scales();
    let out = asm.layout.sensor.unwrap_or(layout::X_S);
    let (w, a) = (win.w, win.u_applied);
    // Scaled Jacobian and scaled g at each communication point: Jhat = S^-1 J S, ghat =
    // S^-1 g.
    let local: Vec<(DMatrix<f64>, DMatrix<f64>)> = win
        .x
        .iter()
        .zip(&win.t)
        .map(|(x, &t)| {
            let mut u = win.inputs;
            u.u_cmd = a * (w * t).sin();
            let mut jac = [[0.0; N_MAX]; N_MAX];
            let mut f_t = [0.0; N_MAX];
            asm.jacobian(&u, &Inputs::ZERO, x, &mut jac, &mut f_t[..n]);
            let j = DMatrix::from_fn(n, n, |r, c| jac[r][c] * s[c] / s[r]);
            let mut g = DMatrix::zeros(n, m);
            let (mut fp, mut fm) = ([0.0; N_MAX], [0.0; N_MAX]);
            for (c, ((vp, vm), d)) in ends.iter().zip(dirs).enumerate() {
                let (ap, am) = (vp.assembly(), vm.assembly());
                ap.derivatives(&ap.evaluate(&u, x), &mut fp[..n]);
                am.derivatives(&am.evaluate(&u, x), &mut fm[..n]);
                for r in 0..n {
                    g[(r, c)] = (fp[r] - fm[r]) / d.span / s[r];
                }
            }
            (j, g)
        })
        .collect();
    let t_all = &win.t;
    let x_out: Vec<f64> = win.x.iter().map(|x| x[out]).collect();
    let (fit0, dab) = periodic_output(&local, t_all, &x_out, win.h, out, s[out], f, m)?;
    let (a0, b0) = fit0;
    let amp2 = a0 * a0 + b0 * b0;
    let mut dg = Vec::with_capacity(m);
    let mut dp = Vec::with_capacity(m);
    for (d, &(ad, bd)) in dirs.iter().zip(&dab) {
        let dln_amp = (a0 * ad + b0 * bd) / amp2;
        let dln_ref = (d.plus.x_s_max.ln() - d.minus.x_s_max.ln()) / d.span;
        dg.push(20.0 / std::f64::consts::LN_10 * (dln_amp - dln_ref));
        dp.push(((b0 * ad - a0 * bd) / amp2).to_degrees());
    }
    Ok((dg, dp))
}

/// The fitted `(a, b)` of the output, and of its sensitivity along each direction.
type Coefficients = ((f64, f64), Vec<(f64, f64)>);

/// The periodic solution of the tangent equations on the window's points: each step by
/// implicit Euler in two half steps (the Jacobian and `g` at the midpoint the mean of the
/// ends') and in one, extrapolated (`2 Z_half,half - Z_full`: second order, L-stable);
/// the fitted `(a, b)` of the output and of its sensitivity along each of the `m`
/// directions.
#[allow(clippy::too_many_arguments)]
fn periodic_output(
    local: &[(DMatrix<f64>, DMatrix<f64>)],
    t_all: &[f64],
    x_out: &[f64],
    h: f64,
    out: usize,
    s_out: f64,
    f: f64,
    m: usize,
) -> Result<Coefficients, SineTestError> {
    let n = local[0].0.nrows();
    let steps = t_all.len() - 1;
    let eye = DMatrix::<f64>::identity(n, n);
    let singular =
        || SineTestError::Tangent("the tangent equations' step matrix is singular".into());
    // One implicit-Euler step of length `dt` from `z` with Jacobian `j` and `g` at its end.
    let ie = |z: &DMatrix<f64>, j: &DMatrix<f64>, g: &DMatrix<f64>, dt: f64| {
        let mut rhs = z.clone();
        {
            let mut p = rhs.view_mut((0, n), (n, m));
            p += g * dt;
        }
        (&eye - j * dt).lu().solve(&rhs).ok_or_else(singular)
    };
    // [Phi_k | P_k] from [I | 0]; the output's row of each kept.
    let mut y = DMatrix::zeros(n + m, steps + 1);
    let mut z = DMatrix::from_fn(n, n + m, |r, c| if r == c { 1.0 } else { 0.0 });
    y.set_column(0, &z.row(out).transpose());
    for k in 0..steps {
        let (j0, g0) = &local[k];
        let (j1, g1) = &local[k + 1];
        let (jm, gm) = ((j0 + j1) * 0.5, (g0 + g1) * 0.5);
        let half = ie(&ie(&z, &jm, &gm, 0.5 * h)?, j1, g1, 0.5 * h)?;
        let full = ie(&z, j1, g1, h)?;
        z = half * 2.0 - full;
        y.set_column(k + 1, &z.row(out).transpose());
    }
    // Periodic sensitivity: S0 = (I - Phi)^-1 P (scaled).
    let phi = z.view((0, 0), (n, n)).into_owned();
    let p_end = z.view((0, n), (n, m)).into_owned();
    // A periodic sensitivity exists for an asymptotically stable orbit only: where the
    // monodromy matrix has an eigenvalue outside the unit circle (measured: 6.0 with a
    // sensor filter at 1.1 kHz, 40 % and 250 Hz, where the tangent had the wrong sign),
    // the orbit the test reached is not one the tangent describes; the caller falls back.
    let rho = phi
        .complex_eigenvalues()
        .iter()
        .map(|c| c.norm())
        .fold(0.0, f64::max);
    if rho.is_nan() || rho >= 1.0 {
        return Err(SineTestError::Tangent(format!(
            "the monodromy matrix's spectral radius is {rho:.3} (not below 1): the orbit is not asymptotically stable in its tangent"
        )));
    }
    let svd = (&eye - &phi).svd(true, true);
    let s0 = svd
        .solve(&p_end, 1e-10 * svd.singular_values.max())
        .map_err(|e| SineTestError::Tangent(format!("the periodicity condition: {e}")))?;
    let t_fit = &t_all[..steps];
    let fit0 = sine_fit(t_fit, &x_out[..steps], f).expect("the test's own fit succeeded");
    let d = (0..m)
        .map(|c| {
            let ys: Vec<f64> = (0..steps)
                .map(|k| {
                    let col = y.column(k);
                    let v: f64 = (0..n).map(|i| col[i] * s0[(i, c)]).sum::<f64>() + col[n + c];
                    v * s_out
                })
                .collect();
            ab(&sine_fit(t_fit, &ys, f).expect("the same samples' times as the test's fit"))
        })
        .collect();
    Ok((ab(&fit0), d))
}

/// The cosine and sine coefficients `(a, b)` of a fit (`a cos + b sin`).
fn ab(fit: &crate::signal::SineFit) -> (f64, f64) {
    (
        fit.amplitude * fit.phase.sin(),
        fit.amplitude * fit.phase.cos(),
    )
}
