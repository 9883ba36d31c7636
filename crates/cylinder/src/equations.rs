//! The cylinder's equations, element by element (bond-graph reading):
//!
//! - two **chambers** (C elements), `q_net = (V / beta) dp/dt` with `V_A = V_A0 + A_A x_p`,
//!   `V_B = V_B0 + A_B (L_s - x_p)`, and the vapour-pressure floor of the servovalve's
//!   chamber law (`hydraulics::chamber::pressure_rate`: a draining chamber's
//!   stiffness vanishes at `p_vap`, exact 5 bar above it);
//! - the **piston** (TF of areas `A_A`, `A_B`): chamber A's volume grows at `A_A v_p`,
//!   chamber B's shrinks at `A_B v_p`; hydraulic force `F_p = p_A A_A - p_B A_B`;
//! - the **moving mass** (I): `m dv_p/dt = F_p - F_L - B_v v_p + F_coulomb + F_stops`;
//! - **friction** (R): viscous `B_v v_p`, Coulomb `F_c tanh(v_p / v_c)`
//!   (`hydraulics::mechanics::coulomb_friction`);
//! - **end stops** at `x_p = 0` and `x_p = L_s` (stiff damped contacts, push only:
//!   `hydraulics::mechanics::contact`);
//! - **leakage** (R): internal across the piston seal `q_int = C_int (p_A - p_B)`, external
//!   at the rod seal `q_ext = C_ext (p_B - p_amb)`;
//! - the **ports** ([`crate::ports`]): flow sources or TLM boundaries.
//!
//! State vector: `[x_p, v_p, p_A, p_B]`. [`evaluate`] computes every quantity once; the
//! right-hand side and the outputs read that one evaluation.

use hydraulics::{chamber, mechanics};

use crate::params::{Derived, Parameters, PortMode};
use crate::ports;
use crate::variables::Inputs;

/// Positions of the states in the state vector.
pub const X_P: usize = 0;
pub const V_P: usize = 1;
pub const P_A: usize = 2;
pub const P_B: usize = 3;
/// Number of states.
pub const N: usize = 4;

/// A chamber's volume is taken no smaller than this fraction of its dead volume in the
/// equations (only an end-stop penetration far beyond the contact's design can reach it;
/// [`Eval::volume_ok`] then reports the state as non-physical).
pub const VOLUME_FLOOR: f64 = 1e-3;

/// Every bond quantity at one state and one set of inputs (SI units).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Eval {
    pub x_p: f64,
    pub v_p: f64,
    pub p_A: f64,
    pub p_B: f64,
    pub V_A: f64,
    pub V_B: f64,
    /// Flows into the chambers through the ports.
    pub q_in_A: f64,
    pub q_in_B: f64,
    pub q_int: f64,
    pub q_ext: f64,
    /// Net inflow of each chamber (port flow, leakage, minus the volume growth rate).
    pub q_net_A: f64,
    pub q_net_B: f64,
    /// Hydraulic force on the piston (positive extending).
    pub F_p: f64,
    /// Friction force (viscous and Coulomb, against the motion).
    pub F_f: f64,
    /// End-stop force (positive extending: the A-side stop pushes +x).
    pub F_stop: f64,
    pub in_contact: bool,
    /// Both chamber volumes above their floor ([`VOLUME_FLOOR`] of the dead volume).
    pub volume_ok: bool,
}

/// Evaluates the equations at state `x` (length >= [`N`]) with inputs `u`.
pub fn evaluate(p: &Parameters, d: &Derived, u: &Inputs, x: &[f64]) -> Eval {
    let (x_p, v_p, p_A, p_B) = (x[X_P], x[V_P], x[P_A], x[P_B]);
    let V_A_raw = p.V_A0 + d.A_A * x_p;
    let V_B_raw = p.V_B0 + d.A_B * (p.L_s - x_p);
    let V_A = V_A_raw.max(VOLUME_FLOOR * p.V_A0);
    let V_B = V_B_raw.max(VOLUME_FLOOR * p.V_B0);
    let (q_in_A, q_in_B) = match d.port_mode {
        PortMode::Flow => (u.q_A, u.q_B),
        PortMode::Tlm => (
            ports::tlm_inflow(u.c_A, u.Zc_A, p_A),
            ports::tlm_inflow(u.c_B, u.Zc_B, p_B),
        ),
    };
    let q_int = p.C_int * (p_A - p_B);
    let q_ext = p.C_ext * (p_B - p.p_amb);
    let q_net_A = q_in_A - q_int - d.A_A * v_p;
    let q_net_B = q_in_B + q_int - q_ext + d.A_B * v_p;
    let F_p = p_A * d.A_A - p_B * d.A_B;
    let F_f = -p.B_v * v_p + mechanics::coulomb_friction(p.F_c, p.v_c, v_p);
    // The A-side stop at x_p = 0 pushes toward +x, the B-side stop at L_s toward -x.
    let (f_a, _) = mechanics::contact(-x_p, -v_p, p.K_stop, p.B_stop);
    let (f_b, _) = mechanics::contact(x_p - p.L_s, v_p, p.K_stop, p.B_stop);
    Eval {
        x_p,
        v_p,
        p_A,
        p_B,
        V_A,
        V_B,
        q_in_A,
        q_in_B,
        q_int,
        q_ext,
        q_net_A,
        q_net_B,
        F_p,
        F_f,
        F_stop: f_a - f_b,
        in_contact: x_p < 0.0 || x_p > p.L_s,
        volume_ok: V_A_raw > VOLUME_FLOOR * p.V_A0 && V_B_raw > VOLUME_FLOOR * p.V_B0,
    }
}

/// The state derivatives from one evaluation.
pub fn derivatives(p: &Parameters, e: &Eval, u: &Inputs, dxdt: &mut [f64]) {
    dxdt[X_P] = e.v_p;
    dxdt[V_P] = (e.F_p - u.F_L + e.F_f + e.F_stop) / p.m;
    dxdt[P_A] = chamber::pressure_rate(e.p_A, e.V_A, e.q_net_A, p.beta, p.p_vap);
    dxdt[P_B] = chamber::pressure_rate(e.p_B, e.V_B, e.q_net_B, p.beta, p.p_vap);
}
