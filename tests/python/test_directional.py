"""fmi2GetDirectionalDerivative of the valve, cylinder and supply FMUs through fmpy (the importer most
users script): the outputs' partial derivatives with respect to the inputs at the current
communication point, the state held, against central differences through fmpy's setReal /
getReal at a state reached by stepping, and the declared ModelStructure/Outputs
dependencies (what fmpy reads) covering every non-zero entry."""
import shutil
from pathlib import Path

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

H = 1e-4
ROOT = Path(__file__).resolve().parents[2]


def _slave(path, start_values):
    md = read_model_description(path)
    assert md.coSimulation.providesDirectionalDerivative
    unzipped = extract(path)
    s = FMU2Slave(guid=md.guid, unzipDirectory=unzipped,
                  modelIdentifier=md.coSimulation.modelIdentifier, instanceName="dd")
    s.instantiate()
    s.setupExperiment(startTime=0.0)
    s.enterInitializationMode()
    by_name = {v.name: v for v in md.modelVariables}
    for name, value in start_values.items():
        v = by_name[name]
        (s.setInteger if v.type == "Integer" else s.setReal)([v.valueReference], [value])
    s.exitInitializationMode()
    return md, s, unzipped


def _check(path, start_values, steps_inputs):
    md, s, unzipped = _slave(path, start_values)
    try:
        by_name = {v.name: v for v in md.modelVariables}
        for name, value in steps_inputs.items():
            s.setReal([by_name[name].valueReference], [value])
        for k in range(10):
            s.doStep(currentCommunicationPoint=k * H, communicationStepSize=H)
        ins = [v for v in md.modelVariables if v.causality == "input" and v.type == "Real"]
        outs = [v for v in md.modelVariables if v.causality == "output" and v.type == "Real"]
        out_vrs = [v.valueReference for v in outs]
        declared = {u.variable.name: {d.name for d in (u.dependencies or [])}
                    for u in md.outputs}
        nonzero = 0
        for v in ins:
            d = np.array(s.getDirectionalDerivative(out_vrs, [v.valueReference], [1.0]))
            x0 = s.getReal([v.valueReference])[0]
            h = 1e-6 * max(abs(x0), 1e-3)
            s.setReal([v.valueReference], [x0 + h])
            yp = np.array(s.getReal(out_vrs))
            s.setReal([v.valueReference], [x0 - h])
            ym = np.array(s.getReal(out_vrs))
            s.setReal([v.valueReference], [x0])
            fd = (yp - ym) / (2 * h)
            scale = np.maximum(np.abs(d), np.abs(fd)).max() + 1e-300
            for o, a, b in zip(outs, d, fd):
                assert abs(a - b) <= 1e-5 * scale, f"d{o.name}/d{v.name}: {a:.6e} vs differences {b:.6e}"
                if a != 0.0:
                    nonzero += 1
                    assert v.name in declared[o.name], f"d{o.name}/d{v.name} = {a:.3e} undeclared"
        assert nonzero > 0
    finally:
        s.terminate()
        s.freeInstance()
        shutil.rmtree(unzipped, ignore_errors=True)


def test_valve_directional_derivatives_in_every_port_mode(fmu):
    pressures = dict(p_S=210e5, p_T=2e5, p_A=90e5, p_B=120e5, c_A=95e5, c_B=110e5,
                     Zc_A=3e10, Zc_B=5e10, c_S=200e5, Zc_S=1e10, c_T=3e5, Zc_T=1e10)
    for mode in (0, 1, 2):
        _check(fmu, dict(port_mode=mode, **pressures), dict(u_cmd=3.0))


def test_cylinder_directional_derivatives_in_both_port_modes(cylinder_fmu):
    for mode in (0, 1):
        _check(cylinder_fmu, dict(port_mode=mode),
               dict(q_A=1e-5, q_B=-5e-6, c_A=60e5, Zc_A=2e10, c_B=50e5, Zc_B=3e10, F_L=200.0))


def test_supply_directional_derivatives_in_both_port_modes():
    path = str(ROOT / "target" / "fmu" / "supply.fmu")
    for mode in (0, 1):
        _check(path, dict(port_mode=mode, c_S=180e5, Zc_S=1.3e10), dict(q_S=2e-4))
