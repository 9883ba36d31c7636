//! md-codegen: a model's `modelDescription.xml` becomes Rust code, at build time.
//!
//! Each model crate of the project (the servovalve, the cylinder) keeps its variables in
//! one XML file, the FMU's modelDescription.xml, and calls this crate from its build.rs:
//!
//! ```ignore
//! // build.rs of a model crate (md-codegen is a build-dependency)
//! fn main() {
//!     md_codegen::generate("modelDescription/modelDescription.xml");
//! }
//! ```
//!
//! and includes the result in a module that defines the table's row types
//! (`VarDef`, `VarType`, `Causality`, `Variability`, as `servovalve::variables` does):
//!
//! ```ignore
//! include!(concat!(env!("OUT_DIR"), "/variables.rs"));
//! ```
//!
//! The generated `$OUT_DIR/variables.rs` holds `GUID`, `MODEL_IDENTIFIER`,
//! `MODEL_DESCRIPTION_XML` (the file verbatim), the `VARIABLES` table in XML order, the
//! `vr::<name>` constants, the typed `Parameters` (one field per parameter, `Default` from
//! the start values, get/set by value reference) and the `Inputs` and `Outputs` structures
//! (one field per input / output, by name and by value reference), their implementations
//! of md-types' `ParameterValues`, `InputValues` and `OutputValues`, and `Table`, the model
//! description as a type (`md_types::VariableTable`: GUID, identifier, the capabilities
//! `canInterpolateInputs` and `providesDirectionalDerivative`, the value types), which
//! the FMI layer's variable store (`fmi2::store`) reads. No name, unit or default is
//! written twice. The including module must import `VarDef`, `VarType`, `Causality`,
//! `Variability`, the three value traits, `VariableTable` and `Capabilities`.
//!
//! Before generating anything the XML is checked: value references unique per type, every
//! variable typed, every unit declared in UnitDefinitions, a start value for every input
//! and parameter, every input Real, ModelStructure/Outputs listing exactly the outputs in
//! order, no unescaped `<` in an attribute. A failed check stops the build with a message
//! naming the variable (a build script reports by panicking).

#![forbid(unsafe_code)]

use std::collections::BTreeMap;
use std::env;
use std::fmt::Write as _;
use std::fs;
use std::path::{Path, PathBuf};

use quick_xml::events::Event;
use quick_xml::Reader;

#[derive(Debug, Default, Clone)]
struct Var {
    index: usize,
    name: String,
    vr: u32,
    causality: String,
    variability: String,
    initial: Option<String>,
    description: String,
    ty: String,
    unit: Option<String>,
    display_unit: Option<String>,
    start: Option<String>,
    min: Option<String>,
    max: Option<String>,
    /// The `derivative` attribute: the 1-based index of the state this is the derivative of.
    derivative: Option<usize>,
    nominal: Option<String>,
}

/// What `<ModelExchange>` declares.
#[derive(Debug, Default, Clone)]
struct MeDecl {
    model_identifier: String,
    provides_directional_derivative: bool,
}

struct ModelDescription {
    /// Units declared in UnitDefinitions.
    units: Vec<String>,
    guid: String,
    model_identifier: String,
    /// `canInterpolateInputs` and `providesDirectionalDerivative` of `<CoSimulation>`.
    can_interpolate_inputs: bool,
    provides_directional_derivative: bool,
    vars: Vec<Var>,
    outputs: Vec<usize>,
    /// ModelStructure/Derivatives, by index.
    derivatives: Vec<usize>,
    model_exchange: Option<MeDecl>,
    /// The root's `numberOfEventIndicators`.
    event_indicators: usize,
}

fn attrs(e: &quick_xml::events::BytesStart) -> BTreeMap<String, String> {
    e.attributes()
        .map(|a| {
            let a = a.expect("malformed XML attribute in modelDescription.xml");
            let key = String::from_utf8(a.key.as_ref().to_vec()).unwrap();
            // quick-xml tolerates a bare '<' in an attribute value; XML (and fmpy) do not.
            assert!(
                !a.value.contains(&b'<'),
                "modelDescription.xml: unescaped '<' in attribute {key}"
            );
            let val = a.unescape_value().expect("bad XML escape").into_owned();
            (key, val)
        })
        .collect()
}

fn read_model_description(path: &Path) -> ModelDescription {
    let text =
        fs::read_to_string(path).unwrap_or_else(|e| panic!("cannot read {}: {e}", path.display()));
    let mut reader = Reader::from_str(&text);
    let mut md = ModelDescription {
        units: vec![],
        guid: String::new(),
        model_identifier: String::new(),
        can_interpolate_inputs: false,
        provides_directional_derivative: false,
        vars: vec![],
        outputs: vec![],
        derivatives: vec![],
        model_exchange: None,
        event_indicators: 0,
    };
    let mut current: Option<Var> = None;
    let mut in_outputs = false;
    let mut in_derivatives = false;
    loop {
        match reader.read_event() {
            Err(e) => panic!(
                "{}: XML error at byte {}: {e}",
                path.display(),
                reader.buffer_position()
            ),
            Ok(Event::Eof) => break,
            Ok(Event::Start(e)) | Ok(Event::Empty(e)) => {
                let a = attrs(&e);
                match e.name().as_ref() {
                    b"fmiModelDescription" => {
                        md.guid = a["guid"].clone();
                        md.event_indicators = a
                            .get("numberOfEventIndicators")
                            .map(|n| {
                                n.parse()
                                    .expect("numberOfEventIndicators must be an integer")
                            })
                            .unwrap_or(0);
                    }
                    b"ModelExchange" => {
                        md.model_exchange = Some(MeDecl {
                            model_identifier: a["modelIdentifier"].clone(),
                            provides_directional_derivative: a
                                .get("providesDirectionalDerivative")
                                .is_some_and(|v| v == "true"),
                        })
                    }
                    b"CoSimulation" => {
                        md.model_identifier = a["modelIdentifier"].clone();
                        let flag = |name: &str| a.get(name).is_some_and(|v| v == "true");
                        md.can_interpolate_inputs = flag("canInterpolateInputs");
                        md.provides_directional_derivative = flag("providesDirectionalDerivative");
                    }
                    b"ScalarVariable" => {
                        current = Some(Var {
                            index: md.vars.len() + 1,
                            name: a["name"].clone(),
                            vr: a["valueReference"]
                                .parse()
                                .expect("valueReference must be an integer"),
                            causality: a
                                .get("causality")
                                .cloned()
                                .unwrap_or_else(|| "local".into()),
                            variability: a
                                .get("variability")
                                .cloned()
                                .unwrap_or_else(|| "continuous".into()),
                            initial: a.get("initial").cloned(),
                            description: a.get("description").cloned().unwrap_or_default(),
                            ..Default::default()
                        })
                    }
                    t @ (b"Real" | b"Integer" | b"Boolean") => {
                        let v = current
                            .as_mut()
                            .expect("type element outside ScalarVariable");
                        v.ty = String::from_utf8(t.to_vec()).unwrap();
                        v.unit = a.get("unit").cloned();
                        v.display_unit = a.get("displayUnit").cloned();
                        v.start = a.get("start").cloned();
                        v.min = a.get("min").cloned();
                        v.max = a.get("max").cloned();
                        v.nominal = a.get("nominal").cloned();
                        v.derivative = a.get("derivative").map(|d| {
                            d.parse()
                                .expect("the derivative attribute must be a variable index")
                        });
                    }
                    b"Unit" => md.units.push(a["name"].clone()),
                    b"Outputs" => in_outputs = true,
                    b"Unknown" if in_outputs => md.outputs.push(a["index"].parse().unwrap()),
                    b"Derivatives" => in_derivatives = true,
                    b"Unknown" if in_derivatives => {
                        md.derivatives.push(a["index"].parse().unwrap())
                    }
                    _ => {}
                }
            }
            Ok(Event::End(e)) => match e.name().as_ref() {
                b"ScalarVariable" => md.vars.push(current.take().unwrap()),
                b"Outputs" => in_outputs = false,
                b"Derivatives" => in_derivatives = false,
                _ => {}
            },
            _ => {}
        }
    }
    md
}

/// Consistency checks that the XML must pass before any code is generated from it.
fn check(md: &ModelDescription) {
    let mut vrs = BTreeMap::new();
    for v in &md.vars {
        if let Some(other) = vrs.insert((v.ty.clone(), v.vr), v.name.clone()) {
            panic!(
                "modelDescription.xml: {} and {} share value reference {}",
                other, v.name, v.vr
            );
        }
        assert!(
            !v.ty.is_empty(),
            "modelDescription.xml: {} has no type element",
            v.name
        );
        if let Some(u) = &v.unit {
            assert!(
                md.units.contains(u),
                "modelDescription.xml: the unit {u} of {} is not in UnitDefinitions",
                v.name
            );
        }
        if v.causality == "parameter" || v.causality == "input" {
            assert!(
                v.start.is_some(),
                "modelDescription.xml: {} needs a start value",
                v.name
            );
        }
    }
    let outputs: Vec<usize> = md
        .vars
        .iter()
        .filter(|v| v.causality == "output")
        .map(|v| v.index)
        .collect();
    assert_eq!(
        outputs, md.outputs,
        "ModelStructure/Outputs must list exactly the outputs, in order"
    );
    check_model_exchange(md);
}

/// Model Exchange: ModelStructure/Derivatives lists exactly the variables with a
/// `derivative` attribute, in order; each is a local continuous Real whose state is a
/// local continuous Real; states and derivatives exist only with `<ModelExchange>`,
/// whose model identifier is the co-simulation one (one binary).
fn check_model_exchange(md: &ModelDescription) {
    let with_attr: Vec<usize> = md
        .vars
        .iter()
        .filter(|v| v.derivative.is_some())
        .map(|v| v.index)
        .collect();
    assert_eq!(
        with_attr, md.derivatives,
        "ModelStructure/Derivatives must list exactly the variables with a derivative attribute, in order"
    );
    let local_real =
        |v: &Var| v.ty == "Real" && v.causality == "local" && v.variability == "continuous";
    for &i in &md.derivatives {
        let d = &md.vars[i - 1];
        assert!(
            local_real(d),
            "modelDescription.xml: the derivative {} must be a local continuous Real",
            d.name
        );
        let s = d.derivative.unwrap();
        assert!(
            (1..=md.vars.len()).contains(&s) && local_real(&md.vars[s - 1]),
            "modelDescription.xml: the state (index {s}) of {} must be a local continuous Real",
            d.name
        );
    }
    match &md.model_exchange {
        Some(me) => assert_eq!(
            me.model_identifier, md.model_identifier,
            "modelDescription.xml: <ModelExchange> and <CoSimulation> must share the modelIdentifier (one binary)"
        ),
        None => assert!(
            md.derivatives.is_empty() && md.event_indicators == 0,
            "modelDescription.xml: continuous states or event indicators without <ModelExchange>"
        ),
    }
}

fn rust_f64(s: &str) -> String {
    let v: f64 = s.parse().unwrap_or_else(|_| panic!("not a number: {s}"));
    format!("{v:?}_f64")
}

fn opt_str(s: &Option<String>) -> String {
    match s {
        Some(s) => format!("Some({s:?})"),
        None => "None".into(),
    }
}

fn opt_f64(s: &Option<String>) -> String {
    match s {
        Some(s) => format!("Some({})", rust_f64(s)),
        None => "None".into(),
    }
}

/// A variable name as a Rust identifier: `state.p_L` is `state_p_L`, `der(state.p_L)` is
/// `der_state_p_L` (the names of the parameters, inputs and outputs are identifiers already).
fn ident(name: &str) -> String {
    let s: String = name
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '_' {
                c
            } else {
                '_'
            }
        })
        .collect();
    s.trim_end_matches('_').to_string()
}

fn camel(s: &str) -> String {
    let mut c = s.chars();
    match c.next() {
        Some(f) => f.to_uppercase().collect::<String>() + c.as_str(),
        None => String::new(),
    }
}

fn generate_variables(md: &ModelDescription, xml: &str) -> String {
    let mut o = String::new();
    writeln!(o, "// Generated by build.rs from {xml}. Do not edit.").unwrap();
    writeln!(
        o,
        "/// The model description's GUID, checked by fmi2Instantiate."
    )
    .unwrap();
    writeln!(o, "pub const GUID: &str = {:?};", md.guid).unwrap();
    writeln!(
        o,
        "/// The co-simulation model identifier (the shared library's name)."
    )
    .unwrap();
    writeln!(
        o,
        "pub const MODEL_IDENTIFIER: &str = {:?};",
        md.model_identifier
    )
    .unwrap();
    writeln!(
        o,
        "/// The verbatim modelDescription.xml, for packaging and documentation."
    )
    .unwrap();
    writeln!(o, "pub const MODEL_DESCRIPTION_XML: &str = include_str!(concat!(env!(\"CARGO_MANIFEST_DIR\"), \"/{xml}\"));").unwrap();

    writeln!(
        o,
        "\n/// Every variable of the model description, in XML order (index = position + 1)."
    )
    .unwrap();
    writeln!(o, "pub static VARIABLES: [VarDef; {}] = [", md.vars.len()).unwrap();
    for v in &md.vars {
        writeln!(
            o,
            "    VarDef {{ index: {}, name: {:?}, vr: {}, ty: VarType::{}, causality: Causality::{}, variability: Variability::{}, initial: {}, unit: {}, display_unit: {}, start: {}, min: {}, max: {}, description: {:?} }},",
            v.index, v.name, v.vr, v.ty, camel(&v.causality),
            camel(&v.variability), opt_str(&v.initial), opt_str(&v.unit), opt_str(&v.display_unit),
            opt_f64(&v.start), opt_f64(&v.min), opt_f64(&v.max), v.description
        )
        .unwrap();
    }
    writeln!(o, "];").unwrap();

    writeln!(
        o,
        "\n/// Value references by variable name (the spec's names, case kept)."
    )
    .unwrap();
    writeln!(o, "#[allow(non_upper_case_globals)]\npub mod vr {{").unwrap();
    for v in &md.vars {
        writeln!(
            o,
            "    /// {} ({}{})",
            v.description,
            v.causality,
            v.unit
                .as_ref()
                .map(|u| format!(", {u}"))
                .unwrap_or_default()
        )
        .unwrap();
        writeln!(o, "    pub const {}: u32 = {};", ident(&v.name), v.vr).unwrap();
    }
    writeln!(o, "}}").unwrap();

    // The typed parameter structure: one field per parameter, defaults = start values.
    let params: Vec<&Var> = md
        .vars
        .iter()
        .filter(|v| v.causality == "parameter")
        .collect();
    writeln!(
        o,
        "\n/// Every model parameter, with the start value of modelDescription.xml as default."
    )
    .unwrap();
    writeln!(
        o,
        "/// SI units; see [`VARIABLES`] for unit, range and basis of each."
    )
    .unwrap();
    writeln!(o, "#[allow(non_snake_case)]\n#[derive(Debug, Clone, Copy, PartialEq)]\npub struct Parameters {{").unwrap();
    for v in &params {
        let t = if v.ty == "Real" { "f64" } else { "i32" };
        writeln!(
            o,
            "    /// {} [{}]",
            v.description,
            v.unit.clone().unwrap_or_else(|| "-".into())
        )
        .unwrap();
        writeln!(o, "    pub {}: {t},", v.name).unwrap();
    }
    writeln!(
        o,
        "}}\n\nimpl Default for Parameters {{\n    fn default() -> Self {{\n        Parameters {{"
    )
    .unwrap();
    for v in &params {
        let s = v.start.as_ref().unwrap();
        if v.ty == "Real" {
            writeln!(o, "            {}: {},", v.name, rust_f64(s)).unwrap();
        } else {
            writeln!(o, "            {}: {},", v.name, s).unwrap();
        }
    }
    writeln!(o, "        }}\n    }}\n}}\n").unwrap();
    writeln!(o, "impl Parameters {{").unwrap();
    for (ty, rt) in [("Real", "f64"), ("Integer", "i32")] {
        let lower = ty.to_lowercase();
        writeln!(
            o,
            "    /// The {ty} parameter with value reference `vr`, if there is one."
        )
        .unwrap();
        writeln!(
            o,
            "    pub fn get_{lower}(&self, vr: u32) -> Option<{rt}> {{\n        match vr {{"
        )
        .unwrap();
        for v in params.iter().filter(|v| v.ty == ty) {
            writeln!(o, "            {} => Some(self.{}),", v.vr, v.name).unwrap();
        }
        writeln!(o, "            _ => None,\n        }}\n    }}").unwrap();
        writeln!(
            o,
            "    /// Sets the {ty} parameter with value reference `vr`; false if there is none."
        )
        .unwrap();
        writeln!(o, "    pub fn set_{lower}(&mut self, vr: u32, value: {rt}) -> bool {{\n        match vr {{").unwrap();
        for v in params.iter().filter(|v| v.ty == ty) {
            writeln!(o, "            {} => self.{} = value,", v.vr, v.name).unwrap();
        }
        writeln!(
            o,
            "            _ => return false,\n        }}\n        true\n    }}"
        )
        .unwrap();
    }
    writeln!(
        o,
        "    /// Every parameter as (value reference, value as f64), in XML order."
    )
    .unwrap();
    writeln!(
        o,
        "    pub fn values(&self) -> [(u32, f64); {}] {{\n        [",
        params.len()
    )
    .unwrap();
    for v in &params {
        let cast = if v.ty == "Real" { "" } else { " as f64" };
        writeln!(o, "            ({}, self.{}{cast}),", v.vr, v.name).unwrap();
    }
    writeln!(o, "        ]\n    }}\n}}").unwrap();
    generate_io(md, &mut o);
    o
}

/// The `Inputs` and `Outputs` structures: one field per input / output of the XML, in
/// XML order, with access by name and by value reference (so the FMI layer, the FMU-state
/// codec and the analysis never list them by hand).
fn generate_io(md: &ModelDescription, o: &mut String) {
    let inputs: Vec<&Var> = md.vars.iter().filter(|v| v.causality == "input").collect();
    assert!(
        inputs.iter().all(|v| v.ty == "Real"),
        "modelDescription.xml: every input must be Real"
    );
    writeln!(o, "\n/// The model's inputs (SI units; pressures absolute), one field per input of\n/// modelDescription.xml, with the XML start values as default.").unwrap();
    writeln!(
        o,
        "#[allow(non_snake_case)]\n#[derive(Debug, Clone, Copy, PartialEq)]\npub struct Inputs {{"
    )
    .unwrap();
    for v in &inputs {
        let unit = v.unit.clone().unwrap_or_else(|| "-".into());
        writeln!(
            o,
            "    /// {} [{unit}]\n    pub {}: f64,",
            v.description, v.name
        )
        .unwrap();
    }
    writeln!(
        o,
        "}}\n\nimpl Default for Inputs {{\n    fn default() -> Self {{\n        Inputs {{"
    )
    .unwrap();
    for v in &inputs {
        let s = v.start.as_deref().unwrap_or("0.0");
        writeln!(o, "            {}: {},", v.name, rust_f64(s)).unwrap();
    }
    writeln!(o, "        }}\n    }}\n}}\n\nimpl Inputs {{").unwrap();
    writeln!(
        o,
        "    /// The number of inputs.\n    pub const COUNT: usize = {};",
        inputs.len()
    )
    .unwrap();
    writeln!(o, "    /// Every input zero (as input derivatives: none).\n    pub const ZERO: Inputs = Inputs {{").unwrap();
    for v in &inputs {
        writeln!(o, "        {}: 0.0,", v.name).unwrap();
    }
    writeln!(o, "    }};").unwrap();
    writeln!(o, "    /// `self + rate * dt`, input by input: first-order extrapolation.\n    pub fn extrapolated(&self, rate: &Inputs, dt: f64) -> Inputs {{\n        Inputs {{").unwrap();
    for v in &inputs {
        writeln!(o, "            {0}: self.{0} + rate.{0} * dt,", v.name).unwrap();
    }
    writeln!(o, "        }}\n    }}").unwrap();
    writeln!(o, "    /// Each input clamped into `[lo, hi]` (the same input of each).\n    pub fn clamped(&self, lo: &Inputs, hi: &Inputs) -> Inputs {{\n        Inputs {{").unwrap();
    for v in &inputs {
        writeln!(
            o,
            "            {0}: self.{0}.max(lo.{0}).min(hi.{0}),",
            v.name
        )
        .unwrap();
    }
    writeln!(o, "        }}\n    }}").unwrap();
    writeln!(o, "    /// The inputs with their XML names, in XML order.\n    pub fn named(&self) -> [(&'static str, f64); {}] {{\n        [", inputs.len()).unwrap();
    for v in &inputs {
        writeln!(o, "            ({:?}, self.{}),", v.name, v.name).unwrap();
    }
    writeln!(o, "        ]\n    }}").unwrap();
    writeln!(o, "    /// The input called `name`.\n    pub fn get(&self, name: &str) -> Option<f64> {{\n        Some(match name {{").unwrap();
    for v in &inputs {
        writeln!(o, "            {:?} => self.{},", v.name, v.name).unwrap();
    }
    writeln!(o, "            _ => return None,\n        }})\n    }}").unwrap();
    writeln!(o, "    /// Sets the input called `name`; false if there is none.\n    pub fn set(&mut self, name: &str, value: f64) -> bool {{\n        match name {{").unwrap();
    for v in &inputs {
        writeln!(o, "            {:?} => self.{} = value,", v.name, v.name).unwrap();
    }
    writeln!(
        o,
        "            _ => return false,\n        }}\n        true\n    }}\n}}"
    )
    .unwrap();

    let outputs: Vec<&Var> = md.vars.iter().filter(|v| v.causality == "output").collect();
    writeln!(o, "\n/// Everything the model reports at the current time (SI units), one field per\n/// output of modelDescription.xml.").unwrap();
    writeln!(o, "#[allow(non_snake_case)]\n#[derive(Debug, Clone, Copy, PartialEq, Default)]\npub struct Outputs {{").unwrap();
    for v in &outputs {
        let t = match v.ty.as_str() {
            "Real" => "f64",
            "Boolean" => "bool",
            t => panic!("output {} of type {t}", v.name),
        };
        writeln!(o, "    /// {}\n    pub {}: {t},", v.description, v.name).unwrap();
    }
    writeln!(o, "}}\n\nimpl Outputs {{").unwrap();
    for (ty, rt, lower) in [("Real", "f64", "real"), ("Boolean", "bool", "boolean")] {
        writeln!(o, "    /// The {ty} output with value reference `r`.\n    pub fn {lower}(&self, r: u32) -> Option<{rt}> {{\n        Some(match r {{").unwrap();
        for v in outputs.iter().filter(|v| v.ty == ty) {
            writeln!(o, "            {} => self.{},", v.vr, v.name).unwrap();
        }
        writeln!(o, "            _ => return None,\n        }})\n    }}").unwrap();
    }
    writeln!(o, "}}").unwrap();
    generate_traits(md, inputs.len(), o);
}

/// The implementations of md-types' traits for the generated types, and `Table`, the
/// model description as a type (what the FMI layer's variable store reads). The generated
/// code names the traits unqualified: the including module imports them.
fn generate_traits(md: &ModelDescription, n_inputs: usize, o: &mut String) {
    writeln!(o, r#"
impl ParameterValues for Parameters {{
    fn get_real(&self, vr: u32) -> Option<f64> {{ Parameters::get_real(self, vr) }}
    fn set_real(&mut self, vr: u32, value: f64) -> bool {{ Parameters::set_real(self, vr, value) }}
    fn get_integer(&self, vr: u32) -> Option<i32> {{ Parameters::get_integer(self, vr) }}
    fn set_integer(&mut self, vr: u32, value: i32) -> bool {{ Parameters::set_integer(self, vr, value) }}
    fn values(&self) -> Vec<(u32, f64)> {{ Parameters::values(self).to_vec() }}
}}

impl InputValues for Inputs {{
    const COUNT: usize = {n_inputs};
    const ZERO: Inputs = Inputs::ZERO;
    fn get(&self, name: &str) -> Option<f64> {{ Inputs::get(self, name) }}
    fn set(&mut self, name: &str, value: f64) -> bool {{ Inputs::set(self, name, value) }}
    fn named(&self) -> Vec<(&'static str, f64)> {{ Inputs::named(self).to_vec() }}
    fn extrapolated(&self, rate: &Inputs, dt: f64) -> Inputs {{ Inputs::extrapolated(self, rate, dt) }}
    fn clamped(&self, lo: &Inputs, hi: &Inputs) -> Inputs {{ Inputs::clamped(self, lo, hi) }}
}}

impl OutputValues for Outputs {{
    fn real(&self, vr: u32) -> Option<f64> {{ Outputs::real(self, vr) }}
    fn boolean(&self, vr: u32) -> Option<bool> {{ Outputs::boolean(self, vr) }}
}}

/// This model description as a type: what the FMI layer's variable store reads.
pub struct Table;

impl VariableTable for Table {{
    const GUID: &'static str = GUID;
    const MODEL_IDENTIFIER: &'static str = MODEL_IDENTIFIER;
    const CAPABILITIES: Capabilities = Capabilities {{
        can_interpolate_inputs: {},
        provides_directional_derivative: {},
    }};
    const MODEL_EXCHANGE: Option<::md_types::ModelExchange> = {};
    type Parameters = Parameters;
    type Inputs = Inputs;
    type Outputs = Outputs;
    fn variables() -> &'static [VarDef] {{ &VARIABLES }}
}}"#, md.can_interpolate_inputs, md.provides_directional_derivative, model_exchange(md)).unwrap();
}

/// The `MODEL_EXCHANGE` constant's value: the states in the order of
/// ModelStructure/Derivatives.
fn model_exchange(md: &ModelDescription) -> String {
    let Some(me) = &md.model_exchange else {
        return "None".into();
    };
    let mut s = String::from("Some(::md_types::ModelExchange { states: &[");
    for &i in &md.derivatives {
        let d = &md.vars[i - 1];
        let st = &md.vars[d.derivative.unwrap() - 1];
        let nominal = st
            .nominal
            .as_deref()
            .map(rust_f64)
            .unwrap_or_else(|| "1.0_f64".into());
        write!(
            s,
            "::md_types::ContinuousState {{ name: {:?}, vr: {}, der_vr: {}, nominal: {nominal} }}, ",
            st.name, st.vr, d.vr
        )
        .unwrap();
    }
    write!(
        s,
        "], event_indicators: {}, provides_directional_derivative: {} }})",
        md.event_indicators, me.provides_directional_derivative
    )
    .unwrap();
    s
}

/// Reads `xml` (a path relative to the calling crate's `CARGO_MANIFEST_DIR`), checks it and
/// writes `$OUT_DIR/variables.rs`; tells cargo to rerun when the XML changes. Call it from
/// a build script.
pub fn generate(xml: &str) {
    let manifest = PathBuf::from(
        env::var("CARGO_MANIFEST_DIR")
            .expect("CARGO_MANIFEST_DIR: call generate from a build script"),
    );
    let out =
        PathBuf::from(env::var("OUT_DIR").expect("OUT_DIR: call generate from a build script"));
    println!("cargo:rerun-if-changed={xml}");
    let code = generate_code(&manifest.join(xml), xml);
    fs::write(out.join("variables.rs"), code).expect("cannot write $OUT_DIR/variables.rs");
}

/// The generated code for the XML at `path` (checked first); `xml` is the path as the
/// generated `include_str!` names it, relative to `CARGO_MANIFEST_DIR`.
pub fn generate_code(path: &Path, xml: &str) -> String {
    let md = read_model_description(path);
    check(&md);
    generate_variables(&md, xml)
}

#[cfg(test)]
mod tests {
    use super::*;

    const UNITS: &str = r#"<UnitDefinitions><Unit name="Pa"><BaseUnit kg="1" m="-1" s="-2"/></Unit></UnitDefinitions>"#;

    fn xml(vars: &str, outputs: &str) -> String {
        format!(
            r#"<?xml version="1.0"?><fmiModelDescription fmiVersion="2.0" modelName="t" guid="{{g}}"><CoSimulation modelIdentifier="t"/>{UNITS}<ModelVariables>{vars}</ModelVariables><ModelStructure><Outputs>{outputs}</Outputs></ModelStructure></fmiModelDescription>"#
        )
    }

    fn write(name: &str, text: &str) -> PathBuf {
        let p = env::temp_dir().join(format!("md-codegen-{}-{name}.xml", std::process::id()));
        fs::write(&p, text).unwrap();
        p
    }

    /// The panic message of generating code from `text`.
    fn refused(name: &str, text: &str) -> String {
        let p = write(name, text);
        let r = std::panic::catch_unwind(|| generate_code(&p, "x.xml"));
        let _ = fs::remove_file(&p);
        let e = r.expect_err("the XML should have been refused");
        match e.downcast_ref::<&str>() {
            Some(s) => s.to_string(),
            None => e.downcast_ref::<String>().cloned().unwrap_or_default(),
        }
    }

    const P_IN: &str = r#"<ScalarVariable name="p_in" valueReference="1" causality="input"><Real unit="Pa" start="1e5"/></ScalarVariable>"#;
    const K: &str = r#"<ScalarVariable name="k" valueReference="2" causality="parameter" variability="fixed"><Integer min="0" max="1" start="1"/></ScalarVariable>"#;
    const P_OUT: &str = r#"<ScalarVariable name="p_out" valueReference="3" causality="output"><Real unit="Pa"/></ScalarVariable>"#;

    #[test]
    fn a_small_model_description_gives_its_table_parameters_inputs_and_outputs() {
        let p = write(
            "ok",
            &xml(&format!("{P_IN}{K}{P_OUT}"), r#"<Unknown index="3"/>"#),
        );
        let code = generate_code(&p, "x.xml");
        let _ = fs::remove_file(&p);
        for expected in [
            "pub const GUID: &str = \"{g}\";",
            "pub const MODEL_IDENTIFIER: &str = \"t\";",
            "\"/x.xml\"",
            "pub static VARIABLES: [VarDef; 3] = [",
            "pub const p_in: u32 = 1;",
            "pub k: i32,",
            "            k: 1,",
            "pub p_in: f64,",
            "            p_in: 100000.0_f64,",
            "pub p_out: f64,",
            "            3 => self.p_out,",
        ] {
            assert!(code.contains(expected), "missing {expected:?} in\n{code}");
        }
    }

    #[test]
    fn every_defect_is_refused_by_name() {
        let dup = P_OUT.replace("valueReference=\"3\"", "valueReference=\"1\"");
        let e = refused(
            "dup",
            &xml(&format!("{P_IN}{dup}"), r#"<Unknown index="2"/>"#),
        );
        assert!(e.contains("p_in and p_out share value reference 1"), "{e}");
        let bar = P_OUT.replace("unit=\"Pa\"", "unit=\"bar\"");
        let e = refused("unit", &xml(&bar, r#"<Unknown index="1"/>"#));
        assert!(e.contains("the unit bar of p_out"), "{e}");
        let e = refused("outputs", &xml(&format!("{P_IN}{P_OUT}"), ""));
        assert!(e.contains("ModelStructure/Outputs"), "{e}");
        let no_start = P_IN.replace(" start=\"1e5\"", "");
        let e = refused("start", &xml(&no_start, ""));
        assert!(e.contains("p_in needs a start value"), "{e}");
        let int_in = K.replace("parameter", "input");
        let e = refused("int", &xml(&int_in, ""));
        assert!(e.contains("every input must be Real"), "{e}");
    }

    const X: &str = r#"<ScalarVariable name="state.x" valueReference="4" causality="local" variability="continuous" initial="calculated"><Real unit="Pa" nominal="1e5"/></ScalarVariable>"#;
    const DX: &str = r#"<ScalarVariable name="der(state.x)" valueReference="5" causality="local" variability="continuous" initial="calculated"><Real unit="Pa" derivative="2"/></ScalarVariable>"#;

    /// With `<ModelExchange>`, a state `x` (index 2) and its derivative (index 3).
    fn me_xml(derivatives: &str, me: bool) -> String {
        let text = xml(&format!("{P_IN}{X}{DX}"), "");
        let text = text.replace(
            "</Outputs>",
            &format!("</Outputs><Derivatives>{derivatives}</Derivatives>"),
        );
        if me {
            text.replace("<CoSimulation", r#"<ModelExchange modelIdentifier="t" providesDirectionalDerivative="true"/><CoSimulation"#)
                .replace("guid=\"{g}\"", "guid=\"{g}\" numberOfEventIndicators=\"2\"")
        } else {
            text
        }
    }

    #[test]
    fn model_exchange_states_are_read_and_checked() {
        let p = write("me", &me_xml(r#"<Unknown index="3"/>"#, true));
        let code = generate_code(&p, "x.xml");
        let _ = fs::remove_file(&p);
        assert!(
            code.contains(
                r#"ContinuousState { name: "state.x", vr: 4, der_vr: 5, nominal: 100000.0_f64 }"#
            ),
            "{code}"
        );
        assert!(
            code.contains("event_indicators: 2, provides_directional_derivative: true"),
            "{code}"
        );
        assert!(code.contains("pub const der_state_x: u32 = 5;"), "{code}");
        let e = refused("me-list", &me_xml("", true));
        assert!(
            e.contains("ModelStructure/Derivatives must list exactly"),
            "{e}"
        );
        let e = refused("me-missing", &me_xml(r#"<Unknown index="3"/>"#, false));
        assert!(e.contains("without <ModelExchange>"), "{e}");
    }
}
