//! The blind study's output: one line per case, the Markdown table with the details of each
//! case (ranking, held-out errors of every candidate, the base parameters against the
//! truth), and the JSON.

use serde_json::{json, Map, Value};

use super::{
    beyond_tolerance, default_of, expected_id, misses, perturbation, recovered, standing, Case,
    Grid, Outcome, Standing, PERTURBED,
};
use servovalve_ident::diagnose::{self, Diagnosis, Verdict};

/// The verdict in a few words.
pub fn verdict_text(v: &Verdict) -> String {
    match v {
        Verdict::NoEffect => "no effect".into(),
        Verdict::Named(id) => id.clone(),
        Verdict::Ambiguous(ids) => format!("ambiguous: {}", ids.join(", ")),
        Verdict::WorseOnHeldOut(id) => format!("worse on held-out: {id}"),
        Verdict::PartlyExplained(r) => format!(
            "partly explained (closest: {})",
            r.closest
                .first()
                .map_or("none".to_string(), |c| c.id.to_string())
        ),
    }
}

/// The truth in a few words.
pub fn truth_text(case: &Case) -> String {
    if case.hidden.is_empty() {
        return "none".into();
    }
    case.hidden
        .iter()
        .map(|e| format!("{} {}={:.4e}", e.id, e.parameter, e.value))
        .collect::<Vec<_>>()
        .join(", ")
}

/// The fitted hidden parameters with their errors, in a few words.
fn fitted_text(o: &Outcome) -> String {
    let r = recovered(&o.case, &o.diagnosis);
    if r.is_empty() {
        return "-".into();
    }
    r.iter()
        .map(|(e, p)| match p {
            Some(p) => {
                // Whether the truth is inside the widest interval the diagnosis gives.
                let covered = match p.ci_with_base.or(p.ci) {
                    Some((lo, hi)) if (lo..=hi).contains(&e.value) => ", inside its interval",
                    Some(_) => ", OUTSIDE its interval",
                    None => "",
                };
                format!(
                    "{}={:.4e} ({:+.1} %{covered})",
                    e.parameter,
                    p.value,
                    100.0 * (p.value / e.value - 1.0)
                )
            }
            None => format!("{}: not fitted", e.parameter),
        })
        .collect::<Vec<_>>()
        .join(", ")
}

/// The ranking: each candidate's criterion against the base model's, best first.
pub fn ranking_text(d: &Diagnosis, n: usize) -> String {
    let base = d.candidate("base").map_or(f64::NAN, |b| b.criterion);
    d.candidates
        .iter()
        .take(n)
        .map(|c| format!("{} {:+.1}", c.id, c.criterion - base))
        .collect::<Vec<_>>()
        .join(", ")
}

/// The calibrated base parameters of the chosen model against the truth: name, fitted
/// change and true change (per cent of the default).
pub fn base_recovery(o: &Outcome) -> Vec<(String, f64, Option<f64>)> {
    let d = &o.diagnosis;
    let truth = perturbation(&o.case);
    let chosen = d.candidate(&d.chosen);
    let in_chosen = |name: &str| {
        chosen.and_then(|c| {
            c.parameters
                .iter()
                .find(|p| p.name == name)
                .map(|p| p.value)
        })
    };
    diagnose::BASE_CANDIDATES
        .iter()
        .filter_map(|&n| {
            let cal = d
                .calibration
                .fit
                .parameters
                .iter()
                .find(|p| p.name == n)
                .map(|p| p.value);
            let v = in_chosen(n).or(cal)?;
            let def = default_of(n);
            let t = truth
                .iter()
                .find(|(m, _)| *m == n)
                .map(|(_, t)| 100.0 * (t / def - 1.0));
            Some((n.to_string(), 100.0 * (v / def - 1.0), t))
        })
        .collect()
}

/// The hidden parameters' information limits: "name +-x %" (95 %), "-" for none.
pub fn limits_text(o: &Outcome) -> String {
    if o.limits.is_empty() {
        return "-".into();
    }
    o.limits
        .iter()
        .map(|l| format!("{} +-{:.1} %", l.parameter, 100.0 * l.half_width_95()))
        .collect::<Vec<_>>()
        .join(", ")
}

/// Whether a hidden parameter misses the tolerance where the data do not determine it so
/// well (its information limit wider than the tolerance).
pub fn beyond_the_data(o: &Outcome) -> bool {
    recovered(&o.case, &o.diagnosis).iter().any(|(h, p)| {
        p.as_ref().map_or(true, |p| misses(h, p.value))
            && beyond_tolerance(&o.limits, h.parameter).is_some()
    })
}

/// One line per case: truth (and the size of its signature), verdict, fitted values with errors, held-out RMS before and
/// after, time, pass or the reasons of failure.
pub fn line(o: &Outcome) -> String {
    let d = &o.diagnosis;
    format!(
        "{:<18} truth {:<44} (signature RMS {:.3} dB / {:.2} deg, max {:.2} dB / {:.1} deg; information limit {}) verdict {:<34} fitted {:<44} held-out {:.3} dB / {:.2} deg -> {:.3} dB / {:.2} deg  {:.0}+{:.0} s  {}",
        o.case.name,
        truth_text(&o.case),
        o.signature[0],
        o.signature[1],
        o.signature[2],
        o.signature[3],
        limits_text(o),
        verdict_text(&d.verdict),
        fitted_text(o),
        d.held_rms_base.0,
        d.held_rms_base.1,
        d.held_rms_extended.0,
        d.held_rms_extended.1,
        o.data_s,
        o.diagnose_s,
        if o.passed() { "PASS".to_string() } else { format!("FAIL: {}", o.failures.join("; ")) }
    )
}

/// The confusion table of the verdicts (issue 17, item 8; [`super::Standing`]): per
/// standing, how many cases and which, as Markdown.
pub fn confusion_table(outcomes: &[Outcome]) -> String {
    let mut s = String::from(
        "| right | honest | partly explained | confidently wrong |\n|---|---|---|---|\n",
    );
    let of = |w: Standing| -> Vec<&str> {
        outcomes
            .iter()
            .filter(|o| standing(&o.case, &o.diagnosis) == w)
            .map(|o| o.case.name)
            .collect()
    };
    let cells: Vec<String> = Standing::ALL
        .iter()
        .map(|w| {
            let names = of(*w);
            if names.is_empty() {
                "0".to_string()
            } else {
                format!("{} ({})", names.len(), names.join(", "))
            }
        })
        .collect();
    s += &format!("| {} |\n", cells.join(" | "));
    s
}

/// The study as a Markdown table, with the ranking and the base calibration per case.
pub fn markdown(outcomes: &[Outcome], grid: &Grid) -> String {
    let mut s = String::from("# Blind study of the diagnosis\n\n");
    s +=
        &format!(
        "Data through another path than the fit (fixed settling 5 cycles / 0.05 s from rest, \
         fit 3 cycles / 0.03 s, rtol 1e-8, step division 2, interpolated command), {} amplitudes ({} %) x {} \
         frequencies {} Hz to {} Hz (the follow-up cases \"at low amplitudes\": the same valves at \
         1, 3, 10 %, the separating test of an amplitude-dependent effect), noise 0.05 dB / 0.3 deg, leakage curve, base parameters \
         {} each 5 % off (12 % in the cases \"on a base 12 % off\"; seeded signs). Diagnosis from the defaults, default options. \
         Acceptance: the effect named (or ambiguous among look-alikes), its parameter within \
         10 %, the extended model within 0.5 dB / 6 deg RMS on the held-out band. \
         \"inside / OUTSIDE its interval\": whether the hidden value is in the fitted \
         parameter's widest 95 % interval (with the uncalibrated base parameters' assumed \
         5 % uncertainty where the diagnosis gives it, for the extended model). \
         \"information limit\": the half-width of the 95 % interval an ideal estimator would \
         reach at the truth (posterior of the training points' sensitivities at the noise, \
         every perturbed base parameter under its 5 % prior; `blind/information.rs`): where \
         it exceeds 10 %, no diagnosis can meet the 10 % acceptance on these data.\n\n",
        grid.amplitudes_pct.len(),
        grid.amplitudes_pct.iter().map(|a| a.to_string()).collect::<Vec<_>>().join(", "),
        grid.points,
        grid.f_min_Hz,
        grid.f_max_Hz,
        PERTURBED.join(", ")
    );
    s += "| case | truth | signature RMS / max (dB / deg) | information limit (95 %) | verdict | fitted (error) | held-out base (dB / deg) | held-out extended (dB / deg) | time (s) | result |\n";
    s += "|---|---|---|---|---|---|---|---|---|---|\n";
    for o in outcomes {
        let d = &o.diagnosis;
        s += &format!(
            "| {} | {} | {:.3} / {:.2}, {:.2} / {:.1} | {} | {} | {} | {:.3} / {:.2} | {:.3} / {:.2} | {:.0} + {:.0} | {} |\n",
            o.case.name,
            truth_text(&o.case),
            o.signature[0],
            o.signature[1],
            o.signature[2],
            o.signature[3],
            limits_text(o),
            verdict_text(&d.verdict),
            fitted_text(o),
            d.held_rms_base.0,
            d.held_rms_base.1,
            d.held_rms_extended.0,
            d.held_rms_extended.1,
            o.data_s,
            o.diagnose_s,
            if o.passed() { "pass".to_string() } else { format!("FAIL: {}", o.failures.join("; ")) }
        );
    }
    let beyond: Vec<&str> = outcomes
        .iter()
        .filter(|o| beyond_the_data(o))
        .map(|o| o.case.name)
        .collect();
    s += &format!(
        "\nVerdicts against the truth (right / honest: look-alikes with their separating test, or no effect below the stated detection limit / partly explained: no cause named / confidently wrong):\n\n{}",
        confusion_table(outcomes)
    );
    s += &format!(
        "\n{} of {} cases pass{}.\n\n## Details\n\n",
        outcomes.iter().filter(|o| o.passed()).count(),
        outcomes.len(),
        if beyond.is_empty() {
            String::new()
        } else {
            format!(
                "; in {} of the failures a hidden parameter misses 10 % where these data do not determine it so well ({})",
                beyond.len(),
                beyond.join(", ")
            )
        }
    );
    for o in outcomes {
        let d = &o.diagnosis;
        s += &format!("### {}\n\n", o.case.name);
        let g = o.case.grid(grid);
        s += &format!(
            "- data: amplitudes {} % x {} frequencies {} Hz to {} Hz, supply {} bar\n",
            g.amplitudes_pct
                .iter()
                .map(|a| a.to_string())
                .collect::<Vec<_>>()
                .join(", "),
            g.points,
            g.f_min_Hz,
            g.f_max_Hz,
            std::iter::once(&o.case.supply_Pa)
                .chain(o.case.extra_supplies_Pa)
                .map(|p| format!("{:.1}", p / 1e5))
                .collect::<Vec<_>>()
                .join(" and ")
        );
        s += &format!(
            "- ranking (criterion against the base): {}\n",
            ranking_text(d, 9)
        );
        s += &format!(
            "- held-out RMS of each candidate (dB / deg): {}\n",
            d.candidates
                .iter()
                .map(|c| format!("{} {:.3} / {:.2}", c.id, c.held_rms_dB, c.held_rms_deg))
                .collect::<Vec<_>>()
                .join(", ")
        );
        s += &format!(
            "- per amplitude: {}\n",
            d.per_amplitude
                .iter()
                .map(|a| format!("{} %: {} ({:+.1})", a.amplitude_pct, a.best, a.vs_base))
                .collect::<Vec<_>>()
                .join(", ")
        );
        s += &format!(
            "- base parameters of the chosen model ({}), fitted change against the true change: {}\n",
            d.chosen,
            base_recovery(o)
                .iter()
                .map(|(n, v, t)| match t {
                    Some(t) => format!("{n} {v:+.1} % (true {t:+.0} %)"),
                    None => format!("{n} {v:+.1} % (true 0 %)"),
                })
                .collect::<Vec<_>>()
                .join(", ")
        );
        if let Some(a) = &d.test_advice {
            s += &format!("- {}\n", diagnose::advice_text(a));
        }
        s += &format!("- explanation: {}\n\n", d.explanation);
    }
    s
}

/// The study as JSON: per case the truth, the verdict, the acceptance and the diagnosis'
/// own JSON.
pub fn to_json(outcomes: &[Outcome]) -> Value {
    json!(outcomes
        .iter()
        .map(|o| {
            json!({
                "case": o.case.name,
                "seed": o.case.seed,
                "hidden": o.case.hidden.iter().map(|e| json!({"effect": e.id.to_string(), "parameter": e.parameter, "value": e.value})).collect::<Vec<_>>(),
                "perturbation": perturbation(&o.case).iter().map(|(n, v)| (n.to_string(), json!(v))).collect::<Map<_, _>>(),
                "expected": expected_id(&o.case),
                "verdict": verdict_text(&o.diagnosis.verdict),
                "standing": standing(&o.case, &o.diagnosis).name(),
                "passed": o.passed(),
                "failures": o.failures,
                "signature": {"rms_dB": o.signature[0], "rms_deg": o.signature[1], "max_dB": o.signature[2], "max_deg": o.signature[3]},
                "information_limit": o.limits.iter().map(|l| json!({"parameter": l.parameter, "sd_relative": l.sd, "half_width_95_relative": l.half_width_95()})).collect::<Vec<_>>(),
                "beyond_the_data": beyond_the_data(o),
                "data_s": o.data_s,
                "diagnose_s": o.diagnose_s,
                "diagnosis": diagnose::to_json(&o.diagnosis),
            })
        })
        .collect::<Vec<_>>())
}
