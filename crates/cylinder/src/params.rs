//! The cylinder's parameters: [`check`] tests every value against its declared range and
//! the relations a range cannot express, and computes the [`Derived`] quantities (areas,
//! the blocked-port hydraulic natural frequency, the solver's automatic step bound).

use std::f64::consts::PI;

pub use crate::variables::Parameters;
use crate::variables::VARIABLES;

/// A parameter set that the model cannot run with (the co-simulation core's, shared by
/// the project's models).
pub use cosim::ParamError;

/// How the hydraulic ports are coupled to the outside (parameter `port_mode`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PortMode {
    /// 0: the flows into the chambers are inputs (`q_A`, `q_B`), the pressures outputs: the
    /// complementary causality of the servovalve FMU (pressures in, flows out).
    Flow,
    /// 1: TLM ports in Hopsan's convention: wave variable `c` and characteristic impedance
    /// `Zc` in, pressure and flow out, with `p = c + Zc q` (q positive out of the cylinder)
    /// solved together with the chambers inside the stiff solver.
    Tlm,
}

/// Quantities derived once from the parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Derived {
    pub port_mode: PortMode,
    /// Piston area, side A (m^2).
    pub A_A: f64,
    /// Annulus area, side B (m^2).
    pub A_B: f64,
    /// Hydraulic natural frequency at x_0 with both ports blocked (Hz).
    pub f_h0: f64,
    /// Largest internal step of the solver (s): `h_max` if set, otherwise a tenth of the
    /// period of the stiffest hydraulic mode (both chambers at their dead volumes).
    pub h_max: f64,
}

impl Derived {
    /// The calculated parameter with value reference `vr`.
    pub fn calculated(&self, vr: u32) -> Option<f64> {
        use crate::variables::vr as v;
        match vr {
            v::A_A => Some(self.A_A),
            v::A_B => Some(self.A_B),
            v::f_h0 => Some(self.f_h0),
            _ => None,
        }
    }
}

/// Blocked-port hydraulic stiffness (N/m) with chamber volumes `v_a`, `v_b`:
/// `beta (A_A^2 / V_A + A_B^2 / V_B)` (both chambers as springs in parallel on the piston).
pub fn hydraulic_stiffness(beta: f64, a_a: f64, a_b: f64, v_a: f64, v_b: f64) -> f64 {
    beta * (a_a * a_a / v_a + a_b * a_b / v_b)
}

/// Checks `p` (ranges, then relations) and derives the areas, f_h0 and the step bound.
pub fn check(p: &Parameters) -> Result<Derived, ParamError> {
    cosim::ranges::check_parameters(p, &VARIABLES)?;
    if p.d_r >= p.d_p {
        return Err(ParamError::Inconsistent {
            names: "d_r, d_p",
            reason: format!(
                "the rod (d_r = {:e} m) must be thinner than the bore (d_p = {:e} m)",
                p.d_r, p.d_p
            ),
        });
    }
    if p.x_0 > p.L_s {
        return Err(ParamError::Inconsistent {
            names: "x_0, L_s",
            reason: format!(
                "the initial position x_0 = {:e} m lies beyond the stroke L_s = {:e} m",
                p.x_0, p.L_s
            ),
        });
    }
    for (name, p0) in [("p_A0", p.p_A0), ("p_B0", p.p_B0)] {
        if p0 < p.p_vap || p0 > p.p_max {
            return Err(ParamError::Inconsistent {
                names: if name == "p_A0" { "p_A0, p_vap, p_max" } else { "p_B0, p_vap, p_max" },
                reason: format!(
                    "{name} = {p0:e} Pa must lie between the vapour pressure p_vap = {:e} Pa and p_max = {:e} Pa",
                    p.p_vap, p.p_max
                ),
            });
        }
    }
    let port_mode = match p.port_mode {
        0 => PortMode::Flow,
        _ => PortMode::Tlm,
    };
    let A_A = PI * p.d_p * p.d_p / 4.0;
    let A_B = PI * (p.d_p * p.d_p - p.d_r * p.d_r) / 4.0;
    let k0 = hydraulic_stiffness(
        p.beta,
        A_A,
        A_B,
        p.V_A0 + A_A * p.x_0,
        p.V_B0 + A_B * (p.L_s - p.x_0),
    );
    let f_h0 = (k0 / p.m).sqrt() / (2.0 * PI);
    let k_max = hydraulic_stiffness(p.beta, A_A, A_B, p.V_A0, p.V_B0);
    let h_auto = 0.1 * 2.0 * PI / (k_max / p.m).sqrt();
    let h_max = if p.h_max > 0.0 { p.h_max } else { h_auto };
    Ok(Derived {
        port_mode,
        A_A,
        A_B,
        f_h0,
        h_max,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_defaults_pass_and_give_the_areas_of_a_40_20_cylinder() {
        let d = check(&Parameters::default()).unwrap();
        // 40 mm bore, 20 mm rod: 12.566 cm^2 and 9.425 cm^2.
        assert!((d.A_A - 1.2566370614359172e-3).abs() < 1e-15);
        assert!((d.A_B - 9.42477796076938e-4).abs() < 1e-15);
        assert_eq!(d.port_mode, PortMode::Flow);
    }

    #[test]
    fn ranges_and_relations_are_refused_by_name() {
        let bad = |f: &dyn Fn(&mut Parameters)| {
            let mut p = Parameters::default();
            f(&mut p);
            check(&p).unwrap_err().to_string()
        };
        assert!(bad(&|p| p.m = 0.0).contains("parameter m = 0e0"));
        assert!(bad(&|p| p.beta = f64::NAN).contains("beta"));
        assert!(bad(&|p| p.d_r = 0.05).contains("d_r, d_p"));
        assert!(bad(&|p| p.x_0 = 0.3).contains("x_0, L_s"));
        assert!(bad(&|p| p.p_A0 = 1.0).contains("p_A0"));
        assert!(bad(&|p| p.p_B0 = 2e8).contains("p_B0"));
        assert!(bad(&|p| p.port_mode = 2).contains("port_mode"));
    }
}
