//! Measured (or synthetic) bench data sets: `dataset.json` and its CSV files, as in
//! `spec/data-formats.md`.
//!
//! [`load`] reads the manifest and every file it lists, checks each one completely (units
//! in column names, monotonic time, ascending frequency, finite values, the columns each
//! test kind needs) and returns either the whole data set or the first [`DataError`], with
//! the file, the line and the column at fault. Nothing partly read is returned. A UTF-8
//! byte-order mark at the start of the manifest or of a CSV file is ignored, as are CRLF
//! line ends and blank lines (see [`crate::table`] for the CSV details).
//!
//! Units: a column is named `quantity_unit`. The forms of the spec are always accepted, and a
//! few others are converted on reading (kHz, ms, mm, um, mA, bar, lpm for l/min, rad). Only a
//! suffix that is a unit of the quantity's kind makes a column a candidate for it: `x_s_in`
//! (a length in inches, not converted) or `q_leak_gpm` is an error at the header, while
//! `x_s_rel`, `x_s_max_m` or `i_in` (no unit of that kind after the quantity) are other
//! columns and are ignored, like any column of unknown quantity. The first candidate column
//! of a quantity is the one read.
//!
//! Time series must be uniformly sampled: with `t_0` and `dt` the least-squares line through
//! the points `(k, t_k)`, every sample must satisfy `|t_k - (t_0 + k dt)| <= 0.01 dt`, which
//! accepts the rounding of time stamps stored as float32. If that line does not fit, the
//! line followed by most samples is sought (median step and offset, then least squares on
//! the samples within 1 % of it); the file is rejected at the first sample more than 1 % of
//! a step off that grid. The error names the first step between two samples that differs
//! from the grid's step by more than 2 % (which two samples within 1 % of the grid cannot
//! make), so a missing sample is reported at the first sample after it, wherever it is in
//! the file; only a drift with no such step is reported at the first sample off the grid.
//!
//! Magnitudes: every value read must be physically possible for a servovalve bench (see
//! [`limit`]: e.g. at most 1e5 Hz, 1 m of spool travel, 1 m^3/s of flow, the model's
//! declared pressure range); a larger one is an error at its file, line and column that
//! names the limit. This also catches a value that overflows on unit conversion, and keeps
//! every later computation (the leakage fit, the sine tests) finite and bounded.
//!
//! Files: the manifest and every file it names are read only if they are regular files
//! (a FIFO or a device is refused, it could block the reader), and the names in the
//! manifest must stay inside the data-set folder: absolute paths, `..` and symbolic links
//! that lead out of it are errors (see [`crate::files`]). A key given twice in one JSON
//! object is an error. An error repeats at most a few dozen characters of a file's content.
//!
//! Leakage curves may be given with the abscissa strictly ascending or strictly descending;
//! a descending curve is reversed on reading, so [`LeakageCurve`] is always ascending.
//!
//! Pressures: the model's ports are absolute. `"pressure_reference"`, when present, must be
//! the string `"absolute"` or `"gauge"` (anything else, a non-string or `null` included, is
//! an error at that key); with `"gauge"`, 1e5 Pa (the model's default tank, the start value
//! of `p_T` in modelDescription.xml, which is what the code uses) is added to the
//! supply and tank pressures. When it is absent, the pressures are absolute, except that a
//! `tank_pressure_Pa` below 0.5e5 Pa (as the spec's own example, `0.0`, which would be a
//! vacuum) is taken as gauge: 1e5 Pa is added to both and the assumption is recorded in
//! [`Dataset::warnings`] for the report. Without `tank_pressure_Pa` the tank is 1e5 Pa
//! absolute and the supply pressure is taken as absolute.

use std::path::{Path, PathBuf};

use serde_json::Value;

use crate::defaults;
use crate::files::{self, shown};
use crate::table::{format_value, numbered_lines, read_csv, DataError, Table};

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
    /// The supply pressure of this response (Pa, absolute) when the manifest entry gives
    /// its own `supply_pressure_Pa` (in the manifest's pressure reference), a test at
    /// another supply than the data set's (an extension of `data-formats.md`: entrained air
    /// shows by how the response changes with pressure); None: the data set's.
    pub supply_pressure_Pa: Option<f64>,
}

impl FrequencyResponse {
    /// This response's supply pressure (Pa, absolute) in data set `ds`.
    #[allow(non_snake_case)]
    pub fn supply_Pa(&self, ds: &Dataset) -> f64 {
        self.supply_pressure_Pa.unwrap_or(ds.supply_pressure_Pa)
    }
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
            LeakageAbscissa::Command(u) => u
                .iter()
                .map(|u| x_s_max * u / defaults::U_FULL_SCALE)
                .collect(),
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
    /// What the reader assumed where the manifest left it open (e.g. gauge pressures); the
    /// report must print these.
    pub warnings: Vec<String>,
}

/// A quantity the reader knows: the units it accepts with their factor to the stored unit
/// (SI, except phase in degrees and gain in dB as the format has them), and other units of
/// the same kind that it recognises but does not convert (a column in one of those is an
/// error, not an extra column).
struct Quantity {
    name: &'static str,
    accepted: &'static [(&'static str, f64)],
    other: &'static [&'static str],
    /// The largest magnitude that is physically possible, in the stored unit.
    limit: fn() -> f64,
}

/// The largest magnitude of a quantity (in its stored unit: Hz, dB, deg, s, V, m, A, Pa,
/// m^3/s) that the reader accepts, or None for an unknown quantity. Generous bounds of what
/// a servovalve bench can show, so that a larger value is a unit or file error:
/// frequency 1e5 Hz, gain 400 dB, phase 1e6 deg, time 1e10 s, command 1000 V, spool
/// position 1 m, current 1000 A, flow 1 m^3/s, and for the pressures the model's declared
/// maximum of p_S (modelDescription.xml).
pub fn limit(quantity_name: &str) -> Option<f64> {
    QUANTITIES
        .iter()
        .find(|q| q.name == quantity_name)
        .map(|q| (q.limit)())
}

const FREQUENCY_LIMIT_HZ: f64 = 1e5;

/// Most entries of one manifest list (`frequency_response`, `time_series`, `leakage`): a
/// bench data set has a few amplitudes and supplies; every entry is measured again on the
/// model by `compare` and `diagnose`, so 10,000 of them would be days of computing.
pub const MAX_ENTRIES: usize = 100;
/// Most frequency-response points of one data set, over all its responses: each point is a
/// sine test of the model for every candidate of the diagnosis (as `bode --points`' limit).
pub const MAX_RESPONSE_POINTS: usize = 10_000;

fn pressure_limit() -> f64 {
    defaults::declared_max("p_S")
}

const FREQUENCY_OTHER: &[&str] = &["mHz", "MHz", "GHz", "rpm", "rad_s", "rads", "cps"];
const GAIN_OTHER: &[&str] = &["Np", "B", "abs", "lin", "ratio", "1"];
const ANGLE_OTHER: &[&str] = &[
    "grad", "gon", "mrad", "urad", "turn", "rev", "cyc", "cycle", "arcmin", "arcsec",
];
const TIME_OTHER: &[&str] = &["us", "ns", "ks", "min", "h", "hr", "d"];
const VOLTAGE_OTHER: &[&str] = &["uV", "mV", "kV"];
const LENGTH_OTHER: &[&str] = &[
    "nm", "pm", "cm", "dm", "km", "in", "inch", "mil", "thou", "ft", "yd",
];
const CURRENT_OTHER: &[&str] = &["nA", "uA", "kA"];
const PRESSURE_OTHER: &[&str] = &[
    "mPa", "hPa", "kPa", "MPa", "GPa", "mbar", "kbar", "bara", "barg", "psi", "psia", "psig",
    "ksi", "atm", "at", "Torr", "torr", "mmHg", "inHg",
];
const FLOW_OTHER: &[&str] = &[
    "m3_s", "m3h", "m3_h", "m3min", "lps", "l_s", "L_s", "l_min", "L_min", "Lpm", "LPM", "lph",
    "l_h", "ccs", "cc_s", "ccm", "cc_min", "cm3s", "cm3_s", "cm3_min", "mls", "ml_s", "ml_min",
    "gpm", "GPM", "gps", "cfm", "cis", "in3s", "in3_s",
];

const PRESSURE: &[(&str, f64)] = &[("Pa", 1.0), ("bar", 1e5)];
const FLOW: &[(&str, f64)] = &[("m3s", 1.0), ("lpm", 1.0 / 60000.0)];

const QUANTITIES: &[Quantity] = &[
    Quantity {
        name: "frequency",
        accepted: &[("Hz", 1.0), ("kHz", 1e3)],
        other: FREQUENCY_OTHER,
        limit: || FREQUENCY_LIMIT_HZ,
    },
    Quantity {
        name: "gain",
        accepted: &[("dB", 1.0)],
        other: GAIN_OTHER,
        limit: || 400.0,
    },
    Quantity {
        name: "phase",
        accepted: &[("deg", 1.0), ("rad", 57.29577951308232)],
        other: ANGLE_OTHER,
        limit: || 1e6,
    },
    Quantity {
        name: "time",
        accepted: &[("s", 1.0), ("ms", 1e-3)],
        other: TIME_OTHER,
        limit: || 1e10,
    },
    Quantity {
        name: "u_cmd",
        accepted: &[("V", 1.0)],
        other: VOLTAGE_OTHER,
        limit: || 1e3,
    },
    Quantity {
        name: "x_s",
        accepted: &[("m", 1.0), ("mm", 1e-3), ("um", 1e-6)],
        other: LENGTH_OTHER,
        limit: || 1.0,
    },
    Quantity {
        name: "i",
        accepted: &[("A", 1.0), ("mA", 1e-3)],
        other: CURRENT_OTHER,
        limit: || 1e3,
    },
    Quantity {
        name: "p_S",
        accepted: PRESSURE,
        other: PRESSURE_OTHER,
        limit: pressure_limit,
    },
    Quantity {
        name: "p_T",
        accepted: PRESSURE,
        other: PRESSURE_OTHER,
        limit: pressure_limit,
    },
    Quantity {
        name: "p_A",
        accepted: PRESSURE,
        other: PRESSURE_OTHER,
        limit: pressure_limit,
    },
    Quantity {
        name: "p_B",
        accepted: PRESSURE,
        other: PRESSURE_OTHER,
        limit: pressure_limit,
    },
    Quantity {
        name: "q_A",
        accepted: FLOW,
        other: FLOW_OTHER,
        limit: || 1.0,
    },
    Quantity {
        name: "q_B",
        accepted: FLOW,
        other: FLOW_OTHER,
        limit: || 1.0,
    },
    Quantity {
        name: "q_leak",
        accepted: FLOW,
        other: FLOW_OTHER,
        limit: || 1.0,
    },
];

fn quantity(name: &str) -> &'static Quantity {
    QUANTITIES
        .iter()
        .find(|q| q.name == name)
        .expect("known quantity")
}

/// The spec's column name for a quantity (its first unit).
fn spec_name(q: &Quantity) -> String {
    format!("{}_{}", q.name, q.accepted[0].0)
}

/// Finds the column of `quantity` in `t`: its index and its values in the stored unit. Only a
/// column whose suffix is a unit of the quantity's kind is a candidate (see the module docs);
/// the first candidate in a unit the reader does not convert is an error (wrong unit), as is
/// a missing column when `required`.
fn quantity_column(
    t: &Table,
    quantity_name: &str,
    required: bool,
) -> Result<Option<(usize, Vec<f64>)>, DataError> {
    let q = quantity(quantity_name);
    for (j, name) in t.columns.iter().enumerate() {
        let Some(unit) = name.strip_prefix(q.name).and_then(|r| r.strip_prefix('_')) else {
            continue;
        };
        if let Some((_, factor)) = q.accepted.iter().find(|(u, _)| *u == unit) {
            let values: Vec<f64> = t.rows.iter().map(|r| r[j] * factor).collect();
            let lim = (q.limit)();
            if let Some(k) = values.iter().position(|v| v.is_nan() || v.abs() > lim) {
                return Err(t.error_at(
                    k,
                    j,
                    format!(
                        "{} {unit} is beyond the physical limit |{}| <= {lim:e} {} (a unit or file error?)",
                        format_value(t.rows[k][j]),
                        q.name,
                        q.accepted[0].0
                    ),
                ));
            }
            return Ok(Some((j, values)));
        }
        if q.other.contains(&unit) {
            let accepted: Vec<String> = q
                .accepted
                .iter()
                .map(|(u, _)| format!("{}_{u}", q.name))
                .collect();
            return Err(DataError::new(
                &t.file,
                Some(t.header_line),
                Some(&shown(name)),
                format!(
                    "unit '{unit}' is not accepted for {} (use {})",
                    q.name,
                    accepted.join(" or ")
                ),
            ));
        }
        // Not a unit of this quantity: another column (e.g. x_s_rel), ignored.
    }
    if required {
        Err(DataError::new(
            &t.file,
            Some(t.header_line),
            Some(&spec_name(q)),
            "missing column",
        ))
    } else {
        Ok(None)
    }
}

/// A required column: its index and values.
fn required_column(t: &Table, quantity_name: &str) -> Result<(usize, Vec<f64>), DataError> {
    Ok(quantity_column(t, quantity_name, true)?.expect("a required column is there or an error"))
}

fn need_rows(t: &Table, n: usize) -> Result<(), DataError> {
    if t.rows.len() < n {
        return Err(DataError::new(
            &t.file,
            None,
            None,
            format!("{} data rows; at least {n} needed", t.rows.len()),
        ));
    }
    Ok(())
}

/// Reads a frequency-response file `frequency_Hz,gain_dB,phase_deg`.
pub fn read_frequency_response(
    path: &Path,
    amplitude_pct: f64,
) -> Result<FrequencyResponse, DataError> {
    let t = read_csv(path)?;
    let (jf, f) = required_column(&t, "frequency")?;
    let (_, g) = required_column(&t, "gain")?;
    let (_, p) = required_column(&t, "phase")?;
    need_rows(&t, 1)?;
    for (k, &fk) in f.iter().enumerate() {
        if fk <= 0.0 {
            return Err(t.error_at(k, jf, format!("frequency {fk} must be positive")));
        }
    }
    t.check_increasing(jf)?;
    let points = (0..f.len())
        .map(|k| BodePoint {
            frequency_Hz: f[k],
            gain_dB: g[k],
            phase_deg: p[k],
        })
        .collect();
    Ok(FrequencyResponse {
        file: path.to_path_buf(),
        amplitude_pct,
        points,
        supply_pressure_Pa: None,
    })
}

/// Least-squares line `t_k = t0 + k dt` through the samples `ks` of `time` (at least two
/// distinct indices); returns `(t0, dt)`. Centred sums, so large time offsets cost nothing.
fn grid_fit(time: &[f64], ks: &[usize]) -> (f64, f64) {
    let n = ks.len() as f64;
    let k_mean = ks.iter().map(|&k| k as f64).sum::<f64>() / n;
    let base = time[ks[0]];
    let t_mean = base + ks.iter().map(|&k| time[k] - base).sum::<f64>() / n;
    let (mut sxy, mut sxx) = (0.0, 0.0);
    for &k in ks {
        let dk = k as f64 - k_mean;
        sxy += dk * (time[k] - t_mean);
        sxx += dk * dk;
    }
    let dt = sxy / sxx;
    (t_mean - dt * k_mean, dt)
}

/// Relative tolerance of a time stamp off the uniform grid, in steps.
const GRID_TOLERANCE: f64 = 0.01;

/// Checks uniform sampling of the (strictly increasing) times `time` of column `jt`; see
/// the module docs for the rule.
fn check_uniform(t: &Table, jt: usize, time: &[f64]) -> Result<(), DataError> {
    let n = time.len();
    let off = |(t0, dt): (f64, f64), k: usize| time[k] - (t0 + k as f64 * dt);
    let first_bad =
        |line: (f64, f64)| (0..n).find(|&k| off(line, k).abs() > GRID_TOLERANCE * line.1);
    let all: Vec<usize> = (0..n).collect();
    let mut line = grid_fit(time, &all);
    if first_bad(line).is_none() {
        return Ok(());
    }
    // The least-squares line is pulled by the faulty samples: find the grid most samples
    // follow (median step and offset), then refine it on the samples close to it.
    let lower_median = |mut v: Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v[(v.len() - 1) / 2]
    };
    let dt = lower_median((1..n).map(|k| time[k] - time[k - 1]).collect());
    let t0 = lower_median((0..n).map(|k| time[k] - k as f64 * dt).collect());
    line = (t0, dt);
    let mut inliers: Vec<usize> = vec![];
    for _ in 0..20 {
        let next: Vec<usize> = (0..n)
            .filter(|&k| off(line, k).abs() <= GRID_TOLERANCE * line.1)
            .collect();
        if next == inliers || next.len() < 2 {
            break;
        }
        line = grid_fit(time, &next);
        inliers = next;
    }
    let dt = line.1;
    let jump = (1..n).find(|&k| ((time[k] - time[k - 1]) - dt).abs() > 2.0 * GRID_TOLERANCE * dt);
    match (first_bad(line), jump) {
        (None, _) => Ok(()),
        (Some(_), Some(k)) => Err(t.error_at(
            k,
            jt,
            format!(
                "not uniformly sampled: the step from t = {} s (line {}) to t = {} s is {:.3} times the sampling step {dt:.6e} s (a missing, extra or shifted sample); every sample must lie within 1 % of a step of the uniform grid t_0 + k dt",
                time[k - 1],
                t.lines.get(k - 1).copied().unwrap_or(0),
                time[k],
                (time[k] - time[k - 1]) / dt
            ),
        )),
        (Some(k), None) => {
            let (d, dt) = (off(line, k), line.1);
            Err(t.error_at(
                k,
                jt,
                format!(
                    "not uniformly sampled: t = {} s is {d:+.3e} s ({:+.1} % of the step {dt:.6e} s) off the uniform grid t_0 + k dt; at most 1 % is allowed",
                    time[k],
                    100.0 * d / dt
                ),
            ))
        }
    }
}

/// Reads a time series `time_s,u_cmd_V,x_s_m[,...]`, uniformly sampled (see the module docs).
pub fn read_time_series(
    path: &Path,
    kind: SeriesKind,
    amplitude_pct: f64,
    frequency_hz: Option<f64>,
) -> Result<TimeSeries, DataError> {
    let t = read_csv(path)?;
    let (jt, time) = required_column(&t, "time")?;
    let (_, u) = required_column(&t, "u_cmd")?;
    let (_, x) = required_column(&t, "x_s")?;
    for q in ["i", "p_S", "p_T", "p_A", "p_B", "q_A", "q_B"] {
        quantity_column(&t, q, false)?; // optional, but a wrong unit is still an error
    }
    need_rows(&t, 8)?;
    t.check_increasing(jt)?;
    check_uniform(&t, jt, &time)?;
    Ok(TimeSeries {
        file: path.to_path_buf(),
        kind,
        amplitude_pct,
        frequency_Hz: frequency_hz,
        time_s: time,
        u_cmd_V: u,
        x_s_m: x,
    })
}

/// Fewest distinct abscissa values of one sweep of a leakage curve.
const MIN_SWEEP_POINTS: usize = 3;

/// The order of a leakage curve's rows: one quasi-static sweep, or several in the same
/// direction one after the other (a bench repeating its sweep), each monotonic in the
/// direction of the first change, with a value held over consecutive rows allowed (a
/// setting sampled several times). Rows with equal abscissa are the curve's repeats, from
/// which the fit takes its noise. A step against the direction starts the next sweep; each
/// sweep needs [`MIN_SWEEP_POINTS`] distinct values, so a scrambled column, or a sweep up
/// and back down (whose two branches differ by the valve's hysteresis, which must not pass
/// for noise), is refused at the row where the short sweep turns.
fn check_leakage_sweeps(t: &Table, col: usize) -> Result<(), DataError> {
    let x: Vec<f64> = t.rows.iter().map(|r| r[col]).collect();
    let Some(first_change) = x.windows(2).position(|w| w[1] != w[0]) else {
        return Err(t.error_at(
            0,
            col,
            "a leakage curve needs a sweep over the stroke; every row has the same value",
        ));
    };
    let descending = x[first_change + 1] < x[first_change];
    let forward = |a: f64, b: f64| if descending { b < a } else { b > a };
    let (mut distinct, mut start) = (1usize, 0usize);
    for k in 1..x.len() {
        let (a, b) = (x[k - 1], x[k]);
        if b == a {
            continue;
        }
        if forward(a, b) {
            distinct += 1;
            continue;
        }
        if distinct < MIN_SWEEP_POINTS {
            return Err(short_sweep(t, col, k, start, distinct, descending));
        }
        distinct = 1;
        start = k;
    }
    if distinct < MIN_SWEEP_POINTS {
        return Err(short_sweep(
            t,
            col,
            x.len() - 1,
            start,
            distinct,
            descending,
        ));
    }
    Ok(())
}

fn short_sweep(
    t: &Table,
    col: usize,
    row: usize,
    start: usize,
    distinct: usize,
    descending: bool,
) -> DataError {
    let dir = if descending { "decrease" } else { "increase" };
    t.error_at(
        row,
        col,
        format!(
            "the values must {dir} over each sweep (the direction of the first change), with at least \
             {MIN_SWEEP_POINTS} distinct values per sweep; the sweep from line {} has {distinct}. \
             Several sweeps in the same direction may follow each other (their equal values are repeats); \
             a sweep up and back down is refused: its branches differ by the valve's hysteresis, which \
             would pass for noise (give each direction as a leakage file of its own)",
            t.lines.get(start).copied().unwrap_or(0)
        ),
    )
}

/// Reads a leakage curve `u_cmd_V,q_leak_m3s` or `x_s_m,q_leak_m3s`: one sweep, or several
/// in the same direction (see [`check_leakage_sweeps`]); the curve returned is sorted ascending,
/// repeats (equal abscissa) in file order.
pub fn read_leakage(path: &Path) -> Result<LeakageCurve, DataError> {
    let t = read_csv(path)?;
    let (jq, mut q) = required_column(&t, "q_leak")?;
    let (abscissa, j) = match (
        quantity_column(&t, "u_cmd", false)?,
        quantity_column(&t, "x_s", false)?,
    ) {
        (Some((j, u)), _) => (LeakageAbscissa::Command(u), j),
        (None, Some((j, x))) => (LeakageAbscissa::Position(x), j),
        (None, None) => {
            return Err(DataError::new(
                &t.file,
                Some(t.header_line),
                Some("u_cmd_V"),
                "missing column (a leakage curve needs u_cmd_V or x_s_m)",
            ))
        }
    };
    need_rows(&t, 3)?;
    check_leakage_sweeps(&t, j)?;
    for (k, &qk) in q.iter().enumerate() {
        if qk < 0.0 {
            return Err(t.error_at(k, jq, format!("leakage {qk} must not be negative")));
        }
    }
    let mut abscissa = abscissa;
    let v = match &mut abscissa {
        LeakageAbscissa::Command(v) | LeakageAbscissa::Position(v) => v,
    };
    // Ascending, ties (repeats) in file order: a stable sort of the pairs (one ascending
    // sweep stays as given, one descending sweep is reversed).
    let mut idx: Vec<usize> = (0..v.len()).collect();
    idx.sort_by(|&a, &b| v[a].total_cmp(&v[b]));
    *v = idx.iter().map(|&k| v[k]).collect();
    q = idx.iter().map(|&k| q[k]).collect();
    Ok(LeakageCurve {
        file: path.to_path_buf(),
        abscissa,
        q_leak_m3s: q,
    })
}

/// A manifest error at the key path `key`; the line is where `needle` first appears.
fn manifest_error(
    path: &Path,
    text: &str,
    key: &str,
    needle: &str,
    message: impl Into<String>,
) -> DataError {
    let line = numbered_lines(text)
        .find(|(_, l)| l.contains(needle))
        .map(|(n, _)| n);
    DataError::new(path, line, Some(key), message)
}

/// One entry of a manifest list: where it is (`list[i]`), its file, its object.
type Entry<'a> = (String, PathBuf, &'a serde_json::Map<String, Value>);

/// Loads and checks a data set from its folder (or its `dataset.json`).
pub fn load(dir_or_manifest: &Path) -> Result<Dataset, DataError> {
    let manifest = if dir_or_manifest.is_dir() {
        dir_or_manifest.join("dataset.json")
    } else {
        dir_or_manifest.to_path_buf()
    };
    let dir = manifest.parent().map(Path::to_path_buf).unwrap_or_default();
    let text = files::read_text(&manifest, files::MAX_JSON_BYTES)
        .map_err(|e| DataError::new(&manifest, None, None, e.message))?;
    // serde_json counts lines at LF only: CR-only line ends become LF so that its line
    // numbers are the editor's (CRLF stays, a CR before LF is whitespace).
    let text = if text.contains('\r') {
        numbered_lines(&text)
            .map(|(_, l)| l)
            .collect::<Vec<_>>()
            .join("\n")
    } else {
        text
    };
    // A byte-order mark is not JSON; editors hide it, so columns are counted without it.
    let body = text.strip_prefix('\u{feff}').unwrap_or(&text);
    let root: Value = files::parse_json(body).map_err(|e| {
        DataError::new(
            &manifest,
            Some(e.line()),
            Some(&format!("{} (character)", e.column())),
            format!("invalid JSON: {e}"),
        )
    })?;
    let err =
        |key: &str, needle: &str, msg: String| manifest_error(&manifest, &text, key, needle, msg);
    let obj = root.as_object().ok_or_else(|| {
        err(
            "(top level)",
            "{",
            "the manifest must be a JSON object".into(),
        )
    })?;

    let num = |v: &Value, key: &str, needle: &str| -> Result<f64, DataError> {
        v.as_f64().filter(|x| x.is_finite()).ok_or_else(|| {
            err(
                key,
                needle,
                format!("must be a number, found {}", shown(&v.to_string())),
            )
        })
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
        Some(v) => {
            return Err(err(
                "name",
                "\"name\"",
                format!("must be a string, found {}", shown(&v.to_string())),
            ))
        }
    };
    let synthetic = match obj.get("synthetic") {
        Some(Value::Bool(b)) => *b,
        None => false,
        Some(v) => {
            return Err(err(
                "synthetic",
                "\"synthetic\"",
                format!("must be true or false, found {}", shown(&v.to_string())),
            ))
        }
    };
    let reference = match obj.get("pressure_reference") {
        None => None,
        Some(Value::String(r)) if r == "absolute" => Some(0.0),
        Some(Value::String(r)) if r == "gauge" => Some(defaults::tank_pressure_Pa()),
        Some(v) => {
            return Err(err(
                "pressure_reference",
                "\"pressure_reference\"",
                format!(
                    "must be \"absolute\" or \"gauge\", found {}",
                    shown(&v.to_string())
                ),
            ))
        }
    };
    let supply_given = top_num("supply_pressure_Pa", true)?.unwrap_or_default();
    let tank_given = top_num("tank_pressure_Pa", false)?;
    let mut warnings = vec![];
    let p_max = pressure_limit();
    for (key, v) in [
        ("supply_pressure_Pa", Some(supply_given)),
        ("tank_pressure_Pa", tank_given),
    ] {
        if let Some(v) = v.filter(|v| v.abs() > p_max) {
            return Err(err(
                key,
                &format!("\"{key}\""),
                format!(
                    "{} Pa is beyond the model's pressure range (at most {p_max:e} Pa)",
                    format_value(v)
                ),
            ));
        }
    }
    let atmosphere = defaults::tank_pressure_Pa();
    let offset = match (reference, tank_given) {
        (Some(offset), _) => offset,
        // Absolute pressures below 0.5 bar would be a vacuum in the tank line.
        (None, Some(tank)) if tank < 0.5e5 => {
            warnings.push(format!(
                "tank_pressure_Pa = {} Pa and no pressure_reference: taken as gauge (an absolute tank below 0.5e5 Pa would be a vacuum), \
                 so {atmosphere:e} Pa is added to the supply and tank pressures; say \"pressure_reference\": \"gauge\" or \"absolute\" in the manifest",
                format_value(tank)
            ));
            atmosphere
        }
        (None, _) => 0.0,
    };
    let p_s = supply_given + offset;
    let p_t = tank_given.map(|p| p + offset).unwrap_or(atmosphere);
    if !(p_s > p_t && p_t >= 0.0) {
        return Err(err(
            "supply_pressure_Pa",
            "\"supply_pressure_Pa\"",
            format!(
                "supply {} Pa must exceed tank {} Pa (absolute)",
                format_value(p_s),
                format_value(p_t)
            ),
        ));
    }
    let oil = top_num("oil_temperature_C", false)?;
    if let Some(t) = oil.filter(|t| !(-273.15..=1000.0).contains(t)) {
        return Err(err(
            "oil_temperature_C",
            "\"oil_temperature_C\"",
            format!(
                "{} C is not a possible oil temperature (-273.15 to 1000 C)",
                format_value(t)
            ),
        ));
    }

    // The entries of one list, each an object with a "file" that exists.
    let entries = |key: &str| -> Result<Vec<Entry<'_>>, DataError> {
        let list = match obj.get(key) {
                None | Some(Value::Null) => return Ok(vec![]),
                Some(Value::Array(a)) if a.len() > MAX_ENTRIES => {
                    return Err(err(
                        key,
                        &format!("\"{key}\""),
                        format!(
                            "{} entries, more than the limit of {MAX_ENTRIES} (each is simulated again by compare and diagnose)",
                            a.len()
                        ),
                    ))
                }
                Some(Value::Array(a)) => a,
                Some(v) => {
                    return Err(err(
                        key,
                        &format!("\"{key}\""),
                        format!("must be a list, found {}", shown(&v.to_string())),
                    ))
                }
            };
        let mut out = vec![];
        for (i, e) in list.iter().enumerate() {
            let at = format!("{key}[{i}]");
            let o = e
                .as_object()
                .ok_or_else(|| err(&at, &format!("\"{key}\""), "must be an object".into()))?;
            let file = o.get("file").and_then(Value::as_str).ok_or_else(|| {
                err(
                    &format!("{at}.file"),
                    &format!("\"{key}\""),
                    "missing file name".into(),
                )
            })?;
            let path = files::inside(&dir, file)
                .map_err(|why| err(&format!("{at}.file"), &format!("\"{file}\""), why))?;
            out.push((at, path, o));
        }
        Ok(out)
    };
    let field = |o: &serde_json::Map<String, Value>,
                 at: &str,
                 path: &Path,
                 key: &str|
     -> Result<Option<f64>, DataError> {
        let needle = format!(
            "\"{}\"",
            path.file_name().unwrap_or_default().to_string_lossy()
        );
        match o.get(key) {
            None => Ok(None),
            Some(v) => num(v, &format!("{at}.{key}"), &needle).map(Some),
        }
    };
    let amplitude = |o, at: &str, path: &Path| -> Result<f64, DataError> {
        let a = field(o, at, path, "amplitude_pct")?;
        let needle = format!(
            "\"{}\"",
            path.file_name().unwrap_or_default().to_string_lossy()
        );
        match a {
            Some(a) if a > 0.0 && a <= 100.0 => Ok(a),
            Some(a) => Err(err(
                &format!("{at}.amplitude_pct"),
                &needle,
                format!("{} is not in (0, 100]", format_value(a)),
            )),
            None => Err(err(
                &format!("{at}.amplitude_pct"),
                &needle,
                "missing key".into(),
            )),
        }
    };

    let mut frequency_response = vec![];
    let mut response_points = 0;
    for (at, path, o) in entries("frequency_response")? {
        let a = amplitude(o, &at, &path)?;
        let mut fr = read_frequency_response(&path, a)?;
        response_points += fr.points.len();
        if response_points > MAX_RESPONSE_POINTS {
            return Err(err(
                &format!("{at}.file"),
                &format!("\"{}\"", path.file_name().unwrap_or_default().to_string_lossy()),
                format!(
                    "the frequency responses up to this one have {response_points} points, more than the limit of {MAX_RESPONSE_POINTS} (each point is a sine test of the model)"
                ),
            ));
        }
        if let Some(p) = field(o, &at, &path, "supply_pressure_Pa")? {
            let needle = format!(
                "\"{}\"",
                path.file_name().unwrap_or_default().to_string_lossy()
            );
            let key = format!("{at}.supply_pressure_Pa");
            if p.abs() > p_max {
                return Err(err(
                    &key,
                    &needle,
                    format!(
                        "{} Pa is beyond the model's pressure range (at most {p_max:e} Pa)",
                        format_value(p)
                    ),
                ));
            }
            let p = p + offset;
            // NaN must fail the check (a NaN pressure is no pressure above the tank's).
            #[allow(clippy::neg_cmp_op_on_partial_ord)]
            if !(p > p_t) {
                return Err(err(
                    &key,
                    &needle,
                    format!(
                        "supply {} Pa must exceed tank {} Pa (absolute)",
                        format_value(p),
                        format_value(p_t)
                    ),
                ));
            }
            fr.supply_pressure_Pa = Some(p);
        }
        frequency_response.push(fr);
    }
    let mut time_series = vec![];
    for (at, path, o) in entries("time_series")? {
        let needle = format!(
            "\"{}\"",
            path.file_name().unwrap_or_default().to_string_lossy()
        );
        let kind = match o.get("kind") {
            Some(Value::String(k)) if k == "sine" => SeriesKind::Sine,
            Some(Value::String(k))
                if ["sweep", "chirp", "multisine", "noise", "broadband"].contains(&k.as_str()) =>
            {
                SeriesKind::Broadband
            }
            other => {
                const KINDS: &str = "sine, sweep, chirp, multisine, noise, broadband";
                let msg = match other {
                    None => format!("missing (one of {KINDS})"),
                    Some(v) => format!("{} is not one of {KINDS}", shown(&v.to_string())),
                };
                return Err(err(&format!("{at}.kind"), &needle, msg));
            }
        };
        let a = amplitude(o, &at, &path)?;
        let f = field(o, &at, &path, "frequency_Hz")?;
        if kind == SeriesKind::Sine && !f.is_some_and(|f| f > 0.0) {
            return Err(err(
                &format!("{at}.frequency_Hz"),
                &needle,
                "a sine test needs a positive frequency_Hz".into(),
            ));
        }
        if let Some(f) = f.filter(|f| f.abs() > FREQUENCY_LIMIT_HZ) {
            return Err(err(
                &format!("{at}.frequency_Hz"),
                &needle,
                format!(
                    "{} Hz is beyond the physical limit of {FREQUENCY_LIMIT_HZ:e} Hz",
                    format_value(f)
                ),
            ));
        }
        time_series.push(read_time_series(&path, kind, a, f)?);
    }
    let mut leakage = vec![];
    for (at, path, o) in entries("leakage")? {
        let needle = format!(
            "\"{}\"",
            path.file_name().unwrap_or_default().to_string_lossy()
        );
        match o.get("ports").and_then(Value::as_str) {
            None | Some("blocked") => {}
            Some(p) => {
                return Err(err(
                    &format!("{at}.ports"),
                    &needle,
                    format!("'{}': only blocked-port leakage is supported", shown(p)),
                ))
            }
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
        warnings,
    })
}
