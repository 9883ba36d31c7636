//! The cylinder's coupling monitor: makes an unstable explicit co-simulation coupling of
//! its chambers visible. The detection is the shared one ([`cosim::monitor`]: an
//! oscillation of the chamber pressure with a period of a few communication steps that
//! grows or swings far); this module words the report from what the cylinder knows: the
//! chamber volume `V` and the bulk modulus give the loop gain per step `K beta h / V`,
//! with the other side's conductance `K ~ rms(dq) / rms(dp)` estimated from the flow inputs
//! over the window (`port_mode = 0`; rough: K changes with the operating point, and the lag
//! with the master).

pub use cosim::monitor::{PortWatch, DP_FLOOR, DP_SATURATED, GROWTH, MIN_SIGN_CHANGES, WINDOW};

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

impl CouplingMonitor {
    /// A monitor starting from the chamber pressures `p` (A, B) at the start time.
    pub fn new(p: [f64; 2]) -> Self {
        CouplingMonitor {
            ports: p.map(|p| PortWatch::new(p, 0.0)),
        }
    }

    /// After a completed step of length `h`: the message, if a chamber shows the unstable
    /// coupling's signature.
    pub fn observe(&mut self, samples: [StepSample; 2], beta: f64, h: f64) -> Option<String> {
        let mut report = vec![];
        for (k, (w, s)) in self.ports.iter_mut().zip(samples).enumerate() {
            let name = ["A", "B"][k];
            let Some(o) = w.observe(s.p, s.q_in) else {
                continue;
            };
            let mut text = format!(
                "the pressure in chamber {name} oscillates with a period of about {:.1} communication steps and swings by up to {:.3e} Pa per step ({:.3e} Pa in the {WINDOW} steps before): the explicit coupling of port {name} is numerically unstable at the step h = {h:e} s",
                o.period_steps, o.swing, o.swing_before
            );
            if let (Some(_), Some(k_est)) = (s.q_in, o.flow_per_pressure) {
                text += &format!(
                    "; its flow input changes by about {k_est:.2e} m3/s per Pa of it, a loop gain per step K beta h / V_{name} of about {:.2} with V_{name} = {:.3e} m3 (an explicit coupling needs it well below 1)",
                    k_est * beta * h / s.volume,
                    s.volume
                );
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
