//! Steady states: the pilot stage at rest, the null equilibrium the model starts from, and
//! the blocked-port leakage of the paper's identification test (section 4).

use super::equations::Assembly;
use super::Inputs;

/// Root of a function that changes sign on `[lo, hi]` (`f(lo) >= 0 >= f(hi)` or the
/// reverse), by the Illinois variant of regula falsi with a bisection safeguard; converges
/// superlinearly, never leaves the bracket, deterministic.
pub fn root(mut f: impl FnMut(f64) -> f64, mut lo: f64, mut hi: f64, xtol: f64) -> f64 {
    let mut f_lo = f(lo);
    let mut f_hi = f(hi);
    if f_lo == 0.0 {
        return lo;
    }
    if f_hi == 0.0 {
        return hi;
    }
    if f_lo.signum() == f_hi.signum() {
        // No sign change: return the end with the smaller residual.
        return if f_lo.abs() < f_hi.abs() { lo } else { hi };
    }
    let mut side = 0i32;
    for _ in 0..200 {
        let mut x = (lo * f_hi - hi * f_lo) / (f_hi - f_lo);
        if !(x > lo.min(hi) && x < lo.max(hi)) {
            x = 0.5 * (lo + hi);
        }
        let fx = f(x);
        if fx == 0.0 || (hi - lo).abs() <= xtol {
            return x;
        }
        if fx.signum() == f_hi.signum() {
            hi = x;
            f_hi = fx;
            if side == -1 {
                f_lo *= 0.5;
            }
            side = -1;
        } else {
            lo = x;
            f_lo = fx;
            if side == 1 {
                f_hi *= 0.5;
            }
            side = 1;
        }
    }
    0.5 * (lo + hi)
}

/// The pilot stage at rest for flapper displacement `x_f`: chamber pressures with
/// `Q_SL = Q_LE`, `Q_SR = Q_RE` and the drain balance of eq. (5). Returns (p_L, p_R, p_E).
#[allow(non_snake_case)]
pub fn pilot_at_rest(asm: &Assembly, x_f: f64, p_S: f64, p_T: f64) -> (f64, f64, f64) {
    let p = &asm.p;
    let gap_l = (p.x_f0 + x_f).max(0.0);
    let gap_r = (p.x_f0 - x_f).max(0.0);
    let tol = 1e-9 * (p_S - p_T).abs().max(1.0);
    let nozzle = |gap: f64, dp: f64| {
        crate::elements::orifice::curtain_area(p.C_df, p.d_n, gap)
            * (2.0 / p.rho).sqrt()
            * crate::elements::orifice::sqrt_pm(dp)
    };
    let chamber = |gap: f64, p_e: f64| {
        root(
            |pc| asm.inlet.flow(p_S - pc, p.rho) - nozzle(gap, pc - p_e),
            p_e.min(p_S),
            p_e.max(p_S),
            tol,
        )
    };
    let p_e = root(
        |pe| {
            let (pl, pr) = (chamber(gap_l, pe), chamber(gap_r, pe));
            nozzle(gap_l, pl - pe) + nozzle(gap_r, pr - pe) - asm.drain.flow(pe - p_T, p.rho)
        },
        p_T.min(p_S),
        p_T.max(p_S),
        tol,
    );
    (chamber(gap_l, p_e), chamber(gap_r, p_e), p_e)
}

/// The spool's part of the blocked-port leakage at `x_s`: (flow to tank through the spool,
/// p_A, p_B), with each port's pressure where its two metering flows balance.
#[allow(non_snake_case)]
pub fn spool_leakage(asm: &Assembly, x_s: f64, p_S: f64, p_T: f64) -> (f64, f64, f64) {
    let p = &asm.p;
    let m = &asm.metering;
    let tol = 1e-10 * (p_S - p_T).abs().max(1.0);
    let (lo, hi) = (p_T.min(p_S), p_T.max(p_S));
    // Port A: Q_1 (S->A) = Q_2 (A->T); port B: Q_4 (S->B) = Q_3 (B->T).
    let p_A = root(
        |pa| m.flow(p.x_10 + x_s, p_S - pa) - m.flow(p.x_20 - x_s, pa - p_T),
        lo,
        hi,
        tol,
    );
    let p_B = root(
        |pb| m.flow(p.x_40 - x_s, p_S - pb) - m.flow(p.x_30 + x_s, pb - p_T),
        lo,
        hi,
        tol,
    );
    let q_spool = m.flow(p.x_20 - x_s, p_A - p_T) + m.flow(p.x_30 + x_s, p_B - p_T);
    (q_spool, p_A, p_B)
}

/// Steady blocked-port leakage, see [`super::blocked_port_leakage`].
#[allow(non_snake_case)]
pub fn leakage(asm: &Assembly, x_s: f64, p_S: f64, p_T: f64) -> super::Leakage {
    let p = &asm.p;
    let (q_spool, p_A, p_B) = spool_leakage(asm, x_s, p_S, p_T);
    // Pilot: the flapper sits where the spool's forces balance (reduced kinematics,
    // x_r = x_s - (l_re / l_fe) x_f): A_s (p_L - p_R) + F_flow - 3 K_r x_r = 0.
    let u = Inputs {
        u_cmd: 0.0,
        i_in: 0.0,
        p_S,
        p_T,
        p_A,
        p_B,
        ..Inputs::default()
    };
    let mut x = [0.0; crate::solver::N_MAX];
    x[super::layout::X_S] = x_s;
    let f_flow = asm.evaluate(&u, &x).F_flow;
    let ratio = asm.d.l_re / asm.d.l_fe;
    let balance = |x_f: f64| {
        let (pl, pr, _) = pilot_at_rest(asm, x_f, p_S, p_T);
        asm.d.A_s * (pl - pr) + f_flow - 3.0 * p.K_r * (x_s - ratio * x_f)
    };
    let x_f = root(balance, -p.x_f0, p.x_f0, 1e-6 * p.x_f0);
    let (pl, pr, _) = pilot_at_rest(asm, x_f, p_S, p_T);
    let q_pilot = asm.inlet.flow(p_S - pl, p.rho) + asm.inlet.flow(p_S - pr, p.rho);
    super::Leakage {
        q_spool,
        q_pilot,
        q_total: q_spool + q_pilot,
        p_A,
        p_B,
    }
}
