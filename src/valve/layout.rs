//! Where each state lives in the solver's state vector.
//!
//! The base model's states come first at fixed places; optional states (the full flapper
//! model's translation, the extensions of `effects.md`, the energy audit's quadratures) are
//! appended after them only when switched on, so the base model keeps exactly its seven
//! states and adding one never moves another.

use crate::params::Parameters;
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
    /// Flexure-tube translation x_fG (velocity at +1): full flapper model (m_f > 0).
    pub x_fg: Option<usize>,
    /// Coil current (A): extension coil (L_c > 0).
    pub coil: Option<usize>,
    /// Torque lagged by eddy currents (N m): extension eddy (tau_m > 0).
    pub eddy: Option<usize>,
    /// Output of the hysteresis play operator (A): extension hysteresis (w_h > 0).
    pub hysteresis: Option<usize>,
    /// The two states of the Pade delay (A): extension delay (tau_d > 0).
    pub delay: Option<usize>,
    /// Measured position and its rate (m, m/s): extension sensor (f_sensor > 0).
    pub sensor: Option<usize>,
    /// The three energy quadratures (sources, dissipation, modulated-C residual).
    pub audit: Option<usize>,
}

impl Layout {
    pub fn new(p: &Parameters, audit: bool) -> Self {
        let mut n = N_BASE;
        let mut take = |on: bool, k: usize| {
            on.then(|| {
                n += k;
                n - k
            })
        };
        let x_fg = take(p.m_f > 0.0, 2);
        let coil = take(p.L_c > 0.0, 1);
        let eddy = take(p.tau_m > 0.0, 1);
        let hysteresis = take(p.w_h > 0.0, 1);
        let delay = take(p.tau_d > 0.0, 2);
        let sensor = take(p.f_sensor > 0.0, 2);
        let audit = take(audit, 3);
        assert!(n <= N_MAX, "state layout exceeds N_MAX");
        Layout {
            n,
            x_fg,
            coil,
            eddy,
            hysteresis,
            delay,
            sensor,
            audit,
        }
    }

    /// Each state's name and SI unit, in the state vector's order (the spec's symbols).
    pub fn state_names(&self) -> Vec<(&'static str, &'static str)> {
        let mut v = vec![
            ("p_L", "Pa"),
            ("p_R", "Pa"),
            ("theta_f", "rad"),
            ("omega_f", "rad/s"),
            ("x_s", "m"),
            ("v_s", "m/s"),
            ("z_I", "m.s"),
        ];
        let mut add = |k: Option<usize>, names: &[(&'static str, &'static str)]| {
            if let Some(k) = k {
                debug_assert_eq!(k, v.len());
                v.extend_from_slice(names);
            }
        };
        add(self.x_fg, &[("x_fG", "m"), ("v_fG", "m/s")]);
        add(self.coil, &[("i_c", "A")]);
        add(self.eddy, &[("T_m_lag", "N.m")]);
        add(self.hysteresis, &[("i_h", "A")]);
        add(self.delay, &[("z_d1", "A"), ("z_d2", "A")]);
        add(self.sensor, &[("x_m", "m"), ("v_m", "m/s")]);
        add(
            self.audit,
            &[("E_in", "J"), ("E_diss", "J"), ("E_modC", "J")],
        );
        v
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
        let mut set = |k: Option<usize>, v: &[f64]| {
            if let Some(k) = k {
                s[k..k + v.len()].copy_from_slice(v);
            }
        };
        set(self.x_fg, &[1e-7, 1e-3]);
        set(self.coil, &[1e-3]);
        set(self.eddy, &[1e-3]);
        set(self.hysteresis, &[1e-3]);
        set(self.delay, &[1e-3, 1e-3]);
        set(self.sensor, &[1e-5, 1e-2]);
        set(self.audit, &[1e-3, 1e-3, 1e-3]);
        s
    }
}
