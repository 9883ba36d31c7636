//! The FMUs fmu-pack can package (`--model`), each with what its archive needs: the
//! verbatim modelDescription.xml and the variable table generated from it, the GUID and
//! model identifier, the cross-check experiment, and the documentation page.

use servovalve::variables::VarDef;

/// One packageable FMU.
pub struct Model {
    /// The `--model` name.
    pub name: &'static str,
    pub xml: &'static str,
    pub identifier: &'static str,
    pub guid: &'static str,
    pub vars: &'static [VarDef],
    /// The cross-check experiment: start, stop, communication step (s).
    pub start: f64,
    pub stop: f64,
    pub step: f64,
    /// The input `name` at time `t`; None: its start value.
    pub signal: fn(&str, f64) -> Option<f64>,
    /// The times at which the signal steps (two rows in the input table).
    pub jumps: &'static [f64],
    /// The whole `documentation/index.html`.
    pub html: fn() -> String,
    /// The name of the cargo-built library, for the error message of a wrong one.
    pub library: &'static str,
}

/// The servovalve: a 0-100 % command step at 1 ms, then a 250 Hz sine of 5 V +- 2.5 V from
/// 8 ms; 210 bar (gauge) supply, ports at their start pressures.
pub const SERVOVALVE: Model = Model {
    name: "servovalve",
    xml: servovalve::variables::MODEL_DESCRIPTION_XML,
    identifier: servovalve::variables::MODEL_IDENTIFIER,
    guid: servovalve::variables::GUID,
    vars: &servovalve::variables::VARIABLES,
    start: 0.0,
    stop: 0.02,
    step: 1e-4,
    signal: servovalve_signal,
    jumps: &[1e-3, 8e-3],
    html: crate::doc::index_html,
    library: "libservovalve_fmu.so",
};

fn servovalve_signal(name: &str, t: f64) -> Option<f64> {
    (name == "u_cmd").then(|| {
        if t < 1e-3 {
            0.0
        } else if t < 8e-3 {
            10.0
        } else {
            5.0 + 2.5 * (2.0 * std::f64::consts::PI * 250.0 * (t - 8e-3)).sin()
        }
    })
}

/// The cylinder (port_mode 0, its defaults: 40/20 mm, 20 kg, mid-stroke, balanced): 5 l/min
/// into chamber A from 10 ms (and 3/4 of it out of B, the area ratio), a 25 Hz sine of the
/// same amplitude from 50 ms, a 2 kN load from 60 ms.
pub const CYLINDER: Model = Model {
    name: "cylinder",
    xml: cylinder::variables::MODEL_DESCRIPTION_XML,
    identifier: cylinder::variables::MODEL_IDENTIFIER,
    guid: cylinder::variables::GUID,
    vars: &cylinder::variables::VARIABLES,
    start: 0.0,
    stop: 0.1,
    step: 1e-4,
    signal: cylinder_signal,
    jumps: &[10e-3, 50e-3, 60e-3],
    html: crate::doc_cylinder::index_html,
    library: "libcylinder_fmu.so",
};

fn cylinder_signal(name: &str, t: f64) -> Option<f64> {
    let q_a = |t: f64| {
        let q = 5.0 / 60000.0;
        if t < 10e-3 {
            0.0
        } else if t < 50e-3 {
            q
        } else {
            q * (2.0 * std::f64::consts::PI * 25.0 * (t - 50e-3)).cos()
        }
    };
    match name {
        "q_A" => Some(q_a(t)),
        "q_B" => Some(-0.75 * q_a(t)),
        "F_L" => Some(if t < 60e-3 { 0.0 } else { 2000.0 }),
        _ => None,
    }
}

/// The model called `name`.
pub fn by_name(name: &str) -> Option<&'static Model> {
    [&SERVOVALVE, &CYLINDER].into_iter().find(|m| m.name == name)
}
