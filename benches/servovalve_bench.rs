//! Benchmark of the standard case (figures, not a timed test): 1 s of a 100 Hz sine at
//! 40 % stroke, 210 bar supply, load ports at their mean pressure, 1e-4 s communication
//! steps, the default tolerance. Prints wall time, solver work and the error against a
//! tight-tolerance reference run of the same model.
//!
//! Run with `cargo bench --bench servovalve_bench`.

use std::f64::consts::PI;
use std::time::Instant;

use servovalve::params::Parameters;
use servovalve::valve::{Inputs, Servovalve};

const H: f64 = 1e-4;
const STEPS: usize = 10_000;

fn run(rtol: f64) -> (f64, Vec<f64>, servovalve::solver::SolverStats) {
    let mut p = Parameters::default();
    p.rtol = rtol;
    let mut v = Servovalve::new(p).unwrap();
    let mid = 106e5;
    let mut xs = Vec::with_capacity(STEPS);
    let start = Instant::now();
    for k in 0..STEPS {
        let t = k as f64 * H;
        let u = Inputs {
            u_cmd: 4.0 * (2.0 * PI * 100.0 * t).sin(),
            i_in: 0.0,
            p_S: 211e5,
            p_T: 1e5,
            p_A: mid,
            p_B: mid,
        };
        v.set_inputs(u).unwrap();
        v.advance_to((k + 1) as f64 * H).unwrap();
        xs.push(v.outputs().x_s);
    }
    (start.elapsed().as_secs_f64(), xs, v.stats())
}

fn main() {
    // `cargo bench` passes --bench; `cargo test --benches` passes nothing: run a short
    // smoke version then.
    if !std::env::args().any(|a| a == "--bench") {
        let (_, xs, _) = run(1e-4);
        assert!(xs.iter().all(|x| x.is_finite()));
        return;
    }
    println!("standard case: 1 s, 100 Hz sine at 40 % stroke, 210 bar, 1e-4 s communication steps");
    let (_, reference, ref_stats) = run(1e-10);
    println!("reference rtol 1e-10: {} steps", ref_stats.steps);
    let x_amp = 0.4 * Parameters::default().x_s_max;
    println!(
        "{:>8} {:>10} {:>9} {:>9} {:>10} {:>9} {:>13}",
        "rtol", "wall ms", "steps", "rejected", "rhs evals", "jac", "max err/ampl"
    );
    for rtol in [1e-4, 1e-5, 1e-6, 1e-7] {
        let mut best = f64::INFINITY;
        let mut last = None;
        for _ in 0..3 {
            let (wall, xs, stats) = run(rtol);
            best = best.min(wall);
            last = Some((xs, stats));
        }
        let (xs, s) = last.unwrap();
        let err = xs
            .iter()
            .zip(&reference)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max)
            / x_amp;
        println!(
            "{rtol:>8.0e} {:>10.1} {:>9} {:>9} {:>10} {:>9} {:>13.2e}",
            best * 1e3,
            s.steps,
            s.rejected,
            s.rhs_evals,
            s.jac_evals,
            err
        );
    }
}
