"""The coupling study of issue 7: a stiff volume (1 cm3 left in chamber A, the piston on
its stop) behind the servovalve, at a 1e-4 s communication step, coupled three ways:

- ``plain``: pressure/flow coupling (port_mode = 0) through a master that only passes
  variables (tools/cosim.py), in both call orders: Jacobi (every input an output of the
  previous communication point: unstable at 1 cm3) and Gauss-Seidel (the cylinder's new
  pressures set into the valve before its flows are read: stable at 1 cm3); and a
  smaller chamber (0.2 cm3) on which both orders fail;
- ``tlm``: TLM ports on both FMUs (port_mode = 1) joined by lossless lines of impedance Zc
  and delay h, the same master;
- ``monolith``: the same valve and cylinder as one ODE in one stiff solver
  (target/release/system-reference), no communication step at all. Twice: with the 1 cm3
  chamber (the plain system exactly), and with each line's volume beta h / Zc lumped into
  its chamber (the TLM system's lumped equivalent: a TLM line of delay h holds that oil).

    python tools/coupling_study.py [--out out] [--stop 0.03]

writes out/coupling_study.png (chamber pressure p_A and piston position of the runs)
and out/coupling_study.json (the measured figures: the pressure swing and each FMU's
warnings of the plain couplings, the TLM run's deviation from its monolith).
"""
from __future__ import annotations

import argparse
import json
import subprocess
import tempfile
from pathlib import Path

import numpy as np

import cosim
from systems import REFERENCE, ROOT, SystemError_

H = 1e-4
ZC = 2e10
U_CMD = 10.0
# Piston on its A-side stop, 1 cm3 left in chamber A, a 10 kN load; the valve opens fully.
SMALL_CHAMBER = dict(V_A0=1e-6, x_0=0.0, p_A0=106e5, F_L=1e4)
# A fifth of it: too stiff for either call order at this step.
TINY_CHAMBER = dict(SMALL_CHAMBER, V_A0=2e-7)
BETA = 1.2e9  # the cylinder's default bulk modulus
PLAIN_CONNECTIONS = [["valve", "q_A", "cylinder", "q_A"], ["valve", "q_B", "cylinder", "q_B"],
                     ["cylinder", "p_A", "valve", "p_A"], ["cylinder", "p_B", "valve", "p_B"]]


def monolith(cylinder: dict, stop: float, h: float = H) -> dict:
    """The valve (u_cmd held from t = 0, default supply) and the cylinder as one ODE."""
    spec = {"components": {"valve": {"u_cmd": U_CMD}, "cylinder": cylinder},
            "connections": PLAIN_CONNECTIONS, "stop": stop, "dt_out": h, "rtol": 1e-8}
    with tempfile.TemporaryDirectory() as d:
        sp, out = Path(d) / "spec.json", Path(d) / "ref.csv"
        sp.write_text(json.dumps(spec))
        if not REFERENCE.is_file():
            raise SystemError_(f"{REFERENCE} is missing: build it with `bash tools/build.sh`")
        p = subprocess.run([str(REFERENCE), str(sp), str(out)], capture_output=True, text=True, timeout=600)
        if p.returncode != 0:
            raise SystemError_(f"system-reference failed: {p.stderr.strip()}")
        r = np.genfromtxt(out, delimiter=",", names=True)
    return {k: r[k] for k in ("time", "x_p", "p_A", "p_B", "q_A")}


def study(stop: float = 0.03, h: float = H, zc: float = ZC) -> dict:
    """The four runs and the figures that compare them."""
    v_line = cosim.line_volume(BETA, h, zc)
    plain = cosim.run("plain", stop, h, U_CMD, dict(SMALL_CHAMBER), zc=zc, order="jacobi")
    plain_gs = cosim.run("plain", stop, h, U_CMD, dict(SMALL_CHAMBER), zc=zc, order="gauss-seidel")
    tiny = {o: cosim.run("plain", stop, h, U_CMD, dict(TINY_CHAMBER), zc=zc, order=o)
            for o in ("jacobi", "gauss-seidel")}
    tlm = cosim.run("tlm", stop, h, U_CMD, dict(SMALL_CHAMBER), zc=zc)
    lumped = dict(SMALL_CHAMBER, V_A0=SMALL_CHAMBER["V_A0"] + v_line, V_B0=2e-5 + v_line)
    mono_small = monolith(dict(SMALL_CHAMBER), stop, h)
    mono_tiny = monolith(dict(TINY_CHAMBER), stop, h)
    mono_lumped = monolith(lumped, stop, h)
    p, t = plain.arrays(), tlm.arrays()

    def dev(run, ref, key):
        n = min(len(run[key]), len(ref[key]))
        return float(np.max(np.abs(run[key][:n] - ref[key][:n])))

    def plain_figures(r, ref):
        a = r.arrays()
        return {
            "p_A_min_bar": float(a["p_A"].min() / 1e5), "p_A_max_bar": float(a["p_A"].max() / 1e5),
            "warnings": len(r.messages(cosim.WARNING, "cylinder")),
            "valve_warnings": len(r.messages(cosim.WARNING, "valve")),
            "discards": len(r.messages(cosim.DISCARD)),
            "stopped": r.stopped,
            "p_A_deviation_from_monolith_bar": dev(a, ref, "p_A") / 1e5,
        }

    travel = float(np.ptp(mono_lumped["x_p"]))
    figures = {
        "step_s": h, "Zc": zc, "line_volume_m3": v_line, "stop_s": stop,
        "plain": plain_figures(plain, mono_small),
        "plain_gauss_seidel": plain_figures(plain_gs, mono_small),
        "tiny_chamber_m3": TINY_CHAMBER["V_A0"],
        "tiny_jacobi": plain_figures(tiny["jacobi"], mono_tiny),
        "tiny_gauss_seidel": plain_figures(tiny["gauss-seidel"], mono_tiny),
        "tlm": {
            "p_A_min_bar": float(t["p_A"].min() / 1e5), "p_A_max_bar": float(t["p_A"].max() / 1e5),
            "warnings": len(tlm.messages(cosim.WARNING)),
            "discards": len(tlm.messages(cosim.DISCARD)),
            "x_p_deviation_from_lumped_monolith_of_travel": dev(t, mono_lumped, "x_p") / travel,
            "p_A_deviation_from_lumped_monolith_bar": dev(t, mono_lumped, "p_A") / 1e5,
            "p_A_rms_deviation_bar": float(np.sqrt(np.mean((t["p_A"] - mono_lumped["p_A"][:len(t["p_A"])]) ** 2)) / 1e5),
        },
        "monolith_1cm3": {"p_A_min_bar": float(mono_small["p_A"].min() / 1e5),
                          "p_A_max_bar": float(mono_small["p_A"].max() / 1e5)},
        "monolith_tiny": {"p_A_min_bar": float(mono_tiny["p_A"].min() / 1e5),
                          "p_A_max_bar": float(mono_tiny["p_A"].max() / 1e5)},
        "monolith_lumped_travel_m": travel,
    }
    return {"figures": figures, "plain": p, "plain_gauss_seidel": plain_gs.arrays(), "tlm": t,
            "plain_log": plain.log, "plain_gauss_seidel_log": plain_gs.log, "tlm_log": tlm.log,
            "tiny_logs": {o: r.log for o, r in tiny.items()},
            "monolith_1cm3": mono_small, "monolith_lumped": mono_lumped}


def plot(res: dict, path: Path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    f = res["figures"]
    fig, ax = plt.subplots(2, 1, figsize=(9, 7.5), sharex=True)
    runs = [("plain", "plain p/q coupling (1 cm3), Jacobi", dict(lw=0.8, color="tab:red")),
            ("plain_gauss_seidel", "plain p/q coupling (1 cm3), Gauss-Seidel", dict(lw=0.8, color="tab:green")),
            ("monolith_1cm3", "monolith, 1 cm3", dict(lw=2.5, alpha=0.5, color="tab:red")),
            ("tlm", "TLM lines (Zc = %.0e)" % f["Zc"], dict(lw=1.0, color="tab:blue")),
            ("monolith_lumped", "monolith, line volume lumped", dict(lw=2.5, alpha=0.5, color="tab:blue"))]
    for key, label, style in runs:
        r = res[key]
        ax[0].plot(r["time"] * 1e3, r["p_A"] / 1e5, label=label, **style)
        ax[1].plot(r["time"] * 1e3, r["x_p"] * 1e3, label=label, **style)
    ax[0].set_ylabel("chamber A pressure p_A (bar)")
    ax[1].set_ylabel("piston position x_p (mm)")
    ax[1].set_xlabel("time (ms)")
    ax[0].set_title(f"1 cm3 chamber at h = {f['step_s']:g} s: plain Jacobi {f['plain']['valve_warnings']} valve and "
                    f"{f['plain']['warnings']} cylinder warnings, Gauss-Seidel "
                    f"{f['plain_gauss_seidel']['valve_warnings'] + f['plain_gauss_seidel']['warnings']}, "
                    f"TLM {f['tlm']['warnings']}", fontsize=9)
    for a in ax:
        a.grid(True, alpha=0.3)
        a.legend(fontsize=8)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", type=Path, default=ROOT / "out")
    ap.add_argument("--stop", type=float, default=0.03)
    a = ap.parse_args(argv)
    res = study(a.stop)
    plot(res, a.out / "coupling_study.png")
    (a.out / "coupling_study.json").write_text(json.dumps(res["figures"], indent=1))
    print(json.dumps(res["figures"], indent=1))
    print(f"wrote {a.out / 'coupling_study.png'}, {a.out / 'coupling_study.json'}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
