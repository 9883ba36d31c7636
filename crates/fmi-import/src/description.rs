//! What an importer reads from an FMU's `modelDescription.xml`: the GUID, the
//! co-simulation model identifier (the binary's file name), the declared log categories,
//! whether a model-exchange interface is declared, and each scalar variable's name, value
//! reference, causality, type and declared range.

use std::path::Path;

use quick_xml::events::{BytesStart, Event};

use crate::Error;

/// The base type of a scalar variable (its child element).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Type {
    Real,
    Integer,
    Boolean,
    String,
    Enumeration,
}

/// One `ScalarVariable`.
#[derive(Debug, Clone, PartialEq)]
pub struct Variable {
    pub name: String,
    pub value_reference: u32,
    /// The `causality` attribute (`local` when absent, as the standard says).
    pub causality: String,
    pub ty: Type,
    /// The type element's `min` and `max` attributes, where declared.
    pub min: Option<f64>,
    pub max: Option<f64>,
}

/// The parts of a model description an importer of a co-simulation FMU needs.
#[derive(Debug, Clone, PartialEq)]
pub struct ModelDescription {
    pub guid: String,
    pub model_identifier: String,
    /// The names of `LogCategories/Category`, in order.
    pub log_categories: Vec<String>,
    /// Whether a `ModelExchange` element is present.
    pub model_exchange: bool,
    /// The co-simulation capability `canInterpolateInputs` (false when absent).
    pub can_interpolate_inputs: bool,
    pub variables: Vec<Variable>,
}

impl ModelDescription {
    /// Reads `path`.
    pub fn read(path: &Path) -> Result<ModelDescription, Error> {
        let err = |reason: String| Error::File {
            path: path.to_path_buf(),
            reason,
        };
        let text = std::fs::read_to_string(path).map_err(|e| err(e.to_string()))?;
        ModelDescription::parse(&text).map_err(err)
    }

    /// Parses the XML text.
    pub fn parse(xml: &str) -> Result<ModelDescription, String> {
        let mut reader = quick_xml::Reader::from_str(xml);
        let (mut guid, mut id) = (None, None);
        let mut variables = Vec::new();
        let mut log_categories = Vec::new();
        let mut model_exchange = false;
        let mut can_interpolate_inputs = false;
        // The variable whose type element is awaited: (name, vr, causality).
        let mut open: Option<(String, u32, String)> = None;
        loop {
            let event = reader
                .read_event()
                .map_err(|e| format!("XML error at byte {}: {e}", reader.buffer_position()))?;
            let e = match &event {
                Event::Start(e) | Event::Empty(e) => e,
                Event::Eof => break,
                _ => continue,
            };
            match e.name().as_ref() {
                b"fmiModelDescription" => guid = Some(attr(e, "guid")?),
                b"CoSimulation" => {
                    id = Some(attr(e, "modelIdentifier")?);
                    can_interpolate_inputs =
                        opt_attr(e, "canInterpolateInputs")?.is_some_and(|v| v == "true");
                }
                b"ModelExchange" => model_exchange = true,
                b"Category" => log_categories.push(attr(e, "name")?),
                b"ScalarVariable" => {
                    let name = attr(e, "name")?;
                    let vr = attr(e, "valueReference")?
                        .parse()
                        .map_err(|_| format!("variable {name}: valueReference is not a u32"))?;
                    let causality = opt_attr(e, "causality")?.unwrap_or_else(|| "local".into());
                    open = Some((name, vr, causality));
                }
                tag => {
                    let ty = match tag {
                        b"Real" => Type::Real,
                        b"Integer" => Type::Integer,
                        b"Boolean" => Type::Boolean,
                        b"String" => Type::String,
                        b"Enumeration" => Type::Enumeration,
                        _ => continue,
                    };
                    if let Some((name, value_reference, causality)) = open.take() {
                        let bound = |key: &str| -> Result<Option<f64>, String> {
                            opt_attr(e, key)?
                                .map(|v| {
                                    v.trim().parse::<f64>().map_err(|_| {
                                        format!("variable {name}: {key} = {v:?} is not a number")
                                    })
                                })
                                .transpose()
                        };
                        let (min, max) = (bound("min")?, bound("max")?);
                        variables.push(Variable {
                            name,
                            value_reference,
                            causality,
                            ty,
                            min,
                            max,
                        });
                    }
                }
            }
        }
        Ok(ModelDescription {
            guid: guid.ok_or("no fmiModelDescription element")?,
            model_identifier: id.ok_or("no CoSimulation element: not a co-simulation FMU")?,
            log_categories,
            model_exchange,
            can_interpolate_inputs,
            variables,
        })
    }

    /// The variable called `name`.
    pub fn variable(&self, name: &str) -> Option<&Variable> {
        self.variables.iter().find(|v| v.name == name)
    }
}

fn opt_attr(e: &BytesStart<'_>, key: &str) -> Result<Option<String>, String> {
    let tag = String::from_utf8_lossy(e.name().as_ref()).into_owned();
    match e.try_get_attribute(key) {
        Ok(Some(a)) => a
            .unescape_value()
            .map(|v| Some(v.into_owned()))
            .map_err(|err| format!("{tag} {key}: {err}")),
        Ok(None) => Ok(None),
        Err(err) => Err(format!("{tag}: {err}")),
    }
}

fn attr(e: &BytesStart<'_>, key: &str) -> Result<String, String> {
    let tag = String::from_utf8_lossy(e.name().as_ref()).into_owned();
    opt_attr(e, key)?.ok_or_else(|| format!("{tag} has no {key} attribute"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_identifier_guid_and_typed_variables_are_read() {
        let xml = r#"<?xml version="1.0"?>
<fmiModelDescription fmiVersion="2.0" modelName="m" guid="{1-2}">
  <CoSimulation modelIdentifier="m_id" canInterpolateInputs="true"/>
  <LogCategories><Category name="logA"/><Category name="logB" description="b"/></LogCategories>
  <ModelVariables>
    <ScalarVariable name="u" valueReference="3" causality="input"><Real start="0" min="-1.5" max="2e3"/></ScalarVariable>
    <ScalarVariable name="b" valueReference="7" causality="output"><Boolean/></ScalarVariable>
    <ScalarVariable name="k" valueReference="1"><Integer start="2"/></ScalarVariable>
  </ModelVariables>
</fmiModelDescription>"#;
        let md = ModelDescription::parse(xml).unwrap();
        assert_eq!(
            (md.guid.as_str(), md.model_identifier.as_str()),
            ("{1-2}", "m_id")
        );
        let u = md.variable("u").unwrap();
        assert_eq!(
            (u.value_reference, u.causality.as_str(), u.ty),
            (3, "input", Type::Real)
        );
        assert_eq!(md.variable("b").unwrap().ty, Type::Boolean);
        assert_eq!(md.variable("k").unwrap().causality, "local");
        assert_eq!(md.variables.len(), 3);
        assert_eq!((u.min, u.max), (Some(-1.5), Some(2e3)));
        assert_eq!(md.variable("k").unwrap().min, None);
        assert_eq!(md.log_categories, ["logA", "logB"]);
        assert!(!md.model_exchange && md.can_interpolate_inputs);
        let bad = xml.replace("max=\"2e3\"", "max=\"lots\"");
        assert!(ModelDescription::parse(&bad)
            .unwrap_err()
            .contains("variable u: max"));
    }

    #[test]
    fn a_model_exchange_only_description_is_refused() {
        let xml = r#"<fmiModelDescription guid="g"><ModelExchange modelIdentifier="m"/></fmiModelDescription>"#;
        let both = xml.replace("</fmi", "<CoSimulation modelIdentifier=\"m\"/></fmi");
        let md = ModelDescription::parse(&both).unwrap();
        assert!(md.model_exchange && !md.can_interpolate_inputs);
        assert!(ModelDescription::parse(xml)
            .unwrap_err()
            .contains("CoSimulation"));
    }
}
