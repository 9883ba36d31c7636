"""fmpy's run of the FMU against the model core's own run (`servovalve simulate`) on the
same inputs: the FMI layer must add nothing and lose nothing. Both hold each input over a
communication step, so they integrate the same problem; they may differ only within the
solver tolerance."""
import numpy as np
import pytest

import fmu_run
from conftest import assert_close

STEP = 1e-4
# Both runs use rtol = 1e-6 on the same problem: they must agree to that, relative to each
# output's magnitude over the run (a sign, unit or hold-timing error is far larger).
REL = 1e-6
FLOWS = ("q_A", "q_B", "q_S", "q_T")
COMPARED = FLOWS + ("x_s", "x_s_rel", "theta_f", "x_f", "p_L", "p_R", "p_E", "i_tm", "F_flow")


def both(stop, inputs, params=None):
    fm = fmu_run.simulate(stop, STEP, inputs, params)
    core = fmu_run.run_core(stop, STEP, inputs, params)
    missing = set(COMPARED) - set(core.dtype.names)
    assert not missing, f"the CLI output lacks {sorted(missing)}"
    return fm, core


def test_a_command_step_matches_the_core(fmu, cli):
    t = fmu_run.grid(0.02, STEP)
    u = np.where(t >= 2e-3, 10.0, 0.0)
    fm, core = both(0.02, {"u_cmd": u})
    assert fm["x_s_rel"].max() > 0.9, "the step did not reach full stroke"
    assert_close(fm, core, COMPARED, rel=REL, what="0-100 % step")


def test_a_sine_with_moving_load_pressures_matches_the_core(fmu, cli):
    t = fmu_run.grid(0.02, STEP)
    u = 4.0 * np.sin(2 * np.pi * 150 * t)
    p_A = 106e5 + 30e5 * np.sin(2 * np.pi * 50 * t)
    p_B = 106e5 - 30e5 * np.sin(2 * np.pi * 50 * t)
    fm, core = both(0.02, {"u_cmd": u, "p_A": p_A, "p_B": p_B})
    assert np.ptp(fm["q_A"]) > 1e-5, "the sine moved no flow"
    assert_close(fm, core, COMPARED, rel=REL, what="150 Hz sine")


@pytest.mark.parametrize("i_in", [0.02, -0.03])
def test_current_drive_with_a_parameter_change_matches_the_core(fmu, cli, i_in):
    params = {"drive_mode": 1, "B_s": 5.0}
    fm, core = both(0.01, {"i_in": i_in}, params)
    assert np.sign(fm["x_s"][-1]) == np.sign(i_in)
    assert_close(fm, core, COMPARED, rel=REL, what=f"current drive i_in = {i_in} A")
