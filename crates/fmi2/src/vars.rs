//! The per-variable rules of the call table (its footnotes): which variable may be set in
//! which state, which values are acceptable. They read each FMU's own variable table,
//! whose rows ([`VarDef`], crate md-types) every model crate generates.

use crate::slave::FmiError;
use crate::state_machine::State;

pub use md_types::{Causality, VarDef, VarType, Variability};

/// Whether `v` may be set in `state` (the call table's footnote (b)): inputs always (the
/// table has already refused the states where nothing may be set), parameters before the
/// end of initialization, afterwards only tunable ones; never outputs, calculated
/// parameters or locals.
pub fn check_settable(v: &VarDef, state: State) -> Result<(), FmiError> {
    let (name, r) = (v.name, v.vr);
    let refuse = |what: &str| Err(FmiError(format!("{name} (value reference {r}) {what}")));
    match v.causality {
        Causality::Input => Ok(()),
        Causality::Parameter => match state {
            State::Instantiated | State::InitializationMode => Ok(()),
            State::ContinuousTimeMode => refuse(
                "is a parameter: in Continuous-Time Mode only inputs can be set (tunable parameters in Event Mode)",
            ),
            _ if v.variability == Variability::Tunable => Ok(()),
            _ => refuse(&format!(
                "is a fixed parameter: it cannot be set after initialization (state {})",
                state.name()
            )),
        },
        Causality::Output => refuse("is an output: it cannot be set"),
        Causality::CalculatedParameter => refuse("is a calculated parameter: it cannot be set"),
        Causality::Local => refuse("is a local variable: it cannot be set"),
    }
}

/// A Real value for `v`: finite always, and within [min, max] for a parameter (an error
/// that names the range; nothing is stored). Inputs outside their range are the FMU's
/// policy (see [`out_of_range`]).
pub fn check_real(v: &VarDef, x: f64) -> Result<(), FmiError> {
    let (name, r) = (v.name, v.vr);
    if !x.is_finite() {
        return Err(FmiError(format!(
            "{name} (value reference {r}) = {x} is not finite; the value was not stored"
        )));
    }
    if v.causality == Causality::Parameter {
        if let Some(why) = out_of_range(v, x) {
            return Err(FmiError(format!(
                "parameter {why}; the value was not stored"
            )));
        }
    }
    Ok(())
}

/// An Integer value for `v`, checked against its declared range as [`check_real`] does, at
/// once (not only when initialization ends).
pub fn check_integer(v: &VarDef, x: i32) -> Result<(), FmiError> {
    match out_of_range(v, x as f64) {
        Some(why) => Err(FmiError(format!("{why}; the value was not stored"))),
        None => Ok(()),
    }
}

/// If `x` is outside `v`'s declared [min, max], the sentence saying so.
pub fn out_of_range(v: &VarDef, x: f64) -> Option<String> {
    let (min, max) = (
        v.min.unwrap_or(f64::NEG_INFINITY),
        v.max.unwrap_or(f64::INFINITY),
    );
    (x < min || x > max).then(|| {
        format!(
            "{} (value reference {}) = {x:e} is outside its declared range [{min:e}, {max:e}]",
            v.name, v.vr
        )
    })
}

/// The error for a value reference that is not a variable of type `ty`: it names the
/// variable's real type if `vr` belongs to another type.
pub fn not_of_type<'a>(table: impl IntoIterator<Item = &'a VarDef>, ty: &str, vr: u32) -> FmiError {
    match table.into_iter().find(|v| v.vr == vr) {
        Some(other) => FmiError(format!(
            "value reference {vr} ({}) is of type {:?}, not {ty}",
            other.name, other.ty
        )),
        None => FmiError(format!(
            "value reference {vr} is not a {ty} variable of this FMU"
        )),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn var(causality: Causality, variability: Variability) -> VarDef {
        VarDef {
            index: 1,
            name: "x",
            vr: 7,
            ty: VarType::Real,
            causality,
            variability,
            initial: None,
            unit: None,
            display_unit: None,
            start: None,
            min: Some(0.0),
            max: Some(1.0),
            description: "",
        }
    }

    #[test]
    fn fixed_parameters_are_settable_only_before_the_end_of_initialization() {
        let p = var(Causality::Parameter, Variability::Fixed);
        assert!(check_settable(&p, State::Instantiated).is_ok());
        assert!(check_settable(&p, State::InitializationMode).is_ok());
        let e = check_settable(&p, State::StepComplete).unwrap_err();
        assert!(
            e.0.contains("fixed parameter") && e.0.contains("StepComplete"),
            "{e:?}"
        );
        let t = var(Causality::Parameter, Variability::Tunable);
        assert!(check_settable(&t, State::StepComplete).is_ok());
        for c in [
            Causality::Output,
            Causality::CalculatedParameter,
            Causality::Local,
        ] {
            assert!(check_settable(&var(c, Variability::Continuous), State::Instantiated).is_err());
        }
    }

    #[test]
    fn values_are_checked_against_finiteness_and_the_declared_range() {
        let p = var(Causality::Parameter, Variability::Fixed);
        assert!(check_real(&p, 0.5).is_ok());
        assert!(check_real(&p, f64::NAN)
            .unwrap_err()
            .0
            .contains("not finite"));
        assert!(check_real(&p, 2.0).unwrap_err().0.contains("[0e0, 1e0]"));
        let i = var(Causality::Input, Variability::Continuous);
        assert!(check_real(&i, 2.0).is_ok(), "inputs: the FMU's own policy");
        assert!(out_of_range(&i, 2.0).is_some());
        assert!(check_integer(&p, 2).is_err() && check_integer(&p, 1).is_ok());
    }
}
