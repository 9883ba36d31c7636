//! Measured (or synthetic) bench data sets: `dataset.json` and its CSV files, as in
//! `spec/data-formats.md`.
//!
//! [`load`] reads the manifest and every file it lists, checks each one completely (units
//! in column names, monotonic time, ascending frequency, finite values, the columns each
//! test kind needs) and returns either the whole data set or the first [`DataError`], with
//! the file, the line and the column at fault. Nothing partly read is returned.
//!
//! Units: a column is named `quantity_unit`. The forms of the spec are always accepted, and a
//! few others are converted on reading (kHz, ms, mm, um, mA, bar, lpm for l/min, rad); a known
//! quantity with any other unit is an error, a column of unknown quantity is ignored.
//! Manifest pressures are absolute, like the model's ports, unless the manifest says
//! `"pressure_reference": "gauge"`, in which case 1e5 Pa (the model's default tank) is added.

use std::path::{Path, PathBuf};

use serde_json::Value;

use super::table::{read_csv, DataError, Table};

/// One point of a frequency response: spool position over commanded position.
#[allow(non_snake_case)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BodePoint {
    pub frequency_Hz: f64,
    pub gain_dB: f64,
    pub phase_deg: f64,
}

/// A measured frequency response at one command amplitude.
#[derive(Debug, Clone, PartialEq)]
pub struct FrequencyResponse {
    pub file: PathBuf,
    pub amplitude_pct: f64,
    pub points: Vec<BodePoint>,
}

/// What a time series was recorded for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SeriesKind {
    /// A stepped sine at one frequency.
    Sine,
    /// A swept sine, multisine or noise test (estimated by cross-spectrum).
    Broadband,
}

/// A uniformly sampled time series of command and spool position.
#[allow(non_snake_case)]
#[derive(Debug, Clone, PartialEq)]
pub struct TimeSeries {
    pub file: PathBuf,
    pub kind: SeriesKind,
    pub amplitude_pct: f64,
    /// The test frequency of a stepped sine.
    pub frequency_Hz: Option<f64>,
    pub time_s: Vec<f64>,
    pub u_cmd_V: Vec<f64>,
    pub x_s_m: Vec<f64>,
}

/// The abscissa of a leakage curve.
#[derive(Debug, Clone, PartialEq)]
pub enum LeakageAbscissa {
    /// Command voltage (V); quasi-static, so x_s = x_s_max u_cmd / 10 V.
    Command(Vec<f64>),
    /// Spool position (m).
    Position(Vec<f64>),
}

/// A blocked-port leakage curve.
#[derive(Debug, Clone, PartialEq)]
pub struct LeakageCurve {
    pub file: PathBuf,
    pub abscissa: LeakageAbscissa,
    /// Total flow to tank (m^3/s).
    pub q_leak_m3s: Vec<f64>,
}

impl LeakageCurve {
    /// Spool positions (m) for a valve with rated stroke `x_s_max`.
    pub fn positions(&self, x_s_max: f64) -> Vec<f64> {
        match &self.abscissa {
            LeakageAbscissa::Position(x) => x.clone(),
            LeakageAbscissa::Command(u) => u.iter().map(|u| x_s_max * u / 10.0).collect(),
        }
    }
}

/// A whole data set.
#[allow(non_snake_case)]
#[derive(Debug, Clone, PartialEq)]
pub struct Dataset {
    pub dir: PathBuf,
    pub name: String,
    pub synthetic: bool,
    /// Absolute supply and tank pressures (Pa).
    pub supply_pressure_Pa: f64,
    pub tank_pressure_Pa: f64,
    pub oil_temperature_C: Option<f64>,
    pub frequency_response: Vec<FrequencyResponse>,
    pub time_series: Vec<TimeSeries>,
    pub leakage: Vec<LeakageCurve>,
}

/// Quantities the reader knows, with the accepted units and their factor to the stored unit
/// (SI, except phase in degrees and gain in dB as the format has them).
const QUANTITIES: &[(&str, &[(&str, f64)])] = &[
    ("frequency", &[("Hz", 1.0), ("kHz", 1e3)]),
    ("gain", &[("dB", 1.0)]),
    ("phase", &[("deg", 1.0), ("rad", 57.29577951308232)]),
    ("time", &[("s", 1.0), ("ms", 1e-3)]),
    ("u_cmd", &[("V", 1.0)]),
    ("x_s", &[("m", 1.0), ("mm", 1e-3), ("um", 1e-6)]),
    ("i", &[("A", 1.0), ("mA", 1e-3)]),
    ("p_S", &[("Pa", 1.0), ("bar", 1e5)]),
    ("p_T", &[("Pa", 1.0), ("bar", 1e5)]),
    ("p_A", &[("Pa", 1.0), ("bar", 1e5)]),
    ("p_B", &[("Pa", 1.0), ("bar", 1e5)]),
    ("q_A", &[("m3s", 1.0), ("lpm", 1.0 / 60000.0)]),
    ("q_B", &[("m3s", 1.0), ("lpm", 1.0 / 60000.0)]),
    ("q_leak", &[("m3s", 1.0), ("lpm", 1.0 / 60000.0)]),
];

/// The spec's column name for a quantity (its first unit).
fn spec_name(quantity: &str) -> String {
    let (_, units) = QUANTITIES.iter().find(|(q, _)| *q == quantity).expect("known quantity");
    format!("{quantity}_{}", units[0].0)
}

/// Finds the column of `quantity` in `t` and its values in the stored unit. A column of the
/// quantity with a unit the reader does not know is an error (wrong unit), as is a missing
/// column when `required`.
fn quantity_column(t: &Table, quantity: &str, required: bool) -> Result<Option<Vec<f64>>, DataError> {
    let (_, units) = QUANTITIES.iter().find(|(q, _)| *q == quantity).expect("known quantity");
    for (j, name) in t.columns.iter().enumerate() {
        let Some(unit) = name.strip_prefix(quantity).and_then(|r| r.strip_prefix('_')) else { continue };
        // "x_s_m" also starts with "x" + "_": only a unit-shaped rest (no '_') counts.
        if unit.contains('_') && !units.iter().any(|(u, _)| *u == unit) {
            continue;
        }
        return match units.iter().find(|(u, _)| *u == unit) {
            Some((_, factor)) => Ok(Some(t.rows.iter().map(|r| r[j] * factor).collect())),
            None => {
                let accepted: Vec<String> = units.iter().map(|(u, _)| format!("{quantity}_{u}")).collect();
                Err(DataError::new(&t.file, Some(1), Some(name), format!("unit '{unit}' is not accepted for {quantity} (use {})", accepted.join(" or "))))
            }
        };
    }
    if required {
        let header_line = t.lines.first().map(|l| l.saturating_sub(1)).unwrap_or(1).max(1);
        Err(DataError::new(&t.file, Some(header_line), Some(&spec_name(quantity)), "missing column"))
    } else {
        Ok(None)
    }
}

fn column_index(t: &Table, quantity: &str) -> usize {
    t.columns.iter().position(|c| c.strip_prefix(quantity).is_some_and(|r| r.starts_with('_') && !r[1..].contains('_'))).unwrap_or(0)
}

fn need_rows(t: &Table, n: usize) -> Result<(), DataError> {
    if t.rows.len() < n {
        return Err(DataError::new(&t.file, None, None, format!("{} data rows; at least {n} needed", t.rows.len())));
    }
    Ok(())
}

/// Reads a frequency-response file `frequency_Hz,gain_dB,phase_deg`.
pub fn read_frequency_response(path: &Path, amplitude_pct: f64) -> Result<FrequencyResponse, DataError> {
    let t = read_csv(path)?;
    let f = quantity_column(&t, "frequency", true)?.unwrap_or_default();
    let g = quantity_column(&t, "gain", true)?.unwrap_or_default();
    let p = quantity_column(&t, "phase", true)?.unwrap_or_default();
    need_rows(&t, 1)?;
    let jf = column_index(&t, "frequency");
    for (k, &fk) in f.iter().enumerate() {
        if fk <= 0.0 {
            return Err(t.error_at(k, jf, format!("frequency {fk} must be positive")));
        }
    }
    t.check_increasing(jf)?;
    let points = (0..f.len()).map(|k| BodePoint { frequency_Hz: f[k], gain_dB: g[k], phase_deg: p[k] }).collect();
    Ok(FrequencyResponse { file: path.to_path_buf(), amplitude_pct, points })
}

/// Reads a time series `time_s,u_cmd_V,x_s_m[,...]`, uniformly sampled.
pub fn read_time_series(path: &Path, kind: SeriesKind, amplitude_pct: f64, frequency_hz: Option<f64>) -> Result<TimeSeries, DataError> {
    let t = read_csv(path)?;
    let time = quantity_column(&t, "time", true)?.unwrap_or_default();
    let u = quantity_column(&t, "u_cmd", true)?.unwrap_or_default();
    let x = quantity_column(&t, "x_s", true)?.unwrap_or_default();
    for q in ["i", "p_S", "p_T", "p_A", "p_B", "q_A", "q_B"] {
        quantity_column(&t, q, false)?; // optional, but a wrong unit is still an error
    }
    need_rows(&t, 8)?;
    let jt = column_index(&t, "time");
    t.check_increasing(jt)?;
    let dt = (time[time.len() - 1] - time[0]) / (time.len() - 1) as f64;
    for k in 1..time.len() {
        let d = time[k] - time[k - 1];
        if (d - dt).abs() > 1e-3 * dt {
            return Err(t.error_at(k, jt, format!("not uniformly sampled: step {d:e} s where the mean step is {dt:e} s")));
        }
    }
    Ok(TimeSeries { file: path.to_path_buf(), kind, amplitude_pct, frequency_Hz: frequency_hz, time_s: time, u_cmd_V: u, x_s_m: x })
}

/// Reads a leakage curve `u_cmd_V,q_leak_m3s` or `x_s_m,q_leak_m3s`, abscissa ascending.
pub fn read_leakage(path: &Path) -> Result<LeakageCurve, DataError> {
    let t = read_csv(path)?;
    let q = quantity_column(&t, "q_leak", true)?.unwrap_or_default();
    let (abscissa, j) = match (quantity_column(&t, "u_cmd", false)?, quantity_column(&t, "x_s", false)?) {
        (Some(u), _) => (LeakageAbscissa::Command(u), column_index(&t, "u_cmd")),
        (None, Some(x)) => (LeakageAbscissa::Position(x), column_index(&t, "x_s")),
        (None, None) => {
            return Err(DataError::new(&t.file, Some(1), Some("u_cmd_V"), "missing column (a leakage curve needs u_cmd_V or x_s_m)"))
        }
    };
    need_rows(&t, 3)?;
    t.check_increasing(j)?;
    let jq = column_index(&t, "q_leak");
    for (k, &qk) in q.iter().enumerate() {
        if qk < 0.0 {
            return Err(t.error_at(k, jq, format!("leakage {qk} must not be negative")));
        }
    }
    Ok(LeakageCurve { file: path.to_path_buf(), abscissa, q_leak_m3s: q })
}

/// A manifest error at the key path `key`; the line is where `needle` first appears.
fn manifest_error(path: &Path, text: &str, key: &str, needle: &str, message: impl Into<String>) -> DataError {
    let line = text.lines().position(|l| l.contains(needle)).map(|i| i + 1);
    DataError::new(path, line, Some(key), message)
}

/// Loads and checks a data set from its folder (or its `dataset.json`).
pub fn load(dir_or_manifest: &Path) -> Result<Dataset, DataError> {
    let manifest = if dir_or_manifest.is_dir() { dir_or_manifest.join("dataset.json") } else { dir_or_manifest.to_path_buf() };
    let dir = manifest.parent().map(Path::to_path_buf).unwrap_or_default();
    let text = std::fs::read_to_string(&manifest).map_err(|e| DataError::new(&manifest, None, None, format!("cannot read: {e}")))?;
    let root: Value = serde_json::from_str(&text)
        .map_err(|e| DataError::new(&manifest, Some(e.line()), Some(&format!("{} (character)", e.column())), format!("invalid JSON: {e}")))?;
    let err = |key: &str, needle: &str, msg: String| manifest_error(&manifest, &text, key, needle, msg);
    let obj = root.as_object().ok_or_else(|| err("(top level)", "{", "the manifest must be a JSON object".into()))?;

    let num = |v: &Value, key: &str, needle: &str| -> Result<f64, DataError> {
        v.as_f64().filter(|x| x.is_finite()).ok_or_else(|| err(key, needle, format!("must be a number, found {v}")))
    };
    let top_num = |key: &str, required: bool| -> Result<Option<f64>, DataError> {
        match obj.get(key) {
            None if required => Err(err(key, "{", "missing key".into())),
            None | Some(Value::Null) => Ok(None),
            Some(v) => num(v, key, &format!("\"{key}\"")).map(Some),
        }
    };
    let name = match obj.get("name") {
        Some(Value::String(s)) => s.clone(),
        None => String::new(),
        Some(v) => return Err(err("name", "\"name\"", format!("must be a string, found {v}"))),
    };
    let synthetic = match obj.get("synthetic") {
        Some(Value::Bool(b)) => *b,
        None => false,
        Some(v) => return Err(err("synthetic", "\"synthetic\"", format!("must be true or false, found {v}"))),
    };
    let offset = match obj.get("pressure_reference").and_then(Value::as_str) {
        None | Some("absolute") => 0.0,
        Some("gauge") => 1e5,
        Some(o) => return Err(err("pressure_reference", "\"pressure_reference\"", format!("'{o}' is not absolute or gauge"))),
    };
    let p_s = top_num("supply_pressure_Pa", true)?.unwrap_or_default() + offset;
    let p_t = top_num("tank_pressure_Pa", false)?.map(|p| p + offset).unwrap_or(1e5);
    if !(p_s > p_t && p_t >= 0.0) {
        return Err(err("supply_pressure_Pa", "\"supply_pressure_Pa\"", format!("supply {p_s} Pa must exceed tank {p_t} Pa (absolute)")));
    }
    let oil = top_num("oil_temperature_C", false)?;

    // The entries of one list, each an object with a "file" that exists.
    let entries = |key: &str| -> Result<Vec<(String, PathBuf, &serde_json::Map<String, Value>)>, DataError> {
        let list = match obj.get(key) {
            None | Some(Value::Null) => return Ok(vec![]),
            Some(Value::Array(a)) => a,
            Some(v) => return Err(err(key, &format!("\"{key}\""), format!("must be a list, found {v}"))),
        };
        let mut out = vec![];
        for (i, e) in list.iter().enumerate() {
            let at = format!("{key}[{i}]");
            let o = e.as_object().ok_or_else(|| err(&at, &format!("\"{key}\""), "must be an object".into()))?;
            let file = o.get("file").and_then(Value::as_str).ok_or_else(|| err(&format!("{at}.file"), &format!("\"{key}\""), "missing file name".into()))?;
            let path = dir.join(file);
            if !path.is_file() {
                return Err(err(&format!("{at}.file"), &format!("\"{file}\""), format!("file {} does not exist", path.display())));
            }
            out.push((at, path, o));
        }
        Ok(out)
    };
    let field = |o: &serde_json::Map<String, Value>, at: &str, path: &Path, key: &str| -> Result<Option<f64>, DataError> {
        let needle = format!("\"{}\"", path.file_name().unwrap_or_default().to_string_lossy());
        match o.get(key) {
            None => Ok(None),
            Some(v) => num(v, &format!("{at}.{key}"), &needle).map(Some),
        }
    };
    let amplitude = |o, at: &str, path: &Path| -> Result<f64, DataError> {
        let a = field(o, at, path, "amplitude_pct")?;
        let needle = format!("\"{}\"", path.file_name().unwrap_or_default().to_string_lossy());
        match a {
            Some(a) if a > 0.0 && a <= 100.0 => Ok(a),
            Some(a) => Err(err(&format!("{at}.amplitude_pct"), &needle, format!("{a} is not in (0, 100]"))),
            None => Err(err(&format!("{at}.amplitude_pct"), &needle, "missing key".into())),
        }
    };

    let mut frequency_response = vec![];
    for (at, path, o) in entries("frequency_response")? {
        let a = amplitude(o, &at, &path)?;
        frequency_response.push(read_frequency_response(&path, a)?);
    }
    let mut time_series = vec![];
    for (at, path, o) in entries("time_series")? {
        let needle = format!("\"{}\"", path.file_name().unwrap_or_default().to_string_lossy());
        let kind = match o.get("kind").and_then(Value::as_str) {
            Some("sine") => SeriesKind::Sine,
            Some("sweep" | "chirp" | "multisine" | "noise" | "broadband") => SeriesKind::Broadband,
            other => {
                return Err(err(&format!("{at}.kind"), &needle, format!("{other:?} is not one of sine, sweep, chirp, multisine, noise, broadband")))
            }
        };
        let a = amplitude(o, &at, &path)?;
        let f = field(o, &at, &path, "frequency_Hz")?;
        if kind == SeriesKind::Sine && !f.is_some_and(|f| f > 0.0) {
            return Err(err(&format!("{at}.frequency_Hz"), &needle, "a sine test needs a positive frequency_Hz".into()));
        }
        time_series.push(read_time_series(&path, kind, a, f)?);
    }
    let mut leakage = vec![];
    for (at, path, o) in entries("leakage")? {
        let needle = format!("\"{}\"", path.file_name().unwrap_or_default().to_string_lossy());
        match o.get("ports").and_then(Value::as_str) {
            None | Some("blocked") => {}
            Some(p) => return Err(err(&format!("{at}.ports"), &needle, format!("'{p}': only blocked-port leakage is supported"))),
        }
        leakage.push(read_leakage(&path)?);
    }
    Ok(Dataset {
        dir,
        name,
        synthetic,
        supply_pressure_Pa: p_s,
        tank_pressure_Pa: p_t,
        oil_temperature_C: oil,
        frequency_response,
        time_series,
        leakage,
    })
}
