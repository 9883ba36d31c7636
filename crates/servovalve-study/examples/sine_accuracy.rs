//! The full accuracy check of the fast sine test (`tools/bench/sine_accuracy.sh`): every
//! effect of effects.md at its typical value and at the slow ends of its search range, the
//! base model, 3 amplitudes x 8 frequencies from 1 Hz to 1 kHz, against the converged
//! reference; and the linear hold against the midpoint hold at a ten times finer step.
//! Prints the largest differences and the time ratio; exits 1 if any difference exceeds
//! 1e-3 dB or 0.01 deg.

use servovalve::params::Parameters;
use servovalve::variables::by_name;
use servovalve_bench::frf::{Hold, SineTestConfig};
use servovalve_study::accuracy::{compare, converged_reference, loop_is_stable};

fn main() {
    let sets: &[(&str, f64)] = &[
        ("none", 0.0),
        ("tau_d", 1e-4),
        ("tau_m", 2e-4),
        ("L_c", 0.05),
        ("w_h", 4e-4),
        ("m_f", 0.01),
        ("f_sensor", 1500.0),
        ("F_c", 2.0),
        ("air_fraction", 0.01),
        ("tau_m", 5e-3),
        ("L_c", 1.0),
        ("w_h", 1e-2),
        ("F_c", 50.0),
        ("tau_d", 2e-3),
        ("f_sensor", 100.0),
    ];
    let amps = [5.0, 40.0, 100.0];
    let freqs = [1.0, 3.0, 10.0, 30.0, 100.0, 300.0, 600.0, 1000.0];
    let (p_s, p_t) = (211e5, 1e5);
    let fast = SineTestConfig::fast(p_s, p_t);
    let reference = converged_reference(p_s, p_t);
    let mut failed = false;
    let (mut t_ref, mut t_fast) = (0.0, 0.0);
    println!("fast sine test against the converged reference (1e-3 dB / 0.01 deg)");
    for (name, v) in sets {
        let mut p = Parameters::default();
        if *name != "none" {
            p.set_real(by_name(name).unwrap().vr, *v);
        }
        if !loop_is_stable(&p) {
            println!("  {name} = {v}: linearised loop unstable (limit cycle), skipped");
            continue;
        }
        let d = compare(&p, &amps, &freqs, &fast, &reference).expect("the model runs");
        let bad = d.gain_dB > 1e-3 || d.phase_deg > 1e-2;
        failed |= bad;
        t_ref += d.seconds_b;
        t_fast += d.seconds_a;
        println!(
            "  {name} = {v}: max {:.1e} dB, {:.1e} deg (worst at {} %, {} Hz); {:.2} s against {:.2} s{}",
            d.gain_dB, d.phase_deg, d.worst.0, d.worst.1, d.seconds_a, d.seconds_b,
            if bad { "  OUT OF TOLERANCE" } else { "" }
        );
    }
    println!(
        "  time: fast {t_fast:.1} s, converged reference {t_ref:.1} s (ratio {:.1})",
        t_ref / t_fast
    );
    println!("linear hold against the midpoint hold at a 10x finer step");
    let fine = SineTestConfig {
        step_division: 10,
        ..SineTestConfig {
            hold: Hold::Midpoint,
            ..reference
        }
    };
    let p = Parameters::default();
    let d = compare(&p, &amps, &freqs, &reference, &fine).expect("the model runs");
    let bad = d.gain_dB > 1e-3 || d.phase_deg > 1e-2;
    failed |= bad;
    println!(
        "  max {:.1e} dB, {:.1e} deg (worst at {} %, {} Hz){}",
        d.gain_dB,
        d.phase_deg,
        d.worst.0,
        d.worst.1,
        if bad { "  OUT OF TOLERANCE" } else { "" }
    );
    let mid = SineTestConfig {
        hold: Hold::Midpoint,
        ..reference
    };
    let d = compare(&p, &amps, &freqs, &mid, &fine).expect("the model runs");
    println!("  (the midpoint hold at the normal step, for comparison: max {:.1e} dB, {:.1e} deg at {} %, {} Hz)", d.gain_dB, d.phase_deg, d.worst.0, d.worst.1);
    std::process::exit(if failed { 1 } else { 0 });
}
