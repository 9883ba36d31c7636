//! The stiff integrator as a co-simulation unit uses it: [`Stepper`] (crate `ode`'s
//! [`Rodas4`] with the options built from state scales, the step bound and the up-front
//! work bound of a call) and [`SolverRecord`], what a saved state keeps of it.

use ode::{
    Method, OdeSystem, Rodas4, SolverOptions, SolverStats, StepLimit, StepReport,
    MAX_STEPS_PER_CALL, N_MAX,
};

use crate::error::ModelError;

/// The smallest internal step before the integrator gives up (s).
pub const H_MIN: f64 = 1e-14;

/// The options of a model's integrator: `rtol`, `atol_i = rtol * scale_i` for each state's
/// typical magnitude `scale_i`, the internal step bound `h_max` (infinite or non-positive:
/// none), at most [`MAX_STEPS_PER_CALL`] internal steps a call.
pub fn options(rtol: f64, scales: &[f64], h_max: f64, method: Method) -> SolverOptions {
    let mut atol = [0.0; N_MAX];
    for (a, s) in atol.iter_mut().zip(scales) {
        *a = rtol * s;
    }
    SolverOptions {
        rtol,
        atol,
        h_max: if h_max > 0.0 { h_max } else { f64::INFINITY },
        h_min: H_MIN,
        max_steps: MAX_STEPS_PER_CALL,
        method,
    }
}

/// What a saved state keeps of the integrator: the step size it proposes next and its
/// cumulative counters (the options follow from the parameters).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SolverRecord {
    pub h_next: f64,
    pub stats: SolverStats,
}

impl SolverRecord {
    /// The counters' names, in the order of [`SolverRecord::counters`] (the byte order of
    /// a saved state).
    pub const COUNTERS: [&'static str; 5] =
        ["steps", "rejected", "rhs_evals", "jac_evals", "lu_decomps"];

    /// The counters in the order of [`SolverRecord::COUNTERS`].
    pub fn counters(&self) -> [u64; 5] {
        let s = self.stats;
        [s.steps, s.rejected, s.rhs_evals, s.jac_evals, s.lu_decomps]
    }

    /// A record from its fields, validated: `h_next` finite and not negative.
    pub fn from_fields(h_next: f64, c: [u64; 5]) -> Result<Self, ModelError> {
        if !(h_next.is_finite() && h_next >= 0.0) {
            return Err(ModelError::BadState {
                reason: format!("h_next = {h_next:e} is not a finite non-negative step size"),
            });
        }
        Ok(SolverRecord {
            h_next,
            stats: SolverStats {
                steps: c[0],
                rejected: c[1],
                rhs_evals: c[2],
                jac_evals: c[3],
                lu_decomps: c[4],
            },
        })
    }
}

/// A model's integrator: [`Rodas4`] under its options.
#[derive(Debug, Clone)]
pub struct Stepper {
    solver: Rodas4,
}

impl Stepper {
    /// A fresh integrator (no step-size history, counters zero).
    pub fn new(opts: SolverOptions) -> Self {
        Stepper {
            solver: Rodas4::new(opts),
        }
    }

    /// An integrator under `opts` continuing from a saved record (validated).
    pub fn restored(opts: SolverOptions, rec: &SolverRecord) -> Result<Self, ModelError> {
        let rec = SolverRecord::from_fields(rec.h_next, rec.counters())?;
        let mut solver = Rodas4::new(opts);
        solver.set_h_next(rec.h_next);
        solver.set_stats(rec.stats);
        Ok(Stepper { solver })
    }

    pub fn options(&self) -> &SolverOptions {
        self.solver.options()
    }

    /// New options (parameters changed); the step-size history is capped at the new bound.
    pub fn set_options(&mut self, opts: SolverOptions) {
        self.solver.set_options(opts);
        self.solver.restart();
    }

    /// Call after the inputs changed.
    pub fn restart(&mut self) {
        self.solver.restart();
    }

    /// The bound on the internal step in force (s; infinite when unbounded).
    pub fn step_bound(&self) -> f64 {
        let h_max = self.solver.options().h_max;
        if h_max.is_finite() && h_max > 0.0 {
            h_max
        } else {
            f64::INFINITY
        }
    }

    /// The most internal steps one advance can take, for a system that offers its
    /// linearization / its Jacobian or not ([`Rodas4::step_limit`]: [`MAX_STEPS_PER_CALL`],
    /// or [`ode::MAX_DIFFERENCED_STEPS_PER_CALL`] when every step forms its Jacobian by
    /// differences). With [`Stepper::min_steps_for`] the up-front work bound of a
    /// co-simulation step: one rule with the limits the integrator stops a run at.
    pub fn step_limit(&self, offers_linearization: bool, offers_jacobian: bool) -> StepLimit {
        self.solver
            .step_limit(offers_linearization, offers_jacobian)
    }

    /// The fewest internal steps an advance by `dt` needs under the step bound (0 when
    /// unbounded): above [`Stepper::step_limit`] the call would fail after all that work,
    /// which a caller can tell beforehand.
    pub fn min_steps_for(&self, dt: f64) -> f64 {
        let h_max = self.step_bound();
        if h_max.is_finite() {
            (dt / h_max).ceil()
        } else {
            0.0
        }
    }

    /// Advances `x` from `*t` to `t_end` (see [`Rodas4::advance`]: on error `x` and `*t`
    /// hold the last accepted point).
    pub fn advance<S: OdeSystem>(
        &mut self,
        sys: &S,
        t: &mut f64,
        x: &mut [f64],
        t_end: f64,
    ) -> Result<StepReport, ModelError> {
        self.solver
            .advance(sys, t, x, t_end)
            .map_err(ModelError::Solver)
    }

    pub fn stats(&self) -> SolverStats {
        self.solver.stats()
    }

    /// What a saved state keeps of the integrator.
    pub fn save(&self) -> SolverRecord {
        SolverRecord {
            h_next: self.solver.h_next(),
            stats: self.solver.stats(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// dx/dt = -x: the exact solution e^-t is the oracle.
    struct Decay;
    impl OdeSystem for Decay {
        fn dim(&self) -> usize {
            1
        }
        fn rhs(&self, _t: f64, x: &[f64], dxdt: &mut [f64]) {
            dxdt[0] = -x[0];
        }
        fn is_autonomous(&self) -> bool {
            true
        }
    }

    #[test]
    fn options_scale_atol_by_the_state_scales_and_bound_the_step() {
        let o = options(1e-6, &[2.0, 1e6], 1e-3, Method::Rodas4);
        assert_eq!((o.atol[0], o.atol[1], o.atol[2]), (2e-6, 1.0, 0.0));
        assert_eq!(
            (o.h_max, o.h_min, o.max_steps),
            (1e-3, H_MIN, MAX_STEPS_PER_CALL)
        );
        assert_eq!(options(1e-6, &[], 0.0, Method::Rodas4).h_max, f64::INFINITY);
    }

    #[test]
    fn the_work_bound_divides_the_step_by_h_max() {
        let s = Stepper::new(options(1e-6, &[1.0], 1e-4, Method::Rodas4));
        assert_eq!(s.step_bound(), 1e-4);
        // 1e-3 / 1e-4 is 10 up to rounding; 2.5e-4 needs 3 steps.
        assert_eq!(s.min_steps_for(2.5e-4), 3.0);
        let free = Stepper::new(options(1e-6, &[1.0], f64::INFINITY, Method::Rodas4));
        assert_eq!(
            (free.step_bound(), free.min_steps_for(1e3)),
            (f64::INFINITY, 0.0)
        );
    }

    #[test]
    fn advance_follows_the_exact_solution_and_a_restored_stepper_continues_bit_for_bit() {
        let opts = options(1e-8, &[1.0], f64::INFINITY, Method::Rodas4);
        let mut s = Stepper::new(opts);
        let (mut t, mut x) = (0.0, [1.0]);
        s.advance(&Decay, &mut t, &mut x, 0.5).unwrap();
        assert_eq!(t, 0.5);
        assert!((x[0] - (-0.5f64).exp()).abs() < 1e-7, "{}", x[0]);
        let rec = s.save();
        let mut r = Stepper::restored(opts, &rec).unwrap();
        assert_eq!(r.save(), rec);
        let (mut t2, mut x2) = (t, x);
        s.advance(&Decay, &mut t, &mut x, 1.0).unwrap();
        r.advance(&Decay, &mut t2, &mut x2, 1.0).unwrap();
        assert_eq!((t, x[0].to_bits()), (t2, x2[0].to_bits()));
        assert_eq!(s.stats(), r.stats());
    }

    /// dx/dt = -x with its exact Jacobian: the integrator forms none by differences.
    struct DecayWithJacobian;
    impl OdeSystem for DecayWithJacobian {
        fn dim(&self) -> usize {
            1
        }
        fn rhs(&self, _t: f64, x: &[f64], dxdt: &mut [f64]) {
            dxdt[0] = -x[0];
        }
        fn is_autonomous(&self) -> bool {
            true
        }
        fn jacobian(&self, _t: f64, _x: &[f64], jac: &mut ode::Matrix) -> bool {
            jac[0][0] = -1.0;
            true
        }
    }

    #[test]
    fn the_up_front_step_limit_is_the_one_the_integrator_stops_a_run_at() {
        // h_max = 2^-10 s, so that k h_max is exact and a run of k steps at h_max takes
        // exactly k (the decay's error at h_max is far below rtol).
        let h_max = 1.0 / 1024.0;
        let opts = options(1e-6, &[1.0], h_max, Method::Rodas4);
        let s = Stepper::new(opts);
        // With the Jacobian by differences at every step the lower limit applies; with
        // the system's own, the step limit; the W-method forms one per call, so only the
        // step limit bounds it.
        let differenced = s.step_limit(false, false);
        assert_eq!(
            differenced,
            StepLimit {
                steps: ode::MAX_DIFFERENCED_STEPS_PER_CALL,
                name: StepLimit::DIFFERENCED
            }
        );
        assert_eq!(s.step_limit(false, true).steps, MAX_STEPS_PER_CALL);
        assert_eq!(s.step_limit(true, false).steps, MAX_STEPS_PER_CALL);
        let classic = Stepper::new(options(1e-6, &[1.0], h_max, Method::Rodas4Classic));
        // Rodas4Classic ignores a linearization: only a Jacobian spares the differences.
        assert_eq!(classic.step_limit(true, false), differenced);
        let w = Stepper::new(options(1e-6, &[1.0], h_max, Method::Ros34Pw2));
        assert_eq!(w.step_limit(false, false).steps, MAX_STEPS_PER_CALL);
        assert!(differenced.to_string().contains("20000 internal steps"));

        // The oracle is the run itself: a call needing exactly the limit completes, one
        // more step fails with the differenced-Jacobian limit, as the up-front check says.
        let n = differenced.steps;
        for (k, completes) in [(n, true), (n + 1, false)] {
            let dt = k as f64 * h_max;
            let mut s = Stepper::new(opts);
            assert_eq!(s.min_steps_for(dt), k as f64);
            assert_eq!(s.min_steps_for(dt) <= differenced.steps as f64, completes);
            let (mut t, mut x) = (0.0, [1.0]);
            let r = s.advance(&Decay, &mut t, &mut x, dt);
            match r {
                Ok(rep) => {
                    assert!(completes, "{k} steps completed");
                    assert_eq!(rep.work.steps, k);
                }
                Err(e) => {
                    assert!(!completes, "{k} steps: {e}");
                    assert!(
                        matches!(
                            e,
                            ModelError::Solver(ode::SolverError::TooManyDifferencedSteps { limit, .. })
                                if limit == n
                        ),
                        "{e:?}"
                    );
                }
            }
        }
        // With the exact Jacobian the same n + 1 steps complete.
        let mut s = Stepper::new(opts);
        let (mut t, mut x) = (0.0, [1.0]);
        let dt = (n + 1) as f64 * h_max;
        let rep = s.advance(&DecayWithJacobian, &mut t, &mut x, dt).unwrap();
        assert_eq!(rep.work.steps, n + 1);
    }

    #[test]
    fn a_record_with_a_bad_step_size_is_refused_by_name() {
        for h in [-1.0, f64::NAN, f64::INFINITY] {
            let e = SolverRecord::from_fields(h, [0; 5])
                .unwrap_err()
                .to_string();
            assert!(e.contains("h_next"), "{e}");
        }
        let r = SolverRecord::from_fields(1e-6, [1, 2, 3, 4, 5]).unwrap();
        assert_eq!(r.counters(), [1, 2, 3, 4, 5]);
        assert_eq!(r.stats.lu_decomps, 5);
    }
}
