"""The same .fmu in two other co-simulation engines, libcosim (Open Simulation Platform,
through libcosimpy) and ecos (ecospy), each with two instances of the FMU in one
simulation: the instances share one copy of the library, so any global state in it would
make one instance's result depend on the other's. Each engine runs in a subprocess; its
results must agree with fmpy's run of each instance alone."""
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from fmpy import read_model_description

import fmu_run

HERE = Path(__file__).resolve().parent
STEP = 1e-4
STEPS = 150
OUTPUTS = ["q_A", "q_B", "q_S", "q_T", "x_s", "p_L", "p_R", "i_tm"]
# Two deliberately different valves: a command step up at 211 bar, and a current-driven
# valve going the other way at a lower supply with unequal load pressures.
INSTANCES = [
    {"name": "valve_a", "start": {"u_cmd": 6.0}},
    {"name": "valve_b", "start": {"drive_mode": 1, "i_in": -0.015, "p_S": 141e5, "p_A": 40e5, "p_B": 90e5}},
]


@pytest.fixture(scope="module")
def fmpy_runs(fmu):
    runs = {}
    for inst in INSTANCES:
        start = dict(inst["start"])
        params = {k: start.pop(k) for k in list(start) if k not in fmu_run.INPUTS}
        runs[inst["name"]] = fmu_run.simulate(STEPS * STEP, STEP, start, params, output=OUTPUTS)
    # The two runs really differ (otherwise mixing them up could not show).
    a, b = runs["valve_a"], runs["valve_b"]
    assert np.sign(a["x_s"][-1]) == 1 and np.sign(b["x_s"][-1]) == -1
    return runs


def run_engine(tool, fmu, tmp_path):
    spec = {"step": STEP, "steps": STEPS, "outputs": OUTPUTS, "instances": INSTANCES}
    (tmp_path / "spec.json").write_text(json.dumps(spec))
    out = tmp_path / "out.json"
    p = subprocess.run([sys.executable, str(HERE / "importer_run.py"), tool, fmu, str(tmp_path / "spec.json"), str(out)],
                       capture_output=True, text=True, timeout=600, cwd=tmp_path)
    assert p.returncode == 0, f"{tool} run failed (exit {p.returncode}):\n{p.stdout[-3000:]}\n{p.stderr[-3000:]}"
    return json.loads(out.read_text())["instances"]


@pytest.mark.parametrize("tool", ["libcosim", "ecos"])
def test_two_instances_in_one_simulation_agree_with_fmpy(tool, fmu, fmpy_runs, tmp_path):
    res = run_engine(tool, fmu, tmp_path)
    # The valve's default relative tolerance: every engine here runs it at its default.
    rtol = float(read_model_description(fmu).defaultExperiment.tolerance)
    assert set(res) == {i["name"] for i in INSTANCES}
    for name, ref in fmpy_runs.items():
        got = res[name]
        # The engines sample after each step: fmpy's rows 1..n.
        assert len(got["time"]) == STEPS, f"{tool}/{name}: {len(got['time'])} samples"
        np.testing.assert_allclose(got["time"], ref["time"][1:], rtol=0, atol=1e-9)
        for o in OUTPUTS:
            x, y = np.asarray(got[o]), ref[o][1:]
            scale = max(np.ptp(y), np.max(np.abs(y)), 1e-300)
            err = np.max(np.abs(x - y))
            # Same binary, same inputs, same steps; communication times computed by each
            # engine may differ in the last bits (libcosim counts in nanoseconds), so: within
            # the solver tolerance (the FMU's default rtol), relative to the output's magnitude.
            assert err <= rtol * scale, f"{tool}/{name}/{o}: differs from fmpy by {err:.3e} (scale {scale:.3e})"
