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
//! Run with `cargo bench --bench servovalve_bench` (about a minute).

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
    let mut p = Parameters::default();
    p.rtol = rtol;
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
        v.advance_to((k + 1) as f64 * H).unwrap();
        xs.push(v.outputs().x_s);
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
    let mut p = Parameters::default();
    p.rtol = rtol;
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
    println!("standard case: 1 s, 100 Hz sine at 40 % stroke, 210 bar, 1e-4 s communication steps");
    let rtols = [1e-4, 3e-5, 1e-5, 1e-6, 1e-7];
    standard_case(false, &rtols);
    standard_case(true, &rtols);
    spool_mode();
}
