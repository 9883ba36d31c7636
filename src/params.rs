//! Parameter checks and derived quantities.
//!
//! The [`Parameters`] structure itself is generated from `modelDescription.xml` (see
//! [`crate::variables`]): one field per parameter, SI units, the XML's start values as
//! defaults. This module checks a parameter set (each value against its declared range,
//! then the relations between values that a range cannot express) and computes, once, the
//! quantities the equations derive from it: d_0, x_0, k_I, L_t, the areas, and the oil's
//! effective density and viscosity (the parameters `rho`, `mu` as given when
//! `oil_grade = 0`, else the law of [`crate::elements::oil`] at `T_oil`).

use std::f64::consts::PI;

pub use crate::variables::Parameters;
use crate::variables::VARIABLES;

/// A parameter set that the model cannot run with (the co-simulation core's, shared by
/// the project's models).
pub use cosim::ParamError;

/// How the torque-motor current is set.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DriveMode {
    /// `u_cmd` through the integrated spool-position controller (PI with anti-windup).
    Command,
    /// The input `i_in` is the torque-motor current (bench tests of the hydraulic stages).
    Current,
}

/// Quantities derived once from a checked parameter set (SI units).
#[allow(non_snake_case)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Derived {
    pub drive: DriveMode,
    /// Load ports A and B as TLM ports (`port_mode` 1 or 2): their pressures are solved from
    /// `p = c + Zc q` (see `valve::equations::Assembly::tlm_port_pressure`).
    pub tlm: bool,
    /// The supply and tank ports S and T as TLM ports too (`port_mode = 2`): the four port
    /// pressures are solved together (see `valve::equations::Assembly::tlm_all_ports`).
    pub tlm_supply: bool,
    /// The oil's density in force (kg/m^3): the parameter `rho` when `oil_grade = 0`, else
    /// the grade's density at `T_oil` ([`crate::elements::oil`]).
    pub rho: f64,
    /// The oil's dynamic viscosity in force (Pa s): `mu`, or the grade's at `T_oil`.
    pub mu: f64,
    /// Spool end area pi d_s^2 / 4.
    pub A_s: f64,
    /// Inlet orifice area pi d_in^2 / 4.
    pub A_in: f64,
    /// Drain orifice area pi d_d^2 / 4.
    pub A_d: f64,
    /// Nozzle area pi d_n^2 / 4.
    pub A_n: f64,
    /// Initial opening of a metering orifice at x_i = 0, eq. (13).
    pub d_0: f64,
    /// Equivalent-length offset of the overlap law, eq. (17).
    pub x_0: f64,
    /// Transition coefficient of the overlap law, eq. (18).
    pub k_I: f64,
    /// Transition length L_t = k_t d_0.
    pub L_t: f64,
    /// Effective lever from the mid-tube pivot to the feedback-spring tip, l_r + l_f - l_t/2.
    pub l_re: f64,
    /// Effective lever from the mid-tube pivot to the nozzle axis, l_f - l_t/2.
    pub l_fe: f64,
    /// The parameter `h_max` if set, else the automatic bound of the old solver method
    /// (`Method::Rodas4Classic`): a tenth of the fastest mechanical mode's period (s). The
    /// default method takes `h_max` only if set, and otherwise its error estimate alone.
    pub h_max: f64,
}

impl Derived {
    /// The calculated parameters of modelDescription.xml, by value reference.
    pub fn calculated(&self, vr: u32) -> Option<f64> {
        use crate::variables::vr as v;
        match vr {
            v::d_0 => Some(self.d_0),
            v::x_0 => Some(self.x_0),
            v::k_I => Some(self.k_I),
            v::L_t => Some(self.L_t),
            v::A_s => Some(self.A_s),
            v::rho_oil => Some(self.rho),
            v::mu_oil => Some(self.mu),
            _ => None,
        }
    }
}

/// Checks every parameter against the range declared in modelDescription.xml, then the
/// relations between them, and computes the derived quantities.
pub fn check(p: &Parameters) -> Result<Derived, ParamError> {
    cosim::ranges::check_parameters(p, &VARIABLES)?;
    let (rho, mu) = oil(p)?;
    let drive = match p.drive_mode {
        0 => DriveMode::Command,
        _ => DriveMode::Current,
    };
    let l_re = p.l_r + p.l_f - p.l_t / 2.0;
    let l_fe = p.l_f - p.l_t / 2.0;
    if l_fe <= 0.0 {
        return Err(ParamError::Inconsistent {
            names: "l_f, l_t",
            reason: format!("the nozzle axis must lie beyond the mid-tube pivot (l_f = {:e} m > l_t/2 = {:e} m)", p.l_f, p.l_t / 2.0),
        });
    }
    if p.x_s_stop < p.x_s_max {
        return Err(ParamError::Inconsistent {
            names: "x_s_stop, x_s_max",
            reason: format!(
                "the end caps (x_s_stop = {:e} m) must not be inside the rated stroke ({:e} m)",
                p.x_s_stop, p.x_s_max
            ),
        });
    }
    if p.x_f0 >= p.d_n / 4.0 {
        return Err(ParamError::Inconsistent {
            names: "x_f0, d_n",
            reason: format!("the nozzle gap x_f0 = {:e} m must stay well below d_n/4 = {:e} m (curtain-area law)", p.x_f0, p.d_n / 4.0),
        });
    }
    let d_0 = ((p.d_r * p.d_r + (p.d_r + 2.0 * p.e).powi(2)).sqrt() - p.d_r) / 2.0;
    let x_0 = p.e.powi(3) / (48.0 * p.delta * p.delta * d_0 * d_0);
    let k_I = p.k_t
        * (p.e.powi(3) * p.d_r / (24.0 * p.delta * p.delta * d_0 * d_0 * (2.0 * d_0 + p.d_r))
            - d_0);
    let L_t = p.k_t * d_0;
    // L_eq(x) = x_0 - x + k_I tanh(-x / L_t) must stay positive and increasing with the
    // overlap -x: its slope at x = 0 is 1 + k_I / L_t, the smallest slope when k_I < 0.
    if 1.0 + k_I / L_t <= 0.0 {
        return Err(ParamError::Inconsistent {
            names: "e, d_r, delta, k_t",
            reason: format!("the overlap equivalent length would decrease with the overlap (k_I / L_t = {:.3} <= -1)", k_I / L_t),
        });
    }
    let h_max = if p.h_max > 0.0 {
        p.h_max
    } else {
        auto_h_max(p)
    };
    Ok(Derived {
        drive,
        tlm: p.port_mode >= 1,
        tlm_supply: p.port_mode == 2,
        rho,
        mu,
        A_s: PI * p.d_s * p.d_s / 4.0,
        A_in: PI * p.d_in * p.d_in / 4.0,
        A_d: PI * p.d_d * p.d_d / 4.0,
        A_n: PI * p.d_n * p.d_n / 4.0,
        d_0,
        x_0,
        k_I,
        L_t,
        l_re,
        l_fe,
        h_max,
    })
}

/// The oil's density and dynamic viscosity in force: `rho` and `mu` as given with
/// `oil_grade = 0`, else the ISO VG grade's at `T_oil` (the ranges are checked before).
pub fn oil(p: &Parameters) -> Result<(f64, f64), ParamError> {
    if p.oil_grade == 0 {
        return Ok((p.rho, p.mu));
    }
    let g = crate::elements::oil::grade(p.oil_grade).ok_or_else(|| ParamError::Inconsistent {
        names: "oil_grade",
        reason: format!(
            "oil_grade = {} is no known oil: 0 (rho and mu as given), 32 (ISO VG 32) or 46 (ISO VG 46)",
            p.oil_grade
        ),
    })?;
    let (rho, mu) = (g.rho(p.T_oil), g.mu(p.T_oil));
    // The law's values must lie where the given `rho` and `mu` may: the model's equations
    // are stated for those ranges, and a calculated value outside them would be a silent
    // extrapolation (Walther's law gives ~2 Pa s for VG 32 and ~4 Pa s for VG 46 at -20 C,
    // above mu's 1 Pa s).
    let range = |name| {
        cosim::ranges::bounds(crate::variables::by_name(name).expect("rho and mu are declared"))
    };
    for (name, value) in [("rho", rho), ("mu", mu)] {
        let (lo, hi) = range(name);
        if !(lo..=hi).contains(&value) {
            let coldest = coldest_temperature(&g, range("mu").1);
            return Err(ParamError::Inconsistent {
                names: "T_oil, oil_grade",
                reason: format!(
                    "ISO VG {} at T_oil = {:.2} K ({:.1} C) has {name} = {value:.4e}, outside the \
                     range [{lo:e}, {hi:e}] the model accepts for {name}; the coldest T_oil \
                     accepted for this grade is {:.2} K ({:.1} C)",
                    p.oil_grade,
                    p.T_oil,
                    p.T_oil - 273.15,
                    coldest,
                    coldest - 273.15
                ),
            });
        }
    }
    Ok((rho, mu))
}

/// The lowest temperature (K) at which grade `g`'s viscosity is at most `mu_max`: by
/// bisection between 200 K and 40 C (the law's viscosity falls with temperature; its
/// density stays within rho's range over T_oil's whole declared range, so the viscosity
/// is the bound that matters at the cold end).
fn coldest_temperature(g: &crate::elements::oil::Grade, mu_max: f64) -> f64 {
    let (mut cold, mut warm) = (200.0, 313.15);
    for _ in 0..60 {
        let mid = 0.5 * (cold + warm);
        if g.mu(mid) > mu_max {
            cold = mid;
        } else {
            warm = mid;
        }
    }
    warm
}

/// A tenth of the period of the fastest lightly damped mechanical mode: the armature
/// rotation on the flexure tube and, with m_f > 0, the tube's translation. An L-stable
/// method would otherwise step over such a mode and damp it without its error estimate
/// seeing it.
fn auto_h_max(p: &Parameters) -> f64 {
    let mut omega: f64 = (p.K_t * p.l_t * p.l_t / p.J_f).sqrt();
    if p.m_f > 0.0 {
        omega = omega.max((12.0 * p.K_t / p.m_f).sqrt());
        omega = omega.max((4.0 * p.K_t * p.l_t * p.l_t / p.J_f).sqrt());
    }
    let period = 2.0 * PI / omega;
    (period / 10.0).min(1e-4)
}
