//! The ModelStructure of modelDescription.xml is exact: an output is listed as depending
//! on an input if and only if changing that input changes the output, with the state held
//! (Outputs: at a communication point) or before initialization (InitialUnknowns: the
//! initial values). Checked numerically on the model core, in both drive modes.

use std::collections::{BTreeMap, BTreeSet};

use quick_xml::events::Event;
use quick_xml::Reader;
use servovalve::params::Parameters;
use servovalve::valve::{Inputs, Outputs, Servovalve};
use servovalve::variables::{Causality, VarType, MODEL_DESCRIPTION_XML, VARIABLES};

type Deps = BTreeMap<String, BTreeSet<String>>;

/// (Outputs, InitialUnknowns) as declared: variable name -> names it depends on.
fn declared() -> (Deps, Deps) {
    let name = |idx: usize| VARIABLES[idx - 1].name.to_string();
    let mut reader = Reader::from_str(MODEL_DESCRIPTION_XML);
    let (mut outputs, mut initial) = (Deps::new(), Deps::new());
    let mut section = "";
    loop {
        match reader.read_event().unwrap() {
            Event::Eof => break,
            Event::Start(e) | Event::Empty(e) => match e.name().as_ref() {
                b"Outputs" => section = "outputs",
                b"InitialUnknowns" => section = "initial",
                b"Unknown" => {
                    let mut idx = 0;
                    let mut deps = BTreeSet::new();
                    for a in e.attributes() {
                        let a = a.unwrap();
                        let v = String::from_utf8(a.value.to_vec()).unwrap();
                        match a.key.as_ref() {
                            b"index" => idx = v.parse().unwrap(),
                            b"dependencies" => deps = v.split_whitespace().map(|d| name(d.parse().unwrap())).collect(),
                            _ => {}
                        }
                    }
                    let target = if section == "outputs" { &mut outputs } else { &mut initial };
                    target.insert(name(idx), deps);
                }
                _ => {}
            },
            _ => {}
        }
    }
    (outputs, initial)
}

/// Every output's value as f64 (Booleans as 0/1), by name.
fn values(o: &Outputs) -> BTreeMap<String, f64> {
    VARIABLES
        .iter()
        .filter(|v| v.causality == Causality::Output)
        .map(|v| {
            let x = match v.ty {
                VarType::Boolean => o.boolean(v.vr).map(|b| b as u8 as f64),
                _ => o.real(v.vr),
            };
            (v.name.to_string(), x.unwrap())
        })
        .collect()
}

const INPUTS: [&str; 6] = ["u_cmd", "i_in", "p_S", "p_T", "p_A", "p_B"];

fn perturbed(u: Inputs, which: &str) -> Inputs {
    let mut v = u;
    match which {
        "u_cmd" => v.u_cmd += 0.3,
        "i_in" => v.i_in += 1e-3,
        "p_S" => v.p_S *= 1.02,
        "p_T" => v.p_T += 0.5e5,
        "p_A" => v.p_A *= 1.03,
        "p_B" => v.p_B *= 0.97,
        _ => unreachable!(),
    }
    v
}

/// An operating point with every path active: spool off null, flows through all lands.
fn operating_point() -> Inputs {
    Inputs { u_cmd: 0.5, i_in: 4e-3, p_S: 211e5, p_T: 2e5, p_A: 120e5, p_B: 90e5 }
}

fn add(found: &mut Deps, base: &BTreeMap<String, f64>, moved: &BTreeMap<String, f64>, input: &str) {
    for (name, x) in base {
        if moved[name].to_bits() != x.to_bits() {
            found.entry(name.clone()).or_default().insert(input.to_string());
        } else {
            found.entry(name.clone()).or_default();
        }
    }
}

#[test]
fn output_dependencies_are_exact() {
    let (declared_outputs, _) = declared();
    let mut found = Deps::new();
    for drive in [0, 1] {
        let mut p = Parameters::default();
        p.drive_mode = drive;
        let mut v = Servovalve::new(p).unwrap();
        v.set_inputs(operating_point()).unwrap();
        v.initialize(0.0);
        for k in 1..=30 {
            v.advance_to(k as f64 * 1e-4).unwrap();
        }
        let base = values(&v.outputs());
        for input in INPUTS {
            let mut w = v.clone();
            w.set_inputs(perturbed(operating_point(), input)).unwrap();
            add(&mut found, &base, &values(&w.outputs()), input);
        }
    }
    assert_eq!(found, declared_outputs);
}

#[test]
fn initial_unknown_dependencies_on_inputs_are_exact() {
    let (_, declared_initial) = declared();
    let mut found = Deps::new();
    for drive in [0, 1] {
        let mut p = Parameters::default();
        p.drive_mode = drive;
        let start = |u: Inputs| {
            let mut v = Servovalve::new(p).unwrap();
            v.set_inputs(u).unwrap();
            v.initialize(0.0);
            values(&v.outputs())
        };
        let base = start(operating_point());
        for input in INPUTS {
            add(&mut found, &base, &start(perturbed(operating_point(), input)), input);
        }
    }
    let mut declared_outputs: Deps = declared_initial.into_iter().filter(|(n, _)| found.contains_key(n)).collect();
    // A Boolean flag depends on inputs through a threshold that a small change need not
    // cross: at the start, cavitation follows the pilot pressures, which follow p_S and p_T.
    // For it, the numerical check can only show that what it finds is declared.
    let flag = "cavitation".to_string();
    assert!(found[&flag].is_subset(&declared_outputs[&flag]));
    assert_eq!(declared_outputs[&flag], ["p_S", "p_T"].iter().map(|s| s.to_string()).collect());
    found.remove(&flag);
    declared_outputs.remove(&flag);
    assert_eq!(found, declared_outputs);
}
