//! The coupling monitor's detector: the signature of an unstable explicit co-simulation
//! coupling in one port's pressure, seen from one communication step to the next.
//!
//! A pressure/flow coupling through a master that only passes variables is explicit: the
//! flow one side integrates over a communication step `h` was computed by the other side
//! from a pressure one or two communication points old (Gauss-Seidel or Jacobi). If that
//! flow responds to the pressure with a conductance `K = -dq/dp`, the coupling's loop gain
//! per step is `K beta h / V` (V the volume between them); above one the pressure error
//! grows in an oscillation of period two to four communication steps (the lag), which no
//! step of that size can resolve.
//!
//! The signature, per port, over the last [`WINDOW`] communication steps: the pressure
//! change per step changes sign at least [`MIN_SIGN_CHANGES`] times (steps that hardly move
//! the pressure, as at the vapour floor, skipped; a period of about five steps or less:
//! **unresolved**) and its largest magnitude is above [`DP_FLOOR`] and either **grows** (by
//! [`GROWTH`] over the window before) or is above [`DP_SATURATED`] (an oscillation already
//! swinging between the vapour floor and far above any working pressure). A physical
//! oscillation that the step resolves changes sign at most twice in a window; a physical
//! mode the step does not resolve but that decays is not reported either.
//!
//! Each model words its own report from the [`Oscillation`] (the cylinder knows its chamber
//! volume; the valve its own flow conductance): `cylinder::monitor`, `servovalve::valve::monitor`.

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

/// What the monitor remembers of one port: the last two windows of pressure changes and
/// flow changes per step (oldest first).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PortWatch {
    /// The port pressure at the last communication point (Pa).
    pub p_last: f64,
    /// The port flow at the last communication point (m^3/s; 0 where it is not watched).
    pub q_last: f64,
    /// Completed steps seen (saturates at `2 WINDOW`).
    pub filled: u32,
    pub dp: [f64; 2 * WINDOW],
    pub dq: [f64; 2 * WINDOW],
}

/// An unstable coupling's signature in one port's pressure.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Oscillation {
    /// Its period (communication steps).
    pub period_steps: f64,
    /// The largest pressure change per step in the last window and in the one before (Pa).
    pub swing: f64,
    pub swing_before: f64,
    /// The smallest and largest port pressure over the last window (Pa).
    pub p_min: f64,
    pub p_max: f64,
    /// `rms(dq) / rms(dp)` over the last window (m^3/s per Pa), if the flow was watched and
    /// moved.
    pub flow_per_pressure: Option<f64>,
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

impl PortWatch {
    /// A watch starting from the pressure `p` and flow `q` at the start time.
    pub fn new(p: f64, q: f64) -> Self {
        PortWatch {
            p_last: p,
            q_last: q,
            ..PortWatch::default()
        }
    }

    /// After a completed step, with the port's pressure `p` and flow `q` (`None`: not
    /// watched) at its end: the oscillation, if the last window shows the signature.
    pub fn observe(&mut self, p: f64, q: Option<f64>) -> Option<Oscillation> {
        push(&mut self.dp, p - self.p_last);
        let q = q.unwrap_or(0.0);
        push(&mut self.dq, q - self.q_last);
        self.p_last = p;
        self.q_last = q;
        self.filled = (self.filled + 1).min(2 * WINDOW as u32);
        if (self.filled as usize) < 2 * WINDOW {
            return None;
        }
        let (before, last) = self.dp.split_at(WINDOW);
        let (m_last, m_before) = (max_abs(last), max_abs(before));
        // Sign changes between the steps that moved the pressure (a port held at the vapour
        // floor for a step does not break the pattern).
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
            return None;
        }
        // The pressures of the last window, back from the present one.
        let mut p_k = p;
        let (mut lo, mut hi) = (p, p);
        for d in last.iter().rev().take(WINDOW - 1) {
            p_k -= d;
            lo = lo.min(p_k);
            hi = hi.max(p_k);
        }
        let k = rms(&self.dq[WINDOW..]) / rms(last);
        Some(Oscillation {
            period_steps: 2.0 * (WINDOW - 1) as f64 / changes as f64,
            swing: m_last,
            swing_before: m_before,
            p_min: lo,
            p_max: hi,
            flow_per_pressure: (k > 0.0 && k.is_finite()).then_some(k),
        })
    }

    /// Whether a restored watch is one that [`PortWatch::observe`] can produce: finite
    /// values and a step count within `2 WINDOW`.
    pub fn validate(&self, name: &str) -> Result<(), String> {
        if self.filled as usize > 2 * WINDOW {
            return Err(format!(
                "monitor steps {name} = {} above {}",
                self.filled,
                2 * WINDOW
            ));
        }
        let finite = [self.p_last, self.q_last]
            .iter()
            .chain(&self.dp)
            .chain(&self.dq)
            .all(|x| x.is_finite());
        if !finite {
            return Err(format!("monitor {name}: a value is not finite"));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Runs `p(k)` through a fresh watch; the steps at which it reported, and the last report.
    fn reports(n: usize, p: impl Fn(usize) -> f64) -> (Vec<usize>, Option<Oscillation>) {
        let mut w = PortWatch::new(p(0), 0.0);
        let (mut at, mut last) = (vec![], None);
        for k in 1..n {
            if let Some(o) = w.observe(p(k), Some(1e-7 * p(k - 1) / 1e5)) {
                at.push(k);
                last = Some(o);
            }
        }
        (at, last)
    }

    #[test]
    fn growing_oscillations_of_two_and_four_steps_are_reported_with_their_period() {
        // Jacobi lag: period four; Gauss-Seidel: period two; growing 10 % per step.
        for period in [2.0, 4.0] {
            let (at, o) = reports(60, |k| {
                let k = k as f64;
                100e5
                    + 1e4 * 1.1_f64.powf(k) * (2.0 * std::f64::consts::PI * k / period + 0.3).sin()
            });
            assert!(
                !at.is_empty() && at[0] <= 2 * WINDOW + 2,
                "period {period}: {at:?}"
            );
            let o = o.unwrap();
            assert!(
                (o.period_steps - period).abs() <= 0.5 * period,
                "period {period}: {o:?}"
            );
            assert!(o.p_min < 100e5 && o.p_max > 100e5, "{o:?}");
            // dq = 1e-12 dp (one step late): rms ratio 1e-12.
            let k = o.flow_per_pressure.unwrap();
            assert!((k / 1e-12 - 1.0).abs() < 0.3, "{k}");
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
        let (at, o) = reports(60, |k| [3e3, 3e3, 380e5, 630e5][k % 4]);
        assert!(at.len() > 30, "{at:?}");
        let o = o.unwrap();
        assert_eq!((o.p_min, o.p_max), (3e3, 630e5));
    }

    #[test]
    fn forged_watches_are_refused() {
        let mut w = PortWatch::new(1e5, 0.0);
        assert!(w.validate("A").is_ok());
        w.filled = 2 * WINDOW as u32 + 1;
        assert!(w.validate("A").unwrap_err().contains("above"));
        w.filled = 0;
        w.dp[3] = f64::NAN;
        assert!(w.validate("A").unwrap_err().contains("not finite"));
    }
}
