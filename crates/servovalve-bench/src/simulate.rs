//! The model core's own run of an input file: `servovalve simulate`.
//!
//! An input CSV with the header `time,u_cmd,i_in,p_S,p_T,p_A,p_B` (SI units, absolute
//! pressures; columns in any order) gives the inputs at given times. They are held piecewise
//! constant from one row to the next (zero-order hold at each communication point, as an FMI
//! importer without input interpolation does). The model starts at the first row's time with
//! [`Servovalve::initialize`], reports its outputs there, then after every communication
//! step. The communication points are the rows' times, or, with a fixed `step`, the grid
//! `t0 + k step` up to `stop`; the input in force at a point is the last row at or before it.
//! This is the reference that the FMU tests (fmpy) compare with.
//!
//! Limits, checked before anything runs: every input value must lie in the range that
//! modelDescription.xml declares for it (e.g. u_cmd in [-10, 10] V, pressures in [0, 1e9]
//! Pa), and a run has at most [`MAX_POINTS`] communication points. Rows are written to the
//! output as they are computed (nothing grows with the length of the run) through a
//! temporary file that replaces the output only at the end, so a failed run leaves no
//! truncated file; the output may not be the input file.

use std::path::Path;

use std::io::Write;

use servovalve::params::Parameters;
use servovalve::valve::{Inputs, ModelError, Outputs, Servovalve};
use servovalve::variables::{by_name, Causality, VarType, VARIABLES};
use servovalve_data::files::{self, AtomicFile};
use servovalve_data::table::{self, DataError, Table};

/// Most communication points of one run (t0 included): 2 million, about 1 GB of output CSV.
pub const MAX_POINTS: usize = 2_000_000;

/// The input columns of a simulation input file, in the model's order.
pub const INPUT_COLUMNS: [&str; 7] = ["time", "u_cmd", "i_in", "p_S", "p_T", "p_A", "p_B"];

/// Why a run could not be done.
#[derive(Debug)]
pub enum RunError {
    Data(DataError),
    /// A `NAME=VALUE` that is not a settable parameter or not a valid value.
    BadParameter(String),
    /// The step/stop options do not make a communication grid.
    BadOptions(String),
    /// The model refused the parameters or an input, or the solver failed, at time `t`.
    Model {
        t: f64,
        error: ModelError,
    },
}

impl std::fmt::Display for RunError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            RunError::Data(e) => write!(f, "{e}"),
            RunError::BadParameter(s) | RunError::BadOptions(s) => write!(f, "{s}"),
            RunError::Model { t, error } => {
                write!(f, "model error at t = {t} s: {}", model_error_text(error))
            }
        }
    }
}

impl std::error::Error for RunError {}

impl From<DataError> for RunError {
    fn from(e: DataError) -> Self {
        RunError::Data(e)
    }
}

/// One line for a model error.
pub fn model_error_text(e: &ModelError) -> String {
    e.to_string()
}

/// Sets one parameter by its XML name from text (`NAME=VALUE` on the command line).
pub fn set_parameter(p: &mut Parameters, name: &str, value: &str) -> Result<(), RunError> {
    let def = by_name(name)
        .ok_or_else(|| RunError::BadParameter(format!("unknown parameter '{name}'")))?;
    if def.causality != Causality::Parameter {
        return Err(RunError::BadParameter(format!(
            "'{name}' is not a settable parameter (it is {})",
            match def.causality {
                Causality::Input => "an input",
                Causality::Output => "an output",
                Causality::Parameter => "a parameter",
                Causality::CalculatedParameter => "a calculated parameter",
                Causality::Local => "a local variable",
            }
        )));
    }
    let ok = match def.ty {
        VarType::Real => {
            let v: f64 = value.trim().parse().map_err(|_| {
                RunError::BadParameter(format!("parameter {name}: '{value}' is not a number"))
            })?;
            p.set_real(def.vr, v)
        }
        VarType::Integer => {
            let v: i32 = value.trim().parse().map_err(|_| {
                RunError::BadParameter(format!("parameter {name}: '{value}' is not an integer"))
            })?;
            p.set_integer(def.vr, v)
        }
        VarType::Boolean => false,
    };
    if ok {
        Ok(())
    } else {
        Err(RunError::BadParameter(format!(
            "parameter '{name}' cannot be set"
        )))
    }
}

/// Applies `NAME=VALUE` assignments to a parameter set.
pub fn apply_assignments(p: &mut Parameters, assignments: &[String]) -> Result<(), RunError> {
    for a in assignments {
        let (n, v) = a
            .split_once('=')
            .ok_or_else(|| RunError::BadParameter(format!("'{a}' is not NAME=VALUE")))?;
        set_parameter(p, n.trim(), v)?;
    }
    Ok(())
}

/// Names of the model outputs, in XML order (the output file's columns after `time`).
pub fn output_names() -> Vec<&'static str> {
    VARIABLES
        .iter()
        .filter(|v| v.causality == Causality::Output)
        .map(|v| v.name)
        .collect()
}

/// The value of the output called `name` (booleans as 0/1), or None for an unknown name.
pub fn output_value(o: &Outputs, name: &str) -> Option<f64> {
    let def = VARIABLES
        .iter()
        .find(|v| v.name == name && v.causality == Causality::Output)?;
    match def.ty {
        VarType::Boolean => o.boolean(def.vr).map(|b| if b { 1.0 } else { 0.0 }),
        _ => o.real(def.vr),
    }
}

/// Input rows read from a file: times and the inputs in force from each time on.
#[derive(Debug, Clone)]
pub struct InputSchedule {
    pub times: Vec<f64>,
    pub inputs: Vec<Inputs>,
}

impl InputSchedule {
    /// The inputs in force at `t` (the last row at or before it; the first row before t0).
    pub fn at(&self, t: f64) -> Inputs {
        let k = self.times.partition_point(|&ti| ti <= t);
        self.inputs[k.saturating_sub(1)]
    }
}

/// Reads and checks a simulation input file.
pub fn read_inputs(path: &Path) -> Result<InputSchedule, DataError> {
    let t = table::read_csv(path)?;
    schedule_from_table(&t)
}

fn schedule_from_table(t: &Table) -> Result<InputSchedule, DataError> {
    let mut idx = [0usize; 7];
    for (k, name) in INPUT_COLUMNS.iter().enumerate() {
        idx[k] = t.index(name).ok_or_else(|| {
            DataError::new(
                &t.file,
                Some(t.header_line),
                Some(name),
                format!(
                    "missing column (the header must have {})",
                    INPUT_COLUMNS.join(",")
                ),
            )
        })?;
    }
    if t.rows.is_empty() {
        return Err(DataError::new(&t.file, None, None, "no data rows"));
    }
    t.check_increasing(idx[0])?;
    for (k, name) in INPUT_COLUMNS.iter().enumerate().skip(1) {
        let def = by_name(name).expect("an input of the model");
        let (lo, hi) = (def.min.unwrap_or(f64::MIN), def.max.unwrap_or(f64::MAX));
        if let Some(row) = t.rows.iter().position(|r| !(lo..=hi).contains(&r[idx[k]])) {
            return Err(t.error_at(
                row,
                idx[k],
                format!(
                    "{name} = {} is outside its declared range [{lo:e}, {hi:e}] {}",
                    t.rows[row][idx[k]],
                    def.unit.unwrap_or("")
                ),
            ));
        }
    }
    let times = t.column(idx[0]);
    let inputs = t
        .rows
        .iter()
        .map(|r| Inputs {
            u_cmd: r[idx[1]],
            i_in: r[idx[2]],
            p_S: r[idx[3]],
            p_T: r[idx[4]],
            p_A: r[idx[5]],
            p_B: r[idx[6]],
            ..Inputs::default()
        })
        .collect();
    Ok(InputSchedule { times, inputs })
}

/// The communication points of a run: the rows' times, or the uniform grid `t0 + k step`
/// (computed when needed, never stored).
#[derive(Debug, Clone, PartialEq)]
pub enum Grid {
    Rows(Vec<f64>),
    Uniform { t0: f64, step: f64, points: usize },
}

impl Grid {
    /// Number of communication points.
    pub fn len(&self) -> usize {
        match self {
            Grid::Rows(t) => t.len(),
            Grid::Uniform { points, .. } => *points,
        }
    }
    /// Whether there is no point at all.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// The `k`-th communication point.
    pub fn at(&self, k: usize) -> f64 {
        match self {
            Grid::Rows(t) => t[k],
            Grid::Uniform { t0, step, .. } => t0 + k as f64 * step,
        }
    }
}

/// The communication points: the rows' times, or `t0 + k step` up to `stop`; at most
/// [`MAX_POINTS`] of them.
pub fn communication_grid(
    s: &InputSchedule,
    step: Option<f64>,
    stop: Option<f64>,
) -> Result<Grid, RunError> {
    let t0 = s.times[0];
    let stop = stop.unwrap_or(*s.times.last().unwrap_or(&t0));
    if !stop.is_finite() || stop < t0 {
        return Err(RunError::BadOptions(format!(
            "--stop {stop} is before the first input time {t0}"
        )));
    }
    let too_many = |n: f64| {
        RunError::BadOptions(format!(
            "{n:.0} communication points, more than the limit of {MAX_POINTS}: choose a larger --step or an earlier --stop, or split the run"
        ))
    };
    match step {
        None => {
            let t: Vec<f64> = s.times.iter().copied().filter(|&t| t <= stop).collect();
            if t.len() > MAX_POINTS {
                return Err(too_many(t.len() as f64));
            }
            Ok(Grid::Rows(t))
        }
        Some(h) => {
            if !(h.is_finite() && h > 0.0) {
                return Err(RunError::BadOptions(format!(
                    "--step {h} must be a positive number"
                )));
            }
            // Counted in floating point first: a huge count never reaches an integer.
            let n = ((stop - t0) / h * (1.0 + 1e-12)).floor();
            if n.is_nan() || n + 1.0 > MAX_POINTS as f64 {
                return Err(too_many(n + 1.0));
            }
            Ok(Grid::Uniform {
                t0,
                step: h,
                points: n as usize + 1,
            })
        }
    }
}

/// Runs the model over the grid and gives `sink` one row per communication point: time,
/// outputs. `progress(done, total)` is called every 1000 points.
pub fn run(
    params: Parameters,
    s: &InputSchedule,
    grid: &Grid,
    mut progress: impl FnMut(usize, usize),
    mut sink: impl FnMut(&[f64]) -> Result<(), RunError>,
) -> Result<usize, RunError> {
    let names = output_names();
    let t0 = grid.at(0);
    let mut valve = Servovalve::new(params).map_err(|error| RunError::Model { t: t0, error })?;
    valve
        .set_inputs(s.at(t0))
        .map_err(|error| RunError::Model { t: t0, error })?;
    valve.initialize(t0);
    let row = |v: &Servovalve, t: f64| {
        let o = v.outputs();
        let mut r = vec![t];
        r.extend(
            names
                .iter()
                .map(|n| output_value(&o, n).unwrap_or(f64::NAN)),
        );
        r
    };
    sink(&row(&valve, t0))?;
    for k in 1..grid.len() {
        let (ta, tb) = (grid.at(k - 1), grid.at(k));
        valve
            .set_inputs(s.at(ta))
            .map_err(|error| RunError::Model { t: ta, error })?;
        valve.advance_to(tb).map_err(|error| RunError::Model {
            t: valve.time(),
            error,
        })?;
        sink(&row(&valve, tb))?;
        if k % 1000 == 0 {
            progress(k, grid.len());
        }
    }
    progress(grid.len(), grid.len());
    Ok(grid.len())
}

/// The whole `simulate` job: read, run, write. Returns the number of rows written and
/// whether an existing output file was replaced.
pub fn simulate_file(
    input: &Path,
    output: &Path,
    assignments: &[String],
    step: Option<f64>,
    stop: Option<f64>,
    progress: impl FnMut(usize, usize),
) -> Result<(usize, bool), RunError> {
    let file_error =
        |e: files::FileError| RunError::Data(DataError::new(&e.path, None, None, e.message));
    files::refuse_same_file(input, output).map_err(file_error)?;
    let mut p = Parameters::default();
    apply_assignments(&mut p, assignments)?;
    let s = read_inputs(input)?;
    let grid = communication_grid(&s, step, stop)?;
    let mut out = AtomicFile::create(output).map_err(file_error)?;
    let mut cols = vec!["time"];
    cols.extend(output_names());
    let write_error = |e: std::io::Error| {
        RunError::Data(DataError::new(
            output,
            None,
            None,
            format!("cannot write: {e}"),
        ))
    };
    writeln!(out.writer(), "{}", cols.join(",")).map_err(write_error)?;
    let n = run(p, &s, &grid, progress, |r| {
        table::write_row(out.writer(), r).map_err(write_error)
    })?;
    let replaced = out.commit().map_err(file_error)?;
    Ok((n, replaced))
}
