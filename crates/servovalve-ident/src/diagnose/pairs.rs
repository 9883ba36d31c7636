//! Pairs of effects (`effects.md`, workflow step 4: "and pairs, where one does not explain
//! it all").
//!
//! A hypothesis is one effect or two ([`Hypothesis`]); a pair's members are in the order of
//! [`EFFECTS`], spelled joined by `+` at the boundary (`delay+sensor`, `eddy+flapper_mode`). When a single effect
//! beats the base model by the margin, the pairs tried are the best one with each other one that improves on the base at all (a forward
//! step: a second effect may show little alone, as a flapper mode above the training band),
//! each with its members' stand-ins ([`EffectId::stand_ins`]), and every pair of the
//! [`DiagnoseOptions::pairs`] best ones among those that beat the base by the margin, except pairs that are one class
//! in the data (the catalogue's [`super::LookAlike::Lag`], `catalogue::one_class`); each pair's fit starts from its members' single fits, so it
//! costs a few sweeps. The forward step's pairs are screened before they are fitted: each
//! of the pair's starts (already run: the second effect weak, both at their single fits,
//! the best one weak) changes the best single fit's residuals; the part of that change
//! outside the span of the best fit's Jacobian is what the pair can do that the best fit
//! cannot, and the best non-negative amount of it predicts the pair's criterion (a score
//! test along that secant). A pair whose best prediction is no gain at all ([`PAIR_SCREEN`])
//! is left out (a pair is named only when it gains the whole margin on each member). With the weak
//! start alone the screen is first order and missed the blind study's delay+sensor pair
//! (predicted +2, fitted +52) once the delay alone was fitted tightly; the secant to both
//! single fits keeps it. In the benchmark with a delay hidden all six of the delay's pairs
//! are left out. The information criterion charges the pair
//! for both parameters; the verdict only counts a pair that beats each of its members by the
//! margin ([`eligible`]): when one effect brings the residual down to what is left, the second
//! parameter buys less than the charge and the single effect is kept.

use nalgebra::DVector;

use super::catalogue::one_class;
use super::fit::{Coord, Scanned, Setup};
use super::{CandidateFit, DiagnoseOptions, Effect, EffectId, Hypothesis, EFFECTS};
use servovalve::params::Parameters;

pub use super::tuning::PAIR_SCREEN;
use super::tuning::WEAK_SHARE;

/// The id of the pair of `a` and `b` (effect names), its members in the order of
/// [`EFFECTS`] (the boundary's spelling of [`Hypothesis::pair`]).
pub fn pair_id(a: &str, b: &str) -> String {
    match (EffectId::parse(a), EffectId::parse(b)) {
        (Some(x), Some(y)) => Hypothesis::pair(x, y).to_string(),
        // A name the catalogue does not have goes last, as before.
        (None, Some(_)) => format!("{b}+{a}"),
        _ => format!("{a}+{b}"),
    }
}

/// The effects of a hypothesis id (one, or two for a pair); None for "base" or an unknown id
/// (the boundary's form of [`Hypothesis::members`]).
pub fn members(id: &str) -> Option<Vec<&'static Effect>> {
    match Hypothesis::parse(id)? {
        Hypothesis::Base => None,
        h => Some(h.members().into_iter().map(EffectId::effect).collect()),
    }
}

/// Whether `id` names a pair (the boundary's form of [`Hypothesis::is_pair`]).
pub fn is_pair(id: &str) -> bool {
    id.contains('+')
}

/// The value the first of `fits` that has coordinate `c`'s parameter found for it, in the
/// coordinate (theta = ln(value / typical)); None when none has it.
pub(super) fn found_theta(c: &Coord, fits: &[&CandidateFit]) -> Option<f64> {
    fits.iter()
        .flat_map(|f| &f.parameters)
        .find(|p| p.name == c.par.name)
        .map(|p| (p.value / c.par.typical).ln())
}

/// The start of a hypothesis's fit from earlier fits: each coordinate at the value one of
/// `fits` found for it ([`found_theta`]); None unless every coordinate is found.
pub(super) fn theta_from(coords: &[Coord], fits: &[&CandidateFit]) -> Option<Vec<f64>> {
    coords.iter().map(|c| found_theta(c, fits)).collect()
}

/// Whether a fitted value is on the effect's side of its [`weak`] value (the effect more
/// than a token one).
pub(super) fn strong(c: &Coord, value: f64) -> bool {
    let t = (value / c.par.typical).ln();
    if c.par.off_at_max {
        t < weak(c)
    } else {
        t > weak(c)
    }
}

/// Whether a coordinate is its effect's magnitude (the first of its parameters), not one
/// that shapes its signature (a damping).
pub(super) fn is_magnitude(c: &Coord) -> bool {
    EFFECTS.iter().any(|e| e.parameters[0].name == c.par.name)
}

/// A weak value of an effect parameter, in theta: halfway (in log) from the typical value to
/// the bound where the effect vanishes.
fn weak(c: &Coord) -> f64 {
    let (lo, hi) = c.bounds();
    WEAK_SHARE * if c.par.off_at_max { hi } else { lo }
}

/// A pair to try: its id, its starts, and the forward-step pair whose screen decides it
/// (its own id for the best effect's pairs, that pair's for a look-alike's; None: always
/// fitted).
type PairTry = (Hypothesis, Vec<Vec<f64>>, Option<Hypothesis>);

/// The pairs to try, from the single effects' fits `singles` (best first) and the base
/// model's criterion; per pair, its starts: both members at their single fits, and each
/// member at its single fit with the other weak (a single fit has absorbed all it could, so
/// two of them together may overshoot). Each of the best effect's pairs is searched with
/// each member's stand-ins too ([`EffectId::stand_ins`]: its look-alike class, and for a
/// lag the other lag class; issue 17: with a flapper mode a delay came out as an eddy lag
/// and the true pair was never fitted): the pair of a stand-in that improves on the base
/// model alone with the other member; it goes with the best effect's pair's screen.
fn pairs_to_try(
    singles: &[&CandidateFit],
    base_criterion: f64,
    pool: usize,
    margin: f64,
) -> Vec<PairTry> {
    let good: Vec<&CandidateFit> = singles
        .iter()
        .copied()
        .filter(|f| single(f).is_some() && f.criterion <= base_criterion - margin)
        .collect();
    // The best effect's partners: every other single effect that improves on the base at
    // all (a second member may show little alone: a flapper mode above a short training
    // band, 3 x 8 points, improved on the base by 8 with a delay hidden beside it); the
    // screen leaves out those predicted to gain nothing.
    let improving: Vec<&CandidateFit> = singles
        .iter()
        .copied()
        .filter(|f| single(f).is_some() && f.criterion < base_criterion)
        .filter(|f| good.first().is_some_and(|g| g.id != f.id))
        .collect();
    if pool == 0 {
        return vec![];
    }
    let mut out: Vec<PairTry> = vec![];
    let mut push = |id: Hypothesis, x: &CandidateFit, y: &CandidateFit, screen| {
        if out.iter().any(|t: &PairTry| t.0 == id) {
            return;
        }
        if let Some(starts) = starts_of(id, x, y) {
            out.push((id, starts, screen));
        }
    };
    // A stand-in's single fit, if it improves on the base model at all.
    let fit_of = |e: EffectId| {
        singles
            .iter()
            .copied()
            .find(|s| single(s) == Some(e) && s.criterion < base_criterion)
    };
    for (i, a) in good.iter().enumerate() {
        // The best single effect with every other one that improves on the base (a
        // forward step: the second member may show little alone), the others among the
        // pool.
        let partners = match i {
            0 => &improving[..],
            i if i < pool => &good[i + 1..pool.min(good.len())],
            _ => &[][..],
        };
        let ea = single(a).expect("a single effect");
        for b in partners {
            let eb = single(b).expect("a single effect");
            if one_class(ea, eb) {
                continue;
            }
            let parent = Hypothesis::pair(ea, eb);
            let screen = (i == 0).then_some(parent);
            push(parent, a, b, screen);
            if i != 0 {
                continue;
            }
            for (swapped, kept, kept_fit) in [(ea, eb, *b), (eb, ea, *a)] {
                for x in swapped.stand_ins() {
                    if x == kept || one_class(x, kept) {
                        continue;
                    }
                    if let Some(fx) = fit_of(x) {
                        push(Hypothesis::pair(x, kept), fx, kept_fit, screen);
                    }
                }
            }
        }
    }
    out
}

/// A pair's starts from its members' single fits `a` (first) and `b`: both at their fits,
/// `a` at its fit with `b` weak, `b` at its fit with `a` weak.
fn starts_of(id: Hypothesis, a: &CandidateFit, b: &CandidateFit) -> Option<Vec<Vec<f64>>> {
    let coords = id.coords();
    let both = theta_from(&coords, &[a, b])?;
    let mut starts = vec![both.clone()];
    for keep in [a.id, b.id] {
        let own = keep.coords();
        let t = coords
            .iter()
            .zip(&both)
            .map(|(c, &v)| {
                if !is_magnitude(c) || own.iter().any(|o| o.par.name == c.par.name) {
                    v
                } else {
                    weak(c)
                }
            })
            .collect();
        starts.push(t);
    }
    Some(starts)
}

/// The pairs' starts on the base model `base`, from the single effects' fits `singles` (best
/// first): for each pair the best of its starts (one batch of sweeps), with its residuals
/// there; pairs the model cannot run at any start are left out, and so are the best single
/// effect's pairs predicted to gain nothing ([`predicted_gain`], [`PAIR_SCREEN`]), returned apart with their predicted
/// criterion gain over the best single effect.
pub(super) fn pair_starts(
    setup: &Setup,
    base: &Parameters,
    singles: &[CandidateFit],
    base_criterion: f64,
    opts: &DiagnoseOptions,
) -> (Vec<Scanned>, Vec<(Hypothesis, f64)>) {
    let singles: Vec<&CandidateFit> = singles.iter().collect();
    let tries = pairs_to_try(&singles, base_criterion, opts.pairs, opts.margin);
    let sets: Vec<Parameters> = tries
        .iter()
        .flat_map(|(id, starts, _)| {
            let c = id.coords();
            starts
                .iter()
                .map(move |t| setup.params_at(base, &c, t))
                .collect::<Vec<_>>()
        })
        .collect();
    let mut runs = setup.try_residuals(&sets).into_iter();
    let (mut out, mut skipped): (Vec<Scanned>, Vec<(Hypothesis, f64)>) = (vec![], vec![]);
    for (id, starts, screen) in tries {
        let runs: Vec<Option<DVector<f64>>> = starts
            .iter()
            .map(|_| runs.next().expect("one run per start").ok())
            .collect();
        // The best single effect with the other one weak (its second start): what the
        // other one adds to it; a look-alike's pair goes with the best effect's.
        if let Some(s) = screen {
            let gain = if s == id {
                match singles.first() {
                    Some(b) if runs.iter().all(Option::is_some) => runs
                        .iter()
                        .flatten()
                        .map(|r| predicted_gain(setup, b, r, opts))
                        .fold(f64::NEG_INFINITY, f64::max),
                    _ => f64::INFINITY,
                }
            } else {
                skipped
                    .iter()
                    .find(|k| k.0 == s)
                    .map_or(f64::INFINITY, |k| k.1)
            };
            if gain < PAIR_SCREEN {
                skipped.push((id, gain));
                continue;
            }
        }
        let best_start = starts
            .into_iter()
            .zip(runs)
            .filter_map(|(t, r)| r.map(|r| (t, r)))
            .min_by(|x, y| x.1.norm_squared().total_cmp(&y.1.norm_squared()));
        if let Some((theta0, r0)) = best_start {
            out.push(Scanned {
                id,
                coords: id.coords(),
                theta0,
                r0,
                j0: None,
            });
        }
    }
    (out, skipped)
}

/// How much a second effect could improve the criterion of the best single effect `best`,
/// along one secant (a score test): `r_weak` are the residuals at one of the pair's starts
/// (say the second effect added weak), so `d = r_weak - r` is its direction; the part of `d` that `best`'s own parameters
/// (its Jacobian's columns) cannot make, taken with the best non-negative weight, is what
/// the pair can remove from the residuals `r`. The criterion of those predicted residuals,
/// charged for one more parameter, against `best`'s. Infinite (always worth fitting) when
/// `best` has no Jacobian.
fn predicted_gain(
    setup: &Setup,
    best: &CandidateFit,
    r_weak: &DVector<f64>,
    opts: &DiagnoseOptions,
) -> f64 {
    let Some(j) = best.jacobian.as_ref().filter(|j| j.nrows() == r_weak.len()) else {
        return f64::INFINITY;
    };
    let r = &best.train_residuals;
    let perp = |v: &DVector<f64>| -> DVector<f64> {
        match j.clone().svd(true, true).solve(v, 1e-12) {
            Ok(c) => v - j * c,
            Err(_) => v.clone(),
        }
    };
    let (r_p, d_p) = (perp(r), perp(&(r_weak - r)));
    let dd = d_p.norm_squared();
    if dd <= 0.0 {
        return 0.0;
    }
    let alpha = (-r_p.dot(&d_p) / dd).max(0.0);
    let k = best.parameters.len() + 1;
    let predicted = setup.criterion(opts.criterion, &(r_p + d_p * alpha), k);
    // Against best's criterion with the same structure (its residuals, its parameters).
    setup.criterion(opts.criterion, r, k - 1) - predicted
}

/// Whether a fit may be named: its parameters are strong ([`strong`]: an effect fitted to a
/// token value explains what is left of the residual, a base parameter not calibrated or a
/// misfit of another effect's form, not a cause of its own), and a pair beats each of its
/// members' own fits by the margin (a member that was not fitted counts as not beaten).
pub(super) fn eligible(f: &CandidateFit, fits: &[CandidateFit], margin: f64) -> bool {
    if f.id.is_base() {
        return false;
    }
    // Only each member's magnitude must be strong: a shape parameter (a damping) has no
    // "off" side.
    let all_strong = f.id.coords().iter().filter(|c| is_magnitude(c)).all(|c| {
        f.parameters
            .iter()
            .find(|p| p.name == c.par.name)
            .is_some_and(|p| strong(c, p.value))
    });
    if !f.id.is_pair() {
        return all_strong;
    }
    all_strong
        && f.id.members().into_iter().all(|m| {
            fits.iter()
                .find(|g| g.id == Hypothesis::Single(m))
                .is_some_and(|g| f.criterion <= g.criterion - margin)
        })
}

/// The single effect of a fit (None for the base model or a pair).
pub(super) fn single(f: &CandidateFit) -> Option<EffectId> {
    match f.id {
        Hypothesis::Single(e) => Some(e),
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_pair_id_is_its_members_in_catalogue_order() {
        assert_eq!(pair_id("sensor", "delay"), "delay+sensor");
        assert_eq!(pair_id("delay", "sensor"), "delay+sensor");
        assert_eq!(pair_id("flapper_mode", "eddy"), "eddy+flapper_mode");
        assert_eq!(pair_id("gremlins", "eddy"), "eddy+gremlins");
        assert_eq!(pair_id("gremlins", "imps"), "gremlins+imps");
        let m = members("eddy+flapper_mode").unwrap();
        assert_eq!(
            m.iter().map(|e| e.name()).collect::<Vec<_>>(),
            ["eddy", "flapper_mode"]
        );
        assert!(members("base").is_none());
        assert!(members("delay+nothing").is_none());
        assert_eq!(
            Hypothesis::parse("delay+sensor")
                .unwrap()
                .coords()
                .iter()
                .map(|c| c.par.name)
                .collect::<Vec<_>>(),
            ["tau_d", "f_sensor", "zeta_sensor"]
        );
    }

    use super::super::tests::fit;

    fn fp(name: &str, value: f64) -> crate::diagnose::FittedParameter {
        crate::diagnose::FittedParameter {
            name: name.into(),
            unit: String::new(),
            start: value,
            value,
            sd: None,
            ci: None,
            ci_with_base: None,
            at_bound: false,
        }
    }

    fn pair(id: &str, criterion: f64, values: &[(&str, f64)]) -> CandidateFit {
        let mut f = fit(id, criterion);
        f.parameters = values.iter().map(|&(n, v)| fp(n, v)).collect();
        f
    }

    /// The score test on residuals whose answer is known exactly: the best fit's Jacobian
    /// is the first unit vector, its residuals `r = (0, 1, 0, 1, 0, 1)` (one amplitude,
    /// three points), and the second effect's direction `d` given.
    #[test]
    fn the_pair_screen_predicts_the_least_squares_gain_outside_the_best_fit() {
        use nalgebra::{DMatrix, DVector};
        use servovalve_bench::frf::SineTestConfig;
        use servovalve_data::data::BodePoint;
        let pts: Vec<super::super::Point> = [10.0, 20.0, 40.0]
            .iter()
            .map(|&f| super::super::Point {
                amplitude_pct: 10.0,
                supply_Pa: 211e5,
                meas: BodePoint {
                    frequency_Hz: f,
                    gain_dB: 0.0,
                    phase_deg: 0.0,
                },
            })
            .collect();
        let setup = Setup {
            cfg: SineTestConfig::fast(211e5, 1e5),
            train: &pts,
            deg_per_db: 10.0,
        };
        let opts = DiagnoseOptions::default();
        let mut best = pair("delay", 0.0, &[("tau_d", 1e-4)]);
        best.train_residuals = DVector::from_vec(vec![0.0, 1.0, 0.0, 1.0, 0.0, 1.0]);
        best.jacobian = Some(DMatrix::from_fn(
            6,
            1,
            |i, _| if i == 0 { 1.0 } else { 0.0 },
        ));
        let r = best.train_residuals.clone();
        let gain = |d: [f64; 6]| {
            predicted_gain(&setup, &best, &(&r + DVector::from_vec(d.to_vec())), &opts)
        };
        let bic = (6f64).ln();
        // Outside the Jacobian, d is -r: the pair could remove the whole residual.
        assert!(gain([3.0, -1.0, 0.0, -1.0, 0.0, -1.0]) > 1e3);
        // d is +r outside the Jacobian: only a negative amount of the effect would help.
        assert!((gain([3.0, 1.0, 0.0, 1.0, 0.0, 1.0]) + bic).abs() < 1e-12);
        // Only the second residual is removed: SSR 3 -> 2, 6 ln(3/2) less the charge.
        assert!((gain([3.0, -1.0, 0.0, 0.0, 0.0, 0.0]) - (6.0 * 1.5f64.ln() - bic)).abs() < 1e-12);
        // All of d inside the Jacobian: nothing to gain.
        assert!((gain([3.0, 0.0, 0.0, 0.0, 0.0, 0.0]) - 0.0).abs() < 1e-12);
        // Without a Jacobian the pair is always fitted.
        best.jacobian = None;
        assert_eq!(predicted_gain(&setup, &best, &r, &opts), f64::INFINITY);
    }

    #[test]
    fn a_pair_is_eligible_only_when_it_beats_each_member_by_the_margin() {
        let fits = vec![
            fit("delay", -100.0),
            fit("sensor", -80.0),
            fit("eddy", -90.0),
        ];
        let ds = |c: f64| pair("delay+sensor", c, &[("tau_d", 1e-4), ("f_sensor", 900.0)]);
        assert!(eligible(
            &pair("delay", -100.0, &[("tau_d", 1e-4)]),
            &fits,
            10.0
        ));
        assert!(
            !eligible(&pair("delay", -100.0, &[("tau_d", 1e-5)]), &fits, 10.0),
            "a token delay"
        );
        assert!(eligible(&ds(-110.0), &fits, 10.0));
        assert!(
            !eligible(&ds(-109.0), &fits, 10.0),
            "not by the margin over delay"
        );
        let de = pair(
            "delay+flapper_mode",
            -200.0,
            &[("tau_d", 1e-4), ("m_f", 0.01)],
        );
        assert!(
            !eligible(&de, &fits, 10.0),
            "flapper_mode was not fitted alone"
        );
        // A member at a token value (beyond its weak value: tau_m below sqrt(2e-4 * 5e-6) =
        // 3.2e-5 s, f_sensor above sqrt(1500 * 5e4) = 8.7 kHz) does not make a pair.
        let token = pair("delay+eddy", -200.0, &[("tau_d", 1e-4), ("tau_m", 9e-6)]);
        assert!(!eligible(&token, &fits, 10.0));
        let token = pair(
            "delay+sensor",
            -200.0,
            &[("tau_d", 1e-4), ("f_sensor", 2e4)],
        );
        assert!(!eligible(&token, &fits, 10.0));
        let real = pair("delay+eddy", -200.0, &[("tau_d", 1e-4), ("tau_m", 5e-5)]);
        assert!(eligible(&real, &fits, 10.0));
    }

    #[test]
    fn the_starts_of_a_pair_are_its_members_fits_and_each_with_the_other_weak() {
        let mut a = fit("delay", -100.0);
        let mut b = fit("sensor", -80.0);
        a.parameters = vec![fp("tau_d", 2e-4)];
        b.parameters = vec![fp("f_sensor", 800.0), fp("zeta_sensor", 0.5)];
        let air = fit("air", 5.0); // does not beat the base (criterion 0): not in a pair
        let tries = pairs_to_try(&[&a, &b, &air], 0.0, 4, 10.0);
        assert_eq!(tries.len(), 1);
        let (id, starts, screen) = &tries[0];
        assert_eq!(id.to_string(), "delay+sensor");
        assert_eq!(
            screen.map(|h| h.to_string()).as_deref(),
            Some("delay+sensor"),
            "the best effect's pair is screened"
        );
        let c = id.coords();
        let v = |t: &[f64]| -> Vec<f64> { c.iter().zip(t).map(|(c, &t)| c.value(t)).collect() };
        let close = |x: &[f64], y: &[f64]| x.iter().zip(y).all(|(a, b)| (a / b - 1.0).abs() < 1e-9);
        assert!(close(&v(&starts[0]), &[2e-4, 800.0, 0.5]));
        // Weak: halfway in log from typical to the "off" bound (5 us for tau_d, 50 kHz for
        // f_sensor, whose effect vanishes upwards); the damping keeps its fitted value.
        assert!(close(
            &v(&starts[1]),
            &[2e-4, (1500.0f64 * 5e4).sqrt(), 0.5]
        ));
        assert!(close(
            &v(&starts[2]),
            &[(1e-4f64 * 5e-6).sqrt(), 800.0, 0.5]
        ));
        // One class: eddy and coil are never a pair.
        let (e, k) = (fit("eddy", -50.0), fit("coil", -40.0));
        let (mut e, mut k) = (e, k);
        e.parameters = vec![fp("tau_m", 1e-4)];
        k.parameters = vec![fp("L_c", 0.05)];
        let ids: Vec<Hypothesis> = pairs_to_try(&[&e, &k], 0.0, 4, 10.0)
            .into_iter()
            .map(|t| t.0)
            .collect();
        assert!(ids.is_empty(), "{ids:?}");
        let look_alike_pairs = |a: &str, b: &str| {
            Hypothesis::parse(a)
                .unwrap()
                .look_alike_pair(Hypothesis::parse(b).unwrap())
        };
        assert!(look_alike_pairs("coil+flapper_mode", "eddy+flapper_mode"));
        // Inside a pair every lag stands in for another (issue 17).
        assert!(look_alike_pairs("coil+flapper_mode", "delay+flapper_mode"));
        assert!(!look_alike_pairs("coil+flapper_mode", "coil+air"));
        assert!(!look_alike_pairs("coil+flapper_mode", "coil+flapper_mode"));
        assert!(!look_alike_pairs("eddy+coil", "coil"));
        // The best effect's look-alike of its class pairs with the best one's partners, and
        // goes with the best one's screen.
        let mut m = fit("flapper_mode", -30.0);
        m.parameters = vec![fp("m_f", 0.01), fp("B_fG", 4.0)];
        let tries = pairs_to_try(&[&e, &k, &m], 0.0, 1, 10.0);
        let got: Vec<(String, Option<String>)> = tries
            .iter()
            .map(|t| (t.0.to_string(), t.2.map(|h| h.to_string())))
            .collect();
        assert_eq!(
            got,
            [
                (
                    "eddy+flapper_mode".to_string(),
                    Some("eddy+flapper_mode".to_string())
                ),
                (
                    "coil+flapper_mode".to_string(),
                    Some("eddy+flapper_mode".to_string())
                )
            ]
        );
        // Issue 17: with a flapper mode, a delay's pair is searched with its stand-ins (the
        // eddy lag that improves on the base, if not by the margin), not with one that does
        // not improve on the base at all (the sensor); the flapper mode has none.
        let mut d = fit("delay", -60.0);
        d.parameters = vec![fp("tau_d", 2e-4)];
        let mut e = fit("eddy", -5.0);
        e.parameters = vec![fp("tau_m", 2e-4)];
        let mut s = fit("sensor", 3.0);
        s.parameters = vec![fp("f_sensor", 1e3), fp("zeta_sensor", 0.7)];
        let tries = pairs_to_try(&[&d, &m, &e, &s], 0.0, 3, 10.0);
        let got: Vec<(String, Option<String>)> = tries
            .iter()
            .map(|t| (t.0.to_string(), t.2.map(|h| h.to_string())))
            .collect();
        let screen = Some("delay+flapper_mode".to_string());
        assert_eq!(
            got,
            [
                ("delay+flapper_mode".to_string(), screen.clone()),
                ("eddy+flapper_mode".to_string(), screen),
                // The eddy lag improves on the base, if not by the margin: a partner too.
                ("delay+eddy".to_string(), Some("delay+eddy".to_string()))
            ]
        );
        // The stand-in's start is its own single fit with the other member's.
        let c = tries[1].0.coords();
        let v: Vec<f64> = c
            .iter()
            .zip(&tries[1].1[0])
            .map(|(c, &t)| c.value(t))
            .collect();
        assert!(close(&v, &[2e-4, 0.01, 4.0]), "{v:?}");
    }
}
