//! The supply's parameters: [`check`] tests every value against its declared range and the
//! relations a range cannot express, and derives the line's resistance, inertance, outlet
//! volume and natural frequency ([`Derived`]).

use std::f64::consts::PI;

pub use crate::variables::Parameters;
use crate::variables::VARIABLES;

/// A parameter set that the model cannot run with (the co-simulation core's, shared by
/// the project's models).
pub use cosim::ParamError;

/// Quantities derived once from the parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Derived {
    /// Bore area of the line (m^2).
    pub A_l: f64,
    /// Linear resistance of the line: laminar (Hagen-Poiseuille) plus `R_f` (Pa s/m^3).
    pub R_l: f64,
    /// Inertance of the line's oil column (kg/m^4).
    pub I_l: f64,
    /// Outlet volume: the line's own plus `V_S0` (m^3).
    pub V_S: f64,
    /// Natural frequency of the oil column on the outlet volume (Hz).
    pub f_l: f64,
    /// Largest internal solver step (s): `h_max` if set, otherwise a tenth of the shortest
    /// period or time constant of the line and the two volumes.
    pub h_max: f64,
}

impl Derived {
    /// The calculated parameter with value reference `vr`.
    pub fn calculated(&self, vr: u32) -> Option<f64> {
        use crate::variables::vr as v;
        match vr {
            v::R_l => Some(self.R_l),
            v::I_l => Some(self.I_l),
            v::V_S => Some(self.V_S),
            v::f_l => Some(self.f_l),
            _ => None,
        }
    }
}

/// Checks `p` (ranges, then relations) and derives the line's quantities.
pub fn check(p: &Parameters) -> Result<Derived, ParamError> {
    cosim::ranges::check_parameters(p, &VARIABLES)?;
    if p.p_cr <= p.p_T {
        return Err(ParamError::Inconsistent {
            names: "p_cr, p_T",
            reason: format!(
                "the relief valve's cracking pressure p_cr = {:e} Pa must lie above the tank pressure p_T = {:e} Pa",
                p.p_cr, p.p_T
            ),
        });
    }
    if p.p_P0 < p.p_vap || p.p_P0 > p.p_max {
        return Err(ParamError::Inconsistent {
            names: "p_P0, p_vap, p_max",
            reason: format!(
                "p_P0 = {:e} Pa must lie between the vapour pressure {:e} Pa and p_max = {:e} Pa",
                p.p_P0, p.p_vap, p.p_max
            ),
        });
    }
    let A_l = PI * p.d_l * p.d_l / 4.0;
    let mu = p.rho * p.nu;
    let R_l = 128.0 * mu * p.L_l / (PI * p.d_l.powi(4)) + p.R_f;
    let I_l = p.rho * p.L_l / A_l;
    let V_S = A_l * p.L_l + p.V_S0;
    let omega = (p.beta / (I_l * V_S)).sqrt();
    // A tenth of the line's oscillation period, as the XML says: an L-stable method would
    // step over a lightly damped oscillation and damp it without its error estimate seeing
    // it. The real time scales (the line's I/R decay, the relief valve on the pump volume,
    // V_P / (beta K_rv) = 0.17 ms by default) need no such bound: stepping over a decay is
    // what an L-stable method does right, and the error test resolves their transients.
    // (Until issue 20 they were in the bound too: 6.7 internal steps per 1e-4 s call at
    // the defaults for nothing the budget can see, tools/bench/system_budget.sh.)
    let h_max = if p.h_max > 0.0 {
        p.h_max
    } else {
        0.2 * PI / omega
    };
    Ok(Derived {
        A_l,
        R_l,
        I_l,
        V_S,
        f_l: omega / (2.0 * PI),
        h_max,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_defaults_give_the_line_of_a_1_m_10_mm_hose() {
        let d = check(&Parameters::default()).unwrap();
        // Hagen-Poiseuille: 128 * 850 * 32e-6 * 1 / (pi 1e-8) = 1.108e8, plus 2e8 for the filter.
        assert!((d.R_l - (128.0 * 850.0 * 32e-6 / (PI * 1e-8) + 2e8)).abs() < 1.0);
        assert!((d.I_l - 850.0 / (PI * 0.25e-4)).abs() < 1e-6 * d.I_l);
        assert!((d.V_S - (PI * 0.25e-4 + 2e-5)).abs() < 1e-15);
        assert!(d.f_l > 100.0 && d.f_l < 300.0, "{}", d.f_l);
    }

    #[test]
    fn ranges_and_relations_are_refused_by_name() {
        let bad = |f: &dyn Fn(&mut Parameters)| {
            let mut p = Parameters::default();
            f(&mut p);
            check(&p).unwrap_err().to_string()
        };
        assert!(bad(&|p| p.V_P = 0.0).contains("parameter V_P"));
        assert!(bad(&|p| p.Q_p = f64::NAN).contains("Q_p"));
        assert!(bad(&|p| {
            p.p_cr = 1e6;
            p.p_T = 2e6;
        })
        .contains("p_cr, p_T"));
        assert!(bad(&|p| p.p_P0 = 2e8).contains("p_P0"));
        assert!(bad(&|p| p.init_mode = 3).contains("init_mode"));
    }
}
