"""The Python tools as a package (issue 9): no sys.path inserts, a pyproject.toml that lists
every module, one FMU convention ($SERVOVALVE_FMU) in every tool, defaults from the FMU's
modelDescription (no 211e5 / 1e5 / 10.0 literals), the demo's frequency response by the
sweep's sine test (the same table as `servovalve bode`), a bounded phase unwrap, and the
report step of the main job failing, not skipping, when the CLI is broken."""
import os
import re
import subprocess
import sys
import tomllib
import zipfile
from pathlib import Path

import numpy as np
import pytest

import demo
import sweep
from sweeplib.sinetest import unwrap_deg

ROOT = Path(__file__).resolve().parents[2]
TOOLS = ROOT / "tools"


def test_the_tools_are_a_package_without_path_inserts():
    project = tomllib.loads((TOOLS / "pyproject.toml").read_text())
    setup = project["tool"]["setuptools"]
    modules = {p.stem for p in TOOLS.glob("*.py")}
    assert set(setup["py-modules"]) == modules, "every module of tools/ is in the package"
    assert setup["packages"] == ["sweeplib"] and (TOOLS / "sweeplib" / "__init__.py").is_file()
    for name, target in project["project"]["scripts"].items():
        module, func = target.split(":")
        assert module in modules and callable(getattr(__import__(module), func)), name
    for f in list(TOOLS.rglob("*.py")) + list((ROOT / "tests" / "python").glob("*.py")):
        assert not re.search(r"sys\.path\.(insert|append)", f.read_text()), f"{f} changes sys.path"


def test_every_tool_takes_the_fmu_from_servovalve_fmu(tmp_path):
    missing = tmp_path / "elsewhere" / "other.fmu"
    env = dict(os.environ, SERVOVALVE_FMU=str(missing))
    for script, args in (("sweep.py", ["--output", str(tmp_path / "o.csv"), "--quiet"]), ("demo.py", ["--out", str(tmp_path)])):
        p = subprocess.run([sys.executable, str(TOOLS / script), *args], env=env, capture_output=True, text=True, timeout=120)
        assert p.returncode == 1 and str(missing) in p.stderr, f"{script}: {p.returncode} {p.stderr}"
    p = subprocess.run([sys.executable, "-c", "import fmu_run, sweep; print(fmu_run.FMU); print(sweep.DEFAULT_FMU)"],
                       env=dict(env, PYTHONPATH=str(TOOLS)), capture_output=True, text=True, timeout=60)
    assert p.returncode == 0 and p.stdout.split() == [str(missing)] * 2, p.stdout + p.stderr


def _xml_start(fmu: str, name: str) -> float:
    """A start value read from the FMU's XML text (not through fmpy or the tools)."""
    with zipfile.ZipFile(fmu) as z:
        xml = z.read("modelDescription.xml").decode()
    after = xml[xml.index(f'name="{name}"'):]
    return float(re.search(r'start="([^"]+)"', after[:after.index("/>")]).group(1))


def test_sweep_defaults_are_the_fmus_start_values(fmu):
    kw = dict(amplitudes=[40.0], frequencies=[100.0], fmu=fmu, progress=False)
    default = sweep.sweep(**kw)
    explicit = sweep.sweep(supply=_xml_start(fmu, "p_S"), tank=_xml_start(fmu, "p_T"), **kw)
    assert default.equals(explicit)
    other = sweep.sweep(supply=0.5 * _xml_start(fmu, "p_S"), **kw)
    assert not default.equals(other), "the supply pressure changes the response: the check means something"


def test_the_demos_frequency_response_is_the_native_sine_test(fmu, cli, tmp_path, monkeypatch):
    monkeypatch.setattr(demo.fmu_run, "FMU", Path(fmu))
    fr = demo.bode(tmp_path, frequencies=[100.0, 400.0])
    out = tmp_path / "native.csv"
    p = subprocess.run([str(cli), "bode", "--output", str(out), "--amplitudes", "5", "--f-min", "100", "--f-max", "400",
                        "--points", "2"], capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr
    rows = [line.split(",") for line in out.read_text().splitlines()[1:]]
    native = np.array([[float(r[2]), float(r[3])] for r in rows])
    demo_pts = np.array([[q["gain_dB"], q["phase_deg"]] for q in fr["points"]])
    # The same test on the same model and solver: round-off only (see test_sweeps.py).
    np.testing.assert_allclose(demo_pts, native, rtol=0, atol=1e-7)
    assert (tmp_path / "bode.png").is_file()


def test_unwrap_is_bounded_and_adds_whole_turns():
    assert len(unwrap_deg([0.0, 1e300, -1e300, float("nan"), 10.0])) == 5  # ends
    assert unwrap_deg([-170.0, 170.0, -175.0, 900.0, -900.0]) == [-170.0, -190.0, -175.0, -180.0, -180.0]


def _fake_cli(path: Path, help_status: int, compare_status: int) -> Path:
    path.write_text(f"""#!/bin/sh
if [ "$2" = "--help" ]; then echo "fake help"; exit {help_status}; fi
echo "fake compare $*"; exit {compare_status}
""")
    path.chmod(0o755)
    return path


@pytest.mark.parametrize("help_status, compare_status, dataset, ok, says", [
    (3, 0, "tools/data/d765-synthetic", False, "compare --help' failed"),
    (0, 1, "tools/data/d765-synthetic", False, "failed (see above)"),
    (0, 0, "no/such/set", False, "no data set at no/such/set"),
    (0, 0, "tools/data/d765-synthetic", True, "report: "),
])
def test_the_report_step_of_the_main_job_fails_instead_of_skipping(tmp_path, help_status, compare_status, dataset, ok, says):
    fake = _fake_cli(tmp_path / "servovalve", help_status, compare_status)
    env = dict(os.environ, SERVOVALVE_CLI=str(fake), DATASET=dataset)
    p = subprocess.run(["bash", str(TOOLS / "report.sh"), str(tmp_path / "report")], env=env, capture_output=True, text=True, timeout=60)
    assert (p.returncode == 0) == ok, p.stdout + p.stderr
    assert says in p.stdout + p.stderr, p.stdout + p.stderr
    # And the main job runs this step under `set -e`, as its last word on the report.
    main = (TOOLS / "main.sh").read_text()
    assert "set -euo pipefail" in main and "bash tools/report.sh" in main and "skipped" not in main


def test_sweep_progress_has_elapsed_time_and_eta_and_no_carriage_return_off_a_terminal(capsys):
    from sweeplib.execute import Progress

    bar = Progress(4, True, " (2 processes)", terminal=False)
    for _ in range(4):
        bar.add(1)
    bar.close()
    err = capsys.readouterr().err
    assert "\r" not in err, repr(err)
    lines = err.splitlines()
    assert lines[0].startswith("sweep: 1/4 sine tests (25 %) (2 processes), ") and "elapsed, ETA " in lines[0], err
    assert lines[-1].startswith("sweep: 4/4 sine tests (100 %)") and lines[-1].endswith("elapsed, done"), err
