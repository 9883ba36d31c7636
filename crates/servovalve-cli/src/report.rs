//! The comparison report: a data set against the model (`servovalve compare`).
//!
//! For every test of the data set the model is run the same way ([`frf::sweep`] at each
//! measured frequency and amplitude, the leakage identification on each leakage curve) and
//! the report gives: Bode plots measured vs simulated per amplitude, gain and phase errors per
//! frequency, the frequency up to which the model stays within 0.5 dB and 6 deg (the
//! paper's criterion: valid up to the last frequency before the first point outside it), the
//! consistency of time series with the frequency responses (sine fit and H1 both), and the
//! leakage curve with its fit. The frequency responses are simulated with the metering
//! parameters calibrated on the leakage curve, as in the paper. Written as `report.md` with
//! SVG figures and `report.json`.
//! A synthetic data set says so at the top of both. The files are written into a staging
//! folder and moved into place only when all of them are written: a failed run leaves no
//! half report (see [`servovalve_data::files::StagedDir`]).

use std::path::Path;

use serde_json::{json, Value};

use servovalve_bench::frf::{self, SineTestConfig};
use servovalve_bench::signal::{h1_at_frequency, sine_response, Complex, H1Point};
use servovalve_data::data::{BodePoint, Dataset, SeriesKind, TimeSeries};
use servovalve_ident::leakage::LeakageFit;
// Moved to the crates below (the diagnosis uses them too); kept here under their old paths.
use crate::svg::{render, Plot, Series, Style};
use servovalve::params::Parameters;
pub use servovalve_bench::signal::phase_error;
use servovalve_data::defaults::U_FULL_SCALE;
use servovalve_data::files::{self, file_name, StagedDir};
pub use servovalve_ident::leakage::leakage_calibrated;

/// The paper's validity criterion.
pub const GAIN_TOL_DB: f64 = 0.5;
pub const PHASE_TOL_DEG: f64 = 6.0;

/// Measured vs simulated at one amplitude.
#[derive(Debug, Clone, PartialEq)]
pub struct AmplitudeComparison {
    pub amplitude_pct: f64,
    /// The response's own supply pressure (Pa, absolute), when not the data set's.
    pub supply_Pa: Option<f64>,
    pub measured: Vec<BodePoint>,
    pub simulated: Vec<BodePoint>,
    /// Highest frequency with every point up to it within the criterion (None: the first is out).
    pub valid_up_to_hz: Option<f64>,
    pub first_violation_hz: Option<f64>,
}

impl AmplitudeComparison {
    /// "40 %", or "40 % at 10.5 bar" for a response at its own supply.
    pub fn label(&self) -> String {
        match self.supply_Pa {
            None => format!("{} %", self.amplitude_pct),
            Some(p) => format!("{} % at {:.1} bar", self.amplitude_pct, p / 1e5),
        }
    }
    /// Its figure's file name: `bode_040.svg`, or `bode_040_10.5bar.svg`.
    pub fn figure(&self) -> String {
        match self.supply_Pa {
            None => format!("bode_{:03.0}.svg", self.amplitude_pct),
            Some(p) => format!("bode_{:03.0}_{:.1}bar.svg", self.amplitude_pct, p / 1e5),
        }
    }
}

/// Validity range by the paper's criterion.
pub fn validity(measured: &[BodePoint], simulated: &[BodePoint]) -> (Option<f64>, Option<f64>) {
    let mut valid = None;
    for (m, s) in measured.iter().zip(simulated) {
        if (s.gain_dB - m.gain_dB).abs() > GAIN_TOL_DB
            || phase_error(s.phase_deg, m.phase_deg).abs() > PHASE_TOL_DEG
        {
            return (valid, Some(m.frequency_Hz));
        }
        valid = Some(m.frequency_Hz);
    }
    (valid, None)
}

/// A time series' response estimates.
#[derive(Debug, Clone, PartialEq)]
pub struct SeriesCheck {
    pub file: String,
    pub amplitude_pct: f64,
    pub frequency_hz: f64,
    pub sine_fit: Option<Complex>,
    /// H1 at the test frequency over 8 segments of whole periods, with its coherence.
    pub h1: Option<H1Point>,
    /// The data set's own frequency response at this amplitude, interpolated.
    pub fr_file: Option<Complex>,
}

/// Estimates a stepped sine's response by sine fit over whole periods and by H1 at the test
/// frequency (8 segments of whole periods); the response is x_s over x_ref = x_s_max
/// u_cmd / 10 V.
pub fn check_series(ts: &TimeSeries, x_s_max: f64) -> Option<SeriesCheck> {
    let f = ts.frequency_Hz?;
    let dt = (ts.time_s[ts.time_s.len() - 1] - ts.time_s[0]) / (ts.time_s.len() - 1) as f64;
    let per = 1.0 / (f * dt);
    let n = ((ts.time_s.len() as f64 / per).floor() * per).round() as usize;
    let x_ref: Vec<f64> = ts
        .u_cmd_V
        .iter()
        .map(|u| x_s_max * u / U_FULL_SCALE)
        .collect();
    let sf = if n >= 3 {
        sine_response(&ts.time_s[..n], &x_ref[..n], &ts.x_s_m[..n], f)
    } else {
        None
    };
    let h1 = h1_at_frequency(&x_ref, &ts.x_s_m, 1.0 / dt, f, 8).ok();
    Some(SeriesCheck {
        file: file_name(&ts.file),
        amplitude_pct: ts.amplitude_pct,
        frequency_hz: f,
        sine_fit: sf,
        h1,
        fr_file: None,
    })
}

/// Log-frequency interpolation of a measured response (None outside its range).
pub fn interpolate(points: &[BodePoint], f: f64) -> Option<Complex> {
    let k = points.iter().position(|p| p.frequency_Hz >= f)?;
    let (g, ph) = if k == 0 {
        if points[0].frequency_Hz != f {
            return None;
        }
        (points[0].gain_dB, points[0].phase_deg)
    } else {
        let (a, b) = (points[k - 1], points[k]);
        let s = (f.ln() - a.frequency_Hz.ln()) / (b.frequency_Hz.ln() - a.frequency_Hz.ln());
        (
            a.gain_dB + s * (b.gain_dB - a.gain_dB),
            a.phase_deg + s * (b.phase_deg - a.phase_deg),
        )
    };
    let m = 10f64.powf(g / 20.0);
    Some(Complex::new(
        m * ph.to_radians().cos(),
        m * ph.to_radians().sin(),
    ))
}

/// Everything the report shows.
#[derive(Debug, Clone)]
pub struct Comparison {
    pub amplitudes: Vec<AmplitudeComparison>,
    pub series: Vec<SeriesCheck>,
    pub leakage: Vec<Result<LeakageFit, String>>,
    /// The parameters calibrated on the leakage curve and used for the simulations.
    pub calibrated: Vec<(String, f64)>,
    /// The oil the model simulated with, one sentence (the constants, or the grade at its
    /// temperature).
    pub oil: String,
}

/// Runs every test of `ds` on the model, as the paper does: first the spool metering
/// parameters are calibrated on the data set's (first) leakage curve, starting from `p`;
/// the frequency responses and time series are then simulated with the calibrated set
/// (`p` itself when the data set has no leakage curve or its fit fails).
pub fn compare(
    ds: &Dataset,
    p: &Parameters,
    log: &(dyn Fn(&str) + Sync),
) -> Result<Comparison, String> {
    compare_with_progress(ds, p, log, &|_, _| {})
}

/// [`compare`] with `progress(done, total)` over all the sine tests of the data set.
pub fn compare_with_progress(
    ds: &Dataset,
    p: &Parameters,
    log: &(dyn Fn(&str) + Sync),
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<Comparison, String> {
    let total: usize = ds.frequency_response.iter().map(|f| f.points.len()).sum();
    let mut done_before = 0;
    let (cal, calibrated, leak) = leakage_calibrated(ds, p, log)?;
    let cfg = SineTestConfig::fast(ds.supply_pressure_Pa, ds.tank_pressure_Pa);
    let mut amplitudes = vec![];
    for fr in &ds.frequency_response {
        log(&format!(
            "simulating {} ({} % stroke, {} frequencies)",
            file_name(&fr.file),
            fr.amplitude_pct,
            fr.points.len()
        ));
        let freqs: Vec<f64> = fr.points.iter().map(|p| p.frequency_Hz).collect();
        let sim = frf::sweep(
            &cal,
            &[fr.amplitude_pct],
            &freqs,
            &cfg.at_supply(fr.supply_Pa(ds)),
            &|d, _| progress(done_before + d, total),
        )
        .map_err(|(pt, e)| {
            format!(
                "model failed at {} % and {} Hz: {e}",
                pt.amplitude_pct, pt.frequency_Hz
            )
        })?;
        done_before += freqs.len();
        let mut simulated = sim[0].points.clone();
        // Put the simulated phase on the measured branch at the first point.
        if let (Some(m0), Some(s0)) = (fr.points.first(), simulated.first()) {
            let shift = 360.0 * ((m0.phase_deg - s0.phase_deg) / 360.0).round();
            simulated.iter_mut().for_each(|s| s.phase_deg += shift);
        }
        let (valid_up_to_hz, first_violation_hz) = validity(&fr.points, &simulated);
        amplitudes.push(AmplitudeComparison {
            amplitude_pct: fr.amplitude_pct,
            supply_Pa: fr.supply_pressure_Pa,
            measured: fr.points.clone(),
            simulated,
            valid_up_to_hz,
            first_violation_hz,
        });
    }
    let mut series = vec![];
    for ts in ds.time_series.iter().filter(|t| t.kind == SeriesKind::Sine) {
        if let Some(mut c) = check_series(ts, cal.x_s_max) {
            c.fr_file = ds
                .frequency_response
                .iter()
                .find(|fr| fr.amplitude_pct == ts.amplitude_pct)
                .and_then(|fr| interpolate(&fr.points, c.frequency_hz));
            series.push(c);
        }
    }
    Ok(Comparison {
        amplitudes,
        series,
        leakage: leak,
        calibrated,
        oil: oil_sentence(p),
    })
}

/// The oil of `p` in force, as the report states it.
fn oil_sentence(p: &Parameters) -> String {
    match servovalve::params::oil(p) {
        Ok((rho, mu)) if p.oil_grade != 0 => format!(
            "Oil: ISO VG {} at {:.1} C (T_oil): rho = {rho:.1} kg/m3, mu = {mu:.4e} Pa s (Walther's equation, ASTM D341; linear density).",
            p.oil_grade,
            p.T_oil - 273.15
        ),
        _ => format!(
            "Oil: the constants rho = {} kg/m3, mu = {} Pa s (oil_grade = 0).",
            p.rho, p.mu
        ),
    }
}

const COLORS: [&str; 4] = ["#1f77b4", "#d62728", "#2ca02c", "#9467bd"];

fn bode_plot(a: &AmplitudeComparison, notice: Option<&str>) -> String {
    let pts = |v: &[BodePoint], g: bool| {
        v.iter()
            .map(|p| (p.frequency_Hz, if g { p.gain_dB } else { p.phase_deg }))
            .collect::<Vec<_>>()
    };
    let s = |label: &str, c, st, v: Vec<(f64, f64)>| Series {
        label: label.into(),
        color: c,
        style: st,
        points: v,
    };
    let err_g: Vec<(f64, f64)> = a
        .measured
        .iter()
        .zip(&a.simulated)
        .map(|(m, s)| (m.frequency_Hz, s.gain_dB - m.gain_dB))
        .collect();
    let err_p: Vec<(f64, f64)> = a
        .measured
        .iter()
        .zip(&a.simulated)
        .map(|(m, s)| (m.frequency_Hz, phase_error(s.phase_deg, m.phase_deg)))
        .collect();
    render(
        &[
            Plot {
                title: format!("Gain, {} stroke", a.label()),
                x_label: "frequency (Hz)".into(),
                y_label: "gain (dB)".into(),
                log_x: true,
                series: vec![
                    s(
                        "measured",
                        COLORS[0],
                        Style::Markers,
                        pts(&a.measured, true),
                    ),
                    s("simulated", COLORS[1], Style::Line, pts(&a.simulated, true)),
                ],
                h_lines: vec![(-3.0, "-3 dB".into())],
            },
            Plot {
                title: "Phase".into(),
                x_label: "frequency (Hz)".into(),
                y_label: "phase (deg)".into(),
                log_x: true,
                series: vec![
                    s(
                        "measured",
                        COLORS[0],
                        Style::Markers,
                        pts(&a.measured, false),
                    ),
                    s(
                        "simulated",
                        COLORS[1],
                        Style::Line,
                        pts(&a.simulated, false),
                    ),
                ],
                h_lines: vec![(-90.0, "-90 deg".into())],
            },
            Plot {
                title: "Gain error (simulated - measured)".into(),
                x_label: "frequency (Hz)".into(),
                y_label: "gain error (dB)".into(),
                log_x: true,
                series: vec![s("gain error", COLORS[2], Style::Line, err_g)],
                h_lines: vec![
                    (GAIN_TOL_DB, "+0.5 dB".into()),
                    (-GAIN_TOL_DB, "-0.5 dB".into()),
                ],
            },
            Plot {
                title: "Phase error (simulated - measured)".into(),
                x_label: "frequency (Hz)".into(),
                y_label: "phase error (deg)".into(),
                log_x: true,
                series: vec![s("phase error", COLORS[3], Style::Line, err_p)],
                h_lines: vec![
                    (PHASE_TOL_DEG, "+6 deg".into()),
                    (-PHASE_TOL_DEG, "-6 deg".into()),
                ],
            },
        ],
        notice,
    )
}

fn leakage_plot(f: &LeakageFit, notice: Option<&str>) -> String {
    let curve = |q: &[f64]| {
        f.x_s
            .iter()
            .zip(q)
            .map(|(x, q)| (x * 1e6, q * 60000.0))
            .collect::<Vec<_>>()
    };
    let near: Vec<usize> = (0..f.x_s.len())
        .filter(|&k| f.x_s[k].abs() <= 25e-6)
        .collect();
    let sub = |q: &[f64]| {
        near.iter()
            .map(|&k| (f.x_s[k] * 1e6, q[k] * 60000.0))
            .collect::<Vec<_>>()
    };
    let mk = |v: [Vec<(f64, f64)>; 3]| {
        let [a, b, c] = v;
        vec![
            Series {
                label: "measured".into(),
                color: COLORS[0],
                style: Style::Markers,
                points: a,
            },
            Series {
                label: "start".into(),
                color: "#aaaaaa",
                style: Style::Line,
                points: b,
            },
            Series {
                label: "fitted".into(),
                color: COLORS[1],
                style: Style::Line,
                points: c,
            },
        ]
    };
    render(
        &[
            Plot {
                title: "Blocked-port leakage".into(),
                x_label: "x_s (um)".into(),
                y_label: "q_leak (l/min)".into(),
                log_x: false,
                series: mk([curve(&f.q_measured), curve(&f.q_start), curve(&f.q_fitted)]),
                h_lines: vec![],
            },
            Plot {
                title: "Near null".into(),
                x_label: "x_s (um)".into(),
                y_label: "q_leak (l/min)".into(),
                log_x: false,
                series: mk([sub(&f.q_measured), sub(&f.q_start), sub(&f.q_fitted)]),
                h_lines: vec![],
            },
        ],
        notice,
    )
}

fn opt_hz(v: Option<f64>) -> String {
    v.map(|f| format!("{f:.0} Hz"))
        .unwrap_or_else(|| "-".into())
}

fn cjson(c: Option<Complex>) -> Value {
    c.map(|c| json!({"gain_dB": c.db(), "phase_deg": c.arg().to_degrees()}))
        .unwrap_or(Value::Null)
}

/// Whether `name` is a file of a report (what a new report in the same folder replaces).
pub fn is_report_file(name: &str) -> bool {
    name == "report.md"
        || name == "report.json"
        || (name.ends_with(".svg") && (name.starts_with("bode_") || name.starts_with("leakage_")))
}

/// Writes `report.md`, `report.json` and the SVG figures into `out`, all or nothing: they
/// are staged beside `out` and moved in at the end, replacing an earlier report's files
/// (figures of the earlier report that this one does not have are removed; other files
/// in `out` are left alone). Returns the number of files replaced.
pub fn write_report(ds: &Dataset, c: &Comparison, out: &Path) -> Result<usize, String> {
    let staged = StagedDir::create(out).map_err(|e| e.to_string())?;
    let stage = staged.path().to_path_buf();
    let wr = |name: &str, text: &str| {
        files::write_atomic(&stage.join(name), text.as_bytes())
            .map(|_| ())
            .map_err(|e| format!("{}: {}", files::shown_path(out.join(name)), e.message))
    };
    let notice = ds
        .synthetic
        .then_some("SYNTHETIC DATA: generated by a model, not measured");
    let mut md = String::new();
    if ds.synthetic {
        md.push_str("> **SYNTHETIC DATA**: this data set was generated by a model, not measured on a bench.\n\n");
    }
    md.push_str(&format!(
        "# Model vs data: {}\n\nSupply {:.1} bar, tank {:.1} bar (absolute).\n\n",
        ds.name,
        ds.supply_pressure_Pa / 1e5,
        ds.tank_pressure_Pa / 1e5
    ));
    for w in &ds.warnings {
        md.push_str(&format!("> **Warning** (reading the data set): {w}\n\n"));
    }
    md.push_str(&c.oil);
    if let Some(t) = ds.oil_temperature_C {
        md.push_str(&format!(" The data set's oil: {t} C (oil_temperature_C)."));
    }
    md.push_str("\n\n");
    if c.calibrated.is_empty() {
        md.push_str("Simulated with the start parameters (no leakage calibration).\n\n");
    } else {
        let list: Vec<String> = c
            .calibrated
            .iter()
            .map(|(n, v)| format!("{n} = {v:.4e}"))
            .collect();
        md.push_str(&format!("Simulated, as in the paper, with the spool metering parameters calibrated on the leakage curve: {}.\n\n", list.join(", ")));
    }
    md.push_str("Simulated tests: command drive (integrated spool-position controller), load ports held at (p_S + p_T) / 2, sine commands held over each communication step at their mid-step value, gain and phase of the fundamental of x_s over x_ref = x_s_max u_cmd / 10 V after the transient.\n\n");
    md.push_str(&format!("## Frequency response\n\nCriterion (the paper's): |gain error| <= {GAIN_TOL_DB} dB and |phase error| <= {PHASE_TOL_DEG} deg.\n\n"));
    md.push_str("f_-3dB and f_-90 are the first frequencies where the gain (x_s over x_ref) is at or below -3 dB and the phase at or below -90 deg, interpolated in log frequency; the lowest tested frequency means at or below it, '-' means not reached within the tested band (for the validity columns: no frequency valid, or no violation).\n\n");
    md.push_str("| amplitude | model valid up to | first violation | measured f_-3dB | simulated f_-3dB | measured f_-90 | simulated f_-90 |\n|---|---|---|---|---|---|---|\n");
    let mut j_amp = vec![];
    for a in &c.amplitudes {
        let (m3, m90) = frf::bandwidth(&a.measured);
        let (s3, s90) = frf::bandwidth(&a.simulated);
        md.push_str(&format!(
            "| {} | {} | {} | {} | {} | {} | {} |\n",
            a.label(),
            opt_hz(a.valid_up_to_hz),
            opt_hz(a.first_violation_hz),
            opt_hz(m3),
            opt_hz(s3),
            opt_hz(m90),
            opt_hz(s90)
        ));
        let svg = a.figure();
        wr(&svg, &bode_plot(a, notice))?;
        let pts: Vec<Value> = a.measured.iter().zip(&a.simulated).map(|(m, s)| json!({"frequency_Hz": m.frequency_Hz, "gain_dB_measured": m.gain_dB, "phase_deg_measured": m.phase_deg, "gain_dB_simulated": s.gain_dB, "phase_deg_simulated": s.phase_deg, "gain_error_dB": s.gain_dB - m.gain_dB, "phase_error_deg": phase_error(s.phase_deg, m.phase_deg)})).collect();
        j_amp.push(json!({"amplitude_pct": a.amplitude_pct, "supply_pressure_Pa": a.supply_Pa, "valid_up_to_Hz": a.valid_up_to_hz, "first_violation_Hz": a.first_violation_hz, "f_3dB_measured_Hz": m3, "f_3dB_simulated_Hz": s3, "f_90_measured_Hz": m90, "f_90_simulated_Hz": s90, "figure": svg, "points": pts}));
    }
    for a in &c.amplitudes {
        md.push_str(&format!("\n### {} stroke\n\n![Bode {}]({})\n\n| f (Hz) | gain meas. (dB) | gain sim. (dB) | error (dB) | phase meas. (deg) | phase sim. (deg) | error (deg) |\n|---|---|---|---|---|---|---|\n", a.label(), a.label(), a.figure()));
        for (m, s) in a.measured.iter().zip(&a.simulated) {
            let (eg, ep) = (s.gain_dB - m.gain_dB, phase_error(s.phase_deg, m.phase_deg));
            let flag = if eg.abs() > GAIN_TOL_DB || ep.abs() > PHASE_TOL_DEG {
                " **x**"
            } else {
                ""
            };
            md.push_str(&format!(
                "| {:.1} | {:.2} | {:.2} | {:+.2} | {:.1} | {:.1} | {:+.1}{flag} |\n",
                m.frequency_Hz, m.gain_dB, s.gain_dB, eg, m.phase_deg, s.phase_deg, ep
            ));
        }
    }
    let mut j_ts = vec![];
    if !c.series.is_empty() {
        md.push_str("\n## Time series: sine fit, H1 estimate and the frequency-response file\n\n| file | amplitude | f (Hz) | sine fit (dB / deg) | H1 (dB / deg, coherence) | FR file (dB / deg) |\n|---|---|---|---|---|---|\n");
        let f = |c: Option<Complex>| {
            c.map(|c| format!("{:.2} / {:.1}", c.db(), c.arg().to_degrees()))
                .unwrap_or_else(|| "-".into())
        };
        for s in &c.series {
            let h1 =
                s.h1.map(|e| {
                    format!(
                        "{:.2} / {:.1}, {:.3} ({} segments)",
                        e.h.db(),
                        e.h.arg().to_degrees(),
                        e.coherence,
                        e.segments
                    )
                })
                .unwrap_or_else(|| "too short for 8 segments".into());
            md.push_str(&format!(
                "| {} | {} % | {} | {} | {} | {} |\n",
                s.file,
                s.amplitude_pct,
                s.frequency_hz,
                f(s.sine_fit),
                h1,
                f(s.fr_file)
            ));
            j_ts.push(json!({"file": s.file, "amplitude_pct": s.amplitude_pct, "frequency_Hz": s.frequency_hz, "sine_fit": cjson(s.sine_fit), "h1": cjson(s.h1.map(|x| x.h)), "coherence": s.h1.map(|x| x.coherence), "h1_segments": s.h1.map(|x| x.segments), "frequency_response_file": cjson(s.fr_file)}));
        }
    }
    let mut j_lk = vec![];
    for (i, l) in c.leakage.iter().enumerate() {
        md.push_str("\n## Leakage identification (Levenberg-Marquardt)\n\n");
        match l {
            Err(e) => {
                md.push_str(&format!("Failed: {e}\n"));
                j_lk.push(json!({"error": e}));
            }
            Ok(f) => {
                let svg = format!("leakage_{i}.svg");
                wr(&svg, &leakage_plot(f, notice))?;
                for w in &f.warnings {
                    md.push_str(&format!("**Warning: {w}.**\n\n"));
                }
                md.push_str(&format!("![leakage]({svg})\n\nResiduals: mean {:.4} l/min, max {:.4} l/min (start: mean {:.4}, max {:.4}); residual SD {:.4} l/min against the curve's own noise {} (from its repeats or, without them, its point-to-point scatter); lack of fit (residual structure or size) {}; {} evaluations, {}.\n\n| parameter | start | fitted | 95 % interval | method |\n|---|---|---|---|---|\n", f.mean_error_lpm, f.max_error_lpm, f.start_mean_error_lpm, f.start_max_error_lpm, f.residual_sd_lpm, f.noise_lpm.map(|n| format!("{n:.4} l/min")).unwrap_or_else(|| "unknown".into()), if f.lack_of_fit { "YES" } else { "no" }, f.evaluations, f.termination));
                for p in &f.fitted {
                    let note = if p.assignment_open {
                        ", one assignment"
                    } else {
                        ""
                    };
                    md.push_str(&format!(
                        "| {} | {:.4e} | {:.4e} | [{:.4e}, {:.4e}] | {}{note} |\n",
                        p.name,
                        p.start,
                        p.value,
                        p.ci_low,
                        p.ci_high,
                        p.method.name()
                    ));
                }
                for c in &f.combinations {
                    md.push_str(&format!(
                        "| {} | | {:.4e} | [{:.4e}, {:.4e}] | {}, any assignment |\n",
                        c.label,
                        c.value,
                        c.ci_low,
                        c.ci_high,
                        c.method.name()
                    ));
                }
                for h in &f.held {
                    md.push_str(&format!(
                        "| {} | {:.4e} | held | not identifiable: {} |\n",
                        h.name, h.value, h.reason
                    ));
                }
                for a in &f.ambiguities {
                    md.push_str(&format!("\nAmbiguous: {a}.\n"));
                }
                md.push_str("\nThe intervals (linearised, or from the profile likelihood where that differs) are conditional on every parameter not fitted (the held ones and all others at their start values) and on the model's laws: a start value or a law that is wrong shifts the fitted values without widening their intervals, and is seen only when it leaves a lack of fit.\n");
                let mut j = leakage_json(f);
                j["figure"] = json!(svg);
                j_lk.push(j);
            }
        }
    }
    wr("report.md", &md)?;
    let j = json!({"dataset": ds.name, "synthetic": ds.synthetic, "warnings": ds.warnings, "criterion": {"gain_dB": GAIN_TOL_DB, "phase_deg": PHASE_TOL_DEG}, "frequency_response": j_amp, "time_series": j_ts, "leakage": j_lk, "calibrated_parameters": c.calibrated.iter().map(|(n, v)| json!({"name": n, "value": v})).collect::<Vec<_>>()});
    wr(
        "report.json",
        &(serde_json::to_string_pretty(&j).expect("serialisable") + "\n"),
    )?;
    staged.commit(&is_report_file).map_err(|e| e.to_string())
}

/// A comparison of the overlap laws as JSON: the criterion and its margin, each law's fit
/// summary, the preferred law, the widened intervals and whether the law is in doubt.
pub fn law_comparison_json(c: &servovalve_ident::leakage::LawComparison) -> serde_json::Value {
    json!({
        "criterion": c.criterion, "margin": c.margin,
        "model_law": c.model_law.name(), "preferred": c.preferred.name(),
        "law_in_doubt": c.law_in_doubt, "findings": c.findings,
        "fits": c.fits.iter().map(|f| json!({
            "law": f.law.name(), "description": f.law.description(),
            "criterion": f.bic, "delta": f.delta_bic, "equally_good": f.equally_good,
            "ssr_lpm2": f.ssr, "free": f.free,
            "started_from": f.started_from.map(|l| l.name()),
            "residual_sd_lpm": f.fit.residual_sd_lpm, "lack_of_fit": f.fit.lack_of_fit,
            "structure": structure_json(&f.fit.structure),
            "fitted": f.fit.fitted.iter().map(|p| json!({"name": p.name, "value": p.value, "ci_low": p.ci_low, "ci_high": p.ci_high})).collect::<Vec<_>>(),
            "combinations": f.fit.combinations.iter().map(|p| json!({"name": p.label, "value": p.value, "ci_low": p.ci_low, "ci_high": p.ci_high})).collect::<Vec<_>>(),
        })).collect::<Vec<_>>(),
        "failed": c.failed.iter().map(|(l, e)| json!({"law": l.name(), "error": e})).collect::<Vec<_>>(),
        "widened": c.widened.iter().map(|w| json!({
            "name": w.name, "value": w.value, "ci_low": w.ci_low, "ci_high": w.ci_high,
            "widened_low": w.widened_low, "widened_high": w.widened_high, "disagree": w.disagree,
            "by_law": w.by_law.iter().map(|(l, v)| json!({"law": l.name(), "value": v})).collect::<Vec<_>>(),
        })).collect::<Vec<_>>(),
    })
}

/// The structure tests of a leakage fit's residuals as JSON.
pub fn structure_json(s: &servovalve_ident::leakage::Structure) -> serde_json::Value {
    json!({
        "alpha": s.alpha,
        "runs_test": s.runs.map(|t| json!({"runs": t.runs, "expected": t.expected, "sd": t.sd, "positive": t.positive, "negative": t.negative, "z": t.z, "p_value": t.p_value, "fails": s.runs_fail()})),
        "lag1_test": s.lag1.map(|t| json!({"autocorrelation": t.autocorrelation, "z": t.z, "p_value": t.p_value, "fails": s.lag1_fail()})),
    })
}

/// A leakage fit as JSON: values, intervals and how they were obtained, the combinations
/// the curve determines, what is held, the lack-of-fit test and the ambiguities.
pub fn leakage_json(f: &LeakageFit) -> serde_json::Value {
    json!({
        "mean_error_lpm": f.mean_error_lpm, "max_error_lpm": f.max_error_lpm, "rms_error_lpm": f.rms_error_lpm,
        "residual_sd_lpm": f.residual_sd_lpm, "noise_lpm": f.noise_lpm,
        "noise_source": f.noise_source.map(|n| n.name()),
        "residual_to_noise_ratio": f.noise_ratio, "lack_of_fit": f.lack_of_fit,
        "structure": structure_json(&f.structure),
        "intervals_trustworthy": f.intervals_trustworthy, "converged": f.converged,
        "termination": f.termination, "evaluations": f.evaluations,
        "warnings": f.warnings,
        "fitted": f.fitted.iter().map(|p| json!({"name": p.name, "start": p.start, "value": p.value, "ci_low": p.ci_low, "ci_high": p.ci_high, "interval": p.method.name(), "open_low": p.open_low, "open_high": p.open_high, "assignment_open": p.assignment_open})).collect::<Vec<_>>(),
        "combinations": f.combinations.iter().map(|c| json!({"name": c.label, "value": c.value, "ci_low": c.ci_low, "ci_high": c.ci_high, "interval": c.method.name()})).collect::<Vec<_>>(),
        "held": f.held.iter().map(|h| json!({"name": h.name, "value": h.value, "reason": h.reason})).collect::<Vec<_>>(),
        "ambiguities": f.ambiguities,
        "coordinates": f.coordinates,
        "correlation": f.correlation,
    })
}
