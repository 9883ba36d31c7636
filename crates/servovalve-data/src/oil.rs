//! The data set's oil temperature applied to a parameter set: where the model is
//! configured from a data set (`compare`, `diagnose`, `fit-leakage`), the manifest's
//! `oil_temperature_C` becomes the parameter `T_oil` when the parameter set names an oil
//! grade (`oil_grade` 32 or 46, see `servovalve::elements::oil`). With `oil_grade = 0`
//! the model's oil is the constants `rho`, `mu`; if the manifest's temperature is more
//! than [`WARN_DIFFERENCE_K`] from 40 C, a warning says so. A manifest without a
//! temperature changes nothing.

use servovalve::params::{self, ParamError, Parameters};

use crate::data::Dataset;

/// How far (K) the manifest's temperature may be from 40 C before the constant oil of
/// `oil_grade = 0` is worth a warning.
pub const WARN_DIFFERENCE_K: f64 = 2.0;

/// What applying the manifest's temperature did, as a line for the user.
#[derive(Debug, Clone, PartialEq)]
pub enum OilNote {
    /// `T_oil` was set from the manifest: the grade, the temperature and the oil in force.
    Law(String),
    /// The parameter set keeps the constant oil although the data set's oil is not at 40 C.
    Warning(String),
}

/// Sets `p.T_oil` from the data set's `oil_temperature_C` when `p.oil_grade` is set;
/// otherwise leaves `p` as it is and returns a warning when the temperature is far from
/// 40 C. An error names `T_oil` and `oil_temperature_C` when the manifest's temperature is
/// outside `T_oil`'s range (or names the parameter the set fails on).
pub fn apply_manifest_oil(p: &mut Parameters, ds: &Dataset) -> Result<Option<OilNote>, ParamError> {
    let Some(t_c) = ds.oil_temperature_C else {
        return Ok(None);
    };
    if p.oil_grade == 0 {
        if (t_c - 40.0).abs() <= WARN_DIFFERENCE_K {
            return Ok(None);
        }
        return Ok(Some(OilNote::Warning(format!(
            "the data set's oil is at {t_c} C (oil_temperature_C), but the model's oil is the constants rho = {} kg/m3 and mu = {} Pa s (ISO VG 32 at 40 C by default); give --param oil_grade=32 (or 46) for the density and viscosity at the data set's temperature",
            p.rho, p.mu
        ))));
    }
    let t = t_c + 273.15;
    let def = servovalve::variables::by_name("T_oil").expect("T_oil is a parameter");
    let (min, max) = (def.min.unwrap_or(f64::MIN), def.max.unwrap_or(f64::MAX));
    if !(min..=max).contains(&t) {
        return Err(ParamError::Inconsistent {
            names: "T_oil, oil_temperature_C",
            reason: format!(
                "the data set's oil temperature {t_c} C is outside the range of T_oil ({:.0} to {:.0} C)",
                min - 273.15,
                max - 273.15
            ),
        });
    }
    let before = p.T_oil;
    let given = before != Parameters::default().T_oil && before != t;
    p.T_oil = t;
    let d = params::check(p)?;
    let replaced = if given {
        format!(", in place of T_oil = {:.2} C", before - 273.15)
    } else {
        String::new()
    };
    Ok(Some(OilNote::Law(format!(
        "oil: ISO VG {} at {t_c} C (the data set's oil_temperature_C{replaced}): rho = {:.1} kg/m3, mu = {:.4e} Pa s (Walther's equation, ASTM D341)",
        p.oil_grade, d.rho, d.mu
    ))))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dataset(t: Option<f64>) -> Dataset {
        Dataset {
            dir: "d".into(),
            name: "n".into(),
            synthetic: true,
            supply_pressure_Pa: 211e5,
            tank_pressure_Pa: 1e5,
            oil_temperature_C: t,
            frequency_response: vec![],
            time_series: vec![],
            leakage: vec![],
            warnings: vec![],
        }
    }

    fn graded(g: i32) -> Parameters {
        Parameters {
            oil_grade: g,
            ..Default::default()
        }
    }

    #[test]
    fn without_a_temperature_nothing_changes() {
        for g in [0, 32, 46] {
            let mut p = graded(g);
            assert_eq!(apply_manifest_oil(&mut p, &dataset(None)).unwrap(), None);
            assert_eq!(p, graded(g));
        }
    }

    #[test]
    fn a_grade_takes_the_manifest_temperature() {
        let mut p = graded(46);
        let note = apply_manifest_oil(&mut p, &dataset(Some(60.0))).unwrap();
        assert_eq!(p.T_oil, 333.15);
        let Some(OilNote::Law(s)) = note else {
            panic!("{note:?}")
        };
        assert!(s.contains("ISO VG 46") && s.contains("60 C"), "{s}");
        // The oil in force is colder-than-40-C's opposite: thinner and lighter.
        let d = params::check(&p).unwrap();
        assert!(d.mu < 860.0 * 46e-6 && d.rho < 860.0);
    }

    #[test]
    fn the_constant_oil_warns_only_away_from_40_c() {
        for t in [38.0, 40.0, 42.0] {
            let mut p = graded(0);
            assert_eq!(apply_manifest_oil(&mut p, &dataset(Some(t))).unwrap(), None);
        }
        for t in [37.5, 60.0] {
            let mut p = graded(0);
            let note = apply_manifest_oil(&mut p, &dataset(Some(t))).unwrap();
            assert_eq!(p, graded(0), "the parameters stay");
            let Some(OilNote::Warning(s)) = note else {
                panic!("{note:?}")
            };
            assert!(
                s.contains(&format!("{t} C")) && s.contains("oil_grade=32") && s.contains("rho"),
                "{s}"
            );
        }
    }

    #[test]
    fn a_temperature_outside_t_oil_s_range_is_named() {
        let mut p = graded(32);
        let e = apply_manifest_oil(&mut p, &dataset(Some(150.0)))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("T_oil") && e.contains("oil_temperature_C") && e.contains("150"),
            "{e}"
        );
        assert_eq!(p, graded(32), "unchanged on error");
    }
}
