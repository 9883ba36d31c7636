//! The two hydraulic ports A and B, and their two causalities (`port_mode`).
//!
//! **Flow ports** (`port_mode = 0`): the flows `q_A`, `q_B` into the chambers are inputs
//! (flow sources), the chamber pressures `p_A`, `p_B` outputs. This is the complementary
//! causality of the servovalve FMU, whose outputs `q_A`, `q_B` are positive out of the valve
//! into the load lines: a master connects valve.q_A -> cylinder.q_A and
//! cylinder.p_A -> valve.p_A with no sign change.
//!
//! **TLM ports** (`port_mode = 1`), in Hopsan's convention for a Q-type component: per port
//! the inputs are the wave variable `c` (Pa) and the characteristic impedance `Zc`
//! (Pa s/m^3) of the line, the outputs the port pressure `p` and the port flow `q`, with
//! `q` positive OUT of the component into the line and the boundary relation
//!
//! ```text
//!     p = c + Zc q          so   flow into the chamber  = -q = (c - p) / Zc
//! ```
//!
//! The chamber pressure is a state of the stiff solver, so the relation holds at every
//! stage of every internal step with `c` and `Zc` held over the communication step (the
//! line delay); the coupling is then stable whatever the chamber volume, as in Hopsan.
//! A lossless line of impedance `Zc` and delay `T` between two such ports is
//! `c_1(t) = p_2(t - T) + Zc q_2(t - T)` and `c_2(t) = p_1(t - T) + Zc q_1(t - T)`, which
//! is all a master has to compute.
//!
//! Against Modelica (Modelica.Fluid / OpenHydraulics ports): a Modelica port's mass or
//! volume flow is positive INTO the component, so Modelica's `port_A.q = -q_A_tlm`; the
//! pressures are the same (absolute, Pa). The servovalve's `q_A` and Hopsan's valve port
//! flow have the same sign (out of the valve).

/// Flow into a chamber (m^3/s) through a TLM port at chamber pressure `p` with the line's
/// wave variable `c` and impedance `zc`: `(c - p) / zc`, i.e. `p = c + zc q` with the port
/// flow `q` positive out of the cylinder.
#[inline]
pub fn tlm_inflow(c: f64, zc: f64, p: f64) -> f64 {
    (c - p) / zc
}

/// The partial derivatives of [`tlm_inflow`] with respect to `c` and `zc` at chamber
/// pressure `p` (held: it is a state): `(1 / zc, -(c - p) / zc^2)`.
#[inline]
pub fn tlm_inflow_partials(c: f64, zc: f64, p: f64) -> (f64, f64) {
    (1.0 / zc, -(c - p) / (zc * zc))
}

/// The TLM port flow `q` (positive out of the cylinder) for a chamber inflow `q_in`.
#[inline]
pub fn port_flow_out(q_in: f64) -> f64 {
    -q_in
}

/// The wave variable a port sends into its line: `w = p + zc q` with the port flow `q`
/// positive out of the component. A lossless line of delay `T` between two ports gives
/// each end `c(t) = w_other(t - T)`: a master that only copies the other end's `w` into
/// this end's `c` once per communication step `h` carries a line of delay `h`.
#[inline]
pub fn wave(p: f64, zc: f64, q: f64) -> f64 {
    p + zc * q
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_tlm_boundary_relation_holds_in_hopsans_sign() {
        let (c, zc, p) = (100e5, 2e10, 120e5);
        let q = port_flow_out(tlm_inflow(c, zc, p));
        // p = c + Zc q, exactly (up to round-off), and a chamber above the wave pressure
        // pushes flow out into the line.
        assert!((c + zc * q - p).abs() <= 1e-9 * p);
        assert!(q > 0.0);
    }
}
