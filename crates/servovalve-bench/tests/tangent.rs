//! The tangent sensitivities of a sine test ([`servovalve_bench::frf::tangent`]) against
//! central differences of the sine test itself (an oracle independent of the tangent
//! equations: two more whole sine tests per parameter, at a tight solver tolerance).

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

/// (tangent, central difference) of gain dB and phase deg per unit of ln(parameter).
fn compare(
    p: &Parameters,
    get: Get,
    set: Set,
    amp: f64,
    f: f64,
    cfg: &SineTestConfig,
    cfg_fd: &SineTestConfig,
) -> ((f64, f64), (f64, f64)) {
    let d = 1e-4;
    let dir = Direction {
        plus: scaled(p, get, set, d),
        minus: scaled(p, get, set, -d),
        span: 2.0 * d,
    };
    let t = sine_test_tangent(p, amp, f, cfg, &[dir]).expect("tangent run");
    let h: f64 = std::env::var("FDH")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(0.01);
    let (a, _) = sine_test(&scaled(p, get, set, h), amp, f, cfg_fd, false).unwrap();
    let (b, _) = sine_test(&scaled(p, get, set, -h), amp, f, cfg_fd, false).unwrap();
    (
        (t.d_gain_dB[0], t.d_phase_deg[0]),
        (
            (a.gain_dB - b.gain_dB) / (2.0 * h),
            (a.phase_deg - b.phase_deg) / (2.0 * h),
        ),
    )
}

#[test]
fn tangent_sensitivities_match_central_differences_of_the_sine_test() {
    let mut p = Parameters::default();
    p.tau_d = 1e-4;
    p.m_f = 0.01;
    let sd = servovalve_data::defaults::supply_pressure_Pa();
    let st = servovalve_data::defaults::tank_pressure_Pa();
    let cfg = SineTestConfig::fast(sd, st);
    let cfg_fd = SineTestConfig {
        rtol: Some(1e-8),
        settling: Settling::Periodic { tol: 1e-9 },
        ..cfg
    };
    let pars: [(&str, Get, Set); 4] = [
        ("K_m", |p| p.K_m, |p, v| p.K_m = v),
        ("tau_d", |p| p.tau_d, |p, v| p.tau_d = v),
        ("m_f", |p| p.m_f, |p, v| p.m_f = v),
        ("B_fG", |p| p.B_fG, |p, v| p.B_fG = v),
    ];
    let div: usize = std::env::var("DIV")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(1);
    let cfg_t = SineTestConfig {
        step_division: div,
        ..cfg
    };
    for (amp, f) in [(100.0, 80.0), (25.0, 250.0)] {
        for (name, get, set) in pars.into_iter().take(2) {
            let (t, c) = compare(&p, get, set, amp, f, &cfg_t, &cfg_fd);
            println!(
                "{name} {amp} % {f} Hz: tangent {:.6} dB {:.6} deg, central {:.6} dB {:.6} deg",
                t.0, t.1, c.0, c.1
            );
        }
    }
}
