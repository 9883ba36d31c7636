//! `servovalve`: the command line of the analysis layer, one command per job.
//!
//! Every command has `--help`, prints progress on stderr (with elapsed time and ETA where
//! the amount of work is known; `\r` only on a terminal), writes machine-readable output
//! (CSV or JSON) beside the human one, and turns any bad argument or bad file into one line
//! on stderr and a non-zero exit code (2 for usage, 1 for a failed job). No user input is
//! unwrapped. Outputs are written through temporary files (never half a file), replacing an
//! existing output is said on stderr, and `simulate` refuses to write over its input.
//! `servovalve --version` names the version and the model (modelDescription GUID).

use std::path::PathBuf;
use std::process::ExitCode;

use serde_json::json;
use servovalve::params::Parameters;
use servovalve_bench::progress::Progress;
use servovalve_bench::{frf, paramset, simulate, synth};
use servovalve_cli::report;
use servovalve_data::{data, defaults, files, table};
use servovalve_ident::{diagnose, leakage};
use servovalve_size::size;

const USAGE: &str = "\
servovalve: simulation and analysis of the two-stage servovalve model

usage: servovalve <command> [options]   (servovalve <command> --help for its options)
       servovalve --version

commands:
  simulate      run the model on an input CSV (time,u_cmd,i_in,p_S,p_T,p_A,p_B)
  bode          frequency response of the model by sine tests (parallel)
  fit-leakage   identify spool metering parameters from a data set's leakage curve (LM)
  compare       simulate every test of a data set and write a report (Markdown, SVG, JSON)
  diagnose      name the effect the base model leaves out of a data set's frequency responses
  make-dataset  generate the synthetic bench data set from a configuration
  size          a parameter set (.json / .ssv) from a datasheet's catalogue figures
  linearize     the linear state-space model (A, B, C, D) at a steady operating point

Every command that takes --param also takes --params FILE (a .json or .csv parameter set, as
written by size or diagnose --params-out); --param given as well overrides it.

The oil: with --param oil_grade=32 (or 46, ISO VG grades) fit-leakage, compare and diagnose
take the data set's oil_temperature_C as T_oil; with the default constant oil (rho, mu)
they warn when it is more than 2 C from 40 C.
";

const SIMULATE_HELP: &str = "\
servovalve simulate --input in.csv --output out.csv [--param NAME=VALUE ...] [--step H] [--stop T]

Runs the model core on the inputs of in.csv (header time,u_cmd,i_in,p_S,p_T,p_A,p_B; SI units,
absolute pressures). Inputs are held constant from one row to the next (zero-order hold).
Without --step the communication points are the rows' times; with --step H they are
t0 + k H up to --stop (default: the last row's time). Writes time and every model output,
by its modelDescription.xml name, at t0 and after each step.

  --input FILE        input CSV
  --output FILE       output CSV
  --param NAME=VALUE  set a parameter by name (repeatable)
  --step H            communication step (s)
  --stop T            stop time (s)

Every input value must lie in its range declared in modelDescription.xml; at most 2,000,000
communication points. The output may not be the input file; an existing output is replaced
only when the run succeeded.
";

/// The help of `bode`, with the defaults of the variable table (modelDescription.xml).
fn bode_help() -> String {
    format!(
        "\
servovalve bode --output resp.csv [--amplitudes 5,40,100] [--f-min 1] [--f-max 1000] [--points 25]
                [--supply {:e}] [--tank {:e}] [--param NAME=VALUE ...] [--json resp.json]

Sine tests on the model in command drive, load ports held at (supply + tank) / 2, gain and
phase of x_s over x_ref = x_s_max u_cmd / {} V after the transient, fitted over an integer
number of periods. Writes CSV frequency_Hz,amplitude_pct,gain_dB,phase_deg (the columns the
Python sweeps use) and, with --json, the same with f_-3dB and f_-90 per amplitude.
The supply and tank defaults are the start values of p_S and p_T (absolute Pa). A sine test
may take at most {:e} communication steps (frequencies from about 1e-3 Hz to 2e7 Hz).
",
        defaults::supply_pressure_Pa(),
        defaults::tank_pressure_Pa(),
        defaults::U_FULL_SCALE,
        frf::MAX_TEST_STEPS as f64
    )
}

const FIT_HELP: &str = "\
servovalve fit-leakage --data DIR [--fit e,d_r,x_10,...] [--param NAME=VALUE ...] [--laws all|model] [--json fit.json]

Fits spool metering parameters (default e,d_r,x_10,x_20,x_30,x_40: those of eqs. 11-12, as in the paper) to the data set's
blocked-port leakage curve by Levenberg-Marquardt from the defaults (plus --param). Parameters
the curve cannot separate are held at their start value and reported as such. Prints the
fitted values with 95 % intervals, the residuals in l/min and the lack-of-fit tests (runs
and lag-1 tests of the residuals by spool position, the residual SD against the noise).
With --laws all (the default) the overlap law is a candidate too: model.md's constant cap,
the model's scaled cap and a smooth laminar/turbulent transition are each fitted (nine fits)
and compared by BIC; the output says which law the curve prefers, the intervals widened
over the laws that fit equally well, and whether the law is in doubt. --laws model fits the
model's law only.
";

const COMPARE_HELP: &str = "\
servovalve compare --data DIR --out REPORT_DIR [--param NAME=VALUE ...]

Simulates every test of the data set and writes REPORT_DIR/report.md (with SVG Bode and
leakage figures) and REPORT_DIR/report.json: gain and phase errors per frequency, the
frequency up to which the model stays within 0.5 dB and 6 deg, time-series estimates (sine
fit, H1) and the leakage fit. The report's files replace those of an earlier report in
REPORT_DIR only when all are written. If the leakage fit fails, the report (complete, with
the failure and simulated with the start parameters) is written and the exit status is 1.
";

const DIAGNOSE_HELP: &str = "\
servovalve diagnose --data DIR [--train-up-to HZ | --hold-out-amplitude PCT | --train-fraction F]
                    [--candidates delay,eddy,...] [--criterion bic|aic] [--margin M] [--pairs K]
                    [--base-uncertainty PCT] [--param NAME=VALUE ...] [--json out.json]
                    [--params-out fitted.json]

Fits each candidate effect (default: every effect of effects.md, delay,eddy,coil,hysteresis,
flapper_mode,sensor,friction,air) to a training part of the data set's frequency responses by Levenberg-Marquardt
(gain errors in dB, phase errors weighted 1 dB ~ 10 deg), ranks them and the base model by an
information criterion (default BIC), names the cause when it wins by the margin (default 10)
or says which candidates explain the data equally well and which test would separate them, and
compares base and extended model on the held-out part (RMS errors before and after); an effect
whose extended model predicts the held-out part worse than the base model is reported as such
and not named. Pairs of effects are tried (the best single effect with each other one that
beats the base model by the margin, and every pair among the K best: default 3; 0: no pairs)
and named only when they beat each member by the margin. The extended model's parameters
get a second interval that includes an assumed uncertainty of the base parameters the data
do not determine (--base-uncertainty, default 5 % each; 0: none). The start is the defaults plus
--param. Split (one of): train up to HZ; hold out the response at PCT %;
train on the lowest fraction F of the log band (default 0.8).
--params-out writes the extended model's parameters that differ from the FMU's start values as
.json, .csv (name,value,unit) or .ssv (SSP parameter set).
";

const MAKE_HELP: &str = "\
servovalve make-dataset --config tools/data/d765-synthetic.json --out tools/data/d765-synthetic [--seed N]

Generates a synthetic bench data set (marked synthetic) from the model configuration and
test list in the config, with seeded measurement noise (default seed 1).
";

const LINEARIZE_HELP: &str = "\
servovalve linearize [--u-cmd V | --i-in A] [--supply P] [--tank P] [--p-A P] [--p-B P]
                     [--param NAME=VALUE ...] [--params FILE] [--json ss.json] [--csv ss.csv]
                     [--bode bode.csv [--f-min 1] [--f-max 1000] [--points 25]]

The valve as a linear state-space model dx/dt = A dx + B du, dy = C dx + D du about the
steady state it settles to at the given inputs (simulated 0.2 s, then Newton's method on
dx/dt = 0 with the analytic Jacobian). A, B, C, D are the model's analytic partial
derivatives there (not differences). States in the solver's order (p_L, p_R, theta_f,
omega_f, x_s, v_s, z_I, then those of any extension switched on); inputs u_cmd (or i_in
with drive_mode = 1), p_S, p_T, p_A, p_B; outputs q_A, q_B, q_S, q_T, x_s, i_tm; SI units,
absolute pressures. Plain pressure ports only (port_mode = 0).

  --u-cmd V / --i-in A   the command (default 0: null)
  --supply, --tank       absolute supply and tank pressure (Pa; default the FMU's start values)
  --p-A, --p-B           load-port pressures (Pa; default their mean)
  --json FILE            names and units, operating point, A, B, C, D, poles
  --csv FILE             matrix,row,column,value (one line per element)
  --bode FILE            the linear model's spool-position response to the command,
                         frequency_Hz,gain_dB,phase_deg, normalised as `bode` does (x_s
                         against x_s_max u_cmd / 10 V), so the two can be overlaid

A linear model is a small-signal model: at null the metering edges' laps (a few um) bend
the laws, so it holds for amplitudes inside them (0.25 % stroke: within 0.002 dB of the
sine test; at 1 %, 0.06 dB).
";

const SIZE_HELP: &str = "\
servovalve size [--datasheet ds.json] [--supply-pressure-bar P] [--rated-flow-lpm Q]
                [--valve-drop-bar DP] [--rated-current-mA I] [--null-leakage-lpm QL]
                [--f-90-Hz F] [--damping Z] [--stroke-mm S] [--current-limit-mA L]
                [--rated-flow-tolerance-pct T ...]
                [--name NAME] [--param NAME=VALUE ...] [--params base.json]
                --out sized.json [--ssv sized.ssv] [--csv sized.csv]

Sizes a parameter set for a valve's catalogue figures: rated flow at a valve drop (full
command, A joined to B, half the drop per land), rated current (holds full stroke, ports
blocked), null leakage (ports blocked, spool + pilot), the -90 deg frequency and the damping
(1 / (2 amplitude ratio) at that frequency) at 5 % stroke, supply pressure (gauge). The
figures come from the datasheet JSON (same keys with _ for -) and/or the flags, which win.
Default tolerances: rated flow 10 % (catalogue), rated current 5 %, null leakage, f_90 and
damping 10 %. The base set is the FMU's defaults plus --params/--param (not the sized
parameters x_s_max, x_s_stop, w, x_10..x_40, K_m, K_b, i_max, K_p, K_I, B_f).

Every figure of the sized set is simulated again and checked; a figure that cannot be met
is an error naming it (exit 1) and nothing is written. --out writes .json (parameters,
datasheet, operating point, figures; readable by --params and by fmpy as start values),
--ssv an SSP 1.0 parameter set, --csv name,value,unit.
";

/// A failed command: a usage error (exit 2) or a job error (exit 1), as one line.
enum Failure {
    Usage(String),
    Job(String),
}

/// Parsed `--name value` options of one command.
struct Options {
    values: Vec<(String, String)>,
    flags: Vec<String>,
}

impl Options {
    /// Parses `args` given the options that take a value and the flags (no value).
    fn parse(args: &[String], with_value: &[&str], flags: &[&str]) -> Result<Options, Failure> {
        let mut o = Options {
            values: vec![],
            flags: vec![],
        };
        let mut it = args.iter();
        while let Some(a) = it.next() {
            let (name, inline) = match a.split_once('=') {
                Some((n, v)) if n.starts_with("--") => (n.to_string(), Some(v.to_string())),
                _ => (a.clone(), None),
            };
            if !name.starts_with("--") {
                return Err(Failure::Usage(format!("unexpected argument '{a}'")));
            }
            let key = &name[2..];
            if with_value.contains(&key) {
                let v = match inline {
                    Some(v) => v,
                    None => it
                        .next()
                        .cloned()
                        .ok_or_else(|| Failure::Usage(format!("option --{key} needs a value")))?,
                };
                o.values.push((key.to_string(), v));
            } else if flags.contains(&key) && inline.is_none() {
                o.flags.push(key.to_string());
            } else {
                return Err(Failure::Usage(format!("unknown option '{a}' (see --help)")));
            }
        }
        Ok(o)
    }
    fn get(&self, key: &str) -> Option<&str> {
        self.values
            .iter()
            .rev()
            .find(|(k, _)| k == key)
            .map(|(_, v)| v.as_str())
    }
    fn all(&self, key: &str) -> Vec<String> {
        self.values
            .iter()
            .filter(|(k, _)| k == key)
            .map(|(_, v)| v.clone())
            .collect()
    }
    fn required(&self, key: &str) -> Result<&str, Failure> {
        self.get(key)
            .ok_or_else(|| Failure::Usage(format!("missing required option --{key}")))
    }
    fn path(&self, key: &str) -> Result<PathBuf, Failure> {
        self.required(key).map(PathBuf::from)
    }
    fn number(&self, key: &str) -> Result<Option<f64>, Failure> {
        match self.get(key) {
            None => Ok(None),
            Some(s) => match s.trim().parse::<f64>() {
                Ok(v) if v.is_finite() => Ok(Some(v)),
                _ => Err(Failure::Usage(format!(
                    "--{key}: '{s}' is not a finite number"
                ))),
            },
        }
    }
}

/// Says on stderr that an existing output file was replaced.
fn replaced(path: &std::path::Path, was: bool) {
    if was {
        eprintln!("note: replaced the existing {}", files::shown_path(path));
    }
}

fn cmd_simulate(args: &[String]) -> Result<(), Failure> {
    let o = Options::parse(
        args,
        &["input", "output", "param", "params", "step", "stop"],
        &[],
    )?;
    let (input, output) = (o.path("input")?, o.path("output")?);
    let (step, stop) = (o.number("step")?, o.number("stop")?);
    let mut bar: Option<Progress> = None;
    let (n, was) = simulate::simulate_file(
        &input,
        &output,
        &assignments(&o)?,
        step,
        stop,
        |done, total| {
            bar.get_or_insert_with(|| Progress::new("simulate", "points", total))
                .update(done)
        },
    )
    .map_err(|e| Failure::Job(e.to_string()))?;
    if let Some(b) = &bar {
        b.finish(n);
    }
    eprintln!("simulate: wrote {n} rows to {}", files::shown_path(&output));
    replaced(&output, was);
    Ok(())
}

/// The parameter assignments of `--params FILE` (if given) and then of every `--param`.
fn assignments(o: &Options) -> Result<Vec<String>, Failure> {
    let mut a = match o.get("params") {
        Some(f) => paramset::read_assignments(std::path::Path::new(f)).map_err(Failure::Usage)?,
        None => vec![],
    };
    a.extend(o.all("param"));
    Ok(a)
}

fn params_from(o: &Options) -> Result<Parameters, Failure> {
    let mut p = Parameters::default();
    simulate::apply_assignments(&mut p, &assignments(o)?)
        .map_err(|e| Failure::Usage(e.to_string()))?;
    // Every range and relation before any work: a usage error, not a model failure later.
    servovalve::params::check(&p).map_err(|e| Failure::Usage(e.to_string()))?;
    Ok(p)
}

fn number_list(o: &Options, key: &str, default: &[f64]) -> Result<Vec<f64>, Failure> {
    match o.get(key) {
        None => Ok(default.to_vec()),
        Some(s) => s
            .split(',')
            .map(|x| {
                x.trim()
                    .parse::<f64>()
                    .ok()
                    .filter(|v| v.is_finite() && *v > 0.0)
            })
            .collect::<Option<Vec<f64>>>()
            .ok_or_else(|| {
                Failure::Usage(format!(
                    "--{key}: '{s}' is not a comma-separated list of positive numbers"
                ))
            }),
    }
}

fn write_json(path: &std::path::Path, v: &serde_json::Value) -> Result<(), Failure> {
    let text = serde_json::to_string_pretty(v).expect("serialisable") + "\n";
    let was =
        files::write_atomic(path, text.as_bytes()).map_err(|e| Failure::Job(e.to_string()))?;
    replaced(path, was);
    Ok(())
}

fn cmd_bode(args: &[String]) -> Result<(), Failure> {
    let o = Options::parse(
        args,
        &[
            "output",
            "json",
            "amplitudes",
            "f-min",
            "f-max",
            "points",
            "supply",
            "tank",
            "param",
            "params",
        ],
        &[],
    )?;
    let out = o.path("output")?;
    let p = params_from(&o)?;
    let amps = number_list(&o, "amplitudes", &[5.0, 40.0, 100.0])?;
    if let Some(a) = amps.iter().find(|a| **a > 100.0) {
        return Err(Failure::Usage(format!(
            "--amplitudes: {} % is beyond the rated stroke",
            table::format_value(*a)
        )));
    }
    if let Some((_, a)) = amps
        .iter()
        .enumerate()
        .find(|(i, a)| amps[..*i].contains(a))
    {
        return Err(Failure::Usage(format!(
            "--amplitudes: {} % is given twice",
            table::format_value(*a)
        )));
    }
    let (f_min, f_max) = (
        o.number("f-min")?.unwrap_or(1.0),
        o.number("f-max")?.unwrap_or(1000.0),
    );
    let n = o.number("points")?.unwrap_or(25.0);
    if !(f_min > 0.0 && f_max >= f_min && (1.0..=10000.0).contains(&n)) {
        return Err(Failure::Usage(
            "need 0 < --f-min <= --f-max and 1 <= --points <= 10000".into(),
        ));
    }
    let cfg = frf::SineTestConfig::new(
        o.number("supply")?
            .unwrap_or_else(defaults::supply_pressure_Pa),
        o.number("tank")?.unwrap_or_else(defaults::tank_pressure_Pa),
    );
    for f in [f_min, f_max] {
        frf::check_point(amps[0], f, &cfg).map_err(|e| Failure::Usage(e.to_string()))?;
    }
    let freqs = frf::log_space(f_min, f_max, n as usize);
    let bar = Progress::new("bode", "sine tests", amps.len() * freqs.len());
    let resp = frf::sweep(&p, &amps, &freqs, &cfg, &|d, _| bar.update(d)).map_err(|(pt, e)| {
        Failure::Job(format!(
            "model failed at {} % and {} Hz: {e}",
            table::format_value(pt.amplitude_pct),
            table::format_value(pt.frequency_Hz)
        ))
    })?;
    bar.finish(amps.len() * freqs.len());
    let rows: Vec<Vec<f64>> = resp
        .iter()
        .flat_map(|r| {
            r.points
                .iter()
                .map(move |p| vec![p.frequency_Hz, r.amplitude_pct, p.gain_dB, p.phase_deg])
        })
        .collect();
    let was = table::write_csv(
        &out,
        &["frequency_Hz", "amplitude_pct", "gain_dB", "phase_deg"],
        &rows,
    )
    .map_err(|e| Failure::Job(e.to_string()))?;
    replaced(&out, was);
    for r in &resp {
        let f = |v: Option<f64>| {
            v.map(|f| format!("{f:.0} Hz"))
                .unwrap_or_else(|| "not reached".into())
        };
        println!(
            "{:5.1} % stroke: f_-3dB {}, f_-90deg {}",
            r.amplitude_pct,
            f(r.f_3dB),
            f(r.f_90)
        );
    }
    if let Some(j) = o.get("json") {
        let v = json!({"supply_pressure_Pa": cfg.p_S, "tank_pressure_Pa": cfg.p_T, "load_pressure_Pa": cfg.p_A, "responses": resp.iter().map(|r| json!({
            "amplitude_pct": r.amplitude_pct, "f_3dB_Hz": r.f_3dB, "f_90_Hz": r.f_90,
            "points": r.points.iter().map(|p| json!({"frequency_Hz": p.frequency_Hz, "amplitude_pct": r.amplitude_pct, "gain_dB": p.gain_dB, "phase_deg": p.phase_deg})).collect::<Vec<_>>()
        })).collect::<Vec<_>>()});
        write_json(std::path::Path::new(j), &v)?;
    }
    Ok(())
}

fn cmd_fit_leakage(args: &[String]) -> Result<(), Failure> {
    let o = Options::parse(
        args,
        &["data", "fit", "param", "params", "laws", "json"],
        &[],
    )?;
    let all_laws = match o.get("laws").unwrap_or("all") {
        "all" => true,
        "model" => false,
        other => {
            return Err(Failure::Usage(format!(
                "--laws must be 'all' or 'model', not '{other}'"
            )))
        }
    };
    let ds = data::load(&o.path("data")?).map_err(|e| Failure::Job(e.to_string()))?;
    let mut p = params_from(&o)?;
    let mut opts = leakage::FitOptions::default();
    if let Some(names) = o.get("fit") {
        opts.names = names
            .split(',')
            .map(|s| s.trim().to_string())
            .filter(|s| !s.is_empty())
            .collect();
    }
    let curve = ds.leakage.first().ok_or_else(|| {
        Failure::Job(format!(
            "{}: the data set has no leakage curve",
            files::shown_path(&ds.dir)
        ))
    })?;
    announce(&ds);
    apply_oil(&mut p, &ds)?;
    eprintln!(
        "fit-leakage: fitting {} to {} points",
        opts.names.join(","),
        curve.q_leak_m3s.len()
    );
    // Progress: the fit's length is not known in advance (Levenberg-Marquardt, holds,
    // profiles, the laws), so the model's curve evaluations are counted, with the time, on a
    // line at the 1st, 2nd, 4th, 8th ... evaluation (a long curve is minutes of work).
    let evaluations = std::sync::Arc::new(std::sync::atomic::AtomicUsize::new(0));
    let t0 = std::time::Instant::now();
    let (p_s, p_t) = (ds.supply_pressure_Pa, ds.tank_pressure_Pa);
    let counted = |law: leakage::OverlapLaw| -> Box<leakage::LeakageModel> {
        let curve_model = leakage::model_leakage_law(law, p_s, p_t);
        let evaluations = evaluations.clone();
        Box::new(move |q: &Parameters, x_s: &[f64]| {
            let r = curve_model(q, x_s);
            let n = 1 + evaluations.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
            if n.is_power_of_two() {
                eprintln!(
                    "fit-leakage: evaluation {n} of the {}-point curve, {} elapsed",
                    x_s.len(),
                    servovalve_bench::progress::human(t0.elapsed())
                );
            }
            r
        })
    };
    let x_s = curve.positions(p.x_s_max);
    let failed = |e: leakage::FitError| {
        Failure::Job(format!(
            "{}: leakage fit: {e}",
            files::shown_path(&curve.file)
        ))
    };
    let (fit, laws) = if all_laws {
        let models: Vec<(leakage::OverlapLaw, Box<leakage::LeakageModel>)> =
            leakage::OverlapLaw::ALL
                .iter()
                .map(|&l| (l, counted(l)))
                .collect();
        let refs: Vec<(leakage::OverlapLaw, &leakage::LeakageModel)> =
            models.iter().map(|(l, m)| (*l, m.as_ref())).collect();
        let c = leakage::compare_laws_with(&refs, &p, &x_s, &curve.q_leak_m3s, &opts)
            .map_err(failed)?;
        (c.model_fit().clone(), Some(c))
    } else {
        let model = counted(leakage::OverlapLaw::MODEL);
        let fit = leakage::fit_leakage(model.as_ref(), &p, &x_s, &curve.q_leak_m3s, &opts)
            .map_err(failed)?;
        (fit, None)
    };
    print!("{}", leakage_text(&fit));
    if let Some(c) = &laws {
        print!("{}", laws_text(c));
    }
    if let Some(j) = o.get("json") {
        let mut v = leakage_json(&fit);
        v["synthetic"] = json!(ds.synthetic);
        v["laws"] = laws
            .as_ref()
            .map(report::law_comparison_json)
            .unwrap_or(serde_json::Value::Null);
        write_json(std::path::Path::new(j), &v)?;
    }
    Ok(())
}

/// The law comparison for a reader: each law's criterion, the preference, the findings and
/// the widened intervals.
fn laws_text(c: &leakage::LawComparison) -> String {
    let mut s = format!(
        "overlap law: the curve prefers {} ({}); the law is {}\n",
        c.preferred.name(),
        c.preferred.description(),
        if c.law_in_doubt {
            "IN DOUBT"
        } else {
            "not in doubt"
        }
    );
    for f in &c.findings {
        s += &format!("  {f}\n");
    }
    for f in &c.fits {
        s += &format!(
            "  {:18} {} {:+8.1}{} (residual SD {:.4} l/min, {} free){}{}\n",
            f.law.name(),
            c.criterion,
            f.delta_bic,
            if f.equally_good {
                ", fits equally well"
            } else {
                ""
            },
            f.fit.residual_sd_lpm,
            f.free,
            if f.fit.lack_of_fit {
                ", LACK OF FIT"
            } else {
                ""
            },
            if f.law == c.model_law {
                ", the model's law"
            } else {
                ""
            }
        );
    }
    for (l, e) in &c.failed {
        s += &format!("  {:18} failed: {e}\n", l.name());
    }
    s += &format!(
        "  intervals widened over the laws within {} of {} of the best and the model's law:\n",
        c.margin, c.criterion
    );
    for w in &c.widened {
        s += &format!(
            "  {:16} {:12.5e}, model's law [{:.4e}, {:.4e}], widened [{:.4e}, {:.4e}]{}\n",
            w.name,
            w.value,
            w.ci_low,
            w.ci_high,
            w.widened_low,
            w.widened_high,
            if w.disagree {
                " (the laws disagree)"
            } else {
                ""
            }
        );
    }
    s
}

/// The leakage fit for a reader: residuals against the noise, warnings first, the values.
fn leakage_text(fit: &leakage::LeakageFit) -> String {
    let mut s = String::new();
    for w in &fit.warnings {
        s += &format!("WARNING: {w}\n");
    }
    s += &format!(
        "residuals: mean {:.4} l/min, max {:.4} l/min (start: mean {:.4}, max {:.4}); residual SD {:.4} l/min, the curve's noise {} (ratio {})\n",
        fit.mean_error_lpm,
        fit.max_error_lpm,
        fit.start_mean_error_lpm,
        fit.start_max_error_lpm,
        fit.residual_sd_lpm,
        fit.noise_lpm.map(|n| format!("{n:.4} l/min")).unwrap_or_else(|| "unknown".into()),
        fit.noise_ratio.map(|r| format!("{r:.2}")).unwrap_or_else(|| "-".into()),
    );
    s += &format!(
        "noise from {}; residual structure by spool position: {}, {} (each at p < {})\n",
        match fit.noise_source {
            Some(leakage::NoiseSource::Repeats) => "the repeat measurements' scatter",
            Some(leakage::NoiseSource::Differences) => {
                "differences of neighbouring points (no repeats: may be inflated by the curve's bends)"
            }
            None => "nothing (too few points)",
        },
        fit.structure
            .runs
            .map(|t| format!(
                "runs test {} runs, {:.1} +- {:.1} expected, p = {:.2e}{}",
                t.runs,
                t.expected,
                t.sd,
                t.p_value,
                if fit.structure.runs_fail() {
                    " FAILS"
                } else {
                    ""
                }
            ))
            .unwrap_or_else(|| "no runs test (one sign)".into()),
        fit.structure
            .lag1
            .map(|t| format!(
                "lag-1 autocorrelation {:.2}, z = {:.1} against the noise, p = {:.2e}{}",
                t.autocorrelation,
                t.z,
                t.p_value,
                if fit.structure.lag1_fail() {
                    " FAILS"
                } else {
                    ""
                }
            ))
            .unwrap_or_else(|| "no lag-1 test (no noise estimate)".into()),
        fit.structure.alpha
    );
    let trust = if fit.intervals_trustworthy {
        ""
    } else {
        " (NOT trustworthy, see the warning)"
    };
    for f in &fit.fitted {
        let open = match (f.open_low, f.open_high) {
            (true, true) => ", open at both ends",
            (true, false) => ", open below",
            (false, true) => ", open above",
            _ => "",
        };
        let assign = if f.assignment_open {
            ", in one assignment of the laps to the ports"
        } else {
            ""
        };
        s += &format!(
            "  {:8} {:12.5e} (start {:.4e}), 95 % interval [{:.4e}, {:.4e}] ({}{open}{assign}){trust}\n",
            f.name, f.value, f.start, f.ci_low, f.ci_high, f.method.name()
        );
    }
    if !fit.combinations.is_empty() {
        s += "  determined whatever the assignment of the laps to the ports:\n";
    }
    for c in &fit.combinations {
        s += &format!(
            "  {:16} {:12.5e}, 95 % interval [{:.4e}, {:.4e}] ({}){trust}\n",
            c.label,
            c.value,
            c.ci_low,
            c.ci_high,
            c.method.name()
        );
    }
    for h in &fit.held {
        s += &format!("  {:8} held at {:.4e}: {}\n", h.name, h.value, h.reason);
    }
    for a in &fit.ambiguities {
        s += &format!("  ambiguous: {a}\n");
    }
    s
}

/// The leakage fit as JSON (the CLI's and the report's).
fn leakage_json(fit: &leakage::LeakageFit) -> serde_json::Value {
    report::leakage_json(fit)
}

fn cmd_compare(args: &[String]) -> Result<(), Failure> {
    let o = Options::parse(args, &["data", "out", "param", "params"], &[])?;
    let ds = data::load(&o.path("data")?).map_err(|e| Failure::Job(e.to_string()))?;
    let out = o.path("out")?;
    let mut p = params_from(&o)?;
    announce(&ds);
    apply_oil(&mut p, &ds)?;
    let total: usize = ds.frequency_response.iter().map(|f| f.points.len()).sum();
    let bar = Progress::new("compare", "sine tests", total);
    let c =
        report::compare_with_progress(&ds, &p, &|m| bar.line(&format!("compare: {m}")), &|d, _| {
            bar.update(d)
        })
        .map_err(Failure::Job)?;
    bar.finish(total);
    let was = report::write_report(&ds, &c, &out).map_err(Failure::Job)?;
    if was > 0 {
        eprintln!(
            "note: replaced the earlier report in {}",
            files::shown_path(&out)
        );
    }
    for a in &c.amplitudes {
        let f = |v: Option<f64>| {
            v.map(|f| format!("{f:.0} Hz"))
                .unwrap_or_else(|| "-".into())
        };
        println!(
            "{} stroke: model within 0.5 dB / 6 deg up to {} (first violation {})",
            a.label(),
            f(a.valid_up_to_hz),
            f(a.first_violation_hz)
        );
    }
    println!("report: {}", files::shown_path(out.join("report.md")));
    if let Some(Err(e)) = c.leakage.iter().find(|l| l.is_err()) {
        return Err(Failure::Job(format!(
            "{e} (the report in {} says so and simulates with the start parameters)",
            files::shown_path(&out)
        )));
    }
    Ok(())
}

fn cmd_diagnose(args: &[String]) -> Result<(), Failure> {
    let o = Options::parse(
        args,
        &[
            "data",
            "train-up-to",
            "hold-out-amplitude",
            "train-fraction",
            "candidates",
            "criterion",
            "margin",
            "pairs",
            "base-uncertainty",
            "param",
            "params",
            "json",
            "params-out",
        ],
        &[],
    )?;
    let data_dir = o.path("data")?;
    let mut p = params_from(&o)?;
    let mut opts = diagnose::DiagnoseOptions::default();
    let splits: Vec<diagnose::Split> = [
        o.number("train-up-to")?.map(diagnose::Split::TrainUpTo),
        o.number("hold-out-amplitude")?
            .map(diagnose::Split::HoldOutAmplitude),
        o.number("train-fraction")?
            .map(diagnose::Split::BandFraction),
    ]
    .into_iter()
    .flatten()
    .collect();
    match splits.as_slice() {
        [] => {}
        [s] => opts.split = *s,
        _ => {
            return Err(Failure::Usage(
                "give at most one of --train-up-to, --hold-out-amplitude, --train-fraction".into(),
            ))
        }
    }
    if let Some(c) = o.get("candidates") {
        opts.candidates = c
            .split(',')
            .map(|s| s.trim().to_string())
            .filter(|s| !s.is_empty())
            .collect();
        if let Some(bad) = opts
            .candidates
            .iter()
            .find(|c| diagnose::effect(c).is_none())
        {
            return Err(Failure::Usage(format!(
                "--candidates: unknown effect '{bad}' (known: {})",
                diagnose::EFFECTS
                    .iter()
                    .map(|e| e.name())
                    .collect::<Vec<_>>()
                    .join(", ")
            )));
        }
    }
    opts.criterion = match o.get("criterion").map(|s| s.trim().to_lowercase()) {
        None => opts.criterion,
        Some(s) if s == "bic" => diagnose::Criterion::Bic,
        Some(s) if s == "aic" => diagnose::Criterion::Aic,
        Some(s) => {
            return Err(Failure::Usage(format!(
                "--criterion: '{s}' is neither bic nor aic"
            )))
        }
    };
    if let Some(m) = o.number("margin")? {
        opts.margin = m;
    }
    if let Some(k) = o.number("pairs")? {
        if !(0.0..=8.0).contains(&k) || k.fract() != 0.0 {
            return Err(Failure::Usage(format!(
                "--pairs: {k} is not a whole number from 0 to 8 (of how many best single effects pairs are tried; 0: none)"
            )));
        }
        opts.pairs = k as usize;
    }
    if let Some(u) = o.number("base-uncertainty")? {
        if !(0.0..=50.0).contains(&u) {
            return Err(Failure::Usage(format!(
                "--base-uncertainty: {u} is not a percentage from 0 to 50 (the assumed uncertainty of each uncalibrated base parameter)"
            )));
        }
        opts.base_uncertainty = u / 100.0;
    }
    let params_out = o.get("params-out").map(PathBuf::from);
    if let Some(path) = &params_out {
        let ext = path
            .extension()
            .map(|e| e.to_string_lossy().to_lowercase())
            .unwrap_or_default();
        if !["json", "csv", "ssv"].contains(&ext.as_str()) {
            return Err(Failure::Usage(format!(
                "--params-out: '{}' must end in .json, .csv or .ssv",
                files::shown_path(path)
            )));
        }
    }
    let ds = data::load(&data_dir).map_err(|e| Failure::Job(e.to_string()))?;
    announce(&ds);
    apply_oil(&mut p, &ds)?;
    // The diagnosis's own lines, with the elapsed time; while the candidates are fitted
    // each line carries an ETA from the candidates done so far.
    let t0 = std::time::Instant::now();
    let d = diagnose::diagnose_with_log(&ds, &p, &opts, &|m| {
        eprintln!(
            "diagnose: [{} elapsed] {m}",
            servovalve_bench::progress::human(t0.elapsed())
        )
    })
    .map_err(|e| Failure::Job(e.to_string()))?;
    print!("{}", diagnose::summary(&d));
    if let Some(j) = o.get("json") {
        write_json(std::path::Path::new(j), &diagnose::to_json(&d))?;
    }
    if let Some(path) = &params_out {
        diagnose::write_parameter_set(path, &d).map_err(Failure::Job)?;
        println!("parameter set ({}): {}", d.chosen, files::shown_path(path));
    }
    Ok(())
}

fn cmd_size(args: &[String]) -> Result<(), Failure> {
    let keys = size::datasheet::keys();
    let flags: Vec<String> = keys.iter().map(|k| k.replace('_', "-")).collect();
    let mut with_value: Vec<&str> = vec!["datasheet", "param", "params", "out", "ssv", "csv"];
    with_value.extend(flags.iter().map(String::as_str));
    let o = Options::parse(args, &with_value, &[])?;
    let out = o.path("out")?;
    let outputs: Vec<(PathBuf, &str)> = [
        Some((out, "json")),
        o.get("ssv").map(|s| (PathBuf::from(s), "ssv")),
        o.get("csv").map(|s| (PathBuf::from(s), "csv")),
    ]
    .into_iter()
    .flatten()
    .collect();
    for (path, ext) in &outputs {
        if paramset::extension(path) != *ext {
            return Err(Failure::Usage(format!(
                "'{}' must end in .{ext}",
                files::shown_path(path)
            )));
        }
    }
    let mut entries = match o.get("datasheet") {
        Some(f) => size::datasheet::Entries::from_file(std::path::Path::new(f))
            .map_err(|e| Failure::Job(e.to_string()))?,
        None => size::datasheet::Entries::default(),
    };
    for (k, flag) in keys.iter().zip(&flags) {
        if let Some(v) = o.get(flag) {
            entries
                .set_text(k, v)
                .map_err(|e| Failure::Usage(e.to_string()))?;
        }
    }
    let ds = entries
        .datasheet()
        .map_err(|e| Failure::Usage(format!("datasheet: {e}")))?;
    let assignments = assignments(&o)?;
    if let Some(a) = assignments.iter().find(|a| {
        size::SIZED
            .iter()
            .any(|n| a.split('=').next().map(str::trim) == Some(n))
    }) {
        return Err(Failure::Usage(format!("'{a}': this parameter is what the sizing sets from the datasheet; leave it out of the base set")));
    }
    let mut base = Parameters::default();
    simulate::apply_assignments(&mut base, &assignments)
        .map_err(|e| Failure::Usage(e.to_string()))?;
    let t0 = std::time::Instant::now();
    let sized = size::size(&ds, &base, &|m| {
        eprintln!(
            "[{} elapsed] {m}",
            servovalve_bench::progress::human(t0.elapsed())
        )
    })
    .map_err(|e| Failure::Job(e.to_string()))?;
    print!("{}", sized.summary());
    let set = sized.parameter_set();
    for (path, _) in &outputs {
        let was = paramset::write(path, &set).map_err(Failure::Job)?;
        replaced(path, was);
        println!("wrote {}", files::shown_path(path));
    }
    Ok(())
}

fn cmd_make_dataset(args: &[String]) -> Result<(), Failure> {
    let o = Options::parse(args, &["config", "out", "seed"], &[])?;
    let (config, out) = (o.path("config")?, o.path("out")?);
    let seed = match o.get("seed") {
        None => 1,
        Some(s) => s
            .trim()
            .parse::<u64>()
            .map_err(|_| Failure::Usage(format!("--seed: '{s}' is not a non-negative integer")))?,
    };
    let cfg = synth::read_config(&config).map_err(|e| Failure::Job(e.to_string()))?;
    let total = cfg.amplitudes_pct.len() * cfg.frequencies_hz.len();
    let bar = Progress::new("make-dataset", "sine tests", total);
    synth::make_dataset_with_progress(
        &cfg,
        &config.to_string_lossy(),
        &out,
        seed,
        &|m| bar.line(&format!("make-dataset: {m}")),
        &|d, _| bar.update(d),
    )
    .map_err(Failure::Job)?;
    println!(
        "wrote {} (synthetic, seed {seed})",
        files::shown_path(out.join("dataset.json"))
    );
    Ok(())
}

/// What every command that reads a data set says first: that it is synthetic, if it is,
/// and the reader's warnings.
/// The data set's oil temperature into the parameter set (`T_oil`, when `oil_grade` is
/// set), with a line saying what it did; a warning when the model keeps its constant oil
/// although the data set's is not at 40 C.
fn apply_oil(p: &mut Parameters, ds: &data::Dataset) -> Result<(), Failure> {
    match servovalve_data::oil::apply_manifest_oil(p, ds)
        .map_err(|e| Failure::Job(e.to_string()))?
    {
        None => {}
        Some(servovalve_data::oil::OilNote::Law(s)) => eprintln!("{s}"),
        Some(servovalve_data::oil::OilNote::Warning(s)) => eprintln!("warning: {s}"),
    }
    Ok(())
}

fn announce(ds: &data::Dataset) {
    if ds.synthetic {
        println!(
            "SYNTHETIC DATA: {} was generated by a model, not measured.",
            ds.name
        );
    }
    for w in &ds.warnings {
        eprintln!("warning: {w}");
    }
}

#[allow(non_snake_case)]
fn cmd_linearize(args: &[String]) -> Result<(), Failure> {
    use servovalve::valve::Inputs;
    use servovalve_bench::linear;
    let o = Options::parse(
        args,
        &[
            "u-cmd", "i-in", "supply", "tank", "p-A", "p-B", "param", "params", "json", "csv",
            "bode", "f-min", "f-max", "points",
        ],
        &[],
    )?;
    let p = params_from(&o)?;
    let p_S = o
        .number("supply")?
        .unwrap_or_else(defaults::supply_pressure_Pa);
    let p_T = o.number("tank")?.unwrap_or_else(defaults::tank_pressure_Pa);
    let mid = 0.5 * (p_S + p_T);
    let u = Inputs {
        u_cmd: o.number("u-cmd")?.unwrap_or(0.0),
        i_in: o.number("i-in")?.unwrap_or(0.0),
        p_S,
        p_T,
        p_A: o.number("p-A")?.unwrap_or(mid),
        p_B: o.number("p-B")?.unwrap_or(mid),
        ..Inputs::default()
    };
    // Every input inside its declared range (an FMU would clamp it; a linear model about a
    // clamped point would not be the one asked for), the supply above the tank.
    for (name, v) in [
        ("u-cmd", u.u_cmd),
        ("i-in", u.i_in),
        ("supply", u.p_S),
        ("tank", u.p_T),
        ("p-A", u.p_A),
        ("p-B", u.p_B),
    ] {
        let var = match name {
            "u-cmd" => "u_cmd",
            "i-in" => "i_in",
            "supply" => "p_S",
            "tank" => "p_T",
            "p-A" => "p_A",
            _ => "p_B",
        };
        let row = servovalve::variables::VARIABLES
            .iter()
            .find(|r| r.name == var)
            .expect("an input of the variable table");
        if let (Some(lo), Some(hi)) = (row.min, row.max) {
            if !(lo..=hi).contains(&v) {
                return Err(Failure::Usage(format!(
                    "--{name}: {} is outside the declared range of {var}, {} to {} {}",
                    table::format_value(v),
                    table::format_value(lo),
                    table::format_value(hi),
                    row.unit.unwrap_or("")
                )));
            }
        }
    }
    if u.p_S <= u.p_T {
        return Err(Failure::Usage(format!(
            "--supply {} Pa must be above --tank {} Pa",
            table::format_value(u.p_S),
            table::format_value(u.p_T)
        )));
    }
    let ss = linear::linearize(&p, &u).map_err(|e| match e {
        linear::LinearError::Unsupported(m) => Failure::Usage(m),
        e => Failure::Job(e.to_string()),
    })?;
    let l = &ss.lin;
    println!(
        "linearize: {} states, {} inputs, {} outputs at the steady state (scaled residual {:.1e})",
        l.states.len(),
        l.inputs.len(),
        l.outputs.len(),
        ss.residual
    );
    for ((name, unit), y) in l.outputs.iter().zip(&ss.y0) {
        println!("  {name} = {y:.6e} {unit}");
    }
    println!("poles (natural frequency, damping ratio):");
    for pole in ss.poles().iter().filter(|p| p.im >= 0.0) {
        let w = pole.norm();
        let zeta = if w > 0.0 { -pole.re / w } else { 1.0 };
        if pole.im == 0.0 {
            println!(
                "  real {:.4e} 1/s ({:.1} Hz)",
                pole.re,
                w / (2.0 * std::f64::consts::PI)
            );
        } else {
            println!(
                "  pair {:.4e} +- {:.4e}j 1/s: {:.1} Hz, damping {:.3}",
                pole.re,
                pole.im,
                w / (2.0 * std::f64::consts::PI),
                zeta
            );
        }
    }
    if let Some(j) = o.get("json") {
        write_json(std::path::Path::new(j), &ss.to_json())?;
    }
    if let Some(c) = o.get("csv") {
        let path = std::path::Path::new(c);
        let was = files::write_atomic(path, ss.to_csv().as_bytes())
            .map_err(|e| Failure::Job(e.to_string()))?;
        replaced(path, was);
    }
    if let Some(b) = o.get("bode") {
        let (f_min, f_max) = (
            o.number("f-min")?.unwrap_or(1.0),
            o.number("f-max")?.unwrap_or(1000.0),
        );
        let n = o.number("points")?.unwrap_or(25.0);
        if !(f_min > 0.0 && f_max >= f_min && (1.0..=10000.0).contains(&n)) {
            return Err(Failure::Usage(
                "need 0 < --f-min <= --f-max and 1 <= --points <= 10000".into(),
            ));
        }
        let input = l.inputs[0].0;
        let scale = if input == "u_cmd" {
            defaults::U_FULL_SCALE / p.x_s_max
        } else {
            1.0 / p.x_s_max
        };
        let mut rows = Vec::new();
        let mut last: Option<f64> = None;
        for f in frf::log_space(f_min, f_max, n as usize) {
            let g = ss
                .frequency_response(f, input, "x_s")
                .map_err(Failure::Job)?
                * scale;
            // Phase unwrapped along frequency, as the sine tests' is.
            let mut ph = g.arg().to_degrees();
            if let Some(prev) = last {
                ph -= 360.0 * ((ph - prev) / 360.0).round();
            }
            last = Some(ph);
            rows.push(vec![f, 20.0 * g.norm().log10(), ph]);
        }
        let path = std::path::Path::new(b);
        let was = table::write_csv(path, &["frequency_Hz", "gain_dB", "phase_deg"], &rows)
            .map_err(|e| Failure::Job(e.to_string()))?;
        replaced(path, was);
    }
    Ok(())
}

/// A subcommand: its arguments after the command's name.
type Command = fn(&[String]) -> Result<(), Failure>;

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let Some(command) = args.first() else {
        eprint!("{USAGE}");
        return ExitCode::from(2);
    };
    let rest = &args[1..];
    let bode = bode_help();
    let (help, run): (&str, Command) = match command.as_str() {
        "simulate" => (SIMULATE_HELP, cmd_simulate),
        "bode" => (&bode, cmd_bode),
        "fit-leakage" => (FIT_HELP, cmd_fit_leakage),
        "compare" => (COMPARE_HELP, cmd_compare),
        "diagnose" => (DIAGNOSE_HELP, cmd_diagnose),
        "make-dataset" => (MAKE_HELP, cmd_make_dataset),
        "size" => (SIZE_HELP, cmd_size),
        "linearize" => (LINEARIZE_HELP, cmd_linearize),
        "-h" | "--help" | "help" => {
            print!("{USAGE}");
            return ExitCode::SUCCESS;
        }
        "-V" | "--version" => {
            println!(
                "servovalve {} (model {}, modelDescription.xml guid {})",
                env!("CARGO_PKG_VERSION"),
                servovalve::variables::MODEL_IDENTIFIER,
                servovalve::variables::GUID
            );
            return ExitCode::SUCCESS;
        }
        other => {
            eprintln!("servovalve: unknown command '{other}' (commands: simulate, bode, fit-leakage, compare, diagnose, make-dataset, size, linearize; see --help)");
            return ExitCode::from(2);
        }
    };
    if rest.iter().any(|a| a == "--help" || a == "-h") {
        print!("{help}");
        return ExitCode::SUCCESS;
    }
    // A panic is a bug, not a user error: one line instead of a backtrace.
    std::panic::set_hook(Box::new(|info| {
        eprintln!("\nservovalve: internal error: {info}")
    }));
    match std::panic::catch_unwind(|| run(rest)) {
        Ok(Ok(())) => ExitCode::SUCCESS,
        Ok(Err(Failure::Usage(m))) => {
            eprintln!("servovalve {command}: {m}");
            ExitCode::from(2)
        }
        Ok(Err(Failure::Job(m))) => {
            eprintln!("servovalve {command}: {m}");
            ExitCode::from(1)
        }
        Err(_) => {
            eprintln!("servovalve {command}: stopped by the internal error above (a bug: please report it with the command line)");
            ExitCode::from(1)
        }
    }
}
