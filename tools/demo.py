"""The servovalve FMU's key figures, computed through fmpy as an importing engineer would,
set beside the catalogue figures the default (estimated) parameters were sized for.

    python tools/demo.py [--fmu FMU] [--out out]     (or `servovalve-demo` after pip install ./tools)

The FMU is --fmu, else $SERVOVALVE_FMU, else target/fmu/servovalve.fmu. Supply and tank are
the FMU's start values of p_S and p_T (211e5 Pa and 1e5 Pa absolute: the catalogue's 210 bar
gauge supply), the full-scale command its declared maximum of u_cmd (10 V).

- rated flow: full command, 70 bar valve drop with A joined to B; with pressure inputs
  that is p_A = p_S - 35 bar and p_B = p_T + 35 bar (35 bar across each metering land);
- null leakage, ports blocked: the port pressures where q_A = q_B = 0 are found by
  bisection, and the leakage is then the flow to tank q_T (spool plus pilot);
- 0-100 % command step at 210 bar (gauge) supply, both ports blocked (re-blocked before
  every communication step): t90 and overshoot of the spool position;
- small-signal frequency response at 5 % stroke by the sine test of `servovalve bode` and
  `tools/sweep.py` (`sweeplib.sinetest`, load ports at (p_S + p_T) / 2): the -3 dB and -90
  degree frequencies;
- the flow curve q_A(u_cmd) at rated conditions (slow command ramp).

Writes out/key_figures.json and out/{step,bode,flow_curve}.png; prints a summary.
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import fmu_run  # noqa: E402
import sweep  # noqa: E402
from fmu_run import BAR, LPM  # noqa: E402
from sweeplib.sinetest import log_space  # noqa: E402


def supply() -> float:
    """Absolute supply pressure: the FMU's start value of p_S (the catalogue's 210 bar gauge)."""
    return fmu_run.start_value("p_S")


def tank() -> float:
    """Absolute tank pressure: the FMU's start value of p_T."""
    return fmu_run.start_value("p_T")


def full_scale() -> float:
    """The full-scale command (V): the FMU's declared maximum of u_cmd."""
    return fmu_run.declared("u_cmd", "max")


def rated_flow() -> dict:
    p_T = tank()
    p_S_rated = p_T + 70 * BAR  # 70 bar valve drop
    inputs = {"u_cmd": full_scale(), "p_S": p_S_rated, "p_T": p_T, "p_A": p_S_rated - 35 * BAR, "p_B": p_T + 35 * BAR}
    r = fmu_run.simulate(0.03, 1e-4, inputs, output=["q_A", "q_B", "x_s_rel"])
    return {"q_A_lpm": float(r["q_A"][-1] * LPM), "q_B_lpm": float(r["q_B"][-1] * LPM),
            "static_error_pct": float(100 * (1.0 - r["x_s_rel"][-1]))}


def null_leakage() -> dict:
    b = fmu_run.blocked_ports(0.0, supply(), tank())
    return {"q_leak_lpm": b["q_T"] * LPM, "q_supply_lpm": b["q_S"] * LPM, "p_A_bar": b["p_A"] / BAR,
            "p_B_bar": b["p_B"] / BAR, "p_L_over_p_S": b["p_L"] / supply(), "p_R_over_p_S": b["p_R"] / supply()}


def step_response(out: Path) -> dict:
    """0-100 % step with both ports blocked: before every communication step the port
    pressures are set to those that carry no flow in the present state (a blocked port
    with no line volume), through the FMU's direct feedthrough of pressure to flow."""
    h, t_step, stop = 1e-5, 1e-3, 0.015
    P_S, P_T, u_full = supply(), tank(), full_scale()
    inst = fmu_run.Instance({"u_cmd": 0.0, "p_S": P_S, "p_T": P_T}, name="step")
    try:
        rows = []
        for k in range(int(round(stop / h)) + 1):
            t = k * h
            inst.set_inputs({"u_cmd": u_full if t >= t_step - 1e-12 else 0.0})
            p_A, p_B = inst.block_ports(P_S, P_T)
            rows.append([t, *inst.get("x_s_rel", "i_tm", "q_A", "q_B"), p_A, p_B])
            if k < int(round(stop / h)):
                inst.advance(h, h)
    finally:
        inst.close()
    r = np.array(rows)
    time, x, i_tm = r[:, 0], r[:, 1], r[:, 2]
    q_max = float(np.max(np.abs(r[:, 3:5])))
    after = time >= t_step
    reached = np.nonzero(after & (x >= 0.9))[0]
    t90 = float(time[reached[0]] - t_step) if len(reached) else float("nan")
    overshoot = float(100 * max(0.0, x.max() - 1.0))
    fig, ax = plt.subplots(3, 1, sharex=True, figsize=(7, 7))
    ax[0].plot(1e3 * time, 100 * x, label="x_s")
    ax[0].plot(1e3 * time, np.where(after, 100.0, 0.0), "--", label="command")
    ax[0].set_ylabel("stroke (%)")
    ax[0].legend()
    ax[0].set_title(f"0-100 % step, 210 bar, ports blocked: t90 = {1e3 * t90:.2f} ms, overshoot {overshoot:.1f} %")
    ax[1].plot(1e3 * time, 1e3 * i_tm)
    ax[1].set_ylabel("current (mA)")
    ax[2].plot(1e3 * time, r[:, 5] / BAR, label="p_A")
    ax[2].plot(1e3 * time, r[:, 6] / BAR, label="p_B")
    ax[2].set_ylabel("blocked port pressure (bar)")
    ax[2].legend()
    ax[2].set_xlabel("time (ms)")
    fig.tight_layout()
    fig.savefig(out / "step.png", dpi=120)
    plt.close(fig)
    return {"t90_ms": 1e3 * t90, "overshoot_pct": overshoot, "max_port_flow_lpm": q_max * LPM}


def crossing(f: np.ndarray, y: np.ndarray, level: float) -> float | None:
    """First frequency where y falls below level (log-linear interpolation), or None."""
    below = np.nonzero(y < level)[0]
    if len(below) == 0:
        return None
    k = below[0]
    if k == 0:
        return float(f[0])
    a = (level - y[k - 1]) / (y[k] - y[k - 1])
    return float(np.exp(np.log(f[k - 1]) + a * (np.log(f[k]) - np.log(f[k - 1]))))


def bode(out: Path, frequencies=None) -> dict:
    """The 5 % stroke frequency response by the sweep's sine test (the same table as
    `servovalve bode --amplitudes 5`), 28 log-spaced points from 20 Hz to 4 kHz by default."""
    f = np.array(log_space(20.0, 4000.0, 28) if frequencies is None else list(frequencies), dtype=float)
    table = sweep.sweep([5.0], list(f), fmu=fmu_run.FMU, progress=False)
    gp = table[["gain_dB", "phase_deg"]].to_numpy()  # phases unwrapped along frequency
    f3, f90 = crossing(f, gp[:, 0], -3.0), crossing(f, gp[:, 1], -90.0)
    fig, ax = plt.subplots(2, 1, sharex=True, figsize=(7, 5))
    ax[0].semilogx(f, gp[:, 0], "o-")
    ax[0].axhline(-3, ls=":", c="k")
    ax[0].set_ylabel("gain x_s/x_ref (dB)")
    ax[0].set_title(f"Frequency response at 5 % stroke, {supply() / BAR - tank() / BAR:.0f} bar")
    ax[1].semilogx(f, gp[:, 1], "o-")
    ax[1].axhline(-90, ls=":", c="k")
    ax[1].set_ylabel("phase (deg)")
    ax[1].set_xlabel("frequency (Hz)")
    fig.tight_layout()
    fig.savefig(out / "bode.png", dpi=120)
    plt.close(fig)
    return {"f_minus3dB_Hz": f3, "f_minus90deg_Hz": f90, "f_max_tested_Hz": float(f[-1]),
            "points": [{"f_Hz": float(a), "gain_dB": float(g), "phase_deg": float(p)} for a, (g, p) in zip(f, gp)]}


def flow_curve(out: Path) -> dict:
    stop, h = 0.4, 1e-4
    t = fmu_run.grid(stop, h)
    u_full, P_T = full_scale(), tank()
    P_S_RATED = P_T + 70 * BAR
    u = np.interp(t, [0, 0.02, 0.38, 0.4], [-u_full, -u_full, u_full, u_full])
    inputs = {"u_cmd": u, "p_S": P_S_RATED, "p_T": P_T, "p_A": P_S_RATED - 35 * BAR, "p_B": P_T + 35 * BAR}
    r = fmu_run.simulate(stop, h, inputs, output=["q_A", "x_s_rel"])
    fig, ax = plt.subplots(figsize=(6, 4))
    ramp = t >= 0.02  # after the spool has settled at -10 V
    ax.plot(u[ramp], r["q_A"][ramp] * LPM)
    ax.set_xlabel("command u_cmd (V)")
    ax.set_ylabel("q_A (l/min)")
    ax.set_title("Flow curve, 35 bar per land (slow ramp)")
    ax.grid(True)
    fig.tight_layout()
    fig.savefig(out / "flow_curve.png", dpi=120)
    plt.close(fig)
    return {"q_A_at_plus10V_lpm": float(r["q_A"][-1] * LPM), "q_A_at_minus10V_lpm": float(r["q_A"][t < 0.02][-1] * LPM)}


def fmt(x, unit, digits=2):
    return "n/a" if x is None else f"{x:.{digits}f} {unit}"


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--fmu", default=str(fmu_run.FMU), help="the FMU (default $SERVOVALVE_FMU, else target/fmu/servovalve.fmu)")
    ap.add_argument("--out", default="out")
    a = ap.parse_args()
    fmu_run.FMU = Path(a.fmu)  # every helper reads it at call time
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    try:
        fmu_run.unzipped()
    except FileNotFoundError as e:
        print(f"demo: {e}", file=sys.stderr)
        return 1

    print("demo: rated flow ...", flush=True)
    rated = rated_flow()
    print("demo: null leakage (bisection for the blocked-port pressures) ...", flush=True)
    leak = null_leakage()
    print("demo: 0-100 % step ...", flush=True)
    step = step_response(out)
    print("demo: frequency response at 5 % stroke (the sine test of servovalve bode) ...", flush=True)
    fr = bode(out)
    print("demo: flow curve ...", flush=True)
    curve = flow_curve(out)

    figures = {"fmu": str(fmu_run.FMU), "rated_flow": rated, "null_leakage": leak, "step": step,
               "small_signal_5pct": fr, "flow_curve": curve,
               "note": "Default parameters are D765-class estimates, not identified values."}
    (out / "key_figures.json").write_text(json.dumps(figures, indent=2))

    f3 = fr["f_minus3dB_Hz"]
    f90 = fr["f_minus90deg_Hz"]
    above = f"> {fr['f_max_tested_Hz']:.0f} Hz"
    rows = [
        ("rated flow, 70 bar valve drop, A joined to B", fmt(rated["q_A_lpm"], "l/min"), "19 l/min +-10 %"),
        ("static error at rated flow", fmt(rated["static_error_pct"], "% of stroke", 3), "< 1 %"),
        ("null leakage, ports blocked, 210 bar", fmt(leak["q_leak_lpm"], "l/min", 3), "0.4 to 1.2 l/min"),
        ("pilot pressures at null, p_L/p_S and p_R/p_S", f"{leak['p_L_over_p_S']:.3f}, {leak['p_R_over_p_S']:.3f}", "equal, 0.4 to 0.6"),
        ("0-100 % step: t90", fmt(step["t90_ms"], "ms"), "<= 5 ms"),
        ("0-100 % step: overshoot", fmt(step["overshoot_pct"], "%", 1), "<= 10 %"),
        ("5 % stroke: -3 dB frequency", fmt(f3, "Hz", 0) if f3 else above, "> 500 Hz"),
        ("5 % stroke: -90 deg frequency", fmt(f90, "Hz", 0) if f90 else above, "> 500 Hz"),
    ]
    w = max(len(r[0]) for r in rows)
    print(f"\n{'key figure':<{w}}  {'FMU (via fmpy)':>18}  catalogue")
    for name, value, cat in rows:
        print(f"{name:<{w}}  {value:>18}  {cat}")
    print(f"\nthe step re-blocks both ports before every communication step (largest port flow left: "
          f"{step['max_port_flow_lpm']:.1e} l/min); the frequency response is the sine test of `servovalve bode` "
          f"(load ports at (p_S + p_T) / 2; null blocking pressures p_A = {leak['p_A_bar']:.1f} bar, "
          f"p_B = {leak['p_B_bar']:.1f} bar absolute).")
    print(f"wrote {out}/key_figures.json, {out}/step.png, {out}/bode.png, {out}/flow_curve.png")
    return 0


if __name__ == "__main__":
    sys.exit(main())
