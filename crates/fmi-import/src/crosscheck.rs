//! The cross-check experiment as an importer runs it (the FMI cross-check rules'
//! `<id>_in.csv`, `<id>_ref.opt`, `<id>_ref.csv`): the procedure shared by fmu-pack, which
//! writes the reference with it, and fmu-check, which reproduces the reference with the
//! same procedure on another platform's binary.
//!
//! Inputs follow the cross-check convention: linear interpolation between rows, at a
//! repeated time (a step) the value after the step, the last row held after the end. The
//! outputs are sampled after initialisation and after every communication step.

use std::path::Path;

use crate::{Error, Instance};

/// The experiment settings of a `.opt` file.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Experiment {
    pub start: f64,
    pub stop: f64,
    pub step: f64,
    /// The relative tolerance passed to fmi2SetupExperiment.
    pub tolerance: f64,
}

impl Experiment {
    /// The number of communication steps.
    pub fn steps(&self) -> usize {
        ((self.stop - self.start) / self.step).round() as usize
    }
}

/// One recorded communication point.
#[derive(Debug, Clone, PartialEq)]
pub struct Sample {
    pub time: f64,
    pub reals: Vec<f64>,
    pub booleans: Vec<bool>,
}

/// The inputs at time t, as an importer takes them from the table of rows
/// (time, values): linear interpolation, the value after the step at a repeated time,
/// the last row held after the end.
pub fn sample(table: &[(f64, Vec<f64>)], step: f64, t: f64) -> Vec<f64> {
    let eps = 1e-9 * step;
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

/// Runs the experiment on a fresh instance: fmi2SetupExperiment (tolerance, start, stop),
/// fmi2EnterInitializationMode, the inputs at the start, fmi2ExitInitializationMode, then
/// for each communication step the inputs at its start and fmi2DoStep; the reals and
/// booleans `real_vrs`, `bool_vrs` recorded at the start and after every step, then
/// fmi2Terminate. The run stops at the first recorded real that is not finite
/// ([`Error::NotFinite`]).
pub fn run(
    fmu: &Instance<'_>,
    e: &Experiment,
    input_vrs: &[u32],
    table: &[(f64, Vec<f64>)],
    real_vrs: &[u32],
    bool_vrs: &[u32],
) -> Result<Vec<Sample>, Error> {
    let record = |time: f64| -> Result<Sample, Error> {
        let reals = fmu.try_get_real(real_vrs)?;
        let booleans = fmu.try_get_boolean(bool_vrs)?;
        if let Some((k, &value)) = reals.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(Error::NotFinite {
                value_reference: real_vrs[k],
                value,
                time,
            });
        }
        Ok(Sample {
            time,
            reals,
            booleans,
        })
    };
    fmu.try_setup(e.tolerance, e.start, e.stop)?;
    fmu.try_enter_init()?;
    fmu.try_set_real(input_vrs, &sample(table, e.step, e.start))?;
    fmu.try_exit_init()?;
    let mut out = vec![record(e.start)?];
    for k in 0..e.steps() {
        let t = e.start + k as f64 * e.step;
        fmu.try_set_real(input_vrs, &sample(table, e.step, t))?;
        fmu.try_do_step(t, e.step)?;
        out.push(record(e.start + (k + 1) as f64 * e.step)?);
    }
    fmu.try_terminate()?;
    Ok(out)
}

/// A cross-check CSV file: the column names (quotes removed) and the rows of numbers.
#[derive(Debug, Clone, PartialEq)]
pub struct Csv {
    pub names: Vec<String>,
    pub rows: Vec<Vec<f64>>,
}

impl Csv {
    /// Reads `path`: a header line of names, then one line of numbers per row, each row as
    /// long as the header.
    pub fn read(path: &Path) -> Result<Csv, Error> {
        let err = |reason: String| Error::File {
            path: path.to_path_buf(),
            reason,
        };
        let text = std::fs::read_to_string(path).map_err(|e| err(e.to_string()))?;
        let mut lines = text.lines().filter(|l| !l.trim().is_empty());
        let names: Vec<String> = lines
            .next()
            .ok_or_else(|| err("empty".into()))?
            .split(',')
            .map(|n| n.trim().trim_matches('"').to_string())
            .collect();
        let mut rows = Vec::new();
        for (k, line) in lines.enumerate() {
            let row = line
                .split(',')
                .map(|x| x.trim().parse::<f64>())
                .collect::<Result<Vec<f64>, _>>()
                .map_err(|e| err(format!("row {}: {e}", k + 1)))?;
            if row.len() != names.len() {
                return Err(err(format!(
                    "row {} has {} values for {} columns",
                    k + 1,
                    row.len(),
                    names.len()
                )));
            }
            rows.push(row);
        }
        Ok(Csv { names, rows })
    }

    /// The column called `name`.
    pub fn column(&self, name: &str) -> Option<usize> {
        self.names.iter().position(|n| n == name)
    }
}

/// Reads a `.opt` file (`StartTime, 0e0` lines; all four keys needed).
pub fn read_opt(path: &Path) -> Result<Experiment, Error> {
    let err = |reason: String| Error::File {
        path: path.to_path_buf(),
        reason,
    };
    let text = std::fs::read_to_string(path).map_err(|e| err(e.to_string()))?;
    let value = |key: &str| -> Result<f64, Error> {
        text.lines()
            .filter_map(|l| l.split_once(','))
            .find(|(k, _)| k.trim() == key)
            .ok_or_else(|| err(format!("no {key}")))?
            .1
            .trim()
            .parse()
            .map_err(|e| err(format!("{key}: {e}")))
    };
    Ok(Experiment {
        start: value("StartTime")?,
        stop: value("StopTime")?,
        step: value("StepSize")?,
        tolerance: value("RelTol")?,
    })
}

/// How a run compares with a reference: over every value of every column but time.
#[derive(Debug, Clone, PartialEq)]
pub struct Comparison {
    /// The number of values compared.
    pub values: usize,
    /// How many of them are bit for bit the reference's.
    pub identical: usize,
    /// The largest difference, scaled by its column's largest magnitude in the reference
    /// (0 if every value is identical).
    pub worst_scaled: f64,
    /// Where it is: (column name, time, value, reference value).
    pub worst_at: Option<(String, f64, f64, f64)>,
}

/// Compares `got` with the reference `want`, both rows of (time, one value per column of
/// `want.names` after the first). Err if the rows or their times do not match (a time
/// may differ by 1e-9 of the step, as the two runs compute k h alike).
pub fn compare(want: &Csv, got: &[Vec<f64>], step: f64) -> Result<Comparison, String> {
    if got.len() != want.rows.len() {
        return Err(format!(
            "{} rows, the reference has {}",
            got.len(),
            want.rows.len()
        ));
    }
    let columns = want.names.len();
    let scale: Vec<f64> = (0..columns)
        .map(|j| want.rows.iter().map(|r| r[j].abs()).fold(0.0, f64::max))
        .collect();
    let mut c = Comparison {
        values: 0,
        identical: 0,
        worst_scaled: 0.0,
        worst_at: None,
    };
    for (k, (g, w)) in got.iter().zip(&want.rows).enumerate() {
        if g.len() != columns {
            return Err(format!(
                "row {k} has {} values for {columns} columns",
                g.len()
            ));
        }
        if (g[0] - w[0]).abs() > 1e-9 * step {
            return Err(format!(
                "row {k} is at t = {}, the reference's at {}",
                g[0], w[0]
            ));
        }
        for j in 1..columns {
            c.values += 1;
            if g[j].to_bits() == w[j].to_bits() {
                c.identical += 1;
                continue;
            }
            let d = (g[j] - w[j]).abs() / scale[j].max(f64::MIN_POSITIVE);
            // A NaN difference counts as infinitely far.
            let d = if d.is_nan() { f64::INFINITY } else { d };
            if c.worst_at.is_none() || d > c.worst_scaled {
                c.worst_scaled = d;
                c.worst_at = Some((want.names[j].clone(), w[0], g[j], w[j]));
            }
        }
    }
    Ok(c)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sampling_interpolates_takes_the_value_after_a_step_and_holds_the_end() {
        let table = vec![
            (0.0, vec![0.0]),
            (1.0, vec![0.0]),
            (1.0, vec![10.0]),
            (2.0, vec![20.0]),
        ];
        assert_eq!(sample(&table, 1.0, 0.5), vec![0.0]);
        assert_eq!(sample(&table, 1.0, 1.0), vec![10.0]);
        assert_eq!(sample(&table, 1.0, 1.5), vec![15.0]);
        assert_eq!(sample(&table, 1.0, 9.0), vec![20.0]);
    }

    #[test]
    fn csv_and_opt_files_read_back_and_bad_rows_are_named() {
        let dir = std::env::temp_dir().join(format!("fmi-import-csv-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let csv = dir.join("a.csv");
        std::fs::write(&csv, "\"time\",\"x\"\n0e0,1.5e0\n1e-4,-2e0\n").unwrap();
        let c = Csv::read(&csv).unwrap();
        assert_eq!(c.names, ["time", "x"]);
        assert_eq!(c.rows, vec![vec![0.0, 1.5], vec![1e-4, -2.0]]);
        assert_eq!(c.column("x"), Some(1));
        std::fs::write(&csv, "\"time\",\"x\"\n0e0\n").unwrap();
        assert!(Csv::read(&csv)
            .unwrap_err()
            .to_string()
            .contains("row 1 has 1 values"));
        let opt = dir.join("a.opt");
        std::fs::write(
            &opt,
            "StartTime, 0e0\nStopTime, 2e-2\nStepSize, 1e-4\nRelTol, 1e-6\n",
        )
        .unwrap();
        let e = read_opt(&opt).unwrap();
        assert_eq!(
            (e.start, e.stop, e.step, e.tolerance),
            (0.0, 0.02, 1e-4, 1e-6)
        );
        assert_eq!(e.steps(), 200);
        std::fs::write(&opt, "StartTime, 0e0\n").unwrap();
        assert!(read_opt(&opt)
            .unwrap_err()
            .to_string()
            .contains("no StopTime"));
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_comparison_counts_identical_values_and_scales_the_worst_by_its_column() {
        let want = Csv {
            names: vec!["time".into(), "a".into(), "b".into()],
            rows: vec![vec![0.0, 1.0, 200.0], vec![0.1, -2.0, 100.0]],
        };
        let same = compare(&want, &want.rows, 0.1).unwrap();
        assert_eq!(
            (same.values, same.identical, same.worst_scaled),
            (4, 4, 0.0)
        );
        assert_eq!(same.worst_at, None);
        let got = vec![vec![0.0, 1.0, 200.0], vec![0.1, -2.002, 101.0]];
        let c = compare(&want, &got, 0.1).unwrap();
        assert_eq!((c.values, c.identical), (4, 2));
        // 0.002 / 2 = 1e-3 in a; 1 / 200 = 5e-3 in b, the worst.
        assert!((c.worst_scaled - 5e-3).abs() < 1e-15, "{c:?}");
        assert_eq!(c.worst_at, Some(("b".into(), 0.1, 101.0, 100.0)));
        let nan = vec![vec![0.0, f64::NAN, 200.0], want.rows[1].clone()];
        assert_eq!(
            compare(&want, &nan, 0.1).unwrap().worst_scaled,
            f64::INFINITY
        );
        assert!(compare(&want, &got[..1], 0.1)
            .unwrap_err()
            .contains("1 rows"));
        let late = vec![want.rows[0].clone(), vec![0.2, -2.0, 100.0]];
        assert!(compare(&want, &late, 0.1).unwrap_err().contains("t = 0.2"));
    }
}
