//! A system's description: each component's parameters and input start values by their
//! FMI names (what the SSP parameter sets `.ssv` hold), which components are present, the
//! connections (checked against the ones the monolith wires), and the run's settings.
//!
//! JSON form (written by `tools/systems.py` from a shipped `SystemStructure.ssd` and its
//! `.ssv` files):
//!
//! ```text
//! {"components": {"valve": {"p_T": 1e5, ...}, "cylinder": {...}, "supply": {...},
//!                 "controller": {...}},
//!  "connections": [["controller", "u_cmd", "valve", "u_cmd"], ...],
//!  "stop": 0.3, "dt_out": 1e-4, "rtol": 1e-7, "line_delay": 1e-4}
//! ```
//!
//! `valve` and `cylinder` are required; without `supply` the valve's `p_S` start value is a
//! constant supply, without `controller` its `u_cmd` a constant command.
//!
//! **TLM lines.** A port pair (valve A or B to the cylinder, valve S to the supply) is
//! either plainly coupled (`valve.q_A -> cylinder.q_A`, `cylinder.p_A -> valve.p_A`) or a
//! TLM line: each end's wave output into the other end's wave input (`valve.w_A ->
//! cylinder.c_A`, `cylinder.w_A -> valve.c_A`), with the line's impedance `Zc` as the
//! start value of both ends' `Zc` input. Copied once per communication step, that is a
//! lossless line of delay `line_delay` (the step; required when a line is present). The
//! monolith lumps each line (see `crate::system`): its capacitance `T / Zc` becomes the
//! volume `beta T / Zc` added to the chamber at the line's end (the cylinder's `V_A0`,
//! `V_B0`, the supply's `V_S0`, each with that model's `beta`).

use serde_json::Value;

use md_types::{Causality, VarDef, VarType};

/// Why a description is refused.
#[derive(Debug, Clone, PartialEq)]
pub enum SpecError {
    /// Malformed JSON or a field of the wrong kind.
    Format(String),
    /// A name that is not a parameter or input of that component.
    UnknownVariable { component: String, name: String },
    /// A value its component refuses (range, relation).
    Value {
        component: &'static str,
        reason: String,
    },
    /// The connections differ from those the monolith assembles.
    Connections(String),
}

impl std::fmt::Display for SpecError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            SpecError::Format(s) => write!(f, "system description: {s}"),
            SpecError::UnknownVariable { component, name } => {
                write!(
                    f,
                    "system description: {component} has no parameter or input named {name}"
                )
            }
            SpecError::Value { component, reason } => {
                write!(f, "system description, {component}: {reason}")
            }
            SpecError::Connections(s) => write!(f, "system description: connections: {s}"),
        }
    }
}

impl std::error::Error for SpecError {}

/// One component's values: (variable row, value) for each name given.
pub type Values = Vec<(&'static VarDef, f64)>;

/// A parsed description.
#[derive(Debug, Clone, PartialEq)]
pub struct Spec {
    pub valve: Values,
    pub cylinder: Values,
    pub supply: Option<Values>,
    pub controller: Option<Values>,
    pub connections: Vec<[String; 4]>,
    /// Which port pairs are TLM lines (from the connections).
    pub tlm: TlmLines,
    /// The delay of every TLM line (the communication step), s.
    pub line_delay: Option<f64>,
    pub stop: f64,
    pub dt_out: f64,
    pub rtol: f64,
}

/// The port pairs coupled by TLM lines: valve A and B to the cylinder, valve S to the
/// supply.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct TlmLines {
    pub a: bool,
    pub b: bool,
    pub s: bool,
}

impl TlmLines {
    pub fn any(&self) -> bool {
        self.a || self.b || self.s
    }
}

fn number(v: &Value, what: &str) -> Result<f64, SpecError> {
    match v {
        Value::Number(n) => n.as_f64().filter(|x| x.is_finite()),
        Value::Bool(b) => Some(*b as i32 as f64),
        _ => None,
    }
    .ok_or_else(|| SpecError::Format(format!("{what} must be a finite number, not {v}")))
}

fn values(component: &str, v: &Value, table: &'static [VarDef]) -> Result<Values, SpecError> {
    let map = v
        .as_object()
        .ok_or_else(|| SpecError::Format(format!("components.{component} must be an object")))?;
    let mut out = vec![];
    for (name, value) in map {
        let def = table
            .iter()
            .find(|d| {
                d.name == name && matches!(d.causality, Causality::Parameter | Causality::Input)
            })
            .ok_or_else(|| SpecError::UnknownVariable {
                component: component.into(),
                name: name.clone(),
            })?;
        let x = number(value, &format!("{component}.{name}"))?;
        if def.ty == VarType::Integer && x.fract() != 0.0 {
            return Err(SpecError::Format(format!(
                "{component}.{name} is an Integer, not {x}"
            )));
        }
        out.push((def, x));
    }
    Ok(out)
}

impl Spec {
    /// Parses the JSON form.
    pub fn from_json(text: &str) -> Result<Spec, SpecError> {
        let root: Value =
            serde_json::from_str(text).map_err(|e| SpecError::Format(e.to_string()))?;
        let comps = root
            .get("components")
            .and_then(Value::as_object)
            .ok_or_else(|| SpecError::Format("no \"components\" object".into()))?;
        for name in comps.keys() {
            if !["valve", "cylinder", "supply", "controller"].contains(&name.as_str()) {
                return Err(SpecError::Format(format!(
                    "unknown component {name} (the monolith has valve, cylinder, supply, controller)"
                )));
            }
        }
        let need = |n: &str| {
            comps
                .get(n)
                .ok_or_else(|| SpecError::Format(format!("components.{n} is required")))
        };
        let valve = values("valve", need("valve")?, &servovalve::variables::VARIABLES)?;
        let cylinder = values(
            "cylinder",
            need("cylinder")?,
            &cylinder::variables::VARIABLES,
        )?;
        let supply = comps
            .get("supply")
            .map(|v| values("supply", v, &hydraulic_supply::variables::VARIABLES))
            .transpose()?;
        let controller = comps
            .get("controller")
            .map(|v| values("controller", v, &position_controller::variables::VARIABLES))
            .transpose()?;
        let mut connections = vec![];
        for c in root
            .get("connections")
            .and_then(Value::as_array)
            .ok_or_else(|| SpecError::Format("no \"connections\" list".into()))?
        {
            let parts: Vec<String> = c
                .as_array()
                .filter(|a| a.len() == 4)
                .map(|a| {
                    a.iter()
                        .filter_map(|s| s.as_str().map(String::from))
                        .collect()
                })
                .filter(|v: &Vec<String>| v.len() == 4)
                .ok_or_else(|| {
                    SpecError::Format(format!(
                        "a connection must be [from, variable, to, variable], not {c}"
                    ))
                })?;
            connections.push([
                parts[0].clone(),
                parts[1].clone(),
                parts[2].clone(),
                parts[3].clone(),
            ]);
        }
        let setting = |name: &str, default: f64| -> Result<f64, SpecError> {
            root.get(name)
                .map(|v| number(v, name))
                .unwrap_or(Ok(default))
        };
        let is_line = |port: &str| {
            connections
                .iter()
                .any(|c| c[0] == "valve" && c[1] == format!("w_{port}"))
        };
        let tlm = TlmLines {
            a: is_line("A"),
            b: is_line("B"),
            s: is_line("S"),
        };
        let line_delay = root
            .get("line_delay")
            .map(|v| number(v, "line_delay"))
            .transpose()?;
        if tlm.any() && !line_delay.is_some_and(|t| t > 0.0) {
            return Err(SpecError::Format(
                "a TLM line needs \"line_delay\" (the communication step, s), positive".into(),
            ));
        }
        let spec = Spec {
            valve,
            cylinder,
            supply,
            controller,
            connections,
            tlm,
            line_delay,
            stop: setting("stop", 0.1)?,
            dt_out: setting("dt_out", 1e-4)?,
            rtol: setting("rtol", 1e-7)?,
        };
        if !(spec.stop > 0.0 && spec.dt_out > 0.0 && spec.stop / spec.dt_out <= 1e7) {
            return Err(SpecError::Format(format!(
                "stop = {} s and dt_out = {} s must be positive, with at most 1e7 samples",
                spec.stop, spec.dt_out
            )));
        }
        if !(spec.rtol >= 1e-12 && spec.rtol <= 1e-2) {
            return Err(SpecError::Format(format!(
                "rtol = {} must lie in [1e-12, 1e-2]",
                spec.rtol
            )));
        }
        spec.check_connections()?;
        Ok(spec)
    }

    /// The connections the monolith wires for the components present.
    pub fn wired(&self) -> Vec<[&'static str; 4]> {
        let mut w = vec![];
        for (tlm, plain, line) in [
            (
                self.tlm.a,
                [
                    ["valve", "q_A", "cylinder", "q_A"],
                    ["cylinder", "p_A", "valve", "p_A"],
                ],
                [
                    ["valve", "w_A", "cylinder", "c_A"],
                    ["cylinder", "w_A", "valve", "c_A"],
                ],
            ),
            (
                self.tlm.b,
                [
                    ["valve", "q_B", "cylinder", "q_B"],
                    ["cylinder", "p_B", "valve", "p_B"],
                ],
                [
                    ["valve", "w_B", "cylinder", "c_B"],
                    ["cylinder", "w_B", "valve", "c_B"],
                ],
            ),
        ] {
            w.extend(if tlm { line } else { plain });
        }
        if self.supply.is_some() {
            if self.tlm.s {
                w.push(["valve", "w_S", "supply", "c_S"]);
                w.push(["supply", "w_S", "valve", "c_S"]);
            } else {
                w.push(["valve", "q_S", "supply", "q_S"]);
                w.push(["supply", "p_S", "valve", "p_S"]);
            }
        }
        if self.controller.is_some() {
            w.push(["cylinder", "x_p", "controller", "x_p"]);
            w.push(["controller", "u_cmd", "valve", "u_cmd"]);
        }
        w
    }

    fn check_connections(&self) -> Result<(), SpecError> {
        let wired = self.wired();
        let given: Vec<[&str; 4]> = self
            .connections
            .iter()
            .map(|c| [&*c[0], &*c[1], &*c[2], &*c[3]])
            .collect();
        for c in &given {
            if !wired.contains(c) {
                return Err(SpecError::Connections(format!(
                    "{}.{} -> {}.{} is not one the monolith assembles",
                    c[0], c[1], c[2], c[3]
                )));
            }
        }
        for w in &wired {
            if !given.contains(w) {
                return Err(SpecError::Connections(format!(
                    "{}.{} -> {}.{} is missing",
                    w[0], w[1], w[2], w[3]
                )));
            }
        }
        Ok(())
    }
}
