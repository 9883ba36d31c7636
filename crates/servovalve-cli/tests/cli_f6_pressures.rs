//! Issue 18, F6: `servovalve bode --supply 0 --tank 0` (or a tank above the supply, or
//! pressures outside the declared ranges) exited 0 with -296 dB "responses".

use std::fs;
mod common;
use common::{cli, one_line, s, scratch};

/// F6: a sine test without a pressure difference, or with pressures the model does not
/// declare, is a usage error before any test runs (exit 2, nothing written).
#[test]
fn bode_refuses_pressures_without_a_difference_or_outside_the_declared_ranges() {
    let dir = scratch("f6");
    let csv = dir.join("bode.csv");
    let bode = |extra: &[&str]| {
        let mut a = vec![
            "bode",
            "--output",
            s(&csv),
            "--amplitudes",
            "5",
            "--f-min",
            "100",
            "--f-max",
            "100",
            "--points",
            "1",
        ];
        a.extend_from_slice(extra);
        cli(&a)
    };
    for (args, says) in [
        (
            &["--supply", "0", "--tank", "0"][..],
            "the supply pressure 0 Pa must exceed the tank pressure 0 Pa",
        ),
        (
            &["--supply", "1e6", "--tank", "2e6"][..],
            "the supply pressure 1000000 Pa must exceed the tank pressure 2000000 Pa",
        ),
        (
            &["--supply", "2e9"][..],
            "the supply pressure 2000000000 Pa is outside the declared range of p_S, [0, 1000000000] Pa",
        ),
        (
            &["--tank", "-1e5"][..],
            "the tank pressure -100000 Pa is outside the declared range of p_T",
        ),
    ] {
        let line = one_line(&bode(args), 2);
        assert!(line.contains(says), "{args:?}: {line}");
        assert!(!csv.exists(), "{args:?}: nothing is written");
    }
    // A parameter outside its range: refused before the first sine test (no progress
    // line, exit 2), not a model failure after it.
    let line = one_line(&bode(&["--param", "K_p=1e300"]), 2);
    assert!(line.contains("K_p"), "{line}");
    // The pressures the model does declare still work (a low supply included).
    let out = bode(&["--supply", "20e5", "--tank", "0"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let t = fs::read_to_string(&csv).unwrap();
    let gain: f64 = t
        .lines()
        .nth(1)
        .unwrap()
        .split(',')
        .nth(2)
        .unwrap()
        .parse()
        .unwrap();
    assert!(gain > -60.0, "a real response at 20 bar: {gain} dB");
    fs::remove_dir_all(&dir).unwrap();
}
