//! Review findings that need the data API's newer fields: the manifest's pressure reference
//! (and the warning it may leave in the data set) and the header line of a table.

use std::path::{Path, PathBuf};

use servovalve_data::data::load;
use servovalve_data::table::parse_csv;
use servovalve_data::DataError;

/// A fresh folder with the given manifest and one leakage file `lk.csv`.
fn dataset(tag: &str, manifest: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!(
        "servovalve-data-manifest-{}-{tag}",
        std::process::id()
    ));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("dataset.json"), manifest).unwrap();
    std::fs::write(
        dir.join("lk.csv"),
        "u_cmd_V,q_leak_m3s\n-1,1e-5\n0,1.8e-5\n1,1e-5\n",
    )
    .unwrap();
    dir
}

fn manifest(pressures: &str) -> String {
    format!(
        "{{\n  \"name\": \"p\",\n{pressures}\n  \"leakage\": [ {{\"file\": \"lk.csv\"}} ]\n}}\n"
    )
}

fn fails(tag: &str, m: &str) -> DataError {
    let dir = dataset(tag, m);
    let e = load(&dir).expect_err("the manifest must be rejected");
    let _ = std::fs::remove_dir_all(&dir);
    e
}

fn name(p: &Path) -> String {
    p.file_name().unwrap().to_string_lossy().into_owned()
}

#[test]
fn the_spec_example_zero_tank_pressure_is_taken_as_gauge_with_a_warning() {
    let dir = dataset(
        "spec",
        &manifest("  \"supply_pressure_Pa\": 7.0e6,\n  \"tank_pressure_Pa\": 0.0,"),
    );
    let ds = load(&dir).unwrap();
    let _ = std::fs::remove_dir_all(&dir);
    assert_eq!((ds.supply_pressure_Pa, ds.tank_pressure_Pa), (7.1e6, 1e5));
    assert_eq!(ds.warnings.len(), 1, "{:?}", ds.warnings);
    assert!(
        ds.warnings[0].contains("gauge") && ds.warnings[0].contains("pressure_reference"),
        "{:?}",
        ds.warnings
    );
}

#[test]
fn an_absolute_tank_pressure_without_reference_is_kept_without_warning() {
    let dir = dataset(
        "abs",
        &manifest("  \"supply_pressure_Pa\": 2.11e7,\n  \"tank_pressure_Pa\": 1e5,"),
    );
    let ds = load(&dir).unwrap();
    let _ = std::fs::remove_dir_all(&dir);
    assert_eq!((ds.supply_pressure_Pa, ds.tank_pressure_Pa), (2.11e7, 1e5));
    assert!(ds.warnings.is_empty(), "{:?}", ds.warnings);
    // No tank pressure at all: the model's 1 bar absolute, supply as given.
    let dir = dataset("notank", &manifest("  \"supply_pressure_Pa\": 2.11e7,"));
    let ds = load(&dir).unwrap();
    let _ = std::fs::remove_dir_all(&dir);
    assert_eq!((ds.supply_pressure_Pa, ds.tank_pressure_Pa), (2.11e7, 1e5));
    assert!(ds.warnings.is_empty(), "{:?}", ds.warnings);
}

#[test]
fn an_explicit_pressure_reference_is_obeyed_without_warning() {
    let dir = dataset("gauge", &manifest("  \"pressure_reference\": \"gauge\",\n  \"supply_pressure_Pa\": 7.0e6,\n  \"tank_pressure_Pa\": 0.0,"));
    let ds = load(&dir).unwrap();
    let _ = std::fs::remove_dir_all(&dir);
    assert_eq!(
        (
            ds.supply_pressure_Pa,
            ds.tank_pressure_Pa,
            ds.warnings.len()
        ),
        (7.1e6, 1e5, 0)
    );
    let dir = dataset("absolute", &manifest("  \"pressure_reference\": \"absolute\",\n  \"supply_pressure_Pa\": 7.0e6,\n  \"tank_pressure_Pa\": 2e4,"));
    let ds = load(&dir).unwrap();
    let _ = std::fs::remove_dir_all(&dir);
    assert_eq!(
        (
            ds.supply_pressure_Pa,
            ds.tank_pressure_Pa,
            ds.warnings.len()
        ),
        (7.0e6, 2e4, 0)
    );
}

#[test]
fn a_bad_pressure_reference_names_the_key_and_its_line() {
    for (tag, value) in [
        ("word", "\"relative\""),
        ("number", "1"),
        ("bool", "true"),
        ("null", "null"),
        ("case", "\"Gauge\""),
    ] {
        let m = manifest(&format!("  \"supply_pressure_Pa\": 7.0e6,\n  \"pressure_reference\": {value},\n  \"tank_pressure_Pa\": 0.0,"));
        let e = fails(tag, &m);
        assert_eq!(
            (name(&e.file).as_str(), e.line, e.column.as_deref()),
            ("dataset.json", Some(4), Some("pressure_reference")),
            "{value}: {e}"
        );
        assert!(
            e.message.contains("absolute") && e.message.contains("gauge"),
            "{e}"
        );
    }
}

#[test]
fn the_table_records_its_header_line() {
    let t = parse_csv(
        Path::new("x.csv"),
        "\u{feff}\n  \n\"a_s\", \"b_V\" ,c_m\r\n\r\n1,2,3\r\n\n4,\"5\",6\n\n",
    )
    .unwrap();
    assert_eq!(t.columns, vec!["a_s", "b_V", "c_m"]);
    assert_eq!(t.header_line, 3);
    assert_eq!(t.lines, vec![5, 7]);
    assert_eq!(t.rows, vec![vec![1.0, 2.0, 3.0], vec![4.0, 5.0, 6.0]]);
    let t = parse_csv(Path::new("x.csv"), "a_s\n1\n").unwrap();
    assert_eq!((t.header_line, t.lines.clone()), (1, vec![2]));
    // A header of only names, no data: its line is still known.
    let t = parse_csv(Path::new("x.csv"), "\n\na_s,b_V\n").unwrap();
    assert_eq!((t.header_line, t.rows.len()), (3, 0));
}

#[test]
fn a_broken_quote_is_placed_at_its_line_and_column() {
    let e = parse_csv(Path::new("x.csv"), "\"a_s\",\"b_V\n1,2\n").unwrap_err();
    assert_eq!((e.line, e.column.as_deref()), (Some(1), Some("#2")), "{e}");
    let e = parse_csv(Path::new("x.csv"), "\n\"a_s\",b_V\n1,\"2\"x\n").unwrap_err();
    assert_eq!((e.line, e.column.as_deref()), (Some(3), Some("b_V")), "{e}");
    // A duplicate once unquoted is a duplicate.
    let e = parse_csv(Path::new("x.csv"), "a_s,\"a_s\"\n1,2\n").unwrap_err();
    assert_eq!((e.line, e.column.as_deref()), (Some(1), Some("a_s")), "{e}");
}
