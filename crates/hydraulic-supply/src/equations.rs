//! The supply's equations, element by element (bond-graph reading, from the pump to the
//! consumer):
//!
//! - the **pump** (flow source with an R to tank): `q_pump = Q_p - C_pl (p_P - p_T)`;
//! - the **pump volume** (C, `V_P`): `(V_P / beta) dp_P/dt = q_pump - q_rv - q_l`, with the
//!   servovalve's chamber law and its vapour-pressure floor
//!   (`hydraulics::chamber::pressure_rate`);
//! - the **relief valve** (R to tank): `q_rv = K_rv s(p_P - p_cr)`, `s(x) = (x + sqrt(x^2 +
//!   dp_rv^2)) / 2`, a linear pressure-override characteristic rounded over `dp_rv` (the
//!   flow at cracking is `K_rv dp_rv / 2`, far below it it tends to `K_rv dp_rv^2 / (4 |x|)`);
//! - the **pressure line** (R and I in series): `I_l dq_l/dt = p_P - p_S - R_l q_l`, laminar
//!   hose friction plus the filter's `R_f`;
//! - the **outlet volume** (C, `V_S`: the line's own oil plus `V_S0`):
//!   `(V_S / beta) dp_S/dt = q_l - q_out`, `q_out` the flow out of the outlet: the
//!   consumer's flow `q_S` (the input) with `port_mode = 0`; with a TLM port
//!   (`port_mode = 1`, Hopsan's convention, as the cylinder's) `q_out = (p_S - c_S) / Zc_S`,
//!   i.e. `p_S = c_S + Zc_S q_out`, evaluated at every stage of the stiff solver with `c_S`
//!   and `Zc_S` held over the communication step (the line's delay).
//!
//! State vector: `[p_P, q_l, p_S]`. [`evaluate`] computes every quantity once.

use hydraulics::chamber;

use crate::params::{Derived, Parameters};
use crate::variables::Inputs;

/// Positions of the states in the state vector.
pub const P_P: usize = 0;
pub const Q_L: usize = 1;
pub const P_S: usize = 2;
/// Number of states.
pub const N: usize = 3;

/// Every bond quantity at one state and one input (SI units).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Eval {
    pub p_P: f64,
    pub q_l: f64,
    pub p_S: f64,
    pub q_pump: f64,
    pub q_rv: f64,
    /// Net inflow of the pump volume and of the outlet volume.
    pub q_net_P: f64,
    pub q_net_S: f64,
    /// Flow out of the outlet (positive out of the supply): `q_S`, or through the TLM port
    /// `(p_S - c_S) / Zc_S`.
    pub q_out: f64,
    /// Pressure drop driving the line's oil column: `p_P - p_S - R_l q_l`.
    pub dp_line: f64,
}

/// The relief valve's flow at pump pressure `p_P`.
pub fn relief_flow(p: &Parameters, p_P: f64) -> f64 {
    let x = p_P - p.p_cr;
    0.5 * p.K_rv * (x + (x * x + p.dp_rv * p.dp_rv).sqrt())
}

/// The pump's delivery after its leakage at pump pressure `p_P`.
pub fn pump_flow(p: &Parameters, p_P: f64) -> f64 {
    p.Q_p - p.C_pl * (p_P - p.p_T)
}

/// The flow out of the outlet at outlet pressure `p_S`: the input `q_S` with a flow port,
/// `(p_S - c_S) / Zc_S` with a TLM port (`port_mode = 1`).
pub fn outlet_flow(p: &Parameters, u: &Inputs, p_S: f64) -> f64 {
    if p.port_mode == 1 {
        (p_S - u.c_S) / u.Zc_S
    } else {
        u.q_S
    }
}

/// The wave the outlet sends into its line: `w_S = p_S + Zc_S q_out`.
pub fn wave(u: &Inputs, p_S: f64, q_out: f64) -> f64 {
    p_S + u.Zc_S * q_out
}

/// Evaluates the equations at state `x` (length >= [`N`]) with input `u`.
pub fn evaluate(p: &Parameters, d: &Derived, u: &Inputs, x: &[f64]) -> Eval {
    let (p_P, q_l, p_S) = (x[P_P], x[Q_L], x[P_S]);
    let q_pump = pump_flow(p, p_P);
    let q_rv = relief_flow(p, p_P);
    let q_out = outlet_flow(p, u, p_S);
    Eval {
        p_P,
        q_l,
        p_S,
        q_pump,
        q_rv,
        q_net_P: q_pump - q_rv - q_l,
        q_net_S: q_l - q_out,
        q_out,
        dp_line: p_P - p_S - d.R_l * q_l,
    }
}

/// The state derivatives from one evaluation.
pub fn derivatives(p: &Parameters, d: &Derived, e: &Eval, dxdt: &mut [f64]) {
    dxdt[P_P] = chamber::pressure_rate(e.p_P, p.V_P, e.q_net_P, p.beta, p.p_vap);
    dxdt[Q_L] = e.dp_line / d.I_l;
    dxdt[P_S] = chamber::pressure_rate(e.p_S, d.V_S, e.q_net_S, p.beta, p.p_vap);
}

/// The steady state behind a TLM port with wave `c` and impedance `zc`: the draw `q`
/// where the steady outlet pressure [`steady_state`]`(q)` equals `c + zc q` (bisection on
/// `q`: the outlet pressure falls as the draw rises, `c + zc q` rises). `None` if no draw
/// in the input's range `[-1, 1]` m3/s balances.
pub fn steady_state_tlm(p: &Parameters, d: &Derived, c: f64, zc: f64) -> Option<[f64; N]> {
    // Positive while the outlet pressure at draw q is above the line's c + zc q; a draw
    // the pump cannot deliver counts as below (negative), one it cannot absorb as above.
    let excess = |q: f64| match steady_state(p, d, q) {
        Some(x) => x[P_S] - c - zc * q,
        None if pump_flow(p, p.p_vap) - relief_flow(p, p.p_vap) < q => -1.0,
        None => 1.0,
    };
    let (mut lo, mut hi) = (-1.0f64, 1.0f64);
    if excess(lo) < 0.0 || excess(hi) > 0.0 {
        return None;
    }
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if excess(mid) > 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
        if hi - lo <= 1e-15 * hi.abs().max(lo.abs()).max(1e-12) {
            break;
        }
    }
    steady_state(p, d, 0.5 * (lo + hi))
}

/// The steady state for a constant consumer flow `q_S`: line flow `q_S`, pump pressure
/// where `q_pump - q_rv = q_S` (bisection: the left side falls monotonically with `p_P`),
/// outlet pressure `p_P - R_l q_S`. `None` if the pump cannot deliver `q_S` above vapour
/// pressure.
pub fn steady_state(p: &Parameters, d: &Derived, q_S: f64) -> Option<[f64; N]> {
    let surplus = |p_P: f64| pump_flow(p, p_P) - relief_flow(p, p_P) - q_S;
    let (mut lo, mut hi) = (p.p_vap, p.p_max);
    if surplus(lo) < 0.0 || surplus(hi) > 0.0 {
        return None;
    }
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if surplus(mid) > 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
        if hi - lo <= 1e-12 * hi {
            break;
        }
    }
    let p_P = 0.5 * (lo + hi);
    let p_S = p_P - d.R_l * q_S;
    (p_S >= p.p_vap).then_some([p_P, q_S, p_S])
}
