//! `fit-leakage` reports the lack-of-fit tests and the overlap-law comparison in its text and
//! its JSON (issue 17, item 6). The laws' correctness is tested in servovalve-ident
//! (`analysis_leakage_laws.rs`, against another transcription of model.md); here the curves
//! come from the library's law models and the test is of what the command line says.

use std::fs;
use std::path::Path;
mod common;
use common::{cli, one_line, s, scratch};
use servovalve::params::Parameters;
use servovalve_bench::rng::Rng;
use servovalve_ident::leakage::{model_leakage_law, OverlapLaw};

/// A data set whose leakage curve is `law`'s at the data-formats sampling, noise 0.004 l/min.
fn dataset(dir: &Path, law: OverlapLaw, seed: u64) {
    let mut x: Vec<f64> = (0..61)
        .map(|k| -20e-6 + 40e-6 * k as f64 / 60.0)
        .chain((0..21).map(|k| -400e-6 + 40e-6 * k as f64))
        .collect();
    x.sort_by(f64::total_cmp);
    x.dedup_by(|a, b| (*a - *b).abs() < 1e-12);
    let mut p = Parameters::default();
    (p.e, p.d_r) = (1.6e-6, 4.4e-6);
    (p.x_10, p.x_20, p.x_30, p.x_40) = (1.5e-6, 1.8e-6, 2.6e-6, 2.2e-6);
    let q = model_leakage_law(law, 2.11e7, 1e5)(&p, &x).unwrap();
    let mut rng = Rng::new(seed);
    let mut t = String::from("x_s_m,q_leak_m3s\n");
    for (x, q) in x.iter().zip(q) {
        t += &format!("{x:e},{:e}\n", q + 0.004 / 60000.0 * rng.normal());
    }
    fs::write(dir.join("leak.csv"), t).unwrap();
    fs::write(
        dir.join("dataset.json"),
        r#"{"name": "t", "synthetic": true, "supply_pressure_Pa": 2.11e7, "tank_pressure_Pa": 1e5,
  "leakage": [{"file": "leak.csv", "ports": "blocked"}]}
"#,
    )
    .unwrap();
}

fn json_of(path: &Path) -> serde_json::Value {
    serde_json::from_str(&fs::read_to_string(path).unwrap()).unwrap()
}

#[test]
fn the_law_comparison_is_in_the_text_and_the_json() {
    for (law, seed) in [(OverlapLaw::ScaledCap, 1), (OverlapLaw::ConstantCap, 2)] {
        let dir = scratch(law.name());
        dataset(&dir, law, seed);
        let json = dir.join("fit.json");
        let out = cli(&["fit-leakage", "--data", s(&dir), "--json", s(&json)]);
        let text = String::from_utf8_lossy(&out.stdout).to_string();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let j = json_of(&json);
        let laws = &j["laws"];
        assert_eq!(laws["criterion"], "BIC", "{laws}");
        assert_eq!(laws["model_law"], "scaled_cap");
        assert_eq!(laws["preferred"], law.name(), "{text}");
        let in_doubt = law != OverlapLaw::ScaledCap;
        assert_eq!(laws["law_in_doubt"], in_doubt, "{text}");
        assert_eq!(laws["fits"].as_array().unwrap().len(), 3);
        // The top level is the model's law's fit, with its structure tests.
        assert_eq!(j["noise_source"], "differences");
        assert!(j["structure"]["runs_test"]["p_value"].is_number(), "{j}");
        assert!(j["structure"]["lag1_test"]["z"].is_number(), "{j}");
        assert_eq!(j["lack_of_fit"], in_doubt, "{text}");
        // Every widened interval holds the model's value and its own interval.
        for w in laws["widened"].as_array().unwrap() {
            let f = |k: &str| w[k].as_f64().unwrap();
            assert!(
                f("widened_low") <= f("ci_low") && f("ci_high") <= f("widened_high"),
                "{w}"
            );
            assert!(f("widened_low") <= f("value") && f("value") <= f("widened_high"));
        }
        assert!(text.contains(&format!("overlap law: the curve prefers {}", law.name())));
        assert_eq!(text.contains("the law is IN DOUBT"), in_doubt, "{text}");
        assert!(text.contains("runs test"), "{text}");
        fs::remove_dir_all(&dir).unwrap();
    }
}

#[test]
fn the_models_law_alone_and_a_bad_laws_option() {
    let dir = scratch("model-only");
    dataset(&dir, OverlapLaw::ScaledCap, 3);
    let json = dir.join("fit.json");
    let out = cli(&[
        "fit-leakage",
        "--data",
        s(&dir),
        "--laws",
        "model",
        "--json",
        s(&json),
    ]);
    assert!(out.status.success());
    let j = json_of(&json);
    assert!(j["laws"].is_null(), "{j}");
    assert!(!String::from_utf8_lossy(&out.stdout).contains("overlap law:"));
    let line = one_line(
        &cli(&["fit-leakage", "--data", s(&dir), "--laws", "some"]),
        2,
    );
    assert!(
        line.contains("--laws must be 'all' or 'model', not 'some'"),
        "{line}"
    );
    fs::remove_dir_all(&dir).unwrap();
}

/// A bench that repeats its sweep writes the sweeps one after the other in one file: read
/// as one curve with repeats at equal spool positions, and the fit's noise is their raw
/// scatter (data-formats.md's leakage file, extended: see docs/diagnosis.md). The oracle
/// is the noise put in: 0.004 l/min, read from 3 x 21 points (42 degrees of freedom) within
/// +-30 % (the 99.9 % range of a chi-square with 42 degrees of freedom is about +-35 % in
/// variance, +-17 % in SD).
#[test]
fn a_curve_recorded_as_repeated_sweeps_takes_its_noise_from_the_repeats() {
    let dir = scratch("repeated-sweeps");
    let x: Vec<f64> = (0..21).map(|k| -20e-6 + 2e-6 * k as f64).collect();
    let mut p = Parameters::default();
    (p.e, p.d_r) = (1.6e-6, 4.4e-6);
    let q = model_leakage_law(OverlapLaw::ScaledCap, 2.11e7, 1e5)(&p, &x).unwrap();
    let mut rng = Rng::new(7);
    let mut t = String::from("x_s_m,q_leak_m3s\n");
    for _sweep in 0..3 {
        for (x, q) in x.iter().zip(&q) {
            t += &format!("{x:e},{:e}\n", q + 0.004 / 60000.0 * rng.normal());
        }
    }
    fs::write(dir.join("leak.csv"), t).unwrap();
    fs::write(
        dir.join("dataset.json"),
        r#"{"name": "t", "synthetic": true, "supply_pressure_Pa": 2.11e7, "tank_pressure_Pa": 1e5,
  "leakage": [{"file": "leak.csv", "ports": "blocked"}]}
"#,
    )
    .unwrap();
    let json = dir.join("fit.json");
    let out = cli(&[
        "fit-leakage",
        "--data",
        s(&dir),
        "--laws",
        "model",
        "--json",
        s(&json),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let j = json_of(&json);
    assert_eq!(j["noise_source"], "repeats", "{j}");
    let noise = j["noise_lpm"].as_f64().unwrap();
    assert!((0.7 * 0.004..1.3 * 0.004).contains(&noise), "{noise} l/min");
}
