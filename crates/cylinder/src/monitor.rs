//! The coupling monitor: makes an unstable explicit co-simulation coupling visible.
//!
//! A pressure/flow coupling through a master that only passes variables is explicit: the
//! flow the cylinder integrates over a communication step `h` was computed by the other
//! FMU from the chamber pressure of one or two communication points before (Gauss-Seidel
//! or Jacobi). If that flow responds to the pressure with a conductance `K = -dq/dp`, the
//! coupling's loop gain per step is `K beta h / V`; with a small chamber it exceeds one and
//! the pressure error grows in an oscillation of period two to four communication steps
//! (the lag), which no step of that size can resolve.
//!
//! The signature watched, per chamber, over the last [`WINDOW`] communication steps: the
//! pressure change per step changes sign at least [`MIN_SIGN_CHANGES`] times (steps that
//! hardly move the pressure, as at the vapour floor, skipped; a period of
//! about five steps or less: **unresolved**) and its largest magnitude is above
//! [`DP_FLOOR`] and either **grows** (by [`GROWTH`] over the window before) or is above
//! [`DP_SATURATED`] (an oscillation already swinging between the vapour floor and far above
//! any working pressure). A physical oscillation that the step resolves changes sign at
//! most twice in a window; a physical mode the step does not resolve but that decays is
//! not reported either.
//!
//! With flow inputs (`port_mode = 0`) the report adds an estimate of the other side's
//! conductance, `K ~ rms(dq) / rms(dp)` over the window, and of the loop gain per step
//! `K beta h / V` (rough: K changes with the operating point, and the lag with the master).

/// Communication steps in one window.
pub const WINDOW: usize = 8;
/// Sign changes of the pressure change within a window that mark an unresolved oscillation.
pub const MIN_SIGN_CHANGES: usize = 3;
/// The largest pressure change in the window must exceed this (Pa) to be judged.
pub const DP_FLOOR: f64 = 1e4;
/// Growth of the largest change from the previous window to the last one that marks an
/// instability.
pub const GROWTH: f64 = 1.2;
/// A largest change per step (Pa) that is an instability whether it still grows or not.
pub const DP_SATURATED: f64 = 100e5;

/// What the monitor remembers of one chamber: the last two windows of pressure changes
/// and port inflow changes per step (oldest first).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PortWatch {
    /// Chamber pressure at the last communication point (Pa).
    pub p_last: f64,
    /// The port inflow applied over the last step (m^3/s; 0 with TLM ports).
    pub q_last: f64,
    /// Completed steps seen (saturates at `2 WINDOW`).
    pub filled: u32,
    pub dp: [f64; 2 * WINDOW],
    pub dq: [f64; 2 * WINDOW],
}

/// The monitor of both chambers.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct CouplingMonitor {
    pub ports: [PortWatch; 2],
}

/// What one chamber looked like over a completed communication step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepSample {
    /// Chamber pressure at the end of the step (Pa).
    pub p: f64,
    /// Port inflow applied over the step (m^3/s), if it is an input (port_mode = 0).
    pub q_in: Option<f64>,
    /// Chamber volume (m^3).
    pub volume: f64,
}

fn push(a: &mut [f64; 2 * WINDOW], x: f64) {
    a.copy_within(1.., 0);
    a[2 * WINDOW - 1] = x;
}

fn max_abs(a: &[f64]) -> f64 {
    a.iter().fold(0.0, |m, x| m.max(x.abs()))
}

fn rms(a: &[f64]) -> f64 {
    (a.iter().map(|x| x * x).sum::<f64>() / a.len() as f64).sqrt()
}

impl CouplingMonitor {
    /// A monitor starting from the chamber pressures `p` (A, B) at the start time.
    pub fn new(p: [f64; 2]) -> Self {
        let mut m = CouplingMonitor::default();
        for (w, p) in m.ports.iter_mut().zip(p) {
            w.p_last = p;
        }
        m
    }

    /// After a completed step of length `h`: the message, if a chamber shows the unstable
    /// coupling's signature.
    pub fn observe(&mut self, samples: [StepSample; 2], beta: f64, h: f64) -> Option<String> {
        let mut report = vec![];
        for (k, (w, s)) in self.ports.iter_mut().zip(samples).enumerate() {
            let name = ["A", "B"][k];
            push(&mut w.dp, s.p - w.p_last);
            let q = s.q_in.unwrap_or(0.0);
            push(&mut w.dq, q - w.q_last);
            w.p_last = s.p;
            w.q_last = q;
            w.filled = (w.filled + 1).min(2 * WINDOW as u32);
            if (w.filled as usize) < 2 * WINDOW {
                continue;
            }
            let (before, last) = w.dp.split_at(WINDOW);
            let (m_last, m_before) = (max_abs(last), max_abs(before));
            // Sign changes between the steps that moved the pressure (a chamber held at the
            // vapour floor for a step does not break the pattern).
            let moved: Vec<f64> = last
                .iter()
                .copied()
                .filter(|d| d.abs() > 0.01 * m_last)
                .collect();
            let changes = moved.windows(2).filter(|d| d[0] * d[1] < 0.0).count();
            let unstable = changes >= MIN_SIGN_CHANGES
                && m_last > DP_FLOOR
                && (m_last > GROWTH * m_before || m_last > DP_SATURATED);
            if !unstable {
                continue;
            }
            let mut text = format!(
                "the pressure in chamber {name} oscillates with a period of about {:.1} communication steps and swings by up to {m_last:.3e} Pa per step ({:.3e} Pa in the {WINDOW} steps before): the explicit coupling of port {name} is numerically unstable at the step h = {h:e} s",
                2.0 * (WINDOW - 1) as f64 / changes as f64,
                m_before
            );
            if s.q_in.is_some() {
                let k_est = rms(&w.dq[WINDOW..]) / rms(last);
                if k_est > 0.0 {
                    text += &format!(
                        "; its flow input changes by about {k_est:.2e} m3/s per Pa of it, a loop gain per step K beta h / V_{name} of about {:.2} with V_{name} = {:.3e} m3 (an explicit coupling needs it well below 1)",
                        k_est * beta * h / s.volume,
                        s.volume
                    );
                }
            }
            text += "; shorten the communication step, or couple through TLM ports (port_mode = 1)";
            report.push(text);
        }
        (!report.is_empty()).then(|| report.join("; "))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample(p: f64, q: f64) -> [StepSample; 2] {
        let s = StepSample {
            p,
            q_in: Some(q),
            volume: 1e-6,
        };
        [s, StepSample { p: 50e5, ..s }]
    }

    /// Runs `p(k)` through a fresh monitor; the steps at which it reported.
    fn reports(n: usize, p: impl Fn(usize) -> f64) -> (Vec<usize>, Option<String>) {
        let mut m = CouplingMonitor::new([p(0), 50e5]);
        let (mut at, mut text) = (vec![], None);
        for k in 1..n {
            if let Some(t) = m.observe(sample(p(k), 1e-7 * p(k - 1) / 1e5), 1.2e9, 1e-4) {
                at.push(k);
                text = Some(t);
            }
        }
        (at, text)
    }

    #[test]
    fn growing_oscillations_of_two_and_four_steps_are_reported() {
        // Jacobi lag: period four; Gauss-Seidel: period two; growing 10 % per step.
        for period in [2.0, 4.0] {
            let (at, text) = reports(60, |k| {
                let k = k as f64;
                100e5
                    + 1e4 * 1.1_f64.powf(k) * (2.0 * std::f64::consts::PI * k / period + 0.3).sin()
            });
            assert!(
                !at.is_empty() && at[0] <= 2 * WINDOW + 2,
                "period {period}: {at:?}"
            );
            let text = text.unwrap();
            assert!(
                text.contains("chamber A") && !text.contains("chamber B"),
                "{text}"
            );
            assert!(
                text.contains("port_mode = 1") && text.contains("loop gain"),
                "{text}"
            );
        }
    }

    #[test]
    fn resolved_decaying_or_small_oscillations_are_not_reported() {
        // A large 1.5 kHz oscillation sampled at 10 kHz (6.7 samples per period), growing.
        let (at, _) = reports(400, |k| {
            let k = k as f64;
            100e5
                + 50e5 * (1.0 + 0.001 * k) * (2.0 * std::f64::consts::PI * 1500.0 * k * 1e-4).sin()
        });
        assert!(at.is_empty(), "{at:?}");
        // An unresolved oscillation that decays (loop gain below the stability limit).
        let (at, _) = reports(200, |k| {
            100e5 + 1e6 * 0.9_f64.powi(k as i32) * if k % 2 == 0 { 1.0 } else { -1.0 }
        });
        assert!(at.is_empty(), "{at:?}");
        // Round-off chatter at rest.
        let (at, _) = reports(200, |k| 100e5 + if k % 2 == 0 { 1.0 } else { -1.0 });
        assert!(at.is_empty(), "{at:?}");
    }

    #[test]
    fn a_saturated_oscillation_between_vapour_and_far_above_supply_is_reported() {
        let (at, _) = reports(60, |k| [3e3, 3e3, 380e5, 630e5][k % 4]);
        assert!(at.len() > 30, "{at:?}");
    }
}
