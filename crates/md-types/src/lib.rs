//! md-types: the row types of a model's variable table, as modelDescription.xml defines
//! them, and the traits through which the FMI layer reads a model's generated values.
//! Each model crate's `build.rs` (through md-codegen) writes its `VARIABLES` table in
//! these types, and implements the traits for its generated `Parameters`, `Inputs`,
//! `Outputs` and `Table`; the FMI layer (crate fmi2) applies the standard's per-variable
//! rules to them directly. They carry no behaviour of their own: the generated code is
//! the model's, the rules are fmi2's.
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

/// What the model description's `<CoSimulation>` element declares that the FMI layer acts
/// on (a capability declared `false` is refused at the call with a message naming it).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Capabilities {
    /// `canInterpolateInputs`: fmi2SetRealInputDerivatives (order 1) is accepted.
    pub can_interpolate_inputs: bool,
    /// `providesDirectionalDerivative`: fmi2GetDirectionalDerivative is accepted.
    pub provides_directional_derivative: bool,
}

/// One continuous-time state of a Model Exchange description: the state variable and its
/// derivative (the XML's `derivative` attribute), in the order of ModelStructure/Derivatives
/// (the order of the state vector of fmi2GetContinuousStates).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContinuousState {
    pub name: &'static str,
    /// Value reference of the state variable.
    pub vr: u32,
    /// Value reference of its derivative.
    pub der_vr: u32,
    /// The nominal value (the state variable's `nominal` attribute; 1 when absent).
    pub nominal: f64,
}

/// What `<ModelExchange>` declares: the continuous states, the number of event indicators
/// (`numberOfEventIndicators`) and `providesDirectionalDerivative`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ModelExchange {
    pub states: &'static [ContinuousState],
    pub event_indicators: usize,
    pub provides_directional_derivative: bool,
}

/// A model's parameters, by value reference (md-codegen implements it for the generated
/// `Parameters`, one field per parameter of the XML).
pub trait ParameterValues: Copy + PartialEq + Default + std::fmt::Debug {
    /// The Real parameter with value reference `vr`, if there is one.
    fn get_real(&self, vr: u32) -> Option<f64>;
    /// Sets the Real parameter `vr`; false if there is none.
    fn set_real(&mut self, vr: u32, value: f64) -> bool;
    /// The Integer parameter with value reference `vr`, if there is one.
    fn get_integer(&self, vr: u32) -> Option<i32>;
    /// Sets the Integer parameter `vr`; false if there is none.
    fn set_integer(&mut self, vr: u32, value: i32) -> bool;
    /// Every parameter as (value reference, value as f64), in XML order.
    fn values(&self) -> Vec<(u32, f64)>;
}

/// A model's inputs, by name (md-codegen implements it for the generated `Inputs`, one
/// Real field per input of the XML; the same type carries input derivatives).
pub trait InputValues: Copy + PartialEq + Default + std::fmt::Debug {
    /// The number of inputs.
    const COUNT: usize;
    /// Every input zero (as input derivatives: none).
    const ZERO: Self;
    /// The input called `name`.
    fn get(&self, name: &str) -> Option<f64>;
    /// Sets the input called `name`; false if there is none.
    fn set(&mut self, name: &str, value: f64) -> bool;
    /// The inputs with their XML names, in XML order.
    fn named(&self) -> Vec<(&'static str, f64)>;
    /// `self + rate * dt`, input by input: first-order extrapolation (md-codegen generates
    /// it without allocation; the default goes through [`InputValues::named`]).
    fn extrapolated(&self, rate: &Self, dt: f64) -> Self {
        let mut u = *self;
        for ((name, v), (_, r)) in self.named().into_iter().zip(rate.named()) {
            u.set(name, v + r * dt);
        }
        u
    }
    /// Each input clamped into `[lo, hi]` (the same input of each; md-codegen generates it
    /// without allocation).
    fn clamped(&self, lo: &Self, hi: &Self) -> Self {
        let mut u = *self;
        for (((name, v), (_, l)), (_, h)) in
            self.named().into_iter().zip(lo.named()).zip(hi.named())
        {
            u.set(name, v.max(l).min(h));
        }
        u
    }
}

/// A model's outputs, by value reference (md-codegen implements it for the generated
/// `Outputs`).
pub trait OutputValues: Copy {
    /// The Real output with value reference `vr`.
    fn real(&self, vr: u32) -> Option<f64>;
    /// The Boolean output with value reference `vr`.
    fn boolean(&self, vr: u32) -> Option<bool>;
}

/// One model description as a type: its identity, its table, its capabilities and the
/// generated value types (md-codegen writes `pub struct Table;` and this implementation).
pub trait VariableTable {
    /// The model description's GUID.
    const GUID: &'static str;
    /// The co-simulation model identifier (the shared library's name).
    const MODEL_IDENTIFIER: &'static str;
    /// What `<CoSimulation>` declares.
    const CAPABILITIES: Capabilities;
    /// What `<ModelExchange>` declares, if the description declares Model Exchange.
    const MODEL_EXCHANGE: Option<ModelExchange> = None;
    type Parameters: ParameterValues;
    type Inputs: InputValues;
    type Outputs: OutputValues;
    /// Every variable, in XML order (index = position + 1).
    fn variables() -> &'static [VarDef];
}
