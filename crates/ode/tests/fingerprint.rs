//! Bit fingerprint of the integrator: fixed problems run through every method, every
//! Jacobian source (the system's one-pass linearization, its `jacobian`, forward
//! differences), autonomous and not, with rejections, a non-finite region, a restart and
//! the failure paths, and every bit of what comes out (state, time, `h_next`, the report of
//! each call, the counters, the error values) folded into one hash per run.
//!
//! The expected values were recorded by running this file against the solver as it was
//! before its layering (commit 36da819, `crates/ode` moved unchanged from `src/solver`), not
//! against the code it checks: the layered core must reproduce the old one bit for bit for
//! the same options. A change that alters any result on purpose must re-record them and say
//! so. Deterministic: no timing, no threads.
#![allow(clippy::needless_range_loop)]

use ode::{Matrix, Method, OdeSystem, Rodas4, SolverError, SolverOptions, N_MAX};

mod common;
use common::{ProtheroRobinson, StiffLinear};

/// FNV-1a over 64-bit words.
use test_support::fingerprint::Fnv;

/// Van der Pol, stiff (`mu = 1e3`), with its exact linearization in one pass and its
/// Jacobian: the valve's way of offering both.
struct VanDerPol {
    mu: f64,
}
impl OdeSystem for VanDerPol {
    fn dim(&self) -> usize {
        2
    }
    fn rhs(&self, _t: f64, x: &[f64], d: &mut [f64]) {
        d[0] = x[1];
        d[1] = self.mu * ((1.0 - x[0] * x[0]) * x[1] - x[0]);
    }
    fn is_autonomous(&self) -> bool {
        true
    }
    fn jacobian(&self, _t: f64, x: &[f64], j: &mut Matrix) -> bool {
        j[0][0] = 0.0;
        j[0][1] = 1.0;
        j[1][0] = self.mu * (-2.0 * x[0] * x[1] - 1.0);
        j[1][1] = self.mu * (1.0 - x[0] * x[0]);
        true
    }
    fn linearization(
        &self,
        t: f64,
        x: &[f64],
        d: &mut [f64],
        j: &mut Matrix,
        f_t: &mut [f64],
    ) -> bool {
        self.rhs(t, x, d);
        self.jacobian(t, x, j);
        f_t[0] = 0.0;
        f_t[1] = 0.0;
        true
    }
}

/// Robertson's kinetics with its Jacobian only (no one-pass linearization).
struct Robertson;
impl OdeSystem for Robertson {
    fn dim(&self) -> usize {
        3
    }
    fn rhs(&self, _t: f64, y: &[f64], d: &mut [f64]) {
        d[0] = -0.04 * y[0] + 1e4 * y[1] * y[2];
        d[2] = 3e7 * y[1] * y[1];
        d[1] = -d[0] - d[2];
    }
    fn jacobian(&self, _t: f64, y: &[f64], j: &mut Matrix) -> bool {
        j[0][0] = -0.04;
        j[0][1] = 1e4 * y[2];
        j[0][2] = 1e4 * y[1];
        j[2][0] = 0.0;
        j[2][1] = 6e7 * y[1];
        j[2][2] = 0.0;
        for c in 0..3 {
            j[1][c] = -j[0][c] - j[2][c];
        }
        true
    }
}

/// A forced, non-autonomous nonlinear pair whose right-hand side is NaN where `x0 < -0.5`
/// (outside its domain) and has a kink at `x1 = 0`: rejections by non-finite stages and by
/// the error test, differences for both `df/dx` and `df/dt`.
struct Kinked;
impl OdeSystem for Kinked {
    fn dim(&self) -> usize {
        2
    }
    fn rhs(&self, t: f64, x: &[f64], d: &mut [f64]) {
        let root = (x[0] + 0.5).sqrt(); // NaN below -0.5
        d[0] = -200.0 * (x[0] - (3.0 * t).sin()) * root + x[1];
        d[1] =
            -3000.0 * x[1].max(0.0) - 30.0 * x[1].min(0.0) - 50.0 * x[0] + 20.0 * (7.0 * t).cos();
    }
}

fn opts(method: Method, rtol: f64, atol: f64) -> SolverOptions {
    SolverOptions {
        rtol,
        atol: [atol; N_MAX],
        method,
        ..SolverOptions::default()
    }
}

fn fold_err(h: &mut Fnv, e: &SolverError) {
    match *e {
        SolverError::StepTooSmall { t, h: hh } => {
            h.push(1);
            h.f(t);
            h.f(hh)
        }
        SolverError::TooManySteps { t, steps } => {
            h.push(2);
            h.f(t);
            h.push(steps)
        }
        SolverError::NonFinite { t } => {
            h.push(3);
            h.f(t)
        }
        SolverError::Singular { t } => {
            h.push(4);
            h.f(t)
        }
        SolverError::InvalidArgument { .. } => h.push(5),
        // The work bounds added after the recording: none of these runs reaches them.
        other => panic!("{other}"),
    }
}

/// `calls` co-simulation steps of `dt` from `x0`, a restart with a tighter `h_max` half-way,
/// then one fixed step; returns the hash and the final state, time and counters.
fn run<S: OdeSystem>(sys: &S, o: SolverOptions, x0: &[f64], dt: f64, calls: usize) -> Outcome {
    let n = sys.dim();
    let mut s = Rodas4::new(o);
    let mut x = [0.0; N_MAX];
    x[..n].copy_from_slice(x0);
    let mut t = 0.0;
    let mut h = Fnv::default();
    for k in 1..=calls {
        if k == calls / 2 {
            let mut o2 = o;
            o2.h_max = dt / 3.0;
            s.set_options(o2);
            s.restart();
        }
        match s.advance(sys, &mut t, &mut x[..n], k as f64 * dt) {
            Ok(r) => {
                h.f(r.t);
                h.f(r.h_min_used);
                h.f(r.h_max_used);
                let w = r.work;
                for c in [w.steps, w.rejected, w.rhs_evals, w.jac_evals, w.lu_decomps] {
                    h.push(c);
                }
            }
            Err(e) => {
                fold_err(&mut h, &e);
                h.f(t);
                for v in &x[..n] {
                    h.f(*v);
                }
                break;
            }
        }
        h.f(t);
        h.f(s.h_next());
        for v in &x[..n] {
            h.f(*v);
        }
    }
    let mut y4 = [0.0; N_MAX];
    let mut y3 = [0.0; N_MAX];
    match s.fixed_step(sys, t, &x[..n], dt, &mut y4, &mut y3) {
        Ok(()) => {
            for i in 0..n {
                h.f(y4[i]);
                h.f(y3[i]);
            }
        }
        Err(e) => fold_err(&mut h, &e),
    }
    let st = s.stats();
    (
        h.0,
        x[..n].to_vec(),
        t,
        [
            st.steps,
            st.rejected,
            st.rhs_evals,
            st.jac_evals,
            st.lu_decomps,
        ],
    )
}

/// Every run of the fingerprint: a name and its result.
/// What a run leaves: the hash of every call, the final state, time and counters.
type Outcome = (u64, Vec<f64>, f64, [u64; 5]);
/// A recorded run: name, hash, final state bits, final time bits, counters.
type Recorded = (&'static str, u64, &'static [u64], u64, [u64; 5]);

fn all_runs() -> Vec<(String, Outcome)> {
    let mut out = Vec::new();
    let methods = [Method::Rodas4, Method::Ros34Pw2, Method::Rodas4Classic];
    for m in methods {
        let sl = StiffLinear::new();
        let x0 = [1.0, 2.0, -1.0, 0.5, 3.0, -2.0];
        out.push((
            format!("stiff-linear {m:?}"),
            run(&sl, opts(m, 1e-6, 1e-9), &x0, 0.013, 100),
        ));
        out.push((
            format!("prothero-robinson {m:?}"),
            run(
                &ProtheroRobinson { l: 1e4 },
                opts(m, 1e-5, 1e-8),
                &[1.0],
                0.07,
                50,
            ),
        ));
        out.push((
            format!("van-der-pol {m:?}"),
            run(
                &VanDerPol { mu: 1e3 },
                opts(m, 1e-6, 1e-8),
                &[2.0, 0.0],
                0.05,
                60,
            ),
        ));
        out.push((
            format!("robertson {m:?}"),
            run(&Robertson, opts(m, 1e-5, 1e-10), &[1.0, 0.0, 0.0], 0.4, 40),
        ));
        out.push((
            format!("kinked {m:?}"),
            run(&Kinked, opts(m, 1e-7, 1e-9), &[0.2, 0.1], 0.01, 120),
        ));
        // The failure paths: a work bound that one call exceeds, and a step floor that the
        // transient needs to go below.
        let mut few = opts(m, 1e-10, 1e-12);
        few.max_steps = 7;
        out.push((
            format!("too-many-steps {m:?}"),
            run(&VanDerPol { mu: 1e3 }, few, &[2.0, 0.0], 0.5, 3),
        ));
        let mut floor = opts(m, 1e-8, 1e-12);
        floor.h_min = 1e-4;
        out.push((
            format!("step-too-small {m:?}"),
            run(&StiffLinear::new(), floor, &x0, 0.1, 3),
        ));
    }
    out
}

/// Recorded from commit 36da819 (see the module doc): name, hash, final state bits, final
/// time bits, counters (steps, rejected, rhs, Jacobians, LUs).
const RECORDED: &[Recorded] = &[
    (
        "stiff-linear Rodas4",
        0x0e5b7dd190c9c0b7,
        &[
            0x3fe1a8e24af60ff1,
            0x3fbf63181e8c5304,
            0xbfc78d10a1657215,
            0xbfaf66c0d6f1c609,
            0x3faf66c0d6e4a02f,
            0xbfbf66c0d6e6ae41,
        ],
        0x3ff4cccccccccccd,
        [364, 3, 4396, 365, 368],
    ),
    (
        "prothero-robinson Rodas4",
        0x3efcc3fcf12bbb88,
        &[0x3fe4c6623949bb57],
        0x400c000000000001,
        [122, 0, 985, 123, 123],
    ),
    (
        "van-der-pol Rodas4",
        0x557280a421e00768,
        &[0xbff9e223d43fe013, 0x3feffcb122b5431e],
        0x4008000000000000,
        [1150, 23, 7022, 1151, 1174],
    ),
    (
        "robertson Rodas4",
        0xef765ca1799b7425,
        &[0x3fe9ac3dee98d198, 0x3eec42d3ed9ae076, 0x3fc94e973a4d030f],
        0x4030000000000000,
        [143, 1, 1014, 144, 145],
    ),
    (
        "kinked Rodas4",
        0xfa9cb609d3c73830,
        &[0xbfd9da6d803284d9, 0x3f6acb326ef36264],
        0x3ff3333333333333,
        [780, 16, 7110, 781, 797],
    ),
    (
        "too-many-steps Rodas4",
        0x22144e6a5aa4d00e,
        &[0x3fffffffe6dce016, 0xbf93a08856bf6b48],
        0x3ee4648875ee84bf,
        [6, 1, 49, 8, 8],
    ),
    (
        "step-too-small Rodas4",
        0x6e97a7e2359cf688,
        &[
            0x3ff0000000000000,
            0x4000000000000000,
            0xbff0000000000000,
            0x3fe0000000000000,
            0x4008000000000000,
            0xc000000000000000,
        ],
        0x0000000000000000,
        [0, 0, 20, 2, 1],
    ),
    (
        "stiff-linear Ros34Pw2",
        0x13539e5dddc366d7,
        &[
            0x3fe1a8e2455aa269,
            0x3fbf6318180b499e,
            0xbfc78d109805f553,
            0xbfaf66c0cab2a2a6,
            0x3faf66c0cab2a0c5,
            0xbfbf66c0cab2a0a3,
        ],
        0x3ff4cccccccccccd,
        [634, 6, 3186, 104, 641],
    ),
    (
        "prothero-robinson Ros34Pw2",
        0x328c74a6fcf85caf,
        &[0x3fe4c66241842234],
        0x400c000000000001,
        [122, 0, 595, 51, 123],
    ),
    (
        "van-der-pol Ros34Pw2",
        0x7de0ba5bbf340ae9,
        &[0xbff9e227781f58c0, 0x3feffca75f694308],
        0x4008000000000000,
        [3054, 347, 13577, 376, 3402],
    ),
    (
        "robertson Ros34Pw2",
        0x5978e2c9b0adae56,
        &[0x3fe9ac3dd6900bb3, 0x3eec42d35d0a10e6, 0x3fc94e979a725d11],
        0x4030000000000000,
        [214, 3, 913, 42, 218],
    ),
    (
        "kinked Ros34Pw2",
        0xd90f0960ff16aa6c,
        &[0xbfd9da6d62706541, 0x3f6acb32434a015b],
        0x3ff3333333333333,
        [1798, 20, 7672, 134, 1819],
    ),
    (
        "too-many-steps Ros34Pw2",
        0x8905af7c9279e0a6,
        &[0x3ffffffffff186f7, 0xbf4e0fdaf9acf01b],
        0x3e9ecdfbb30b6230,
        [4, 3, 31, 2, 8],
    ),
    (
        "step-too-small Ros34Pw2",
        0xa14782c9e89b220b,
        &[
            0x3ff0000000000000,
            0x4000000000000000,
            0xbff0000000000000,
            0x3fe0000000000000,
            0x4008000000000000,
            0xc000000000000000,
        ],
        0x0000000000000000,
        [0, 0, 18, 2, 1],
    ),
    (
        "stiff-linear Rodas4Classic",
        0xe83024714e44a6d2,
        &[
            0x3fe1a8e249c79bdc,
            0x3fbf63181b2b86b1,
            0xbfc78d10a0e5e7fb,
            0xbfaf66c0d738043e,
            0x3faf66c0d6ddae4a,
            0xbfbf66c0d6d82cee,
        ],
        0x3ff4cccccccccccd,
        [311, 4, 3765, 312, 316],
    ),
    (
        "prothero-robinson Rodas4Classic",
        0x773b733b7d2e30c5,
        &[0x3fe4c662361f22fb],
        0x400c000000000001,
        [103, 0, 833, 104, 104],
    ),
    (
        "van-der-pol Rodas4Classic",
        0x4dc8070fc0ea9c23,
        &[0xbff9e223cde4eee1, 0x3feffcb15975f8ed],
        0x4008000000000000,
        [1055, 30, 6487, 1056, 1086],
    ),
    (
        "robertson Rodas4Classic",
        0x771c86fd86421cb0,
        &[0x3fe9ac3ded5b161a, 0x3eec42d3e8807206, 0x3fc94e973f440571],
        0x4030000000000000,
        [114, 1, 811, 115, 116],
    ),
    (
        "kinked Rodas4Classic",
        0x7a6c7cb0314f90f3,
        &[0xbfd9da6d8033b97f, 0x3f6acb326e271e72],
        0x3ff3333333333333,
        [741, 20, 6779, 742, 762],
    ),
    (
        "too-many-steps Rodas4Classic",
        0x06be9a8cd6ca39df,
        &[0x3fffffffe6dcd8e6, 0xbf93a08b1d789c1a],
        0x3ee4648b63418d2e,
        [6, 1, 49, 8, 8],
    ),
    (
        "step-too-small Rodas4Classic",
        0x030ffac56e564234,
        &[
            0x3ff0000000000000,
            0x4000000000000000,
            0xbff0000000000000,
            0x3fe0000000000000,
            0x4008000000000000,
            0xc000000000000000,
        ],
        0x0000000000000000,
        [0, 0, 20, 2, 1],
    ),
];

#[test]
fn layered_solver_reproduces_the_recorded_results_bit_for_bit() {
    let runs = all_runs();
    let mut table = String::new();
    for (name, (hash, x, t, c)) in &runs {
        let xs: Vec<String> = x.iter().map(|v| format!("{:#018x}", v.to_bits())).collect();
        table += &format!(
            "    (\"{name}\", {hash:#018x}, &[{}], {:#018x}, {c:?}),\n",
            xs.join(", "),
            t.to_bits()
        );
    }
    if let Ok(path) = std::env::var("ODE_FINGERPRINT_OUT") {
        std::fs::write(path, &table).unwrap();
    }
    eprintln!("{table}");
    assert_eq!(runs.len(), RECORDED.len(), "number of runs");
    for ((name, (hash, x, t, c)), want) in runs.iter().zip(RECORDED) {
        assert_eq!(name.as_str(), want.0);
        let xb: Vec<u64> = x.iter().map(|v| v.to_bits()).collect();
        assert_eq!(*c, want.4, "{name}: counters");
        assert_eq!(xb.as_slice(), want.2, "{name}: final state");
        assert_eq!(t.to_bits(), want.3, "{name}: final time");
        assert_eq!(*hash, want.1, "{name}: hash of every call");
    }
}
