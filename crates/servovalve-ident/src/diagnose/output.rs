//! The diagnosis written out: JSON, a human summary, and the extended model's parameter
//! set as start values (JSON, CSV or an SSP 1.0 parameter set, `.ssv`).

use std::path::Path;

use serde_json::{json, Value};

use super::{describe_values, unit_of, Diagnosis, PointError, Verdict};
use servovalve::params::Parameters;
use servovalve::variables::{by_name, Causality, VarType, GUID, MODEL_IDENTIFIER, VARIABLES};

/// The parameters of `p` that differ from the FMU's start values, in XML order.
pub fn differing(p: &Parameters) -> Vec<(String, f64)> {
    let d = Parameters::default();
    VARIABLES
        .iter()
        .filter(|v| v.causality == Causality::Parameter)
        .filter_map(|v| {
            let (a, b) = match v.ty {
                VarType::Real => (p.get_real(v.vr)?, d.get_real(v.vr)?),
                VarType::Integer => (p.get_integer(v.vr)? as f64, d.get_integer(v.vr)? as f64),
                VarType::Boolean => return None,
            };
            (a != b).then(|| (v.name.to_string(), a))
        })
        .collect()
}

fn f(v: f64) -> Value {
    if v.is_finite() {
        json!(v)
    } else {
        Value::Null
    }
}

/// The diagnosis as JSON.
pub fn to_json(d: &Diagnosis) -> Value {
    let errs = |v: &[PointError]| {
        v.iter()
            .map(|e| json!({"amplitude_pct": e.amplitude_pct, "supply_pressure_Pa": e.supply_Pa, "frequency_Hz": e.frequency_Hz, "gain_error_dB": f(e.gain_error_dB), "phase_error_deg": f(e.phase_error_deg)}))
            .collect::<Vec<_>>()
    };
    let verdict = match &d.verdict {
        Verdict::NoEffect => json!({"kind": "no_effect"}),
        Verdict::Named(id) => json!({"kind": "named", "effect": id}),
        Verdict::Ambiguous(ids) => json!({"kind": "ambiguous", "effects": ids}),
        Verdict::WorseOnHeldOut(id) => json!({"kind": "worse_on_held_out", "effect": id}),
        Verdict::PartlyExplained(r) => remainder_json(r),
    };
    json!({
        "data_set": d.data_name,
        "synthetic": d.synthetic,
        "warnings": d.warnings,
        "split": d.split,
        "n_train": d.n_train,
        "n_held_out": d.n_held,
        "criterion": d.criterion.name(),
        "margin": d.margin,
        "base_uncertainty": d.base_uncertainty,
        "deg_per_dB": d.deg_per_db,
        "verdict": verdict,
        "explanation": d.explanation,
        "separating_test": d.separating_test,
        "extended_model": d.chosen,
        "parameter_set": d.parameter_set.iter().map(|(n, v)| json!({"name": n, "value": v, "unit": unit_of(n)})).collect::<Vec<_>>(),
        "candidates": d.candidates.iter().map(|c| json!({
            "id": c.id.to_string(),
            "criterion": f(c.criterion),
            "ssr": f(c.ssr),
            "parameters": c.parameters.iter().map(|p| json!({
                "name": p.name, "unit": p.unit, "start": p.start, "value": p.value,
                "sd": p.sd, "ci_low": p.ci.map(|c| c.0), "ci_high": p.ci.map(|c| c.1), "at_bound": p.at_bound,
                "ci_with_base_low": p.ci_with_base.map(|c| c.0), "ci_with_base_high": p.ci_with_base.map(|c| c.1)
            })).collect::<Vec<_>>(),
            "train_rms_dB": f(c.train_rms_dB), "train_rms_deg": f(c.train_rms_deg),
            "held_out_rms_dB": f(c.held_rms_dB), "held_out_rms_deg": f(c.held_rms_deg),
            "held_out": errs(&c.held_out),
            "held_out_prediction_sd": c.held_sd.iter().map(|(g, p)| json!({"gain_dB": f(*g), "phase_deg": f(*p)})).collect::<Vec<_>>(),
            "sweeps": c.evaluations, "termination": c.termination, "intervals": c.intervals,
        })).collect::<Vec<_>>(),
        "failed": d.failed.iter().map(|(id, why)| json!({"id": id.to_string(), "reason": why})).collect::<Vec<_>>(),
        "pairs_not_fitted": d.pairs_not_fitted.iter().map(|(id, g)| json!({"id": id.to_string(), "predicted_gain": f(*g)})).collect::<Vec<_>>(),
        "held_out_gain": {
            "rms_before_dB": f(d.held_rms_base.0), "rms_before_deg": f(d.held_rms_base.1),
            "rms_after_dB": f(d.held_rms_extended.0), "rms_after_deg": f(d.held_rms_extended.1),
            "points": d.held_out.iter().map(|h| json!({
                "amplitude_pct": h.amplitude_pct, "supply_pressure_Pa": h.supply_Pa, "frequency_Hz": h.frequency_Hz,
                "before_gain_error_dB": f(h.base_gain_dB), "before_phase_error_deg": f(h.base_phase_deg),
                "after_gain_error_dB": f(h.extended_gain_dB), "after_phase_error_deg": f(h.extended_phase_deg),
            })).collect::<Vec<_>>(),
        },
        "calibration": calibration_json(d),
        "per_amplitude": d.per_amplitude.iter().map(|r| json!({
            "amplitude_pct": r.amplitude_pct, "best": r.best, "vs_base": f(r.vs_base), "runner_up": r.runner_up,
        })).collect::<Vec<_>>(),
        "test_advice": d.test_advice.as_ref().map(|a| json!({
            "test": a.test,
            "resolves": a.resolves,
            "detection": a.detection.as_ref().map(|g| json!({
                "effect": g.effect.to_string(), "parameter": g.parameter, "unit": g.unit,
                "direction": if g.off_at_max { "below" } else { "above" },
                "limit_now": g.now.and_then(|v| v.is_finite().then_some(v)),
                "limit_with_test": g.with_test.and_then(|v| v.is_finite().then_some(v)),
            })),
            "parameters": a.parameters.iter().map(|(n, now, with)| json!({
                "name": n, "half_width_95_relative_now": f(*now), "half_width_95_relative_with_test": f(*with),
            })).collect::<Vec<_>>(),
        })),
        "detection_limits": d.detection_limits.iter().map(|l| json!({
            "effect": l.effect.to_string(), "parameter": l.parameter, "unit": l.unit, "limit": l.limit.and_then(|v| v.is_finite().then_some(v)),
            "direction": if l.off_at_max { "below" } else { "above" },
            "signature_at_typical_sd": f(l.signature_at_typical),
        })).collect::<Vec<_>>(),
        "elapsed_s": d.elapsed_s,
        "sine_tests": d.sine_tests,
        "sensitivity_runs": d.sensitivity_runs,
    })
}

/// A "partly explained" verdict's structured fields (`diagnose/adequacy.rs`).
fn remainder_json(r: &super::Remainder) -> Value {
    let w = &r.worst_point;
    json!({
        "kind": "partly_explained",
        "model": r.model.to_string(),
        "ranking_verdict": r.ranking_verdict,
        "fit_ratio_limit": super::FIT_RATIO,
        "noise_per_weighted_residual": super::NOISE,
        "train_rms_dB": f(r.train_rms_dB), "train_rms_deg": f(r.train_rms_deg),
        "held_out_rms_dB": f(r.held_rms_dB), "held_out_rms_deg": f(r.held_rms_deg),
        "train_ratio": f(r.train_ratio), "held_out_ratio": f(r.held_ratio),
        "band_Hz": r.band_Hz.map(|(lo, hi)| json!({"low": lo, "high": hi})),
        "worst_amplitude": {
            "amplitude_pct": f(r.worst_amplitude_pct),
            "rms_dB": f(r.worst_amplitude_rms_dB), "rms_deg": f(r.worst_amplitude_rms_deg),
        },
        "worst_point": {
            "amplitude_pct": w.amplitude_pct, "supply_pressure_Pa": w.supply_Pa, "frequency_Hz": w.frequency_Hz,
            "gain_error_dB": f(w.gain_error_dB), "phase_error_deg": f(w.phase_error_deg),
        },
        "closest": r.closest.iter().map(|c| json!({
            "id": c.id.to_string(), "vs_base": f(c.vs_base),
            "train_rms_dB": f(c.train_rms_dB), "train_rms_deg": f(c.train_rms_deg),
            "held_out_rms_dB": f(c.held_rms_dB), "held_out_rms_deg": f(c.held_rms_deg),
        })).collect::<Vec<_>>(),
    })
}

/// The further test in one sentence.
pub fn advice_text(a: &super::TestAdvice) -> String {
    if let Some(r) = &a.resolves {
        return format!("further test: {}: {r}", a.test);
    }
    let list = |now: bool| {
        a.parameters
            .iter()
            .map(|(n, x, y)| format!("{n} to +-{:.1} %", 100.0 * if now { x } else { y }))
            .collect::<Vec<_>>()
            .join(", ")
    };
    format!(
        "further test: these data determine only {} (95 %); adding {} would determine {} (predicted at the fitted values, to first order, with the same noise)",
        list(true),
        a.test,
        list(false)
    )
}

fn calibration_json(d: &Diagnosis) -> Value {
    let c = &d.calibration;
    json!({
        "leakage_calibrated": c.leakage.iter().map(|(n, v)| json!({"name": n, "value": v, "unit": unit_of(n)})).collect::<Vec<_>>(),
        "identifiability": c.sensitivities.iter().map(|s| json!({
            "name": s.name, "rms_dB_for_10pct": f(s.effect_10pct), "independence": f(s.independence),
            "calibrated": s.chosen, "reason": s.reason,
        })).collect::<Vec<_>>(),
        "singular_values": c.singular_values,
        "calibrated": c.fit.parameters.iter().map(|p| json!({
            "name": p.name, "unit": p.unit, "start": p.start, "value": p.value,
            "change_pct": 100.0 * (p.value / p.start - 1.0),
            "ci_low": p.ci.map(|c| c.0), "ci_high": p.ci.map(|c| c.1), "at_bound": p.at_bound,
        })).collect::<Vec<_>>(),
        "start_set_off": c.off.iter().map(|(n, pct, (lo, hi))| json!({
            "name": n, "change_pct": pct, "ci_low_pct": lo, "ci_high_pct": hi,
        })).collect::<Vec<_>>(),
        "start_set_off_if_others_nominal": c.off_if_others_nominal.iter().map(|(n, pct, (lo, hi))| json!({
            "name": n, "change_pct": pct, "ci_low_pct": lo, "ci_high_pct": hi,
        })).collect::<Vec<_>>(),
    })
}

/// The calibration in words (several lines).
pub fn calibration_text(d: &Diagnosis) -> String {
    let c = &d.calibration;
    let mut s = String::new();
    if !c.leakage.is_empty() {
        s += &format!(
            "metering parameters from the leakage curve: {}
",
            c.leakage
                .iter()
                .map(|(n, v)| format!("{n} = {v:.4e} {}", unit_of(n)))
                .collect::<Vec<_>>()
                .join(", ")
        );
    }
    s += "identifiability of the base parameters on the training part (RMS change for 10 %, independent fraction):
";
    for b in &c.sensitivities {
        s += &format!(
            "  {:6} {:8.3} dB {:5.0} %  {}
",
            b.name,
            b.effect_10pct,
            100.0 * b.independence,
            b.reason
        );
    }
    if !c.singular_values.is_empty() {
        let (hi, lo) = (c.singular_values[0], *c.singular_values.last().unwrap());
        s += &format!(
            "  singular values of the normalised sensitivities: {} (condition {:.0})
",
            c.singular_values
                .iter()
                .map(|v| format!("{v:.3}"))
                .collect::<Vec<_>>()
                .join(", "),
            hi / lo.max(f64::MIN_POSITIVE)
        );
    }
    if c.fit.parameters.is_empty() {
        s += "calibrated base model: nothing calibrated (the start set)
";
    } else {
        s += &format!(
            "calibrated base model: {}
",
            describe_values(&c.fit)
        );
    }
    s += &off_text(d);
    s
}

/// Base parameters off the start set as "name +x.x % [lo, hi]", joined by commas.
pub(super) fn off_list(v: &[(String, f64, (f64, f64))]) -> String {
    v.iter()
        .map(|(n, pct, (lo, hi))| format!("{n} {pct:+.1} % [{lo:+.1}, {hi:+.1}]"))
        .collect::<Vec<_>>()
        .join(", ")
}

/// Which base parameters of the start set are off, and by how much (one line, or empty).
pub fn off_text(d: &Diagnosis) -> String {
    let c = &d.calibration;
    let mut s = String::new();
    if !c.off.is_empty() {
        s += &format!(
            "start set off (the calibrated value's interval, with the uncalibrated base parameters' uncertainty, excludes the start value): {}\n",
            off_list(&c.off)
        );
    }
    if !c.off_if_others_nominal.is_empty() {
        s += &format!(
            "off only if the uncalibrated base parameters are at their start values (with their assumed {:.0} % uncertainty it may stand in for one of them): {}\n",
            100.0 * d.base_uncertainty,
            off_list(&c.off_if_others_nominal)
        );
    }
    s
}

/// A human summary (several lines): split, ranking, verdict, held-out gain. It does not
/// repeat the data set's banner (synthetic data, reader's warnings), which the caller prints
/// first, as every command of the CLI does.
pub fn summary(d: &Diagnosis) -> String {
    let mut s = String::new();
    s += &format!(
        "split: {} ({} training, {} held-out points)\n",
        d.split, d.n_train, d.n_held
    );
    s += &format!(
        "criterion: {} on the weighted training residuals (1 dB ~ {} deg), clear margin {}\n\n",
        d.criterion.name(),
        d.deg_per_db,
        d.margin
    );
    s += &calibration_text(d);
    s += "\n";
    s += "rank candidate     criterion   vs best  train dB  train deg  held dB  held deg  fitted\n";
    let best = d.candidates.first().map(|c| c.criterion).unwrap_or(0.0);
    for (i, c) in d.candidates.iter().enumerate() {
        s += &format!(
            "{:4} {:13} {:9.1} {:9.1} {:9.3} {:10.2} {:8.3} {:9.2}  {}\n",
            i + 1,
            c.id,
            c.criterion,
            c.criterion - best,
            c.train_rms_dB,
            c.train_rms_deg,
            c.held_rms_dB,
            c.held_rms_deg,
            describe_values(c)
        );
    }
    if d.candidates.iter().any(|c| !c.intervals) {
        s += &format!(
            "     (standard errors only for the hypotheses within {} of the best: the others are rejected by far)\n",
            super::INTERVAL_MARGINS * d.margin
        );
    }
    for (id, why) in &d.failed {
        s += &format!("     {id:13} failed: {why}\n");
    }
    if !d.pairs_not_fitted.is_empty() {
        s += &format!(
            "     pairs not fitted (predicted to gain no more than {} on the best single effect): {}\n",
            super::pairs::PAIR_SCREEN,
            d.pairs_not_fitted.iter().map(|(id, g)| format!("{id} {g:+.1}")).collect::<Vec<_>>().join(", ")
        );
    }
    if !d.per_amplitude.is_empty() {
        s += "\nper amplitude (training points of each amplitude alone): ";
        s += &d
            .per_amplitude
            .iter()
            .map(|r| {
                format!(
                    "{} %: {} ({:+.1} against the base)",
                    r.amplitude_pct, r.best, r.vs_base
                )
            })
            .collect::<Vec<_>>()
            .join("; ");
        s += "\n";
    }
    s += &format!("\nverdict: {}\n", d.explanation);
    if let Some(t) = &d.separating_test {
        s += &format!("to separate them: {t}\n");
    }
    if let Some(a) = &d.test_advice {
        s += &format!("{}\n", advice_text(a));
    }
    if !d.detection_limits.is_empty() {
        s += &format!("{}\n", super::limits::text(&d.detection_limits));
    }
    s += &format!(
        "\nheld-out errors, base -> extended ({}):\n  RMS gain {:.3} dB -> {:.3} dB, RMS phase {:.2} deg -> {:.2} deg\n",
        d.chosen, d.held_rms_base.0, d.held_rms_extended.0, d.held_rms_base.1, d.held_rms_extended.1
    );
    s += "  amplitude %  frequency Hz   gain dB before  after   phase deg before  after\n";
    for h in &d.held_out {
        s += &format!(
            "  {:11.1} {:13.2} {:15.3} {:7.3} {:17.2} {:7.2}\n",
            h.amplitude_pct,
            h.frequency_Hz,
            h.base_gain_dB,
            h.extended_gain_dB,
            h.base_phase_deg,
            h.extended_phase_deg
        );
    }
    s
}

/// Writes the extended model's parameter set (those differing from the FMU's start values)
/// by the file's extension: `.json`, `.csv` (`name,value,unit`) or `.ssv` (SSP 1.0
/// parameter set).
pub fn write_parameter_set(path: &Path, d: &Diagnosis) -> Result<(), String> {
    let ext = path
        .extension()
        .map(|e| e.to_string_lossy().to_lowercase())
        .unwrap_or_default();
    let text = match ext.as_str() {
        "json" => {
            let v = json!({
                "model": MODEL_IDENTIFIER,
                "guid": GUID,
                "description": format!("start values of the extended model ({}) fitted by servovalve diagnose to {}", d.chosen, d.data_name),
                "synthetic_data": d.synthetic,
                "effect": d.chosen,
                "parameters": d.parameter_set.iter().map(|(n, v)| json!({"name": n, "value": v, "unit": unit_of(n)})).collect::<Vec<_>>(),
            });
            serde_json::to_string_pretty(&v).expect("a JSON value serialises") + "\n"
        }
        "csv" => {
            let mut t = String::from("name,value,unit\n");
            for (n, v) in &d.parameter_set {
                t += &format!("{n},{v:e},{}\n", unit_of(n));
            }
            t
        }
        "ssv" => {
            let mut t = String::from("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
            t += &format!(
                "<ssv:ParameterSet xmlns:ssv=\"http://ssp-standard.org/SSP1/SystemStructureParameterValues\" version=\"1.0\" name=\"{}\">\n  <ssv:Parameters>\n",
                xml_escape(&format!("{MODEL_IDENTIFIER} extended: {}", d.chosen))
            );
            for (n, v) in &d.parameter_set {
                let integer = by_name(n).is_some_and(|v| v.ty == VarType::Integer);
                let value = if integer {
                    format!("<ssv:Integer value=\"{}\"/>", *v as i64)
                } else {
                    format!("<ssv:Real value=\"{v:e}\"/>")
                };
                t += &format!(
                    "    <ssv:Parameter name=\"{}\">{value}</ssv:Parameter>\n",
                    xml_escape(n)
                );
            }
            t += "  </ssv:Parameters>\n</ssv:ParameterSet>\n";
            t
        }
        _ => {
            return Err(format!(
                "{}: the parameter set's extension must be .json, .csv or .ssv",
                path.display()
            ))
        }
    };
    servovalve_data::files::write_atomic(path, text.as_bytes())
        .map(|_| ())
        .map_err(|e| e.to_string())
}

fn xml_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}
