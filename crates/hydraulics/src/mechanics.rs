//! Mechanical elements: inertias (I), springs (C), dampers (R), hard-stop contacts and the
//! torque motor's gyrator. Forces and torques are positive toward +x and +theta.

/// Torque motor, base model (a gyrator from current to torque): `T_m = -K_m i`. The sign is
/// *derived* (model.md): with the pilot stage as written, +x_f drives the spool toward -x,
/// so positive current must turn the flapper toward -x.
#[allow(non_snake_case)]
#[inline]
pub fn motor_torque(K_m: f64, i: f64) -> f64 {
    -K_m * i
}

/// Penetration (m) below which contact damping is faded in, so that the contact force is
/// continuous when contact begins.
pub const CONTACT_FADE: f64 = 1e-7;

/// Force (N) a hard stop exerts on a body that has penetrated it by `depth` (m, > 0 in
/// contact) at penetration rate `rate` (m/s): a stiff spring with damping faded in over
/// [`CONTACT_FADE`], never pulling (the stop pushes only). Returns (force magnitude pushing
/// the body out, the part of it dissipated by the damper times `rate` (W)).
#[inline]
pub fn contact(depth: f64, rate: f64, k: f64, b: f64) -> (f64, f64) {
    if depth <= 0.0 {
        return (0.0, 0.0);
    }
    let fade = (depth / CONTACT_FADE).min(1.0);
    let f_spring = k * depth;
    let f_damp = b * fade * rate;
    let f = f_spring + f_damp;
    if f <= 0.0 {
        (0.0, 0.0)
    } else {
        (f, f_damp * rate)
    }
}

/// The partial derivatives `(d/d depth, d/d rate)` of the force of [`contact`] (zero out
/// of contact and while the damper would pull).
#[inline]
pub fn contact_partials(depth: f64, rate: f64, k: f64, b: f64) -> (f64, f64) {
    if depth <= 0.0 {
        return (0.0, 0.0);
    }
    let fade = (depth / CONTACT_FADE).min(1.0);
    if k * depth + b * fade * rate <= 0.0 {
        return (0.0, 0.0);
    }
    let dfade = if depth < CONTACT_FADE {
        1.0 / CONTACT_FADE
    } else {
        0.0
    };
    (k + b * dfade * rate, b * fade)
}

/// Energy (J) of a linear spring of stiffness `k` deflected by `x`.
#[inline]
pub fn spring_energy(k: f64, x: f64) -> f64 {
    0.5 * k * x * x
}

/// Kinetic energy (J) of an inertia `m` (or `J`) moving at `v` (or `omega`).
#[inline]
pub fn kinetic_energy(m: f64, v: f64) -> f64 {
    0.5 * m * v * v
}

/// Smoothed Coulomb friction (N) on a body moving at `v`: `-F_c tanh(v / v_c)`, always
/// against the motion (its power `-F v` is never negative dissipation).
#[inline]
pub fn coulomb_friction(f_c: f64, v_c: f64, v: f64) -> f64 {
    -f_c * (v / v_c).tanh()
}

/// d(force)/dv of [`coulomb_friction`].
#[inline]
pub fn coulomb_friction_slope(f_c: f64, v_c: f64, v: f64) -> f64 {
    let th = (v / v_c).tanh();
    -f_c * (1.0 - th * th) / v_c
}
