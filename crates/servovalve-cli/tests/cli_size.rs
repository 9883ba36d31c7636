//! `servovalve size` from the command line (moved from crates/servovalve-size/tests/size.rs):
//! the sized set is read back by the other commands.

use std::path::{Path, PathBuf};

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("servovalve-size-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn cli(args: &[&str]) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_servovalve"))
        .args(args)
        .output()
        .unwrap()
}

#[test]
fn the_cli_writes_a_set_that_its_other_commands_read() {
    let dir = scratch("cli");
    let help = cli(&["size", "--help"]);
    assert!(
        help.status.success() && String::from_utf8_lossy(&help.stdout).contains("servovalve size")
    );
    let ds = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tools/datasheets/large-140bar.json");
    let (json, ssv) = (dir.join("sized.json"), dir.join("sized.ssv"));
    let out = cli(&[
        "size",
        "--datasheet",
        ds.to_str().unwrap(),
        "--out",
        json.to_str().unwrap(),
        "--ssv",
        ssv.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.contains("f_90_Hz") && !text.contains("NOT MET"),
        "{text}"
    );
    let ssv_text = std::fs::read_to_string(&ssv).unwrap();
    assert!(
        ssv_text.contains("<ssv:Parameter name=\"K_p\">"),
        "{ssv_text}"
    );
    // bode with --params at the datasheet's f_90 and supply: the phase is -90 deg there;
    // the default set's is not.
    let csv = dir.join("bode.csv");
    let phase = |extra: &[&str]| {
        let mut a = vec![
            "bode",
            "--output",
            csv.to_str().unwrap(),
            "--amplitudes",
            "5",
            "--f-min",
            "400",
            "--f-max",
            "400",
            "--points",
            "1",
            "--supply",
            "14.1e6",
        ];
        a.extend_from_slice(extra);
        let o = cli(&a);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let t = std::fs::read_to_string(&csv).unwrap();
        t.lines()
            .nth(1)
            .unwrap()
            .split(',')
            .nth(3)
            .unwrap()
            .parse::<f64>()
            .unwrap()
    };
    let sized = phase(&["--params", json.to_str().unwrap()]);
    let default = phase(&[]);
    eprintln!("phase at 400 Hz, 140 bar: sized {sized:.2} deg, default set {default:.2} deg");
    assert!((sized + 90.0).abs() < 1.0, "{sized}");
    assert!((default + 90.0).abs() > 10.0, "{default}");
    // A sized parameter in the base set, and a datasheet key mistyped: one line each.
    let o = cli(&[
        "size",
        "--datasheet",
        ds.to_str().unwrap(),
        "--param",
        "K_p=900",
        "--out",
        json.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        o.status.code() == Some(2) && err.contains("K_p=900") && err.lines().count() == 1,
        "{err}"
    );
    let bad = dir.join("bad.json");
    std::fs::write(&bad, r#"{"rated_flow": 19}"#).unwrap();
    let o = cli(&[
        "size",
        "--datasheet",
        bad.to_str().unwrap(),
        "--out",
        json.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        o.status.code() == Some(1) && err.contains("unknown datasheet key \"rated_flow\""),
        "{err}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}
