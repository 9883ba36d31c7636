//! The inputs of a co-simulation unit between communication points.
//!
//! A [`HeldInputs`] holds the values set at a communication point `t_c` and their rates
//! (zero: held). Between calls every input is `u(t) = u(t_c) + du (t - t_c)`, clamped into
//! its declared range (the variable table's `min`/`max`), as the FMI layer clamps a value
//! set out of range (a value set outside its range by a direct caller of the model is kept
//! as given and extrapolated unclamped, as before the core existed); [`HeldInputs::leaving_range`] is the one warning for
//! an extrapolation that leaves its range within a step. Setting the values resets the
//! rates (as fmi2SetReal does in FMI 2.0); setting the rates re-bases the values on the
//! inputs now. A saved [`HeldRecord`] is canonical (held inputs are timed at the model's
//! time, so equal states give equal records) and a restored one is validated against the
//! model's time (the FMI layer's codec checks each value against its declared range).

use md_types::{InputValues, VarDef};

use crate::error::ModelError;
use crate::ranges::{bounds, out_of_range};

/// What a model saves of its inputs: the values as set at `t`, their rates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HeldRecord<U> {
    pub values: U,
    pub rates: U,
    pub t: f64,
}

/// The inputs set at a communication point, held or extrapolated to first order, clamped
/// into their declared ranges.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HeldInputs<U> {
    values: U,
    rates: U,
    t: f64,
    table: &'static [VarDef],
    /// The declared ranges (unbounded sides infinite).
    declared_lo: U,
    declared_hi: U,
    /// What [`HeldInputs::at`] clamps into: the declared ranges, none for an input set
    /// outside its own.
    lo: U,
    hi: U,
}

fn bad(reason: String) -> ModelError {
    ModelError::BadState { reason }
}

/// Every value of `u` finite, else the first that is not, by name. Without allocating
/// while all are finite (a co-simulation step allocates nothing): `x - x` is zero exactly
/// for every finite `x` and NaN for NaN and the infinities.
fn finite<U: InputValues>(u: &U) -> Result<(), ModelError> {
    if u.extrapolated(u, -1.0) == U::ZERO {
        return Ok(());
    }
    match u.named().into_iter().find(|(_, v)| !v.is_finite()) {
        Some((name, value)) => Err(ModelError::NonFiniteInput { name, value }),
        None => Ok(()),
    }
}

impl<U: InputValues> HeldInputs<U> {
    /// `values` (finite, else refused by name) held from time `t`; `table` is the model's
    /// variable table, which declares each input's range.
    pub fn new(table: &'static [VarDef], values: U, t: f64) -> Result<Self, ModelError> {
        finite(&values)?;
        let (mut lo, mut hi) = (U::ZERO, U::ZERO);
        for (name, _) in values.named() {
            let (min, max) = table
                .iter()
                .find(|d| d.name == name)
                .map(bounds)
                .unwrap_or((f64::NEG_INFINITY, f64::INFINITY));
            lo.set(name, min);
            hi.set(name, max);
        }
        let mut held = HeldInputs {
            values,
            rates: U::ZERO,
            t,
            table,
            declared_lo: lo,
            declared_hi: hi,
            lo,
            hi,
        };
        held.rebase(values, t);
        Ok(held)
    }

    /// `values` at `t`, and the ranges their extrapolation is clamped into: the declared
    /// ones, none for an input set outside its declared range (only a direct caller of
    /// the model does that; the FMI layer clamps first). Without allocating when every
    /// value is within its range.
    fn rebase(&mut self, values: U, t: f64) {
        self.lo = self.declared_lo;
        self.hi = self.declared_hi;
        if values.clamped(&self.declared_lo, &self.declared_hi) != values {
            for (name, v) in values.named() {
                let (lo, hi) = (self.declared_lo.get(name), self.declared_hi.get(name));
                if lo.is_some_and(|lo| v < lo) || hi.is_some_and(|hi| v > hi) {
                    self.lo.set(name, f64::NEG_INFINITY);
                    self.hi.set(name, f64::INFINITY);
                }
            }
        }
        self.values = values;
        self.t = t;
    }

    /// Whether some input's extrapolation is clamped at `t` (its rate then does not act:
    /// an analytic `df/dt` from the rates does not hold there).
    pub fn is_clamped(&self, t: f64) -> bool {
        if self.is_held() {
            return false;
        }
        let u = self.values.extrapolated(&self.rates, t - self.t);
        u.clamped(&self.lo, &self.hi) != u
    }

    /// The values as set (at [`HeldInputs::time`]).
    pub fn values(&self) -> U {
        self.values
    }

    /// The rates in use (zero: held).
    pub fn rates(&self) -> U {
        self.rates
    }

    /// The communication point at which the values hold exactly.
    pub fn time(&self) -> f64 {
        self.t
    }

    /// Whether the inputs are held (no rate set): the equations then do not depend on time.
    pub fn is_held(&self) -> bool {
        self.rates == U::ZERO
    }

    /// The inputs at time `t`: the values (exactly, when held), else extrapolated with
    /// their rates and clamped into their declared ranges (not an input a direct caller
    /// set outside its range: that one is extrapolated as it is).
    pub fn at(&self, t: f64) -> U {
        if self.is_held() {
            self.values
        } else {
            self.values
                .extrapolated(&self.rates, t - self.t)
                .clamped(&self.lo, &self.hi)
        }
    }

    /// Sets the values at time `t` (finite, else refused by name and nothing changes) and
    /// resets the rates. True if the inputs the model sees changed (the integrator then
    /// restarts).
    pub fn set(&mut self, values: U, t: f64) -> Result<bool, ModelError> {
        finite(&values)?;
        let changed = values != self.at(t) || !self.is_held();
        self.rebase(values, t);
        self.rates = U::ZERO;
        Ok(changed)
    }

    /// Sets the rates from time `t` on (finite, else refused by name and nothing changes):
    /// the values are re-based on the inputs at `t`. True if anything changed.
    pub fn set_rates(&mut self, rates: &U, t: f64) -> Result<bool, ModelError> {
        finite(rates)?;
        let now = self.at(t);
        if *rates == self.rates && now == self.values {
            return Ok(false);
        }
        self.rebase(now, t);
        self.rates = *rates;
        Ok(true)
    }

    /// Moves the communication point to `t` keeping values and rates (a model initialized
    /// at `t` starts its extrapolation there).
    pub fn restart_at(&mut self, t: f64) {
        self.t = t;
    }

    /// The sentence for every input whose extrapolation is inside its declared range at
    /// `t0` and outside at `t1` (so clamped from within the step on), if any: the one
    /// warning for leaving the range (the extrapolation is linear, so it leaves at most
    /// once).
    pub fn leaving_range(&self, t0: f64, t1: f64) -> Option<String> {
        if self.is_held() {
            return None;
        }
        let (u0, u1) = (
            self.values.extrapolated(&self.rates, t0 - self.t),
            self.values.extrapolated(&self.rates, t1 - self.t),
        );
        let said: Vec<String> = u1
            .named()
            .into_iter()
            .filter_map(|(name, end)| {
                let def = self.table.iter().find(|d| d.name == name)?;
                let start = u0.get(name)?;
                out_of_range(def, start).is_none().then_some(())?;
                let why = out_of_range(def, end)?;
                let (min, max) = bounds(def);
                Some(format!(
                    "extrapolated with its derivative, {why} at t = {t1} s: clamped to {:e}",
                    end.clamp(min, max)
                ))
            })
            .collect();
        (!said.is_empty()).then(|| format!("input outside its declared range: {}", said.join("; ")))
    }

    /// The canonical record at the model's time `t_model`: held inputs are timed at it.
    pub fn save(&self, t_model: f64) -> HeldRecord<U> {
        HeldRecord {
            values: self.values,
            rates: self.rates,
            t: if self.is_held() { t_model } else { self.t },
        }
    }

    /// The inputs of a record, validated as a saved one is: values and rates finite, the
    /// time finite and not after the model's time `t_model`, and equal to it when the
    /// inputs are held (as [`HeldInputs::save`] writes them).
    pub fn restore(
        table: &'static [VarDef],
        rec: &HeldRecord<U>,
        t_model: f64,
    ) -> Result<Self, ModelError> {
        let mut held = HeldInputs::new(table, rec.values, rec.t)?;
        finite(&rec.rates)?;
        if !(rec.t.is_finite() && rec.t <= t_model) {
            return Err(bad(format!(
                "t_inputs = {} s (the inputs' time) is not finite or after the model's time {t_model} s",
                rec.t
            )));
        }
        if rec.rates == U::ZERO && rec.t != t_model {
            return Err(bad(format!(
                "t_inputs = {} s with the inputs held: a saved state records the model's time {t_model} s",
                rec.t
            )));
        }
        held.rates = rec.rates;
        Ok(held)
    }

    /// The inputs of a record of a model that holds its inputs (it declares no input
    /// interpolation, `canInterpolateInputs = false`): validated as
    /// [`HeldInputs::restore`] does, and every rate zero (no call sequence of such a model
    /// sets one; a rate in its record is refused by name).
    pub fn restore_held(
        table: &'static [VarDef],
        rec: &HeldRecord<U>,
        t_model: f64,
    ) -> Result<Self, ModelError> {
        if rec.rates != U::ZERO {
            if let Some((name, v)) = rec.rates.named().into_iter().find(|(_, v)| *v != 0.0) {
                return Err(bad(format!(
                    "d{name}/dt = {v:e}: this model holds its inputs over a step (no input derivatives), a saved state has every rate zero"
                )));
            }
        }
        Self::restore(table, rec, t_model)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use md_types::{Causality, VarType, Variability};

    /// Two inputs by hand (the trait's default extrapolation and clamping): `a` in
    /// [0, 10], `b` unbounded.
    #[derive(Debug, Clone, Copy, PartialEq, Default)]
    struct Two {
        a: f64,
        b: f64,
    }
    impl InputValues for Two {
        const COUNT: usize = 2;
        const ZERO: Self = Two { a: 0.0, b: 0.0 };
        fn get(&self, name: &str) -> Option<f64> {
            match name {
                "a" => Some(self.a),
                "b" => Some(self.b),
                _ => None,
            }
        }
        fn set(&mut self, name: &str, value: f64) -> bool {
            match name {
                "a" => self.a = value,
                "b" => self.b = value,
                _ => return false,
            }
            true
        }
        fn named(&self) -> Vec<(&'static str, f64)> {
            vec![("a", self.a), ("b", self.b)]
        }
    }
    const fn input(name: &'static str, vr: u32, min: Option<f64>, max: Option<f64>) -> VarDef {
        VarDef {
            index: vr as usize,
            name,
            vr,
            ty: VarType::Real,
            causality: Causality::Input,
            variability: Variability::Continuous,
            initial: None,
            unit: None,
            display_unit: None,
            start: None,
            min,
            max,
            description: "",
        }
    }
    static TABLE: [VarDef; 2] = [
        input("a", 1, Some(0.0), Some(10.0)),
        input("b", 2, None, None),
    ];

    fn held(a: f64, b: f64, t: f64) -> HeldInputs<Two> {
        HeldInputs::new(&TABLE, Two { a, b }, t).unwrap()
    }

    #[test]
    fn held_values_are_exact_and_the_extrapolation_is_first_order_from_the_set_time() {
        let mut h = held(2.0, -1.0, 1.0);
        assert!(h.is_held());
        assert_eq!(h.at(123.0), Two { a: 2.0, b: -1.0 });
        assert!(h.set_rates(&Two { a: 3.0, b: -0.5 }, 1.0).unwrap());
        // By hand: a = 2 + 3 (1.5 - 1) = 3.5, b = -1 - 0.5 (1.5 - 1) = -1.25.
        assert_eq!(h.at(1.5), Two { a: 3.5, b: -1.25 });
        // Re-basing at t = 2 (a = 5, b = -1.5) with new rates: a = 5 - 1 (3 - 2) = 4.
        assert!(h.set_rates(&Two { a: -1.0, b: 0.0 }, 2.0).unwrap());
        assert_eq!((h.values(), h.time()), (Two { a: 5.0, b: -1.5 }, 2.0));
        assert_eq!(h.at(3.0), Two { a: 4.0, b: -1.5 });
        // The same rates again at the same point: nothing changes.
        assert!(!h.set_rates(&Two { a: -1.0, b: 0.0 }, 2.0).unwrap());
        // Setting the values resets the rates (fmi2SetReal).
        assert!(h.set(Two { a: 1.0, b: 1.0 }, 2.5).unwrap());
        assert!(h.is_held() && h.at(9.0) == Two { a: 1.0, b: 1.0 });
        assert!(!h.set(Two { a: 1.0, b: 1.0 }, 3.0).unwrap());
    }

    #[test]
    fn the_extrapolation_is_clamped_into_the_declared_range_with_one_warning() {
        let mut h = held(8.0, 0.0, 0.0);
        h.set_rates(&Two { a: 1.0, b: 1e300 }, 0.0).unwrap();
        // a reaches its max 10 at t = 2 and stays there; b has no range.
        assert_eq!(h.at(1.0).a, 9.0);
        assert_eq!(h.at(5.0), Two { a: 10.0, b: 5e300 });
        let w = h
            .leaving_range(1.0, 3.0)
            .expect("a leaves [0, 10] within the step");
        assert!(
            w.contains("a (value reference 1)") && w.contains("clamped to 1e1"),
            "{w}"
        );
        assert!(!w.contains("b (value"), "{w}");
        // Once outside, the later steps say nothing more; before it leaves, nothing.
        assert_eq!(h.leaving_range(3.0, 4.0), None);
        assert_eq!(h.leaving_range(0.0, 1.5), None);
        assert!(!h.is_clamped(1.5) && h.is_clamped(2.5));
        // Downwards to the min 0.
        h.set_rates(&Two { a: -100.0, b: 0.0 }, 1.0).unwrap();
        assert_eq!(h.at(2.0).a, 0.0);
    }

    #[test]
    fn a_value_set_outside_its_range_is_kept_and_extrapolated_unclamped() {
        // A direct caller's 12 (above the max 10): held exactly, extrapolated as given.
        let mut h = held(12.0, 0.0, 0.0);
        assert_eq!(h.at(1.0).a, 12.0);
        h.set_rates(&Two { a: 1.0, b: 0.0 }, 0.0).unwrap();
        assert_eq!(h.at(1.0).a, 13.0);
        h.set_rates(&Two { a: -5.0, b: 0.0 }, 0.0).unwrap();
        assert_eq!(h.at(2.0).a, 2.0);
        // Set back inside its range, it is clamped again.
        h.set(Two { a: 9.0, b: 0.0 }, 2.0).unwrap();
        h.set_rates(&Two { a: 1.0, b: 0.0 }, 2.0).unwrap();
        assert_eq!(h.at(4.0).a, 10.0);
    }

    #[test]
    fn non_finite_values_and_rates_are_refused_by_name_and_nothing_changes() {
        let mut h = held(1.0, 1.0, 0.0);
        let before = h;
        let e = h
            .set(
                Two {
                    a: f64::NAN,
                    b: 0.0,
                },
                1.0,
            )
            .unwrap_err();
        assert!(matches!(e, ModelError::NonFiniteInput { name: "a", value } if value.is_nan()));
        let e = h
            .set_rates(
                &Two {
                    a: 0.0,
                    b: f64::INFINITY,
                },
                1.0,
            )
            .unwrap_err();
        assert!(e.to_string().contains("input b is not finite"), "{e}");
        assert_eq!(h, before);
        assert!(HeldInputs::new(
            &TABLE,
            Two {
                a: f64::NAN,
                b: 0.0
            },
            0.0
        )
        .is_err());
    }

    #[test]
    fn a_saved_record_is_canonical_and_restores_exactly() {
        let mut h = held(1.0, 2.0, 0.5);
        // Held: recorded at the model's time whatever the time they were set.
        assert_eq!(h.save(0.75).t, 0.75);
        h.set_rates(&Two { a: 1.0, b: 0.0 }, 0.6).unwrap();
        let rec = h.save(0.8);
        assert_eq!(rec.t, 0.6);
        let back = HeldInputs::restore(&TABLE, &rec, 0.8).unwrap();
        assert_eq!(back, h);
        assert_eq!(back.at(0.9), h.at(0.9));
    }

    #[test]
    fn a_record_whose_inputs_time_is_inconsistent_with_the_state_is_refused() {
        let rec = |t: f64, rate: f64| HeldRecord {
            values: Two { a: 1.0, b: 0.0 },
            rates: Two { a: rate, b: 0.0 },
            t,
        };
        let err = |r: HeldRecord<Two>| {
            HeldInputs::restore(&TABLE, &r, 1.0)
                .unwrap_err()
                .to_string()
        };
        // Timed after the state.
        assert!(err(rec(1.5, 1.0)).contains("after the model's time 1 s"));
        // Held, but not timed at the state's time (no save writes that).
        assert!(err(rec(0.5, 0.0)).contains("with the inputs held"));
        assert!(err(rec(f64::NAN, 1.0)).contains("not finite"));
        assert!(err(HeldRecord {
            rates: Two {
                a: f64::NAN,
                b: 0.0
            },
            ..rec(0.5, 1.0)
        })
        .contains("input a is not finite"));
        assert!(HeldInputs::restore(&TABLE, &rec(1.0, 0.0), 1.0).is_ok());
        assert!(HeldInputs::restore(&TABLE, &rec(0.5, 2.0), 1.0).is_ok());
    }

    #[test]
    fn a_model_that_holds_its_inputs_refuses_a_record_with_a_rate_by_name() {
        let rec = |rate: f64, t: f64| HeldRecord {
            values: Two { a: 1.0, b: 2.0 },
            rates: Two { a: 0.0, b: rate },
            t,
        };
        let e = HeldInputs::restore_held(&TABLE, &rec(0.5, 0.5), 1.0)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("db/dt = 5e-1") && e.contains("holds its inputs"),
            "{e}"
        );
        // Held records pass as restore passes them; the time check still applies.
        let back = HeldInputs::restore_held(&TABLE, &rec(0.0, 1.0), 1.0).unwrap();
        assert_eq!(
            (back.at(7.0), back.is_held()),
            (Two { a: 1.0, b: 2.0 }, true)
        );
        assert!(HeldInputs::restore_held(&TABLE, &rec(0.0, 0.5), 1.0).is_err());
    }
}
