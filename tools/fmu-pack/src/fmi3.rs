//! The FMI 3.0 archive (`--fmi3`): a model's FMI 3.0 co-simulation FMU, e.g.
//! `servovalve-fmi3.fmu`. Its modelDescription.xml is written by `fmi3::md` from the same
//! XML and variable table as the FMI 2.0 archive's (value references, names, units, start
//! values and ModelStructure are the FMI 2.0 FMU's); the binary is the model's `-fmu3`
//! crate (crates/servovalve-fmu3, cylinder-fmu3, supply-fmu3, controller-fmu3) as
//! `binaries/x86_64-linux/<id>_fmi3.so` (and with `--win64-lib`
//! `binaries/x86_64-windows/<id>_fmi3.dll`, FMI 3.0's platform tuples), and
//! `documentation/index.html` lists what the FMI 3.0 build supports and its variables.
//! No cross-check files: the project's importer (crate fmi-import) speaks FMI 2.0 only;
//! tests/python/test_fmi3.py runs this archive in fmpy against the FMI 2.0 one instead.

use std::fmt::Write as _;
use std::path::Path;

use crate::model::Model;

/// Ok if the library exports every FMI 3.0 function of the call table (their names are in
/// its dynamic symbol table), else the first missing one: a wrong library (the FMI 2.0
/// cdylib) is refused before it is packed.
fn check_exports(bytes: &[u8], what: &str, m: &Model) -> Result<(), String> {
    let missing: Vec<&str> = fmi3::state_machine::TABLE
        .iter()
        .map(|r| r.name)
        .filter(|n| !bytes.windows(n.len()).any(|w| w == n.as_bytes()))
        .collect();
    match missing.first() {
        None => Ok(()),
        Some(n) => Err(format!(
            "{what} does not export {n} ({} of the {} FMI 3.0 functions missing): is it the {}'s FMI 3.0 library (lib{}_fmu3.so)?",
            missing.len(),
            fmi3::state_machine::TABLE.len(),
            m.name,
            m.name
        )),
    }
}

/// Ok if the library holds the model's instantiation token (the FMI 2.0 GUID, which its
/// fmi3InstantiateCoSimulation compares with): another model's library is refused before
/// it is packed (fmu-pack runs no FMI 3.0 instance, so this is the check the FMI 2.0
/// archive's reference run makes).
fn check_token(bytes: &[u8], what: &str, m: &Model) -> Result<(), String> {
    let token = m.guid.as_bytes();
    if bytes.windows(token.len()).any(|w| w == token) {
        Ok(())
    } else {
        Err(format!(
            "{what} does not hold the {}'s instantiation token {}: the library of another model?",
            m.name, m.guid
        ))
    }
}

fn read(path: &Path) -> Result<Vec<u8>, String> {
    std::fs::read(path).map_err(|e| format!("cannot read {}: {e}", path.display()))
}

/// The documentation page: what the FMI 3.0 build is and supports, and its variables.
fn index_html(m: &Model) -> String {
    let name = m.name;
    let mut s = format!("<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>{name} (FMI 3.0)</title></head><body>\n");
    let _ = writeln!(s, "<h1>{name} (FMI 3.0 co-simulation)</h1>");
    let _ = writeln!(s, "<p>The same model, variables, value references and step code as <code>{name}.fmu</code> (FMI 2.0, whose documentation describes the model); only the C interface differs.</p>");
    s += "<p>Supported: Co-Simulation without Event Mode; Float64, Int32 and Boolean variables (the independent variable <code>time</code> has value reference 0); FMU states (get, set, serialize); directional derivatives of the outputs by the inputs. Inputs are held over a communication step (FMI 3.0 has no input derivatives). Refused with fmi3Error and a log line: Event Mode, clocks, Configuration Mode, adjoint and output derivatives, run-time variable dependencies, the Model Exchange and Scheduled Execution functions (fmi3InstantiateModelExchange and fmi3InstantiateScheduledExecution return NULL).</p>\n";
    s += "<h2>Variables</h2>\n<table><tr><th>name</th><th>value reference</th><th>causality</th><th>unit</th><th>description</th></tr>\n";
    let esc = |t: &str| t.replace('&', "&amp;").replace('<', "&lt;");
    for v in m.vars.iter() {
        let _ = writeln!(
            s,
            "<tr><td>{}</td><td>{}</td><td>{:?}</td><td>{}</td><td>{}</td></tr>",
            esc(v.name),
            v.vr,
            v.causality,
            esc(v.unit.unwrap_or("")),
            esc(v.description)
        );
    }
    s + "</table>\n</body></html>\n"
}

/// The archive's entries, in order.
pub fn entries(
    m: &Model,
    lib: &Path,
    win64: Option<&Path>,
) -> Result<Vec<(String, Vec<u8>)>, String> {
    let id = fmi3::md::model_identifier(m.identifier);
    let xml = fmi3::md::model_description(&fmi3::md::Sources {
        fmi2_xml: m.xml,
        variables: m.vars,
        model_identifier: &id,
    })
    .map_err(|e| e.to_string())?;
    let binary = read(lib)?;
    check_exports(&binary, &format!("--lib {}", lib.display()), m)?;
    check_token(&binary, &format!("--lib {}", lib.display()), m)?;
    let mut entries = vec![
        ("modelDescription.xml".to_string(), xml.into_bytes()),
        (format!("binaries/x86_64-linux/{id}.so"), binary),
    ];
    if let Some(w) = win64 {
        let dll = read(w)?;
        crate::check_win64_dll(&dll).map_err(|e| format!("--win64-lib {}: {e}", w.display()))?;
        check_exports(&dll, &format!("--win64-lib {}", w.display()), m)?;
        check_token(&dll, &format!("--win64-lib {}", w.display()), m)?;
        entries.push((format!("binaries/x86_64-windows/{id}.dll"), dll));
    }
    // FMI 3.0's place for the FMU's icon (its 2.0 place, `model.png` at the root, is not
    // part of 3.0's archive layout): the same 128 x 128 drawing as the FMI 2.0 archive's.
    // No terminalsAndIcons.xml: the FMUs declare no terminals, and the standard makes the
    // file optional.
    entries.push(("terminalsAndIcons/icon.png".into(), m.icon.to_vec()));
    entries.push((
        "documentation/index.html".into(),
        index_html(m).into_bytes(),
    ));
    Ok(entries)
}

/// The outputs of the table (for the tests).
#[cfg(test)]
fn outputs(m: &Model) -> Vec<&'static servovalve::variables::VarDef> {
    use servovalve::variables::Causality;
    m.vars
        .iter()
        .filter(|v| v.causality == Causality::Output)
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_fmi3_archives_hold_the_generated_xml_and_refuse_the_fmi2_library() {
        let exe = std::env::current_exe().unwrap();
        let dir = exe.parent().unwrap();
        let m = &crate::model::SERVOVALVE;
        let e = entries(m, &dir.join("libservovalve_fmu3.so"), None).unwrap();
        let names: Vec<&str> = e.iter().map(|(n, _)| n.as_str()).collect();
        assert_eq!(
            names,
            [
                "modelDescription.xml",
                "binaries/x86_64-linux/servovalve_fmi3.so",
                "terminalsAndIcons/icon.png",
                "documentation/index.html"
            ]
        );
        let xml = String::from_utf8(e[0].1.clone()).unwrap();
        assert!(xml.contains("fmiVersion=\"3.0\""));
        assert!(xml.contains(&format!("instantiationToken=\"{}\"", m.guid)));
        // One <Output> per output of the table, by value reference.
        for v in outputs(m) {
            assert!(
                xml.contains(&format!("<Output valueReference=\"{}\"", v.vr)),
                "{}",
                v.name
            );
        }
        assert_eq!(xml.matches("<Output ").count(), outputs(m).len());
        let wrong = entries(m, &dir.join("libservovalve_fmu.so"), None).unwrap_err();
        assert!(wrong.contains("does not export fmi3"), "{wrong}");
        // Another model: its own identifier and token; the valve's library is refused.
        let e = entries(
            &crate::model::CYLINDER,
            &dir.join("libservovalve_fmu3.so"),
            None,
        )
        .unwrap_err();
        assert!(e.contains("instantiation token"), "{e}");
        let cyl = entries(
            &crate::model::CYLINDER,
            &dir.join("libcylinder_fmu3.so"),
            None,
        )
        .unwrap();
        assert_eq!(cyl[1].0, "binaries/x86_64-linux/cylinder_fmi3.so");
        let xml = String::from_utf8(cyl[0].1.clone()).unwrap();
        assert!(xml.contains("modelIdentifier=\"cylinder_fmi3\""));
        assert!(xml.contains(&format!(
            "instantiationToken=\"{}\"",
            crate::model::CYLINDER.guid
        )));
    }
}
