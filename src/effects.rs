//! The catalogue of the effects the paper leaves out (`../shared/spec/effects.md`) that the
//! model can switch on: the one list that the state layout's switches, the FMU's
//! documentation and the diagnosis' candidates all follow.
//!
//! Each effect is off by default (its switching parameter's start value is 0, or the
//! ideal value), so the base model is exactly the paper's.

use crate::params::Parameters;
use crate::variables;

/// One extension of the base model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Effect {
    /// Short id, as the diagnosis and the reports name it.
    pub id: &'static str,
    /// What it is.
    pub description: &'static str,
    /// The parameter whose positive value switches the effect on.
    pub switch: &'static str,
    /// Every parameter of the effect (the switch first).
    pub parameters: &'static [&'static str],
    /// How many states it adds to the layout (0: terms only).
    pub states: usize,
    /// Its signature in measured data (`effects.md`).
    pub signature: &'static str,
}

/// Every effect of `effects.md` the model has, in the order their states are appended.
pub const EFFECTS: [Effect; 8] = [
    Effect {
        id: "flapper_mode",
        description: "flapper/armature translation mode (full eqs. 8-9, flapper mass)",
        switch: "m_f",
        parameters: &["m_f", "B_fG"],
        states: 2,
        signature: "resonance near the mode frequency, independent of amplitude",
    },
    Effect {
        id: "coil",
        description: "torque-motor coil inductance and current driver",
        switch: "L_c",
        parameters: &["L_c", "R_c", "K_b", "K_drv", "V_max"],
        states: 1,
        signature: "first-order current lag; the driver's voltage limit makes the lag grow with amplitude",
    },
    Effect {
        id: "eddy",
        description: "eddy-current lag of the torque",
        switch: "tau_m",
        parameters: &["tau_m"],
        states: 1,
        signature: "first-order lag independent of amplitude",
    },
    Effect {
        id: "hysteresis",
        description: "magnetic hysteresis of the torque motor (play operator)",
        switch: "w_h",
        parameters: &["w_h"],
        states: 1,
        signature: "gain loss and phase lag at low frequency too, largest at small amplitude",
    },
    Effect {
        id: "delay",
        description: "electronics delay of the current demand (2nd-order Pade)",
        switch: "tau_d",
        parameters: &["tau_d"],
        states: 2,
        signature: "phase lag linear in frequency, no gain change in open loop",
    },
    Effect {
        id: "sensor",
        description: "spool-position sensor filter (2nd order)",
        switch: "f_sensor",
        parameters: &["f_sensor", "zeta_sensor"],
        states: 2,
        signature: "phase lag rising with frequency in what the recording sees, possible closed-loop gain peak",
    },
    Effect {
        id: "friction",
        description: "Coulomb friction on the spool",
        switch: "F_c",
        parameters: &["F_c", "v_c"],
        states: 0,
        signature: "threshold and amplitude dependence at small command changes",
    },
    Effect {
        id: "air",
        description: "entrained air in the pilot chambers",
        switch: "air_fraction",
        parameters: &["air_fraction"],
        states: 0,
        signature: "softer pilot stage depending on supply pressure",
    },
];

/// The effect with this id.
pub fn effect(id: &str) -> Option<&'static Effect> {
    EFFECTS.iter().find(|e| e.id == id)
}

impl Effect {
    /// Whether the effect is on in `p` (its switch is positive).
    pub fn is_on(&self, p: &Parameters) -> bool {
        let vr = variables::by_name(self.switch)
            .expect("every switch is a parameter of modelDescription.xml")
            .vr;
        p.get_real(vr).is_some_and(|v| v > 0.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::valve::layout::{Layout, N_BASE};
    use crate::variables::Causality;

    #[test]
    fn every_parameter_of_every_effect_is_a_parameter_and_each_is_off_by_default() {
        for e in EFFECTS {
            assert_eq!(e.parameters[0], e.switch, "{}", e.id);
            for n in e.parameters {
                let v = variables::by_name(n).unwrap_or_else(|| panic!("{}: {n}", e.id));
                assert_eq!(v.causality, Causality::Parameter, "{n}");
            }
            assert!(!e.is_on(&Parameters::default()), "{} on by default", e.id);
        }
    }

    #[test]
    fn switching_an_effect_on_adds_exactly_its_states_to_the_layout() {
        let base = Layout::new(&Parameters::default(), false).n;
        assert_eq!(base, N_BASE);
        for e in EFFECTS {
            let mut p = Parameters::default();
            let vr = variables::by_name(e.switch).unwrap().vr;
            // A value inside the declared range, positive.
            let def = variables::by_name(e.switch).unwrap();
            let on = def
                .max
                .unwrap_or(1.0)
                .min(1e-3)
                .max(def.min.unwrap_or(0.0) + 1e-9);
            assert!(p.set_real(vr, on));
            assert!(e.is_on(&p));
            assert_eq!(Layout::new(&p, false).n, base + e.states, "{}", e.id);
        }
    }
}
