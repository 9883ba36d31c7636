//! Lack of fit from the residual's structure, and the noise it is judged against.
//!
//! A model that cannot follow a curve leaves residuals that run in long stretches of one
//! sign along the spool position, even where their size is close to the noise (a fit
//! spreads a systematic misfit over the curve). Two tests see that, both on the residuals
//! ordered by spool position:
//!
//! - **Runs test** (Wald and Wolfowitz 1940) on the residuals' signs: with `n+` positive and
//!   `n-` negative residuals (zeros dropped), `n = n+ + n-`, the number of runs `R` has, for
//!   signs in random order, mean `mu = 2 n+ n- / n + 1` and variance
//!   `sigma^2 = 2 n+ n- (2 n+ n- - n) / (n^2 (n - 1))`; too few runs is structure. The
//!   one-sided p-value is `Phi((R - mu + 1/2) / sigma)` (normal approximation with the
//!   continuity correction). It does not depend on the noise level at all.
//! - **Lag-1 autocovariance against the noise**: `S = sum r_i r_(i+1)` has, for independent
//!   noise of SD `sigma`, mean 0 and SD `sigma^2 sqrt(n - 1)`; `z = S / (sigma^2 sqrt(n-1))`
//!   with the one-sided p-value `1 - Phi(z)`. `sigma` is the curve's noise estimated before
//!   any fit (below), so a structured residual does not inflate its own yardstick as it would
//!   the scale-free autocorrelation `S / sum r_i^2` (reported too).
//!
//! The noise (`curve_noise`): where the curve has repeat measurements (equal spool
//! positions), from their raw scatter, the pooled within-position variance
//! `sum (y - mean)^2 / (N - G)` over `G` positions of `N` points; that uses no model and no
//! neighbour, so curvature cannot enter it. With fewer than `MIN_REPEAT_DOF` degrees of
//! freedom from repeats, from differences of neighbouring points instead, which the curve's
//! bends enter: the result says which source it has, and a difference-based noise may be
//! inflated, which makes the tests against it conservative (they miss more, never alarm
//! more). Two difference estimators are here. Second differences (Gasser, Sroka and
//! Jennen-Steinmetz 1986, [`second_difference_noise`]): each point against the straight
//! line through its two neighbours, `e_i = a y_(i-1) + b y_(i+1) - y_i` with `a + b = 1`,
//! scaled by `1 / sqrt(1 + a^2 + b^2)`; they cancel the slope exactly and the curvature to
//! first order. The one used ([`super::noise_sd`]) is one order higher: each point against
//! the least-squares quadratic through its four neighbours, which cancels the curvature too.
//! On the test curves of `tests/analysis_leakage.rs` (true noise 0.004 l/min) second
//! differences read 0.0039 to 0.0059 l/min, the quadratic 0.0032 to 0.0053: the peak's bend
//! at null enters second differences more. Both keep the smallest 80 % of the scaled
//! pseudo-residuals (a fifth of the points may carry the bends) and divide their mean
//! square by its expectation for normal noise.

/// Fewest degrees of freedom from repeats for the noise to be taken from them (with 10 the
/// SD is known to about 22 %, about what the differences give on 80 points).
pub const MIN_REPEAT_DOF: usize = 10;

/// Where a noise estimate comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NoiseSource {
    /// The raw scatter of repeat measurements at equal spool positions.
    Repeats,
    /// Differences of neighbouring points (may be inflated by the curve's bends).
    Differences,
}

impl NoiseSource {
    pub fn name(self) -> &'static str {
        match self {
            NoiseSource::Repeats => "repeats",
            NoiseSource::Differences => "differences",
        }
    }
}

/// The noise SD of a curve (same unit as the curve), its source and degrees of freedom
/// (for repeats `N - G`; for differences the number of pseudo-residuals, `n - 4`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NoiseEstimate {
    pub sd: f64,
    pub source: NoiseSource,
    pub dof: usize,
}

/// The order of the points by abscissa (ties in their given order).
fn order(x: &[f64]) -> Vec<usize> {
    let mut idx: Vec<usize> = (0..x.len()).collect();
    idx.sort_by(|&i, &j| x[i].total_cmp(&x[j]).then(i.cmp(&j)));
    idx
}

/// Pooled SD of the repeats (points with equal `x`) and its degrees of freedom; `None`
/// without any repeat.
pub fn repeat_noise(x: &[f64], y: &[f64]) -> Option<(f64, usize)> {
    let n = x.len().min(y.len());
    let idx = order(&x[..n]);
    let (mut ss, mut dof) = (0.0, 0usize);
    let mut k = 0;
    while k < idx.len() {
        let mut end = k + 1;
        while end < idx.len() && x[idx[end]] == x[idx[k]] {
            end += 1;
        }
        let g = &idx[k..end];
        if g.len() > 1 {
            let mean = g.iter().map(|&i| y[i]).sum::<f64>() / g.len() as f64;
            ss += g.iter().map(|&i| (y[i] - mean).powi(2)).sum::<f64>();
            dof += g.len() - 1;
        }
        k = end;
    }
    (dof > 0).then(|| ((ss / dof as f64).sqrt(), dof))
}

/// `E[Z^2 | |Z| < q]` for a standard normal `Z` and `q` its 90 % quantile (the smallest 80 %
/// of `|Z|`): `1 - 2 q phi(q) / 0.8`.
const TRIMMED_SECOND_MOMENT: f64 = 0.437_72;

/// Noise SD from second differences (see the module docs) and the number of
/// pseudo-residuals kept; `None` with fewer than 7 points or no usable triple.
pub fn second_difference_noise(x: &[f64], y: &[f64]) -> Option<(f64, usize)> {
    let n = x.len().min(y.len());
    if n < 7 {
        return None;
    }
    let idx = order(&x[..n]);
    let mut scaled: Vec<f64> = idx
        .windows(3)
        .filter_map(|w| {
            let (x0, x1, x2) = (x[w[0]], x[w[1]], x[w[2]]);
            let span = x2 - x0;
            if span <= 0.0 {
                return None;
            }
            let (a, b) = ((x2 - x1) / span, (x1 - x0) / span);
            let e = a * y[w[0]] + b * y[w[2]] - y[w[1]];
            Some(e.abs() / (1.0 + a * a + b * b).sqrt())
        })
        .filter(|v| v.is_finite())
        .collect();
    if scaled.is_empty() {
        return None;
    }
    scaled.sort_by(f64::total_cmp);
    let keep = ((0.8 * scaled.len() as f64).round() as usize).max(1);
    let ms = scaled[..keep].iter().map(|v| v * v).sum::<f64>() / keep as f64;
    Some(((ms / TRIMMED_SECOND_MOMENT).sqrt(), keep))
}

/// The curve's noise: from repeats when they give at least [`MIN_REPEAT_DOF`] degrees of
/// freedom, else from differences of neighbouring points ([`super::noise_sd`]).
pub fn curve_noise(x: &[f64], y: &[f64]) -> Option<NoiseEstimate> {
    if let Some((sd, dof)) = repeat_noise(x, y).filter(|&(_, d)| d >= MIN_REPEAT_DOF) {
        return Some(NoiseEstimate {
            sd,
            source: NoiseSource::Repeats,
            dof,
        });
    }
    let n = x.len().min(y.len());
    super::noise_sd(x, y).map(|sd| NoiseEstimate {
        sd,
        source: NoiseSource::Differences,
        dof: n.saturating_sub(4),
    })
}

/// `P(Z > z)` for a standard normal `Z`: `erfc(z / sqrt 2) / 2`, by the Chebyshev fit of
/// `erfc` in Numerical Recipes (relative error below 1.2e-7 everywhere).
pub fn normal_upper_tail(z: f64) -> f64 {
    if z.is_nan() {
        return f64::NAN;
    }
    let u = z.abs() / std::f64::consts::SQRT_2;
    let t = 1.0 / (1.0 + 0.5 * u);
    let erfc = t
        * (-u * u - 1.265_512_23
            + t * (1.000_023_68
                + t * (0.374_091_96
                    + t * (0.096_784_18
                        + t * (-0.186_288_06
                            + t * (0.278_868_07
                                + t * (-1.135_203_98
                                    + t * (1.488_515_87
                                        + t * (-0.822_152_23 + t * 0.170_872_77)))))))))
            .exp();
    if z >= 0.0 {
        0.5 * erfc
    } else {
        1.0 - 0.5 * erfc
    }
}

/// The runs test on a sequence of residuals (already in spool-position order).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunsTest {
    pub positive: usize,
    pub negative: usize,
    pub runs: usize,
    /// Mean and SD of the number of runs for signs in random order.
    pub expected: f64,
    pub sd: f64,
    /// `(runs - expected + 1/2) / sd`.
    pub z: f64,
    /// One-sided (too few runs).
    pub p_value: f64,
}

/// The runs test of `r` in its given order; `None` unless both signs occur (zeros dropped).
pub fn runs_test(r: &[f64]) -> Option<RunsTest> {
    let signs: Vec<bool> = r.iter().filter(|v| **v != 0.0).map(|v| *v > 0.0).collect();
    let np = signs.iter().filter(|s| **s).count() as f64;
    let nn = signs.len() as f64 - np;
    if np == 0.0 || nn == 0.0 {
        return None;
    }
    let n = np + nn;
    let runs = 1 + signs.windows(2).filter(|w| w[0] != w[1]).count();
    let expected = 2.0 * np * nn / n + 1.0;
    let var = 2.0 * np * nn * (2.0 * np * nn - n) / (n * n * (n - 1.0));
    let sd = var.max(0.0).sqrt();
    let z = if sd > 0.0 {
        ((runs as f64 - expected + 0.5) / sd).min(f64::MAX)
    } else {
        0.0
    };
    Some(RunsTest {
        positive: np as usize,
        negative: nn as usize,
        runs,
        expected,
        sd,
        z,
        p_value: 1.0 - normal_upper_tail(z),
    })
}

/// The lag-1 test of a residual sequence against a noise SD.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Lag1Test {
    /// `sum r_i r_(i+1) / sum r_i^2` (scale-free; reported, not tested).
    pub autocorrelation: f64,
    /// `sum r_i r_(i+1) / (sigma^2 sqrt(n - 1))`.
    pub z: f64,
    /// One-sided (positive correlation).
    pub p_value: f64,
}

/// The lag-1 test of `r` in its given order against the noise SD `sigma`; `None` with
/// fewer than 3 residuals or a non-positive `sigma`.
pub fn lag1_test(r: &[f64], sigma: f64) -> Option<Lag1Test> {
    // A NaN sigma must be refused too.
    #[allow(clippy::neg_cmp_op_on_partial_ord)]
    if r.len() < 3 || !(sigma > 0.0) {
        return None;
    }
    let s: f64 = r.windows(2).map(|w| w[0] * w[1]).sum();
    let ss: f64 = r.iter().map(|v| v * v).sum();
    let z = s / (sigma * sigma * ((r.len() - 1) as f64).sqrt());
    Some(Lag1Test {
        autocorrelation: if ss > 0.0 { s / ss } else { 0.0 },
        z,
        p_value: normal_upper_tail(z),
    })
}

/// Both structure tests on residuals `r` at abscissae `x` (ordered by `x` first) against the
/// noise SD `sigma` (when known).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Structure {
    pub runs: Option<RunsTest>,
    pub lag1: Option<Lag1Test>,
    /// The significance each test is judged at.
    pub alpha: f64,
}

impl Structure {
    pub fn of(x: &[f64], r: &[f64], sigma: Option<f64>, alpha: f64) -> Structure {
        let n = x.len().min(r.len());
        let sorted: Vec<f64> = order(&x[..n]).into_iter().map(|i| r[i]).collect();
        Structure {
            runs: runs_test(&sorted),
            lag1: sigma.and_then(|s| lag1_test(&sorted, s)),
            alpha,
        }
    }
    pub fn runs_fail(&self) -> bool {
        self.runs.is_some_and(|t| t.p_value < self.alpha)
    }
    pub fn lag1_fail(&self) -> bool {
        self.lag1.is_some_and(|t| t.p_value < self.alpha)
    }
    /// Either test fails at `alpha`.
    pub fn fails(&self) -> bool {
        self.runs_fail() || self.lag1_fail()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use servovalve_bench::rng::Rng;

    #[test]
    fn the_runs_statistic_is_the_hand_computed_one() {
        // + + - - - + - + + +  (and a zero, dropped): runs ++|---|+|-|+++ = 5;
        // n+ = 6, n- = 4, n = 10: mu = 2*6*4/10 + 1 = 5.8,
        // sigma^2 = 2*24*(48 - 10) / (100 * 9) = 1824 / 900 = 2.02667.
        let r = [1.0, 2.0, -1.0, -0.5, -3.0, 0.0, 0.1, -0.2, 4.0, 1.0, 2.0];
        let t = runs_test(&r).unwrap();
        assert_eq!((t.positive, t.negative, t.runs), (6, 4, 5));
        assert!((t.expected - 5.8).abs() < 1e-12);
        assert!((t.sd * t.sd - 1824.0 / 900.0).abs() < 1e-12);
        let z = (5.0 - 5.8 + 0.5) / (1824.0f64 / 900.0).sqrt();
        assert!((t.z - z).abs() < 1e-12);
        // Phi(-0.2107) = 0.41656 (tables).
        assert!((t.p_value - 0.41656).abs() < 2e-4, "{}", t.p_value);
        assert!(runs_test(&[1.0, 2.0, 0.0]).is_none());
    }

    #[test]
    fn the_normal_tail_is_the_tabulated_one() {
        for (z, p) in [
            (0.0, 0.5),
            (1.0, 0.158_655_25),
            (1.959_963_98, 0.025),
            (2.326_347_87, 0.01),
            (-1.644_853_63, 0.95),
            (4.0, 3.167_124e-5),
        ] {
            let q = normal_upper_tail(z);
            assert!((q / p - 1.0).abs() < 1e-6, "z {z}: {q} vs {p}");
        }
    }

    #[test]
    fn pure_noise_passes_the_structure_tests_at_the_stated_rate() {
        // 200 seeded sequences of 82 independent normal residuals on an uneven grid (the
        // data-formats sampling), at alpha = 0.05 (so that a wrong size shows in 200):
        // each test's false alarms are Binomial(200, <= 0.05), mean <= 10; P(X > 20) is
        // 1.2e-3 for p = 0.05. At the default alpha = 0.01, P(X > 8) is 2e-4. (The runs
        // test's discrete size is at most alpha here.) Deterministic given the seeds.
        let x: Vec<f64> = (0..61)
            .map(|k| -20e-6 + 40e-6 * k as f64 / 60.0)
            .chain((0..21).map(|k| -400e-6 + 40e-6 * k as f64))
            .collect();
        let (mut runs, mut lag, mut either) = (0, 0, 0);
        let (mut runs_01, mut lag_01) = (0, 0);
        for seed in 0..200u64 {
            let mut rng = Rng::new(1000 + seed);
            let r: Vec<f64> = x.iter().map(|_| 0.004 * rng.normal()).collect();
            let s = Structure::of(&x, &r, Some(0.004), 0.05);
            runs += s.runs_fail() as usize;
            lag += s.lag1_fail() as usize;
            either += s.fails() as usize;
            let d = Structure::of(&x, &r, Some(0.004), 0.01);
            runs_01 += d.runs_fail() as usize;
            lag_01 += d.lag1_fail() as usize;
        }
        assert!(runs <= 20 && lag <= 20, "runs {runs}, lag-1 {lag} of 200");
        assert!(
            runs_01 <= 8 && lag_01 <= 8,
            "at 0.01: {runs_01}, {lag_01} of 200"
        );
        // And they do alarm sometimes (the tests are not vacuous): P(X = 0) = 3.5e-5.
        assert!(runs > 0 && lag > 0, "runs {runs}, lag-1 {lag}");
        assert!(either <= 35, "either {either} of 200");
    }

    #[test]
    fn a_smooth_misfit_at_the_noise_level_fails_both_tests() {
        // A residual of one and a half sine periods over the curve, amplitude 1.5 sigma, plus
        // the noise: its RMS is about 1.5 sigma (a ratio test at 1.5 would not see it).
        let x: Vec<f64> = (0..82).map(|k| k as f64).collect();
        let mut rng = Rng::new(7);
        let r: Vec<f64> = x
            .iter()
            .map(|&x| 1.5 * (x / 82.0 * 3.0 * std::f64::consts::PI).sin() + rng.normal())
            .collect();
        let s = Structure::of(&x, &r, Some(1.0), 0.01);
        assert!(s.runs_fail() && s.lag1_fail(), "{s:?}");
    }

    #[test]
    fn repeats_give_the_noise_without_the_curvature_and_differences_say_so() {
        // A sharply bent curve sampled coarsely, each position measured 3 times.
        let mut x = vec![];
        for k in 0..30 {
            for _ in 0..3 {
                x.push(k as f64 / 29.0);
            }
        }
        let f = |x: f64| (30.0 * (x - 0.5)).abs() + 5.0 * (8.0 * x).sin();
        for (seed, sd) in [(3u64, 0.01), (4, 0.05)] {
            let mut rng = Rng::new(seed);
            let y: Vec<f64> = x.iter().map(|&x| f(x) + sd * rng.normal()).collect();
            let n = curve_noise(&x, &y).unwrap();
            assert_eq!(n.source, NoiseSource::Repeats);
            assert_eq!(n.dof, 60);
            // 60 degrees of freedom: the SD within about 9 % (1 SD); 30 % is > 3 SD.
            assert!((n.sd / sd - 1.0).abs() < 0.3, "{n:?} vs {sd}");
        }
        // Noise-free: the repeats read exactly none; without the repeats the same curve's
        // differences read its bends as noise (flagged by the source).
        let y: Vec<f64> = x.iter().map(|&x| f(x)).collect();
        assert!(curve_noise(&x, &y).unwrap().sd < 1e-12);
        let xs: Vec<f64> = (0..30).map(|k| k as f64 / 29.0).collect();
        let ys: Vec<f64> = xs.iter().map(|&x| f(x)).collect();
        let n = curve_noise(&xs, &ys).unwrap();
        assert_eq!(n.source, NoiseSource::Differences);
        assert!(n.sd > 1e-3, "{n:?}");
        assert!(second_difference_noise(&xs, &ys).unwrap().0 > 1e-3);
    }

    #[test]
    fn second_differences_cancel_a_slope_and_read_the_noise() {
        let x: Vec<f64> = (0..80).map(|k| (k as f64).powf(1.3)).collect();
        // A straight line: exactly zero.
        let y: Vec<f64> = x.iter().map(|&x| 3.0 - 2.0 * x).collect();
        assert!(second_difference_noise(&x, &y).unwrap().0 < 1e-9);
        let mut rng = Rng::new(11);
        let y: Vec<f64> = x
            .iter()
            .map(|&x| 3.0 - 2.0 * x + 0.2 * rng.normal())
            .collect();
        let (sd, _) = second_difference_noise(&x, &y).unwrap();
        assert!((sd / 0.2 - 1.0).abs() < 0.3, "{sd}");
        assert!(second_difference_noise(&x[..6], &y[..6]).is_none());
    }
}
