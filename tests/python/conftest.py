"""Shared set-up of the Python tests: the packaged FMU and the CLI, both built by
`tools/test.sh` (the same builder and path as `tools/main.sh`). A missing artefact is a
test failure with the command that builds it, never a skip."""
from pathlib import Path

import pytest

import fmu_run  # tools/, on the path by pytest.ini


@pytest.fixture(scope="session")
def fmu() -> str:
    if not fmu_run.FMU.is_file():
        pytest.fail(f"{fmu_run.FMU} is missing: build it with `bash tools/test.sh` (cargo build --release --workspace, then fmu-pack)")
    return str(fmu_run.FMU)


@pytest.fixture(scope="session")
def cylinder_fmu() -> str:
    path = fmu_run.ROOT / "target" / "fmu" / "cylinder.fmu"
    if not path.is_file():
        pytest.fail(f"{path} is missing: build it with `bash tools/build.sh` (fmu-pack --model cylinder)")
    return str(path)


@pytest.fixture(scope="session")
def cli() -> Path:
    if not fmu_run.CLI.is_file():
        pytest.fail(f"{fmu_run.CLI} is missing: run `bash tools/build.sh`")
    return fmu_run.CLI


def assert_close(a, b, names, rel=1e-6, floor=None, what=""):
    """Every column of `names` agrees, at every sample, to `rel` of its scale: the larger of
    its range and its largest magnitude (a solver tolerance is relative to the magnitude),
    or a given floor for columns that hardly move. The message names the worst sample."""
    import numpy as np

    assert len(a) == len(b), f"{what}: {len(a)} samples against {len(b)}"
    np.testing.assert_allclose(a["time"], b["time"], rtol=0, atol=1e-12)
    for n in names:
        x, y = np.asarray(a[n], float), np.asarray(b[n], float)
        scale = max(np.ptp(x), np.max(np.abs(x)), (floor or {}).get(n, 0.0), 1e-300)
        err = np.abs(x - y)
        k = int(np.argmax(err))
        assert err[k] <= rel * scale, (
            f"{what}: {n} differs by {err[k]:.3e} at t = {a['time'][k]:.6g} s "
            f"({x[k]:.9g} against {y[k]:.9g}; allowed {rel * scale:.3e})")
