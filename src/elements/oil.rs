//! The oil: density and viscosity of an ISO VG 32 or 46 mineral hydraulic oil (HM/HLP,
//! viscosity index about 100) as functions of its temperature.
//!
//! - Kinematic viscosity: Walther's equation (ASTM D341),
//!   `log10(log10(nu + 0.7)) = A - B log10(T)`, nu in mm^2/s, T in K, through the grade's
//!   viscosities at 40 C and 100 C (the two anchors fix A and B). The figures are typical
//!   HLP data sheet values, estimates: VG 32: 32 and 5.4 mm^2/s; VG 46: 46 and 6.8 mm^2/s.
//! - Density: linear in temperature, `rho(T) = rho_40 (1 - alpha (T - 313.15 K))`, with
//!   rho_40 = 850 kg/m^3 for VG 32 (the spec's figure), 860 kg/m^3 for VG 46, and
//!   alpha = 6.5e-4 1/K (typical of mineral oil). Estimates.
//! - Dynamic viscosity `mu = rho nu`.
//!
//! The law is evaluated in a form that returns the 40 C anchor exactly: with
//! `L(T) = log10(nu(T) + 0.7)`, Walther's equation is `L(T) = L_40 (T / T_40)^-B`, so
//! `nu(T) = nu_40 + (nu_40 + 0.7) expm1((s - 1) ln(nu_40 + 0.7))` with
//! `s - 1 = expm1(-B ln(T / T_40))`. At T = 40 C, s - 1 is zero and nu is nu_40 to the bit;
//! so the VG 32 oil at 40 C is the model's default oil (850 kg/m^3, 0.0272 Pa s) exactly.

/// 40 C in K: the reference temperature of the ISO viscosity grades.
pub const T_40: f64 = 313.15;
/// 100 C in K: the second viscosity anchor.
pub const T_100: f64 = 373.15;
/// Walther's constant: the 0.7 mm^2/s of ASTM D341.
pub const WALTHER_SHIFT: f64 = 0.7;
/// Volumetric thermal expansion coefficient of the density law (1/K). Estimate.
pub const ALPHA: f64 = 6.5e-4;

/// One ISO viscosity grade of mineral hydraulic oil.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Grade {
    /// The ISO VG number (32, 46).
    pub vg: i32,
    /// Kinematic viscosity at 40 C (mm^2/s).
    pub nu_40: f64,
    /// Kinematic viscosity at 100 C (mm^2/s).
    pub nu_100: f64,
    /// Density at 40 C (kg/m^3).
    pub rho_40: f64,
}

/// ISO VG 32 (HLP, VI about 100): 32 and 5.4 mm^2/s, 850 kg/m^3 at 40 C.
pub const VG32: Grade = Grade {
    vg: 32,
    nu_40: 32.0,
    nu_100: 5.4,
    rho_40: 850.0,
};
/// ISO VG 46 (HLP, VI about 100): 46 and 6.8 mm^2/s, 860 kg/m^3 at 40 C.
pub const VG46: Grade = Grade {
    vg: 46,
    nu_40: 46.0,
    nu_100: 6.8,
    rho_40: 860.0,
};

/// The grade of the parameter `oil_grade` (32 or 46); `None` for anything else (0 means
/// "the parameters rho and mu as given", which is no grade).
pub fn grade(oil_grade: i32) -> Option<Grade> {
    match oil_grade {
        32 => Some(VG32),
        46 => Some(VG46),
        _ => None,
    }
}

impl Grade {
    /// Walther's slope B of `log10(log10(nu + 0.7)) = A - B log10(T)`.
    pub fn walther_b(&self) -> f64 {
        let w = |nu: f64| (nu + WALTHER_SHIFT).log10().log10();
        (w(self.nu_40) - w(self.nu_100)) / (T_100.log10() - T_40.log10())
    }

    /// Walther's intercept A of `log10(log10(nu + 0.7)) = A - B log10(T)`.
    pub fn walther_a(&self) -> f64 {
        (self.nu_40 + WALTHER_SHIFT).log10().log10() + self.walther_b() * T_40.log10()
    }

    /// Kinematic viscosity (mm^2/s) at temperature `t` (K), Walther's equation.
    pub fn nu(&self, t: f64) -> f64 {
        let b = self.walther_b();
        let ln_l40 = (self.nu_40 + WALTHER_SHIFT).ln();
        let s_minus_1 = (-b * (t / T_40).ln()).exp_m1();
        self.nu_40 + (self.nu_40 + WALTHER_SHIFT) * (s_minus_1 * ln_l40).exp_m1()
    }

    /// Density (kg/m^3) at temperature `t` (K), linear law.
    pub fn rho(&self, t: f64) -> f64 {
        self.rho_40 * (1.0 - ALPHA * (t - T_40))
    }

    /// Dynamic viscosity (Pa s) at temperature `t` (K): rho nu.
    pub fn mu(&self, t: f64) -> f64 {
        self.rho(t) * self.nu(t) / 1e6
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn anchors() {
        for g in [VG32, VG46] {
            assert_eq!(g.nu(T_40), g.nu_40);
            let r = (g.nu(T_100) - g.nu_100) / g.nu_100;
            assert!(r.abs() < 1e-12, "VG {}: {r:e}", g.vg);
            // The A, B form of ASTM D341 gives the same curve.
            let t: f64 = 330.0;
            let astm = 10f64.powf(10f64.powf(g.walther_a() - g.walther_b() * t.log10())) - 0.7;
            assert!(((g.nu(t) - astm) / astm).abs() < 1e-12);
        }
        assert_eq!(VG32.rho(T_40), 850.0);
        assert_eq!(VG32.mu(T_40), 0.0272);
        assert_eq!(grade(33), None);
        assert_eq!(grade(0), None);
    }
}
