//! The model's variable table as the FMI layer sees it ([`fmi2::vars::Var`]).
#![forbid(unsafe_code)]

use fmi2::vars;
use cylinder::variables::{Causality, VarDef, VarType};

/// The FMI layer's view of a variable of the model's table.
pub fn var(d: &VarDef) -> vars::Var {
    use cylinder::variables::Variability as V;
    vars::Var {
        name: d.name,
        vr: d.vr,
        ty: match d.ty {
            VarType::Real => vars::VarType::Real,
            VarType::Integer => vars::VarType::Integer,
            VarType::Boolean => vars::VarType::Boolean,
        },
        causality: match d.causality {
            Causality::Input => vars::Causality::Input,
            Causality::Output => vars::Causality::Output,
            Causality::Parameter => vars::Causality::Parameter,
            Causality::CalculatedParameter => vars::Causality::CalculatedParameter,
            Causality::Local => vars::Causality::Local,
        },
        variability: match d.variability {
            V::Constant => vars::Variability::Constant,
            V::Fixed => vars::Variability::Fixed,
            V::Tunable => vars::Variability::Tunable,
            V::Discrete => vars::Variability::Discrete,
            V::Continuous => vars::Variability::Continuous,
        },
        min: d.min,
        max: d.max,
    }
}

