//! The analytic Jacobian (`Assembly::jacobian`, assembled from the elements' partial
//! derivatives and the implicit-function-theorem sensitivities of P_E) against central
//! differences of the right-hand side (`Assembly::evaluate` + `derivatives`, the path the
//! integrator's finite-difference Jacobian takes) at many random states and inputs, in the
//! base model, the full flapper model, and with every extension on in both drive modes; and
//! its `df/dt` for moving inputs against differences along the extrapolated inputs; and the
//! outputs' input feed-through (`Assembly::output_derivative`, fmi2GetDirectionalDerivative)
//! against differences in each input, in every port mode (with port_mode = 2 through the
//! four-port solve's implicit-function-theorem rates); and with every port a TLM port
//! (`port_mode = 2`) the state Jacobian through the four-port solve, also at the inlet
//! orifice's largest declared diameter.
//!
//! An entry whose left and right differences disagree has a kink of the model inside the
//! stencil (a contact starting, a saturation, a closing land): there the derivative is
//! one-sided and the entry is not compared; the test requires such entries to be rare.

use servovalve::params::Parameters;
use servovalve::solver::{Matrix, N_MAX};
use servovalve::valve::equations::Assembly;
use servovalve::valve::{Inputs, Servovalve};

use test_support::diff::central_all;
/// A small deterministic generator (same draws on every run).
use test_support::rng::Lcg;

fn rhs(asm: &Assembly, u: &Inputs, x: &[f64]) -> Vec<f64> {
    let mut d = vec![0.0; asm.layout.n];
    let e = asm.evaluate(u, x);
    asm.derivatives(&e, &mut d);
    d
}

/// A random state in and around the operating envelope (contacts and cavitation included).
fn random_state(asm: &Assembly, g: &mut Lcg) -> Vec<f64> {
    let p = &asm.p;
    let l = &asm.layout;
    let mut x = vec![0.0; l.n];
    x[0] = g.uniform(0.5e5, 200e5);
    x[1] = g.uniform(0.5e5, 200e5);
    // Flapper at the nozzle axis within 1.1 gaps (a few percent of draws in contact).
    let lever = asm.d.l_fe;
    x[2] = g.uniform(-1.1, 1.1) * p.x_f0 / lever;
    x[3] = g.uniform(-2.0, 2.0);
    x[4] = g.uniform(-1.05, 1.05) * p.x_s_stop;
    x[5] = g.uniform(-0.2, 0.2);
    x[6] = g.uniform(-2e-7, 2e-7);
    if let Some(k) = l.x_fg {
        x[k] = g.uniform(-0.2, 0.2) * p.x_f0;
        x[k + 1] = g.uniform(-0.05, 0.05);
    }
    for k in [l.coil, l.hysteresis].into_iter().flatten() {
        x[k] = g.uniform(-0.09, 0.09);
    }
    if let Some(k) = l.eddy {
        x[k] = g.uniform(-0.08, 0.08);
    }
    if let Some(k) = l.delay {
        x[k] = g.uniform(-0.09, 0.09);
        x[k + 1] = g.uniform(-0.02, 0.02);
    }
    if let Some(k) = l.sensor {
        x[k] = g.uniform(-1.0, 1.0) * p.x_s_max;
        x[k + 1] = g.uniform(-0.2, 0.2);
    }
    x
}

fn random_inputs(g: &mut Lcg) -> (Inputs, Inputs) {
    let p_s = g.uniform(50e5, 300e5);
    let p_t = g.uniform(1e5, 5e5);
    let u = Inputs {
        u_cmd: g.uniform(-10.0, 10.0),
        i_in: g.uniform(-0.09, 0.09),
        p_S: p_s,
        p_T: p_t,
        p_A: g.uniform(p_t, p_s),
        p_B: g.uniform(p_t, p_s),
        ..Inputs::default()
    };
    let du = Inputs {
        u_cmd: g.uniform(-1e4, 1e4),
        i_in: g.uniform(-100.0, 100.0),
        p_S: g.uniform(-1e9, 1e9),
        p_T: g.uniform(-1e8, 1e8),
        p_A: g.uniform(-1e9, 1e9),
        p_B: g.uniform(-1e9, 1e9),
        ..Inputs::ZERO
    };
    (u, du)
}

/// TLM port inputs (waves between tank and supply, impedances of hoses from 4 to 20 mm
/// bore) and their rates, drawn after [`random_inputs`] for the TLM checks only.
fn random_tlm(g: &mut Lcg, u: &mut Inputs, du: &mut Inputs) {
    u.c_A = g.uniform(u.p_T, u.p_S);
    u.c_B = g.uniform(u.p_T, u.p_S);
    u.Zc_A = 10f64.powf(g.uniform(9.0, 11.0));
    u.Zc_B = 10f64.powf(g.uniform(9.0, 11.0));
    du.c_A = g.uniform(-1e9, 1e9);
    du.c_B = g.uniform(-1e9, 1e9);
    du.Zc_A = g.uniform(-1e12, 1e12);
    du.Zc_B = g.uniform(-1e12, 1e12);
}

/// TLM supply and tank lines (`port_mode = 2`): the supply wave from 100 to 300 bar, the
/// tank wave from 1 to 5 bar, impedances as in [`random_tlm`], and their rates.
fn random_tlm_supply(g: &mut Lcg, u: &mut Inputs, du: &mut Inputs) {
    u.c_S = g.uniform(100e5, 300e5);
    u.c_T = g.uniform(1e5, 5e5);
    u.Zc_S = 10f64.powf(g.uniform(9.0, 11.0));
    u.Zc_T = 10f64.powf(g.uniform(9.0, 11.0));
    du.c_S = g.uniform(-1e9, 1e9);
    du.c_T = g.uniform(-1e8, 1e8);
    du.Zc_S = g.uniform(-1e12, 1e12);
    du.Zc_T = g.uniform(-1e12, 1e12);
}

/// Compares the analytic Jacobian with central differences at `states` random points;
/// returns (entries compared, entries skipped at kinks).
fn check(p: Parameters, states: usize, seed: u64) -> (usize, usize) {
    let v = Servovalve::new(p).unwrap();
    let asm = *v.assembly();
    let n = asm.layout.n;
    let scales = asm.layout.scales();
    let mut g = Lcg(seed);
    let (mut compared, mut skipped) = (0, 0);
    for s in 0..states {
        let x = random_state(&asm, &mut g);
        let (mut u, mut du) = random_inputs(&mut g);
        if p.port_mode == 1 {
            random_tlm(&mut g, &mut u, &mut du);
        }
        if p.port_mode == 2 {
            random_tlm(&mut g, &mut u, &mut du);
            random_tlm_supply(&mut g, &mut u, &mut du);
        }
        let mut jac: Matrix = [[0.0; N_MAX]; N_MAX];
        let mut f_t = [0.0; N_MAX];
        let e = asm.jacobian(&u, &du, &x, &mut jac, &mut f_t);
        // The evaluation returned is the one the right-hand side uses.
        assert_eq!(e, asm.evaluate(&u, &x));
        // The solver's row-major form (jacobian_rows) carries the same bits.
        let mut rows = vec![f64::NAN; n * n];
        let mut f_t_rows = vec![f64::NAN; n];
        assert_eq!(e, asm.jacobian_rows(&u, &du, &x, &mut rows, &mut f_t_rows));
        for i in 0..n {
            for j in 0..n {
                assert_eq!(rows[i * n + j].to_bits(), jac[i][j].to_bits(), "({i}, {j})");
            }
            assert_eq!(f_t_rows[i].to_bits(), f_t[i].to_bits(), "f_t[{i}]");
        }
        // Finite-difference columns; each row's entries are compared in units of that
        // row's largest scaled entry, so that a column that barely matters is not held to
        // a relative tolerance its own differences cannot meet.
        let mut fd = vec![vec![0.0; n + 1]; n];
        let mut kink = vec![vec![false; n + 1]; n];
        for j in 0..=n {
            let (step, plus, minus) = if j < n {
                let hj = 1e-6 * x[j].abs().max(scales[j]);
                let mut xp = x.clone();
                let mut xm = x.clone();
                xp[j] += hj;
                xm[j] -= hj;
                (hj, rhs(&asm, &u, &xp), rhs(&asm, &u, &xm))
            } else {
                let dt = 1e-9;
                (
                    dt,
                    rhs(&asm, &u.extrapolated(&du, dt), &x),
                    rhs(&asm, &u.extrapolated(&du, -dt), &x),
                )
            };
            let f0 = rhs(&asm, &u, &x);
            for (i, c) in central_all(&plus, &f0, &minus, step)
                .into_iter()
                .enumerate()
            {
                fd[i][j] = c.derivative;
                kink[i][j] = c.kink;
            }
        }
        for i in 0..n {
            let col_scale = |j: usize| {
                if j < n {
                    x[j].abs().max(scales[j])
                } else {
                    1.0
                }
            };
            let analytic = |j: usize| if j < n { jac[i][j] } else { f_t[i] };
            let row_size = (0..=n)
                .map(|j| fd[i][j].abs().max(analytic(j).abs()) * col_scale(j))
                .fold(0.0, f64::max);
            for j in 0..=n {
                if kink[i][j] {
                    skipped += 1;
                    continue;
                }
                compared += 1;
                let diff = (analytic(j) - fd[i][j]).abs() * col_scale(j);
                assert!(
                    diff <= 2e-5 * row_size + 1e-300,
                    "state {s}: d f_{i} / d {} analytic {:e}, differences {:e} (row size {row_size:e})\nx = {x:?}\nu = {u:?}\ndu = {du:?}",
                    if j < n { format!("x_{j}") } else { "t".into() },
                    analytic(j),
                    fd[i][j]
                );
            }
        }
    }
    (compared, skipped)
}

fn all_extensions(drive_mode: i32) -> Parameters {
    Parameters {
        drive_mode,
        m_f: 1e-4,
        L_c: 0.05,
        tau_m: 2e-4,
        w_h: 4e-3,
        tau_d: 1e-4,
        f_sensor: 1500.0,
        F_c: 2.0,
        air_fraction: 0.01,
        ..Default::default()
    }
}

fn assert_rarely_skipped((compared, skipped): (usize, usize)) {
    eprintln!("compared {compared}, skipped {skipped}");
    assert!(compared > 0);
    assert!(
        (skipped as f64) < 0.03 * (compared + skipped) as f64,
        "{skipped} of {} entries at kinks",
        compared + skipped
    );
}

#[test]
fn base_model_jacobian_matches_differences() {
    assert_rarely_skipped(check(Parameters::default(), 150, 1));
    let p = Parameters {
        drive_mode: 1,
        ..Default::default()
    };
    assert_rarely_skipped(check(p, 50, 2));
}

#[test]
fn full_flapper_model_jacobian_matches_differences() {
    let p = Parameters {
        m_f: 1e-4,
        ..Default::default()
    };
    assert_rarely_skipped(check(p, 100, 3));
}

#[test]
fn jacobian_with_every_extension_on_matches_differences() {
    assert_rarely_skipped(check(all_extensions(0), 150, 4));
    assert_rarely_skipped(check(all_extensions(1), 100, 5));
}

#[test]
fn jacobian_with_tlm_load_ports_matches_differences() {
    let p = Parameters {
        port_mode: 1,
        ..Parameters::default()
    };
    assert_rarely_skipped(check(p, 150, 6));
    let mut q = all_extensions(1);
    q.port_mode = 1;
    assert_rarely_skipped(check(q, 50, 7));
}

/// With every port a TLM port (`port_mode = 2`) the port pressures are the four-port
/// solve's root, a function of the state: its Jacobian comes from the implicit function
/// theorem through that solve. The differences go through the solve itself, whose Newton
/// iteration stops at corrections of 8 eps of the largest wave (about 5e-8 Pa); the
/// state steps of 1e-6 of each state's scale move the port pressures by far more than that
/// (a pilot-pressure step is 5 Pa or more), so the 2e-5 tolerance of the other modes holds.
/// The inlet orifice at the default diameter, at 3.8 mm and at its declared maximum of
/// 5 mm (the inlets then dominate the pilot stage: the case of audit finding F2).
#[test]
fn jacobian_with_all_ports_tlm_matches_differences() {
    for (d_in, seed) in [(None, 8), (Some(3.8e-3), 9), (Some(5e-3), 10)] {
        let mut p = Parameters {
            port_mode: 2,
            ..Parameters::default()
        };
        if let Some(d) = d_in {
            p.d_in = d;
        }
        assert_rarely_skipped(check(p, 120, seed));
    }
    let mut q = all_extensions(1);
    q.port_mode = 2;
    q.d_in = 5e-3;
    assert_rarely_skipped(check(q, 60, 11));
    let mut r = all_extensions(0);
    r.port_mode = 2;
    assert_rarely_skipped(check(r, 60, 12));
}

/// The outputs' input feed-through (`Assembly::output_derivative`, the same tangent pass
/// with the input direction in the time slot) against central differences of
/// `Assembly::evaluate` in each input, at `states` random points; returns (entries
/// compared, entries skipped at kinks).
fn check_outputs(p: Parameters, states: usize, seed: u64) -> (usize, usize) {
    let v = Servovalve::new(p).unwrap();
    let asm = *v.assembly();
    let mut g = Lcg(seed);
    let (mut compared, mut skipped) = (0, 0);
    let names = [
        "q_A", "q_B", "q_S", "q_T", "p_E", "i_tm", "F_flow", "p_A_tlm", "p_B_tlm", "p_S_tlm",
        "p_T_tlm",
    ];
    const M: usize = 11;
    let values = |u: &Inputs, x: &[f64]| {
        let e = asm.evaluate(u, x);
        [
            e.q_A, e.q_B, e.q_S, e.q_T, e.p_E, e.i_tm, e.F_flow, e.p_A, e.p_B, e.p_S, e.p_T,
        ]
    };
    for s in 0..states {
        let x = random_state(&asm, &mut g);
        let (mut u, mut du) = random_inputs(&mut g);
        random_tlm(&mut g, &mut u, &mut du);
        // Supply and tank lines (used with port_mode = 2).
        u.c_S = g.uniform(100e5, 300e5);
        u.c_T = g.uniform(1e5, 5e5);
        u.Zc_S = 10f64.powf(g.uniform(9.0, 11.0));
        u.Zc_T = 10f64.powf(g.uniform(9.0, 11.0));
        let y0 = values(&u, &x);
        let inputs: Vec<&str> = u.named().iter().map(|(n, _)| *n).collect();
        let mut an = vec![[0.0; M]; inputs.len()];
        let mut fd = vec![[0.0; M]; inputs.len()];
        let mut kink = vec![[false; M]; inputs.len()];
        let mut steps = vec![0.0; inputs.len()];
        for (k, name) in inputs.iter().enumerate() {
            let mut dir = Inputs::ZERO;
            dir.set(name, 1.0);
            let o = asm.output_derivative(&u, &dir, &x);
            an[k] = [
                o.q_A, o.q_B, o.q_S, o.q_T, o.p_E, o.i_tm, o.F_flow, o.p_A_tlm, o.p_B_tlm,
                o.p_S_tlm, o.p_T_tlm,
            ];
            let u0 = u.get(name).unwrap();
            // 1e-5 of the input: with port_mode = 2 the four-port solve stops at Newton
            // corrections of 8 eps of the largest wave (about 5e-8 Pa), which finer steps
            // would see as noise.
            let h = 1e-5 * u0.abs().max(1e-3);
            steps[k] = h;
            let at = |d: f64| {
                let mut w = u;
                w.set(name, u0 + d);
                values(&w, &x)
            };
            let (yp, ym) = (at(h), at(-h));
            for (i, c) in central_all(&yp, &y0, &ym, h).into_iter().enumerate() {
                fd[k][i] = c.derivative;
                kink[k][i] = c.kink;
            }
        }
        for i in 0..M {
            let row = (0..inputs.len())
                .map(|k| an[k][i].abs().max(fd[k][i].abs()) * steps[k])
                .fold(0.0, f64::max);
            for k in 0..inputs.len() {
                if kink[k][i] {
                    skipped += 1;
                    continue;
                }
                compared += 1;
                let diff = (an[k][i] - fd[k][i]).abs() * steps[k];
                assert!(
                    diff <= 2e-5 * row + 1e-300,
                    "state {s}: d{}/d{} analytic {:e}, differences {:e}\nx = {x:?}\nu = {u:?}",
                    names[i],
                    inputs[k],
                    an[k][i],
                    fd[k][i]
                );
            }
        }
    }
    (compared, skipped)
}

#[test]
fn output_feedthrough_matches_differences_in_every_port_mode() {
    for (port_mode, seed) in [(0, 21), (1, 22), (2, 23)] {
        let p = Parameters {
            port_mode,
            ..Parameters::default()
        };
        assert_rarely_skipped(check_outputs(p, 120, seed));
        let mut q = all_extensions(1);
        q.port_mode = port_mode;
        assert_rarely_skipped(check_outputs(q, 60, seed + 10));
        let mut r = all_extensions(0);
        r.port_mode = port_mode;
        assert_rarely_skipped(check_outputs(r, 60, seed + 20));
    }
}
