"""FMI 2.0 Model Exchange of the valve (target/fmu/servovalve.fmu declares ModelExchange
beside CoSimulation, one binary): fmpy validates the XML, and simulates the valve with its
own CVODE (`fmi_type='ModelExchange', solver='CVode'`) within 0.1 % of the co-simulation
FMU (its own Rodas4; the oracle the rest of the suite checks against physics, SciPy and
the monolith) on catalogue runs: fmu-pack's cross-check signal (a full-stroke step, then a
250 Hz sine), the flow at rated current in direct-current drive, and the step response with
the coil and sensor extensions on (states that exist only with them). The other three
FMUs stay co-simulation only: no ModelExchange in their XML, fmi2Instantiate refuses the
type, and their ME functions return fmi2Error."""
import ctypes
import math

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.fmi2 import FMU2Slave
from fmpy.validation import validate_fmu

import fmu_run

TARGET = fmu_run.ROOT / "target" / "fmu"
FMI2_ERROR = 3
# Outputs without direct feed-through of the changing command or current (i_tm follows
# them at once): at a communication point where the input changes, fmpy records an ME
# output after the input event and a CS output before it, so a feed-through output differs
# by the recording convention, not by the model.
OUT = ["x_s", "q_A", "q_B", "p_L", "theta_f"]


def command(t: float) -> float:
    """fmu-pack's cross-check signal: a 0-100 % step at 1 ms, a 250 Hz sine from 8 ms."""
    if t < 1e-3:
        return 0.0
    if t < 8e-3:
        return 10.0
    return 5.0 + 2.5 * math.sin(2 * math.pi * 250.0 * (t - 8e-3))


def staircase(t: np.ndarray, values: dict) -> np.ndarray:
    """The inputs held over each communication step, as fmpy's co-simulation applies them:
    two rows at every grid point (the value before and after it), so that fmpy's Model
    Exchange loop sees the same piecewise-constant inputs (an input event at each change;
    between rows fmpy interpolates, and its root function applies the inputs at the times
    CVODE probes)."""
    held = fmu_run.input_table(t, values)
    table = np.zeros(2 * len(t) - 1, dtype=held.dtype)
    table[0::2] = held
    table[1::2] = held[1:]
    for name in held.dtype.names[1:]:
        table[name][1::2] = held[name][:-1]
    return table


def run(fmu: str, fmi_type: str, inputs: dict, params: dict, stop: float = 0.02):
    step = 1e-4
    t = fmu_run.grid(stop, step)
    table = staircase(t, {k: np.array([f(x) for x in t]) for k, f in inputs.items()})
    start = {n: float(table[n][0]) for n in fmu_run.INPUTS}
    start.update(params)
    kw = dict(validate=False, start_time=0.0, stop_time=stop, output_interval=step,
              start_values=start, input=table, output=OUT, fmi_type=fmi_type)
    if fmi_type == "ModelExchange":
        kw.update(solver="CVode", relative_tolerance=1e-8, record_events=False)
    else:
        start["rtol"] = 1e-9
        kw.update(step_size=step)
    return simulate_fmu(fmu_run.unzipped(fmu), **kw)


CASES = {
    "cross-check signal": ({"u_cmd": command}, {}),
    "rated current, direct drive": ({"i_in": lambda t: 0.0 if t < 1e-3 else 0.04}, {"drive_mode": 1}),
    "coil and sensor extensions": ({"u_cmd": lambda t: 0.0 if t < 1e-3 else 8.0},
                                   {"L_c": 0.05, "f_sensor": 1500.0}),
}


def test_fmpy_validates_the_model_exchange_xml(fmu):
    assert validate_fmu(fmu) == []
    md = read_model_description(fmu)
    assert md.modelExchange is not None and md.coSimulation is not None
    assert md.modelExchange.modelIdentifier == md.coSimulation.modelIdentifier == "servovalve"
    assert md.modelExchange.providesDirectionalDerivative
    assert md.numberOfContinuousStates == 16
    assert md.numberOfEventIndicators == 6
    states = [d.variable.derivative.name for d in md.derivatives]
    assert states[:7] == ["state.p_L", "state.p_R", "state.theta_f", "state.omega_f",
                          "state.x_s", "state.v_s", "state.z_I"]
    assert all(d.variable.name == f"der({s})" for d, s in zip(md.derivatives, states))
    assert all(1400 > v.valueReference or v.valueReference >= 3000 for v in md.modelVariables
               if v.name.startswith(("state.", "der(")))


@pytest.mark.parametrize("case", list(CASES))
def test_cvode_on_model_exchange_agrees_with_co_simulation(fmu, case):
    inputs, params = CASES[case]
    me = run(fmu, "ModelExchange", inputs, params)
    cs = run(fmu, "CoSimulation", inputs, params)
    assert len(me) == len(cs)
    assert np.allclose(me["time"], cs["time"], rtol=0, atol=1e-12)
    for name in OUT:
        scale = np.max(np.abs(cs[name]))
        assert scale > 0, name
        err = np.max(np.abs(me[name] - cs[name])) / scale
        assert err < 1e-3, f"{case}: {name} differs by {err:.2e} of its largest value"
    # Not two valves at rest: the spool moved.
    assert np.max(np.abs(cs["x_s"])) > 1e-4


@pytest.mark.parametrize("model", ["cylinder", "supply", "controller"])
def test_the_other_fmus_stay_co_simulation_only(model):
    path = TARGET / f"{model}.fmu"
    if not path.is_file():
        pytest.fail(f"{path} is missing: build it with `bash tools/build.sh`")
    md = read_model_description(str(path))
    assert md.modelExchange is None and md.numberOfEventIndicators in (0, None)
    assert md.derivatives == []
    unzipped = fmu_run.unzipped(str(path))
    slave = FMU2Slave(guid=md.guid, unzipDirectory=unzipped,
                      modelIdentifier=md.coSimulation.modelIdentifier, instanceName="cs")
    # fmi2Instantiate with fmi2ModelExchange (0): NULL.
    instantiate = slave.dll.fmi2Instantiate
    instantiate.restype = ctypes.c_void_p
    instantiate.argtypes = [ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p, ctypes.c_char_p,
                            ctypes.c_void_p, ctypes.c_int, ctypes.c_int]
    slave.instantiate()
    null = instantiate(b"me", 0, md.guid.encode(), b"", ctypes.addressof(slave.callbacks), 0, 0)
    assert not null
    # On a co-simulation instance the ME functions return fmi2Error.
    get_derivatives = slave.dll.fmi2GetDerivatives
    get_derivatives.restype = ctypes.c_int
    get_derivatives.argtypes = [ctypes.c_void_p, ctypes.POINTER(ctypes.c_double), ctypes.c_size_t]
    slave.setupExperiment(startTime=0.0)
    slave.enterInitializationMode()
    slave.exitInitializationMode()
    buf = (ctypes.c_double * 1)()
    assert get_derivatives(slave.component, buf, 0) == FMI2_ERROR
    slave.freeInstance()
