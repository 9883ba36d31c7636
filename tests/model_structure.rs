//! The ModelStructure of modelDescription.xml is exact: an output is listed as depending
//! on an input if and only if changing that input changes the output, with the state held
//! (Outputs: at a communication point) or before initialization (InitialUnknowns: the
//! initial values). Checked numerically on the model core, in both drive modes and the three
//! port modes (pressure inputs, TLM load ports, all four ports TLM).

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
                // Model Exchange's state derivatives (no dependencies attribute: on every
                // state and input; tests/fmi_me.rs checks their directional derivatives).
                b"Derivatives" => section = "derivatives",
                b"InitialUnknowns" => section = "initial",
                b"Unknown" if section == "derivatives" => {}
                b"Unknown" => {
                    let mut idx = 0;
                    let mut deps = BTreeSet::new();
                    for a in e.attributes() {
                        let a = a.unwrap();
                        let v = String::from_utf8(a.value.to_vec()).unwrap();
                        match a.key.as_ref() {
                            b"index" => idx = v.parse().unwrap(),
                            b"dependencies" => {
                                deps = v
                                    .split_whitespace()
                                    .map(|d| name(d.parse().unwrap()))
                                    .collect()
                            }
                            _ => {}
                        }
                    }
                    let target = if section == "outputs" {
                        &mut outputs
                    } else {
                        &mut initial
                    };
                    // The Model Exchange states and derivatives are initial unknowns on
                    // every known (no dependencies attribute): not a co-simulation list.
                    let n = name(idx);
                    if !(n.starts_with("state.") || n.starts_with("der(")) {
                        target.insert(n, deps);
                    }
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

const INPUTS: [&str; 14] = [
    "u_cmd", "i_in", "p_S", "p_T", "p_A", "p_B", "c_A", "Zc_A", "c_B", "Zc_B", "c_S", "Zc_S",
    "c_T", "Zc_T",
];

fn perturbed(u: Inputs, which: &str) -> Inputs {
    let mut v = u;
    match which {
        "u_cmd" => v.u_cmd += 0.3,
        "i_in" => v.i_in += 1e-3,
        "p_S" => v.p_S *= 1.02,
        "p_T" => v.p_T += 0.5e5,
        "p_A" => v.p_A *= 1.03,
        "p_B" => v.p_B *= 0.97,
        "c_A" => v.c_A *= 1.03,
        "Zc_A" => v.Zc_A *= 1.1,
        "c_B" => v.c_B *= 0.97,
        "Zc_B" => v.Zc_B *= 0.9,
        "c_S" => v.c_S *= 0.98,
        "Zc_S" => v.Zc_S *= 1.2,
        "c_T" => v.c_T += 0.5e5,
        "Zc_T" => v.Zc_T *= 0.8,
        _ => unreachable!(),
    }
    v
}

/// An operating point with every path active: spool off null, flows through all lands.
fn operating_point() -> Inputs {
    Inputs {
        u_cmd: 0.5,
        i_in: 4e-3,
        p_S: 211e5,
        p_T: 2e5,
        p_A: 120e5,
        p_B: 90e5,
        // TLM ports: waves off the port pressures, impedances of a short hose.
        c_A: 100e5,
        Zc_A: 3e10,
        c_B: 70e5,
        Zc_B: 4e10,
        // Supply and tank lines (port_mode = 2).
        c_S: 215e5,
        Zc_S: 2e10,
        c_T: 1e5,
        Zc_T: 1e10,
    }
}

fn add(found: &mut Deps, base: &BTreeMap<String, f64>, moved: &BTreeMap<String, f64>, input: &str) {
    for (name, x) in base {
        if moved[name].to_bits() != x.to_bits() {
            found
                .entry(name.clone())
                .or_default()
                .insert(input.to_string());
        } else {
            found.entry(name.clone()).or_default();
        }
    }
}

#[test]
fn output_dependencies_are_exact() {
    let (declared_outputs, _) = declared();
    let mut found = Deps::new();
    for (drive, port_mode) in [(0, 0), (1, 0), (0, 1), (0, 2)] {
        let p = Parameters {
            drive_mode: drive,
            port_mode,
            ..Default::default()
        };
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
    // The inputs' part of the lists (the states' is checked below).
    let on_inputs: Deps = declared_outputs
        .into_iter()
        .map(|(o, d)| {
            (
                o,
                d.into_iter().filter(|n| !n.starts_with("state.")).collect(),
            )
        })
        .filter(|(_, d): &(String, BTreeSet<String>)| !d.is_empty())
        .collect();
    let found: Deps = found.into_iter().filter(|(_, d)| !d.is_empty()).collect();
    assert_eq!(found, on_inputs);
}

/// Model Exchange: the outputs' dependencies on the continuous states are exact too (an
/// output is listed as depending on a state iff moving that state moves it), over both
/// drives, the three port modes, and every extension on (the states that exist only with
/// them); a state of an effect that is off moves nothing, so the union is taken.
#[test]
fn output_dependencies_on_the_states_are_exact() {
    let (declared_outputs, _) = declared();
    let on_states: Deps = declared_outputs
        .into_iter()
        .map(|(o, d)| {
            (
                o,
                d.into_iter().filter(|n| n.starts_with("state.")).collect(),
            )
        })
        .filter(|(_, d): &(String, BTreeSet<String>)| !d.is_empty())
        .collect();
    let names: Vec<String> = VARIABLES
        .iter()
        .filter(|v| v.name.starts_with("state."))
        .map(|v| v.name.to_string())
        .collect();
    let mut found = Deps::new();
    // Extensions: none, each alone (one can hide another's state: the coil's current
    // replaces the delayed demand), all.
    let ext_sets: [&[&str]; 8] = [
        &[],
        &["m_f"],
        &["L_c"],
        &["tau_m"],
        &["w_h"],
        &["tau_d"],
        &["f_sensor"],
        &["m_f", "L_c", "tau_m", "w_h", "tau_d", "f_sensor"],
    ];
    let mut cases = vec![];
    for ext in ext_sets {
        for (drive, port_mode) in [(0, 0), (1, 0), (0, 1), (0, 2)] {
            cases.push((drive, port_mode, ext));
        }
    }
    for (drive, port_mode, ext) in cases {
        let mut p = Parameters {
            drive_mode: drive,
            port_mode,
            ..Default::default()
        };
        for e in ext {
            match *e {
                "m_f" => p.m_f = 2e-4,
                "L_c" => p.L_c = 0.05,
                "tau_m" => p.tau_m = 2e-4,
                "w_h" => p.w_h = 1e-4,
                "tau_d" => p.tau_d = 1e-4,
                _ => p.f_sensor = 1500.0,
            }
        }
        let mut v = Servovalve::new(p).unwrap();
        v.set_inputs(operating_point()).unwrap();
        v.initialize(0.0);
        for k in 1..=30 {
            v.advance_to(k as f64 * 1e-4).unwrap();
        }
        let base = values(&v.outputs());
        let x0 = v.full_state();
        for (k, name) in names.iter().enumerate() {
            let mut w = v.clone();
            let mut x = x0;
            x[k] += servovalve::valve::me::full_layout().scales()[k] * 1e-3 + x[k].abs() * 1e-6;
            w.set_full_state(&x);
            add(&mut found, &base, &values(&w.outputs()), name);
        }
    }
    if std::env::var("DUMP_STATE_DEPS").is_ok() {
        let index = |n: &str| VARIABLES.iter().find(|v| v.name == n).unwrap().index;
        for (o, d) in &found {
            let mut i: Vec<usize> = d.iter().map(|n| index(n)).collect();
            i.sort();
            println!(
                "{o}: {}",
                i.iter()
                    .map(|i| i.to_string())
                    .collect::<Vec<_>>()
                    .join(" ")
            );
        }
    }
    // The Boolean outputs switch at a threshold, which a small move does not cross: their
    // dependencies are those of the laws that set them (src/valve/equations.rs): cavitation
    // on the pilot pressures, the flapper's contact on its position and velocity (both
    // modes), the spool's contact on its own.
    let boolean = |o: &str| {
        VARIABLES
            .iter()
            .any(|v| v.name == o && v.ty == VarType::Boolean)
    };
    let set =
        |names: &[&str]| -> BTreeSet<String> { names.iter().map(|n| n.to_string()).collect() };
    let mut declared_booleans = on_states.clone();
    declared_booleans.retain(|o, _| boolean(o));
    let mut expected = Deps::new();
    expected.insert("cavitation".into(), set(&["state.p_L", "state.p_R"]));
    expected.insert(
        "flapper_contact".into(),
        set(&["state.theta_f", "state.omega_f", "state.x_fG", "state.v_fG"]),
    );
    expected.insert("spool_contact".into(), set(&["state.x_s", "state.v_s"]));
    assert_eq!(declared_booleans, expected);
    let mut real = on_states;
    real.retain(|o, _| !boolean(o));
    found.retain(|o, d| !boolean(o) && !d.is_empty());
    assert_eq!(found, real);
}

/// Every output and calculated parameter at the start, by name (Booleans as 0/1).
fn initial_values(p: Parameters, u: Inputs) -> BTreeMap<String, f64> {
    let mut v = Servovalve::new(p).unwrap();
    v.set_inputs(u).unwrap();
    v.initialize(0.0);
    let mut out = values(&v.outputs());
    for def in VARIABLES
        .iter()
        .filter(|d| d.causality == Causality::CalculatedParameter)
    {
        out.insert(
            def.name.to_string(),
            v.derived().calculated(def.vr).unwrap(),
        );
    }
    out
}

/// The parameter set with one parameter moved: by 5 % (or to a small value from zero), the
/// drive mode switched.
fn moved(p: Parameters, name: &str) -> Parameters {
    let def = servovalve::variables::by_name(name).unwrap();
    let mut q = p;
    if name == "oil_grade" {
        // The accepted grades only: 0 -> 32 -> 46 -> 32.
        q.oil_grade = if p.oil_grade == 32 { 46 } else { 32 };
    } else if name == "T_oil" {
        // 40 K colder: the viscosity more than doubles.
        q.T_oil = p.T_oil - 40.0;
    } else if def.ty == VarType::Integer {
        q.set_integer(def.vr, 1 - p.get_integer(def.vr).unwrap());
    } else {
        let x = p.get_real(def.vr).unwrap();
        let y = if x == 0.0 {
            def.max.unwrap().min(1.0) * 1e-3
        } else {
            x * 1.05
        };
        q.set_real(def.vr, y);
    }
    q
}

#[test]
fn initial_unknown_dependencies_on_inputs_and_parameters_are_exact() {
    // In Initialization Mode the knowns are the inputs and every variable with
    // initial = exact: here, all parameters. A dependency is structural: the union is taken
    // over operating points and parameter sets that make every path matter somewhere (both
    // drive modes, a command that saturates the current, a low supply for the laminar
    // metering law, an overlapped spool for the overlap law).
    let (_, declared_initial) = declared();
    let mut found = Deps::new();
    let params: Vec<&str> = VARIABLES
        .iter()
        .filter(|v| v.causality == Causality::Parameter)
        .map(|v| v.name)
        .collect();
    let low_supply = Inputs {
        p_S: 6e5,
        p_T: 1e5,
        p_A: 3.6e5,
        p_B: 3.4e5,
        ..operating_point()
    };
    let low_supply_tlm = Inputs {
        c_A: 3.7e5,
        c_B: 3.3e5,
        ..low_supply
    };
    let low_supply_all_tlm = Inputs {
        c_S: 5e5,
        c_T: 1e5,
        ..low_supply_tlm
    };
    // (drive mode, port mode, command, overlapped spool, inputs)
    let cases: [(i32, i32, f64, bool, Inputs); 11] = [
        (0, 0, 0.5, false, operating_point()),
        (0, 0, 10.0, false, operating_point()),
        (1, 0, 0.5, false, operating_point()),
        (0, 0, 0.5, false, low_supply),
        (0, 0, 0.5, true, operating_point()),
        (0, 1, 0.5, false, operating_point()),
        (0, 1, 0.5, true, operating_point()),
        (0, 1, 0.5, false, low_supply_tlm),
        (0, 2, 0.5, false, operating_point()),
        (0, 2, 0.5, true, operating_point()),
        (0, 2, 0.5, false, low_supply_all_tlm),
    ];
    let mut sets: Vec<(Parameters, Inputs)> = cases
        .iter()
        .map(|&(drive, port_mode, u_cmd, overlapped, inputs)| {
            let mut p = Parameters {
                drive_mode: drive,
                port_mode,
                ..Default::default()
            };
            if overlapped {
                (p.x_10, p.x_20, p.x_30, p.x_40) = (-2e-6, -1.5e-6, -2.5e-6, -1e-6);
            }
            (p, Inputs { u_cmd, ..inputs })
        })
        .collect();
    // The oil law (oil_grade set, T_oil away from 40 C): at the operating point and with
    // the low supply (laminar metering, where mu matters).
    for (port_mode, u) in [
        (0, operating_point()),
        (0, low_supply),
        (1, operating_point()),
        (2, operating_point()),
    ] {
        let p = Parameters {
            oil_grade: 32,
            T_oil: 333.15,
            port_mode,
            ..Default::default()
        };
        sets.push((p, Inputs { u_cmd: 0.5, ..u }));
    }
    for (p, u) in sets {
        let base = initial_values(p, u);
        for input in INPUTS {
            add(
                &mut found,
                &base,
                &initial_values(p, perturbed(u, input)),
                input,
            );
        }
        for name in &params {
            let q = moved(p, name);
            if servovalve::params::check(&q).is_ok() {
                add(&mut found, &base, &initial_values(q, u), name);
            }
        }
    }
    // SERVOVALVE_DUMP_DEPS=1 prints what was found, as ModelStructure indices, to mend the
    // XML from.
    if std::env::var_os("SERVOVALVE_DUMP_DEPS").is_some() {
        for (name, deps) in &found {
            let mut idx: Vec<usize> = deps
                .iter()
                .map(|d| servovalve::variables::by_name(d).unwrap().index)
                .collect();
            idx.sort();
            let idx: Vec<String> = idx.iter().map(|i| i.to_string()).collect();
            eprintln!("FOUND {name} {}", idx.join(" "));
        }
    }
    // Boolean flags depend on their knowns through thresholds that a small change need not
    // cross (at the start, cavitation follows the pilot pressures and the vapour pressure;
    // the contact flags follow nothing while the flapper and the spool are centred): for
    // them the numerical check can only show that what it finds is declared.
    let mut declared = declared_initial;
    for flag in ["cavitation", "flapper_contact", "spool_contact"] {
        let (f, d) = (found.remove(flag).unwrap(), declared.remove(flag).unwrap());
        assert!(f.is_subset(&d), "{flag}: found {f:?}, declared {d:?}");
    }
    let cavitation: BTreeSet<String> = declared_initial_of("cavitation");
    let pilot = &declared["p_L"];
    assert!(
        pilot.is_subset(&cavitation) && cavitation.contains("p_vap"),
        "cavitation at the start follows p_L, p_R and p_vap: {cavitation:?}"
    );
    assert_eq!(found, declared);
}

fn declared_initial_of(name: &str) -> BTreeSet<String> {
    declared().1.remove(name).unwrap()
}
