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

use std::path::Path;

use super::table::{self, DataError, Table};
use servovalve::params::Parameters;
use servovalve::valve::{Inputs, ModelError, Outputs, Servovalve};
use servovalve::variables::{by_name, Causality, VarType, VARIABLES};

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
            "'{name}' is not a settable parameter (it is {:?})",
            def.causality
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
        })
        .collect();
    Ok(InputSchedule { times, inputs })
}

/// The communication points: the rows' times, or `t0 + k step` up to `stop`.
pub fn communication_grid(
    s: &InputSchedule,
    step: Option<f64>,
    stop: Option<f64>,
) -> Result<Vec<f64>, RunError> {
    let t0 = s.times[0];
    let stop = stop.unwrap_or(*s.times.last().unwrap_or(&t0));
    if !stop.is_finite() || stop < t0 {
        return Err(RunError::BadOptions(format!(
            "--stop {stop} is before the first input time {t0}"
        )));
    }
    match step {
        None => Ok(s.times.iter().copied().filter(|&t| t <= stop).collect()),
        Some(h) => {
            if !(h.is_finite() && h > 0.0) {
                return Err(RunError::BadOptions(format!(
                    "--step {h} must be a positive number"
                )));
            }
            let n = ((stop - t0) / h * (1.0 + 1e-12)).floor() as usize;
            if n > 100_000_000 {
                return Err(RunError::BadOptions(format!(
                    "--step {h} gives {n} steps; choose a larger step"
                )));
            }
            Ok((0..=n).map(|k| t0 + k as f64 * h).collect())
        }
    }
}

/// Runs the model over the grid; returns one row per communication point: time, outputs.
/// `progress` is called with the fraction done.
pub fn run(
    params: Parameters,
    s: &InputSchedule,
    grid: &[f64],
    mut progress: impl FnMut(f64),
) -> Result<Vec<Vec<f64>>, RunError> {
    let names = output_names();
    let t0 = grid[0];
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
    let mut rows = vec![row(&valve, t0)];
    for k in 1..grid.len() {
        let (ta, tb) = (grid[k - 1], grid[k]);
        valve
            .set_inputs(s.at(ta))
            .map_err(|error| RunError::Model { t: ta, error })?;
        valve.advance_to(tb).map_err(|error| RunError::Model {
            t: valve.time(),
            error,
        })?;
        rows.push(row(&valve, tb));
        if k % 1000 == 0 {
            progress(k as f64 / grid.len() as f64);
        }
    }
    Ok(rows)
}

/// The whole `simulate` job: read, run, write.
pub fn simulate_file(
    input: &Path,
    output: &Path,
    assignments: &[String],
    step: Option<f64>,
    stop: Option<f64>,
    progress: impl FnMut(f64),
) -> Result<usize, RunError> {
    let mut p = Parameters::default();
    apply_assignments(&mut p, assignments)?;
    let s = read_inputs(input)?;
    let grid = communication_grid(&s, step, stop)?;
    let rows = run(p, &s, &grid, progress)?;
    let mut cols = vec!["time"];
    cols.extend(output_names());
    table::write_csv(output, &cols, &rows).map_err(|e| {
        RunError::Data(DataError::new(
            output,
            None,
            None,
            format!("cannot write: {e}"),
        ))
    })?;
    Ok(rows.len())
}
