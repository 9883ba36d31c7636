//! The data-set reader rejects malformed files of every kind with the right file, line and
//! column, reads the shipped synthetic set, and the simulate input reader does the same.

use std::path::{Path, PathBuf};

use servovalve::analysis::data::{load, LeakageAbscissa};
use servovalve::analysis::simulate::{output_names, output_value, read_inputs};
use servovalve::analysis::DataError;
use servovalve::valve::Outputs;

/// A fresh folder with a manifest listing one file of each kind, and the given contents.
fn dataset(tag: &str, manifest: Option<&str>, files: &[(&str, &str)]) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("servovalve-analysis-data-{}-{tag}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let default_manifest = r#"{
  "name": "test",
  "synthetic": false,
  "supply_pressure_Pa": 2.11e7,
  "tank_pressure_Pa": 1e5,
  "frequency_response": [
    {"file": "fr.csv", "amplitude_pct": 40}
  ],
  "time_series": [
    {"file": "ts.csv", "kind": "sine", "amplitude_pct": 40, "frequency_Hz": 100}
  ],
  "leakage": [
    {"file": "lk.csv", "ports": "blocked"}
  ]
}
"#;
    std::fs::write(dir.join("dataset.json"), manifest.unwrap_or(default_manifest)).unwrap();
    let good_ts: String = std::iter::once("time_s,u_cmd_V,x_s_m\n".to_string()).chain((0..16).map(|k| format!("{},{},{}\n", k as f64 * 1e-3, 0.1 * k as f64, 1e-6 * k as f64))).collect();
    let defaults = [
        ("fr.csv", "frequency_Hz,gain_dB,phase_deg\n1,0,-1\n10,-0.1,-5\n100,-1,-40\n".to_string()),
        ("ts.csv", good_ts),
        ("lk.csv", "u_cmd_V,q_leak_m3s\n-1,1e-5\n0,1.8e-5\n1,1e-5\n".to_string()),
    ];
    for (name, text) in defaults {
        let text = files.iter().find(|(n, _)| *n == name).map(|(_, t)| t.to_string()).unwrap_or(text);
        std::fs::write(dir.join(name), text).unwrap();
    }
    dir
}

fn fails(tag: &str, manifest: Option<&str>, files: &[(&str, &str)]) -> DataError {
    let dir = dataset(tag, manifest, files);
    let e = load(&dir).expect_err("the data set must be rejected");
    let _ = std::fs::remove_dir_all(&dir);
    e
}

fn name(p: &Path) -> String {
    p.file_name().unwrap().to_string_lossy().into_owned()
}

#[test]
fn a_good_data_set_reads_completely() {
    let dir = dataset("good", None, &[]);
    let ds = load(&dir).unwrap();
    assert_eq!(ds.frequency_response[0].points.len(), 3);
    assert_eq!(ds.time_series[0].time_s.len(), 16);
    assert!(matches!(ds.leakage[0].abscissa, LeakageAbscissa::Command(_)));
    assert_eq!(ds.supply_pressure_Pa, 2.11e7);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn missing_column_names_file_line_and_column() {
    let e = fails("missing", None, &[("fr.csv", "frequency_Hz,gain_dB\n1,0\n10,-1\n")]);
    assert_eq!((name(&e.file).as_str(), e.line, e.column.as_deref()), ("fr.csv", Some(1), Some("phase_deg")), "{e}");
    assert!(e.message.contains("missing"), "{e}");
}

#[test]
fn wrong_unit_is_rejected_with_the_column() {
    let e = fails("unit", None, &[("lk.csv", "u_cmd_V,q_leak_gpm\n-1,1\n0,2\n1,1\n")]);
    assert_eq!((name(&e.file).as_str(), e.line, e.column.as_deref()), ("lk.csv", Some(1), Some("q_leak_gpm")), "{e}");
    assert!(e.message.contains("unit 'gpm'"), "{e}");
}

#[test]
fn other_known_units_are_converted() {
    let dir = dataset("units", None, &[("fr.csv", "frequency_kHz,gain_dB,phase_rad\n0.001,0,-0.1\n0.01,-1,-1\n")]);
    let ds = load(&dir).unwrap();
    let p = ds.frequency_response[0].points[1];
    assert!((p.frequency_Hz - 10.0).abs() < 1e-12 && (p.phase_deg + 57.29577951308232).abs() < 1e-9, "{p:?}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn nan_is_rejected_at_its_line_and_column() {
    let e = fails("nan", None, &[("fr.csv", "frequency_Hz,gain_dB,phase_deg\n1,0,-1\n10,NaN,-5\n")]);
    assert_eq!((name(&e.file).as_str(), e.line, e.column.as_deref()), ("fr.csv", Some(3), Some("gain_dB")), "{e}");
}

#[test]
fn non_monotonic_time_is_rejected_at_its_line() {
    let mut ts = String::from("time_s,u_cmd_V,x_s_m\n");
    for k in 0..12 {
        let t = if k == 7 { 5e-3 } else { k as f64 * 1e-3 };
        ts.push_str(&format!("{t},0,0\n"));
    }
    let e = fails("time", None, &[("ts.csv", &ts)]);
    assert_eq!((name(&e.file).as_str(), e.line, e.column.as_deref()), ("ts.csv", Some(9), Some("time_s")), "{e}");
    assert!(e.message.contains("increase"), "{e}");
}

#[test]
fn descending_frequency_and_uneven_sampling_are_rejected() {
    let e = fails("freq", None, &[("fr.csv", "frequency_Hz,gain_dB,phase_deg\n10,0,-1\n1,0,-1\n")]);
    assert_eq!((e.line, e.column.as_deref()), (Some(3), Some("frequency_Hz")), "{e}");
    let mut ts = String::from("time_s,u_cmd_V,x_s_m\n");
    for k in 0..12 {
        let t = if k == 11 { 10.5e-3 + 1e-3 } else { k as f64 * 1e-3 };
        ts.push_str(&format!("{t},0,0\n"));
    }
    let e = fails("uneven", None, &[("ts.csv", &ts)]);
    assert_eq!(name(&e.file), "ts.csv");
    assert!(e.message.contains("uniformly"), "{e}");
}

#[test]
fn truncated_line_is_rejected_at_its_line() {
    let e = fails("trunc", None, &[("lk.csv", "u_cmd_V,q_leak_m3s\n-1,1e-5\n0\n1,1e-5\n")]);
    assert_eq!((name(&e.file).as_str(), e.line, e.column.as_deref()), ("lk.csv", Some(3), Some("q_leak_m3s")), "{e}");
    assert!(e.message.contains("1 fields"), "{e}");
}

#[test]
fn bad_json_names_line_and_character() {
    let bad = "{\n  \"name\": \"x\",\n  \"supply_pressure_Pa\": 2e7,\n  \"leakage\": [ {\"file\": \"lk.csv\" ]\n}\n";
    let e = fails("json", Some(bad), &[]);
    assert_eq!((name(&e.file).as_str(), e.line), ("dataset.json", Some(4)), "{e}");
    assert!(e.column.as_deref().is_some_and(|c| c.contains("character")), "{e}");
}

#[test]
fn manifest_content_errors_name_the_key_and_its_line() {
    let m = "{\n  \"supply_pressure_Pa\": 2e7,\n  \"frequency_response\": [\n    {\"file\": \"fr.csv\", \"amplitude_pct\": \"forty\"}\n  ]\n}\n";
    let e = fails("key", Some(m), &[]);
    assert_eq!((e.line, e.column.as_deref()), (Some(4), Some("frequency_response[0].amplitude_pct")), "{e}");
    let m = "{\n  \"supply_pressure_Pa\": 2e7,\n  \"leakage\": [\n    {\"file\": \"nowhere.csv\"}\n  ]\n}\n";
    let e = fails("nofile", Some(m), &[]);
    assert_eq!((e.line, e.column.as_deref()), (Some(4), Some("leakage[0].file")), "{e}");
    let e = fails("nosupply", Some("{\"name\": \"x\"}"), &[]);
    assert_eq!(e.column.as_deref(), Some("supply_pressure_Pa"), "{e}");
}

#[test]
fn the_shipped_synthetic_data_set_reads_and_says_it_is_synthetic() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tools/data/d765-synthetic");
    let ds = load(&dir).unwrap();
    assert!(ds.synthetic);
    let amps: Vec<f64> = ds.frequency_response.iter().map(|f| f.amplitude_pct).collect();
    assert_eq!(amps, vec![5.0, 40.0, 100.0]);
    for fr in &ds.frequency_response {
        assert!(fr.points.len() >= 20 && fr.points[0].frequency_Hz <= 1.0 && fr.points.last().unwrap().frequency_Hz >= 1000.0);
    }
    assert!(ds.time_series.len() >= 2 && !ds.leakage.is_empty());
    let size: u64 = std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().metadata().unwrap().len()).sum();
    assert!(size < 2_000_000, "the committed data set is {size} bytes");
}

#[test]
fn simulate_inputs_are_checked_and_every_output_has_a_column() {
    let dir = std::env::temp_dir().join(format!("servovalve-analysis-sim-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let f = dir.join("in.csv");
    std::fs::write(&f, "time,u_cmd,i_in,p_S,p_T,p_A\n0,0,0,1,1,1\n").unwrap();
    let e = read_inputs(&f).unwrap_err();
    assert_eq!((e.line, e.column.as_deref()), (Some(1), Some("p_B")), "{e}");
    std::fs::write(&f, "p_B,time,u_cmd,i_in,p_S,p_T,p_A\n1,0,0,0,2e7,1e5,1e7\n1,0.5,1,0,2e7,1e5,1e7\n").unwrap();
    let s = read_inputs(&f).unwrap();
    assert_eq!(s.at(0.7).u_cmd, 1.0);
    assert_eq!(s.at(0.2).u_cmd, 0.0);
    assert_eq!(s.at(0.2).p_B, 1.0);
    let _ = std::fs::remove_dir_all(&dir);
    let names = output_names();
    assert_eq!(names.len(), 16);
    for n in names {
        assert!(output_value(&Outputs::default(), n).is_some(), "output {n} has no column");
    }
}
