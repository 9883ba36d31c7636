//! The fast sine test checked against the reference refined to its limit (issue 10, item
//! 5): the oracle for [`SineTestConfig::fast`], shared by the CI test (a reduced grid,
//! `tests/analysis_sine_fast.rs`) and the full check (`examples/sine_accuracy.rs`, run by
//! `tools/bench/sine_accuracy.sh`).
//!
//! The reference is the fixed-settling test settled for 0.2 s (so that even a 12 ms decay
//! is gone to 1e-7) with the same linear hold; the linear hold itself is checked against
//! the midpoint hold at a ten times finer communication step (the limit both holds tend
//! to). Parameter sets whose linearised loop is unstable (a limit cycle: no coherent
//! response to compare) are skipped and listed.

use servovalve::params::Parameters;
use servovalve::valve::Servovalve;

use servovalve_bench::frf::{periodic, sine_test, Hold, SinePoint, SineTestConfig, SineTestError};

/// The converged reference: fixed settling of 0.2 s at least, linear hold, the parameter
/// set's tolerance.
#[allow(non_snake_case)]
pub fn converged_reference(p_S: f64, p_T: f64) -> SineTestConfig {
    SineTestConfig {
        hold: Hold::Linear,
        settle_time: 0.2,
        ..SineTestConfig::new(p_S, p_T)
    }
}

/// The largest differences (dB, deg) between two tests over a grid, with the time each
/// took (s, summed over the grid); None if the parameter set's linearised loop is unstable.
pub struct Deviation {
    pub gain_dB: f64,
    pub phase_deg: f64,
    /// The point of the largest weighted difference (amplitude %, frequency Hz).
    pub worst: (f64, f64),
    pub seconds_a: f64,
    pub seconds_b: f64,
}

/// Whether the parameter set's linearised closed loop (command drive) decays.
pub fn loop_is_stable(p: &Parameters) -> bool {
    let mut p = *p;
    p.drive_mode = 0;
    Servovalve::new(p)
        .map(|v| periodic::linearize(&v).slowest_time_constant().is_some())
        .unwrap_or(false)
}

/// Runs `a` and `b` at every amplitude and frequency and compares them.
pub fn compare(
    p: &Parameters,
    amplitudes_pct: &[f64],
    frequencies_hz: &[f64],
    a: &SineTestConfig,
    b: &SineTestConfig,
) -> Result<Deviation, SineTestError> {
    let mut d = Deviation {
        gain_dB: 0.0,
        phase_deg: 0.0,
        worst: (0.0, 0.0),
        seconds_a: 0.0,
        seconds_b: 0.0,
    };
    let mut worst = -1.0;
    for &amp in amplitudes_pct {
        for &f in frequencies_hz {
            let timed = |c: &SineTestConfig| -> Result<(SinePoint, f64), SineTestError> {
                let t0 = std::time::Instant::now();
                let (pt, _) = sine_test(p, amp, f, c, false)?;
                Ok((pt, t0.elapsed().as_secs_f64()))
            };
            let (pa, ta) = timed(a)?;
            let (pb, tb) = timed(b)?;
            d.seconds_a += ta;
            d.seconds_b += tb;
            let (g, ph) = (
                (pa.gain_dB - pb.gain_dB).abs(),
                (pa.phase_deg - pb.phase_deg).abs(),
            );
            d.gain_dB = d.gain_dB.max(g);
            d.phase_deg = d.phase_deg.max(ph);
            let w = (g / 1e-3).max(ph / 1e-2);
            if w > worst {
                worst = w;
                d.worst = (amp, f);
            }
        }
    }
    Ok(d)
}
