//! Statistics the identifications need: the Student-t quantile and the regularized
//! incomplete beta function behind it.

/// Two-sided Student-t quantile: the `t > 0` with `P(|T| <= t) = confidence` for `dof`
/// degrees of freedom, accurate to about 1e-12 relative for every `dof >= 1` (NaN when
/// `dof == 0` or `confidence` is not in (0, 1)).
///
/// The two-sided tail of Student's t is a regularized incomplete beta function,
/// `P(|T| > t) = I_x(dof/2, 1/2)` with `x = dof / (dof + t^2)` ([`beta_regularized`]); it
/// decreases strictly in `t`, so `t` is found by bracketing (doubling an upper bound) and
/// bisection to the last bits.
pub fn t_quantile(confidence: f64, dof: usize) -> f64 {
    if dof == 0 || !(confidence > 0.0 && confidence < 1.0) {
        return f64::NAN;
    }
    let v = dof as f64;
    let alpha = 1.0 - confidence;
    // x and 1 - x are both formed directly, so neither loses digits near 0.
    let tail = |t: f64| beta_regularized(v / (v + t * t), t * t / (v + t * t), 0.5 * v, 0.5);
    let (mut lo, mut hi) = (0.0f64, 1.0f64);
    while tail(hi) > alpha {
        lo = hi;
        hi *= 2.0;
        if !hi.is_finite() {
            return f64::INFINITY;
        }
    }
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        if tail(mid) > alpha {
            lo = mid
        } else {
            hi = mid
        }
    }
    0.5 * (lo + hi)
}

/// `ln Gamma(z)` for `z > 0`: the recurrence `Gamma(z) = Gamma(z + 1) / z` up to `z >= 10`,
/// then Stirling's series to the `z^-9` term (truncation below 2e-14 there).
fn ln_gamma(z: f64) -> f64 {
    let (mut z, mut shift) = (z, 1.0f64);
    while z < 10.0 {
        shift *= z;
        z += 1.0;
    }
    let w = 1.0 / (z * z);
    let series = (1.0 / 12.0
        + w * (-1.0 / 360.0 + w * (1.0 / 1260.0 + w * (-1.0 / 1680.0 + w * (1.0 / 1188.0)))))
        / z;
    (z - 0.5) * z.ln() - z + 0.5 * (2.0 * std::f64::consts::PI).ln() + series - shift.ln()
}

/// The regularized incomplete beta function `I_x(a, b)` for `a, b > 0`, `0 <= x <= 1`,
/// given `x` and `y = 1 - x`.
///
/// `I_x(a, b) = x^a (1 - x)^b / (a B(a, b)) / (1 + d_1 / (1 + d_2 / (1 + ...)))` with
/// `d_{2m+1} = -(a + m)(a + b + m) x / ((a + 2m)(a + 2m + 1))` and
/// `d_{2m} = m (b - m) x / ((a + 2m - 1)(a + 2m))`, a continued fraction that converges
/// quickly for `x < (a + 1) / (a + b + 2)`; above, `I_x(a, b) = 1 - I_{1-x}(b, a)`. The
/// fraction is evaluated forwards with the modified Lentz method.
fn beta_regularized(x: f64, y: f64, a: f64, b: f64) -> f64 {
    if x <= 0.0 {
        return 0.0;
    }
    if x >= 1.0 {
        return 1.0;
    }
    if x > (a + 1.0) / (a + b + 2.0) {
        return 1.0 - beta_regularized(y, x, b, a);
    }
    let ln_front = a * x.ln() + b * y.ln() - (ln_gamma(a) + ln_gamma(b) - ln_gamma(a + b));
    const TINY: f64 = 1e-300;
    let guard = |v: f64| if v.abs() < TINY { TINY.copysign(v) } else { v };
    // f = 1 / (1 + d_1 / (1 + d_2 / ...)): Lentz on the fraction 1 + d_1 / (1 + ...).
    let (mut c, mut d) = (1.0, 1.0 / guard(1.0 - (a + b) * x / (a + 1.0)));
    let mut f = d;
    for m in 1..100_000 {
        let m = m as f64;
        for coef in [
            m * (b - m) * x / ((a + 2.0 * m - 1.0) * (a + 2.0 * m)),
            -(a + m) * (a + b + m) * x / ((a + 2.0 * m) * (a + 2.0 * m + 1.0)),
        ] {
            d = 1.0 / guard(1.0 + coef * d);
            c = guard(1.0 + coef / c);
            f *= c * d;
        }
        if (c * d - 1.0).abs() < 1e-16 {
            break;
        }
    }
    (ln_front.exp() * f / a).min(1.0)
}
