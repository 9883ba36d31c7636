//! The catalogue figures of a parameter set, measured on the model with the definitions of
//! `spec/parameters.md` and `tools/demo.py`:
//!
//! - rated flow: full command (10 V), supply `p_T + drop`, `p_A = p_S - drop/2`,
//!   `p_B = p_T + drop/2` (A joined to B, half the drop per land), `q_A` once settled; the
//!   static error is `1 - x_s / x_s_max` there;
//! - stroke at the rated current: direct current drive (`drive_mode = 1`), `i_in` the rated
//!   current, the datasheet's supply, ports blocked (before every 1 ms communication step the
//!   port pressures are set to those where both metering flows of each port balance at the
//!   present spool position), `x_s / x_s_max` once settled;
//! - null leakage: total flow to tank at null with the ports blocked (steady state,
//!   [`servovalve::valve::blocked_port_leakage`]), and its pilot part;
//! - small signal: the sine test of `servovalve bode` at 5 % stroke (load ports at
//!   `(p_S + p_T) / 2`); `f_90` the first -90 deg frequency, the damping
//!   `1 / (2 |X_s / X_ref|)` at `f_90` (the second-order model with the same -90 deg
//!   frequency and the same amplitude ratio there: the natural frequency and damping of a
//!   second-order servovalve model, Amesim's or Hopsan's).

use servovalve::params::Parameters;
use servovalve::valve::{blocked_port_leakage, steady, Inputs, ModelError, Servovalve};

use servovalve_bench::frf::{self, sine_test, SineTestConfig};
use servovalve_bench::signal::first_crossing;
use servovalve_data::defaults::U_FULL_SCALE;

/// l/min per m^3/s.
pub const LPM: f64 = 60_000.0;
/// Pa per bar.
pub const BAR: f64 = 1e5;
/// The small-signal amplitude (% of the rated stroke).
pub const SMALL_SIGNAL_PCT: f64 = 5.0;

/// The operating point of a datasheet (absolute pressures, Pa).
#[allow(non_snake_case)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Conditions {
    pub p_S: f64,
    pub p_T: f64,
    /// Total valve drop of the rated flow (Pa).
    pub drop: f64,
}

impl Conditions {
    pub fn sine_test(&self) -> SineTestConfig {
        SineTestConfig::new(self.p_S, self.p_T)
    }
}

/// Runs `valve` to `t_end` in communication steps of `h`, calling `before` first each step;
/// then on in blocks of `t_end / 4` until `value` changes by less than `rel` of its size
/// over one block (at most 8 blocks more). Returns the last value.
fn settle(
    valve: &mut Servovalve,
    h: f64,
    t_end: f64,
    rel: f64,
    before: &mut dyn FnMut(&mut Servovalve) -> Result<(), ModelError>,
    value: &dyn Fn(&Servovalve) -> f64,
) -> Result<f64, ModelError> {
    let run = |valve: &mut Servovalve,
               until: f64,
               before: &mut dyn FnMut(&mut Servovalve) -> Result<(), ModelError>| {
        while valve.time() < until - 0.5 * h {
            before(valve)?;
            let t = valve.time() + h;
            valve.advance_to(t)?;
        }
        Ok::<(), ModelError>(())
    };
    run(valve, t_end, before)?;
    let mut last = value(valve);
    for _ in 0..8 {
        let until = valve.time() + t_end / 4.0;
        run(valve, until, before)?;
        let now = value(valve);
        if (now - last).abs() <= rel * now.abs().max(1e-300) {
            return Ok(now);
        }
        last = now;
    }
    Ok(last)
}

/// Rated flow (m^3/s) and the static error (fraction of stroke) at full command.
#[allow(non_snake_case)]
pub fn rated_flow(p: &Parameters, c: &Conditions) -> Result<(f64, f64), ModelError> {
    let mut q = *p;
    q.drive_mode = 0;
    let mut v = Servovalve::new(q)?;
    let p_S = c.p_T + c.drop;
    v.set_inputs(Inputs {
        u_cmd: U_FULL_SCALE,
        p_S,
        p_T: c.p_T,
        p_A: p_S - 0.5 * c.drop,
        p_B: c.p_T + 0.5 * c.drop,
        ..Inputs::default()
    })?;
    v.initialize(0.0);
    let q_A = settle(&mut v, 1e-4, 0.03, 1e-5, &mut |_| Ok(()), &|v| {
        v.outputs().q_A
    })?;
    Ok((q_A, 1.0 - v.outputs().x_s_rel))
}

/// The spool position (fraction of the rated stroke) that the current `i` holds with the
/// ports blocked, in direct current drive.
#[allow(non_snake_case)]
pub fn stroke_at_current(p: &Parameters, c: &Conditions, i: f64) -> Result<f64, ModelError> {
    let mut q = *p;
    q.drive_mode = 1;
    let mut v = Servovalve::new(q)?;
    let mid = 0.5 * (c.p_S + c.p_T);
    let mut u = Inputs {
        i_in: i,
        p_S: c.p_S,
        p_T: c.p_T,
        p_A: mid,
        p_B: mid,
        ..Inputs::default()
    };
    v.set_inputs(u)?;
    v.initialize(0.0);
    let mut block = |v: &mut Servovalve| {
        let x_s = v.outputs().x_s;
        let (_, p_A, p_B) = steady::spool_leakage(v.assembly(), x_s, c.p_S, c.p_T);
        u.p_A = p_A;
        u.p_B = p_B;
        v.set_inputs(u)
    };
    settle(&mut v, 1e-3, 0.06, 1e-5, &mut block, &|v| {
        v.outputs().x_s_rel
    })
}

/// Null leakage with the ports blocked: (total, pilot), m^3/s.
pub fn null_leakage(p: &Parameters, c: &Conditions) -> Result<(f64, f64), ModelError> {
    let l = blocked_port_leakage(p, 0.0, c.p_S, c.p_T)?;
    Ok((l.q_total, l.q_pilot))
}

/// Gain (dB) and phase (deg, in (-270, 90]) of the 5 % sine test at `f`.
pub fn response_at(
    p: &Parameters,
    c: &Conditions,
    f: f64,
) -> Result<(f64, f64), frf::SineTestError> {
    let (pt, _) = sine_test(p, SMALL_SIGNAL_PCT, f, &c.sine_test(), false)?;
    let mut ph = pt.phase_deg;
    while ph > 90.0 {
        ph -= 360.0;
    }
    while ph <= -270.0 {
        ph += 360.0;
    }
    Ok((pt.gain_dB, ph))
}

/// The damping ratio of the second-order model with amplitude ratio `gain_dB` at its
/// natural frequency.
pub fn damping_of(gain_dB: f64) -> f64 {
    0.5 / 10f64.powf(gain_dB / 20.0)
}

/// The amplitude ratio (dB) at the natural frequency of a second-order model with damping
/// ratio `zeta`.
pub fn gain_of(zeta: f64) -> f64 {
    -20.0 * (2.0 * zeta).log10()
}

/// The first -90 deg frequency at 5 % stroke, searched on a log grid from `guess / 8` to
/// `4 guess` (24 points, phases unwrapped) and refined by three secant steps on the phase;
/// with the damping there. None when the phase does not reach -90 deg in that band.
pub fn small_signal(
    p: &Parameters,
    c: &Conditions,
    guess: f64,
) -> Result<Option<(f64, f64)>, frf::SineTestError> {
    let freqs = frf::log_space(guess / 8.0, 4.0 * guess, 24);
    let resp = frf::sweep(p, &[SMALL_SIGNAL_PCT], &freqs, &c.sine_test(), &|_, _| {})
        .map_err(|(_, e)| e)?;
    let pts = &resp[0].points;
    let f: Vec<f64> = pts.iter().map(|p| p.frequency_Hz).collect();
    let ph: Vec<f64> = pts.iter().map(|p| p.phase_deg).collect();
    let Some(f0) = first_crossing(&f, &ph, -90.0) else {
        return Ok(None);
    };
    if f0 <= f[0] {
        return Ok(None);
    }
    // Secant on ln f between the grid points that bracket the crossing.
    let k = f
        .iter()
        .position(|&x| x >= f0)
        .unwrap_or(f.len() - 1)
        .max(1);
    let (mut a, mut pa) = (f[k - 1].ln(), ph[k - 1] + 90.0);
    let (mut b, mut pb) = (f[k].ln(), ph[k] + 90.0);
    let mut x = f0.ln();
    for _ in 0..3 {
        let (_, phx) = response_at(p, c, x.exp())?;
        let r = phx + 90.0;
        if r > 0.0 {
            (a, pa) = (x, r);
        } else {
            (b, pb) = (x, r);
        }
        if pa == pb {
            break;
        }
        x = a - pa * (b - a) / (pb - pa);
    }
    let f90 = x.exp();
    let (g, _) = response_at(p, c, f90)?;
    Ok(Some((f90, damping_of(g))))
}

/// Every figure of a parameter set at a datasheet's conditions (SI units; `f_90` None when
/// not found near `f_guess`).
#[allow(non_snake_case)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Figures {
    pub rated_flow: f64,
    pub static_error: f64,
    /// Spool position at the rated current, fraction of the rated stroke.
    pub stroke_at_rated_current: f64,
    pub null_leakage: f64,
    pub pilot_flow: f64,
    pub f_90: Option<f64>,
    pub damping: Option<f64>,
}

/// Measures every figure (the rated current `i_rated` in A).
pub fn measure(
    p: &Parameters,
    c: &Conditions,
    i_rated: f64,
    f_guess: f64,
) -> Result<Figures, String> {
    let (q, err) = rated_flow(p, c).map_err(|e| format!("rated flow run: {e}"))?;
    let s = stroke_at_current(p, c, i_rated).map_err(|e| format!("rated current run: {e}"))?;
    let (leak, pilot) = null_leakage(p, c).map_err(|e| format!("null leakage: {e}"))?;
    let ss = small_signal(p, c, f_guess).map_err(|e| format!("sine tests at 5 % stroke: {e}"))?;
    Ok(Figures {
        rated_flow: q,
        static_error: err,
        stroke_at_rated_current: s,
        null_leakage: leak,
        pilot_flow: pilot,
        f_90: ss.map(|s| s.0),
        damping: ss.map(|s| s.1),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_second_order_damping_and_its_gain_are_inverse() {
        // A second-order G = w^2 / (s^2 + 2 z w s + w^2) has |G(jw)| = 1 / (2 z).
        for z in [0.2, 0.5, 0.707, 1.3] {
            assert!((damping_of(gain_of(z)) - z).abs() < 1e-12);
        }
        assert!(
            gain_of(0.5).abs() < 1e-12,
            "zeta 0.5: amplitude ratio 1 at -90 deg"
        );
    }

    #[test]
    fn the_default_set_holds_about_full_stroke_at_40_mA() {
        // parameters.md: the feedback spring's tip stiffness 3 K_r = 5e3 N/m lets 40 mA hold
        // full stroke (first order: x_s = K_m i / (3 K_r l_re)).
        let p = Parameters::default();
        let c = Conditions {
            p_S: 211e5,
            p_T: 1e5,
            drop: 70e5,
        };
        let s = stroke_at_current(&p, &c, 0.040).unwrap();
        let l_re = p.l_r + p.l_f - p.l_t / 2.0;
        let first_order = p.K_m * 0.040 / (3.0 * p.K_r * l_re) / p.x_s_max;
        assert!((s / first_order - 1.0).abs() < 0.03, "{s} vs {first_order}");
    }
}
