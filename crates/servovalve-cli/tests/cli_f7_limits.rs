//! Issue 18, F7: a manifest of 10,000 `frequency_response` entries was accepted (an ETA of
//! 199 h, then `diagnose` silent for minutes), and `fit-leakage` on a long curve said
//! nothing until it ended.

use std::fs;
use std::path::Path;
mod common;
use common::{cli, one_line, s, scratch};

/// The model's own leakage curve at `n` positions (x_s_m,q_leak_m3s).
fn leakage_curve(n: usize) -> String {
    let p = servovalve::params::Parameters::default();
    let mut t = String::from("x_s_m,q_leak_m3s\n");
    for k in 0..n {
        let x = p.x_s_max * (2.0 * k as f64 / (n - 1) as f64 - 1.0);
        let q = servovalve::valve::blocked_port_leakage(&p, x, 2.11e7, 1e5)
            .unwrap()
            .q_total;
        t += &format!("{x:e},{q:e}\n");
    }
    t
}

/// A data set with `responses` frequency-response entries (each its own two-point file)
/// and a leakage curve of `leakage_points` points.
fn dataset(dir: &Path, responses: usize, leakage_points: usize) {
    let entries: Vec<String> = (0..responses)
        .map(|i| {
            fs::write(
                dir.join(format!("fr{i}.csv")),
                "frequency_Hz,gain_dB,phase_deg\n50,0,-10\n100,-0.5,-20\n",
            )
            .unwrap();
            format!(
                r#"{{"file": "fr{i}.csv", "amplitude_pct": {}}}"#,
                (i % 100) + 1
            )
        })
        .collect();
    fs::write(
        dir.join("dataset.json"),
        format!(
            r#"{{"name": "t", "supply_pressure_Pa": 2.11e7, "tank_pressure_Pa": 1e5,
  "frequency_response": [{}],
  "leakage": [{{"file": "leak.csv", "ports": "blocked"}}]}}
"#,
            entries.join(", ")
        ),
    )
    .unwrap();
    fs::write(dir.join("leak.csv"), leakage_curve(leakage_points)).unwrap();
}

#[test]
fn a_manifest_list_longer_than_the_limit_is_refused_at_its_key() {
    let limit = servovalve_data::data::MAX_ENTRIES;
    let dir = scratch("entries");
    dataset(&dir, limit + 1, 21);
    let line = one_line(&cli(&["fit-leakage", "--data", s(&dir)]), 1);
    assert!(
        line.contains("column frequency_response")
            && line.contains(&format!(
                "{} entries, more than the limit of {limit}",
                limit + 1
            )),
        "{line}"
    );
    // At the limit the manifest is read (fit-leakage reads the whole data set).
    dataset(&dir, limit, 21);
    let out = cli(&["fit-leakage", "--data", s(&dir)]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    // One response longer than the data set's limit of points (each a sine test).
    let points = servovalve_data::data::MAX_RESPONSE_POINTS;
    dataset(&dir, 1, 21);
    let mut fr = String::from("frequency_Hz,gain_dB,phase_deg\n");
    for i in 0..=points {
        fr += &format!("{},0,-1\n", 1.0 + 0.01 * i as f64);
    }
    fs::write(dir.join("fr0.csv"), fr).unwrap();
    let line = one_line(&cli(&["fit-leakage", "--data", s(&dir)]), 1);
    assert!(
        line.contains("frequency_response[0].file")
            && line.contains(&format!(
                "{} points, more than the limit of {points}",
                points + 1
            )),
        "{line}"
    );
    fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn fit_leakage_reports_its_progress_with_the_time() {
    let dir = scratch("progress");
    dataset(&dir, 1, 401);
    let out = cli(&["fit-leakage", "--data", s(&dir)]);
    let err = String::from_utf8_lossy(&out.stderr).to_string();
    assert!(out.status.success(), "{err}");
    let progress: Vec<&str> = err
        .lines()
        .filter(|l| {
            l.starts_with("fit-leakage: evaluation ") && l.contains(" of the 401-point curve, ")
        })
        .collect();
    // The 1st, 2nd, 4th ... evaluation: several lines for any fit, each with the time.
    assert!(progress.len() >= 3, "{err}");
    assert!(
        progress[0].starts_with("fit-leakage: evaluation 1 of"),
        "{err}"
    );
    assert!(progress.iter().all(|l| l.ends_with(" elapsed")), "{err}");
    fs::remove_dir_all(&dir).unwrap();
}
