"""Run the FMU in another co-simulation engine, in its own process (libcosim and ecos
abort the whole process on a bad FMU, which must fail a test, not kill pytest).

    python importer_run.py {libcosim|ecos} FMU SPEC.json OUT.json

SPEC: {"step": h, "steps": n, "outputs": [names],
       "instances": [{"name": ..., "start": {var: value}}, ...]}
All instances load the same FMU into one simulation (so they share one copy of the
library). OUT: {"instances": {name: {"time": [...], var: [...]}}}, sampled after every
communication step.
"""
import json
import sys

from fmpy import read_model_description


def run_libcosim(fmu, spec, md):
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimObserver import CosimObserver
    from libcosimpy.CosimSlave import CosimLocalSlave

    vr = {v.name: v.valueReference for v in md.modelVariables}
    types = {v.name: v.type for v in md.modelVariables}
    h_ns = int(round(spec["step"] * 1e9))
    ex = CosimExecution.from_step_size(step_size=h_ns)
    observer = CosimObserver.create_last_value()
    ex.add_observer(observer=observer)
    index = {}
    slaves = []  # keep the Python objects alive as long as the execution
    for inst in spec["instances"]:
        s = CosimLocalSlave(fmu_path=fmu, instance_name=inst["name"])
        slaves.append(s)
        index[inst["name"]] = ex.add_local_slave(local_slave=s)
        if index[inst["name"]] < 0:
            raise RuntimeError(f"libcosim could not add instance {inst['name']}")
        for k, v in inst["start"].items():
            ok = (ex.integer_initial_value(index[inst["name"]], vr[k], int(v)) if types[k] == "Integer"
                  else ex.real_initial_value(index[inst["name"]], vr[k], float(v)))
            if not ok:
                raise RuntimeError(f"libcosim refused the initial value {k} = {v} of {inst['name']}")
    out = {n: {"time": [], **{o: [] for o in spec["outputs"]}} for n in index}
    vrs = [vr[o] for o in spec["outputs"]]
    for k in range(spec["steps"]):
        if not ex.step():
            raise RuntimeError(f"libcosim step {k} failed: {ex.status()}")
        t = ex.status().current_time * 1e-9
        for name, i in index.items():
            values = observer.last_real_values(slave_index=i, variable_references=vrs)
            out[name]["time"].append(t)
            for o, v in zip(spec["outputs"], values):
                out[name][o].append(v)
    return out


def run_ecos(fmu, spec, md):
    from ecospy import EcosSimulation, EcosSimulationStructure

    ss = EcosSimulationStructure()
    params = {}
    for inst in spec["instances"]:
        ss.add_model(inst["name"], fmu)
        for k, v in inst["start"].items():
            params[f"{inst['name']}::{k}"] = v
    ss.add_parameter_set("start", params)
    sim = EcosSimulation(structure=ss, step_size=spec["step"])
    if not sim.init(parameter_set="start"):
        raise RuntimeError("ecos could not initialise the simulation")
    out = {i["name"]: {"time": [], **{o: [] for o in spec["outputs"]}} for i in spec["instances"]}
    for _ in range(spec["steps"]):
        t = sim.step(1)
        for name in out:
            out[name]["time"].append(t)
            for o in spec["outputs"]:
                out[name][o].append(sim.get_real(f"{name}::{o}"))
    sim.terminate()
    return out


def main():
    tool, fmu, spec_path, out_path = sys.argv[1:5]
    spec = json.load(open(spec_path))
    md = read_model_description(fmu)
    run = {"libcosim": run_libcosim, "ecos": run_ecos}[tool]
    out = run(fmu, spec, md)
    json.dump({"instances": out}, open(out_path, "w"))


if __name__ == "__main__":
    main()
