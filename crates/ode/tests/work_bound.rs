//! The work bound (`WorkBound`): each check fails a call that would otherwise run long,
//! with the error that names it, at the last accepted point, after a number of internal
//! steps far below `max_steps`; and none of them touches a call within it. Every problem
//! here is built to trigger one check; the counts are deterministic (no timing).

use ode::{
    Matrix, Method, OdeSystem, Rodas4, SolverError, SolverOptions, WorkBound,
    MAX_DIFFERENCED_STEPS_PER_CALL, MAX_STEPS_PER_CALL, N_MAX,
};

const METHODS: [Method; 3] = [Method::Rodas4, Method::Ros34Pw2, Method::Rodas4Classic];

/// The models' options (their step limit), without an absolute step floor, so that only
/// the work bound can stop a call early.
fn opts(method: Method, rtol: f64, atol: f64) -> SolverOptions {
    SolverOptions {
        rtol,
        atol: [atol; N_MAX],
        h_min: 0.0,
        max_steps: MAX_STEPS_PER_CALL,
        method,
        ..SolverOptions::default()
    }
}

/// Every check of the work bound off.
const UNBOUNDED: WorkBound = WorkBound {
    h_min_rel: 0.0,
    max_rejected_in_row: u64::MAX,
    stagnation_window: u64::MAX,
    max_differenced_jacobians: u64::MAX,
};

fn attempts(s: &Rodas4) -> u64 {
    s.stats().steps + s.stats().rejected
}

/// `x' = 0` before `t_jump`, `x' = 1e9` after: a right-hand side discontinuous in time.
struct JumpInTime {
    t_jump: f64,
}
impl OdeSystem for JumpInTime {
    fn dim(&self) -> usize {
        1
    }
    fn rhs(&self, t: f64, _x: &[f64], d: &mut [f64]) {
        d[0] = if t < self.t_jump { 0.0 } else { 1e9 };
    }
    fn jacobian(&self, _t: f64, _x: &[f64], j: &mut Matrix) -> bool {
        j[0][0] = 0.0;
        true
    }
}

/// A relay, `x' = 1` below `x = 0.5` and `x' = -1` above: a discontinuous right-hand side
/// whose solution reaches the switching surface at `t = 0.5` and then chatters on it.
struct Relay;
impl OdeSystem for Relay {
    fn dim(&self) -> usize {
        1
    }
    fn rhs(&self, _t: f64, x: &[f64], d: &mut [f64]) {
        d[0] = if x[0] < 0.5 { 1.0 } else { -1.0 };
    }
    fn is_autonomous(&self) -> bool {
        true
    }
}

/// `x' = 1` up to a wall at `x = wall`, NaN beyond it (outside the model's domain), started
/// on the wall: every step that moves `x` leaves the domain. With the exact (zero) Jacobian,
/// so that the linearization at the start is finite.
struct Wall {
    wall: f64,
}
impl OdeSystem for Wall {
    fn dim(&self) -> usize {
        1
    }
    fn rhs(&self, _t: f64, x: &[f64], d: &mut [f64]) {
        d[0] = if x[0] <= self.wall { 1.0 } else { f64::NAN };
    }
    fn is_autonomous(&self) -> bool {
        true
    }
    fn jacobian(&self, _t: f64, _x: &[f64], j: &mut Matrix) -> bool {
        j[0][0] = 0.0;
        true
    }
}

/// The harmonic oscillator `x0' = w x1, x1' = -w x0`, non-stiff and many periods long, with
/// the exact Jacobian offered or not.
struct Oscillator {
    w: f64,
    analytic: bool,
}
impl OdeSystem for Oscillator {
    fn dim(&self) -> usize {
        2
    }
    fn rhs(&self, _t: f64, x: &[f64], d: &mut [f64]) {
        d[0] = self.w * x[1];
        d[1] = -self.w * x[0];
    }
    fn is_autonomous(&self) -> bool {
        true
    }
    fn jacobian(&self, _t: f64, _x: &[f64], j: &mut Matrix) -> bool {
        if self.analytic {
            j[0][0] = 0.0;
            j[0][1] = self.w;
            j[1][0] = -self.w;
            j[1][1] = 0.0;
        }
        self.analytic
    }
}

#[test]
fn step_size_collapse_at_a_jump_in_time_is_named_at_the_last_accepted_point() {
    // A jump of 1e9 in x' at t = 10.05 with an absurdly tight tolerance: the step that
    // straddles it is never small enough, and the steps before it shrink toward it.
    let sys = JumpInTime { t_jump: 10.05 };
    for m in METHODS {
        let mut s = Rodas4::new(opts(m, 1e-10, 1e-12));
        let (mut t, mut x) = (10.0, [0.0]);
        let err = s.advance(&sys, &mut t, &mut x, 10.1).unwrap_err();
        let SolverError::StepCollapsed { t: te, h, floor } = err else {
            panic!("{m:?}: {err}")
        };
        assert_eq!(te, t, "{m:?}: the error's time is the returned state's");
        assert_eq!(floor, 1024.0 * f64::EPSILON * t, "{m:?}");
        assert!(h < floor, "{m:?}");
        // The last accepted point lies before the jump (exact solution x = 0 there).
        assert!(t < 10.05 && 10.05 - t < 1e-6, "{m:?}: t = {t}");
        assert!(x[0].abs() < 1e-9, "{m:?}: x = {}", x[0]);
        assert!(attempts(&s) < 100, "{m:?}: {:?}", s.stats());
        assert!(err.to_string().contains("collapsed"), "{err}");
    }
    // Without the bound the same call runs to the step limit.
    let mut s = Rodas4::new(opts(Method::Rodas4, 1e-10, 1e-12));
    s.set_work_bound(UNBOUNDED);
    let (mut t, mut x) = (10.0, [0.0]);
    let err = s.advance(&sys, &mut t, &mut x, 10.1).unwrap_err();
    assert!(matches!(err, SolverError::TooManySteps { .. }), "{err}");
}

#[test]
fn rejections_in_a_row_at_a_domain_wall_stagnate() {
    // On the wall at x = 0 (t = 0, so no floor relative to t applies) every attempt leaves
    // the domain; each rejection shrinks h by 5.
    for m in METHODS {
        let mut s = Rodas4::new(opts(m, 1e-6, 1e-9));
        let (mut t, mut x) = (0.0, [0.0]);
        let err = s
            .advance(&Wall { wall: 0.0 }, &mut t, &mut x, 1.0)
            .unwrap_err();
        assert_eq!(
            err,
            SolverError::Stagnated {
                t: 0.0,
                rejected: 32,
                attempts: 32
            },
            "{m:?}: {err}"
        );
        assert_eq!((t, x[0]), (0.0, 0.0), "{m:?}");
        assert_eq!(s.stats().steps, 0, "{m:?}");
        assert_eq!(s.stats().rejected, 32, "{m:?}");
    }
    // Without the bound it takes until h underflows.
    let mut s = Rodas4::new(opts(Method::Rodas4, 1e-6, 1e-9));
    s.set_work_bound(UNBOUNDED);
    let (mut t, mut x) = (0.0, [0.0]);
    let err = s
        .advance(&Wall { wall: 0.0 }, &mut t, &mut x, 1.0)
        .unwrap_err();
    assert!(s.stats().rejected > 300, "{err} after {:?}", s.stats());
}

#[test]
fn a_chattering_relay_stagnates_over_a_window() {
    // Rodas4 (either policy) on the relay's switching surface: accept, reject, accept ...
    for m in [Method::Rodas4, Method::Rodas4Classic] {
        let mut s = Rodas4::new(opts(m, 1e-6, 1e-9));
        let (mut t, mut x) = (0.0, [0.0]);
        let err = s.advance(&Relay, &mut t, &mut x, 2.0).unwrap_err();
        let SolverError::Stagnated {
            t: te,
            rejected,
            attempts: window,
        } = err
        else {
            panic!("{m:?}: {err}")
        };
        assert_eq!(te, t, "{m:?}");
        assert_eq!(window, 256, "{m:?}");
        assert!(
            2 * rejected >= window && rejected < window,
            "{m:?}: {rejected}"
        );
        // Stopped on the surface, where the exact solution arrives at t = 0.5.
        assert!(
            (t - 0.5).abs() < 1e-3 && (x[0] - 0.5).abs() < 1e-3,
            "{m:?}: {t} {x:?}"
        );
        assert!(attempts(&s) <= 256, "{m:?}: {:?}", s.stats());
    }
    let mut s = Rodas4::new(opts(Method::Rodas4, 1e-6, 1e-9));
    s.set_work_bound(UNBOUNDED);
    let (mut t, mut x) = (0.0, [0.0]);
    let err = s.advance(&Relay, &mut t, &mut x, 2.0).unwrap_err();
    assert!(matches!(err, SolverError::TooManySteps { .. }), "{err}");
}

#[test]
fn accepted_steps_that_make_no_progress_are_stopped() {
    // On the wall at x = 1 a step is accepted only once h is below half an ulp of x, so
    // that x + h rounds to x: t creeps on by about 1e-16 per step.
    for m in METHODS {
        let mut s = Rodas4::new(opts(m, 1e-6, 1e-9));
        let (mut t, mut x) = (0.0, [1.0]);
        let err = s
            .advance(&Wall { wall: 1.0 }, &mut t, &mut x, 1.0)
            .unwrap_err();
        let SolverError::NoProgress {
            t: te,
            advanced,
            attempts: window,
        } = err
        else {
            panic!("{m:?}: {err}")
        };
        assert_eq!(te, t, "{m:?}");
        assert_eq!(window, 256, "{m:?}");
        assert!(advanced < 1e-9 && t < 1e-9, "{m:?}: {advanced} {t}");
        assert_eq!(x[0], 1.0, "{m:?}");
        assert!(s.stats().steps > 0, "{m:?}: accepted steps, not rejections");
        assert!(attempts(&s) <= 512, "{m:?}: {:?}", s.stats());
    }
    let mut s = Rodas4::new(opts(Method::Rodas4, 1e-6, 1e-9));
    s.set_work_bound(UNBOUNDED);
    let (mut t, mut x) = (0.0, [1.0]);
    let err = s
        .advance(&Wall { wall: 1.0 }, &mut t, &mut x, 1.0)
        .unwrap_err();
    assert!(matches!(err, SolverError::TooManySteps { .. }), "{err}");
}

#[test]
fn differenced_jacobians_have_a_lower_step_limit() {
    // A thousand periods of a 1 kHz oscillator at rtol 1e-8 need about 180,000 Rodas4 steps:
    // within the step limit, beyond the lower one for a Jacobian by differences.
    let w = 2.0 * std::f64::consts::PI * 1e3;
    let exact = |t: f64| [(w * t).cos(), -(w * t).sin()];
    let (rtol, atol) = (1e-8, 1e-10);
    for m in [Method::Rodas4, Method::Rodas4Classic] {
        let sys = Oscillator { w, analytic: false };
        let mut s = Rodas4::new(opts(m, rtol, atol));
        let (mut t, mut x) = (0.0, [1.0, 0.0]);
        let err = s.advance(&sys, &mut t, &mut x, 1.0).unwrap_err();
        assert_eq!(
            err,
            SolverError::TooManyDifferencedSteps {
                t,
                limit: MAX_DIFFERENCED_STEPS_PER_CALL
            },
            "{m:?}: {err}"
        );
        assert_eq!(MAX_DIFFERENCED_STEPS_PER_CALL, MAX_STEPS_PER_CALL / 10);
        assert_eq!(
            s.stats().jac_evals,
            MAX_DIFFERENCED_STEPS_PER_CALL + 1,
            "{m:?}"
        );
        // The returned state is the last accepted point of the true solution.
        let e = exact(t);
        assert!(
            (x[0] - e[0]).abs() < 1e-5 && (x[1] - e[1]).abs() < 1e-5,
            "{m:?}"
        );
    }
    // The exact Jacobian: no such limit, the call completes, on the exact solution.
    let sys = Oscillator { w, analytic: true };
    let mut s = Rodas4::new(opts(Method::Rodas4, rtol, atol));
    let (mut t, mut x) = (0.0, [1.0, 0.0]);
    s.advance(&sys, &mut t, &mut x, 1.0).unwrap();
    assert!(s.stats().steps > MAX_DIFFERENCED_STEPS_PER_CALL);
    let e = exact(1.0);
    assert!(
        (x[0] - e[0]).abs() < 1e-4 && (x[1] - e[1]).abs() < 1e-4,
        "{x:?}"
    );
    // The W-method differences its Jacobian once per call: the lower limit does not bind.
    let sys = Oscillator { w, analytic: false };
    let mut s = Rodas4::new(opts(Method::Ros34Pw2, rtol, atol));
    s.set_work_bound(WorkBound {
        max_differenced_jacobians: 5,
        ..WorkBound::default()
    });
    let (mut t, mut x) = (0.0, [1.0, 0.0]);
    s.advance(&sys, &mut t, &mut x, 0.02).unwrap();
    assert!(
        s.stats().steps > 1000 && s.stats().jac_evals <= 5,
        "{:?}",
        s.stats()
    );
    let e = exact(0.02);
    assert!(
        (x[0] - e[0]).abs() < 1e-4 && (x[1] - e[1]).abs() < 1e-4,
        "{x:?}"
    );
}

#[test]
fn a_bad_work_bound_is_refused_by_name() {
    type Spoil = fn(&mut WorkBound);
    let cases: [(Spoil, &str); 5] = [
        (|b| b.h_min_rel = -1.0, "h_min_rel"),
        (|b| b.h_min_rel = f64::NAN, "h_min_rel"),
        (|b| b.max_rejected_in_row = 0, "max_rejected_in_row"),
        (|b| b.stagnation_window = 1, "stagnation_window"),
        (
            |b| b.max_differenced_jacobians = 0,
            "max_differenced_jacobians",
        ),
    ];
    for (spoil, name) in cases {
        let mut b = WorkBound::default();
        spoil(&mut b);
        let mut s = Rodas4::new(opts(Method::Rodas4, 1e-6, 1e-9));
        s.set_work_bound(b);
        let (mut t, mut x) = (0.0, [0.0]);
        match s.advance(&Relay, &mut t, &mut x, 0.1) {
            Err(SolverError::InvalidArgument { what }) => assert!(what.contains(name), "{what}"),
            other => panic!("{name}: {other:?}"),
        }
        assert_eq!((t, x[0]), (0.0, 0.0));
    }
}
