//! Where each state lives in the solver's state vector.
//!
//! The base model's states come first at fixed places; optional states (the full flapper
//! model's translation, the energy audit's quadratures, and later the extensions of
//! `effects.md`) are appended after them, so adding one never moves another.

use crate::solver::N_MAX;

/// Left pilot chamber pressure (Pa).
pub const P_L: usize = 0;
/// Right pilot chamber pressure (Pa).
pub const P_R: usize = 1;
/// Flapper/armature angle (rad).
pub const THETA_F: usize = 2;
/// Flapper/armature angular velocity (rad/s).
pub const OMEGA_F: usize = 3;
/// Spool position (m).
pub const X_S: usize = 4;
/// Spool velocity (m/s).
pub const V_S: usize = 5;
/// Integral of the spool-position error (m s).
pub const Z_I: usize = 6;
/// Number of base-model states.
pub const N_BASE: usize = 7;

/// The active states of one model configuration.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Layout {
    /// Number of states.
    pub n: usize,
    /// Index of the flexure-tube translation x_fG (velocity at +1), full model only.
    pub x_fg: Option<usize>,
    /// Index of the first of the three energy quadratures (sources, dissipation,
    /// modulated-C residual), when the audit is on.
    pub audit: Option<usize>,
}

impl Layout {
    pub fn new(full_flapper: bool, audit: bool) -> Self {
        let mut n = N_BASE;
        let x_fg = full_flapper.then(|| {
            n += 2;
            n - 2
        });
        let audit = audit.then(|| {
            n += 3;
            n - 3
        });
        assert!(n <= N_MAX, "state layout exceeds N_MAX");
        Layout { n, x_fg, audit }
    }

    /// A typical magnitude of each state, for the absolute tolerance `rtol * scale`.
    pub fn scales(&self) -> [f64; N_MAX] {
        let mut s = [1.0; N_MAX];
        s[P_L] = 1e5;
        s[P_R] = 1e5;
        s[THETA_F] = 1e-3;
        s[OMEGA_F] = 1.0;
        s[X_S] = 1e-5;
        s[V_S] = 1e-2;
        s[Z_I] = 1e-8;
        if let Some(k) = self.x_fg {
            s[k] = 1e-7;
            s[k + 1] = 1e-3;
        }
        if let Some(k) = self.audit {
            s[k..k + 3].fill(1e-3);
        }
        s
    }
}
