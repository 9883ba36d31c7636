"""How fast the shipped position servo runs in each engine (issue 20 item 4): CPU and wall
seconds per simulated second, in one run of this script, each engine in its own process.

    bash tools/bench/system_speed.sh [--system servo_position] [--stop 1.0] [--repeat 3] [--baseline DIR]
    (= .venv/bin/python tools/system_speed.py ...)

With --baseline, a folder of other builds' .fmu files (e.g. a copy of target/fmu made before
a change) is staged beside the current one and every engine runs both, interleaved, so the
ratio baseline/current comes from one run on one machine state; the monolith is the current
build's in both (it is not an FMU).

Only the stepping is timed, not loading, instantiation or initialisation: each engine
steps the staged system (tools/systems.py stage) from 0 to --stop at its shipped 1e-4 s
step without per-step observation from Python where the engine can run alone (libcosim's
simulate_until, ecos' step_until, fmpy's simulate_fmu on the container); the project's own
fmpy master records its outputs as it goes (it is Python stepping every FMU). The monolith
is the system-reference binary on the same system, timed as a whole process (its
start-up is milliseconds). CPU time is the process's (all threads); the real-time factor is
simulated seconds per wall second, on a machine that may be shared, so read the ratios
between engines of one run, not the absolute figures. Prints a Markdown table.
"""
from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import time
from pathlib import Path

import systems

H = 1e-4
ENGINES = ("fmpy", "libcosim", "libcosim-quiet", "ecos", "container", "monolith")


def _clock():
    return time.process_time(), time.perf_counter()


def _one(engine: str, staged: Path, stop: float) -> dict:
    """Runs in a child process: the engine's stepping, timed."""
    s = systems.read_system(staged)
    if engine == "fmpy":
        c0, w0 = _clock()
        systems.run_fmpy(s, stop, H, staged)
        c1, w1 = _clock()
        # run_fmpy instantiates and initialises inside: time an empty run to subtract.
        systems.run_fmpy(s, H, H, staged)
        c2, w2 = _clock()
        return {"cpu": (c1 - c0) - (c2 - c1), "wall": (w1 - w0) - (w2 - w1)}
    if engine in ("libcosim", "libcosim-quiet"):
        from libcosimpy.CosimExecution import CosimExecution
        from libcosimpy.CosimLogging import CosimLogLevel, log_output_level

        # libcosim switches the FMUs' debug logging on and, at its default level, formats
        # and prints every trace line they send (each FMI call, each step's solver line):
        # "libcosim" measures that, "libcosim-quiet" its log level at WARNING (warnings
        # and errors still printed), which is what a user of libcosim for speed would set.
        if engine == "libcosim-quiet":
            log_output_level(CosimLogLevel.WARNING)
        ex = CosimExecution.from_osp_config_file(str(staged / "OspSystemStructure.xml"))
        c0, w0 = _clock()
        if not ex.simulate_until(target_time=int(round(stop * 1e9))):
            raise RuntimeError(f"libcosim failed: {ex.status()}")
        c1, w1 = _clock()
        return {"cpu": c1 - c0, "wall": w1 - w0}
    if engine == "ecos":
        from ecospy import EcosSimulation

        sim = EcosSimulation(step_size=H, ssp_path=str(staged / f"{s.name}.ssp"))
        if not sim.init(parameter_set=s.name):
            raise RuntimeError("ecos could not initialise the simulation")
        c0, w0 = _clock()
        sim.step_until(stop)
        c1, w1 = _clock()
        sim.terminate()
        return {"cpu": c1 - c0, "wall": w1 - w0}
    if engine == "container":
        from fmpy import simulate_fmu

        fmu = str(staged / f"{s.name}.fmu")
        c0, w0 = _clock()
        simulate_fmu(fmu, start_time=0.0, stop_time=stop, step_size=H, output_interval=stop, output=[])
        c1, w1 = _clock()
        simulate_fmu(fmu, start_time=0.0, stop_time=H, step_size=H, output_interval=H, output=[])
        c2, w2 = _clock()
        return {"cpu": (c1 - c0) - (c2 - c1), "wall": (w1 - w0) - (w2 - w1)}
    raise ValueError(engine)


def _monolith(staged: Path, stop: float) -> dict:
    s = systems.read_system(staged)
    spec = staged / "speed_spec.json"
    spec.write_text(json.dumps(systems.monolith_spec(s, stop, H)))
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    w0 = time.perf_counter()
    subprocess.run([str(systems.REFERENCE), str(spec), str(staged / "speed_monolith.csv")], check=True,
                   capture_output=True)
    w1 = time.perf_counter()
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return {"cpu": cpu, "wall": w1 - w0}


def measure(engine: str, staged: Path, stop: float) -> dict:
    if engine == "monolith":
        return _monolith(staged, stop)
    p = subprocess.run([sys.executable, __file__, "_one", engine, str(staged), repr(stop)],
                       capture_output=True, text=True, cwd=staged, timeout=1800)
    if p.returncode != 0:
        raise RuntimeError(f"{engine}: {p.stderr[-2000:]}")
    return json.loads(p.stdout.strip().splitlines()[-1])


def main(argv=None):
    if argv is None:
        argv = sys.argv[1:]
    if argv and argv[0] == "_one":
        print(json.dumps(_one(argv[1], Path(argv[2]), float(argv[3]))))
        return 0
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--system", default="servo_position")
    ap.add_argument("--stop", type=float, default=1.0)
    ap.add_argument("--repeat", type=int, default=3, help="runs per engine; the fastest is reported")
    ap.add_argument("--engines", default=",".join(ENGINES))
    ap.add_argument("--baseline", type=Path, help="a folder of .fmu files to compare against")
    a = ap.parse_args(argv)
    s = systems.read_system(a.system)
    staged = systems.stage(s, H)
    base = None
    if a.baseline:
        current_dir = systems.FMU_DIR
        systems.FMU_DIR = a.baseline
        try:
            base = systems.stage(s, H, out=systems.STAGE / f"{s.name}_baseline")
        finally:
            systems.FMU_DIR = current_dir
    print(f"{s.name}: {a.stop} s simulated at {H} s, fastest of {a.repeat}; {os.cpu_count()} cores\n")
    head = "| engine | CPU s per simulated s | wall s per simulated s | faster than real time (wall) |"
    if base:
        head += " baseline CPU s per simulated s | baseline / current (CPU) |"
    print(head)
    print("|" + "---|" * (head.count("|") - 1))
    for engine in a.engines.split(","):
        runs, base_runs = [], []
        for _ in range(a.repeat):
            runs.append(measure(engine, staged, a.stop))
            if base and engine != "monolith":
                base_runs.append(measure(engine, base, a.stop))
        cpu = min(r["cpu"] for r in runs) / a.stop
        wall = min(r["wall"] for r in runs) / a.stop
        line = f"| {engine} | {cpu:.3f} | {wall:.3f} | {1.0 / wall:.1f}x |"
        if base:
            if base_runs:
                b = min(r["cpu"] for r in base_runs) / a.stop
                line += f" {b:.3f} | {b / cpu:.2f} |"
            else:
                line += " - | - |"
        print(line, flush=True)
    return 0

if __name__ == "__main__":
    sys.exit(main())
