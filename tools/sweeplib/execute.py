"""Runs the sine-test points: serially, on a local process pool, or on dask.distributed.

Points are split into partitions of about equal cost (communication steps, largest first
onto the least loaded partition); each partition is one `sinetest.run_partition` call: one
FMU instance, reset between points. Every point starts from the same null equilibrium, so
the results do not depend on the partitioning or on the executor: serial, pool and Dask
runs give the same numbers, bit for bit.

Dask: a `LocalCluster` (processes, one thread each, `n_workers` = cores by default) or the
scheduler at `scheduler`. The FMU's bytes are scattered to every worker once, and each
partition extracts them into its own temporary directory, so workers on other machines
need fmpy but neither the file nor this repository (`run_partition` and the sine-test
code it uses are sent by value, see [`ByValue`]).

Progress is a counter on stderr, `sweep: done/total sine tests (pct %), elapsed, ETA`,
updated after each point (serial) or each finished partition (pool, Dask); rewritten in place
with `\r` only when stderr is a terminal, else one line per tenth of the work (and the last).
"""
from __future__ import annotations

import os
import sys
import time
from pathlib import Path

from . import SweepError
from .sinetest import cost, run_partition


def balance(costs: list[int], n: int) -> list[list[int]]:
    """Indices into `costs` in `n` partitions of about equal total (greedy, largest first);
    empty partitions are dropped."""
    parts: list[list[int]] = [[] for _ in range(max(1, min(n, len(costs))))]
    load = [0] * len(parts)
    for i in sorted(range(len(costs)), key=lambda i: -costs[i]):
        k = load.index(min(load))
        parts[k].append(i)
        load[k] += costs[i]
    return [sorted(p) for p in parts if p]


def human(seconds: float) -> str:
    """A duration as the Rust CLI prints it: 850 ms, 42 s, 3 min 05 s, 2 h 07 min."""
    if seconds < 1.0:
        return f"{1e3 * seconds:.0f} ms"
    if seconds < 60.0:
        return f"{seconds:.0f} s"
    if seconds < 3600.0:
        return f"{int(seconds // 60)} min {int(seconds) % 60:02d} s"
    return f"{int(seconds // 3600)} h {(int(seconds) // 60) % 60:02d} min"


class Progress:
    """`sweep: done/total sine tests (pct %), elapsed, ETA` on stderr (or nothing)."""

    def __init__(self, total: int, enabled: bool, label: str = "", terminal: bool | None = None):
        self.total, self.enabled, self.label, self.done = total, enabled, label, 0
        self.terminal = sys.stderr.isatty() if terminal is None else terminal
        self.start = time.monotonic()
        self.tenth = 0

    def text(self, elapsed: float, extra: str = "") -> str:
        total = max(self.total, 1)
        done = min(self.done, total)
        if done == 0:
            eta = "ETA unknown"
        elif done == total:
            eta = "done"
        else:
            eta = f"ETA {human(elapsed * (total - done) / done)}"
        return (f"sweep: {self.done}/{self.total} sine tests ({100 * done / total:.0f} %){extra}{self.label}, "
                f"{human(elapsed)} elapsed, {eta}")

    def add(self, n: int, extra: str = ""):
        self.done += n
        if not self.enabled:
            return
        text = self.text(time.monotonic() - self.start, extra)
        if self.terminal:
            sys.stderr.write(f"\r{text}\x1b[K")
        else:
            tenth = 10 * min(self.done, self.total) // max(self.total, 1)
            if tenth <= self.tenth and self.done < self.total:
                return
            self.tenth = tenth
            sys.stderr.write(text + "\n")
        sys.stderr.flush()

    def close(self):
        if self.enabled and self.terminal:
            sys.stderr.write("\n")
            sys.stderr.flush()


def _split(jobs: list, cfg: dict, n: int) -> list[list]:
    parts = balance([cost(cfg, j[3]) for j in jobs], n)
    return [[jobs[i] for i in p] for p in parts]


class PointFailed(SweepError):
    """The sine test of job `index` failed with `error` (one line)."""

    def __init__(self, index: int, error: str):
        super().__init__(f"sine test {index} failed: {error}")
        self.index, self.error = index, error


def _collect(results: list, n_jobs: int) -> list:
    """(gain, phase) per job index; PointFailed for the first failed point."""
    by_index = {}
    for index, gain, phase, error in results:
        if error is not None:
            raise PointFailed(index, error)
        by_index[index] = (gain, phase)
    missing = [i for i in range(n_jobs) if i not in by_index]
    if missing:
        raise SweepError(f"{len(missing)} sine tests returned no result")
    return [by_index[i] for i in range(n_jobs)]


def run_serial(fmu: Path, spec: dict, cfg: dict, jobs: list, progress: bool) -> list:
    bar = Progress(len(jobs), progress)
    done = [0]

    def step(n):
        bar.add(n - done[0])
        done[0] = n

    try:
        return _collect(run_partition(str(fmu), spec, cfg, jobs, on_point=step), len(jobs))
    finally:
        bar.close()


def run_pool(fmu: Path, spec: dict, cfg: dict, jobs: list, n_jobs: int, partitions: int | None, progress: bool) -> list:
    from concurrent.futures import ProcessPoolExecutor, as_completed

    parts = _split(jobs, cfg, partitions or 2 * n_jobs)
    bar = Progress(len(jobs), progress, f" ({n_jobs} processes)")
    results = []
    try:
        with ProcessPoolExecutor(max_workers=n_jobs) as pool:
            futures = {pool.submit(run_partition, str(fmu), spec, cfg, p): p for p in parts}
            for fut in as_completed(futures):
                r = fut.result()
                results += r
                bar.add(len(r))
                if any(e is not None for *_, e in r):
                    for f in futures:
                        f.cancel()
                    break
    finally:
        bar.close()
    return _collect(results, len(jobs))


class ByValue:
    """A function that pickles by value (cloudpickle), whatever pickler the graph uses.

    distributed pickles a task graph with plain pickle when it can, which would send
    `run_partition` by reference and need `sweeplib` importable on the scheduler and the
    workers. This wrapper pickles as `cloudpickle.loads(<the function's code>)`, so it
    unpickles into the function itself wherever cloudpickle is installed."""

    def __init__(self, f):
        import cloudpickle

        from . import sinetest

        self.f, self.__name__ = f, f.__name__
        cloudpickle.register_pickle_by_value(sinetest)
        try:
            self.payload = cloudpickle.dumps(f)
        finally:
            cloudpickle.unregister_pickle_by_value(sinetest)

    def __call__(self, *args, **kwargs):
        return self.f(*args, **kwargs)

    def __reduce__(self):
        import cloudpickle

        return cloudpickle.loads, (self.payload,)


def _one_line(e: Exception) -> str:
    text = " ".join(str(e).split())
    return f"{type(e).__name__}: {text[:300]}"


def run_dask(fmu: Path, spec: dict, cfg: dict, jobs: list, scheduler: str | None, n_workers: int | None,
             partitions: int | None, progress: bool) -> list:
    from dask.distributed import Client, LocalCluster, as_completed

    cluster = None
    try:
        if scheduler:
            try:
                client = Client(scheduler, timeout="10s")
            except Exception as e:
                raise SweepError(f"--scheduler {scheduler}: cannot connect: {_one_line(e)}") from None
        else:
            n = n_workers or os.cpu_count() or 1
            cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True, dashboard_address=None)
            client = Client(cluster)
        with client:
            threads = sum(w.get("nthreads", 1) for w in client.scheduler_info()["workers"].values())
            if threads < 1:
                raise SweepError(f"the Dask scheduler {scheduler} has no workers")
            parts = _split(jobs, cfg, partitions or 2 * threads)
            data = client.scatter(Path(fmu).read_bytes(), broadcast=True)
            task = ByValue(run_partition)
            futures = [client.submit(task, data, spec, cfg, p, pure=False) for p in parts]
            where = "LocalCluster" if cluster else scheduler
            bar = Progress(len(jobs), progress)
            results = []
            try:
                for k, fut in enumerate(as_completed(futures), 1):
                    r = fut.result()
                    results += r
                    bar.add(len(r), f" ({k}/{len(parts)} partitions on {where}, {threads} workers)")
                    if any(e is not None for *_, e in r):
                        client.cancel(futures)
                        break
            finally:
                bar.close()
    except SweepError:
        raise
    except Exception as e:  # a worker without fmpy, a lost worker, a scheduler that went away
        raise SweepError(f"Dask: {_one_line(e)}") from None
    finally:
        if cluster is not None:
            cluster.close()
    return _collect(results, len(jobs))
