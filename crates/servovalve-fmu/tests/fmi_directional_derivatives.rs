//! fmi2GetDirectionalDerivative through the C API (`providesDirectionalDerivative = true`).
//!
//! What it means in co-simulation (FMI 2.0, section 2.1.9 with 4.1): the partial
//! derivatives of the Real outputs with respect to the Real inputs at the current
//! communication point, the internal state held: the outputs' instantaneous algebraic
//! feed-through. Oracles independent of the analytic tangent pass that computes them:
//! central differences of the outputs through fmi2SetReal/fmi2GetReal (the FMU's ordinary
//! evaluation path) at random states reached by stepping, the XML's own ModelStructure
//! (no derivative outside the declared dependencies, every declared one seen), the TLM
//! boundary relation `p = c + Zc q` differentiated, the orifice laws' monotonicity, and
//! linearity in the seed. Bad calls are refused with a message naming what is wrong.

mod common;

use std::collections::{BTreeMap, BTreeSet};

use common::importer::*;
use servovalve::variables::{vr, Causality, VarDef, VarType, MODEL_DESCRIPTION_XML, VARIABLES};

const H: f64 = 1e-4;

use test_support::diff::central_all;
use test_support::rng::Lcg;

fn real_with(c: Causality) -> Vec<&'static VarDef> {
    VARIABLES
        .iter()
        .filter(|v| v.causality == c && v.ty == VarType::Real)
        .collect()
}

/// ModelStructure/Outputs as declared: output value reference -> input value references.
fn declared() -> BTreeMap<u32, BTreeSet<u32>> {
    let xml = MODEL_DESCRIPTION_XML;
    let outputs = &xml[xml.find("<Outputs>").unwrap()..xml.find("</Outputs>").unwrap()];
    outputs
        .split("<Unknown ")
        .skip(1)
        .map(|u| {
            let attr = |name: &str| {
                let at = u.find(&format!("{name}=\"")).unwrap() + name.len() + 2;
                u[at..at + u[at..].find('"').unwrap()].to_string()
            };
            let index: usize = attr("index").parse().unwrap();
            // The inputs among the knowns (the continuous states are Model Exchange's).
            let deps = attr("dependencies")
                .split_whitespace()
                .map(|i| &VARIABLES[i.parse::<usize>().unwrap() - 1])
                .filter(|v| v.causality == Causality::Input)
                .map(|v| v.vr)
                .collect();
            (VARIABLES[index - 1].vr, deps)
        })
        .collect()
}

/// An instance in port mode `mode` at a random state: a random drive (voltage command to
/// the spool-position loop, or current command), random supply, tank and load pressures
/// (or TLM waves and impedances, of the load lines or of all four), then 20 steps of a
/// random command.
fn random_instance<'a>(fmu: &'a Fmu, g: &mut Lcg, mode: i32) -> Instance<'a> {
    let inst = fmu.instantiate("dd");
    let drive = (g.uniform(0.0, 1.0) < 0.3) as i32;
    assert_eq!(
        inst.set_integer(&[vr::port_mode, vr::drive_mode], &[mode, drive]),
        OK
    );
    let (p_s, p_t) = (g.uniform(80e5, 250e5), g.uniform(1e5, 5e5));
    let inputs = [
        (vr::p_S, p_s),
        (vr::p_T, p_t),
        (vr::p_A, g.uniform(p_t, p_s)),
        (vr::p_B, g.uniform(p_t, p_s)),
        (vr::c_A, g.uniform(p_t, p_s)),
        (vr::c_B, g.uniform(p_t, p_s)),
        (vr::Zc_A, 10f64.powf(g.uniform(9.0, 11.0))),
        (vr::Zc_B, 10f64.powf(g.uniform(9.0, 11.0))),
        (vr::i_in, g.uniform(-0.02, 0.02)),
        (vr::c_S, g.uniform(100e5, 250e5)),
        (vr::c_T, g.uniform(1e5, 5e5)),
        (vr::Zc_S, 10f64.powf(g.uniform(9.0, 11.0))),
        (vr::Zc_T, 10f64.powf(g.uniform(9.0, 11.0))),
    ];
    let (vrs, vals): (Vec<u32>, Vec<f64>) = inputs.iter().copied().unzip();
    assert_eq!(inst.set_real(&vrs, &vals), OK);
    inst.initialize();
    assert_eq!(inst.set_real(&[vr::u_cmd], &[g.uniform(-10.0, 10.0)]), OK);
    for k in 0..20 {
        assert_eq!(inst.do_step(k as f64 * H, H), OK, "{}", inst.all_messages());
    }
    inst
}

/// The full Jacobian (outputs x inputs) by directional derivatives, one input at a time.
fn jacobian(inst: &Instance, outs: &[u32], ins: &[u32]) -> Vec<Vec<f64>> {
    let mut j = vec![vec![0.0; ins.len()]; outs.len()];
    for (k, r) in ins.iter().enumerate() {
        let (s, col) = inst.directional_derivative(outs, &[*r], &[1.0]);
        assert_eq!(s, OK, "{}", inst.all_messages());
        for (i, v) in col.iter().enumerate() {
            j[i][k] = *v;
        }
    }
    j
}

/// Central differences through fmi2SetReal / fmi2GetReal, with a flag per entry where the
/// one-sided differences disagree (a kink of the model inside the stencil).
fn differences(
    inst: &Instance,
    outs: &[u32],
    ins: &[&VarDef],
) -> (Vec<Vec<f64>>, Vec<Vec<bool>>, Vec<f64>) {
    let mut fd = vec![vec![0.0; ins.len()]; outs.len()];
    let mut kink = vec![vec![false; ins.len()]; outs.len()];
    let mut steps = vec![];
    let (s, y0) = inst.get_real(outs);
    assert_eq!(s, OK);
    for (k, def) in ins.iter().enumerate() {
        let u0 = inst.real(def.vr);
        let span = def.max.unwrap() - def.min.unwrap();
        let h = 1e-6 * u0.abs().max(1e-4 * span.min(1e8));
        steps.push(h);
        let at = |u: f64| {
            assert_eq!(
                inst.set_real(&[def.vr], &[u]),
                OK,
                "{}",
                inst.all_messages()
            );
            inst.get_real(outs).1
        };
        let (yp, ym) = (at(u0 + h), at(u0 - h));
        assert_eq!(inst.set_real(&[def.vr], &[u0]), OK);
        for (i, c) in central_all(&yp, &y0, &ym, h).into_iter().enumerate() {
            fd[i][k] = c.derivative;
            kink[i][k] = c.kink;
        }
    }
    (fd, kink, steps)
}

#[test]
fn directional_derivatives_match_differences_and_the_declared_structure() {
    let fmu = Fmu::load();
    let outs: Vec<u32> = real_with(Causality::Output).iter().map(|v| v.vr).collect();
    let in_defs = real_with(Causality::Input);
    let ins: Vec<u32> = in_defs.iter().map(|v| v.vr).collect();
    let deps = declared();
    let mut seen: BTreeSet<(u32, u32)> = BTreeSet::new();
    let (mut compared, mut skipped) = (0, 0);
    let mut g = Lcg(7);
    for mode in [0, 1, 2] {
        for s in 0..16 {
            let inst = random_instance(&fmu, &mut g, mode);
            let j = jacobian(&inst, &outs, &ins);
            let (fd, kink, steps) = differences(&inst, &outs, &in_defs);
            for (i, o) in outs.iter().enumerate() {
                // Each entry in units of its row's largest (entry x step) product.
                let row = (0..ins.len())
                    .map(|k| j[i][k].abs().max(fd[i][k].abs()) * steps[k])
                    .fold(0.0, f64::max);
                for (k, r) in ins.iter().enumerate() {
                    if j[i][k] != 0.0 {
                        assert!(
                            deps[o].contains(r),
                            "d{}/d{} = {:e} but ModelStructure does not declare the dependency",
                            VARIABLES.iter().find(|v| v.vr == *o).unwrap().name,
                            in_defs[k].name,
                            j[i][k]
                        );
                        seen.insert((*o, *r));
                    }
                    if kink[i][k] {
                        skipped += 1;
                        continue;
                    }
                    compared += 1;
                    let diff = (j[i][k] - fd[i][k]).abs() * steps[k];
                    assert!(
                        diff <= 2e-5 * row + 1e-300,
                        "mode {mode}, state {s}: d{}/d{} analytic {:e}, differences {:e}",
                        VARIABLES.iter().find(|v| v.vr == *o).unwrap().name,
                        in_defs[k].name,
                        j[i][k],
                        fd[i][k]
                    );
                }
            }
        }
    }
    eprintln!("compared {compared}, skipped {skipped} at kinks");
    assert!(
        (skipped as f64) < 0.02 * compared as f64,
        "{skipped} kinks of {compared}"
    );
    // Every declared dependency is a real one somewhere (the lists are not supersets).
    for (o, ds) in &deps {
        for d in ds {
            assert!(
                seen.contains(&(*o, *d)),
                "declared dependency {o} on {d} never seen"
            );
        }
    }
}

#[test]
fn the_derivatives_obey_the_orifice_laws_and_the_tlm_boundary_relation() {
    let fmu = Fmu::load();
    let mut g = Lcg(11);
    let mut demand_follows = 0;
    for _ in 0..12 {
        // Flow ports: the port flow falls as its load pressure rises, and rises with the
        // supply (and, through the return orifice, with the tank); the command reaches no
        // flow at once (the spool position is a state), only the coil current.
        let inst = random_instance(&fmu, &mut g, 0);
        let d = |o: u32, i: u32| inst.directional_derivative(&[o], &[i], &[1.0]).1[0];
        assert!(d(vr::q_A, vr::p_A) <= 0.0 && d(vr::q_B, vr::p_B) <= 0.0);
        assert!(d(vr::q_A, vr::p_S) >= 0.0 && d(vr::q_A, vr::p_T) >= 0.0);
        assert_eq!(d(vr::q_A, vr::u_cmd), 0.0);
        assert_eq!(d(vr::q_B, vr::i_in), 0.0);
        assert_eq!(
            d(vr::p_A_tlm, vr::p_A),
            1.0,
            "in flow-port mode p_A_tlm is the input p_A"
        );
        // The current demand rises with the command (voltage drive, loop not saturated) or
        // with the current command (current drive); never against it.
        let (di_du, di_di) = (d(vr::i_tm, vr::u_cmd), d(vr::i_tm, vr::i_in));
        assert!(di_du >= 0.0 && di_di >= 0.0, "{di_du:e}, {di_di:e}");
        demand_follows += (di_du > 0.0 || di_di > 0.0) as usize;
        // TLM ports: p = c + Zc q for every input, so dp = dc + q dZc + Zc dq (the load
        // ports with port_mode = 1, all four ports with port_mode = 2).
        for mode in [1, 2] {
            let inst = random_instance(&fmu, &mut g, mode);
            let d = |o: u32, i: u32| inst.directional_derivative(&[o], &[i], &[1.0]).1[0];
            let ports = [
                (vr::p_A_tlm, vr::q_A_tlm, vr::c_A, vr::Zc_A),
                (vr::p_B_tlm, vr::q_B_tlm, vr::c_B, vr::Zc_B),
                (vr::p_S_tlm, vr::q_S_tlm, vr::c_S, vr::Zc_S),
                (vr::p_T_tlm, vr::q_T_tlm, vr::c_T, vr::Zc_T),
            ];
            for (p, q, c, zc) in ports.into_iter().take(if mode == 1 { 2 } else { 4 }) {
                let (q0, z) = (inst.real(q), inst.real(zc));
                let other = if mode == 1 {
                    [vr::p_S, vr::p_T]
                } else {
                    [vr::u_cmd, vr::c_A]
                };
                for input in [other[0], other[1], c, zc] {
                    let own = if input == c {
                        1.0
                    } else if input == zc {
                        q0
                    } else {
                        0.0
                    };
                    let want = own + z * d(q, input);
                    let got = d(p, input);
                    assert!(
                        (got - want).abs()
                            <= 1e-9 * want.abs().max(1e-9 * z * d(q, input).abs()) + 1e-12,
                        "dp/d{input}: {got:e} against c + Zc q differentiated {want:e}"
                    );
                }
                // The flow out of the valve falls as the line's wave pressure rises, and never
                // faster than through the line's own impedance alone.
                let dq_dc = d(q, c);
                assert!(
                    dq_dc <= 0.0 && dq_dc >= -1.0 / z,
                    "dq/dc = {dq_dc:e}, 1/Zc = {:e}",
                    1.0 / z
                );
            }
        }
    }
    assert!(
        demand_follows >= 6,
        "the demand followed its command at {demand_follows} of 12 states"
    );
}

#[test]
fn a_seed_vector_gives_the_combination_of_the_columns() {
    let fmu = Fmu::load();
    let mut g = Lcg(3);
    let inst = random_instance(&fmu, &mut g, 1);
    let outs: Vec<u32> = real_with(Causality::Output).iter().map(|v| v.vr).collect();
    let ins: Vec<u32> = real_with(Causality::Input).iter().map(|v| v.vr).collect();
    let seed: Vec<f64> = ins.iter().map(|_| g.uniform(-1.0, 1.0)).collect();
    let j = jacobian(&inst, &outs, &ins);
    let (s, jv) = inst.directional_derivative(&outs, &ins, &seed);
    assert_eq!(s, OK);
    for (i, v) in jv.iter().enumerate() {
        let sum: f64 = (0..ins.len()).map(|k| j[i][k] * seed[k]).sum();
        let size: f64 = (0..ins.len()).map(|k| (j[i][k] * seed[k]).abs()).sum();
        assert!(
            (v - sum).abs() <= 1e-12 * size,
            "output {}: {v:e} vs {sum:e}",
            outs[i]
        );
    }
    // A known listed twice adds its seeds.
    let (_, twice) = inst.directional_derivative(&[vr::q_A], &[vr::c_A, vr::c_A], &[0.25, 0.75]);
    let (_, once) = inst.directional_derivative(&[vr::q_A], &[vr::c_A], &[1.0]);
    assert_eq!(twice, once);
}

#[test]
fn bad_calls_are_refused_with_a_message() {
    let fmu = Fmu::load();
    let inst = fmu.instantiate("bad");
    // Not before initialization (the call table), with the state named.
    let (s, _) = inst.directional_derivative(&[vr::q_A], &[vr::p_A], &[1.0]);
    assert_eq!(s, ERROR);
    assert!(
        inst.logged(&["fmi2GetDirectionalDerivative called in state Instantiated"]),
        "{}",
        inst.all_messages()
    );
    for (unknown, known, seed, words) in [
        (9999, vr::p_A, 1.0, vec!["value reference 9999"]),
        (vr::p_A, vr::p_A, 1.0, vec!["p_A", "not an output"]),
        (vr::q_A, vr::q_B, 1.0, vec!["q_B", "not an input"]),
        (vr::q_A, vr::rho, 1.0, vec!["rho", "not an input"]),
        (vr::q_A, vr::drive_mode, 1.0, vec!["drive_mode", "Integer"]),
        (vr::q_A, vr::p_A, f64::NAN, vec!["dvKnown", "not finite"]),
    ] {
        let inst = fmu.instantiate("bad");
        inst.initialize();
        let (s, _) = inst.directional_derivative(&[unknown], &[known], &[seed]);
        assert_eq!(s, ERROR, "{words:?}");
        assert!(inst.logged(&words), "{words:?}: {}", inst.all_messages());
    }
    // In Initialization Mode the model is built first: the derivative is the start point's.
    let inst = fmu.instantiate("init");
    assert_eq!(inst.setup(None, 0.0, None), OK);
    assert_eq!(inst.enter_init(), OK);
    let (s, d) = inst.directional_derivative(&[vr::q_A], &[vr::p_A], &[1.0]);
    assert_eq!(s, OK, "{}", inst.all_messages());
    assert!(
        d[0] < 0.0,
        "the null-position valve leaks: dq_A/dp_A = {:e}",
        d[0]
    );
}
