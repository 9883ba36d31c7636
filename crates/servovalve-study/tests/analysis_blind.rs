//! The blind study of the diagnosis on a reduced grid (issue 10, item 7): data that are not
//! an inverse crime. Each data set is made by the synthetic generator through another path
//! than the fit (fixed settling from rest, twice the communication steps, rtol 1e-8,
//! longer windows), recorded through `x_s_meas`, from a hidden true valve with
//! seven base parameters 5 % off (seeded signs) and a leakage curve; the diagnosis runs
//! from the defaults with the default options. The cases, the look-alike classes and the
//! acceptance are those of the full study (`servovalve_study::blind`,
//! `tools/bench/blind_diagnosis.sh`); here 3 amplitudes x 8 frequencies (10 Hz to 1 kHz) and
//! these cases: no effect, a lag look-alike (the sensor filter, the recorded
//! failure), a resonance (the flapper mode), and the amplitude-dependent effects on the data
//! their separating test asks for (friction of 5 N and hysteresis of 1 % of i_max, the same
//! valves tested at 1, 3 and 10 % of the stroke). Ignored (`cargo test -- --ignored` runs
//! them): hysteresis of 3 % and the pair delay+sensor on the amplitudes, whose
//! hidden parameters these 3 x 8 points do not determine within 10 % (their information
//! limit, `blind::information_limit`, says so).
//!
//! And one of issue 17's failures, a delay beside a flapper mode (named "eddy+flapper_mode"
//! before; on these points no pair with the mode was tried), whose verdict must be right or honest
//! (`blind::standing`: look-alike pairs with their separating test), never confidently wrong.
//!
//! Acceptance (`blind::accept`): the verdict names the effect (or is ambiguous only among
//! genuine look-alikes, with a separating test), every hidden parameter within 10 %, the
//! extended model within 0.5 dB / 6 deg RMS on the held-out band; no effect: `NoEffect`
//! and the calibrated base within the same limits.

use std::path::PathBuf;

use servovalve_study::blind::{self, Grid};

fn check(name: &str) {
    let case = blind::case(name).expect("a case of the study");
    let dir: PathBuf = std::env::temp_dir().join(format!(
        "servovalve-blind-{}-{}",
        name.replace([' ', '%', '+'], "_"),
        std::process::id()
    ));
    let _ = std::fs::remove_dir_all(&dir);
    let o = blind::run(case, &Grid::reduced(), &dir).unwrap();
    println!("{}", blind::line(&o));
    println!("ranking: {}", blind::ranking_text(&o.diagnosis, 9));
    let _ = std::fs::remove_dir_all(&dir);
    assert!(
        o.passed(),
        "{name}: {}\n{}",
        o.failures.join("; "),
        o.diagnosis.explanation
    );
}

/// Issue 17, item 8: a case whose verdict must be right or honest (look-alikes with their
/// separating test), never confidently wrong (`blind::standing`); partly explained is
/// allowed where `partly` says so (no cause named: the data do not let the catalogue's
/// models fit to the noise).
fn check_standing(name: &str, partly: bool) {
    use servovalve_study::blind::Standing;
    let case = blind::case(name).expect("a case of the study");
    let dir: PathBuf = std::env::temp_dir().join(format!(
        "servovalve-blind-{}-{}",
        name.replace([' ', '%', '+'], "_"),
        std::process::id()
    ));
    let _ = std::fs::remove_dir_all(&dir);
    let o = blind::run(case, &Grid::reduced(), &dir).unwrap();
    let _ = std::fs::remove_dir_all(&dir);
    let s = blind::standing(case, &o.diagnosis);
    println!("{}\nstanding: {}", blind::line(&o), s.name());
    println!("ranking: {}", blind::ranking_text(&o.diagnosis, 9));
    let allowed = match s {
        Standing::Right | Standing::Honest => true,
        Standing::PartlyExplained => partly,
        Standing::ConfidentlyWrong => false,
    };
    assert!(
        allowed,
        "{name}: {} ({})\n{}",
        s.name(),
        o.failures.join("; "),
        o.diagnosis.explanation
    );
}

#[test]
fn blind_delay_with_a_flapper_mode_is_never_named_as_another_lag_with_it() {
    check_standing("delay+flapper_mode", false);
}

#[test]
fn blind_no_effect_needs_none_and_the_calibrated_base_predicts_the_held_out_band() {
    check("none");
}

#[test]
fn blind_sensor_filter_is_named_or_ambiguous_with_a_delay_never_named_a_delay() {
    check("sensor");
}

#[test]
fn blind_flapper_mode_is_named_recovered_and_predicts_the_held_out_band() {
    check("flapper_mode");
}

#[test]
fn blind_friction_is_found_at_the_low_amplitudes_its_separating_test_asks_for() {
    check("friction 5 N at low amplitudes");
}

#[test]
fn blind_small_hysteresis_is_found_at_the_low_amplitudes_its_separating_test_asks_for() {
    check("hysteresis 1 % at low amplitudes");
}

#[test]
#[ignore = "beyond these data: on the 3 x 8 grid w_h is determined to +-22 % at best (95 % information limit); fitted +10.3 % (+2.5 % and passing on the full 3 x 13 grid, limit +-17 %); run with --ignored, or the full study"]
fn blind_hysteresis_of_3_pct_of_i_max_is_named_and_improves_the_held_out_band() {
    check("hysteresis 3 %");
}

#[test]
#[ignore = "beyond these data: on the 3 x 8 grid tau_d and f_sensor are determined to +-86 % and +-39 % at best (95 % information limits); the pair does not beat its delay member by the margin (ambiguous delay, sensor); on the full grid (limits +-13 %, +-4.6 %) it is named with tau_d -21 %; run with --ignored, or the full study"]
fn blind_pair_delay_and_sensor_is_named_as_the_pair() {
    check("delay+sensor");
}

#[test]
fn the_acceptance_refuses_a_wrong_name_and_a_look_alike_outside_its_class() {
    use servovalve_ident::diagnose::Verdict;
    use servovalve_study::blind::{class_of, expected_id, verdict_failures, CASES, LOOK_ALIKES};
    // The pair's id follows the order of diagnose::EFFECTS, whatever the case lists first.
    assert_eq!(
        expected_id(blind::case("eddy+flapper_mode").unwrap()),
        "eddy+flapper_mode"
    );
    assert_eq!(
        expected_id(blind::case("delay+sensor").unwrap()),
        "delay+sensor"
    );
    assert_eq!(expected_id(blind::case("none").unwrap()), "none");
    // The classes are what the module says (delay and sensor are one: alike up to the top
    // of the training band), and delay and eddy are not.
    assert_eq!(class_of("coil"), class_of("eddy"));
    assert_eq!(class_of("friction"), class_of("hysteresis"));
    assert_eq!(class_of("delay"), class_of("sensor"));
    assert_ne!(class_of("delay"), class_of("eddy"));
    assert_ne!(class_of("eddy"), class_of("flapper_mode"));
    assert_eq!(LOOK_ALIKES.len(), 3);
    let named = |s: &str| Verdict::Named(s.into());
    let amb = |v: &[&str]| Verdict::Ambiguous(v.iter().map(|s| s.to_string()).collect());
    let sep = Some("another amplitude");
    assert!(verdict_failures("sensor", &named("sensor"), None).is_empty());
    assert!(
        !verdict_failures("sensor", &named("delay"), None).is_empty(),
        "the issue's failure"
    );
    assert!(verdict_failures("sensor", &amb(&["delay", "sensor"]), sep).is_empty());
    assert!(!verdict_failures("delay", &amb(&["delay", "eddy"]), sep).is_empty());
    assert!(verdict_failures("eddy", &amb(&["coil", "eddy"]), sep).is_empty());
    assert!(
        !verdict_failures("eddy", &amb(&["coil", "eddy"]), None).is_empty(),
        "no separating test"
    );
    assert!(
        !verdict_failures("eddy", &amb(&["coil", "delay"]), sep).is_empty(),
        "the truth not among them"
    );
    assert!(!verdict_failures("none", &named("delay"), None).is_empty());
    assert!(!verdict_failures("delay", &Verdict::NoEffect, None).is_empty());
    // The reasons are words, not Rust's Debug syntax (audit F8's rule).
    assert_eq!(
        verdict_failures("none", &named("delay"), None),
        ["verdict delay, not no effect"]
    );
    assert_eq!(
        verdict_failures("sensor", &amb(&["sensor", "friction"]), sep),
        ["ambiguous with friction, not genuine look-alikes of sensor"]
    );
    assert!(!verdict_failures(
        "hysteresis",
        &Verdict::WorseOnHeldOut("hysteresis".into()),
        None
    )
    .is_empty());
    // A pair is one candidate: its stronger member alone is not the pair, and a pair is
    // ambiguous only with the pair of look-alikes.
    assert!(verdict_failures("delay+sensor", &named("delay+sensor"), None).is_empty());
    assert!(!verdict_failures("delay+sensor", &named("delay"), None).is_empty());
    assert!(verdict_failures(
        "eddy+flapper_mode",
        &amb(&["coil+flapper_mode", "eddy+flapper_mode"]),
        sep
    )
    .is_empty());
    assert!(!verdict_failures("delay+sensor", &amb(&["delay+sensor", "delay"]), sep).is_empty());
    // Inside a pair the lags stand in for each other (issue 17): delay+flapper_mode may be
    // ambiguous with eddy+flapper_mode (with a separating test), never named so.
    assert!(verdict_failures(
        "delay+flapper_mode",
        &amb(&["eddy+flapper_mode", "delay+flapper_mode"]),
        sep
    )
    .is_empty());
    assert!(!verdict_failures("delay+flapper_mode", &named("eddy+flapper_mode"), None).is_empty());
    assert!(!verdict_failures(
        "delay+flapper_mode",
        &amb(&["eddy+flapper_mode", "delay+flapper_mode"]),
        None
    )
    .is_empty());
    assert!(!verdict_failures(
        "delay+flapper_mode",
        &amb(&["delay+flapper_mode", "delay+air"]),
        sep
    )
    .is_empty());
    assert!(!verdict_failures(
        "eddy+flapper_mode",
        &amb(&["eddy+flapper_mode", "eddy"]),
        sep
    )
    .is_empty());
    // Every effect of the diagnosis appears in a case, no value at a scan value, and the
    // seeds (hence the perturbations) differ.
    for e in servovalve_ident::diagnose::EFFECTS {
        assert!(
            CASES.iter().any(|c| c.hidden.iter().any(|h| h.id == e.id)),
            "{}",
            e.id
        );
    }
    for c in CASES {
        for h in c.hidden {
            let e = h.id.effect();
            let p = e.parameters.iter().find(|p| p.name == h.parameter).unwrap();
            for s in [0.25, 1.0, 4.0] {
                assert!(
                    (h.value / (p.typical * s) - 1.0).abs() > 0.1,
                    "{}: {} at a scan value",
                    c.name,
                    h.parameter
                );
            }
        }
        let perturbed = blind::perturbation(&c);
        assert_eq!(perturbed.len(), blind::PERTURBED.len());
    }
    let signs: std::collections::HashSet<Vec<bool>> = CASES
        .iter()
        .map(|c| {
            blind::perturbation(c)
                .iter()
                .map(|(n, v)| *v > blind::default_of(n))
                .collect()
        })
        .collect();
    assert!(
        signs.len() > CASES.len() / 2,
        "the perturbations' signs hardly differ between cases"
    );
}
