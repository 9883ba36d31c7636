"""One conformance suite over the four shipped FMUs (servovalve, cylinder, supply,
controller), through fmpy's low-level FMI 2.0 co-simulation API.

The oracles are the standard's text and each FMU's own modelDescription.xml, never the
project's code: a wrong GUID makes fmi2Instantiate return NULL (FMI 2.0.4, 2.1.5); an input
set outside its declared [min, max] is clamped into it with a warning naming it and read
back clamped (the project's documented policy, checked against the XML's bounds); a
non-finite value is refused with fmi2Error and changes nothing; every declared log category
is accepted and an undeclared one is reported; a state serialised in one instance continues
bit for bit in another (2.1.8); and every state that a random *legal* call sequence produces
round-trips through fmi2SerializeFMUstate / fmi2DeSerializeFMUstate: its bytes are accepted
back, re-serialise to the same bytes, and continue exactly as the instance it came from.
The random sequences are drawn from a fixed seed, so every run checks the same sequences.
"""
import math
import random
from pathlib import Path

import pytest
from fmpy import read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import (FMU2Slave, calloc, fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE,
                       fmi2CallbackFunctions, fmi2CallbackLoggerTYPE, free)

import fmu_run

ROOT = Path(__file__).resolve().parents[2]
MODELS = ["servovalve", "cylinder", "supply", "controller"]
# One input per model that drives it away from rest, and a value for it inside its range.
DRIVE = {"servovalve": ("u_cmd", 4.0), "cylinder": ("q_A", 2e-5), "supply": ("q_S", 1e-4),
         "controller": ("x_p", 0.1)}
STEP = 1e-4
WARNING, ERROR = 1, 3


def fmu_path(name: str) -> str:
    path = ROOT / "target" / "fmu" / f"{name}.fmu"
    if not path.is_file():
        pytest.fail(f"{path} is missing: build it with `bash tools/build.sh`")
    return str(path)


class Slave:
    """One co-simulation instance whose log messages are kept as (status, category, text)."""

    def __init__(self, name: str, instance: str = "a", guid: str | None = None):
        path = fmu_path(name)
        self.md = read_model_description(path)
        self.vars = {v.name: v for v in self.md.modelVariables}
        self.log: list[tuple[int, str, str]] = []

        @fmi2CallbackLoggerTYPE
        def logger(env, inst, status, category, message):
            self.log.append((status, category.decode(errors="replace") if category else "",
                             message.decode(errors="replace") if message else ""))

        self._logger = logger  # the callback lives as long as the instance
        self._callbacks = fmi2CallbackFunctions()
        self._callbacks.logger = logger
        self._callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
        self._callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
        self.fmu = FMU2Slave(guid=guid or self.md.guid, unzipDirectory=fmu_run.unzipped(path),
                             modelIdentifier=self.md.coSimulation.modelIdentifier, instanceName=instance)
        self.fmu.instantiate(callbacks=self._callbacks, loggingOn=True)

    def vr(self, name: str) -> int:
        return self.vars[name].valueReference

    def set(self, name: str, value: float):
        self.fmu.setReal([self.vr(name)], [value])

    def get(self, name: str) -> float:
        return self.fmu.getReal([self.vr(name)])[0]

    def outputs(self) -> list[float]:
        vrs = [v.valueReference for v in self.md.modelVariables if v.causality == "output" and v.type == "Real"]
        return self.fmu.getReal(vrs)

    def start(self, t0: float = 0.0):
        self.fmu.setupExperiment(startTime=t0)
        self.fmu.enterInitializationMode()
        self.fmu.exitInitializationMode()

    def steps(self, t: float, n: int) -> tuple[float, list[list[float]]]:
        out = []
        for _ in range(n):
            self.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=STEP)
            t += STEP
            out.append(self.outputs())
        return t, out

    def messages(self, status: int) -> list[str]:
        return [m for s, _, m in self.log if s == status]

    def close(self):
        self.fmu.freeInstance()


@pytest.fixture(params=MODELS)
def model(request):
    return request.param


def real_inputs(name: str):
    md = read_model_description(fmu_path(name))
    return [v for v in md.modelVariables if v.causality == "input" and v.type == "Real"]


def test_a_wrong_guid_is_refused_at_instantiation(model):
    with pytest.raises(Exception, match="Failed to instantiate"):
        Slave(model, guid="{00000000-0000-0000-0000-000000000000}")


def test_every_real_input_outside_its_declared_range_is_clamped_with_a_warning_naming_it(model):
    for v in real_inputs(model):
        for bound, attr in ((v.max, "max"), (v.min, "min")):
            if bound is None:
                continue
            lo, hi = float(v.min), float(v.max)
            beyond = float(bound) + (1.0 if attr == "max" else -1.0) * max(hi - lo, abs(float(bound)), 1.0)
            s = Slave(model)
            try:
                s.start()
                n = len(s.log)
                s.set(v.name, beyond)  # a warning, not an error: fmpy raises only above fmi2Warning
                warned = [m for st, _, m in s.log[n:] if st == WARNING]
                assert any(v.name in m for m in warned), f"{v.name} = {beyond:e}: no warning naming it: {s.log[n:]}"
                assert s.get(v.name) == float(bound), f"{v.name} read back {s.get(v.name)!r}, not its {attr} {bound}"
            finally:
                s.close()


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
def test_a_non_finite_input_is_refused_and_changes_nothing(model, bad):
    drive, value = DRIVE[model]
    ref, s = Slave(model, "ref"), Slave(model, "bad")
    try:
        for x in (ref, s):
            x.start()
            x.set(drive, value)
        before = s.get(drive)
        saved = s.fmu.getFMUstate()
        with pytest.raises(FMICallException) as e:
            s.set(drive, bad)
        assert e.value.status == ERROR
        assert s.get(drive) == before, "the refused value was stored"
        assert s.messages(ERROR), "the refusal is not logged"
        # After fmi2Error the standard's way on is a formerly stored state (FMI 2.0.4,
        # 2.1.3): restored, the instance goes on exactly like one that never saw the value.
        s.fmu.setFMUstate(saved)
        assert s.steps(0.0, 20)[1] == ref.steps(0.0, 20)[1]
    finally:
        ref.close()
        s.close()


def test_every_declared_log_category_is_accepted_and_an_undeclared_one_is_reported(model):
    s = Slave(model)
    try:
        declared = [c.name for c in s.md.logCategories]
        assert len(declared) == 7, declared
        n = len(s.log)
        s.fmu.setDebugLogging(True, declared)
        assert not [m for st, _, m in s.log[n:] if st >= WARNING], s.log[n:]
        n = len(s.log)
        s.fmu.setDebugLogging(True, ["noSuchCategory"])
        assert any("noSuchCategory" in m for st, _, m in s.log[n:] if st >= WARNING), s.log[n:]
    finally:
        s.close()


def test_a_serialised_state_continues_bit_for_bit_in_another_instance(model):
    drive, value = DRIVE[model]
    a, b = Slave(model, "a"), Slave(model, "b")
    try:
        a.start()
        a.set(drive, value)
        t, _ = a.steps(0.0, 50)
        blob = a.fmu.serializeFMUstate(a.fmu.getFMUstate())
        b.fmu.setFMUstate(b.fmu.deSerializeFMUstate(blob))
        # The same ramp of the driving input into both (a controller saturated by a step
        # would hold its output and check nothing).
        tails = []
        for x in (a, b):
            tail, tk = [], t
            for k in range(50):
                x.set(drive, value * (1.0 - 0.02 * k))
                tk, out = x.steps(tk, 1)
                tail += out
            tails.append(tail)
        tail_a, tail_b = tails
        assert tail_a == tail_b, "the continuation in another instance differs"
        assert any(r != tail_a[0] for r in tail_a), "the continuation does not move: nothing is checked"
    finally:
        a.close()
        b.close()


# The legal co-simulation call sequence (FMI 2.0.4, section 4.2.4, the state machine of a
# slave): instantiated -> [setupExperiment] -> initialization mode -> step complete, with
# fmi2SetReal on inputs in initialization mode and between steps, and fmi2GetFMUstate legal
# in each of these states. A "phase" is where the sequence stands when a state is saved.
PHASES = ("instantiated", "setup", "initialization", "stepping")


def _advance(s: Slave, phase: str, t0: float, t: float, drive: str, values: list[float]) -> tuple[float, list]:
    """From `phase`, the rest of the legal sequence to 20 steps past t with the inputs `values`."""
    if phase == "instantiated":
        s.fmu.setupExperiment(startTime=t0)
    if phase in ("instantiated", "setup"):
        s.fmu.enterInitializationMode()
    if phase in ("instantiated", "setup", "initialization"):
        s.fmu.exitInitializationMode()
        t = t0
    rows = []
    for v in values:
        s.set(drive, v)
        t, out = s.steps(t, 5)
        rows += out
    return t, rows


def test_every_state_of_random_legal_sequences_round_trips_through_its_bytes(model):
    drive, value = DRIVE[model]
    var = read_model_description(fmu_path(model)).modelVariables
    lo, hi = [(float(v.min), float(v.max)) for v in var if v.name == drive][0]
    rng = random.Random(20261222)  # fixed: every run checks the same sequences
    checked = {p: 0 for p in PHASES}
    for case in range(12):
        t0 = rng.choice([0.0, 0.5, 1.25])
        phase = PHASES[case % len(PHASES)]
        a = Slave(model, "a")
        b = Slave(model, "b")
        try:
            t = t0
            if phase != "instantiated":
                a.fmu.setupExperiment(startTime=t0)
            if phase in ("initialization", "stepping"):
                a.fmu.enterInitializationMode()
                a.set(drive, rng.uniform(0.5, 1.0) * value)
            if phase == "stepping":
                a.fmu.exitInitializationMode()
                for _ in range(rng.randint(1, 4)):
                    a.set(drive, min(hi, max(lo, rng.uniform(-1.0, 1.0) * value)))
                    t, _ = a.steps(t, rng.randint(1, 30))
            blob = a.fmu.serializeFMUstate(a.fmu.getFMUstate())
            what = f"{model}: state saved in phase {phase!r} (start time {t0}, t = {t})"
            try:
                state_b = b.fmu.deSerializeFMUstate(blob)
            except FMICallException:
                pytest.fail(f"{what}: its own bytes are refused: {b.log[-3:]}")
            assert b.fmu.serializeFMUstate(state_b) == blob, f"{what}: re-serialises to other bytes"
            b.fmu.setFMUstate(state_b)
            values = [rng.uniform(-1.0, 1.0) * value for _ in range(4)]
            _, rows_a = _advance(a, phase, t0, t, drive, values)
            _, rows_b = _advance(b, phase, t0, t, drive, values)
            assert rows_a == rows_b, f"{what}: the restored instance continues differently"
            checked[phase] += 1
        finally:
            a.close()
            b.close()
    assert all(n >= 3 for n in checked.values()), checked
