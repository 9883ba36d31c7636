//! The integrated spool-position electronics and the current drive.
//!
//! Command drive: `x_ref = x_s_max u_cmd / 10 V`, error `e = x_ref - x_s`, and a PI law
//! `i = sat(K_p e + K_I z, +-i_max)` with `dz/dt = e`. Anti-windup by back-calculation:
//! while the current is saturated, `dz/dt = e + (i - i_dem) / (K_I T_t)` with the tracking
//! time `T_t = K_p / K_I` (the PI's own integral time), so the integral stops growing
//! against the limit and the right-hand side stays continuous.
//! Current drive: the input `i_in` is the torque-motor current; the integral is frozen.

use crate::params::{DriveMode, Parameters};

/// Full-scale command (V) for the rated stroke.
pub const U_FULL_SCALE: f64 = 10.0;

/// Current (A) and integral rate (m) of the drive.
#[inline]
pub fn drive(
    p: &Parameters,
    mode: DriveMode,
    u_cmd: f64,
    i_in: f64,
    x_s: f64,
    z: f64,
) -> (f64, f64) {
    match mode {
        DriveMode::Current => (i_in, 0.0),
        DriveMode::Command => {
            let x_ref = p.x_s_max * u_cmd / U_FULL_SCALE;
            let e = x_ref - x_s;
            let i_dem = p.K_p * e + p.K_I * z;
            let i = i_dem.clamp(-p.i_max, p.i_max);
            let dz = if p.K_I > 0.0 && p.K_p > 0.0 {
                e + (i - i_dem) / p.K_p
            } else {
                e
            };
            (i, dz)
        }
    }
}

/// Partial derivatives of [`drive`]: `(di/dx_s, di/dz, di/du_cmd, di/di_in)` of the
/// current and `(d dz/dx_s, d dz/dz, d dz/du_cmd)` of the integral rate. At the current
/// limit the current no longer depends on the error, and back-calculation makes the
/// integral decay toward the limit.
#[inline]
pub fn drive_partials(
    p: &Parameters,
    mode: DriveMode,
    u_cmd: f64,
    x_s: f64,
    z: f64,
) -> ([f64; 4], [f64; 3]) {
    match mode {
        DriveMode::Current => ([0.0, 0.0, 0.0, 1.0], [0.0; 3]),
        DriveMode::Command => {
            let dx_ref = p.x_s_max / U_FULL_SCALE;
            let e = p.x_s_max * u_cmd / U_FULL_SCALE - x_s;
            let i_dem = p.K_p * e + p.K_I * z;
            let saturated = i_dem.abs() > p.i_max;
            let di = if saturated {
                [0.0; 4]
            } else {
                [-p.K_p, p.K_I, p.K_p * dx_ref, 0.0]
            };
            let ddz = if saturated && p.K_I > 0.0 && p.K_p > 0.0 {
                // dz = e + (+-i_max - K_p e - K_I z) / K_p = +-i_max / K_p - K_I z / K_p.
                [0.0, -p.K_I / p.K_p, 0.0]
            } else {
                [-1.0, 0.0, dx_ref]
            };
            (di, ddz)
        }
    }
}

/// State derivatives of the second-order Pade approximation of a delay `tau` on input `u`,
/// in states `z` scaled to the input's unit (A): `z1' = z2 / tau`,
/// `z2' = 12 (u - z1) / tau - 6 z2 / tau`; the delayed signal is `u - z2`. At steady state
/// `z = (u, 0)` and the output is `u`. Its phase matches the delay's `-360 f tau` to 1 deg
/// up to `f tau = 0.2`, its gain is exactly 1.
#[inline]
pub fn pade_rates(u: f64, z1: f64, z2: f64, tau: f64) -> (f64, f64) {
    (z2 / tau, (12.0 * (u - z1) - 6.0 * z2) / tau)
}

/// The Pade delay's output.
#[inline]
pub fn pade_output(u: f64, z2: f64) -> f64 {
    u - z2
}

/// State derivatives of the position sensor's second-order low-pass (natural frequency
/// `omega`, damping `zeta`): measured position `x_m` and its rate `v_m` follow `x_s`.
#[inline]
pub fn sensor_rates(x_s: f64, x_m: f64, v_m: f64, omega: f64, zeta: f64) -> (f64, f64) {
    (v_m, omega * omega * (x_s - x_m) - 2.0 * zeta * omega * v_m)
}
