"""The supply and controller FMUs as files: fmpy's validation, fmutool -check, the archive
(the XML verbatim, the glibc 2.17 binary, every variable documented) and the symbol
versions of the shipped binary."""
import re
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest
from fmpy import read_model_description
from fmpy.validation import validate_fmu

from test_package import glibc_versions

ROOT = Path(__file__).resolve().parents[2]
MODELS = {"supply": "hydraulic-supply", "controller": "position-controller"}


@pytest.fixture(params=sorted(MODELS))
def model(request):
    path = ROOT / "target" / "fmu" / f"{request.param}.fmu"
    if not path.is_file():
        pytest.fail(f"{path} is missing: build it with `bash tools/build.sh`")
    return request.param, str(path)


def test_fmpy_validation_and_fmutool_check_pass(model):
    name, fmu = model
    assert validate_fmu(fmu) == []
    tool = Path(sys.executable).with_name("fmutool")
    p = subprocess.run([str(tool), "-input", fmu, "-check"], capture_output=True, text=True, timeout=300)
    log = p.stdout + p.stderr
    assert p.returncode == 0 and "compliant with FMI-2.0" in log and not re.search(r"\bERROR\b", log), log


def test_the_archive_holds_its_xml_its_portable_binary_and_a_page_documenting_every_variable(model, tmp_path):
    name, fmu = model
    with zipfile.ZipFile(fmu) as z:
        xml = ROOT / "crates" / MODELS[name] / "modelDescription" / "modelDescription.xml"
        assert z.read("modelDescription.xml") == xml.read_bytes()
        lib = ROOT / "target" / "ship" / f"lib{name}_fmu.so"  # glibc 2.17 build, stripped
        so = z.read(f"binaries/linux64/{name}.so")
        assert so == lib.read_bytes(), "not the glibc 2.17 build of tools/build.sh"
        html = z.read("documentation/index.html").decode()
        assert f"documentation/crosscheck/{name}_ref.csv" in z.namelist()
    (tmp_path / "x.so").write_bytes(so)
    versions = glibc_versions(tmp_path / "x.so")
    assert versions and max(versions) <= (2, 17), versions
    for v in read_model_description(fmu).modelVariables:
        assert f"<code>{v.name}</code>" in html, v.name
