//! The fuzz families of issue 9 as a deterministic test suite (seeded, so a failure is
//! reproducible and a pass does not depend on luck): random call sequences against the
//! standard's call table (encoded independently in `common/standard.rs`), random bad
//! inputs and parameters, forged FMU states with valid checksums, and instances on several
//! threads at once. Invariants: never fmi2Fatal, a call the standard forbids is fmi2Error
//! and puts the instance in Error, no output is non-finite while the status is fmi2OK or
//! fmi2Warning, and instances on other threads give bit-identical results.

mod common;

use common::importer::*;
use common::standard::allowed;
use fmi2::state_machine::State;
use servovalve::variables::{vr, Causality, VarType, VARIABLES};

const H: f64 = 1e-4;

/// xorshift64*: a small seeded generator (deterministic).
use test_support::rng::XorShift64Star as Rng;

fn real_outputs_finite(inst: &Instance) -> bool {
    VARIABLES
        .iter()
        .filter(|v| v.causality == Causality::Output && v.ty == VarType::Real)
        .all(|v| {
            let (s, x) = inst.get_real(&[v.vr]);
            s != OK || x[0].is_finite()
        })
}

/// The calls of a sequence, with the state the standard leads to after success.
#[derive(Clone, Copy, Debug)]
enum Op {
    Setup,
    Enter,
    Exit,
    Step,
    Terminate,
    Reset,
    SetInput,
    GetOutput,
    GetState,
    SetState,
    SetDebugLogging,
}

const OPS: [(Op, &str); 11] = [
    (Op::Setup, "fmi2SetupExperiment"),
    (Op::Enter, "fmi2EnterInitializationMode"),
    (Op::Exit, "fmi2ExitInitializationMode"),
    (Op::Step, "fmi2DoStep"),
    (Op::Terminate, "fmi2Terminate"),
    (Op::Reset, "fmi2Reset"),
    (Op::SetInput, "fmi2SetReal"),
    (Op::GetOutput, "fmi2GetReal"),
    (Op::GetState, "fmi2GetFMUstate"),
    (Op::SetState, "fmi2SetFMUstate"),
    (Op::SetDebugLogging, "fmi2SetDebugLogging"),
];

#[test]
fn random_call_sequences_follow_the_standards_table() {
    let fmu = Fmu::load();
    let mut rng = Rng(0x5eed_0001);
    let mut calls = 0;
    for _ in 0..12 {
        let inst = fmu.instantiate("sequence");
        let mut state = State::Instantiated;
        let mut t = 0.0;
        // A saved state and the state it was saved in (for SetFMUstate).
        let mut saved: Option<(FmuState, State, f64)> = None;
        for _ in 0..250 {
            let (op, name) = OPS[rng.below(OPS.len())];
            let legal = allowed(name, state);
            let status = match op {
                Op::Setup => inst.setup(None, 0.0, None),
                Op::Enter => inst.enter_init(),
                Op::Exit => inst.exit_init(),
                Op::Step => inst.do_step(t, H),
                Op::Terminate => inst.terminate(),
                Op::Reset => inst.reset(),
                Op::SetInput => inst.set_real(&[vr::u_cmd], &[rng.unit() * 20.0 - 10.0]),
                Op::GetOutput => inst.get_real(&[vr::q_A]).0,
                Op::GetState => {
                    let (s, st) = inst.get_state();
                    if s == OK {
                        if let Some((mut old, _, _)) = saved.take() {
                            inst.free_state(&mut old);
                        }
                        saved = Some((st, state, t));
                    }
                    s
                }
                Op::SetState => match &saved {
                    Some((st, _, _)) => inst.set_state(st),
                    None => continue,
                },
                Op::SetDebugLogging => inst.set_debug_logging(rng.below(2) == 1, &[]),
            };
            calls += 1;
            assert_ne!(
                status,
                FATAL,
                "{name} in {}: {}",
                state.name(),
                inst.all_messages()
            );
            if !legal {
                assert_eq!(status, ERROR, "{name} in {} must be refused", state.name());
                state = State::Error;
                continue;
            }
            if status == ERROR {
                state = State::Error;
                continue;
            }
            // Where a successful call leads (the standard's state machine).
            state = match op {
                Op::Enter => State::InitializationMode,
                Op::Exit => State::StepComplete,
                Op::Step if status == DISCARD => State::StepFailed,
                Op::Step => {
                    t += H;
                    State::StepComplete
                }
                Op::Terminate => State::Terminated,
                Op::Reset => {
                    t = 0.0;
                    State::Instantiated
                }
                Op::SetState => {
                    let (_, s, st_t) = saved.as_ref().unwrap();
                    t = *st_t;
                    *s
                }
                _ => state,
            };
            if matches!(status, OK | WARNING) && state == State::StepComplete {
                assert!(real_outputs_finite(&inst), "{}", inst.all_messages());
            }
        }
        if let Some((mut st, _, _)) = saved.take() {
            inst.free_state(&mut st);
        }
    }
    assert!(calls > 2500, "{calls} calls");
}

#[test]
fn random_bad_inputs_and_parameters_never_give_non_finite_outputs_with_ok() {
    let fmu = Fmu::load();
    let mut rng = Rng(0x5eed_0002);
    let specials = [
        f64::NAN,
        f64::INFINITY,
        f64::NEG_INFINITY,
        1e308,
        -1e308,
        0.0,
        -0.0,
        1e-308,
        -1e5,
        12.0,
    ];
    let reals: Vec<u32> = VARIABLES
        .iter()
        .filter(|v| {
            v.ty == VarType::Real && matches!(v.causality, Causality::Input | Causality::Parameter)
        })
        .map(|v| v.vr)
        .collect();
    let inst = fmu.instantiate("bad-inputs");
    inst.initialize();
    let mut t = 0.0;
    for k in 0..1500 {
        let r = reals[rng.below(reals.len())];
        let v = if rng.below(2) == 0 {
            specials[rng.below(specials.len())]
        } else {
            (rng.unit() - 0.5) * 10f64.powi(rng.below(20) as i32 - 5)
        };
        let s = inst.set_real(&[r], &[v]);
        assert!(matches!(s, OK | WARNING | ERROR), "set {r} = {v}: {s}");
        if s == ERROR {
            assert!(
                !inst.all_messages().is_empty(),
                "an error without a message"
            );
            // Recover as an importer would: from scratch.
            assert_eq!(inst.reset(), OK);
            inst.initialize();
            t = 0.0;
            continue;
        }
        assert!(
            real_outputs_finite(&inst),
            "after {r} = {v}: {}",
            inst.all_messages()
        );
        if k % 5 == 0 {
            let s = inst.do_step(t, H);
            assert_ne!(s, FATAL);
            match s {
                OK | WARNING => {
                    t += H;
                    assert!(real_outputs_finite(&inst), "{}", inst.all_messages());
                }
                _ => {
                    assert_eq!(inst.reset(), OK);
                    inst.initialize();
                    t = 0.0;
                }
            }
        }
    }
}

/// Writes `payload` back under a correct checksum (the FNV-1a of fmi2::codec), so that
/// only the field checks can refuse it.
fn reseal(bytes: &mut [u8]) {
    let guid_len = u32::from_le_bytes(bytes[12..16].try_into().unwrap()) as usize;
    let sum_at = 16 + guid_len + 8;
    let sum = fmi2::codec::fnv1a64(&bytes[sum_at + 8..]);
    bytes[sum_at..sum_at + 8].copy_from_slice(&sum.to_le_bytes());
}

#[test]
fn forged_states_with_valid_checksums_are_refused_or_harmless() {
    let fmu = Fmu::load();
    let mut rng = Rng(0x5eed_0003);
    let inst = fmu.instantiate("forge");
    inst.initialize();
    for k in 0..5 {
        assert_eq!(inst.do_step(k as f64 * H, H), OK);
    }
    let (_, mut st) = inst.get_state();
    let (_, good) = inst.serialize(&st);
    inst.free_state(&mut st);
    let guid_len = u32::from_le_bytes(good[12..16].try_into().unwrap()) as usize;
    let payload_at = 16 + guid_len + 16;
    let (mut refused, mut accepted) = (0, 0);
    for _ in 0..1500 {
        let mut bytes = good.clone();
        // One to three changes in the payload: a random byte, or a whole f64 set to a
        // special value at an 8-byte boundary.
        for _ in 0..1 + rng.below(3) {
            let at = payload_at + rng.below(good.len() - payload_at);
            if rng.below(2) == 0 {
                bytes[at] = rng.next() as u8;
            } else {
                let at = at.min(good.len() - 8);
                let v = [f64::NAN, f64::INFINITY, -1e308, 1e308, 7.0, -1.0][rng.below(6)];
                bytes[at..at + 8].copy_from_slice(&v.to_le_bytes());
            }
        }
        reseal(&mut bytes);
        let b = fmu.instantiate("forged");
        let (s, mut forged) = b.deserialize(&bytes);
        assert_ne!(s, FATAL);
        if s != OK {
            assert!(
                b.logged(&["serialized FMU state refused"]),
                "{}",
                b.all_messages()
            );
            refused += 1;
            continue;
        }
        let s = b.set_state(&forged);
        assert_ne!(s, FATAL, "{}", b.all_messages());
        if s == OK {
            accepted += 1;
            assert!(
                real_outputs_finite(&b),
                "a forged state gives non-finite outputs with OK"
            );
            // And it can go on: a step completes or is discarded with a reason.
            let (_, t) = b.real_status(LAST_SUCCESSFUL_TIME);
            let st = b.do_step(t, H);
            assert_ne!(st, FATAL, "{}", b.all_messages());
        }
        b.free_state(&mut forged);
    }
    // Both outcomes occur: the check is neither "refuse everything" nor "accept everything".
    assert!(
        refused > 100 && accepted > 10,
        "refused {refused}, accepted {accepted}"
    );
}

/// One seeded run of a sine through the C API: the q_A trace, bit for bit.
fn trace(fmu: &Fmu, seed: u64) -> Vec<u64> {
    let mut rng = Rng(seed);
    let inst = fmu.instantiate("thread");
    inst.initialize();
    let amp = 2.0 + 6.0 * rng.unit();
    (0..300)
        .map(|k| {
            let t = k as f64 * H;
            let u = amp * (2.0 * std::f64::consts::PI * 150.0 * t).sin();
            assert_eq!(inst.set_real(&[vr::u_cmd], &[u]), OK);
            assert_eq!(inst.do_step(t, H), OK);
            inst.real(vr::q_A).to_bits()
        })
        .collect()
}

#[test]
fn instances_on_several_threads_give_the_results_of_one_thread() {
    let fmu = Fmu::load();
    let alone: Vec<Vec<u64>> = (1..=4).map(|s| trace(&fmu, s)).collect();
    let together: Vec<Vec<u64>> = std::thread::scope(|scope| {
        let handles: Vec<_> = (1..=4)
            .map(|s| {
                let fmu = &fmu;
                scope.spawn(move || trace(fmu, s))
            })
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    assert_eq!(alone, together);
    assert_ne!(alone[0], alone[1], "different seeds, different runs");
}
