//! The servovalve's equations: the elements of [`crate::elements`] joined as in the paper's
//! bond graphs (figures 2-7). One function, [`Assembly::evaluate`], computes every effort
//! and flow of every bond from the state and the inputs; the right-hand side, the outputs
//! and the energy audit all read from that one evaluation, so they cannot disagree.

use crate::elements::chamber;
use crate::elements::mechanics::{self, contact};
use crate::elements::orifice::{
    curtain_area, nozzle_jet_force, sqrt_pm, sqrt_pm_slope, sqrt_pm_with_slope, Metering, Orifice,
};
use crate::elements::torque_motor;
use crate::params::{Derived, Parameters};

use crate::solver::{lu_factor, lu_solve, N_MAX};

use super::electronics;
use super::layout::{self, Layout};
use super::Inputs;

/// The signs of the four-port TLM residual `r = p - c - sign Z q` (`port_mode = 2`), with
/// `q = [q_S drawn in, q_T, q_A, q_B delivered out]`: the supply's flow is drawn from its
/// line, so `p_S = c_S - Zc_S q_S`.
pub(crate) const TLM_SIGN: [f64; 4] = [-1.0, 1.0, 1.0, 1.0];

/// The parameters in the form the equations use, computed once.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Assembly {
    /// The parameters the equations use: the parameter set with `rho` and `mu` replaced by
    /// the oil in force ([`Derived::rho`], [`Derived::mu`]: the same values unless
    /// `oil_grade` is set), so that every law reads the one effective oil.
    pub p: Parameters,
    /// The parameter set as given (what `Servovalve::parameters`, a saved state and
    /// `GetReal` of `rho`, `mu` return).
    pub given: Parameters,
    pub d: Derived,
    pub layout: Layout,
    pub inlet: Orifice,
    pub drain: Orifice,
    pub metering: Metering,
}

/// Every bond quantity at one instant (SI units).
#[allow(non_snake_case)]
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Eval {
    // Pilot stage hydraulics (eqs. 1-7).
    pub p_L: f64,
    pub p_R: f64,
    pub p_E: f64,
    pub Q_SL: f64,
    pub Q_SR: f64,
    pub Q_LE: f64,
    pub Q_RE: f64,
    pub Q_ET: f64,
    /// Nozzle gaps (m), never negative.
    pub gap_L: f64,
    pub gap_R: f64,
    // Flapper mechanics (eqs. 8-10).
    pub theta_f: f64,
    pub omega_f: f64,
    pub x_f: f64,
    /// Flapper velocity at the nozzle axis (m/s).
    pub v_f: f64,
    pub x_fG: f64,
    pub v_fG: f64,
    /// Feedback-spring deflection (m).
    pub x_r: f64,
    pub F_fhs: f64,
    pub F_fhd: f64,
    /// Force of the nozzle contact on the flapper (N, toward +x).
    pub F_fc: f64,
    pub T_m: f64,
    /// Current in the torque-motor coil (A).
    pub i_tm: f64,
    pub dz: f64,
    /// Spool position the controller sees (m): the sensor's output, or x_s.
    pub x_s_meas: f64,
    /// Current demand of the electronics (A), before the delay.
    pub i_dem: f64,
    /// Current demand after the electronics delay (A).
    pub i_del: f64,
    /// Driver voltage on the coil (V), extension coil.
    pub v_coil: f64,
    /// Current that makes the torque (A): the coil current through the hysteresis operator.
    pub i_mag: f64,
    /// Static torque -K_m i_mag (N m), before the eddy-current lag.
    pub T_static: f64,
    /// Coulomb friction force on the spool (N, toward +x).
    pub F_fric: f64,
    /// The Pade delay's states (A), extension delay.
    pub z_delay: [f64; 2],
    /// Rate of the measured position (m/s), extension sensor.
    pub v_s_meas: f64,
    // Spool (eqs. 11-21).
    pub x_s: f64,
    pub v_s: f64,
    pub x_i: [f64; 4],
    pub dp_i: [f64; 4],
    pub Q_i: [f64; 4],
    /// Flow force of each orifice on the spool (N, toward +x).
    pub F_i: [f64; 4],
    pub F_flow: f64,
    /// Force of the end caps on the spool (N, toward +x).
    pub F_sc: f64,
    /// Pressures at the load ports A and B: the inputs p_A, p_B, or with TLM ports the
    /// solution of `p = c + Zc q`.
    pub p_A: f64,
    pub p_B: f64,
    /// Pressures at the supply and tank ports: the inputs p_S, p_T, or with `port_mode = 2`
    /// the solution of `p = c + Zc q` (q positive out of the valve).
    pub p_S: f64,
    pub p_T: f64,
    // Port flows (eq. 19).
    pub q_A: f64,
    pub q_B: f64,
    pub q_S: f64,
    pub q_T: f64,
    // Power dissipated by the contacts' dampers (W).
    pub P_contact: f64,
    // Limits.
    pub cavitation: bool,
    pub flapper_contact: bool,
    pub spool_contact: bool,
}

impl Assembly {
    /// `d` must be `params::check(&given)`'s.
    pub fn new(given: Parameters, d: Derived, layout: Layout) -> Self {
        let p = Parameters {
            rho: d.rho,
            mu: d.mu,
            ..given
        };
        let metering = Metering {
            w: p.w,
            e: p.e,
            d_r: p.d_r,
            delta: p.delta,
            C_d_inf: p.C_d_inf,
            rho: p.rho,
            mu: p.mu,
            d_0: d.d_0,
            x_0: d.x_0,
            k_I: d.k_I,
            L_t: d.L_t,
        };
        Assembly {
            p,
            given,
            d,
            layout,
            inlet: Orifice::round(p.C_d0, p.d_in),
            drain: Orifice::round(p.C_dd, p.d_d),
            metering,
        }
    }

    /// Flow through one nozzle curtain for gap `gap` and drop `dp`.
    #[inline]
    fn nozzle(&self, gap: f64, dp: f64) -> f64 {
        curtain_area(self.p.C_df, self.p.d_n, gap) * (2.0 / self.p.rho).sqrt() * sqrt_pm(dp)
    }

    /// The drain pressure P_E of eq. (5): the root of `Q_LE + Q_RE - Q_ET`, which is strictly
    /// decreasing in P_E, by Newton's method safeguarded with bisection on the bracket
    /// spanned by P_T, P_L and P_R. Deterministic: the start point depends only on the
    /// arguments. It is the root of the unregularized orifice laws with both chambers above
    /// the drain (`a_L sqrt(p_L - P) + a_R sqrt(p_R - P) = a_d sqrt(P - p_T)`, squared
    /// twice: a quadratic in `P - p_T`, `drain_start`), which the regularization of
    /// [`sqrt_pm`] moves by a fraction `(DP_REG / dp)^2 / 4` of the drops, so that two
    /// Newton corrections reach the last bits where the old drain-limited estimate took three.
    #[allow(non_snake_case)]
    pub fn drain_pressure(&self, p_L: f64, p_R: f64, p_T: f64, gap_L: f64, gap_R: f64) -> f64 {
        let k = (2.0 / self.p.rho).sqrt();
        let a_l = curtain_area(self.p.C_df, self.p.d_n, gap_L) * k;
        let a_r = curtain_area(self.p.C_df, self.p.d_n, gap_R) * k;
        let a_d = self.drain.cd_area * k;
        // The residual and its slope from one pair of square roots per orifice.
        let g_dg = |pe: f64| {
            let (s_l, d_l) = sqrt_pm_with_slope(p_L - pe);
            let (s_r, d_r) = sqrt_pm_with_slope(p_R - pe);
            let (s_d, d_d) = sqrt_pm_with_slope(pe - p_T);
            (
                a_l * s_l + a_r * s_r - a_d * s_d,
                -(a_l * d_l + a_r * d_r + a_d * d_d),
            )
        };
        let mut lo = p_T.min(p_L).min(p_R);
        let mut hi = p_T.max(p_L).max(p_R);
        if hi - lo <= 0.0 {
            return lo;
        }
        let mut x = match drain_start(a_l, a_r, a_d, p_L - p_T, p_R - p_T) {
            Some(u) => p_T + u,
            None => {
                // The drain-limited estimate: both nozzles at the mean chamber pressure.
                let a_n = a_l + a_r;
                let pm = 0.5 * (p_L + p_R);
                if a_n + a_d > 0.0 {
                    p_T + (pm - p_T) * a_n * a_n / (a_n * a_n + a_d * a_d)
                } else {
                    p_T
                }
            }
        };
        x = x.clamp(lo, hi);
        for _ in 0..100 {
            let (gx, slope) = g_dg(x);
            if gx == 0.0 {
                return x;
            }
            if gx > 0.0 {
                lo = x;
            } else {
                hi = x;
            }
            let mut next = x - gx / slope;
            let newton = next > lo && next < hi;
            if !newton {
                next = 0.5 * (lo + hi);
            }
            // Convergence is quadratic: after a Newton correction below 1e-10 of P_E the
            // error left is of the order of its square, so the confirming iteration (a
            // quarter of this solve's cost) is skipped.
            let dx = (next - x).abs();
            if dx <= 4.0 * f64::EPSILON * x.abs().max(1.0)
                || (newton && dx <= 1e-10 * x.abs())
                || hi - lo <= 4.0 * f64::EPSILON * hi.abs()
            {
                return next;
            }
            x = next;
        }
        x
    }

    /// The pressure of a TLM load port (Hopsan's convention, flow positive out of the valve)
    /// fed from supply through the metering edge with opening `x_in` and drained to tank
    /// through the edge with opening `x_out`: the root of
    /// `g(p) = p - c - zc (Q(x_in, p_S - p) - Q(x_out, p - p_T))`.
    /// Each metering flow has the sign of its drop, so `g` is strictly increasing and
    /// changes sign on the bracket `[min(c, p_T, p_S), max(c, p_S, p_T)]`; the root is found
    /// by the Illinois variant of regula falsi to the last bits (a deterministic, smooth
    /// function of the state and the inputs, as the solver's finite-difference Jacobian needs).
    pub fn tlm_port_pressure(
        &self,
        x_in: f64,
        x_out: f64,
        p_S: f64,
        p_T: f64,
        c: f64,
        zc: f64,
    ) -> f64 {
        let m = &self.metering;
        let g = |pp: f64| pp - c - zc * (m.flow(x_in, p_S - pp) - m.flow(x_out, pp - p_T));
        let (mut lo, mut hi) = (c.min(p_T).min(p_S), c.max(p_S).max(p_T));
        let (mut g_lo, mut g_hi) = (g(lo), g(hi));
        if g_lo >= 0.0 {
            return lo;
        }
        if g_hi <= 0.0 {
            return hi;
        }
        // Which end was kept last (for the Illinois halving).
        let mut side = 0i8;
        for _ in 0..200 {
            let mut x = (lo * g_hi - hi * g_lo) / (g_hi - g_lo);
            if !(x > lo && x < hi) {
                x = 0.5 * (lo + hi);
            }
            if hi - lo <= 4.0 * f64::EPSILON * hi.abs().max(lo.abs()).max(1.0) {
                return x;
            }
            let gx = g(x);
            if gx == 0.0 {
                return x;
            }
            if gx < 0.0 {
                lo = x;
                g_lo = gx;
                if side == -1 {
                    g_hi *= 0.5;
                }
                side = -1;
            } else {
                hi = x;
                g_hi = gx;
                if side == 1 {
                    g_lo *= 0.5;
                }
                side = 1;
            }
        }
        0.5 * (lo + hi)
    }

    /// The four port pressures `[p_S, p_T, p_A, p_B]` with every port a TLM port
    /// (`port_mode = 2`): the root of
    ///
    /// ```text
    /// r_S = p_S - c_S + Zc_S q_S      (q_S drawn from supply: Q_1 + Q_4 + Q_SL + Q_SR)
    /// r_T = p_T - c_T - Zc_T q_T      (q_T delivered to tank: Q_2 + Q_3 + Q_ET)
    /// r_A = p_A - c_A - Zc_A q_A      (q_A = Q_1 - Q_2)
    /// r_B = p_B - c_B - Zc_B q_B      (q_B = Q_4 - Q_3)
    /// ```
    ///
    /// for the state's nozzle gaps, pilot pressures and metering openings. The valve at a
    /// fixed state is a passive network of orifices whose linearization `G` (port flows into
    /// the valve against port pressures) is a positive semi-definite conductance matrix, so
    /// the residual's Jacobian `I + Z G` is non-singular: Newton's method, started from the
    /// waves (`p = c`, no flow through the lines), with step halving until the scaled
    /// residual decreases sufficiently, converges to the last bits (a deterministic, smooth
    /// function of the state and the inputs, which the analytic Jacobian differentiates by
    /// the implicit function theorem, `super::jacobian`). An impedance extrapolated below
    /// zero (input derivatives) is taken as zero.
    #[allow(clippy::too_many_arguments)]
    pub fn tlm_all_ports(
        &self,
        u: &Inputs,
        p_L: f64,
        p_R: f64,
        gap_L: f64,
        gap_R: f64,
        x_i: &[f64; 4],
    ) -> [f64; 4] {
        let z = [
            u.Zc_S.max(0.0),
            u.Zc_T.max(0.0),
            u.Zc_A.max(0.0),
            u.Zc_B.max(0.0),
        ];
        let c = [u.c_S, u.c_T, u.c_A, u.c_B];
        const SIGN: [f64; 4] = TLM_SIGN;
        let residual = |pp: &[f64; 4], q: &[f64; 4]| -> [f64; 4] {
            std::array::from_fn(|i| pp[i] - c[i] - SIGN[i] * z[i] * q[i])
        };
        let scale = c.iter().fold(1e5f64, |a, v| a.max(v.abs()));
        let norm = |r: &[f64; 4]| r.iter().fold(0.0f64, |a, v| a.max(v.abs())) / scale;

        let mut pp = c;
        let (q0, mut dq) = self.port_network(p_L, p_R, gap_L, gap_R, x_i, &pp);
        let mut r = residual(&pp, &q0);
        for _ in 0..60 {
            let r_norm = norm(&r);
            if r_norm == 0.0 {
                break;
            }
            let mut jac = [[0.0; N_MAX]; N_MAX];
            let mut delta = [0.0; N_MAX];
            for i in 0..4 {
                for j in 0..4 {
                    jac[i][j] = -SIGN[i] * z[i] * dq[i][j] + if i == j { 1.0 } else { 0.0 };
                }
                delta[i] = -r[i];
            }
            let mut piv = [0usize; N_MAX];
            if lu_factor(&mut jac, 4, &mut piv).is_err() {
                break;
            }
            lu_solve(&jac, 4, &piv, &mut delta);
            // A Newton correction at the rounding level of the pressures: converged (the
            // residual cannot decrease any further, so no line search is tried).
            if delta[..4]
                .iter()
                .all(|d| d.abs() <= 8.0 * f64::EPSILON * scale)
            {
                return std::array::from_fn(|k| pp[k] + delta[k]);
            }
            // Step halving until the scaled residual decreases by at least half the step's
            // share, |r(p + l d)| <= (1 - l/2) |r(p)| (at most 30 halvings). Along a Newton
            // direction a smooth residual falls as (1 - l) |r|, so the test is met by a
            // short enough step; a mere decrease would not do: an orifice near zero drop
            // behaves like sign(dp) sqrt|dp|, whose full Newton step jumps to the mirror
            // point with the residual almost unchanged, and the iteration would oscillate
            // there (a few percent of decrease per step) instead of converging. If no step
            // decreases the residual that much, the one that decreases it most is taken.
            let mut lambda = 1.0;
            // The best trial so far: pressures, conductances, residual, its scaled norm.
            type Trial = ([f64; 4], [[f64; 4]; 4], [f64; 4], f64);
            let mut best: Option<Trial> = None;
            for _ in 0..30 {
                let trial: [f64; 4] = std::array::from_fn(|k| pp[k] + lambda * delta[k]);
                let (q_t, dq_t) = self.port_network(p_L, p_R, gap_L, gap_R, x_i, &trial);
                let r_t = residual(&trial, &q_t);
                let n_t = norm(&r_t);
                if n_t < best.map_or(r_norm, |b| b.3) {
                    best = Some((trial, dq_t, r_t, n_t));
                }
                if n_t <= (1.0 - 0.5 * lambda) * r_norm {
                    break;
                }
                lambda *= 0.5;
            }
            match best {
                Some((trial, dq_t, r_t, _)) => (pp, dq, r) = (trial, dq_t, r_t),
                // No decrease along the Newton direction: the residual is at rounding level.
                None => break,
            }
        }
        pp
    }

    /// The port flows `[q_S, q_T, q_A, q_B]` (drawn from supply; delivered to tank and to
    /// the load ports) at port pressures `pp = [p_S, p_T, p_A, p_B]` and the state's pilot
    /// pressures, nozzle gaps and metering openings, and their derivatives with respect to
    /// `pp` (`dq[i][j] = dq_i / dp_j`), from each element's own conductance. The drain node
    /// follows p_T: `dP_E/dp_T = g_d / (g_L + g_R + g_d)` with the nozzle and drain
    /// conductances there.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn port_network(
        &self,
        p_L: f64,
        p_R: f64,
        gap_L: f64,
        gap_R: f64,
        x_i: &[f64; 4],
        pp: &[f64; 4],
    ) -> ([f64; 4], [[f64; 4]; 4]) {
        let rho = self.p.rho;
        let m = &self.metering;
        let [p_s, p_t, p_a, p_b] = *pp;
        let dp = [p_s - p_a, p_a - p_t, p_b - p_t, p_s - p_b];
        let mut qm = [0.0; 4];
        let mut g = [0.0; 4];
        for k in 0..4 {
            qm[k] = m.flow(x_i[k], dp[k]);
            g[k] = m.partials(x_i[k], dp[k], qm[k])[1];
        }
        let q_in = self.inlet.flow(p_s - p_L, rho) + self.inlet.flow(p_s - p_R, rho);
        let g_in = self.inlet.conductance(p_s - p_L, rho) + self.inlet.conductance(p_s - p_R, rho);
        let p_e = self.drain_pressure(p_L, p_R, p_t, gap_L, gap_R);
        let q_et = self.drain.flow(p_e - p_t, rho);
        let k = (2.0 / rho).sqrt();
        let g_n = (curtain_area(self.p.C_df, self.p.d_n, gap_L) * sqrt_pm_slope(p_L - p_e)
            + curtain_area(self.p.C_df, self.p.d_n, gap_R) * sqrt_pm_slope(p_R - p_e))
            * k;
        let g_d = self.drain.conductance(p_e - p_t, rho);
        // q_ET = Q_d(P_E - p_T): dq_ET/dp_T = g_d (dP_E/dp_T - 1) = -g_d g_n / (g_n + g_d).
        let g_et = if g_n + g_d > 0.0 {
            -g_d * g_n / (g_n + g_d)
        } else {
            0.0
        };
        let q = [
            qm[0] + qm[3] + q_in,
            qm[1] + qm[2] + q_et,
            qm[0] - qm[1],
            qm[3] - qm[2],
        ];
        let dq = [
            [g[0] + g[3] + g_in, 0.0, -g[0], -g[3]],
            [0.0, -g[1] - g[2] + g_et, g[1], g[2]],
            [g[0], g[1], -g[0] - g[1], 0.0],
            [g[3], g[2], 0.0, -g[3] - g[2]],
        ];
        (q, dq)
    }

    /// Every bond quantity for state `x` and inputs `u`.
    #[allow(non_snake_case)]
    pub fn evaluate(&self, u: &Inputs, x: &[f64]) -> Eval {
        let p = &self.p;
        let d = &self.d;
        let mut e = Eval {
            p_L: x[layout::P_L],
            p_R: x[layout::P_R],
            ..Default::default()
        };
        e.theta_f = x[layout::THETA_F];
        e.omega_f = x[layout::OMEGA_F];
        e.x_s = x[layout::X_S];
        e.v_s = x[layout::V_S];

        // Flapper kinematics: reduced model (pivot at mid tube) or full model.
        match self.layout.x_fg {
            Some(k) => {
                e.x_fG = x[k];
                e.v_fG = x[k + 1];
                e.x_f = e.x_fG + p.l_f * e.theta_f;
                e.v_f = e.v_fG + p.l_f * e.omega_f;
                e.x_r = e.x_s - e.x_fG - (p.l_r + p.l_f) * e.theta_f;
            }
            None => {
                e.x_f = d.l_fe * e.theta_f;
                e.v_f = d.l_fe * e.omega_f;
                e.x_r = e.x_s - d.l_re * e.theta_f;
            }
        }

        // The port pressures: inputs, or solved at TLM ports (which needs the nozzle gaps
        // and the metering openings, both set by the state alone).
        e.gap_L = (p.x_f0 + e.x_f).max(0.0);
        e.gap_R = (p.x_f0 - e.x_f).max(0.0);
        e.x_i = [
            p.x_10 + e.x_s,
            p.x_20 - e.x_s,
            p.x_30 + e.x_s,
            p.x_40 - e.x_s,
        ];
        [e.p_S, e.p_T, e.p_A, e.p_B] = if d.tlm_supply {
            self.tlm_all_ports(u, e.p_L, e.p_R, e.gap_L, e.gap_R, &e.x_i)
        } else if d.tlm {
            [
                u.p_S,
                u.p_T,
                // An impedance extrapolated below zero (input derivatives) is taken as zero.
                self.tlm_port_pressure(e.x_i[0], e.x_i[1], u.p_S, u.p_T, u.c_A, u.Zc_A.max(0.0)),
                self.tlm_port_pressure(e.x_i[3], e.x_i[2], u.p_S, u.p_T, u.c_B, u.Zc_B.max(0.0)),
            ]
        } else {
            [u.p_S, u.p_T, u.p_A, u.p_B]
        };

        // Pilot stage hydraulics (eqs. 1-5).
        e.p_E = self.drain_pressure(e.p_L, e.p_R, e.p_T, e.gap_L, e.gap_R);
        e.Q_SL = self.inlet.flow(e.p_S - e.p_L, p.rho);
        e.Q_SR = self.inlet.flow(e.p_S - e.p_R, p.rho);
        e.Q_LE = self.nozzle(e.gap_L, e.p_L - e.p_E);
        e.Q_RE = self.nozzle(e.gap_R, e.p_R - e.p_E);
        e.Q_ET = self.drain.flow(e.p_E - e.p_T, p.rho);

        // Forces on the flapper at the nozzles.
        e.F_fhs = d.A_n * (e.p_L - e.p_R);
        e.F_fhd = nozzle_jet_force(p.rho, d.A_n, e.Q_LE) - nozzle_jet_force(p.rho, d.A_n, e.Q_RE);
        let (f_l, pd_l) = contact(-(p.x_f0 + e.x_f), -e.v_f, p.K_stop, p.B_stop);
        let (f_r, pd_r) = contact(e.x_f - p.x_f0, e.v_f, p.K_stop, p.B_stop);
        e.F_fc = f_l - f_r;
        e.flapper_contact = f_l > 0.0 || f_r > 0.0 || e.gap_L == 0.0 || e.gap_R == 0.0;

        // Electronics: the sensor, the PI loop or the current input, the delay.
        e.x_s_meas = self.layout.sensor.map_or(e.x_s, |k| x[k]);
        e.v_s_meas = self.layout.sensor.map_or(e.v_s, |k| x[k + 1]);
        if let Some(k) = self.layout.delay {
            e.z_delay = [x[k], x[k + 1]];
        }
        let (i_dem, dz) =
            electronics::drive(p, d.drive, u.u_cmd, u.i_in, e.x_s_meas, x[layout::Z_I]);
        e.i_dem = i_dem;
        e.dz = dz;
        e.i_del = self
            .layout
            .delay
            .map_or(i_dem, |k| electronics::pade_output(i_dem, x[k + 1]));
        // Torque motor: coil and driver, hysteresis, eddy-current lag (each optional).
        e.i_tm = match self.layout.coil {
            Some(k) => {
                e.v_coil = torque_motor::driver_voltage(p.K_drv, p.V_max, e.i_del, x[k]);
                x[k]
            }
            None => e.i_del,
        };
        e.i_mag = self.layout.hysteresis.map_or(e.i_tm, |k| x[k]);
        e.T_static = mechanics::motor_torque(p.K_m, e.i_mag);
        e.T_m = self.layout.eddy.map_or(e.T_static, |k| x[k]);
        e.F_fric = if p.F_c > 0.0 {
            mechanics::coulomb_friction(p.F_c, p.v_c, e.v_s)
        } else {
            0.0
        };

        // Spool metering (eqs. 11-19) and flow forces (eq. 20).
        e.dp_i = [e.p_S - e.p_A, e.p_A - e.p_T, e.p_B - e.p_T, e.p_S - e.p_B];
        // Orifices 1 and 3 open with +x_s: their jets push toward -x_s; 2 and 4 toward +x_s.
        const EDGE_SIGN: [f64; 4] = [-1.0, 1.0, -1.0, 1.0];
        for k in 0..4 {
            let (q, f) = self.metering.flow_and_force(e.x_i[k], e.dp_i[k]);
            e.Q_i[k] = q;
            e.F_i[k] = EDGE_SIGN[k] * f;
        }
        e.F_flow = e.F_i.iter().sum();
        let (f_lo, pd_lo) = contact(-p.x_s_stop - e.x_s, -e.v_s, p.K_stop, p.B_stop);
        let (f_hi, pd_hi) = contact(e.x_s - p.x_s_stop, e.v_s, p.K_stop, p.B_stop);
        e.F_sc = f_lo - f_hi;
        e.spool_contact = f_lo > 0.0 || f_hi > 0.0;
        e.P_contact = pd_l + pd_r + pd_lo + pd_hi;

        e.q_A = e.Q_i[0] - e.Q_i[1];
        e.q_B = e.Q_i[3] - e.Q_i[2];
        e.q_S = e.Q_i[0] + e.Q_i[3] + e.Q_SL + e.Q_SR;
        e.q_T = e.Q_i[1] + e.Q_i[2] + e.Q_ET;
        e.cavitation =
            chamber::is_cavitating(e.p_L, p.p_vap) || chamber::is_cavitating(e.p_R, p.p_vap);
        e
    }

    /// Pilot chamber volumes (m^3) at spool position `x_s`.
    #[inline]
    pub fn volumes(&self, x_s: f64) -> (f64, f64) {
        (self.p.V_0 + self.d.A_s * x_s, self.p.V_0 - self.d.A_s * x_s)
    }

    /// The right-hand side of the state equations for evaluation `e`.
    #[allow(non_snake_case)]
    pub fn derivatives(&self, e: &Eval, dx: &mut [f64]) {
        let p = &self.p;
        let d = &self.d;
        // Pilot chambers (eqs. 6-7), 2-port C elements.
        let (v_l, v_r) = self.volumes(e.x_s);
        let q_l = e.Q_SL - e.Q_LE - d.A_s * e.v_s;
        let q_r = e.Q_SR - e.Q_RE + d.A_s * e.v_s;
        let beta_l = chamber::effective_bulk_modulus(p.beta, p.air_fraction, e.p_L, p.p_vap);
        let beta_r = chamber::effective_bulk_modulus(p.beta, p.air_fraction, e.p_R, p.p_vap);
        dx[layout::P_L] = chamber::pressure_rate(e.p_L, v_l, q_l, beta_l, p.p_vap);
        dx[layout::P_R] = chamber::pressure_rate(e.p_R, v_r, q_r, beta_r, p.p_vap);

        // Flapper: force at the nozzle axis (hydrostatic, jets, contact).
        let f_n = e.F_fhs + e.F_fhd + e.F_fc;
        let f_fb = 3.0 * p.K_r * e.x_r;
        dx[layout::THETA_F] = e.omega_f;
        match self.layout.x_fg {
            Some(k) => {
                // Full model, eqs. (8)-(9), with translational damping B_fG.
                let tube_f = 12.0 * p.K_t * e.x_fG + 6.0 * p.K_t * p.l_t * e.theta_f;
                let tube_t = 4.0 * p.K_t * p.l_t * p.l_t * e.theta_f + 6.0 * p.K_t * p.l_t * e.x_fG;
                dx[k] = e.v_fG;
                dx[k + 1] = (f_fb + f_n - tube_f - p.B_fG * e.v_fG) / p.m_f;
                dx[layout::OMEGA_F] = (e.T_m - tube_t + (p.l_r + p.l_f) * f_fb + p.l_f * f_n
                    - p.B_f * e.omega_f)
                    / p.J_f;
            }
            None => {
                // Reduced model, eq. (10).
                dx[layout::OMEGA_F] =
                    (e.T_m - p.K_t * p.l_t * p.l_t * e.theta_f + d.l_re * f_fb + d.l_fe * f_n
                        - p.B_f * e.omega_f)
                        / p.J_f;
            }
        }

        // Spool, eq. (20).
        dx[layout::X_S] = e.v_s;
        dx[layout::V_S] =
            (d.A_s * (e.p_L - e.p_R) - f_fb - p.B_s * e.v_s + e.F_flow + e.F_sc + e.F_fric) / p.m_s;
        dx[layout::Z_I] = e.dz;

        // Extensions of effects.md.
        if let Some(k) = self.layout.coil {
            dx[k] = torque_motor::coil_rate(p.L_c, p.R_c, p.K_b, e.v_coil, e.i_tm, e.omega_f);
        }
        if let Some(k) = self.layout.hysteresis {
            dx[k] = torque_motor::play_rate(e.i_tm, e.i_mag, p.w_h);
        }
        if let Some(k) = self.layout.eddy {
            dx[k] = torque_motor::lag_rate(e.T_static, e.T_m, p.tau_m);
        }
        if let Some(k) = self.layout.delay {
            (dx[k], dx[k + 1]) =
                electronics::pade_rates(e.i_dem, e.z_delay[0], e.z_delay[1], p.tau_d);
        }
        if let Some(k) = self.layout.sensor {
            let omega = 2.0 * std::f64::consts::PI * p.f_sensor;
            (dx[k], dx[k + 1]) =
                electronics::sensor_rates(e.x_s, e.x_s_meas, e.v_s_meas, omega, p.zeta_sensor);
        }

        if let Some(k) = self.layout.audit {
            let pw = self.power(e);
            dx[k] = pw.sources;
            dx[k + 1] = pw.dissipated;
            dx[k + 2] = pw.modulated_c;
        }
    }

    /// The power of every source and sink at one instant (W), from the bond graph.
    #[allow(non_snake_case)]
    pub fn power(&self, e: &Eval) -> Power {
        let p = &self.p;
        let d = &self.d;
        // Sources: supply and tank pressure sources, the load ports (power leaving the valve
        // counts negative), and the torque motor's gyrator delivering T_m omega.
        let mut sources =
            e.p_S * e.q_S - e.p_T * e.q_T - e.p_A * e.q_A - e.p_B * e.q_B + e.T_m * e.omega_f;
        // With the coil, its circuit balances on its own: the driver's power and the
        // back-EMF's go into the coil's inductance and resistance (with K_b = K_m the
        // back-EMF term and T_m omega cancel: the gyrator conserves energy).
        let mut coil_loss = 0.0;
        if self.layout.coil.is_some() {
            sources += e.v_coil * e.i_tm + p.K_b * e.omega_f * e.i_tm;
            coil_loss = p.R_c * e.i_tm * e.i_tm;
        }
        // R elements. The nozzles and the metering orifices are 2-port R elements: the power
        // they take from their hydraulic port minus the power their forces deliver to the
        // flapper or the spool.
        let inlets = (e.p_S - e.p_L) * e.Q_SL + (e.p_S - e.p_R) * e.Q_SR;
        let drain = (e.p_E - e.p_T) * e.Q_ET;
        let nozzles =
            (e.p_L - e.p_E) * e.Q_LE + (e.p_R - e.p_E) * e.Q_RE - (e.F_fhs + e.F_fhd) * e.v_f;
        let metering: f64 = (0..4).map(|k| e.dp_i[k] * e.Q_i[k]).sum::<f64>() - e.F_flow * e.v_s;
        let mut viscous = p.B_s * e.v_s * e.v_s + p.B_f * e.omega_f * e.omega_f;
        if self.layout.x_fg.is_some() {
            viscous += p.B_fG * e.v_fG * e.v_fG;
        }
        let dissipated = inlets + drain + nozzles + metering + viscous + e.P_contact + coil_loss
            - e.F_fric * e.v_s;
        // The paper's chamber law (eqs. 6-7) with V = V_0 ± A_s x_s is not exactly
        // conservative for the energy V p^2 / (2 beta): this is the difference. (With
        // entrained air, extension air, the stored energy is not V p^2 / (2 beta) either:
        // the audit then does not close, and is not used.)
        let modulated_c = d.A_s * e.v_s * (e.p_L * e.p_L - e.p_R * e.p_R) / (2.0 * p.beta);
        Power {
            sources,
            dissipated,
            modulated_c,
        }
    }

    /// Energy stored in the C and I elements (J) at evaluation `e`.
    pub fn stored_energy(&self, e: &Eval) -> f64 {
        let p = &self.p;
        let (v_l, v_r) = self.volumes(e.x_s);
        let mut w =
            chamber::stored_energy(e.p_L, v_l, p.beta) + chamber::stored_energy(e.p_R, v_r, p.beta);
        w += mechanics::kinetic_energy(p.m_s, e.v_s) + mechanics::kinetic_energy(p.J_f, e.omega_f);
        w += mechanics::spring_energy(3.0 * p.K_r, e.x_r);
        if self.layout.coil.is_some() {
            w += 0.5 * p.L_c * e.i_tm * e.i_tm;
        }
        match self.layout.x_fg {
            Some(_) => {
                w += mechanics::kinetic_energy(p.m_f, e.v_fG);
                w += p.K_t
                    * (6.0 * e.x_fG * e.x_fG
                        + 6.0 * p.l_t * e.x_fG * e.theta_f
                        + 2.0 * p.l_t * p.l_t * e.theta_f * e.theta_f);
            }
            None => w += mechanics::spring_energy(p.K_t * p.l_t * p.l_t, e.theta_f),
        }
        // Contact springs.
        let depth = [
            -(p.x_f0 + e.x_f),
            e.x_f - p.x_f0,
            -p.x_s_stop - e.x_s,
            e.x_s - p.x_s_stop,
        ];
        for dpt in depth {
            if dpt > 0.0 {
                w += mechanics::spring_energy(p.K_stop, dpt);
            }
        }
        w
    }
}

/// The drain pressure above tank, `u = P_E - p_T`, of the unregularized laws with both
/// chambers above the drain (`l = p_L - p_T > 0`, `r = p_R - p_T > 0`):
/// `a_l sqrt(l - u) + a_r sqrt(r - u) = a_d sqrt(u)`. Squared twice (with `A = a_l^2`,
/// `B = a_r^2`, `C = a_d^2`, `S = A + B + C`, `K = A l + B r`):
/// `(S u - K)^2 = 4 A B (l - u)(r - u)`, a quadratic whose larger root is the one of the
/// sum (the smaller belongs to `a_l sqrt(l - u) - a_r sqrt(r - u)`). None outside that
/// regime (a chamber at or below tank, no drain) or if the root is not in `[0, min(l, r)]`:
/// the caller starts elsewhere.
fn drain_start(a_l: f64, a_r: f64, a_d: f64, l: f64, r: f64) -> Option<f64> {
    if !(l > 0.0 && r > 0.0 && a_d > 0.0) {
        return None;
    }
    // Scaled to the sum of the areas (the root does not depend on the scale).
    let w = 1.0 / (a_l + a_r + a_d);
    let (a, b, c) = ((a_l * w).powi(2), (a_r * w).powi(2), (a_d * w).powi(2));
    let s = a + b + c;
    let kk = a * l + b * r;
    let ab4 = 4.0 * a * b;
    // alpha u^2 - 2 beta u + gamma = 0.
    let alpha = s * s - ab4;
    let beta = s * kk - 0.5 * ab4 * (l + r);
    let gamma = kk * kk - ab4 * l * r;
    let disc = beta * beta - alpha * gamma;
    if !(alpha > 0.0 && disc >= 0.0) {
        return None;
    }
    let u = (beta + disc.sqrt()) / alpha;
    (u.is_finite() && u >= 0.0 && u <= l.min(r)).then_some(u)
}

/// Instantaneous powers of the energy audit (W).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Power {
    /// Delivered by the sources (pressure sources, load ports, torque motor).
    pub sources: f64,
    /// Dissipated in the R elements.
    pub dissipated: f64,
    /// Created by the modulated chamber law (see [`Assembly::power`]).
    pub modulated_c: f64,
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params;

    /// The drain pressure against bisection on the sign of the residual to the last bit
    /// (an oracle that shares only the residual's laws with the Newton solve): over chamber
    /// pressures above and below tank and gaps from closed to wide open, the solve lands
    /// within a few ulps of the root.
    #[test]
    #[allow(non_snake_case)]
    fn drain_pressure_is_the_root_to_the_last_bits() {
        let p = Parameters::default();
        let d = params::check(&p).unwrap();
        let asm = Assembly::new(p, d, Layout::new(&p, false));
        let mut g = test_support::rng::Lcg(2010);
        let k = (2.0 / asm.p.rho).sqrt();
        for case in 0..4000 {
            let p_T = g.uniform(0.5e5, 5e5);
            let span = if case % 4 == 0 { 2e5 } else { 200e5 };
            // Absolute chamber pressures from (near) vacuum to above supply.
            let p_L = (p_T + g.uniform(-0.1, 1.0) * span).max(1e3);
            let p_R = (p_T + g.uniform(-0.1, 1.0) * span).max(1e3);
            let gap = |g: &mut test_support::rng::Lcg| (g.uniform(-0.2, 2.0) * p.x_f0).max(0.0);
            let (gap_L, gap_R) = (gap(&mut g), gap(&mut g));
            let pe = asm.drain_pressure(p_L, p_R, p_T, gap_L, gap_R);
            let a_l = curtain_area(p.C_df, p.d_n, gap_L) * k;
            let a_r = curtain_area(p.C_df, p.d_n, gap_R) * k;
            let a_d = asm.drain.cd_area * k;
            let res =
                |x: f64| a_l * sqrt_pm(p_L - x) + a_r * sqrt_pm(p_R - x) - a_d * sqrt_pm(x - p_T);
            let (mut lo, mut hi) = (p_T.min(p_L).min(p_R), p_T.max(p_L).max(p_R));
            loop {
                let mid = 0.5 * (lo + hi);
                if mid <= lo || mid >= hi {
                    break;
                }
                if res(mid) > 0.0 {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            let ulps = (pe - lo).abs() / (f64::EPSILON * lo.abs());
            assert!(
                ulps <= 16.0,
                "case {case}: P_E = {pe} vs root {lo} ({ulps} ulps) at p_L {p_L}, p_R {p_R}, p_T {p_T}, gaps {gap_L} {gap_R}"
            );
        }
    }
}
