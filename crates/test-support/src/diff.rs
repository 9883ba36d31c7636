//! Central differences, the oracle of the analytic Jacobians and directional derivatives:
//! `(f(x + h) - f(x - h)) / 2h`, exact for quadratics, with an error of order `h^2 f'''`.
//! Where the model has a kink inside the stencil (a contact starting, a saturation, a
//! closing land) the derivative is one-sided and no central difference approximates it;
//! the two one-sided differences then disagree, which [`Central::kink`] reports, so that
//! a test can leave such an entry out (and require that to be rare).

/// A central difference and whether the one-sided differences disagree.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Central {
    /// `(plus - minus) / 2h`.
    pub derivative: f64,
    /// The right and left differences differ by more than 1e-4 of their size and by more
    /// than 1e-3 of the central difference: the stencil straddles a kink.
    pub kink: bool,
}

/// The central difference from `plus = f(x + h)`, `at = f(x)`, `minus = f(x - h)`.
pub fn central(plus: f64, at: f64, minus: f64, h: f64) -> Central {
    let right = (plus - at) / h;
    let left = (at - minus) / h;
    let derivative = (plus - minus) / (2.0 * h);
    let kink = (right - left).abs() > 1e-4 * (right.abs() + left.abs()) + 1e-300
        && (right - left).abs() > 1e-3 * derivative.abs().max(1e-300);
    Central { derivative, kink }
}

/// [`central`] entry by entry over vectors of the same length.
pub fn central_all(plus: &[f64], at: &[f64], minus: &[f64], h: f64) -> Vec<Central> {
    assert!(
        plus.len() == at.len() && at.len() == minus.len(),
        "vectors of lengths {}, {}, {}",
        plus.len(),
        at.len(),
        minus.len()
    );
    (0..at.len())
        .map(|i| central(plus[i], at[i], minus[i], h))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_cubic_is_differenced_to_order_h_squared_and_a_kink_is_flagged() {
        // f = x^3 at x = 2: f' = 12, the central error is h^2 (f''' / 6 = 1); the one-sided
        // differences differ by 12 h, less than 1e-4 of their size for these steps.
        let f = |x: f64| x * x * x;
        for h in [1e-4, 3e-5] {
            let c = central(f(2.0 + h), f(2.0), f(2.0 - h), h);
            assert!((c.derivative - 12.0 - h * h).abs() < 1e-9, "{c:?}");
            assert!(!c.kink);
        }
        // |x| at 0: one-sided slopes +1 and -1, central 0.
        let c = central(1e-6, 0.0, 1e-6, 1e-6);
        assert_eq!(c.derivative, 0.0);
        assert!(c.kink);
        // A flat function is no kink.
        assert!(!central(3.0, 3.0, 3.0, 1e-3).kink);
        let v = central_all(&[f(2.01), 1.0], &[f(2.0), 1.0], &[f(1.99), 1.0], 0.01);
        assert_eq!(v.len(), 2);
        assert!((v[0].derivative - 12.0001).abs() < 1e-9 && v[1].derivative == 0.0);
    }
}
