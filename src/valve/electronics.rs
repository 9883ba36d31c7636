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
pub fn drive(p: &Parameters, mode: DriveMode, u_cmd: f64, i_in: f64, x_s: f64, z: f64) -> (f64, f64) {
    match mode {
        DriveMode::Current => (i_in, 0.0),
        DriveMode::Command => {
            let x_ref = p.x_s_max * u_cmd / U_FULL_SCALE;
            let e = x_ref - x_s;
            let i_dem = p.K_p * e + p.K_I * z;
            let i = i_dem.clamp(-p.i_max, p.i_max);
            let dz = if p.K_I > 0.0 && p.K_p > 0.0 { e + (i - i_dem) / p.K_p } else { e };
            (i, dz)
        }
    }
}
