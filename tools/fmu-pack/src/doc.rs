//! `documentation/index.html`: the FMU's user documentation, generated from the variable
//! table (`servovalve::variables::VARIABLES`, itself generated from modelDescription.xml),
//! so that names, units, defaults, ranges and meanings cannot drift from the interface.
//!
//! Besides the tables it states what the model is, which defaults are estimates, and
//! which effects the base model leaves out (with whether this FMU can add each one back,
//! decided by whether its parameters exist in the table).

use std::fmt::Write as _;

use servovalve::effects::EFFECTS;
use servovalve::variables::{Causality, VarDef, MODEL_DESCRIPTION_XML, VARIABLES};

/// The servovalve's display-unit factors (see [`display_factor_in`]).
#[cfg(test)]
fn display_factor(name: &str) -> Option<f64> {
    display_factor_in(MODEL_DESCRIPTION_XML, name)
}

/// The display-unit factors declared in a modelDescription.xml (`<DisplayUnit name factor>`).
pub(crate) fn display_factor_in(xml: &str, name: &str) -> Option<f64> {
    display_attr_in(xml, name, "factor")
}

/// The display unit's `offset` (FMI 2.0: display value = factor x value + offset; 0 when
/// not declared), e.g. degC of K.
pub(crate) fn display_offset_in(xml: &str, name: &str) -> f64 {
    display_attr_in(xml, name, "offset").unwrap_or(0.0)
}

/// An attribute of `<DisplayUnit name="NAME" ...>` as a number.
fn display_attr_in(xml: &str, name: &str, attr_name: &str) -> Option<f64> {
    let key = format!("<DisplayUnit name=\"{name}\"");
    let at = xml.find(&key)? + key.len();
    let rest = &xml[at..];
    let end = rest.find("/>")?;
    let attr = &rest[..end];
    let key = format!(" {attr_name}=\"");
    let f = attr.find(&key)? + key.len();
    let len = attr[f..].find('"')?;
    attr[f..f + len].parse().ok()
}

/// The model's description attribute (the first `description="..."` of the file).
pub(crate) fn model_description(xml: &str) -> String {
    let root = xml.find("<fmiModelDescription").unwrap_or(0);
    let rest = &xml[root..];
    rest.find("description=\"")
        .and_then(|i| {
            let s = &rest[i + 13..];
            s.find('"').map(|j| s[..j].to_string())
        })
        .unwrap_or_default()
}

pub(crate) fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

fn num(x: Option<f64>) -> String {
    x.map(|v| format!("{v}")).unwrap_or_default()
}

/// A value in SI with, when the variable has a display unit, the same in that unit.
fn with_display(xml: &str, v: &VarDef, x: Option<f64>) -> String {
    match (
        x,
        v.display_unit
            .and_then(|d| display_factor_in(xml, d).map(|f| (d, f))),
    ) {
        (Some(x), Some((d, f))) => {
            format!("{x} ({} {d})", trim(x * f + display_offset_in(xml, d)))
        }
        _ => num(x),
    }
}

fn trim(x: f64) -> String {
    let s = format!("{x:.6}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" {
        "0".into()
    } else {
        s.to_string()
    }
}

/// A table of `vars` (units and display units from `xml`) under a heading.
pub(crate) fn table(out: &mut String, xml: &str, title: &str, intro: &str, vars: &[&VarDef]) {
    if vars.is_empty() {
        return;
    }
    writeln!(out, "<h2>{}</h2>\n<p>{}</p>", esc(title), esc(intro)).unwrap();
    out.push_str("<table>\n<tr><th>name</th><th>vr</th><th>type</th><th>causality / variability</th><th>unit</th><th>display unit</th><th>start / default</th><th>range</th><th>meaning</th></tr>\n");
    for v in vars {
        let range = match (v.min, v.max) {
            (None, None) => String::new(),
            (a, b) => format!("[{}, {}]", with_display(xml, v, a), with_display(xml, v, b)),
        };
        let estimate = if v.description.contains("Estimate") {
            " class=\"estimate\""
        } else {
            ""
        };
        writeln!(
            out,
            "<tr{estimate}><td><code>{}</code></td><td>{}</td><td>{:?}</td><td>{:?} / {:?}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>",
            esc(v.name),
            v.vr,
            v.ty,
            v.causality,
            v.variability,
            esc(v.unit.unwrap_or("")),
            esc(v.display_unit.unwrap_or("")),
            esc(&with_display(xml, v, v.start)),
            esc(&range),
            esc(v.description)
        )
        .unwrap();
    }
    out.push_str("</table>\n");
}

/// The whole page.
/// The valve's ports, for the page.
const PORTS: &str = r#"<pre>
   u_cmd (V) or i_in (A)                 p_S in, q_S out (supply S)
          |                                    |
   +------v------------------------------------v------------------+
   |  torque motor, flapper/nozzle pilot, spool (PI on x_s)        |
   |       A: p_A in, q_A out          B: p_B in, q_B out         |  q positive OUT of the valve
   |  (port_mode = 1: c_A, Zc_A in; p_A_tlm, q_A_tlm out, ditto B)|  p = c + Zc q (Hopsan Q-type)
   |  (port_mode = 2: S and T as well: c_S, Zc_S, c_T, Zc_T in)    |
   +------+--------------------------------+-------------+--------+
          | port A                         | port B      | tank T: p_T in, q_T out
</pre>"#;

pub fn index_html() -> String {
    let by =
        |c: Causality| -> Vec<&VarDef> { VARIABLES.iter().filter(|v| v.causality == c).collect() };
    let n_est = VARIABLES
        .iter()
        .filter(|v| v.description.contains("Estimate"))
        .count();
    let mut o = String::new();
    o.push_str("<!DOCTYPE html>\n<html lang=\"en\">\n<head><meta charset=\"utf-8\"><title>Servovalve FMU</title>\n");
    o.push_str("<style>body{font-family:sans-serif;max-width:80em;margin:auto}table{border-collapse:collapse}td,th{border:1px solid #999;padding:2px 6px;font-size:90%}tr.estimate td:last-child{font-style:italic}</style></head>\n<body>\n");
    o.push_str(
        "<h1>Servovalve: two-stage electro-hydraulic servovalve (FMI 2.0 co-simulation)</h1>\n",
    );
    writeln!(
        o,
        "<p>{}.</p>",
        esc(&model_description(MODEL_DESCRIPTION_XML))
    )
    .unwrap();
    o.push_str(concat!(
        "<p>The valve receives pressures at its four hydraulic ports (supply S, tank T, loads A and B, ",
        "all absolute, in Pa) and returns the flows through them (bond-graph causality), so it plugs into a ",
        "larger hydraulic co-simulation. Sign conventions: <code>q_A</code> and <code>q_B</code> are positive ",
        "out of the valve into the load lines; positive command or current gives positive spool ",
        "position <code>x_s</code> and flow from supply to port A. In command drive (<code>drive_mode = 0</code>) ",
        "<code>u_cmd</code> (+-10 V = +-100 % of the rated stroke) goes through the integrated PI spool-position ",
        "controller; in current drive (<code>drive_mode = 1</code>) <code>i_in</code> is the torque-motor current. ",
        "Internally everything is SI; display units (bar, l/min, mm, mA, %) are declared for the importer.</p>\n",
        "<p><b>TLM load ports</b> (<code>port_mode = 1</code>; the default 0 is the pressure-input causality above): ",
        "ports A and B take the wave variable <code>c_A</code>, <code>c_B</code> (Pa) and characteristic impedance ",
        "<code>Zc_A</code>, <code>Zc_B</code> (Pa s/m3) of their lines and return <code>p_A_tlm</code>, ",
        "<code>q_A_tlm</code>, <code>p_B_tlm</code>, <code>q_B_tlm</code> in Hopsan's convention for a Q-type ",
        "component: <code>p = c + Zc q</code> with <code>q</code> positive out of the valve (the same sign as ",
        "<code>q_A</code>); the port pressures are solved from it inside every evaluation of the stiff solver, so a ",
        "master joining the valve to a TLM-ported load (such as the project's cylinder FMU) through lines of delay ",
        "one communication step stays stable whatever the load volume. Modelica's port flow is positive into the ",
        "component: <code>port_A.q = -q_A</code>. With <code>port_mode = 1</code> supply and tank stay pressure ",
        "inputs; with <code>port_mode = 2</code> they are TLM ports too (<code>c_S</code>, <code>Zc_S</code>, ",
        "<code>c_T</code>, <code>Zc_T</code> in; <code>p_S_tlm</code>, <code>q_S_tlm</code>, <code>p_T_tlm</code>, ",
        "<code>q_T_tlm</code> out, the same convention: the valve draws from supply, so <code>q_S_tlm</code> is ",
        "negative), for a pump or accumulator behind a supply hose; the four port pressures are then solved ",
        "together.</p>\n",
        "<p>Each communication step is integrated by a stiff, error-controlled Rosenbrock method (Rodas4) with ",
        "relative tolerance <code>rtol</code>.</p>\n"
    ));
    o.push_str(PORTS);
    o.push_str(concat!(
        "<p><b>Coupling guidance.</b> With <code>port_mode = 0</code> the flows depend directly on the port ",
        "pressures (declared in ModelStructure), so an explicit pressure/flow coupling of a load volume V is ",
        "stable only while <code>K beta h / V</code> stays well below 1, with K = -dq/dp of the metering edge ",
        "(up to about 5e-11 m3/(s Pa) fully open): at h = 1e-4 s, V above about 20 cm3. For a smaller volume ",
        "(a piston near its end stop, a short hose) shorten the step or use <code>port_mode = 1</code> with ",
        "TLM lines computed by the master (<code>c = p + Zc q</code> of the other side), or carried by a system file ",
        "that only copies variables: each port outputs the wave it sends into its line, <code>w_X = p_X_tlm + Zc_X ",
        "q_X_tlm</code>; connect it to the <code>c</code> input of the line's other end, and that end's wave output to ",
        "<code>c_X</code> (a line of delay one communication step h, holding the oil <code>beta h / Zc</code>; ",
        "examples/systems/servo_position_tlm). The supply port is a ",
        "pressure input with port_mode 0 or 1 (port_mode = 2 makes it a TLM port too): a supply volume of some 100 cm3 (the project's supply FMU) couples explicitly at 1e-4 s. ",
        "The project ships a whole position servo (this valve, the cylinder, a supply and a position controller) as ",
        "SSP, OSP and FMU-container files (examples/systems/servo_position).</p>\n"
    ));
    let capabilities: Vec<&str> = [
        (
            "canHandleVariableCommunicationStepSize",
            "variable communication step sizes",
        ),
        (
            "canGetAndSetFMUstate",
            "saving and restoring its state (fmi2Get/SetFMUstate)",
        ),
        ("canSerializeFMUstate", "serialising its state"),
        (
            "canInterpolateInputs",
            "first-order input interpolation (fmi2SetRealInputDerivatives, order 1)",
        ),
        (
            "providesDirectionalDerivative",
            "directional derivatives (fmi2GetDirectionalDerivative: the outputs' partial derivatives \
             with respect to the inputs at the communication point, the state held; the flows \
             follow the pressures at once, the command reaches no flow at once because the spool \
             position is a state, so dq/du_cmd = 0)",
        ),
    ]
    .iter()
    .filter(|(flag, _)| MODEL_DESCRIPTION_XML.contains(&format!("{flag}=\"true\"")))
    .map(|(_, what)| *what)
    .collect();
    if !capabilities.is_empty() {
        writeln!(o, "<p>The FMU supports {}.</p>", capabilities.join(", ")).unwrap();
    }

    o.push_str("<h2>What is estimated</h2>\n");
    writeln!(
        o,
        concat!(
            "<p>No complete published parameter set exists for a MOOG D765. The defaults are a D765-class ",
            "estimate sized with Merritt's rules so that they are physically consistent and meet the catalogue ",
            "figures that could be checked: rated flow 19 l/min at 70 bar valve drop (+-10 %), null leakage ",
            "0.4 to 1.2 l/min at 210 bar, 0-100 % step t90 at most 5 ms, small-signal bandwidth above 500 Hz at ",
            "5 % stroke, pilot pressures at null between 0.4 and 0.6 of supply. {} of the {} variables below are ",
            "marked <i>Estimate</i> in their description. Fit them to your valve before trusting absolute ",
            "numbers.</p>"
        ),
        n_est,
        VARIABLES.len()
    )
    .unwrap();

    o.push_str("<h2>What is left out</h2>\n<p>The base model is the paper's. The paper reports that it fits its bench data to about 100 Hz and misses at 500 Hz; it neglects these effects. Where this FMU has parameters for an effect, their defaults switch it off.</p>\n");
    o.push_str("<table>\n<tr><th>effect</th><th>what</th><th>signature in measured data</th><th>in this FMU</th></tr>\n");
    for e in EFFECTS {
        let (id, what, names, signature) = (e.id, e.description, e.parameters, e.signature);
        let have: Vec<&str> = names
            .iter()
            .copied()
            .filter(|n| {
                VARIABLES
                    .iter()
                    .any(|v| v.name == *n && v.causality == Causality::Parameter)
            })
            .collect();
        let status = if have.is_empty() {
            "not modelled".to_string()
        } else {
            format!(
                "available, off by default: <code>{}</code>",
                have.join("</code>, <code>")
            )
        };
        writeln!(
            o,
            "<tr><td>{id}</td><td>{}</td><td>{}</td><td>{status}</td></tr>",
            esc(what),
            esc(signature)
        )
        .unwrap();
    }
    o.push_str("</table>\n<p>Also outside the model: temperature dependence of the oil, wear, and the dynamics of the supply and load lines (these belong to the importing simulation).</p>\n");

    table(
        &mut o,
        MODEL_DESCRIPTION_XML,
        "Inputs",
        "Set by the importer before every communication step; held during the step.",
        &by(Causality::Input),
    );
    table(
        &mut o,
        MODEL_DESCRIPTION_XML,
        "Outputs",
        "Values at the end of each communication step.",
        &by(Causality::Output),
    );
    table(
        &mut o,
        MODEL_DESCRIPTION_XML,
        "Parameters",
        "Fixed ones are set before initialisation; tunable ones may also change between steps.",
        &by(Causality::Parameter),
    );
    table(
        &mut o,
        MODEL_DESCRIPTION_XML,
        "Calculated parameters",
        "Derived once from the parameters at initialisation.",
        &by(Causality::CalculatedParameter),
    );
    table(
        &mut o,
        MODEL_DESCRIPTION_XML,
        "Model Exchange: continuous states and derivatives",
        "With fmi2ModelExchange the importer's integrator carries these 16 states (fmi2GetContinuousStates order; each followed by its derivative). A state of an effect that is off is constant. Six event indicators: the spool at its two end stops, the flapper at the two nozzles, the current limit (+-). The directional derivatives of the derivatives come from the analytic Jacobian.",
        &by(Causality::Local),
    );

    o.push_str(concat!(
        "<h2>Cross-check files</h2>\n<p><code>documentation/crosscheck/</code> holds, in the FMI cross-check ",
        "layout, an input signal (<code>servovalve_in.csv</code>: a 0-100 % command step at 1 ms, then a ",
        "250 Hz sine about half stroke from 8 ms, 210 bar gauge supply, ports at the start pressure), the ",
        "result of this very binary for it run through its C API (<code>servovalve_ref.csv</code>), and the ",
        "settings (<code>servovalve_ref.opt</code>). An importer that applies the inputs at each communication ",
        "point should reproduce the result to the solver tolerance.</p>\n</body>\n</html>\n"
    ));
    o
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_variable_appears_with_its_unit_and_meaning() {
        let html = index_html();
        for v in VARIABLES {
            assert!(
                html.contains(&format!(
                    "<code>{}</code></td><td>{}</td>",
                    esc(v.name),
                    v.vr
                )),
                "{} missing",
                v.name
            );
            assert!(
                html.contains(&esc(v.description)),
                "description of {} missing",
                v.name
            );
        }
    }

    #[test]
    fn display_units_are_read_from_the_model_description() {
        assert_eq!(display_factor("bar"), Some(1e-5));
        assert_eq!(display_factor("l/min"), Some(60000.0));
        assert_eq!(display_factor("no-such-unit"), None);
        // degC of K: factor 1, offset -273.15 (FMI 2.0 DisplayUnit).
        assert_eq!(display_factor("degC"), Some(1.0));
        assert_eq!(display_offset_in(MODEL_DESCRIPTION_XML, "degC"), -273.15);
        assert_eq!(display_offset_in(MODEL_DESCRIPTION_XML, "bar"), 0.0);
        let html = index_html();
        assert!(html.contains("313.15 (40 degC)"), "T_oil's start in degC");
        // The supply start value is shown in bar as well.
        assert!(index_html().contains("21100000 (211 bar)"));
    }

    #[test]
    fn effects_without_parameters_are_reported_as_not_modelled() {
        let html = index_html();
        // m_f exists in the XML: the flapper mode is available; an effect whose parameters
        // are absent is not.
        assert!(
            html.contains("<tr><td>flapper_mode</td>")
                && html.contains("available, off by default: <code>m_f</code>")
        );
        let missing = EFFECTS.iter().find(|e| {
            e.parameters
                .iter()
                .all(|n| !VARIABLES.iter().any(|v| v.name == *n))
        });
        if let Some(id) = missing.map(|e| e.id) {
            let row = html.split(&format!("<tr><td>{id}</td>")).nth(1).unwrap();
            assert!(row.split("</tr>").next().unwrap().contains("not modelled"));
        }
    }
}
