"""The FMI 3.0 build of the valve (target/fmu/servovalve-fmi3.fmu, crates/servovalve-fmu3):
fmpy validates and simulates it; its modelDescription carries the FMI 2.0 FMU's variables
and ModelStructure (one source: the XML and its variable table); driven through the same
call sequence as the FMI 2.0 FMU (target/fmu/servovalve.fmu) it gives the same numbers
bit for bit (same model core, same variable store, same step code; the oracle is the FMI
2.0 FMU, which the rest of the suite checks against physics and SciPy); a call the FMI 3.0
state machine does not allow, or one the FMU does not support, is refused with fmi3Error
and a log line, never a crash."""
import ctypes
import math
import re
import subprocess
import zipfile
from pathlib import Path

import fmpy
import numpy as np
import pytest
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Slave
from fmpy.fmi3 import FMU3Slave, fmi3LogMessageCallback
from fmpy.validation import validate_fmu

import fmu_run
from test_package import glibc_versions

FMU3 = fmu_run.ROOT / "target" / "fmu" / "servovalve-fmi3.fmu"
PORTABLE3 = fmu_run.ROOT / "target" / "x86_64-unknown-linux-gnu" / "release" / "libservovalve_fmu3.so"
STANDARD_TYPES = Path(fmpy.__file__).parent / "c-code" / "fmi3FunctionTypes.h"
FMI3_ERROR = 3
TIME_VR = 0


@pytest.fixture(scope="session")
def fmu3() -> str:
    if not FMU3.is_file():
        pytest.fail(f"{FMU3} is missing: build it with `bash tools/build.sh` (fmu-pack --fmi3)")
    return str(FMU3)


def test_fmpy_validation_reports_no_problem(fmu3):
    problems = validate_fmu(fmu3)
    assert problems == [], "\n".join(problems)


def test_the_archive_holds_the_shipped_binaries_which_export_every_fmi3_function(fmu3, tmp_path):
    with zipfile.ZipFile(fmu3) as z:
        assert sorted(z.namelist()) == sorted([
            "modelDescription.xml", "binaries/x86_64-linux/servovalve_fmi3.so",
            "binaries/x86_64-windows/servovalve_fmi3.dll", "documentation/index.html"])
        so = tmp_path / "servovalve_fmi3.so"
        so.write_bytes(z.read("binaries/x86_64-linux/servovalve_fmi3.so"))
        assert z.read("binaries/x86_64-windows/servovalve_fmi3.dll")[:2] == b"MZ"
        html = z.read("documentation/index.html").decode()
    assert so.read_bytes() == PORTABLE3.read_bytes(), \
        "the packaged binary is not the one tools/build.sh made for glibc 2.17"
    assert max(glibc_versions(so)) <= (2, 17)
    # The exports are exactly the standard's functions (its header's fmi3XxxTYPE names).
    standard = set(re.findall(r"\b(fmi3\w+)TYPE\b", STANDARD_TYPES.read_text()))
    assert len(standard) > 70
    out = subprocess.run(["nm", "-D", "--defined-only", str(so)], capture_output=True, text=True, check=True).stdout
    exported = {line.split()[-1] for line in out.splitlines() if line.strip()}
    assert exported == standard, (sorted(standard - exported), sorted(exported - standard))
    for v in read_model_description(fmu3).modelVariables:
        assert f"<td>{v.name}</td>" in html or v.name == "time", v.name


def test_the_fmi3_description_has_the_fmi2_variables_and_model_structure(fmu, fmu3):
    md2, md3 = read_model_description(fmu), read_model_description(fmu3)
    assert md3.fmiVersion == "3.0" and md2.fmiVersion == "2.0"
    assert md3.instantiationToken == md2.guid
    assert md3.coSimulation.modelIdentifier == "servovalve_fmi3" != md2.coSimulation.modelIdentifier
    types = {"Real": "Float64", "Integer": "Int32", "Boolean": "Boolean"}
    v3 = {v.name: v for v in md3.modelVariables}
    (time,) = [v for v in md3.modelVariables if v.causality == "independent"]
    assert (time.name, time.valueReference, time.type) == ("time", TIME_VR, "Float64")
    assert len(v3) == len(md2.modelVariables) + 1
    for a in md2.modelVariables:
        b = v3[a.name]
        assert b.type == types[a.type], a.name
        for attr in ("valueReference", "causality", "variability", "unit", "displayUnit", "description"):
            assert getattr(b, attr) == getattr(a, attr), (a.name, attr)
        for attr in ("start", "min", "max"):
            x, y = getattr(a, attr), getattr(b, attr)
            assert (x is None) == (y is None), (a.name, attr)
            if x is not None:
                assert float(x) == float(y) if a.type != "Boolean" else x == y, (a.name, attr, x, y)
    # ModelStructure: the same unknowns with the same dependencies (by variable).
    def structure(unknowns):
        return {u.variable.name: sorted(d.name for d in (u.dependencies or [])) for u in unknowns}
    assert structure(md3.outputs) == structure(md2.outputs)
    assert structure(md3.initialUnknowns) == structure(md2.initialUnknowns)
    assert len(md3.outputs) == sum(v.causality == "output" for v in md2.modelVariables)


def command(t: float) -> float:
    """The cross-check signal of fmu-pack (tools/fmu-pack/src/model.rs): a 0-100 % step at
    1 ms, then a 250 Hz sine of 5 V +- 2.5 V from 8 ms."""
    if t < 1e-3:
        return 0.0
    if t < 8e-3:
        return 10.0
    return 5.0 + 2.5 * math.sin(2 * math.pi * 250.0 * (t - 8e-3))


class Instance:
    """One FMU of either version, initialized the same way: tolerance, start 0."""

    def __init__(self, fmu_path: str, version: int, tolerance=1e-6):
        self.md = md = read_model_description(fmu_path)
        self.version = version
        outs = [v for v in md.modelVariables if v.causality == "output"]
        self.real = [v.valueReference for v in outs if v.type in ("Real", "Float64")]
        self.real_names = [v.name for v in outs if v.type in ("Real", "Float64")]
        self.boolean = [v.valueReference for v in outs if v.type == "Boolean"]
        self.inputs = [v.valueReference for v in md.modelVariables if v.causality == "input"]
        self.vr = {v.name: v.valueReference for v in md.modelVariables}
        cls = FMU2Slave if version == 2 else FMU3Slave
        self.f = f = cls(guid=md.guid, unzipDirectory=extract(fmu_path),
                         modelIdentifier=md.coSimulation.modelIdentifier, instanceName=f"v{version}")
        f.instantiate()
        if version == 2:
            f.setupExperiment(tolerance=tolerance, startTime=0.0)
            f.enterInitializationMode()
            self.get_r, self.set_r = f.getReal, f.setReal
        else:
            f.enterInitializationMode(tolerance=tolerance, startTime=0.0)
            self.get_r, self.set_r = f.getFloat64, f.setFloat64
        f.exitInitializationMode()

    def outputs(self):
        return self.get_r(self.real), self.f.getBoolean(self.boolean)

    def step(self, t, h):
        self.f.doStep(currentCommunicationPoint=t, communicationStepSize=h)

    def derivative(self, unknowns, known):
        """d(unknowns)/d(known), the state held (FMI 2.0 and 3.0 directional derivatives)."""
        return self.f.getDirectionalDerivative(unknowns, [known], [1.0])

    def close(self):
        self.f.terminate()
        self.f.freeInstance()


def run(fmu_path: str, version: int, stop=0.02, step=1e-4, tolerance=1e-6):
    """The standard case driven by hand, the same calls for both versions: the command
    set at every communication point (held over the step: no input derivatives), every
    output read after initialization and after each step."""
    fmu = Instance(fmu_path, version, tolerance)
    first = fmu.outputs()
    rows, flags = [first[0]], [first[1]]
    n = round(stop / step)
    for k in range(n):
        t = k * step
        fmu.set_r([fmu.vr["u_cmd"]], [command(t)])
        fmu.step(t, step)
        r, b = fmu.outputs()
        rows.append(r)
        flags.append(b)
    if version == 3:
        assert fmu.get_r([TIME_VR])[0] == pytest.approx(n * step, rel=1e-12)
    fmu.close()
    return np.array(rows), np.array(flags), fmu.real_names


def test_outputs_agree_with_the_fmi2_fmu_bit_for_bit(fmu, fmu3):
    r2, b2, names = run(fmu, 2)
    r3, b3, names3 = run(fmu3, 3)
    assert names == names3
    assert r2.shape == r3.shape == (201, len(names))
    # The case moves: the spool goes from rest to near full stroke after the step.
    x = names.index("x_s_rel")
    assert abs(r2[10, x]) < 1e-9 and r2[79, x] > 0.95
    same = r2 == r3
    if not same.all():
        i, j = np.argwhere(~same)[0]
        pytest.fail(f"{names[j]} differs at sample {i}: {r2[i, j]!r} (FMI 2.0) against {r3[i, j]!r} (FMI 3.0)")
    assert (b2 == b3).all()


def test_directional_derivatives_agree_with_the_fmi2_fmu(fmu, fmu3):
    # After a command step, the state moving: every output by every input, both versions.
    a, b = Instance(fmu, 2), Instance(fmu3, 3)
    for x in (a, b):
        x.set_r([x.vr["u_cmd"]], [6.0])
        for k in range(30):
            x.step(k * 1e-4, 1e-4)
    assert a.real == b.real and a.inputs == b.inputs
    total = 0.0
    for known in a.inputs:
        da, db = a.derivative(a.real, known), b.derivative(b.real, known)
        assert da == db, known
        total += sum(abs(d) for d in da)
    assert total > 0, "no output depends on any input: the comparison would be empty"
    a.close()
    b.close()


def test_fmpy_simulate_fmu_gives_the_fmi2_result(fmu, fmu3):
    # fmpy's own master, a constant command (start value): the two versions' results agree
    # to round-off (here: exactly).
    kw = dict(stop_time=0.01, output_interval=1e-4, start_values={"u_cmd": 4.0}, relative_tolerance=1e-5)
    a, b = simulate_fmu(fmu, **kw), simulate_fmu(fmu3, **kw)
    names = [n for n in a.dtype.names if n != "time" and a.dtype[n].kind == "f"]
    assert len(a) == len(b) == 101
    np.testing.assert_array_equal(a["time"], b["time"])
    for n in names:
        scale = max(np.max(np.abs(a[n])), 1e-300)
        assert np.max(np.abs(a[n] - b[n])) <= 1e-12 * scale, n
    assert b["x_s_rel"][-1] > 0.3


def test_fmu_state_round_trip_continues_bit_for_bit(fmu3):
    md = read_model_description(fmu3)
    f = FMU3Slave(guid=md.guid, unzipDirectory=extract(fmu3), modelIdentifier="servovalve_fmi3", instanceName="s")
    f.instantiate()
    f.enterInitializationMode(startTime=0.0)
    f.exitInitializationMode()
    u, x = (next(v.valueReference for v in md.modelVariables if v.name == n) for n in ("u_cmd", "x_s_rel"))
    f.setFloat64([u], [8.0])
    f.doStep(0.0, 1e-3)
    saved = f.serializeFMUState(f.getFMUState())
    f.doStep(1e-3, 1e-3)
    first = f.getFloat64([x, TIME_VR])
    f.setFMUState(f.deserializeFMUState(saved))
    assert f.getFloat64([TIME_VR]) == [1e-3]
    f.doStep(1e-3, 1e-3)
    assert f.getFloat64([x, TIME_VR]) == first
    f.terminate()
    f.freeInstance()


class Logged:
    """An FMU3Slave whose log messages are kept (status, category, message)."""

    def __init__(self, fmu3: str):
        self.md = read_model_description(fmu3)
        self.messages = []

        def log(env, status, category, message):
            self.messages.append((status, category.decode(), message.decode()))

        self.f = FMU3Slave(guid=self.md.guid, unzipDirectory=extract(fmu3), modelIdentifier="servovalve_fmi3",
                           instanceName="bad")
        self.callback = log

    def instantiate(self, **kw):
        self.f.instantiate(logMessage=self.callback, **kw)
        return self.f

    def refused(self, call, *args) -> str:
        """`call` must return fmi3Error; the log line it gave."""
        before = len(self.messages)
        with pytest.raises(FMICallException) as e:
            call(*args)
        assert e.value.status == FMI3_ERROR
        new = self.messages[before:]
        assert new and new[-1][0] == FMI3_ERROR and new[-1][1] == "logStatusError", new
        return new[-1][2]


def test_an_illegal_call_order_is_refused_with_fmi3error_and_recovered_by_reset(fmu3):
    lg = Logged(fmu3)
    f = lg.instantiate()
    # A step before initialization: the state machine refuses it.
    msg = lg.refused(f.doStep, 0.0, 1e-4)
    assert msg == "fmi3DoStep called in state Instantiated", msg
    # The instance is in Error now: only recovery and release are accepted.
    assert lg.refused(f.enterInitializationMode) == "fmi3EnterInitializationMode called in state Error"
    f.reset()
    f.enterInitializationMode(startTime=0.0)
    f.exitInitializationMode()
    # fmi3EnterStepMode is legal in Event Mode only; ExitInitializationMode led to Step Mode.
    assert lg.refused(f.enterStepMode) == "fmi3EnterStepMode called in state StepMode"
    f.reset()
    f.enterInitializationMode(startTime=0.0)
    f.exitInitializationMode()
    # A wrong time, a wrong type, a non-scalar count, the independent variable set.
    assert "is not the instance's time" in lg.refused(f.doStep, 0.5, 1e-4)
    f.reset()
    f.enterInitializationMode(startTime=0.0)
    f.exitInitializationMode()
    assert "no Float32 variable" in lg.refused(f.getFloat32, [1])
    f.reset()
    f.enterInitializationMode(startTime=0.0)
    f.exitInitializationMode()
    assert "independent variable" in lg.refused(f.setFloat64, [TIME_VR], [1.0])
    f.reset()
    f.enterInitializationMode(startTime=0.0)
    f.exitInitializationMode()
    # After all that, the instance steps normally.
    f.doStep(0.0, 1e-4)
    assert f.getFloat64([TIME_VR]) == [1e-4]
    f.terminate()
    f.freeInstance()


@pytest.mark.parametrize("call, why", [
    ("fmi3EnterEventMode", "no Event Mode"),
    ("fmi3EvaluateDiscreteStates", "no Event Mode"),
    ("fmi3EnterConfigurationMode", "no structural parameters"),
    ("fmi3EnterContinuousTimeMode", "Co-Simulation only"),
])
def test_unsupported_functions_return_fmi3error_with_the_reason(fmu3, call, why):
    lg = Logged(fmu3)
    f = lg.instantiate()
    f.enterInitializationMode(startTime=0.0)
    f.exitInitializationMode()
    fn = getattr(f.dll, call)
    fn.restype = ctypes.c_int
    fn.argtypes = [ctypes.c_void_p]
    assert fn(f.component) == FMI3_ERROR
    status, category, message = lg.messages[-1]
    assert status == FMI3_ERROR and message.startswith(call + ":") and why in message, lg.messages[-1]
    f.freeInstance()


def test_a_wrong_token_or_event_mode_gives_no_instance_and_says_why(fmu3):
    lg = Logged(fmu3)
    with pytest.raises(Exception, match="Failed to instantiate"):
        lg.instantiate(eventModeUsed=True)
    assert "hasEventMode = false" in lg.messages[-1][2]
    lg.f.guid = "{not-the-token}"
    with pytest.raises(Exception, match="Failed to instantiate"):
        lg.instantiate()
    assert "instantiationToken {not-the-token} does not match" in lg.messages[-1][2]
