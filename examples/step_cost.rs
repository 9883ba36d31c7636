//! The cost of one Rodas4 step of the valve against the cost of one right-hand-side
//! evaluation, on the standard case (1 s of a 100 Hz sine at 40 % stroke, 210 bar, load
//! ports at their mean, inputs held over 1e-4 s communication steps). Figures, not a test.
//!
//! Prints, for each tolerance, the time per accepted step and per attempt (over `--reps`
//! runs, default 5), then the time of one right-hand side (`Assembly::evaluate` +
//! `derivatives`), one analytic linearization (`Assembly::jacobian` + `derivatives`, as the
//! solver's linearization does) and one drain-pressure solve, each over the states the run
//! visited (for `--min-s` CPU seconds each, default 0.5), and the step's cost in
//! right-hand sides. Uses only public paths that
//! older builds have too, so `tools/bench/step_cost.sh` can build this file against a
//! previous commit and print the two builds' ratios from one run.
//!
//! Times are the thread's time on a CPU where Linux tells it (`/proc/thread-self/schedstat`),
//! so a loaded machine's preemptions do not count (its cache and core sharing still do).
//!
//! `cargo run --release --example step_cost [-- --reps N --rtol R ...]`; one line per
//! tolerance, `key=value` fields (the script parses them).

use std::f64::consts::PI;
use std::hint::black_box;
use std::time::Instant;

use servovalve::params::Parameters;
use servovalve::solver::{Method, N_MAX};
use servovalve::valve::{Inputs, Servovalve};

/// The time this thread has run on a CPU (s): Linux's `/proc/thread-self/schedstat` (ns
/// on CPU, the first field), so that time spent preempted on a loaded machine does not
/// count; elsewhere the wall clock.
struct Clock(Instant);

impl Clock {
    fn cpu() -> Option<f64> {
        let s = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
        Some(s.split_whitespace().next()?.parse::<f64>().ok()? * 1e-9)
    }
    fn start() -> (Clock, Option<f64>) {
        (Clock(Instant::now()), Self::cpu())
    }
}

fn elapsed(start: &(Clock, Option<f64>)) -> f64 {
    match (start.1, Clock::cpu()) {
        (Some(a), Some(b)) => b - a,
        _ => start.0 .0.elapsed().as_secs_f64(),
    }
}

const H: f64 = 1e-4;
const STEPS: usize = 10_000;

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

struct Run {
    wall: f64,
    steps: u64,
    attempts: u64,
    rhs: u64,
    /// (inputs, state) at every communication point.
    points: Vec<(Inputs, [f64; N_MAX])>,
}

fn run(rtol: f64) -> Run {
    let p = Parameters {
        rtol,
        ..Default::default()
    };
    let mut v = Servovalve::new(p).unwrap();
    v.set_solver_method(Method::Rodas4);
    let mut points = Vec::with_capacity(STEPS);
    let start = Clock::start();
    for k in 0..STEPS {
        let u = inputs(k as f64 * H);
        v.set_inputs(u).unwrap();
        v.advance_to((k + 1) as f64 * H).unwrap();
        let mut x = [0.0; N_MAX];
        let s = v.state();
        x[..s.len()].copy_from_slice(s);
        points.push((u, x));
    }
    let wall = elapsed(&start);
    let s = v.stats();
    Run {
        wall,
        steps: s.steps,
        attempts: s.steps + s.rejected,
        rhs: s.rhs_evals,
        points,
    }
}

/// Time per call (s) of `f` over the points, passed over again until `min_s` of CPU time.
fn per_point(
    min_s: f64,
    points: &[(Inputs, [f64; N_MAX])],
    mut f: impl FnMut(&Inputs, &[f64]),
) -> f64 {
    let start = Clock::start();
    let mut calls = 0usize;
    loop {
        for (u, x) in points {
            f(u, x);
        }
        calls += points.len();
        let t = elapsed(&start);
        if t >= min_s {
            return t / calls as f64;
        }
    }
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let mut reps = 5usize;
    // CPU seconds over which each of the right-hand side, the linearization and the drain
    // solve is timed.
    let mut min_s = 0.5;
    let mut rtols = vec![];
    let mut i = 1;
    while i < args.len() {
        match args[i].as_str() {
            "--reps" => {
                reps = args[i + 1].parse().expect("--reps N");
                i += 1;
            }
            "--min-s" => {
                min_s = args[i + 1].parse().expect("--min-s S");
                i += 1;
            }
            "--rtol" => {
                rtols.push(args[i + 1].parse::<f64>().expect("--rtol R"));
                i += 1;
            }
            "--bench" => {}
            other => panic!("unknown argument {other}"),
        }
        i += 1;
    }
    if rtols.is_empty() {
        rtols = vec![Parameters::default().rtol, 1e-6];
    }
    let v = Servovalve::new(Parameters::default()).unwrap();
    let asm = *v.assembly();
    let n = asm.layout.n;
    for rtol in rtols {
        // Every repetition does the same work (deterministic): the total time over them.
        let mut total = 0.0;
        let mut last = None;
        for _ in 0..reps {
            let r = run(rtol);
            total += r.wall;
            last = Some(r);
        }
        let mut r = last.unwrap();
        r.wall = total / reps as f64;
        let pts = &r.points;
        let t_rhs = per_point(min_s, pts, |u, x| {
            let e = asm.evaluate(black_box(u), black_box(x));
            let mut dx = [0.0; N_MAX];
            asm.derivatives(&e, &mut dx[..n]);
            black_box(&dx);
        });
        let t_jac = per_point(min_s, pts, |u, x| {
            let mut jac = [[0.0; N_MAX]; N_MAX];
            let mut f_t = [0.0; N_MAX];
            let e = asm.jacobian(
                black_box(u),
                &Inputs::ZERO,
                black_box(x),
                &mut jac,
                &mut f_t[..n],
            );
            let mut dx = [0.0; N_MAX];
            asm.derivatives(&e, &mut dx[..n]);
            black_box((&jac, &f_t, &dx));
        });
        let evals: Vec<_> = pts.iter().map(|(u, x)| asm.evaluate(u, x)).collect();
        let t_drain = {
            let start = Clock::start();
            let mut calls = 0usize;
            loop {
                for e in &evals {
                    black_box(asm.drain_pressure(black_box(e.p_L), e.p_R, e.p_T, e.gap_L, e.gap_R));
                }
                calls += evals.len();
                let t = elapsed(&start);
                if t >= min_s {
                    break t / calls as f64;
                }
            }
        };
        let per_step = r.wall / r.steps as f64;
        let per_attempt = r.wall / r.attempts as f64;
        println!(
            "rtol={rtol:e} steps={} attempts={} rhs_evals={} us_per_step={:.4} us_per_attempt={:.4} us_rhs={:.4} us_linearization={:.4} us_drain={:.4} step_in_rhs={:.2} attempt_in_rhs={:.2}",
            r.steps,
            r.attempts,
            r.rhs,
            per_step * 1e6,
            per_attempt * 1e6,
            t_rhs * 1e6,
            t_jac * 1e6,
            t_drain * 1e6,
            per_step / t_rhs,
            per_attempt / t_rhs,
        );
    }
}
