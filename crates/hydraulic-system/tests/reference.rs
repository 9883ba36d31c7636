//! The monolith against an independent path to the same system: the four model crates
//! stepped as a co-simulation (`hydraulic_system::jacobi`: Jacobi, inputs held) at a
//! communication step ten times shorter than the shipped one, whose coupling error
//! vanishes with the step; and the description's refusals by name.

use hydraulic_system::jacobi::{cosimulate, shipped, Point, Tolerances};
use hydraulic_system::{simulate, Spec};

fn spec_json(stop: f64) -> String {
    shipped::spec_json(stop, 1e-4, 1e-8)
}

#[test]
fn the_monolith_is_the_limit_of_the_co_simulation_as_the_step_shrinks() {
    let stop = 0.04;
    let mono = simulate(&Spec::from_json(&spec_json(stop)).unwrap())
        .unwrap()
        .samples;
    let travel = mono.last().unwrap().x_p - mono[0].x_p;
    assert!(
        travel > 0.008,
        "the piston must follow the reference: {travel} m"
    );
    // Largest deviations (x_p relative to the travel, pressures to their largest value)
    // of a co-simulation at step h.
    let deviations = |h: f64| {
        let run = cosimulate(stop, h, Tolerances::all(1e-8)).points;
        assert_eq!(run.len(), mono.len());
        let p_scale = mono.iter().map(|s| s.p_A.max(s.p_B)).fold(0.0, f64::max);
        let max = |f: &dyn Fn(&hydraulic_system::Sample, &Point) -> f64| {
            mono.iter()
                .zip(&run)
                .map(|(a, b)| f(a, b).abs())
                .fold(0.0, f64::max)
        };
        [
            max(&|a, b| a.x_p - b[1]) / travel,
            max(&|a, b| a.p_A - b[2]) / p_scale,
            max(&|a, b| a.p_B - b[3]) / p_scale,
        ]
    };
    let coarse = deviations(1e-4);
    let fine = deviations(1e-5);
    // At the shipped step the coupling error is already below 1 %; an explicit coupling
    // is first order in the step, so a tenth of it must cut the error by at least 3.
    for ((c, f), name) in coarse.iter().zip(&fine).zip(["x_p", "p_A", "p_B"]) {
        assert!(*c < 1e-2, "{name}: {c:e} at 1e-4 s");
        assert!(*f < c / 3.0, "{name}: {c:e} at 1e-4 s, {f:e} at 1e-5 s");
    }
}

#[test]
fn a_description_that_does_not_fit_the_monolith_is_refused_by_name() {
    let good = spec_json(0.01);
    let e = Spec::from_json(&good.replace(r#"["supply","p_S","valve","p_S"],"#, ""))
        .unwrap_err()
        .to_string();
    assert!(e.contains("supply.p_S -> valve.p_S is missing"), "{e}");
    let e = Spec::from_json(&good.replace(r#""F_L": 3000.0"#, r#""F_X": 3000.0"#))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("cylinder has no parameter or input named F_X"),
        "{e}"
    );
    let e =
        Spec::from_json(&good.replace(r#""init_mode": 1, "q_S""#, r#""init_mode": 1.5, "q_S""#))
            .unwrap_err()
            .to_string();
    assert!(e.contains("supply.init_mode is an Integer"), "{e}");
    let e =
        simulate(&Spec::from_json(&good.replace(r#""K_p": 1000.0"#, r#""K_p": -1.0"#)).unwrap())
            .unwrap_err()
            .to_string();
    assert!(e.contains("controller") && e.contains("K_p"), "{e}");
}

/// The position servo with TLM lines on A, B and S (the shape of
/// examples/systems/servo_position_tlm): each end's wave into the other's c.
fn tlm_spec_json(zc_cyl_a: f64, line_delay: &str) -> String {
    format!(
        r#"{{"components": {{
  "valve": {{"port_mode": 2, "p_T": 1e5, "c_T": 1e5, "Zc_T": 1e6, "u_cmd": 0.0, "Zc_A": 2e10, "Zc_B": 2e10,
             "Zc_S": 1.3e10, "c_A": 106e5, "c_B": 109.5e5, "c_S": 212.8e5}},
  "cylinder": {{"port_mode": 1, "x_0": 0.1, "p_A0": 10600000.0, "init_mode": 1, "F_L": 3000.0,
                "Zc_A": {zc_cyl_a:e}, "Zc_B": 2e10, "c_A": 106e5, "c_B": 109.5e5}},
  "supply": {{"port_mode": 1, "init_mode": 1, "Zc_S": 1.3e10, "c_S": 208.2e5}},
  "controller": {{"K_p": 1000.0, "K_i": 5000.0, "x_p": 0.1}}}},
 "connections": [["valve","w_A","cylinder","c_A"],["cylinder","w_A","valve","c_A"],
   ["valve","w_B","cylinder","c_B"],["cylinder","w_B","valve","c_B"],
   ["valve","w_S","supply","c_S"],["supply","w_S","valve","c_S"],
   ["cylinder","x_p","controller","x_p"],["controller","u_cmd","valve","u_cmd"]],
 "stop": 0.001, "dt_out": 1e-4, "rtol": 1e-8{line_delay}}}"#
    )
}

#[test]
fn tlm_lines_are_lumped_as_beta_t_over_zc_in_the_chambers_and_a_bad_line_is_refused() {
    let spec = Spec::from_json(&tlm_spec_json(2e10, r#", "line_delay": 1e-4"#)).unwrap();
    assert!(spec.tlm.a && spec.tlm.b && spec.tlm.s);
    let (m, _, _) = hydraulic_system::Models::new(&spec).unwrap();
    let (cyl, sup) = (
        cylinder::Parameters::default(),
        hydraulic_supply::Parameters::default(),
    );
    // beta T / Zc: 1.2e9 * 1e-4 / 2e10 = 6 cm3 per load line, / 1.3e10 = 9.23 cm3 supply.
    assert!((m.cylinder.V_A0 - (cyl.V_A0 + 6e-6)).abs() < 1e-18);
    assert!((m.cylinder.V_B0 - (cyl.V_B0 + 6e-6)).abs() < 1e-18);
    let (sp, _) = m.supply.unwrap();
    assert!((sp.V_S0 - (sup.V_S0 + 1.2e9 * 1e-4 / 1.3e10)).abs() < 1e-18);
    // The monolith couples the ports plainly, the tank at c_T.
    assert_eq!((m.cylinder.port_mode, sp.port_mode), (0, 0));
    assert_eq!(m.valve_inputs.p_T, 1e5);
    simulate(&spec).unwrap();

    let refused = |json: String| {
        Spec::from_json(&json).and_then(|s| {
            hydraulic_system::Models::new(&s)
                .map(|_| ())
                .map_err(|e| match e {
                    hydraulic_system::SystemError::Spec(e) => e,
                    e => panic!("{e}"),
                })
        })
    };
    let e = refused(tlm_spec_json(2e10, "")).unwrap_err().to_string();
    assert!(e.contains("line_delay"), "{e}");
    let e = refused(tlm_spec_json(3e10, r#", "line_delay": 1e-4"#))
        .unwrap_err()
        .to_string();
    assert!(e.contains("impedance differs") && e.contains("Zc_A"), "{e}");
    let e = refused(
        tlm_spec_json(2e10, r#", "line_delay": 1e-4"#)
            .replace(r#""port_mode": 2"#, r#""port_mode": 1"#),
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("valve") && e.contains("port_mode = 1"), "{e}");
    let e = refused(tlm_spec_json(2e10, r#", "line_delay": 1e-4"#).replace(
        r#"["valve","w_B","cylinder","c_B"],"#,
        r#"["valve","q_B","cylinder","q_B"],"#,
    ))
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("valve.w_B -> cylinder.c_B is missing") || e.contains("not one the monolith"),
        "{e}"
    );
}
