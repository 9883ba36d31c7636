"""Display units (issue 19 item 7): in every .fmu, each volume, flow, pressure, current,
line impedance and conductance carries the display unit a fluid-power engineer reads
(cm3, l/min, bar, mA, bar/(l/min), (l/min)/bar), and every display unit's factor is the
conversion worked out here from the definitions (1 bar = 1e5 Pa, 1 l = 1e-3 m3, 1 min =
60 s, 1 mA = 1e-3 A), read through fmpy's own parser (not the project's)."""
import pytest
from fmpy import read_model_description

import fmu_run

# The controller has none of these units (positions, volts); the FMI 3.0 builds carry the
# FMI 2.0 XML's units (crates/fmi3/src/md.rs).
FMUS = ["servovalve", "cylinder", "supply", "servovalve-fmi3", "cylinder-fmi3", "supply-fmi3"]
BAR, LITRE, MINUTE = 1e5, 1e-3, 60.0
# SI unit -> the display unit it must show, and the factor: display = factor * SI.
EXPECTED = {
    "Pa": ("bar", 1 / BAR),
    "m3": ("cm3", 1e6),
    "m3/s": ("l/min", MINUTE / LITRE),
    "A": ("mA", 1e3),
    "Pa.s/m3": ("bar/(l/min)", (1 / BAR) / (MINUTE / LITRE)),
    "m3/(s.Pa)": ("(l/min)/bar", (MINUTE / LITRE) / (1 / BAR)),
}
# Further display units a unit may offer, with their factors.
ALSO = {("m3", "l"): 1 / LITRE, ("m", "mm"): 1e3, ("1", "%"): 100.0, ("rad", "deg"): 57.29577951308232,
        ("K", "degC"): 1.0}
# Display offsets (FMI: display = factor * SI + offset): only degC of K, 0 C = 273.15 K.
OFFSETS = {("K", "degC"): -273.15}


def fmu_path(name):
    path = fmu_run.ROOT / "target" / "fmu" / f"{name}.fmu"
    if not path.is_file():
        pytest.fail(f"{path} is missing: build it with `bash tools/build.sh`")
    return str(path)


@pytest.mark.parametrize("name", FMUS)
def test_every_volume_flow_pressure_current_and_impedance_shows_its_engineering_unit(name):
    md = read_model_description(fmu_path(name), validate=True)
    units = {u.name: u for u in md.unitDefinitions}
    checked = 0
    for v in md.modelVariables:
        if v.type not in ("Real", "Float64") or v.unit not in EXPECTED:
            continue
        want, _ = EXPECTED[v.unit]
        assert v.displayUnit == want, f"{name}: {v.name} [{v.unit}] shows {v.displayUnit!r}, not {want}"
        checked += 1
    assert checked > 0, f"{name}: no variable with a unit to display"
    for u in units.values():
        for d in u.displayUnits:
            if (u.name, d.name) in ALSO:
                factor = ALSO[(u.name, d.name)]
            else:
                assert u.name in EXPECTED and EXPECTED[u.name][0] == d.name, f"{name}: unexpected {u.name} -> {d.name}"
                factor = EXPECTED[u.name][1]
            assert d.factor == pytest.approx(factor, rel=1e-15), f"{name}: {d.name} factor {d.factor}, not {factor}"
            assert d.offset == OFFSETS.get((u.name, d.name), 0.0), f"{name}: {d.name} offset {d.offset}"
