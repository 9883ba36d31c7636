"""The shipped system examples/systems/servo_position (valve + cylinder + supply + position
controller) in the four engines installed here, fmpy (tools/systems.py's master), libcosim
(OspSystemStructure.xml), ecos (the .ssp archive) and the fmu-manipulation-toolbox
container, against each other and against the monolithic reference (the same models as one
ODE in one stiff solver, crates/hydraulic-system): within 1 % on the piston position and
the chamber pressures. A short horizon (60 ms: the step response's saturated stroke and
most of its settling) keeps CI lean; `python tools/systems.py compare` runs the whole
0.2 s. Also: the structure files validate against the SSP 1.0 schema (fmpy's copy), the
shipped OSP and container files are the ones generated from the .ssd, the start values are
the system's consistent initial point, and a parameter set in the form `servovalve
diagnose` writes can be bound to the valve."""
import json
import re
import shutil

import numpy as np
import pytest

import systems

ROOT = systems.ROOT
H = 1e-4
STOP = 0.06
TOL = 0.01  # the 1 %


@pytest.fixture(scope="module")
def system():
    return systems.read_system("servo_position")


@pytest.fixture(scope="module")
def staged(system, fmu, cylinder_fmu, tmp_path_factory):
    return systems.stage(system, H, tmp_path_factory.mktemp("servo_position"))


@pytest.fixture(scope="module")
def runs(system, staged):
    out = {"monolith": systems.run("monolith", system, staged, STOP, H)}
    for e in systems.ENGINES:
        out[e] = systems.run(e, system, staged, STOP, H)
    return out


def test_the_structure_and_parameter_sets_validate_against_the_ssp_schema(staged):
    from fmpy.ssp.ssd import read_ssd, read_ssv

    ssd = read_ssd(str(staged / "servo_position.ssp"), validate=True)
    assert {c.name for c in ssd.system.elements} == {"valve", "cylinder", "supply", "controller"}
    for f in (staged / "parameters").glob("*.ssv"):
        assert read_ssv(str(f), validate=True).name == "servo_position", f


def test_the_shipped_osp_and_container_files_are_generated_from_the_ssd(system):
    d = system.dir
    assert (d / "OspSystemStructure.xml").read_text() == systems.osp_xml(system, H), \
        "OspSystemStructure.xml is stale: run `python tools/systems.py export`"
    assert json.loads((d / "container.json").read_text()) == systems.container_json(system, H), \
        "container.json is stale: run `python tools/systems.py export`"


def test_the_start_values_are_the_systems_consistent_initial_point(system, runs):
    m = runs["monolith"]
    v = {c: {n: val for n, (_, val) in comp.values.items()} for c, comp in system.components.items()}
    # Each connected input starts at the value its source output has at t = 0.
    pairs = [(("supply", "q_S"), "valve.q_S"), (("valve", "p_S"), "supply.p_S"),
             (("cylinder", "q_A"), "valve.q_A"), (("cylinder", "q_B"), "valve.q_B"),
             (("valve", "p_A"), "cylinder.p_A"), (("valve", "p_B"), "cylinder.p_B"),
             (("valve", "u_cmd"), "controller.u_cmd")]
    for (comp, name), out in pairs:
        start, actual = v[comp][name], m[out][0]
        assert abs(start - actual) <= 1e-6 * max(abs(actual), 1e-4), f"{comp}.{name} = {start}, {out}(0) = {actual}"
    # And the initial point is at rest: the reference starts at the piston position.
    assert v["controller"]["x_p"] == v["cylinder"]["x_0"] == v["controller"]["x_ref0"]


def test_the_monolith_follows_the_reference_and_the_supply_sags_under_the_draw(runs):
    m = runs["monolith"]
    x = m["cylinder.x_p"]
    assert x[0] == pytest.approx(0.1) and 0.115 < x[-1] < 0.1205, x[-1]
    assert np.all(np.diff(x) > -1e-6), "the 20 mm step is followed without backing off"
    # The valve wide open draws more than the pump's 30 l/min: the supply pressure falls
    # (the relief valve closes), so p_S is not the ideal constant.
    assert m["valve.q_S"].max() * 6e4 > 30.0
    assert m["supply.p_S"].min() < 180e5 < m["supply.p_S"][0]


@pytest.mark.parametrize("engine", systems.ENGINES)
def test_each_engine_agrees_with_the_monolith_within_1_percent(engine, runs):
    r, ref = runs[engine], runs["monolith"]
    assert r.time[-1] == pytest.approx(STOP, abs=1e-9), f"{engine} stopped at {r.time[-1]}"
    assert len(r.time) >= STOP / H, f"{engine}: {len(r.time)} samples"
    for key in systems.COMPARED:
        d = systems.deviation(r, ref, key)
        assert d < TOL, f"{engine}: {key} deviates by {d * 100:.3f} % of the monolith's scale"
    # The comparison can fail: a 1 % error in the load force moves the pressures by more.
    shifted = systems.Run(ref.engine, ref.time, {k: v * (1.02 if k == "cylinder.p_B" else 1.0) for k, v in ref.values.items()})
    assert systems.deviation(r, shifted, "cylinder.p_B") > TOL


def test_the_engines_agree_with_each_other(runs):
    base = runs["fmpy"]
    for e in ("libcosim", "ecos", "container"):
        for key in systems.COMPARED:
            d = systems.deviation(runs[e], base, key)
            assert d < TOL, f"{e} vs fmpy: {key} {d * 100:.3f} %"
    # libcosim and ecos run the same Jacobi scheme as the fmpy master on the same binaries.
    for e in ("libcosim", "ecos"):
        assert systems.deviation(runs[e], base, "cylinder.x_p") < 1e-9, e


def test_no_fmu_warns_or_discards_in_the_shipped_system(runs):
    bad = [(i, s, m) for i, s, m in runs["fmpy"].log if s != 0]
    assert bad == [], bad[:5]


def test_a_parameter_set_in_the_form_servovalve_diagnose_writes_can_be_bound_to_the_valve(system, staged, tmp_path):
    """The diagnosis writes the fitted extension as an SSP parameter set
    (crates/servovalve-ident/src/diagnose/output.rs); bound after valve.ssv it turns
    the valve in the system into the extended model. The set here has that writer's form
    (checked against its source), with an eddy-current lag that changes the response."""
    src = (ROOT / "crates" / "servovalve-ident" / "src" / "diagnose" / "output.rs").read_text()
    assert 'version=\\"1.0\\" name=\\"{}\\">\\n  <ssv:Parameters>' in src and '<ssv:Real value=\\"{v:e}\\"/>' in src, \
        "the diagnosis' .ssv writer changed: update this test's copy of its form"
    d = tmp_path / "servo_position"
    shutil.copytree(system.dir, d)
    (d / "parameters" / "fitted.ssv").write_text(
        '<?xml version="1.0" encoding="UTF-8"?>\n'
        '<ssv:ParameterSet xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues" version="1.0" '
        'name="servovalve extended: eddy">\n  <ssv:Parameters>\n'
        '    <ssv:Parameter name="tau_m"><ssv:Real value="1e-3"/></ssv:Parameter>\n'
        '  </ssv:Parameters>\n</ssv:ParameterSet>\n')
    ssd = d / "SystemStructure.ssd"
    ssd.write_text(re.sub(r'(<ssd:ParameterBinding source="parameters/valve.ssv"/>)',
                          r'\1\n          <ssd:ParameterBinding source="parameters/fitted.ssv"/>', ssd.read_text()))
    extended = systems.read_system(d)
    assert extended.components["valve"].values["tau_m"] == ("Real", 1e-3)
    st = systems.stage(extended, H, tmp_path / "staged", container=False)
    stop = 0.03
    fm = systems.run("fmpy", extended, st, stop, H)
    mono = systems.run("monolith", extended, st, stop, H)
    base = systems.run("monolith", system, staged, stop, H)
    for key in systems.COMPARED:
        assert systems.deviation(fm, mono, key) < TOL, key
    # The lag took effect: the extended valve responds later than the base one.
    assert systems.deviation(mono, base, "cylinder.p_A") > 0.02
