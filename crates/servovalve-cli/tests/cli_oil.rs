//! The data set's oil temperature in `compare` and `fit-leakage`: with `oil_grade` set the
//! manifest's `oil_temperature_C` becomes `T_oil` (said on one line); with the constant oil
//! (`oil_grade = 0`) a manifest far from 40 C gets one warning that says how to use the
//! law; a manifest at 40 C changes nothing. `make-dataset` states the truth's oil
//! temperature.

mod common;

use std::fs;
use std::path::{Path, PathBuf};

use common::{cli, s, scratch};

/// A small synthetic data set (one amplitude at two frequencies, a short leakage curve,
/// no noise) with `parameters` as its truth, made by `make-dataset`.
fn make(dir: &Path, parameters: &str) -> PathBuf {
    let cfg = dir.join("c.json");
    fs::write(
        &cfg,
        format!(
            r#"{{"name": "oil test", "supply_pressure_Pa": 2.11e7, "tank_pressure_Pa": 1e5,
  "parameters": {{{parameters}}},
  "frequency_response": {{"amplitudes_pct": [40], "f_min_Hz": 10, "f_max_Hz": 20, "points": 2,
    "gain_noise_dB": 0, "phase_noise_deg": 0}},
  "leakage": {{"dense_half_width_m": 2e-5, "dense_points": 5, "coarse_points": 3, "noise_lpm": 0}}}}"#
        ),
    )
    .unwrap();
    let d = dir.join("d");
    let out = cli(&["make-dataset", "--config", s(&cfg), "--out", s(&d)]);
    assert!(
        out.status.success(),
        "make-dataset: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    d
}

/// The manifest's oil temperature set to `t` (C).
fn set_temperature(d: &Path, t: &str) {
    let m = d.join("dataset.json");
    let text = fs::read_to_string(&m).unwrap();
    assert!(text.contains("\"oil_temperature_C\": 40,"), "{text}");
    fs::write(
        &m,
        text.replace(
            "\"oil_temperature_C\": 40,",
            &format!("\"oil_temperature_C\": {t},"),
        ),
    )
    .unwrap();
}

/// stderr's lines about the oil.
fn oil_lines(out: &std::process::Output) -> Vec<String> {
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "failed: {err}");
    err.lines()
        .filter(|l| l.contains("oil"))
        .map(str::to_string)
        .collect()
}

#[test]
fn compare_warns_when_the_constant_oil_meets_a_60_c_data_set() {
    let dir = scratch("warn");
    let d = make(&dir, "");
    set_temperature(&d, "60");
    let out = cli(&["compare", "--data", s(&d), "--out", s(&dir.join("r"))]);
    let lines = oil_lines(&out);
    assert_eq!(lines.len(), 1, "{lines:?}");
    let w = &lines[0];
    assert!(
        w.starts_with("warning:")
            && w.contains("60 C")
            && w.contains("rho = 850")
            && w.contains("mu = 0.0272")
            && w.contains("--param oil_grade=32"),
        "{w}"
    );
    let report = fs::read_to_string(dir.join("r").join("report.md")).unwrap();
    assert!(
        report.contains("Oil: the constants rho = 850 kg/m3, mu = 0.0272 Pa s")
            && report.contains("The data set's oil: 60 C"),
        "{report}"
    );
    // fit-leakage reads the same manifest the same way.
    let out = cli(&["fit-leakage", "--data", s(&d), "--fit", "e"]);
    let lines = oil_lines(&out);
    assert_eq!(lines.len(), 1, "{lines:?}");
    assert!(lines[0].starts_with("warning:"), "{lines:?}");
}

#[test]
fn compare_with_a_grade_takes_the_manifest_temperature() {
    let dir = scratch("grade");
    let d = make(&dir, "");
    set_temperature(&d, "60");
    let out = cli(&[
        "compare",
        "--data",
        s(&d),
        "--out",
        s(&dir.join("r")),
        "--param",
        "oil_grade=32",
    ]);
    let lines = oil_lines(&out);
    assert_eq!(lines.len(), 1, "{lines:?}");
    assert!(
        lines[0].starts_with("oil: ISO VG 32 at 60 C") && lines[0].contains("Walther"),
        "{lines:?}"
    );
    let report = fs::read_to_string(dir.join("r").join("report.md")).unwrap();
    assert!(
        report.contains("Oil: ISO VG 32 at 60.0 C (T_oil)"),
        "{report}"
    );
    // A temperature T_oil cannot take is refused, naming both.
    set_temperature_again(&d, "60", "150");
    let out = cli(&[
        "compare",
        "--data",
        s(&d),
        "--out",
        s(&dir.join("r2")),
        "--param",
        "oil_grade=32",
    ]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success());
    assert!(
        err.contains("T_oil") && err.contains("oil_temperature_C") && !err.contains("panicked"),
        "{err}"
    );
    // diagnose configures its model from the manifest the same way (refused before any fit).
    let out = cli(&["diagnose", "--data", s(&d), "--param", "oil_grade=32"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(
        err.contains("T_oil") && err.contains("oil_temperature_C") && err.contains("150"),
        "{err}"
    );
}

fn set_temperature_again(d: &Path, from: &str, to: &str) {
    let m = d.join("dataset.json");
    let text = fs::read_to_string(&m).unwrap();
    let key = format!("\"oil_temperature_C\": {from},");
    assert!(text.contains(&key), "{text}");
    fs::write(
        &m,
        text.replace(&key, &format!("\"oil_temperature_C\": {to},")),
    )
    .unwrap();
}

#[test]
fn a_data_set_at_40_c_or_without_a_temperature_changes_nothing() {
    let dir = scratch("quiet");
    let d = make(&dir, "");
    let out = cli(&["fit-leakage", "--data", s(&d), "--fit", "e"]);
    assert_eq!(oil_lines(&out), Vec::<String>::new());
    // No temperature at all: nothing said, with or without a grade.
    let m = d.join("dataset.json");
    let text = fs::read_to_string(&m).unwrap();
    fs::write(&m, text.replace("\"oil_temperature_C\": 40,", "")).unwrap();
    for extra in [&[][..], &["--param", "oil_grade=46"][..]] {
        let mut args = vec!["fit-leakage", "--data", s(&d), "--fit", "e"];
        args.extend_from_slice(extra);
        assert_eq!(oil_lines(&cli(&args)), Vec::<String>::new(), "{extra:?}");
    }
}

#[test]
fn make_dataset_states_the_truth_s_oil_temperature() {
    let dir = scratch("truth");
    let d = make(&dir, r#""oil_grade": 32, "T_oil": 293.15"#);
    let text = fs::read_to_string(d.join("dataset.json")).unwrap();
    assert!(text.contains("\"oil_temperature_C\": 20.0"), "{text}");
    // Read back with the same grade, the data set's oil is the truth's.
    let out = cli(&[
        "fit-leakage",
        "--data",
        s(&d),
        "--fit",
        "e",
        "--param",
        "oil_grade=32",
    ]);
    let lines = oil_lines(&out);
    assert!(
        lines.len() == 1 && lines[0].starts_with("oil: ISO VG 32 at 20 C"),
        "{lines:?}"
    );
}
