//! Tests of the Rodas4 integrator against problems with exact solutions: accuracy at a given
//! tolerance, order of convergence (fixed steps), exact landing on the target time across
//! co-simulation step sizes, determinism and save/restore, and clean failures.
#![allow(clippy::needless_range_loop)]
use ode::{Matrix, OdeSystem, Rodas4, SolverError, SolverOptions, N_MAX};

mod common;
use common::{ProtheroRobinson, StiffLinear};

fn opts(rtol: f64, atol: f64) -> SolverOptions {
    SolverOptions {
        rtol,
        atol: [atol; N_MAX],
        ..SolverOptions::default()
    }
}

/// Integrates with co-simulation calls of `dt` up to `t_end`, checking each call lands
/// exactly on its target. Returns the final state.
fn run(sys: &impl OdeSystem, solver: &mut Rodas4, x0: &[f64], dt: f64, t_end: f64) -> Vec<f64> {
    let mut x = x0.to_vec();
    let mut t = 0.0;
    let calls = (t_end / dt).round() as u64;
    for k in 1..=calls {
        let target = k as f64 * dt;
        solver.advance(sys, &mut t, &mut x, target).unwrap();
        assert_eq!(t, target, "call {k} did not land on its target");
    }
    x
}

// ---------------------------------------------------------------------------------------
// Test problems.

/// y' = -lambda y.
struct Decay {
    lambda: f64,
}
impl OdeSystem for Decay {
    fn dim(&self) -> usize {
        1
    }
    fn rhs(&self, _t: f64, x: &[f64], d: &mut [f64]) {
        d[0] = -self.lambda * x[0];
    }
    fn is_autonomous(&self) -> bool {
        true
    }
}

/// x'' = -omega^2 x as a first-order system; x = cos(omega t) from (1, 0).
struct Oscillator {
    omega: f64,
}
impl OdeSystem for Oscillator {
    fn dim(&self) -> usize {
        2
    }
    fn rhs(&self, _t: f64, x: &[f64], d: &mut [f64]) {
        d[0] = x[1];
        d[1] = -self.omega * self.omega * x[0];
    }
    fn is_autonomous(&self) -> bool {
        true
    }
}

/// A nonlinear, non-autonomous system with a manufactured exact solution
/// `y_e(t) = (2 + sin t, 1 + cos(2t) / 2)`: `f(t, y) = F(y) - F(y_e(t)) + y_e'(t)`, with
/// `F(y) = (-y1 y2, y1 - y2^2)` and its exact Jacobian (so that only the method's own error
/// is measured, not the finite-difference Jacobian's).
struct Manufactured;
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
        jac[0][0] = -x[1];
        jac[0][1] = -x[0];
        jac[1][0] = 1.0;
        jac[1][1] = -2.0 * x[1];
        true
    }
}

/// y' = y^2 from y(0) = 1: y = 1 / (1 - t), a pole at t = 1.
struct BlowUp;
impl OdeSystem for BlowUp {
    fn dim(&self) -> usize {
        1
    }
    fn rhs(&self, _t: f64, x: &[f64], d: &mut [f64]) {
        d[0] = x[0] * x[0];
    }
    fn is_autonomous(&self) -> bool {
        true
    }
}

/// Decay whose right-hand side turns NaN after `t_bad`.
struct NanAfter {
    t_bad: f64,
}
impl OdeSystem for NanAfter {
    fn dim(&self) -> usize {
        1
    }
    fn rhs(&self, t: f64, x: &[f64], d: &mut [f64]) {
        d[0] = if t > self.t_bad { f64::NAN } else { -x[0] };
    }
}

// ---------------------------------------------------------------------------------------
// Exact solutions.

#[test]
fn scalar_decay_matches_the_exponential() {
    for rtol in [1e-6, 1e-9] {
        let sys = Decay { lambda: 3.0 };
        let mut s = Rodas4::new(opts(rtol, rtol * 1e-3));
        let (mut t, mut x) = (0.0, [1.0]);
        for t_end in [0.1, 0.5, 1.0, 2.0] {
            s.advance(&sys, &mut t, &mut x, t_end).unwrap();
            let exact = (-3.0 * t_end).exp();
            let rel = (x[0] - exact).abs() / exact;
            assert!(
                rel < 10.0 * rtol,
                "rtol {rtol}: relative error {rel:e} at t = {t_end}"
            );
        }
    }
}

#[test]
fn stiff_linear_system_matches_its_eigen_decomposition() {
    let sys = StiffLinear::new();
    let x0 = [1.0, 0.5, -1.0, 2.0, 0.3, -0.7];
    for rtol in [1e-6, 1e-9] {
        let atol = rtol * 1e-3;
        let mut s = Rodas4::new(opts(rtol, atol));
        let (mut t, mut x) = (0.0, x0);
        let mut worst: f64 = 0.0;
        for t_end in [1e-5, 1e-3, 0.01, 0.1, 0.5, 1.0, 2.0] {
            s.advance(&sys, &mut t, &mut x, t_end).unwrap();
            let e = sys.exact(&x0, t_end);
            for i in 0..6 {
                worst = worst.max((x[i] - e[i]).abs() / (atol + rtol * e[i].abs()));
            }
        }
        assert!(
            worst < 20.0,
            "rtol {rtol}: error {worst:.2} times the tolerance"
        );
        // A stiff problem must not be integrated at explicit-method step sizes: 3e5 is the
        // fastest rate, so an explicit method would need ~1e6 steps over 2 s. (At rtol 1e-9
        // the difference Jacobian's sqrt(eps) error costs about 2.5 times the steps of the
        // exact one; see the next test.)
        assert!(
            s.stats().steps < 5000,
            "rtol {rtol}: {} steps",
            s.stats().steps
        );
    }
}

/// The same system offering its exact Jacobian.
struct StiffLinearExactJ(StiffLinear);
impl OdeSystem for StiffLinearExactJ {
    fn dim(&self) -> usize {
        6
    }
    fn rhs(&self, t: f64, x: &[f64], d: &mut [f64]) {
        self.0.rhs(t, x, d)
    }
    fn is_autonomous(&self) -> bool {
        true
    }
    fn jacobian(&self, _t: f64, _x: &[f64], jac: &mut Matrix) -> bool {
        for i in 0..6 {
            jac[i][..6].copy_from_slice(&self.0.a[i]);
        }
        true
    }
}

#[test]
fn an_offered_exact_jacobian_replaces_the_differences() {
    let sys = StiffLinearExactJ(StiffLinear::new());
    let x0 = [1.0, 0.5, -1.0, 2.0, 0.3, -0.7];
    let (rtol, atol) = (1e-9, 1e-12);
    let mut s = Rodas4::new(opts(rtol, atol));
    let (mut t, mut x) = (0.0, x0);
    s.advance(&sys, &mut t, &mut x, 2.0).unwrap();
    let e = sys.0.exact(&x0, 2.0);
    for i in 0..6 {
        assert!(
            (x[i] - e[i]).abs() < 20.0 * (atol + rtol * e[i].abs()),
            "x[{i}] = {} vs {}",
            x[i],
            e[i]
        );
    }
    let st = s.stats();
    // No difference columns: f + 5 stages per accepted step, 5 per rejected one, 1 for the
    // initial-step estimate.
    assert_eq!(st.rhs_evals, 6 * st.steps + 5 * st.rejected + 1);
    assert_eq!(st.jac_evals, st.steps);
    assert!(st.steps < 1500 && st.rejected * 10 < st.steps, "{st:?}");
}

#[test]
fn prothero_robinson_stays_on_the_smooth_solution() {
    let sys = ProtheroRobinson { l: 1e6 };
    for rtol in [1e-6, 1e-9] {
        let mut s = Rodas4::new(opts(rtol, rtol));
        let (mut t, mut x) = (0.0, [1.0]);
        let mut worst: f64 = 0.0;
        for k in 1..=40 {
            let t_end = k as f64 * 0.25;
            s.advance(&sys, &mut t, &mut x, t_end).unwrap();
            let g = t_end.sin() + 1.0;
            worst = worst.max((x[0] - g).abs() / (rtol * (1.0 + g)));
        }
        assert!(
            worst < 10.0,
            "rtol {rtol}: error {worst:.2} times the tolerance"
        );
        assert!(
            s.stats().steps < 2000,
            "rtol {rtol}: {} steps for L = 1e6",
            s.stats().steps
        );
    }
}

#[test]
fn harmonic_oscillator_keeps_phase_and_energy() {
    let omega = 2.0 * std::f64::consts::PI;
    let sys = Oscillator { omega };
    let rtol = 1e-8;
    let mut s = Rodas4::new(opts(rtol, 1e-10));
    let (mut t, mut x) = (0.0, [1.0, 0.0]);
    for period in 1..=10 {
        let t_end = period as f64;
        s.advance(&sys, &mut t, &mut x, t_end).unwrap();
        let energy = x[0] * x[0] + (x[1] / omega).powi(2);
        assert!(
            (energy - 1.0).abs() < 1e-6,
            "energy {energy} after {period} periods"
        );
        // At whole periods x = cos(2 pi k) = 1 and v = 0: phase error shows in v.
        let phase = (x[1] / omega).atan2(x[0]);
        assert!(
            phase.abs() < 1e-6,
            "phase error {phase:e} rad after {period} periods"
        );
    }
}

// ---------------------------------------------------------------------------------------
// Order of convergence.

/// Global error at t = T of `steps` fixed steps, propagating the order-4 (or embedded
/// order-3) solution.
fn fixed_step_error(steps: u32, embedded: bool) -> f64 {
    let sys = Manufactured;
    let t_final = 2.0;
    let h = t_final / steps as f64;
    let mut s = Rodas4::new(SolverOptions::default());
    let mut x = Manufactured::exact(0.0);
    let (mut y4, mut y3) = ([0.0; 2], [0.0; 2]);
    for k in 0..steps {
        s.fixed_step(&sys, k as f64 * h, &x, h, &mut y4, &mut y3)
            .unwrap();
        x = if embedded { y3 } else { y4 };
    }
    let e = Manufactured::exact(t_final);
    (x[0] - e[0]).abs().max((x[1] - e[1]).abs())
}

fn observed_orders(embedded: bool) -> Vec<f64> {
    let errs: Vec<f64> = [10, 20, 40, 80]
        .iter()
        .map(|&n| fixed_step_error(n, embedded))
        .collect();
    errs.windows(2).map(|w| (w[0] / w[1]).log2()).collect()
}

#[test]
fn main_solution_converges_with_order_four() {
    let p = observed_orders(false);
    for &q in &p[1..] {
        assert!((3.6..4.6).contains(&q), "observed orders {p:?}");
    }
}

#[test]
fn embedded_solution_converges_with_order_three() {
    let p = observed_orders(true);
    for &q in &p[1..] {
        assert!((2.6..3.6).contains(&q), "observed orders {p:?}");
    }
}

// ---------------------------------------------------------------------------------------
// Target time and co-simulation step sizes.

#[test]
fn many_short_calls_land_exactly_on_each_target() {
    let sys = StiffLinear::new();
    let x0 = [1.0, 0.5, -1.0, 2.0, 0.3, -0.7];
    let mut s = Rodas4::new(opts(1e-6, 1e-9));
    let x = run(&sys, &mut s, &x0, 1e-4, 0.1);
    let e = sys.exact(&x0, 0.1);
    for i in 0..6 {
        assert!(
            (x[i] - e[i]).abs() < 1e-5 * (1.0 + e[i].abs()),
            "x[{i}] = {} vs {}",
            x[i],
            e[i]
        );
    }
}

#[test]
fn every_communication_step_from_1e_6_to_1e_2_is_accurate() {
    let sys = StiffLinear::new();
    let x0 = [1.0, 0.5, -1.0, 2.0, 0.3, -0.7];
    for dt in [1e-6, 1e-5, 1e-4, 1e-3, 1e-2] {
        let t_end = 50.0 * dt;
        let mut s = Rodas4::new(opts(1e-7, 1e-10));
        let x = run(&sys, &mut s, &x0, dt, t_end);
        let e = sys.exact(&x0, t_end);
        for i in 0..6 {
            assert!(
                (x[i] - e[i]).abs() < 1e-5 * (1.0 + e[i].abs()),
                "dt {dt}: x[{i}] = {} vs {}",
                x[i],
                e[i]
            );
        }
    }
}

#[test]
fn short_calls_keep_the_step_size_and_restarts_are_cheap() {
    // A smooth problem whose natural step far exceeds the 1e-4 s communication step: after
    // a warm-up, each call must be one step, reuse h_next (no new initial-step estimate) and
    // not shrink it, restart or not.
    let sys = Decay { lambda: 1.0 };
    let mut s = Rodas4::new(opts(1e-6, 1e-9));
    let (mut t, mut x) = (0.0, [1.0]);
    s.advance(&sys, &mut t, &mut x, 1e-4).unwrap();
    for k in 2..=200 {
        s.advance(&sys, &mut t, &mut x, k as f64 * 1e-4).unwrap();
    }
    let h_before = s.h_next();
    assert!(h_before > 1e-3, "h_next ratcheted down to {h_before:e}");
    s.restart();
    assert_eq!(s.h_next(), h_before);
    let r = s.advance(&sys, &mut t, &mut x, 201.0 * 1e-4).unwrap();
    assert_eq!(r.work.steps, 1);
    assert_eq!(r.work.rejected, 0);
    // f at the start, one column of the difference Jacobian, five stages.
    assert_eq!(r.work.rhs_evals, 1 + 1 + 5);
    assert_eq!((r.work.jac_evals, r.work.lu_decomps), (1, 1));
    assert_eq!(r.h_max_used, r.h_min_used);
    assert!((r.h_max_used - 1e-4).abs() < 1e-16);
}

#[test]
fn h_max_is_respected_and_restart_caps_h_next() {
    let sys = Decay { lambda: 1.0 };
    let mut s = Rodas4::new(SolverOptions {
        h_max: 0.01,
        ..opts(1e-6, 1e-9)
    });
    let (mut t, mut x) = (0.0, [1.0]);
    let r = s.advance(&sys, &mut t, &mut x, 1.0).unwrap();
    assert!(
        r.h_max_used <= 0.01 * (1.0 + 1e-12),
        "step {} above h_max",
        r.h_max_used
    );
    assert!(r.work.steps >= 100);
    s.set_h_next(1.0);
    s.restart();
    assert_eq!(s.h_next(), 0.01);
}

#[test]
fn report_counts_this_call_and_stats_accumulate() {
    let sys = StiffLinear::new();
    let mut s = Rodas4::new(opts(1e-6, 1e-9));
    let (mut t, mut x) = (0.0, [1.0, 0.5, -1.0, 2.0, 0.3, -0.7]);
    let r1 = s.advance(&sys, &mut t, &mut x, 0.1).unwrap();
    let r2 = s.advance(&sys, &mut t, &mut x, 0.2).unwrap();
    let st = s.stats();
    assert_eq!(st.steps, r1.work.steps + r2.work.steps);
    assert_eq!(st.rhs_evals, r1.work.rhs_evals + r2.work.rhs_evals);
    assert_eq!(st.lu_decomps, st.steps + st.rejected);
    assert_eq!(st.jac_evals, st.steps);
    // Difference Jacobian (6) + f + 5 stages per accepted step, 5 per rejected one, and one
    // evaluation for the initial-step estimate.
    assert_eq!(st.rhs_evals, 12 * st.steps + 5 * st.rejected + 1);
    assert_eq!(r2.t, 0.2);
    assert!(r2.h_min_used > 0.0 && r2.h_min_used <= r2.h_max_used);
}

#[test]
fn a_zero_length_call_does_nothing() {
    let sys = Decay { lambda: 1.0 };
    let mut s = Rodas4::new(opts(1e-6, 1e-9));
    let (mut t, mut x) = (0.5, [1.0]);
    let r = s.advance(&sys, &mut t, &mut x, 0.5).unwrap();
    assert_eq!((t, x[0], r.work.rhs_evals, s.h_next()), (0.5, 1.0, 0, 0.0));
}

// ---------------------------------------------------------------------------------------
// Determinism and save/restore.

#[test]
fn two_runs_are_bit_identical() {
    let sys = StiffLinear::new();
    let x0 = [1.0, 0.5, -1.0, 2.0, 0.3, -0.7];
    let mut a = Rodas4::new(opts(1e-7, 1e-10));
    let mut b = Rodas4::new(opts(1e-7, 1e-10));
    let xa = run(&sys, &mut a, &x0, 1e-3, 0.3);
    let xb = run(&sys, &mut b, &x0, 1e-3, 0.3);
    assert_eq!(
        xa.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
        xb.iter().map(|v| v.to_bits()).collect::<Vec<_>>()
    );
    assert_eq!(a, b);
}

#[test]
fn save_and_restore_continue_identically() {
    let sys = ProtheroRobinson { l: 1e4 };
    let mut a = Rodas4::new(opts(1e-7, 1e-10));
    let (mut t, mut x) = (0.0, [1.0]);
    for k in 1..=37 {
        a.advance(&sys, &mut t, &mut x, k as f64 * 7e-3).unwrap();
    }
    // Save: the options, h_next and stats, plus the state and time the caller owns.
    let (opts_saved, h_saved, stats_saved, t_saved, x_saved) =
        (*a.options(), a.h_next(), a.stats(), t, x);
    let clone = a.clone();
    let mut tail_a = Vec::new();
    for k in 38..=80 {
        a.advance(&sys, &mut t, &mut x, k as f64 * 7e-3).unwrap();
        tail_a.push((t.to_bits(), x[0].to_bits()));
    }
    for mut b in [clone, {
        let mut r = Rodas4::new(opts_saved);
        r.set_h_next(h_saved);
        r.set_stats(stats_saved);
        r
    }] {
        let (mut tb, mut xb) = (t_saved, x_saved);
        let mut tail_b = Vec::new();
        for k in 38..=80 {
            b.advance(&sys, &mut tb, &mut xb, k as f64 * 7e-3).unwrap();
            tail_b.push((tb.to_bits(), xb[0].to_bits()));
        }
        assert_eq!(tail_a, tail_b);
        assert_eq!(a, b);
    }
}

// ---------------------------------------------------------------------------------------
// Failures.

#[test]
fn blow_up_past_the_pole_fails_at_the_last_good_point() {
    let sys = BlowUp;
    let mut s = Rodas4::new(opts(1e-6, 1e-9));
    let (mut t, mut x) = (0.0, [1.0]);
    let err = s.advance(&sys, &mut t, &mut x, 2.0).unwrap_err();
    let t_err = match err {
        SolverError::StepTooSmall { t, .. }
        | SolverError::StepCollapsed { t, .. }
        | SolverError::TooManySteps { t, .. }
        | SolverError::NonFinite { t } => t,
        other => panic!("unexpected error {other:?}"),
    };
    assert_eq!(t_err, t, "error time is not the time of the returned state");
    // The numerical pole lies within the accumulated global error (~ rtol) of t = 1; the
    // returned point must be on the blow-up branch near it, never beyond with garbage.
    assert!((t - 1.0).abs() < 1e-6, "stopped at t = {t}");
    assert!(x[0].is_finite() && x[0] > 1e6, "last state {}", x[0]);
    // Before the pole, the accepted solution is accurate.
    let mut s = Rodas4::new(opts(1e-6, 1e-9));
    let (mut t, mut x) = (0.0, [1.0]);
    s.advance(&sys, &mut t, &mut x, 0.99).unwrap();
    assert!((x[0] - 100.0).abs() < 1e-3 * 100.0, "y(0.99) = {}", x[0]);
}

#[test]
fn nan_right_hand_side_is_an_error_not_a_result() {
    // NaN from t = 0.5 on: the solver must stop before it with the last good state.
    let sys = NanAfter { t_bad: 0.5 };
    let mut s = Rodas4::new(opts(1e-6, 1e-9));
    let (mut t, mut x) = (0.0, [1.0]);
    let err = s.advance(&sys, &mut t, &mut x, 1.0).unwrap_err();
    assert!(
        matches!(
            err,
            SolverError::StepTooSmall { .. }
                | SolverError::StepCollapsed { .. }
                | SolverError::NonFinite { .. }
        ),
        "{err:?}"
    );
    assert!(t <= 0.5 && t > 0.49, "stopped at t = {t}");
    assert!((x[0] - (-t).exp()).abs() < 1e-6);
    // NaN already at the start: NonFinite at that time, state untouched.
    let (mut t, mut x) = (0.6, [1.0]);
    assert_eq!(
        s.advance(&sys, &mut t, &mut x, 1.0),
        Err(SolverError::NonFinite { t: 0.6 })
    );
    assert_eq!((t, x[0]), (0.6, 1.0));
}

/// y' = -1, undefined (NaN) for y < 0: a state leaving the model's domain.
struct Drain;
impl OdeSystem for Drain {
    fn dim(&self) -> usize {
        1
    }
    fn rhs(&self, _t: f64, x: &[f64], d: &mut [f64]) {
        d[0] = if x[0] < 0.0 { f64::NAN } else { -1.0 };
    }
    fn is_autonomous(&self) -> bool {
        true
    }
}

#[test]
fn leaving_the_domain_of_f_stops_inside_it() {
    let mut s = Rodas4::new(opts(1e-6, 1e-9));
    let (mut t, mut x) = (0.0, [1.0]);
    let err = s.advance(&Drain, &mut t, &mut x, 2.0).unwrap_err();
    assert!(
        matches!(err, SolverError::StepTooSmall { t: te, .. } | SolverError::StepCollapsed { t: te, .. } | SolverError::NonFinite { t: te } if te == t),
        "{err:?}"
    );
    assert!(x[0] >= 0.0 && x[0] < 1e-6, "last state {}", x[0]);
    assert!(
        (x[0] - (1.0 - t)).abs() < 1e-12,
        "state {} at t = {t}",
        x[0]
    );
}

#[test]
fn too_many_steps_stops_at_an_accepted_point() {
    let sys = Decay { lambda: 1.0 };
    let mut s = Rodas4::new(SolverOptions {
        max_steps: 5,
        h_max: 1e-3,
        ..opts(1e-6, 1e-9)
    });
    let (mut t, mut x) = (0.0, [1.0]);
    let err = s.advance(&sys, &mut t, &mut x, 1.0).unwrap_err();
    assert_eq!(err, SolverError::TooManySteps { t, steps: 5 });
    assert!(t > 0.0 && t <= 5e-3 * (1.0 + 1e-12));
    assert!((x[0] - (-t).exp()).abs() < 1e-9);
    assert_eq!(s.stats().steps + s.stats().rejected, 5);
}

#[test]
fn invalid_arguments_are_named() {
    let sys = Decay { lambda: 1.0 };
    let check = |o: SolverOptions, t0: f64, x0: f64, t_end: f64, needle: &str| {
        let mut s = Rodas4::new(o);
        let (mut t, mut x) = (t0, [x0]);
        match s.advance(&sys, &mut t, &mut x, t_end) {
            Err(SolverError::InvalidArgument { what }) => assert!(what.contains(needle), "{what}"),
            other => panic!("expected InvalidArgument({needle}), got {other:?}"),
        }
        assert_eq!((t.to_bits(), x[0].to_bits()), (t0.to_bits(), x0.to_bits()));
    };
    let good = opts(1e-6, 1e-9);
    check(good, 1.0, 1.0, 0.5, "before");
    check(good, 0.0, 1.0, f64::NAN, "target time");
    check(good, 0.0, f64::NAN, 1.0, "state");
    check(opts(0.0, 1e-9), 0.0, 1.0, 1.0, "rtol");
    check(opts(1e-6, 0.0), 0.0, 1.0, 1.0, "atol");
    check(
        SolverOptions {
            h_min: 1.0,
            h_max: 0.1,
            ..good
        },
        0.0,
        1.0,
        1.0,
        "h_min",
    );
    check(
        SolverOptions {
            max_steps: 0,
            ..good
        },
        0.0,
        1.0,
        1.0,
        "max_steps",
    );
}
