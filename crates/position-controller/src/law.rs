//! The control law and the built-in reference, as functions of time and state, shared by
//! the FMU's exact step ([`crate::PositionController`]) and by a monolithic system model
//! that integrates the controller together with the plant (`crates/hydraulic-system`).
//!
//! - reference (`ref_mode = 1`): `x_set(t) = x_ref0 + dx_ref s((t - t_ref) / T_ref)` with the
//!   cubic smooth step `s(tau) = 3 tau^2 - 2 tau^3` on [0, 1] (0 before, 1 after: continuous
//!   with a continuous rate), a jump at `t_ref` if `T_ref = 0`; `ref_mode = 0`: the input;
//! - error `e = x_set - x_p`; command `u = clamp(K_p e + K_i z, -u_max, u_max)`;
//! - integral `dz/dt = e`, held while the command is saturated and the error would drive it
//!   further into saturation (conditional integration, the anti-windup).

use crate::variables::Parameters;

/// The cubic smooth step on [0, 1].
fn smooth(tau: f64) -> f64 {
    let s = tau.clamp(0.0, 1.0);
    s * s * (3.0 - 2.0 * s)
}

/// The integral of [`smooth`] from 0 to `tau` (for `tau` > 1: `1/2 + (tau - 1)`).
fn smooth_integral(tau: f64) -> f64 {
    if tau <= 0.0 {
        0.0
    } else if tau >= 1.0 {
        0.5 + (tau - 1.0)
    } else {
        tau * tau * tau * (1.0 - 0.5 * tau)
    }
}

/// The built-in reference at time `t`.
pub fn reference(p: &Parameters, t: f64) -> f64 {
    let step = if p.T_ref > 0.0 {
        smooth((t - p.t_ref) / p.T_ref)
    } else if t >= p.t_ref {
        1.0
    } else {
        0.0
    };
    p.x_ref0 + p.dx_ref * step
}

/// The exact integral of the built-in reference from `t0` to `t1` (`t1 >= t0`).
pub fn reference_integral(p: &Parameters, t0: f64, t1: f64) -> f64 {
    let rise = |t: f64| {
        if p.T_ref > 0.0 {
            p.T_ref * smooth_integral((t - p.t_ref) / p.T_ref)
        } else {
            (t - p.t_ref).max(0.0)
        }
    };
    p.x_ref0 * (t1 - t0) + p.dx_ref * (rise(t1) - rise(t0))
}

/// The reference in effect: the input `x_ref` (ref_mode 0) or the built-in one at `t`.
pub fn setpoint(p: &Parameters, t: f64, x_ref_input: f64) -> f64 {
    if p.ref_mode == 0 {
        x_ref_input
    } else {
        reference(p, t)
    }
}

/// The command and the unsaturated command for error `e` and integral `z`.
pub fn command(p: &Parameters, e: f64, z: f64) -> (f64, f64) {
    let raw = p.K_p * e + p.K_i * z;
    (raw.clamp(-p.u_max, p.u_max), raw)
}

/// Whether the integral runs: not while saturated with an error that drives the command
/// further into saturation.
pub fn integrating(p: &Parameters, e: f64, z: f64) -> bool {
    let (_, raw) = command(p, e, z);
    !((raw > p.u_max && e > 0.0) || (raw < -p.u_max && e < 0.0))
}

/// `dz/dt` (for a model that integrates the controller with its plant).
pub fn rate(p: &Parameters, e: f64, z: f64) -> f64 {
    if integrating(p, e, z) {
        e
    } else {
        0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_reference_integral_is_the_integral_of_the_reference() {
        let p = Parameters::default();
        // Against a fine midpoint rule over the rise and beyond.
        for (t0, t1) in [(0.0, 0.005), (0.0, 0.05), (0.012, 0.027), (0.029, 0.04)] {
            let n = 200_000;
            let h = (t1 - t0) / n as f64;
            let quad: f64 = (0..n)
                .map(|k| reference(&p, t0 + (k as f64 + 0.5) * h) * h)
                .sum();
            let exact = reference_integral(&p, t0, t1);
            assert!(
                (quad - exact).abs() < 1e-12,
                "{t0}..{t1}: {quad} vs {exact}"
            );
        }
        let mut q = p;
        q.T_ref = 0.0;
        assert!((reference_integral(&q, 0.0, 0.02) - (0.1 * 0.02 + 0.02 * 0.01)).abs() < 1e-15);
    }

    #[test]
    fn the_reference_is_continuous_from_x_ref0_to_x_ref0_plus_dx_ref() {
        let p = Parameters::default();
        assert_eq!(reference(&p, 0.0), p.x_ref0);
        assert_eq!(reference(&p, p.t_ref + p.T_ref + 1e-9), p.x_ref0 + p.dx_ref);
        assert!(
            (reference(&p, p.t_ref + 0.5 * p.T_ref) - (p.x_ref0 + 0.5 * p.dx_ref)).abs() < 1e-15
        );
    }

    #[test]
    fn saturation_holds_the_integral_only_while_it_would_wind_up() {
        let p = Parameters {
            K_i: 100.0,
            ..Default::default()
        };
        assert_eq!(command(&p, 0.05, 0.0).0, 10.0, "50 mm at 1 V/mm saturates");
        assert_eq!(rate(&p, 0.05, 0.0), 0.0);
        assert_eq!(
            command(&p, -0.05, 1.0).0,
            10.0,
            "wound up: saturated high with a negative error"
        );
        assert_eq!(rate(&p, -0.05, 1.0), -0.05, "the error unwinds it");
        assert_eq!(rate(&p, 0.001, 0.0), 0.001, "unsaturated: integrates");
    }
}
