//! The position controller FMU's `documentation/index.html`: the control law, its signals
//! with a diagram, how to close the loop in a co-simulation, what is estimated, and every
//! variable from the generated table.

use std::fmt::Write as _;

use position_controller::variables::{Causality, VarDef, MODEL_DESCRIPTION_XML, VARIABLES};

use crate::doc::{esc, model_description, table};

const PORTS: &str = r#"<pre>
   x_ref (ref_mode = 0)  or  built-in smooth step (ref_mode = 1: x_ref0, dx_ref, t_ref, T_ref)
        |
        v  x_set    e = x_set - x_p     +--------------------------+  u_cmd (V)
      (+)------------------------------>| K_p e + K_i z, +-u_max    |---------> servovalve u_cmd
        ^ -                             | dz/dt = e (anti-windup)   |
        |                               +--------------------------+
        +---- x_p (m) <---- cylinder x_p
</pre>"#;

/// The whole page.
pub fn index_html() -> String {
    let xml = MODEL_DESCRIPTION_XML;
    let by =
        |c: Causality| -> Vec<&VarDef> { VARIABLES.iter().filter(|v| v.causality == c).collect() };
    let mut o = String::new();
    o.push_str("<!DOCTYPE html>\n<html lang=\"en\">\n<head><meta charset=\"utf-8\"><title>Position controller FMU</title>\n");
    o.push_str("<style>body{font-family:sans-serif;max-width:80em;margin:auto}table{border-collapse:collapse}td,th{border:1px solid #999;padding:2px 6px;font-size:90%}</style></head>\n<body>\n");
    o.push_str(
        "<h1>Position controller for a valve-controlled cylinder (FMI 2.0 co-simulation)</h1>\n",
    );
    writeln!(o, "<p>{}.</p>", esc(&model_description(xml))).unwrap();
    o.push_str("<h2>Signals</h2>\n");
    o.push_str(PORTS);
    o.push_str(concat!(
        "<p>Signals, not hydraulic ports: <code>x_p</code> in metres (the cylinder FMU's <code>x_p</code>, positive ",
        "extending), <code>u_cmd</code> in volts (the servovalve FMU's <code>u_cmd</code>; a positive command moves the ",
        "spool to supply-to-A, so a positive error extends the rod: the loop's sign is negative feedback as wired).</p>\n",
        "<p><b>Step.</b> The controller's state is the error integral <code>z</code>; a communication step integrates ",
        "the error exactly with the measured position held (the built-in reference in closed form), so the result does ",
        "not depend on a solver. Saturation: the command is limited to <code>+-u_max</code> and the integral holds while ",
        "the command is saturated and the error would drive it further (decided at the start of each step). ",
        "<code>u_cmd</code> depends directly on <code>x_p</code> (proportional feed-through, declared in ",
        "ModelStructure): in a Jacobi master the command then lags the position by one communication step, a phase lag ",
        "of 360 f h degrees (0.14 deg at 40 Hz and 1e-4 s), negligible against the loop's bandwidth.</p>\n",
        "<h2>What is estimated</h2>\n<p>The default gains (1 V/mm) are a starting point for the project's default ",
        "valve and cylinder (position-loop gain about 40 1/s, far below the hydraulic natural frequency), not a tuned ",
        "design. No sensor dynamics, no velocity or pressure feedback, no feed-forward.</p>\n",
    ));
    table(&mut o, xml, "Inputs", "Set by the importer before every communication step; held during the step. Outside the declared range: clamped, with fmi2Warning.", &by(Causality::Input));
    table(
        &mut o,
        xml,
        "Outputs",
        "Values at the current communication point.",
        &by(Causality::Output),
    );
    table(
        &mut o,
        xml,
        "Parameters",
        "Fixed ones are set before initialisation; tunable ones may also change between steps.",
        &by(Causality::Parameter),
    );
    o.push_str(concat!(
        "<h2>Cross-check files</h2>\n<p><code>documentation/crosscheck/</code> holds an input signal ",
        "(<code>controller_in.csv</code>: the measured position following the reference with a lag), this binary's ",
        "result for it (<code>controller_ref.csv</code>) and the settings (<code>controller_ref.opt</code>).</p>\n</body>\n</html>\n"
    ));
    o
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_variable_and_the_loop_sign_appear() {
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
            "negative feedback",
            "anti-windup",
            "ModelStructure",
            "<pre>",
        ] {
            assert!(html.contains(s), "{s}");
        }
    }
}
