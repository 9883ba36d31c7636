"""The shipped co-simulation systems (examples/systems/<name>/): one SSP system structure
(SystemStructure.ssd with a parameter set .ssv per component) from which everything else
is derived, and runners for every engine installed here.

    python tools/systems.py stage    [--system servo_position]          # target/systems/<name>/
    python tools/systems.py export   [--system servo_position]          # regenerate the shipped OSP/container files
    python tools/systems.py run      --engine fmpy|libcosim|ecos|container|monolith [--stop 0.2] [--out run.csv]
    python tools/systems.py compare  [--engines fmpy,libcosim,ecos,container] [--stop 0.2] [--out DIR]
    python tools/systems.py start-values [--system servo_position_tlm] [--write]   # the consistent initial point

Shipped systems: ``servo_position`` (plain pressure/flow coupling) and
``servo_position_tlm`` (the same with TLM lines: each end's wave output ``w_X`` into the
other end's wave input ``c_X``, the line's delay the communication step; the monolith
lumps each line's volume ``beta h / Zc`` into the chamber at its end).

`stage` gathers what each engine needs in target/systems/<name>/: the .ssd, the .ssv files
and the FMUs (resources/, from target/fmu/), the SSP archive <name>.ssp (for ecos), the OSP
system structure OspSystemStructure.xml (for libcosim), the fmu-manipulation-toolbox
container description container.json and the container FMU built from it (fmucontainer),
and spec.json, the same system for the monolithic reference (target/release/system-reference).

Engines (all at a fixed communication step, every input held over the step, outputs sampled
at each communication point):
- ``fmpy``: this module's master (Jacobi: every input is an output of the previous point),
  two-way on fmpy's FMU2Slave, reading the .ssd and .ssv itself;
- ``libcosim``: libcosimpy on OspSystemStructure.xml (its fixed-step algorithm);
- ``ecos``: ecospy on the .ssp archive;
- ``container``: the container FMU (fmu-manipulation-toolbox), run by fmpy as one FMU;
- ``monolith``: the same equations as one ODE in one stiff solver (crates/hydraulic-system).

libcosim, ecos and the container run in a subprocess each (a native engine that aborts must
fail a run, not the caller). Every value is SI; pressures absolute.
"""
from __future__ import annotations

import argparse
import csv
import json
import shutil
import subprocess
import sys
import xml.etree.ElementTree as ET
import zipfile
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
SYSTEMS = ROOT / "examples" / "systems"
FMU_DIR = ROOT / "target" / "fmu"
STAGE = ROOT / "target" / "systems"
REFERENCE = ROOT / "target" / "release" / "system-reference"
ENGINES = ("fmpy", "libcosim", "ecos", "container")
NS = {
    "ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription",
    "ssc": "http://ssp-standard.org/SSP1/SystemStructureCommon",
    "ssv": "http://ssp-standard.org/SSP1/SystemStructureParameterValues",
}
OSP_NS = "http://opensimulationplatform.com/MSMI/OSPSystemStructure"
# What every run records: (component, output).
RECORD = [("cylinder", "x_p"), ("cylinder", "p_A"), ("cylinder", "p_B"), ("valve", "q_A"),
          ("valve", "q_B"), ("valve", "q_S"), ("supply", "p_S"), ("controller", "u_cmd")]
# The monolith's column for each recorded output.
MONOLITH_COLUMN = {"cylinder.x_p": "x_p", "cylinder.p_A": "p_A", "cylinder.p_B": "p_B", "valve.q_A": "q_A",
                   "valve.q_B": "q_B", "valve.q_S": "q_S", "supply.p_S": "p_S", "controller.u_cmd": "u_cmd"}


class SystemError_(Exception):
    """A system structure or parameter set that cannot be used (the message says why)."""


@dataclass
class Component:
    name: str
    source: str  # e.g. resources/servovalve.fmu
    ssv: list  # its parameter sets, e.g. [parameters/valve.ssv], applied in order
    values: dict = field(default_factory=dict)  # name -> (type, value)
    connectors: dict = field(default_factory=dict)  # name -> kind

    @property
    def fmu_file(self) -> str:
        return Path(self.source).name


@dataclass
class System:
    name: str
    dir: Path
    components: dict
    connections: list  # (from component, from variable, to component, to variable)
    stop: float


def read_ssv(path: Path) -> dict:
    """The parameter set as {name: (type, value)}: Real, Integer or Boolean."""
    try:
        root = ET.parse(path).getroot()
    except (OSError, ET.ParseError) as e:
        raise SystemError_(f"{path}: {e}") from e
    if root.tag != f"{{{NS['ssv']}}}ParameterSet":
        raise SystemError_(f"{path}: not an SSP 1.0 parameter set (root <{root.tag}>)")
    if root.get("version") != "1.0" or not root.get("name"):
        raise SystemError_(f"{path}: a ParameterSet needs version=\"1.0\" and a name")
    out = {}
    for p in root.iterfind("ssv:Parameters/ssv:Parameter", NS):
        name = p.get("name")
        typed = [c for c in p if c.tag.startswith(f"{{{NS['ssv']}}}")]
        if not name or len(typed) != 1:
            raise SystemError_(f"{path}: parameter {name!r} needs exactly one typed value")
        kind = typed[0].tag.split("}")[1]
        raw = typed[0].get("value")
        if kind == "Real":
            value = float(raw)
        elif kind == "Integer":
            value = int(raw)
        elif kind == "Boolean":
            value = raw in ("true", "1")
        else:
            raise SystemError_(f"{path}: parameter {name}: type {kind} is not supported here")
        if name in out:
            raise SystemError_(f"{path}: parameter {name} given twice")
        out[name] = (kind, value)
    return out


def read_system(name_or_dir: str | Path = "servo_position") -> System:
    """The system of examples/systems/<name>/ (or a folder with a SystemStructure.ssd)."""
    d = Path(name_or_dir)
    if not (d / "SystemStructure.ssd").is_file():
        d = SYSTEMS / str(name_or_dir)
    ssd = d / "SystemStructure.ssd"
    try:
        root = ET.parse(ssd).getroot()
    except (OSError, ET.ParseError) as e:
        raise SystemError_(f"{ssd}: {e}") from e
    system = root.find("ssd:System", NS)
    if root.tag != f"{{{NS['ssd']}}}SystemStructureDescription" or system is None:
        raise SystemError_(f"{ssd}: not an SSP 1.0 system structure description with a System")
    components = {}
    for c in system.iterfind("ssd:Elements/ssd:Component", NS):
        bindings = c.findall("ssd:ParameterBindings/ssd:ParameterBinding", NS)
        if not bindings or any(b.get("prefix") or not b.get("source") for b in bindings):
            raise SystemError_(f"{ssd}: component {c.get('name')} needs ParameterBindings with a source (no prefix)")
        comp = Component(c.get("name"), c.get("source"), [b.get("source") for b in bindings])
        for ssv in comp.ssv:  # a later set overrides an earlier one
            comp.values.update(read_ssv(d / ssv))
        comp.connectors = {k.get("name"): k.get("kind") for k in c.iterfind("ssd:Connectors/ssd:Connector", NS)}
        components[comp.name] = comp
    connections = []
    for k in system.iterfind("ssd:Connections/ssd:Connection", NS):
        a, av, b, bv = (k.get(x) for x in ("startElement", "startConnector", "endElement", "endConnector"))
        for comp, var, kind in ((a, av, "output"), (b, bv, "input")):
            if comp not in components:
                raise SystemError_(f"{ssd}: connection {a}.{av} -> {b}.{bv}: no component {comp}")
            if components[comp].connectors.get(var) != kind:
                raise SystemError_(f"{ssd}: connection {a}.{av} -> {b}.{bv}: {comp}.{var} is not an {kind} connector")
        connections.append((a, av, b, bv))
    exp = root.find("ssd:DefaultExperiment", NS)
    stop = float(exp.get("stopTime")) if exp is not None and exp.get("stopTime") else 0.2
    return System(system.get("name") or d.name, d, components, connections, stop)


def _fmt(kind, value) -> str:
    if kind == "Real":
        return repr(float(value))
    if kind == "Boolean":
        return "true" if value else "false"
    return str(int(value))


# ---------------------------------------------------------------- derived descriptions


def osp_xml(s: System, step: float) -> str:
    """The OSP system structure (libcosim) of the same system: one Simulator per component
    with its parameter set as InitialValues, one VariableConnection per connection."""
    lines = ['<?xml version="1.0" encoding="UTF-8"?>',
             f"<!-- Generated from {s.name}/SystemStructure.ssd and its .ssv files by tools/systems.py export: do not edit. -->",
             f'<OspSystemStructure xmlns="{OSP_NS}" version="0.1">',
             "  <StartTime>0.0</StartTime>", f"  <BaseStepSize>{step!r}</BaseStepSize>",
             "  <Algorithm>fixedStep</Algorithm>", "  <Simulators>"]
    for c in s.components.values():
        lines.append(f'    <Simulator name="{c.name}" source="{c.source}" stepSize="{step!r}">')
        lines.append("      <InitialValues>")
        for n, (kind, v) in c.values.items():
            lines.append(f'        <InitialValue variable="{n}"><{kind} value="{_fmt(kind, v)}"/></InitialValue>')
        lines += ["      </InitialValues>", "    </Simulator>"]
    lines += ["  </Simulators>", "  <Connections>"]
    for a, av, b, bv in s.connections:
        lines.append(f'    <VariableConnection><Variable simulator="{a}" name="{av}"/>'
                     f'<Variable simulator="{b}" name="{bv}"/></VariableConnection>')
    lines += ["  </Connections>", "</OspSystemStructure>", ""]
    return "\n".join(lines)


def container_json(s: System, step: float) -> dict:
    """The fmu-manipulation-toolbox container (fmucontainer -container container.json) of
    the same system: the embedded FMUs named by component, the connections as links, the
    parameter sets as start values, the recorded outputs exposed as <component>.<output>."""
    return {
        "name": f"{s.name}.fmu",
        "step_size": step,
        "auto_link": False, "auto_input": False, "auto_output": False, "auto_parameter": False,
        "fmu": [c.fmu_file for c in s.components.values()],
        "path": {c.fmu_file: c.source for c in s.components.values()},
        "link": [[s.components[a].fmu_file, av, s.components[b].fmu_file, bv] for a, av, b, bv in s.connections],
        "output": [[s.components[c].fmu_file, v, f"{c}_{v}"] for c, v in RECORD],
        "start": [[c.fmu_file, n, _fmt(kind, v)] for c in s.components.values() for n, (kind, v) in c.values.items()],
    }


def monolith_spec(s: System, stop: float, dt_out: float, rtol: float = 1e-8, step: float | None = None) -> dict:
    """The same system for the monolithic reference (crates/hydraulic-system). `step` is
    the communication step, the delay of any TLM line (default: dt_out)."""
    return {
        "components": {c.name: {n: (float(v) if kind == "Real" else int(v)) for n, (kind, v) in c.values.items()}
                       for c in s.components.values()},
        "connections": [list(k) for k in s.connections],
        "stop": stop, "dt_out": dt_out, "rtol": rtol, "line_delay": step or dt_out,
    }


def initial_outputs(s: System, fmu_dir: Path = FMU_DIR, _cache: dict | None = None) -> dict:
    """Every connection's source output right after initialization, {(component,
    output): value}: each FMU instantiated by fmpy with its parameter sets, initialized,
    and read (the point a consistent set of input start values must reproduce)."""
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave

    cache = {} if _cache is None else _cache
    out = {}
    for c in s.components.values():
        path = Path(fmu_dir) / c.fmu_file
        if path not in cache:
            cache[path] = (read_model_description(str(path)), extract(str(path)))
        md, unzipped = cache[path]
        vr = {v.name: v.valueReference for v in md.modelVariables}
        fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzipped,
                        modelIdentifier=md.coSimulation.modelIdentifier, instanceName=c.name)
        fmu.instantiate()
        try:
            fmu.setupExperiment(startTime=0.0)
            for n, (kind, v) in c.values.items():
                {"Real": fmu.setReal, "Integer": fmu.setInteger, "Boolean": fmu.setBoolean}[kind]([vr[n]], [v])
            fmu.enterInitializationMode()
            fmu.exitInitializationMode()
            for a, av, _, _ in s.connections:
                if a == c.name:
                    out[(a, av)] = fmu.getReal([vr[av]])[0]
            fmu.terminate()
        finally:
            fmu.freeInstance()
    return out


def consistent_start_values(s: System, rounds: int = 400, fmu_dir: Path = FMU_DIR) -> dict:
    """The connected inputs' start values at which each equals its source output at t = 0:
    a fixed point of the initialization (each input set to its source's initial output,
    the FMUs initialized again, until nothing moves by 1e-14), {(component, input):
    value}. The system's values are updated in place. Each round moves an input half
    way to its source's output: through a TLM line the plain iteration has a gain near -1
    (a stiff end answers w = 2 p - c: the wave bounces), the averaged one near 0."""
    cache = {}
    for k in range(rounds):
        y = initial_outputs(s, fmu_dir, cache)
        moved = 0.0
        for a, av, b, bv in s.connections:
            old = s.components[b].values.get(bv, ("Real", None))[1]
            new = y[(a, av)] if old is None or k == 0 else 0.5 * (old + y[(a, av)])
            s.components[b].values[bv] = ("Real", new)
            if old is not None:
                moved = max(moved, abs(y[(a, av)] - old) / max(abs(old), 1e-3))
        if moved < 1e-15:
            break
    return {(b, bv): s.components[b].values[bv][1] for _, _, b, bv in s.connections}


def write_start_values(s: System, values: dict) -> list[Path]:
    """Replaces the Real values of these inputs in the component's last parameter set
    that names them (the .ssv text otherwise kept as it is)."""
    import re

    touched = []
    for (comp, name), v in values.items():
        for ssv in reversed(s.components[comp].ssv):
            path = s.dir / ssv
            text = path.read_text()
            pat = re.compile(r'(<ssv:Parameter name="%s"><ssv:Real value=")[^"]*(")' % re.escape(name))
            if pat.search(text):
                path.write_text(pat.sub(lambda m: m.group(1) + repr(float(v)) + m.group(2), text))
                touched.append(path)
                break
        else:
            raise SystemError_(f"{comp}.{name} is in no parameter set of {s.name}: add it to one first")
    return sorted(set(touched))


def export(s: System, step: float = 1e-4) -> list[Path]:
    """Writes the shipped derived files next to the .ssd: OspSystemStructure.xml and
    container.json (tests/python/test_systems.py checks they are up to date)."""
    osp = s.dir / "OspSystemStructure.xml"
    osp.write_text(osp_xml(s, step))
    cont = s.dir / "container.json"
    cont.write_text(json.dumps(container_json(s, step), indent=1) + "\n")
    return [osp, cont]


def stage(s: System, step: float = 1e-4, out: Path | None = None, container: bool = True) -> Path:
    """target/systems/<name>/ with everything every engine needs (see the module's text)."""
    out = Path(out or STAGE / s.name)
    if out.exists():
        shutil.rmtree(out)
    (out / "resources").mkdir(parents=True)
    shutil.copy(s.dir / "SystemStructure.ssd", out)
    shutil.copytree(s.dir / "parameters", out / "parameters")
    for c in s.components.values():
        fmu = FMU_DIR / c.fmu_file
        if not fmu.is_file():
            raise SystemError_(f"{fmu} is missing: build the FMUs with `bash tools/build.sh`")
        shutil.copy(fmu, out / "resources" / c.fmu_file)
    (out / "OspSystemStructure.xml").write_text(osp_xml(s, step))
    (out / "container.json").write_text(json.dumps(container_json(s, step), indent=1))
    with zipfile.ZipFile(out / f"{s.name}.ssp", "w", zipfile.ZIP_DEFLATED) as z:
        z.write(out / "SystemStructure.ssd", "SystemStructure.ssd")
        for c in s.components.values():
            for ssv in c.ssv:
                z.write(out / ssv, ssv)
            z.write(out / c.source, c.source)
    if container:
        tool = Path(sys.executable).with_name("fmucontainer")
        p = subprocess.run([str(tool), "-container", "container.json", "-fmu-directory", str(out)],
                           capture_output=True, text=True, cwd=out, timeout=600)
        if p.returncode != 0 or not (out / f"{s.name}.fmu").is_file():
            raise SystemError_(f"fmucontainer failed (exit {p.returncode}):\n{p.stdout[-3000:]}\n{p.stderr[-3000:]}")
    return out


# ---------------------------------------------------------------- runs


@dataclass
class Run:
    """Samples at the communication points and what the FMUs logged."""
    engine: str
    time: np.ndarray
    values: dict  # "<component>.<variable>" -> array
    log: list = field(default_factory=list)  # (instance, status, message)

    def __getitem__(self, key):
        return self.time if key == "time" else self.values[key]

    def write_csv(self, path: Path):
        path.parent.mkdir(parents=True, exist_ok=True)
        keys = list(self.values)
        with open(path, "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(["time"] + keys)
            for k, t in enumerate(self.time):
                w.writerow([repr(float(t))] + [repr(float(self.values[n][k])) for n in keys])


def run_fmpy(s: System, stop: float, h: float, staged: Path | None = None) -> Run:
    """This module's master on fmpy (Jacobi, fixed step h), reading the .ssd and .ssv."""
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import (FMU2Slave, calloc, fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE,
                           fmi2CallbackFunctions, fmi2CallbackLoggerTYPE, free)

    log = []

    @fmi2CallbackLoggerTYPE
    def logger(env, instance, status, category, message):
        log.append((instance.decode(), status, message.decode()))

    callbacks = fmi2CallbackFunctions()
    callbacks.logger = logger
    callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
    callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
    slaves, vrs, types = {}, {}, {}
    for c in s.components.values():
        path = (staged / c.source) if staged else FMU_DIR / c.fmu_file
        md = read_model_description(str(path))
        vrs[c.name] = {v.name: v.valueReference for v in md.modelVariables}
        types[c.name] = {v.name: v.type for v in md.modelVariables}
        fmu = FMU2Slave(guid=md.guid, unzipDirectory=extract(str(path)),
                        modelIdentifier=md.coSimulation.modelIdentifier, instanceName=c.name)
        fmu.instantiate(callbacks=callbacks)
        fmu.setupExperiment(startTime=0.0, stopTime=stop)
        for n, (kind, v) in c.values.items():
            if n not in vrs[c.name]:
                raise SystemError_(f"{', '.join(c.ssv)}: {c.name} has no variable {n}")
            {"Real": fmu.setReal, "Integer": fmu.setInteger, "Boolean": fmu.setBoolean}[kind]([vrs[c.name][n]], [v])
        fmu.enterInitializationMode()
        fmu.exitInitializationMode()
        slaves[c.name] = fmu
    n = int(round(stop / h))
    rec = {f"{c}.{v}": np.empty(n + 1) for c, v in RECORD}
    time = np.arange(n + 1) * h
    # One fmi2GetReal per component for everything read of it (its connected outputs and
    # its recorded ones), one fmi2SetReal per component for all its connected inputs: the
    # same values as one call per variable, in a fixed order, with 2 calls per component
    # and step instead of one per variable.
    reads = {c: sorted({v for a, v, _, _ in s.connections if a == c} | {v for a, v in RECORD if a == c})
             for c in s.components}
    read_vr = {c: [vrs[c][v] for v in names] for c, names in reads.items()}
    writes = {c: [(a, av, bv) for a, av, b, bv in s.connections if b == c] for c in s.components}
    write_vr = {c: [vrs[c][bv] for _, _, bv in w] for c, w in writes.items()}
    try:
        for k in range(n + 1):
            outs = {}
            for c, names in reads.items():
                if names:
                    outs.update(zip(((c, v) for v in names), slaves[c].getReal(read_vr[c])))
            for c, v in RECORD:
                rec[f"{c}.{v}"][k] = outs[(c, v)]
            if k == n:
                break
            for c, w in writes.items():
                if w:
                    slaves[c].setReal(write_vr[c], [outs[(a, av)] for a, av, _ in w])
            for c in s.components:
                slaves[c].doStep(currentCommunicationPoint=k * h, communicationStepSize=h)
    finally:
        for f in slaves.values():
            try:
                f.terminate()
            except Exception:
                pass
            f.freeInstance()
    return Run("fmpy", time, rec, log)


def run_monolith(staged: Path, stop: float, h: float, rtol: float = 1e-8) -> Run:
    """The monolithic reference of the staged system, sampled at every h."""
    s = read_system(staged)
    spec = staged / "spec.json"
    spec.write_text(json.dumps(monolith_spec(s, stop, h, rtol, step=h)))
    out = staged / "monolith.csv"
    if not REFERENCE.is_file():
        raise SystemError_(f"{REFERENCE} is missing: build it with `bash tools/build.sh`")
    p = subprocess.run([str(REFERENCE), str(spec), str(out)], capture_output=True, text=True, timeout=900)
    if p.returncode != 0:
        raise SystemError_(f"system-reference failed: {p.stderr.strip()}")
    d = np.genfromtxt(out, delimiter=",", names=True)
    return Run("monolith", d["time"], {k: d[c] for k, c in MONOLITH_COLUMN.items()}, [(None, 0, p.stderr.strip())])


def _engine_libcosim(staged: Path, stop: float, h: float) -> dict:
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimObserver import CosimObserver

    ex = CosimExecution.from_osp_config_file(str(staged / "OspSystemStructure.xml"))
    observer = CosimObserver.create_last_value()
    ex.add_observer(observer=observer)
    index = {i.name.decode() if isinstance(i.name, bytes) else i.name: i.index for i in ex.slave_infos()}
    vr = {}
    for name, i in index.items():
        vr[name] = {(v.name.decode() if isinstance(v.name, bytes) else v.name): v.reference
                    for v in ex.slave_variables(slave_index=i)}
    out = {"time": [], **{f"{c}.{v}": [] for c, v in RECORD}}
    for k in range(int(round(stop / h))):
        if not ex.step():
            raise RuntimeError(f"libcosim step {k} failed: {ex.status()}")
        out["time"].append(ex.status().current_time * 1e-9)
        for c, v in RECORD:
            out[f"{c}.{v}"].append(observer.last_real_values(slave_index=index[c], variable_references=[vr[c][v]])[0])
    return out


def _engine_ecos(staged: Path, stop: float, h: float) -> dict:
    from ecospy import EcosSimulation

    s = read_system(staged)
    sim = EcosSimulation(step_size=h, ssp_path=str(staged / f"{s.name}.ssp"))
    # ecos applies the parameter sets of one name (the ParameterSet's name attribute) at
    # initialisation: the shipped sets are all named after the system.
    if not sim.init(parameter_set=s.name):
        raise RuntimeError("ecos could not initialise the simulation")
    out = {"time": [], **{f"{c}.{v}": [] for c, v in RECORD}}
    for _ in range(int(round(stop / h))):
        out["time"].append(sim.step(1))
        for c, v in RECORD:
            out[f"{c}.{v}"].append(sim.get_real(f"{c}::{v}"))
    sim.terminate()
    return out


def _engine_container(staged: Path, stop: float, h: float) -> dict:
    from fmpy import simulate_fmu

    s = read_system(staged)
    names = [f"{c}_{v}" for c, v in RECORD]
    res = simulate_fmu(str(staged / f"{s.name}.fmu"), start_time=0.0, stop_time=stop, step_size=h,
                       output_interval=h, output=names)
    return {"time": list(res["time"]), **{f"{c}.{v}": list(res[f"{c}_{v}"]) for c, v in RECORD}}


def run_engine(engine: str, staged: Path, stop: float, h: float) -> Run:
    """libcosim, ecos or the container in a subprocess; samples at h, 2h, ..., stop."""
    out = staged / f"{engine}.json"
    p = subprocess.run([sys.executable, __file__, "_engine", engine, str(staged), repr(stop), repr(h), str(out)],
                       capture_output=True, text=True, timeout=900, cwd=staged)
    if p.returncode != 0:
        raise SystemError_(f"{engine} run failed (exit {p.returncode}):\n{p.stdout[-3000:]}\n{p.stderr[-3000:]}")
    d = json.loads(out.read_text())
    t = np.asarray(d.pop("time"))
    return Run(engine, t, {k: np.asarray(v) for k, v in d.items()}, [(None, None, p.stderr[-3000:])])


def run(engine: str, s: System, staged: Path, stop: float, h: float) -> Run:
    if engine == "fmpy":
        return run_fmpy(s, stop, h, staged)
    if engine == "monolith":
        return run_monolith(staged, stop, h)
    if engine in ENGINES:
        return run_engine(engine, staged, stop, h)
    raise SystemError_(f"unknown engine {engine!r}: one of {', '.join(ENGINES + ('monolith',))}")


def deviation(a: Run, ref: Run, key: str) -> float:
    """Largest deviation of `a` from `ref` on their common times, relative to the
    reference's scale (the larger of its range and its largest magnitude)."""
    common, ia, ir = np.intersect1d(np.round(a.time / 1e-9), np.round(ref.time / 1e-9), return_indices=True)
    x, y = a[key][ia], ref[key][ir]
    scale = max(np.ptp(y), np.max(np.abs(y)), 1e-300)
    return float(np.max(np.abs(x - y)) / scale)


COMPARED = ("cylinder.x_p", "cylinder.p_A", "cylinder.p_B")


def plot(runs: list[Run], path: Path, title: str):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(4, 1, figsize=(9, 11), sharex=True)
    for r in runs:
        style = dict(lw=2.5, alpha=0.5) if r.engine == "monolith" else dict(lw=1)
        t = r.time * 1e3
        ax[0].plot(t, r["cylinder.x_p"] * 1e3, label=r.engine, **style)
        ax[1].plot(t, r["cylinder.p_A"] / 1e5, label=f"p_A {r.engine}", **style)
        ax[1].plot(t, r["cylinder.p_B"] / 1e5, ls="--", label=f"p_B {r.engine}", **style)
        ax[2].plot(t, r["supply.p_S"] / 1e5, label=f"p_S {r.engine}", **style)
        ax[3].plot(t, r["valve.q_A"] * 6e4, label=f"q_A {r.engine}", **style)
        ax[3].plot(t, r["valve.q_B"] * 6e4, ls="--", label=f"q_B {r.engine}", **style)
    for a, lab in zip(ax, ("piston position x_p (mm)", "chamber pressure (bar)", "supply pressure p_S (bar)",
                           "valve flow (l/min)")):
        a.set_ylabel(lab)
        a.grid(True, alpha=0.3)
        a.legend(fontsize=7, ncol=2)
    ax[-1].set_xlabel("time (ms)")
    ax[0].set_title(title)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("command", choices=["stage", "export", "run", "compare", "start-values", "_engine"])
    ap.add_argument("--write", action="store_true", help="start-values: write them into the .ssv files")
    ap.add_argument("rest", nargs="*", help=argparse.SUPPRESS)
    ap.add_argument("--system", default="servo_position")
    ap.add_argument("--engine", default="fmpy")
    ap.add_argument("--engines", default=",".join(ENGINES))
    ap.add_argument("--stop", type=float)
    ap.add_argument("--step", type=float, default=1e-4)
    ap.add_argument("--out", type=Path)
    a = ap.parse_args(argv)
    if a.command == "_engine":
        engine, staged, stop, h, out = a.rest
        fn = {"libcosim": _engine_libcosim, "ecos": _engine_ecos, "container": _engine_container}[engine]
        Path(out).write_text(json.dumps(fn(Path(staged), float(stop), float(h))))
        return 0
    try:
        s = read_system(a.system)
        stop = a.stop or s.stop
        if a.command == "start-values":
            values = consistent_start_values(s)
            for (c, n), v in values.items():
                print(f"{c}.{n} = {v!r}")
            if a.write:
                for p in write_start_values(read_system(a.system), values):
                    print(f"wrote {p}")
            return 0
        if a.command == "export":
            for p in export(s, a.step):
                print(f"wrote {p}")
            return 0
        staged = stage(s, a.step, container=a.command != "run" or a.engine == "container")
        if a.command == "stage":
            print(f"staged {staged}")
            return 0
        if a.command == "run":
            r = run(a.engine, s, staged, stop, a.step)
            out = a.out or ROOT / "out" / f"{s.name}_{a.engine}.csv"
            r.write_csv(out)
            print(f"{a.engine}: {len(r.time)} samples to t = {r.time[-1]:.6g} s -> {out}")
            return 0
        out = a.out or ROOT / "out"
        ref = run("monolith", s, staged, stop, a.step)
        runs = [ref]
        summary = {}
        for e in a.engines.split(","):
            r = run(e, s, staged, stop, a.step)
            runs.append(r)
            summary[e] = {k: deviation(r, ref, k) for k in COMPARED}
            print(f"{e:>9}: " + ", ".join(f"{k} {v * 100:.3f} %" for k, v in summary[e].items()) + " of the monolith's scale")
        for r in runs:
            r.write_csv(out / f"{s.name}_{r.engine}.csv")
        (out / f"{s.name}_agreement.json").write_text(json.dumps(summary, indent=1))
        plot(runs, out / f"{s.name}.png", f"{s.name}: {', '.join(r.engine for r in runs)} (step {a.step:g} s)")
        print(f"wrote {out / (s.name + '.png')}, {out / (s.name + '_agreement.json')}")
        return 0
    except SystemError_ as e:
        print(f"systems.py: {e}", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
