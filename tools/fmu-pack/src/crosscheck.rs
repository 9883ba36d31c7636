//! The FMI cross-check files shipped inside each .fmu (`documentation/crosscheck/`):
//! an input signal (`<id>_in.csv`), the FMU's own result for it (`<id>_ref.csv`) and the
//! experiment settings (`<id>_ref.opt`). The experiment of each FMU is its [`Model`]'s
//! (`model.rs`): for the servovalve a 0-100 % command step followed by a sine about half
//! stroke at the catalogue's 210 bar (gauge) supply with both ports held at the start
//! pressure; for the cylinder a flow step and sine into its ports and a load step.
//!
//! Inputs follow the cross-check convention an importer applies: linear interpolation
//! between rows, and at a repeated time (a step) the value after the step. The result is
//! produced by running the just-built library through its C API with the project's
//! importer (crate fmi-import: its `crosscheck::run` is the procedure, shared with the
//! win64 check under wine), sampled after initialisation and after every communication
//! step, as an importer records it.

use std::fmt::Write as _;

use servovalve::variables::{Causality, VarDef, VarType};

use fmi_import::crosscheck::{self as run, Experiment};
use fmi_import::Fmu;

use crate::model::Model;

// The tests sample the table as the run does.
#[cfg(test)]
use fmi_import::crosscheck::sample;

/// The input names, in the order of the input CSV's columns.
pub fn inputs(m: &Model) -> Vec<&'static VarDef> {
    m.vars
        .iter()
        .filter(|v| v.causality == Causality::Input)
        .collect()
}

/// The output variables, in the order of the result CSV's columns.
pub fn outputs(m: &Model) -> Vec<&'static VarDef> {
    m.vars
        .iter()
        .filter(|v| v.causality == Causality::Output)
        .collect()
}

/// The input table: rows of (time, value of each input in `inputs()` order).
pub fn input_table(m: &Model) -> Vec<(f64, Vec<f64>)> {
    let ins = inputs(m);
    let row = |t: f64| -> (f64, Vec<f64>) {
        let vals = ins
            .iter()
            .map(|v| (m.signal)(v.name, t).unwrap_or(v.start.unwrap_or(0.0)))
            .collect();
        (t, vals)
    };
    let (start, stop, step) = (m.start, m.stop, m.step);
    let n = ((stop - start) / step).round() as usize;
    let mut rows = Vec::with_capacity(n + 1 + m.jumps.len());
    for k in 0..=n {
        let t = start + k as f64 * step;
        // A step is two rows at the same time: the value before, then the value after.
        for &te in m.jumps {
            if (t - te).abs() < 1e-9 * step.max(1.0) {
                let before = row(t - 0.5 * step);
                rows.push((t, before.1));
            }
        }
        rows.push(row(t));
    }
    rows
}

fn csv_header(names: &[&str]) -> String {
    let quoted: Vec<String> = names.iter().map(|n| format!("\"{n}\"")).collect();
    quoted.join(",") + "\n"
}

/// The input CSV's text.
pub fn input_csv(m: &Model, table: &[(f64, Vec<f64>)]) -> String {
    let mut names = vec!["time"];
    names.extend(inputs(m).iter().map(|v| v.name));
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
pub fn opt_text(m: &Model) -> String {
    let (start, stop, step, rel_tol) = (m.start, m.stop, m.step, rel_tol(m));
    format!("StartTime, {start:e}\nStopTime, {stop:e}\nStepSize, {step:e}\nRelTol, {rel_tol:e}\n")
}

/// The relative tolerance the run uses: the solver's default `rtol`.
pub fn rel_tol(m: &Model) -> f64 {
    m.vars
        .iter()
        .find(|v| v.name == "rtol")
        .and_then(|v| v.start)
        .unwrap_or(1e-6)
}

/// Runs the library at `lib` on the input table and returns the result CSV's text.
pub fn reference_csv(
    m: &Model,
    lib: &std::path::Path,
    table: &[(f64, Vec<f64>)],
) -> Result<String, String> {
    let ins = inputs(m);
    let outs = outputs(m);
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

    let fmu = Fmu::open(lib, m.guid).map_err(|e| e.to_string())?;
    let resources = lib.parent().and_then(|d| d.canonicalize().ok());
    let uri = resources.map(|d| fmi_import::uri::file_uri(&d));
    let instance = fmu
        .try_instantiate_cs("fmu-pack", uri.as_deref(), false)
        .map_err(|e| e.to_string())?;
    let experiment = Experiment {
        start: m.start,
        stop: m.stop,
        step: m.step,
        tolerance: rel_tol(m),
    };
    let samples = run::run(&instance, &experiment, &in_vrs, table, &real_vrs, &bool_vrs).map_err(
        |e| match e {
            fmi_import::Error::NotFinite {
                value_reference,
                value,
                time,
            } => {
                let k = real_vrs.iter().position(|&v| v == value_reference);
                let name = k.map_or("?", |k| names[k + 1]);
                format!("output {name} is {value} at t = {time}")
            }
            e => e.to_string(),
        },
    )?;
    for s in &samples {
        write!(csv, "{:e}", s.time).unwrap();
        for v in &s.reals {
            write!(csv, ",{v:e}").unwrap();
        }
        for b in &s.booleans {
            write!(csv, ",{}", *b as u8).unwrap();
        }
        csv.push('\n');
    }
    Ok(csv)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::{CYLINDER, SERVOVALVE};

    const STEP: f64 = 1e-4;
    const STOP: f64 = 0.02;
    const T_STEP: f64 = 1e-3;
    const T_SINE: f64 = 8e-3;

    fn sample(table: &[(f64, Vec<f64>)], t: f64) -> Vec<f64> {
        super::sample(table, STEP, t)
    }

    #[test]
    fn a_step_is_two_rows_and_sampling_takes_the_value_after_it() {
        let m = &SERVOVALVE;
        assert_eq!(
            (m.step, m.stop, m.jumps),
            (STEP, STOP, &[T_STEP, T_SINE][..])
        );
        let table = input_table(m);
        let col = inputs(m).iter().position(|v| v.name == "u_cmd").unwrap();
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
        let table = input_table(&SERVOVALVE);
        let text = input_csv(&SERVOVALVE, &table);
        let mut lines = text.lines();
        let header = lines.next().unwrap();
        assert_eq!(
            header,
            "\"time\",\"u_cmd\",\"i_in\",\"p_S\",\"p_T\",\"p_A\",\"p_B\",\"c_A\",\"Zc_A\",\"c_B\",\"Zc_B\",\"c_S\",\"Zc_S\",\"c_T\",\"Zc_T\""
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
        let text = opt_text(&SERVOVALVE);
        let keys: Vec<&str> = text.lines().map(|l| l.split(',').next().unwrap()).collect();
        assert_eq!(keys, ["StartTime", "StopTime", "StepSize", "RelTol"]);
        assert!(text.contains("StopTime, 2e-2"));
    }

    #[test]
    fn the_cylinders_table_steps_the_flows_in_balance_and_the_load() {
        let m = &CYLINDER;
        let table = input_table(m);
        let names: Vec<&str> = inputs(m).iter().map(|v| v.name).collect();
        let col = |n: &str| names.iter().position(|x| *x == n).unwrap();
        let text = input_csv(m, &table);
        assert!(
            text.starts_with("\"time\",\"q_A\",\"q_B\",\"c_A\""),
            "{}",
            &text[..60]
        );
        for (t, v) in &table {
            // Flows in the ratio of the areas: the chambers are fed as the piston moves.
            assert!(
                (v[col("q_B")] + 0.75 * v[col("q_A")]).abs() < 1e-18,
                "t = {t}"
            );
        }
        assert!(table.iter().any(|(_, v)| v[col("q_A")] > 8e-5));
        assert!(table.iter().any(|(_, v)| v[col("F_L")] == 2000.0));
        assert_eq!(table.first().unwrap().1[col("q_A")], 0.0);
    }
}
