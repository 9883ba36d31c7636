//! The datasheet: the catalogue figures a parameter set is sized for, read from a JSON file
//! and/or command-line flags, checked completely before any sizing starts.
//!
//! Keys (JSON) and flags (`--` and the key with `-` for `_`) are the same names, each with
//! its unit in the name; a figure's tolerance is its key without the unit and with
//! `_tolerance_pct` (`rated_flow_tolerance_pct`):
//!
//! | key | unit | meaning | default tolerance |
//! |---|---|---|---|
//! | `supply_pressure_bar` | bar (gauge) | supply of the small-signal and leakage figures | - |
//! | `rated_flow_lpm` | l/min | flow at full command, A joined to B, at `valve_drop_bar` | 10 % (catalogue) |
//! | `valve_drop_bar` | bar | total valve drop of the rated flow (half per land) | - |
//! | `rated_current_mA` | mA | torque-motor current that holds full stroke, ports blocked | 5 % |
//! | `null_leakage_lpm` | l/min | total (spool + pilot) flow to tank at null, ports blocked | 10 % |
//! | `f_90_Hz` | Hz | first -90 deg frequency at 5 % stroke | 10 % |
//! | `damping` | - | 1 / (2 amplitude ratio at `f_90_Hz`), 5 % stroke | 10 % |
//! | `stroke_mm` | mm | rated stroke (optional: else the base set's, grown if the flow needs it) | - |
//! | `current_limit_mA` | mA | the driver's current limit `i_max` (optional: else 2 x the rated current) | - |
//!
//! The catalogue states a tolerance only for the rated flow (+-10 %); the others are the
//! project's defaults and can be set per figure.

use std::path::Path;

use serde_json::Value;

use servovalve_data::files;

/// One catalogue figure: its value and the tolerance it must be reproduced within.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Figure {
    pub value: f64,
    pub tolerance_pct: f64,
}

impl Figure {
    /// Whether `achieved` is within the tolerance of the value.
    pub fn holds(&self, achieved: f64) -> bool {
        achieved.is_finite() && self.error_pct(achieved).abs() <= self.tolerance_pct
    }
    /// The relative error of `achieved` in per cent.
    pub fn error_pct(&self, achieved: f64) -> f64 {
        100.0 * (achieved / self.value - 1.0)
    }
}

/// The catalogue figures of one valve.
#[allow(non_snake_case)]
#[derive(Debug, Clone, PartialEq)]
pub struct Datasheet {
    pub name: String,
    /// Gauge supply pressure (bar); the absolute supply is the tank pressure plus this.
    pub supply_pressure_bar: f64,
    pub rated_flow_lpm: Figure,
    pub valve_drop_bar: f64,
    pub rated_current_mA: Figure,
    pub null_leakage_lpm: Figure,
    pub f_90_Hz: Figure,
    pub damping: Figure,
    pub stroke_mm: Option<f64>,
    /// The driver's current limit (mA), if the datasheet gives one; else the sizing takes
    /// [`crate::size::I_MAX_PER_RATED`] x the rated current.
    pub current_limit_mA: Option<f64>,
}

/// A datasheet that cannot be read or that is inconsistent in itself: the key and why.
#[derive(Debug, Clone, PartialEq)]
pub struct DatasheetError(pub String);

impl std::fmt::Display for DatasheetError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for DatasheetError {}

/// The figures: key, required, default tolerance (%), accepted range and why.
const FIGURES: [(&str, f64, (f64, f64), &str); 5] = [
    ("rated_flow_lpm", 10.0, (0.05, 2000.0), "l/min"),
    (
        "rated_current_mA",
        5.0,
        (1.0, 1000.0),
        "mA (the FMU's i_in is at most 1 A)",
    ),
    ("null_leakage_lpm", 10.0, (1e-3, 100.0), "l/min"),
    (
        "f_90_Hz",
        10.0,
        (10.0, 5000.0),
        "Hz (the sizing's search range)",
    ),
    ("damping", 10.0, (0.1, 3.0), "(damping ratio)"),
];

/// The tolerance key of a figure: its key without the unit, `_tolerance_pct` appended
/// (`rated_flow_lpm` -> `rated_flow_tolerance_pct`).
pub fn tolerance_key(key: &str) -> String {
    let stem = ["_lpm", "_mA", "_Hz"]
        .iter()
        .find_map(|u| key.strip_suffix(u))
        .unwrap_or(key);
    format!("{stem}_tolerance_pct")
}

/// Every key a datasheet may have.
pub fn keys() -> Vec<String> {
    let mut k: Vec<String> = vec![
        "name".into(),
        "supply_pressure_bar".into(),
        "valve_drop_bar".into(),
        "stroke_mm".into(),
        "current_limit_mA".into(),
    ];
    for (f, ..) in FIGURES {
        k.push(f.into());
        k.push(tolerance_key(f));
    }
    k
}

/// The keys and values given so far (JSON first, then flags, the last one winning).
#[derive(Debug, Clone, Default)]
pub struct Entries {
    values: Vec<(String, f64)>,
    name: Option<String>,
}

impl Entries {
    /// Reads a datasheet JSON file: one object with the keys of [`keys`].
    pub fn from_file(path: &Path) -> Result<Entries, DatasheetError> {
        let text = files::read_text(path, 1 << 20).map_err(|e| DatasheetError(e.to_string()))?;
        let v = files::parse_json(text.trim_start_matches('\u{feff}'))
            .map_err(|e| DatasheetError(format!("{}: not valid JSON: {e}", path.display())))?;
        let Value::Object(map) = v else {
            return Err(DatasheetError(format!(
                "{}: a datasheet is one JSON object",
                path.display()
            )));
        };
        let mut e = Entries::default();
        for (k, v) in map {
            let at = |m: String| DatasheetError(format!("{}: {m}", path.display()));
            if k == "name" {
                e.name = Some(
                    v.as_str()
                        .ok_or_else(|| at("\"name\" must be a string".into()))?
                        .to_string(),
                );
                continue;
            }
            check_key(&k).map_err(|m| at(m.0))?;
            let x = v
                .as_f64()
                .ok_or_else(|| at(format!("\"{k}\" must be a number, not {v}")))?;
            e.values.push((k, x));
        }
        Ok(e)
    }

    /// Adds one key from a command-line flag (`--rated-flow-lpm 19`).
    pub fn set_text(&mut self, key: &str, text: &str) -> Result<(), DatasheetError> {
        if key == "name" {
            self.name = Some(text.to_string());
            return Ok(());
        }
        check_key(key)?;
        let x: f64 = text.trim().parse().map_err(|_| {
            DatasheetError(format!(
                "--{}: '{text}' is not a number",
                key.replace('_', "-")
            ))
        })?;
        self.values.retain(|(k, _)| k != key);
        self.values.push((key.to_string(), x));
        Ok(())
    }

    fn get(&self, key: &str) -> Option<f64> {
        self.values
            .iter()
            .rev()
            .find(|(k, _)| k == key)
            .map(|(_, v)| *v)
    }

    /// The datasheet, every figure present and in range, the figures consistent.
    pub fn datasheet(&self) -> Result<Datasheet, DatasheetError> {
        let need = |key: &str| {
            self.get(key).ok_or_else(|| {
                DatasheetError(format!(
                    "the datasheet gives no {key} (JSON key \"{key}\" or flag --{})",
                    key.replace('_', "-")
                ))
            })
        };
        let finite = |key: &str, v: f64| {
            if v.is_finite() {
                Ok(v)
            } else {
                Err(DatasheetError(format!(
                    "{key} = {v} is not a finite number"
                )))
            }
        };
        let mut figs = Vec::new();
        for (key, tol, (lo, hi), unit) in FIGURES {
            let v = finite(key, need(key)?)?;
            if !(lo..=hi).contains(&v) {
                return Err(DatasheetError(format!(
                    "{key} = {v} is outside the range the sizing accepts, {lo} to {hi} {unit}"
                )));
            }
            let tk = tolerance_key(key);
            let t = finite(&tk, self.get(&tk).unwrap_or(tol))?;
            if !(t > 0.0 && t < 100.0) {
                return Err(DatasheetError(format!(
                    "{tk} = {t} must lie between 0 and 100 %"
                )));
            }
            figs.push(Figure {
                value: v,
                tolerance_pct: t,
            });
        }
        let supply = finite("supply_pressure_bar", need("supply_pressure_bar")?)?;
        if !(10.0..=1000.0).contains(&supply) {
            return Err(DatasheetError(format!(
                "supply_pressure_bar = {supply} is outside the range the sizing accepts, 10 to 1000 bar (gauge)"
            )));
        }
        let drop = finite("valve_drop_bar", need("valve_drop_bar")?)?;
        // NaN must fail the check, which `drop <= 0.0` would let through.
        #[allow(clippy::neg_cmp_op_on_partial_ord)]
        if !(drop > 0.0) {
            return Err(DatasheetError(format!(
                "valve_drop_bar = {drop} must be positive"
            )));
        }
        if drop > supply {
            return Err(DatasheetError(format!(
                "valve_drop_bar = {drop} bar exceeds supply_pressure_bar = {supply} bar: the rated flow's valve drop cannot be more than the supply"
            )));
        }
        let stroke = match self.get("stroke_mm") {
            None => None,
            Some(s) => {
                let s = finite("stroke_mm", s)?;
                if !(0.01..=10.0).contains(&s) {
                    return Err(DatasheetError(format!(
                        "stroke_mm = {s} is outside the model's range of the rated stroke, 0.01 to 10 mm"
                    )));
                }
                Some(s)
            }
        };
        let limit = match self.get("current_limit_mA") {
            None => None,
            Some(l) => {
                let l = finite("current_limit_mA", l)?;
                let rated = figs[1].value;
                if !(l > rated && l <= 10_000.0) {
                    return Err(DatasheetError(format!(
                        "current_limit_mA = {l} must exceed rated_current_mA = {rated} (the driver must be able to give the current that holds full stroke) and be at most 10000 mA (the model's bound on i_max)"
                    )));
                }
                Some(l)
            }
        };
        Ok(Datasheet {
            name: self.name.clone().unwrap_or_else(|| "datasheet".into()),
            supply_pressure_bar: supply,
            rated_flow_lpm: figs[0],
            valve_drop_bar: drop,
            rated_current_mA: figs[1],
            null_leakage_lpm: figs[2],
            f_90_Hz: figs[3],
            damping: figs[4],
            stroke_mm: stroke,
            current_limit_mA: limit,
        })
    }
}

fn check_key(key: &str) -> Result<(), DatasheetError> {
    if keys().iter().any(|k| k == key) {
        Ok(())
    } else {
        Err(DatasheetError(format!(
            "unknown datasheet key \"{key}\" (known: {})",
            keys().join(", ")
        )))
    }
}

impl Datasheet {
    /// The datasheet as JSON (the keys of [`keys`], tolerances included).
    pub fn to_json(&self) -> Value {
        let mut m = serde_json::Map::new();
        m.insert("name".into(), Value::from(self.name.clone()));
        m.insert(
            "supply_pressure_bar".into(),
            self.supply_pressure_bar.into(),
        );
        m.insert("valve_drop_bar".into(), self.valve_drop_bar.into());
        if let Some(s) = self.stroke_mm {
            m.insert("stroke_mm".into(), s.into());
        }
        if let Some(l) = self.current_limit_mA {
            m.insert("current_limit_mA".into(), l.into());
        }
        for (key, f) in self.figures() {
            m.insert(key.into(), f.value.into());
            m.insert(tolerance_key(key), f.tolerance_pct.into());
        }
        Value::Object(m)
    }

    /// The five figures by key, in the table's order.
    pub fn figures(&self) -> [(&'static str, Figure); 5] {
        [
            ("rated_flow_lpm", self.rated_flow_lpm),
            ("rated_current_mA", self.rated_current_mA),
            ("null_leakage_lpm", self.null_leakage_lpm),
            ("f_90_Hz", self.f_90_Hz),
            ("damping", self.damping),
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn d765() -> Entries {
        let mut e = Entries::default();
        for (k, v) in [
            ("supply_pressure_bar", "210"),
            ("rated_flow_lpm", "19"),
            ("valve_drop_bar", "70"),
            ("rated_current_mA", "40"),
            ("null_leakage_lpm", "1.0"),
            ("f_90_Hz", "700"),
            ("damping", "0.55"),
        ] {
            e.set_text(k, v).unwrap();
        }
        e
    }

    #[test]
    fn a_complete_datasheet_reads_with_the_default_tolerances() {
        let d = d765().datasheet().unwrap();
        assert_eq!(
            d.rated_flow_lpm,
            Figure {
                value: 19.0,
                tolerance_pct: 10.0
            }
        );
        assert_eq!(d.rated_current_mA.tolerance_pct, 5.0);
        assert!(d.rated_flow_lpm.holds(20.8) && !d.rated_flow_lpm.holds(21.0));
    }

    #[test]
    fn each_defect_is_named() {
        let mut e = d765();
        e.values.retain(|(k, _)| k != "damping");
        assert!(e.datasheet().unwrap_err().0.contains("no damping"));
        let mut e = d765();
        e.set_text("valve_drop_bar", "300").unwrap();
        let m = e.datasheet().unwrap_err().0;
        assert!(m.contains("valve_drop_bar") && m.contains("exceeds"), "{m}");
        let mut e = d765();
        e.set_text("rated_current_mA", "5000").unwrap();
        assert!(e
            .datasheet()
            .unwrap_err()
            .0
            .contains("rated_current_mA = 5000"));
        let mut e = d765();
        e.set_text("f_90_tolerance_pct", "0").unwrap();
        assert!(e.datasheet().unwrap_err().0.contains("f_90_tolerance_pct"));
        assert!(d765()
            .set_text("rated_flow", "19")
            .unwrap_err()
            .0
            .contains("unknown datasheet key"));
        assert!(d765()
            .set_text("damping", "x")
            .unwrap_err()
            .0
            .contains("--damping"));
    }
}
