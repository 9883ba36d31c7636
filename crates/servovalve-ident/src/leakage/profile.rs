//! Profile-likelihood intervals, where the linearised (Wald) ones mislead.
//!
//! For a coordinate `theta_k` the profile is `P(t) = min SSR` over the other free
//! coordinates with `theta_k = t`, and `tau(t) = sqrt((P(t) - SSR_min) / s^2)`; the interval's
//! end on each side is where `tau` reaches the Student-t quantile. The Wald end
//! `theta_k +- t_q sd_k` is checked first: where `tau` there is within 20 % of `t_q` (the
//! sum of squares is quadratic enough) the Wald end is kept; otherwise the end is sought
//! along the profile, by doubling the step until `tau >= t_q` and regula falsi on `tau`
//! (which is nearly linear in `t`), up to 3 scaled units from the optimum (a factor 20 on a
//! log coordinate, 3 um on a lap): beyond that the side is reported open. Each profile
//! point is a Levenberg-Marquardt fit of the other coordinates from the linear prediction
//! `theta_o + C_ok / C_kk (t - theta_k)`.

use nalgebra::DMatrix;

use super::problem::{minimize, Coord};
use super::LeakageModel;
use servovalve::params::Parameters;

/// One side of an interval, in the coordinate's theta.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct End {
    pub theta: f64,
    /// Found along the profile (not the Wald end).
    pub profiled: bool,
    /// The profile did not reach the quantile within the search range: the side is open.
    pub open: bool,
}

/// What the profiles need: the optimum, its covariance over the free coordinates, `s^2`.
pub(super) struct ProfileSetup<'a> {
    pub model: &'a LeakageModel,
    pub base: &'a Parameters,
    pub coords: &'a [Coord],
    /// Held coordinates (fixed at their theta), `None` for the free ones.
    pub held: &'a [Option<f64>],
    pub theta: &'a [f64],
    pub ssr: f64,
    /// Covariance of the free coordinates, in their order.
    pub cov: &'a DMatrix<f64>,
    pub s2: f64,
    pub tq: f64,
    pub x_s: &'a [f64],
    pub q: &'a [f64],
}

/// Largest distance from the optimum searched (scaled units).
const SEARCH_LIMIT: f64 = 3.0;

impl ProfileSetup<'_> {
    fn free(&self) -> Vec<usize> {
        (0..self.coords.len())
            .filter(|&i| self.held[i].is_none())
            .collect()
    }

    /// `tau` at `theta_k = t`, with the profile's optimum (every coordinate); infinite
    /// where the model refuses.
    fn tau(&self, k: usize, t: f64) -> (f64, Vec<f64>, f64) {
        let free = self.free();
        let kf = free
            .iter()
            .position(|&i| i == k)
            .expect("a free coordinate");
        let mut fixed = self.held.to_vec();
        fixed[k] = Some(t);
        let dt = t - self.theta[k];
        let start: Vec<f64> = (0..self.coords.len())
            .map(|i| match free.iter().position(|&j| j == i) {
                Some(f) if i != k => self.theta[i] + self.cov[(f, kf)] / self.cov[(kf, kf)] * dt,
                _ => self.theta[i],
            })
            .collect();
        let m = minimize(
            self.model,
            self.base,
            self.coords,
            fixed,
            &start,
            self.x_s,
            self.q,
            30,
        );
        let tau = if m.ssr.is_finite() {
            ((m.ssr - self.ssr).max(0.0) / self.s2).sqrt()
        } else {
            f64::INFINITY
        };
        (tau, m.theta, m.ssr)
    }

    /// Both ends of coordinate `k`'s interval; also a point found on the way whose sum of
    /// squares is lower than the optimum's by more than `s^2 / 2` (then the optimum was not
    /// the best: the caller refits from there).
    pub fn interval(&self, k: usize) -> ((End, End), Option<Vec<f64>>) {
        let free = self.free();
        let kf = free
            .iter()
            .position(|&i| i == k)
            .expect("a free coordinate");
        let sd = self.cov[(kf, kf)].max(0.0).sqrt();
        let mut better: Option<Vec<f64>> = None;
        let mut side = |dir: f64| -> End {
            let t_of = |d: f64| self.theta[k] + dir * d;
            let mut eval = |d: f64| {
                let (tau, th, ssr) = self.tau(k, t_of(d));
                if ssr < self.ssr - 0.5 * self.s2 {
                    better.get_or_insert(th);
                }
                tau
            };
            let wald = (self.tq * sd).min(SEARCH_LIMIT);
            // A NaN step must end the profile, which `wald <= 0.0` would let through.
            #[allow(clippy::neg_cmp_op_on_partial_ord)]
            if !(wald > 0.0) {
                return End {
                    theta: self.theta[k],
                    profiled: false,
                    open: false,
                };
            }
            let tau_w = eval(wald);
            let ratio = tau_w / self.tq;
            if (0.8..=1.25).contains(&ratio) && wald < SEARCH_LIMIT {
                return End {
                    theta: t_of(wald),
                    profiled: false,
                    open: false,
                };
            }
            // Bracket [d_lo, d_hi] with tau(d_lo) < t_q <= tau(d_hi).
            let (mut d_lo, mut tau_lo, mut d_hi, mut tau_hi) = if tau_w >= self.tq {
                (0.0, 0.0, wald, tau_w)
            } else {
                let (mut d, mut tau) = (wald, tau_w);
                let (mut d_prev, mut tau_prev) = (wald, tau_w);
                while tau < self.tq {
                    if d >= SEARCH_LIMIT {
                        return End {
                            theta: t_of(SEARCH_LIMIT),
                            profiled: true,
                            open: true,
                        };
                    }
                    d_prev = d;
                    tau_prev = tau;
                    d = (2.0 * d).min(SEARCH_LIMIT);
                    tau = eval(d);
                }
                (d_prev, tau_prev, d, tau)
            };
            for _ in 0..6 {
                let d = if tau_hi.is_finite() {
                    d_lo + (self.tq - tau_lo) / (tau_hi - tau_lo) * (d_hi - d_lo)
                } else {
                    0.5 * (d_lo + d_hi)
                };
                let d = d.clamp(d_lo + 0.05 * (d_hi - d_lo), d_hi - 0.05 * (d_hi - d_lo));
                let tau = eval(d);
                if (tau / self.tq - 1.0).abs() < 0.02 {
                    d_lo = d;
                    d_hi = d;
                    break;
                }
                if tau < self.tq {
                    d_lo = d;
                    tau_lo = tau;
                } else {
                    d_hi = d;
                    tau_hi = tau;
                }
            }
            End {
                theta: t_of(0.5 * (d_lo + d_hi)),
                profiled: true,
                open: false,
            }
        };
        let lo = side(-1.0);
        let hi = side(1.0);
        ((lo, hi), better)
    }
}
