"""The .fmu as a file: it validates (fmpy, FMU Manipulation Toolbox), it holds what
fmu-pack promises, and an importer reproduces the shipped cross-check result from the
shipped input."""
import re
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

import numpy as np
from fmpy import read_model_description, simulate_fmu
from fmpy.util import read_csv
from fmpy.validation import validate_fmu

import fmu_run
from conftest import assert_close

ROOT = Path(__file__).resolve().parents[2]
# The glibc 2.17 build, stripped by tools/build.sh.
PORTABLE = ROOT / "target" / "ship" / "libservovalve_fmu.so"


def glibc_versions(so: Path) -> list:
    """The GLIBC_x.y symbol versions the binary needs (objdump -T, binutils)."""
    out = subprocess.run(["objdump", "-T", str(so)], capture_output=True, text=True, check=True).stdout
    found = {tuple(int(p) for p in v.split(".")) for v in re.findall(r"GLIBC_([0-9]+(?:\.[0-9]+)+)", out)}
    return sorted(found)


def test_the_shipped_binary_needs_no_glibc_newer_than_2_17(fmu, tmp_path):
    with zipfile.ZipFile(fmu) as z:
        so = tmp_path / "servovalve.so"
        so.write_bytes(z.read("binaries/linux64/servovalve.so"))
    versions = glibc_versions(so)
    assert versions, "objdump found no GLIBC symbol versions: not a glibc binary?"
    assert max(versions) <= (2, 17), f"needs GLIBC_{'.'.join(map(str, max(versions)))} (> 2.17)"
    # The check can fail: the host build of the same crate needs a newer glibc.
    host = ROOT / "target" / "release" / "libservovalve_fmu.so"
    assert max(glibc_versions(host)) > (2, 17), "the host build is no counter-example here"


def sections(binary: Path) -> set:
    """The section names of an ELF or PE binary (objdump -h, binutils for both)."""
    tool = "x86_64-w64-mingw32-objdump" if binary.suffix == ".dll" else "objdump"
    out = subprocess.run([tool, "-h", str(binary)], capture_output=True, text=True, check=True).stdout
    return set(re.findall(r"^\s*\d+\s+(\S+)", out, re.M))


@pytest.mark.parametrize("name", ["servovalve", "cylinder", "supply", "controller"])
def test_the_shipped_binaries_carry_no_debug_information(name, tmp_path):
    """tools/build.sh strips the packed binaries (target/ship); the exports stay."""
    path = ROOT / "target" / "fmu" / f"{name}.fmu"
    with zipfile.ZipFile(path) as z:
        for member in (f"binaries/linux64/{name}.so", f"binaries/win64/{name}.dll"):
            b = tmp_path / Path(member).name
            b.write_bytes(z.read(member))
            found = sections(b)
            assert ".text" in found, f"{member}: {sorted(found)}"
            debug = sorted(x for x in found if x.startswith((".debug", ".zdebug")))
            assert not debug, f"{member} carries {debug}"
    # The check can fail: the release build it was made from has its debug information.
    assert any(x.startswith(".debug") for x in sections(ROOT / "target" / "release" / f"lib{name}_fmu.so"))


def test_fmpy_validation_reports_no_problem(fmu):
    problems = validate_fmu(fmu)
    assert problems == [], "\n".join(problems)


def test_fmutool_check_passes(fmu):
    tool = Path(sys.executable).with_name("fmutool")
    assert tool.is_file(), f"{tool} missing: run tools/setup.sh"
    p = subprocess.run([str(tool), "-input", fmu, "-check"], capture_output=True, text=True, timeout=300)
    log = p.stdout + p.stderr
    assert p.returncode == 0, log
    assert "compliant with FMI-2.0" in log, log
    assert not re.search(r"\bERROR\b", log), log


def test_archive_holds_the_xml_verbatim_the_binary_and_the_documentation(fmu):
    with zipfile.ZipFile(fmu) as z:
        names = set(z.namelist())
        assert z.read("modelDescription.xml") == (ROOT / "modelDescription" / "modelDescription.xml").read_bytes()
        so = z.read("binaries/linux64/servovalve.so")
        assert so[:4] == b"\x7fELF"
        assert so == PORTABLE.read_bytes(), \
            "the packaged binary is not the one tools/build.sh made for glibc 2.17"
        html = z.read("documentation/index.html").decode()
        for d in ("servovalve_in.csv", "servovalve_ref.csv", "servovalve_ref.opt"):
            assert f"documentation/crosscheck/{d}" in names
    md = read_model_description(fmu)
    for v in md.modelVariables:
        assert f"<code>{v.name}</code>" in html, f"{v.name} is not documented"
    assert "Estimate" in html and "What is left out" in html


def test_the_shipped_binary_links_the_model_and_the_fmi_layer_only(fmu):
    # The FMU's binary is built from crates/servovalve-fmu over the model crate; the
    # analysis crates (rayon, levenberg-marquardt, serde_json, nalgebra) must not be in it.
    # Their names appear in the symbols and debug information of any binary that links
    # them (checked once on the binary built before the crate split: all four were there).
    with zipfile.ZipFile(fmu) as z:
        so = z.read("binaries/linux64/servovalve.so")
    assert b"servovalve" in so and b"fmi2DoStep" in so
    for crate in (b"rayon", b"levenberg_marquardt", b"serde_json", b"nalgebra"):
        assert crate not in so, f"the FMU binary links {crate.decode()}"


def test_the_shipped_cross_check_result_is_reproduced_by_fmpy(fmu, tmp_path):
    with zipfile.ZipFile(fmu) as z:
        z.extractall(tmp_path, [n for n in z.namelist() if n.startswith("documentation/crosscheck/")])
    d = tmp_path / "documentation" / "crosscheck"
    opt = dict(line.split(",", 1) for line in (d / "servovalve_ref.opt").read_text().splitlines() if line.strip())
    opt = {k.strip(): float(v) for k, v in opt.items()}
    assert set(opt) == {"StartTime", "StopTime", "StepSize", "RelTol"}
    inputs = read_csv(d / "servovalve_in.csv")
    ref = read_csv(d / "servovalve_ref.csv")
    assert inputs.dtype.names == ("time",) + fmu_run.INPUTS
    # The input really is a 0-100 % step followed by a sine.
    assert inputs["u_cmd"][0] == 0 and inputs["u_cmd"].max() == 10.0 and np.ptp(inputs["u_cmd"][-50:]) > 1
    res = simulate_fmu(fmu, start_time=opt["StartTime"], stop_time=opt["StopTime"], output_interval=opt["StepSize"],
                       step_size=opt["StepSize"], relative_tolerance=opt["RelTol"], input=inputs,
                       output=list(ref.dtype.names[1:]), fmi_type="CoSimulation")
    assert len(res) == len(ref)
    # Same binary, same inputs at the same points. fmpy computes the communication times
    # its own way, so step sizes differ in the last bits and the adaptive solver may take
    # other internal steps: agreement within the solver tolerance (the experiment's RelTol,
    # the FMU's default), not bit for bit.
    assert_close(res, ref, [n for n in ref.dtype.names[1:]], rel=opt["RelTol"], what="fmpy against servovalve_ref.csv")
    # And the result is not trivial: the spool went to full stroke and back to the sine.
    xs = ref["x_s_rel"]
    assert xs.max() > 0.9 and abs(xs[-1]) < 0.9
