//! The Student-t quantile of the leakage fit's confidence intervals, against known values.

use servovalve_ident::leakage::t_quantile;

fn close(got: f64, want: f64, rel: f64) -> bool {
    ((got - want) / want).abs() <= rel
}

#[test]
fn t_quantile_matches_tabulated_values() {
    // (one-sided level, dof, t): t_quantile takes the two-sided confidence 2 p - 1.
    let table = [
        (0.975, 1, 12.7062047),
        (0.975, 2, 4.30265273),
        (0.975, 5, 2.57058184),
        (0.975, 30, 2.04227246),
        (0.999, 10, 4.14370049),
    ];
    for (p, dof, t) in table {
        let got = t_quantile(2.0 * p - 1.0, dof);
        assert!(close(got, t, 1e-7), "t_{{{p},{dof}}} = {got}, expected {t}");
    }
}

#[test]
fn t_quantile_matches_the_closed_forms_for_one_and_two_dof() {
    for c in [0.5, 0.68, 0.9, 0.95, 0.99, 0.999, 0.99999] {
        // dof 1 (Cauchy): P(|T| <= t) = 2 atan(t) / pi.
        let t1 = (std::f64::consts::FRAC_PI_2 * c).tan();
        assert!(
            close(t_quantile(c, 1), t1, 1e-9),
            "dof 1, confidence {c}: {} vs {t1}",
            t_quantile(c, 1)
        );
        // dof 2: P(|T| <= t) = t / sqrt(2 + t^2).
        let t2 = c * (2.0 / (1.0 - c * c)).sqrt();
        assert!(
            close(t_quantile(c, 2), t2, 1e-9),
            "dof 2, confidence {c}: {} vs {t2}",
            t_quantile(c, 2)
        );
    }
}

#[test]
fn t_quantile_tends_to_the_normal_quantile_and_decreases_with_dof() {
    let z = 1.959963984540054; // two-sided 95 % normal quantile
    let big = t_quantile(0.95, 1_000_000);
    assert!((big - z).abs() < 1e-5 && big > z, "{big}");
    let mut last = f64::INFINITY;
    for dof in 1..200 {
        let t = t_quantile(0.95, dof);
        assert!(t < last && t > z, "dof {dof}: {t}");
        last = t;
    }
}

#[test]
fn t_quantile_of_an_impossible_request_is_nan() {
    assert!(t_quantile(0.95, 0).is_nan());
    assert!(t_quantile(1.0, 5).is_nan());
    assert!(t_quantile(0.0, 5).is_nan());
    assert!(t_quantile(f64::NAN, 5).is_nan());
}
