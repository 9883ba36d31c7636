//! The periodic steady state of a sine test, reached without a long settling run.
//!
//! The model is linearised at its null equilibrium (the valve's analytic Jacobian `A =
//! df/dx` and the command's input vector `b = df/du_cmd`). For `u_cmd = U sin(w t)` the
//! linear model's periodic solution is `x(t) = Im(z e^{jwt})` with `(jw I - A) z = b U`, so
//! a test that starts at `x(0) = x_eq + Im(z)` starts on the linear model's orbit: what is
//! left to settle is only the nonlinear part (the metering laws, hysteresis), not the whole
//! response. Where the linear orbit would saturate the driver or touch a stop
//! ([`orbit_is_usable`]) the test starts from rest, as a bench does: a saturated loop can
//! have more than one periodic orbit, and the one reached from rest is the one measured. The slowest mode of `A` (the largest `-1 / Re(lambda)`) tells how
//! long that remainder takes to decay, and how much a difference between the state at the
//! start and at the end of a period says about the transient left (see
//! [`periodicity_defect`]).
//!
//! Everything is computed in the states' typical scales ([`servovalve::valve::layout`]),
//! where pressures (1e7 Pa) and positions (1e-5 m) are of one size.

use nalgebra::{DMatrix, DVector};
use servovalve::solver::N_MAX;
use servovalve::valve::{Inputs, Servovalve};

/// The linearisation of the valve at its current state and inputs, in scaled states
/// `y = x / s`.
pub struct Linear {
    /// `S^-1 A S`.
    pub a: DMatrix<f64>,
    /// `S^-1 df/du_cmd` (per volt).
    pub b: DVector<f64>,
    /// The scales `s`.
    pub scales: Vec<f64>,
}

/// Linearises the valve where it is.
pub fn linearize(valve: &Servovalve) -> Linear {
    let asm = valve.assembly();
    let n = asm.layout.n;
    let s = asm.layout.scales();
    let u = valve.inputs_now();
    let du = Inputs {
        u_cmd: 1.0,
        ..Inputs::ZERO
    };
    let mut jac = [[0.0; N_MAX]; N_MAX];
    let mut f_t = [0.0; N_MAX];
    asm.jacobian(&u, &du, valve.state(), &mut jac, &mut f_t[..n]);
    Linear {
        a: DMatrix::from_fn(n, n, |i, j| jac[i][j] * s[j] / s[i]),
        b: DVector::from_fn(n, |i, _| f_t[i] / s[i]),
        scales: s[..n].to_vec(),
    }
}

/// The linear model's periodic orbit: `x(t) = x_eq + zr sin(w t) + zi cos(w t)` (SI).
pub struct Orbit {
    pub zr: Vec<f64>,
    pub zi: Vec<f64>,
}

impl Linear {
    /// The linear periodic solution for `u_cmd = u_amp sin(w t)`; None if `jw I - A` is
    /// singular.
    pub fn periodic_orbit(&self, u_amp: f64, w: f64) -> Option<Orbit> {
        let n = self.b.len();
        // (jw I - A)(zr + j zi) = b U: real part -A zr - w zi = b U, imaginary w zr - A zi = 0.
        let mut m = DMatrix::zeros(2 * n, 2 * n);
        for i in 0..n {
            for j in 0..n {
                m[(i, j)] = -self.a[(i, j)];
                m[(n + i, n + j)] = -self.a[(i, j)];
            }
            m[(i, n + i)] = -w;
            m[(n + i, i)] = w;
        }
        let mut rhs = DVector::zeros(2 * n);
        for i in 0..n {
            rhs[i] = self.b[i] * u_amp;
        }
        let z = m.lu().solve(&rhs)?;
        let orbit = Orbit {
            zr: (0..n).map(|i| z[i] * self.scales[i]).collect(),
            zi: (0..n).map(|i| z[n + i] * self.scales[i]).collect(),
        };
        orbit
            .zr
            .iter()
            .chain(&orbit.zi)
            .all(|v| v.is_finite())
            .then_some(orbit)
    }

    /// The slowest decay time `max(-1 / Re(lambda))` (s) of the modes that decay, and
    /// whether the rest are neutral (`|Re(lambda)|` below 1e-9 of the fastest: a memory such
    /// as the hysteresis operator's, which one period of input wipes out). None if a mode
    /// grows (the linearised closed loop is unstable) or the eigenvalues cannot be computed.
    pub fn slowest_time_constant(&self) -> Option<(f64, bool)> {
        let ev = self.a.clone().complex_eigenvalues();
        let fastest = ev.iter().map(|l| l.norm()).fold(0.0, f64::max);
        let (mut slowest, mut neutral) = (0.0f64, false);
        for l in ev.iter() {
            if !l.re.is_finite() {
                return None;
            }
            if l.re.abs() <= 1e-9 * fastest {
                neutral = true;
            } else if l.re > 0.0 {
                return None;
            } else {
                slowest = slowest.max(-1.0 / l.re);
            }
        }
        Some((slowest, neutral))
    }
}

/// Whether the linear orbit stays where the model is linear enough to start on it: at 16
/// phases, the driver's demanded current (and the coil driver's voltage) within 90 % of
/// its limit, no contact, no
/// cavitation. Where it does not (a saturated test), the nonlinear model may settle on
/// another orbit than the one a test from rest reaches, so the test starts from rest.
pub fn orbit_is_usable(valve: &Servovalve, orbit: &Orbit, u_amp: f64) -> bool {
    let asm = valve.assembly();
    let x_eq = valve.state();
    let mut u = valve.inputs_now();
    let i_max = asm.p.i_max;
    (0..16).all(|k| {
        let phi = k as f64 * std::f64::consts::PI / 8.0;
        let (s, c) = phi.sin_cos();
        let x: Vec<f64> = (0..x_eq.len())
            .map(|i| x_eq[i] + orbit.zr[i] * s + orbit.zi[i] * c)
            .collect();
        u.u_cmd = u_amp * s;
        let e = asm.evaluate(&u, &x);
        let coil_ok = asm.layout.coil.is_none() || e.v_coil.abs() <= 0.9 * asm.p.V_max;
        e.i_dem.abs() <= 0.9 * i_max
            && e.i_del.abs() <= 0.9 * i_max
            && coil_ok
            && !e.flapper_contact
            && !e.spool_contact
            && !e.cavitation
    })
}

/// How far a period's end state is from its start state: the largest difference of any
/// state relative to that state's swing over the period (plus a floor of `floor` times
/// its typical scale, so that a state that hardly moves does not count its round-off).
pub fn periodicity_defect(
    start: &[f64],
    end: &[f64],
    lo: &[f64],
    hi: &[f64],
    scales: &[f64],
    floor: f64,
) -> f64 {
    (0..start.len())
        .map(|i| (end[i] - start[i]).abs() / (hi[i] - lo[i] + floor * scales[i]))
        .fold(0.0, f64::max)
}
