//! The monolith against an independent path to the same system: the four model crates
//! stepped as a co-simulation (`hydraulic_system::jacobi`: Jacobi, inputs held) at a
//! communication step ten times shorter than the shipped one, whose coupling error
//! vanishes with the step; and the description's refusals by name.

use hydraulic_system::jacobi::{cosimulate, shipped, Point, Tolerances};
use hydraulic_system::{simulate, Spec};

fn spec_json(stop: f64) -> String {
    use shipped::*;
    format!(
        r#"{{"components": {{
  "valve": {{"p_T": 1e5, "u_cmd": 0.0, "p_S": {P_S:?}, "p_A": {P_A:?}, "p_B": {P_B:?}}},
  "cylinder": {{"x_0": {X_0:?}, "p_A0": {P_A:?}, "init_mode": 1, "F_L": {F_L:?}}},
  "supply": {{"init_mode": 1, "q_S": {Q_S:?}}},
  "controller": {{"K_p": 1000.0, "K_i": {K_I:?}, "x_p": {X_0:?}}}}},
 "connections": [["valve","q_A","cylinder","q_A"],["valve","q_B","cylinder","q_B"],["cylinder","p_A","valve","p_A"],
   ["cylinder","p_B","valve","p_B"],["valve","q_S","supply","q_S"],["supply","p_S","valve","p_S"],
   ["cylinder","x_p","controller","x_p"],["controller","u_cmd","valve","u_cmd"]],
 "stop": {stop}, "dt_out": 1e-4, "rtol": 1e-8}}"#
    )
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
