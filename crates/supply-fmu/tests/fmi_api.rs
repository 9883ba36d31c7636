//! The supply FMU through its C API, loaded as an importer loads it (the project's
//! importer, `crates/fmi-import`): its own GUID, the steady start for the start draw, clamping
//! with a warning, a step that ends above p_max discarded with a message, and FMU states
//! that continue bit for bit from bytes in another instance.

use fmi_import::*;
use hydraulic_supply::variables::{self, vr};

const H: f64 = 1e-4;

fn fmu() -> Fmu {
    Fmu::load_named("supply_fmu", variables::GUID)
}

#[test]
fn the_supply_starts_steady_for_its_start_draw_and_only_its_own_guid_is_accepted() {
    let fmu = fmu();
    assert!(fmu
        .try_instantiate("x", CO_SIMULATION, servovalve::variables::GUID, None, false)
        .is_err());
    let inst = fmu.instantiate("steady");
    assert_eq!(inst.set_real(&[vr::q_S], &[10.0 / 60000.0]), OK);
    inst.initialize();
    let p0 = inst.real(vr::p_S);
    for k in 0..100 {
        assert_eq!(inst.do_step(k as f64 * H, H), OK, "{}", inst.all_messages());
    }
    assert!(
        (inst.real(vr::p_S) - p0).abs() < 10.0,
        "{p0} -> {}",
        inst.real(vr::p_S)
    );
    assert!((inst.real(vr::q_l) - 10.0 / 60000.0).abs() < 1e-12);
}

#[test]
fn an_input_outside_its_range_is_clamped_with_a_warning_and_nan_refused() {
    let fmu = fmu();
    let inst = fmu.instantiate("clamp");
    inst.initialize();
    assert_eq!(inst.set_real(&[vr::q_S], &[3.0]), WARNING);
    assert!(
        inst.logged(&["q_S", "declared range", "clamped"]),
        "{}",
        inst.all_messages()
    );
    assert_eq!(inst.real(vr::q_S), 1.0);
    assert_eq!(inst.set_real(&[vr::q_S], &[f64::NAN]), ERROR);
}

#[test]
fn a_step_that_ends_above_p_max_is_discarded_with_a_message_and_the_instance_stays() {
    let fmu = fmu();
    let inst = fmu.instantiate("discard");
    assert_eq!(inst.setup(None, 0.0, None), OK);
    assert_eq!(inst.enter_init(), OK);
    // A relief valve that cannot open (cracking at 1000 bar, the smallest gradient) and a
    // pump at 0.5 m3/s into 100 cm3: p_P passes p_max within the step.
    assert_eq!(
        inst.set_real(&[vr::p_cr, vr::K_rv, vr::Q_p], &[1e8 * 9.99, 1e-14, 0.5]),
        OK
    );
    assert_eq!(inst.set_integer(&[vr::init_mode], &[0]), OK);
    assert_eq!(inst.exit_init(), OK, "{}", inst.all_messages());
    let before = inst.real(vr::p_P);
    assert_eq!(inst.do_step(0.0, H), DISCARD, "{}", inst.all_messages());
    assert!(
        inst.logged(&["discarded", "p_P", "p_max"]),
        "{}",
        inst.all_messages()
    );
    assert_eq!(inst.real_status(LAST_SUCCESSFUL_TIME), (OK, 0.0));
    assert_eq!(inst.real(vr::p_P), before);
}

#[test]
fn a_serialized_state_continues_bit_for_bit_in_another_instance() {
    let fmu = fmu();
    let a = fmu.instantiate("a");
    a.initialize();
    assert_eq!(a.set_real(&[vr::q_S], &[25.0 / 60000.0]), OK);
    for k in 0..20 {
        assert_eq!(a.do_step(k as f64 * H, H), OK);
    }
    let (st, state) = a.get_state();
    assert_eq!(st, OK);
    let (st, bytes) = a.serialize(&state);
    assert_eq!(st, OK);
    let b = fmu.instantiate("b");
    b.initialize();
    let (st, restored) = b.deserialize(&bytes);
    assert_eq!(st, OK);
    assert_eq!(b.set_state(&restored), OK, "{}", b.all_messages());
    for k in 20..60 {
        assert_eq!(a.do_step(k as f64 * H, H), OK);
        assert_eq!(b.do_step(k as f64 * H, H), OK);
        assert_eq!(
            a.real(vr::p_S).to_bits(),
            b.real(vr::p_S).to_bits(),
            "step {k}"
        );
    }
}

/// The supply with a TLM port (`port_mode = 1`) behind a line of wave `c` and impedance
/// `zc`, started steady (init_mode = 1).
fn tlm_instance<'a>(fmu: &'a Fmu, name: &str, c: f64, zc: f64) -> Instance<'a> {
    let inst = fmu.instantiate(name);
    assert_eq!(inst.set_integer(&[vr::port_mode], &[1]), OK);
    assert_eq!(inst.set_real(&[vr::c_S, vr::Zc_S], &[c, zc]), OK);
    inst.initialize();
    inst
}

/// The steady start behind a TLM line, against the circuit's own balance read from the
/// outputs (not from the solver): the draw through the port is the line flow, the line
/// drops R_l q, the pump's delivery less the relief flow is the draw, the port obeys
/// p = c + Zc q; and it stays there.
#[test]
fn behind_a_tlm_line_the_supply_starts_in_the_balance_of_the_port_and_stays() {
    let fmu = fmu();
    for (c, zc) in [(150e5, 2e10), (205e5, 1.3e10), (212e5, 1e11)] {
        let inst = tlm_instance(&fmu, "tlm", c, zc);
        let [p_s, p_p, q_l, q_rv, q_pump, q, w] = [
            vr::p_S,
            vr::p_P,
            vr::q_l,
            vr::q_rv,
            vr::q_pump,
            vr::q_S_tlm,
            vr::w_S,
        ]
        .map(|r| inst.real(r));
        let r_l = inst.real(vr::R_l);
        assert!(
            (p_s - (c + zc * q)).abs() <= 1e-9 * p_s,
            "p = c + Zc q: {p_s} vs {}",
            c + zc * q
        );
        assert!(
            (q_l - q).abs() <= 1e-9 * q.abs().max(1e-6),
            "line {q_l} vs port {q}"
        );
        assert!((p_p - p_s - r_l * q).abs() <= 1e-9 * p_s);
        assert!((q_pump - q_rv - q).abs() <= 1e-9 * q_pump);
        assert!((w - (p_s + zc * q)).abs() <= 1e-9 * p_s, "w = p + Zc q");
        assert_eq!(inst.real(vr::p_S_tlm), p_s);
        // Below the no-draw pressure the line draws; above it, it would push oil back.
        assert_eq!(q > 0.0, c < 210e5, "c = {c}: q = {q}");
        for k in 0..50 {
            assert_eq!(inst.do_step(k as f64 * H, H), OK, "{}", inst.all_messages());
            let (p, q) = (inst.real(vr::p_S), inst.real(vr::q_S_tlm));
            assert!((p - (c + zc * q)).abs() <= 1e-9 * p);
        }
        assert!(
            (inst.real(vr::p_S) - p_s).abs() < 1.0,
            "{p_s} -> {}",
            inst.real(vr::p_S)
        );
    }
}

/// A line that opens onto a low pressure drains the outlet volume through the port's
/// impedance: at the first instant the flow is (p_S - c) / Zc, and over one step the
/// outlet pressure falls as the volume's law says, (beta / V_S) (q_l - q) to first order.
#[test]
fn a_step_of_the_lines_wave_drains_the_outlet_at_the_ports_rate() {
    let fmu = fmu();
    let zc = 2e10;
    let inst = tlm_instance(&fmu, "drain", 205e5, zc);
    let (p0, q_l) = (inst.real(vr::p_S), inst.real(vr::q_l));
    let c = 100e5;
    assert_eq!(inst.set_real(&[vr::c_S], &[c]), OK);
    let q = inst.real(vr::q_S_tlm);
    assert!(
        (q - (p0 - c) / zc).abs() <= 1e-12 * q,
        "feed-through of c: {q}"
    );
    let h = 1e-6;
    assert_eq!(inst.do_step(0.0, h), OK);
    let (beta, v) = (inst.real(vr::beta), inst.real(vr::V_S));
    let rate = beta / v * (q_l - q);
    let got = (inst.real(vr::p_S) - p0) / h;
    assert!(
        (got - rate).abs() <= 0.02 * rate.abs(),
        "dp_S/dt {got:e}, the law {rate:e}"
    );
}

/// fmi2GetDirectionalDerivative in both port modes against central differences through
/// fmi2SetReal/fmi2GetReal and against the port relations themselves (flow port:
/// q_S_tlm = q_S, w_S = p_S + Zc_S q_S; TLM port: q_S_tlm = (p_S - c_S) / Zc_S,
/// w_S = 2 p_S - c_S with p_S a state); nothing outside ModelStructure.
#[test]
fn directional_derivatives_are_the_port_relations_and_match_differences() {
    use hydraulic_supply::variables::{Causality, VarType, VARIABLES};
    use test_support::diff::central;
    let fmu = fmu();
    let outs: Vec<_> = VARIABLES
        .iter()
        .filter(|v| v.causality == Causality::Output && v.ty == VarType::Real)
        .collect();
    let ins: Vec<_> = VARIABLES
        .iter()
        .filter(|v| v.causality == Causality::Input)
        .collect();
    let out_vrs: Vec<u32> = outs.iter().map(|v| v.vr).collect();
    let xml = variables::MODEL_DESCRIPTION_XML;
    let declared = test_support::structure::output_dependencies(xml);
    let mut g = test_support::rng::Lcg(9);
    for k in 0..12 {
        let mode = k % 2;
        let inst = fmu.instantiate("dd");
        assert_eq!(inst.set_integer(&[vr::port_mode], &[mode]), OK);
        let u = [
            g.uniform(-1e-4, 4e-4),
            g.uniform(150e5, 210e5),
            10f64.powf(g.uniform(9.5, 11.0)),
        ];
        assert_eq!(inst.set_real(&[vr::q_S, vr::c_S, vr::Zc_S], &u), OK);
        inst.initialize();
        for s in 0..10 {
            assert_eq!(inst.do_step(s as f64 * H, H), OK, "{}", inst.all_messages());
        }
        let (_, y0) = inst.get_real(&out_vrs);
        for input in &ins {
            let (st, d) = inst.directional_derivative(&out_vrs, &[input.vr], &[1.0]);
            assert_eq!(st, OK, "{}", inst.all_messages());
            let x0 = inst.real(input.vr);
            let h = 1e-6 * x0.abs().max(1e-6);
            let at = |x: f64| {
                assert_eq!(inst.set_real(&[input.vr], &[x]), OK);
                inst.get_real(&out_vrs).1
            };
            let (yp, ym) = (at(x0 + h), at(x0 - h));
            assert_eq!(inst.set_real(&[input.vr], &[x0]), OK);
            let (zc, q) = (inst.real(vr::Zc_S), inst.real(vr::q_S_tlm));
            for (i, o) in outs.iter().enumerate() {
                let fd = central(yp[i], y0[i], ym[i], h).derivative;
                assert!(
                    (d[i] - fd).abs() <= 1e-6 * d[i].abs().max(fd.abs()) + 1e-14 * y0[i].abs() / h,
                    "mode {mode}: d{}/d{} = {:e}, differences {fd:e}",
                    o.name,
                    input.name,
                    d[i]
                );
                let exact = match (mode, o.name, input.name) {
                    (0, "q_S_tlm", "q_S") => 1.0,
                    (0, "w_S", "q_S") => zc,
                    (0, "w_S", "Zc_S") => q,
                    (1, "q_S_tlm", "c_S") => -1.0 / zc,
                    (1, "q_S_tlm", "Zc_S") => -q / zc,
                    (1, "w_S", "c_S") => -1.0,
                    _ => 0.0,
                };
                assert!(
                    (d[i] - exact).abs() <= 1e-12 * exact.abs(),
                    "mode {mode}: d{}/d{} = {:e}, the port law gives {exact:e}",
                    o.name,
                    input.name,
                    d[i]
                );
                if d[i] != 0.0 {
                    assert!(
                        declared[&o.index].contains(&input.index),
                        "{} on {} undeclared",
                        o.name,
                        input.name
                    );
                }
            }
        }
    }
}
