//! The valve's coupling monitor: what a master's plain pressure/flow coupling does to the
//! port pressures the valve is given, seen from one communication step to the next.
//!
//! Coupled to a stiff volume through a master that only passes variables, the valve's
//! flow responds to the pressure it was given with its conductance `K = |dq/dp|`, and the
//! other side turns that flow into the next pressure; with `V` of oil between them the
//! loop gain per step is about `K beta h / V`, and above one the pressures swing in an
//! oscillation of a few communication steps that no step of that size resolves. The
//! cylinder warns of it in its chambers; the valve watches its pressure inputs with the
//! same detector ([`cosim::monitor`]) and words the report from what it knows of itself:
//! its own conductance at the port (the analytic partial derivative of the flow), hence
//! the least volume `K beta h` an explicit coupling at this step needs, and the longest
//! step `V / (K beta)` for a volume. A port pressure below half the oil's vapour pressure
//! (a line cavitates at `p_vap`; the other side's model may floor a little below it) or
//! above `p_max` ([`super::p_max`]) is reported too, once each time it goes there.
//!
//! Watched: the ports whose pressures are plain inputs (`port_mode = 0`: S, T, A and B;
//! `port_mode = 1`: S and T; `port_mode = 2`: none, the TLM ports' delay decouples them).

pub use cosim::monitor::{PortWatch, WINDOW};

/// The ports in the monitor's order.
pub const PORTS: [&str; 4] = ["S", "T", "A", "B"];

/// The watch of the four ports and whether each pressure is outside `[p_vap / 2, p_max]`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ValveMonitor {
    pub ports: [PortWatch; 4],
    pub out_of_range: [bool; 4],
}

/// One port at the end of a communication step: its pressure input and the valve's flow
/// there (sign as the outputs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PortSample {
    pub p: f64,
    pub q: f64,
}

impl ValveMonitor {
    /// A monitor starting from the port pressures and flows `[S, T, A, B]` at the start.
    pub fn new(p: [f64; 4], q: [f64; 4]) -> Self {
        ValveMonitor {
            ports: std::array::from_fn(|k| PortWatch::new(p[k], q[k])),
            out_of_range: [false; 4],
        }
    }

    /// After a completed step of length `h`, with the watched ports' samples (`None`: not
    /// a plain pressure input), the oil's vapour pressure, `p_max`, the bulk modulus
    /// `beta` and the valve's conductance `|dq/dp|` at port `k` (m^3/s per Pa; asked for
    /// only when there is something to report): the warning, if any port shows the
    /// unstable coupling's signature or has just gone outside `[p_vap / 2, p_max]`.
    pub fn observe(
        &mut self,
        samples: [Option<PortSample>; 4],
        (p_vap, p_max, beta): (f64, f64, f64),
        h: f64,
        conductance: &dyn Fn(usize) -> f64,
    ) -> Option<String> {
        let mut report = vec![];
        for (k, s) in samples.iter().enumerate() {
            let Some(s) = s else {
                continue;
            };
            let name = PORTS[k];
            let outside = s.p < 0.5 * p_vap || s.p > p_max;
            if outside && !self.out_of_range[k] {
                report.push(format!(
                    "the pressure input p_{name} = {:.4e} Pa is outside [p_vap / 2, p_max] = [{:e}, {p_max:e}] Pa: a hydraulic line cavitates at the vapour pressure p_vap and cannot go far below it, nor above p_max; a numerically unstable coupling, or a model of the other side without a vapour floor",
                    s.p,
                    0.5 * p_vap
                ));
            }
            self.out_of_range[k] = outside;
            let Some(o) = self.ports[k].observe(s.p, Some(s.q)) else {
                continue;
            };
            let mut text = format!(
                "the pressure input p_{name} oscillates with a period of about {:.1} communication steps between {:.3e} and {:.3e} Pa (up to {:.3e} Pa per step, {:.3e} Pa in the {WINDOW} steps before): the explicit coupling of port {name} is numerically unstable at the step h = {h:e} s",
                o.period_steps, o.p_min, o.p_max, o.swing, o.swing_before
            );
            if o.swing > o.swing_before && o.swing_before > 0.0 {
                text += &format!(
                    ", growing by a factor of about {:.2} per step",
                    (o.swing / o.swing_before).powf(1.0 / WINDOW as f64)
                );
            }
            let k_v = conductance(k);
            if k_v > 0.0 && k_v.is_finite() {
                let v_min = k_v * beta * h;
                text += &format!(
                    "; the valve's flow there changes by {k_v:.3e} m3/s per Pa (|dq_{name}/dp_{name}|), so a master that passes each output one communication point late (Jacobi) needs well over K beta h = {v_min:.3e} m3 ({:.3} cm3 at beta = {beta:.3e} Pa) of oil between the valve and the next stiff element at this step, or for a volume V a step well below V / (K beta); one that sets the new pressures before it reads the valve's flows (Gauss-Seidel) tolerates several times less",
                    v_min * 1e6
                );
            }
            text += "; shorten the communication step, or couple through TLM ports (port_mode = 1 for A and B, 2 for all four)";
            report.push(text);
        }
        (!report.is_empty()).then(|| report.join("; "))
    }

    /// Whether a restored monitor is one that [`ValveMonitor::observe`] can produce.
    pub fn validate(&self) -> Result<(), String> {
        for (w, name) in self.ports.iter().zip(PORTS) {
            w.validate(name)?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const K: f64 = 1e-11;

    fn run(p_a: impl Fn(usize) -> f64, n: usize) -> Vec<(usize, String)> {
        let mut m = ValveMonitor::new([21.1e6, 1e5, p_a(0), 10e6], [0.0; 4]);
        let mut out = vec![];
        for k in 1..n {
            let s = |p: f64| Some(PortSample { p, q: -K * p });
            let samples = [s(21.1e6), s(1e5), s(p_a(k)), s(10e6)];
            if let Some(t) = m.observe(samples, (3e3, 1e9, 1.5e9), 1e-4, &|_| K) {
                out.push((k, t));
            }
        }
        out
    }

    #[test]
    fn a_growing_two_step_oscillation_of_p_a_is_reported_with_the_volume_it_needs() {
        let r = run(
            |k| 100e5 + 1e4 * 1.1_f64.powi(k as i32) * if k % 2 == 0 { 1.0 } else { -1.0 },
            40,
        );
        let (k, text) = &r[0];
        assert!(*k <= 2 * WINDOW + 1, "{k}");
        assert!(
            text.contains("p_A oscillates") && !text.contains("p_B"),
            "{text}"
        );
        assert!(text.contains("period of about 2.0"), "{text}");
        assert!(text.contains("growing by a factor of about 1.10"), "{text}");
        // K beta h = 1e-11 * 1.5e9 * 1e-4 = 1.5e-6 m3.
        assert!(text.contains("1.500e-6 m3 (1.500 cm3"), "{text}");
        assert!(text.contains("port_mode = 1"), "{text}");
    }

    #[test]
    fn steady_or_resolved_pressures_are_not_reported() {
        assert!(run(|_| 100e5, 100).is_empty());
        let r = run(
            |k| 100e5 + 20e5 * (2.0 * std::f64::consts::PI * 500.0 * k as f64 * 1e-4).sin(),
            400,
        );
        assert!(r.is_empty(), "{r:?}");
    }

    #[test]
    fn a_pressure_below_vapour_is_reported_once_each_time_it_goes_there() {
        let r = run(
            |k| {
                if (10..13).contains(&k) || k == 30 {
                    1e3
                } else {
                    100e5
                }
            },
            40,
        );
        let at: Vec<usize> = r
            .iter()
            .filter(|(_, t)| t.contains("outside [p_vap / 2, p_max]"))
            .map(|(k, _)| *k)
            .collect();
        assert_eq!(at, [10, 30]);
        assert!(r[0].1.contains("p_A = 1.0000e3 Pa"), "{}", r[0].1);
    }

    #[test]
    fn unwatched_ports_are_skipped_and_forged_monitors_refused() {
        let mut m = ValveMonitor::new([0.0; 4], [0.0; 4]);
        for _ in 0..50 {
            assert!(m
                .observe([None; 4], (3e3, 1e9, 1.5e9), 1e-4, &|_| K)
                .is_none());
        }
        assert!(m.validate().is_ok());
        m.ports[2].q_last = f64::INFINITY;
        assert!(m.validate().unwrap_err().contains("A"));
    }
}
