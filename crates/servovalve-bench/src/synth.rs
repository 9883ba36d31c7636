//! The synthetic bench data set generator: `servovalve make-dataset`.
//!
//! A configuration file (JSON) names a high-fidelity configuration of the model (parameter
//! overrides by XML name: the full flapper model with `m_f > 0`, and small perturbations of
//! base parameters), the tests to run and the measurement noise. The generator runs the tests
//! on the model ([`frf::sweep`], [`frf::sine_test`] with recording, and the blocked-port
//! leakage), adds Gaussian noise from a seeded [`Rng`], and writes a data set in the format of
//! `spec/data-formats.md` with `"synthetic": true`, the configuration and the seed recorded
//! in the manifest so that the set can be remade bit for bit.
//!
//! Configuration keys (all SI; see `tools/data/d765-synthetic.json`):
//! `name`, `supply_pressure_Pa`, `tank_pressure_Pa`, `parameters` {NAME: value},
//! `frequency_response` {`amplitudes_pct`, `f_min_Hz`, `f_max_Hz`, `points`, `gain_noise_dB`,
//! `phase_noise_deg`, optionally `extra_supply_pressures_Pa`: every amplitude again at each
//! of these supply pressures}, `time_series` [{`amplitude_pct`, `frequency_Hz`}] with
//! `time_series_noise_rel` (noise SD relative to the reference amplitude), `leakage`
//! {`dense_half_width_m`, `dense_points`, `coarse_points`, `noise_lpm`}, and optionally
//! `sine_test` {`hold`, `settle_cycles`, `settle_time_s`, `fit_cycles`, `fit_time_s`, `rtol`,
//! `step_division`}.
//!
//! The sine tests are the reference test of [`frf`] ([`SineTestConfig::new`]: midpoint
//! hold, fixed settling of at least 3 cycles and 0.03 s from rest, a fit over at least 2
//! cycles and 0.02 s, the parameter set's solver tolerance `rtol`, the normal communication
//! step). The `sine_test` block changes any of these (every key optional): the command's
//! hold (`"midpoint"`, or `"linear"`: interpolated through the input derivative, a smooth
//! command as from a bench's signal generator; the two differ physically where the model
//! has a play operator, see the README on hysteresis and the command's staircase), settling and
//! fitted periods (whole numbers, `fit_cycles` at least 1) and times (s, at most 10 s),
//! the solver's relative tolerance (1e-12 to 1e-2, the model's range) and `step_division`
//! (1 to 100 communication steps per normal step). A data set made with a finer test than
//! the diagnosis' fast one ([`SineTestConfig::fast`]) is made by another path than the
//! fit: what the blind study (`servovalve_study::blind`) does. The effective block (every key) is
//! recorded in the manifest's `generator` when the configuration has one.

use std::path::Path;

use serde_json::{json, Map, Value};

use crate::frf::{self, SineTestConfig};
use crate::rng::Rng;
use crate::simulate::set_parameter;
use servovalve::params::Parameters;
use servovalve::valve::blocked_port_leakage;
use servovalve_data::files::{self, StagedDir};
use servovalve_data::table::write_csv;
use servovalve_data::table::DataError;

/// A parsed generator configuration.
#[allow(non_snake_case)]
#[derive(Debug, Clone)]
pub struct SynthConfig {
    pub name: String,
    pub p_S: f64,
    pub p_T: f64,
    /// The "true" valve: defaults plus the overrides.
    pub truth: Parameters,
    pub overrides: Map<String, Value>,
    pub amplitudes_pct: Vec<f64>,
    pub frequencies_hz: Vec<f64>,
    /// Further supply pressures (Pa, absolute) at which every amplitude is also measured
    /// (`frequency_response.extra_supply_pressures_Pa`; files `fr_040_10.5bar.csv`, the
    /// manifest entry with its own `supply_pressure_Pa`).
    pub extra_supplies_Pa: Vec<f64>,
    pub gain_noise_db: f64,
    pub phase_noise_deg: f64,
    pub time_series: Vec<(f64, f64)>,
    pub time_series_noise_rel: f64,
    pub leakage_positions: Vec<f64>,
    pub leakage_noise_lpm: f64,
    /// How the sine tests are run: the reference test with the `sine_test` block's changes.
    pub sine_test: SineTestConfig,
    /// Whether the configuration has a `sine_test` block (then recorded in the manifest).
    pub sine_test_given: bool,
}

fn cfg_err(path: &Path, key: &str, msg: impl Into<String>) -> DataError {
    DataError::new(path, None, Some(key), msg)
}

/// Reads a generator configuration.
/// The oil temperature the manifest states (C): the truth's `T_oil` when it names an oil
/// grade (`oil_grade` 32 or 46), else 40 C, the temperature of the default constants rho
/// and mu (ISO VG 32 at 40 C; written `40`, as data sets made before the oil law have it).
fn oil_temperature_C(truth: &Parameters) -> Value {
    if truth.oil_grade == 0 {
        json!(40)
    } else {
        json!(round(truth.T_oil - 273.15, 9))
    }
}

pub fn read_config(path: &Path) -> Result<SynthConfig, DataError> {
    let text = files::read_text(path, files::MAX_JSON_BYTES)
        .map_err(|e| DataError::new(path, None, None, e.message))?;
    let text = text.strip_prefix('\u{feff}').unwrap_or(&text);
    let v: Value = files::parse_json(text).map_err(|e| {
        DataError::new(
            path,
            Some(e.line()),
            Some(&format!("{} (character)", e.column())),
            format!("invalid JSON: {e}"),
        )
    })?;
    let num = |v: &Value, key: &str| {
        v.as_f64().filter(|x| x.is_finite()).ok_or_else(|| {
            cfg_err(
                path,
                key,
                format!("must be a number, found {}", files::shown(&v.to_string())),
            )
        })
    };
    let get = |obj: &Value, key: &str, full: &str| -> Result<f64, DataError> {
        num(
            obj.get(key)
                .ok_or_else(|| cfg_err(path, full, "missing key"))?,
            full,
        )
    };
    // A count: a whole number from `lo` to `hi` (checked before anything is allocated).
    let count =
        |obj: &Value, key: &str, full: &str, lo: usize, hi: usize| -> Result<usize, DataError> {
            let x = get(obj, key, full)?;
            if !(x >= lo as f64 && x <= hi as f64 && x.fract() == 0.0) {
                return Err(cfg_err(
                    path,
                    full,
                    format!("{x} is not a whole number from {lo} to {hi}"),
                ));
            }
            Ok(x as usize)
        };
    let mut truth = Parameters::default();
    let overrides = v
        .get("parameters")
        .and_then(Value::as_object)
        .cloned()
        .unwrap_or_default();
    for (k, val) in &overrides {
        let text = match val {
            Value::Number(n) => n.to_string(),
            other => {
                return Err(cfg_err(
                    path,
                    &format!("parameters.{k}"),
                    format!("must be a number, found {other}"),
                ))
            }
        };
        set_parameter(&mut truth, k, &text)
            .map_err(|e| cfg_err(path, &format!("parameters.{k}"), e.to_string()))?;
    }
    servovalve::params::check(&truth).map_err(|e| cfg_err(path, "parameters", e.to_string()))?;
    let fr = v.get("frequency_response").cloned().unwrap_or(Value::Null);
    // A list of numbers under `frequency_response.KEY` (absent: empty).
    let numbers = |key: &str| -> Result<Vec<f64>, DataError> {
        match fr.get(key).and_then(Value::as_array) {
            Some(a) => a
                .iter()
                .map(|x| num(x, &format!("frequency_response.{key}")))
                .collect(),
            None => Ok(vec![]),
        }
    };
    let amplitudes_pct = numbers("amplitudes_pct")?;
    let frequencies_hz = if amplitudes_pct.is_empty() {
        vec![]
    } else {
        let n = count(&fr, "points", "frequency_response.points", 1, 10_000)?;
        frf::log_space(
            get(&fr, "f_min_Hz", "frequency_response.f_min_Hz")?,
            get(&fr, "f_max_Hz", "frequency_response.f_max_Hz")?,
            n,
        )
    };
    let extra_supplies_Pa = numbers("extra_supply_pressures_Pa")?;
    let mut time_series = vec![];
    for (i, t) in v
        .get("time_series")
        .and_then(Value::as_array)
        .cloned()
        .unwrap_or_default()
        .iter()
        .enumerate()
    {
        time_series.push((
            get(
                t,
                "amplitude_pct",
                &format!("time_series[{i}].amplitude_pct"),
            )?,
            get(t, "frequency_Hz", &format!("time_series[{i}].frequency_Hz"))?,
        ));
    }
    let lk = v.get("leakage").cloned().unwrap_or(Value::Null);
    let mut leakage_positions = vec![];
    let mut leakage_noise_lpm = 0.0;
    if !lk.is_null() {
        let half = get(&lk, "dense_half_width_m", "leakage.dense_half_width_m")?;
        let nd = count(&lk, "dense_points", "leakage.dense_points", 0, 100_000)?;
        let nc = count(&lk, "coarse_points", "leakage.coarse_points", 0, 100_000)?;
        let x_max = truth.x_s_max;
        leakage_positions
            .extend((0..nd).map(|k| -half + 2.0 * half * k as f64 / (nd.max(2) - 1) as f64));
        leakage_positions
            .extend((0..nc).map(|k| -x_max + 2.0 * x_max * k as f64 / (nc.max(2) - 1) as f64));
        leakage_positions.sort_by(f64::total_cmp);
        leakage_positions.dedup_by(|a, b| (*a - *b).abs() < 1e-12);
        leakage_noise_lpm = get(&lk, "noise_lpm", "leakage.noise_lpm")?;
    }
    let p_S = get(&v, "supply_pressure_Pa", "supply_pressure_Pa")?;
    let p_T = get(&v, "tank_pressure_Pa", "tank_pressure_Pa")?;
    if let Some(p) = extra_supplies_Pa.iter().find(|&&p| !(p > p_T && p <= 1e9)) {
        return Err(cfg_err(
            path,
            "frequency_response.extra_supply_pressures_Pa",
            format!("{p} Pa must exceed the tank pressure {p_T} Pa and be at most 1e9 Pa"),
        ));
    }
    let mut sine_test = SineTestConfig::new(p_S, p_T);
    let st = v.get("sine_test").cloned().unwrap_or(Value::Null);
    let sine_test_given = !st.is_null();
    if sine_test_given {
        if !st.is_object() {
            return Err(cfg_err(path, "sine_test", "must be an object"));
        }
        for k in st.as_object().expect("an object").keys() {
            if !SINE_TEST_KEYS.contains(&k.as_str()) {
                return Err(cfg_err(
                    path,
                    &format!("sine_test.{k}"),
                    format!("unknown key (known: {})", SINE_TEST_KEYS.join(", ")),
                ));
            }
        }
        let has = |k: &str| st.get(k).is_some();
        if has("settle_cycles") {
            sine_test.settle_cycles =
                count(&st, "settle_cycles", "sine_test.settle_cycles", 0, 1000)?;
        }
        if has("fit_cycles") {
            sine_test.fit_cycles = count(&st, "fit_cycles", "sine_test.fit_cycles", 1, 1000)?;
        }
        if has("step_division") {
            sine_test.step_division =
                count(&st, "step_division", "sine_test.step_division", 1, 100)?;
        }
        let seconds = |key: &str| -> Result<f64, DataError> {
            let full = format!("sine_test.{key}");
            let x = get(&st, key, &full)?;
            if !(0.0..=10.0).contains(&x) {
                return Err(cfg_err(path, &full, format!("{x} s is not from 0 to 10 s")));
            }
            Ok(x)
        };
        if has("settle_time_s") {
            sine_test.settle_time = seconds("settle_time_s")?;
        }
        if has("fit_time_s") {
            sine_test.fit_time = seconds("fit_time_s")?;
        }
        if has("hold") {
            sine_test.hold = match st
                .get("hold")
                .and_then(Value::as_str)
                .and_then(frf::Hold::from_name)
            {
                Some(h) => h,
                None => {
                    return Err(cfg_err(
                        path,
                        "sine_test.hold",
                        format!(
                            "must be \"midpoint\" or \"linear\", found {}",
                            files::shown(&st["hold"].to_string())
                        ),
                    ))
                }
            };
        }
        if has("rtol") {
            let x = get(&st, "rtol", "sine_test.rtol")?;
            if !(1e-12..=1e-2).contains(&x) {
                return Err(cfg_err(
                    path,
                    "sine_test.rtol",
                    format!("{x} is not from 1e-12 to 1e-2 (the model's range of rtol)"),
                ));
            }
            sine_test.rtol = Some(x);
        }
    }
    Ok(SynthConfig {
        sine_test,
        sine_test_given,
        name: v
            .get("name")
            .and_then(Value::as_str)
            .unwrap_or("synthetic data set")
            .to_string(),
        p_S,
        p_T,
        truth,
        overrides,
        amplitudes_pct,
        frequencies_hz,
        extra_supplies_Pa,
        gain_noise_db: fr
            .get("gain_noise_dB")
            .and_then(Value::as_f64)
            .unwrap_or(0.0),
        phase_noise_deg: fr
            .get("phase_noise_deg")
            .and_then(Value::as_f64)
            .unwrap_or(0.0),
        time_series,
        time_series_noise_rel: v
            .get("time_series_noise_rel")
            .and_then(Value::as_f64)
            .unwrap_or(0.0),
        leakage_positions,
        leakage_noise_lpm,
    })
}

/// The keys of the configuration's `sine_test` block.
pub const SINE_TEST_KEYS: [&str; 7] = [
    "hold",
    "settle_cycles",
    "settle_time_s",
    "fit_cycles",
    "fit_time_s",
    "rtol",
    "step_division",
];

/// The effective `sine_test` block of a configuration (every key), as recorded in the
/// manifest; `rtol` is null when the parameter set's own is used.
pub fn sine_test_json(t: &SineTestConfig) -> Value {
    json!({
        "hold": t.hold.name(),
        "settle_cycles": t.settle_cycles,
        "settle_time_s": t.settle_time,
        "fit_cycles": t.fit_cycles,
        "fit_time_s": t.fit_time,
        "rtol": t.rtol,
        "step_division": t.step_division,
    })
}

/// Generates the data set into `out` (created if needed); `log` receives progress lines.
/// The files are written into a staging folder and moved into `out` only when all are
/// written (see [`StagedDir`]): a failed run leaves `out` as it was.
pub fn make_dataset(
    cfg: &SynthConfig,
    config_file: &str,
    out: &Path,
    seed: u64,
    log: &(dyn Fn(&str) + Sync),
) -> Result<(), String> {
    make_dataset_with_progress(cfg, config_file, out, seed, log, &|_, _| {})
}

/// [`make_dataset`] with `progress(done, total)` after each sine test of the frequency
/// responses.
pub fn make_dataset_with_progress(
    cfg: &SynthConfig,
    config_file: &str,
    out: &Path,
    seed: u64,
    log: &(dyn Fn(&str) + Sync),
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<(), String> {
    let staged = StagedDir::create(out).map_err(|e| e.to_string())?;
    let stage = staged.path().to_path_buf();
    let io = |e: files::FileError| {
        // Name the final file, not the staging one.
        let name = e
            .path
            .file_name()
            .map(|n| out.join(n))
            .unwrap_or_else(|| out.to_path_buf());
        format!(
            "{}: {}",
            servovalve_data::files::shown_path(&name),
            e.message
        )
    };
    let mut rng = Rng::new(seed);
    let test = cfg.sine_test;
    let mut manifest_fr = vec![];
    if !cfg.amplitudes_pct.is_empty() {
        log(&format!(
            "frequency responses: {} amplitudes x {} frequencies",
            cfg.amplitudes_pct.len(),
            cfg.frequencies_hz.len()
        ));
        let resp = frf::sweep(
            &cfg.truth,
            &cfg.amplitudes_pct,
            &cfg.frequencies_hz,
            &test,
            progress,
        )
        .map_err(|(p, e)| {
            format!(
                "model failed at {} % and {} Hz: {e}",
                p.amplitude_pct, p.frequency_Hz
            )
        })?;
        let mut runs: Vec<(Option<f64>, Vec<frf::ModelResponse>)> = vec![(None, resp)];
        for &p in &cfg.extra_supplies_Pa {
            log(&format!("frequency responses at {:.1} bar supply", p / 1e5));
            let r = frf::sweep(
                &cfg.truth,
                &cfg.amplitudes_pct,
                &cfg.frequencies_hz,
                &test.at_supply(p),
                progress,
            )
            .map_err(|(q, e)| {
                format!(
                    "model failed at {} % and {} Hz at {p} Pa supply: {e}",
                    q.amplitude_pct, q.frequency_Hz
                )
            })?;
            runs.push((Some(p), r));
        }
        for (supply, r) in runs
            .iter()
            .flat_map(|(s, rs)| rs.iter().map(move |r| (*s, r)))
        {
            let file = match supply {
                None => format!("fr_{:03.0}.csv", r.amplitude_pct),
                Some(p) => format!("fr_{:03.0}_{:.1}bar.csv", r.amplitude_pct, p / 1e5),
            };
            let rows: Vec<Vec<f64>> = r
                .points
                .iter()
                .map(|p| {
                    vec![
                        round(p.frequency_Hz, 4),
                        round(p.gain_dB + cfg.gain_noise_db * rng.normal(), 4),
                        round(p.phase_deg + cfg.phase_noise_deg * rng.normal(), 3),
                    ]
                })
                .collect();
            write_csv(
                &stage.join(&file),
                &["frequency_Hz", "gain_dB", "phase_deg"],
                &rows,
            )
            .map_err(io)?;
            let mut entry = json!({"file": file, "amplitude_pct": r.amplitude_pct});
            if let Some(p) = supply {
                entry["supply_pressure_Pa"] = json!(p);
            }
            manifest_fr.push(entry);
        }
    }
    let mut manifest_ts = vec![];
    for &(a, f) in &cfg.time_series {
        log(&format!("time series: {a} % at {f} Hz"));
        // Ten recorded periods at least: enough for an H1 estimate over 8 segments of whole
        // periods, whose coherence then means something.
        let ts_test = frf::SineTestConfig {
            fit_cycles: test.fit_cycles.max(10),
            ..test
        };
        let (_, rec) = frf::sine_test(&cfg.truth, a, f, &ts_test, true)
            .map_err(|e| format!("model failed at {a} % and {f} Hz: {e}"))?;
        let rec = rec.expect("recorded");
        let n_per = frf::step_for(f).0 * test.step_division.max(1);
        let n_settle = test
            .settle_cycles
            .max((test.settle_time * f).ceil() as usize)
            * n_per;
        let x_ref = cfg.truth.x_s_max * a / 100.0;
        let rows: Vec<Vec<f64>> = (n_settle..rec.t.len())
            .map(|k| {
                vec![
                    round(rec.t[k] - rec.t[n_settle], 9),
                    round(rec.u_cmd[k], 6),
                    round(
                        rec.x_s_meas[k] + cfg.time_series_noise_rel * x_ref * rng.normal(),
                        11,
                    ),
                ]
            })
            .collect();
        let file = format!("sine_{a:03.0}pct_{f:04.0}Hz.csv");
        write_csv(&stage.join(&file), &["time_s", "u_cmd_V", "x_s_m"], &rows).map_err(io)?;
        manifest_ts
            .push(json!({"file": file, "kind": "sine", "amplitude_pct": a, "frequency_Hz": f}));
    }
    let mut manifest_lk = vec![];
    if !cfg.leakage_positions.is_empty() {
        log(&format!(
            "leakage curve: {} points",
            cfg.leakage_positions.len()
        ));
        let mut rows = vec![];
        for &x in &cfg.leakage_positions {
            let q = blocked_port_leakage(&cfg.truth, x, cfg.p_S, cfg.p_T)
                .map_err(|e| format!("leakage model failed at x_s = {x:e} m: {e}"))?;
            let noisy = (q.q_total + cfg.leakage_noise_lpm / 60000.0 * rng.normal()).max(0.0);
            rows.push(vec![round(x, 12), noisy]);
        }
        write_csv(&stage.join("leakage.csv"), &["x_s_m", "q_leak_m3s"], &rows).map_err(io)?;
        manifest_lk.push(json!({"file": "leakage.csv", "ports": "blocked"}));
    }
    let mut generator = json!({"command": "servovalve make-dataset", "config": config_file, "seed": seed, "parameters": cfg.overrides});
    if cfg.sine_test_given {
        generator["sine_test"] = sine_test_json(&cfg.sine_test);
    }
    let manifest = json!({
        "name": cfg.name,
        "synthetic": true,
        "supply_pressure_Pa": cfg.p_S,
        "tank_pressure_Pa": cfg.p_T,
        "oil_temperature_C": oil_temperature_C(&cfg.truth),
        "generator": generator,
        "frequency_response": manifest_fr,
        "time_series": manifest_ts,
        "leakage": manifest_lk,
    });
    let text = serde_json::to_string_pretty(&manifest).expect("a JSON value serialises");
    files::write_atomic(&stage.join("dataset.json"), (text + "\n").as_bytes()).map_err(io)?;
    staged
        .commit(&|name| {
            name == "dataset.json"
                || name == "leakage.csv"
                || (name.ends_with(".csv")
                    && (name.starts_with("fr_") || name.starts_with("sine_")))
        })
        .map_err(|e| e.to_string())?;
    Ok(())
}

/// Rounds to `digits` decimals (keeps the committed files small and readable).
fn round(v: f64, digits: i32) -> f64 {
    let s = 10f64.powi(digits);
    (v * s).round() / s
}
