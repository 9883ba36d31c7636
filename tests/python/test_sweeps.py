"""tools/sweep.py, the fmpy/Dask sine-test sweeps of the packaged FMU.

- the fmpy sweep agrees with the native `servovalve bode` on the same points;
- a Dask LocalCluster with 2 workers, and a local pool of 2 processes, give the serial
  table and report progress;
- Monte Carlo samples are distinct, change the results, are the values simulated, and
  repeat exactly with the seed;
- bad arguments and failed sine tests end in one line on stderr and a non-zero exit.

Points are few and at or above 10 Hz (the settle and fit lengths are those of the test
definition), so the whole file runs in well under a minute on 2 cores.
"""
import importlib.util
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import sweep  # tools/, on the path by pytest.ini

SCRIPT = Path(__file__).resolve().parents[2] / "tools" / "sweep.py"
AMPLITUDES = (5.0, 40.0)
F_MIN, F_MAX, POINTS = 10.0, 800.0, 4

# The FMU and the CLI run the same Rust model and solver on the same held inputs, with the
# same step ends and the same fit arithmetic, so on the build this was written on the two
# tables are bit-identical (measured difference 0 dB and 0 deg at all 8 points). A bound
# a few times 0 means nothing; these allow only round-off differences of the fit and the
# libm functions (~1e-13 dB relative on 5000 samples) with a wide margin, and are still
# 1e7 times tighter than the 0.02 dB / 0.2 deg an engineer would call agreement.
GAIN_TOL_DB = 1e-9
PHASE_TOL_DEG = 1e-7


def run_tool(*args: str, timeout: float = 300) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, str(SCRIPT), *args], capture_output=True, text=True, timeout=timeout)


@pytest.fixture(scope="module")
def serial(fmu) -> pd.DataFrame:
    """The serial fmpy sweep of the test points (one FMU instance, reset between points)."""
    return sweep.sweep(AMPLITUDES, f_min=F_MIN, f_max=F_MAX, points=POINTS, fmu=fmu, progress=False)


def test_fmpy_sweep_agrees_with_the_native_bode_sweep(cli, serial, tmp_path):
    out = tmp_path / "native.csv"
    cmd = [str(cli), "bode", "--output", str(out), "--amplitudes", ",".join(f"{a:g}" for a in AMPLITUDES),
           "--f-min", f"{F_MIN:g}", "--f-max", f"{F_MAX:g}", "--points", str(POINTS)]
    p = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, f"{' '.join(cmd)} failed: {p.stderr.strip()}"
    native = pd.read_csv(out)
    assert list(serial.columns) == list(native.columns) == sweep.COLUMNS
    assert len(serial) == len(native) == len(AMPLITUDES) * POINTS
    np.testing.assert_array_equal(serial["amplitude_pct"], native["amplitude_pct"])
    np.testing.assert_allclose(serial["frequency_Hz"], native["frequency_Hz"], rtol=1e-12, atol=0)
    # Not a trivial table: the 40 % response falls by several dB and lags past 90 deg.
    assert serial["gain_dB"].min() < -5.0 and serial["phase_deg"].min() < -90.0
    for col, tol in (("gain_dB", GAIN_TOL_DB), ("phase_deg", PHASE_TOL_DEG)):
        err = np.abs(serial[col].to_numpy() - native[col].to_numpy())
        k = int(np.argmax(err))
        assert err[k] <= tol, (f"{col} differs by {err[k]:.3e} at {native['amplitude_pct'][k]:g} % and "
                               f"{native['frequency_Hz'][k]:.4g} Hz (fmpy {serial[col][k]!r}, native {native[col][k]!r}; allowed {tol:g})")


@pytest.mark.parametrize("mode, options, shows", [
    ("dask", ["--dask", "--workers", "2"], "3/3 partitions on LocalCluster, 2 workers"),
    ("pool", ["--jobs", "2"], "(2 processes)"),
])
def test_parallel_runs_give_the_serial_table_and_show_progress(fmu, serial, tmp_path, mode, options, shows):
    out = tmp_path / f"{mode}.csv"
    # 3 partitions for 8 points: every FMU instance runs several points, reset in between.
    p = run_tool("--fmu", fmu, "--output", str(out), "--amplitudes", "5,40", "--f-min", f"{F_MIN:g}",
                 "--f-max", f"{F_MAX:g}", "--points", str(POINTS), "--partitions", "3", *options)
    assert p.returncode == 0, f"sweep.py {' '.join(options)} failed: {p.stderr.strip()}"
    table = pd.read_csv(out)
    assert list(table.columns) == sweep.COLUMNS
    assert len(table) == len(serial)
    for col in sweep.COLUMNS:  # measured: identical; the CSV holds every value exactly
        np.testing.assert_allclose(table[col], serial[col], rtol=1e-12, atol=0, err_msg=col)
    n = len(serial)
    assert f"{n}/{n} sine tests" in p.stderr and shows in p.stderr, p.stderr
    if importlib.util.find_spec("pyarrow") is not None:
        pd.testing.assert_frame_equal(pd.read_parquet(out.with_suffix(".parquet")), table)
    else:
        assert "CSV only" in p.stderr, p.stderr


def test_monte_carlo_samples_are_distinct_are_simulated_and_repeat_with_the_seed(fmu):
    perturb = {"K_t": 0.1, "B_s": 0.3}
    kw = dict(amplitudes=[40.0], frequencies=[100.0, 400.0], fmu=fmu, progress=False)
    a = sweep.monte_carlo(3, perturb, seed=7, **kw)
    assert list(a.columns) == ["sample"] + sweep.COLUMNS + ["K_t", "B_s"]
    assert len(a) == 3 * 2 and sorted(set(a["sample"])) == [0, 1, 2]

    sets = a.groupby("sample")[["K_t", "B_s"]]
    assert (sets.nunique() == 1).all().all(), "a sample's parameters change between its points"
    values = sets.first()
    assert len(values.drop_duplicates()) == 3, f"the 3 samples are not distinct:\n{values}"
    nominal = {n: sweep.ModelInfo.read(fmu).variables[n].start for n in perturb}
    for name, rel in perturb.items():
        dev = values[name] / nominal[name] - 1.0
        assert (dev.abs() <= rel).all() and (dev != 0.0).all(), f"{name}: relative deviations {list(dev)} not in (0, {rel}]"

    at_400 = a[a["frequency_Hz"] == 400.0]
    assert np.ptp(at_400["gain_dB"]) > 0.01 and np.ptp(at_400["phase_deg"]) > 0.1, f"results do not vary:\n{at_400}"

    # The parameter columns are the values the FMU ran: a plain sweep with sample 1's values
    # gives sample 1's rows, bit for bit.
    one = sweep.sweep(params=values.loc[1].to_dict(), **kw)
    rows = a[a["sample"] == 1].reset_index(drop=True)
    pd.testing.assert_frame_equal(rows[sweep.COLUMNS], one[sweep.COLUMNS], check_exact=True)

    pd.testing.assert_frame_equal(sweep.monte_carlo(3, perturb, seed=7, **kw), a, check_exact=True)
    other = sweep.monte_carlo(3, perturb, seed=8, **kw)
    assert not np.array_equal(other[["K_t", "B_s"]].to_numpy(), a[["K_t", "B_s"]].to_numpy())


@pytest.mark.parametrize("args, status, says", [
    (["--param", "K_x=1"], 2, "no variable 'K_x'"),
    (["--param", "K_t=-5"], 2, "K_t = -5 is outside its range"),
    (["--monte-carlo", "2", "--perturb", "drive_mode=0.1"], 2, "'drive_mode' is fixed at 0"),
    (["--amplitudes", "5,120"], 2, "120 %"),
    (["--fmu", "no/such.fmu"], 1, "does not exist"),
    # accepted by the range checks, refused by the FMU's consistency check at initialization
    (["--param", "x_s_stop=3e-4", "--amplitudes", "40", "--frequencies", "100"], 1,
     "model failed at 40 % and 100 Hz: fmi2ExitInitializationMode"),
])
def test_bad_arguments_and_failed_tests_end_in_one_line_and_a_nonzero_exit(fmu, tmp_path, args, status, says):
    if "--fmu" not in args:
        args = ["--fmu", fmu, *args]
    p = run_tool("--quiet", "--output", str(tmp_path / "out.csv"), *args)
    assert p.returncode == status, f"exit {p.returncode}, not {status}: {p.stderr.strip()}"
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("sweep: ") and says in lines[0], p.stderr
    assert not (tmp_path / "out.csv").exists()
