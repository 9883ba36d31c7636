//! `servovalve size`: a parameter set from a valve's datasheet.
//!
//! A catalogue gives a handful of figures, not the model's 40 parameters. The sizing keeps
//! the base set (the D765-class defaults of `spec/parameters.md`, plus any `--param`) for
//! everything a catalogue says nothing about, and sets the parameters the figures fix
//! physically, each from its own figure:
//!
//! | figure | parameters | first guess | refinement |
//! |---|---|---|---|
//! | supply pressure | the operating point `p_S` (an input; written beside the set) | - | - |
//! | rated flow at the valve drop | metering width `w`; the stroke `x_s_max` (and the end caps `x_s_stop`) only if `w` would exceed the spool's circumference and the datasheet gives no stroke | the steady metering law at full stroke, half the drop per land (exact for the law, which is proportional to `w`) | `w` scaled by the simulated rated flow (static error and flow forces included) |
//! | rated current | torque-motor constant `K_m` (the coil: `K_b = K_m`), driver limit `i_max` = the datasheet's `current_limit_mA`, else 2 x rated | feedback-spring balance `K_m i = 3 K_r l_re x_s_max` | `K_m` scaled by the simulated stroke at the rated current, ports blocked |
//! | null leakage | the four laps `x_10..x_40`, equal (within +-5 % of stroke) | - | bracketed root of the steady blocked-port leakage (spool + pilot) |
//! | -90 deg frequency and damping at 5 % stroke | spool-loop gain `K_p` (`K_I` in the base set's ratio: the PI zero stays on the feedback-spring pole) and armature damping `B_f` | `K_p` scaled with rated current / stroke, so the loop gain stays the base set's; then a 7 x 5 grid of factors | Levenberg-Marquardt on the 5 % sine test at the target frequency: phase -90 deg, amplitude ratio `1 / (2 zeta)` |
//!
//! The steps are independent in this order: the rated flow and the stroke at the rated
//! current are steady states, which the loop gains (PI) and the armature damping do not
//! change. The definitions of the figures are those of `spec/parameters.md` and
//! `tools/demo.py` ([`figures`]); the damping is the second-order one at the -90 deg
//! frequency (`|G| = 1 / (2 zeta)` there). After sizing, every figure is measured again
//! and checked against its tolerance; a figure that cannot be met is an error that names
//! it and says why ([`SizeError::Unreachable`]), so is an inconsistent datasheet
//! ([`SizeError::Datasheet`]).
//!
//! What a datasheet does not fix stays the base set's estimate: pilot stage (so the pilot
//! flow at null is the base geometry's at the given supply), spool diameter and mass,
//! radial clearance, edge rounding, feedback spring, armature inertia. A sized set is
//! therefore a consistent *estimate* that reproduces the catalogue, not an identified
//! valve.
//!
//! ```no_run
//! use servovalve::params::Parameters;
//! use servovalve_size::size::{self, datasheet::Entries};
//!
//! let ds = Entries::from_file("tools/datasheets/d765.json".as_ref())?.datasheet()?;
//! let sized = size::size(&ds, &Parameters::default(), &|line| eprintln!("{line}"))?;
//! println!("K_p = {} A/m, w = {} m", sized.params.K_p, sized.params.w);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

pub mod datasheet;
pub mod figures;
mod solve;

use serde_json::{json, Map, Value};

pub use datasheet::{Datasheet, DatasheetError, Figure};
pub use figures::{Conditions, Figures};
pub use solve::{I_MAX_PER_RATED, LAP_RANGE};

use figures::{BAR, LPM};
use servovalve::params::{self, Parameters};
use servovalve::variables::{Causality, VarType, VARIABLES};
use servovalve_bench::paramset::ParameterSet;
use servovalve_data::defaults;

/// The parameters the sizing sets (a base set may not fix them).
pub const SIZED: [&str; 13] = [
    "x_s_max", "x_s_stop", "w", "x_10", "x_20", "x_30", "x_40", "K_m", "K_b", "i_max", "K_p",
    "K_I", "B_f",
];

/// Why a datasheet could not be sized.
#[derive(Debug, Clone, PartialEq)]
pub enum SizeError {
    /// The datasheet is incomplete, out of range or inconsistent in itself.
    Datasheet(DatasheetError),
    /// A figure this valve cannot be sized for: its key and why.
    Unreachable {
        figure: &'static str,
        reason: String,
    },
    /// The base set is not usable, or the model failed on a trial set.
    Model(String),
}

impl std::fmt::Display for SizeError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            SizeError::Datasheet(e) => write!(f, "datasheet: {e}"),
            SizeError::Unreachable { figure, reason } => {
                write!(f, "{figure} cannot be met: {reason}")
            }
            SizeError::Model(m) => write!(f, "model: {m}"),
        }
    }
}

impl std::error::Error for SizeError {}

impl From<DatasheetError> for SizeError {
    fn from(e: DatasheetError) -> Self {
        SizeError::Datasheet(e)
    }
}

/// One figure's target, what the sized set gives, and whether that is within tolerance.
#[derive(Debug, Clone, PartialEq)]
pub struct Check {
    pub key: &'static str,
    pub unit: &'static str,
    pub target: f64,
    pub tolerance_pct: f64,
    pub achieved: Option<f64>,
    pub within: bool,
}

/// A sized parameter set.
#[derive(Debug, Clone, PartialEq)]
pub struct Sizing {
    pub datasheet: Datasheet,
    pub params: Parameters,
    pub conditions: Conditions,
    pub figures: Figures,
    pub checks: Vec<Check>,
    /// How the dynamic fit stopped (in words).
    pub fit_stop: String,
}

/// The operating point of a datasheet: tank at the model's default (atmosphere), supply
/// that plus the gauge supply.
pub fn conditions(ds: &Datasheet) -> Conditions {
    let p_T = defaults::tank_pressure_Pa();
    Conditions {
        p_S: p_T + ds.supply_pressure_bar * BAR,
        p_T,
        drop: ds.valve_drop_bar * BAR,
    }
}

/// Sizes `base` for the datasheet (see the module docs); `log` gets one line per step.
pub fn size(ds: &Datasheet, base: &Parameters, log: &dyn Fn(&str)) -> Result<Sizing, SizeError> {
    params::check(base).map_err(|e| SizeError::Model(format!("the base parameter set: {e}")))?;
    if base.K_r <= 0.0 {
        return Err(SizeError::Unreachable {
            figure: "rated_current_mA",
            reason: "without the feedback spring (K_r = 0) no current holds a stroke; the rated current needs K_r > 0".into(),
        });
    }
    let c = conditions(ds);
    let i_rated = ds.rated_current_mA.value * 1e-3;
    let mut p = *base;
    if let Some(s) = ds.stroke_mm {
        p.x_s_stop *= s * 1e-3 / p.x_s_max;
        p.x_s_max = s * 1e-3;
    }
    // The loop gain K_p x (stroke / rated current) of the base set, before K_m changes.
    let i_base = solve::first_order_current(base);
    p.K_p = base.K_p * (i_rated / i_base) * (base.x_s_max / p.x_s_max);
    p.i_max = solve::current_limit(ds);
    log("size: metering (rated flow, null leakage)");
    solve::metering(&mut p, &c, ds, log)?;
    log("size: torque motor (rated current)");
    // The stroke may have grown: keep the loop gain per stroke.
    solve::torque_motor(&mut p, &c, i_rated, log)?;
    p.K_p = base.K_p * (i_rated / i_base) * (base.x_s_max / p.x_s_max);
    p.K_I = if base.K_p > 0.0 {
        base.K_I / base.K_p * p.K_p
    } else {
        base.K_I
    };
    log("size: spool loop and armature damping (-90 deg frequency, damping)");
    let fit_stop = solve::dynamics(&mut p, &c, ds, base, log)?;
    log("size: measuring every figure of the sized set");
    let figures = figures::measure(&p, &c, i_rated, ds.f_90_Hz.value).map_err(SizeError::Model)?;
    let checks = checks(ds, &figures);
    let s = Sizing {
        datasheet: ds.clone(),
        params: p,
        conditions: c,
        figures,
        checks,
        fit_stop,
    };
    if let Some(bad) = s.checks.iter().find(|c| !c.within) {
        return Err(SizeError::Unreachable {
            figure: bad.key,
            reason: unreachable_reason(&s, bad),
        });
    }
    Ok(s)
}

fn unreachable_reason(s: &Sizing, bad: &Check) -> String {
    let with_unit = |v: f64| {
        format!(
            "{v:.4}{}{}",
            if bad.unit.is_empty() { "" } else { " " },
            bad.unit
        )
    };
    let got = bad
        .achieved
        .map(with_unit)
        .unwrap_or_else(|| "no -90 deg crossing near the target".into());
    let mut why = format!(
        "the closest sized set gives {got} for {} +-{} %",
        with_unit(bad.target),
        bad.tolerance_pct
    );
    if matches!(bad.key, "f_90_Hz" | "damping") {
        let f = s.figures;
        why += &format!(
            " (-90 deg at {}, damping {}, with the spool-loop gain K_p = {:.0} A/m and the armature damping B_f = {:.3e} N m s/rad; fit: {}): the pair f_90 {} Hz, damping {} is out of reach of this pilot stage at {} bar",
            f.f_90.map(|v| format!("{v:.0} Hz")).unwrap_or_else(|| "-".into()),
            f.damping.map(|v| format!("{v:.3}")).unwrap_or_else(|| "-".into()),
            s.params.K_p,
            s.params.B_f,
            s.fit_stop,
            s.datasheet.f_90_Hz.value,
            s.datasheet.damping.value,
            s.datasheet.supply_pressure_bar
        );
    }
    why
}

/// Every figure against its target.
pub fn checks(ds: &Datasheet, f: &Figures) -> Vec<Check> {
    let i_rated = ds.rated_current_mA.value;
    let achieved = [
        Some(f.rated_flow * LPM),
        // The current that would hold full stroke, to first order in the measured stroke.
        Some(i_rated / f.stroke_at_rated_current),
        Some(f.null_leakage * LPM),
        f.f_90,
        f.damping,
    ];
    let units = ["l/min", "mA", "l/min", "Hz", ""];
    ds.figures()
        .iter()
        .zip(achieved)
        .zip(units)
        .map(|(((key, fig), a), unit)| Check {
            key,
            unit,
            target: fig.value,
            tolerance_pct: fig.tolerance_pct,
            achieved: a,
            within: a.is_some_and(|v| fig.holds(v)),
        })
        .collect()
}

impl Sizing {
    /// The parameters to write: those the sizing sets and any other that differs from the
    /// FMU's start values, in modelDescription.xml order.
    pub fn parameter_values(&self) -> Vec<(String, f64)> {
        let d = Parameters::default();
        VARIABLES
            .iter()
            .filter(|v| v.causality == Causality::Parameter && v.ty != VarType::Boolean)
            .filter_map(|v| {
                let (a, b) = match v.ty {
                    VarType::Real => (self.params.get_real(v.vr)?, d.get_real(v.vr)?),
                    _ => (
                        self.params.get_integer(v.vr)? as f64,
                        d.get_integer(v.vr)? as f64,
                    ),
                };
                (SIZED.contains(&v.name) || a != b).then(|| (v.name.to_string(), a))
            })
            .collect()
    }

    /// The figures as JSON (targets, achieved values, tolerances, and the figures that are
    /// not sized but reported: static error, pilot flow).
    pub fn figures_json(&self) -> Value {
        let f = self.figures;
        json!({
            "checks": self.checks.iter().map(|c| json!({
                "figure": c.key, "unit": c.unit, "target": c.target, "tolerance_pct": c.tolerance_pct,
                "achieved": c.achieved, "within_tolerance": c.within,
            })).collect::<Vec<_>>(),
            "stroke_at_rated_current_pct": 100.0 * f.stroke_at_rated_current,
            "static_error_at_rated_flow_pct": 100.0 * f.static_error,
            "pilot_flow_at_null_lpm": f.pilot_flow * LPM,
        })
    }

    /// The set as a parameter-set file's content (JSON extras: datasheet, operating point,
    /// figures).
    pub fn parameter_set(&self) -> ParameterSet {
        let mut extra = Map::new();
        extra.insert(
            "generated_by".into(),
            json!(format!("servovalve size {}", env!("CARGO_PKG_VERSION"))),
        );
        extra.insert("datasheet".into(), self.datasheet.to_json());
        extra.insert(
            "operating_point".into(),
            json!({"p_S": self.conditions.p_S, "p_T": self.conditions.p_T, "unit": "Pa",
                   "note": "absolute supply and tank pressures of the datasheet: inputs of the FMU, not parameters"}),
        );
        extra.insert("figures".into(), self.figures_json());
        extra.insert("dynamic_fit".into(), json!(self.fit_stop));
        ParameterSet {
            name: format!("servovalve sized: {}", self.datasheet.name),
            description: format!(
                "Parameters sized by servovalve size for the datasheet '{}' ({} l/min at {} bar, {} mA, {} l/min null leakage, -90 deg at {} Hz with damping {} at 5 % stroke, {} bar supply). An estimate that reproduces these figures, not an identified valve.",
                self.datasheet.name,
                self.datasheet.rated_flow_lpm.value,
                self.datasheet.valve_drop_bar,
                self.datasheet.rated_current_mA.value,
                self.datasheet.null_leakage_lpm.value,
                self.datasheet.f_90_Hz.value,
                self.datasheet.damping.value,
                self.datasheet.supply_pressure_bar
            ),
            values: self.parameter_values(),
            extra,
        }
    }

    /// A table for a reader: figure, target, achieved, error, tolerance.
    pub fn summary(&self) -> String {
        let mut s = format!(
            "{:<18} {:>12} {:>12} {:>9} {:>10}\n",
            "figure", "target", "sized set", "error", "tolerance"
        );
        for c in &self.checks {
            let (a, e) = match c.achieved {
                Some(v) => (
                    format!("{v:.4}"),
                    format!("{:+.2} %", 100.0 * (v / c.target - 1.0)),
                ),
                None => ("-".into(), "-".into()),
            };
            s += &format!(
                "{:<18} {:>12} {:>12} {:>9} {:>8} %{}\n",
                c.key,
                format!("{}", c.target),
                a,
                e,
                c.tolerance_pct,
                if c.within { "" } else { "  NOT MET" }
            );
        }
        let f = self.figures;
        s += &format!(
            "also: static error at rated flow {:.3} % of stroke, stroke at rated current {:.2} %, pilot flow at null {:.3} l/min\n",
            100.0 * f.static_error,
            100.0 * f.stroke_at_rated_current,
            f.pilot_flow * LPM
        );
        let p = &self.params;
        s += &format!(
            "sized: w = {:.3} mm, stroke {:.3} mm, laps {:+.3} um, K_m = {:.4} N m/A, i_max = {:.0} mA, K_p = {:.0} A/m, K_I = {:.4e} A/(m s), B_f = {:.4e} N m s/rad\n",
            1e3 * p.w,
            1e3 * p.x_s_max,
            1e6 * p.x_10,
            p.K_m,
            1e3 * p.i_max,
            p.K_p,
            p.K_I,
            p.B_f
        );
        s
    }
}
