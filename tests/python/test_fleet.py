"""Fleet diagnosis on Dask (tools/fleet.py, issue 20 item 5): a folder of valves diagnosed on
a LocalCluster of two workers, one of which is killed in the middle of a valve; nothing may
be lost: every valve gets its diagnosis or a failure with its reason, and the fleet report
counts exactly what the per-valve results say.

The data sets are made by `servovalve make-dataset` (the synthetic bench) with a known
electronics delay each; the diagnosis is restricted to the delay candidate without pairs so
that a valve takes seconds. The summary's statistics are checked separately against values
worked out by hand."""
import json
import os
import subprocess
from pathlib import Path

import pytest

import fleet

DELAYS = {"valve-a": 1.5e-4, "valve-b": 2.0e-4, "valve-c": 2.5e-4, "valve-d": 3.0e-4}
ARGS = ["--candidates", "delay", "--pairs", "0"]


def make_fleet(cli: Path, root: Path) -> Path:
    data = root / "data"
    data.mkdir()
    for k, (name, tau) in enumerate(DELAYS.items()):
        cfg = root / f"{name}.json"
        cfg.write_text(json.dumps({
            "name": name, "supply_pressure_Pa": 21.1e6, "tank_pressure_Pa": 1e5, "parameters": {"tau_d": tau},
            "frequency_response": {"amplitudes_pct": [10, 40], "f_min_Hz": 20, "f_max_Hz": 1000, "points": 7,
                                   "gain_noise_dB": 0.05, "phase_noise_deg": 0.3}}))
        p = subprocess.run([str(cli), "make-dataset", "--config", str(cfg), "--out", str(data / name),
                            "--seed", str(k + 1)], capture_output=True, text=True, timeout=300)
        assert p.returncode == 0, p.stderr
    # A valve whose data set the CLI refuses: it must be reported, not dropped.
    bad = data / "valve-z-broken"
    bad.mkdir()
    (bad / "dataset.json").write_text("{ not json")
    return data


def killing_task(marker: str, victim: str):
    """The fleet's task, except that the worker running `victim` dies (the process exits at
    once, as on a crash or an out-of-memory kill) the first time; `marker` records it."""

    def task(cli, valve, files, args, timeout_s):
        import os as _os

        if valve == victim and not _os.path.exists(marker):
            with open(marker, "w") as f:
                f.write(str(_os.getpid()))
            _os._exit(1)
        return fleet.diagnose_valve(cli, valve, files, args, timeout_s)

    task.__module__ = "__main__"  # pickled by value with its closure
    return task


@pytest.fixture(scope="module")
def fleet_run(cli, tmp_path_factory):
    root = tmp_path_factory.mktemp("fleet")
    data = make_fleet(cli, root)
    marker = root / "killed"
    out = root / "out"
    summary = fleet.run(data, out, cli, ARGS, workers=2, retries=1, progress=True,
                        task=killing_task(str(marker), "valve-b"))
    return data, out, marker, summary


def test_every_valve_has_a_result_after_a_worker_died(fleet_run):
    data, out, marker, s = fleet_run
    assert marker.is_file(), "the victim's worker was never killed: the test did not test a lost worker"
    assert s["valves"] == 5 and s["diagnosed"] == 4, s
    assert [f["valve"] for f in s["failed"]] == ["valve-z-broken"], s["failed"]
    assert "dataset.json" in s["failed"][0]["error"], s["failed"][0]
    for name, tau in DELAYS.items():
        r = json.loads((out / f"{name}.json").read_text())
        assert r["status"] == "ok" and r["valve"] == name
        d = r["diagnosis"]
        assert d["data_set"] == name, "results swapped between valves"
        # The delay the data were made with, found in each valve's own data set.
        assert d["verdict"] == {"kind": "named", "effect": "delay"}, (name, d["verdict"], d["explanation"])
        tau_fit = {q["name"]: q["value"] for q in d["parameter_set"]}["tau_d"]
        assert tau_fit == pytest.approx(tau, rel=0.1), (name, tau_fit)
    assert not (out / "valve-z-broken.json").exists(), "a failure must not look like a diagnosis"


def test_the_report_counts_what_the_valves_say(fleet_run):
    data, out, marker, s = fleet_run
    assert s["causes"] == {"named: delay": 4}
    assert s["verdicts"] == {"named": 4}
    on_disk = json.loads((out / "fleet.json").read_text())
    assert on_disk == s
    md = (out / "fleet.md").read_text()
    assert "4 of 5 valves diagnosed" in md and "valve-z-broken" in md and "| named: delay | 4 |" in md
    names = {p["name"] for p in s["calibrated_parameters"]}
    calibrated = {c["name"] for name in DELAYS
                  for c in json.loads((out / f"{name}.json").read_text())["diagnosis"]["calibration"]["calibrated"]}
    assert names == calibrated and all(p["n"] <= 4 for p in s["calibrated_parameters"])


def test_a_second_run_through_a_scheduler_reuses_the_results_and_retries_the_failure(fleet_run, cli):
    data, out, marker, s = fleet_run
    from dask.distributed import LocalCluster

    before = {n: (out / f"{n}.json").stat().st_mtime_ns for n in DELAYS}
    # Through a scheduler address, as on a remote cluster: the CLI travels as bytes.
    with LocalCluster(n_workers=1, threads_per_worker=1, processes=True, dashboard_address=None) as c:
        s2 = fleet.run(data, out, cli, ARGS, scheduler=c.scheduler_address, progress=False)
    assert {n: (out / f"{n}.json").stat().st_mtime_ns for n in DELAYS} == before, "a finished valve was re-run"
    assert s2["diagnosed"] == 4 and [f["valve"] for f in s2["failed"]] == ["valve-z-broken"]
    assert "dataset.json" in s2["failed"][0]["error"], "the CLI sent as bytes did not run"


def test_summary_statistics_by_hand():
    def ok(valve, k_m):
        return {"valve": valve, "status": "ok", "diagnosis": {
            "verdict": {"kind": "no_effect"},
            "calibration": {"calibrated": [{"name": "K_m", "unit": "N.m/A", "value": k_m}]}}}

    values = [0.90, 0.91, 0.92, 0.93, 1.40]
    s = fleet.summarise([ok(f"v{k}", x) for k, x in enumerate(values)] +
                        [{"valve": "v9", "status": "failed", "error": "refused"}])
    (p,) = s["calibrated_parameters"]
    # median 0.92; absolute deviations 0.02 0.01 0 0.01 0.48 -> MAD 0.01; quartiles 0.91, 0.93.
    assert p["median"] == pytest.approx(0.92) and p["mad"] == pytest.approx(0.01)
    assert (p["q25"], p["q75"], p["min"], p["max"]) == pytest.approx((0.91, 0.93, 0.90, 1.40))
    (o,) = s["outliers"]
    assert o["valve"] == "v4" and o["robust_z"] == pytest.approx(0.6745 * 0.48 / 0.01)
    assert s["failed"] == [{"valve": "v9", "error": "refused"}] and s["diagnosed"] == 5 and s["valves"] == 6
    assert s["causes"] == {"no_effect: none": 5}


def test_usage_errors_name_what_is_wrong(tmp_path, cli):
    with pytest.raises(fleet.FleetError, match="no sub-folder with a dataset.json"):
        fleet.run(tmp_path, tmp_path / "out", cli, workers=1)
    with pytest.raises(fleet.FleetError, match="--data and --json are the fleet's own"):
        fleet.run(tmp_path, tmp_path / "out", cli, ["--json", "x.json"], workers=1)
    with pytest.raises(fleet.FleetError, match="missing"):
        fleet.run(tmp_path, tmp_path / "out", tmp_path / "no-such-cli", workers=1)
    assert fleet.main(["--data", str(tmp_path), "--out", str(tmp_path / "o"), "--scheduler", "tcp://x:1",
                       "--workers", "2"]) == 2
