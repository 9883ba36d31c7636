//! The cylinder against oracles that do not come from its code: the closed-chamber law
//! integrated in closed form, the balance of volumes, the analytic hydraulic natural
//! frequency, the energy bound of an end-stop impact, and the exact solution of a volume
//! charged through a TLM impedance.

use cylinder::{Cylinder, Inputs, Parameters};

const BAR: f64 = 1e5;

fn cylinder(p: Parameters, u: Inputs) -> Cylinder {
    let mut c = Cylinder::new(p).unwrap();
    c.set_inputs(u).unwrap();
    c.initialize(0.0).unwrap();
    c
}

/// Bisection for the root of a function that changes sign on [a, b].
fn bisect(f: impl Fn(f64) -> f64, mut a: f64, mut b: f64) -> f64 {
    let fa = f(a);
    assert!(fa * f(b) < 0.0, "no sign change on [{a}, {b}]");
    for _ in 0..200 {
        let m = 0.5 * (a + b);
        if (f(m) > 0.0) == (fa > 0.0) {
            a = m;
        } else {
            b = m;
        }
    }
    0.5 * (a + b)
}

/// Closed chambers, unbalanced start, a load: the piston settles where the hydraulic force
/// equals the load, and each chamber's pressure there is the closed-form integral of the
/// chamber law `V dp = -beta dV` (constant bulk modulus): `p = p0 - beta ln(V / V0)`.
#[test]
fn closed_chambers_settle_in_static_equilibrium_with_the_load() {
    let p = Parameters {
        init_mode: 0,
        p_A0: 80.0 * BAR,
        p_B0: 40.0 * BAR,
        B_v: 5e4, // above critical damping, so the transient dies out quickly
        F_c: 0.0,
        rtol: 1e-8,
        ..Parameters::default()
    };
    let u = Inputs {
        F_L: 3000.0,
        ..Inputs::default()
    };
    let mut c = cylinder(p, u);
    let d = *c.derived();
    c.advance_to(0.3).unwrap();
    let y = c.outputs();
    assert!(y.v_p.abs() < 1e-9, "not at rest: v_p = {}", y.v_p);
    // The force balance of the brief: p_A A_A - p_B A_B = F_L.
    let f = y.p_A * d.A_A - y.p_B * d.A_B;
    assert!(
        (f - u.F_L).abs() < 1e-6 * u.F_L,
        "{f} N against F_L = {} N",
        u.F_L
    );
    // The position from the closed-form chamber law, by bisection.
    let v_a = |x: f64| p.V_A0 + d.A_A * x;
    let v_b = |x: f64| p.V_B0 + d.A_B * (p.L_s - x);
    let pa = |x: f64| p.p_A0 - p.beta * (v_a(x) / v_a(p.x_0)).ln();
    let pb = |x: f64| p.p_B0 - p.beta * (v_b(x) / v_b(p.x_0)).ln();
    let x_eq = bisect(|x| pa(x) * d.A_A - pb(x) * d.A_B - u.F_L, 0.0, p.L_s);
    assert!(
        (y.x_p - x_eq).abs() < 1e-9,
        "x_p = {} m, closed form {x_eq} m",
        y.x_p
    );
    assert!(
        (y.p_A - pa(x_eq)).abs() < 1e-6 * y.p_A,
        "p_A {} against {}",
        y.p_A,
        pa(x_eq)
    );
    assert!(
        (y.p_B - pb(x_eq)).abs() < 1e-6 * y.p_B,
        "p_B {} against {}",
        y.p_B,
        pb(x_eq)
    );
    // The piston really moved (the start was far from equilibrium).
    assert!((x_eq - p.x_0).abs() > 1e-4, "x_eq = {x_eq}");
}

/// Volume balance of each chamber over a run with varying port flows and both leakages:
/// what flowed in = growth of the chamber volume + what compression stored,
/// `int q_in - q_leak dt = dV + int V / beta dp`, summed from the sampled outputs.
#[test]
fn flows_balance_volume_change_and_compression_in_each_chamber() {
    let p = Parameters {
        C_int: 5e-13,
        C_ext: 2e-13,
        ..Parameters::default()
    };
    let mut c = cylinder(p, Inputs::default());
    let h = 1e-5;
    let n = 4000;
    let (mut in_a, mut in_b) = (0.0, 0.0);
    let (mut comp_a, mut comp_b) = (0.0, 0.0);
    let y0 = c.outputs();
    let mut prev = y0;
    let mut moved = 0.0_f64;
    for k in 0..n {
        let t = k as f64 * h;
        let mut u = c.inputs();
        // 3 l/min into A swinging sinusoidally, B drawn at a different rate and phase.
        u.q_A = 5e-5 * (2.0 * std::f64::consts::PI * 40.0 * t).sin();
        u.q_B = -3e-5 * (2.0 * std::f64::consts::PI * 25.0 * t + 0.5).sin();
        c.set_inputs(u).unwrap();
        c.advance_to(t + h).unwrap();
        let y = c.outputs();
        // Port flows are held over the step (exact); the leakage laws of the parameters'
        // definitions, from the sampled pressures, by the trapezoid rule.
        let q_int = |y: &cylinder::Outputs| p.C_int * (y.p_A - y.p_B);
        let q_ext = |y: &cylinder::Outputs| p.C_ext * (y.p_B - p.p_amb);
        assert_eq!((y.q_int, y.q_ext), (q_int(&y), q_ext(&y)));
        in_a += u.q_A * h - 0.5 * (q_int(&prev) + q_int(&y)) * h;
        in_b +=
            u.q_B * h + 0.5 * (q_int(&prev) + q_int(&y)) * h - 0.5 * (q_ext(&prev) + q_ext(&y)) * h;
        comp_a += 0.5 * (prev.V_A + y.V_A) / p.beta * (y.p_A - prev.p_A);
        comp_b += 0.5 * (prev.V_B + y.V_B) / p.beta * (y.p_B - prev.p_B);
        moved = moved.max((y.x_p - y0.x_p).abs());
        prev = y;
    }
    let y = c.outputs();
    let bal_a = y.V_A - y0.V_A + comp_a;
    let bal_b = y.V_B - y0.V_B + comp_b;
    // The swing of the chamber volumes, for the scale of the error.
    let scale = 5e-5 / (2.0 * std::f64::consts::PI * 40.0);
    assert!(
        (in_a - bal_a).abs() < 1e-4 * scale,
        "A: in {in_a:e}, balance {bal_a:e}"
    );
    assert!(
        (in_b - bal_b).abs() < 1e-4 * scale,
        "B: in {in_b:e}, balance {bal_b:e}"
    );
    // Not a trivial balance: the piston moved, the pressures changed, the seals leaked.
    assert!(moved > 5e-5, "moved {moved} m");
    assert!(
        comp_a.abs() > 1e-3 * scale && comp_b.abs() > 1e-3 * scale,
        "{comp_a:e} {comp_b:e}"
    );
    assert!(
        y.q_int.abs() > 1e-7 && y.q_ext.abs() > 1e-7,
        "{} {}",
        y.q_int,
        y.q_ext
    );
}

/// Period of the oscillation of v_p, from its zero crossings (linear interpolation).
fn measured_frequency(c: &mut Cylinder, t_end: f64, h: f64) -> f64 {
    let mut crossings = vec![];
    let (mut t, mut v) = (0.0, c.outputs().v_p);
    while t < t_end - 1e-12 {
        let t1 = t + h;
        c.advance_to(t1).unwrap();
        let v1 = c.outputs().v_p;
        if v <= 0.0 && v1 > 0.0 {
            crossings.push(t + h * (-v) / (v1 - v));
        }
        (t, v) = (t1, v1);
    }
    assert!(crossings.len() >= 6, "{} crossings", crossings.len());
    let periods = (crossings.len() - 1) as f64;
    periods / (crossings.last().unwrap() - crossings[0])
}

/// A small load step on the balanced piston with both ports blocked, no friction and no
/// leakage: the piston oscillates at `sqrt(beta (A_A^2 / V_A + A_B^2 / V_B) / m) / 2 pi`;
/// with one port held at constant pressure (a TLM port with a tiny impedance) only the
/// other chamber is a spring: `sqrt(beta A^2 / (V m)) / 2 pi`.
#[test]
fn the_hydraulic_natural_frequency_is_the_analytic_one_for_each_chamber_and_both() {
    let base = Parameters {
        B_v: 0.0,
        F_c: 0.0,
        rtol: 1e-9,
        ..Parameters::default()
    };
    let d = cylinder::params::check(&base).unwrap();
    let v_a = base.V_A0 + d.A_A * base.x_0;
    let v_b = base.V_B0 + d.A_B * (base.L_s - base.x_0);
    let omega = |k: f64| (k / base.m).sqrt() / (2.0 * std::f64::consts::PI);
    let k_a = base.beta * d.A_A * d.A_A / v_a;
    let k_b = base.beta * d.A_B * d.A_B / v_b;
    // (port mode, c and Zc of the held port, expected frequency)
    let p_b0 = base.p_A0 * d.A_A / d.A_B;
    let cases = [
        ("both blocked", 0, omega(k_a + k_b)),
        ("B held", 1, omega(k_a)),
        ("A held", 2, omega(k_b)),
    ];
    for (what, held, expected) in cases {
        let mut p = base;
        let mut u = Inputs::default();
        if held > 0 {
            p.port_mode = 1;
            // The held port: wave = its initial pressure, tiny impedance (time constant
            // V Zc / beta ~ 1e-7 s); the other port: a huge impedance (blocked).
            u.c_A = base.p_A0;
            u.c_B = p_b0;
            u.Zc_A = if held == 2 { 1e6 } else { 1e16 };
            u.Zc_B = if held == 1 { 1e6 } else { 1e16 };
        }
        let mut c = cylinder(p, u);
        assert!(
            (c.derived().f_h0 / omega(k_a + k_b) - 1.0).abs() < 1e-12,
            "f_h0"
        );
        u.F_L = 50.0;
        c.set_inputs(u).unwrap();
        let f = measured_frequency(&mut c, 12.0 / expected, 1e-5);
        // Measured: 2e-6 with both blocked, 2e-5 with a held port (its impedance's effect).
        assert!(
            (f / expected - 1.0).abs() < 1e-4,
            "{what}: {f} Hz, analytic {expected} Hz"
        );
    }
}

/// Driven into the B-side end stop by constant pressures (TLM ports): the piston comes to
/// rest pressed in by (force / contact stiffness), reports the contact, and never goes
/// deeper than an undamped spring would take the impact energy.
#[test]
fn the_piston_rests_on_the_end_stops_and_stays_within_the_impact_energy_bound() {
    for extend in [true, false] {
        let p = Parameters {
            port_mode: 1,
            init_mode: 0,
            x_0: if extend { 0.19 } else { 0.01 },
            p_A0: 10.0 * BAR,
            p_B0: 10.0 * BAR,
            B_v: 1e4,
            ..Parameters::default()
        };
        let (c_a, c_b) = if extend {
            (100.0 * BAR, 5.0 * BAR)
        } else {
            (5.0 * BAR, 100.0 * BAR)
        };
        let u = Inputs {
            c_A: c_a,
            c_B: c_b,
            // Small enough that the chambers reach the wave pressures within the run (the
            // largest time constant Zc V / beta is 7 ms).
            Zc_A: 3e7,
            Zc_B: 3e7,
            F_L: 0.0,
            ..Inputs::default()
        };
        let mut c = cylinder(p, u);
        let d = *c.derived();
        let (mut v_max, mut depth_max) = (0.0_f64, 0.0_f64);
        let mut t = 0.0;
        while t < 0.2 {
            t += 1e-4;
            c.advance_to(t).unwrap();
            let y = c.outputs();
            assert!(c.non_physical().is_none(), "{:?}", c.non_physical());
            v_max = v_max.max(y.v_p.abs());
            depth_max = depth_max.max(if extend { y.x_p - p.L_s } else { -y.x_p });
        }
        let y = c.outputs();
        assert!(y.end_stop && y.v_p.abs() < 1e-9, "{y:?}");
        // At rest no flow: the chambers are at the wave pressures; the stop carries the net force.
        let f_net = (c_a * d.A_A - c_b * d.A_B).abs();
        let depth = if extend { y.x_p - p.L_s } else { -y.x_p };
        assert!(
            (depth - f_net / p.K_stop).abs() < 1e-6 * depth,
            "{depth} against {}",
            f_net / p.K_stop
        );
        // Energy bound of the impact: 1/2 K d^2 <= 1/2 m v^2 + F d (damping only lowers it).
        let bound = (f_net + (f_net * f_net + p.K_stop * p.m * v_max * v_max).sqrt()) / p.K_stop;
        assert!(depth_max <= bound, "{depth_max} deeper than {bound}");
        assert!(v_max > 0.1, "the piston did not travel fast: {v_max} m/s");
    }
}

/// A chamber behind a locked piston (a very heavy mass, balanced load), charged through a
/// TLM port with constant c and Zc: `p(t) = c + (p0 - c) exp(-t / tau)`, `tau = Zc V / beta`,
/// and the port relation `p = c + Zc q` holds at every output.
#[test]
fn a_volume_charged_through_a_tlm_impedance_follows_the_exact_exponential() {
    let (c_a, zc, p0) = (100.0 * BAR, 1e12, 50.0 * BAR);
    let p = Parameters {
        port_mode: 1,
        init_mode: 0,
        x_0: 1e-3,
        V_A0: 1e-6, // 1 cm3 of dead volume, 2.3 cm3 in all
        m: 1e9,
        B_v: 0.0,
        F_c: 0.0,
        p_A0: p0,
        p_B0: 30.0 * BAR,
        rtol: 1e-9,
        ..Parameters::default()
    };
    let d = cylinder::params::check(&p).unwrap();
    let u = Inputs {
        c_A: c_a,
        Zc_A: zc,
        c_B: p.p_B0,
        Zc_B: 1e16,
        // Balances the mean chamber-A pressure, so the heavy piston hardly moves.
        F_L: 75.0 * BAR * d.A_A - p.p_B0 * d.A_B,
        ..Inputs::default()
    };
    let mut c = cylinder(p, u);
    let tau = zc * (p.V_A0 + d.A_A * p.x_0) / p.beta;
    for k in 1..=60 {
        let t = k as f64 * 1e-4;
        c.advance_to(t).unwrap();
        let y = c.outputs();
        let exact = c_a + (p0 - c_a) * (-t / tau).exp();
        assert!(
            (y.p_A - exact).abs() < 2e-5 * (c_a - p0),
            "t = {t}: {} against {exact}",
            y.p_A
        );
        assert!(
            (c_a + zc * y.q_A_tlm - y.p_A).abs() < 1e-9 * y.p_A,
            "p = c + Zc q at t = {t}"
        );
        assert_eq!(y.p_A_tlm, y.p_A);
    }
}

/// A chamber drained hard stops at the vapour pressure (cavitation reported, the state
/// physical); one filled without limit is reported as non-physical above p_max.
#[test]
fn a_drained_chamber_stops_at_vapour_pressure_and_an_overfilled_one_is_non_physical() {
    let p = Parameters {
        V_A0: 1e-6,
        x_0: 0.0,
        ..Parameters::default()
    };
    let mut c = cylinder(
        p,
        Inputs {
            q_A: -1e-4,
            F_L: 5000.0,
            ..Inputs::default()
        },
    );
    let mut p_min = f64::INFINITY;
    for k in 1..=200 {
        c.advance_to(k as f64 * 1e-4).unwrap();
        p_min = p_min.min(c.outputs().p_A);
        assert!(c.non_physical().is_none(), "{:?}", c.non_physical());
    }
    assert!(c.outputs().cavitation);
    assert!(
        p_min >= p.p_vap - 0.01 * BAR && p_min < p.p_vap + 0.2 * BAR,
        "p_min = {p_min}"
    );

    let p = Parameters { init_mode: 0, ..p };
    let mut c = cylinder(
        p,
        Inputs {
            q_A: 1e-3,
            F_L: 2e5,
            ..Inputs::default()
        },
    );
    c.advance_to(2e-4).unwrap();
    let why = c.non_physical().expect("above p_max");
    assert!(why.contains("p_A") && why.contains("p_max"), "{why}");
}
