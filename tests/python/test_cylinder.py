"""The cylinder FMU as a file (fmpy validation, fmutool -check, the archive, its
cross-check result reproduced by fmpy), and coupled to the servovalve FMU by a master that
only passes variables at 1e-4 s (tools/cosim.py): with 1 cm3 left in chamber A the plain
pressure/flow coupling goes unstable and the cylinder says so with warnings; TLM ports on
both FMUs stay stable and agree with the same system (the lines' volume lumped into the
chambers) coupled plainly where that is stable."""
import re
import subprocess
import sys
import zipfile
from pathlib import Path

import numpy as np
from fmpy import read_model_description, simulate_fmu
from fmpy.util import read_csv
from fmpy.validation import validate_fmu

import cosim
from conftest import assert_close
from test_package import glibc_versions

ROOT = Path(__file__).resolve().parents[2]
# The glibc 2.17 build, stripped by tools/build.sh.
PORTABLE = ROOT / "target" / "ship" / "libcylinder_fmu.so"
BAR = 1e5
H = 1e-4
# Piston on its A-side stop, 1 cm3 left in chamber A, a 10 kN load; the valve opens fully.
SMALL_CHAMBER = dict(V_A0=1e-6, x_0=0.0, p_A0=106e5, F_L=1e4)


def test_fmpy_validation_reports_no_problem(cylinder_fmu):
    problems = validate_fmu(cylinder_fmu)
    assert problems == [], "\n".join(problems)


def test_fmutool_check_passes(cylinder_fmu):
    tool = Path(sys.executable).with_name("fmutool")
    assert tool.is_file(), f"{tool} missing: run tools/setup.sh"
    p = subprocess.run([str(tool), "-input", cylinder_fmu, "-check"], capture_output=True, text=True, timeout=300)
    log = p.stdout + p.stderr
    assert p.returncode == 0, log
    assert "compliant with FMI-2.0" in log, log
    assert not re.search(r"\bERROR\b", log), log


def test_archive_holds_the_xml_verbatim_the_binary_and_the_documentation(cylinder_fmu):
    with zipfile.ZipFile(cylinder_fmu) as z:
        names = set(z.namelist())
        xml = ROOT / "crates" / "cylinder" / "modelDescription" / "modelDescription.xml"
        assert z.read("modelDescription.xml") == xml.read_bytes()
        assert z.read("binaries/linux64/cylinder.so") == PORTABLE.read_bytes(), \
            "the packaged binary is not the one tools/build.sh made for glibc 2.17"
        html = z.read("documentation/index.html").decode()
        for d in ("cylinder_in.csv", "cylinder_ref.csv", "cylinder_ref.opt"):
            assert f"documentation/crosscheck/{d}" in names
    md = read_model_description(cylinder_fmu)
    assert md.coSimulation.modelIdentifier == "cylinder"
    assert md.guid != read_model_description(str(ROOT / "target" / "fmu" / "servovalve.fmu")).guid
    for v in md.modelVariables:
        assert f"<code>{v.name}</code>" in html, f"{v.name} is not documented"


def test_the_shipped_binary_needs_no_glibc_newer_than_2_17(cylinder_fmu, tmp_path):
    with zipfile.ZipFile(cylinder_fmu) as z:
        so = tmp_path / "cylinder.so"
        so.write_bytes(z.read("binaries/linux64/cylinder.so"))
    versions = glibc_versions(so)
    assert versions and max(versions) <= (2, 17), versions


def test_the_shipped_cross_check_result_is_reproduced_by_fmpy(cylinder_fmu, tmp_path):
    with zipfile.ZipFile(cylinder_fmu) as z:
        z.extractall(tmp_path, [n for n in z.namelist() if n.startswith("documentation/crosscheck/")])
    d = tmp_path / "documentation" / "crosscheck"
    opt = dict(line.split(",", 1) for line in (d / "cylinder_ref.opt").read_text().splitlines() if line.strip())
    opt = {k.strip(): float(v) for k, v in opt.items()}
    inputs = read_csv(d / "cylinder_in.csv")
    ref = read_csv(d / "cylinder_ref.csv")
    res = simulate_fmu(cylinder_fmu, start_time=opt["StartTime"], stop_time=opt["StopTime"],
                       output_interval=opt["StepSize"], step_size=opt["StepSize"],
                       relative_tolerance=opt["RelTol"], input=inputs, output=list(ref.dtype.names[1:]),
                       fmi_type="CoSimulation")
    assert len(res) == len(ref)
    assert_close(res, ref, list(ref.dtype.names[1:]), rel=1e-6, what="fmpy against cylinder_ref.csv")
    # Not trivial: the piston travelled and the load step raised the pressures.
    assert np.ptp(ref["x_p"]) > 1e-3 and ref["p_A"][-1] > ref["p_A"][0] + 5 * BAR


def test_plain_coupling_of_a_1_cm3_chamber_goes_unstable_and_the_importer_is_told():
    r = cosim.run("plain", 0.03, cylinder=SMALL_CHAMBER)
    a = r.arrays()
    # The instability itself: chamber A swings from the vapour floor to far above supply.
    assert a["p_A"].max() > 300 * BAR and a["p_A"].min() < 1 * BAR, (a["p_A"].min(), a["p_A"].max())
    warned = r.messages(cosim.WARNING, "cylinder") + r.messages(cosim.DISCARD, "cylinder")
    assert warned, "the unstable coupling returned fmi2OK throughout"
    assert any("numerically unstable" in m and "port_mode = 1" in m for m in warned), warned[:2]


def test_tlm_coupling_of_the_same_chamber_is_stable_and_matches_the_lumped_system():
    zc = 2e10  # an 8 mm bore hose: rho a / A_line with 850 kg/m3 and 1.2 GPa
    tlm = cosim.run("tlm", 0.03, cylinder=SMALL_CHAMBER, zc=zc)
    assert tlm.stopped is None, tlm.stopped
    bad = [m for _, s, m in tlm.log if s in (cosim.WARNING, cosim.DISCARD)]
    assert bad == [], bad[:2]
    a = tlm.arrays()
    assert 100 * BAR < a["p_A"].min() and a["p_A"].max() < 211 * BAR, (a["p_A"].min(), a["p_A"].max())
    # The same physical system coupled plainly: each line's volume (beta h / Zc, 6 cm3)
    # lumped into its chamber makes chamber A large enough for the plain coupling.
    v_line = cosim.line_volume(1.2e9, H, zc)
    lumped = dict(SMALL_CHAMBER, V_A0=SMALL_CHAMBER["V_A0"] + v_line, V_B0=2e-5 + v_line)
    ref = cosim.run("plain", 0.03, cylinder=lumped)
    assert ref.messages(cosim.WARNING) == [] and ref.stopped is None
    b = ref.arrays()
    travel = b["x_p"][-1] - b["x_p"][0]
    assert travel > 5e-3, travel
    # Measured: 0.2 % of the travel, 0.9 bar RMS (the line's wave dynamics against a lump).
    assert np.max(np.abs(a["x_p"] - b["x_p"])) < 0.01 * travel
    assert np.sqrt(np.mean((a["p_A"] - b["p_A"]) ** 2)) < 2 * BAR
