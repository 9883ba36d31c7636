//! `Rodas4::advance` must not touch the heap: a co-simulation calls it thousands of times per
//! simulated second from `fmi2DoStep`. A counting global allocator around `System` counts
//! the allocations made on this thread while many calls run, after a warm-up.
use ode::{OdeSystem, Rodas4, SolverOptions, N_MAX};
use test_support::alloc::{allocations, Counting};

#[global_allocator]
static GLOBAL: Counting = Counting;

/// A stiff, nonlinear, non-autonomous 7-state system (the valve's size), so that the
/// difference Jacobian, the time derivative, rejections and restarts all run.
struct Stiff7 {
    u: f64,
}
impl OdeSystem for Stiff7 {
    fn dim(&self) -> usize {
        7
    }
    fn rhs(&self, t: f64, x: &[f64], d: &mut [f64]) {
        d[0] = -1e5 * (x[0] - x[1]) + self.u;
        d[1] = 1e3 * (x[0] - x[1]) - x[1] * x[2].abs();
        d[2] = x[3];
        d[3] = -4e6 * x[2] - 400.0 * x[3] + 1e3 * x[1];
        d[4] = x[5];
        d[5] = -1e4 * x[4] - 20.0 * x[5] + x[2] * 1e2 + (1e3 * t).sin();
        d[6] = self.u - x[4];
    }
}

#[test]
fn advance_allocates_nothing() {
    let mut sys = Stiff7 { u: 1.0 };
    let opts = SolverOptions {
        rtol: 1e-6,
        atol: [1e-9; N_MAX],
        ..SolverOptions::default()
    };
    let mut solver = Rodas4::new(opts);
    let mut x = [0.0; 7];
    let mut t = 0.0;
    // Warm-up (thread-local set-up, lazy statics).
    solver.advance(&sys, &mut t, &mut x, 1e-4).unwrap();

    let before = allocations();
    let mut worked = 0;
    for k in 2..=3000u32 {
        if k % 500 == 0 {
            // An input step and a restart, as an importer would do.
            sys.u = -sys.u;
            solver.restart();
        }
        let r = solver
            .advance(&sys, &mut t, &mut x, k as f64 * 1e-4)
            .unwrap();
        worked += r.work.steps;
    }
    let during = allocations() - before;
    assert_eq!(during, 0, "{during} heap allocations in 2999 advance calls");
    // The loop really integrated (and the counter really counts).
    assert!(worked >= 2999 && x.iter().all(|v| v.is_finite()));
    let probe = allocations();
    drop(std::hint::black_box(vec![1u8; 16]));
    assert_eq!(
        allocations(),
        probe + 1,
        "the counting allocator is not active"
    );
}
