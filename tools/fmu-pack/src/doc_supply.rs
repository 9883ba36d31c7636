//! The supply FMU's `documentation/index.html`: the model, its port with a diagram and
//! its sign convention (against the servovalve, Hopsan and Modelica), how to couple it,
//! what is estimated, and every variable from the generated table.

use std::fmt::Write as _;

use hydraulic_supply::variables::{Causality, VarDef, MODEL_DESCRIPTION_XML, VARIABLES};

use crate::doc::{esc, model_description, table};

const PORTS: &str = r#"<pre>
   tank p_T                                                       outlet = the consumer's P port
     |                                                               (q_S in, p_S out)
  +--+---------------+       pressure line L_l, d_l          +----------v-----------+
  | pump Q_p, C_pl   |  p_P    R_l (hose + filter R_f), I_l  | outlet volume V_S    |---> servovalve p_S
  | relief p_cr, K_rv|------------------- q_l -------------->| (line's oil + V_S0)  |<--- servovalve q_S
  | volume V_P       |                                       |  p_S                 |
  +------------------+                                       +----------------------+
</pre>"#;

/// The whole page.
pub fn index_html() -> String {
    let xml = MODEL_DESCRIPTION_XML;
    let by =
        |c: Causality| -> Vec<&VarDef> { VARIABLES.iter().filter(|v| v.causality == c).collect() };
    let mut o = String::new();
    o.push_str("<!DOCTYPE html>\n<html lang=\"en\">\n<head><meta charset=\"utf-8\"><title>Hydraulic supply FMU</title>\n");
    o.push_str("<style>body{font-family:sans-serif;max-width:80em;margin:auto}table{border-collapse:collapse}td,th{border:1px solid #999;padding:2px 6px;font-size:90%}</style></head>\n<body>\n");
    o.push_str(
        "<h1>Hydraulic supply: pump, relief valve and pressure line (FMI 2.0 co-simulation)</h1>\n",
    );
    writeln!(o, "<p>{}.</p>", esc(&model_description(xml))).unwrap();
    o.push_str("<h2>Port and sign convention</h2>\n");
    o.push_str(PORTS);
    o.push_str(concat!(
        "<p>All pressures are absolute (Pa). The outlet is a C-type port: the consumer's flow <code>q_S</code> ",
        "(positive OUT of the supply into the consumer) is the input, the outlet pressure <code>p_S</code> the output. ",
        "This is the complement of the servovalve FMU's supply port, so the master connects valve <code>q_S</code> -> ",
        "supply <code>q_S</code> and supply <code>p_S</code> -> valve <code>p_S</code> with no sign change. In Hopsan's ",
        "terms the outlet volume is a C-component seen through plain signals; in Modelica a port flow is positive INTO ",
        "the component, so <code>port.q = -q_S</code>.</p>\n",
        "<p><b>Coupling.</b> No output depends directly on the input (the outlet pressure is a state), so the explicit ",
        "coupling has no algebraic loop. It is stable while the consumer's flow-pressure coefficient K = dq_S/dp_S times ",
        "<code>beta h / V_S</code> stays well below one (with the defaults, V_S = 98.5 cm3, and the servovalve fully ",
        "open, about 0.03 at h = 1e-4 s). A step that ends non-physical (a pressure below vapour pressure by more than ",
        "1 bar or above p_max, a non-finite value) is <b>fmi2Discard</b> with the reason; it is never fmi2OK. ",
        "<code>init_mode = 1</code> starts in the steady state of the start value of <code>q_S</code>: give it the ",
        "consumer's initial flow so that the system starts at rest.</p>\n",
        "<p><b>port_mode = 1</b> (a TLM port, Hopsan's convention, as the valve's and the cylinder's): the inputs are ",
        "the line's wave variable <code>c_S</code> and impedance <code>Zc_S</code>, the outputs <code>p_S_tlm</code>, ",
        "<code>q_S_tlm</code> (positive OUT of the supply) with <code>p_S = c_S + Zc_S q_S_tlm</code> inside the stiff ",
        "solver, and the wave it sends into the line, <code>w_S = p_S_tlm + Zc_S q_S_tlm</code> (in both modes). ",
        "Connecting supply <code>w_S</code> -> valve <code>c_S</code> and valve <code>w_S</code> -> supply ",
        "<code>c_S</code> (the valve with <code>port_mode = 2</code>) makes a lossless line of delay one communication ",
        "step h, holding the oil <code>beta h / Zc_S</code>; a system file that only copies variables carries it ",
        "(examples/systems/servo_position_tlm). <code>init_mode = 1</code> then starts in the steady state behind the ",
        "line (the draw where <code>p_S = c_S + Zc_S q</code>). Directional derivatives (outputs with respect to the ",
        "inputs, the state held): only <code>q_S_tlm</code> and <code>w_S</code> feed through.</p>\n",
        "<h2>What is estimated, what is left out</h2>\n<p>Every default is an estimate of a generic 30 l/min power ",
        "unit with a 200 bar (gauge) relief valve and a 1 m x 10 mm hose, not data of a real one. The relief valve is a ",
        "static characteristic (no poppet dynamics, no hysteresis); the pump delivers a constant displacement flow (no ",
        "flow ripple, no drive dynamics); the line is one lumped segment (laminar friction with a constant viscosity, ",
        "the oil column's inertance, its volume at the outlet), so wave propagation in a long line (its quarter-wave ",
        "resonance) is not modelled. No input interpolation.</p>\n",
    ));
    table(&mut o, xml, "Inputs", "Set by the importer before every communication step; held during the step. Outside the declared range: clamped, with fmi2Warning.", &by(Causality::Input));
    table(
        &mut o,
        xml,
        "Outputs",
        "Values at the end of each communication step.",
        &by(Causality::Output),
    );
    table(
        &mut o,
        xml,
        "Parameters",
        "Fixed ones are set before initialisation; tunable ones may also change between steps.",
        &by(Causality::Parameter),
    );
    table(
        &mut o,
        xml,
        "Calculated parameters",
        "Derived once from the parameters at initialisation.",
        &by(Causality::CalculatedParameter),
    );
    o.push_str(concat!(
        "<h2>Cross-check files</h2>\n<p><code>documentation/crosscheck/</code> holds an input signal ",
        "(<code>supply_in.csv</code>: the draw steps to 10 l/min at 10 ms, to 28 l/min at 40 ms and back to zero at ",
        "70 ms), this binary's result for it (<code>supply_ref.csv</code>) and the settings (<code>supply_ref.opt</code>).</p>\n</body>\n</html>\n"
    ));
    o
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_variable_and_the_sign_convention_appear() {
        let html = index_html();
        for v in VARIABLES {
            assert!(
                html.contains(&format!(
                    "<code>{}</code></td><td>{}</td>",
                    esc(v.name),
                    v.vr
                )),
                "{}",
                v.name
            );
        }
        for s in [
            "Modelica",
            "Hopsan",
            "fmi2Discard",
            "init_mode = 1",
            "<pre>",
        ] {
            assert!(html.contains(s), "{s}");
        }
    }
}
