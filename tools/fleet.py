"""Fleet diagnosis: `servovalve diagnose` on every data set of a folder, on Dask.

A repair shop or an end-of-line bench diagnoses hundreds of valves; one diagnosis takes
seconds to a minute. This runs them on a Dask cluster with the sweeps' convention
(`tools/sweep.py`): a `LocalCluster` of worker processes by default (`--workers`, one per
core), or the running scheduler at `--scheduler` to scale out. The workers need Python and
`distributed`, not this repository: the CLI binary (x86-64 Linux) and each valve's data
files are sent to them as bytes.

    python tools/fleet.py --data fleet/ --out fleet-results/ [--workers 2]
                          [--scheduler tcp://10.0.0.5:8786] [--retries 2]
                          [-- --candidates delay,eddy --pairs 0 ...]

`--data` holds one data set per sub-folder (each with its `dataset.json`,
`../shared/spec/data-formats.md`); the arguments after `--` go to every `servovalve
diagnose`. Each valve's diagnosis JSON is written to `--out/<valve>.json` as soon as it
arrives (a second run with the same `--out` reuses them, so an interrupted fleet resumes);
then `fleet.json` and `fleet.md`: how often each verdict and cause came out, the
distribution of every calibrated base parameter (median, quartiles, range), and the outlier
valves (robust z-score |0.6745 (x - median) / MAD| above 3.5, Iglewicz and Hoaglin).

Nothing is dropped: a valve whose diagnosis fails (the CLI refuses its data, a timeout) is
reported as failed with the reason; a worker that dies is replaced by the cluster and its
valve run again (Dask reschedules the tasks of a lost worker; `--retries` more attempts for
a task that raised), and a valve that still gets no result is reported as failed, never
left out. The exit status is 0 when every valve has a diagnosis, 1 when some failed, 2 on a
usage error.
"""
from __future__ import annotations

import argparse
import hashlib
import json
import math
import os
import stat
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
DEFAULT_CLI = ROOT / "target" / "release" / "servovalve"
# A data set larger than this is not a bench data set (the CLI caps its own inputs too).
MAX_DATASET_BYTES = 64 << 20
# One valve's diagnosis may not take longer than this on a worker (the CLI has no hang,
# but a worker on a loaded machine must not hold a valve forever).
DEFAULT_TIMEOUT_S = 1800.0


class FleetError(Exception):
    """A usage error: the message names what is wrong."""


def discover(folder: Path) -> list[tuple[str, Path]]:
    """The data sets of `folder`: (valve name = sub-folder name, path), sorted by name."""
    if not folder.is_dir():
        raise FleetError(f"--data {folder}: not a folder")
    sets = sorted((d.name, d) for d in folder.iterdir() if d.is_dir() and (d / "dataset.json").is_file())
    if not sets:
        raise FleetError(f"--data {folder}: no sub-folder with a dataset.json (one data set per valve)")
    return sets


def read_files(path: Path) -> dict[str, bytes]:
    """A data set's files by relative path (regular files only; links are not followed)."""
    files, total = {}, 0
    for f in sorted(path.rglob("*")):
        if f.is_symlink() or not f.is_file():
            continue
        data = f.read_bytes()
        total += len(data)
        if total > MAX_DATASET_BYTES:
            raise FleetError(f"{path}: more than {MAX_DATASET_BYTES >> 20} MiB of files: not a bench data set")
        files[f.relative_to(path).as_posix()] = data
    return files


def _cli_on_worker(cli: bytes | str) -> str:
    """The CLI's path on this worker: the path itself, or the bytes written once per worker
    process into its temporary folder (named by their hash, so a new build is a new file)."""
    if isinstance(cli, str):
        return cli
    digest = hashlib.sha256(cli).hexdigest()[:16]
    path = Path(tempfile.gettempdir()) / f"servovalve-fleet-cli-{digest}"
    if not path.is_file():
        tmp = path.with_name(f"{path.name}.{os.getpid()}.tmp")
        tmp.write_bytes(cli)
        tmp.chmod(stat.S_IRWXU)
        os.replace(tmp, path)
    return str(path)


def diagnose_valve(cli: bytes | str, valve: str, files: dict[str, bytes], args: list[str], timeout_s: float) -> dict:
    """One valve's diagnosis on a worker: the data set written to a scratch folder, the CLI
    run on it. Returns {"valve", "status": "ok" | "failed", "diagnosis" or "error",
    "host"}; a refusal by the CLI is a result, not an exception (it would be retried)."""
    import socket

    exe = _cli_on_worker(cli)
    with tempfile.TemporaryDirectory(prefix="servovalve-fleet-") as tmp:
        data = Path(tmp) / "data"
        for rel, content in files.items():
            target = data / rel
            target.parent.mkdir(parents=True, exist_ok=True)
            target.write_bytes(content)
        out = Path(tmp) / "diagnosis.json"
        cmd = [exe, "diagnose", "--data", str(data), "--json", str(out), *args]
        result = {"valve": valve, "host": socket.gethostname()}
        try:
            p = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout_s)
        except subprocess.TimeoutExpired:
            return {**result, "status": "failed", "error": f"the diagnosis took more than {timeout_s:g} s"}
        if p.returncode != 0 or not out.is_file():
            last = [line for line in p.stderr.splitlines() if line.strip()][-1:] or [f"exit status {p.returncode}"]
            return {**result, "status": "failed", "error": last[0][:500]}
        return {**result, "status": "ok", "diagnosis": json.loads(out.read_text())}


class ByValue:
    """`f` pickled by value (cloudpickle), with the module it is defined in, so workers that
    do not have this repository (a remote scheduler's) can run it; as `sweeplib.execute`."""

    def __init__(self, f):
        import cloudpickle

        self.f, self.__name__ = f, f.__name__
        module = sys.modules[f.__module__]
        by_value = f.__module__ != "__main__"
        if by_value:
            cloudpickle.register_pickle_by_value(module)
        try:
            self.payload = cloudpickle.dumps(f)
        finally:
            if by_value:
                cloudpickle.unregister_pickle_by_value(module)

    def __call__(self, *args, **kwargs):
        return self.f(*args, **kwargs)

    def __reduce__(self):
        import cloudpickle

        return cloudpickle.loads, (self.payload,)


def _one_line(e: BaseException) -> str:
    return f"{type(e).__name__}: {' '.join(str(e).split())[:300]}"


def _human(s: float) -> str:
    s = int(round(s))
    return f"{s // 3600} h {s % 3600 // 60} min" if s >= 3600 else f"{s // 60} min {s % 60} s" if s >= 60 else f"{s} s"


def run(data: Path, out: Path, cli: Path = DEFAULT_CLI, args: list[str] | None = None, scheduler: str | None = None,
        workers: int | None = None, retries: int = 2, timeout_s: float = DEFAULT_TIMEOUT_S, progress: bool = True,
        task=diagnose_valve) -> dict:
    """Diagnoses every data set of `data` (see the module docs); returns the fleet summary
    (also written to `out/fleet.json` and `out/fleet.md`). `task` is the per-valve function
    (the tests wrap it to kill a worker)."""
    from dask.distributed import Client, LocalCluster, as_completed

    args = list(args or [])
    if "--data" in args or "--json" in args:
        raise FleetError("--data and --json are the fleet's own; give the other diagnose options after --")
    if not Path(cli).is_file():
        raise FleetError(f"--cli {cli}: missing (build it with `bash tools/build.sh`)")
    if retries < 0:
        raise FleetError(f"--retries {retries}: must be 0 or more")
    valves = discover(data)
    out.mkdir(parents=True, exist_ok=True)
    results: dict[str, dict] = {}
    for name, _ in valves:
        done = out / f"{name}.json"
        if done.is_file():
            results[name] = json.loads(done.read_text())
    todo = [(n, p) for n, p in valves if n not in results]
    log = (lambda m: print(m, file=sys.stderr, flush=True)) if progress else (lambda m: None)
    if len(todo) < len(valves):
        log(f"fleet: {len(valves) - len(todo)} of {len(valves)} valves already diagnosed in {out}, reused")
    cluster = None
    start = time.monotonic()
    if todo:
        try:
            if scheduler:
                client = Client(scheduler, timeout="10s")
            else:
                cluster = LocalCluster(n_workers=workers or os.cpu_count() or 1, threads_per_worker=1,
                                       processes=True, dashboard_address=None)
                client = Client(cluster)
        except Exception as e:
            raise FleetError(f"Dask: cannot start or reach the cluster: {_one_line(e)}") from None
        try:
            with client:
                where = f"scheduler {scheduler}" if scheduler else "LocalCluster"
                n_workers = len(client.scheduler_info()["workers"])
                log(f"fleet: {len(todo)} valves on {where} ({n_workers} workers)")
                exe = Path(cli).read_bytes() if scheduler else str(Path(cli).resolve())
                exe = client.scatter(exe, broadcast=True) if scheduler else exe
                job = ByValue(task)
                futures = {client.submit(job, exe, name, read_files(path), args, timeout_s, key=f"diagnose-{name}",
                                         retries=retries, pure=False): name for name, path in todo}
                failed = 0
                for k, fut in enumerate(as_completed(futures), 1):
                    name = futures[fut]
                    try:
                        r = fut.result()
                    except Exception as e:  # a worker lost more often than the scheduler allows
                        r = {"valve": name, "status": "failed", "error": f"no result from the cluster: {_one_line(e)}"}
                    if r["status"] == "ok":
                        tmp = out / f".{name}.json.tmp"
                        tmp.write_text(json.dumps(r, indent=1))
                        os.replace(tmp, out / f"{name}.json")
                    else:
                        failed += 1
                    results[name] = r
                    elapsed = time.monotonic() - start
                    eta = "done" if k == len(todo) else f"ETA {_human(elapsed * (len(todo) - k) / k)}"
                    log(f"fleet: {k}/{len(todo)} valves ({failed} failed), {_human(elapsed)} elapsed, {eta}"
                        f" - {name}: {verdict_text(r)}")
        finally:
            if cluster is not None:
                cluster.close()
    summary = summarise([results[n] for n, _ in valves])
    (out / "fleet.json").write_text(json.dumps(summary, indent=1))
    (out / "fleet.md").write_text(report_markdown(summary))
    return summary


def verdict_text(r: dict) -> str:
    if r["status"] != "ok":
        return f"failed ({r['error']})"
    v = r["diagnosis"]["verdict"]
    what = v.get("effect") or "+".join(v.get("effects", [])) or ""
    return f"{v['kind']}{' ' + what if what else ''}"


def _quantile(xs: list[float], q: float) -> float:
    """Linear interpolation between order statistics (numpy's default)."""
    s = sorted(xs)
    h = (len(s) - 1) * q
    lo = math.floor(h)
    return s[lo] + (h - lo) * (s[min(lo + 1, len(s) - 1)] - s[lo])


def summarise(results: list[dict]) -> dict:
    """The fleet's summary: verdicts and causes counted, calibrated parameters' distribution,
    outliers, failures (see the module docs)."""
    ok = [r for r in results if r["status"] == "ok"]
    verdicts, causes = {}, {}
    for r in ok:
        v = r["diagnosis"]["verdict"]
        verdicts[v["kind"]] = verdicts.get(v["kind"], 0) + 1
        cause = v.get("effect") or "+".join(v.get("effects", [])) or "none"
        key = f"{v['kind']}: {cause}"
        causes[key] = causes.get(key, 0) + 1
    values: dict[str, list[tuple[str, float]]] = {}
    units: dict[str, str] = {}
    for r in ok:
        for c in r["diagnosis"].get("calibration", {}).get("calibrated", []):
            values.setdefault(c["name"], []).append((r["valve"], float(c["value"])))
            units[c["name"]] = c.get("unit", "")
    parameters, outliers = [], []
    for name in sorted(values):
        xs = [x for _, x in values[name]]
        med = _quantile(xs, 0.5)
        mad = _quantile([abs(x - med) for x in xs], 0.5)
        parameters.append({"name": name, "unit": units[name], "n": len(xs), "median": med,
                           "q25": _quantile(xs, 0.25), "q75": _quantile(xs, 0.75), "min": min(xs), "max": max(xs),
                           "mad": mad})
        if len(xs) >= 3 and mad > 0:
            for valve, x in values[name]:
                z = 0.6745 * (x - med) / mad
                if abs(z) > 3.5:
                    outliers.append({"valve": valve, "parameter": name, "value": x, "median": med, "robust_z": z})
    return {
        "valves": len(results),
        "diagnosed": len(ok),
        "failed": [{"valve": r["valve"], "error": r["error"]} for r in results if r["status"] != "ok"],
        "verdicts": dict(sorted(verdicts.items())),
        "causes": dict(sorted(causes.items(), key=lambda kv: (-kv[1], kv[0]))),
        "calibrated_parameters": parameters,
        "outliers": sorted(outliers, key=lambda o: -abs(o["robust_z"])),
        "per_valve": [{"valve": r["valve"], "verdict": verdict_text(r)} for r in results],
    }


def report_markdown(s: dict) -> str:
    lines = [f"# Fleet diagnosis: {s['diagnosed']} of {s['valves']} valves diagnosed", ""]
    if s["failed"]:
        lines += [f"**{len(s['failed'])} failed** (no diagnosis; see the reason):", ""]
        lines += [f"- {f['valve']}: {f['error']}" for f in s["failed"]] + [""]
    lines += ["## Verdicts and causes", "", "| verdict: cause | valves |", "|---|---|"]
    lines += [f"| {k} | {n} |" for k, n in s["causes"].items()] + [""]
    lines += ["## Calibrated base parameters", "",
              "| parameter | unit | valves | median | quartiles | range |", "|---|---|---|---|---|---|"]
    for p in s["calibrated_parameters"]:
        lines.append(f"| {p['name']} | {p['unit']} | {p['n']} | {p['median']:.4g} | {p['q25']:.4g} to {p['q75']:.4g}"
                     f" | {p['min']:.4g} to {p['max']:.4g} |")
    lines += ["", "## Outliers (robust z-score above 3.5)", ""]
    if s["outliers"]:
        lines += ["| valve | parameter | value | fleet median | robust z |", "|---|---|---|---|---|"]
        lines += [f"| {o['valve']} | {o['parameter']} | {o['value']:.4g} | {o['median']:.4g} | {o['robust_z']:+.1f} |"
                  for o in s["outliers"]]
    else:
        lines.append("none")
    lines += ["", "## Per valve", ""] + [f"- {v['valve']}: {v['verdict']}" for v in s["per_valve"]]
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    extra = []
    if "--" in argv:
        k = argv.index("--")
        argv, extra = argv[:k], argv[k + 1:]
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--data", required=True, type=Path, help="folder with one data set per sub-folder")
    p.add_argument("--out", required=True, type=Path, help="folder for <valve>.json, fleet.json, fleet.md")
    p.add_argument("--cli", type=Path, default=DEFAULT_CLI, help="the servovalve binary (default: the release build)")
    p.add_argument("--scheduler", help="address of a running Dask scheduler (default: a LocalCluster)")
    p.add_argument("--workers", type=int, help="LocalCluster worker processes (default: the number of cores)")
    p.add_argument("--retries", type=int, default=2, help="more attempts for a task that raised (default 2)")
    p.add_argument("--timeout", type=float, default=DEFAULT_TIMEOUT_S, help="seconds per valve (default 1800)")
    p.add_argument("--quiet", action="store_true", help="no progress lines")
    a = p.parse_args(argv)
    if a.scheduler and a.workers is not None:
        print("fleet: --workers sizes the LocalCluster; a --scheduler has its own workers", file=sys.stderr)
        return 2
    try:
        s = run(a.data, a.out, a.cli, extra, a.scheduler, a.workers, a.retries, a.timeout, not a.quiet)
    except FleetError as e:
        print(f"fleet: {e}", file=sys.stderr)
        return 2
    print(f"fleet: {s['diagnosed']} of {s['valves']} valves diagnosed; wrote {a.out / 'fleet.md'}")
    return 0 if not s["failed"] else 1


if __name__ == "__main__":
    sys.exit(main())
