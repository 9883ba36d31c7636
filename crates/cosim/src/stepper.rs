//! The stiff integrator as a co-simulation unit uses it: [`Stepper`] (crate `ode`'s
//! [`Rodas4`] with the options built from state scales, the step bound and the up-front
//! work bound of a call) and [`SolverRecord`], what a saved state keeps of it.

use ode::{
    Method, OdeSystem, Rodas4, SolverOptions, SolverStats, StepReport, MAX_STEPS_PER_CALL, N_MAX,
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

    /// The fewest internal steps an advance by `dt` needs under the step bound (0 when
    /// unbounded): above [`MAX_STEPS_PER_CALL`] the call would fail after all that work,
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
