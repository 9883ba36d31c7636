//! The FMI cross-check files shipped inside the .fmu (`documentation/crosscheck/`):
//! an input signal (`servovalve_in.csv`), the FMU's own result for it
//! (`servovalve_ref.csv`) and the experiment settings (`servovalve_ref.opt`).
//!
//! The experiment is a 0-100 % command step followed by a sine about half stroke, at the
//! catalogue's 210 bar (gauge) supply with both ports held at the start pressure: it
//! exercises the pilot stage, the spool loop at the current limit and the metering flows.
//!
//! Inputs follow the cross-check convention an importer applies: linear interpolation
//! between rows, and at a repeated time (a step) the value after the step. The result is
//! produced by running the just-built library through its C API (see `run.rs`), sampled
//! after initialisation and after every communication step, as an importer records it.

use std::fmt::Write as _;

use servovalve::variables::{Causality, VarDef, VarType, GUID, VARIABLES};

use crate::run::Instance;

/// The experiment of the cross-check files.
pub const START: f64 = 0.0;
pub const STOP: f64 = 0.02;
pub const STEP: f64 = 1e-4;
/// Time of the 0-100 % command step, and of the change to the sine.
const T_STEP: f64 = 1e-3;
const T_SINE: f64 = 8e-3;
/// Sine about half stroke: 5 V +- 2.5 V at 250 Hz.
const SINE_MEAN: f64 = 5.0;
const SINE_AMPL: f64 = 2.5;
const SINE_FREQ: f64 = 250.0;

/// The input names, in the order of the input CSV's columns.
pub fn inputs() -> Vec<&'static VarDef> {
    VARIABLES
        .iter()
        .filter(|v| v.causality == Causality::Input)
        .collect()
}

/// The output variables, in the order of the result CSV's columns.
pub fn outputs() -> Vec<&'static VarDef> {
    VARIABLES
        .iter()
        .filter(|v| v.causality == Causality::Output)
        .collect()
}

/// The input table: rows of (time, value of each input in `inputs()` order).
pub fn input_table() -> Vec<(f64, Vec<f64>)> {
    let ins = inputs();
    let start_of = |name: &str| {
        ins.iter()
            .find(|v| v.name == name)
            .and_then(|v| v.start)
            .unwrap_or(0.0)
    };
    let u_cmd = |t: f64| {
        if t < T_STEP {
            0.0
        } else if t < T_SINE {
            10.0
        } else {
            SINE_MEAN + SINE_AMPL * (2.0 * std::f64::consts::PI * SINE_FREQ * (t - T_SINE)).sin()
        }
    };
    let row = |t: f64, u: f64| -> (f64, Vec<f64>) {
        let vals = ins
            .iter()
            .map(|v| {
                if v.name == "u_cmd" {
                    u
                } else {
                    start_of(v.name)
                }
            })
            .collect();
        (t, vals)
    };
    let n = ((STOP - START) / STEP).round() as usize;
    let mut rows = Vec::with_capacity(n + 3);
    for k in 0..=n {
        let t = START + k as f64 * STEP;
        // A step is two rows at the same time: the value before, then the value after.
        for &te in &[T_STEP, T_SINE] {
            if (t - te).abs() < 1e-9 * STEP.max(1.0) {
                rows.push(row(t, u_cmd(t - 0.5 * STEP)));
            }
        }
        rows.push(row(t, u_cmd(t)));
    }
    rows
}

/// The inputs at time t, as an importer takes them from the table: linear interpolation,
/// the value after the step at a repeated time, the last row held after the end.
pub fn sample(table: &[(f64, Vec<f64>)], t: f64) -> Vec<f64> {
    let eps = 1e-9 * STEP;
    let i = table
        .iter()
        .rposition(|(ti, _)| *ti <= t + eps)
        .unwrap_or(0);
    let (t0, v0) = &table[i];
    match table.get(i + 1) {
        Some((t1, v1)) if *t1 > *t0 && t > *t0 => v0
            .iter()
            .zip(v1)
            .map(|(a, b)| a + (b - a) * (t - t0) / (t1 - t0))
            .collect(),
        _ => v0.clone(),
    }
}

fn csv_header(names: &[&str]) -> String {
    let quoted: Vec<String> = names.iter().map(|n| format!("\"{n}\"")).collect();
    quoted.join(",") + "\n"
}

/// The input CSV's text.
pub fn input_csv(table: &[(f64, Vec<f64>)]) -> String {
    let mut names = vec!["time"];
    names.extend(inputs().iter().map(|v| v.name));
    let mut s = csv_header(&names);
    for (t, vals) in table {
        write!(s, "{t:e}").unwrap();
        for v in vals {
            write!(s, ",{v:e}").unwrap();
        }
        s.push('\n');
    }
    s
}

/// The experiment settings, in the cross-check `.opt` form.
pub fn opt_text(rel_tol: f64) -> String {
    format!("StartTime, {START:e}\nStopTime, {STOP:e}\nStepSize, {STEP:e}\nRelTol, {rel_tol:e}\n")
}

/// The relative tolerance the run uses: the solver's default `rtol`.
pub fn rel_tol() -> f64 {
    VARIABLES
        .iter()
        .find(|v| v.name == "rtol")
        .and_then(|v| v.start)
        .unwrap_or(1e-6)
}

/// Runs the library at `lib` on the input table and returns the result CSV's text.
pub fn reference_csv(lib: &std::path::Path, table: &[(f64, Vec<f64>)]) -> Result<String, String> {
    let ins = inputs();
    let outs = outputs();
    let in_vrs: Vec<u32> = ins.iter().map(|v| v.vr).collect();
    let real_vrs: Vec<u32> = outs
        .iter()
        .filter(|v| v.ty == VarType::Real)
        .map(|v| v.vr)
        .collect();
    let bool_vrs: Vec<u32> = outs
        .iter()
        .filter(|v| v.ty == VarType::Boolean)
        .map(|v| v.vr)
        .collect();
    if outs.iter().any(|v| v.ty == VarType::Integer) {
        return Err("the cross-check writer does not handle Integer outputs".into());
    }

    let mut names = vec!["time"];
    names.extend(
        outs.iter()
            .filter(|v| v.ty == VarType::Real)
            .map(|v| v.name),
    );
    names.extend(
        outs.iter()
            .filter(|v| v.ty == VarType::Boolean)
            .map(|v| v.name),
    );
    let mut csv = csv_header(&names);

    let mut fmu = Instance::load(lib, GUID)?;
    let record = |fmu: &mut Instance, t: f64, csv: &mut String| -> Result<(), String> {
        let reals = fmu.get_real(&real_vrs)?;
        let bools = fmu.get_boolean(&bool_vrs)?;
        if let Some((k, v)) = reals.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(format!("output {} is {v} at t = {t}", names[k + 1]));
        }
        write!(csv, "{t:e}").unwrap();
        for v in reals {
            write!(csv, ",{v:e}").unwrap();
        }
        for b in bools {
            write!(csv, ",{}", b as u8).unwrap();
        }
        csv.push('\n');
        Ok(())
    };

    fmu.setup(rel_tol(), START, STOP)?;
    fmu.set_real(&in_vrs, &sample(table, START))?;
    fmu.exit_initialization()?;
    record(&mut fmu, START, &mut csv)?;
    let n = ((STOP - START) / STEP).round() as usize;
    for k in 0..n {
        let t = START + k as f64 * STEP;
        fmu.set_real(&in_vrs, &sample(table, t))?;
        fmu.do_step(t, STEP)?;
        record(&mut fmu, START + (k + 1) as f64 * STEP, &mut csv)?;
    }
    fmu.terminate()?;
    Ok(csv)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_step_is_two_rows_and_sampling_takes_the_value_after_it() {
        let table = input_table();
        let col = inputs().iter().position(|v| v.name == "u_cmd").unwrap();
        let at_step: Vec<f64> = table
            .iter()
            .filter(|(t, _)| (*t - T_STEP).abs() < 1e-12)
            .map(|(_, v)| v[col])
            .collect();
        assert_eq!(at_step, vec![0.0, 10.0]);
        assert_eq!(sample(&table, T_STEP - STEP)[col], 0.0);
        assert_eq!(sample(&table, T_STEP)[col], 10.0);
        // Between rows the table is interpolated linearly.
        let mid = T_SINE + 0.5 * STEP;
        let a = sample(&table, T_SINE)[col];
        let b = sample(&table, T_SINE + STEP)[col];
        assert!((sample(&table, mid)[col] - 0.5 * (a + b)).abs() < 1e-12);
        // After the end the last row is held.
        assert_eq!(sample(&table, STOP + 1.0), table.last().unwrap().1);
    }

    #[test]
    fn the_input_csv_has_time_and_every_input_and_parses_back() {
        let table = input_table();
        let text = input_csv(&table);
        let mut lines = text.lines();
        let header = lines.next().unwrap();
        assert_eq!(
            header,
            "\"time\",\"u_cmd\",\"i_in\",\"p_S\",\"p_T\",\"p_A\",\"p_B\""
        );
        let rows: Vec<Vec<f64>> = lines
            .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
            .collect();
        assert_eq!(rows.len(), table.len());
        for (r, (t, v)) in rows.iter().zip(&table) {
            assert_eq!(r[0], *t);
            assert_eq!(&r[1..], &v[..]);
        }
        // Times never go backwards.
        assert!(rows.windows(2).all(|w| w[1][0] >= w[0][0]));
    }

    #[test]
    fn the_opt_file_names_the_four_settings() {
        let text = opt_text(1e-6);
        let keys: Vec<&str> = text.lines().map(|l| l.split(',').next().unwrap()).collect();
        assert_eq!(keys, ["StartTime", "StopTime", "StepSize", "RelTol"]);
        assert!(text.contains("StopTime, 2e-2"));
    }
}
