//! The cylinder FMU's `documentation/index.html`: what the model is, its ports with a
//! diagram and their sign conventions (against the servovalve, Hopsan and Modelica), how
//! to couple it, what is estimated, and every variable from the generated table.

use std::fmt::Write as _;

use cylinder::variables::{Causality, VarDef, MODEL_DESCRIPTION_XML, VARIABLES};

use crate::doc::{esc, model_description, table};

const PORTS: &str = r#"<pre>
              port A (q_A in | c_A, Zc_A in; p_A, q_A_tlm out)     port B
                       |                                              |
      +----------------v----------------------------------------------v-------+
      |  chamber A  p_A, V_A = V_A0 + A_A x_p  |[]| chamber B  p_B, V_B        |====> rod, mass m
      |                                        |[]|  = V_B0 + A_B (L_s - x_p)  |      load F_L (against +x)
      +----------------------------------------+--+---------------------------+
      x_p = 0 (A-side stop)          piston --> +x_p                 x_p = L_s (B-side stop)
</pre>"#;

/// The whole page.
pub fn index_html() -> String {
    let xml = MODEL_DESCRIPTION_XML;
    let by =
        |c: Causality| -> Vec<&VarDef> { VARIABLES.iter().filter(|v| v.causality == c).collect() };
    let mut o = String::new();
    o.push_str("<!DOCTYPE html>\n<html lang=\"en\">\n<head><meta charset=\"utf-8\"><title>Cylinder FMU</title>\n");
    o.push_str("<style>body{font-family:sans-serif;max-width:80em;margin:auto}table{border-collapse:collapse}td,th{border:1px solid #999;padding:2px 6px;font-size:90%}</style></head>\n<body>\n");
    o.push_str("<h1>Cylinder: double-acting hydraulic cylinder with mass load (FMI 2.0 co-simulation)</h1>\n");
    writeln!(o, "<p>{}.</p>", esc(&model_description(xml))).unwrap();
    o.push_str("<h2>Ports and sign conventions</h2>\n");
    o.push_str(PORTS);
    o.push_str(concat!(
        "<p>All pressures are absolute (Pa). <code>x_p</code> is 0 with chamber A at its dead volume and grows as ",
        "the rod extends; <code>F_L</code> is a load against extension, so that at rest ",
        "<code>p_A A_A - p_B A_B = F_L</code>.</p>\n",
        "<p><b>port_mode = 0</b> (flows in, pressures out): <code>q_A</code>, <code>q_B</code> are the flows INTO the ",
        "chambers, the servovalve FMU's outputs <code>q_A</code>, <code>q_B</code> (positive out of the valve) as they ",
        "are; <code>p_A</code>, <code>p_B</code> go back to the valve's pressure inputs. No output depends directly on ",
        "an input except <code>q_A_tlm</code>, <code>q_B_tlm</code> (= -q_A, -q_B), so this explicit coupling has no ",
        "algebraic loop, but it is only stable while the communication step is short against the chambers' ",
        "hydraulic time scale: with a small chamber (a few cm3, piston near its end) and a 1e-4 s step it goes ",
        "unstable. The FMU then discards the step (fmi2Discard, with a message) as soon as a chamber pressure leaves ",
        "[p_vap - 1 bar, p_max]; it never reports such a state with fmi2OK.</p>\n",
        "<p><b>port_mode = 1</b> (TLM ports, Hopsan's convention for a Q-type component): per port the inputs are the ",
        "line's wave variable <code>c</code> (Pa) and characteristic impedance <code>Zc</code> (Pa s/m3), the outputs ",
        "<code>p_X_tlm</code> and <code>q_X_tlm</code> with <code>p = c + Zc q</code> and <code>q</code> positive OUT ",
        "of the cylinder into the line. The relation is solved with the chambers inside the FMU's stiff solver over ",
        "the step, so the coupling is stable whatever the chamber volume. A lossless line of delay T (the ",
        "communication step) between two such ports needs only <code>c_1 = p_2 + Zc q_2</code> and ",
        "<code>c_2 = p_1 + Zc q_1</code> from the previous communication point; <code>Zc = rho a / A_line</code> ",
        "with the wave speed <code>a = sqrt(beta / rho)</code> (e.g. a 6 mm bore, 850 kg/m3, 1.2 GPa: ",
        "Zc = 3.6e10 Pa s/m3), and the line's length is then <code>a T</code> (0.12 m at 1e-4 s). Each port also ",
        "outputs that wave, <code>w_A = p_A_tlm + Zc_A q_A_tlm</code> (and <code>w_B</code>, in both port modes), so ",
        "a system file that only copies variables carries the line: cylinder <code>w_A</code> -> valve ",
        "<code>c_A</code>, valve <code>w_A</code> -> cylinder <code>c_A</code> (examples/systems/servo_position_tlm); ",
        "the line holds the oil <code>beta T / Zc</code>.</p>\n",
        "<p>Against Modelica (Modelica.Fluid, OpenHydraulics): a Modelica port flow is positive INTO the component, ",
        "so <code>port_A.q = -q_A_tlm</code> (and, in port_mode = 0, = q_A); pressures are the same.</p>\n",
    ));
    o.push_str(concat!(
        "<h2>What is estimated, what is left out</h2>\n<p>The defaults are a generic 40/20 mm x 200 mm cylinder ",
        "with 20 kg; dead volumes, bulk modulus, friction and p_max are estimates (marked <i>Estimate</i>), not ",
        "data of a real cylinder. Leakage is off by default (C_int = C_ext = 0). Left out: seal friction depending on ",
        "pressure (Stribeck), cushioning at the end stops, line and port losses inside the cylinder, temperature.</p>\n",
        "<p><b>Input interpolation</b> (canInterpolateInputs = true): fmi2SetRealInputDerivatives with order 1 gives ",
        "an input's rate at the communication point; the input is then extrapolated linearly, ",
        "<code>u(t) = u + du (t - t_c)</code>, inside the stiff solver and in the port flows' feed-through, over this ",
        "step and the next ones until it is set again (fmi2SetReal resets the derivatives, as FMI 2.0 says). A flow ",
        "ramp into a blocked chamber then gives the exact pressure rise <code>(beta/V) (q0 t + a t^2/2)</code> ",
        "where held steps lag by <code>beta/V a h t/2</code>. With TLM ports a step over which an extrapolated ",
        "<code>Zc</code> would not stay positive is discarded before it starts (fmi2Discard, naming it). ",
        "Extrapolated inputs are not clamped into their declared ranges. Orders other than 1 are refused.</p>\n",
        "<p><b>Directional derivatives</b> (fmi2GetDirectionalDerivative): the outputs' partial derivatives with ",
        "respect to the inputs at the communication point, the state held (FMI 2.0's meaning in co-simulation). ",
        "The chamber pressures are states, so their derivatives with respect to the flows, c and Zc are zero; the ",
        "feed-through is the port flow: <code>dq_A_tlm/dq_A = -1</code> (port_mode = 0), ",
        "<code>dq_A_tlm/dc_A = -1/Zc_A</code> and <code>dq_A_tlm/dZc_A = -q_A_tlm/Zc_A</code> (port_mode = 1). ",
        "A master that needs a chamber's response over a step (about <code>beta h / V</code> per unit inflow) ",
        "gets it from fmi2GetFMUstate / fmi2SetFMUstate and a repeated step.</p>\n",
    ));
    table(&mut o, xml, "Inputs", "Set by the importer before every communication step; held during the step, or extrapolated linearly with the derivatives given by fmi2SetRealInputDerivatives. Outside the declared range: clamped, with fmi2Warning.", &by(Causality::Input));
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
        "(<code>cylinder_in.csv</code>: 5 l/min into A and 3.75 l/min out of B from 10 ms, a 25 Hz cosine of that ",
        "amplitude from 50 ms, a 2 kN load from 60 ms), this binary's result for it (<code>cylinder_ref.csv</code>) ",
        "and the settings (<code>cylinder_ref.opt</code>).</p>\n</body>\n</html>\n"
    ));
    o
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_variable_and_the_sign_conventions_appear() {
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
            "p = c + Zc q",
            "Modelica",
            "Hopsan",
            "fmi2Discard",
            "port_mode = 1",
        ] {
            assert!(html.contains(s), "{s}");
        }
        // Display units come from the cylinder's own XML: its supply-free defaults in bar.
        assert!(html.contains("5000000 (50 bar)"), "p_A0 in bar");
    }
}
