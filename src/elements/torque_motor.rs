//! The torque motor's electrical and magnetic side, beyond the base model's ideal gyrator
//! `T_m = -K_m i` (see [`super::mechanics::motor_torque`]). Each is an extension of
//! `effects.md`, switched off by its parameter's default.
//!
//! - Coil and current driver (`L_c > 0`): `L_c di/dt = v - R_c i + K_b omega_f`, the driver
//!   `v = sat(K_drv (i_dem - i), +-V_max)`. With `K_b = K_m` the gyrator conserves energy:
//!   the back-EMF power `K_b omega_f i` is exactly what the torque `-K_m i` takes from the
//!   armature. Small signal: a first-order lag with corner `(R_c + K_drv) / (2 pi L_c)`; at
//!   large amplitude and frequency the voltage limit slews the current.
//! - Magnetic hysteresis (`w_h > 0`): the torque follows the current through a play
//!   (backlash) operator of width `w_h`, made an ODE: the operator's output moves only when
//!   the current is more than `w_h / 2` away from it, with the time constant
//!   [`HYSTERESIS_TAU`]; far below `1 / HYSTERESIS_TAU` the loop is rate-independent.
//! - Eddy-current lag (`tau_m > 0`): the torque follows its static value through a
//!   first-order lag.

/// Time constant (s) with which the hysteresis operator's output catches up once the
/// current leaves the play band: 20 us, a corner of 8 kHz, far above the valve's bandwidth,
/// so the loop keeps the shape of a rate-independent play operator over the band that
/// matters (the extra lag is 2 deg at 1 kHz).
pub const HYSTERESIS_TAU: f64 = 2e-5;

/// Driver voltage (V) for demand `i_dem` and coil current `i`.
#[inline]
pub fn driver_voltage(k_drv: f64, v_max: f64, i_dem: f64, i: f64) -> f64 {
    (k_drv * (i_dem - i)).clamp(-v_max, v_max)
}

/// d(driver voltage)/d(i_dem - i): the gain, or zero at the voltage limit.
#[inline]
pub fn driver_voltage_slope(k_drv: f64, v_max: f64, i_dem: f64, i: f64) -> f64 {
    if (k_drv * (i_dem - i)).abs() < v_max {
        k_drv
    } else {
        0.0
    }
}

/// Rate of change of the coil current (A/s).
#[inline]
pub fn coil_rate(l_c: f64, r_c: f64, k_b: f64, v: f64, i: f64, omega_f: f64) -> f64 {
    (v - r_c * i + k_b * omega_f) / l_c
}

/// Rate of change (A/s) of the play operator's output `y` for input `i` and width `w`.
#[inline]
pub fn play_rate(i: f64, y: f64, w: f64) -> f64 {
    let d = i - y;
    let half = 0.5 * w;
    let excess = if d > half {
        d - half
    } else if d < -half {
        d + half
    } else {
        0.0
    };
    excess / HYSTERESIS_TAU
}

/// d(play rate)/di of [`play_rate`] (its derivative in `y` is the negative of this).
#[inline]
pub fn play_rate_slope(i: f64, y: f64, w: f64) -> f64 {
    if (i - y).abs() > 0.5 * w {
        1.0 / HYSTERESIS_TAU
    } else {
        0.0
    }
}

/// Rate of change of a first-order lag's output `y` toward `target` with time constant `tau`.
#[inline]
pub fn lag_rate(target: f64, y: f64, tau: f64) -> f64 {
    (target - y) / tau
}
