//! Issue 18, F8: numbers printed with 300 digits, Rust debug syntax in a message
//! (`Some("square")`, `Input`), and control characters of a path echoed raw into the one
//! line of an error (a newline forging a second line, an escape sequence driving the
//! terminal).

use std::fs;
use std::path::Path;
mod common;
use common::{cli, one_line, s, scratch};

/// The longest run of decimal digits in `s`.
fn longest_digit_run(s: &str) -> usize {
    s.split(|c: char| !c.is_ascii_digit())
        .map(str::len)
        .max()
        .unwrap_or(0)
}

/// A data set whose manifest is `manifest` with a two-point frequency response, a sine
/// series and a 3-point leakage curve beside it.
fn dataset(dir: &Path, manifest: &str) {
    fs::write(dir.join("dataset.json"), manifest).unwrap();
    fs::write(
        dir.join("fr.csv"),
        "frequency_Hz,gain_dB,phase_deg\n50,0,-10\n100,-0.5,-20\n",
    )
    .unwrap();
    fs::write(
        dir.join("sine.csv"),
        "time_s,u_cmd_V,x_s_m\n0,0,0\n0.001,0.1,1e-6\n0.002,0.2,2e-6\n",
    )
    .unwrap();
    fs::write(
        dir.join("leak.csv"),
        "x_s_m,q_leak_m3s\n-1e-4,1e-6\n0,2e-6\n1e-4,1e-6\n",
    )
    .unwrap();
}

#[test]
fn huge_numbers_are_printed_in_exponent_form() {
    let dir = scratch("digits");
    let csv = dir.join("b.csv");
    let line = one_line(
        &cli(&["bode", "--output", s(&csv), "--amplitudes", "1e300"]),
        2,
    );
    assert!(
        line.contains("1e300 % is beyond the rated stroke"),
        "{line}"
    );
    assert!(longest_digit_run(&line) < 20, "{line}");
    let line = one_line(
        &cli(&["bode", "--output", s(&csv), "--amplitudes", "1e300,1e300"]),
        2,
    );
    assert!(longest_digit_run(&line) < 20, "{line}");
    // A data set's amplitude and tank pressure of 1e300 magnitude.
    for (tag, manifest) in [
        (
            "amp",
            r#"{"name": "t", "supply_pressure_Pa": 2.11e7, "tank_pressure_Pa": 1e5,
  "frequency_response": [{"file": "fr.csv", "amplitude_pct": 1e300}]}"#,
        ),
        (
            "tank",
            r#"{"name": "t", "supply_pressure_Pa": 2.11e7, "tank_pressure_Pa": -1e300,
  "frequency_response": [{"file": "fr.csv", "amplitude_pct": 10}]}"#,
        ),
    ] {
        let d = scratch(tag);
        dataset(&d, manifest);
        let line = one_line(&cli(&["fit-leakage", "--data", s(&d)]), 1);
        assert!(line.contains("e300"), "{tag}: {line}");
        assert!(longest_digit_run(&line) < 20, "{tag}: {line}");
    }
    fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn messages_use_words_not_rust_debug_syntax() {
    let dir = scratch("debug");
    dataset(
        &dir,
        r#"{"name": "t", "supply_pressure_Pa": 2.11e7, "tank_pressure_Pa": 1e5,
  "time_series": [{"file": "sine.csv", "amplitude_pct": 10, "frequency_Hz": 10, "kind": "square"}]}"#,
    );
    let line = one_line(&cli(&["fit-leakage", "--data", s(&dir)]), 1);
    assert!(
        line.contains("\"square\" is not one of sine,") && !line.contains("Some("),
        "{line}"
    );
    dataset(
        &dir,
        r#"{"name": "t", "supply_pressure_Pa": 2.11e7, "tank_pressure_Pa": 1e5,
  "time_series": [{"file": "sine.csv", "amplitude_pct": 10, "frequency_Hz": 10}]}"#,
    );
    let line = one_line(&cli(&["fit-leakage", "--data", s(&dir)]), 1);
    assert!(
        line.contains("time_series[0].kind") && line.contains("missing") && !line.contains("None"),
        "{line}"
    );
    let csv = dir.join("b.csv");
    let line = one_line(
        &cli(&["bode", "--output", s(&csv), "--param", "p_S=1e7"]),
        2,
    );
    assert!(
        line.contains("'p_S' is not a settable parameter (it is an input)"),
        "{line}"
    );
    fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn control_characters_of_a_path_are_escaped_in_the_message() {
    let dir = scratch("ctrl");
    let input = dir.join("in\nservovalve simulate: forged line\u{1b}[31m.csv");
    let out = cli(&[
        "simulate",
        "--input",
        s(&input),
        "--output",
        s(&dir.join("o.csv")),
    ]);
    let line = one_line(&out, 1);
    assert!(!line.contains('\u{1b}'), "{line:?}");
    assert!(
        line.contains("in\\nservovalve simulate: forged line\\u{1b}[31m.csv"),
        "{line}"
    );
    fs::remove_dir_all(&dir).unwrap();
}
