"""The shipped TLM system examples/systems/servo_position_tlm: the position servo of
test_systems.py with the valve's ports A, B and S joined to the cylinder and the supply by
TLM lines carried by the system files themselves (each end's wave output w_X into the
other end's wave input c_X; copied once per communication step h, a lossless line of delay
h), in the four engines (fmpy with tools/systems.py's master, libcosim, ecos, the
fmucontainer), against the monolith with each line's volume beta h / Zc lumped into the
chamber at its end (crates/hydraulic-system). Also: the lumping itself against a plain
system whose chambers were enlarged by hand, the consistent initial point (each connected
input's start value is its source's output after initialization), and that the lines'
volume matters (without it the monolith is farther from the TLM runs than the tolerance).

Tolerance: 1 % of the monolith's scale, as the plain system's. A lossless line of delay h
is the lumped volume C = h / Zc only below its own frequencies (1 / (2 h) = 5 kHz, far
above the servo's 100 Hz band); what the lumped monolith leaves out is the line's
inertance Zc h and the explicit coupling's first-order error, both of order h.
"""
import json
import re
import shutil
import subprocess

import numpy as np
import pytest

import systems

ROOT = systems.ROOT
H = 1e-4
STOP = 0.06
TOL = 0.01
NAME = "servo_position_tlm"


@pytest.fixture(scope="module")
def system():
    return systems.read_system(NAME)


@pytest.fixture(scope="module")
def staged(system, fmu, cylinder_fmu, tmp_path_factory):
    return systems.stage(system, H, tmp_path_factory.mktemp(NAME))


@pytest.fixture(scope="module")
def runs(system, staged):
    out = {"monolith": systems.run("monolith", system, staged, STOP, H)}
    for e in systems.ENGINES:
        out[e] = systems.run(e, system, staged, STOP, H)
    return out


def values(system, comp):
    return {n: v for n, (_, v) in system.components[comp].values.items()}


def test_the_structure_validates_and_every_hydraulic_port_pair_is_a_tlm_line(system, staged):
    from fmpy.ssp.ssd import read_ssd, read_ssv

    ssd = read_ssd(str(staged / f"{NAME}.ssp"), validate=True)
    assert {c.name for c in ssd.system.elements} == {"valve", "cylinder", "supply", "controller"}
    for f in (staged / "parameters").glob("*.ssv"):
        assert read_ssv(str(f), validate=True).name == NAME, f
    lines = {(a, av, b, bv) for a, av, b, bv in system.connections}
    for x, other in (("A", "cylinder"), ("B", "cylinder"), ("S", "supply")):
        assert ("valve", f"w_{x}", other, f"c_{x}") in lines and (other, f"w_{x}", "valve", f"c_{x}") in lines
        # One line, one impedance: the same Zc at both ends.
        assert values(system, "valve")[f"Zc_{x}"] == values(system, other)[f"Zc_{x}"]
    assert not any(v in ("q_A", "q_B", "p_A", "p_B", "q_S", "p_S") for _, _, _, v in system.connections), \
        "no plain pressure/flow coupling left"
    assert values(system, "valve")["port_mode"] == 2
    assert values(system, "cylinder")["port_mode"] == values(system, "supply")["port_mode"] == 1


def test_the_shipped_osp_and_container_files_are_generated_from_the_ssd(system):
    d = system.dir
    assert (d / "OspSystemStructure.xml").read_text() == systems.osp_xml(system, H), \
        f"OspSystemStructure.xml is stale: run `python tools/systems.py export --system {NAME}`"
    assert json.loads((d / "container.json").read_text()) == systems.container_json(system, H), \
        f"container.json is stale: run `python tools/systems.py export --system {NAME}`"


def test_the_start_values_are_the_systems_consistent_initial_point(system, staged):
    y = systems.initial_outputs(system, staged / "resources")
    for a, av, b, bv in system.connections:
        start, actual = values(system, b)[bv], y[(a, av)]
        assert abs(start - actual) <= 1e-9 * max(abs(actual), 1e-4), f"{b}.{bv} = {start}, {a}.{av}(0) = {actual}"


def lumped_volumes(system):
    """The lines' oil, beta h / Zc, with the beta of the chamber at each line's end."""
    cyl, sup = values(system, "cylinder"), values(system, "supply")
    beta_c = cyl.get("beta", 1.2e9)
    beta_s = sup.get("beta", 1.2e9)
    return (beta_c * H / cyl["Zc_A"], beta_c * H / cyl["Zc_B"], beta_s * H / sup["Zc_S"])


def test_the_lines_hold_the_oil_of_a_short_hose():
    # Zc = sqrt(beta rho) / A (oil 850 kg/m3 at 1.2e9 Pa), delay h = L / a with
    # a = sqrt(beta / rho): a hose of L = a h = 12 cm, whose oil A L is beta h / Zc.
    s = systems.read_system(NAME)
    beta, rho, a = 1.2e9, 850.0, (1.2e9 / 850.0) ** 0.5
    for bore, zc, v in ((8e-3, values(s, "cylinder")["Zc_A"], lumped_volumes(s)[0]),
                        (10e-3, values(s, "supply")["Zc_S"], lumped_volumes(s)[2])):
        area = np.pi * bore ** 2 / 4
        assert zc == pytest.approx((beta * rho) ** 0.5 / area, rel=0.02)
        assert v == pytest.approx(area * a * H, rel=0.02)
    assert lumped_volumes(s)[0] == pytest.approx(6e-6) and lumped_volumes(s)[2] == pytest.approx(9.23e-6, rel=1e-3)


def monolith(spec: dict, path):
    path.write_text(json.dumps(spec))
    out = path.with_suffix(".csv")
    p = subprocess.run([str(systems.REFERENCE), str(path), str(out)], capture_output=True, text=True, timeout=900)
    assert p.returncode == 0, p.stderr
    d = np.genfromtxt(out, delimiter=",", names=True)
    return systems.Run("monolith", d["time"], {k: d[c] for k, c in systems.MONOLITH_COLUMN.items()})


def start_value(fmu_file: str, name: str) -> float:
    from fmpy import read_model_description

    md = read_model_description(str(systems.FMU_DIR / fmu_file))
    return float(next(v.start for v in md.modelVariables if v.name == name))


def plain_twin(system, q_S0: float, volumes=True) -> dict:
    """The monolith's description of the same system without any TLM line: the TLM inputs
    dropped, every port mode 0, the valve's supply and tank pressures at rest at c_S and
    c_T (where its TLM ports start it), the supply drawing `q_S0` at the start, and (if
    `volumes`) the lines' oil added to the chambers by hand."""
    spec = systems.monolith_spec(system, STOP, H, step=H)
    comps = spec["components"]
    v, c, s = comps["valve"], comps["cylinder"], comps["supply"]
    v_a, v_b, v_s = lumped_volumes(system) if volumes else (0.0, 0.0, 0.0)
    c["V_A0"] = c.get("V_A0", start_value("cylinder.fmu", "V_A0")) + v_a
    c["V_B0"] = c.get("V_B0", start_value("cylinder.fmu", "V_B0")) + v_b
    s["V_S0"] = s.get("V_S0", start_value("supply.fmu", "V_S0")) + v_s
    v["p_T"], v["p_S"] = v["c_T"], v["c_S"]
    s["q_S"] = q_S0
    for comp in (v, c, s):
        comp["port_mode"] = 0
        for k in [k for k in comp if re.fullmatch(r"(c|Zc)_[ABST]", k)]:
            del comp[k]
    spec["connections"] = [list(k) for k in systems.read_system("servo_position").connections]
    return spec


def test_the_monolith_lumps_each_line_as_the_chambers_enlarged_by_beta_h_over_zc(system, runs, tmp_path):
    """The lumping in crates/hydraulic-system against a description with no TLM line at
    all, its chambers enlarged by the volumes this test computes: the same run to the
    solver's tolerance. Without the volumes the run differs (the lumping is not a no-op)."""
    ref = runs["monolith"]
    q0 = float(ref["valve.q_S"][0])
    twin = monolith(plain_twin(system, q0), tmp_path / "twin.json")
    for key in systems.COMPARED:
        assert systems.deviation(twin, ref, key) < 1e-6, key
    bare = monolith(plain_twin(system, q0, volumes=False), tmp_path / "bare.json")
    assert systems.deviation(bare, ref, "cylinder.p_A") > 1e-3


def test_each_engine_agrees_with_the_lumped_monolith_within_1_percent(runs):
    ref = runs["monolith"]
    for engine in systems.ENGINES:
        r = runs[engine]
        assert r.time[-1] == pytest.approx(STOP, abs=1e-9), f"{engine} stopped at {r.time[-1]}"
        for key in systems.COMPARED:
            d = systems.deviation(r, ref, key)
            assert d < TOL, f"{engine}: {key} deviates by {d * 100:.3f} % of the monolith's scale"


def test_the_engines_agree_with_each_other(runs):
    base = runs["fmpy"]
    for e in ("libcosim", "ecos", "container"):
        for key in systems.COMPARED:
            assert systems.deviation(runs[e], base, key) < TOL, (e, key)
    for e in ("libcosim", "ecos"):
        assert systems.deviation(runs[e], base, "cylinder.x_p") < 1e-9, e


def test_no_fmu_warns_or_discards_in_the_tlm_system(runs):
    bad = [(i, s, m) for i, s, m in runs["fmpy"].log if s != 0]
    assert bad == [], bad[:5]
