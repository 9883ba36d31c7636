//! The comparison report: the paper's validity criterion, phase wrapping, and a whole
//! report made from a small hand-made data set whose "measurements" are the model's own
//! responses (so the model must be valid over the whole band), with and without the
//! synthetic flag.

use std::fs;

use servovalve::params::Parameters;
use servovalve::valve::blocked_port_leakage;
use servovalve_bench::frf::{sweep, SineTestConfig};
use servovalve_cli::report::{compare, phase_error, validity, write_report};
use servovalve_data::data::{self, BodePoint};

fn bp(f: f64, g: f64, p: f64) -> BodePoint {
    BodePoint {
        frequency_Hz: f,
        gain_dB: g,
        phase_deg: p,
    }
}

#[test]
fn phase_errors_are_wrapped_to_plus_minus_180() {
    assert_eq!(phase_error(-350.0, 5.0), 5.0);
    assert_eq!(phase_error(170.0, -170.0), -20.0);
    assert_eq!(phase_error(-190.0, 175.0), -5.0);
    assert_eq!(phase_error(180.0, 0.0), 180.0);
    assert_eq!(phase_error(-180.0, 0.0), 180.0);
    assert_eq!(phase_error(-96.0, -90.0), -6.0);
}

#[test]
fn validity_is_the_last_frequency_before_the_first_violation() {
    let meas = [
        bp(10.0, 0.0, -5.0),
        bp(100.0, -1.0, -40.0),
        bp(300.0, -3.0, -90.0),
        bp(500.0, -6.0, -130.0),
    ];
    // Within 0.5 dB and 6 deg up to 100 Hz; 0.6 dB off at 300 Hz.
    let sim = [
        bp(10.0, 0.4, -10.9),
        bp(100.0, -1.5, -34.1),
        bp(300.0, -3.6, -90.0),
        bp(500.0, -6.0, -130.0),
    ];
    assert_eq!(validity(&meas, &sim), (Some(100.0), Some(300.0)));
    // Exactly at the tolerance is still valid.
    let edge = [
        bp(10.0, 0.5, -11.0),
        bp(100.0, -1.0, -40.0),
        bp(300.0, -3.0, -90.0),
        bp(500.0, -6.0, -130.0),
    ];
    assert_eq!(validity(&meas, &edge), (Some(500.0), None));
    // Out at the first frequency: valid nowhere.
    let bad = [
        bp(10.0, 0.0, 2.0),
        bp(100.0, -1.0, -40.0),
        bp(300.0, -3.0, -90.0),
        bp(500.0, -6.0, -130.0),
    ];
    assert_eq!(validity(&meas, &bad), (None, Some(10.0)));
}

/// A data set whose measurements are the default model's own responses.
fn own_data_set(dir: &std::path::Path, synthetic: bool) {
    let _ = fs::remove_dir_all(dir);
    fs::create_dir_all(dir).unwrap();
    let p = Parameters::default();
    let freqs = [20.0, 80.0, 200.0];
    let r = sweep(
        &p,
        &[40.0],
        &freqs,
        &SineTestConfig::new(211e5, 1e5),
        &|_, _| {},
    )
    .unwrap();
    let mut fr = String::from("frequency_Hz,gain_dB,phase_deg\n");
    for b in &r[0].points {
        fr.push_str(&format!(
            "{},{},{}\n",
            b.frequency_Hz, b.gain_dB, b.phase_deg
        ));
    }
    fs::write(dir.join("fr_040.csv"), fr).unwrap();
    let mut lk = String::from("x_s_m,q_leak_m3s\n");
    for k in 0..41 {
        let x = -20e-6 + 1e-6 * k as f64;
        lk.push_str(&format!(
            "{x:e},{:e}\n",
            blocked_port_leakage(&p, x, 211e5, 1e5).unwrap().q_total
        ));
    }
    fs::write(dir.join("leakage.csv"), lk).unwrap();
    let manifest = format!(
        r#"{{"name": "own responses", "synthetic": {synthetic}, "supply_pressure_Pa": 2.11e7, "tank_pressure_Pa": 1e5,
            "frequency_response": [{{"file": "fr_040.csv", "amplitude_pct": 40}}],
            "leakage": [{{"file": "leakage.csv", "ports": "blocked"}}]}}"#
    );
    fs::write(dir.join("dataset.json"), manifest).unwrap();
}

#[test]
fn a_report_of_the_models_own_responses_finds_it_valid_everywhere_and_says_if_synthetic() {
    for synthetic in [true, false] {
        let dir = std::env::temp_dir().join(format!(
            "servovalve-report-{}-{synthetic}",
            std::process::id()
        ));
        own_data_set(&dir.join("data"), synthetic);
        let ds = data::load(&dir.join("data")).unwrap();
        let c = compare(&ds, &Parameters::default(), &|_| {}).unwrap();
        let a = &c.amplitudes[0];
        assert_eq!(
            a.valid_up_to_hz,
            Some(200.0),
            "the model against itself is valid over the band"
        );
        assert_eq!(a.first_violation_hz, None);
        let fit = c.leakage[0].as_ref().expect("the leakage fit runs");
        assert!(
            fit.max_error_lpm < 1e-3,
            "the model's own curve is fitted exactly: {} l/min",
            fit.max_error_lpm
        );
        let out = dir.join("report");
        write_report(&ds, &c, &out).unwrap();
        let md = fs::read_to_string(out.join("report.md")).unwrap();
        assert_eq!(
            md.starts_with("> **SYNTHETIC DATA**"),
            synthetic,
            "synthetic notice on top exactly when synthetic"
        );
        assert!(
            md.contains("|---|---|---|---|---|---|---|\n| 40 % | 200 Hz | - |"),
            "validity row, right under its table header: {md}"
        );
        let json: serde_json::Value =
            serde_json::from_str(&fs::read_to_string(out.join("report.json")).unwrap()).unwrap();
        assert_eq!(json["synthetic"], serde_json::Value::Bool(synthetic));
        assert_eq!(json["frequency_response"][0]["valid_up_to_Hz"], 200.0);
        for svg in ["bode_040.svg", "leakage_0.svg"] {
            let text = fs::read_to_string(out.join(svg)).unwrap();
            assert!(
                text.starts_with("<svg") && text.trim_end().ends_with("</svg>"),
                "{svg} is an SVG document"
            );
            assert_eq!(
                text.contains("SYNTHETIC"),
                synthetic,
                "{svg}: synthetic notice exactly when synthetic"
            );
        }
        let _ = fs::remove_dir_all(&dir);
    }
}
