//! Model Exchange: the valve's equations as an ODE for the importer's own integrator.
//!
//! FMI 2.0 Model Exchange needs a fixed number of continuous states, declared in the
//! model description; the valve's state vector ([`super::layout`]) has the seven base
//! states and the states of the effects switched on by their parameters. The FMU therefore
//! declares the **full set** ([`N_FULL`] = 16: the base model, the full flapper model's
//! translation, the coil, the eddy-current lag, the hysteresis operator, the Pade delay and
//! the position sensor, in the layout's order; the energy audit's quadratures are not
//! offered) and maps it onto the active layout: a state of an effect that is off does not
//! enter the equations, its derivative is zero, so it stays at its initial value 0 under
//! any integrator, and a value set for it is ignored.
//!
//! Event indicators ([`N_INDICATORS`] = 6), each positive away from its switch and zero
//! on it, only where a law switches non-smoothly: the spool's two end stops
//! (`x_s_stop - x_s`, `x_s + x_s_stop`: the stop's penalty spring starts there), the
//! flapper at the two nozzles (`x_f0 + x_f`, `x_f0 - x_f`: the curtain gap closes and the
//! contact starts), and the electronics' current limit (`i_max - i_dem`, `i_max + i_dem`
//! with the unsaturated PI demand; in direct-current drive there is no limit and both are
//! the constant `i_max`). The other laws are smooth by construction and have none: the
//! orifices' `sqrt±` is regularized, the laminar/turbulent and overlap laws are C1,
//! Coulomb friction is `tanh`, the chamber law's vapour floor is smooth. The
//! indicators are for step control only: no law has a discrete state, so an event changes
//! nothing (fmi2NewDiscreteStates reports no change) and the right-hand side is
//! continuous across each switch (its derivative is not).

use super::electronics::U_FULL_SCALE;
use super::layout::{Layout, N_BASE};
use super::{Inputs, Servovalve};
use crate::params::DriveMode;
use crate::solver::N_MAX;

/// The number of continuous states declared for Model Exchange.
pub const N_FULL: usize = 16;
/// The number of event indicators.
pub const N_INDICATORS: usize = 6;

/// The layout with every optional state present (not the energy audit): the order of the
/// Model Exchange state vector.
pub fn full_layout() -> Layout {
    Layout {
        n: N_FULL,
        x_fg: Some(7),
        coil: Some(9),
        eddy: Some(10),
        hysteresis: Some(11),
        delay: Some(12),
        sensor: Some(14),
        audit: None,
    }
}

/// `(full index, active index)` of every active state of `l`.
pub fn slots(l: &Layout) -> Vec<(usize, usize)> {
    let f = full_layout();
    let mut v: Vec<(usize, usize)> = (0..N_BASE).map(|k| (k, k)).collect();
    for (full, active, len) in [
        (f.x_fg, l.x_fg, 2),
        (f.coil, l.coil, 1),
        (f.eddy, l.eddy, 1),
        (f.hysteresis, l.hysteresis, 1),
        (f.delay, l.delay, 2),
        (f.sensor, l.sensor, 2),
    ] {
        if let (Some(fk), Some(ak)) = (full, active) {
            v.extend((0..len).map(|j| (fk + j, ak + j)));
        }
    }
    v
}

impl Servovalve {
    /// Sets the time (Model Exchange: the importer's integrator moves it); the inputs are
    /// held at their values as set.
    pub fn set_time(&mut self, t: f64) {
        self.t = t;
        self.held.restart_at(t);
    }

    /// The full Model Exchange state vector (the states of effects that are off: 0).
    pub fn full_state(&self) -> [f64; N_FULL] {
        let mut x = [0.0; N_FULL];
        for (f, a) in slots(&self.asm.layout) {
            x[f] = self.x[a];
        }
        x
    }

    /// Sets the states from the full vector (the entries of effects that are off are
    /// ignored). The caller checks finiteness and physics.
    pub fn set_full_state(&mut self, x: &[f64]) {
        for (f, a) in slots(&self.asm.layout) {
            self.x[a] = x[f];
        }
    }

    /// The full vector's time derivatives at the current time, state and inputs.
    pub fn full_derivatives(&self) -> [f64; N_FULL] {
        let n = self.asm.layout.n;
        let mut d = [0.0; N_MAX];
        let e = self.asm.evaluate(&self.inputs_now(), &self.x);
        self.asm.derivatives(&e, &mut d[..n]);
        let mut out = [0.0; N_FULL];
        for (f, a) in slots(&self.asm.layout) {
            out[f] = d[a];
        }
        out
    }

    /// `(df/dx) dx + (df/du) du` for the full vector at the current point, from the
    /// analytic Jacobian ([`super::equations::Assembly::jacobian`]: the state Jacobian,
    /// and the input direction in its time slot).
    pub fn full_derivative_derivative(&self, dx: &[f64], du: &Inputs) -> [f64; N_FULL] {
        let n = self.asm.layout.n;
        let map = slots(&self.asm.layout);
        let mut xa = [0.0; N_MAX];
        for &(f, a) in &map {
            xa[a] = dx[f];
        }
        let mut jac = [[0.0; N_MAX]; N_MAX];
        let mut f_t = [0.0; N_MAX];
        self.asm
            .jacobian(&self.inputs_now(), du, &self.x[..n], &mut jac, &mut f_t);
        let mut out = [0.0; N_FULL];
        for &(f, a) in &map {
            out[f] = f_t[a] + (0..n).map(|j| jac[a][j] * xa[j]).sum::<f64>();
        }
        out
    }

    /// The event indicators (see the module documentation).
    pub fn event_indicators(&self) -> [f64; N_INDICATORS] {
        let p = &self.asm.p;
        let e = self.evaluate();
        let i_dem = match self.asm.d.drive {
            DriveMode::Command => {
                let x_ref = p.x_s_max * self.inputs_now().u_cmd / U_FULL_SCALE;
                p.K_p * (x_ref - e.x_s_meas) + p.K_I * self.x[super::layout::Z_I]
            }
            DriveMode::Current => 0.0,
        };
        let x_s = self.x[super::layout::X_S];
        [
            p.x_s_stop - x_s,
            x_s + p.x_s_stop,
            p.x_f0 + e.x_f,
            p.x_f0 - e.x_f,
            p.i_max - i_dem,
            p.i_max + i_dem,
        ]
    }

    /// The nominal value of each full state (the solver's state scales).
    pub fn full_nominals() -> [f64; N_FULL] {
        let s = full_layout().scales();
        let mut out = [0.0; N_FULL];
        out.copy_from_slice(&s[..N_FULL]);
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::Parameters;
    use crate::variables::VARIABLES;

    #[test]
    fn the_full_layout_is_every_optional_state_in_order() {
        let p = Parameters {
            m_f: 1e-4,
            L_c: 1e-2,
            tau_m: 1e-4,
            w_h: 1e-3,
            tau_d: 1e-4,
            f_sensor: 2000.0,
            ..Default::default()
        };
        assert_eq!(Layout::new(&p, false), full_layout());
        let all = slots(&full_layout());
        assert_eq!(all, (0..N_FULL).map(|k| (k, k)).collect::<Vec<_>>());
        assert_eq!(
            slots(&Layout::new(&Parameters::default(), false)).len(),
            N_BASE
        );
    }

    /// The XML's states (the one source the FMI layer reads) are the layout's, by name,
    /// unit and nominal value, in order.
    #[test]
    fn the_xml_declares_the_full_layout() {
        let names = full_layout().state_names();
        let nominals = Servovalve::full_nominals();
        let states: Vec<_> = VARIABLES
            .iter()
            .filter(|v| v.name.starts_with("state."))
            .collect();
        assert_eq!(states.len(), N_FULL);
        for (k, v) in states.iter().enumerate() {
            assert_eq!(v.name, format!("state.{}", names[k].0));
            assert_eq!(v.unit, Some(names[k].1), "{}", v.name);
        }
        let me = <crate::variables::Table as md_types::VariableTable>::MODEL_EXCHANGE.unwrap();
        assert_eq!(me.states.len(), N_FULL);
        assert_eq!(me.event_indicators, N_INDICATORS);
        for (k, s) in me.states.iter().enumerate() {
            assert_eq!(s.name, format!("state.{}", names[k].0));
            assert_eq!(s.nominal, nominals[k], "{}", s.name);
        }
    }
}
