"""`servovalve size` checked through the packaged FMU: each shipped datasheet
(tools/datasheets) is sized by the CLI, the SSP parameter set it writes is read and validated
against the SSP 1.0 schema by fmpy's own reader, given to the FMU as start values, and every
catalogue figure is measured through fmpy with tools/demo.py's definitions:

- rated flow: full command, supply p_T + drop, p_A = p_S - drop/2, p_B = p_T + drop/2;
- rated current: drive_mode = 1, i_in the rated current, ports re-blocked before every
  1 ms step through the FMU's pressure-to-flow feedthrough (fmu_run.Instance.block_ports);
  the current that holds full stroke to first order, i / (x_s / x_s_max);
- null leakage: fmu_run.blocked_ports at zero command (bisection for q_A = q_B = 0), q_T;
- f_90: the sweep's sine test at 5 % stroke on demo.py's grid (28 points, 20 Hz - 4 kHz; run up
  to twice the target, which holds the first crossing if it is within tolerance), the first
  -90 deg crossing interpolated in log frequency; damping 1 / (2 amplitude ratio) from
  one more sine test at that frequency.

A datasheet that cannot be met fails with one line naming the figure and writes nothing.
"""
import json
import subprocess
from pathlib import Path

import numpy as np
import pytest
from fmpy.ssp.ssd import read_ssv

import fmu_run
import sweep
from fmu_run import BAR, LPM
from sweeplib.sinetest import log_space

DATASHEETS = fmu_run.ROOT / "tools" / "datasheets"
NAMES = ["d765", "small-4lpm", "large-140bar", "large-100lpm"]


def crossing(f, y, level):
    """First frequency where y falls below level (log-linear interpolation), as demo.py."""
    below = np.nonzero(np.asarray(y) < level)[0]
    assert len(below) and below[0] > 0, f"no crossing of {level} inside the grid"
    k = below[0]
    a = (level - y[k - 1]) / (y[k] - y[k - 1])
    return float(np.exp(np.log(f[k - 1]) + a * (np.log(f[k]) - np.log(f[k - 1]))))


@pytest.fixture(scope="module")
def sized(cli, tmp_path_factory):
    """name -> (datasheet, parameters from the .ssv, the .json's content)."""
    out = tmp_path_factory.mktemp("sized")
    result = {}
    for name in NAMES:
        js, ssv = out / f"{name}.json", out / f"{name}.ssv"
        p = subprocess.run([str(cli), "size", "--datasheet", str(DATASHEETS / f"{name}.json"), "--out", str(js),
                            "--ssv", str(ssv)], capture_output=True, text=True, timeout=600)
        assert p.returncode == 0, p.stderr
        doc = json.loads(js.read_text())
        params = {}
        for q in read_ssv(str(ssv), validate=True).parameters:  # the SSP schema, fmpy's reader
            params[q.name] = int(q.value) if q.type == "Integer" else float(q.value)
        result[name] = (json.loads((DATASHEETS / f"{name}.json").read_text()), params, doc)
    return result


def within(what, got, value, tolerance_pct):
    err = 100 * (got / value - 1)
    print(f"  {what}: {got:.4g} for {value} ({err:+.2f} %, tolerance {tolerance_pct} %)")
    assert abs(err) <= tolerance_pct, f"{what}: {got} is {err:+.2f} % from {value} (tolerance {tolerance_pct} %)"


def tolerance(ds, stem, default):
    return ds.get(f"{stem}_tolerance_pct", default)


@pytest.mark.parametrize("name", NAMES)
def test_the_fmu_with_the_sized_set_reproduces_the_datasheet(fmu, sized, name):
    ds, params, doc = sized[name]
    assert {q["name"]: q["value"] for q in doc["parameters"]} == params, "the .json and the .ssv disagree"
    p_T = fmu_run.start_value("p_T")
    p_S = p_T + ds["supply_pressure_bar"] * BAR
    assert doc["operating_point"]["p_S"] == pytest.approx(p_S, rel=1e-12)
    drop = ds["valve_drop_bar"] * BAR
    print(f"{name}:")

    # Rated flow.
    s_r = p_T + drop
    r = fmu_run.simulate(0.05, 1e-4, {"u_cmd": 10.0, "p_S": s_r, "p_T": p_T, "p_A": s_r - drop / 2,
                                      "p_B": p_T + drop / 2}, params=params, output=["q_A"])
    within("rated flow (l/min)", r["q_A"][-1] * LPM, ds["rated_flow_lpm"], tolerance(ds, "rated_flow", 10))

    # Rated current: the stroke it holds with the ports blocked.
    i = ds["rated_current_mA"] * 1e-3
    mid = 0.5 * (p_S + p_T)
    inst = fmu_run.Instance({"i_in": i, "p_S": p_S, "p_T": p_T, "p_A": mid, "p_B": mid},
                            {**params, "drive_mode": 1}, name="rated-current")
    try:
        for _ in range(120):
            inst.block_ports(p_S, p_T)
            inst.advance(1e-3, 1e-3)
        stroke = inst.get("x_s_rel")[0]
    finally:
        inst.close()
    within("rated current (mA)", 1e3 * i / stroke, ds["rated_current_mA"], tolerance(ds, "rated_current", 5))

    # Null leakage, ports blocked.
    b = fmu_run.blocked_ports(0.0, p_S, p_T, params)
    within("null leakage (l/min)", b["q_T"] * LPM, ds["null_leakage_lpm"], tolerance(ds, "null_leakage", 10))

    # -90 deg frequency and damping at 5 % stroke.
    # demo.py's grid, up to its first point beyond twice the target: the first crossing, if
    # within tolerance, is the same as on the whole grid (the points above it are not needed).
    f = np.array(log_space(20.0, 4000.0, 28))
    f = f[: int(np.searchsorted(f, 2 * ds["f_90_Hz"])) + 1]
    table = sweep.sweep([5.0], list(f), fmu=fmu, params=params, supply=p_S, tank=p_T, progress=False)
    f90 = crossing(f, table["phase_deg"].to_numpy(), -90.0)
    at = sweep.sweep([5.0], [f90], fmu=fmu, params=params, supply=p_S, tank=p_T, progress=False)
    zeta = 0.5 / 10 ** (float(at["gain_dB"].iloc[0]) / 20)
    within("f_90 (Hz)", f90, ds["f_90_Hz"], tolerance(ds, "f_90", 10))
    within("damping", zeta, ds["damping"], tolerance(ds, "damping", 10))


def test_a_datasheet_that_cannot_be_met_fails_naming_the_figure(cli, tmp_path):
    out = tmp_path / "never.json"
    p = subprocess.run([str(cli), "size", "--datasheet", str(DATASHEETS / "d765.json"), "--null-leakage-lpm", "0.2",
                        "--null-leakage-tolerance-pct", "10", "--out", str(out)], capture_output=True, text=True,
                       timeout=600)
    lines = [ln for ln in p.stderr.splitlines() if ln.strip() and "elapsed]" not in ln]
    assert p.returncode == 1, p.stderr
    assert len(lines) == 1 and "null_leakage_lpm cannot be met" in lines[0] and "pilot stage" in lines[0], p.stderr
    assert not out.exists(), "nothing is written for a datasheet that cannot be met"
