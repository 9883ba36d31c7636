//! The data-set reader rejects malformed files of every kind with the right file, line and
//! column, reads the shipped synthetic set, and the simulate input reader does the same.

use std::path::{Path, PathBuf};

use servovalve::valve::Outputs;
use servovalve::variables::{Causality, VARIABLES};
use servovalve_bench::simulate::{output_names, output_value, read_inputs};
use servovalve_data::data::{load, LeakageAbscissa};
use servovalve_data::DataError;

/// A fresh folder with a manifest listing one file of each kind, and the given contents.
fn dataset(tag: &str, manifest: Option<&str>, files: &[(&str, &str)]) -> PathBuf {
    let dir = std::env::temp_dir().join(format!(
        "servovalve-bench-data-{}-{tag}",
        std::process::id()
    ));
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
    std::fs::write(
        dir.join("dataset.json"),
        manifest.unwrap_or(default_manifest),
    )
    .unwrap();
    let good_ts: String = std::iter::once("time_s,u_cmd_V,x_s_m\n".to_string())
        .chain((0..16).map(|k| {
            format!(
                "{},{},{}\n",
                k as f64 * 1e-3,
                0.1 * k as f64,
                1e-6 * k as f64
            )
        }))
        .collect();
    let defaults = [
        (
            "fr.csv",
            "frequency_Hz,gain_dB,phase_deg\n1,0,-1\n10,-0.1,-5\n100,-1,-40\n".to_string(),
        ),
        ("ts.csv", good_ts),
        (
            "lk.csv",
            "u_cmd_V,q_leak_m3s\n-1,1e-5\n0,1.8e-5\n1,1e-5\n".to_string(),
        ),
    ];
    for (name, text) in defaults {
        let text = files
            .iter()
            .find(|(n, _)| *n == name)
            .map(|(_, t)| t.to_string())
            .unwrap_or(text);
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
    assert!(matches!(
        ds.leakage[0].abscissa,
        LeakageAbscissa::Command(_)
    ));
    assert_eq!(ds.supply_pressure_Pa, 2.11e7);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn missing_column_names_file_line_and_column() {
    let e = fails(
        "missing",
        None,
        &[("fr.csv", "frequency_Hz,gain_dB\n1,0\n10,-1\n")],
    );
    assert_eq!(
        (name(&e.file).as_str(), e.line, e.column.as_deref()),
        ("fr.csv", Some(1), Some("phase_deg")),
        "{e}"
    );
    assert!(e.message.contains("missing"), "{e}");
}

#[test]
fn wrong_unit_is_rejected_with_the_column() {
    let e = fails(
        "unit",
        None,
        &[("lk.csv", "u_cmd_V,q_leak_gpm\n-1,1\n0,2\n1,1\n")],
    );
    assert_eq!(
        (name(&e.file).as_str(), e.line, e.column.as_deref()),
        ("lk.csv", Some(1), Some("q_leak_gpm")),
        "{e}"
    );
    assert!(e.message.contains("unit 'gpm'"), "{e}");
}

#[test]
fn other_known_units_are_converted() {
    let dir = dataset(
        "units",
        None,
        &[(
            "fr.csv",
            "frequency_kHz,gain_dB,phase_rad\n0.001,0,-0.1\n0.01,-1,-1\n",
        )],
    );
    let ds = load(&dir).unwrap();
    let p = ds.frequency_response[0].points[1];
    assert!(
        (p.frequency_Hz - 10.0).abs() < 1e-12 && (p.phase_deg + 57.29577951308232).abs() < 1e-9,
        "{p:?}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn nan_is_rejected_at_its_line_and_column() {
    let e = fails(
        "nan",
        None,
        &[(
            "fr.csv",
            "frequency_Hz,gain_dB,phase_deg\n1,0,-1\n10,NaN,-5\n",
        )],
    );
    assert_eq!(
        (name(&e.file).as_str(), e.line, e.column.as_deref()),
        ("fr.csv", Some(3), Some("gain_dB")),
        "{e}"
    );
}

#[test]
fn non_monotonic_time_is_rejected_at_its_line() {
    let mut ts = String::from("time_s,u_cmd_V,x_s_m\n");
    for k in 0..12 {
        let t = if k == 7 { 5e-3 } else { k as f64 * 1e-3 };
        ts.push_str(&format!("{t},0,0\n"));
    }
    let e = fails("time", None, &[("ts.csv", &ts)]);
    assert_eq!(
        (name(&e.file).as_str(), e.line, e.column.as_deref()),
        ("ts.csv", Some(9), Some("time_s")),
        "{e}"
    );
    assert!(e.message.contains("increase"), "{e}");
}

#[test]
fn descending_frequency_and_uneven_sampling_are_rejected() {
    let e = fails(
        "freq",
        None,
        &[(
            "fr.csv",
            "frequency_Hz,gain_dB,phase_deg\n10,0,-1\n1,0,-1\n",
        )],
    );
    assert_eq!(
        (e.line, e.column.as_deref()),
        (Some(3), Some("frequency_Hz")),
        "{e}"
    );
    let mut ts = String::from("time_s,u_cmd_V,x_s_m\n");
    for k in 0..12 {
        let t = if k == 11 {
            10.5e-3 + 1e-3
        } else {
            k as f64 * 1e-3
        };
        ts.push_str(&format!("{t},0,0\n"));
    }
    let e = fails("uneven", None, &[("ts.csv", &ts)]);
    // The last sample (k = 11, file line 13) is half a step late; the others are on the grid.
    assert_eq!(
        (name(&e.file).as_str(), e.line, e.column.as_deref()),
        ("ts.csv", Some(13), Some("time_s")),
        "{e}"
    );
    assert!(e.message.contains("uniformly"), "{e}");
}

#[test]
fn truncated_line_is_rejected_at_its_line() {
    let e = fails(
        "trunc",
        None,
        &[("lk.csv", "u_cmd_V,q_leak_m3s\n-1,1e-5\n0\n1,1e-5\n")],
    );
    assert_eq!(
        (name(&e.file).as_str(), e.line, e.column.as_deref()),
        ("lk.csv", Some(3), Some("q_leak_m3s")),
        "{e}"
    );
    assert!(e.message.contains("1 fields"), "{e}");
}

#[test]
fn bad_json_names_line_and_character() {
    let bad = "{\n  \"name\": \"x\",\n  \"supply_pressure_Pa\": 2e7,\n  \"leakage\": [ {\"file\": \"lk.csv\" ]\n}\n";
    let e = fails("json", Some(bad), &[]);
    assert_eq!(
        (name(&e.file).as_str(), e.line),
        ("dataset.json", Some(4)),
        "{e}"
    );
    assert!(
        e.column.as_deref().is_some_and(|c| c.contains("character")),
        "{e}"
    );
}

#[test]
fn manifest_content_errors_name_the_key_and_its_line() {
    let m = "{\n  \"supply_pressure_Pa\": 2e7,\n  \"frequency_response\": [\n    {\"file\": \"fr.csv\", \"amplitude_pct\": \"forty\"}\n  ]\n}\n";
    let e = fails("key", Some(m), &[]);
    assert_eq!(
        (e.line, e.column.as_deref()),
        (Some(4), Some("frequency_response[0].amplitude_pct")),
        "{e}"
    );
    let m = "{\n  \"supply_pressure_Pa\": 2e7,\n  \"leakage\": [\n    {\"file\": \"nowhere.csv\"}\n  ]\n}\n";
    let e = fails("nofile", Some(m), &[]);
    assert_eq!(
        (e.line, e.column.as_deref()),
        (Some(4), Some("leakage[0].file")),
        "{e}"
    );
    let e = fails("nosupply", Some("{\"name\": \"x\"}"), &[]);
    assert_eq!(e.column.as_deref(), Some("supply_pressure_Pa"), "{e}");
}

#[test]
fn the_shipped_synthetic_data_set_reads_and_says_it_is_synthetic() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tools/data/d765-synthetic");
    let ds = load(&dir).unwrap();
    assert!(ds.synthetic);
    let amps: Vec<f64> = ds
        .frequency_response
        .iter()
        .map(|f| f.amplitude_pct)
        .collect();
    assert_eq!(amps, vec![5.0, 40.0, 100.0]);
    for fr in &ds.frequency_response {
        assert!(
            fr.points.len() >= 20
                && fr.points[0].frequency_Hz <= 1.0
                && fr.points.last().unwrap().frequency_Hz >= 1000.0
        );
    }
    assert!(ds.time_series.len() >= 2 && !ds.leakage.is_empty());
    let size: u64 = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().metadata().unwrap().len())
        .sum();
    assert!(size < 2_000_000, "the committed data set is {size} bytes");
}

#[test]
fn simulate_inputs_are_checked_and_every_output_has_a_column() {
    let dir = std::env::temp_dir().join(format!("servovalve-bench-sim-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let f = dir.join("in.csv");
    std::fs::write(&f, "time,u_cmd,i_in,p_S,p_T,p_A\n0,0,0,1,1,1\n").unwrap();
    let e = read_inputs(&f).unwrap_err();
    assert_eq!((e.line, e.column.as_deref()), (Some(1), Some("p_B")), "{e}");
    std::fs::write(
        &f,
        "p_B,time,u_cmd,i_in,p_S,p_T,p_A\n1,0,0,0,2e7,1e5,1e7\n1,0.5,1,0,2e7,1e5,1e7\n",
    )
    .unwrap();
    let s = read_inputs(&f).unwrap();
    assert_eq!(s.at(0.7).u_cmd, 1.0);
    assert_eq!(s.at(0.2).u_cmd, 0.0);
    assert_eq!(s.at(0.2).p_B, 1.0);
    let _ = std::fs::remove_dir_all(&dir);
    let names = output_names();
    assert_eq!(
        names.len(),
        VARIABLES
            .iter()
            .filter(|v| v.causality == Causality::Output)
            .count()
    );
    assert!(names.contains(&"x_s_meas"), "{names:?}");
    for n in names {
        assert!(
            output_value(&Outputs::default(), n).is_some(),
            "output {n} has no column"
        );
    }
}

// ---- Review findings: encodings, line numbers, sampling, extra columns, leakage order ----

/// A time series `time_s,u_cmd_V,x_s_m` with the given time stamps.
fn series(times: &[f64]) -> String {
    let mut ts = String::from("time_s,u_cmd_V,x_s_m\n");
    for (k, t) in times.iter().enumerate() {
        ts.push_str(&format!("{t},{},{}\n", 0.1 * k as f64, 1e-6 * k as f64));
    }
    ts
}

fn loads(
    tag: &str,
    manifest: Option<&str>,
    files: &[(&str, &str)],
) -> servovalve_data::data::Dataset {
    let dir = dataset(tag, manifest, files);
    let ds = load(&dir).unwrap_or_else(|e| panic!("the data set must read: {e}"));
    let _ = std::fs::remove_dir_all(&dir);
    ds
}

#[test]
fn a_utf8_bom_and_quoted_header_names_are_read() {
    let ds = loads(
        "bom",
        None,
        &[
            (
                "fr.csv",
                "\u{feff}\"frequency_Hz\",\"gain_dB\",\"phase_deg\"\n1,0,-1\n10,-0.1,-5\n",
            ),
            (
                "lk.csv",
                "\u{feff}u_cmd_V,q_leak_m3s\n-1,1e-5\n0,1.8e-5\n1,1e-5\n",
            ),
        ],
    );
    let fr = &ds.frequency_response[0].points;
    assert_eq!(fr.len(), 2);
    assert_eq!(
        (fr[1].frequency_Hz, fr[1].gain_dB, fr[1].phase_deg),
        (10.0, -0.1, -5.0)
    );
    assert_eq!(ds.leakage[0].q_leak_m3s, vec![1e-5, 1.8e-5, 1e-5]);
    // An error after a BOM still names the right place.
    let e = fails(
        "bom-err",
        None,
        &[(
            "fr.csv",
            "\u{feff}\"frequency_Hz\",\"gain_dB\",\"phase_deg\"\n1,0,-1\n10,x,-5\n",
        )],
    );
    assert_eq!(
        (name(&e.file).as_str(), e.line, e.column.as_deref()),
        ("fr.csv", Some(3), Some("gain_dB")),
        "{e}"
    );
    let e = fails(
        "bom-unit",
        None,
        &[(
            "fr.csv",
            "\u{feff}\"frequency_Hz\",\"gain_dB\",\"phase_grad\"\n1,0,-1\n",
        )],
    );
    assert_eq!(
        (name(&e.file).as_str(), e.line, e.column.as_deref()),
        ("fr.csv", Some(1), Some("phase_grad")),
        "{e}"
    );
}

#[test]
fn a_bom_at_the_start_of_the_manifest_is_accepted() {
    let m = "\u{feff}{\n  \"name\": \"bom\",\n  \"supply_pressure_Pa\": 2.11e7,\n  \"tank_pressure_Pa\": 1e5,\n  \"leakage\": [ {\"file\": \"lk.csv\"} ]\n}\n";
    let ds = loads("bom-json", Some(m), &[]);
    assert_eq!((ds.name.as_str(), ds.leakage.len()), ("bom", 1));
    // A syntax error after the BOM is still placed at its line.
    let bad = "\u{feff}{\n  \"name\": \"x\",\n  \"supply_pressure_Pa\": 2e7,\n  \"leakage\": [ {\"file\": \"lk.csv\" ]\n}\n";
    let e = fails("bom-json-bad", Some(bad), &[]);
    assert_eq!(
        (name(&e.file).as_str(), e.line),
        ("dataset.json", Some(4)),
        "{e}"
    );
    // A content error after the BOM names the key and its line.
    let m = "\u{feff}{\n  \"supply_pressure_Pa\": 2e7,\n  \"leakage\": [\n    {\"file\": \"nowhere.csv\"}\n  ]\n}\n";
    let e = fails("bom-json-key", Some(m), &[]);
    assert_eq!(
        (e.line, e.column.as_deref()),
        (Some(4), Some("leakage[0].file")),
        "{e}"
    );
}

#[test]
fn crlf_line_ends_and_trailing_empty_lines_keep_working() {
    let m = "{\r\n  \"name\": \"crlf\",\r\n  \"supply_pressure_Pa\": 2.11e7,\r\n  \"tank_pressure_Pa\": 1e5,\r\n  \"frequency_response\": [ {\"file\": \"fr.csv\", \"amplitude_pct\": 40} ],\r\n  \"leakage\": [ {\"file\": \"lk.csv\"} ]\r\n}\r\n\r\n";
    let ds = loads(
        "crlf",
        Some(m),
        &[
            (
                "fr.csv",
                "frequency_Hz,gain_dB,phase_deg\r\n1,0,-1\r\n10,-0.1,-5\r\n\r\n\r\n",
            ),
            (
                "lk.csv",
                "u_cmd_V,q_leak_m3s\r\n-1,1e-5\r\n0,1.8e-5\r\n1,1e-5\r\n\n  \n",
            ),
        ],
    );
    assert_eq!(ds.frequency_response[0].points.len(), 2);
    assert_eq!(ds.frequency_response[0].points[1].phase_deg, -5.0);
    assert_eq!(ds.leakage[0].q_leak_m3s.len(), 3);
    // Errors in CRLF files keep their lines and columns.
    let e = fails(
        "crlf-nan",
        None,
        &[(
            "fr.csv",
            "frequency_Hz,gain_dB,phase_deg\r\n1,0,-1\r\n10,NaN,-5\r\n\r\n",
        )],
    );
    assert_eq!(
        (name(&e.file).as_str(), e.line, e.column.as_deref()),
        ("fr.csv", Some(3), Some("gain_dB")),
        "{e}"
    );
    let m = "{\r\n  \"supply_pressure_Pa\": 2e7,\r\n  \"frequency_response\": [\r\n    {\"file\": \"fr.csv\", \"amplitude_pct\": \"forty\"}\r\n  ]\r\n}\r\n";
    let e = fails("crlf-key", Some(m), &[]);
    assert_eq!(
        (e.line, e.column.as_deref()),
        (Some(4), Some("frequency_response[0].amplitude_pct")),
        "{e}"
    );
}

#[test]
fn blank_lines_do_not_shift_the_reported_lines() {
    // Blank line between header (line 1) and data: a header error is on line 1.
    let e = fails(
        "blank-missing",
        None,
        &[("fr.csv", "frequency_Hz,gain_dB\n\n1,0\n10,-1\n")],
    );
    assert_eq!(
        (name(&e.file).as_str(), e.line, e.column.as_deref()),
        ("fr.csv", Some(1), Some("phase_deg")),
        "{e}"
    );
    // Blank line before the header (now line 2): a header error is on line 2.
    let e = fails(
        "blank-unit",
        None,
        &[("lk.csv", "\nu_cmd_V,q_leak_gpm\n-1,1\n0,2\n1,1\n")],
    );
    assert_eq!(
        (name(&e.file).as_str(), e.line, e.column.as_deref()),
        ("lk.csv", Some(2), Some("q_leak_gpm")),
        "{e}"
    );
    let e = fails(
        "blank-abscissa",
        None,
        &[("lk.csv", "\n\nq_leak_m3s\n1e-5\n2e-5\n1e-5\n")],
    );
    assert_eq!(
        (name(&e.file).as_str(), e.line, e.column.as_deref()),
        ("lk.csv", Some(3), Some("u_cmd_V")),
        "{e}"
    );
    let e = fails(
        "blank-missing2",
        None,
        &[("fr.csv", "\n  \nfrequency_Hz,gain_dB\n\n1,0\n10,-1\n")],
    );
    assert_eq!(
        (name(&e.file).as_str(), e.line, e.column.as_deref()),
        ("fr.csv", Some(3), Some("phase_deg")),
        "{e}"
    );
    // Data lines keep their real file line, before and after blank lines.
    let e = fails(
        "blank-nan",
        None,
        &[(
            "fr.csv",
            "\nfrequency_Hz,gain_dB,phase_deg\n\n1,0,-1\n\n10,NaN,-5\n",
        )],
    );
    assert_eq!(
        (name(&e.file).as_str(), e.line, e.column.as_deref()),
        ("fr.csv", Some(6), Some("gain_dB")),
        "{e}"
    );
    let e = fails(
        "blank-freq",
        None,
        &[(
            "fr.csv",
            "\nfrequency_Hz,gain_dB,phase_deg\n\n10,0,-1\n\n1,0,-1\n",
        )],
    );
    assert_eq!(
        (e.line, e.column.as_deref()),
        (Some(6), Some("frequency_Hz")),
        "{e}"
    );
    let mut ts = String::from("\ntime_s,u_cmd_V,x_s_m\n\n");
    for k in 0..12 {
        let t = if k == 6 { 6.5e-3 } else { k as f64 * 1e-3 };
        ts.push_str(&format!("{t},0,0\n"));
    }
    // k = 6 is on file line 3 + 7 = 10.
    let e = fails("blank-uneven", None, &[("ts.csv", &ts)]);
    assert_eq!(
        (name(&e.file).as_str(), e.line, e.column.as_deref()),
        ("ts.csv", Some(10), Some("time_s")),
        "{e}"
    );
}

#[test]
fn float32_jitter_in_time_stamps_is_accepted() {
    // 10 kHz from t = 10 s, time stamps stored as float32 (ulp 9.5e-7 s = 1 % of the step):
    // each stamp is off its grid point by up to half an ulp.
    let times: Vec<f64> = (0..4000)
        .map(|k| (10.0 + k as f64 * 1e-4) as f32 as f64)
        .collect();
    let ds = loads("f32", None, &[("ts.csv", &series(&times))]);
    assert_eq!(ds.time_series[0].time_s.len(), 4000);
    // Jitter of +-0.8 % of the step (a deterministic pseudo-random pattern) is accepted too.
    let times: Vec<f64> = (0..500)
        .map(|k| 10.0 + 1e-3 * (k as f64 + 0.008 * ((k * 7919 % 201) as f64 / 100.0 - 1.0)))
        .collect();
    loads("jitter", None, &[("ts.csv", &series(&times))]);
}

#[test]
fn a_sample_more_than_one_percent_off_the_grid_is_rejected_at_its_line() {
    let mut times: Vec<f64> = (0..200).map(|k| 1.0 + k as f64 * 1e-3).collect();
    times[120] += 0.015e-3;
    let e = fails("off-grid", None, &[("ts.csv", &series(&times))]);
    // Header on line 1, k = 120 on line 122.
    assert_eq!(
        (name(&e.file).as_str(), e.line, e.column.as_deref()),
        ("ts.csv", Some(122), Some("time_s")),
        "{e}"
    );
    assert!(e.message.contains("uniformly"), "{e}");
    // A missing sample (a gap of one step) is placed at the first sample after the gap.
    let times: Vec<f64> = (0..200)
        .map(|k| if k < 150 { k } else { k + 1 } as f64 * 1e-3)
        .collect();
    let e = fails("gap", None, &[("ts.csv", &series(&times))]);
    assert_eq!(
        (e.line, e.column.as_deref()),
        (Some(152), Some("time_s")),
        "{e}"
    );
}

#[test]
fn extra_columns_without_a_unit_suffix_are_ignored() {
    let mut ts = String::from("time_s,u_cmd_V,x_s_rel,x_s_m,i_in,gain_note\n");
    for k in 0..16 {
        ts.push_str(&format!(
            "{},{},{},{},7,1\n",
            k as f64 * 1e-3,
            0.1 * k as f64,
            0.5,
            1e-6 * k as f64
        ));
    }
    let ds = loads(
        "extra",
        None,
        &[
            ("ts.csv", &ts),
            (
                "lk.csv",
                "x_s_rel,x_s_mm,q_leak_m3s\n-1,-0.1,1e-5\n0,0,1.8e-5\n1,0.1,1e-5\n",
            ),
        ],
    );
    assert_eq!(ds.time_series[0].x_s_m[3], 3e-6);
    match &ds.leakage[0].abscissa {
        LeakageAbscissa::Position(x) => assert!(
            x.len() == 3
                && (x[0] + 1e-4).abs() < 1e-18
                && x[1] == 0.0
                && (x[2] - 1e-4).abs() < 1e-18,
            "{x:?}"
        ),
        a => panic!("{a:?}"),
    }
    // Errors in the quantity's column name that column, not the extra one before it.
    let e = fails(
        "extra-err",
        None,
        &[(
            "lk.csv",
            "x_s_rel,x_s_m,q_leak_m3s\n-1,-1e-4,1e-5\n0,1e-4,1.8e-5\n1,0,1e-5\n",
        )],
    );
    assert_eq!(
        (name(&e.file).as_str(), e.line, e.column.as_deref()),
        ("lk.csv", Some(4), Some("x_s_m")),
        "{e}"
    );
}

#[test]
fn the_right_quantity_with_a_wrong_unit_is_still_rejected() {
    let mut ts = String::from("time_s,u_cmd_V,x_s_rel,x_s_in\n");
    for k in 0..16 {
        ts.push_str(&format!("{},0,0,0\n", k as f64 * 1e-3));
    }
    let e = fails("inch", None, &[("ts.csv", &ts)]);
    assert_eq!(
        (name(&e.file).as_str(), e.line, e.column.as_deref()),
        ("ts.csv", Some(1), Some("x_s_in")),
        "{e}"
    );
    assert!(e.message.contains("unit 'in'"), "{e}");
    let e = fails(
        "psi",
        None,
        &[("ts.csv", &ts.replace("x_s_rel,x_s_in", "x_s_m,p_S_psi"))],
    );
    assert_eq!(
        (e.line, e.column.as_deref()),
        (Some(1), Some("p_S_psi")),
        "{e}"
    );
}

#[test]
fn a_descending_leakage_curve_is_read_ascending() {
    let ds = loads(
        "desc",
        None,
        &[(
            "lk.csv",
            "u_cmd_V,q_leak_m3s\n2,1e-5\n0.5,1.8e-5\n-1,1.2e-5\n",
        )],
    );
    match &ds.leakage[0].abscissa {
        LeakageAbscissa::Command(u) => assert_eq!(u, &vec![-1.0, 0.5, 2.0]),
        a => panic!("{a:?}"),
    }
    assert_eq!(ds.leakage[0].q_leak_m3s, vec![1.2e-5, 1.8e-5, 1e-5]);
}

#[test]
fn a_non_monotonic_leakage_curve_is_rejected_at_its_line() {
    let e = fails(
        "nonmono",
        None,
        &[("lk.csv", "u_cmd_V,q_leak_m3s\n1,1e-5\n0,1.8e-5\n2,1e-5\n")],
    );
    assert_eq!(
        (name(&e.file).as_str(), e.line, e.column.as_deref()),
        ("lk.csv", Some(4), Some("u_cmd_V")),
        "{e}"
    );
    let e = fails(
        "nonmono-up",
        None,
        &[(
            "lk.csv",
            "u_cmd_V,q_leak_m3s\n-1,1e-5\n0,1.8e-5\n1,1e-5\n0.5,1e-5\n",
        )],
    );
    assert_eq!(
        (e.line, e.column.as_deref()),
        (Some(5), Some("u_cmd_V")),
        "{e}"
    );
    // A held value is a repeat, but two distinct values are no sweep: refused at the end.
    let e = fails(
        "repeat",
        None,
        &[(
            "lk.csv",
            "x_s_m,q_leak_m3s\n1e-4,1e-5\n1e-4,1.8e-5\n0,1e-5\n",
        )],
    );
    assert_eq!(
        (e.line, e.column.as_deref()),
        (Some(4), Some("x_s_m")),
        "{e}"
    );
    assert!(e.to_string().contains("at least 3 distinct values"), "{e}");
}

#[test]
fn repeats_and_repeated_sweeps_are_read_ascending_with_the_repeats_kept() {
    // Two sweeps up, the second with a setting held over two rows: 7 points, each abscissa
    // value 2 or 3 times, sorted ascending with the repeats in file order.
    let ds = loads(
        "repeats",
        None,
        &[(
            "lk.csv",
            "u_cmd_V,q_leak_m3s\n-1,1.0e-5\n0,1.8e-5\n1,1.1e-5\n-1,1.2e-5\n0,1.9e-5\n0,2.0e-5\n1,1.3e-5\n",
        )],
    );
    match &ds.leakage[0].abscissa {
        LeakageAbscissa::Command(u) => {
            assert_eq!(u, &vec![-1.0, -1.0, 0.0, 0.0, 0.0, 1.0, 1.0])
        }
        a => panic!("{a:?}"),
    }
    assert_eq!(
        ds.leakage[0].q_leak_m3s,
        vec![1.0e-5, 1.2e-5, 1.8e-5, 1.9e-5, 2.0e-5, 1.1e-5, 1.3e-5]
    );
    // Descending sweeps too.
    let ds = loads(
        "repeats-down",
        None,
        &[(
            "lk.csv",
            "u_cmd_V,q_leak_m3s\n1,1e-5\n0,2e-5\n-1,3e-5\n1,4e-5\n0,5e-5\n-1,6e-5\n",
        )],
    );
    assert_eq!(
        ds.leakage[0].q_leak_m3s,
        vec![3e-5, 6e-5, 2e-5, 5e-5, 1e-5, 4e-5]
    );
}

#[test]
fn a_sweep_up_and_back_down_or_a_constant_column_is_refused_saying_why() {
    // Up, then down: the way back is a sweep against the first's direction, one distinct
    // value at a time, so it is refused where it turns (line 6: 1 after 2), naming the
    // hysteresis that its branches would carry into the noise.
    let e = fails(
        "updown",
        None,
        &[(
            "lk.csv",
            "u_cmd_V,q_leak_m3s\n-1,1e-5\n0,1.8e-5\n1,1e-5\n0,1.9e-5\n-1,1.1e-5\n",
        )],
    );
    assert_eq!(
        (e.line, e.column.as_deref()),
        (Some(6), Some("u_cmd_V")),
        "{e}"
    );
    assert!(e.to_string().contains("hysteresis"), "{e}");
    let e = fails(
        "constant",
        None,
        &[("lk.csv", "u_cmd_V,q_leak_m3s\n0,1e-5\n0,1.8e-5\n0,1e-5\n")],
    );
    assert!(e.to_string().contains("same value"), "{e}");
}
