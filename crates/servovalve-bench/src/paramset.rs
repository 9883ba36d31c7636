//! Parameter-set files: a list of the FMU's parameters by name with their values (SI
//! units, the FMU's), written as `.json`, `.csv` (`name,value,unit`) or an SSP 1.0
//! parameter set (`.ssv`, `ssv:ParameterSet` with one `ssv:Real` or `ssv:Integer` per
//! parameter), and read back from `.json` or `.csv` as `NAME=VALUE` assignments for the
//! CLI's `--params FILE` (the same as giving each as `--param`).
//!
//! The JSON form is `{"model", "guid", "description", ..., "parameters": [{"name", "value",
//! "unit"}]}`; other keys (a sizing's datasheet and figures) are carried along and ignored
//! by the reader. An fmpy user passes `{q["name"]: q["value"] for q in parameters}` as
//! `start_values`.

use std::path::Path;

use serde_json::{json, Map, Value};

use servovalve::variables::{by_name, Causality, VarType, GUID, MODEL_IDENTIFIER};
use servovalve_data::files;

/// A parameter set to write.
#[derive(Debug, Clone, PartialEq)]
pub struct ParameterSet {
    pub name: String,
    pub description: String,
    /// Parameters by their modelDescription.xml name, SI values.
    pub values: Vec<(String, f64)>,
    /// Further top-level JSON keys (ignored in .csv and .ssv).
    pub extra: Map<String, Value>,
}

/// The unit of a variable in modelDescription.xml ("" if none).
pub fn unit_of(name: &str) -> &'static str {
    by_name(name).and_then(|v| v.unit).unwrap_or("")
}

fn is_integer(name: &str) -> bool {
    by_name(name).is_some_and(|v| v.ty == VarType::Integer)
}

fn xml_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// The file's text for its extension (`json`, `csv` or `ssv`).
pub fn render(set: &ParameterSet, ext: &str) -> Result<String, String> {
    Ok(match ext {
        "json" => {
            let mut m = Map::new();
            m.insert("model".into(), json!(MODEL_IDENTIFIER));
            m.insert("guid".into(), json!(GUID));
            m.insert("name".into(), json!(set.name));
            m.insert("description".into(), json!(set.description));
            for (k, v) in &set.extra {
                m.insert(k.clone(), v.clone());
            }
            m.insert(
                "parameters".into(),
                set.values
                    .iter()
                    .map(|(n, v)| {
                        let value = if is_integer(n) {
                            json!(*v as i64)
                        } else {
                            json!(v)
                        };
                        json!({"name": n, "value": value, "unit": unit_of(n)})
                    })
                    .collect(),
            );
            serde_json::to_string_pretty(&Value::Object(m)).expect("a JSON value serialises") + "\n"
        }
        "csv" => {
            let mut t = String::from("name,value,unit\n");
            for (n, v) in &set.values {
                let value = if is_integer(n) {
                    format!("{}", *v as i64)
                } else {
                    format!("{v:e}")
                };
                t += &format!("{n},{value},{}\n", unit_of(n));
            }
            t
        }
        "ssv" => {
            let mut t = String::from("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
            t += &format!(
                "<ssv:ParameterSet xmlns:ssv=\"http://ssp-standard.org/SSP1/SystemStructureParameterValues\" version=\"1.0\" name=\"{}\" description=\"{}\">\n  <ssv:Parameters>\n",
                xml_escape(&set.name),
                xml_escape(&set.description)
            );
            for (n, v) in &set.values {
                let value = if is_integer(n) {
                    format!("<ssv:Integer value=\"{}\"/>", *v as i64)
                } else {
                    // {:e} is the shortest form that reads back to the same double.
                    format!("<ssv:Real value=\"{v:e}\"/>")
                };
                t += &format!(
                    "    <ssv:Parameter name=\"{}\">{value}</ssv:Parameter>\n",
                    xml_escape(n)
                );
            }
            t += "  </ssv:Parameters>\n</ssv:ParameterSet>\n";
            t
        }
        _ => {
            return Err(format!(
                "the extension must be .json, .csv or .ssv, not '{ext}'"
            ))
        }
    })
}

/// The extension of `path`, lower case.
pub fn extension(path: &Path) -> String {
    path.extension()
        .map(|e| e.to_string_lossy().to_lowercase())
        .unwrap_or_default()
}

/// Writes the set by the file's extension, atomically; returns whether a file was replaced.
pub fn write(path: &Path, set: &ParameterSet) -> Result<bool, String> {
    let text = render(set, &extension(path))
        .map_err(|e| format!("{}: {e}", servovalve_data::files::shown_path(path)))?;
    files::write_atomic(path, text.as_bytes()).map_err(|e| e.to_string())
}

/// The `NAME=VALUE` assignments of a parameter-set file (`.json` as written here or by
/// `servovalve diagnose --params-out`, or `.csv` with a `name,value[,unit]` header). Every
/// name must be a settable parameter of the model.
pub fn read_assignments(path: &Path) -> Result<Vec<String>, String> {
    let text = files::read_text(path, 4 << 20).map_err(|e| e.to_string())?;
    let text = text.trim_start_matches('\u{feff}');
    let at = |m: String| format!("{}: {m}", servovalve_data::files::shown_path(path));
    let pairs: Vec<(String, String)> = match extension(path).as_str() {
        "json" => {
            let v = files::parse_json(text).map_err(|e| at(format!("not valid JSON: {e}")))?;
            let list = v
                .get("parameters")
                .and_then(Value::as_array)
                .ok_or_else(|| at("no \"parameters\" list".into()))?;
            list.iter()
                .enumerate()
                .map(|(k, q)| {
                    let name = q.get("name").and_then(Value::as_str);
                    let value = q.get("value").filter(|v| v.is_number());
                    match (name, value) {
                        (Some(n), Some(v)) => Ok((n.to_string(), v.to_string())),
                        _ => Err(at(format!(
                            "parameters[{k}] needs a \"name\" and a numeric \"value\""
                        ))),
                    }
                })
                .collect::<Result<_, _>>()?
        }
        "csv" => {
            let mut lines = text
                .lines()
                .enumerate()
                .filter(|(_, l)| !l.trim().is_empty());
            match lines.next() {
                Some((_, h)) if h.split(',').map(str::trim).take(2).eq(["name", "value"]) => {}
                _ => {
                    return Err(at(
                        "the first line must be the header name,value[,unit]".into()
                    ))
                }
            }
            lines
                .map(|(k, l)| {
                    let mut f = l.split(',').map(str::trim);
                    match (f.next(), f.next()) {
                        (Some(n), Some(v)) if !n.is_empty() => Ok((n.to_string(), v.to_string())),
                        _ => Err(at(format!("line {}: not name,value", k + 1))),
                    }
                })
                .collect::<Result<_, _>>()?
        }
        other => {
            return Err(at(format!(
                "parameter sets are read from .json or .csv, not '.{other}'"
            )))
        }
    };
    for (n, _) in &pairs {
        match by_name(n) {
            Some(v) if v.causality == Causality::Parameter => {}
            _ => return Err(at(format!("'{n}' is not a parameter of the model"))),
        }
    }
    // An integer parameter written as 1.0 or 1e0 is still that integer.
    let integral = |n: &str, v: String| match v.parse::<f64>() {
        Ok(x) if is_integer(n) && x.fract() == 0.0 && x.abs() < 2e9 => format!("{}", x as i64),
        _ => v,
    };
    Ok(pairs
        .into_iter()
        .map(|(n, v)| format!("{n}={}", integral(&n, v)))
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;
    use servovalve::params::Parameters;

    #[test]
    fn a_written_json_and_csv_read_back_to_the_same_values() {
        let dir = std::env::temp_dir().join(format!("paramset-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let set = ParameterSet {
            name: "t".into(),
            description: "d".into(),
            values: vec![
                ("w".into(), 0.0123456789012345),
                ("drive_mode".into(), 1.0),
                ("x_10".into(), -1.5e-6),
            ],
            extra: Map::new(),
        };
        for ext in ["json", "csv"] {
            let path = dir.join(format!("set.{ext}"));
            write(&path, &set).unwrap();
            let mut p = Parameters::default();
            crate::simulate::apply_assignments(&mut p, &read_assignments(&path).unwrap()).unwrap();
            assert_eq!(
                (p.w, p.drive_mode, p.x_10),
                (0.0123456789012345, 1, -1.5e-6),
                "{ext}"
            );
        }
        let ssv = render(&set, "ssv").unwrap();
        assert!(ssv.contains("<ssv:Parameter name=\"drive_mode\"><ssv:Integer value=\"1\"/>"));
        assert!(ssv.contains("<ssv:Real value=\"-1.5e-6\"/>"));
        std::fs::write(
            dir.join("bad.json"),
            r#"{"parameters": [{"name": "u_cmd", "value": 1}]}"#,
        )
        .unwrap();
        assert!(read_assignments(&dir.join("bad.json"))
            .unwrap_err()
            .contains("'u_cmd' is not a parameter"));
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
