"""Helpers of `tools/sweep.py` (sine-test sweeps of the servovalve FMU with fmpy and Dask).

- `model`: the FMU's variables from fmpy.read_model_description, the checks of parameter
  assignments and perturbations, the seeded Monte Carlo sampling.
- `sinetest`: the sine test itself, the same definition as the Rust `servovalve bode`
  (src/analysis/frf.rs), run on one fmpy FMU2Slave instance per partition of points.
- `execute`: runs partitions of points serially, on a process pool or on dask.distributed,
  with a progress counter on stderr.
"""


class SweepError(Exception):
    """A sweep that cannot run or failed; the message is one line naming what is wrong."""


class UsageError(SweepError):
    """A bad argument: unknown or fixed parameter, value out of range, malformed list."""
