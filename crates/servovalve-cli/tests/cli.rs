//! The command line as a user meets it: every command answers --help; a bad argument or a
//! bad file gives one clear line on stderr and a non-zero exit, never a backtrace; a good
//! run writes its machine-readable output.

use std::fs;
use std::path::PathBuf;
use std::process::{Command, Output};

fn cli(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_servovalve"))
        .args(args)
        .output()
        .expect("the CLI runs")
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("servovalve-cli-{}-{name}", std::process::id()));
    let _ = fs::remove_dir_all(&dir);
    fs::create_dir_all(&dir).unwrap();
    dir
}

/// A failed run: non-zero exit, exactly one line on stderr that mentions `what`, no panic.
fn fails_with_one_line(out: &Output, what: &str) {
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        !out.status.success(),
        "expected a failure, got success; stderr: {err}"
    );
    let lines: Vec<&str> = err.lines().filter(|l| !l.trim().is_empty()).collect();
    assert_eq!(lines.len(), 1, "one line expected, got: {err}");
    assert!(
        lines[0].contains(what),
        "the line should name {what:?}: {}",
        lines[0]
    );
    assert!(
        !err.contains("panicked") && !err.contains("RUST_BACKTRACE"),
        "a backtrace leaked: {err}"
    );
}

#[test]
fn every_command_has_help() {
    for cmd in ["simulate", "bode", "fit-leakage", "compare", "make-dataset"] {
        let out = cli(&[cmd, "--help"]);
        assert!(out.status.success(), "{cmd} --help failed");
        let text = String::from_utf8_lossy(&out.stdout).to_string()
            + &String::from_utf8_lossy(&out.stderr);
        assert!(
            text.contains(cmd),
            "{cmd} --help does not describe {cmd}: {text}"
        );
    }
}

#[test]
fn bad_arguments_give_one_line_and_a_nonzero_exit() {
    fails_with_one_line(&cli(&["no-such-command"]), "no-such-command");
    fails_with_one_line(
        &cli(&["bode", "--amplitudes", "5,abc", "--output", "/tmp/x.csv"]),
        "abc",
    );
    fails_with_one_line(
        &cli(&["bode", "--amplitudes", "40,40", "--output", "/tmp/x.csv"]),
        "twice",
    );
    fails_with_one_line(
        &cli(&[
            "simulate",
            "--input",
            "/nonexistent/in.csv",
            "--output",
            "/tmp/o.csv",
        ]),
        "/nonexistent/in.csv",
    );
    let dir = scratch("badparam");
    let input = dir.join("in.csv");
    fs::write(&input, "time,u_cmd,i_in,p_S,p_T,p_A,p_B\n0,0,0,211e5,1e5,106e5,106e5\n0.001,1,0,211e5,1e5,106e5,106e5\n").unwrap();
    let out = dir.join("out.csv");
    let (i, o) = (input.to_str().unwrap(), out.to_str().unwrap());
    fails_with_one_line(
        &cli(&[
            "simulate",
            "--input",
            i,
            "--output",
            o,
            "--param",
            "no_such=1",
        ]),
        "no_such",
    );
    fails_with_one_line(
        &cli(&[
            "simulate", "--input", i, "--output", o, "--param", "beta=-5",
        ]),
        "beta",
    );
}

#[test]
fn a_bad_data_file_is_named_with_its_line() {
    let dir = scratch("baddata");
    fs::write(dir.join("dataset.json"), r#"{"name": "x", "synthetic": true, "supply_pressure_Pa": 2.11e7, "tank_pressure_Pa": 1e5, "leakage": [{"file": "leak.csv", "ports": "blocked"}]}"#).unwrap();
    fs::write(
        dir.join("leak.csv"),
        "u_cmd_V,q_leak_m3s\n-1,1e-5\n0,nan\n1,1e-5\n",
    )
    .unwrap();
    let out = cli(&["fit-leakage", "--data", dir.to_str().unwrap()]);
    fails_with_one_line(&out, "leak.csv");
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("leak.csv:3:"),
        "the line number (3) is named: {err}"
    );
    assert!(err.contains("q_leak_m3s"), "the column is named: {err}");
}

#[test]
fn simulate_writes_every_output_column() {
    let dir = scratch("good");
    let input = dir.join("in.csv");
    fs::write(&input, "time,u_cmd,i_in,p_S,p_T,p_A,p_B\n0,5,0,211e5,1e5,106e5,106e5\n0.01,5,0,211e5,1e5,106e5,106e5\n").unwrap();
    let output = dir.join("out.csv");
    let out = cli(&[
        "simulate",
        "--input",
        input.to_str().unwrap(),
        "--output",
        output.to_str().unwrap(),
        "--step",
        "1e-4",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = fs::read_to_string(&output).unwrap();
    let header: Vec<&str> = text.lines().next().unwrap().split(',').collect();
    for v in servovalve::variables::VARIABLES
        .iter()
        .filter(|v| v.causality == servovalve::variables::Causality::Output)
    {
        assert!(header.contains(&v.name), "column {} missing", v.name);
    }
    assert_eq!(text.lines().count(), 1 + 101, "t0 and 100 steps of 1e-4 s");
    let last: Vec<f64> = text
        .lines()
        .last()
        .unwrap()
        .split(',')
        .map(|x| x.parse().unwrap())
        .collect();
    let xs = last[header.iter().position(|h| *h == "x_s").unwrap()];
    assert!(
        xs > 0.15e-3 && xs < 0.25e-3,
        "5 V commands half the stroke: x_s = {xs}"
    );
}
