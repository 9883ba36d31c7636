//! Hidden-effect tests of the diagnosis (`effects.md`, steps 4-6).
//!
//! Each data set is made by the model itself (the synthetic generator, `synth`) with ONE
//! effect switched on at a value the diagnosis is not given, plus measurement noise (0.05 dB,
//! 0.3 deg) and a 3 % error of a base parameter (B_f) that the diagnosis does not know
//! either. The diagnosis starts from the defaults and tries every default candidate; it must
//! name the effect, recover its parameter within 10 %, and predict the held-out band (the
//! frequencies above 80 % of the log band) with at most a quarter of the base model's RMS
//! phase error and no more gain error. Data from the base model with noise only must need no
//! effect. Data sets: 2 amplitudes (10 %, 40 %) x 9 frequencies from 20 Hz to 1 kHz. These
//! data are close to an inverse crime (issue 10 item 7): the same model with one base
//! parameter off, the reference sine test where the fit uses the fast one. The tests that
//! are not are the blind study (`servovalve_study::blind`): data through a finer path
//! (step/2, rtol 1e-8, longer windows), seven base parameters 5 % off, a leakage curve,
//! every effect, none and pairs; a reduced grid in `tests/analysis_blind.rs`, the full set
//! in `tools/bench/blind_diagnosis.sh`.
//!
//! The data sets and diagnoses are made once and shared between tests (`OnceLock`).

use std::path::PathBuf;
use std::process::Command;
use std::sync::OnceLock;

use servovalve::params::Parameters;
use servovalve_bench::synth;
use servovalve_data::data::{self, Dataset};
use servovalve_ident::diagnose::{
    self, diagnose, separating_test, DiagnoseOptions, Diagnosis, Split, Verdict,
};

/// A fresh scratch directory for this test process.
fn scratch(tag: &str) -> PathBuf {
    let dir =
        std::env::temp_dir().join(format!("servovalve-diagnose-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Generates a data set with the given parameter overrides (the "true" valve) through the
/// synthetic generator and loads it.
fn measured(tag: &str, overrides: &str, seed: u64) -> Dataset {
    measured_with_noise(tag, overrides, seed, 0.05, 0.3)
}

/// [`measured`] with the given gain and phase noise (dB, deg).
fn measured_with_noise(
    tag: &str,
    overrides: &str,
    seed: u64,
    gain_db: f64,
    phase_deg: f64,
) -> Dataset {
    let dir = scratch(tag);
    let cfg = dir.join("config.json");
    std::fs::write(
        &cfg,
        format!(
            r#"{{"name": "hidden effect test {tag}", "supply_pressure_Pa": 21100000.0,
                "tank_pressure_Pa": 100000.0, "parameters": {{ {overrides} }},
                "frequency_response": {{"amplitudes_pct": [10, 40], "f_min_Hz": 20,
                "f_max_Hz": 1000, "points": 9, "gain_noise_dB": {gain_db}, "phase_noise_deg": {phase_deg}}}}}"#
        ),
    )
    .unwrap();
    let c = synth::read_config(&cfg).unwrap();
    synth::make_dataset(&c, "config.json", &dir.join("data"), seed, &|_| {}).unwrap();
    data::load(&dir.join("data")).unwrap()
}

/// B_f 3 % above its default: the base model the diagnosis starts from is slightly wrong.
fn perturbed_b_f() -> String {
    format!("\"B_f\": {}", 1.03 * Parameters::default().B_f)
}

fn delay_case() -> &'static (Dataset, Diagnosis) {
    static CASE: OnceLock<(Dataset, Diagnosis)> = OnceLock::new();
    CASE.get_or_init(|| {
        let ds = measured(
            "delay",
            &format!("\"tau_d\": 1.5e-4, {}", perturbed_b_f()),
            11,
        );
        let d = diagnose(&ds, &Parameters::default(), &DiagnoseOptions::default()).unwrap();
        println!("{}", diagnose::summary(&d));
        (ds, d)
    })
}

fn value_of(d: &Diagnosis, id: &str, name: &str) -> f64 {
    d.candidate(id)
        .unwrap()
        .parameters
        .iter()
        .find(|p| p.name == name)
        .unwrap()
        .value
}

/// The held-out requirement: a quarter of the base's RMS phase error, no more gain error.
fn assert_held_out_gain(d: &Diagnosis) {
    let ((g0, p0), (g1, p1)) = (d.held_rms_base, d.held_rms_extended);
    assert!(
        p1 <= 0.25 * p0,
        "held-out RMS phase {p0:.2} deg -> {p1:.2} deg"
    );
    assert!(g1 <= g0, "held-out RMS gain {g0:.3} dB -> {g1:.3} dB");
    assert_eq!(d.held_out.len(), d.n_held);
}

#[test]
fn a_hidden_electronics_delay_is_named_recovered_and_predicts_the_held_out_band() {
    let (_, d) = delay_case();
    // Named, or reported ambiguous with the sensor filter only (its genuine look-alike now
    // that the sensor candidate filters what the recording sees: both add a phase lag that
    // grows with frequency), delay first and with the test that separates them.
    match &d.verdict {
        Verdict::Named(id) => assert_eq!(id, "delay", "{}", d.explanation),
        Verdict::Ambiguous(ids) => {
            assert_eq!(ids, &["delay", "sensor"], "{}", d.explanation);
            assert!(
                d.test_advice.is_some(),
                "an ambiguous verdict without advice"
            );
            assert!(d
                .separating_test
                .as_deref()
                .unwrap_or("")
                .contains("gain peak"));
        }
        other => panic!("{other:?}: {}", d.explanation),
    }
    let tau_d = value_of(d, "delay", "tau_d");
    assert!(
        (tau_d / 1.5e-4 - 1.0).abs() < 0.10,
        "tau_d = {tau_d:e} s, hidden 1.5e-4 s"
    );
    let p = d
        .candidate("delay")
        .unwrap()
        .parameters
        .iter()
        .find(|p| p.name == "tau_d")
        .unwrap();
    let sd = p.sd.expect("a determined parameter has a standard error");
    assert!(sd > 0.0 && sd < 0.1 * tau_d, "sd {sd:e}");
    let (lo, hi) = p.ci.unwrap();
    assert!(lo < tau_d && tau_d < hi);
    assert_held_out_gain(d);
    // The extended model is the start set plus the fitted delay and the calibrated base
    // parameters, and nothing else.
    assert_eq!(d.chosen, "delay");
    assert!(d.parameter_set.contains(&("tau_d".to_string(), tau_d)));
    for (name, _) in &d.parameter_set {
        assert!(
            name == "tau_d" || diagnose::BASE_CANDIDATES.contains(&name.as_str()),
            "{name}"
        );
    }
    assert_eq!(d.candidates[0].id, "delay", "ranked first");
}

#[test]
fn a_hidden_flapper_mode_is_named_recovered_and_predicts_the_held_out_band() {
    // m_f = 0.02 kg: twice the typical value the diagnosis scans around.
    let ds = measured(
        "flapper",
        &format!("\"m_f\": 0.02, {}", perturbed_b_f()),
        12,
    );
    let d = diagnose(&ds, &Parameters::default(), &DiagnoseOptions::default()).unwrap();
    println!("{}", diagnose::summary(&d));
    assert_eq!(
        d.verdict,
        Verdict::Named("flapper_mode".into()),
        "{}",
        d.explanation
    );
    let m_f = value_of(&d, "flapper_mode", "m_f");
    assert!(
        (m_f / 0.02 - 1.0).abs() < 0.10,
        "m_f = {m_f} kg, hidden 0.02 kg"
    );
    assert_held_out_gain(&d);
}

/// The flapper mode's damping ratio B_fG / (2 sqrt(k m_f)), k = 12 K_t + 3 K_r the
/// translational stiffness of eq. (8) in `model.md`.
fn flapper_zeta(m_f: f64, b_fg: f64) -> f64 {
    let p = Parameters::default();
    b_fg / (2.0 * ((12.0 * p.K_t + 3.0 * p.K_r) * m_f).sqrt())
}

#[test]
fn a_heavier_better_damped_flapper_mode_is_named_with_its_mass_and_damping() {
    // Issue 17: a mode heavier than typical AND with three times the default damping ratio
    // (B_fG = 4 N s/m at m_f = 0.01 kg); with the mass fitted alone it was named with the
    // wrong mass and missed the held-out band.
    let zeta0 = flapper_zeta(0.01, Parameters::default().B_fG);
    let b_fg = 3.0 * zeta0 / flapper_zeta(0.02, 1.0);
    let ds = measured(
        "flapper-damped",
        &format!("\"m_f\": 0.02, \"B_fG\": {b_fg}, {}", perturbed_b_f()),
        21,
    );
    let d = diagnose(&ds, &Parameters::default(), &DiagnoseOptions::default()).unwrap();
    println!("{}", diagnose::summary(&d));
    assert_eq!(
        d.verdict,
        Verdict::Named("flapper_mode".into()),
        "{}",
        d.explanation
    );
    let m_f = value_of(&d, "flapper_mode", "m_f");
    let b = value_of(&d, "flapper_mode", "B_fG");
    assert!(
        (m_f / 0.02 - 1.0).abs() < 0.10,
        "m_f = {m_f} kg, hidden 0.02 kg"
    );
    assert!(
        (flapper_zeta(m_f, b) / (3.0 * zeta0) - 1.0).abs() < 0.15,
        "B_fG = {b} N s/m (ratio {:.4}), hidden {b_fg} (ratio {:.4})",
        flapper_zeta(m_f, b),
        3.0 * zeta0
    );
    assert_held_out_gain(&d);
}

#[test]
fn a_sensor_filter_with_a_gain_peak_is_named_with_its_frequency_and_damping() {
    // Issue 17: zeta_sensor 0.5 (a 1.2 dB peak near 850 Hz, in the held-out band) came out
    // wrong when only f_sensor was fitted.
    let ds = measured(
        "sensor-peak",
        &format!(
            "\"f_sensor\": 1200.0, \"zeta_sensor\": 0.5, {}",
            perturbed_b_f()
        ),
        22,
    );
    let d = diagnose(&ds, &Parameters::default(), &DiagnoseOptions::default()).unwrap();
    println!("{}", diagnose::summary(&d));
    assert_eq!(
        d.verdict,
        Verdict::Named("sensor".into()),
        "{}",
        d.explanation
    );
    let f = value_of(&d, "sensor", "f_sensor");
    let z = value_of(&d, "sensor", "zeta_sensor");
    assert!(
        (f / 1200.0 - 1.0).abs() < 0.10,
        "f_sensor = {f} Hz, hidden 1200"
    );
    assert!(
        (z / 0.5 - 1.0).abs() < 0.15,
        "zeta_sensor = {z}, hidden 0.5"
    );
    assert_held_out_gain(&d);
}

#[test]
fn data_from_the_base_model_with_noise_only_need_no_effect() {
    let ds = measured("base", "", 13);
    let d = diagnose(&ds, &Parameters::default(), &DiagnoseOptions::default()).unwrap();
    println!("{}", diagnose::summary(&d));
    assert_eq!(d.verdict, Verdict::NoEffect, "{}", d.explanation);
    let base = d.candidate("base").unwrap().criterion;
    assert_eq!(
        d.candidates[0].id, "base",
        "the base model wins the criterion"
    );
    for c in &d.candidates[1..] {
        assert!(
            c.criterion > base,
            "{} {} vs base {base}",
            c.id,
            c.criterion
        );
    }
    // Nothing to extend: the parameter set holds at most calibrated base parameters, none
    // of them off the start set (the data came from it), the held-out errors are the noise.
    assert_eq!(d.chosen, "base");
    for (name, _) in &d.parameter_set {
        assert!(diagnose::BASE_CANDIDATES.contains(&name.as_str()), "{name}");
    }
    assert!(d.calibration.off.is_empty(), "{:?}", d.calibration.off);
    assert!(d.held_rms_base.1 < 1.0 && d.held_rms_base.0 < 0.15);
}

/// The data set of `measured` (the model's response through the synthetic generator, with
/// its seeded noise) multiplied, in this test, by an analytic transfer function the
/// catalogue has no effect for: a notch at `f0` Hz, `H(s) = (s^2 + 2 z_z w0 s + w0^2) /
/// (s^2 + 2 z_p w0 s + w0^2)` (a lightly damped antiresonance: at `f0` the gain drops by
/// `20 log10(z_z / z_p)` and the phase swings up and back). Another code path than the fit's.
fn with_notch(mut ds: Dataset, f0: f64, z_z: f64, z_p: f64) -> Dataset {
    for r in &mut ds.frequency_response {
        for p in &mut r.points {
            let x = p.frequency_Hz / f0;
            let (re, im_n, im_d) = (1.0 - x * x, 2.0 * z_z * x, 2.0 * z_p * x);
            p.gain_dB += 10.0 * ((re * re + im_n * im_n) / (re * re + im_d * im_d)).log10();
            p.phase_deg += (im_n.atan2(re) - im_d.atan2(re)).to_degrees();
        }
    }
    ds
}

#[test]
fn an_effect_outside_the_catalogue_is_partly_explained_never_named() {
    // A notch at 400 Hz (12 dB deep), in the training band's top (the split trains up to
    // 457 Hz on 20 Hz to 1 kHz): no catalogue effect has an antiresonance.
    let (f0, z_z, z_p) = (400.0, 0.1, 0.4);
    let ds = with_notch(measured("notch", &perturbed_b_f(), 14), f0, z_z, z_p);
    let d = diagnose(&ds, &Parameters::default(), &DiagnoseOptions::default()).unwrap();
    println!("{}", diagnose::summary(&d));
    let Verdict::PartlyExplained(r) = &d.verdict else {
        panic!("{:?}, not partly explained: {}", d.verdict, d.explanation)
    };
    // The criterion: the remaining misfit exceeds the noise on one band at least.
    assert!(
        r.train_ratio > diagnose::FIT_RATIO || r.held_ratio > diagnose::FIT_RATIO,
        "{r:?}"
    );
    // Where: the points beyond 3 sd lie around the notch (the notch moves the response by
    // more than 3 x 0.05 dB from about f0 / 1.6 to f0 * 1.6).
    let (lo, hi) = r.band_Hz.expect("points beyond 3 sd");
    assert!(lo <= f0 * 1.6 && hi >= f0 / 1.6, "band {lo} to {hi} Hz");
    // And the worst point is at the notch (the calibrated base spreads the rest).
    let w = r.worst_point.frequency_Hz;
    assert!(w >= f0 / 1.6 && w <= f0 * 1.6, "worst point at {w} Hz");
    assert!(!r.closest.is_empty());
    assert!(
        d.explanation.starts_with("partly explained"),
        "{}",
        d.explanation
    );
    // The JSON: a kind and structured fields, not a phrase.
    let v = diagnose::to_json(&d);
    let j = &v["verdict"];
    assert_eq!(j["kind"], "partly_explained");
    for key in [
        "train_rms_dB",
        "train_rms_deg",
        "held_out_rms_dB",
        "held_out_rms_deg",
    ] {
        assert!(j[key].as_f64().unwrap() > 0.0, "{key}: {j}");
    }
    assert!(j["band_Hz"]["low"].as_f64().unwrap() <= j["band_Hz"]["high"].as_f64().unwrap());
    assert!(j["worst_amplitude"]["amplitude_pct"].as_f64().is_some());
    assert!(!j["closest"].as_array().unwrap().is_empty());
    assert!(j["closest"][0]["id"].as_str().is_some());
    // No cause named, so advice and detection limits.
    assert!(d.test_advice.is_some() && !v["test_advice"].is_null());
    assert_eq!(d.detection_limits.len(), diagnose::DEFAULT_CANDIDATES.len());
}

/// Detection limits and advice on a no-effect verdict (issue 17, item 4): every effect's
/// limit finite and positive, the advice not null, and the physics of a limit: the same
/// valve measured with 1.8 times the noise (the same seed, so the same noise pattern
/// scaled) must have every limit larger (a smaller corner frequency for the sensor).
#[test]
fn a_no_effect_verdict_gives_advice_and_detection_limits_that_grow_with_the_noise() {
    let run = |k: f64| {
        let ds = measured_with_noise(&format!("limits{k}"), "", 13, 0.05 * k, 0.3 * k);
        let d = diagnose(&ds, &Parameters::default(), &DiagnoseOptions::default()).unwrap();
        println!("{}", diagnose::summary(&d));
        assert_eq!(d.verdict, Verdict::NoEffect, "{}", d.explanation);
        assert!(d.test_advice.is_some(), "no advice: {}", d.explanation);
        let v = diagnose::to_json(&d);
        assert!(!v["test_advice"].is_null());
        assert!(v["test_advice"]["resolves"].as_str().is_some());
        assert_eq!(d.detection_limits.len(), diagnose::DEFAULT_CANDIDATES.len());
        for l in &d.detection_limits {
            match l.limit {
                Some(x) => assert!(x.is_finite() && x > 0.0, "{l:?}"),
                // Entrained air barely changes this valve's response at its supply: its
                // signature stays far below the threshold even at four times typical.
                None => assert!(l.effect == "air" && l.signature_at_typical < 1.0, "{l:?}"),
            }
        }
        // The advice lowers a limit (the loosest the test helps).
        let g = d
            .test_advice
            .as_ref()
            .unwrap()
            .detection
            .clone()
            .expect("a detection gain");
        let with = g.with_test.expect("a limit with the test");
        match (g.now, g.off_at_max) {
            (Some(now), false) => assert!(with < now, "{g:?}"),
            (Some(now), true) => assert!(with > now, "{g:?}"),
            (None, _) => {}
        }
        assert!(
            d.explanation.contains("would have shown"),
            "{}",
            d.explanation
        );
        assert_eq!(
            v["detection_limits"].as_array().unwrap().len(),
            d.detection_limits.len()
        );
        d
    };
    let (quiet, noisy) = (run(1.0), run(1.8));
    for (a, b) in quiet.detection_limits.iter().zip(&noisy.detection_limits) {
        assert_eq!(a.effect, b.effect);
        let (Some(x), Some(y)) = (a.limit, b.limit) else {
            // Not detectable stays not detectable with more noise.
            assert!(b.limit.is_none() || a.limit.is_some(), "{a:?} {b:?}");
            continue;
        };
        let grew = if a.off_at_max { x / y } else { y / x };
        assert!(grew > 1.15, "{}: {x:e} -> {y:e} {}", a.effect, a.unit);
    }
}

#[test]
fn the_parameter_set_is_written_as_json_csv_and_ssv_start_values() {
    let (_, d) = delay_case();
    let dir = scratch("params");
    let tau_d = value_of(d, "delay", "tau_d");
    let json_path = dir.join("fitted.json");
    diagnose::write_parameter_set(&json_path, d).unwrap();
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json_path).unwrap()).unwrap();
    assert_eq!(v["guid"], servovalve::variables::GUID);
    let entry = v["parameters"]
        .as_array()
        .unwrap()
        .iter()
        .find(|e| e["name"] == "tau_d")
        .expect("the fitted delay");
    assert_eq!(entry["value"].as_f64().unwrap(), tau_d);
    assert_eq!(entry["unit"], "s");
    // Applied as start values, the set makes the extended model.
    let mut p = Parameters::default();
    for e in v["parameters"].as_array().unwrap() {
        servovalve_bench::simulate::set_parameter(
            &mut p,
            e["name"].as_str().unwrap(),
            &e["value"].to_string(),
        )
        .unwrap();
    }
    assert_eq!(p, d.candidate("delay").unwrap().model);
    let csv = dir.join("fitted.csv");
    diagnose::write_parameter_set(&csv, d).unwrap();
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("name,value,unit"));
    let row: Vec<&str> = lines
        .map(|l| l.split(',').collect::<Vec<_>>())
        .find(|r| r[0] == "tau_d")
        .expect("a tau_d row");
    assert_eq!((row[0], row[2]), ("tau_d", "s"));
    assert_eq!(row[1].parse::<f64>().unwrap(), tau_d);
    let ssv = dir.join("fitted.ssv");
    diagnose::write_parameter_set(&ssv, d).unwrap();
    let xml = std::fs::read_to_string(&ssv).unwrap();
    assert!(xml.contains("http://ssp-standard.org/SSP1/SystemStructureParameterValues"));
    assert!(xml.contains(&format!(
        "<ssv:Parameter name=\"tau_d\"><ssv:Real value=\"{tau_d:e}\"/>"
    )));
    let err = diagnose::write_parameter_set(&dir.join("fitted.txt"), d).unwrap_err();
    assert!(err.contains("fitted.txt") && err.contains(".ssv"), "{err}");
}

#[test]
fn the_json_report_has_every_candidate_and_the_held_out_gain() {
    let (_, d) = delay_case();
    let v = diagnose::to_json(d);
    match v["verdict"]["kind"].as_str() {
        Some("named") => assert_eq!(v["verdict"]["effect"], "delay"),
        Some("ambiguous") => assert_eq!(v["verdict"]["effects"][0], "delay"),
        other => panic!("verdict kind {other:?}"),
    }
    assert_eq!(v["synthetic"], true);
    let ids: Vec<&str> = v["candidates"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c["id"].as_str().unwrap())
        .collect();
    for id in diagnose::DEFAULT_CANDIDATES.iter().chain(&["base"]) {
        assert!(ids.contains(id), "{id} missing from {ids:?}");
    }
    let g = &v["held_out_gain"];
    assert_eq!(g["points"].as_array().unwrap().len(), d.n_held);
    assert_eq!(g["rms_before_deg"].as_f64().unwrap(), d.held_rms_base.1);
    assert_eq!(g["rms_after_deg"].as_f64().unwrap(), d.held_rms_extended.1);
    // The work done: sine tests and sensitivity runs counted apart. Other diagnoses of this
    // test binary may run at the same time and add to the process-wide counts, so only
    // what this one needs at least: the scan's three sweeps of the training points per
    // candidate.
    assert_eq!(v["sine_tests"].as_u64().unwrap() as usize, d.sine_tests);
    assert_eq!(
        v["sensitivity_runs"].as_u64().unwrap() as usize,
        d.sensitivity_runs
    );
    let n_train = d.n_train;
    assert!(
        d.sine_tests >= 3 * diagnose::DEFAULT_CANDIDATES.len() * n_train,
        "{}",
        d.sine_tests
    );
}

/// A data set written by hand (no simulation): two amplitudes, five frequencies.
fn small_dataset() -> PathBuf {
    let dir = scratch("small");
    for a in [10, 40] {
        let mut t = String::from("frequency_Hz,gain_dB,phase_deg\n");
        for (f, ph) in [(20, -2), (50, -5), (100, -10), (200, -25), (400, -60)] {
            t += &format!("{f},0.0,{ph}\n");
        }
        std::fs::write(dir.join(format!("fr_{a:03}.csv")), t).unwrap();
    }
    std::fs::write(
        dir.join("dataset.json"),
        r#"{"name": "small", "synthetic": true, "supply_pressure_Pa": 21100000.0,
            "tank_pressure_Pa": 100000.0, "frequency_response": [
            {"file": "fr_010.csv", "amplitude_pct": 10}, {"file": "fr_040.csv", "amplitude_pct": 40}]}"#,
    )
    .unwrap();
    dir
}

#[test]
fn bad_splits_and_candidates_are_refused_with_a_clear_error() {
    let ds = data::load(&small_dataset()).unwrap();
    let p = Parameters::default();
    let run = |split, cands: &[&str]| {
        let opts = DiagnoseOptions {
            split,
            candidates: cands.iter().map(|s| s.to_string()).collect(),
            ..DiagnoseOptions::default()
        };
        diagnose(&ds, &p, &opts).unwrap_err().to_string()
    };
    let e = run(Split::HoldOutAmplitude(25.0), &["delay"]);
    assert!(e.contains("25 %") && e.contains("10 %, 40 %"), "{e}");
    let e = run(Split::TrainUpTo(1000.0), &["delay"]);
    assert!(e.contains("nothing held out"), "{e}");
    let e = run(Split::TrainUpTo(10.0), &["delay"]);
    assert!(e.contains("0 training point"), "{e}");
    let e = run(Split::BandFraction(1.5), &["delay"]);
    assert!(e.contains("fraction") && e.contains("1.5"), "{e}");
    let e = run(Split::BandFraction(0.8), &["delay", "gremlins"]);
    assert!(e.contains("gremlins") && e.contains("flapper_mode"), "{e}");
    let mut bad = p;
    bad.tau_d = -1.0;
    let e = diagnose(&ds, &bad, &DiagnoseOptions::default())
        .unwrap_err()
        .to_string();
    assert!(e.contains("tau_d"), "{e}");
}

#[test]
fn the_separating_tests_name_what_tells_look_alikes_apart() {
    assert!(separating_test("eddy", "coil").contains("amplitude"));
    assert!(separating_test("coil", "eddy").contains("amplitude"));
    assert!(separating_test("sensor", "delay").contains("gain peak"));
    assert!(separating_test("air", "eddy").contains("supply pressure"));
    assert!(separating_test("delay", "hysteresis").contains("smaller amplitude"));
    assert!(separating_test("eddy", "flapper_mode").contains("resonance"));
    // Pairs: the test between the members they do not share.
    assert_eq!(
        separating_test("delay+sensor", "delay+eddy"),
        separating_test("sensor", "eddy")
    );
    assert_eq!(
        separating_test("delay+sensor", "eddy+sensor"),
        separating_test("delay", "eddy")
    );
    assert_eq!(
        separating_test("eddy+flapper_mode", "eddy"),
        separating_test("flapper_mode", "*")
    );
    assert!(separating_test("eddy+flapper_mode", "eddy").contains("resonance"));
}

fn cli() -> Command {
    Command::new(env!("CARGO_BIN_EXE_servovalve"))
}

fn run_cli(args: &[&str]) -> (i32, String, String) {
    let o = cli().args(args).output().unwrap();
    (
        o.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&o.stdout).into_owned(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

#[test]
fn the_cli_refuses_bad_arguments_in_one_line() {
    let small = small_dataset();
    let s = small.to_str().unwrap();
    for (args, code, needle) in [
        (vec!["diagnose"], 2, "--data"),
        (
            vec![
                "diagnose",
                "--data",
                s,
                "--train-up-to",
                "300",
                "--hold-out-amplitude",
                "40",
            ],
            2,
            "at most one",
        ),
        (
            vec!["diagnose", "--data", s, "--candidates", "delay,gremlins"],
            2,
            "gremlins",
        ),
        (
            vec!["diagnose", "--data", s, "--criterion", "dic"],
            2,
            "dic",
        ),
        (
            vec!["diagnose", "--data", s, "--params-out", "x.txt"],
            2,
            ".ssv",
        ),
        (
            vec!["diagnose", "--data", "/nonexistent/dir"],
            1,
            "/nonexistent/dir",
        ),
        (
            vec!["diagnose", "--data", s, "--hold-out-amplitude", "25"],
            1,
            "25 %",
        ),
    ] {
        let (c, _, err) = run_cli(&args);
        assert_eq!(c, code, "{args:?}: {err}");
        assert_eq!(
            err.trim().lines().count(),
            1,
            "{args:?}: one line, got {err}"
        );
        assert!(err.contains(needle), "{args:?}: {err}");
    }
    let (c, out, _) = run_cli(&["diagnose", "--help"]);
    assert_eq!(c, 0);
    assert!(out.contains("--hold-out-amplitude") && out.contains("--params-out"));
}

#[test]
fn the_cli_diagnoses_a_data_set_and_writes_json_and_the_parameter_set() {
    // Two candidates only, to keep it short; the library tests above try all of them.
    let (ds, _) = delay_case();
    let dir = scratch("cli");
    let (json, params) = (dir.join("d.json"), dir.join("fitted.ssv"));
    let (c, out, err) = run_cli(&[
        "diagnose",
        "--data",
        ds.dir.to_str().unwrap(),
        "--candidates",
        "delay,eddy",
        "--json",
        json.to_str().unwrap(),
        "--params-out",
        params.to_str().unwrap(),
    ]);
    assert_eq!(c, 0, "{err}");
    // Progress: the fits carry the elapsed time and an ETA, and end with "done".
    assert!(
        err.contains("fits: 1/2 candidates")
            && err.contains("ETA")
            && err.contains("fits: 2/2 candidates")
            && err.contains("done"),
        "{err}"
    );
    assert!(!err.contains('\r'), "no carriage return into a pipe");
    assert!(out.starts_with("SYNTHETIC DATA"), "{out}");
    assert!(out.contains("verdict: the cause is delay"), "{out}");
    assert!(out.contains("held-out errors"), "{out}");
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert_eq!(v["verdict"]["effect"], "delay");
    // The two candidates and the base model; their pair (both beat the base model here) is
    // screened out: with the delay hidden, the eddy lag added to the fitted delay cannot
    // gain anything (the score test), and the JSON says so.
    let mut ids: Vec<&str> = v["candidates"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c["id"].as_str().unwrap())
        .collect();
    ids.sort();
    assert_eq!(ids, ["base", "delay", "eddy"]);
    let skipped = v["pairs_not_fitted"].as_array().unwrap();
    assert_eq!(skipped.len(), 1, "{skipped:?}");
    assert_eq!(skipped[0]["id"], "delay+eddy");
    assert!(
        skipped[0]["predicted_gain"].as_f64().unwrap() < diagnose::PAIR_SCREEN,
        "{skipped:?}"
    );
    assert!(out.contains("pairs not fitted"), "{out}");
    // The SSP file holds the fitted delay as a Real value near the hidden 1.5e-4 s, and
    // besides it only the calibrated base parameters.
    let ssv = std::fs::read_to_string(&params).unwrap();
    let value: f64 = ssv
        .split("<ssv:Parameter name=\"tau_d\"><ssv:Real value=\"")
        .nth(1)
        .and_then(|r| r.split('"').next())
        .and_then(|v| v.parse().ok())
        .unwrap_or_else(|| panic!("no Real value of tau_d in {ssv}"));
    assert!(
        (value / 1.5e-4 - 1.0).abs() < 0.10,
        "tau_d = {value:e} in {ssv}"
    );
    assert_eq!(
        ssv.matches("<ssv:Parameter ").count(),
        v["parameter_set"].as_array().unwrap().len(),
        "{ssv}"
    );
    for e in v["parameter_set"].as_array().unwrap() {
        let name = e["name"].as_str().unwrap();
        assert!(
            name == "tau_d" || diagnose::BASE_CANDIDATES.contains(&name),
            "{name}"
        );
    }
    assert!(ssv.trim_end().ends_with("</ssv:ParameterSet>"), "{ssv}");
}
