"""The shipped TLM system examples/systems/servo_position_tlm: the position servo of
test_systems.py with the valve's ports A, B and S joined to the cylinder and the supply by
TLM lines carried by the system files themselves (each end's wave output w_X into the
other end's wave input c_X; copied once per communication step h, a lossless line of delay
h), in the four engines (fmpy with tools/systems.py's master, libcosim, ecos, the
fmucontainer), against the monolith with each line's volume beta h / Zc lumped into the
chamber at its end (crates/hydraulic-system). Also: the lumping itself against a plain
system whose chambers were enlarged by hand, the consistent initial point (each connected
input's start value is its source's output after initialization), and, in a variant with
a nearly empty chamber where the lines' oil matters, that the TLM run sees it.

Tolerance: 1 % of the monolith's scale, as the plain system's (the container: see its
test; it starts the lines' loop at zero). A lossless line of delay h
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


@pytest.mark.parametrize("engine", ("fmpy", "libcosim", "ecos"))
def test_each_jacobi_engine_agrees_with_the_lumped_monolith_within_1_percent(engine, runs):
    r, ref = runs[engine], runs["monolith"]
    assert r.time[-1] == pytest.approx(STOP, abs=1e-9), f"{engine} stopped at {r.time[-1]}"
    assert len(r.time) >= STOP / H, f"{engine}: {len(r.time)} samples"
    for key in systems.COMPARED:
        d = systems.deviation(r, ref, key)
        assert d < TOL, f"{engine}: {key} deviates by {d * 100:.3f} % of the monolith's scale"
    # The comparison can fail: a 2 % error in one chamber pressure is seen.
    shifted = systems.Run(ref.engine, ref.time, {k: v * (1.02 if k == "cylinder.p_B" else 1.0) for k, v in ref.values.items()})
    assert systems.deviation(r, shifted, "cylinder.p_B") > TOL


def test_the_container_runs_the_lines_but_starts_their_loop_at_zero(runs):
    """The fmucontainer initializes a loop of links (every TLM line is one) by cutting it
    before its first FMU, which it initializes with its linked inputs at 0, not at their
    start values (fmu_manipulation_toolbox.container.builder.initialization_order): the
    valve starts its pilot stage on c_S = 0 and the supply, fed that valve's wave, in the
    steady state behind c_S ~ 0 (Zc_S times the pump's flow, 65 bar). That start transient
    is what separates it from the others; the piston position still agrees within 1 % and
    the pressures within 6 % (measured 3.7 % and 4.9 %), and after 20 ms within 3 % (2.5 %)."""
    r, ref = runs["container"], runs["monolith"]
    assert r.time[-1] == pytest.approx(STOP, abs=1e-9)
    assert r["supply.p_S"][0] < 70e5 < 200e5 < ref["supply.p_S"][0], "the container's start (see the docstring)"
    assert systems.deviation(r, ref, "cylinder.x_p") < TOL
    for key in ("cylinder.p_A", "cylinder.p_B"):
        assert systems.deviation(r, ref, key) < 0.06, key
        late = r.time >= 0.02
        late_run = systems.Run(r.engine, r.time[late], {k: v[late] for k, v in r.values.items()})
        assert systems.deviation(late_run, ref, key) < 0.03, key


def test_where_the_lines_oil_matters_the_tlm_run_sees_it(system, staged, tmp_path):
    """In the shipped system the chambers hold 146 and 114 cm3, so the lines' 6 cm3 move the
    pressures by less than the coupling error (0.4 %): it cannot tell whether the line is
    its lumped volume. With the piston 1 mm from its A stop and a 1 cm3 dead volume
    (chamber A 2.3 cm3, a plain coupling's unstable case) it can: the TLM run stays stable
    with no warning and its p_A is within 2 % of the monolith with the lines' oil lumped
    (measured 1.2 %), at least 1.5 times closer than to the monolith without it (2.5 %)."""
    d = tmp_path / "stiff"
    shutil.copytree(system.dir, d)
    cyl = d / "parameters" / "cylinder.ssv"
    cyl.write_text(cyl.read_text().replace(
        '<ssv:Parameter name="x_0"><ssv:Real value="0.1"/>',
        '<ssv:Parameter name="x_0"><ssv:Real value="0.001"/></ssv:Parameter>\n'
        '    <ssv:Parameter name="V_A0"><ssv:Real value="1e-06"/>'))
    ctl = d / "parameters" / "controller.ssv"
    ctl.write_text(ctl.read_text().replace('name="x_ref0"><ssv:Real value="0.1"', 'name="x_ref0"><ssv:Real value="0.001"')
                   .replace('name="x_p"><ssv:Real value="0.1"', 'name="x_p"><ssv:Real value="0.001"'))
    s = systems.read_system(d)
    assert s.components["cylinder"].values["V_A0"] == ("Real", 1e-6)
    systems.write_start_values(systems.read_system(d), systems.consistent_start_values(s))
    s = systems.read_system(d)
    st = systems.stage(s, H, tmp_path / "staged", container=False)
    ref = systems.run("monolith", s, st, STOP, H)
    fm = systems.run("fmpy", s, st, STOP, H)
    bare = monolith(plain_twin(s, float(ref["valve.q_S"][0]), volumes=False), tmp_path / "bare.json")
    assert [m for m in fm.log if m[1] != 0] == []
    with_v, without = systems.deviation(fm, ref, "cylinder.p_A"), systems.deviation(fm, bare, "cylinder.p_A")
    assert with_v < 0.02 and 1.5 * with_v < without, (with_v, without)


def test_the_jacobi_engines_agree_with_each_other(runs):
    base = runs["fmpy"]
    for e in ("libcosim", "ecos"):
        assert systems.deviation(runs[e], base, "cylinder.x_p") < 1e-9, e


def test_no_fmu_warns_or_discards_in_the_tlm_system(runs):
    bad = [(i, s, m) for i, s, m in runs["fmpy"].log if s != 0]
    assert bad == [], bad[:5]
