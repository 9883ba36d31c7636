//! The oil law (`oil_grade`, `T_oil`; `servovalve::elements::oil`): Walther's equation
//! (ASTM D341) at its anchors and against the formula written out here, the density law,
//! the default valve reproduced by ISO VG 32 at 40 C, and the physics of a colder oil
//! (laminar leakage falls with the viscosity, the turbulent rated flow moves with the
//! density only).

use servovalve::elements::oil::{self, VG32, VG46};
use servovalve::params::{self, Parameters};
use servovalve::valve::{blocked_port_leakage, Servovalve};
use servovalve::variables::{Causality, VarType, VARIABLES};

const C: f64 = 273.15;

fn rel(a: f64, b: f64) -> f64 {
    ((a - b) / b).abs()
}

#[test]
fn walther_law_meets_its_anchors_and_falls_with_temperature() {
    for g in [VG32, VG46] {
        assert!(rel(g.nu(40.0 + C), g.nu_40) <= 1e-12, "VG {} at 40 C", g.vg);
        assert!(
            rel(g.nu(100.0 + C), g.nu_100) <= 1e-12,
            "VG {} at 100 C",
            g.vg
        );
        let mut last = f64::INFINITY;
        for k in 0..=140 {
            let t = 253.15 + k as f64;
            let nu = g.nu(t);
            assert!(nu < last, "VG {}: nu not decreasing at {t} K", g.vg);
            last = nu;
        }
    }
    // The grades in the order of their names at every temperature.
    for t in [253.15, 293.15, 353.15, 393.15] {
        assert!(VG46.nu(t) > VG32.nu(t));
    }
}

/// ASTM D341 written out: log10(log10(nu + 0.7)) = A - B log10(T) through (T1, nu1) and
/// (T2, nu2), solved for A and B, then evaluated at t.
fn astm_d341(nu1: f64, t1: f64, nu2: f64, t2: f64, t: f64) -> f64 {
    let z1 = (nu1 + 0.7).log10().log10();
    let z2 = (nu2 + 0.7).log10().log10();
    let b = (z1 - z2) / (t2.log10() - t1.log10());
    let a = z1 + b * t1.log10();
    10f64.powf(10f64.powf(a - b * t.log10())) - 0.7
}

#[test]
fn vg32_viscosity_at_20_and_80_c_is_astm_d341() {
    for (t_c, lo, hi) in [(20.0, 70.0, 110.0), (80.0, 7.0, 11.0)] {
        let t = t_c + C;
        let hand = astm_d341(32.0, 313.15, 5.4, 373.15, t);
        let nu = VG32.nu(t);
        assert!(rel(nu, hand) < 1e-10, "{t_c} C: {nu} vs {hand}");
        // Sanity: the magnitudes of an HLP 32 data sheet (of the order of 90 and 9 mm2/s).
        assert!(nu > lo && nu < hi, "{t_c} C: {nu} mm2/s");
    }
}

#[test]
fn density_law_and_the_40_c_anchor() {
    assert_eq!(VG32.rho(313.15), 850.0);
    assert_eq!(VG46.rho(313.15), 860.0);
    // 6.5e-4 1/K: 20 K colder is 1.3 % denser.
    assert!(rel(VG32.rho(293.15), 850.0 * 1.013) < 1e-12);
    // The derived oil of grade 32 at 40 C is the default parameter pair, to the bit.
    let p = Parameters {
        oil_grade: 32,
        T_oil: 313.15,
        ..Default::default()
    };
    let d = params::check(&p).unwrap();
    let def = Parameters::default();
    assert_eq!((d.rho, d.mu), (def.rho, def.mu));
    assert_eq!(d.mu, 0.0272);
    // Grade 0 takes rho and mu as given, whatever T_oil says.
    let given = Parameters {
        rho: 870.0,
        mu: 0.03,
        T_oil: 353.15,
        ..Default::default()
    };
    let d = params::check(&given).unwrap();
    assert_eq!((d.rho, d.mu), (870.0, 0.03));
}

/// Every output, by value reference, as bits.
fn output_bits(v: &Servovalve) -> Vec<(u32, u64)> {
    let o = v.outputs();
    VARIABLES
        .iter()
        .filter(|d| d.causality == Causality::Output && d.ty == VarType::Real)
        .map(|d| (d.vr, o.real(d.vr).unwrap().to_bits()))
        .collect()
}

#[test]
fn vg32_at_40_c_is_the_default_valve_bit_for_bit() {
    let oil = Parameters {
        oil_grade: 32,
        T_oil: 313.15,
        ..Default::default()
    };
    let mut a = Servovalve::new(Parameters::default()).unwrap();
    let mut b = Servovalve::new(oil).unwrap();
    for v in [&mut a, &mut b] {
        let mut u = v.inputs();
        u.u_cmd = 5.0;
        v.set_inputs(u).unwrap();
    }
    for k in 1..=100 {
        let t = k as f64 * 1e-4;
        a.advance_to(t).unwrap();
        b.advance_to(t).unwrap();
        assert_eq!(output_bits(&a), output_bits(&b), "at t = {t}");
    }
    assert!(a.outputs().x_s > 0.0, "the step moved the spool");
}

fn at(t_c: f64) -> Parameters {
    Parameters {
        oil_grade: 32,
        T_oil: t_c + C,
        ..Default::default()
    }
}

#[test]
fn colder_oil_leaks_less_through_the_lands_and_keeps_the_rated_flow() {
    let (p20, p40) = (at(20.0), at(40.0));
    let (d20, d40) = (params::check(&p20).unwrap(), params::check(&p40).unwrap());
    // About 2.5 times the viscosity at 20 C.
    let ratio = d20.mu / d40.mu;
    assert!(ratio > 2.3 && ratio < 3.0, "mu(20 C) / mu(40 C) = {ratio}");
    // Blocked-port leakage at null: the laminar spool leakage falls.
    let l20 = blocked_port_leakage(&p20, 0.0, 211e5, 1e5).unwrap();
    let l40 = blocked_port_leakage(&p40, 0.0, 211e5, 1e5).unwrap();
    assert!(
        l20.q_spool < l40.q_spool,
        "spool leakage 20 C {:e} >= 40 C {:e}",
        l20.q_spool,
        l40.q_spool
    );
    // Rated flow through a metering land at full opening (35 bar, the half of the 70 bar
    // rated drop): turbulent, so it scales as 1/sqrt(rho) and moves by less than 1 %.
    let v20 = Servovalve::new(p20).unwrap();
    let v40 = Servovalve::new(p40).unwrap();
    let x = p40.x_s_max;
    let q20 = v20.assembly().metering.flow(x, 35e5);
    let q40 = v40.assembly().metering.flow(x, 35e5);
    assert!(rel(q20, q40) < 0.01, "rated flow moved {:e}", rel(q20, q40));
    let sqrt_rho = (d40.rho / d20.rho).sqrt();
    assert!(
        rel(q20 / q40, sqrt_rho) < 2e-3,
        "q20/q40 = {} vs sqrt(rho40/rho20) = {sqrt_rho}",
        q20 / q40
    );
}

#[test]
fn the_parameters_as_given_stay_readable() {
    let p = at(60.0);
    let v = Servovalve::new(p).unwrap();
    // What the valve was given (GetReal of rho, mu, a saved state) ...
    assert_eq!(v.parameters().rho, 850.0);
    assert_eq!(v.parameters().mu, 0.0272);
    assert_eq!(v.save().parameters, p);
    // ... and the oil the equations use.
    assert_eq!(v.derived().rho, VG32.rho(333.15));
    assert_eq!(v.assembly().p.mu, VG32.mu(333.15));
    assert_eq!(v.assembly().metering.mu, VG32.mu(333.15));
    assert!(v.derived().rho < 850.0 && v.derived().mu < 0.0272);
    // The calculated parameters rho_oil, mu_oil are the oil in force.
    use servovalve::variables::vr;
    assert_eq!(v.derived().calculated(vr::rho_oil), Some(VG32.rho(333.15)));
    assert_eq!(v.derived().calculated(vr::mu_oil), Some(VG32.mu(333.15)));
}

#[test]
fn refused_oil_parameters_are_named() {
    for (p, name, value) in [
        (
            Parameters {
                oil_grade: 33,
                ..Default::default()
            },
            "oil_grade",
            "33",
        ),
        (
            Parameters {
                oil_grade: -1,
                ..Default::default()
            },
            "oil_grade",
            "-1",
        ),
        (
            Parameters {
                oil_grade: 32,
                T_oil: 400.0,
                ..Default::default()
            },
            "T_oil",
            "4e2",
        ),
        (
            Parameters {
                T_oil: 200.0,
                ..Default::default()
            },
            "T_oil",
            "2e2",
        ),
    ] {
        let e = Servovalve::new(p).unwrap_err().to_string();
        assert!(e.contains(name) && e.contains(value), "{name}: {e}");
    }
    assert_eq!(oil::grade(33), None);
}

/// Below the temperature where the grade's viscosity reaches mu's declared 1 Pa s, the law
/// would extrapolate past the range the model accepts for a given viscosity: refused, with
/// the coldest accepted temperature named. The oracle is a separate evaluation of Walther's
/// equation in its textbook form `log10(log10(nu + 0.7)) = A - B log10(T)` through the
/// grades' data-sheet points (40 and 100 C): mu = 1 Pa s at -13.51 C (VG 32, 850 kg/m3
/// at 40 C) and -7.32 C (VG 46, 860 kg/m3), computed outside this crate.
#[test]
fn a_temperature_whose_viscosity_exceeds_the_models_range_is_refused_naming_the_coldest_accepted() {
    for (grade, coldest_c) in [(32, -13.505), (46, -7.319)] {
        let at = |t_c: f64| {
            Servovalve::new(Parameters {
                oil_grade: grade,
                T_oil: t_c + C,
                ..Default::default()
            })
        };
        assert!(
            at(coldest_c + 0.05).is_ok(),
            "VG {grade} just above its limit"
        );
        let e = at(coldest_c - 0.05).unwrap_err().to_string();
        assert!(
            e.contains("T_oil") && e.contains("mu = "),
            "VG {grade}: {e}"
        );
        assert!(
            e.contains(&format!("({coldest_c:.1} C)")),
            "VG {grade}: {e}"
        );
        // -20 C, T_oil's declared minimum: refused for both grades.
        assert!(at(-20.0).is_err());
    }
}
