//! Values against the ranges their variable table declares (md-types' [`VarDef`] rows,
//! which every model's generated table has).

use md_types::{Causality, ParameterValues, VarDef, VarType};

use crate::error::ParamError;

/// The declared `[min, max]` of `def` (unbounded sides infinite).
pub fn bounds(def: &VarDef) -> (f64, f64) {
    (
        def.min.unwrap_or(f64::NEG_INFINITY),
        def.max.unwrap_or(f64::INFINITY),
    )
}

/// If `x` is outside `def`'s declared range, the sentence saying so.
pub fn out_of_range(def: &VarDef, x: f64) -> Option<String> {
    let (min, max) = bounds(def);
    (x < min || x > max).then(|| {
        format!(
            "{} (value reference {}) = {x:e} is outside its declared range [{min:e}, {max:e}]",
            def.name, def.vr
        )
    })
}

/// The Real or Integer parameters of `table`, in XML order.
pub fn parameters(table: &[VarDef]) -> impl Iterator<Item = &VarDef> {
    table
        .iter()
        .filter(|d| d.causality == Causality::Parameter && d.ty != VarType::Boolean)
}

/// Every parameter of `p` finite and within its declared range in `table` (the first one
/// that is not, by name).
pub fn check_parameters<P: ParameterValues>(p: &P, table: &[VarDef]) -> Result<(), ParamError> {
    for (vr, value) in p.values() {
        let def = parameters(table)
            .find(|d| d.vr == vr)
            .expect("every parameter is in the variable table");
        let (min, max) = bounds(def);
        if !value.is_finite() || value < min || value > max {
            return Err(ParamError::OutOfRange {
                name: def.name,
                value,
                min,
                max,
            });
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use md_types::Variability;

    #[derive(Debug, Clone, Copy, PartialEq, Default)]
    struct P {
        k: f64,
        n: i32,
    }
    impl ParameterValues for P {
        fn get_real(&self, vr: u32) -> Option<f64> {
            (vr == 1).then_some(self.k)
        }
        fn set_real(&mut self, vr: u32, v: f64) -> bool {
            (vr == 1).then(|| self.k = v).is_some()
        }
        fn get_integer(&self, vr: u32) -> Option<i32> {
            (vr == 2).then_some(self.n)
        }
        fn set_integer(&mut self, vr: u32, v: i32) -> bool {
            (vr == 2).then(|| self.n = v).is_some()
        }
        fn values(&self) -> Vec<(u32, f64)> {
            vec![(1, self.k), (2, self.n as f64)]
        }
    }
    const fn param(name: &'static str, vr: u32, ty: VarType, min: f64, max: f64) -> VarDef {
        VarDef {
            index: vr as usize,
            name,
            vr,
            ty,
            causality: Causality::Parameter,
            variability: Variability::Fixed,
            initial: None,
            unit: None,
            display_unit: None,
            start: None,
            min: Some(min),
            max: Some(max),
            description: "",
        }
    }
    static TABLE: [VarDef; 2] = [
        param("k", 1, VarType::Real, 1e-3, 1e3),
        param("n", 2, VarType::Integer, 0.0, 2.0),
    ];

    #[test]
    fn each_parameter_against_its_declared_range_by_name() {
        assert_eq!(check_parameters(&P { k: 1.0, n: 2 }, &TABLE), Ok(()));
        // The declared ends are inside.
        assert_eq!(check_parameters(&P { k: 1e3, n: 0 }, &TABLE), Ok(()));
        let e = check_parameters(&P { k: 1e4, n: 0 }, &TABLE).unwrap_err();
        assert_eq!(
            e,
            ParamError::OutOfRange {
                name: "k",
                value: 1e4,
                min: 1e-3,
                max: 1e3
            }
        );
        assert!(e.to_string().contains("k = 1e4"), "{e}");
        let e = check_parameters(&P { k: 1.0, n: 3 }, &TABLE).unwrap_err();
        assert!(
            matches!(e, ParamError::OutOfRange { name: "n", .. }),
            "{e:?}"
        );
        let e = check_parameters(&P { k: f64::NAN, n: 0 }, &TABLE).unwrap_err();
        assert!(
            matches!(e, ParamError::OutOfRange { name: "k", .. }),
            "{e:?}"
        );
        let why = out_of_range(&TABLE[0], -1.0).unwrap();
        assert!(
            why.contains("value reference 1") && why.contains("[1e-3, 1e3]"),
            "{why}"
        );
    }
}
