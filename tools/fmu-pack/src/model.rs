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
    /// The FMI 2.0 icon `model.png` (128 x 128 px, drawn by tools/icon.py).
    pub icon: &'static [u8],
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
    icon: include_bytes!("../icons/servovalve.png"),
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
    icon: include_bytes!("../icons/cylinder.png"),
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

/// The supply (its defaults: 30 l/min, relief at 200 bar gauge, 1 m hose, at rest): the
/// draw steps to 10 l/min at 10 ms, to 28 l/min at 40 ms (near the pump's delivery: the
/// relief valve closes) and back to zero at 70 ms.
pub const SUPPLY: Model = Model {
    name: "supply",
    xml: hydraulic_supply::variables::MODEL_DESCRIPTION_XML,
    identifier: hydraulic_supply::variables::MODEL_IDENTIFIER,
    guid: hydraulic_supply::variables::GUID,
    vars: &hydraulic_supply::variables::VARIABLES,
    start: 0.0,
    stop: 0.1,
    step: 1e-4,
    signal: supply_signal,
    jumps: &[10e-3, 40e-3, 70e-3],
    html: crate::doc_supply::index_html,
    library: "libsupply_fmu.so",
    icon: include_bytes!("../icons/supply.png"),
};

fn supply_signal(name: &str, t: f64) -> Option<f64> {
    (name == "q_S").then(|| {
        let lpm = if t < 10e-3 {
            0.0
        } else if t < 40e-3 {
            10.0
        } else if t < 70e-3 {
            28.0
        } else {
            0.0
        };
        lpm / 60000.0
    })
}

/// The controller (its defaults: 1 V/mm, the built-in 20 mm smooth step from 10 ms over
/// 20 ms): the measured position follows the reference 5 ms late (a first-order lag's
/// shape, by hand), so the command rises, saturates and falls back.
pub const CONTROLLER: Model = Model {
    name: "controller",
    xml: position_controller::variables::MODEL_DESCRIPTION_XML,
    identifier: position_controller::variables::MODEL_IDENTIFIER,
    guid: position_controller::variables::GUID,
    vars: &position_controller::variables::VARIABLES,
    start: 0.0,
    stop: 0.1,
    step: 1e-4,
    signal: controller_signal,
    jumps: &[],
    html: crate::doc_controller::index_html,
    library: "libcontroller_fmu.so",
    icon: include_bytes!("../icons/controller.png"),
};

fn controller_signal(name: &str, t: f64) -> Option<f64> {
    let p = position_controller::Parameters::default();
    (name == "x_p").then(|| position_controller::law::reference(&p, t - 5e-3))
}

/// The model called `name`.
pub fn by_name(name: &str) -> Option<&'static Model> {
    [&SERVOVALVE, &CYLINDER, &SUPPLY, &CONTROLLER]
        .into_iter()
        .find(|m| m.name == name)
}
