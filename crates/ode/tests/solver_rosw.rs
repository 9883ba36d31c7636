//! Tests of the Rosenbrock-W method ROS34PW2 (`Method::Ros34Pw2`): the published table
//! against the W-method order conditions (derived from the Taylor expansion of a step with
//! an arbitrary matrix W, Steihaug & Wolfbrandt 1979), observed orders 3 and 2 with the exact
//! Jacobian, with W = 0 and with a wrong W, L-stability from its stability function, and
//! exact solutions with error control while one Jacobian serves many steps.
use ode::rosw::{ALPHA, B, B_HAT, GAMMA, GAMMA_IJ, STAGES};
use ode::{Matrix, Method, OdeSystem, Rodas4, SolverOptions, N_MAX};

mod common;
use common::{ProtheroRobinson, StiffLinear};

fn w_opts(rtol: f64, atol: f64) -> SolverOptions {
    SolverOptions {
        rtol,
        atol: [atol; N_MAX],
        method: Method::Ros34Pw2,
        ..SolverOptions::default()
    }
}

#[test]
fn the_table_satisfies_the_w_method_order_conditions() {
    // alpha_i = sum_j alpha_ij; g_i = sum_{j<=i} gamma_ij (gamma_ii = GAMMA). With
    // k_i = h f(y0 + sum alpha_ij k_j) + h W sum_{j<=i} gamma_ij k_j for an arbitrary W, the
    // terms of the step in h, h^2, h^3 match the exact solution for every W if:
    let s = STAGES;
    let g = |i: usize, j: usize| if i == j { GAMMA } else { GAMMA_IJ[i][j] };
    let alpha: Vec<f64> = (0..s).map(|i| ALPHA[i].iter().sum()).collect();
    let gs: Vec<f64> = (0..s).map(|i| (0..=i).map(|j| g(i, j)).sum()).collect();
    let sum = |f: &dyn Fn(usize) -> f64| (0..s).map(f).sum::<f64>();
    let conds = |b: &[f64; 4], order: usize| {
        let mut c = vec![
            ("sum b = 1", sum(&|i| b[i]) - 1.0),
            ("b alpha = 1/2", sum(&|i| b[i] * alpha[i]) - 0.5),
            ("b g = 0", sum(&|i| b[i] * gs[i])),
        ];
        if order >= 3 {
            c.push((
                "b alpha^2 = 1/3",
                sum(&|i| b[i] * alpha[i] * alpha[i]) - 1.0 / 3.0,
            ));
            c.push((
                "b A alpha = 1/6",
                sum(&|i| b[i] * (0..i).map(|j| ALPHA[i][j] * alpha[j]).sum::<f64>()) - 1.0 / 6.0,
            ));
            c.push((
                "b A g = 0",
                sum(&|i| b[i] * (0..i).map(|j| ALPHA[i][j] * gs[j]).sum::<f64>()),
            ));
            c.push((
                "b G alpha = 0",
                sum(&|i| b[i] * (0..=i).map(|j| g(i, j) * alpha[j]).sum::<f64>()),
            ));
            c.push((
                "b G g = 0",
                sum(&|i| b[i] * (0..=i).map(|j| g(i, j) * gs[j]).sum::<f64>()),
            ));
        }
        c
    };
    for (name, r) in conds(&B, 3) {
        assert!(r.abs() < 1e-14, "order 3 solution: {name} off by {r:e}");
    }
    for (name, r) in conds(&B_HAT, 2) {
        assert!(r.abs() < 1e-14, "embedded solution: {name} off by {r:e}");
    }
    // The embedded solution is genuinely of lower order (else the estimate sees nothing).
    let e3 = sum(&|i| B_HAT[i] * alpha[i] * alpha[i]) - 1.0 / 3.0;
    assert!(e3.abs() > 1e-3);
    // Stiffly accurate: b is the last row of (alpha + Gamma).
    for j in 0..s {
        assert!((B[j] - (ALPHA[3][j] + g(3, j))).abs() < 1e-15);
    }
}

/// The manufactured nonlinear problem of tests/solver.rs, with a choice of W.
struct Manufactured {
    w: WChoice,
}
#[derive(Clone, Copy, Debug)]
enum WChoice {
    Exact,
    Zero,
    Wrong,
}
impl Manufactured {
    fn exact(t: f64) -> [f64; 2] {
        [2.0 + t.sin(), 1.0 + 0.5 * (2.0 * t).cos()]
    }
    fn big_f(y: &[f64]) -> [f64; 2] {
        [-y[0] * y[1], y[0] - y[1] * y[1]]
    }
}
impl OdeSystem for Manufactured {
    fn dim(&self) -> usize {
        2
    }
    fn rhs(&self, t: f64, x: &[f64], d: &mut [f64]) {
        let ye = Self::exact(t);
        let dye = [t.cos(), -(2.0 * t).sin()];
        let (fx, fe) = (Self::big_f(x), Self::big_f(&ye));
        for i in 0..2 {
            d[i] = fx[i] - fe[i] + dye[i];
        }
    }
    fn jacobian(&self, _t: f64, x: &[f64], jac: &mut Matrix) -> bool {
        let exact = [[-x[1], -x[0]], [1.0, -2.0 * x[1]]];
        for i in 0..2 {
            for j in 0..2 {
                jac[i][j] = match self.w {
                    WChoice::Exact => exact[i][j],
                    WChoice::Zero => 0.0,
                    WChoice::Wrong => 3.0 * exact[i][j] + if i == j { 0.0 } else { 1.5 },
                };
            }
        }
        true
    }
}

/// Global error at t = 1 after `steps` fixed steps (main or embedded solution).
fn fixed_step_error(sys: &Manufactured, steps: u32, embedded: bool) -> f64 {
    let mut s = Rodas4::new(w_opts(1e-6, 1e-6));
    let h = 1.0 / steps as f64;
    let mut x = Manufactured::exact(0.0);
    for k in 0..steps {
        let (mut y3, mut y2) = ([0.0; 2], [0.0; 2]);
        s.fixed_step(sys, k as f64 * h, &x, h, &mut y3, &mut y2)
            .unwrap();
        x = if embedded { y2 } else { y3 };
    }
    let e = Manufactured::exact(1.0);
    (x[0] - e[0]).abs().max((x[1] - e[1]).abs())
}

#[test]
fn orders_three_and_two_hold_for_any_w() {
    for w in [WChoice::Exact, WChoice::Zero, WChoice::Wrong] {
        let sys = Manufactured { w };
        for (embedded, want) in [(false, 3.0), (true, 2.0)] {
            let errs: Vec<f64> = [20, 40, 80, 160]
                .iter()
                .map(|&n| fixed_step_error(&sys, n, embedded))
                .collect();
            let orders: Vec<f64> = errs.windows(2).map(|e| (e[0] / e[1]).log2()).collect();
            let last = *orders.last().unwrap();
            assert!(
                (last - want).abs() < 0.25,
                "W {w:?}, embedded {embedded}: observed orders {orders:?} (errors {errs:?})"
            );
        }
    }
}

/// y' = lambda y.
struct Linear {
    lambda: f64,
}
impl OdeSystem for Linear {
    fn dim(&self) -> usize {
        1
    }
    fn rhs(&self, _t: f64, x: &[f64], d: &mut [f64]) {
        d[0] = self.lambda * x[0];
    }
    fn is_autonomous(&self) -> bool {
        true
    }
    fn jacobian(&self, _t: f64, _x: &[f64], jac: &mut Matrix) -> bool {
        jac[0][0] = self.lambda;
        true
    }
}

/// The stability function R(z) = y1 / y0 for one step of h = 1 on y' = z y.
fn stability(z: f64) -> f64 {
    let mut s = Rodas4::new(w_opts(1e-6, 1e-6));
    let (mut y3, mut y2) = ([0.0], [0.0]);
    s.fixed_step(&Linear { lambda: z }, 0.0, &[1.0], 1.0, &mut y3, &mut y2)
        .unwrap();
    y3[0]
}

#[test]
fn l_stable_the_stiff_limit_is_damped_to_zero() {
    for z in [-1e3, -1e6, -1e10] {
        let r = stability(z);
        assert!(
            r.abs() < 1e-2 * (1e3 / -z).max(1e-12).sqrt(),
            "R({z}) = {r}"
        );
    }
    // |R| <= 1 along the negative real axis, and R(z) ~ exp(z) for small |z|.
    for k in 0..60 {
        let z = -(10f64).powf(-3.0 + k as f64 * 0.15);
        let r = stability(z);
        assert!(r.abs() <= 1.0, "|R({z})| = {}", r.abs());
    }
    let z = -1e-2;
    assert!((stability(z) - z.exp()).abs() < 1e-8);
}

#[test]
fn stiff_linear_system_is_accurate_with_one_jacobian_per_call() {
    let sys = StiffLinear::new();
    let x0 = [1.0, 0.5, -1.0, 2.0, 0.3, -0.7];
    for rtol in [1e-4, 1e-6, 1e-8] {
        let mut s = Rodas4::new(w_opts(rtol, rtol));
        let (mut t, mut x) = (0.0, x0);
        // Ten calls: each forms one Jacobian (by differences) and keeps it.
        for k in 1..=10 {
            s.advance(&sys, &mut t, &mut x, 0.2 * k as f64).unwrap();
            assert_eq!(t, 0.2 * k as f64);
            let e = sys.exact(&x0, t);
            let err = (0..6)
                .map(|i| (x[i] - e[i]).abs() / (rtol + rtol * e[i].abs()))
                .fold(0.0, f64::max);
            assert!(err < 20.0, "rtol {rtol:e}, t {t}: error {err} tolerances");
        }
        let st = s.stats();
        assert!(
            st.steps >= 5 * st.jac_evals,
            "the Jacobian should serve many steps: {st:?}"
        );
    }
}

#[test]
fn prothero_robinson_stays_on_the_smooth_solution() {
    for l in [1e2, 1e5, 1e8] {
        let sys = ProtheroRobinson { l };
        let mut s = Rodas4::new(w_opts(1e-6, 1e-8));
        let (mut t, mut x) = (0.0, [1.0]);
        for k in 1..=50 {
            s.advance(&sys, &mut t, &mut x, 0.1 * k as f64).unwrap();
            let err = (x[0] - (t.sin() + 1.0)).abs();
            assert!(err < 2e-5, "L = {l:e}, t = {t}: error {err:e}");
        }
    }
}

#[test]
fn many_short_calls_land_on_their_targets_and_rerun_bit_identically() {
    let sys = Manufactured { w: WChoice::Exact };
    let run = || {
        let mut s = Rodas4::new(w_opts(1e-7, 1e-9));
        let (mut t, mut x) = (0.0, Manufactured::exact(0.0));
        for k in 1..=1000 {
            let target = k as f64 * 1e-3;
            s.advance(&sys, &mut t, &mut x, target).unwrap();
            assert_eq!(t, target);
        }
        (x, s.stats())
    };
    let (x, st) = run();
    let e = Manufactured::exact(1.0);
    assert!(
        (x[0] - e[0]).abs() < 1e-6 && (x[1] - e[1]).abs() < 1e-6,
        "{x:?} vs {e:?}"
    );
    assert_eq!(run(), (x, st));
}
