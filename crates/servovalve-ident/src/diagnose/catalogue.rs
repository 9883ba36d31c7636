//! The effect catalogue of the diagnosis (issue 17, item 7): one row per effect, keyed by
//! [`EffectId`], with everything the diagnosis knows about it: the parameters it fits (with
//! typical values and bounds), its look-alike class, the test that separates it from its
//! look-alikes and the kind of further test that determines it. Every other module asks
//! this table; an effect's name is a string only at the boundary (the options' candidate
//! list, the JSON and the text), spelled as in the model's catalogue
//! ([`servovalve::effects::EFFECTS`]).
//!
//! A hypothesis ([`Hypothesis`]) is the base model, one effect, or a pair of two (its
//! members in catalogue order; spelled `a+b` at the boundary).

use super::fit::Coord;
use servovalve::variables::by_name;

/// The effects of `effects.md`, in catalogue order (the order of [`EFFECTS`], which is also
/// the order of a pair's members).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum EffectId {
    Delay,
    Eddy,
    Coil,
    Hysteresis,
    FlapperMode,
    Sensor,
    Friction,
    Air,
}

impl EffectId {
    /// Every effect, in catalogue order.
    pub const ALL: [EffectId; 8] = [
        EffectId::Delay,
        EffectId::Eddy,
        EffectId::Coil,
        EffectId::Hysteresis,
        EffectId::FlapperMode,
        EffectId::Sensor,
        EffectId::Friction,
        EffectId::Air,
    ];

    /// The effect's name as in the model's catalogue, the JSON and the text.
    pub const fn name(self) -> &'static str {
        match self {
            EffectId::Delay => "delay",
            EffectId::Eddy => "eddy",
            EffectId::Coil => "coil",
            EffectId::Hysteresis => "hysteresis",
            EffectId::FlapperMode => "flapper_mode",
            EffectId::Sensor => "sensor",
            EffectId::Friction => "friction",
            EffectId::Air => "air",
        }
    }

    /// The effect of this name (None: not an effect of the catalogue).
    pub fn parse(name: &str) -> Option<EffectId> {
        EffectId::ALL.into_iter().find(|e| e.name() == name)
    }

    /// Its row of [`EFFECTS`].
    pub fn effect(self) -> &'static Effect {
        &EFFECTS[self as usize]
    }

    /// The effects that may stand in for it as a member of a pair, in catalogue order (not
    /// itself): the members of its look-alike class and, for a lag, of the other lag class
    /// ([`LookAlike::is_lag`]: delay, eddy, coil and sensor stand in for each other); none
    /// for an effect alone in its class. A pair is searched with each member's stand-ins
    /// (`pairs.rs`), and pairs that differ by a stand-in are look-alike pairs
    /// ([`Hypothesis::look_alike_pair`]).
    pub fn stand_ins(self) -> Vec<EffectId> {
        let c = self.effect().look_alike;
        EffectId::ALL
            .into_iter()
            .filter(|&e| e != self && c != LookAlike::Alone)
            .filter(|e| {
                let d = e.effect().look_alike;
                d == c || (c.is_lag() && d.is_lag())
            })
            .collect()
    }
}

/// An effect compares with its name.
impl PartialEq<&str> for EffectId {
    fn eq(&self, other: &&str) -> bool {
        self.name() == *other
    }
}

impl std::fmt::Display for EffectId {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.pad(self.name())
    }
}

/// A fitted parameter of an effect: its typical value (the scan's centre) and bounds (SI).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EffectParameter {
    pub name: &'static str,
    pub typical: f64,
    pub min: f64,
    pub max: f64,
    /// The effect vanishes towards `max` (the sensor's corner frequency), else towards `min`.
    pub off_at_max: bool,
}

/// An effect's look-alike class: effects whose frequency responses on a band look alike,
/// so that the data may explain them equally well (an ambiguous verdict among them is
/// honest, `servovalve_study::blind`'s acceptance).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum LookAlike {
    /// First-order lags, the eddy-current lag and the coil's (effects.md: not separable
    /// without amplitude dependence, the driver's voltage limit): one class in frequency
    /// responses, so never paired with each other.
    Lag,
    /// Phase lags without (much) gain loss up to the top of the training band: the delay and
    /// the sensor filter.
    Phase,
    /// Amplitude-dependent effects, largest at small amplitude: hysteresis and friction.
    Amplitude,
    /// No look-alike in the catalogue (the flapper mode's resonance, entrained air).
    Alone,
}

impl LookAlike {
    /// The classes with more than one member.
    pub const SHARED: [LookAlike; 3] = [LookAlike::Lag, LookAlike::Amplitude, LookAlike::Phase];

    /// Whether the class's members are one class in frequency responses (not fitted as a
    /// pair; a pair with one member swapped for the other is the same pair in the data).
    pub fn one_in_frequency_response(self) -> bool {
        self == LookAlike::Lag
    }

    /// Whether the class is a lag (the first-order lags, or the phase lags delay and
    /// sensor). Inside a pair the two lag classes stand in for each other (issue 17: a delay
    /// with a flapper mode came out as "eddy+flapper_mode", an eddy lag with one as
    /// "delay+flapper_mode"): what tells a delay from a first-order lag alone (the gain a
    /// first-order lag loses in the band) the other member's parameters take up, a
    /// resonance's gain and phase near its frequency, a filter's peak.
    pub fn is_lag(self) -> bool {
        matches!(self, LookAlike::Lag | LookAlike::Phase)
    }

    /// The class's members, in catalogue order.
    pub fn members(self) -> Vec<EffectId> {
        EffectId::ALL
            .into_iter()
            .filter(|e| e.effect().look_alike == self)
            .collect()
    }
}

/// The kind of further test that determines an effect (`diagnose/design.rs`), in the order
/// its separating test is preferred when either of two effects has one: the more specific
/// test first.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum TestKind {
    /// A tenth and three tenths of the smallest measured amplitude over the training
    /// frequencies (an amplitude-dependent effect is largest at small amplitude).
    SmallAmplitude,
    /// The training points again at half the lowest supply pressure (entrained air).
    LowerSupply,
    /// Frequencies up to twice the highest measured one, at the measured amplitudes (the
    /// lags and the flapper mode part above the band).
    AboveBand,
}

/// A row of the catalogue: an effect of the model's catalogue
/// ([`servovalve::effects::EFFECTS`], which says what it is) with the parameters the
/// diagnosis fits and their search ranges, its look-alikes and its tests.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Effect {
    pub id: EffectId,
    /// The first is the effect's magnitude (scanned, the detection limit's measure, "strong"
    /// when named); any further ones shape its signature (a damping) and start at typical.
    pub parameters: &'static [EffectParameter],
    pub look_alike: LookAlike,
    /// The further test that determines it.
    pub test: TestKind,
    /// The test that separates it from any other effect (None: only the specific ones).
    pub separating: Option<&'static str>,
    /// The tests that separate it from these effects specifically (each pair listed once,
    /// in the row of the earlier effect).
    pub separating_from: &'static [(EffectId, &'static str)],
}

impl Effect {
    /// The effect's name (as in the model's catalogue).
    pub fn name(&self) -> &'static str {
        self.id.name()
    }

    /// What the effect is, from the model's catalogue.
    pub fn description(&self) -> &'static str {
        servovalve::effects::effect(self.id.name()).map_or("", |e| e.description)
    }

    /// Its parameters as fitted coordinates.
    pub(super) fn coords(&self) -> Vec<Coord> {
        self.parameters
            .iter()
            .map(|&par| Coord {
                vr: by_name(par.name)
                    .expect("effect parameters are model parameters")
                    .vr,
                par,
            })
            .collect()
    }
}

const fn par(name: &'static str, typical: f64, min: f64, max: f64) -> EffectParameter {
    EffectParameter {
        name,
        typical,
        min,
        max,
        off_at_max: false,
    }
}

/// The test between the sensor filter and a first-order lag (eddy, coil): they stand in for
/// each other inside a pair.
const SENSOR_FROM_LAG: &str = "frequencies above the fitted band: the sensor filter's phase falls on towards -180 deg (with a gain peak when it is lightly damped), a first-order lag's tends to -90 deg with falling gain";

/// The generic further test, when no row names one.
const GENERIC_TEST: &str = "another amplitude and frequencies above the fitted band";

/// The effects the diagnosis knows, in [`EffectId`] order. Typical values from `effects.md`
/// and the parameters' descriptions. The bound towards "off" (lower, upper for `f_sensor`)
/// puts the effect near the noise of a bench (about 0.3 deg below 500 Hz for tau_d, tau_m =
/// 5 us and f_sensor = 50 kHz) without the cost of ever faster dynamics. Three candidates
/// never quite reduce to the base model, whatever their parameter: the coil's proportional
/// driver leaves a static current error, the hysteresis operator has a fixed 20 us catch-up
/// lag, and the full flapper model (8)-(9) with a small mass still differs from the reduced
/// model (10); the criterion compares them with the base model all the same.
pub const EFFECTS: [Effect; 8] = [
    Effect {
        id: EffectId::Delay,
        parameters: &[par("tau_d", 1e-4, 5e-6, 2e-3)],
        look_alike: LookAlike::Phase,
        test: TestKind::AboveBand,
        separating: None,
        separating_from: &[
            (EffectId::Sensor, "the closed-loop gain peak and the low-frequency phase: the sensor filter in the loop raises a gain peak and leads the phase, a delay changes no gain in open loop"),
            (EffectId::Eddy, "frequencies above the fitted band: a delay's lag grows linearly in frequency without gain loss, a first-order lag tends to -90 deg with falling gain"),
            (EffectId::Coil, "frequencies above the fitted band: a delay's lag grows linearly in frequency without gain loss, the coil's first-order lag tends to -90 deg with falling gain"),
        ],
    },
    Effect {
        id: EffectId::Eddy,
        parameters: &[par("tau_m", 2e-4, 5e-6, 5e-3)],
        look_alike: LookAlike::Lag,
        test: TestKind::AboveBand,
        separating: None,
        separating_from: &[(EffectId::Sensor, SENSOR_FROM_LAG)],
    },
    Effect {
        id: EffectId::Coil,
        parameters: &[par("L_c", 0.05, 1e-3, 1.0)],
        look_alike: LookAlike::Lag,
        test: TestKind::AboveBand,
        separating: None,
        separating_from: &[
            (EffectId::Eddy, "another (larger) amplitude at high frequency: the driver's voltage limit makes the coil's lag grow with amplitude, the eddy lag does not (without that data they are one class)"),
            (EffectId::Sensor, SENSOR_FROM_LAG),
        ],
    },
    Effect {
        id: EffectId::Hysteresis,
        parameters: &[par("w_h", 4e-4, 1e-6, 1e-2)],
        look_alike: LookAlike::Amplitude,
        test: TestKind::SmallAmplitude,
        separating: Some("a smaller amplitude, or a time series: hysteresis is largest at small amplitude, does not depend on frequency and makes odd harmonics"),
        separating_from: &[],
    },
    Effect {
        id: EffectId::FlapperMode,
        // The mode's damping ratio is B_fG / (2 sqrt(k m_f)) with k = 12 K_t + 3 K_r (eq. 8,
        // model.md) = 1.88e6 N/m at the defaults: a ratio of 0.02 at m_f = 1e-4 kg is
        // B_fG = 0.55, of 1 at m_f = 0.1 kg B_fG = 870; hence 0.5 to 1e3 N s/m, inside the
        // declared 0 to 1e6 (which is far wider than any real valve). The default 4 N s/m is a
        // ratio of 0.015 at m_f = 0.01 kg.
        parameters: &[par("m_f", 0.01, 1e-4, 0.1), par("B_fG", 4.0, 0.5, 1e3)],
        look_alike: LookAlike::Alone,
        test: TestKind::AboveBand,
        separating: Some("frequencies around the mode: a resonance raises the gain, then the phase drops fast, at every amplitude alike"),
        separating_from: &[],
    },
    Effect {
        id: EffectId::Sensor,
        // zeta_sensor: the declared minimum 0.05 (a strong peak) to 2 (over-damped), inside
        // the declared 0.05 to 5; typical the declared start 0.7.
        parameters: &[
            EffectParameter {
                off_at_max: true,
                ..par("f_sensor", 1500.0, 100.0, 5e4)
            },
            par("zeta_sensor", 0.7, 0.05, 2.0),
        ],
        look_alike: LookAlike::Phase,
        test: TestKind::AboveBand,
        separating: None,
        separating_from: &[],
    },
    Effect {
        id: EffectId::Friction,
        parameters: &[par("F_c", 2.0, 1e-3, 200.0)],
        look_alike: LookAlike::Amplitude,
        test: TestKind::SmallAmplitude,
        separating: Some("a time series at small amplitude: friction has a threshold (no motion below a minimal command change)"),
        separating_from: &[],
    },
    Effect {
        id: EffectId::Air,
        parameters: &[par("air_fraction", 0.01, 1e-6, 0.2)],
        look_alike: LookAlike::Alone,
        test: TestKind::LowerSupply,
        separating: Some("another supply pressure: entrained air softens the oil at low pressure only"),
        separating_from: &[],
    },
];

/// The candidates tried by default: every effect of `effects.md` (a default diagnosis must be
/// able to find any of them; friction is told from hysteresis by a time series, air by
/// another supply pressure, which the separating tests say).
pub const DEFAULT_CANDIDATES: [&str; 8] = [
    EffectId::Delay.name(),
    EffectId::Eddy.name(),
    EffectId::Coil.name(),
    EffectId::Hysteresis.name(),
    EffectId::FlapperMode.name(),
    EffectId::Sensor.name(),
    EffectId::Friction.name(),
    EffectId::Air.name(),
];

/// The effect with this name.
pub fn effect(name: &str) -> Option<&'static Effect> {
    EffectId::parse(name).map(EffectId::effect)
}

/// Whether two effects are one class in frequency responses (not fitted as a pair).
pub fn one_class(a: EffectId, b: EffectId) -> bool {
    let (ca, cb) = (a.effect().look_alike, b.effect().look_alike);
    ca == cb && ca.one_in_frequency_response()
}

/// The test that separates effects `a` and `b` (None: any other): the specific one of
/// either row first, then the rule of either effect (the one of the more specific test
/// kind, [`TestKind`], then the earlier in the catalogue), else a generic test.
fn between(a: Option<EffectId>, b: Option<EffectId>) -> &'static str {
    let specific = |x: EffectId, y: EffectId| {
        x.effect()
            .separating_from
            .iter()
            .find(|(z, _)| *z == y)
            .map(|(_, t)| *t)
    };
    if let (Some(x), Some(y)) = (a, b) {
        if let Some(t) = specific(x, y).or_else(|| specific(y, x)) {
            return t;
        }
    }
    [a, b]
        .into_iter()
        .flatten()
        .filter_map(|x| x.effect().separating.map(|t| (x.effect().test, x, t)))
        .min_by_key(|(kind, x, _)| (*kind, *x))
        .map_or(GENERIC_TEST, |(_, _, t)| t)
}

/// A hypothesis: the (calibrated) base model, one effect, or a pair of effects (in
/// catalogue order).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Hypothesis {
    Base,
    Single(EffectId),
    Pair(EffectId, EffectId),
}

impl Hypothesis {
    /// The pair of `a` and `b`, its members in catalogue order.
    pub fn pair(a: EffectId, b: EffectId) -> Hypothesis {
        Hypothesis::Pair(a.min(b), a.max(b))
    }

    /// The hypothesis spelled `s` ("base", an effect's name, or "a+b"; the boundary's
    /// spelling); None when it names no effect of the catalogue.
    pub fn parse(s: &str) -> Option<Hypothesis> {
        if s == "base" {
            return Some(Hypothesis::Base);
        }
        match s.split_once('+') {
            None => EffectId::parse(s).map(Hypothesis::Single),
            Some((a, b)) => Some(Hypothesis::pair(EffectId::parse(a)?, EffectId::parse(b)?)),
        }
    }

    /// Its effects (none for the base model).
    pub fn members(self) -> Vec<EffectId> {
        match self {
            Hypothesis::Base => vec![],
            Hypothesis::Single(a) => vec![a],
            Hypothesis::Pair(a, b) => vec![a, b],
        }
    }

    pub fn is_base(self) -> bool {
        self == Hypothesis::Base
    }

    pub fn is_pair(self) -> bool {
        matches!(self, Hypothesis::Pair(..))
    }

    /// Whether it contains effect `e`.
    pub fn has(self, e: EffectId) -> bool {
        self.members().contains(&e)
    }

    /// Its fitted effect coordinates: its members' parameters in turn (none for the base).
    pub(super) fn coords(self) -> Vec<Coord> {
        self.members()
            .into_iter()
            .flat_map(|e| e.effect().coords())
            .collect()
    }

    /// What it is: its members' descriptions joined.
    pub fn description(self) -> String {
        self.members()
            .iter()
            .map(|e| e.effect().description())
            .collect::<Vec<_>>()
            .join("; with ")
    }

    /// Whether two pairs differ only by one member swapped for one of its stand-ins
    /// ([`EffectId::stand_ins`]: coil+flapper_mode, eddy+flapper_mode, delay+flapper_mode
    /// and sensor+flapper_mode; hysteresis+delay and friction+delay).
    pub fn look_alike_pair(self, other: Hypothesis) -> bool {
        if !(self.is_pair() && other.is_pair()) || self == other {
            return false;
        }
        let (ma, mb) = (self.members(), other.members());
        let only_a: Vec<EffectId> = ma.iter().copied().filter(|x| !mb.contains(x)).collect();
        let only_b: Vec<EffectId> = mb.iter().copied().filter(|x| !ma.contains(x)).collect();
        matches!((only_a.as_slice(), only_b.as_slice()), ([x], [y]) if x.stand_ins().contains(y))
    }

    /// The test that would separate this hypothesis from `other` (None: from any other): for
    /// pairs, the test between the members they do not share.
    pub fn separating_test(self, other: Option<Hypothesis>) -> &'static str {
        let first = |h: Hypothesis| h.members().first().copied();
        if self.is_pair() || other.is_some_and(Hypothesis::is_pair) {
            let b = other.map(Hypothesis::members).unwrap_or_default();
            let a = self.members();
            let only_a = a.iter().copied().find(|x| !b.contains(x));
            let only_b = b.iter().copied().find(|x| !a.contains(x));
            return match (only_a, only_b) {
                (Some(x), Some(y)) => between(Some(x), Some(y)),
                (Some(x), None) | (None, Some(x)) => between(Some(x), None),
                (None, None) => GENERIC_TEST,
            };
        }
        between(first(self), other.and_then(first))
    }
}

impl std::fmt::Display for Hypothesis {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Hypothesis::Base => f.pad("base"),
            Hypothesis::Single(a) => f.pad(a.name()),
            Hypothesis::Pair(a, b) => f.pad(&format!("{}+{}", a.name(), b.name())),
        }
    }
}

/// A hypothesis compares with its boundary spelling ("base", "delay", "delay+sensor").
impl PartialEq<&str> for Hypothesis {
    fn eq(&self, other: &&str) -> bool {
        Hypothesis::parse(other) == Some(*self)
    }
}

impl PartialEq<str> for Hypothesis {
    fn eq(&self, other: &str) -> bool {
        Hypothesis::parse(other) == Some(*self)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_table_is_in_effect_id_order_and_every_effect_spells_as_the_model() {
        for (i, e) in EFFECTS.iter().enumerate() {
            assert_eq!(e.id as usize, i);
            assert_eq!(EffectId::parse(e.name()), Some(e.id));
            assert!(
                servovalve::effects::effect(e.name()).is_some(),
                "{}",
                e.name()
            );
        }
        assert_eq!(EffectId::parse("gremlins"), None);
    }

    #[test]
    fn a_hypothesis_is_spelled_as_before_at_the_boundary() {
        for s in [
            "base",
            "delay",
            "flapper_mode",
            "delay+sensor",
            "eddy+flapper_mode",
        ] {
            assert_eq!(Hypothesis::parse(s).unwrap().to_string(), s);
        }
        // A pair's members are in catalogue order, whatever order it is spelled in.
        assert_eq!(
            Hypothesis::parse("sensor+delay"),
            Some(Hypothesis::Pair(EffectId::Delay, EffectId::Sensor))
        );
        assert_eq!(Hypothesis::parse("delay+nothing"), None);
        assert!(Hypothesis::Single(EffectId::Eddy) == "eddy");
    }

    #[test]
    fn the_look_alike_classes_are_those_of_effects_md() {
        use EffectId::*;
        assert_eq!(LookAlike::Lag.members(), [Eddy, Coil]);
        assert_eq!(LookAlike::Phase.members(), [Delay, Sensor]);
        assert_eq!(LookAlike::Amplitude.members(), [Hysteresis, Friction]);
        assert!(one_class(Coil, Eddy) && !one_class(Delay, Sensor));
        let p = |a, b| Hypothesis::pair(a, b);
        assert!(p(Coil, FlapperMode).look_alike_pair(p(Eddy, FlapperMode)));
        // Inside a pair the lags stand in for each other (issue 17's exchanged pairs).
        assert!(p(Delay, FlapperMode).look_alike_pair(p(Eddy, FlapperMode)));
        assert!(p(Sensor, FlapperMode).look_alike_pair(p(Coil, FlapperMode)));
        assert!(p(Hysteresis, Delay).look_alike_pair(p(Friction, Delay)));
        assert!(!p(Delay, FlapperMode).look_alike_pair(p(Delay, Air)));
        assert!(
            !p(Delay, FlapperMode).look_alike_pair(p(Eddy, Air)),
            "two members swapped"
        );
        assert_eq!(Delay.stand_ins(), [Eddy, Coil, Sensor]);
        assert_eq!(Coil.stand_ins(), [Delay, Eddy, Sensor]);
        assert_eq!(Friction.stand_ins(), [Hysteresis]);
        assert!(FlapperMode.stand_ins().is_empty() && Air.stand_ins().is_empty());
    }

    #[test]
    fn the_separating_test_prefers_the_specific_then_the_more_specific_kind() {
        use EffectId::*;
        let s = |a, b: Option<EffectId>| {
            Hypothesis::Single(a).separating_test(b.map(Hypothesis::Single))
        };
        assert!(s(Eddy, Some(Coil)).contains("voltage limit"));
        assert!(s(Sensor, Some(Delay)).contains("gain peak"));
        // Friction's time series before the flapper mode's frequencies, whichever is first.
        assert!(s(FlapperMode, Some(Friction)).contains("threshold"));
        assert!(s(Friction, Some(Hysteresis)).contains("odd harmonics"));
        assert!(s(Air, Some(FlapperMode)).contains("supply pressure"));
        assert_eq!(s(Delay, None), GENERIC_TEST);
    }

    /// The rule before the catalogue was a table searched in this order: the four specific
    /// pairs, then the rules of hysteresis, friction, air and the flapper mode for either
    /// member. Every pair of effects (and each against any) gets the same test.
    #[test]
    fn the_separating_test_of_every_pair_is_the_old_tables() {
        use EffectId::*;
        // Two specific tests are new (issue 17: the sensor filter and a first-order lag
        // stand in for each other inside a pair); the rest as before.
        assert!(between(Some(Sensor), Some(Eddy)).contains("-180 deg"));
        assert!(between(Some(Coil), Some(Sensor)).contains("-180 deg"));
        let new = [(Eddy, Sensor), (Coil, Sensor)];
        let specific = [(Coil, Eddy), (Delay, Sensor), (Delay, Eddy), (Delay, Coil)];
        let either = [Hysteresis, Friction, Air, FlapperMode];
        let rule = |e: EffectId| e.effect().separating.unwrap();
        let old = |a: EffectId, b: Option<EffectId>| -> &'static str {
            if let Some(b) = b {
                if let Some(&(x, y)) = specific
                    .iter()
                    .find(|(x, y)| (*x == a && *y == b) || (*x == b && *y == a))
                {
                    return between(Some(x), Some(y));
                }
            }
            either
                .iter()
                .find(|e| **e == a || Some(**e) == b)
                .map_or(GENERIC_TEST, |e| rule(*e))
        };
        // The specific ones are where the table had them.
        assert!(between(Some(Coil), Some(Eddy)).contains("voltage limit"));
        assert!(between(Some(Delay), Some(Coil)).contains("the coil's first-order lag"));
        assert!(between(Some(Eddy), Some(Delay)).contains("a first-order lag tends"));
        for a in EffectId::ALL {
            assert_eq!(between(Some(a), None), old(a, None), "{a}");
            for b in EffectId::ALL {
                if new.contains(&(a, b)) || new.contains(&(b, a)) {
                    continue;
                }
                assert_eq!(between(Some(a), Some(b)), old(a, Some(b)), "{a} {b}");
            }
        }
    }
}
