//! md-types: the row types of a model's variable table, as modelDescription.xml defines
//! them. Each model crate's `build.rs` (through md-codegen) writes its `VARIABLES` table
//! in these types; the FMI layer (crate fmi2) applies the standard's per-variable rules to
//! them directly. They carry no behaviour.
#![forbid(unsafe_code)]

/// Data type of a variable.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum VarType {
    Real,
    Integer,
    Boolean,
}

/// FMI 2.0 causality.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Causality {
    Input,
    Output,
    Parameter,
    CalculatedParameter,
    Local,
}

/// FMI 2.0 variability.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Variability {
    Constant,
    Fixed,
    Tunable,
    Discrete,
    Continuous,
}

/// One row of the variable table.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VarDef {
    /// 1-based position in the XML (the index ModelStructure refers to).
    pub index: usize,
    pub name: &'static str,
    pub vr: u32,
    pub ty: VarType,
    pub causality: Causality,
    pub variability: Variability,
    pub initial: Option<&'static str>,
    pub unit: Option<&'static str>,
    pub display_unit: Option<&'static str>,
    pub start: Option<f64>,
    pub min: Option<f64>,
    pub max: Option<f64>,
    pub description: &'static str,
}
