//! The fidelity budget of the solver tolerance (`tools/bench/fidelity_budget.sh`): how far
//! each figure a user reads moves when the relative tolerance `rtol` is loosened, against a
//! tight reference (rtol 1e-10) computed in the same run, and how much work each tolerance
//! costs. The model's stated fidelity is about 0.1 dB / 1 deg against a bench (README, "What
//! is estimated"); a tolerance is within budget when nothing moves by more than a tenth of
//! that: 0.01 dB, 0.1 deg, 0.1 % of a catalogue figure. On top, the target for the
//! FMU's default: the standard case (1 s of a 100 Hz sine at 40 % stroke, 210 bar, 1e-4 s
//! communication steps, the command held over each step) with at most 1.5 internal steps
//! per communication step and an error of x_s at most 1e-4 of its amplitude.
//!
//! Prints one table per check and the largest tolerance that passes all of them; exits 1
//! if the tolerance given as the first argument (default: the parameter set's own `rtol`,
//! the FMU's default) is outside the budget.
//!
//! Run with `cargo run --release -p servovalve-size --example fidelity_budget [-- rtol]`.

use std::f64::consts::PI;

use servovalve::params::Parameters;
use servovalve::valve::{Inputs, Servovalve};
use servovalve_bench::frf::{log_space, sweep, ModelResponse, SineTestConfig};
use servovalve_size::size::figures::{measure, Conditions, Figures};

const RTOLS: [f64; 8] = [1e-6, 1e-5, 1e-4, 3e-4, 1e-3, 3e-3, 5e-3, 1e-2];
const REFERENCE_RTOL: f64 = 1e-10;
/// A tenth of the stated fidelity.
const GAIN_BUDGET_DB: f64 = 0.01;
const PHASE_BUDGET_DEG: f64 = 0.1;
const FIGURE_BUDGET_REL: f64 = 1e-3;
/// The target for the FMU's default.
const STEPS_PER_CALL_TARGET: f64 = 1.5;
const STANDARD_ERROR_TARGET: f64 = 1e-4;

/// The standard case at `rtol`: x_s at every communication point, internal steps.
fn standard_case(rtol: f64) -> (Vec<f64>, u64) {
    const H: f64 = 1e-4;
    let p = Parameters {
        rtol,
        ..Default::default()
    };
    let mut v = Servovalve::new(p).expect("the default set is valid");
    let mut xs = Vec::with_capacity(10_000);
    for k in 0..10_000 {
        let t = k as f64 * H;
        v.set_inputs(Inputs {
            u_cmd: 4.0 * (2.0 * PI * 100.0 * t).sin(),
            p_S: 211e5,
            p_T: 1e5,
            p_A: 106e5,
            p_B: 106e5,
            ..Inputs::default()
        })
        .expect("inputs in range");
        v.advance_to((k + 1) as f64 * H)
            .expect("the standard case runs");
        xs.push(v.outputs().x_s);
    }
    (xs, v.stats().steps)
}

fn responses(rtol: f64) -> Vec<ModelResponse> {
    let cfg = SineTestConfig {
        rtol: Some(rtol),
        ..SineTestConfig::new(211e5, 1e5)
    };
    sweep(
        &Parameters::default(),
        &[5.0, 40.0, 100.0],
        &log_space(10.0, 1000.0, 7),
        &cfg,
        &|_, _| {},
    )
    .expect("the sine tests run")
}

fn figures(rtol: f64) -> Figures {
    let p = Parameters {
        rtol,
        ..Default::default()
    };
    let c = Conditions {
        p_S: 211e5,
        p_T: 1e5,
        drop: 70e5,
    };
    measure(&p, &c, 0.040, 700.0).expect("the catalogue figures")
}

/// Largest gain (dB) and phase (deg) difference over every amplitude and frequency.
fn frf_difference(a: &[ModelResponse], b: &[ModelResponse]) -> (f64, f64) {
    let (mut dg, mut dp) = (0.0f64, 0.0f64);
    for (ra, rb) in a.iter().zip(b) {
        for (pa, pb) in ra.points.iter().zip(&rb.points) {
            dg = dg.max((pa.gain_dB - pb.gain_dB).abs());
            dp = dp.max((pa.phase_deg - pb.phase_deg).abs());
        }
    }
    (dg, dp)
}

/// Largest relative change of a catalogue figure (name, change).
fn figure_difference(a: &Figures, b: &Figures) -> (&'static str, f64) {
    let rel = |x: f64, y: f64| ((x - y) / y).abs();
    let opt = |x: Option<f64>, y: Option<f64>| match (x, y) {
        (Some(x), Some(y)) => rel(x, y),
        (None, None) => 0.0,
        _ => f64::INFINITY,
    };
    [
        ("rated flow", rel(a.rated_flow, b.rated_flow)),
        (
            "stroke at rated current",
            rel(a.stroke_at_rated_current, b.stroke_at_rated_current),
        ),
        ("null leakage", rel(a.null_leakage, b.null_leakage)),
        ("pilot flow", rel(a.pilot_flow, b.pilot_flow)),
        ("f_90 at 5 %", opt(a.f_90, b.f_90)),
        ("damping at 5 %", opt(a.damping, b.damping)),
    ]
    .into_iter()
    .fold(("", 0.0), |w, x| if x.1 > w.1 { x } else { w })
}

fn main() {
    let checked: f64 = match std::env::args().nth(1) {
        Some(s) => s
            .parse()
            .unwrap_or_else(|_| panic!("the tolerance to check must be a number, not {s:?}")),
        None => Parameters::default().rtol,
    };
    let (x_ref, ref_steps) = standard_case(REFERENCE_RTOL);
    let amplitude = 0.4 * Parameters::default().x_s_max;
    let frf_ref = responses(REFERENCE_RTOL);
    let fig_ref = figures(REFERENCE_RTOL);
    println!(
        "reference: rtol {REFERENCE_RTOL:e} ({:.1} internal steps per communication step in the standard case)",
        ref_steps as f64 / x_ref.len() as f64
    );
    println!(
        "{:>7} {:>10} {:>10} {:>10} {:>10} {:>12} {:>24} {:>5}",
        "rtol",
        "steps/call",
        "err/ampl",
        "FRF dB",
        "FRF deg",
        "figure rel",
        "(worst figure)",
        "pass"
    );
    let mut largest_passing = None;
    let mut rtols = RTOLS.to_vec();
    if !rtols.contains(&checked) {
        rtols.push(checked);
        rtols.sort_by(f64::total_cmp);
    }
    let mut checked_passes = false;
    for rtol in rtols {
        let (x, steps) = standard_case(rtol);
        let per_call = steps as f64 / x.len() as f64;
        let err = x
            .iter()
            .zip(&x_ref)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max)
            / amplitude;
        let (dg, dp) = frf_difference(&responses(rtol), &frf_ref);
        let (worst, df) = figure_difference(&figures(rtol), &fig_ref);
        let fidelity = dg <= GAIN_BUDGET_DB && dp <= PHASE_BUDGET_DEG && df <= FIGURE_BUDGET_REL;
        let pass = fidelity && err <= STANDARD_ERROR_TARGET;
        println!(
            "{rtol:>7.0e} {per_call:>10.2} {err:>10.1e} {dg:>10.1e} {dp:>10.1e} {df:>12.1e} {worst:>24} {:>5}",
            if pass { "yes" } else { "no" }
        );
        if pass {
            largest_passing = Some(rtol);
        }
        if rtol == checked {
            checked_passes = pass && per_call <= STEPS_PER_CALL_TARGET;
            println!(
                "        ^ the checked tolerance: {} (target at the default: <= {STEPS_PER_CALL_TARGET} steps per call, error <= {STANDARD_ERROR_TARGET:e})",
                if checked_passes { "within budget" } else { "OUTSIDE the budget" }
            );
        }
    }
    match largest_passing {
        Some(r) => println!("largest tolerance within the budget: {r:e}"),
        None => println!("no tolerance tried is within the budget"),
    }
    if !checked_passes {
        std::process::exit(1);
    }
}
