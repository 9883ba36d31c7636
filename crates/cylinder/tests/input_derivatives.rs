//! First-order input interpolation in the cylinder model against exact solutions: a flow
//! ramp `q_A(t) = q0 + a t` into a blocked chamber A (the piston held by the heaviest
//! mass the range allows, the chambers balanced at the start, so its motion changes the
//! volume by under 2e-9 of the injected volume) raises its pressure by
//! `(beta / V_A) (q0 t + a t^2 / 2)` at constant bulk modulus; a wave-variable ramp `c_A(t) = c0 + a t` at a TLM port charges the same
//! chamber as the linear ODE `tau dp/dt = c(t) - p`, `tau = V_A Zc_A / beta`, solved in
//! closed form. Then the rules: held inputs are untouched by derivatives that were reset
//! or set to zero (bit for bit), setting the inputs resets the derivatives, records carry
//! them, a TLM impedance extrapolated to zero is refused before the step starts.

use cylinder::{Cylinder, Inputs, Parameters};

const BAR: f64 = 1e5;

/// Chamber A blocked: no leakage, no friction, the heaviest mass the range allows at
/// mid-stroke, chamber A at 50 bar and chamber B at the pressure that balances it.
fn blocked(port_mode: i32) -> Parameters {
    Parameters {
        port_mode,
        init_mode: 1,
        p_A0: 50.0 * BAR,
        m: 1e9,
        B_v: 0.0,
        F_c: 0.0,
        C_int: 0.0,
        C_ext: 0.0,
        rtol: 1e-9,
        ..Parameters::default()
    }
}

fn started(p: Parameters, u: Inputs) -> Cylinder {
    let mut c = Cylinder::new(p).unwrap();
    c.set_inputs(u).unwrap();
    c.initialize(0.0).unwrap();
    c
}

/// The volume of chamber A at the start (x_0 from the parameters).
fn v_a(c: &Cylinder) -> f64 {
    c.parameters().V_A0 + c.derived().A_A * c.parameters().x_0
}

const Q0: f64 = 5e-6; // m^3/s
const RAMP: f64 = 1e-2; // m^3/s^2: q_A triples over 1 ms
const H: f64 = 1e-4;

/// p_A - p_A0 after each of ten communication steps of the flow ramp: with `per_step`
/// the importer sets the value and the derivative at every communication point (as a
/// master does), otherwise the derivative once at t = 0.
fn flow_ramp(per_step: bool, with_rate: bool) -> (Vec<f64>, f64) {
    let mut c = started(
        blocked(0),
        Inputs {
            q_A: Q0,
            ..Inputs::default()
        },
    );
    let p0 = c.outputs().p_A;
    let mut rise = vec![];
    for k in 0..10 {
        let t = k as f64 * H;
        if per_step || k == 0 {
            c.set_inputs(Inputs {
                q_A: Q0 + RAMP * t,
                ..Inputs::default()
            })
            .unwrap();
            if with_rate {
                c.set_input_derivatives(&Inputs {
                    q_A: RAMP,
                    ..Inputs::ZERO
                })
                .unwrap();
            }
        }
        c.advance_to(t + H).unwrap();
        rise.push(c.outputs().p_A - p0);
    }
    (rise, v_a(&c))
}

#[test]
fn a_flow_ramp_into_a_blocked_chamber_raises_its_pressure_as_the_integral_of_the_ramp() {
    let beta = blocked(0).beta;
    for per_step in [false, true] {
        let (rise, v) = flow_ramp(per_step, true);
        for (k, dp) in rise.iter().enumerate() {
            let t = (k + 1) as f64 * H;
            let exact = beta / v * (Q0 * t + RAMP * t * t / 2.0);
            assert!(
                (dp - exact).abs() <= 5e-9 * exact,
                "per_step {per_step}, t = {t}: {dp} Pa against {exact} Pa"
            );
        }
    }
    // Held over each step (no derivative), the same ramp misses the quadratic term by
    // beta / V * a H^2 / 2 per step: the check above can fail.
    let (held, v) = flow_ramp(true, false);
    let t = 10.0 * H;
    let exact = beta / v * (Q0 * t + RAMP * t * t / 2.0);
    let lag = exact - held[9];
    let expected_lag = beta / v * RAMP * H * t / 2.0;
    assert!(
        (lag - expected_lag).abs() <= 1e-6 * expected_lag,
        "held: {lag} Pa lag, {expected_lag} Pa expected"
    );
    assert!(
        lag > 1e6 * 5e-9 * exact,
        "the lag {lag} Pa is far above the tolerance"
    );
}

#[test]
fn a_wave_variable_ramp_at_a_tlm_port_charges_the_chamber_as_the_closed_form() {
    let zc = 1e12; // Pa s/m^3: tau of a few tenths of a millisecond
    let (c0, rate) = (60.0 * BAR, 2e9); // Pa, Pa/s: 20 bar over 1 ms
    let u = Inputs {
        c_A: c0,
        Zc_A: zc,
        c_B: 50.0 * BAR,
        Zc_B: zc,
        ..Inputs::default()
    };
    let mut c = started(blocked(1), u);
    let p0 = c.outputs().p_A;
    let tau = v_a(&c) * zc / c.parameters().beta;
    c.set_input_derivatives(&Inputs {
        c_A: rate,
        ..Inputs::ZERO
    })
    .unwrap();
    for k in 1..=10 {
        let t = k as f64 * H;
        c.advance_to(t).unwrap();
        // tau p' = c0 + a t - p, p(0) = p0.
        let exact = c0 + rate * (t - tau) + (p0 - c0 + rate * tau) * (-t / tau).exp();
        let y = c.outputs();
        assert!(
            (y.p_A - exact).abs() <= 1e-6 * (exact - p0),
            "t = {t}: {} Pa against {exact} Pa",
            y.p_A
        );
        // The port flow's feed-through follows the extrapolated wave variable.
        let c_now = c0 + rate * t;
        assert_eq!(c.inputs_now().c_A, c_now);
        assert!(
            (c_now + zc * y.q_A_tlm - y.p_A).abs() <= 1e-9 * y.p_A,
            "p = c + Zc q at t = {t}"
        );
    }
}

/// x, v, p_A, p_B and the port flow after 20 steps, as bits.
fn trajectory(c: &mut Cylinder) -> Vec<u64> {
    let (mut bits, t0) = (vec![], c.time());
    for k in 1..=20 {
        c.advance_to(t0 + k as f64 * H).unwrap();
        let y = c.outputs();
        bits.extend([y.x_p, y.v_p, y.p_A, y.p_B, y.q_A_tlm].map(f64::to_bits));
    }
    bits
}

#[test]
fn held_inputs_are_unchanged_bit_for_bit_by_zero_or_reset_derivatives() {
    for port_mode in [0, 1] {
        let u = Inputs {
            q_A: 2e-5,
            q_B: -1e-5,
            c_A: 80e5,
            Zc_A: 5e10,
            Zc_B: 5e10,
            F_L: 500.0,
            ..Inputs::default()
        };
        let p = Parameters {
            port_mode,
            ..Parameters::default()
        };
        let held = trajectory(&mut started(p, u));
        let mut zero = started(p, u);
        zero.set_input_derivatives(&Inputs::ZERO).unwrap();
        assert_eq!(
            trajectory(&mut zero),
            held,
            "port_mode {port_mode}: zero derivatives"
        );
        let mut reset = started(p, u);
        reset
            .set_input_derivatives(&Inputs {
                q_A: 1.0,
                c_A: 1e9,
                F_L: 1e6,
                ..Inputs::ZERO
            })
            .unwrap();
        reset.set_inputs(u).unwrap();
        assert_eq!(
            reset.input_derivatives(),
            Inputs::ZERO,
            "set_inputs resets the derivatives"
        );
        assert_eq!(
            trajectory(&mut reset),
            held,
            "port_mode {port_mode}: derivatives reset"
        );
    }
}

#[test]
fn a_record_carries_the_derivatives_and_continues_bit_for_bit() {
    let mut c = started(
        blocked(0),
        Inputs {
            q_A: Q0,
            ..Inputs::default()
        },
    );
    c.set_input_derivatives(&Inputs {
        q_A: RAMP,
        F_L: 1e5,
        ..Inputs::ZERO
    })
    .unwrap();
    c.advance_to(3.0 * H).unwrap();
    let rec = c.save();
    assert_eq!((rec.inputs.rates.q_A, rec.inputs.t), (RAMP, 0.0));
    let first = trajectory(&mut c.clone());
    let mut other = started(Parameters::default(), Inputs::default());
    other.restore(&rec).unwrap();
    assert_eq!(other.inputs_now(), c.inputs_now());
    assert_eq!(trajectory(&mut other), first);
    // A record whose held inputs are dated before its state is not one that save writes.
    let mut bad = rec.clone();
    bad.inputs.rates = Inputs::ZERO;
    let e = other.restore(&bad).unwrap_err();
    assert!(e.to_string().contains("t_inputs"), "{e}");
    let mut bad = rec.clone();
    bad.inputs.t = rec.t + 1.0;
    assert!(other
        .restore(&bad)
        .unwrap_err()
        .to_string()
        .contains("after"));
}

/// Issue 18, F3: an input extrapolated with its derivative is clamped into its declared
/// range, as a value set outside it is; a TLM impedance heading for zero stops at its
/// declared minimum (1e3 Pa s/m3 in the XML) and the step goes on.
#[test]
fn a_tlm_impedance_extrapolated_below_its_range_is_clamped_to_its_declared_minimum() {
    let zc_min = cylinder::variables::VARIABLES
        .iter()
        .find(|d| d.name == "Zc_A")
        .and_then(|d| d.min)
        .unwrap();
    assert_eq!(zc_min, 1e3, "the declared minimum of Zc_A");
    let u = Inputs {
        Zc_A: 1e10,
        Zc_B: 1e10,
        ..Inputs::default()
    };
    let mut c = started(
        Parameters {
            port_mode: 1,
            ..Parameters::default()
        },
        u,
    );
    // Zc_A would reach zero at t = 1 ms.
    c.set_input_derivatives(&Inputs {
        Zc_A: -1e13,
        ..Inputs::ZERO
    })
    .unwrap();
    c.advance_to(5.0 * H).unwrap();
    // By hand: 1e10 - 1e13 * 5e-4 = 5e9.
    assert_eq!(c.inputs_now().Zc_A, 1e10 - 1e13 * 5.0 * H);
    let w = c.held_inputs().leaving_range(5.0 * H, 15.0 * H).unwrap();
    assert!(w.contains("Zc_A") && w.contains("clamped to 1e3"), "{w}");
    c.advance_to(15.0 * H).unwrap();
    assert_eq!(c.inputs_now().Zc_A, zc_min);
    assert!(c.non_physical().is_none(), "{:?}", c.non_physical());
    // Flow ports do not use the impedances: no refusal there.
    let mut f = started(Parameters::default(), u);
    f.set_input_derivatives(&Inputs {
        Zc_A: -1e13,
        ..Inputs::ZERO
    })
    .unwrap();
    f.advance_to(15.0 * H).unwrap();
    let e = f
        .set_input_derivatives(&Inputs {
            q_A: f64::NAN,
            ..Inputs::ZERO
        })
        .unwrap_err();
    assert!(e.to_string().contains("q_A"), "{e}");
}
