//! Frequency response of the model by sine tests, parallel over test points.
//!
//! Test set-up (documented choice): command drive (`drive_mode = 0`), the command
//! `u_cmd = U sin(2 pi f t)` with `U = amplitude_pct / 100 * 10 V`, supply and tank at the
//! given pressures and both load ports held at fixed pressures (by default the mean of supply
//! and tank, the model's defaults): an importer gives the FMU pressures, not a blocked
//! volume, and a fixed symmetric load is what a bench with a stiff, balanced load approaches.
//!
//! Each point runs the model with communication step `h = T/n`, `n = ceil(T / min(max(T/200,
//! 1e-5 s), 1e-3 s))` (an integer number of steps per period T), holding during each step the
//! command's value at the step's midpoint (a zero-order hold with no half-step delay). It
//! discards the settling cycles (at least `settle_cycles` and `settle_time`), then fits the
//! spool position as the bench records it, `x_s_meas` (through the valve's own position
//! sensor, `spec/data-formats.md`; equal to `x_s` with the ideal sensor, `f_sensor = 0`), by
//! least squares over an integer number of periods (at least `fit_cycles` and `fit_time`).
//! Gain is `20 log10 |X_s,meas / X_ref|` with `x_ref = x_s_max u_cmd / 10 V`, phase that of
//! `x_s_meas` relative to `u_cmd`, unwrapped along frequency.
//!
//! Size: a sine test takes [`test_steps`] communication steps; more than [`MAX_TEST_STEPS`]
//! is an error before anything is allocated or run ([`SineTestError::TooLong`]), which
//! bounds the frequencies to about 1e-3 Hz .. 2.5e7 Hz with the default lengths.

use std::f64::consts::PI;
use std::sync::atomic::{AtomicUsize, Ordering};

use rayon::prelude::*;

use super::data::BodePoint;
use super::signal::{first_crossing, sine_fit, unwrap_deg};
use servovalve::params::Parameters;
use servovalve::valve::{Inputs, ModelError, Servovalve};

use crate::defaults;

/// Most communication steps of one sine test: 5 million (a 1e-3 Hz test, some 20 s of
/// computing; 80 MB for the fitted samples).
pub const MAX_TEST_STEPS: usize = 5_000_000;

/// Why a sine test could not be done.
#[derive(Debug, Clone, PartialEq)]
pub enum SineTestError {
    /// The test frequency or amplitude is not a positive finite number in range.
    BadPoint(String),
    /// The test would take more than [`MAX_TEST_STEPS`] communication steps.
    TooLong { frequency_Hz: f64, steps: f64 },
    /// The model refused the parameters or an input, or its solver failed.
    Model(ModelError),
}

impl std::fmt::Display for SineTestError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            SineTestError::BadPoint(s) => write!(f, "{s}"),
            SineTestError::TooLong { frequency_Hz, steps } => write!(
                f,
                "a sine test at {} Hz takes {steps:.3e} communication steps, more than the limit of {MAX_TEST_STEPS:.0e}",
                crate::table::format_value(*frequency_Hz)
            ),
            SineTestError::Model(e) => write!(f, "{e}"),
        }
    }
}

impl std::error::Error for SineTestError {}

impl From<ModelError> for SineTestError {
    fn from(e: ModelError) -> Self {
        SineTestError::Model(e)
    }
}

/// Communication steps of the sine test at `f` (as a float: an absurd frequency gives a
/// huge number, not an overflow).
pub fn test_steps(f: f64, cfg: &SineTestConfig) -> f64 {
    let period = 1.0 / f;
    let n_per = (period / (period / 200.0).clamp(1e-5, 1e-3)).ceil().max(4.0);
    let cycles = |c: usize, t: f64| (c as f64).max((t * f).ceil());
    (cycles(cfg.settle_cycles, cfg.settle_time) + cycles(cfg.fit_cycles, cfg.fit_time)) * n_per
}

/// Checks a test point before it runs: amplitude in (0, 100] %, frequency positive and
/// finite, at most [`MAX_TEST_STEPS`] steps.
pub fn check_point(amplitude_pct: f64, f: f64, cfg: &SineTestConfig) -> Result<(), SineTestError> {
    if !(amplitude_pct > 0.0 && amplitude_pct <= 100.0) {
        return Err(SineTestError::BadPoint(format!(
            "amplitude {amplitude_pct} % is not in (0, 100] %"
        )));
    }
    if !(f.is_finite() && f > 0.0) {
        return Err(SineTestError::BadPoint(format!(
            "frequency {f} Hz is not a positive number"
        )));
    }
    let steps = test_steps(f, cfg);
    if steps.is_nan() || steps > MAX_TEST_STEPS as f64 {
        return Err(SineTestError::TooLong {
            frequency_Hz: f,
            steps,
        });
    }
    Ok(())
}

/// How the sine tests are run.
#[allow(non_snake_case)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SineTestConfig {
    /// Absolute supply, tank and load-port pressures (Pa).
    pub p_S: f64,
    pub p_T: f64,
    pub p_A: f64,
    pub p_B: f64,
    pub settle_cycles: usize,
    pub settle_time: f64,
    pub fit_cycles: usize,
    pub fit_time: f64,
}

impl SineTestConfig {
    /// Supply and tank as given, load ports at their mean.
    #[allow(non_snake_case)]
    pub fn new(p_S: f64, p_T: f64) -> Self {
        let p_L = 0.5 * (p_S + p_T);
        SineTestConfig {
            p_S,
            p_T,
            p_A: p_L,
            p_B: p_L,
            settle_cycles: 3,
            settle_time: 0.03,
            fit_cycles: 2,
            fit_time: 0.02,
        }
    }
}

impl Default for SineTestConfig {
    fn default() -> Self {
        SineTestConfig::new(defaults::supply_pressure_Pa(), defaults::tank_pressure_Pa())
    }
}

/// One sine test's result, in the units the Python sweeps use.
#[allow(non_snake_case)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SinePoint {
    pub amplitude_pct: f64,
    pub frequency_Hz: f64,
    pub gain_dB: f64,
    pub phase_deg: f64,
}

/// A sampled record of one sine test (for synthetic time series).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Recording {
    pub t: Vec<f64>,
    pub u_cmd: Vec<f64>,
    /// The spool position as the bench records it (`x_s_meas`) and the true one (`x_s`).
    pub x_s_meas: Vec<f64>,
    pub x_s: Vec<f64>,
}

/// Steps per period and the communication step for frequency `f`.
pub fn step_for(f: f64) -> (usize, f64) {
    let period = 1.0 / f;
    let target = (period / 200.0).clamp(1e-5, 1e-3);
    let n = (period / target).ceil().max(4.0) as usize;
    (n, period / n as f64)
}

/// Runs one sine test; with `record`, also returns the sampled command and spool position
/// from t = 0 on.
pub fn sine_test(
    params: &Parameters,
    amplitude_pct: f64,
    f: f64,
    cfg: &SineTestConfig,
    record: bool,
) -> Result<(SinePoint, Option<Recording>), SineTestError> {
    check_point(amplitude_pct, f, cfg)?;
    let mut p = *params;
    p.drive_mode = 0;
    let u_amp = amplitude_pct / 100.0 * defaults::U_FULL_SCALE;
    let (n_per, h) = step_for(f);
    let cycles = |c: usize, t: f64| c.max((t * f).ceil() as usize);
    let (n_settle, n_fit) = (
        cycles(cfg.settle_cycles, cfg.settle_time),
        cycles(cfg.fit_cycles, cfg.fit_time),
    );
    let n_total = (n_settle + n_fit) * n_per;
    let w = 2.0 * PI * f;
    let mut valve = Servovalve::new(p)?;
    let mut inputs = Inputs {
        u_cmd: 0.0,
        i_in: 0.0,
        p_S: cfg.p_S,
        p_T: cfg.p_T,
        p_A: cfg.p_A,
        p_B: cfg.p_B,
        ..Inputs::default()
    };
    valve.set_inputs(inputs)?;
    valve.initialize(0.0);
    let mut rec = Recording::default();
    let (mut tf, mut xf) = (
        Vec::with_capacity(n_fit * n_per),
        Vec::with_capacity(n_fit * n_per),
    );
    for k in 0..n_total {
        let t = k as f64 * h;
        let o = valve.outputs();
        let x = o.x_s_meas;
        if record {
            rec.t.push(t);
            rec.u_cmd.push(u_amp * (w * t).sin());
            rec.x_s_meas.push(x);
            rec.x_s.push(o.x_s);
        }
        if k >= n_settle * n_per {
            tf.push(t);
            xf.push(x);
        }
        inputs.u_cmd = u_amp * (w * (t + 0.5 * h)).sin();
        valve.set_inputs(inputs)?;
        valve.advance_to((k + 1) as f64 * h)?;
    }
    let fit =
        sine_fit(&tf, &xf, f).expect("an integer number of periods with at least 4 samples each");
    let x_ref = p.x_s_max * u_amp / defaults::U_FULL_SCALE;
    let point = SinePoint {
        amplitude_pct,
        frequency_Hz: f,
        gain_dB: 20.0 * (fit.amplitude / x_ref).log10(),
        phase_deg: fit.phase.to_degrees(),
    };
    Ok((point, record.then_some(rec)))
}

/// A simulated frequency response at one amplitude, with its bandwidth figures.
#[allow(non_snake_case)]
#[derive(Debug, Clone, PartialEq)]
pub struct ModelResponse {
    pub amplitude_pct: f64,
    pub points: Vec<BodePoint>,
    /// First -3 dB crossing and first -90 deg crossing (Hz), interpolated in log frequency.
    pub f_3dB: Option<f64>,
    pub f_90: Option<f64>,
}

/// -3 dB and -90 deg frequencies of a response.
pub fn bandwidth(points: &[BodePoint]) -> (Option<f64>, Option<f64>) {
    let f: Vec<f64> = points.iter().map(|p| p.frequency_Hz).collect();
    let g: Vec<f64> = points.iter().map(|p| p.gain_dB).collect();
    let ph: Vec<f64> = points.iter().map(|p| p.phase_deg).collect();
    (first_crossing(&f, &g, -3.0), first_crossing(&f, &ph, -90.0))
}

/// Sine tests at every amplitude and frequency, run in parallel (rayon); `progress(done,
/// total)` is called after each point. Frequencies are sorted, phases unwrapped.
pub fn sweep(
    params: &Parameters,
    amplitudes_pct: &[f64],
    frequencies_hz: &[f64],
    cfg: &SineTestConfig,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<Vec<ModelResponse>, (SinePoint, SineTestError)> {
    let mut freqs = frequencies_hz.to_vec();
    freqs.sort_by(f64::total_cmp);
    let jobs: Vec<(f64, f64)> = amplitudes_pct
        .iter()
        .flat_map(|&a| freqs.iter().map(move |&f| (a, f)))
        .collect();
    let failed = |a: f64, f: f64, e| {
        (
            SinePoint {
                amplitude_pct: a,
                frequency_Hz: f,
                gain_dB: f64::NAN,
                phase_deg: f64::NAN,
            },
            e,
        )
    };
    // Every point is checked before any runs: an absurd one fails at once.
    for &(a, f) in &jobs {
        check_point(a, f, cfg).map_err(|e| failed(a, f, e))?;
    }
    let done = AtomicUsize::new(0);
    // Longest runs (low frequency) first, so the pool stays busy to the end.
    let mut order: Vec<usize> = (0..jobs.len()).collect();
    order.sort_by(|&i, &j| jobs[i].1.total_cmp(&jobs[j].1));
    let mut results: Vec<(usize, SinePoint)> = order
        .par_iter()
        .map(|&i| {
            let (a, f) = jobs[i];
            let r = sine_test(params, a, f, cfg, false).map(|(p, _)| (i, p));
            progress(done.fetch_add(1, Ordering::Relaxed) + 1, jobs.len());
            r.map_err(|e| failed(a, f, e))
        })
        .collect::<Result<_, _>>()?;
    results.sort_by_key(|(i, _)| *i);
    Ok(amplitudes_pct
        .iter()
        .map(|&a| {
            let mut pts: Vec<BodePoint> = results
                .iter()
                .filter(|(_, p)| p.amplitude_pct == a)
                .map(|(_, p)| BodePoint {
                    frequency_Hz: p.frequency_Hz,
                    gain_dB: p.gain_dB,
                    phase_deg: p.phase_deg,
                })
                .collect();
            let mut ph: Vec<f64> = pts.iter().map(|p| p.phase_deg).collect();
            unwrap_deg(&mut ph);
            for (p, v) in pts.iter_mut().zip(ph) {
                p.phase_deg = v;
            }
            let (f_3dB, f_90) = bandwidth(&pts);
            ModelResponse {
                amplitude_pct: a,
                points: pts,
                f_3dB,
                f_90,
            }
        })
        .collect())
}

/// `n` log-spaced frequencies from `f_min` to `f_max`.
pub fn log_space(f_min: f64, f_max: f64, n: usize) -> Vec<f64> {
    if n < 2 {
        return vec![f_min];
    }
    // The end points exactly as given (exp(ln(x)) need not return x).
    (0..n)
        .map(|k| match k {
            0 => f_min,
            _ if k == n - 1 => f_max,
            _ => (f_min.ln() + (f_max.ln() - f_min.ln()) * k as f64 / (n - 1) as f64).exp(),
        })
        .collect()
}
