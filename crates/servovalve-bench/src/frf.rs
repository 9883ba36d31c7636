//! Frequency response of the model by sine tests, parallel over test points.
//!
//! Test set-up (documented choice): command drive (`drive_mode = 0`), the command
//! `u_cmd = U sin(2 pi f t)` with `U = amplitude_pct / 100 * 10 V`, supply and tank at the
//! given pressures and both load ports held at fixed pressures (by default the mean of supply
//! and tank, the model's defaults): an importer gives the FMU pressures, not a blocked
//! volume, and a fixed symmetric load is what a bench with a stiff, balanced load approaches.
//!
//! Each point runs the model with communication step `h = T/n`, `n = ceil(T / min(max(T/200,
//! 1e-5 s), 1e-3 s))` (an integer number of steps per period T). Two ways
//! ([`SineTestConfig`]):
//!
//! - **The reference** ([`SineTestConfig::new`], what `make-dataset` uses): during each step
//!   the command's value at the step's midpoint is held ([`Hold::Midpoint`]); from rest,
//!   it discards the settling cycles (at least `settle_cycles` and `settle_time`), then
//!   fits over an integer number of periods (at least `fit_cycles` and `fit_time`).
//! - **The fast test** ([`SineTestConfig::fast`], what `compare` and `diagnose` use): the
//!   command is the straight line between its values at the step's ends ([`Hold::Linear`],
//!   the model's input derivative), the run starts on the linearised model's periodic
//!   orbit ([`periodic`]) and goes period by period until it has converged
//!   ([`Settling::Periodic`]), at solver tolerance [`FAST_RTOL`]. It agrees with the
//!   reference settled for 0.2 s within 1e-3 dB / 0.01 deg over every effect and
//!   amplitude (`servovalve_study::accuracy`); the midpoint hold at the normal step is itself 0.08 deg
//!   off its finer-step limit at 3 Hz and 1.4e-3 dB at 1 kHz, the linear hold 3e-4 deg.
//!   Measured: 4 to 5 times less CPU than the reference with 30 ms settling, 10 to 20
//!   times less than the converged reference.
//!
//! The fitted signal is the spool position as the bench records it, `x_s_meas` (through
//! the valve's own position sensor, `spec/data-formats.md`; equal to `x_s` with the ideal
//! sensor, `f_sensor = 0`), by least squares over the fitted periods. Gain is `20 log10
//! |X_s,meas / X_ref|` with `x_ref = x_s_max u_cmd / 10 V`, phase that of `x_s_meas`
//! relative to `u_cmd`, unwrapped along frequency.
//!
//! Size: a sine test takes [`test_steps`] communication steps; more than [`MAX_TEST_STEPS`]
//! is an error before anything is allocated or run ([`SineTestError::TooLong`]), which
//! bounds the frequencies to about 1e-3 Hz .. 2.5e7 Hz with the default lengths.

use std::f64::consts::PI;
use std::sync::atomic::{AtomicUsize, Ordering};

use rayon::prelude::*;

use crate::signal::{first_crossing, sine_fit, unwrap_deg};
use servovalve::params::Parameters;
use servovalve::valve::{Inputs, ModelError, Servovalve};
use servovalve_data::data::BodePoint;

use servovalve_data::defaults;

pub mod periodic;
pub mod tangent;

/// Most communication steps of one sine test: 5 million (a 1e-3 Hz test, some 20 s of
/// computing; 80 MB for the fitted samples).
pub const MAX_TEST_STEPS: usize = 5_000_000;

/// Why a sine test could not be done.
#[derive(Debug, Clone, PartialEq)]
pub enum SineTestError {
    /// The test frequency or amplitude is not a positive finite number in range, or the
    /// pressures are outside their declared ranges or the supply is not above the tank.
    BadPoint(String),
    /// The test would take more than [`MAX_TEST_STEPS`] communication steps.
    TooLong { frequency_Hz: f64, steps: f64 },
    /// The model refused the parameters or an input, or its solver failed.
    Model(ModelError),
    /// The tangent equations of a sensitivity run ([`tangent`]) could not be solved, or a
    /// parameter step changes the model's states.
    Tangent(String),
}

impl std::fmt::Display for SineTestError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            SineTestError::BadPoint(s) => write!(f, "{s}"),
            SineTestError::TooLong { frequency_Hz, steps } => write!(
                f,
                "a sine test at {} Hz takes {steps:.3e} communication steps, more than the limit of {MAX_TEST_STEPS:.0e}",
                servovalve_data::table::format_value(*frequency_Hz)
            ),
            SineTestError::Model(e) => write!(f, "{e}"),
            SineTestError::Tangent(s) => write!(f, "sensitivities: {s}"),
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
/// huge number, not an overflow); for [`Settling::Periodic`] the most it may take.
pub fn test_steps(f: f64, cfg: &SineTestConfig) -> f64 {
    let period = 1.0 / f;
    let n_per = (period / (period / 200.0).clamp(1e-5, 1e-3))
        .ceil()
        .max(4.0)
        * cfg.step_division.max(1) as f64;
    let cycles = |c: usize, t: f64| (c as f64).max((t * f).ceil());
    let fixed =
        (cycles(cfg.settle_cycles, cfg.settle_time) + cycles(cfg.fit_cycles, cfg.fit_time)) * n_per;
    match cfg.settling {
        Settling::Fixed => fixed,
        Settling::Periodic { .. } => fixed * PERIODIC_MAX_FACTOR as f64,
    }
}

/// Checks the test's pressures: supply, tank and load ports each within the range
/// modelDescription.xml declares for its input (p_S, p_T, p_A, p_B), and the supply above
/// the tank (with no pressure difference there is no flow, and a "response" of -300 dB).
pub fn check_pressures(cfg: &SineTestConfig) -> Result<(), SineTestError> {
    use servovalve_data::table::format_value as v;
    for (name, what, p) in [
        ("p_S", "supply", cfg.p_S),
        ("p_T", "tank", cfg.p_T),
        ("p_A", "load port A", cfg.p_A),
        ("p_B", "load port B", cfg.p_B),
    ] {
        let def = servovalve::variables::by_name(name).expect("a declared input");
        let (lo, hi) = (
            def.min.unwrap_or(f64::NEG_INFINITY),
            def.max.unwrap_or(f64::INFINITY),
        );
        if !(p.is_finite() && p >= lo && p <= hi) {
            return Err(SineTestError::BadPoint(format!(
                "the {what} pressure {} Pa is outside the declared range of {name}, [{}, {}] Pa (absolute)",
                v(p),
                v(lo),
                v(hi)
            )));
        }
    }
    if cfg.p_S <= cfg.p_T {
        return Err(SineTestError::BadPoint(format!(
            "the supply pressure {} Pa must exceed the tank pressure {} Pa (absolute)",
            v(cfg.p_S),
            v(cfg.p_T)
        )));
    }
    Ok(())
}

/// Checks a test point before it runs: amplitude in (0, 100] %, frequency positive and
/// finite, at most [`MAX_TEST_STEPS`] steps, the pressures as [`check_pressures`].
pub fn check_point(amplitude_pct: f64, f: f64, cfg: &SineTestConfig) -> Result<(), SineTestError> {
    check_pressures(cfg)?;
    if !(amplitude_pct > 0.0 && amplitude_pct <= 100.0) {
        return Err(SineTestError::BadPoint(format!(
            "amplitude {} % is not in (0, 100] %",
            servovalve_data::table::format_value(amplitude_pct)
        )));
    }
    if !(f.is_finite() && f > 0.0) {
        return Err(SineTestError::BadPoint(format!(
            "frequency {} Hz is not a positive number",
            servovalve_data::table::format_value(f)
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

/// How the command is held between two communication points.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Hold {
    /// The command's value at the step's midpoint, held (a zero-order hold with no
    /// half-step delay): what an importer without input interpolation does.
    Midpoint,
    /// The straight line between the command's values at both ends of the step, given to
    /// the model as its first-order input derivative (`fmi2SetRealInputDerivatives`), with
    /// the amplitude divided by `sinc^2(pi f h)` so that the line's fundamental is the
    /// command's sine exactly. No step in the command each communication point: much less
    /// excitation of the fast spool mode, and several times fewer solver steps.
    Linear,
}

impl Hold {
    /// The hold's name in configurations and manifests.
    pub fn name(self) -> &'static str {
        match self {
            Hold::Midpoint => "midpoint",
            Hold::Linear => "linear",
        }
    }
    /// The hold of that name.
    pub fn from_name(name: &str) -> Option<Hold> {
        [Hold::Midpoint, Hold::Linear]
            .into_iter()
            .find(|h| h.name() == name)
    }
}

/// How a sine test reaches its periodic steady state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Settling {
    /// From the null equilibrium, `settle_cycles` periods and `settle_time` at least, then
    /// `fit_cycles` periods and `fit_time` at least are fitted.
    Fixed,
    /// From the linear model's periodic solution ([`periodic`]; from rest where that orbit
    /// would saturate or touch a stop), period after period until converged to `tol`
    /// relative (see `Convergence` in the source: the state repeats, or the fitted output
    /// phasor has settled); the last period is fitted. When a period is longer than the
    /// slowest decay, a few decay times are settled first so that one period suffices. At
    /// most four times the periods of [`Settling::Fixed`].
    ///
    /// A nonlinear valve can have two periodic responses to one sine (a jump), and then the
    /// start decides which one a test reaches: with a hysteresis of 1 % of i_max (and the
    /// blind study's base parameters) at 10 % stroke and 1 kHz, this start settles 9.9 deg
    /// and 0.08 dB away from a test started at rest, both converged (from rest the same
    /// after 0.05 s and 0.2 s; from the periodic start at tolerance 1e-8 and 50 periods);
    /// the neighbouring points (5 and 20 %, 681 Hz) agree. A bench's history picks the
    /// branch too (the order of the test points, a pause at rest in between).
    Periodic { tol: f64 },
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
    pub hold: Hold,
    pub settling: Settling,
    /// The solver's relative tolerance for these tests (None: the parameter set's `rtol`).
    pub rtol: Option<f64>,
    /// Communication steps per step of [`step_for`] (1; more to check the limit of a
    /// finer step).
    pub step_division: usize,
}

impl SineTestConfig {
    /// Supply and tank as given, load ports at their mean; the reference test (midpoint
    /// hold, fixed settling, the parameter set's tolerance): what the data sets are made
    /// with.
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
            hold: Hold::Midpoint,
            settling: Settling::Fixed,
            rtol: None,
            step_division: 1,
        }
    }

    /// The fast test of the analysis (comparison and diagnosis): linear hold, periodic
    /// start and settling to [`FAST_PERIODIC_TOL`], solver tolerance [`FAST_RTOL`]. Agrees
    /// with the reference test refined to its limit within 1e-3 dB and 0.01 deg (tests in
    /// `tests/analysis_frf.rs`, over the effects and amplitudes).
    #[allow(non_snake_case)]
    pub fn fast(p_S: f64, p_T: f64) -> Self {
        SineTestConfig {
            settle_cycles: 1,
            fit_cycles: 1,
            hold: Hold::Linear,
            settling: Settling::Periodic {
                tol: FAST_PERIODIC_TOL,
            },
            rtol: Some(FAST_RTOL),
            ..SineTestConfig::new(p_S, p_T)
        }
    }
}

impl SineTestConfig {
    /// The same test at supply `p_S` (Pa, absolute), the load ports at their new mean.
    #[allow(non_snake_case)]
    pub fn at_supply(&self, p_S: f64) -> Self {
        if p_S == self.p_S {
            return *self;
        }
        let p_L = 0.5 * (p_S + self.p_T);
        SineTestConfig {
            p_S,
            p_A: p_L,
            p_B: p_L,
            ..*self
        }
    }
}

impl Default for SineTestConfig {
    /// The reference test at the default supply and tank pressures.
    fn default() -> Self {
        SineTestConfig::new(defaults::supply_pressure_Pa(), defaults::tank_pressure_Pa())
    }
}

/// The solver tolerance of [`SineTestConfig::fast`].
pub const FAST_RTOL: f64 = 1e-4;
/// The periodicity tolerance of [`SineTestConfig::fast`].
pub const FAST_PERIODIC_TOL: f64 = 2e-5;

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
    let (point, rec, _) = sine_test_impl(params, amplitude_pct, f, cfg, record, false)?;
    Ok((point, rec))
}

/// The states of a sine test's fitted window, at every communication point of it (the
/// window's start to its end, one more than the fitted samples), with what the tangent
/// equations need to follow it ([`tangent`]).
pub(crate) struct Window {
    /// The parameter set as simulated (command drive, the test's tolerance).
    pub params: Parameters,
    pub t: Vec<f64>,
    pub x: Vec<Vec<f64>>,
    pub h: f64,
    pub w: f64,
    pub u_applied: f64,
    pub inputs: Inputs,
}

/// [`sine_test`], with `window` also the fitted window's states ([`Window`]).
pub(crate) fn sine_test_impl(
    params: &Parameters,
    amplitude_pct: f64,
    f: f64,
    cfg: &SineTestConfig,
    record: bool,
    window: bool,
) -> Result<(SinePoint, Option<Recording>, Option<Window>), SineTestError> {
    check_point(amplitude_pct, f, cfg)?;
    let mut p = *params;
    p.drive_mode = 0;
    if let Some(rtol) = cfg.rtol {
        p.rtol = rtol;
    }
    let u_amp = amplitude_pct / 100.0 * defaults::U_FULL_SCALE;
    let (n_per, h) = step_for(f);
    let d = cfg.step_division.max(1);
    let (n_per, h) = (n_per * d, h / d as f64);
    let cycles = |c: usize, t: f64| c.max((t * f).ceil() as usize);
    let (n_settle, n_fit) = (
        cycles(cfg.settle_cycles, cfg.settle_time),
        cycles(cfg.fit_cycles, cfg.fit_time),
    );
    let mut run = Run::new(p, cfg, u_amp, f, h, record)?;
    run.keep_states = window;
    let (tf, xf) = match cfg.settling {
        Settling::Fixed => {
            run.steps(n_settle * n_per, false)?;
            run.states.clear();
            run.steps(n_fit * n_per, true)?
        }
        Settling::Periodic { tol } => {
            run.steps_periodic(n_per, PERIODIC_MAX_FACTOR * (n_settle + n_fit) * n_per, tol)?
        }
    };
    let fit =
        sine_fit(&tf, &xf, f).expect("an integer number of periods with at least 4 samples each");
    let x_ref = p.x_s_max * u_amp / defaults::U_FULL_SCALE;
    let point = SinePoint {
        amplitude_pct,
        frequency_Hz: f,
        gain_dB: 20.0 * (fit.amplitude / x_ref).log10(),
        phase_deg: fit.phase.to_degrees(),
    };
    let win = if window {
        let window_now = |run: &mut Run, t: &[f64]| {
            let mut t = t.to_vec();
            t.push(run.k as f64 * run.h);
            let mut x = std::mem::take(&mut run.states);
            x.push(run.valve.state().to_vec());
            Window {
                params: p,
                t,
                x,
                h: run.h,
                w: run.w,
                u_applied: run.u_applied,
                inputs: run.inputs,
            }
        };
        let mut win = window_now(&mut run, &tf);
        if !tangent::is_smooth(&win) {
            // One more period on a grid `WINDOW_DIVISION` times finer (the linear hold's
            // amplitude corrected for it), its states kept.
            run.refine(WINDOW_DIVISION);
            run.states.clear();
            let (t, _) = run.steps(n_per * WINDOW_DIVISION, true)?;
            win = window_now(&mut run, &t);
        }
        Some(win)
    } else {
        None
    };
    Ok((point, record.then_some(run.rec), win))
}

/// Where a sensitivity run's window ([`tangent`]) touches a contact, the current limit or
/// cavitation, one more period is run on a grid this many times finer than the test's and
/// the tangent equations are integrated on that (measured in `tests/tangent.rs`: with the
/// flapper at the nozzle for a sixth of the period, at 25 % and 250 Hz, on the test's own
/// grid 5 to 18 % off central differences of the sine test, on a four times finer one 2
/// to 18 %, on an eight times finer one within 1.3 %).
pub const WINDOW_DIVISION: usize = 8;

/// Slowest time constants settled, from the periodic start, before the first period is
/// checked.
const SETTLE_TAUS: f64 = 6.0;

/// A sine test in progress.
struct Run<'a> {
    valve: Servovalve,
    inputs: Inputs,
    cfg: &'a SineTestConfig,
    /// Command amplitude as applied (V; the linear hold's corrected one) and as nominal.
    u_applied: f64,
    u_amp: f64,
    w: f64,
    h: f64,
    k: usize,
    record: bool,
    rec: Recording,
    /// Whether to keep the states at the sampled communication points (in `states`).
    keep_states: bool,
    states: Vec<Vec<f64>>,
}

impl<'a> Run<'a> {
    fn new(
        p: Parameters,
        cfg: &'a SineTestConfig,
        u_amp: f64,
        f: f64,
        h: f64,
        record: bool,
    ) -> Result<Self, SineTestError> {
        let mut valve = Servovalve::new(p)?;
        let inputs = Inputs {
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
        let x = PI * f * h;
        let u_applied = match cfg.hold {
            Hold::Midpoint => u_amp,
            Hold::Linear => u_amp / (x.sin() / x).powi(2),
        };
        Ok(Run {
            valve,
            inputs,
            cfg,
            u_applied,
            u_amp,
            w: 2.0 * PI * f,
            h,
            k: 0,
            record,
            rec: Recording::default(),
            keep_states: false,
            states: vec![],
        })
    }

    /// Divides the communication step by `d` from now on (the linear hold's amplitude
    /// corrected for the new step; the time `k h` unchanged).
    fn refine(&mut self, d: usize) {
        self.h /= d as f64;
        self.k *= d;
        let x = 0.5 * self.w * self.h;
        self.u_applied = match self.cfg.hold {
            Hold::Midpoint => self.u_amp,
            Hold::Linear => self.u_amp / (x.sin() / x).powi(2),
        };
    }

    /// Runs `n` communication steps; with `sample`, returns the times and `x_s_meas` at
    /// their starts.
    fn steps(&mut self, n: usize, sample: bool) -> Result<(Vec<f64>, Vec<f64>), SineTestError> {
        let cap = if sample { n } else { 0 };
        let (mut tw, mut xw) = (Vec::with_capacity(cap), Vec::with_capacity(cap));
        for _ in 0..n {
            let (t, x) = self.sample();
            if sample {
                tw.push(t);
                xw.push(x);
                if self.keep_states {
                    self.states.push(self.valve.state().to_vec());
                }
            }
            self.step(t)?;
        }
        Ok((tw, xw))
    }

    /// The time and `x_s_meas` now, recorded if asked.
    fn sample(&mut self) -> (f64, f64) {
        let t = self.k as f64 * self.h;
        let o = self.valve.outputs();
        if self.record {
            self.rec.t.push(t);
            self.rec.u_cmd.push(self.u_amp * (self.w * t).sin());
            self.rec.x_s_meas.push(o.x_s_meas);
            self.rec.x_s.push(o.x_s);
        }
        (t, o.x_s_meas)
    }

    /// One communication step from `t = k h`.
    fn step(&mut self, t: f64) -> Result<(), SineTestError> {
        let (h, w, a) = (self.h, self.w, self.u_applied);
        match self.cfg.hold {
            Hold::Midpoint => {
                self.inputs.u_cmd = a * (w * (t + 0.5 * h)).sin();
                self.valve.set_inputs(self.inputs)?;
            }
            Hold::Linear => {
                let (u0, u1) = (a * (w * t).sin(), a * (w * (t + h)).sin());
                self.inputs.u_cmd = u0;
                self.valve.set_inputs(self.inputs)?;
                let du = Inputs {
                    u_cmd: (u1 - u0) / h,
                    ..Inputs::ZERO
                };
                self.valve.set_input_derivatives(&du)?;
            }
        }
        self.k += 1;
        self.valve.advance_to(self.k as f64 * h)?;
        Ok(())
    }

    /// [`Settling::Periodic`]: the periodic start (where usable), a short settling, then
    /// periods until converged (at most `max_steps` steps in all); the last period's
    /// samples.
    fn steps_periodic(
        &mut self,
        n_per: usize,
        max_steps: usize,
        tol: f64,
    ) -> Result<(Vec<f64>, Vec<f64>), SineTestError> {
        let lin = periodic::linearize(&self.valve);
        let modes = lin.slowest_time_constant();
        // A linearised loop that is unstable (a limit cycle, no coherent response): no
        // longer than the fixed test.
        let max_steps = if modes.is_some() {
            max_steps
        } else {
            max_steps / PERIODIC_MAX_FACTOR
        };
        let orbit = lin
            .periodic_orbit(self.u_applied, self.w)
            .filter(|o| periodic::orbit_is_usable(&self.valve, o, self.u_applied));
        if let Some(o) = &orbit {
            let mut rec = self.valve.save();
            for (x, d) in rec.x.iter_mut().zip(&o.zi) {
                *x += d;
            }
            self.valve.restore(&rec)?;
        }
        let period = n_per as f64 * self.h;
        // A period longer than the slowest decay: settle a few of them first, so that the
        // first period already repeats (one period at low frequency is expensive).
        if let (Some((tau, _)), Some(_)) = (modes, &orbit) {
            if period >= tau {
                self.steps((SETTLE_TAUS * tau / self.h).ceil() as usize, false)?;
            }
        }
        let r_linear = modes.map_or(1.0, |(tau, _)| (-period / tau).exp());
        let mut conv = Convergence::new(tol, r_linear);
        let n = lin.scales.len();
        loop {
            let start = self.valve.state().to_vec();
            let (mut lo, mut hi) = (start.clone(), start.clone());
            let (mut tw, mut xw) = (Vec::with_capacity(n_per), Vec::with_capacity(n_per));
            self.states.clear();
            for _ in 0..n_per {
                let (t, x) = self.sample();
                tw.push(t);
                xw.push(x);
                if self.keep_states {
                    self.states.push(self.valve.state().to_vec());
                }
                self.step(t)?;
                for (i, &x) in self.valve.state()[..n].iter().enumerate() {
                    lo[i] = lo[i].min(x);
                    hi[i] = hi[i].max(x);
                }
            }
            let defect = periodic::periodicity_defect(
                &start,
                self.valve.state(),
                &lo,
                &hi,
                &lin.scales,
                PERIODIC_FLOOR,
            );
            let phasor = sine_fit(&tw, &xw, self.w / (2.0 * PI)).map(|f| f.phasor());
            if conv.done(defect, phasor) || self.k + n_per > max_steps {
                return Ok((tw, xw));
            }
        }
    }
}

/// When a periodic test has converged, from period to period: either the whole state
/// repeats to `tol` allowing for the slowest linear decay per period `r` (the transient
/// left is the change over a period times `r / (1 - r)`), or the fitted output phasor
/// changes by less than `tol / 10`, or by an amount whose geometric tail (with the decay
/// ratio measured from the last two changes, or the slowest linear mode's if slower) is
/// below `tol`.
struct Convergence {
    tol: f64,
    r_linear: f64,
    last_phasor: Option<crate::signal::Complex>,
    last_change: Option<f64>,
}

impl Convergence {
    fn new(tol: f64, r_linear: f64) -> Self {
        Convergence {
            tol,
            r_linear,
            last_phasor: None,
            last_change: None,
        }
    }

    fn done(&mut self, defect: f64, phasor: Option<crate::signal::Complex>) -> bool {
        let r = self.r_linear;
        if r < 1.0 && defect * r / (1.0 - r) <= self.tol && defect <= self.tol {
            return true;
        }
        let Some(c) = phasor else { return false };
        let change = self.last_phasor.map(|p| {
            let d = crate::signal::Complex::new(c.re - p.re, c.im - p.im);
            d.abs() / c.abs().max(f64::MIN_POSITIVE)
        });
        let done = match (change, self.last_change) {
            (Some(d), _) if d <= self.tol / 10.0 => true,
            (Some(d), Some(d0)) => {
                // A slow mode of small weight can hide behind a fast one's decay: never
                // assume a faster decay than the slowest linear mode's.
                let r = (d / d0).max(self.r_linear);
                r < 1.0 && d * r / (1.0 - r) <= self.tol
            }
            _ => false,
        };
        self.last_phasor = Some(c);
        self.last_change = change.or(self.last_change);
        done
    }
}

/// A periodic test runs at most this many times the steps of the fixed one.
const PERIODIC_MAX_FACTOR: usize = 4;

/// A state's swing counts at least this fraction of its typical scale in the
/// periodicity test.
const PERIODIC_FLOOR: f64 = 1e-3;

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
