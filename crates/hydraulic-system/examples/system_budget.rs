//! The fidelity budget of the cylinder's and the supply's default solver tolerance
//! (`tools/bench/system_budget.sh`; issue 20 item 1, the valve's is
//! `crates/servovalve-size/examples/fidelity_budget.rs`).
//!
//! The cylinder and the supply have no bench of their own to state a fidelity against;
//! what a user reads of them is the shipped system, and what that system already carries
//! at its shipped 1e-4 s step is the coupling error: the co-simulation's largest deviation
//! from the monolith (docs/systems.md: 0.026 % of the travel in x_p, 0.35 % and 0.49 % of
//! the pressure scale in p_A and p_B). A tolerance is within budget when the solver's own
//! error (the run at that tolerance against the same co-simulation with every model at
//! rtol 1e-10, so the coupling error cancels) stays below a tenth of the coupling error in
//! each of x_p, p_A, p_B and p_S, measured in the same run (against the monolith at rtol
//! 1e-10). On top, the valve's target for its default: at most 1.5 internal steps per
//! communication step for each model.
//!
//! The valve runs at its own default (1e-3) throughout; the cylinder's and the supply's
//! tolerance are varied together and alone. Prints the table and the largest tolerance
//! that passes; exits 1 if the tolerance given as the first argument (default: the
//! cylinder's and supply's parameter start value) is outside the budget.
//!
//! Run with `cargo run --release -p hydraulic-system --example system_budget [-- rtol]`.

use hydraulic_system::jacobi::{cosimulate, shipped, Tolerances};
use hydraulic_system::{simulate, Spec};

const STOP: f64 = 0.2;
const H: f64 = 1e-4;
const REFERENCE_RTOL: f64 = 1e-10;
const RTOLS: [f64; 8] = [1e-6, 1e-5, 1e-4, 3e-4, 1e-3, 3e-3, 5e-3, 1e-2];
const STEPS_PER_CALL_TARGET: f64 = 1.5;

/// Largest deviation of each of x_p, p_A, p_B, p_S between two runs' points, relative to
/// the scales (travel, pressure scale, pressure scale, supply pressure).
fn deviation(a: &[[f64; 5]], b: &[[f64; 5]], scale: [f64; 4]) -> [f64; 4] {
    let mut d = [0.0f64; 4];
    for (p, q) in a.iter().zip(b) {
        for k in 0..4 {
            d[k] = d[k].max((p[k + 1] - q[k + 1]).abs() / scale[k]);
        }
    }
    d
}

fn main() {
    let default_rtol = cylinder::Parameters::default().rtol;
    assert_eq!(
        default_rtol,
        hydraulic_supply::Parameters::default().rtol,
        "the cylinder and the supply share one default"
    );
    let checked: f64 = std::env::args()
        .nth(1)
        .map(|s| s.parse().expect("rtol: a number"))
        .unwrap_or(default_rtol);
    let valve_rtol = servovalve::params::Parameters::default().rtol;

    // The monolith (one ODE, tight), the coupling error's oracle.
    let spec = shipped::spec_json(STOP, H, REFERENCE_RTOL);
    let mono: Vec<[f64; 5]> = simulate(&Spec::from_json(&spec).expect("the spec parses"))
        .expect("the monolith runs")
        .samples
        .iter()
        .map(|s| [s.t, s.x_p, s.p_A, s.p_B, s.p_S])
        .collect();
    let travel = mono.iter().map(|p| p[1]).fold(f64::NEG_INFINITY, f64::max)
        - mono.iter().map(|p| p[1]).fold(f64::INFINITY, f64::min);
    let p_scale = mono.iter().map(|p| p[2].max(p[3])).fold(0.0, f64::max);
    let p_s_scale = mono.iter().map(|p| p[4]).fold(0.0, f64::max);
    let scale = [travel, p_scale, p_scale, p_s_scale];

    // The co-simulation with every model tight: its deviation from the monolith is the
    // coupling error; the budget is a tenth of it.
    let reference = cosimulate(STOP, H, Tolerances::all(REFERENCE_RTOL));
    let coupling = deviation(&reference.points, &mono, scale);
    let budget = coupling.map(|c| c / 10.0);
    println!(
        "shipped system, {STOP} s at {H} s; coupling error (co-simulation at rtol {REFERENCE_RTOL:e} vs monolith), relative: x_p {:.2e}, p_A {:.2e}, p_B {:.2e}, p_S {:.2e}",
        coupling[0], coupling[1], coupling[2], coupling[3]
    );
    println!(
        "budget (a tenth): x_p {:.2e}, p_A {:.2e}, p_B {:.2e}, p_S {:.2e}; valve at its default rtol {valve_rtol:e}\n",
        budget[0], budget[1], budget[2], budget[3]
    );
    println!("| cylinder, supply rtol | cylinder steps / call | supply steps / call | x_p | p_A | p_B | p_S | within budget |");
    println!("|---|---|---|---|---|---|---|---|");
    // The valve at its default, the others tight: the reference the row's error is taken
    // against (the valve's own error is its own budget's).
    let base = cosimulate(
        STOP,
        H,
        Tolerances {
            valve: valve_rtol,
            cylinder: REFERENCE_RTOL,
            supply: REFERENCE_RTOL,
        },
    );
    // One row: the cylinder's and supply's internal steps per call, the errors, the verdict.
    let row = |rtol: f64| -> ([f64; 2], [f64; 4], bool) {
        let run = cosimulate(
            STOP,
            H,
            Tolerances {
                valve: valve_rtol,
                cylinder: rtol,
                supply: rtol,
            },
        );
        let err = deviation(&run.points, &base.points, scale);
        let per_call = [1, 2].map(|k| run.steps[k] as f64 / run.calls as f64);
        let ok = err.iter().zip(&budget).all(|(e, b)| e <= b)
            && per_call.iter().all(|&c| c <= STEPS_PER_CALL_TARGET);
        (per_call, err, ok)
    };
    let mut largest = None;
    let mut checked_ok = None;
    let mut rtols = RTOLS.to_vec();
    if !rtols.contains(&checked) {
        rtols.push(checked);
        rtols.sort_by(f64::total_cmp);
    }
    for &rtol in &rtols {
        let (per_call, e, ok) = row(rtol);
        println!(
            "| {rtol:e}{} | {:.2} | {:.2} | {:.1e} | {:.1e} | {:.1e} | {:.1e} | {} |",
            if rtol == default_rtol {
                " (default)"
            } else {
                ""
            },
            per_call[0],
            per_call[1],
            e[0],
            e[1],
            e[2],
            e[3],
            if ok { "yes" } else { "no" }
        );
        if ok {
            largest = Some(rtol);
        }
        if rtol == checked {
            checked_ok = Some(ok);
        }
    }
    match largest {
        Some(r) => println!("\nlargest tolerance within the budget: {r:e}"),
        None => println!("\nno tolerance tried is within the budget"),
    }
    if checked_ok != Some(true) {
        eprintln!("rtol {checked:e} is outside the budget");
        std::process::exit(1);
    }
}
