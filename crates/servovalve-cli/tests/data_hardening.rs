//! The library side of issue 9's "CLI and data" items: where the reader blames a missing
//! sample, CR-only line ends, duplicate JSON keys, the limits of every quantity, bounded
//! numerical loops on absurd input, atomic and staged writing, progress text, and the
//! defaults taken from modelDescription.xml.

use std::path::PathBuf;
use std::sync::mpsc;
use std::time::Duration;

use servovalve::params::Parameters;
use servovalve_bench::frf;
use servovalve_bench::progress::Progress;
use servovalve_bench::signal::unwrap_deg;
use servovalve_data::data::{self, load};
use servovalve_data::defaults;
use servovalve_data::files::{self, AtomicFile, StagedDir};
use servovalve_ident::leakage::{fit_leakage, termination_text, FitOptions};

fn scratch(tag: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("servovalve-datah-{}-{tag}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// A data set of one time series (sine at 100 Hz) with these sample times.
fn series_set(tag: &str, times: &[f64]) -> PathBuf {
    let dir = scratch(tag);
    std::fs::write(
        dir.join("dataset.json"),
        r#"{"supply_pressure_Pa": 2.11e7, "tank_pressure_Pa": 1e5,
  "time_series": [{"file": "ts.csv", "kind": "sine", "amplitude_pct": 40, "frequency_Hz": 100}]}"#,
    )
    .unwrap();
    let mut t = String::from("time_s,u_cmd_V,x_s_m\n");
    for x in times {
        t += &format!("{x},0,0\n");
    }
    std::fs::write(dir.join("ts.csv"), t).unwrap();
    dir
}

#[test]
fn a_missing_sample_is_blamed_on_the_first_sample_after_it_wherever_it_is() {
    // The rule's majority grid is the one after the gap when the gap is early, which used
    // to put the blame on line 2 (the first sample, which is fine).
    for gap in [3usize, 30, 99, 150, 197] {
        let times: Vec<f64> = (0..200)
            .map(|k| if k < gap { k } else { k + 1 } as f64 * 1e-3)
            .collect();
        let e = load(&series_set(&format!("gap{gap}"), &times)).unwrap_err();
        // Header on line 1, sample k on line k + 2: the first after the gap is k = gap.
        assert_eq!(
            (e.line, e.column.as_deref()),
            (Some(gap + 2), Some("time_s")),
            "gap at {gap}: {e}"
        );
        assert!(e.message.contains("2.000 times the sampling step"), "{e}");
    }
}

#[test]
fn cr_only_line_ends_read_like_lf_and_errors_name_the_editor_line() {
    let dir = scratch("cr");
    let manifest = "{\"supply_pressure_Pa\": 2.11e7,\n\"tank_pressure_Pa\": 1e5,\n\"leakage\": [{\"file\": \"lk.csv\"}]}\n";
    let curve = "u_cmd_V,q_leak_m3s\n-1,1e-5\n0,1.8e-5\n1,1e-5\n";
    std::fs::write(dir.join("dataset.json"), manifest).unwrap();
    std::fs::write(dir.join("lk.csv"), curve).unwrap();
    let lf = load(&dir).unwrap();
    std::fs::write(dir.join("dataset.json"), manifest.replace('\n', "\r")).unwrap();
    std::fs::write(dir.join("lk.csv"), curve.replace('\n', "\r")).unwrap();
    let cr = load(&dir).unwrap();
    assert_eq!(cr.leakage, lf.leakage);
    // A bad value on the fourth line of a CR-only file, and a manifest error on its line 3.
    std::fs::write(
        dir.join("lk.csv"),
        curve.replace('\n', "\r").replace("\r1,1e-5", "\r1,x"),
    )
    .unwrap();
    let e = load(&dir).unwrap_err();
    assert_eq!(
        (e.line, e.column.as_deref()),
        (Some(4), Some("q_leak_m3s")),
        "{e}"
    );
    std::fs::write(dir.join("lk.csv"), curve).unwrap();
    std::fs::write(
        dir.join("dataset.json"),
        manifest.replace('\n', "\r").replace("lk.csv", "nope.csv"),
    )
    .unwrap();
    let e = load(&dir).unwrap_err();
    assert_eq!(e.line, Some(3), "{e}");
}

#[test]
fn a_json_key_given_twice_is_an_error_at_any_depth() {
    assert!(files::parse_json(r#"{"a": 1, "b": {"a": 2}}"#).is_ok());
    let e = files::parse_json("{\"a\": 1,\n \"a\": 2}").unwrap_err();
    assert!(
        e.to_string().contains("\"a\" is given twice") && e.line() == 2,
        "{e}"
    );
    let e = files::parse_json(r#"{"l": [{"file": "x", "file": "y"}]}"#).unwrap_err();
    assert!(e.to_string().contains("\"file\" is given twice"), "{e}");
    // Values read as serde_json reads them.
    let v = files::parse_json(r#"{"x": [1, -2, 2.5e-3, "s", true, null]}"#).unwrap();
    assert_eq!(
        v,
        serde_json::json!({"x": [1, -2, 2.5e-3, "s", true, null]})
    );
    let dir = scratch("dupkey");
    std::fs::write(
        dir.join("dataset.json"),
        "{\"supply_pressure_Pa\": 2.11e7,\n\"tank_pressure_Pa\": 1e5,\n\"tank_pressure_Pa\": 0}",
    )
    .unwrap();
    let e = load(&dir).unwrap_err();
    assert_eq!(e.line, Some(3), "{e}");
    assert!(
        e.message.contains("\"tank_pressure_Pa\" is given twice"),
        "{e}"
    );
}

#[test]
fn every_quantity_has_a_finite_limit_and_the_pressure_limit_is_the_declared_one() {
    for q in [
        "frequency",
        "gain",
        "phase",
        "time",
        "u_cmd",
        "x_s",
        "i",
        "p_S",
        "p_T",
        "p_A",
        "p_B",
        "q_A",
        "q_B",
        "q_leak",
    ] {
        let l = data::limit(q).unwrap_or_else(|| panic!("{q} has a limit"));
        assert!(l.is_finite() && l > 0.0, "{q}: {l}");
    }
    // A spool travel above 1 m or a flow above 1 m^3/s is no servovalve's.
    assert!(data::limit("x_s").unwrap() <= 1.0 && data::limit("q_leak").unwrap() <= 1.0);
    let xml = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../modelDescription/modelDescription.xml"
    ))
    .unwrap();
    assert_eq!(data::limit("p_S"), Some(xml_attr(&xml, "p_S", "max")));
}

/// An attribute of a variable's type element, read from the XML text (not from the
/// generated table the code uses).
fn xml_attr(xml: &str, var: &str, attr: &str) -> f64 {
    let at = xml
        .find(&format!("name=\"{var}\""))
        .unwrap_or_else(|| panic!("{var} in the XML"));
    let rest = &xml[at..];
    let el = &rest[rest
        .find("<Real")
        .or_else(|| rest.find("<Integer"))
        .unwrap()..];
    let el = &el[..el.find("/>").unwrap()];
    let v = el
        .split(&format!(" {attr}=\""))
        .nth(1)
        .unwrap_or_else(|| panic!("{var} {attr}"));
    v[..v.find('"').unwrap()].parse().unwrap()
}

#[test]
fn defaults_are_the_model_descriptions_start_values() {
    let xml = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../modelDescription/modelDescription.xml"
    ))
    .unwrap();
    let cfg = frf::SineTestConfig::default();
    assert_eq!(cfg.p_S, xml_attr(&xml, "p_S", "start"));
    assert_eq!(cfg.p_T, xml_attr(&xml, "p_T", "start"));
    assert_eq!(
        defaults::U_FULL_SCALE,
        xml_attr(&xml, "u_cmd", "max"),
        "full scale = u_cmd's declared maximum"
    );
    // The gauge offset of the reader is the model's tank pressure.
    let dir = scratch("gauge");
    std::fs::write(
        dir.join("dataset.json"),
        r#"{"supply_pressure_Pa": 2.1e7, "tank_pressure_Pa": 0, "pressure_reference": "gauge"}"#,
    )
    .unwrap();
    let ds = load(&dir).unwrap();
    assert_eq!(ds.tank_pressure_Pa, xml_attr(&xml, "p_T", "start"));
}

/// Runs `f` on a thread and fails if it does not end within a generous watchdog (a hang).
fn ends<T: Send + 'static>(what: &str, f: impl FnOnce() -> T + Send + 'static) -> T {
    let (tx, rx) = mpsc::channel();
    std::thread::spawn(move || {
        let _ = tx.send(f());
    });
    rx.recv_timeout(Duration::from_secs(120))
        .unwrap_or_else(|_| panic!("{what} did not end (a hang)"))
}

#[test]
fn the_leakage_fit_ends_with_a_readable_error_on_a_model_with_absurd_values() {
    // The data reader keeps such values out; the fit must end on its own too. A model
    // whose leakage is 1e308 at some positions gives an infinite residual and a Jacobian
    // of NaN, on which nalgebra's unbounded SVD never ended.
    let x: Vec<f64> = (0..21).map(|k| 4e-4 * (k as f64 / 10.0 - 1.0)).collect();
    let q: Vec<f64> = x.iter().map(|x| 1e-5 + 1e-2 * x.abs()).collect();
    let r = ends("fit_leakage", move || {
        let model = |p: &Parameters, x: &[f64]| {
            let q = x
                .iter()
                .map(|&x| if x > 1e-4 { 1e308 } else { 1e-5 * (1.0 + p.e) });
            Ok::<Vec<f64>, servovalve::valve::ModelError>(q.collect())
        };
        fit_leakage(
            &model,
            &Parameters::default(),
            &x,
            &q,
            &FitOptions::default(),
        )
    });
    let e = r.expect_err("no fit on an infinite residual");
    assert!(
        !e.to_string().contains("User(") && !e.to_string().contains("Numerical("),
        "{e}"
    );
    for t in [
        levenberg_marquardt::TerminationReason::User("jacobian"),
        levenberg_marquardt::TerminationReason::User("residuals"),
        levenberg_marquardt::TerminationReason::Numerical("jacobian"),
        levenberg_marquardt::TerminationReason::LostPatience,
    ] {
        let s = termination_text(&t);
        assert!(
            !s.contains("User(") && !s.contains("Numerical(") && !s.contains("LostPatience"),
            "{s}"
        );
    }
}

#[test]
fn unwrapping_ends_on_huge_phases_and_keeps_ordinary_ones() {
    let mut p = vec![0.0, 1e300, -1e300, 10.0];
    ends("unwrap_deg", move || {
        unwrap_deg(&mut p);
        p
    });
    // Ordinary phases: each step brought within 180 deg by whole turns.
    let mut p = vec![-170.0, 170.0, -175.0, 900.0, -900.0];
    unwrap_deg(&mut p);
    assert_eq!(p, vec![-170.0, -190.0, -175.0, -180.0, -180.0]);
}

#[test]
fn an_atomic_file_replaces_the_target_only_on_commit() {
    let dir = scratch("atomic");
    let target = dir.join("out.csv");
    std::fs::write(&target, "OLD").unwrap();
    {
        let mut f = AtomicFile::create(&target).unwrap();
        use std::io::Write;
        write!(f.writer(), "half of a new fi").unwrap();
        // Dropped without a commit: an error on the way.
    }
    assert_eq!(std::fs::read_to_string(&target).unwrap(), "OLD");
    assert_eq!(
        std::fs::read_dir(&dir).unwrap().count(),
        1,
        "no temporary file left"
    );
    assert!(
        files::write_atomic(&target, b"NEW").unwrap(),
        "it says it replaced a file"
    );
    assert_eq!(std::fs::read_to_string(&target).unwrap(), "NEW");
    assert!(
        AtomicFile::create(&dir).is_err(),
        "a folder is not overwritten"
    );
}

#[test]
fn a_staged_folder_is_all_or_nothing_and_removes_stale_outputs_only() {
    let dir = scratch("staged");
    let out = dir.join("report");
    std::fs::create_dir(&out).unwrap();
    for (n, t) in [
        ("report.md", "OLD"),
        ("bode_005.svg", "OLD"),
        ("notes.txt", "MINE"),
    ] {
        std::fs::write(out.join(n), t).unwrap();
    }
    {
        let st = StagedDir::create(&out).unwrap();
        std::fs::write(st.path().join("report.md"), "NEW").unwrap();
        // Dropped: the run failed.
    }
    assert_eq!(
        std::fs::read_to_string(out.join("report.md")).unwrap(),
        "OLD"
    );
    let st = StagedDir::create(&out).unwrap();
    std::fs::write(st.path().join("report.md"), "NEW").unwrap();
    std::fs::write(st.path().join("bode_040.svg"), "NEW").unwrap();
    let replaced = st.commit(&servovalve_cli::report::is_report_file).unwrap();
    assert_eq!(replaced, 1);
    let mut names: Vec<String> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    // The old figure of an amplitude the new report lacks is gone; the user's file stays.
    assert_eq!(names, ["bode_040.svg", "notes.txt", "report.md"]);
    assert_eq!(
        std::fs::read_dir(&dir).unwrap().count(),
        1,
        "no staging folder left"
    );
}

#[test]
fn progress_text_gives_elapsed_time_and_a_proportional_eta() {
    let p = Progress::with_terminal("bode", "sine tests", 40, false);
    assert_eq!(
        p.text(10, Duration::from_secs(12)),
        "bode: 10/40 sine tests (25 %), 12 s elapsed, ETA 36 s"
    );
    assert_eq!(
        p.text(0, Duration::from_millis(5)),
        "bode: 0/40 sine tests (0 %), 5 ms elapsed, ETA unknown"
    );
    assert_eq!(
        p.text(40, Duration::from_secs(150)),
        "bode: 40/40 sine tests (100 %), 2 min 30 s elapsed, done"
    );
}

#[test]
fn shown_content_is_short_and_has_no_control_characters() {
    let s = files::shown("root:x:0:0:\u{1b}[31mred\u{7}and a long long long long tail");
    assert!(s.chars().count() <= files::SHOWN_CHARS + 3 + 12, "{s}");
    assert!(!s.chars().any(|c| c.is_control()), "{s:?}");
    assert!(s.ends_with("..."), "{s}");
}

/// A frequency response measured at its own supply (an extension of data-formats.md): read
/// in the manifest's pressure reference, refused below the tank or beyond the range, and
/// the others keep the data set's supply.
#[test]
fn a_response_at_its_own_supply_is_read_in_the_manifests_reference_and_checked() {
    let set = |tag: &str, tank: &str, own: &str| {
        let dir = scratch(tag);
        std::fs::write(
            dir.join("dataset.json"),
            format!(
                r#"{{"supply_pressure_Pa": 2.0e6, "tank_pressure_Pa": {tank},
  "frequency_response": [{{"file": "a.csv", "amplitude_pct": 40}},
                         {{"file": "b.csv", "amplitude_pct": 40, "supply_pressure_Pa": {own}}}]}}"#
            ),
        )
        .unwrap();
        for f in ["a.csv", "b.csv"] {
            std::fs::write(
                dir.join(f),
                "frequency_Hz,gain_dB,phase_deg\n10,0,-1\n100,-1,-20\n",
            )
            .unwrap();
        }
        dir
    };
    let ds = load(&set("own-abs", "1e5", "1.05e6")).unwrap();
    assert_eq!(ds.frequency_response[0].supply_pressure_Pa, None);
    assert_eq!(ds.frequency_response[0].supply_Pa(&ds), 2.0e6);
    assert_eq!(ds.frequency_response[1].supply_Pa(&ds), 1.05e6);
    // Gauge (tank 0 and no reference: the atmosphere is added to every pressure).
    let ds = load(&set("own-gauge", "0", "1.0e6")).unwrap();
    assert_eq!(
        ds.frequency_response[1].supply_Pa(&ds),
        1.0e6 + defaults::tank_pressure_Pa()
    );
    for (tag, own, says) in [
        ("own-low", "5e4", "must exceed tank"),
        ("own-huge", "1e12", "pressure range"),
    ] {
        let e = load(&set(tag, "1e5", own)).unwrap_err().to_string();
        assert!(
            e.contains("frequency_response[1].supply_pressure_Pa") && e.contains(says),
            "{e}"
        );
    }
}
