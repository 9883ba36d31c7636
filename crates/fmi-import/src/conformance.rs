//! One conformance suite for every FMU of the project, through its C API: written once,
//! run by each FMU crate's `tests/conformance.rs` against its own cdylib
//! ([`conformance_tests!`](crate::conformance_tests)), and the same ground as
//! `tests/python/test_conformance.py` covers through fmpy.
//!
//! The oracles are the standard's text ([`table`]: the call table, encoded apart from the
//! FMI layer's own) and the FMU's own modelDescription.xml (its GUID, the declared ranges
//! of its inputs, its log categories), never the code under test:
//!
//! - a wrong GUID, or model exchange (not declared), makes fmi2Instantiate return NULL
//!   with a message naming what is wrong (FMI 2.0.4, 2.1.5);
//! - a Real input set outside its declared [min, max] is clamped into it with fmi2Warning
//!   naming it and reads back as the bound (the project's documented input policy);
//! - a non-finite input is refused with fmi2Error, changes nothing, and a state saved
//!   before it continues as if it had never been sent (2.1.3, 2.1.8);
//! - every declared log category is accepted, an undeclared one is reported, and messages
//!   of status fmi2OK appear only in the categories enabled (2.1.5);
//! - a state serialized in one instance continues bit for bit in another (2.1.8);
//! - seeded random *legal* call sequences (only calls the table allows in the state the
//!   sequence is in, with legal arguments: set-up, initialization, runs of steps (and a
//!   discarded one, where the subject names a way to it), inputs
//!   and, where declared, their derivatives, logging, saves and restores, terminate,
//!   reset), in which every state saved is serialized,
//!   deserialized in a twin instance, re-serialized to the same bytes and set there, and
//!   the twin then follows the same calls with the same statuses and the same values, bit
//!   for bit (the check that found issue 18's F1);
//! - issue 18's F1 itself: a state saved after fmi2SetupExperiment and before
//!   initialization round-trips.

pub mod table;

use crate::description::{ModelDescription, Type};
use crate::{
    Fmu, FmuState, Instance, Status, CO_SIMULATION, DISCARD, ERROR, LAST_SUCCESSFUL_TIME,
    MODEL_EXCHANGE, OK, WARNING,
};
use table::State;
use test_support::rng::XorShift64Star;

/// What the suite needs to know of an FMU besides its binary and its XML.
#[derive(Debug, Clone, Copy)]
pub struct Subject {
    /// The stem of the cdylib built with the tests (`lib<stem>.so`, [`Fmu::load_named`]).
    pub library: &'static str,
    /// The FMU's modelDescription.xml, its text (GUID, ranges, log categories).
    pub model_description: &'static str,
    /// A Real input that drives the model away from rest, and a magnitude inside its
    /// declared range: the sequences set it within plus or minus that magnitude.
    pub drive: (&'static str, f64),
    /// The communication step size, s.
    pub step: f64,
    /// A legal way to a discarded step, if the FMU has one: tunable parameters set (by
    /// name) in step-complete mode, after which a step of the given size is discarded
    /// (fmi2Discard: the sequences then save and restore states in StepFailed too).
    pub discard: Option<(&'static [(&'static str, f64)], f64)>,
}

/// A loaded subject: the binary, its description and what the checks read of it.
struct Loaded {
    fmu: Fmu,
    md: ModelDescription,
    drive: u32,
    drive_range: (f64, f64),
    /// The Real inputs and outputs, compared between twin instances.
    compared: Vec<u32>,
    /// The discard recipe's parameters by value reference, and its step size.
    discard: Option<(Vec<(u32, f64)>, f64)>,
    outputs: Vec<u32>,
}

impl Subject {
    fn load(&self) -> Loaded {
        let md = ModelDescription::parse(self.model_description)
            .unwrap_or_else(|e| panic!("{}: modelDescription.xml: {e}", self.library));
        let fmu = Fmu::load_named(self.library, &md.guid);
        let d = md
            .variable(self.drive.0)
            .unwrap_or_else(|| panic!("{}: no variable {}", self.library, self.drive.0));
        assert!(
            d.causality == "input" && d.ty == Type::Real,
            "{}: the drive {} is not a Real input",
            self.library,
            d.name
        );
        let range = (
            d.min.unwrap_or(f64::NEG_INFINITY),
            d.max.unwrap_or(f64::INFINITY),
        );
        assert!(
            range.0 <= -self.drive.1 && self.drive.1 <= range.1,
            "{}: the drive magnitude {} leaves {}'s range {range:?}",
            self.library,
            self.drive.1,
            d.name
        );
        let reals = |causality: &str| -> Vec<u32> {
            md.variables
                .iter()
                .filter(|v| v.ty == Type::Real && v.causality == causality)
                .map(|v| v.value_reference)
                .collect()
        };
        let outputs = reals("output");
        let compared = [reals("input"), outputs.clone()].concat();
        let discard = self.discard.map(|(set, h)| {
            let set = set
                .iter()
                .map(|(name, value)| {
                    let v = md.variable(name).unwrap_or_else(|| {
                        panic!(
                            "{}: the discard recipe's {name} is not declared",
                            self.library
                        )
                    });
                    (v.value_reference, *value)
                })
                .collect();
            (set, h)
        });
        assert!(!outputs.is_empty(), "{}: no Real output", self.library);
        Loaded {
            drive: d.value_reference,
            drive_range: range,
            fmu,
            md,
            compared,
            discard,
            outputs,
        }
    }
}

fn expect(inst: &Instance, status: Status, want: Status, what: &str) {
    assert_eq!(status, want, "{what}: {}", inst.all_messages());
}

/// An instance at the start time 0 with the drive at its magnitude.
fn started<'a>(l: &'a Loaded, s: &Subject, name: &str) -> Instance<'a> {
    let inst = l.fmu.instantiate(name);
    inst.initialize();
    expect(
        &inst,
        inst.set_real(&[l.drive], &[s.drive.1]),
        OK,
        "fmi2SetReal(drive)",
    );
    inst
}

/// `n` steps from `t`; the outputs after each.
fn steps(inst: &Instance, l: &Loaded, h: f64, t: &mut f64, n: usize) -> Vec<Vec<f64>> {
    (0..n)
        .map(|_| {
            expect(inst, inst.do_step(*t, h), OK, &format!("fmi2DoStep({t})"));
            *t += h;
            let (st, y) = inst.get_real(&l.outputs);
            expect(inst, st, OK, "fmi2GetReal(outputs)");
            y
        })
        .collect()
}

fn row_bits(row: &[f64]) -> Vec<u64> {
    row.iter().map(|v| v.to_bits()).collect()
}

fn bits(rows: &[Vec<f64>]) -> Vec<Vec<u64>> {
    rows.iter().map(|r| row_bits(r)).collect()
}

/// A wrong GUID, and the model-exchange interface when the XML does not declare it, are
/// refused: fmi2Instantiate returns NULL and logs an error naming the value; the right GUID
/// works, and so does Model Exchange where the XML declares it (the valve).
pub fn wrong_guid_is_refused(s: &Subject) {
    let l = s.load();
    let zero = "{00000000-0000-0000-0000-000000000000}";
    let refused = |fmu_type, guid: &str, names: &str| match l
        .fmu
        .try_instantiate("refused", fmu_type, guid, None, false)
    {
        Ok(inst) => panic!(
            "{}: fmi2Instantiate({names}) returned an instance: {}",
            s.library,
            inst.all_messages()
        ),
        Err(log) => assert!(
            log.iter()
                .any(|e| e.status == ERROR && e.message.contains(names)),
            "{}: no error naming {names}: {log:?}",
            s.library
        ),
    };
    refused(CO_SIMULATION, zero, zero);
    if l.md.model_exchange {
        let me = l
            .fmu
            .try_instantiate("model exchange", MODEL_EXCHANGE, &l.md.guid, None, false)
            .unwrap_or_else(|log| {
                panic!(
                    "{}: the XML declares ModelExchange, but fmi2Instantiate refused it: {log:?}",
                    s.library
                )
            });
        // A Model Exchange instance refuses the co-simulation step.
        assert_eq!(me.do_step(0.0, 1e-3), ERROR, "{}", s.library);
    } else {
        refused(MODEL_EXCHANGE, &l.md.guid, "fmuType");
    }
    drop(l.fmu.instantiate("right guid"));
}

/// Every Real input with a declared bound, set beyond it (by the range's width, the
/// bound's size or 1, whichever is largest), is clamped to the bound with fmi2Warning and
/// a warning naming the input.
pub fn inputs_outside_their_range_are_clamped_with_a_warning(s: &Subject) {
    let l = s.load();
    let mut checked = 0;
    for v in
        l.md.variables
            .iter()
            .filter(|v| v.causality == "input" && v.ty == Type::Real)
    {
        let span = match (v.min, v.max) {
            (Some(lo), Some(hi)) => hi - lo,
            _ => 0.0,
        };
        for (bound, sign) in [(v.max, 1.0), (v.min, -1.0)] {
            let Some(bound) = bound else { continue };
            let beyond = bound + sign * span.max(bound.abs()).max(1.0);
            assert!(
                beyond.is_finite(),
                "{}: {} beyond {bound}",
                s.library,
                v.name
            );
            let inst = l.fmu.instantiate("clamp");
            inst.initialize();
            inst.take_logs();
            let st = inst.set_real(&[v.value_reference], &[beyond]);
            let what = format!("{}: {} = {beyond:e}", s.library, v.name);
            expect(&inst, st, WARNING, &what);
            assert!(
                inst.logs()
                    .iter()
                    .any(|e| e.status == WARNING && e.message.contains(&v.name)),
                "{what}: no warning naming it: {}",
                inst.all_messages()
            );
            assert_eq!(
                inst.real(v.value_reference),
                bound,
                "{what}: not read back as its bound"
            );
            checked += 1;
        }
    }
    assert!(checked > 0, "{}: no input with a declared range", s.library);
}

/// NaN, +inf and -inf into every Real input are refused with fmi2Error and a message, the
/// input keeps its value, and a state saved before restores the instance; restored after
/// a refused drive, it steps exactly as an instance that never saw the value. Where the XML
/// declares `canInterpolateInputs`, a non-finite input derivative is refused too.
pub fn non_finite_inputs_are_refused_and_change_nothing(s: &Subject) {
    let l = s.load();
    let bad = [f64::NAN, f64::INFINITY, f64::NEG_INFINITY];
    for v in
        l.md.variables
            .iter()
            .filter(|v| v.causality == "input" && v.ty == Type::Real)
    {
        for x in bad {
            let inst = started(&l, s, "non-finite");
            let r = v.value_reference;
            let before = inst.real(r);
            let (st, mut saved) = inst.get_state();
            expect(&inst, st, OK, "fmi2GetFMUstate");
            inst.take_logs();
            let what = format!("{}: {} = {x}", s.library, v.name);
            expect(&inst, inst.set_real(&[r], &[x]), ERROR, &what);
            assert!(
                inst.logs().iter().any(|e| e.status == ERROR),
                "{what}: the refusal is not logged"
            );
            let (st, after) = inst.get_real(&[r]);
            assert!(
                st == OK && after[0].to_bits() == before.to_bits(),
                "{what}: reads back {after:?} (status {st}), not {before}"
            );
            expect(
                &inst,
                inst.set_state(&saved),
                OK,
                "fmi2SetFMUstate after the error",
            );
            inst.free_state(&mut saved);
        }
    }
    if l.md.can_interpolate_inputs {
        for x in bad {
            let inst = started(&l, s, "non-finite rate");
            let what = format!("{}: d{}/dt = {x}", s.library, s.drive.0);
            let st = inst.set_real_input_derivatives(&[l.drive], &[1], &[x]);
            expect(&inst, st, ERROR, &what);
            assert!(
                inst.logs().iter().any(|e| e.status == ERROR),
                "{what}: the refusal is not logged"
            );
        }
    }
    for x in bad {
        let (reference, inst) = (started(&l, s, "ref"), started(&l, s, "bad"));
        let (st, mut saved) = inst.get_state();
        expect(&inst, st, OK, "fmi2GetFMUstate");
        expect(
            &inst,
            inst.set_real(&[l.drive], &[x]),
            ERROR,
            "the drive non-finite",
        );
        // After fmi2Error the standard's way on is a formerly saved state (2.1.3).
        expect(&inst, inst.set_state(&saved), OK, "fmi2SetFMUstate");
        inst.free_state(&mut saved);
        let (mut t_ref, mut t) = (0.0, 0.0);
        assert_eq!(
            bits(&steps(&inst, &l, s.step, &mut t, 20)),
            bits(&steps(&reference, &l, s.step, &mut t_ref, 20)),
            "{}: restored after a refused {x}, the instance steps differently",
            s.library
        );
    }
}

/// Every log category the XML declares is accepted (fmi2OK, nothing reported), alone and
/// together, on and off; an undeclared one is reported (a warning or error naming it).
/// With only `logFmiCalls` enabled, the messages of status fmi2OK are that category's
/// (the called functions' names, as its description says), every message's category is
/// a declared one, and with logging off no fmi2OK message comes.
pub fn log_categories_follow_the_model_description(s: &Subject) {
    let l = s.load();
    let declared: Vec<&str> = l.md.log_categories.iter().map(String::as_str).collect();
    assert!(!declared.is_empty(), "{}: no LogCategories", s.library);
    let inst = l
        .fmu
        .try_instantiate("log", CO_SIMULATION, &l.md.guid, None, true)
        .unwrap_or_else(|log| panic!("{}: {log:?}", s.library));
    let quiet = |what: &str, st: Status| {
        expect(&inst, st, OK, what);
        let loud: Vec<_> = inst
            .take_logs()
            .into_iter()
            .filter(|e| e.status != OK)
            .collect();
        assert!(loud.is_empty(), "{}: {what}: {loud:?}", s.library);
    };
    quiet("all declared on", inst.set_debug_logging(true, &declared));
    for c in &declared {
        quiet(c, inst.set_debug_logging(true, &[c]));
        quiet(c, inst.set_debug_logging(false, &[c]));
    }
    quiet("all declared off", inst.set_debug_logging(false, &declared));
    let undeclared = "noSuchCategory";
    let st = inst.set_debug_logging(true, &[undeclared]);
    assert!(
        st == WARNING || st == ERROR,
        "{}: an undeclared category gave status {st}",
        s.library
    );
    assert!(
        inst.take_logs()
            .iter()
            .any(|e| e.status == st && e.message.contains(undeclared)),
        "{}: the undeclared category is not named",
        s.library
    );
    if st == ERROR {
        // The instance is in Error; the rest needs a fresh one.
        return;
    }
    if declared.contains(&"logFmiCalls") {
        quiet(
            "logFmiCalls only",
            inst.set_debug_logging(true, &["logFmiCalls"]),
        );
        inst.initialize();
        expect(&inst, inst.do_step(0.0, s.step), OK, "fmi2DoStep");
        let log = inst.take_logs();
        assert!(
            log.iter()
                .any(|e| e.category == "logFmiCalls" && e.message.contains("fmi2DoStep")),
            "{}: logFmiCalls on, no message naming fmi2DoStep: {log:?}",
            s.library
        );
        for e in &log {
            assert!(
                declared.contains(&e.category.as_str()),
                "{}: category {} is not declared",
                s.library,
                e.category
            );
            assert!(
                e.status != OK || e.category == "logFmiCalls",
                "{}: a message of a category not enabled: {e}",
                s.library
            );
        }
        // (The call that turns logging off is itself logged, while logFmiCalls is on.)
        expect(&inst, inst.set_debug_logging(false, &[]), OK, "logging off");
        inst.take_logs();
        expect(&inst, inst.do_step(s.step, s.step), OK, "fmi2DoStep");
        let ok: Vec<_> = inst
            .take_logs()
            .into_iter()
            .filter(|e| e.status == OK)
            .collect();
        assert!(ok.is_empty(), "{}: logging off, yet {ok:?}", s.library);
    }
}

/// 50 steps of the drive in one instance, its state serialized, deserialized and set in
/// another; the same ramp of the drive into both: the continuations are equal bit for bit
/// (and move, so that something is compared).
pub fn serialized_state_continues_bit_for_bit_in_another_instance(s: &Subject) {
    let l = s.load();
    let a = started(&l, s, "a");
    let b = l.fmu.instantiate("b");
    let mut t = 0.0;
    steps(&a, &l, s.step, &mut t, 50);
    let (st, mut state) = a.get_state();
    expect(&a, st, OK, "fmi2GetFMUstate");
    let (st, bytes) = a.serialize(&state);
    expect(&a, st, OK, "fmi2SerializeFMUstate");
    let (st, mut back) = b.deserialize(&bytes);
    expect(&b, st, OK, "fmi2DeSerializeFMUstate");
    expect(&b, b.set_state(&back), OK, "fmi2SetFMUstate");
    a.free_state(&mut state);
    b.free_state(&mut back);
    let tail = |inst: &Instance| {
        let mut tk = t;
        (0..50)
            .flat_map(|k| {
                let u = s.drive.1 * (1.0 - 0.02 * k as f64);
                expect(inst, inst.set_real(&[l.drive], &[u]), OK, "fmi2SetReal");
                steps(inst, &l, s.step, &mut tk, 1)
            })
            .collect::<Vec<_>>()
    };
    let (tail_a, tail_b) = (tail(&a), tail(&b));
    assert_eq!(
        bits(&tail_a),
        bits(&tail_b),
        "{}: the continuation in another instance differs",
        s.library
    );
    assert!(
        tail_a.iter().any(|r| row_bits(r) != row_bits(&tail_a[0])),
        "{}: the continuation does not move: nothing is compared",
        s.library
    );
}

/// Issue 18, F1: a state saved after `fmi2SetupExperiment(startTime = 0.5)` and before
/// initialization (in the instantiated state, and again in initialization mode) is set
/// back, serialized and deserialized, and the deserialized state continues in another
/// instance from the start time (`fmi2SetFMUstate` and `fmi2DeSerializeFMUstate` agree).
/// Panics with the FMU's messages on the first call that is not fmi2OK.
pub fn state_saved_before_initialization_round_trips(fmu: &Fmu, h: f64) {
    for enter in [false, true] {
        let inst = fmu.instantiate("f1");
        assert_eq!(inst.setup(None, 0.5, None), OK);
        if enter {
            assert_eq!(inst.enter_init(), OK);
        }
        let (st, mut state) = inst.get_state();
        assert_eq!(st, OK, "{}", inst.all_messages());
        assert_eq!(inst.set_state(&state), OK, "{}", inst.all_messages());
        let (st, bytes) = inst.serialize(&state);
        assert_eq!(st, OK, "{}", inst.all_messages());
        let (st, mut back) = inst.deserialize(&bytes);
        assert_eq!(st, OK, "{}", inst.all_messages());
        // The deserialized state continues: initialization at the start time 0.5 s.
        let other = fmu.instantiate("f1 other");
        assert_eq!(other.set_state(&back), OK, "{}", other.all_messages());
        if !enter {
            assert_eq!(other.enter_init(), OK);
        }
        assert_eq!(other.exit_init(), OK, "{}", other.all_messages());
        assert_eq!(other.do_step(0.5, h), OK, "{}", other.all_messages());
        inst.free_state(&mut state);
        inst.free_state(&mut back);
    }
}

/// [`state_saved_before_initialization_round_trips`] for a subject.
pub fn f1_state_saved_before_initialization_round_trips(s: &Subject) {
    let l = s.load();
    state_saved_before_initialization_round_trips(&l.fmu, s.step);
}

// ---- Random legal call sequences -------------------------------------------------------

/// The calls of a sequence, each with its name in the standard's table and its weight in
/// the draw among the calls legal where the sequence stands.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Op {
    Setup,
    Enter,
    Exit,
    Step,
    Discard,
    SetInput,
    SetRate,
    GetReals,
    Save,
    Restore,
    Terminate,
    Reset,
    Logging,
}

const OPS: [(Op, &str, u32); 13] = [
    (Op::Setup, "fmi2SetupExperiment", 4),
    (Op::Enter, "fmi2EnterInitializationMode", 4),
    (Op::Exit, "fmi2ExitInitializationMode", 4),
    (Op::Step, "fmi2DoStep", 12),
    (Op::Discard, "fmi2DoStep", 1),
    (Op::SetInput, "fmi2SetReal", 4),
    (Op::SetRate, "fmi2SetRealInputDerivatives", 2),
    (Op::GetReals, "fmi2GetReal", 2),
    (Op::Save, "fmi2GetFMUstate", 4),
    (Op::Restore, "fmi2SetFMUstate", 2),
    (Op::Terminate, "fmi2Terminate", 1),
    (Op::Reset, "fmi2Reset", 1),
    (Op::Logging, "fmi2SetDebugLogging", 1),
];

/// Where a sequence stands: the slave's state in the standard's machine, the start time
/// once fmi2SetupExperiment has been called (the standard: after fmi2Instantiate or
/// fmi2Reset, before fmi2EnterInitializationMode), and the current communication point.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Where {
    state: State,
    start: Option<f64>,
    t: f64,
}

impl Where {
    const INSTANTIATED: Where = Where {
        state: State::Instantiated,
        start: None,
        t: 0.0,
    };

    /// Whether `op` is legal here: the table, the text's order of the set-up calls,
    /// input derivatives only where the XML declares `canInterpolateInputs`, and a
    /// discarded step only where the subject knows one.
    fn legal(&self, op: Op, saved: usize, l: &Loaded) -> bool {
        let name = OPS.iter().find(|(o, _, _)| *o == op).unwrap().1;
        table::allowed(name, self.state)
            && match op {
                Op::Setup => self.start.is_none(),
                Op::Enter => self.start.is_some(),
                Op::Restore => saved > 0,
                Op::SetRate => l.md.can_interpolate_inputs,
                Op::Discard => l.discard.is_some(),
                _ => true,
            }
    }

    /// The phase a saved state is counted in.
    fn phase(&self) -> usize {
        match (self.state, self.start) {
            (State::Instantiated, None) => 0,
            (State::Instantiated, Some(_)) => 1,
            (State::InitializationMode, _) => 2,
            (State::StepComplete, _) => 3,
            (State::StepFailed, _) => 4,
            (State::Terminated, _) => 5,
            (s, _) => unreachable!("a state saved in {s:?}"),
        }
    }
}

const PHASES: [&str; 6] = [
    "instantiated",
    "set up",
    "initialization mode",
    "step complete",
    "step failed",
    "terminated",
];

/// A state saved in the instance and its copy, deserialized from its bytes, in the twin.
struct Saved {
    a: FmuState,
    b: FmuState,
    at: Where,
}

/// One sequence: the instance, its twin (created at the first save and kept equal to it
/// through every save), where it stands, the states saved, the calls so far.
struct Sequence<'a> {
    l: &'a Loaded,
    s: &'a Subject,
    a: Instance<'a>,
    b: Option<Instance<'a>>,
    at: Where,
    saved: Vec<Saved>,
    calls: Vec<String>,
}

impl<'a> Sequence<'a> {
    fn fail(&self, what: &str) -> ! {
        let twin = self.b.as_ref().map_or(String::new(), |b| b.all_messages());
        panic!(
            "{}: {what}\n  at {:?}\n  calls: {}\n  instance: {}\n  twin: {twin}",
            self.s.library,
            self.at,
            self.calls.join(", "),
            self.a.all_messages()
        )
    }

    /// Runs `call` on the instance and the twin (if there is one): equal statuses.
    fn both(&self, call: impl Fn(&Instance<'a>) -> Status) -> Status {
        let st = call(&self.a);
        if let Some(b) = &self.b {
            let st_b = call(b);
            if st_b != st {
                self.fail(&format!("status {st} in the instance, {st_b} in the twin"));
            }
        }
        st
    }

    /// The Real inputs and outputs and the last successful time, wherever the table
    /// allows reading them: equal bit for bit in the twin.
    fn compare(&self) {
        let Some(b) = &self.b else { return };
        if table::allowed("fmi2GetReal", self.at.state) {
            let (st_a, ya) = self.a.get_real(&self.l.compared);
            let (st_b, yb) = b.get_real(&self.l.compared);
            if st_a != OK || st_b != OK {
                self.fail(&format!("fmi2GetReal: statuses {st_a}, {st_b}"));
            }
            if row_bits(&ya) != row_bits(&yb) {
                self.fail(&format!("the twin differs: {ya:?} against {yb:?}"));
            }
        }
        if table::allowed("fmi2GetRealStatus", self.at.state) {
            let (sa, ta) = self.a.real_status(LAST_SUCCESSFUL_TIME);
            let (sb, tb) = b.real_status(LAST_SUCCESSFUL_TIME);
            if sa != OK || sb != OK || ta.to_bits() != tb.to_bits() {
                self.fail(&format!(
                    "fmi2LastSuccessfulTime: {ta} ({sa}) against {tb} ({sb})"
                ));
            }
        }
    }

    fn ok(&self, st: Status, what: &str) {
        if st != OK {
            self.fail(&format!("{what} gave status {st}, not fmi2OK"));
        }
    }

    /// One random call among those legal where the sequence stands.
    fn random_call(&mut self, g: &mut XorShift64Star, saved_in: &mut [usize; 6]) {
        let legal: Vec<(Op, u32)> = OPS
            .iter()
            .filter(|(op, _, _)| self.at.legal(*op, self.saved.len(), self.l))
            .map(|(op, _, w)| (*op, *w))
            .collect();
        let total: u32 = legal.iter().map(|(_, w)| w).sum();
        let mut k = g.below(total as usize) as u32;
        let op = legal
            .iter()
            .find(|(_, w)| {
                let here = k < *w;
                k = k.saturating_sub(*w);
                here
            })
            .unwrap()
            .0;
        match op {
            Op::Setup => {
                let start = *g.pick(&[0.0, 0.5, 1.25]);
                let tolerance = *g.pick(&[None, Some(1e-5)]);
                let stop = *g.pick(&[None, Some(start + 1.0)]);
                self.calls
                    .push(format!("setup({tolerance:?}, {start}, {stop:?})"));
                let st = self.both(|i| i.setup(tolerance, start, stop));
                self.ok(st, "fmi2SetupExperiment");
                self.at.start = Some(start);
                self.at.t = start;
            }
            Op::Enter => {
                self.calls.push("enter".into());
                let st = self.both(|i| i.enter_init());
                self.ok(st, "fmi2EnterInitializationMode");
                self.at.state = State::InitializationMode;
            }
            Op::Exit => {
                self.calls.push("exit".into());
                let st = self.both(|i| i.exit_init());
                self.ok(st, "fmi2ExitInitializationMode");
                self.at.state = State::StepComplete;
                self.at.t = self.at.start.expect("set up before initialization");
            }
            Op::Step => {
                // A run of 1 to 20 communication steps (stopped by a discard).
                let h = self.s.step * *g.pick(&[1.0, 2.0]);
                for _ in 0..=g.below(20) {
                    let t = self.at.t;
                    self.calls.push(format!("step({t}, {h})"));
                    let st = self.both(|i| i.do_step(t, h));
                    match st {
                        // A warning is a completed step with a message (the cylinder's
                        // coupling monitor reports random flips of its flow input).
                        OK | WARNING => {
                            self.at.t = t + h;
                            // The end of the last completed step (2.1.8, fmi2LastSuccessfulTime).
                            let (st, lst) = self.a.real_status(LAST_SUCCESSFUL_TIME);
                            if st != OK || lst.to_bits() != self.at.t.to_bits() {
                                self.fail(&format!("fmi2LastSuccessfulTime {lst} ({st}) after it"));
                            }
                        }
                        DISCARD => {
                            self.at.state = State::StepFailed;
                            break;
                        }
                        _ => self.fail(&format!("fmi2DoStep gave status {st}")),
                    }
                    self.compare();
                }
            }
            Op::SetInput => {
                let (lo, hi) = self.l.drive_range;
                let u = (g.uniform(-1.0, 1.0) * self.s.drive.1).clamp(lo, hi);
                self.calls.push(format!("set({u})"));
                let st = self.both(|i| i.set_real(&[self.l.drive], &[u]));
                self.ok(st, "fmi2SetReal of a value in range");
            }
            Op::Discard => {
                let (set, h) = self.l.discard.as_ref().expect("legal only with a recipe");
                let (vrs, values): (Vec<u32>, Vec<f64>) = set.iter().copied().unzip();
                self.calls.push(format!("discard-recipe{set:?}"));
                let st = self.both(|i| i.set_real(&vrs, &values));
                self.ok(st, "fmi2SetReal of the discard recipe's tunable parameters");
                let t = self.at.t;
                self.calls.push(format!("step({t}, {h})"));
                let st = self.both(|i| i.do_step(t, *h));
                if st != DISCARD {
                    self.fail(&format!("the discard recipe's step gave status {st}"));
                }
                self.at.state = State::StepFailed;
            }
            Op::SetRate => {
                // A first derivative that moves the drive by up to its magnitude in 20
                // steps (an extrapolation leaving the range is clamped with a warning).
                let rate = g.uniform(-1.0, 1.0) * self.s.drive.1 / (20.0 * self.s.step);
                self.calls.push(format!("rate({rate})"));
                let st =
                    self.both(|i| i.set_real_input_derivatives(&[self.l.drive], &[1], &[rate]));
                self.ok(st, "fmi2SetRealInputDerivatives of order 1");
            }
            Op::GetReals => self.calls.push("get".into()),
            Op::Save => {
                self.calls.push("save".into());
                self.save();
                saved_in[self.at.phase()] += 1;
            }
            Op::Restore => {
                let k = g.below(self.saved.len());
                self.calls.push(format!("restore({k})"));
                let sv = &self.saved[k];
                let st = self.a.set_state(&sv.a);
                self.ok(st, "fmi2SetFMUstate");
                let b = self.b.as_ref().expect("a twin once a state is saved");
                let st = b.set_state(&sv.b);
                if st != OK {
                    self.fail(&format!("fmi2SetFMUstate in the twin gave {st}"));
                }
                self.at = sv.at;
            }
            Op::Terminate => {
                self.calls.push("terminate".into());
                let st = self.both(|i| i.terminate());
                self.ok(st, "fmi2Terminate");
                self.at.state = State::Terminated;
            }
            Op::Reset => {
                self.calls.push("reset".into());
                let st = self.both(|i| i.reset());
                self.ok(st, "fmi2Reset");
                self.at = Where::INSTANTIATED;
            }
            Op::Logging => {
                let on = g.below(2) == 1;
                let cats: Vec<&str> = self
                    .l
                    .md
                    .log_categories
                    .iter()
                    .filter(|_| g.below(2) == 1)
                    .map(String::as_str)
                    .collect();
                self.calls.push(format!("logging({on}, {cats:?})"));
                let st = self.both(|i| i.set_debug_logging(on, &cats));
                self.ok(st, "fmi2SetDebugLogging with declared categories");
            }
        }
        self.compare();
    }

    /// Saves the instance's state; serializes it; deserializes the bytes in the twin
    /// (created now if there is none), which re-serializes them to the same bytes; sets it
    /// there. From here the twin follows the instance.
    fn save(&mut self) {
        let (st, sa) = self.a.get_state();
        self.ok(st, "fmi2GetFMUstate");
        let (st, bytes) = self.a.serialize(&sa);
        self.ok(st, "fmi2SerializeFMUstate");
        if self.b.is_none() {
            self.b = Some(self.l.fmu.instantiate("twin"));
        }
        let b = self.b.as_ref().unwrap();
        let (st, sb) = b.deserialize(&bytes);
        if st != OK {
            self.fail(&format!(
                "its own bytes are refused by fmi2DeSerializeFMUstate ({st})"
            ));
        }
        let (st, again) = b.serialize(&sb);
        if st != OK || again != bytes {
            self.fail(&format!(
                "deserialized, it serializes to other bytes (status {st}, {} bytes against {})",
                again.len(),
                bytes.len()
            ));
        }
        let st = b.set_state(&sb);
        if st != OK {
            self.fail(&format!(
                "the deserialized state is refused by fmi2SetFMUstate ({st})"
            ));
        }
        self.saved.push(Saved {
            a: sa,
            b: sb,
            at: self.at,
        });
        if self.saved.len() > 3 {
            let mut old = self.saved.remove(0);
            self.free(&mut old);
        }
    }

    fn free(&self, sv: &mut Saved) {
        self.ok(self.a.free_state(&mut sv.a), "fmi2FreeFMUstate");
        if let Some(b) = &self.b {
            self.ok(b.free_state(&mut sv.b), "fmi2FreeFMUstate in the twin");
        }
    }

    fn finish(mut self) {
        self.compare();
        for mut sv in std::mem::take(&mut self.saved) {
            self.free(&mut sv);
        }
    }
}

/// `sequences` seeded random legal call sequences of 120 draws each (a draw of fmi2DoStep is
/// a run of 1 to 20 steps; with a discard recipe, a draw may discard a step): every state saved
/// round-trips through its bytes into a twin instance, which then follows the same calls
/// with the same statuses and values; states are saved in each phase (instantiated, set
/// up, initialization mode, step complete, terminated) at least three times in all.
pub fn random_legal_sequences_round_trip_every_saved_state(s: &Subject, sequences: usize) {
    let l = s.load();
    let mut g = XorShift64Star(0x5eed_2026_1222_0018);
    let mut saved_in = [0usize; 6];
    let mut steps = 0;
    for case in 0..sequences {
        let mut seq = Sequence {
            l: &l,
            s,
            a: l.fmu.instantiate(&format!("sequence {case}")),
            b: None,
            at: Where::INSTANTIATED,
            saved: Vec::new(),
            calls: Vec::new(),
        };
        for _ in 0..120 {
            seq.random_call(&mut g, &mut saved_in);
        }
        steps += seq.calls.iter().filter(|c| c.starts_with("step")).count();
        seq.finish();
    }
    eprintln!(
        "{}: {sequences} sequences, {steps} steps completed, states saved per phase {:?}",
        s.library,
        PHASES.iter().zip(saved_in).collect::<Vec<_>>()
    );
    for (phase, n) in PHASES.iter().zip(saved_in) {
        assert!(
            n >= 3 || (*phase == "step failed" && s.discard.is_none()),
            "{}: states saved per phase {:?}: too few in {phase}",
            s.library,
            PHASES.iter().zip(saved_in).collect::<Vec<_>>()
        );
    }
}

/// The whole suite as `#[test]` functions, for a [`Subject`] (a constant or a path to
/// one): `fmi_import::conformance_tests!(SUBJECT);` in an FMU crate's test file.
#[macro_export]
macro_rules! conformance_tests {
    ($subject:expr) => {
        #[test]
        fn a_wrong_guid_and_model_exchange_are_refused() {
            $crate::conformance::wrong_guid_is_refused(&$subject);
        }
        #[test]
        fn every_real_input_outside_its_declared_range_is_clamped_with_a_warning() {
            $crate::conformance::inputs_outside_their_range_are_clamped_with_a_warning(&$subject);
        }
        #[test]
        fn non_finite_inputs_are_refused_and_change_nothing() {
            $crate::conformance::non_finite_inputs_are_refused_and_change_nothing(&$subject);
        }
        #[test]
        fn log_categories_follow_the_model_description() {
            $crate::conformance::log_categories_follow_the_model_description(&$subject);
        }
        #[test]
        fn a_serialized_state_continues_bit_for_bit_in_another_instance() {
            $crate::conformance::serialized_state_continues_bit_for_bit_in_another_instance(
                &$subject,
            );
        }
        #[test]
        fn f1_a_state_saved_before_initialization_round_trips() {
            $crate::conformance::f1_state_saved_before_initialization_round_trips(&$subject);
        }
        #[test]
        fn every_state_of_random_legal_sequences_round_trips_into_a_twin() {
            $crate::conformance::random_legal_sequences_round_trip_every_saved_state(&$subject, 12);
        }
    };
}
