//! The cylinder FMU through its C API, loaded as an importer loads it (the project's
//! importer, `crates/fmi-import`): its own GUID,
//! the input policy (clamped with fmi2Warning, non-finite refused), a non-physical step
//! discarded with a message, TLM ports, FMU states that continue bit for bit, the
//! output dependencies of ModelStructure checked numerically, and directional derivatives.

use cylinder::variables::{self, vr, Causality, VarDef, VarType, VARIABLES};
use fmi_import::*;
use test_support::diff::central;

const H: f64 = 1e-4;

fn fmu() -> Fmu {
    Fmu::load_named("cylinder_fmu", variables::GUID)
}

#[test]
fn only_the_cylinders_own_guid_is_accepted() {
    let fmu = fmu();
    let e = fmu
        .try_instantiate("x", CO_SIMULATION, servovalve::variables::GUID, None, false)
        .err()
        .expect("the servovalve's GUID must be refused");
    assert!(
        e.iter().any(|l| l.message.contains("does not match")),
        "{e:?}"
    );
    let inst = fmu.instantiate("ok");
    inst.initialize();
    assert_eq!(inst.do_step(0.0, H), OK, "{}", inst.all_messages());
}

#[test]
fn inputs_outside_their_range_are_clamped_with_a_warning_and_nan_is_refused() {
    let fmu = fmu();
    let inst = fmu.instantiate("clamp");
    inst.initialize();
    assert_eq!(inst.set_real(&[vr::q_A], &[5.0]), WARNING);
    assert!(
        inst.logged(&["q_A", "5e0", "declared range", "clamped"]),
        "{}",
        inst.all_messages()
    );
    assert_eq!(
        inst.real(vr::q_A),
        variables::by_name("q_A").unwrap().max.unwrap()
    );
    // Every output stays finite; the step with the clamped flow is judged on its physics.
    let st = inst.do_step(0.0, H);
    assert!(st == OK || st == DISCARD, "{st}");
    let inst = fmu.instantiate("nan");
    inst.initialize();
    assert_eq!(inst.set_real(&[vr::F_L], &[f64::NAN]), ERROR);
    assert!(
        inst.logged(&["F_L", "not finite"]),
        "{}",
        inst.all_messages()
    );
}

/// The plain coupling's failure mode: a held inflow into a 1 cm3 chamber drives the
/// pressure past p_max within one step. The step is discarded with a message naming the
/// chamber, and the instance stays at the start of the step with its outputs finite.
#[test]
fn a_step_that_ends_non_physical_is_discarded_with_a_message() {
    let fmu = fmu();
    let inst = fmu.instantiate("discard");
    assert_eq!(inst.setup(None, 0.0, None), OK);
    assert_eq!(inst.enter_init(), OK);
    assert_eq!(inst.set_integer(&[vr::init_mode], &[0]), OK);
    assert_eq!(inst.set_real(&[vr::V_A0, vr::x_0], &[1e-6, 0.0]), OK);
    assert_eq!(inst.exit_init(), OK, "{}", inst.all_messages());
    assert_eq!(inst.do_step(0.0, H), OK);
    let p_before = inst.real(vr::p_A);
    assert_eq!(inst.set_real(&[vr::q_A, vr::F_L], &[1e-3, 2e5]), OK);
    assert_eq!(inst.do_step(H, H), DISCARD, "{}", inst.all_messages());
    assert!(
        inst.logged(&["discarded", "p_A", "p_max"]),
        "{}",
        inst.all_messages()
    );
    let (s, t) = inst.real_status(LAST_SUCCESSFUL_TIME);
    assert_eq!((s, t), (OK, H));
    assert_eq!(
        inst.real(vr::p_A),
        p_before,
        "the instance is at the start of the step"
    );
}

/// TLM ports through the API: after each step the outputs satisfy p = c + Zc q exactly
/// (q positive out of the cylinder), and a wave pressure above the chamber's fills it.
#[test]
fn tlm_ports_satisfy_the_boundary_relation_at_every_communication_point() {
    let fmu = fmu();
    let inst = fmu.instantiate("tlm");
    assert_eq!(inst.set_integer(&[vr::port_mode], &[1]), OK);
    let (c_a, zc) = (80e5, 5e10);
    assert_eq!(
        inst.set_real(&[vr::c_A, vr::Zc_A, vr::Zc_B], &[c_a, zc, zc]),
        OK
    );
    inst.initialize();
    let p0 = inst.real(vr::p_A);
    for k in 0..50 {
        assert_eq!(inst.do_step(k as f64 * H, H), OK, "{}", inst.all_messages());
        let (s, y) = inst.get_real(&[
            vr::p_A_tlm,
            vr::q_A_tlm,
            vr::p_A,
            vr::p_B_tlm,
            vr::q_B_tlm,
            vr::c_B,
        ]);
        assert_eq!(s, OK);
        assert_eq!(y[0], y[2]);
        assert!(
            (c_a + zc * y[1] - y[0]).abs() <= 1e-9 * y[0],
            "port A at step {k}: {y:?}"
        );
        assert!(
            (y[5] + zc * y[4] - y[3]).abs() <= 1e-9 * y[3],
            "port B at step {k}: {y:?}"
        );
    }
    assert!(
        inst.real(vr::p_A) > p0 && inst.real(vr::q_A_tlm) < 0.0,
        "A is being filled"
    );
}

#[test]
fn a_saved_and_serialized_state_continues_bit_for_bit() {
    let fmu = fmu();
    let inst = fmu.instantiate("state");
    inst.initialize();
    assert_eq!(inst.set_real(&[vr::q_A, vr::F_L], &[2e-5, 500.0]), OK);
    for k in 0..10 {
        assert_eq!(inst.do_step(k as f64 * H, H), OK);
    }
    let (s, saved) = inst.get_state();
    assert_eq!(s, OK);
    let (s, bytes) = inst.serialize(&saved);
    assert_eq!(s, OK);
    let outs: Vec<u32> = VARIABLES
        .iter()
        .filter(|v| v.causality == Causality::Output && v.ty == VarType::Real)
        .map(|v| v.vr)
        .collect();
    let run = |inst: &Instance| -> Vec<u64> {
        let mut bits = vec![];
        for k in 10..30 {
            assert_eq!(inst.do_step(k as f64 * H, H), OK);
            bits.extend(inst.get_real(&outs).1.iter().map(|x| x.to_bits()));
        }
        bits
    };
    let first = run(&inst);
    assert_eq!(inst.set_state(&saved), OK);
    assert_eq!(run(&inst), first, "after fmi2SetFMUstate");
    let other = fmu.instantiate("other");
    let (s, restored) = other.deserialize(&bytes);
    assert_eq!(s, OK, "{}", other.all_messages());
    assert_eq!(other.set_state(&restored), OK, "{}", other.all_messages());
    assert_eq!(run(&other), first, "in another instance, from the bytes");
}

/// ModelStructure/Outputs of the XML against the FMU: perturbing one input at a time
/// (no step) changes exactly the outputs that list it, in one port mode or the other.
#[test]
fn the_declared_output_dependencies_are_the_numerical_ones() {
    let xml = variables::MODEL_DESCRIPTION_XML;
    let declared = test_support::structure::output_dependencies(xml);
    let fmu = fmu();
    let mut found: Vec<(usize, usize)> = vec![];
    for mode in [0, 1] {
        let inst = fmu.instantiate("deps");
        assert_eq!(inst.set_integer(&[vr::port_mode], &[mode]), OK);
        // A generic operating point: flows, waves off the chamber pressures, a load.
        let generic = [vr::q_A, vr::q_B, vr::c_A, vr::c_B, vr::F_L];
        assert_eq!(
            inst.set_real(&generic, &[1e-5, -2e-5, 70e5, 55e5, 100.0]),
            OK
        );
        inst.initialize();
        for input in VARIABLES.iter().filter(|v| v.causality == Causality::Input) {
            let x0 = inst.real(input.vr);
            let before: Vec<f64> = declared.keys().map(|&i| output_value(&inst, i)).collect();
            let x1 = if x0 == 0.0 { 1e-5 } else { x0 * 1.01 };
            assert_eq!(inst.set_real(&[input.vr], &[x1]), OK);
            for (&i, b) in declared.keys().zip(&before) {
                if output_value(&inst, i) != *b {
                    found.push((i, input.index));
                }
            }
            assert_eq!(inst.set_real(&[input.vr], &[x0]), OK);
        }
    }
    for (i, deps) in &declared {
        let mut numerical: Vec<usize> = found
            .iter()
            .filter(|(o, _)| o == i)
            .map(|(_, k)| *k)
            .collect();
        numerical.sort();
        numerical.dedup();
        assert_eq!(&numerical, deps, "output {}", VARIABLES[i - 1].name);
    }
}

/// The value of the output with XML index `i` (Booleans as 0/1).
fn output_value(inst: &Instance, i: usize) -> f64 {
    let v = &VARIABLES[i - 1];
    match v.ty {
        VarType::Real => inst.real(v.vr),
        _ => inst.get_boolean(&[v.vr]).1[0] as f64,
    }
}

/// An explicit coupling with a linear flow source, q = K (p_S - p_A) from the pressure of
/// the previous communication point (a master passing variables), on a 1 cm3 chamber: with
/// loop gain K beta h / V = 0.3 it is stable and every step is fmi2OK; with 3 it oscillates
/// and grows, and the FMU says so with fmi2Warning (then fmi2Discard once a pressure leaves
/// its physical range), never a silent fmi2OK throughout.
#[test]
fn an_unstable_explicit_coupling_is_reported_with_warnings_a_stable_one_is_not() {
    let fmu = fmu();
    let p_s = 150e5;
    for (gain, unstable) in [(0.3, false), (3.0, true)] {
        let inst = fmu.instantiate("coupled");
        assert_eq!(inst.setup(None, 0.0, None), OK);
        assert_eq!(inst.enter_init(), OK);
        assert_eq!(inst.set_integer(&[vr::init_mode], &[0]), OK);
        // The piston held on its A-side stop by the load: chamber A stays at 1 cm3.
        assert_eq!(
            inst.set_real(&[vr::V_A0, vr::x_0, vr::F_L], &[1e-6, 0.0, 3e4]),
            OK
        );
        assert_eq!(inst.exit_init(), OK, "{}", inst.all_messages());
        let (v_a, beta) = (inst.real(vr::V_A), inst.real(vr::beta));
        let k = gain * v_a / (beta * H);
        let mut statuses = vec![];
        let mut p_seen = inst.real(vr::p_A);
        for n in 0..200 {
            // Jacobi: the flow from the pressure the source saw one point earlier.
            let q = k * (p_s - p_seen);
            p_seen = inst.real(vr::p_A);
            assert!(matches!(inst.set_real(&[vr::q_A], &[q]), OK | WARNING));
            let s = inst.do_step(n as f64 * H, H);
            statuses.push(s);
            if s == DISCARD {
                break;
            }
        }
        if unstable {
            assert!(statuses.contains(&WARNING), "{statuses:?}");
            assert!(
                inst.logged(&["chamber A", "numerically unstable", "port_mode = 1"]),
                "{}",
                inst.all_messages()
            );
            // The first report comes while the pressures are still physical.
            assert_eq!(
                statuses.iter().position(|s| *s != OK),
                statuses.iter().position(|s| *s == WARNING)
            );
        } else {
            assert!(
                statuses.iter().all(|s| *s == OK),
                "{statuses:?}\n{}",
                inst.all_messages()
            );
            assert!(
                (inst.real(vr::p_A) - p_s).abs() < 1e3,
                "settled at the source pressure"
            );
        }
    }
}

#[test]
fn a_step_beyond_the_work_limit_is_discarded_before_it_starts() {
    // A tiny tunable h_max would make one step compute the solver's 200,000 internal
    // steps before failing; the bound is checked first.
    let fmu = fmu();
    let inst = fmu.instantiate("work");
    inst.initialize();
    assert_eq!(inst.do_step(0.0, H), OK);
    assert_eq!(
        inst.set_real(&[vr::h_max], &[1e-12]),
        OK,
        "{}",
        inst.all_messages()
    );
    assert_eq!(inst.do_step(H, 1e-3), DISCARD);
    assert!(
        inst.logged(&["discarded before it started", "h_max", "internal steps"]),
        "{}",
        inst.all_messages()
    );
    assert_eq!(inst.real_status(LAST_SUCCESSFUL_TIME), (OK, H));
}

/// fmi2GetDirectionalDerivative (the outputs' partial derivatives with respect to the
/// inputs at the communication point, the state held) at states reached by random flows
/// or waves and loads: against central differences through fmi2SetReal/fmi2GetReal, and
/// against the boundary relations themselves: with flow ports q_A_tlm = -q_A, with TLM
/// ports q_A_tlm = (p_A - c_A) / Zc_A with p_A a state; every chamber pressure (a C
/// element's state) has zero derivative, and nothing lies outside ModelStructure.
#[test]
fn directional_derivatives_are_the_port_relations_and_match_differences() {
    let fmu = fmu();
    let outs: Vec<&VarDef> = VARIABLES
        .iter()
        .filter(|v| v.causality == Causality::Output && v.ty == VarType::Real)
        .collect();
    let ins: Vec<&VarDef> = VARIABLES
        .iter()
        .filter(|v| v.causality == Causality::Input)
        .collect();
    let out_vrs: Vec<u32> = outs.iter().map(|v| v.vr).collect();
    let xml = variables::MODEL_DESCRIPTION_XML;
    let declared = test_support::structure::output_dependencies(xml);
    let mut g = test_support::rng::Lcg(5);
    let mut uniform = |lo: f64, hi: f64| g.uniform(lo, hi);
    for k in 0..16 {
        let mode = k % 2;
        let inst = fmu.instantiate("dd");
        assert_eq!(inst.set_integer(&[vr::port_mode], &[mode]), OK);
        inst.initialize();
        let (q, c) = (uniform(-2e-5, 2e-5), uniform(30e5, 80e5));
        let u = [
            q,
            -0.5 * q,
            c,
            10f64.powf(uniform(9.0, 11.0)),
            uniform(30e5, 80e5),
            10f64.powf(uniform(9.0, 11.0)),
            uniform(-500.0, 500.0),
        ];
        let vrs = [
            vr::q_A,
            vr::q_B,
            vr::c_A,
            vr::Zc_A,
            vr::c_B,
            vr::Zc_B,
            vr::F_L,
        ];
        assert_eq!(inst.set_real(&vrs, &u), OK);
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
            for (i, o) in outs.iter().enumerate() {
                let fd = central(yp[i], y0[i], ym[i], h).derivative;
                assert!(
                    (d[i] - fd).abs() <= 1e-6 * d[i].abs().max(fd.abs()) + 1e-14 * y0[i].abs() / h,
                    "mode {mode}: d{}/d{} = {:e}, differences {fd:e}",
                    o.name,
                    input.name,
                    d[i]
                );
                // The relation itself, from the port's boundary law.
                let exact = match (mode, o.name, input.name) {
                    (0, "q_A_tlm", "q_A") | (0, "q_B_tlm", "q_B") => -1.0,
                    (1, "q_A_tlm", "c_A") => -1.0 / inst.real(vr::Zc_A),
                    (1, "q_B_tlm", "c_B") => -1.0 / inst.real(vr::Zc_B),
                    (1, "q_A_tlm", "Zc_A") => -inst.real(vr::q_A_tlm) / inst.real(vr::Zc_A),
                    (1, "q_B_tlm", "Zc_B") => -inst.real(vr::q_B_tlm) / inst.real(vr::Zc_B),
                    // The waves w = p + Zc q_tlm: flow ports w = p - Zc q, TLM ports
                    // w = 2 p - c (p a state).
                    (0, "w_A", "q_A") => -inst.real(vr::Zc_A),
                    (0, "w_B", "q_B") => -inst.real(vr::Zc_B),
                    (0, "w_A", "Zc_A") => -inst.real(vr::q_A),
                    (0, "w_B", "Zc_B") => -inst.real(vr::q_B),
                    (1, "w_A", "c_A") | (1, "w_B", "c_B") => -1.0,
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
