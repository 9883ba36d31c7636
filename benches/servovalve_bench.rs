//! Benchmark of the standard case (figures, not a timed test): 1 s of a 100 Hz sine at 40 %
//! stroke, 210 bar supply, load ports at their mean pressure, 1e-4 s communication steps.
//! Every method of `servovalve::solver::Method` side by side at several tolerances: wall
//! time per simulated second (best of three), solver work, and the largest error of x_s
//! against a tight reference, relative to the sine's amplitude; `ratio` is the old method's
//! wall time over this one's at the same tolerance, measured in the same run.
//!
//! Two input cases: `held` (the standard case: each input held over its communication
//! step, a zero-order hold) and `ramped` (the same samples with their slope to the next one
//! set by `set_input_derivatives`, as an importer calling fmi2SetRealInputDerivatives
//! would); each against its own reference.
//!
//! Then the spool mode: a command step from null, held over 1 ms communication steps
//! (where the old automatic bound h_max = 1e-4 s would limit the internal step and the new
//! default has none), compared with the tight reference at each communication point. The
//! error of v_s and of p_L - p_R is shown relative to the amplitude of their 8.5 kHz ringing
//! at that point: well below 1 means the mode is resolved, about 1 that it was damped away.
//!
//! Last, the error budget: where, along the sine's period, a one-step-per-call run makes
//! its error, and what resolving the spool's null crossing finely buys.
//!
//! Run with `cargo bench --bench servovalve_bench` (a few minutes; `-- budget` for the error
//! budget alone).

use std::f64::consts::PI;
use std::time::Instant;

use servovalve::params::Parameters;
use servovalve::solver::{Method, SolverStats};
use servovalve::valve::layout::{P_L, P_R, V_S};
use servovalve::valve::{Inputs, Servovalve};

const H: f64 = 1e-4;
const STEPS: usize = 10_000;
const METHODS: [(Method, &str); 3] = [
    (Method::Rodas4Classic, "old Rodas4"),
    (Method::Rodas4, "Rodas4"),
    (Method::Ros34Pw2, "ROS34PW2"),
];

fn inputs(t: f64) -> Inputs {
    let mid = 106e5;
    Inputs {
        u_cmd: 4.0 * (2.0 * PI * 100.0 * t).sin(),
        i_in: 0.0,
        p_S: 211e5,
        p_T: 1e5,
        p_A: mid,
        p_B: mid,
        ..Inputs::default()
    }
}

/// The standard case; returns (wall s, x_s at every communication point, work).
fn run(method: Method, rtol: f64, ramped: bool, steps: usize) -> (f64, Vec<f64>, SolverStats) {
    let (wall, out, stats) = run_sampled(method, rtol, ramped, steps, Refine::Nowhere);
    (wall, out.iter().map(|o| o[0]).collect(), stats)
}

/// Where a communication step is cut into shorter calls, whatever the tolerance asks for.
#[derive(Clone, Copy)]
enum Refine {
    Nowhere,
    /// Calls of 2 us while `|x_s|` is below this (m) at the start of the step: the spool's
    /// null crossing.
    NullCrossing(f64),
    /// Calls of 10 us for this long (s) after each zero crossing of the command: the null
    /// crossing and the spool-mode ringing that follows it.
    AfterCrossing(f64),
}

/// The standard case sampled at every communication point as `[x_s, q_A]`.
fn run_sampled(
    method: Method,
    rtol: f64,
    ramped: bool,
    steps: usize,
    refine: Refine,
) -> (f64, Vec<[f64; 2]>, SolverStats) {
    let p = Parameters {
        rtol,
        ..Default::default()
    };
    let mut v = Servovalve::new(p).unwrap();
    v.set_solver_method(method);
    let mut xs = Vec::with_capacity(steps);
    let start = Instant::now();
    for k in 0..steps {
        let t = k as f64 * H;
        let u = inputs(t);
        v.set_inputs(u).unwrap();
        if ramped {
            let du = Inputs {
                u_cmd: (inputs(t + H).u_cmd - u.u_cmd) / H,
                ..Inputs::ZERO
            };
            v.set_input_derivatives(&du).unwrap();
        }
        let half_period = (0.005 / H).round() as usize;
        let calls = match refine {
            Refine::Nowhere => 1,
            Refine::NullCrossing(x) if v.outputs().x_s.abs() < x => 50,
            Refine::AfterCrossing(d) if k % half_period < (d / H).round() as usize => 10,
            _ => 1,
        };
        if calls > 1 {
            for j in 1..=calls {
                v.advance_to(t + H * j as f64 / calls as f64).unwrap();
            }
        } else {
            v.advance_to((k + 1) as f64 * H).unwrap();
        }
        let o = v.outputs();
        xs.push([o.x_s, o.q_A]);
    }
    (start.elapsed().as_secs_f64(), xs, v.stats())
}

fn max_rel_err(a: &[f64], b: &[f64], scale: f64) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
        / scale
}

fn standard_case(ramped: bool, rtols: &[f64]) {
    let case = if ramped { "ramped" } else { "held" };
    let (_, reference, ref_stats) = run(Method::Rodas4Classic, 1e-10, ramped, STEPS);
    let (_, check, _) = run(Method::Rodas4, 1e-10, ramped, STEPS);
    let x_amp = 0.4 * Parameters::default().x_s_max;
    println!(
        "\n{case} inputs: reference = old Rodas4 at rtol 1e-10 ({} steps); new Rodas4 at 1e-10 differs from it by {:.1e} of the amplitude",
        ref_stats.steps,
        max_rel_err(&check, &reference, x_amp)
    );
    println!(
        "{:>7} {:>11} {:>8} {:>8} {:>9} {:>9} {:>8} {:>8} {:>10} {:>6}",
        "rtol", "method", "ms/s", "steps", "rejected", "rhs", "jac", "LU", "err/ampl", "ratio"
    );
    for &rtol in rtols {
        let mut old_wall = f64::NAN;
        for (method, name) in METHODS {
            let mut best = f64::INFINITY;
            let mut last = None;
            for _ in 0..3 {
                let (wall, xs, stats) = run(method, rtol, ramped, STEPS);
                best = best.min(wall);
                last = Some((xs, stats));
            }
            let (xs, s) = last.unwrap();
            if method == Method::Rodas4Classic {
                old_wall = best;
            }
            println!(
                "{rtol:>7.0e} {name:>11} {:>8.1} {:>8} {:>8} {:>9} {:>9} {:>8} {:>10.2e} {:>6.1}",
                best * 1e3 * (1.0 / (STEPS as f64 * H)),
                s.steps,
                s.rejected,
                s.rhs_evals,
                s.jac_evals,
                s.lu_decomps,
                max_rel_err(&xs, &reference, x_amp),
                old_wall / best
            );
        }
    }
}

/// The spool-mode check: a 1 V command step from null, communication steps `dt` up to 5 ms.
fn step_response(method: Method, rtol: f64, dt: f64) -> (Vec<[f64; 3]>, f64) {
    let p = Parameters {
        rtol,
        ..Default::default()
    };
    let mut v = Servovalve::new(p).unwrap();
    v.set_solver_method(method);
    let mut u = inputs(0.0);
    v.set_inputs(u).unwrap();
    v.initialize(0.0);
    u.u_cmd = 1.0;
    v.set_inputs(u).unwrap();
    let n = (5e-3 / dt).round() as usize;
    let mut out = Vec::with_capacity(n);
    let mut h_big: f64 = 0.0;
    for k in 1..=n {
        let r = v.advance_to(k as f64 * dt).unwrap();
        h_big = h_big.max(r.h_max_used);
        let x = v.state();
        out.push([x[V_S], x[P_L] - x[P_R], v.outputs().x_s]);
    }
    (out, h_big)
}

fn spool_mode() {
    println!(
        "\nspool mode (8.5 kHz): 1 V command step, inputs held over 1 ms communication steps, 5 ms"
    );
    // Reference sampled every microsecond, to measure the ringing around each point.
    let fine_dt = 1e-6;
    let (fine, _) = step_response(Method::Rodas4Classic, 1e-11, fine_dt);
    let period = (1.0 / 8.5e3 / fine_dt).round() as usize;
    let ringing = |k_ms: usize, c: usize| {
        // Amplitude of what one period's moving average removes, over the period ending at
        // the point (the mode decays with a time constant of about 0.4 ms).
        let end = k_ms * 1000 - 1;
        let start = end + 1 - period;
        let mean: f64 = fine[start..=end].iter().map(|s| s[c]).sum::<f64>() / period as f64;
        fine[start..=end]
            .iter()
            .map(|s| (s[c] - mean).abs())
            .fold(0.0, f64::max)
    };
    println!(
        "{:>7} {:>11} {:>12}   error / ringing amplitude at t = 1..5 ms: v_s | p_L - p_R",
        "rtol", "method", "largest h"
    );
    for rtol in [1e-4, 1e-6] {
        for (method, name) in METHODS {
            let (coarse, h_big) = step_response(method, rtol, 1e-3);
            let mut cells = vec![];
            for k in 1..=5 {
                let reference = fine[k * 1000 - 1];
                let rel = |c: usize| (coarse[k - 1][c] - reference[c]).abs() / ringing(k, c);
                cells.push(format!("{:.0e}|{:.0e}", rel(0), rel(1)));
            }
            println!(
                "{rtol:>7.0e} {name:>11} {h_big:>12.2e}   {}",
                cells.join("  ")
            );
        }
    }
}

/// Where the error is made, with the inputs ramped: at a tolerance so loose that every
/// communication step is one internal step (the floor of any method that takes at least one
/// step per call), the largest error of x_s in each twentieth of the sine's period (phase 0
/// = the command's upward zero crossing); then the same with short calls forced over the
/// spool's null crossing alone, and over the crossing and the ringing after it.
fn error_budget() {
    let (_, reference, _) = run_sampled(Method::Rodas4Classic, 1e-10, true, STEPS, Refine::Nowhere);
    let amp = |c: usize| reference.iter().map(|o| o[c].abs()).fold(0.0, f64::max);
    let (a_x, a_q) = (amp(0), amp(1));
    let err = |out: &[[f64; 2]], c: usize, scale: f64| {
        out.iter()
            .zip(&reference)
            .map(|(a, b)| (a[c] - b[c]).abs())
            .fold(0.0, f64::max)
            / scale
    };
    println!("\nerror budget, ramped inputs, Rodas4 at rtol 1e-2 (one internal step per communication step)");
    let (wall, out, s) = run_sampled(Method::Rodas4, 1e-2, true, STEPS, Refine::Nowhere);
    println!(
        "  {:.1} ms per simulated s, {} steps, {} rejected; largest error / amplitude: x_s {:.1e}, q_A {:.1e}",
        wall * 1e3 / (STEPS as f64 * H),
        s.steps,
        s.rejected,
        err(&out, 0, a_x),
        err(&out, 1, a_q)
    );
    let period = (0.01 / H).round() as usize;
    let mut bins = [0.0f64; 20];
    for (k, (a, b)) in out.iter().zip(&reference).enumerate() {
        let phase = (k + 1) % period;
        let bin = phase * 20 / period;
        bins[bin] = bins[bin].max((a[0] - b[0]).abs() / a_x);
    }
    println!(
        "  x_s error by twentieth of the period: {}",
        bins.iter()
            .map(|b| format!("{b:.0e}"))
            .collect::<Vec<_>>()
            .join(" ")
    );
    let cases = [
        (
            "null crossing |x_s| < 10 um by 2 us calls",
            Refine::NullCrossing(1e-5),
        ),
        (
            "null crossing |x_s| < 40 um by 2 us calls",
            Refine::NullCrossing(4e-5),
        ),
        (
            "1 ms after each command crossing by 10 us calls",
            Refine::AfterCrossing(1e-3),
        ),
        (
            "2 ms after each command crossing by 10 us calls",
            Refine::AfterCrossing(2e-3),
        ),
    ];
    for (name, refine) in cases {
        let (wall, out, s) = run_sampled(Method::Rodas4, 1e-2, true, STEPS, refine);
        println!(
            "  {name}: {:.1} ms per simulated s, {} steps; error / amplitude: x_s {:.1e}, q_A {:.1e}",
            wall * 1e3 / (STEPS as f64 * H),
            s.steps,
            err(&out, 0, a_x),
            err(&out, 1, a_q)
        );
    }
}

fn main() {
    // `cargo bench` passes --bench; `cargo test --benches` passes nothing: run a short
    // smoke version then.
    if !std::env::args().any(|a| a == "--bench") {
        for (method, _) in METHODS {
            let (_, xs, _) = run(method, 1e-4, true, 200);
            assert!(xs.iter().all(|x| x.is_finite()));
        }
        return;
    }
    if std::env::args().any(|a| a == "budget") {
        error_budget();
        return;
    }
    println!("standard case: 1 s, 100 Hz sine at 40 % stroke, 210 bar, 1e-4 s communication steps");
    let rtols = [1e-4, 3e-5, 1e-5, 1e-6, 1e-7];
    standard_case(false, &rtols);
    standard_case(true, &rtols);
    spool_mode();
    error_budget();
}
