//! Hydraulic R elements: orifice laws, each odd in its pressure drop (flow has the sign of
//! the drop, so the power `dp * q` an orifice dissipates is never negative).

use std::f64::consts::PI;

/// Pressure drop (Pa) below which the square-root law is regularized.
///
/// `sqrt(|dp|)` has an infinite slope at `dp = 0`, which a Newton iteration or a
/// finite-difference Jacobian cannot use. [`sqrt_pm`] replaces it by
/// `dp / (dp^2 + DP_REG^2)^(1/4)`, smooth and odd, with slope `1/sqrt(DP_REG)` at zero. Its
/// relative deviation from `sign(dp) sqrt(|dp|)` is below `(DP_REG/dp)^2 / 4`: 2.5e-5 at
/// 1 bar, 2.5e-7 at 10 bar, so the physics at the valve's working drops (bar to hundreds of
/// bar) is unchanged to far better than the solver tolerance.
pub const DP_REG: f64 = 1.0e3;

/// `sign(dp) sqrt(|dp|)`, regularized within a few [`DP_REG`] of zero (see there).
#[inline]
pub fn sqrt_pm(dp: f64) -> f64 {
    dp / (dp * dp + DP_REG * DP_REG).sqrt().sqrt()
}

/// Derivative of [`sqrt_pm`] with respect to `dp`.
#[inline]
pub fn sqrt_pm_slope(dp: f64) -> f64 {
    let s = dp * dp + DP_REG * DP_REG;
    // d/dp [dp s^(-1/4)] = s^(-1/4) - dp^2 s^(-5/4) / 2
    let q = s.sqrt().sqrt();
    1.0 / q - 0.5 * dp * dp / (q * s)
}

/// [`sqrt_pm`] and [`sqrt_pm_slope`] from one pair of square roots (bit-identical to the
/// two functions), for the drain-pressure Newton iteration and the Jacobian.
#[inline]
pub fn sqrt_pm_with_slope(dp: f64) -> (f64, f64) {
    let s = dp * dp + DP_REG * DP_REG;
    let q = s.sqrt().sqrt();
    (dp / q, 1.0 / q - 0.5 * dp * dp / (q * s))
}

/// Turbulent sharp-edged orifice, `q = C_d A sqrt±(2 dp / rho)`: eqs. (1), (2), (5).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Orifice {
    /// Discharge coefficient times area (m^2).
    pub cd_area: f64,
}

impl Orifice {
    /// A round orifice of diameter `d` (m) and discharge coefficient `c_d`.
    pub fn round(c_d: f64, d: f64) -> Self {
        Orifice {
            cd_area: c_d * PI * d * d / 4.0,
        }
    }
    /// Flow (m^3/s) from the high to the low side for the drop `dp` (Pa).
    #[inline]
    pub fn flow(&self, dp: f64, rho: f64) -> f64 {
        self.cd_area * (2.0 / rho).sqrt() * sqrt_pm(dp)
    }
    /// d(flow)/d(dp).
    #[inline]
    pub fn conductance(&self, dp: f64, rho: f64) -> f64 {
        self.cd_area * (2.0 / rho).sqrt() * sqrt_pm_slope(dp)
    }
}

/// The nozzle/flapper curtain, eqs. (3), (4): area `pi d_n gap`, modulated by the flapper.
/// The gap is clamped at zero: a flapper on the nozzle closes it, never a negative area.
#[inline]
pub fn curtain_area(c_df: f64, d_n: f64, gap: f64) -> f64 {
    c_df * PI * d_n * gap.max(0.0)
}

/// d(curtain area)/d(gap): zero once the flapper closes the nozzle.
#[inline]
pub fn curtain_area_slope(c_df: f64, d_n: f64, gap: f64) -> f64 {
    if gap > 0.0 {
        c_df * PI * d_n
    } else {
        0.0
    }
}

/// Jet momentum force (N) of a nozzle of area `a_n` carrying flow `q`, on the flapper,
/// pushing it away from the nozzle: `rho q^2 / a_n` (the paper's `4 rho Q^2 / (pi d_n^2)`).
#[inline]
pub fn nozzle_jet_force(rho: f64, a_n: f64, q: f64) -> f64 {
    rho * q * q / a_n
}

/// d(jet force)/dq of [`nozzle_jet_force`].
#[inline]
pub fn nozzle_jet_force_slope(rho: f64, a_n: f64, q: f64) -> f64 {
    2.0 * rho * q / a_n
}

/// Width (relative to the flow ratio) of the band over which the laminar/turbulent switch
/// of the metering law is rounded to make it C1; see [`soft_min1`].
pub const TRANSITION_BAND: f64 = 0.1;

/// `min(r, 1)` made C1 over `|r - 1| < TRANSITION_BAND`: equal to `r` below `1 - band`, to 1
/// above `1 + band`, a quadratic in between. Its largest deviation from `min(r, 1)` is
/// `band / 4` (2.5 % at the transition itself).
#[inline]
pub fn soft_min1(r: f64) -> f64 {
    let b = TRANSITION_BAND;
    if r <= 1.0 - b {
        r
    } else if r >= 1.0 + b {
        1.0
    } else {
        let s = r - (1.0 - b);
        r - s * s / (4.0 * b)
    }
}

/// Derivative of [`soft_min1`].
#[inline]
pub fn soft_min1_slope(r: f64) -> f64 {
    let b = TRANSITION_BAND;
    if r <= 1.0 - b {
        1.0
    } else if r >= 1.0 + b {
        0.0
    } else {
        1.0 - (r - (1.0 - b)) / (2.0 * b)
    }
}

/// `cos` of the jet angle of a closed (overlapped) land, 0.3663 rad (checked in a test
/// against the library's cosine).
#[allow(clippy::excessive_precision)]
pub const COS_JET_CLOSED: f64 = 0.933658937878089;

/// Geometry and fluid constants shared by the four metering orifices of the spool.
#[allow(non_snake_case)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Metering {
    /// Slot width (m).
    pub w: f64,
    /// Radial clearance (m).
    pub e: f64,
    /// Edge rounding diameter (m).
    pub d_r: f64,
    /// Laminar slope of the discharge coefficient, `C_d = delta sqrt(Re)`.
    pub delta: f64,
    /// Turbulent discharge coefficient.
    pub C_d_inf: f64,
    pub rho: f64,
    pub mu: f64,
    /// Opening at `x_i = 0`, eq. (13) (m).
    pub d_0: f64,
    /// Overlap law offset, eq. (17) (m).
    pub x_0: f64,
    /// Overlap law transition coefficient, eq. (18) (m).
    pub k_I: f64,
    /// Overlap law transition length `k_t d_0` (m).
    pub L_t: f64,
}

impl Metering {
    /// Effective opening `d_i` (m) of an edge with rounded corner at axial opening `x`,
    /// eq. (11): the shortest distance from the rounded edge to the bore's opposite corner.
    #[inline]
    pub fn opening(&self, x: f64) -> f64 {
        if x < -self.d_r / 2.0 {
            self.e
        } else {
            let a = self.d_r + 2.0 * x;
            let b = self.d_r + 2.0 * self.e;
            ((a * a + b * b).sqrt() - self.d_r) / 2.0
        }
    }

    /// [`Metering::opening`] and its slope d(opening)/dx (continuous: zero where the
    /// rounded edge starts to matter), from one square root.
    #[inline]
    pub fn opening_with_slope(&self, x: f64) -> (f64, f64) {
        if x < -self.d_r / 2.0 {
            (self.e, 0.0)
        } else {
            let a = self.d_r + 2.0 * x;
            let b = self.d_r + 2.0 * self.e;
            let r = (a * a + b * b).sqrt();
            ((r - self.d_r) / 2.0, a / r)
        }
    }

    /// Equivalent laminar length of an overlapped land, eq. (15): positive and increasing
    /// with the overlap `-x` (checked by `params::check`).
    #[inline]
    pub fn overlap_length(&self, x: f64) -> f64 {
        self.x_0 - x + self.k_I * (-x / self.L_t).tanh()
    }

    /// [`Metering::overlap_length`] and its slope d(L_eq)/dx (negative), from one tanh.
    #[inline]
    pub fn overlap_length_with_slope(&self, x: f64) -> (f64, f64) {
        let th = (-x / self.L_t).tanh();
        (
            self.x_0 - x + self.k_I * th,
            -1.0 - self.k_I / self.L_t * (1.0 - th * th),
        )
    }

    /// Metering flow (m^3/s) through an orifice with opening `x` (m) and drop `dp` (Pa).
    ///
    /// Underlap (`x >= 0`, eq. 14): with `C_d = delta sqrt(Re)` below the transition the law
    /// is laminar, `4 delta^2 w d^2 dp / mu`; above it turbulent,
    /// `C_d_inf w d sqrt(2 dp / rho)`; the closed form is the smaller of the two, here
    /// rounded by [`soft_min1`] so that the flow is C1 through the transition.
    /// Overlap (`x < 0`, eq. 15): Hagen-Poiseuille through `L_eq(x)`, capped (with the same
    /// rounding) by the turbulent flow of the initial opening `d_0` scaled by
    /// `x_0 / L_eq(x)`, which keeps the flow continuous at `x = 0` at every pressure drop.
    /// x_0 and k_I (eqs. 17-18) make the laminar flow C1 at `x = 0`.
    ///
    /// The scaling is this project's choice, beyond model.md's constant cap
    /// `C_d_inf w d_0 sqrt(2 dp / rho)` (which it never exceeds): above the transition drop
    /// (about 61 bar with the defaults) a constant cap makes the flow of a slightly
    /// overlapped land independent of the overlap, and the blocked-port leakage then rises
    /// as the spool moves away from null (by 2 % between 2.0 and 3.0 um at 210 bar), which a
    /// real valve does not do. Scaled, the capped flow falls with the overlap like the
    /// laminar one, and every metering flow is monotonic in its opening.
    #[inline]
    pub fn flow(&self, x: f64, dp: f64) -> f64 {
        self.flow_with_opening(x, dp, self.opening(x))
    }

    /// [`Metering::flow`] given `d = opening(x)`.
    #[inline]
    fn flow_with_opening(&self, x: f64, dp: f64, d: f64) -> f64 {
        let turb_coeff = self.C_d_inf * self.w * (2.0 / self.rho).sqrt();
        let adp = dp.abs();
        let (q_lam, q_turb) = if x >= 0.0 {
            (
                4.0 * self.delta * self.delta * self.w * d * d * adp / self.mu,
                turb_coeff * d * adp.sqrt(),
            )
        } else {
            let e3 = self.e * self.e * self.e;
            let l_eq = self.overlap_length(x);
            (
                self.w * e3 * adp / (12.0 * self.mu * l_eq),
                turb_coeff * self.d_0 * (self.x_0 / l_eq) * adp.sqrt(),
            )
        };
        if q_lam == 0.0 {
            return 0.0;
        }
        dp.signum() * q_turb * soft_min1(q_lam / q_turb)
    }

    /// The partial derivatives of the flow `q` of [`Metering::flow`] and of the force of
    /// [`Metering::flow_force`] at opening `x` and drop `dp`, where `q` is that flow:
    /// `(dq/dx, dq/d(dp), dF/dx, dF/dq)`. The flow's are both zero at `dp = 0` (where the
    /// law is not differentiable in `dp`).
    pub fn partials(&self, x: f64, dp: f64, q: f64) -> [f64; 4] {
        let (d, dd) = self.opening_with_slope(x);
        let (f_x, f_q) = self.force_partials(x, q, d, dd);
        let adp = dp.abs();
        if adp == 0.0 {
            return [0.0, 0.0, f_x, f_q];
        }
        let turb_coeff = self.C_d_inf * self.w * (2.0 / self.rho).sqrt();
        let sq = adp.sqrt();
        // q = sign(dp) q_turb sm(r), r = q_lam / q_turb.
        let (q_lam, q_turb, dq_lam_dx, dq_turb_dx) = if x >= 0.0 {
            let c_lam = 4.0 * self.delta * self.delta * self.w * adp / self.mu;
            (
                c_lam * d * d,
                turb_coeff * d * sq,
                2.0 * c_lam * d * dd,
                turb_coeff * dd * sq,
            )
        } else {
            let e3 = self.e * self.e * self.e;
            let (l_eq, dl) = self.overlap_length_with_slope(x);
            let q_lam = self.w * e3 * adp / (12.0 * self.mu * l_eq);
            let q_turb = turb_coeff * self.d_0 * (self.x_0 / l_eq) * sq;
            (q_lam, q_turb, -q_lam * dl / l_eq, -q_turb * dl / l_eq)
        };
        if q_lam == 0.0 {
            return [0.0, 0.0, f_x, f_q];
        }
        let r = q_lam / q_turb;
        let (sm, dsm) = (soft_min1(r), soft_min1_slope(r));
        let dr_dx = (dq_lam_dx * q_turb - q_lam * dq_turb_dx) / (q_turb * q_turb);
        let dq_dx = dq_turb_dx * sm + q_turb * dsm * dr_dx;
        // In |dp|: q_lam ~ |dp| and q_turb ~ |dp|^(1/2), so q_turb' = q_turb / (2|dp|) and
        // r' = r / (2|dp|); the sign of dp cancels in dq/d(dp).
        let dq_ddp = (q_turb * sm + q_turb * dsm * r) / (2.0 * adp);
        [dp.signum() * dq_dx, dq_ddp, f_x, f_q]
    }

    /// `(dF/dx, dF/dq)` of [`Metering::flow_force`], given the opening `d` and its slope.
    #[inline]
    fn force_partials(&self, x: f64, q: f64, d: f64, dd: f64) -> (f64, f64) {
        let (sin, cos, dth) = if x <= 0.0 {
            (0.0, COS_JET_CLOSED, 0.0)
        } else {
            let (th, dth) = self.jet_angle_with_slope(x);
            let (sin, cos) = th.sin_cos();
            (sin, cos, dth)
        };
        let c = self.rho / self.w;
        (
            c * q * q * (-sin * dth / d - cos * dd / (d * d)),
            2.0 * c * q * cos / d,
        )
    }

    /// Jet angle (rad) of the flow leaving the orifice, eq. (21), by the closed-form fit of
    /// von Mises' relation: 21 deg at `x/e -> 0`, 69 deg for `x/e >> 1`. An overlapped land
    /// takes the closed-orifice angle.
    #[inline]
    pub fn jet_angle(&self, x: f64) -> f64 {
        let x = x.max(0.0);
        0.3663 + 0.8373 * (1.0 - (-x / (1.848 * self.e)).exp())
    }

    /// [`Metering::jet_angle`] and its slope (zero for an overlapped land), from one exp.
    #[inline]
    pub fn jet_angle_with_slope(&self, x: f64) -> (f64, f64) {
        if x > 0.0 {
            let l = 1.848 * self.e;
            let ex = (-x / l).exp();
            (0.3663 + 0.8373 * (1.0 - ex), 0.8373 * ex / l)
        } else {
            (self.jet_angle(x), 0.0)
        }
    }

    /// [`Metering::flow`] and [`Metering::flow_force`] of that flow together, sharing the
    /// opening, and taking the closed land's jet angle's cosine as the constant it is
    /// (bit-identical to the two calls).
    #[inline]
    pub fn flow_and_force(&self, x: f64, dp: f64) -> (f64, f64) {
        let d = self.opening(x);
        let q = self.flow_with_opening(x, dp, d);
        let cos = if x <= 0.0 {
            COS_JET_CLOSED
        } else {
            self.jet_angle(x).cos()
        };
        (q, self.rho * q * q * cos / (self.w * d))
    }

    /// Magnitude (N) of the steady flow force of flow `q` leaving through opening `x`:
    /// `rho q^2 cos(theta) / (w d)`. It pulls toward closing the orifice; the caller gives
    /// it the sign of its edge (eq. 20).
    #[inline]
    pub fn flow_force(&self, x: f64, q: f64) -> f64 {
        self.rho * q * q * self.jet_angle(x).cos() / (self.w * self.opening(x))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_closed_lands_jet_cosine_is_the_librarys() {
        let m = Metering {
            w: 1e-3,
            e: 1.5e-6,
            d_r: 4e-6,
            delta: 0.2,
            C_d_inf: 0.61,
            rho: 850.0,
            mu: 0.02,
            d_0: 2e-6,
            x_0: 1e-6,
            k_I: 1e-7,
            L_t: 1e-6,
        };
        assert_eq!(COS_JET_CLOSED, m.jet_angle(0.0).cos());
        assert_eq!(COS_JET_CLOSED, m.jet_angle(-1e-6).cos());
        for x in [-3e-6, -1e-9, 0.0, 1e-9, 2e-6] {
            let (q, f) = m.flow_and_force(x, 7e6);
            assert_eq!(q, m.flow(x, 7e6));
            assert_eq!(f, m.flow_force(x, q));
        }
    }
}
