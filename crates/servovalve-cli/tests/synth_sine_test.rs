//! The generator's `sine_test` block (`synth`): bad values are refused by name, the block
//! is recorded in the manifest, and a data set made through a finer path (the blind
//! study's: twice the steps, rtol 1e-8, longer windows) agrees with the reference data set
//! and with the diagnosis' fast test within the sine tests' known accuracy (`frf::accuracy`:
//! the midpoint hold at the normal step is 0.08 deg off its finer-step limit at 3 Hz and
//! 1.4e-3 dB at 1 kHz; the fast test is within 1e-3 dB / 0.01 deg of the converged
//! reference) and differs from it (another path, not the same numbers).

use std::path::PathBuf;

use servovalve::params::Parameters;
use servovalve_bench::frf::{self, SineTestConfig};
use servovalve_bench::synth;
use servovalve_data::data;

fn scratch(tag: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("servovalve-synth-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// A configuration with one amplitude and the given frequencies, no noise, and `extra`
/// top-level keys.
fn config(freqs: (f64, f64, usize), extra: &str) -> String {
    format!(
        r#"{{"name": "sine test block", "supply_pressure_Pa": 21100000.0,
            "tank_pressure_Pa": 100000.0, "parameters": {{}},
            "frequency_response": {{"amplitudes_pct": [40], "f_min_Hz": {}, "f_max_Hz": {},
            "points": {}, "gain_noise_dB": 0, "phase_noise_deg": 0}}{extra}}}"#,
        freqs.0, freqs.1, freqs.2
    )
}

fn read(tag: &str, text: &str) -> Result<synth::SynthConfig, String> {
    let dir = scratch(tag);
    let path = dir.join("config.json");
    std::fs::write(&path, text).unwrap();
    synth::read_config(&path).map_err(|e| e.to_string())
}

#[test]
fn bad_sine_test_values_are_refused_naming_the_key() {
    let bad = [
        (r#""settle_cycles": -1"#, "sine_test.settle_cycles"),
        (r#""settle_cycles": 2.5"#, "sine_test.settle_cycles"),
        (r#""fit_cycles": 0"#, "sine_test.fit_cycles"),
        (r#""step_division": 0"#, "sine_test.step_division"),
        (r#""step_division": 101"#, "sine_test.step_division"),
        (r#""rtol": 0"#, "sine_test.rtol"),
        (r#""rtol": 0.1"#, "sine_test.rtol"),
        (r#""rtol": "tight""#, "sine_test.rtol"),
        (r#""settle_time_s": -0.01"#, "sine_test.settle_time_s"),
        (r#""fit_time_s": 11"#, "sine_test.fit_time_s"),
        (r#""fit_time": 0.02"#, "sine_test.fit_time"),
        (r#""hold": 1"#, "sine_test.hold"),
        (r#""hold": "zoh""#, "sine_test.hold"),
    ];
    for (i, (kv, key)) in bad.iter().enumerate() {
        let e = read(
            &format!("bad{i}"),
            &config((10.0, 100.0, 2), &format!(r#", "sine_test": {{{kv}}}"#)),
        )
        .expect_err(kv);
        assert!(e.contains(key), "{kv}: {e}");
    }
    let e = read("notobj", &config((10.0, 100.0, 2), r#", "sine_test": 3"#)).unwrap_err();
    assert!(e.contains("sine_test") && e.contains("object"), "{e}");
    let e = read(
        "unknown",
        &config((10.0, 100.0, 2), r#", "sine_test": {"holds": "linear"}"#),
    )
    .unwrap_err();
    assert!(
        e.contains("sine_test.holds") && e.contains("unknown") && e.contains("step_division"),
        "{e}"
    );
}

#[test]
fn without_the_block_the_reference_test_is_used_and_keys_override_it_one_by_one() {
    let c = read("none", &config((10.0, 100.0, 2), "")).unwrap();
    assert_eq!(c.sine_test, SineTestConfig::new(211e5, 1e5));
    assert!(!c.sine_test_given);
    let c = read(
        "some",
        &config(
            (10.0, 100.0, 2),
            r#", "sine_test": {"rtol": 1e-8, "fit_cycles": 4, "hold": "linear"}"#,
        ),
    )
    .unwrap();
    let want = SineTestConfig {
        rtol: Some(1e-8),
        fit_cycles: 4,
        hold: frf::Hold::Linear,
        ..SineTestConfig::new(211e5, 1e5)
    };
    assert_eq!(c.sine_test, want);
    assert!(c.sine_test_given);
}

/// Gain and phase of a generated (noise-free) data set at 40 %.
fn generate(tag: &str, text: &str) -> (Vec<(f64, f64, f64)>, serde_json::Value) {
    let dir = scratch(tag);
    let path = dir.join("config.json");
    std::fs::write(&path, text).unwrap();
    let c = synth::read_config(&path).unwrap();
    synth::make_dataset(&c, "config.json", &dir.join("data"), 3, &|_| {}).unwrap();
    let ds = data::load(&dir.join("data")).unwrap();
    let manifest: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("data/dataset.json")).unwrap())
            .unwrap();
    let pts = ds.frequency_response[0]
        .points
        .iter()
        .map(|p| (p.frequency_Hz, p.gain_dB, p.phase_deg))
        .collect();
    (pts, manifest)
}

#[test]
fn a_finer_path_agrees_with_the_reference_within_the_sine_tests_accuracy_and_is_recorded() {
    let freqs = (10.0, 1000.0, 3);
    let block = r#", "sine_test": {"settle_cycles": 5, "settle_time_s": 0.05, "fit_cycles": 3,
        "fit_time_s": 0.03, "rtol": 1e-8, "step_division": 2}"#;
    let (fine, m_fine) = generate("fine", &config(freqs, block));
    let (reference, m_ref) = generate("ref", &config(freqs, ""));
    // The manifest records the effective block when the configuration has one.
    let st = &m_fine["generator"]["sine_test"];
    assert_eq!(st["step_division"], 2);
    assert_eq!(st["rtol"], 1e-8);
    assert_eq!(st["settle_cycles"], 5);
    assert_eq!(st["fit_time_s"], 0.03);
    assert!(m_ref["generator"].get("sine_test").is_none());
    // The fast test of the diagnosis on the same points.
    let fast = frf::sweep(
        &Parameters::default(),
        &[40.0],
        &frf::log_space(freqs.0, freqs.1, freqs.2),
        &SineTestConfig::fast(211e5, 1e5),
        &|_, _| {},
    )
    .unwrap();
    let mut differs = false;
    for ((f, g, p), ((_, g0, p0), q)) in fine.iter().zip(reference.iter().zip(&fast[0].points)) {
        // The midpoint hold's error at the normal step bounds the difference (halving the
        // step removes three quarters of it): 0.1 deg and 2e-3 dB.
        assert!(
            (g - g0).abs() <= 2e-3 && (p - p0).abs() <= 0.1,
            "{f} Hz: fine {g} dB {p} deg, reference {g0} dB {p0} deg"
        );
        // The fine path is near the converged limit, the fast test within 1e-3 dB / 0.01 deg
        // of it (plus the files' rounding to 1e-4 dB / 1e-3 deg).
        assert!(
            (g - q.gain_dB).abs() <= 1.1e-3 && (p - q.phase_deg).abs() <= 0.011,
            "{f} Hz: fine {g} dB {p} deg, fast {} dB {} deg",
            q.gain_dB,
            q.phase_deg
        );
        println!(
            "{f} Hz: fine - reference {:+.1e} dB {:+.1e} deg, fine - fast {:+.1e} dB {:+.1e} deg",
            g - g0,
            p - p0,
            g - q.gain_dB,
            p - q.phase_deg
        );
        differs |= g != g0 || p != p0;
    }
    assert!(
        differs,
        "the finer path gave the reference's numbers: the block was not used"
    );
}

/// Every amplitude again at a second supply (`extra_supply_pressures_Pa`, entrained air's
/// separating test): the generator writes the responses with their own supply, the reader
/// keeps it, and `compare` simulates each response at its own supply: with the true valve
/// (no noise, 5 % air) both agree with the data to the sine tests' accuracy, and the two
/// supplies' responses differ (air softens the oil more at lower pressure) by far more.
#[test]
fn a_second_supply_is_generated_read_and_simulated_at_its_own_pressure() {
    let text = r#"{"name": "two supplies", "supply_pressure_Pa": 2.0e6, "tank_pressure_Pa": 1e5,
        "parameters": {"air_fraction": 0.05},
        "frequency_response": {"amplitudes_pct": [40], "f_min_Hz": 100, "f_max_Hz": 400, "points": 2,
        "gain_noise_dB": 0, "phase_noise_deg": 0, "extra_supply_pressures_Pa": [1.05e6]}}"#;
    let dir = scratch("two-supplies");
    std::fs::write(dir.join("config.json"), text).unwrap();
    let c = synth::read_config(&dir.join("config.json")).unwrap();
    synth::make_dataset(&c, "config.json", &dir.join("data"), 3, &|_| {}).unwrap();
    let ds = data::load(&dir.join("data")).unwrap();
    assert_eq!(ds.frequency_response.len(), 2);
    assert_eq!(ds.frequency_response[0].supply_Pa(&ds), 2.0e6);
    assert_eq!(ds.frequency_response[1].supply_Pa(&ds), 1.05e6);
    assert!(ds.frequency_response[1]
        .file
        .ends_with("fr_040_10.5bar.csv"));
    let truth = Parameters {
        air_fraction: 0.05,
        ..Default::default()
    };
    let cmp = servovalve_cli::report::compare(&ds, &truth, &|_| {}).unwrap();
    for a in &cmp.amplitudes {
        for (m, s) in a.measured.iter().zip(&a.simulated) {
            assert!(
                (m.gain_dB - s.gain_dB).abs() < 0.01 && (m.phase_deg - s.phase_deg).abs() < 0.1,
                "{}: {} Hz measured {} dB {} deg, simulated {} dB {} deg",
                a.label(),
                m.frequency_Hz,
                m.gain_dB,
                m.phase_deg,
                s.gain_dB,
                s.phase_deg
            );
        }
    }
    assert_eq!(cmp.amplitudes[1].figure(), "bode_040_10.5bar.svg");
    let (hi, lo) = (
        &ds.frequency_response[0].points,
        &ds.frequency_response[1].points,
    );
    let apart = hi
        .iter()
        .zip(lo)
        .map(|(a, b)| (a.phase_deg - b.phase_deg).abs())
        .fold(0.0, f64::max);
    assert!(
        apart > 0.5,
        "the two supplies' responses differ by {apart} deg only"
    );
}
