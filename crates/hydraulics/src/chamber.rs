//! The pilot chambers: a 2-port C element. Hydraulic port: net inflow `q` at pressure `p`;
//! mechanical port, through the TF of area `A_s`: the spool's velocity changes the volume.
//! Eqs. (6), (7): `q = (V / beta) dp/dt + dV/dt`, with `V = V_0 ± A_s x_s`.
//!
//! Vapour-pressure limit: a liquid column cannot be pulled below the oil's vapour pressure;
//! a cavity opens instead and the pressure stays at `p_vap` while the net outflow lasts.
//! The chamber models this with an effective bulk modulus that, for a net outflow only,
//! falls to zero at `p_vap` over the band [`CAVITATION_BAND`]:
//! `beta_eff = beta (1 - exp(-(p - p_vap) / band))`. The rate is continuous in the net flow
//! (it is zero at zero flow on both branches), the pressure approaches `p_vap` but cannot
//! cross it, and a net inflow raises it again at once. Above `p_vap + 25 band` (5 bar above
//! vapour pressure) the factor differs from 1 by less than 1.4e-11: normal operation is the
//! paper's law exactly.

/// Pressure band (Pa) over which a draining chamber's stiffness vanishes at vapour pressure.
pub const CAVITATION_BAND: f64 = 0.2e5;

/// A chamber is reported as cavitating within this many bands of the vapour pressure.
pub const CAVITATION_REPORT_BANDS: f64 = 1.0;

/// Rate of change of pressure (Pa/s) of a chamber of volume `v` (m^3) with net inflow
/// `q_net` (m^3/s, flow in minus the volume growth rate `dV/dt`).
#[inline]
pub fn pressure_rate(p: f64, v: f64, q_net: f64, beta: f64, p_vap: f64) -> f64 {
    beta * stiffness_factor(p, q_net, p_vap).0 * q_net / v
}

/// Beyond this many bands above vapour pressure `exp(-bands)` is below half an ulp of 1,
/// so the factor is exactly 1 and its exponential need not be computed.
const EXACT_BANDS: f64 = 40.0;

/// The factor `k` of the bulk modulus and its slope dk/dp (see the module's text).
#[inline]
fn stiffness_factor(p: f64, q_net: f64, p_vap: f64) -> (f64, f64) {
    let bands = (p - p_vap) / CAVITATION_BAND;
    if q_net < 0.0 && bands < EXACT_BANDS {
        let ex = (-bands).exp();
        (1.0 - ex, ex / CAVITATION_BAND)
    } else {
        (1.0, 0.0)
    }
}

/// The partial derivatives of [`pressure_rate`] with respect to `(p, v, q_net, beta)`, the
/// bulk modulus held (its own dependence on `p` is [`effective_bulk_modulus_slope`]).
#[inline]
pub fn pressure_rate_partials(p: f64, v: f64, q_net: f64, beta: f64, p_vap: f64) -> [f64; 4] {
    let (k, dk) = stiffness_factor(p, q_net, p_vap);
    [
        beta * q_net * dk / v,
        -beta * k * q_net / (v * v),
        beta * k / v,
        k * q_net / v,
    ]
}

/// True when the chamber is at the vapour-pressure limit.
#[inline]
pub fn is_cavitating(p: f64, p_vap: f64) -> bool {
    p < p_vap + CAVITATION_REPORT_BANDS * CAVITATION_BAND
}

/// Energy (J) stored by compression in a chamber of volume `v` at pressure `p` (constant
/// bulk modulus): `v p^2 / (2 beta)`.
#[inline]
pub fn stored_energy(p: f64, v: f64, beta: f64) -> f64 {
    v * p * p / (2.0 * beta)
}

/// Reference pressure (Pa) at which the entrained air fraction is given.
pub const AIR_P0: f64 = 1e5;
/// Polytropic exponent of the entrained air (isentropic).
pub const AIR_KAPPA: f64 = 1.4;

/// Effective bulk modulus (Pa) of oil with entrained air (volume fraction `eps` at
/// [`AIR_P0`]) at pressure `p`: the oil's and the air's compliances in parallel,
/// `beta_eff = (1 + eps r) / (1 / beta + eps r / (kappa p))` with `r = (p0 / p)^(1/kappa)`.
/// Equal to `beta` when `eps = 0`; far below it at low pressure. The pressure is taken no
/// lower than `p_min` (the vapour pressure).
#[inline]
pub fn effective_bulk_modulus(beta: f64, eps: f64, p: f64, p_min: f64) -> f64 {
    if eps <= 0.0 {
        return beta;
    }
    let p = p.max(p_min).max(1.0);
    let r = (AIR_P0 / p).powf(1.0 / AIR_KAPPA);
    (1.0 + eps * r) / (1.0 / beta + eps * r / (AIR_KAPPA * p))
}

/// d(beta_eff)/dp of [`effective_bulk_modulus`] (zero without air, and where the pressure
/// is taken at its floor).
#[inline]
pub fn effective_bulk_modulus_slope(beta: f64, eps: f64, p: f64, p_min: f64) -> f64 {
    if eps <= 0.0 || p <= p_min || p <= 1.0 {
        return 0.0;
    }
    let r = (AIR_P0 / p).powf(1.0 / AIR_KAPPA);
    let dr = -r / (AIR_KAPPA * p);
    let num = 1.0 + eps * r;
    let den = 1.0 / beta + eps * r / (AIR_KAPPA * p);
    let dnum = eps * dr;
    let dden = eps * (dr / (AIR_KAPPA * p) - r / (AIR_KAPPA * p * p));
    (dnum * den - num * dden) / (den * den)
}
