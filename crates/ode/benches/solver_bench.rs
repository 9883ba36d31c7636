//! Cost of one co-simulation step with the Rodas4 integrator on a stiff 7-state system of
//! the valve's size and time scales: 10,000 `advance` calls of 1e-4 s (one simulated second)
//! with an input step and restart every 100 calls, then the same span in 100 calls of 1e-2 s.
//! Prints wall time per call and the work counters. Run: `cargo bench -p ode --bench solver_bench`.
//! The `|x_2|` term is a deliberate kink (like an orifice's `sqrt`): it and the lightly
//! damped 2000 rad/s mode cause most of the rejections the counters show.
use ode::{OdeSystem, Rodas4, SolverOptions, N_MAX};
use std::time::Instant;

struct Stiff7 {
    u: f64,
}
impl OdeSystem for Stiff7 {
    fn dim(&self) -> usize {
        7
    }
    fn rhs(&self, _t: f64, x: &[f64], d: &mut [f64]) {
        d[0] = -1e5 * (x[0] - x[1]) + self.u;
        d[1] = 1e3 * (x[0] - x[1]) - x[1] * x[2].abs();
        d[2] = x[3];
        d[3] = -4e6 * x[2] - 400.0 * x[3] + 1e3 * x[1];
        d[4] = x[5];
        d[5] = -1e4 * x[4] - 20.0 * x[5] + x[2] * 1e2;
        d[6] = self.u - x[4];
    }
    fn is_autonomous(&self) -> bool {
        true
    }
}

fn run(dt: f64, calls: u32, toggle_every: u32) {
    let mut sys = Stiff7 { u: 1.0 };
    let mut solver = Rodas4::new(SolverOptions {
        rtol: 1e-6,
        atol: [1e-9; N_MAX],
        ..SolverOptions::default()
    });
    let (mut t, mut x) = (0.0, [0.0; 7]);
    let start = Instant::now();
    for k in 1..=calls {
        if k % toggle_every == 0 {
            sys.u = -sys.u;
            solver.restart();
        }
        solver
            .advance(&sys, &mut t, &mut x, k as f64 * dt)
            .expect("integration failed");
    }
    let secs = start.elapsed().as_secs_f64();
    let s = solver.stats();
    println!(
        "dt {dt:e} s: {calls} calls in {:.3} ms, {:.2} us/call; steps {} rejected {} rhs {} jac {} lu {}; x0 = {:.6e}",
        secs * 1e3,
        secs * 1e6 / calls as f64,
        s.steps,
        s.rejected,
        s.rhs_evals,
        s.jac_evals,
        s.lu_decomps,
        x[0]
    );
}

fn main() {
    run(1e-4, 10_000, 100);
    run(1e-2, 100, 1);
}
