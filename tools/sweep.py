#!/usr/bin/env python3
"""Sine-test sweeps of the servovalve FMU with fmpy, serially, on a process pool or on Dask.

The test is that of the native `servovalve bode` (crates/servovalve-bench/src/frf.rs), reproduced step for
step through the FMU's C API (see sweeplib/sinetest.py): command drive, load ports at
(p_S + p_T) / 2, the command sampled at the middle of each communication step and held over
it, the native communication step, settle and fit lengths, and least-squares fit. The FMU
and the CLI run the same model and solver on the same inputs, so their tables agree to
round-off (bit for bit on the build this was written on).

Usage (from the repository root, after `bash tools/build.sh`; python = .venv/bin/python; or
`servovalve-sweep` after `pip install ./tools`). The FMU is `--fmu`, else $SERVOVALVE_FMU, else
target/fmu/servovalve.fmu; supply and tank default to the FMU's start values of p_S and p_T.

    # the CLI's sweep, through the FMU (same options and defaults as `servovalve bode`)
    python tools/sweep.py --output resp.csv --amplitudes 5,40 --f-min 10 --f-max 800 --points 4
    python tools/sweep.py --output resp.csv --frequencies 50,100,200 --param K_t=1.4e5

    # in parallel: a local process pool, a Dask LocalCluster (one process per core), or a
    # running Dask scheduler (its workers need fmpy, not the FMU file or this repository)
    python tools/sweep.py --output resp.csv --jobs 2
    python tools/sweep.py --output resp.csv --dask [--workers 2] [--partitions 8]
    python tools/sweep.py --output resp.csv --dask --scheduler tcp://10.0.0.5:8786

    # Monte Carlo: 20 parameter sets, K_t within +-10 % and B_s within +-30 % (uniform, or
    # --distribution normal for 1-sigma spreads), seeded; one row per (sample, point) with
    # the sampled values as extra columns
    python tools/sweep.py --output mc.csv --monte-carlo 20 --perturb K_t=0.1,B_s=0.3 --seed 7

Output: CSV with columns frequency_Hz, amplitude_pct, gain_dB, phase_deg (Monte Carlo:
sample first, the perturbed parameters last), rows per amplitude (as given) by increasing
frequency, phases unwrapped along frequency. A Parquet copy (same name, .parquet) is written
beside it when pyarrow is installed; it is not in tools/requirements.txt, so by default the
CSV is the only output and the tool says so. Progress goes to stderr.

From Python: `sweep.sweep(...)` and `sweep.monte_carlo(...)` return a pandas DataFrame.

Errors are one line on stderr: exit status 2 for bad arguments (unknown or fixed parameter
names, values outside the declared range, bad lists), 1 for a missing or unreadable FMU or a
failed sine test (with the amplitude, frequency and the FMU's message).
"""
from __future__ import annotations

import argparse
import importlib.util
import math
import sys
from pathlib import Path

from sweeplib import ROOT, SweepError, UsageError, default_fmu
from sweeplib.execute import PointFailed, run_dask, run_pool, run_serial
from sweeplib.model import ModelInfo, check_perturbations, monte_carlo_samples, parse_assignments, parse_perturbations
from sweeplib.sinetest import TestConfig, log_space, unwrap_deg

DEFAULT_FMU = default_fmu()
COLUMNS = ["frequency_Hz", "amplitude_pct", "gain_dB", "phase_deg"]


def _check_points(amplitudes, frequencies, supply: float, tank: float):
    amplitudes = [float(a) for a in amplitudes]
    frequencies = sorted(float(f) for f in frequencies)
    if not amplitudes or not frequencies:
        raise UsageError("need at least one amplitude and one frequency")
    for a in amplitudes:
        if not (math.isfinite(a) and 0.0 < a <= 100.0):
            raise UsageError(f"--amplitudes: {a:g} % is not in (0, 100] % of the rated stroke")
        if amplitudes.count(a) > 1:
            raise UsageError(f"--amplitudes: {a:g} % is given twice")
    for f in frequencies:
        if not (math.isfinite(f) and f > 0.0):
            raise UsageError(f"frequency {f:g} Hz is not a positive number")
    if not (math.isfinite(supply) and math.isfinite(tank) and 0.0 <= tank < supply <= 1e9):
        raise UsageError(f"need 0 <= --tank < --supply <= 1e9 Pa, not tank {tank:g} Pa and supply {supply:g} Pa")
    return amplitudes, frequencies


def sweep(amplitudes=(5.0, 40.0, 100.0), frequencies=None, *, f_min: float = 1.0, f_max: float = 1000.0,
          points: int = 25, fmu=None, params: dict | None = None, supply: float | None = None,
          tank: float | None = None, samples: list | None = None, jobs: int = 1, dask: bool = False,
          scheduler: str | None = None, workers: int | None = None, partitions: int | None = None,
          progress: bool = True):
    """The sine-test table of the FMU as a pandas DataFrame (columns as in the module doc).

    `frequencies` defaults to `points` log-spaced values from f_min to f_max (the CLI's).
    `fmu` defaults to `default_fmu()`; `supply` and `tank` to the FMU's start values of p_S
    and p_T (absolute Pa).
    `params` {name: value} applies to every point; `samples` (from `monte_carlo_samples`)
    runs every point once per parameter set and adds the `sample` and parameter columns.
    `jobs` > 1 uses a local process pool; `dask` (or a `scheduler` address) dask.distributed.
    """
    import pandas as pd

    if frequencies is None:
        if not (f_min > 0.0 and f_max >= f_min and 1 <= points <= 10000):
            raise UsageError("need 0 < --f-min <= --f-max and 1 <= --points <= 10000")
        frequencies = log_space(f_min, f_max, int(points))
    fmu = default_fmu() if fmu is None else fmu
    info = ModelInfo.read(fmu)
    supply = info.start("p_S") if supply is None else supply
    tank = info.start("p_T") if tank is None else tank
    amplitudes, frequencies = _check_points(amplitudes, frequencies, supply, tank)
    params = {k: info.check_value(k, float(v), "--param") for k, v in (params or {}).items()}
    for s in samples or []:
        for k, v in s.items():
            info.check_value(k, float(v), "sample")
    for name, n in (("jobs", jobs), ("workers", workers), ("partitions", partitions)):
        if n is not None and int(n) < 1:
            raise UsageError(f"--{name} must be at least 1, not {n}")
    dask = dask or scheduler is not None
    if dask and jobs != 1:
        raise UsageError("--jobs is for the local process pool; with --dask use --workers")
    if scheduler is not None and workers is not None:
        raise UsageError("--workers sizes the LocalCluster; a --scheduler has its own workers")

    cfg = TestConfig.new(supply, tank).as_dict()
    sets = samples if samples is not None else [{}]
    job_list, keys = [], []
    for s, values in enumerate(sets):
        for a in amplitudes:
            for f in frequencies:
                job_list.append((len(job_list), {**params, **values}, a, f))
                keys.append((s, a, f))
    spec = info.spec()
    try:
        if dask:
            results = run_dask(Path(fmu), spec, cfg, job_list, scheduler, workers, partitions, progress)
        elif jobs > 1:
            results = run_pool(Path(fmu), spec, cfg, job_list, int(jobs), partitions, progress)
        else:
            results = run_serial(Path(fmu), spec, cfg, job_list, progress)
    except PointFailed as e:
        s, a, f = keys[e.index]
        which = f" (sample {s})" if samples is not None else ""
        raise SweepError(f"model failed at {a:g} % and {f:g} Hz{which}: {e.error}") from None

    rows = []
    per_block = len(frequencies)
    for start in range(0, len(job_list), per_block):
        block = range(start, start + per_block)
        phases = unwrap_deg([results[i][1] for i in block])
        for i, ph in zip(block, phases):
            s, a, f = keys[i]
            row = {"sample": s, "frequency_Hz": f, "amplitude_pct": a, "gain_dB": results[i][0], "phase_deg": ph}
            row.update(sets[s])
            rows.append(row)
    names = list(sets[0]) if samples is not None else []
    columns = (["sample"] if samples is not None else []) + COLUMNS + names
    return pd.DataFrame(rows, columns=columns)


def monte_carlo(n: int, perturb: dict, *, seed: int = 1, distribution: str = "uniform", fmu=None,
                params: dict | None = None, **kwargs):
    """`sweep` over `n` seeded random parameter sets: perturb {name: relative spread}."""
    fmu = default_fmu() if fmu is None else fmu
    info = ModelInfo.read(fmu)
    checked = check_perturbations(perturb, info)
    samples = monte_carlo_samples(info, dict(params or {}), checked, int(n), int(seed), distribution)
    return sweep(fmu=fmu, params=params, samples=samples, **kwargs)


def write_table(table, path: Path) -> list[Path]:
    """The table as CSV at `path` (every value in its shortest exact form) and as Parquet
    beside it if pyarrow is installed. Returns the files written."""
    import pandas as pd

    path = Path(path)
    ints = {c for c in table.columns if pd.api.types.is_integer_dtype(table[c])}
    with open(path, "w", newline="") as fh:
        fh.write(",".join(table.columns) + "\n")
        for row in table.itertuples(index=False):
            fh.write(",".join(str(int(v)) if c in ints else repr(float(v)) for c, v in zip(table.columns, row)) + "\n")
    written = [path]
    if importlib.util.find_spec("pyarrow") is not None:
        pq = path.with_suffix(".parquet")
        table.to_parquet(pq, index=False)
        written.append(pq)
    return written


def _numbers(text: str, what: str) -> list[float]:
    try:
        values = [float(x) for x in text.split(",") if x.strip()]
    except ValueError:
        raise UsageError(f"--{what}: '{text}' is not a comma-separated list of numbers") from None
    if not values:
        raise UsageError(f"--{what}: the list is empty")
    return values


class _Parser(argparse.ArgumentParser):
    def error(self, message):
        raise UsageError(f"{message} (see --help)")


def _parser() -> argparse.ArgumentParser:
    p = _Parser(prog="sweep.py", description="Sine-test sweeps of the servovalve FMU (fmpy; serial, process pool or Dask).",
                epilog="See the module docstring of tools/sweep.py for examples.")
    p.add_argument("--output", required=True, type=Path, help="CSV file to write (and .parquet beside it with pyarrow)")
    fmu = default_fmu()
    shown = fmu.relative_to(ROOT) if fmu.is_relative_to(ROOT) else fmu
    p.add_argument("--fmu", type=Path, default=fmu, help=f"the FMU (default $SERVOVALVE_FMU, else target/fmu/servovalve.fmu: now {shown})")
    p.add_argument("--amplitudes", default="5,40,100", help="command amplitudes, %% of rated stroke (default 5,40,100)")
    p.add_argument("--frequencies", help="explicit frequency list (Hz), instead of --f-min/--f-max/--points")
    p.add_argument("--f-min", type=float, default=1.0, help="lowest frequency, Hz (default 1)")
    p.add_argument("--f-max", type=float, default=1000.0, help="highest frequency, Hz (default 1000)")
    p.add_argument("--points", type=int, default=25, help="log-spaced frequencies (default 25)")
    p.add_argument("--supply", type=float, help="absolute supply pressure, Pa (default: the FMU's start value of p_S)")
    p.add_argument("--tank", type=float, help="absolute tank pressure, Pa (default: the FMU's start value of p_T)")
    p.add_argument("--param", action="append", default=[], metavar="NAME=VALUE", help="set a parameter (repeatable)")
    p.add_argument("--jobs", type=int, default=1, help="local worker processes without Dask (default 1: serial)")
    p.add_argument("--dask", action="store_true", help="run on dask.distributed (LocalCluster unless --scheduler)")
    p.add_argument("--scheduler", help="address of a running Dask scheduler (implies --dask)")
    p.add_argument("--workers", type=int, help="LocalCluster worker processes (default: the number of cores)")
    p.add_argument("--partitions", type=int, help="--jobs/--dask: partitions of points, one FMU instance each (default 2 per worker)")
    p.add_argument("--monte-carlo", type=int, metavar="N", help="run every point for N random parameter sets")
    p.add_argument("--perturb", metavar="NAME=REL[,NAME=REL]", help="relative spreads of the Monte Carlo parameters")
    p.add_argument("--seed", type=int, default=1, help="Monte Carlo seed (default 1)")
    p.add_argument("--distribution", choices=("uniform", "normal"), default="uniform",
                   help="z in nominal*(1+REL*z): uniform in [-1,1] (default) or standard normal")
    p.add_argument("--quiet", action="store_true", help="no progress on stderr")
    return p


def main(argv: list[str] | None = None) -> int:
    try:
        a = _parser().parse_args(argv)
        if a.perturb is not None and a.monte_carlo is None:
            raise UsageError("--perturb needs --monte-carlo N")
        if not a.output.parent.is_dir():
            raise UsageError(f"--output: the directory {a.output.parent} does not exist")
        amplitudes = _numbers(a.amplitudes, "amplitudes")
        frequencies = _numbers(a.frequencies, "frequencies") if a.frequencies is not None else None
        info = ModelInfo.read(a.fmu)
        params = parse_assignments(a.param, info)
        samples = None
        if a.monte_carlo is not None:
            perturb = parse_perturbations(a.perturb, info) if a.perturb else {}
            samples = monte_carlo_samples(info, params, perturb, a.monte_carlo, a.seed, a.distribution)
        table = sweep(amplitudes, frequencies, f_min=a.f_min, f_max=a.f_max, points=a.points, fmu=a.fmu,
                      params=params, supply=a.supply, tank=a.tank, samples=samples, jobs=a.jobs, dask=a.dask,
                      scheduler=a.scheduler, workers=a.workers, partitions=a.partitions, progress=not a.quiet)
        written = write_table(table, a.output)
    except UsageError as e:
        print(f"sweep: {e}", file=sys.stderr)
        return 2
    except SweepError as e:
        print(f"sweep: {e}", file=sys.stderr)
        return 1
    print(f"sweep: wrote {len(table)} rows to {', '.join(map(str, written))}", file=sys.stderr)
    if len(written) == 1:
        print("sweep: pyarrow is not installed, so no Parquet copy: CSV only", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
