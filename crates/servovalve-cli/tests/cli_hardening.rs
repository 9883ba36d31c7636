//! The command line against hostile or absurd input (issue 9, "CLI and data"): each case
//! is one a fuzzing run found to hang, abort, leak a foreign file's content, block, or
//! destroy a file. Every run here must end (a watchdog turns a hang into a failure), with
//! one line on stderr that names the file, line and column or the limit, and a non-zero
//! exit; no output may be left half written.

use std::fs;
use std::io::Read;
use std::path::Path;
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

mod common;
use common::{one_line, s, scratch};

/// Runs the CLI; a run still going after `WATCHDOG` is killed and fails the test (the runs
/// here take well under a second when they work; the watchdog only turns a hang into a
/// failure, it does not measure anything).
fn cli(args: &[&str]) -> Output {
    const WATCHDOG: Duration = Duration::from_secs(120);
    let mut child = Command::new(env!("CARGO_BIN_EXE_servovalve"))
        .args(args)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the CLI runs");
    let start = Instant::now();
    // Drain the pipes in threads so that a chatty run cannot block on a full pipe.
    let mut so = child.stdout.take().unwrap();
    let mut se = child.stderr.take().unwrap();
    let t_out = std::thread::spawn(move || {
        let mut v = vec![];
        let _ = so.read_to_end(&mut v);
        v
    });
    let t_err = std::thread::spawn(move || {
        let mut v = vec![];
        let _ = se.read_to_end(&mut v);
        v
    });
    let status = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break s;
        }
        if start.elapsed() > WATCHDOG {
            let _ = child.kill();
            let _ = child.wait();
            panic!("servovalve {args:?} did not end within {WATCHDOG:?} (a hang)");
        }
        std::thread::sleep(Duration::from_millis(20));
    };
    Output {
        status,
        stdout: t_out.join().unwrap(),
        stderr: t_err.join().unwrap(),
    }
}

/// The last line of a failed run that printed progress first: the error, one line that
/// starts with the command's name.
fn failure_line(out: &Output, code: i32) -> String {
    let err = String::from_utf8_lossy(&out.stderr).to_string();
    assert_eq!(out.status.code(), Some(code), "exit status; stderr: {err}");
    assert!(
        !err.contains("panicked") && !err.contains("internal error"),
        "{err}"
    );
    let last = err
        .lines()
        .rfind(|l| !l.trim().is_empty())
        .unwrap_or("")
        .to_string();
    assert!(
        last.starts_with("servovalve "),
        "the error is the last line: {err}"
    );
    last
}

/// A small valid data set: a 21-point leakage curve (the model's own, so the fit works)
/// and one frequency response of two points.
fn dataset(dir: &Path, leakage_rows: &str, manifest_extra: &str) {
    fs::write(
        dir.join("dataset.json"),
        format!(
            r#"{{"name": "t", "supply_pressure_Pa": 2.11e7, "tank_pressure_Pa": 1e5{manifest_extra},
  "frequency_response": [{{"file": "fr.csv", "amplitude_pct": 10}}],
  "leakage": [{{"file": "leak.csv", "ports": "blocked"}}]}}
"#
        ),
    )
    .unwrap();
    fs::write(
        dir.join("fr.csv"),
        "frequency_Hz,gain_dB,phase_deg\n50,0,-10\n100,-0.5,-20\n",
    )
    .unwrap();
    fs::write(dir.join("leak.csv"), leakage_rows).unwrap();
}

/// The model's own leakage curve at 21 positions (x_s_m,q_leak_m3s).
fn leakage_curve() -> String {
    let p = servovalve::params::Parameters::default();
    let mut t = String::from("x_s_m,q_leak_m3s\n");
    for k in 0..21 {
        let x = p.x_s_max * (k as f64 / 10.0 - 1.0);
        let q = servovalve::valve::blocked_port_leakage(&p, x, 2.11e7, 1e5)
            .unwrap()
            .q_total;
        t += &format!("{x:e},{q:e}\n");
    }
    t
}

#[test]
fn huge_finite_numbers_are_refused_at_reading_with_the_limit() {
    // Each of these made fit-leakage run forever (the SVD of a non-finite Jacobian).
    let good = leakage_curve();
    let mut lines: Vec<String> = good.lines().map(str::to_string).collect();
    let cases: Vec<(&str, String, &str, &str)> = vec![
        (
            "leak1e308",
            {
                lines[3] = format!("{},1e308", lines[3].split(',').next().unwrap());
                lines.join("\n") + "\n"
            },
            "",
            "leak.csv:4: column q_leak_m3s",
        ),
        (
            "x1e300",
            {
                let mut l: Vec<String> = good.lines().map(str::to_string).collect();
                l[1] = format!("-1e300,{}", l[1].split(',').nth(1).unwrap());
                l.join("\n") + "\n"
            },
            "",
            "leak.csv:2: column x_s_m",
        ),
    ];
    for (tag, rows, extra, place) in cases {
        let dir = scratch(tag);
        dataset(&dir, &rows, extra);
        let line = one_line(&cli(&["fit-leakage", "--data", s(&dir)]), 1);
        assert!(line.contains(place), "{tag}: the place is named: {line}");
        assert!(line.contains("limit"), "{tag}: the limit is named: {line}");
    }
    // A supply pressure of 1e308 in the manifest: refused at its key, with the range.
    let dir = scratch("supply1e308");
    dataset(&dir, &good, "");
    let m = fs::read_to_string(dir.join("dataset.json")).unwrap();
    fs::write(dir.join("dataset.json"), m.replace("2.11e7", "1e308")).unwrap();
    let line = one_line(&cli(&["fit-leakage", "--data", s(&dir)]), 1);
    assert!(
        line.contains("dataset.json:1: column supply_pressure_Pa"),
        "{line}"
    );
    assert!(
        line.contains("1e9 Pa"),
        "the model's declared maximum is named: {line}"
    );
}

#[test]
fn absurd_frequencies_are_refused_before_anything_is_allocated() {
    // 1e12 Hz aborted the process (a 640 GB allocation); 1e306 kHz overflowed to infinity
    // on conversion and panicked later.
    for (tag, header, row, place) in [
        (
            "f1e12",
            "frequency_Hz",
            "1e12",
            "fr.csv:3: column frequency_Hz",
        ),
        (
            "f-overflow",
            "frequency_kHz",
            "1e306",
            "fr.csv:3: column frequency_kHz",
        ),
    ] {
        let dir = scratch(tag);
        dataset(&dir, &leakage_curve(), "");
        fs::write(
            dir.join("fr.csv"),
            format!("{header},gain_dB,phase_deg\n0.05,0,-10\n{row},-0.5,-20\n"),
        )
        .unwrap();
        let report = dir.join("report");
        let line = one_line(
            &cli(&["compare", "--data", s(&dir), "--out", s(&report)]),
            1,
        );
        assert!(
            line.contains(place) && line.contains("1e5 Hz"),
            "{tag}: {line}"
        );
        assert!(!report.exists(), "{tag}: no report for a refused data set");
    }
    let out = scratch("bode").join("resp.csv");
    let line = one_line(&cli(&["bode", "--output", s(&out), "--f-max", "1e12"]), 2);
    assert!(
        line.contains("1000000000000 Hz") && line.contains("limit of 5e6"),
        "{line}"
    );
    assert!(!out.exists());
}

#[test]
fn simulate_refuses_a_run_beyond_its_point_limit_before_running() {
    let dir = scratch("simlimit");
    let input = dir.join("in.csv");
    fs::write(&input, "time,u_cmd,i_in,p_S,p_T,p_A,p_B\n0,0,0,211e5,1e5,106e5,106e5\n0.01,1,0,211e5,1e5,106e5,106e5\n").unwrap();
    let output = dir.join("out.csv");
    let line = one_line(
        &cli(&[
            "simulate",
            "--input",
            s(&input),
            "--output",
            s(&output),
            "--step",
            "1e-10",
            "--stop",
            "0.01",
        ]),
        1,
    );
    assert!(
        line.contains("100000001 communication points") && line.contains("limit of 2000000"),
        "{line}"
    );
    assert!(!output.exists(), "nothing is written");
    // An input outside its declared range is named at its line and column.
    fs::write(&input, "time,u_cmd,i_in,p_S,p_T,p_A,p_B\n0,0,0,211e5,1e5,106e5,106e5\n0.01,12,0,211e5,1e5,106e5,106e5\n").unwrap();
    let line = one_line(
        &cli(&["simulate", "--input", s(&input), "--output", s(&output)]),
        1,
    );
    assert!(
        line.contains("in.csv:3: column u_cmd") && line.contains("[-1e1, 1e1]"),
        "{line}"
    );
}

#[test]
fn manifest_files_must_stay_inside_the_data_set_folder_and_foreign_content_is_not_echoed() {
    let outside = scratch("outside");
    let secret = outside.join("secret.csv");
    fs::write(&secret, "SECRET-COLUMN-xyzzy,other\nSECRET-VALUE,1\n").unwrap();
    let dir = scratch("confined");
    dataset(&dir, &leakage_curve(), "");
    let manifest = fs::read_to_string(dir.join("dataset.json")).unwrap();
    std::os::unix::fs::symlink(&secret, dir.join("link.csv")).unwrap();
    fs::create_dir(dir.join("sub")).unwrap();
    fs::write(dir.join("sub").join("leak.csv"), leakage_curve()).unwrap();
    std::os::unix::fs::symlink("sub/leak.csv", dir.join("inner-link.csv")).unwrap();
    for (name, says) in [
        (s(&secret).to_string(), "is an absolute path"),
        ("../outside/secret.csv".to_string(), "contains '..'"),
        ("link.csv".to_string(), "leads out of the data-set folder"),
    ] {
        fs::write(
            dir.join("dataset.json"),
            manifest.replace("\"leak.csv\"", &format!("{name:?}")),
        )
        .unwrap();
        let out = cli(&["fit-leakage", "--data", s(&dir)]);
        let line = one_line(&out, 1);
        assert!(
            line.contains("column leakage[0].file") && line.contains(says),
            "{name}: {line}"
        );
        let all = String::from_utf8_lossy(&out.stderr).to_string()
            + &String::from_utf8_lossy(&out.stdout);
        assert!(
            !all.contains("SECRET"),
            "{name}: the foreign file's content is echoed: {all}"
        );
    }
    // Inside the folder, a subfolder and a symbolic link that stays inside are fine.
    for name in ["sub/leak.csv", "inner-link.csv"] {
        fs::write(
            dir.join("dataset.json"),
            manifest.replace("\"leak.csv\"", &format!("{name:?}")),
        )
        .unwrap();
        let out = cli(&["fit-leakage", "--data", s(&dir)]);
        assert!(
            out.status.success(),
            "{name}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
}

#[test]
fn a_fifo_is_refused_without_blocking() {
    let dir = scratch("fifo");
    let ok = Command::new("mkfifo")
        .arg(dir.join("dataset.json"))
        .status()
        .unwrap();
    assert!(ok.success(), "mkfifo");
    let line = one_line(&cli(&["fit-leakage", "--data", s(&dir)]), 1);
    assert!(
        line.contains("dataset.json") && line.contains("FIFO"),
        "{line}"
    );
    // A FIFO named by a manifest, and one given to simulate as its input.
    let dir = scratch("fifo2");
    dataset(&dir, &leakage_curve(), "");
    fs::remove_file(dir.join("leak.csv")).unwrap();
    assert!(Command::new("mkfifo")
        .arg(dir.join("leak.csv"))
        .status()
        .unwrap()
        .success());
    let line = one_line(&cli(&["fit-leakage", "--data", s(&dir)]), 1);
    assert!(line.contains("leak.csv") && line.contains("FIFO"), "{line}");
    let line = one_line(
        &cli(&[
            "simulate",
            "--input",
            s(&dir.join("leak.csv")),
            "--output",
            s(&dir.join("o.csv")),
        ]),
        1,
    );
    assert!(line.contains("FIFO"), "{line}");
}

#[test]
fn simulate_never_destroys_its_input_nor_leaves_a_half_file() {
    let dir = scratch("overwrite");
    let input = dir.join("in.csv");
    let text = "time,u_cmd,i_in,p_S,p_T,p_A,p_B\n0,0,0,211e5,1e5,106e5,106e5\n0.001,1,0,211e5,1e5,106e5,106e5\n";
    fs::write(&input, text).unwrap();
    // Same path, another spelling of it, and a hard link: all refused, the input intact.
    fs::hard_link(&input, dir.join("hard.csv")).unwrap();
    for out in [
        input.clone(),
        dir.join(".").join("in.csv"),
        dir.join("hard.csv"),
    ] {
        let line = one_line(
            &cli(&["simulate", "--input", s(&input), "--output", s(&out)]),
            1,
        );
        assert!(line.contains("refusing to write over the input"), "{line}");
        assert_eq!(
            fs::read_to_string(&input).unwrap(),
            text,
            "the input was changed"
        );
    }
    // A failed run leaves an existing output as it was, and no temporary file behind.
    let output = dir.join("out.csv");
    fs::write(&output, "OLD\n").unwrap();
    let bad = dir.join("bad.csv");
    fs::write(&bad, "time,u_cmd,i_in,p_S,p_T,p_A,p_B\n0,0,0,211e5,1e5,106e5,106e5\n0.001,1,0,-5,1e5,106e5,106e5\n").unwrap();
    one_line(
        &cli(&["simulate", "--input", s(&bad), "--output", s(&output)]),
        1,
    );
    assert_eq!(fs::read_to_string(&output).unwrap(), "OLD\n");
    // A good run replaces it, says so, and leaves only the two files it should.
    let out = cli(&["simulate", "--input", s(&input), "--output", s(&output)]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(String::from_utf8_lossy(&out.stderr).contains("replaced the existing"));
    assert!(fs::read_to_string(&output).unwrap().starts_with("time,"));
    let mut names: Vec<String> = fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(names, ["bad.csv", "hard.csv", "in.csv", "out.csv"]);
}

#[test]
fn a_failed_compare_leaves_the_earlier_report_untouched() {
    let dir = scratch("halfreport");
    dataset(&dir, &leakage_curve(), "");
    let report = dir.join("report");
    fs::create_dir(&report).unwrap();
    fs::write(report.join("report.md"), "OLD REPORT\n").unwrap();
    // report.json cannot be written (a folder is in the way): the run fails after the
    // figures and report.md were made, which used to leave a new report.md beside no JSON.
    fs::create_dir(report.join("report.json")).unwrap();
    let line = failure_line(
        &cli(&["compare", "--data", s(&dir), "--out", s(&report)]),
        1,
    );
    assert!(line.contains("report.json"), "{line}");
    assert_eq!(
        fs::read_to_string(report.join("report.md")).unwrap(),
        "OLD REPORT\n"
    );
    let mut names: Vec<String> = fs::read_dir(&report)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(
        names,
        ["report.json", "report.md"],
        "no figure of the failed run"
    );
    let staging: Vec<_> = fs::read_dir(&dir)
        .unwrap()
        .filter(|e| {
            e.as_ref()
                .unwrap()
                .file_name()
                .to_string_lossy()
                .contains(".tmp-")
        })
        .collect();
    assert!(staging.is_empty(), "the staging folder is removed");
}

#[test]
fn compare_fails_when_its_leakage_fit_fails_and_the_error_names_the_file() {
    let dir = scratch("fitfail");
    // Three points cannot determine six parameters.
    let rows: String = leakage_curve()
        .lines()
        .take(4)
        .map(|l| format!("{l}\n"))
        .collect();
    dataset(&dir, &rows, "");
    let report = dir.join("report");
    let out = cli(&["compare", "--data", s(&dir), "--out", s(&report)]);
    let line = failure_line(&out, 1);
    assert!(
        line.contains("leak.csv: leakage fit: 3 points cannot determine 6 parameters"),
        "{line}"
    );
    let md = fs::read_to_string(report.join("report.md")).unwrap();
    assert!(
        md.contains("Failed: ") && md.contains("leak.csv"),
        "the report says so: {md}"
    );
    // fit-leakage names the file too, and no internal variant names.
    let line = failure_line(&cli(&["fit-leakage", "--data", s(&dir)]), 1);
    assert!(
        line.contains("leak.csv: leakage fit:") && !line.contains("User("),
        "{line}"
    );
}

#[test]
fn version_names_the_package_and_the_model_description() {
    let out = cli(&["--version"]);
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    // The GUID read from the XML here, independently of the generated table.
    let xml = fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../modelDescription/modelDescription.xml"
    ))
    .unwrap();
    let guid = xml
        .split("guid=\"")
        .nth(1)
        .unwrap()
        .split('"')
        .next()
        .unwrap();
    assert!(
        text.starts_with(&format!("servovalve {} ", env!("CARGO_PKG_VERSION"))),
        "{text}"
    );
    assert!(text.contains(guid), "{text}");
}

#[test]
fn progress_has_elapsed_time_and_eta_and_no_carriage_return_into_a_file() {
    let out = scratch("progress").join("resp.csv");
    let run = cli(&[
        "bode",
        "--output",
        s(&out),
        "--amplitudes",
        "10",
        "--f-min",
        "100",
        "--f-max",
        "400",
        "--points",
        "3",
    ]);
    let err = String::from_utf8_lossy(&run.stderr);
    assert!(run.status.success(), "{err}");
    assert!(
        !err.contains('\r'),
        "a carriage return went into a pipe: {err:?}"
    );
    assert!(
        err.lines()
            .any(|l| l.contains("elapsed") && l.contains("ETA")),
        "{err}"
    );
    assert!(
        err.lines()
            .any(|l| l.starts_with("bode: 3/3 sine tests (100 %)")),
        "{err}"
    );
}

#[test]
fn make_dataset_refuses_absurd_counts_and_duplicate_keys() {
    let dir = scratch("synthcfg");
    let cfg = dir.join("c.json");
    fs::write(&cfg, r#"{"supply_pressure_Pa": 2.11e7, "tank_pressure_Pa": 1e5, "frequency_response": {"amplitudes_pct": [10], "f_min_Hz": 10, "f_max_Hz": 100, "points": 1e300}}"#).unwrap();
    let line = one_line(
        &cli(&[
            "make-dataset",
            "--config",
            s(&cfg),
            "--out",
            s(&dir.join("d")),
        ]),
        1,
    );
    assert!(
        line.contains("frequency_response.points") && line.contains("10000"),
        "{line}"
    );
    fs::write(&cfg, "{\"supply_pressure_Pa\": 2.11e7,\n \"supply_pressure_Pa\": 3e7, \"tank_pressure_Pa\": 1e5}").unwrap();
    let line = one_line(
        &cli(&[
            "make-dataset",
            "--config",
            s(&cfg),
            "--out",
            s(&dir.join("d")),
        ]),
        1,
    );
    assert!(
        line.contains("c.json:2") && line.contains("\"supply_pressure_Pa\" is given twice"),
        "{line}"
    );
    assert!(!dir.join("d").exists());
}
