"""The FMI 3.0 builds of the four FMUs (target/fmu/<model>-fmi3.fmu, crates/<model>-fmu3
over crates/fmi3): fmpy validates and simulates each; its modelDescription carries the FMI
2.0 FMU's variables and ModelStructure (one source: the XML and its variable table);
driven through the same call sequence as the FMI 2.0 FMU (target/fmu/<model>.fmu) it gives
the same numbers bit for bit (same model core, same variable store, same step code; the
oracle is the FMI 2.0 FMU, which the rest of the suite checks against physics, SciPy and
the monolith); a call the FMI 3.0 state machine does not allow, or one the FMU does not
support, is refused with fmi3Error and a log line, never a crash (checked on the valve:
the layer is the same for all four)."""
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
from fmpy.fmi3 import FMU3Slave
from fmpy.validation import validate_fmu

import fmu_run
from test_package import glibc_versions

TARGET = fmu_run.ROOT / "target"
STANDARD_TYPES = Path(fmpy.__file__).parent / "c-code" / "fmi3FunctionTypes.h"
FMI3_ERROR = 3
TIME_VR = 0
LPM = 1 / 60000.0  # l/min in m^3/s


def valve_command(t: float) -> float:
    """fmu-pack's cross-check signal (tools/fmu-pack/src/model.rs): a 0-100 % step at
    1 ms, then a 250 Hz sine of 5 V +- 2.5 V from 8 ms."""
    if t < 1e-3:
        return 0.0
    if t < 8e-3:
        return 10.0
    return 5.0 + 2.5 * math.sin(2 * math.pi * 250.0 * (t - 8e-3))


def cylinder_q_a(t: float) -> float:
    """fmu-pack's: 5 l/min into A from 10 ms, a 25 Hz cosine of that amplitude from 50 ms."""
    if t < 10e-3:
        return 0.0
    if t < 50e-3:
        return 5 * LPM
    return 5 * LPM * math.cos(2 * math.pi * 25.0 * (t - 50e-3))


def supply_draw(t: float) -> float:
    """fmu-pack's: the draw steps to 10 l/min at 10 ms, 28 l/min at 40 ms, 0 at 70 ms."""
    return LPM * (0.0 if t < 10e-3 else 10.0 if t < 40e-3 else 28.0 if t < 70e-3 else 0.0)


# model: (its inputs' signals, stop time); the communication step is 1e-4 s for all.
CASES = {
    "servovalve": ({"u_cmd": valve_command}, 0.02),
    "cylinder": ({"q_A": cylinder_q_a, "q_B": lambda t: -0.75 * cylinder_q_a(t),
                  "F_L": lambda t: 0.0 if t < 60e-3 else 2000.0}, 0.1),
    "supply": ({"q_S": supply_draw}, 0.1),
    # The measured position follows a 20 mm smooth ramp from 15 ms (a lagging load).
    "controller": ({"x_p": lambda t: 0.02 * min(max((t - 15e-3) / 20e-3, 0.0), 1.0)}, 0.1),
}
MODELS = list(CASES)


def built(path: Path) -> str:
    if not path.is_file():
        pytest.fail(f"{path} is missing: build it with `bash tools/build.sh` (fmu-pack, fmu-pack --fmi3)")
    return str(path)


@pytest.fixture(scope="session")
def fmu3() -> str:
    return built(TARGET / "fmu" / "servovalve-fmi3.fmu")


def pair(model: str):
    return built(TARGET / "fmu" / f"{model}.fmu"), built(TARGET / "fmu" / f"{model}-fmi3.fmu")


@pytest.mark.parametrize("model", MODELS)
def test_fmpy_validation_reports_no_problem(model):
    problems = validate_fmu(pair(model)[1])
    assert problems == [], "\n".join(problems)


@pytest.mark.parametrize("model", MODELS)
def test_the_archive_holds_the_shipped_binaries_which_export_every_fmi3_function(model, tmp_path):
    fmu2, fmu3 = pair(model)
    ident = f"{model}_fmi3"
    with zipfile.ZipFile(fmu3) as z:
        assert sorted(z.namelist()) == sorted([
            "modelDescription.xml", f"binaries/x86_64-linux/{ident}.so",
            f"binaries/x86_64-windows/{ident}.dll", "terminalsAndIcons/icon.png",
            "documentation/index.html"])
        # FMI 3.0's icon place: the committed 128 x 128 drawing, as in the FMI 2.0 archive.
        png = z.read("terminalsAndIcons/icon.png")
        assert png[:8] == b"\x89PNG\r\n\x1a\n" and png[12:16] == b"IHDR", "not a PNG"
        assert (int.from_bytes(png[16:20], "big"), int.from_bytes(png[20:24], "big")) == (128, 128)
        assert png == (fmu_run.ROOT / "tools" / "fmu-pack" / "icons" / f"{model}.png").read_bytes()
        so = tmp_path / f"{ident}.so"
        so.write_bytes(z.read(f"binaries/x86_64-linux/{ident}.so"))
        assert z.read(f"binaries/x86_64-windows/{ident}.dll")[:2] == b"MZ"
        html = z.read("documentation/index.html").decode()
    portable = TARGET / "ship" / f"lib{model}_fmu3.so"  # the glibc 2.17 build, stripped
    assert so.read_bytes() == portable.read_bytes(), \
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


@pytest.mark.parametrize("model", MODELS)
def test_the_fmi3_description_has_the_fmi2_variables_and_model_structure(model):
    fmu2, fmu3 = pair(model)
    md2, md3 = read_model_description(fmu2), read_model_description(fmu3)
    assert md3.fmiVersion == "3.0" and md2.fmiVersion == "2.0"
    assert md3.instantiationToken == md2.guid
    assert md3.coSimulation.modelIdentifier == f"{md2.coSimulation.modelIdentifier}_fmi3"
    # FMI 3.0's name is providesDirectionalDerivatives (fmpy 0.3 reads only FMI 2.0's).
    with zipfile.ZipFile(fmu3) as z:
        xml = z.read("modelDescription.xml").decode()
    declared = re.search(r'providesDirectionalDerivatives="(true|false)"', xml).group(1)
    assert declared == str(md2.coSimulation.providesDirectionalDerivative).lower()
    types = {"Real": "Float64", "Integer": "Int32", "Boolean": "Boolean"}
    v3 = {v.name: v for v in md3.modelVariables}
    (time,) = [v for v in md3.modelVariables if v.causality == "independent"]
    assert (time.name, time.valueReference, time.type) == ("time", TIME_VR, "Float64")
    assert len(v3) == len(md2.modelVariables) + 1
    for a in md2.modelVariables:
        b = v3[a.name]
        assert b.type == types[a.type], a.name
        for attr in ("valueReference", "causality", "variability", "initial", "unit", "displayUnit",
                     "description"):
            assert getattr(b, attr) == getattr(a, attr), (a.name, attr)
        for attr in ("start", "min", "max"):
            x, y = getattr(a, attr), getattr(b, attr)
            assert (x is None) == (y is None), (a.name, attr)
            if x is not None and a.type != "Boolean":
                assert float(x) == float(y), (a.name, attr, x, y)
    # ModelStructure: the same unknowns with the same dependencies (by variable).
    def structure(unknowns):
        return {u.variable.name: sorted(d.name for d in (u.dependencies or [])) for u in unknowns}
    assert structure(md3.outputs) == structure(md2.outputs)
    assert structure(md3.initialUnknowns) == structure(md2.initialUnknowns)
    assert len(md3.outputs) == sum(v.causality == "output" for v in md2.modelVariables)


class Instance:
    """One FMU of either version, initialized the same way: tolerance, start 0."""

    def __init__(self, fmu_path: str, version: int, tolerance=1e-6, name="i"):
        self.md = md = read_model_description(fmu_path)
        outs = [v for v in md.modelVariables if v.causality == "output"]
        self.real = [v.valueReference for v in outs if v.type in ("Real", "Float64")]
        self.real_names = [v.name for v in outs if v.type in ("Real", "Float64")]
        self.boolean = [v.valueReference for v in outs if v.type == "Boolean"]
        self.inputs = [v.valueReference for v in md.modelVariables if v.causality == "input"]
        self.vr = {v.name: v.valueReference for v in md.modelVariables}
        self.version = version
        cls = FMU2Slave if version == 2 else FMU3Slave
        self.f = f = cls(guid=md.guid, unzipDirectory=extract(fmu_path),
                         modelIdentifier=md.coSimulation.modelIdentifier, instanceName=f"{name}{version}")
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
        return self.get_r(self.real), (self.f.getBoolean(self.boolean) if self.boolean else [])

    def step(self, t, h):
        self.f.doStep(currentCommunicationPoint=t, communicationStepSize=h)

    def derivative(self, unknowns, known):
        """d(unknowns)/d(known), the state held (FMI 2.0 and 3.0 directional derivatives)."""
        return self.f.getDirectionalDerivative(unknowns, [known], [1.0])

    def close(self):
        self.f.terminate()
        self.f.freeInstance()


def run(fmu_path: str, version: int, signals: dict, stop: float, step=1e-4, tolerance=1e-6):
    """A case driven by hand, the same calls for both versions: the inputs set at every
    communication point (held over the step: no input derivatives), every output read
    after initialization and after each step."""
    fmu = Instance(fmu_path, version, tolerance)
    first = fmu.outputs()
    rows, flags = [first[0]], [first[1]]
    n = round(stop / step)
    for k in range(n):
        t = k * step
        fmu.set_r([fmu.vr[name] for name in signals], [s(t) for s in signals.values()])
        fmu.step(t, step)
        r, b = fmu.outputs()
        rows.append(r)
        flags.append(b)
    if version == 3:
        assert fmu.get_r([TIME_VR])[0] == pytest.approx(n * step, rel=1e-12)
    fmu.close()
    return np.array(rows), np.array(flags), fmu.real_names


@pytest.mark.parametrize("model", MODELS)
def test_outputs_agree_with_the_fmi2_fmu_bit_for_bit(model):
    fmu2, fmu3 = pair(model)
    signals, stop = CASES[model]
    r2, b2, names = run(fmu2, 2, signals, stop)
    r3, b3, names3 = run(fmu3, 3, signals, stop)
    assert names == names3
    assert r2.shape == r3.shape == (round(stop / 1e-4) + 1, len(names))
    # The case moves (the comparison is not of constants).
    assert np.ptp(r2, axis=0).max() > 0
    if model == "servovalve":
        x = names.index("x_s_rel")
        assert abs(r2[10, x]) < 1e-9 and r2[79, x] > 0.95
    same = r2 == r3
    if not same.all():
        i, j = np.argwhere(~same)[0]
        pytest.fail(f"{names[j]} differs at sample {i}: {r2[i, j]!r} (FMI 2.0) against {r3[i, j]!r} (FMI 3.0)")
    assert (b2 == b3).all()


def test_a_different_call_sequence_is_seen_by_the_comparison(fmu):
    # The bit-for-bit comparison can fail: the FMI 3.0 run with another tolerance differs.
    signals, stop = CASES["servovalve"]
    r2, _, _ = run(fmu, 2, signals, stop)
    r3, _, _ = run(pair("servovalve")[1], 3, signals, stop, tolerance=1e-7)
    assert (r2 != r3).sum() > 100


@pytest.mark.parametrize("model", ["servovalve", "cylinder"])
def test_directional_derivatives_agree_with_the_fmi2_fmu(model):
    # After the inputs' first change, the state moving: every output by every input.
    fmu2, fmu3 = pair(model)
    signals, _ = CASES[model]
    a, b = Instance(fmu2, 2), Instance(fmu3, 3)
    assert a.md.coSimulation.providesDirectionalDerivative
    for x in (a, b):
        for k in range(150):
            t = k * 1e-4
            x.set_r([x.vr[n] for n in signals], [s(t) for s in signals.values()])
            x.step(t, 1e-4)
    assert a.real == b.real and a.inputs == b.inputs
    total = 0.0
    for known in a.inputs:
        da, db = a.derivative(a.real, known), b.derivative(b.real, known)
        assert da == db, known
        total += sum(abs(d) for d in da)
    assert total > 0, "no output depends on any input: the comparison would be empty"
    a.close()
    b.close()


@pytest.mark.parametrize("model", MODELS)
def test_fmpy_simulate_fmu_gives_the_fmi2_result(model):
    # fmpy's own master, the inputs at their start values: the two versions' results agree
    # to round-off (here: exactly).
    fmu2, fmu3 = pair(model)
    kw = dict(stop_time=0.01, output_interval=1e-4, relative_tolerance=1e-5)
    if model == "servovalve":
        kw["start_values"] = {"u_cmd": 4.0}
    a, b = simulate_fmu(fmu2, **kw), simulate_fmu(fmu3, **kw)
    names = [n for n in a.dtype.names if n != "time" and a.dtype[n].kind == "f"]
    assert len(a) == len(b) == 101 and names
    np.testing.assert_array_equal(a["time"], b["time"])
    for n in names:
        scale = max(np.max(np.abs(a[n])), 1e-300)
        assert np.max(np.abs(a[n] - b[n])) <= 1e-12 * scale, n
    if model == "servovalve":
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


def test_int32_and_boolean_access_and_the_time_in_initialization_mode(fmu3):
    md = read_model_description(fmu3)
    vr = {v.name: v for v in md.modelVariables}
    f = FMU3Slave(guid=md.guid, unzipDirectory=extract(fmu3), modelIdentifier="servovalve_fmi3", instanceName="t")
    f.instantiate()
    f.enterInitializationMode(startTime=0.25)
    assert f.getFloat64([TIME_VR]) == [0.25]
    ints = [v for v in md.modelVariables if v.type == "Int32"]
    assert ints and f.getInt32([v.valueReference for v in ints]) == [int(v.start) for v in ints]
    f.setInt32([vr["drive_mode"].valueReference], [1])
    assert f.getInt32([vr["drive_mode"].valueReference]) == [1]
    f.exitInitializationMode()
    bools = [v.valueReference for v in md.modelVariables if v.type == "Boolean"]
    assert len(f.getBoolean(bools)) == len(bools) > 0
    f.doStep(0.25, 1e-4)
    assert f.getFloat64([TIME_VR]) == [0.25 + 1e-4]
    f.terminate()
    f.freeInstance()


def test_a_discarded_step_leaves_step_mode_and_reports_the_last_successful_time(fmu3):
    # A step that needs more internal steps than the limit (h_max = 1e-12 s) is discarded
    # before it starts: fmi3Discard, lastSuccessfulTime = the start, still in Step Mode, so
    # the importer can go on (here with h_max back at 0).
    md = read_model_description(fmu3)
    h_max = next(v.valueReference for v in md.modelVariables if v.name == "h_max")
    f = FMU3Slave(guid=md.guid, unzipDirectory=extract(fmu3), modelIdentifier="servovalve_fmi3", instanceName="d")
    f.instantiate()
    f.enterInitializationMode(startTime=0.0)
    f.exitInitializationMode()
    f.doStep(0.0, 1e-4)
    f.setFloat64([h_max], [1e-12])
    b = [ctypes.c_bool(True) for _ in range(3)]
    last = ctypes.c_double(-1.0)
    f.dll.fmi3DoStep.restype = ctypes.c_int
    status = f.dll.fmi3DoStep(ctypes.c_void_p(f.component), ctypes.c_double(1e-4), ctypes.c_double(1e-3),
                              ctypes.c_bool(False), *(ctypes.byref(x) for x in b), ctypes.byref(last))
    assert status == 2, status  # fmi3Discard
    assert last.value == 1e-4 and not any(x.value for x in b)
    f.setFloat64([h_max], [0.0])
    f.doStep(1e-4, 1e-4)
    assert f.getFloat64([TIME_VR]) == [2e-4]
    f.terminate()
    f.freeInstance()


class Logged:
    """The valve's FMU3Slave, its log messages kept (status, category, message)."""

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

    def fresh(self):
        """Reset and initialized again (Step Mode at t = 0)."""
        self.f.reset()
        self.f.enterInitializationMode(startTime=0.0)
        self.f.exitInitializationMode()


def test_an_illegal_call_order_is_refused_with_fmi3error_and_recovered_by_reset(fmu3):
    lg = Logged(fmu3)
    f = lg.instantiate()
    # A step before initialization: the state machine refuses it.
    assert lg.refused(f.doStep, 0.0, 1e-4) == "fmi3DoStep called in state Instantiated"
    # The instance is in Error now: only recovery and release are accepted.
    assert lg.refused(f.enterInitializationMode) == "fmi3EnterInitializationMode called in state Error"
    lg.fresh()
    # fmi3EnterStepMode is legal in Event Mode only; ExitInitializationMode led to Step Mode.
    assert lg.refused(f.enterStepMode) == "fmi3EnterStepMode called in state StepMode"
    lg.fresh()
    # A wrong time, a wrong type, the independent variable set, an output set.
    assert "is not the instance's time" in lg.refused(f.doStep, 0.5, 1e-4)
    lg.fresh()
    assert "no Float32 variable" in lg.refused(f.getFloat32, [1])
    lg.fresh()
    assert "independent variable" in lg.refused(f.setFloat64, [TIME_VR], [1.0])
    lg.fresh()
    x_s = next(v.valueReference for v in lg.md.modelVariables if v.name == "x_s")
    assert "x_s" in lg.refused(f.setFloat64, [x_s], [0.0])
    lg.fresh()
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
