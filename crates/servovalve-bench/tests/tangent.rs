//! The tangent sensitivities of a sine test ([`servovalve_bench::frf::tangent`]) against
//! central differences of the sine test itself (an oracle independent of the tangent
//! equations: two more whole sine tests per parameter, at a tight solver and periodicity
//! tolerance), for a base parameter (K_m) and effect parameters (the delay's tau_d, the
//! flapper mode's mass and damping), at points in and above a diagnosis' training band.
//!
//! Not covered: full-stroke tests where the driver saturates (100 % at 80 Hz): there the
//! central differences themselves do not converge (K_m's gain sensitivity 4.6 at a 1 %
//! step, 5.2 at 0.2 %), the response is not smooth in the parameters, and the tangent is
//! as far off as the differences are from each other.

use servovalve::params::Parameters;
use servovalve_bench::frf::tangent::{sine_test_tangent, Direction};
use servovalve_bench::frf::{sine_test, Settling, SineTestConfig};

type Set = fn(&mut Parameters, f64);
type Get = fn(&Parameters) -> f64;

/// The set with parameter `get`/`set` multiplied by `exp(d)`.
fn scaled(p: &Parameters, get: Get, set: Set, d: f64) -> Parameters {
    let mut q = *p;
    set(&mut q, get(p) * d.exp());
    q
}

fn config() -> (SineTestConfig, SineTestConfig) {
    let cfg = SineTestConfig::fast(
        servovalve_data::defaults::supply_pressure_Pa(),
        servovalve_data::defaults::tank_pressure_Pa(),
    );
    let tight = SineTestConfig {
        rtol: Some(1e-8),
        settling: Settling::Periodic { tol: 1e-9 },
        ..cfg
    };
    (cfg, tight)
}

const PARS: [(&str, Get, Set); 4] = [
    ("K_m", |p| p.K_m, |p, v| p.K_m = v),
    ("tau_d", |p| p.tau_d, |p, v| p.tau_d = v),
    ("m_f", |p| p.m_f, |p, v| p.m_f = v),
    ("B_fG", |p| p.B_fG, |p, v| p.B_fG = v),
];

#[test]
fn tangent_sensitivities_match_central_differences_of_the_sine_test() {
    let p = Parameters {
        tau_d: 1e-4,
        m_f: 0.01,
        ..Default::default()
    };
    let (cfg, tight) = config();
    let d = 1e-4;
    let dirs: Vec<Direction> = PARS
        .iter()
        .map(|&(_, get, set)| Direction {
            plus: scaled(&p, get, set, d),
            minus: scaled(&p, get, set, -d),
            span: 2.0 * d,
        })
        .collect();
    let h = 0.01;
    let mut worst: f64 = 0.0;
    for (amp, f) in [(25.0, 250.0), (5.0, 30.0), (40.0, 120.0)] {
        let t = sine_test_tangent(&p, amp, f, &cfg, &dirs).expect("sensitivity run");
        // The run's own result is the plain sine test's.
        let (plain, _) = sine_test(&p, amp, f, &cfg, false).unwrap();
        assert_eq!(t.point, plain);
        for (k, &(name, get, set)) in PARS.iter().enumerate() {
            let (a, _) = sine_test(&scaled(&p, get, set, h), amp, f, &tight, false).unwrap();
            let (b, _) = sine_test(&scaled(&p, get, set, -h), amp, f, &tight, false).unwrap();
            let cg = (a.gain_dB - b.gain_dB) / (2.0 * h);
            let cp = (a.phase_deg - b.phase_deg) / (2.0 * h);
            let (tg, tp) = (t.d_gain_dB[k], t.d_phase_deg[k]);
            println!(
                "{name} at {amp} % and {f} Hz: tangent {tg:.5} dB {tp:.5} deg, central {cg:.5} dB {cp:.5} deg"
            );
            // 5 % of the sensitivity, and a floor of what a 3 % step (the differences the
            // tangent replaces) would move by 1e-4 dB / 1e-3 deg.
            let eg = (tg - cg).abs() / (0.05 * cg.abs() + 3e-3);
            let ep = (tp - cp).abs() / (0.05 * cp.abs() + 3e-2);
            worst = worst.max(eg).max(ep);
            assert!(
                eg <= 1.0,
                "{name} at {amp} % and {f} Hz: gain {tg} against {cg}"
            );
            assert!(
                ep <= 1.0,
                "{name} at {amp} % and {f} Hz: phase {tp} against {cp}"
            );
        }
    }
    println!("worst error over its tolerance: {worst:.3}");
}

#[test]
fn a_parameter_step_that_switches_an_extension_is_refused() {
    // tau_d = 0 has no delay states, tau_d > 0 has two: no tangent across.
    let p = Parameters::default();
    let (cfg, _) = config();
    let mut plus = p;
    plus.tau_d = 1e-6;
    let dir = Direction {
        plus,
        minus: p,
        span: 1e-6,
    };
    let e = sine_test_tangent(&p, 10.0, 50.0, &cfg, &[dir]).unwrap_err();
    assert!(e.to_string().contains("changes the model's states"), "{e}");
}
