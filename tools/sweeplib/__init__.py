"""Helpers of `tools/sweep.py` (sine-test sweeps of the servovalve FMU with fmpy and Dask)
and of `tools/demo.py`.

- `default_fmu()`: the FMU every tool uses unless told otherwise: `$SERVOVALVE_FMU` if set,
  else `target/fmu/servovalve.fmu` (what `tools/build.sh` makes). The one place of that rule.

- `model`: the FMU's variables from fmpy.read_model_description, the checks of parameter
  assignments and perturbations, the seeded Monte Carlo sampling.
- `sinetest`: the sine test itself, the same definition as the Rust `servovalve bode`
  (crates/servovalve-bench/src/frf.rs), run on one fmpy FMU2Slave instance per partition of points.
- `execute`: runs partitions of points serially, on a process pool or on dask.distributed,
  with a progress counter on stderr.
"""


import os
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def default_fmu() -> Path:
    """The FMU the tools use by default: $SERVOVALVE_FMU, else target/fmu/servovalve.fmu."""
    return Path(os.environ.get("SERVOVALVE_FMU") or ROOT / "target" / "fmu" / "servovalve.fmu")


class SweepError(Exception):
    """A sweep that cannot run or failed; the message is one line naming what is wrong."""


class UsageError(SweepError):
    """A bad argument: unknown or fixed parameter, value out of range, malformed list."""
