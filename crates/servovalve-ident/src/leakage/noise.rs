//! The noise level of a measured curve, from its own point-to-point scatter (no model).
//!
//! Each point is compared with the least-squares quadratic through its four nearest
//! neighbours in abscissa order (two on each side): a difference-based pseudo-residual in the
//! manner of Gasser, Sroka and Jennen-Steinmetz (1986), one order higher. With `P(x_i) =
//! sum l_j y_j` the quadratic's value, `r_i = y_i - P(x_i)` has variance
//! `(1 + sum l_j^2) sigma^2` for independent noise of SD `sigma` wherever the curve is locally
//! quadratic. Where it is not (a leakage curve's sharp peak at null, the kinks where an edge
//! opens) a few pseudo-residuals carry the curve's shape; the median of the scaled `|r_i|`
//! are dropped by trimming: with `z_i = r_i / sqrt(1 + sum l_j^2)`, the estimate is the
//! mean square of the smallest 80 % of the `|z_i|` over its expectation for normal noise
//! (0.4377 sigma^2), more efficient than a median and as indifferent to a fifth of the points
//! carrying curvature.

/// Estimated SD of the noise on `y` (same unit) for abscissae `x` in any order; `None` with
/// fewer than 7 points or no usable neighbourhood (abscissae too few or all equal).
pub fn noise_sd(x: &[f64], y: &[f64]) -> Option<f64> {
    let mut idx: Vec<usize> = (0..x.len().min(y.len())).collect();
    idx.sort_by(|&i, &j| x[i].total_cmp(&x[j]));
    let mut scaled: Vec<f64> = idx
        .windows(5)
        .filter_map(|w| {
            let xi = x[w[2]];
            let nb = [w[0], w[1], w[3], w[4]];
            let span = x[w[4]] - x[w[0]];
            if span <= 0.0 {
                return None;
            }
            // Least-squares quadratic through the four neighbours, evaluated at x_i: the
            // weights l with P(x_i) = l . y (a row of the hat matrix).
            let u: Vec<f64> = nb.iter().map(|&j| (x[j] - xi) / span).collect();
            let mut a = nalgebra::Matrix3::<f64>::zeros();
            for &t in &u {
                let phi = nalgebra::Vector3::new(1.0, t, t * t);
                a += phi * phi.transpose();
            }
            let inv = a.try_inverse()?;
            // phi(x_i) = (1, 0, 0): l_j = (A^-1 phi_j)_0.
            let l: Vec<f64> = u
                .iter()
                .map(|&t| (inv * nalgebra::Vector3::new(1.0, t, t * t))[0])
                .collect();
            let fit: f64 = l.iter().zip(&nb).map(|(l, &j)| l * y[j]).sum();
            let norm = 1.0 + l.iter().map(|l| l * l).sum::<f64>();
            Some((y[w[2]] - fit).abs() / norm.sqrt())
        })
        .filter(|v| v.is_finite())
        .collect();
    if idx.len() < 7 || scaled.is_empty() {
        return None;
    }
    // The mean square of the smallest 80 %, over its expectation for a standard normal
    // variable, E[Z^2 | |Z| < z_0.9] = 1 - 2 q phi(q) / 0.8 with q = 1.28155.
    scaled.sort_by(f64::total_cmp);
    let keep = ((0.8 * scaled.len() as f64).round() as usize).max(1);
    let ms = scaled[..keep].iter().map(|v| v * v).sum::<f64>() / keep as f64;
    Some((ms / TRIMMED_SECOND_MOMENT).sqrt())
}

/// `E[Z^2 | |Z| < q]` for a standard normal `Z` and `q` its 90 % quantile (the smallest 80 %
/// of `|Z|`): `1 - 2 q phi(q) / 0.8`.
const TRIMMED_SECOND_MOMENT: f64 = 0.437_72;

#[cfg(test)]
mod tests {
    use super::*;
    use servovalve_bench::rng::Rng;

    #[test]
    fn the_scatter_of_a_smooth_curve_gives_the_noise_it_was_given() {
        // A smooth curve with a sharp peak on an uneven grid, noise SD 0.01.
        let mut x: Vec<f64> = (0..61).map(|k| -1.0 + k as f64 / 30.0).collect();
        x.extend((0..21).map(|k| -20.0 + 2.0 * k as f64));
        let f = |x: f64| 1.0 / (1.0 + 4.0 * x * x) + 0.01 * x;
        for (seed, sd) in [(1, 0.01), (2, 0.003)] {
            let mut rng = Rng::new(seed);
            let y: Vec<f64> = x.iter().map(|&x| f(x) + sd * rng.normal()).collect();
            let est = noise_sd(&x, &y).unwrap();
            assert!((est / sd - 1.0).abs() < 0.3, "estimated {est}, true {sd}");
        }
        // Clean: what is left is the curvature bias, small against the noise above.
        let y: Vec<f64> = x.iter().map(|&x| f(x)).collect();
        assert!(noise_sd(&x, &y).unwrap() < 0.002);
        assert_eq!(noise_sd(&x[..6], &y[..6]), None);
    }
}
