//! The analytic Jacobian of the state equations, assembled from the elements' own partial
//! derivatives (each orifice's conductance, each chamber's capacitance, each spring's and
//! contact's stiffness) by the chain rule along the bond graph of [`super::equations`].
//!
//! Every bond quantity is carried with its gradient with respect to the states (a
//! [`Tangent`]); one extra slot carries its rate along the inputs' time derivatives (first-
//! order input extrapolation), so the same pass gives `df/dx` and `df/dt`. The drain
//! pressure P_E is algebraic (eq. 5, the root of `Q_LE + Q_RE - Q_ET = 0`); its sensitivities
//! come from the implicit function theorem: `dP_E = -(dG/dy) dy / (dG/dP_E)`. So do those
//! of the TLM load-port pressures (`port_mode = 1`), the roots of `p = c + Zc q(p)`, and of
//! the four port pressures with every port a TLM port (`port_mode = 2`), the root of
//! `r = p - c - sign Z q(p, x) = 0` ([`Assembly::tlm_all_ports`]): with the orifice
//! network's conductances `G = dq/dp` ([`Assembly::port_network`]),
//! `(I - sign Z G) dp = sign Z (dq/dx)|_p dx + dc + sign q dZ`, one 4 x 4 solve for all
//! the tangent's slots; the flows at held port pressures, `(dq/dx)|_p`, come from the same
//! element partials as the rest of the pass.
//!
//! Where a law has a kink (a gap closing, a contact starting, a saturation, the jet angle
//! at a closed land) the one-sided derivative of the branch that [`Assembly::evaluate`]
//! takes is used. The energy audit's quadratures are not covered: with the audit on, the
//! valve lets the integrator form the Jacobian by differences.

use std::ops::{Add, Mul, Neg, Sub};

use crate::elements::chamber;
use crate::elements::mechanics::{contact_partials, coulomb_friction_slope};
use crate::elements::orifice::{
    curtain_area, curtain_area_slope, nozzle_jet_force_slope, sqrt_pm_with_slope,
};
use crate::elements::torque_motor::{self, HYSTERESIS_TAU};
use crate::solver::{lu_factor, lu_solve, Matrix, N_MAX};

use super::electronics;
use super::equations::{Assembly, Eval, TLM_SIGN};
use super::layout;
use super::Inputs;

/// The gradient of one quantity: its partial derivatives with respect to the states
/// `0..W-1`, then (the last slot) its time derivative through the inputs. The width is
/// fixed at compile time, so that the base model's seven states cost 8 slots, not 17.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tangent<const W: usize>(pub [f64; W]);

impl<const W: usize> Tangent<W> {
    pub const ZERO: Tangent<W> = Tangent([0.0; W]);
    /// The slot that holds the rate along the inputs' time derivatives.
    pub const TIME: usize = W - 1;
    /// The gradient of state `k`.
    #[inline]
    pub fn state(k: usize) -> Tangent<W> {
        let mut t = Self::ZERO;
        t.0[k] = 1.0;
        t
    }
    /// The gradient of an input whose time derivative is `rate`.
    #[inline]
    pub fn input(rate: f64) -> Tangent<W> {
        let mut t = Self::ZERO;
        t.0[Self::TIME] = rate;
        t
    }
}

impl<const W: usize> Add for Tangent<W> {
    type Output = Tangent<W>;
    #[inline]
    fn add(mut self, o: Tangent<W>) -> Tangent<W> {
        for (a, b) in self.0.iter_mut().zip(o.0.iter()) {
            *a += b;
        }
        self
    }
}

impl<const W: usize> Sub for Tangent<W> {
    type Output = Tangent<W>;
    #[inline]
    fn sub(mut self, o: Tangent<W>) -> Tangent<W> {
        for (a, b) in self.0.iter_mut().zip(o.0.iter()) {
            *a -= b;
        }
        self
    }
}

impl<const W: usize> Mul<f64> for Tangent<W> {
    type Output = Tangent<W>;
    #[inline]
    fn mul(mut self, c: f64) -> Tangent<W> {
        for a in self.0.iter_mut() {
            *a *= c;
        }
        self
    }
}

impl<const W: usize> Neg for Tangent<W> {
    type Output = Tangent<W>;
    #[inline]
    fn neg(self) -> Tangent<W> {
        self * -1.0
    }
}

/// The gradients of the inputs along their time derivatives `du`.
#[allow(non_snake_case)]
struct InputTangents<const W: usize> {
    u_cmd: f64,
    i_in: f64,
    p_S: Tangent<W>,
    p_T: Tangent<W>,
    p_A: Tangent<W>,
    p_B: Tangent<W>,
}

impl Assembly {
    /// Writes `df/dx` of [`Assembly::derivatives`] at state `x`, inputs `u`, into the leading
    /// `n x n` block of `jac`, and `df/dt` for inputs moving at rates `du` into `f_t`
    /// (zero rates: zero). Returns the evaluation at `(u, x)`. The rows of the energy
    /// audit's quadratures, if any, are left zero.
    pub fn jacobian(
        &self,
        u: &Inputs,
        du: &Inputs,
        x: &[f64],
        jac: &mut Matrix,
        f_t: &mut [f64],
    ) -> Eval {
        let n = self.layout.n;
        self.jacobian_with(u, du, x, f_t, |i, row| jac[i][..n].copy_from_slice(row))
    }

    /// [`Assembly::jacobian`] into a dense row-major `n x n` block (`jac[i * n + j] =
    /// df_i/dx_j`, `n = layout.n`, the audit's rows zero), as the solver's
    /// [`OdeSystem::linearization_rows`](crate::solver::OdeSystem::linearization_rows)
    /// takes it: the same values, without an `N_MAX` square.
    pub fn jacobian_rows(
        &self,
        u: &Inputs,
        du: &Inputs,
        x: &[f64],
        jac: &mut [f64],
        f_t: &mut [f64],
    ) -> Eval {
        let n = self.layout.n;
        self.jacobian_with(u, du, x, f_t, |i, row| {
            jac[i * n..(i + 1) * n].copy_from_slice(row)
        })
    }

    /// The evaluation at `(u, x)` and the Jacobian's rows handed to `row(i, df_i/dx)`.
    fn jacobian_with(
        &self,
        u: &Inputs,
        du: &Inputs,
        x: &[f64],
        f_t: &mut [f64],
        row: impl FnMut(usize, &[f64]),
    ) -> Eval {
        let e = self.evaluate(u, x);
        if self.layout.n < 8 {
            self.jacobian_in::<8>(&e, u, du, x, row, f_t);
        } else {
            self.jacobian_in::<{ N_MAX + 1 }>(&e, u, du, x, row, f_t);
        }
        e
    }

    /// The outputs' directional derivative along the input direction `dir` at state `x`
    /// and inputs `u`, the state held: `dy = (dh/du) dir`, the instantaneous algebraic
    /// feed-through of the inputs to the outputs (what fmi2GetDirectionalDerivative gives
    /// in co-simulation). The same tangent pass as the state Jacobian, with `dir` in the
    /// slot that otherwise carries the inputs' time derivatives; outputs that are states
    /// or functions of the states alone (x_s, theta_f, p_L, ...) have zero derivative,
    /// and so have the Boolean ones.
    pub fn output_derivative(&self, u: &Inputs, dir: &Inputs, x: &[f64]) -> super::Outputs {
        let e = self.evaluate(u, x);
        let mut f_t = [0.0; N_MAX];
        let g = if self.layout.n < 8 {
            self.jacobian_in::<8>(&e, u, dir, x, |_, _| {}, &mut f_t)
                .time()
        } else {
            self.jacobian_in::<{ N_MAX + 1 }>(&e, u, dir, x, |_, _| {}, &mut f_t)
                .time()
        };
        super::Outputs {
            q_A: g.q_A,
            q_B: g.q_B,
            q_S: g.q_S,
            q_T: g.q_T,
            p_E: g.p_E,
            i_tm: g.i_tm,
            F_flow: g.F_flow,
            p_A_tlm: g.p_A,
            q_A_tlm: g.q_A,
            p_B_tlm: g.p_B,
            q_B_tlm: g.q_B,
            p_S_tlm: g.p_S,
            q_S_tlm: -g.q_S,
            p_T_tlm: g.p_T,
            q_T_tlm: g.q_T,
            // w = p + Zc q (q out of the valve): dw = dp + Zc dq + q dZc.
            w_A: g.p_A + u.Zc_A * g.q_A + dir.Zc_A * e.q_A,
            w_B: g.p_B + u.Zc_B * g.q_B + dir.Zc_B * e.q_B,
            w_S: g.p_S - u.Zc_S * g.q_S - dir.Zc_S * e.q_S,
            w_T: g.p_T + u.Zc_T * g.q_T + dir.Zc_T * e.q_T,
            ..super::Outputs::default()
        }
    }

    /// The linear state-space model `dx = A dx + B du`, `dy = C dx + D du` at state `x` and
    /// inputs `u` (see [`Linearization`]): `A` is the analytic state Jacobian, `B` and `D`
    /// the same tangent pass with one input's unit rate in the time slot per column, `C`
    /// the state slots of the outputs' tangents. The inputs are the drive's command
    /// (`u_cmd`, or `i_in` in direct-current drive) and the four port pressures; plain
    /// pressure ports only (`port_mode = 0`): the caller refuses the TLM modes.
    pub fn linearization(&self, u: &Inputs, x: &[f64]) -> Linearization {
        if self.layout.n < 8 {
            self.linearization_in::<8>(u, x)
        } else {
            self.linearization_in::<{ N_MAX + 1 }>(u, x)
        }
    }

    fn linearization_in<const W: usize>(&self, u: &Inputs, x: &[f64]) -> Linearization {
        let n = self.layout.n;
        let e = self.evaluate(u, x);
        let command = matches!(self.d.drive, crate::params::DriveMode::Command);
        let inputs: [(&'static str, &'static str); 5] = [
            if command {
                ("u_cmd", "V")
            } else {
                ("i_in", "A")
            },
            ("p_S", "Pa"),
            ("p_T", "Pa"),
            ("p_A", "Pa"),
            ("p_B", "Pa"),
        ];
        let unit = |j: usize| {
            let mut du = Inputs::ZERO;
            match j {
                0 if command => du.u_cmd = 1.0,
                0 => du.i_in = 1.0,
                1 => du.p_S = 1.0,
                2 => du.p_T = 1.0,
                3 => du.p_A = 1.0,
                _ => du.p_B = 1.0,
            }
            du
        };
        let m = inputs.len();
        let mut a = vec![vec![0.0; n]; n];
        let mut b = vec![vec![0.0; m]; n];
        let mut c = vec![vec![0.0; n]; LINEAR_OUTPUTS.len()];
        let mut d = vec![vec![0.0; m]; LINEAR_OUTPUTS.len()];
        for j in 0..m {
            let mut f_t = [0.0; N_MAX];
            let g = self.jacobian_in::<W>(
                &e,
                u,
                &unit(j),
                x,
                |i, row| {
                    if j == 0 {
                        a[i].copy_from_slice(row)
                    }
                },
                &mut f_t,
            );
            let rows = g.linear_rows();
            for i in 0..n {
                b[i][j] = f_t[i];
            }
            for (r, t) in rows.iter().enumerate() {
                d[r][j] = t.0[Tangent::<W>::TIME];
                if j == 0 {
                    c[r].copy_from_slice(&t.0[..n]);
                }
            }
        }
        // x_s is a state: its row is the unit vector, no feed-through.
        let xs = LINEAR_OUTPUTS.iter().position(|o| o.0 == "x_s").unwrap();
        c[xs] = (0..n)
            .map(|k| if k == layout::X_S { 1.0 } else { 0.0 })
            .collect();
        d[xs] = vec![0.0; m];
        Linearization {
            states: self.layout.state_names()[..n].to_vec(),
            inputs: inputs.to_vec(),
            outputs: LINEAR_OUTPUTS.to_vec(),
            a,
            b,
            c,
            d,
        }
    }

    /// With every port a TLM port (`port_mode = 2`): the tangents of the four port
    /// pressures `[p_S, p_T, p_A, p_B]`, by the implicit function theorem on the residual
    /// `r = p - c - sign Z q(p, x)` of [`Assembly::tlm_all_ports`]:
    /// `(I - sign Z G) dp = sign Z dq_x + dc + sign q dZ`, with the orifice network's
    /// conductances `G = dq/dp` at the solution ([`Assembly::port_network`], each element's
    /// own slope), `dq_x` the port flows' tangents at held port pressures, and the inputs'
    /// rates `du` in the time slot.
    fn four_port_tangents<const W: usize>(
        &self,
        e: &Eval,
        u: &Inputs,
        du: &Inputs,
        dq_x: &[Tangent<W>; 4],
    ) -> [Tangent<W>; 4] {
        let pp = [e.p_S, e.p_T, e.p_A, e.p_B];
        let (q, g) = self.port_network(e.p_L, e.p_R, e.gap_L, e.gap_R, &e.x_i, &pp);
        let z_raw = [u.Zc_S, u.Zc_T, u.Zc_A, u.Zc_B];
        let z = z_raw.map(|z| z.max(0.0));
        let dc = [du.c_S, du.c_T, du.c_A, du.c_B];
        // An impedance held at zero (extrapolated below it) does not move.
        let dz: [f64; 4] = std::array::from_fn(|i| {
            if z_raw[i] > 0.0 {
                [du.Zc_S, du.Zc_T, du.Zc_A, du.Zc_B][i]
            } else {
                0.0
            }
        });
        let mut m = [[0.0; N_MAX]; N_MAX];
        let mut rhs = [Tangent::<W>::ZERO; 4];
        for i in 0..4 {
            for j in 0..4 {
                m[i][j] = if i == j { 1.0 } else { 0.0 } - TLM_SIGN[i] * z[i] * g[i][j];
            }
            rhs[i] = dq_x[i] * (TLM_SIGN[i] * z[i])
                + Tangent::<W>::input(dc[i] + TLM_SIGN[i] * q[i] * dz[i]);
        }
        let mut piv = [0usize; N_MAX];
        // I + Z G' with G' positive semi-definite is non-singular (see tlm_all_ports).
        if lu_factor(&mut m, 4, &mut piv).is_err() {
            return [Tangent([f64::NAN; W]); 4];
        }
        let mut dp = [Tangent::<W>::ZERO; 4];
        for slot in 0..W {
            let mut b = [0.0; N_MAX];
            for i in 0..4 {
                b[i] = rhs[i].0[slot];
            }
            lu_solve(&m, 4, &piv, &mut b);
            for i in 0..4 {
                dp[i].0[slot] = b[i];
            }
        }
        dp
    }

    /// [`Assembly::jacobian`] with tangents of width `W > n`, each row `df_i/dx` handed to
    /// `jac_row(i, row)`; returns the tangents of the outputs that the inputs reach directly.
    #[allow(non_snake_case)]
    fn jacobian_in<const W: usize>(
        &self,
        e: &Eval,
        u: &Inputs,
        du: &Inputs,
        x: &[f64],
        mut jac_row: impl FnMut(usize, &[f64]),
        f_t: &mut [f64],
    ) -> OutputTangents<W> {
        let p = &self.p;
        let d = &self.d;
        let l = &self.layout;
        let n = l.n;
        let st = Tangent::<W>::state;
        let ut = InputTangents {
            u_cmd: du.u_cmd,
            i_in: du.i_in,
            p_S: Tangent::<W>::input(du.p_S),
            p_T: Tangent::<W>::input(du.p_T),
            p_A: Tangent::<W>::input(du.p_A),
            p_B: Tangent::<W>::input(du.p_B),
        };
        // W > n: room for every row.
        let mut rows = [Tangent::<W>::ZERO; W];

        // Kinematics.
        let (g_xf, g_vf, g_xr) = match l.x_fg {
            Some(k) => (
                st(k) + st(layout::THETA_F) * p.l_f,
                st(k + 1) + st(layout::OMEGA_F) * p.l_f,
                st(layout::X_S) - st(k) - st(layout::THETA_F) * (p.l_r + p.l_f),
            ),
            None => (
                st(layout::THETA_F) * d.l_fe,
                st(layout::OMEGA_F) * d.l_fe,
                st(layout::X_S) - st(layout::THETA_F) * d.l_re,
            ),
        };
        let g_pl = st(layout::P_L);
        let g_pr = st(layout::P_R);

        // Pilot stage: curtains, P_E by the implicit function theorem (first with the port
        // pressures held, g_pe_x; p_T's share dP_E/dp_T is added once p_T's tangent is known).
        let k = (2.0 / p.rho).sqrt();
        let g_gap_l = g_xf * if p.x_f0 + e.x_f > 0.0 { 1.0 } else { 0.0 };
        let g_gap_r = -g_xf * if p.x_f0 - e.x_f > 0.0 { 1.0 } else { 0.0 };
        let a_l = curtain_area(p.C_df, p.d_n, e.gap_L) * k;
        let a_r = curtain_area(p.C_df, p.d_n, e.gap_R) * k;
        let da_l = curtain_area_slope(p.C_df, p.d_n, e.gap_L) * k;
        let da_r = curtain_area_slope(p.C_df, p.d_n, e.gap_R) * k;
        let a_d = self.drain.cd_area * k;
        let (s_l, c_l) = sqrt_pm_with_slope(e.p_L - e.p_E);
        let (s_r, c_r) = sqrt_pm_with_slope(e.p_R - e.p_E);
        let (_, c_d) = sqrt_pm_with_slope(e.p_E - e.p_T);
        // G(P_E, y) = a_l s(p_L - P_E) + a_r s(p_R - P_E) - a_d s(P_E - p_T); dG/dP_E = -den.
        let den = a_l * c_l + a_r * c_r + a_d * c_d;
        let (g_pe_x, pe_pt) = if den > 0.0 {
            (
                (g_pl * (a_l * c_l)
                    + g_pr * (a_r * c_r)
                    + g_gap_l * (da_l * s_l)
                    + g_gap_r * (da_r * s_r))
                    * (1.0 / den),
                a_d * c_d / den,
            )
        } else {
            (Tangent::<W>::ZERO, 0.0)
        };
        let cond_sl = self.inlet.conductance(e.p_S - e.p_L, p.rho);
        let cond_sr = self.inlet.conductance(e.p_S - e.p_R, p.rho);

        // Spool metering: x_i = x_i0 +- x_s; each flow's partials, and its tangent with the
        // port pressures held.
        const EDGE_SIGN: [f64; 4] = [-1.0, 1.0, -1.0, 1.0];
        const OPEN_SIGN: [f64; 4] = [1.0, -1.0, 1.0, -1.0];
        let part: [[f64; 4]; 4] =
            std::array::from_fn(|i| self.metering.partials(e.x_i[i], e.dp_i[i], e.Q_i[i]));
        let g_xi: [Tangent<W>; 4] = std::array::from_fn(|i| st(layout::X_S) * OPEN_SIGN[i]);
        let g_qi_x: [Tangent<W>; 4] = std::array::from_fn(|i| g_xi[i] * part[i][0]);

        // The port pressures. Inputs; or (port_mode = 1) the load ports' TLM roots of
        // p = c + Zc (Q_in - Q_out) (implicit function theorem:
        // (1 + Zc (dQ_in/ddp + dQ_out/ddp)) dp = dc + q dZc + Zc (dQ_in/dx dx_in
        //  + dQ_in/ddp dp_S - dQ_out/dx dx_out + dQ_out/ddp dp_T)); or (port_mode = 2) the
        // four-port root (see `four_port_tangents`), from the port flows' tangents at held
        // port pressures (equations.rs: q_S = Q_1 + Q_4 + Q_SL + Q_SR, q_T = Q_2 + Q_3 +
        // Q_ET, q_A = Q_1 - Q_2, q_B = Q_4 - Q_3).
        let tlm_port = |i_in: usize, i_out: usize, q: f64, zc: f64, dc: f64, dzc: f64| {
            let [qi_x, qi_dp, _, _] = part[i_in];
            let [qo_x, qo_dp, _, _] = part[i_out];
            let dq_rest = st(layout::X_S) * (qi_x * OPEN_SIGN[i_in] - qo_x * OPEN_SIGN[i_out])
                + ut.p_S * qi_dp
                + ut.p_T * qo_dp;
            let num = Tangent::<W>::input(dc + q * dzc) + dq_rest * zc;
            num * (1.0 / (1.0 + zc * (qi_dp + qo_dp)))
        };
        let [g_ps, g_pt, g_pa, g_pb] = if d.tlm_supply {
            let dq_x = [
                g_qi_x[0] + g_qi_x[3] - g_pl * cond_sl - g_pr * cond_sr,
                g_qi_x[1] + g_qi_x[2] + g_pe_x * (a_d * c_d),
                g_qi_x[0] - g_qi_x[1],
                g_qi_x[3] - g_qi_x[2],
            ];
            self.four_port_tangents(e, u, du, &dq_x)
        } else if d.tlm {
            [
                ut.p_S,
                ut.p_T,
                tlm_port(0, 1, e.q_A, u.Zc_A.max(0.0), du.c_A, du.Zc_A),
                tlm_port(3, 2, e.q_B, u.Zc_B.max(0.0), du.c_B, du.Zc_B),
            ]
        } else {
            [ut.p_S, ut.p_T, ut.p_A, ut.p_B]
        };

        // Pilot stage flows.
        let g_pe = g_pe_x + g_pt * pe_pt;
        let g_qsl = (g_ps - g_pl) * cond_sl;
        let g_qsr = (g_ps - g_pr) * cond_sr;
        let g_qle = g_gap_l * (da_l * s_l) + (g_pl - g_pe) * (a_l * c_l);
        let g_qre = g_gap_r * (da_r * s_r) + (g_pr - g_pe) * (a_r * c_r);

        // Forces on the flapper at the nozzles.
        let g_fhs = (g_pl - g_pr) * d.A_n;
        let g_fhd = g_qle * nozzle_jet_force_slope(p.rho, d.A_n, e.Q_LE)
            - g_qre * nozzle_jet_force_slope(p.rho, d.A_n, e.Q_RE);
        let (fl_d, fl_r) = contact_partials(-(p.x_f0 + e.x_f), -e.v_f, p.K_stop, p.B_stop);
        let (fr_d, fr_r) = contact_partials(e.x_f - p.x_f0, e.v_f, p.K_stop, p.B_stop);
        let g_fc = -(g_xf * fl_d + g_vf * fl_r) - (g_xf * fr_d + g_vf * fr_r);

        // Electronics and torque motor.
        let g_xm = l.sensor.map_or(st(layout::X_S), st);
        let (di, ddz) =
            electronics::drive_partials(p, d.drive, u.u_cmd, e.x_s_meas, x[layout::Z_I]);
        let g_idem = g_xm * di[0]
            + st(layout::Z_I) * di[1]
            + Tangent::<W>::input(di[2] * ut.u_cmd + di[3] * ut.i_in);
        let g_dz =
            g_xm * ddz[0] + st(layout::Z_I) * ddz[1] + Tangent::<W>::input(ddz[2] * ut.u_cmd);
        let g_idel = l.delay.map_or(g_idem, |k| g_idem - st(k + 1));
        let g_itm = l.coil.map_or(g_idel, st);
        let g_imag = l.hysteresis.map_or(g_itm, st);
        let g_tstatic = g_imag * -p.K_m;
        let g_tm = l.eddy.map_or(g_tstatic, st);
        let g_fric = if p.F_c > 0.0 {
            st(layout::V_S) * coulomb_friction_slope(p.F_c, p.v_c, e.v_s)
        } else {
            Tangent::<W>::ZERO
        };

        // Metering flows and flow forces at the port pressures' tangents.
        let g_dp = [g_ps - g_pa, g_pa - g_pt, g_pb - g_pt, g_ps - g_pb];
        let mut g_fflow = Tangent::<W>::ZERO;
        let mut g_qi = [Tangent::<W>::ZERO; 4];
        for i in 0..4 {
            let [_, q_dp, f_x, f_q] = part[i];
            let g_q = g_qi_x[i] + g_dp[i] * q_dp;
            g_qi[i] = g_q;
            g_fflow = g_fflow + (g_xi[i] * f_x + g_q * f_q) * EDGE_SIGN[i];
        }
        let (lo_d, lo_r) = contact_partials(-p.x_s_stop - e.x_s, -e.v_s, p.K_stop, p.B_stop);
        let (hi_d, hi_r) = contact_partials(e.x_s - p.x_s_stop, e.v_s, p.K_stop, p.B_stop);
        let g_fsc = -(st(layout::X_S) * lo_d + st(layout::V_S) * lo_r)
            - (st(layout::X_S) * hi_d + st(layout::V_S) * hi_r);

        // Pilot chambers (eqs. 6-7).
        let (v_l, v_r) = self.volumes(e.x_s);
        let q_l = e.Q_SL - e.Q_LE - d.A_s * e.v_s;
        let q_r = e.Q_SR - e.Q_RE + d.A_s * e.v_s;
        let g_ql = g_qsl - g_qle - st(layout::V_S) * d.A_s;
        let g_qr = g_qsr - g_qre + st(layout::V_S) * d.A_s;
        let chamber_row =
            |pr: f64, v: f64, q: f64, g_p: Tangent<W>, g_v: Tangent<W>, g_q: Tangent<W>| {
                let beta = chamber::effective_bulk_modulus(p.beta, p.air_fraction, pr, p.p_vap);
                let dbeta =
                    chamber::effective_bulk_modulus_slope(p.beta, p.air_fraction, pr, p.p_vap);
                let [r_p, r_v, r_q, r_b] = chamber::pressure_rate_partials(pr, v, q, beta, p.p_vap);
                g_p * (r_p + r_b * dbeta) + g_v * r_v + g_q * r_q
            };
        rows[layout::P_L] = chamber_row(e.p_L, v_l, q_l, g_pl, st(layout::X_S) * d.A_s, g_ql);
        rows[layout::P_R] = chamber_row(e.p_R, v_r, q_r, g_pr, st(layout::X_S) * -d.A_s, g_qr);

        // Flapper.
        let g_fn = g_fhs + g_fhd + g_fc;
        let g_ffb = g_xr * (3.0 * p.K_r);
        rows[layout::THETA_F] = st(layout::OMEGA_F);
        match l.x_fg {
            Some(k) => {
                let g_tube_f = st(k) * (12.0 * p.K_t) + st(layout::THETA_F) * (6.0 * p.K_t * p.l_t);
                let g_tube_t = st(layout::THETA_F) * (4.0 * p.K_t * p.l_t * p.l_t)
                    + st(k) * (6.0 * p.K_t * p.l_t);
                rows[k] = st(k + 1);
                rows[k + 1] = (g_ffb + g_fn - g_tube_f - st(k + 1) * p.B_fG) * (1.0 / p.m_f);
                rows[layout::OMEGA_F] = (g_tm - g_tube_t + g_ffb * (p.l_r + p.l_f) + g_fn * p.l_f
                    - st(layout::OMEGA_F) * p.B_f)
                    * (1.0 / p.J_f);
            }
            None => {
                rows[layout::OMEGA_F] = (g_tm - st(layout::THETA_F) * (p.K_t * p.l_t * p.l_t)
                    + g_ffb * d.l_re
                    + g_fn * d.l_fe
                    - st(layout::OMEGA_F) * p.B_f)
                    * (1.0 / p.J_f);
            }
        }

        // Spool, eq. (20), and the controller's integral.
        rows[layout::X_S] = st(layout::V_S);
        rows[layout::V_S] =
            ((g_pl - g_pr) * d.A_s - g_ffb - st(layout::V_S) * p.B_s + g_fflow + g_fsc + g_fric)
                * (1.0 / p.m_s);
        rows[layout::Z_I] = g_dz;

        // Extensions.
        if let Some(k) = l.coil {
            let sv = torque_motor::driver_voltage_slope(p.K_drv, p.V_max, e.i_del, e.i_tm);
            let g_v = (g_idel - g_itm) * sv;
            rows[k] = (g_v - g_itm * p.R_c + st(layout::OMEGA_F) * p.K_b) * (1.0 / p.L_c);
        }
        if let Some(k) = l.hysteresis {
            let s = torque_motor::play_rate_slope(e.i_tm, e.i_mag, p.w_h);
            debug_assert!(s == 0.0 || s == 1.0 / HYSTERESIS_TAU);
            rows[k] = (g_itm - st(k)) * s;
        }
        if let Some(k) = l.eddy {
            rows[k] = (g_tstatic - st(k)) * (1.0 / p.tau_m);
        }
        if let Some(k) = l.delay {
            rows[k] = st(k + 1) * (1.0 / p.tau_d);
            rows[k + 1] = ((g_idem - st(k)) * 12.0 - st(k + 1) * 6.0) * (1.0 / p.tau_d);
        }
        if let Some(k) = l.sensor {
            let omega = 2.0 * std::f64::consts::PI * p.f_sensor;
            rows[k] = st(k + 1);
            rows[k + 1] = (st(layout::X_S) - st(k)) * (omega * omega)
                - st(k + 1) * (2.0 * p.zeta_sensor * omega);
        }

        for i in 0..n {
            jac_row(i, &rows[i].0[..n]);
            f_t[i] = rows[i].0[Tangent::<W>::TIME];
        }

        // The outputs the inputs reach directly (equations.rs: q_A = Q_1 - Q_2, ...).
        let g_qet = (g_pe - g_pt) * (a_d * c_d);
        OutputTangents {
            q_A: g_qi[0] - g_qi[1],
            q_B: g_qi[3] - g_qi[2],
            q_S: g_qi[0] + g_qi[3] + g_qsl + g_qsr,
            q_T: g_qi[1] + g_qi[2] + g_qet,
            p_E: g_pe,
            i_tm: g_itm,
            F_flow: g_fflow,
            p_S: g_ps,
            p_T: g_pt,
            p_A: g_pa,
            p_B: g_pb,
        }
    }
}

/// The outputs of [`Assembly::linearization`], with their SI units: the four port flows
/// (positive out of the valve at A and B, drawn from S, returned to T), the spool position
/// and the torque-motor current.
pub const LINEAR_OUTPUTS: [(&str, &str); 6] = [
    ("q_A", "m3/s"),
    ("q_B", "m3/s"),
    ("q_S", "m3/s"),
    ("q_T", "m3/s"),
    ("x_s", "m"),
    ("i_tm", "A"),
];

/// A linear state-space model `dx' = A dx + B du`, `dy = C dx + D du` of the valve about
/// an operating point: matrices row-major, rows and columns named with SI units (states in
/// the solver's order, [`super::layout::Layout::state_names`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Linearization {
    pub states: Vec<(&'static str, &'static str)>,
    pub inputs: Vec<(&'static str, &'static str)>,
    pub outputs: Vec<(&'static str, &'static str)>,
    pub a: Vec<Vec<f64>>,
    pub b: Vec<Vec<f64>>,
    pub c: Vec<Vec<f64>>,
    pub d: Vec<Vec<f64>>,
}

/// The tangents of the outputs with direct feed-through of the inputs (`p_A`, `p_B`: the
/// load-port pressures, inputs or TLM roots).
#[allow(non_snake_case)]
struct OutputTangents<const W: usize> {
    q_A: Tangent<W>,
    q_B: Tangent<W>,
    q_S: Tangent<W>,
    q_T: Tangent<W>,
    p_E: Tangent<W>,
    i_tm: Tangent<W>,
    F_flow: Tangent<W>,
    p_S: Tangent<W>,
    p_T: Tangent<W>,
    p_A: Tangent<W>,
    p_B: Tangent<W>,
}

/// Their input-direction slots.
#[allow(non_snake_case)]
struct OutputRates {
    q_A: f64,
    q_B: f64,
    q_S: f64,
    q_T: f64,
    p_E: f64,
    i_tm: f64,
    F_flow: f64,
    p_S: f64,
    p_T: f64,
    p_A: f64,
    p_B: f64,
}

impl<const W: usize> OutputTangents<W> {
    /// The tangents of [`LINEAR_OUTPUTS`], in its order (x_s's row is filled by the caller).
    fn linear_rows(&self) -> [Tangent<W>; 6] {
        [
            self.q_A,
            self.q_B,
            self.q_S,
            self.q_T,
            Tangent::<W>::ZERO,
            self.i_tm,
        ]
    }

    fn time(&self) -> OutputRates {
        let t = |g: &Tangent<W>| g.0[Tangent::<W>::TIME];
        OutputRates {
            q_A: t(&self.q_A),
            q_B: t(&self.q_B),
            q_S: t(&self.q_S),
            q_T: t(&self.q_T),
            p_E: t(&self.p_E),
            i_tm: t(&self.i_tm),
            F_flow: t(&self.F_flow),
            p_S: t(&self.p_S),
            p_T: t(&self.p_T),
            p_A: t(&self.p_A),
            p_B: t(&self.p_B),
        }
    }
}
