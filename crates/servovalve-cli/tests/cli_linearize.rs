//! `servovalve linearize` against `servovalve bode`: the linear model's spool-position Bode
//! plot (`--bode`) and the sine tests of the nonlinear model at 0.25 % stroke (inside the
//! laps, where the valve is linear) agree within 0.01 dB and 0.1 deg; the JSON names every
//! matrix's rows and columns; bad operating points are refused in one line naming the flag.

mod common;

use common::{cli, one_line, s, scratch};

fn read_csv(path: &std::path::Path) -> Vec<Vec<f64>> {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect()
}

#[test]
fn the_linear_bode_plot_overlays_the_small_amplitude_sine_tests() {
    let dir = scratch("bode");
    let (lin, sine, js) = (
        dir.join("lin.csv"),
        dir.join("sine.csv"),
        dir.join("ss.json"),
    );
    let grid = ["--f-min", "10", "--f-max", "800", "--points", "5"];
    let mut a = vec!["linearize", "--bode", s(&lin), "--json", s(&js)];
    a.extend(grid);
    let out = cli(&a);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.contains("7 states, 5 inputs, 6 outputs") && text.contains("damping"),
        "{text}"
    );
    let mut b = vec!["bode", "--output", s(&sine), "--amplitudes", "0.25"];
    b.extend(grid);
    let out = cli(&b);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let (l, n) = (read_csv(&lin), read_csv(&sine));
    assert_eq!(l.len(), 5);
    assert_eq!(n.len(), 5);
    for (l, n) in l.iter().zip(&n) {
        // bode: frequency, amplitude, gain, phase; linearize: frequency, gain, phase.
        assert!((l[0] / n[0] - 1.0).abs() < 1e-12, "same grid");
        assert!(
            (l[1] - n[2]).abs() < 0.01,
            "{} Hz: {} dB against {} dB",
            l[0],
            l[1],
            n[2]
        );
        assert!(
            (l[2] - n[3]).abs() < 0.1,
            "{} Hz: {} deg against {} deg",
            l[0],
            l[2],
            n[3]
        );
    }
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&js).unwrap()).unwrap();
    let names = |k: &str| -> Vec<String> {
        v[k].as_array()
            .unwrap()
            .iter()
            .map(|x| x["name"].as_str().unwrap().to_string())
            .collect()
    };
    assert_eq!(
        names("states"),
        ["p_L", "p_R", "theta_f", "omega_f", "x_s", "v_s", "z_I"]
    );
    assert_eq!(names("inputs"), ["u_cmd", "p_S", "p_T", "p_A", "p_B"]);
    assert_eq!(
        names("outputs"),
        ["q_A", "q_B", "q_S", "q_T", "x_s", "i_tm"]
    );
    assert_eq!(v["B"].as_array().unwrap().len(), 7);
    assert_eq!(v["B"][0].as_array().unwrap().len(), 5);
    assert_eq!(v["C"].as_array().unwrap().len(), 6);
}

#[test]
fn bad_operating_points_are_refused_naming_the_flag() {
    let l = one_line(&cli(&["linearize", "--u-cmd", "12"]), 2);
    assert!(
        l.contains("--u-cmd: 12 is outside the declared range of u_cmd"),
        "{l}"
    );
    let l = one_line(&cli(&["linearize", "--supply", "1e5", "--tank", "2e5"]), 2);
    assert!(l.contains("must be above --tank"), "{l}");
    let l = one_line(&cli(&["linearize", "--param", "port_mode=1"]), 2);
    assert!(l.contains("port_mode = 1"), "{l}");
    let l = one_line(&cli(&["linearize", "--p-A", "nan"]), 2);
    assert!(l.contains("--p-A"), "{l}");
}
