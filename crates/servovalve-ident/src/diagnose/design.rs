//! Which further test would determine what these data do not: when an effect parameter of
//! the extended model is known to worse than [`ADVICE_WIDTH`] (its 95 % interval's
//! half-width), the test its separating test names is simulated with the fitted model and
//! the interval it would give, together with these data, is predicted.
//!
//! The fit's posterior precision is `A = J^T J / s^2` (its Jacobian, with the prior rows of
//! a final estimate, and `s^2` its residual variance); a new test with sensitivities `H`
//! (same weighting, the same noise `s` assumed) adds `H^T H / s^2`. The predicted interval is
//! `1.96 sqrt(((A + H^T H / s^2)^-1)_ii)` in the parameter's log coordinate (relative), to
//! first order at the fitted values. One sweep of the new points per parameter, only when
//! an effect parameter is that loosely determined.
//!
//! The tests, by the effect's class: amplitude-dependent effects (hysteresis, friction) at
//! a tenth and three tenths of the smallest measured amplitude over the training
//! frequencies; the lags and the flapper mode at frequencies up to twice the highest
//! measured one, at the measured amplitudes; entrained air at half the lowest supply
//! pressure, the training points again.

use nalgebra::{DMatrix, DVector};

use super::catalogue::TestKind;
use super::fit::{sensitivities, Coord, Setup};
use super::{simulate, CandidateFit, DetectionLimit, EffectId, Point};
use servovalve_data::data::BodePoint;

pub use super::tuning::ADVICE_WIDTH;
use super::tuning::{DETECTION_TRIES, FAILED_SENSITIVITY};

/// A further test and what it would determine.
#[derive(Debug, Clone, PartialEq)]
pub struct TestAdvice {
    /// The test in words.
    pub test: String,
    /// Per effect parameter: its name, the relative 95 % half-width now and with the test
    /// (empty for advice on a verdict that names no effect).
    pub parameters: Vec<(String, f64, f64)>,
    /// What the test would resolve, in words (advice on a verdict that names no effect:
    /// the detection limit it would lower, or the look-alikes it would tell apart).
    pub resolves: Option<String>,
    /// For advice on a verdict without a named effect: the effect whose detection limit is
    /// the loosest, and that limit now and with the test.
    pub detection: Option<DetectionGain>,
}

/// A detection limit now and with a further test (in the parameter's unit; None: not
/// detectable within its range).
#[derive(Debug, Clone, PartialEq)]
pub struct DetectionGain {
    pub effect: EffectId,
    pub parameter: String,
    pub unit: String,
    pub now: Option<f64>,
    pub with_test: Option<f64>,
    pub off_at_max: bool,
}

/// The test for an effect of class `effect` (see the module docs): its points (each at its
/// supply pressure) and its description.
fn test_for(effect: EffectId, setup: &Setup, all: &[Point]) -> (Vec<Point>, String) {
    let freqs = |pts: &[Point]| {
        let mut f: Vec<f64> = pts.iter().map(|p| p.meas.frequency_Hz).collect();
        f.sort_by(f64::total_cmp);
        f.dedup();
        f
    };
    let amps = |pts: &[Point]| {
        let mut a: Vec<f64> = pts.iter().map(|p| p.amplitude_pct).collect();
        a.sort_by(f64::total_cmp);
        a.dedup();
        a
    };
    let cfg = setup.cfg;
    let grid = |a: &[f64], f: &[f64]| -> Vec<Point> {
        a.iter()
            .flat_map(|&amplitude_pct| {
                f.iter().map(move |&frequency_Hz| Point {
                    amplitude_pct,
                    supply_Pa: cfg.p_S,
                    meas: BodePoint {
                        frequency_Hz,
                        gain_dB: 0.0,
                        phase_deg: 0.0,
                    },
                })
            })
            .collect()
    };
    match effect.effect().test {
        TestKind::SmallAmplitude => {
            let a_min = amps(setup.train)[0];
            let a = [a_min / 10.0, 3.0 * a_min / 10.0];
            (
                grid(&a, &freqs(setup.train)),
                format!(
                    "the training frequencies at {} and {} % of the stroke (an amplitude-dependent effect is largest at small amplitude)",
                    a[0], a[1]
                ),
            )
        }
        TestKind::LowerSupply => {
            // Half the lowest supply of the training points, the same points.
            let p_s = setup
                .train
                .iter()
                .map(|p| p.supply_Pa)
                .fold(f64::INFINITY, f64::min);
            let half = 0.5 * (p_s + cfg.p_T);
            (
                setup.train.iter().map(|p| Point { supply_Pa: half, ..*p }).collect(),
                format!(
                    "the training points again at {:.1} bar supply (entrained air softens the oil more at lower pressure)",
                    half / 1e5
                ),
            )
        }
        TestKind::AboveBand => {
            let f_top = freqs(all).last().copied().unwrap_or(1.0);
            let f: Vec<f64> = (1..=4).map(|k| f_top * 2f64.powf(k as f64 / 4.0)).collect();
            (
                grid(&amps(all), &f),
                format!(
                    "4 frequencies from {:.0} to {:.0} Hz at the measured amplitudes (the look-alike lags part above the band)",
                    f[0], f[3]
                ),
            )
        }
    }
}

/// The relative 95 % half-widths `1.96 sqrt(diag(s^2 A^-1))` of coordinates `idx`; None if
/// `A` is singular.
fn half_widths(a: &DMatrix<f64>, s2: f64, idx: &[usize]) -> Option<Vec<f64>> {
    let c = a.clone().cholesky()?.inverse();
    Some(
        idx.iter()
            .map(|&i| 1.96 * (s2 * c[(i, i)]).max(0.0).sqrt())
            .collect(),
    )
}

/// The advice for fit `f` (coordinates `coords`, the effect parameters after the first
/// `k_base`; Jacobian from its intervals), given all measured points `all`; None when every
/// effect parameter is determined to [`ADVICE_WIDTH`] or the fit has no usable Jacobian.
pub(super) fn advise(
    setup: &Setup,
    f: &CandidateFit,
    coords: &[Coord],
    k_base: usize,
    all: &[Point],
) -> Option<TestAdvice> {
    let j = f
        .jacobian
        .as_ref()
        .filter(|j| j.ncols() == coords.len() && coords.len() == f.parameters.len())?;
    let n = f.train_residuals.len();
    let s2 = f.ssr / n.saturating_sub(coords.len()).max(1) as f64;
    let idx: Vec<usize> = (k_base..coords.len()).collect();
    let a = j.transpose() * j;
    let now = half_widths(&a, s2, &idx)?;
    let (loosest, _) = now.iter().enumerate().max_by(|x, y| x.1.total_cmp(y.1))?;
    if now[loosest] <= ADVICE_WIDTH {
        return None;
    }
    let effect = coords[idx[loosest]].par.name;
    let id = super::EFFECTS
        .iter()
        .find(|e| e.parameters.iter().any(|p| p.name == effect))?
        .id;
    let (mut pts, test) = test_for(id, setup, all);
    let cfg = setup.cfg;
    // The fitted model's own responses as the "measurement", so the residuals' phase wraps
    // around the model, not around zero.
    let sim = simulate(&cfg, &[f.model], &pts).remove(0).ok()?;
    for (p, e) in pts.iter_mut().zip(&sim) {
        p.meas.gain_dB = e.gain_error_dB;
        p.meas.phase_deg = e.phase_error_deg;
    }
    let at = Setup {
        cfg,
        train: &pts,
        deg_per_db: setup.deg_per_db,
    };
    let r0 = DVector::zeros(2 * pts.len());
    let h = sensitivities(&at, f, coords, &r0);
    // A failed simulation shows as the barrier residual's huge difference: no advice then.
    if !h
        .iter()
        .all(|x| x.is_finite() && x.abs() < FAILED_SENSITIVITY)
    {
        return None;
    }
    let with = half_widths(&(a + h.transpose() * &h), s2, &idx)?;
    Some(TestAdvice {
        resolves: None,
        detection: None,
        test,
        parameters: idx
            .iter()
            .zip(now.iter().zip(with))
            .map(|(&i, (&a, b))| (coords[i].par.name.to_string(), a, b))
            .collect(),
    })
}

/// How loose a detection limit is: the limit over the effect's typical value (inverted
/// for an effect that vanishes towards its upper bound); infinite when not detectable.
fn looseness(l: &DetectionLimit) -> f64 {
    let typ = l.effect.effect().parameters[0].typical;
    match l.limit {
        Some(v) if l.off_at_max => typ / v,
        Some(v) => v / typ,
        None => f64::INFINITY,
    }
}

/// Advice for a verdict that names no effect (no effect needed, partly explained), at the
/// verdict's model `f` (its training residual scatter `s`): the test of the effect whose
/// detection limit is loosest (relative to its typical value) among those the test would
/// lower (the [`DETECTION_TRIES`] loosest are tried; if none, the loosest, said so), and
/// that limit with the test. The test's points are simulated with `f` and with the effect
/// at its scanned values on top; each scanned value's signature there (base held at `f`,
/// first order) adds to its training signature in quadrature, and the limit is found as
/// for the training data (`diagnose/limits.rs`).
pub(super) fn advise_detection(
    setup: &Setup,
    f: &CandidateFit,
    limits: &[DetectionLimit],
    all: &[Point],
    criterion: super::Criterion,
    margin: f64,
) -> Option<TestAdvice> {
    let mut order: Vec<&DetectionLimit> = limits.iter().filter(|l| l.samples.len() >= 2).collect();
    order.sort_by(|a, b| looseness(b).total_cmp(&looseness(a)));
    let tried: Vec<TestAdvice> = order
        .iter()
        .take(DETECTION_TRIES)
        .filter_map(|l| detection_with_test(setup, f, l, all, criterion, margin))
        .collect();
    let lowers = |a: &TestAdvice| {
        a.detection
            .as_ref()
            .is_some_and(|g| match (g.now, g.with_test) {
                (None, Some(_)) => true,
                (Some(x), Some(y)) if g.off_at_max => y > x,
                (Some(x), Some(y)) => y < x,
                _ => false,
            })
    };
    let pick = tried.iter().position(lowers).unwrap_or(0);
    tried.into_iter().nth(pick)
}

/// The detection limit of `l` with its effect's test added (see [`advise_detection`]).
fn detection_with_test(
    setup: &Setup,
    f: &CandidateFit,
    l: &DetectionLimit,
    all: &[Point],
    criterion: super::Criterion,
    margin: f64,
) -> Option<TestAdvice> {
    let e = l.effect.effect();
    let par = e.parameters[0];
    let vr = servovalve::variables::by_name(par.name)?.vr;
    let (pts, test) = test_for(e.id, setup, all);
    let mut sets = vec![f.model];
    for (theta, _, _) in &l.samples {
        let mut p = f.model;
        p.set_real(vr, par.typical * theta.exp());
        sets.push(p);
    }
    let runs: Vec<DVector<f64>> = simulate(&setup.cfg, &sets, &pts)
        .into_iter()
        .map(|r| r.map(|e| super::fit::weighted(&e, setup.deg_per_db)))
        .collect::<Result<_, _>>()
        .ok()?;
    let n = f.train_residuals.len();
    let s = (f.ssr / n.saturating_sub(f.parameters.len()).max(1) as f64).sqrt();
    let samples: Vec<(f64, f64)> = l
        .samples
        .iter()
        .zip(&runs[1..])
        .map(|((_, m, sig), r)| (*m, (sig * sig + ((r - &runs[0]).norm() / s).powi(2)).sqrt()))
        .collect();
    let t = super::limits::threshold(criterion, margin, n, e.parameters.len());
    let m_max = if par.off_at_max {
        1.0 / par.min
    } else {
        par.max
    };
    let with =
        super::limits::crossing(&samples, t, m_max)
            .map(|m| if par.off_at_max { 1.0 / m } else { m });
    let word = if l.off_at_max { "below" } else { "above" };
    let show = |v: Option<f64>| {
        v.map_or("not within its range".to_string(), |v| {
            format!("{word} {v:.3e} {}", l.unit)
        })
    };
    Some(TestAdvice {
        resolves: Some(format!(
            "for {} ({}), among the effects these data see least: detected now {}, with the test {} (first order, the same noise)",
            l.effect,
            l.parameter,
            show(l.limit),
            show(with)
        )),
        detection: Some(DetectionGain {
            effect: l.effect,
            parameter: l.parameter.clone(),
            unit: l.unit.clone(),
            now: l.limit,
            with_test: with,
            off_at_max: l.off_at_max,
        }),
        test,
        parameters: vec![],
    })
}

/// Advice for an ambiguous verdict whose extended model needs none of its own: the test of
/// the best look-alike's class, and how far the look-alikes `a` and `b` (their extended
/// models) differ there, in units of `a`'s residual scatter (whether it tells them apart:
/// by the same threshold as a detection). None when a model fails on the test's points.
pub(super) fn advise_look_alikes(
    setup: &Setup,
    a: &CandidateFit,
    b: &CandidateFit,
    all: &[Point],
    criterion: super::Criterion,
    margin: f64,
) -> Option<TestAdvice> {
    let class = a.id.members().first().copied().unwrap_or(EffectId::Delay);
    let (pts, test) = test_for(class, setup, all);
    let runs: Vec<DVector<f64>> = simulate(&setup.cfg, &[a.model, b.model], &pts)
        .into_iter()
        .map(|r| r.map(|e| super::fit::weighted(&e, setup.deg_per_db)))
        .collect::<Result<_, _>>()
        .ok()?;
    let n = a.train_residuals.len();
    let s = (a.ssr / n.saturating_sub(a.parameters.len()).max(1) as f64).sqrt();
    let d = (&runs[0] - &runs[1]).norm() / s;
    let t = super::limits::threshold(criterion, margin, n, 1);
    Some(TestAdvice {
        resolves: Some(format!(
            "on these points the extended models of {} and {} differ by {:.1} times the residual scatter (in quadrature over the points; {:.1} would beat the margin): the test {} them apart",
            a.id,
            b.id,
            d,
            t,
            if d >= t { "would tell" } else { "would NOT tell" }
        )),
        detection: None,
        test,
        parameters: vec![],
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use servovalve_bench::frf::SineTestConfig;

    fn pt(a: f64, f: f64) -> Point {
        Point {
            amplitude_pct: a,
            supply_Pa: 211e5,
            meas: BodePoint {
                frequency_Hz: f,
                gain_dB: 0.0,
                phase_deg: 0.0,
            },
        }
    }

    /// One coordinate: the half-width is 1.96 s / sqrt(sum h^2), and a test adds its
    /// squared sensitivities to the precision.
    #[test]
    fn a_test_adds_its_information_to_the_fits() {
        let j = DMatrix::from_row_slice(2, 1, &[3.0, 4.0]);
        let a = j.transpose() * &j;
        let s2: f64 = 0.04;
        let now = half_widths(&a, s2, &[0]).unwrap()[0];
        assert!((now - 1.96 * 0.2 / 5.0).abs() < 1e-12, "{now}");
        let h = DMatrix::from_row_slice(1, 1, &[12.0]);
        let with = half_widths(&(a + h.transpose() * &h), s2, &[0]).unwrap()[0];
        assert!((with - 1.96 * 0.2 / 13.0).abs() < 1e-12, "{with}");
    }

    #[test]
    fn each_effect_class_gets_the_test_its_separating_test_names() {
        let train: Vec<Point> = [10.0, 40.0]
            .iter()
            .flat_map(|&a| [10.0, 100.0].map(|f| pt(a, f)))
            .collect();
        let mut all = train.clone();
        all.push(pt(10.0, 1000.0));
        let setup = Setup {
            cfg: SineTestConfig::fast(211e5, 1e5),
            train: &train,
            deg_per_db: 10.0,
        };
        // Amplitude-dependent: a tenth and three tenths of the smallest amplitude, the
        // training frequencies.
        let (p, _) = test_for(EffectId::Friction, &setup, &all);
        let mut amps: Vec<f64> = p.iter().map(|q| q.amplitude_pct).collect();
        amps.dedup();
        assert_eq!(amps, vec![1.0, 3.0]);
        assert_eq!(p.len(), 4);
        assert!(p.iter().all(|q| q.supply_Pa == 211e5));
        // A lag: four frequencies above the highest measured, up to twice it, at the
        // measured amplitudes.
        let (p, _) = test_for(EffectId::Delay, &setup, &all);
        let f: Vec<f64> = p
            .iter()
            .filter(|q| q.amplitude_pct == 10.0)
            .map(|q| q.meas.frequency_Hz)
            .collect();
        assert_eq!(f.len(), 4);
        assert!(f[0] > 1000.0 && (f[3] - 2000.0).abs() < 1e-9, "{f:?}");
        assert_eq!(p.len(), 8);
        // Air: the training points at the mean of supply and tank pressure.
        let (p, _) = test_for(EffectId::Air, &setup, &all);
        assert_eq!(p.len(), train.len());
        assert!(p.iter().all(|q| q.supply_Pa == 0.5 * (211e5 + 1e5)));
        let c = SineTestConfig::fast(211e5, 1e5).at_supply(0.5 * (211e5 + 1e5));
        assert_eq!((c.p_A, c.p_B), (0.5 * (c.p_S + 1e5), 0.5 * (c.p_S + 1e5)));
    }
}
