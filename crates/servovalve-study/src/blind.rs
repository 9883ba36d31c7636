//! The blind study of the diagnosis (issue 10, item 7): hidden-effect data that are not an
//! inverse crime. Shared by the full study (`examples/blind_study.rs`, run by
//! `tools/bench/blind_diagnosis.sh`) and the CI test on a reduced grid
//! (`tests/analysis_blind.rs`).
//!
//! For each [`Case`] a hidden "true" valve is built: the effect(s) at a physically typical
//! value that is **not** one of the diagnosis' scan values (`typical / 4`, `typical`,
//! `4 typical` of [`diagnose::EFFECTS`]), and the base parameters [`PERTURBED`] each 5 %
//! off their defaults, up or down as a seeded [`Rng`] says (different per case). Its data
//! set is made by the synthetic generator ([`synth`], `servovalve make-dataset`) through
//! another path than the fit uses: fixed settling from rest instead of the periodic start,
//! twice as many communication steps, solver tolerance 1e-8 instead of 1e-4, longer windows
//! ([`blind_sine_test`]; the command is interpolated as in the fit, a smooth command, because
//! the midpoint hold's staircase dithers the hysteresis, a physical difference); the
//! recording is `x_s_meas` (what a bench records, through the sensor filter when there is
//! one); noise 0.05 dB / 0.3 deg; a blocked-port leakage curve as the shipped
//! configuration has. The diagnosis then runs from [`Parameters::default`] with the default
//! options, as a user would.
//!
//! The other path alone moves the data by little: against the fast test, at most 2e-4 dB
//! and 7e-3 deg from 10 Hz to 1 kHz (`tests/synth_sine_test.rs`), far below the noise. It
//! rules out that the fit succeeds only because it re-runs the generator's numbers; what
//! the diagnosis must cope with is the rest: a valve that is not its start set (seven
//! parameters off, only some of which the data determine), the recording through the
//! sensor, the noise, and effects at values it does not scan. Each case also reports the
//! size of its effects' signature in its data ([`signature`]): an effect whose signature is
//! below the noise cannot be named by any diagnosis, and such a case would test nothing.
//!
//! **Acceptance** ([`accept`]), as the issue states:
//!
//! - no effect: [`Verdict::NoEffect`], and the calibrated base model within 0.5 dB / 6 deg
//!   RMS on the held-out band (the start set is 5 % off; calibrating it is the diagnosis'
//!   job);
//! - one effect or a pair: the verdict names it (`Verdict::Named(id)`; a pair is named
//!   `"a+b"`, the ids in the order of [`diagnose::EFFECTS`]), or reports it
//!   [`Verdict::Ambiguous`] only with genuine look-alikes ([`LOOK_ALIKES`]) and a separating
//!   test; every hidden parameter within 10 % in the truth's candidate
//!   ([`Diagnosis::candidate`]); the extended model within 0.5 dB / 6 deg RMS on the
//!   held-out band ([`Diagnosis::held_rms_extended`]).
//!
//! **Information limit** ([`information_limit`], `blind/information.rs`): for each hidden
//! parameter, the 95 % interval an ideal estimator would reach at the truth on the case's
//! training points and noise. Where it is wider than 10 %, the acceptance asks for more than
//! the data hold, and the failure says so; the follow-up cases ("at low amplitudes") test
//! the same valves with the data the separating test asks for.
//!
//! `blind/report.rs` writes the results: a line per case, a Markdown table with each
//! case's ranking and base calibration against the truth, and JSON.

use std::path::Path;

use serde_json::{json, Map, Value};

mod information;
mod report;
pub use information::{information_limit, posterior_sd, Limit};
pub use report::{
    base_recovery, beyond_the_data, confusion_table, limits_text, line, markdown, ranking_text,
    to_json, truth_text, verdict_text,
};

use servovalve::params::Parameters;
use servovalve::variables::by_name;
use servovalve_bench::rng::Rng;
use servovalve_bench::synth;
use servovalve_data::data::{self, Dataset};
use servovalve_ident::diagnose::{
    self, diagnose, DiagnoseOptions, Diagnosis, EffectId, Hypothesis, LookAlike, Verdict,
};
use EffectId::{Air, Coil, Delay, Eddy, FlapperMode, Friction, Hysteresis, Sensor};

/// A hidden effect: its id (of [`diagnose::EFFECTS`]), the parameter and the true value.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hidden {
    pub id: EffectId,
    pub parameter: &'static str,
    pub value: f64,
}

/// One case of the study: a name, the hidden effects (none, one or two) and the seed of
/// its base-parameter perturbation and noise.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Case {
    pub name: &'static str,
    pub hidden: &'static [Hidden],
    pub seed: u64,
    /// The bench's supply pressure (Pa, absolute; tank at 1 bar).
    pub supply_Pa: f64,
    /// The test the diagnosis' separating test asks for, where the grid does not
    /// determine the hidden parameter within 10 % ([`information_limit`]): other amplitudes
    /// (%) and a higher upper frequency (Hz) than the study's grid; None: the grid's.
    pub amplitudes_pct: Option<&'static [f64]>,
    pub f_max_Hz: Option<f64>,
    /// Supply pressures (Pa, absolute) at which every amplitude is measured again, besides
    /// `supply_Pa` (entrained air's separating test); empty: none.
    pub extra_supplies_Pa: &'static [f64],
    /// The relative perturbation of each of [`PERTURBED`] ([`PERTURBATION`] but in the
    /// cases of a valve farther from its nominal set, issue 17's failures).
    pub perturbation: f64,
}

impl Case {
    /// The grid of this case's data: the study's, with the case's own amplitudes and upper
    /// frequency where it has them.
    pub fn grid(&self, study: &Grid) -> Grid {
        Grid {
            amplitudes_pct: self
                .amplitudes_pct
                .map_or(study.amplitudes_pct.clone(), |a| a.to_vec()),
            f_max_Hz: self.f_max_Hz.unwrap_or(study.f_max_Hz),
            ..study.clone()
        }
    }
}

/// A case on the study's grid.
const fn case_on_grid(
    name: &'static str,
    hidden: &'static [Hidden],
    seed: u64,
    supply_Pa: f64,
) -> Case {
    Case {
        name,
        hidden,
        seed,
        supply_Pa,
        amplitudes_pct: None,
        f_max_Hz: None,
        extra_supplies_Pa: &[],
        perturbation: PERTURBATION,
    }
}

/// The low amplitudes (% of the rated stroke) of the separating test of an
/// amplitude-dependent effect (hysteresis, friction: largest at small amplitude).
pub const LOW_AMPLITUDES: [f64; 3] = [1.0, 3.0, 10.0];

const fn h(id: EffectId, parameter: &'static str, value: f64) -> Hidden {
    Hidden {
        id,
        parameter,
        value,
    }
}

/// The rated supply pressure of the D765 class (Pa, absolute): every case's but air's
/// (entrained air shows at low pressure only: its case is a bench at 20 bar).
pub const P_S: f64 = 21.1e6;
/// The tank pressure (Pa, absolute).
pub const P_T: f64 = 1e5;

/// The full set: every effect of `effects.md` (friction at two values), none, and two
/// pairs. Values typical for a two-stage valve of the D765 class (`effects.md`, the
/// parameters' descriptions in `modelDescription.xml`) and off the scan values (in
/// brackets):
///
/// - delay: tau_d = 160 us, a digital driver's sampling and hold (25, 100, 400 us);
/// - eddy: tau_m = 0.3 ms, typical 0.2 ms (50, 200, 800 us);
/// - coil: L_c = 80 mH with the default driver (80 Ohm, 548 Ohm gain: corner 1.25 kHz),
///   typical 50 mH (12.5, 50, 200 mH);
/// - hysteresis: w_h = 3 % and 1 % of i_max = 80 mA, the cases (0.1, 0.4, 1.6 mA);
/// - flapper_mode: m_f = 15 g, typical 10 g (2.5, 10, 40 g);
/// - sensor: f_sensor = 1.1 kHz, the recorded failure, typical 1.5 kHz (375 Hz,
///   1.5 kHz, 6 kHz);
/// - friction: F_c = 2.3 N, about the 2 N but not the scan's 2 N (0.5, 2, 8 N);
///   its signature is at the noise level (0.025 dB / 0.31 deg RMS, 0.6 deg at most), so
///   also 5 N (0.055 dB / 0.67 deg RMS, 1.3 deg at most): in a stiff position loop the
///   spool's friction shows little;
/// - air: 5 % entrained air at 1 bar, a poorly bled pilot stage (0.25, 1, 4 %), on a bench
///   at 20 bar supply (a low-pressure test, as `effects.md`'s separating test asks): at the
///   rated 211 bar the air is compressed to nothing, and even 20 % changes the responses by
///   at most 0.05 dB / 0.22 deg (the noise; 2 %: 0.005 dB / 0.03 deg), so that no
///   diagnosis could see it; at 35 bar 5 % changes them by 0.12 dB / 0.34 deg RMS, at 20
///   bar by 0.34 dB / 1.06 deg RMS, 1.24 dB / 3.2 deg at most ([`signature`]);
/// - pairs: delay 120 us with a 900 Hz sensor filter; eddy 0.25 ms with a 13 g flapper;
/// - follow-ups: the valves of hysteresis 1 % and of both frictions (same seeds: the same
///   valve and noise stream) tested at the separating test's low amplitudes
///   [`LOW_AMPLITUDES`] instead of 10, 40, 100 %. On the grid their hidden
///   parameter is beyond what the data determine (95 % information limits of w_h +-50 %,
///   F_c +-55 % and +-32 %, [`information_limit`]); at 1, 3, 10 % they are determined to
///   +-4.5 %, +-6.9 % and +-4.3 %, and the case asks what a user would do on the
///   diagnosis' advice. The pair delay+sensor (tau_d +-13 % on the grid) is followed
///   up with the band to 2 kHz (its further test: frequencies up to twice the top one),
///   where tau_d is determined to +-8.3 %. Air (+-40 % at 20 bar: the air fraction trades
///   against the oil's bulk modulus) is followed up with every amplitude measured again at
///   half the supply (10.5 bar), its further test: +-8.5 % with both.
pub const CASES: [Case; 21] = [
    case_on_grid("none", &[], 101, P_S),
    case_on_grid("delay", &[h(Delay, "tau_d", 1.6e-4)], 102, P_S),
    case_on_grid("eddy", &[h(Eddy, "tau_m", 3e-4)], 103, P_S),
    case_on_grid("coil", &[h(Coil, "L_c", 0.08)], 104, P_S),
    case_on_grid("hysteresis 3 %", &[h(Hysteresis, "w_h", 2.4e-3)], 105, P_S),
    case_on_grid("hysteresis 1 %", &[h(Hysteresis, "w_h", 8e-4)], 106, P_S),
    case_on_grid("flapper_mode", &[h(FlapperMode, "m_f", 0.015)], 107, P_S),
    case_on_grid("sensor", &[h(Sensor, "f_sensor", 1100.0)], 108, P_S),
    case_on_grid("friction", &[h(Friction, "F_c", 2.3)], 109, P_S),
    case_on_grid("friction 5 N", &[h(Friction, "F_c", 5.0)], 113, P_S),
    case_on_grid("air", &[h(Air, "air_fraction", 0.05)], 110, AIR_SUPPLY),
    case_on_grid(
        "delay+sensor",
        &[h(Delay, "tau_d", 1.2e-4), h(Sensor, "f_sensor", 900.0)],
        111,
        P_S,
    ),
    case_on_grid(
        "eddy+flapper_mode",
        &[h(Eddy, "tau_m", 2.5e-4), h(FlapperMode, "m_f", 0.013)],
        112,
        P_S,
    ),
    low_amplitudes(
        "hysteresis 1 % at low amplitudes",
        &[h(Hysteresis, "w_h", 8e-4)],
        106,
    ),
    low_amplitudes(
        "friction at low amplitudes",
        &[h(Friction, "F_c", 2.3)],
        109,
    ),
    low_amplitudes(
        "friction 5 N at low amplitudes",
        &[h(Friction, "F_c", 5.0)],
        113,
    ),
    Case {
        f_max_Hz: Some(2e3),
        ..case_on_grid(
            "delay+sensor to 2 kHz",
            &[h(Delay, "tau_d", 1.2e-4), h(Sensor, "f_sensor", 900.0)],
            111,
            P_S,
        )
    },
    Case {
        extra_supplies_Pa: &[AIR_SECOND_SUPPLY],
        ..case_on_grid(
            "air at two supply pressures",
            &[h(Air, "air_fraction", 0.05)],
            110,
            AIR_SUPPLY,
        )
    },
    // Issue 17's failures (item 8), made by this path: a single delay of 0.25 ms on a valve
    // 12 % off its nominal set (the joint fit stopped with K_m and K_t at 15 and 23 % and
    // lost to pairs), and a delay with a flapper mode (named "eddy+flapper_mode" before:
    // a pair's members were not expanded over their look-alikes).
    Case {
        perturbation: FAR_PERTURBATION,
        ..case_on_grid(
            "delay 0.25 ms on a base 12 % off",
            &[h(Delay, "tau_d", 2.5e-4)],
            114,
            P_S,
        )
    },
    case_on_grid(
        "delay+flapper_mode",
        &[h(Delay, "tau_d", 1.8e-4), h(FlapperMode, "m_f", 0.014)],
        115,
        P_S,
    ),
    Case {
        perturbation: FAR_PERTURBATION,
        ..case_on_grid(
            "eddy+flapper_mode on a base 12 % off",
            &[h(Eddy, "tau_m", 2.5e-4), h(FlapperMode, "m_f", 0.013)],
            116,
            P_S,
        )
    },
];

/// The perturbation of the cases of a valve far from its nominal set (issue 17: 10 to
/// 15 %).
pub const FAR_PERTURBATION: f64 = 0.12;

/// The air case's bench supply (Pa, absolute) and the second supply of its follow-up, half
/// way to the tank (what the diagnosis' further test for air asks for).
pub const AIR_SUPPLY: f64 = 2e6;
pub const AIR_SECOND_SUPPLY: f64 = 0.5 * (AIR_SUPPLY + P_T);

/// The same valve as the case with `seed` tested at [`LOW_AMPLITUDES`], the separating test
/// of an amplitude-dependent effect.
const fn low_amplitudes(name: &'static str, hidden: &'static [Hidden], seed: u64) -> Case {
    Case {
        amplitudes_pct: Some(&LOW_AMPLITUDES),
        ..case_on_grid(name, hidden, seed, P_S)
    }
}

/// The case with this name.
pub fn case(name: &str) -> Option<&'static Case> {
    CASES.iter().find(|c| c.name == name)
}

/// The base parameters perturbed in every case, each by [`PERTURBATION`] up or down.
pub const PERTURBED: [&str; 7] = ["K_m", "K_t", "B_f", "m_s", "B_s", "K_r", "beta"];
/// The relative perturbation of each of [`PERTURBED`].
pub const PERTURBATION: f64 = 0.05;

/// Effects that the data of this study cannot tell apart, accepted as
/// [`Verdict::Ambiguous`] with each other (and only with each other):
///
/// - **eddy and coil**: both a first-order lag of the torque, independent of amplitude;
///   `effects.md` says to report them as one class unless the coil driver's voltage limit
///   shows (large amplitude at high frequency, above this study's 1 kHz with the default
///   24 V).
/// - **hysteresis and friction**: both amplitude-dependent, largest at small amplitude,
///   nearly independent of frequency; `effects.md` separates them by friction's threshold,
///   which shows in a time series at small amplitude, and the study's data sets carry
///   frequency responses only (as the diagnosis reads).
///
/// - **delay and sensor**: both lags inside the position loop whose phase grows linearly
///   with frequency well below the filter's corner. With the default split (training up to
///   80 % of the log band, 400 Hz here), a second-order filter (damping 0.7) at
///   `f_sensor` = 1.1 kHz is a delay of `1.4 / (2 pi f_sensor)` to 0.2 deg and 0.002 dB
///   up to 200 Hz and to 1.2 deg and 0.05 dB at 400 Hz (on the recording alone): the
///   bench's noise but for the top training points, where the calibrated base parameters
///   and the delay's own value take up the rest. They part above the training band (at
///   1 kHz by 9 deg and 2 dB), which is the
///   separating test. Accepting them as ambiguous is what the issue asks ("never name the
///   wrong one with a clear margin"): its recorded failure was the sensor *named* as a
///   delay.
///
/// Not accepted as look-alikes: the first-order lags (eddy, coil) with a delay or a sensor
/// (a first-order lag loses gain in the training band already), and everything with the
/// flapper mode (a resonance) or air (which softens the pilot stage). A pair is ambiguous
/// only with pairs of the same classes, member by member.
/// They are the diagnosis' catalogue's classes ([`LookAlike`], one column of
/// [`diagnose::EFFECTS`]).
pub const LOOK_ALIKES: [LookAlike; 3] = LookAlike::SHARED;

/// An effect's look-alike class: the first member of its [`LOOK_ALIKES`] class, or itself
/// (an id that names no effect: itself).
pub fn class_of(id: &str) -> &str {
    match EffectId::parse(id) {
        Some(e) if e.effect().look_alike != LookAlike::Alone => {
            e.effect().look_alike.members()[0].name()
        }
        Some(e) => e.name(),
        None => id,
    }
}

/// A candidate id's classes, member by member (a pair `"a+b"` gives both, sorted).
fn classes(id: &str) -> Vec<&str> {
    let mut v: Vec<&str> = match Hypothesis::parse(id) {
        Some(h) if !h.is_base() => h
            .members()
            .into_iter()
            .map(|e| class_of(e.name()))
            .collect(),
        _ => vec![id],
    };
    v.sort();
    v
}

/// The grid of the frequency responses.
#[derive(Debug, Clone, PartialEq)]
pub struct Grid {
    pub amplitudes_pct: Vec<f64>,
    pub f_min_Hz: f64,
    pub f_max_Hz: f64,
    pub points: usize,
}

impl Grid {
    /// The grid: 3 amplitudes (10, 40, 100 %) x 13 frequencies, 10 Hz to 1 kHz.
    pub fn full() -> Self {
        Grid {
            amplitudes_pct: vec![10.0, 40.0, 100.0],
            f_min_Hz: 10.0,
            f_max_Hz: 1000.0,
            points: 13,
        }
    }

    /// The CI grid: 3 amplitudes x 8 frequencies, 10 Hz to 1 kHz.
    pub fn reduced() -> Self {
        Grid {
            points: 8,
            ..Grid::full()
        }
    }
}

/// The data sets' sine test, another path than the diagnosis' fast one
/// ([`servovalve_bench::frf::SineTestConfig::fast`]: periodic start, rtol 1e-4, the normal step): fixed
/// settling from rest, twice the communication steps, solver tolerance 1e-8, settling 5
/// cycles and 0.05 s, fitting 3 cycles and 0.03 s, the command interpolated (a smooth
/// command, as a bench's signal generator gives). As the configuration's `sine_test` block.
///
/// Not the midpoint hold: its staircase (10 kHz steps of the command, steps of the current
/// through the position controller's proportional gain) dithers the hysteresis play
/// operator. That is physics, not numerics (a hysteresis of 3 % of i_max shows 0.015 dB /
/// 0.17 deg less at 10 % stroke and 31.6 Hz with the staircase at half the step, 0.04 dB /
/// 0.29 deg less at the normal step, against 0.3 deg of noise), and data made so would test
/// the diagnosis against a different command, not a different path.
pub fn blind_sine_test() -> Value {
    json!({"hold": servovalve_bench::frf::Hold::Linear.name(), "settle_cycles": 5, "settle_time_s": 0.05, "fit_cycles": 3,
           "fit_time_s": 0.03, "rtol": 1e-8, "step_division": 2})
}

/// A parameter's default value, by name.
pub fn default_of(name: &str) -> f64 {
    let vr = by_name(name).expect("a model parameter").vr;
    Parameters::default()
        .get_real(vr)
        .expect("a real parameter")
}

/// The true base parameters of a case: each of [`PERTURBED`] times `1 +- PERTURBATION`,
/// the sign from the case's seed.
pub fn perturbation(case: &Case) -> Vec<(&'static str, f64)> {
    let mut rng = Rng::new(case.seed ^ 0x5EED_BA5E);
    PERTURBED
        .iter()
        .map(|&n| {
            let s = if rng.uniform() < 0.5 { -1.0 } else { 1.0 };
            (n, default_of(n) * (1.0 + s * case.perturbation))
        })
        .collect()
}

/// The true valve of a case, with or without its hidden effects.
pub fn truth(case: &Case, with_effects: bool) -> Parameters {
    let mut p = Parameters::default();
    let set = |p: &mut Parameters, n: &str, v: f64| {
        assert!(
            p.set_real(by_name(n).expect("a model parameter").vr, v),
            "{n} = {v}"
        );
    };
    for (n, v) in perturbation(case) {
        set(&mut p, n, v);
    }
    if with_effects {
        for e in case.hidden {
            set(&mut p, e.parameter, e.value);
        }
    }
    p
}

/// How large the hidden effects' signature is in the data: the RMS and largest difference
/// (dB, deg) between the true valve with and without them over the grid (fast sine tests,
/// no noise). Against the noise (0.05 dB, 0.3 deg) it says whether the data can show the
/// effect at all.
pub fn signature(case: &Case, grid: &Grid) -> Result<[f64; 4], String> {
    let freqs = servovalve_bench::frf::log_space(grid.f_min_Hz, grid.f_max_Hz, grid.points);
    let cfg = servovalve_bench::frf::SineTestConfig::fast(case.supply_Pa, P_T);
    let run = |p: &Parameters| {
        servovalve_bench::frf::sweep(p, &grid.amplitudes_pct, &freqs, &cfg, &|_, _| {})
            .map_err(|(pt, e)| format!("{} % {} Hz: {e}", pt.amplitude_pct, pt.frequency_Hz))
    };
    let (a, b) = (run(&truth(case, true))?, run(&truth(case, false))?);
    let d: Vec<(f64, f64)> = a
        .iter()
        .zip(&b)
        .flat_map(|(x, y)| x.points.iter().zip(&y.points))
        .map(|(p, q)| (p.gain_dB - q.gain_dB, p.phase_deg - q.phase_deg))
        .collect();
    let rms = |f: &dyn Fn(&(f64, f64)) -> f64| {
        (d.iter().map(|x| f(x).powi(2)).sum::<f64>() / d.len() as f64).sqrt()
    };
    let max = |f: &dyn Fn(&(f64, f64)) -> f64| d.iter().map(|x| f(x).abs()).fold(0.0, f64::max);
    Ok([rms(&|x| x.0), rms(&|x| x.1), max(&|x| x.0), max(&|x| x.1)])
}

/// The noise of the data sets' gain (dB) and phase (deg), as a bench's (the issue's).
pub const GAIN_NOISE_DB: f64 = 0.05;
pub const PHASE_NOISE_DEG: f64 = 0.3;

/// The generator configuration of a case (what `servovalve make-dataset --config` reads).
pub fn config(case: &Case, grid: &Grid) -> Value {
    let mut params = Map::new();
    for (n, v) in perturbation(case) {
        params.insert(n.into(), json!(v));
    }
    for e in case.hidden {
        params.insert(e.parameter.into(), json!(e.value));
    }
    json!({
        "name": format!("blind study: {}", case.name),
        "supply_pressure_Pa": case.supply_Pa,
        "tank_pressure_Pa": P_T,
        "parameters": params,
        "frequency_response": {
            "amplitudes_pct": grid.amplitudes_pct,
            "f_min_Hz": grid.f_min_Hz, "f_max_Hz": grid.f_max_Hz, "points": grid.points,
            "gain_noise_dB": GAIN_NOISE_DB, "phase_noise_deg": PHASE_NOISE_DEG,
            "extra_supply_pressures_Pa": case.extra_supplies_Pa
        },
        "leakage": {"dense_half_width_m": 2e-5, "dense_points": 61, "coarse_points": 21,
                    "noise_lpm": 0.005},
        "sine_test": blind_sine_test(),
    })
}

/// Makes a case's data set in `dir` (the configuration as `config.json`, the data set in
/// `data/`) and loads it.
pub fn make_data(case: &Case, grid: &Grid, dir: &Path) -> Result<Dataset, String> {
    std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let cfg_path = dir.join("config.json");
    let text = serde_json::to_string_pretty(&config(case, grid)).expect("JSON");
    std::fs::write(&cfg_path, text).map_err(|e| format!("{}: {e}", cfg_path.display()))?;
    let cfg = synth::read_config(&cfg_path).map_err(|e| e.to_string())?;
    synth::make_dataset(&cfg, "config.json", &dir.join("data"), case.seed, &|_| {})?;
    data::load(&dir.join("data")).map_err(|e| e.to_string())
}

/// The id the verdict must name: "none", the effect's id, or a pair "a+b" in the order of
/// [`diagnose::EFFECTS`].
pub fn expected_id(case: &Case) -> String {
    match case.hidden {
        [] => "none".into(),
        [e] => e.id.to_string(),
        [a, b] => Hypothesis::pair(a.id, b.id).to_string(),
        more => panic!(
            "{}: a case hides at most two effects, not {}",
            case.name,
            more.len()
        ),
    }
}

/// Held-out RMS limits of the extended model (dB, deg): the paper's validity criterion.
pub const HELD_OUT_LIMIT: (f64, f64) = (0.5, 6.0);
/// Largest relative error of a recovered parameter.
pub const PARAMETER_TOLERANCE: f64 = 0.10;

/// Each hidden parameter as fitted in the truth's candidate (None: not fitted).
pub fn recovered(case: &Case, d: &Diagnosis) -> Vec<(Hidden, Option<diagnose::FittedParameter>)> {
    let id = expected_id(case);
    case.hidden
        .iter()
        .map(|e| {
            let v = d
                .candidate(&id)
                .and_then(|c| c.parameters.iter().find(|p| p.name == e.parameter))
                .cloned();
            (*e, v)
        })
        .collect()
}

/// Whether the ambiguous verdict's hypothesis `x` is a genuine look-alike of the expected
/// `expected`: of the same classes member by member, or (a pair) a pair that differs from
/// it by a member's stand-in (`EffectId::stand_ins`: inside a pair the lags delay, eddy,
/// coil and sensor stand in for each other, issue 17).
fn look_alike_of(x: &str, expected: &str) -> bool {
    if classes(x) == classes(expected) {
        return true;
    }
    match (Hypothesis::parse(x), Hypothesis::parse(expected)) {
        (Some(a), Some(b)) => a.look_alike_pair(b),
        _ => false,
    }
}

/// Why a verdict is not the expected one (`expected_id`; empty: it is, or it is
/// ambiguous only among look-alikes of it with a separating test).
pub fn verdict_failures(expected: &str, v: &Verdict, separating_test: Option<&str>) -> Vec<String> {
    let mut why = vec![];
    match (v, expected) {
        (Verdict::NoEffect, "none") => {}
        (v, "none") => why.push(format!("verdict {}, not no effect", verdict_text(v))),
        (Verdict::Named(n), _) if n == expected => {}
        (Verdict::Ambiguous(ids), _) if ids.iter().any(|x| x == expected) => {
            let foreign: Vec<&str> = ids
                .iter()
                .filter(|x| !look_alike_of(x, expected))
                .map(String::as_str)
                .collect();
            if !foreign.is_empty() {
                why.push(format!(
                    "ambiguous with {}, not genuine look-alikes of {expected}",
                    foreign.join(", ")
                ));
            }
            if separating_test.unwrap_or("").is_empty() {
                why.push("ambiguous without a separating test".into());
            }
        }
        (v, _) => why.push(format!("verdict {}, not {expected}", verdict_text(v))),
    }
    why
}

/// How a case's verdict stands against its truth (issue 17, item 8: the blind study's
/// confusion table), whatever its parameter errors:
///
/// - **right**: the truth named (or "no effect needed" for none);
/// - **honest**: ambiguous among genuine look-alikes of the truth with a separating test
///   ([`verdict_failures`] empty), or "no effect needed" on a hidden effect below the
///   detection limit the diagnosis states for these data (`Diagnosis::detection_limits`);
/// - **partly explained**: no cause named because the best model does not fit
///   (`Verdict::PartlyExplained`), or the effect predicts the held-out band worse than the
///   base (`Verdict::WorseOnHeldOut`);
/// - **confidently wrong**: a cause named that is not the truth, "no effect needed" on an
///   effect the data would show by the diagnosis' own detection limit, or an ambiguity that
///   leaves the truth out or puts it with effects that are not its look-alikes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Standing {
    Right,
    Honest,
    PartlyExplained,
    ConfidentlyWrong,
}

impl Standing {
    pub const ALL: [Standing; 4] = [
        Standing::Right,
        Standing::Honest,
        Standing::PartlyExplained,
        Standing::ConfidentlyWrong,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Standing::Right => "right",
            Standing::Honest => "honest",
            Standing::PartlyExplained => "partly explained",
            Standing::ConfidentlyWrong => "confidently wrong",
        }
    }
}

/// The standing of diagnosis `d` of `case` (see [`Standing`]).
pub fn standing(case: &Case, d: &Diagnosis) -> Standing {
    let expected = expected_id(case);
    match &d.verdict {
        Verdict::NoEffect if case.hidden.is_empty() => Standing::Right,
        Verdict::NoEffect => {
            // Below the stated limit: the hidden value on the "off" side of it, or the
            // effect not detectable within its range at all.
            let below = case.hidden.iter().all(|h| {
                match d.detection_limits.iter().find(|l| l.effect == h.id) {
                    Some(l) => match l.limit {
                        None => true,
                        Some(lim) if l.off_at_max => h.value >= lim,
                        Some(lim) => h.value <= lim,
                    },
                    None => false,
                }
            });
            if below {
                Standing::Honest
            } else {
                Standing::ConfidentlyWrong
            }
        }
        Verdict::Named(n) if *n == expected => Standing::Right,
        Verdict::Named(_) => Standing::ConfidentlyWrong,
        Verdict::Ambiguous(_) => {
            if verdict_failures(&expected, &d.verdict, d.separating_test.as_deref()).is_empty() {
                Standing::Honest
            } else {
                Standing::ConfidentlyWrong
            }
        }
        Verdict::PartlyExplained(_) | Verdict::WorseOnHeldOut(_) => Standing::PartlyExplained,
    }
}

/// Whether value `v` of hidden parameter `e` is off by more than [`PARAMETER_TOLERANCE`].
pub fn misses(e: &Hidden, v: f64) -> bool {
    (v / e.value - 1.0).abs() > PARAMETER_TOLERANCE
}

/// The information limit of `parameter` in `limits` when it is wider than
/// [`PARAMETER_TOLERANCE`] (the data cannot determine it that well).
pub fn beyond_tolerance<'a>(limits: &'a [Limit], parameter: &str) -> Option<&'a Limit> {
    limits
        .iter()
        .find(|l| l.parameter == parameter && l.half_width_95() > PARAMETER_TOLERANCE)
}

/// Why a diagnosis fails the case's acceptance (empty: it passes). A parameter off by more
/// than the tolerance says so, and also when the data do not determine it that well at all
/// (its information limit in `limits`, [`information_limit`], wider than the tolerance).
pub fn accept(case: &Case, d: &Diagnosis, limits: &[Limit]) -> Vec<String> {
    let id = expected_id(case);
    let mut why = verdict_failures(&id, &d.verdict, d.separating_test.as_deref());
    for (e, p) in recovered(case, d) {
        match p.map(|p| p.value) {
            Some(v) if !misses(&e, v) => {}
            Some(v) => why.push(format!(
                "{} = {v:.4e}, {:+.1} % off the hidden {:.4e}{}",
                e.parameter,
                100.0 * (v / e.value - 1.0),
                e.value,
                beyond_tolerance(limits, e.parameter).map_or(String::new(), |l| format!(
                        " (beyond what the data determine: even an ideal estimator's 95 % interval is +-{:.0} %)",
                        100.0 * l.half_width_95()
                    ))
            )),
            None => why.push(format!("no candidate {id} with {} fitted", e.parameter)),
        }
    }
    let (g, p) = d.held_rms_extended;
    if !(g <= HELD_OUT_LIMIT.0 && p <= HELD_OUT_LIMIT.1) {
        why.push(format!(
            "held-out RMS of the extended model {g:.3} dB / {p:.2} deg, limit {} dB / {} deg",
            HELD_OUT_LIMIT.0, HELD_OUT_LIMIT.1
        ));
    }
    why
}

/// One case's result.
#[derive(Debug, Clone)]
pub struct Outcome {
    pub case: Case,
    pub diagnosis: Diagnosis,
    /// Why it fails (empty: it passes).
    pub failures: Vec<String>,
    /// Seconds to make the data set and to diagnose it.
    pub data_s: f64,
    pub diagnose_s: f64,
    /// The hidden effects' signature ([`signature`]: RMS dB, RMS deg, max dB, max deg).
    pub signature: [f64; 4],
    /// The hidden parameters' information limits ([`information_limit`]).
    pub limits: Vec<Limit>,
}

impl Outcome {
    pub fn passed(&self) -> bool {
        self.failures.is_empty()
    }
}

/// Makes the case's data in `dir` and diagnoses it from the defaults, default options.
pub fn run(case: &Case, grid: &Grid, dir: &Path) -> Result<Outcome, String> {
    let grid = &case.grid(grid);
    let t0 = std::time::Instant::now();
    let ds = make_data(case, grid, dir)?;
    let data_s = t0.elapsed().as_secs_f64();
    let t1 = std::time::Instant::now();
    let d = diagnose(&ds, &Parameters::default(), &DiagnoseOptions::default())
        .map_err(|e| format!("{}: diagnosis failed: {e}", case.name))?;
    let signature = signature(case, grid)?;
    let limits = information_limit(case, grid)?;
    Ok(Outcome {
        signature,
        failures: accept(case, &d, &limits),
        limits,
        case: *case,
        diagnosis: d,
        data_s,
        diagnose_s: t1.elapsed().as_secs_f64(),
    })
}
