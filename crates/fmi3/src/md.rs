//! The FMI 3.0 modelDescription.xml of a model, written from the same sources as its FMI
//! 2.0 one: the variable table md-codegen generated from the model's XML (names, value
//! references, types, causality, variability, initial, units, start values, ranges,
//! descriptions) and, copied from that XML, what the table does not carry: the root
//! element's model attributes, the `<UnitDefinitions>` (the same schema in both versions),
//! the `<LogCategories>`, the `<DefaultExperiment>` and the ModelStructure's dependencies
//! (FMI 2.0 lists them by variable index, FMI 3.0 by value reference; each is translated).
//! No variable is written twice by hand.
//!
//! FMI 3.0 differences applied: `fmiVersion = "3.0"`, `instantiationToken` (the FMI 2.0
//! GUID), typed elements (`Float64`, `Int32`, `Boolean` for Real, Integer, Boolean), the
//! independent variable `time` (FMI 3.0 requires exactly one; value reference
//! [`TIME_VR`]), `<Output>` and `<InitialUnknown>` elements, and the `<CoSimulation>`
//! capabilities under their FMI 3.0 names (`canGetAndSetFMUState`,
//! `providesDirectionalDerivatives`, ...), with `hasEventMode = false` and no
//! intermediate update. FMI 2.0's `canInterpolateInputs` has no FMI 3.0 counterpart (inputs
//! are held over a step).

use std::fmt::Write as _;

use md_types::{Causality, VarDef, VarType, Variability};

/// The value reference of the independent variable `time` (unused by every model table:
/// [`model_description`] refuses a table that uses it).
pub const TIME_VR: u32 = 0;

/// The FMI 3.0 FMU's model identifier (its binary's name) for the FMI 2.0 FMU's: the
/// FMI 2.0 one with `_fmi3` appended, so the two binaries never clash.
pub fn model_identifier(fmi2_identifier: &str) -> String {
    format!("{fmi2_identifier}_fmi3")
}

/// What is wrong with the inputs of [`model_description`].
#[derive(Debug, Clone, PartialEq)]
pub struct MdError(pub String);

impl std::fmt::Display for MdError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "FMI 3.0 model description: {}", self.0)
    }
}

impl std::error::Error for MdError {}

/// What the FMI 3.0 description is written from.
pub struct Sources<'a> {
    /// The model's FMI 2.0 modelDescription.xml (its one source of truth).
    pub fmi2_xml: &'a str,
    /// The variable table md-codegen generated from it.
    pub variables: &'a [VarDef],
    /// The FMI 3.0 FMU's model identifier (its binary's name).
    pub model_identifier: &'a str,
}

/// The opening tag `<name ...>` (or `<name .../>`) of the first element `name`.
fn tag<'a>(xml: &'a str, name: &str) -> Result<&'a str, MdError> {
    let open = format!("<{name}");
    let start = xml
        .match_indices(&open)
        .map(|(i, _)| i)
        .find(|&i| {
            xml[i + open.len()..]
                .chars()
                .next()
                .is_some_and(|c| c.is_whitespace() || c == '>' || c == '/')
        })
        .ok_or_else(|| MdError(format!("the FMI 2.0 XML has no <{name}> element")))?;
    let end = xml[start..]
        .find('>')
        .ok_or_else(|| MdError(format!("<{name}> is not closed")))?;
    Ok(&xml[start..=start + end])
}

/// The attribute `name` of an opening tag, as written (already escaped).
fn attr<'a>(tag: &'a str, name: &str) -> Option<&'a str> {
    let key = format!(" {name}=\"");
    let at = tag
        .match_indices(&key)
        .next()
        .or_else(|| tag.match_indices(&format!("\n{}", &key[1..])).next())
        .map(|(i, _)| i + key.len())?;
    let len = tag[at..].find('"')?;
    Some(&tag[at..at + len])
}

/// The element `name` from its opening tag to its closing tag, as written.
fn block<'a>(xml: &'a str, name: &str) -> Result<&'a str, MdError> {
    let open = tag(xml, name)?;
    let start = open.as_ptr() as usize - xml.as_ptr() as usize;
    if open.ends_with("/>") {
        return Ok(open);
    }
    let close = format!("</{name}>");
    let end = xml[start..]
        .find(&close)
        .ok_or_else(|| MdError(format!("<{name}> has no {close}")))?;
    Ok(&xml[start..start + end + close.len()])
}

/// Text as an XML attribute value.
fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

fn causality(c: Causality) -> &'static str {
    match c {
        Causality::Input => "input",
        Causality::Output => "output",
        Causality::Parameter => "parameter",
        Causality::CalculatedParameter => "calculatedParameter",
        Causality::Local => "local",
    }
}

fn variability(v: Variability) -> &'static str {
    match v {
        Variability::Constant => "constant",
        Variability::Fixed => "fixed",
        Variability::Tunable => "tunable",
        Variability::Discrete => "discrete",
        Variability::Continuous => "continuous",
    }
}

/// One `<Float64>`, `<Int32>` or `<Boolean>` element.
fn variable(v: &VarDef) -> String {
    let (element, num): (&str, fn(f64) -> String) = match v.ty {
        VarType::Real => ("Float64", |x| format!("{x:?}")),
        VarType::Integer => ("Int32", |x| format!("{}", x as i64)),
        VarType::Boolean => ("Boolean", |x| (x != 0.0).to_string()),
    };
    let mut s = format!(
        "    <{element} name=\"{}\" valueReference=\"{}\" causality=\"{}\" variability=\"{}\"",
        escape(v.name),
        v.vr,
        causality(v.causality),
        variability(v.variability)
    );
    if let Some(i) = v.initial {
        let _ = write!(s, " initial=\"{i}\"");
    }
    if !v.description.is_empty() {
        let _ = write!(s, " description=\"{}\"", escape(v.description));
    }
    if v.ty == VarType::Real {
        if let Some(u) = v.unit {
            let _ = write!(s, " unit=\"{}\"", escape(u));
        }
        if let Some(u) = v.display_unit {
            let _ = write!(s, " displayUnit=\"{}\"", escape(u));
        }
    }
    if v.ty != VarType::Boolean {
        for (name, x) in [("min", v.min), ("max", v.max)] {
            if let Some(x) = x {
                let _ = write!(s, " {name}=\"{}\"", num(x));
            }
        }
    }
    if let Some(x) = v.start {
        let _ = write!(s, " start=\"{}\"", num(x));
    }
    s + "/>\n"
}

/// A variable of FMI 2.0 Model Exchange only: a continuous state or its derivative (the
/// project's only local continuous variables). The FMI 3.0 FMU is co-simulation only, so
/// they are left out of its ModelVariables and ModelStructure.
fn model_exchange_only(v: &VarDef) -> bool {
    v.causality == Causality::Local && v.variability == Variability::Continuous
}

/// The `<Unknown>` rows of the FMI 2.0 ModelStructure list `list` (`Outputs`,
/// `InitialUnknowns`) as FMI 3.0 `element` rows, indices translated to value references.
fn unknowns(xml: &str, list: &str, element: &str, vars: &[VarDef]) -> Result<String, MdError> {
    let body = block(xml, list)?;
    let vr_of = |index: &str| -> Result<u32, MdError> {
        let i: usize = index
            .parse()
            .map_err(|_| MdError(format!("{list}: index \"{index}\" is not a number")))?;
        vars.iter()
            .find(|v| v.index == i)
            .map(|v| v.vr)
            .ok_or_else(|| MdError(format!("{list}: index {i} is no variable of the table")))
    };
    let mut out = String::new();
    for (at, _) in body.match_indices("<Unknown ") {
        let row = &body[at..at + body[at..].find('>').unwrap_or(0) + 1];
        let index = attr(row, "index")
            .ok_or_else(|| MdError(format!("{list}: an <Unknown> without index")))?;
        let i: usize = index.parse().unwrap_or(0);
        if vars.iter().any(|v| v.index == i && model_exchange_only(v)) {
            continue;
        }
        let _ = write!(out, "    <{element} valueReference=\"{}\"", vr_of(index)?);
        if let Some(deps) = attr(row, "dependencies") {
            // The FMI 2.0 lists name the continuous states among the knowns (Model
            // Exchange); the FMI 3.0 co-simulation FMU has no such variables.
            let me_only = |d: &&str| {
                let i: usize = d.parse().unwrap_or(0);
                vars.iter().any(|v| v.index == i && model_exchange_only(v))
            };
            let vrs = deps
                .split_whitespace()
                .filter(|d| !me_only(d))
                .map(|d| vr_of(d).map(|r| r.to_string()))
                .collect::<Result<Vec<_>, _>>()?;
            let _ = write!(out, " dependencies=\"{}\"", vrs.join(" "));
        }
        if let Some(kinds) = attr(row, "dependenciesKind") {
            let _ = write!(out, " dependenciesKind=\"{kinds}\"");
        }
        out += "/>\n";
    }
    Ok(out)
}

/// The FMI 3.0 modelDescription.xml of the model (see the module documentation).
pub fn model_description(src: &Sources) -> Result<String, MdError> {
    let xml = src.fmi2_xml;
    if let Some(v) = src.variables.iter().find(|v| v.vr == TIME_VR) {
        return Err(MdError(format!(
            "{} has value reference {TIME_VR}, which the independent variable time needs",
            v.name
        )));
    }
    let root = tag(xml, "fmiModelDescription")?;
    let guid = attr(root, "guid").ok_or_else(|| MdError("the root element has no guid".into()))?;
    let cs = tag(xml, "CoSimulation")?;
    let flag = |name: &str| attr(cs, name).unwrap_or("false");

    let mut s = String::from("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    s += "<!-- Written by fmi3::md from the model's FMI 2.0 modelDescription.xml and its variable table (the one source); do not edit. -->\n";
    s += "<fmiModelDescription fmiVersion=\"3.0\"";
    for name in ["modelName", "description", "author", "version", "license"] {
        if let Some(v) = attr(root, name) {
            let _ = write!(s, " {name}=\"{v}\"");
        }
    }
    let _ = writeln!(
        s,
        " instantiationToken=\"{guid}\" generationTool=\"fmi3::md (servovalve-fmu)\" variableNamingConvention=\"{}\">",
        attr(root, "variableNamingConvention").unwrap_or("flat")
    );
    let _ = writeln!(
        s,
        "  <CoSimulation modelIdentifier=\"{}\" needsExecutionTool=\"{}\" canBeInstantiatedOnlyOncePerProcess=\"{}\" canGetAndSetFMUState=\"{}\" canSerializeFMUState=\"{}\" providesDirectionalDerivatives=\"{}\" providesAdjointDerivatives=\"false\" providesPerElementDependencies=\"false\" canHandleVariableCommunicationStepSize=\"{}\" maxOutputDerivativeOrder=\"0\" providesIntermediateUpdate=\"false\" mightReturnEarlyFromDoStep=\"false\" canReturnEarlyAfterIntermediateUpdate=\"false\" hasEventMode=\"false\" providesEvaluateDiscreteStates=\"false\"/>",
        escape(src.model_identifier),
        flag("needsExecutionTool"),
        flag("canBeInstantiatedOnlyOncePerProcess"),
        flag("canGetAndSetFMUstate"),
        flag("canSerializeFMUstate"),
        flag("providesDirectionalDerivative"),
        flag("canHandleVariableCommunicationStepSize"),
    );
    if let Ok(units) = block(xml, "UnitDefinitions") {
        s += "  ";
        s += units;
        s += "\n";
    }
    if let Ok(cats) = block(xml, "LogCategories") {
        s += "  ";
        s += &cats.replace("fmi2", "fmi3");
        s += "\n";
    }
    if let Ok(exp) = tag(xml, "DefaultExperiment") {
        s += "  ";
        s += exp;
        s += "\n";
    }
    s += "  <ModelVariables>\n";
    let _ = writeln!(
        s,
        "    <Float64 name=\"time\" valueReference=\"{TIME_VR}\" causality=\"independent\" variability=\"continuous\" description=\"Simulation time\" unit=\"s\"/>"
    );
    let mut vars: Vec<&VarDef> = src.variables.iter().collect();
    vars.sort_by_key(|v| v.index);
    for v in vars.into_iter().filter(|v| !model_exchange_only(v)) {
        s += &variable(v);
    }
    s += "  </ModelVariables>\n  <ModelStructure>\n";
    s += &unknowns(xml, "Outputs", "Output", src.variables)?;
    if tag(xml, "InitialUnknowns").is_ok() {
        s += &unknowns(xml, "InitialUnknowns", "InitialUnknown", src.variables)?;
    }
    s += "  </ModelStructure>\n</fmiModelDescription>\n";
    Ok(s)
}

#[cfg(test)]
mod tests {
    use super::*;

    const XML: &str = r#"<?xml version="1.0"?>
<fmiModelDescription fmiVersion="2.0" modelName="M" guid="{g}" description="a &lt; b">
  <CoSimulation modelIdentifier="m" canGetAndSetFMUstate="true" canHandleVariableCommunicationStepSize="true"/>
  <UnitDefinitions><Unit name="s"><BaseUnit s="1"/></Unit></UnitDefinitions>
  <LogCategories><Category name="logStatusError" description="fmi2Error"/></LogCategories>
  <ModelStructure>
    <Outputs><Unknown index="2" dependencies="1"/></Outputs>
    <InitialUnknowns><Unknown index="2" dependencies=""/></InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>"#;

    fn var(index: usize, name: &'static str, vr: u32, ty: VarType, causality: Causality) -> VarDef {
        VarDef {
            index,
            name,
            vr,
            ty,
            causality,
            variability: Variability::Continuous,
            initial: None,
            unit: Some("s"),
            display_unit: None,
            start: (causality == Causality::Input).then_some(1e-5),
            min: Some(0.0),
            max: None,
            description: "x \"quoted\"",
        }
    }

    #[test]
    fn indices_become_value_references_and_types_fmi3_elements() {
        let vars = [
            var(1, "u", 7, VarType::Real, Causality::Input),
            var(2, "y", 9, VarType::Real, Causality::Output),
        ];
        let md = model_description(&Sources {
            fmi2_xml: XML,
            variables: &vars,
            model_identifier: "m3",
        })
        .unwrap();
        assert!(md.contains("fmiVersion=\"3.0\""), "{md}");
        assert!(md.contains("instantiationToken=\"{g}\""), "{md}");
        assert!(md.contains("description=\"a &lt; b\""), "{md}");
        assert!(md.contains("canGetAndSetFMUState=\"true\""), "{md}");
        assert!(md.contains("modelIdentifier=\"m3\""), "{md}");
        assert!(
            md.contains("<Output valueReference=\"9\" dependencies=\"7\"/>"),
            "{md}"
        );
        assert!(
            md.contains("<InitialUnknown valueReference=\"9\" dependencies=\"\"/>"),
            "{md}"
        );
        assert!(
            md.contains("name=\"u\" valueReference=\"7\" causality=\"input\""),
            "{md}"
        );
        assert!(md.contains("start=\"1e-5\""), "{md}");
        assert!(md.contains("description=\"x &quot;quoted&quot;\""), "{md}");
        assert!(md.contains("description=\"fmi3Error\""), "{md}");
        assert!(md.contains("causality=\"independent\""), "{md}");
        assert_eq!(md.matches("<Float64 ").count(), 3);
    }

    #[test]
    fn a_table_using_the_time_reference_or_a_dangling_index_is_refused_by_name() {
        let vars = [var(1, "u", TIME_VR, VarType::Real, Causality::Input)];
        let e = model_description(&Sources {
            fmi2_xml: XML,
            variables: &vars,
            model_identifier: "m3",
        })
        .unwrap_err();
        assert!(e.to_string().contains("u has value reference 0"), "{e}");
        let vars = [var(1, "u", 7, VarType::Real, Causality::Input)];
        let e = model_description(&Sources {
            fmi2_xml: XML,
            variables: &vars,
            model_identifier: "m3",
        })
        .unwrap_err();
        assert!(
            e.to_string().contains("Outputs: index 2 is no variable"),
            "{e}"
        );
    }
}
