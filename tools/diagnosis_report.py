"""The diagnosis report of the main job (issue 10, item 6): what the simulation gets wrong,
the cause, the fitted parameters, and the gain, per amplitude, with the extended model
re-simulated through the packaged FMU.

Inputs: a data set folder (dataset.json and its frequency responses), the JSON that
`servovalve diagnose --json` wrote, and the parameter set it wrote (`--params-out x.json`).
The base model ("before") is the FMU with its start values; the extended model ("after")
is the FMU with the diagnosis' parameter set applied as start values, exactly as a user
would load it. Both are run through fmpy with the sweep's sine test (sweeplib.sinetest:
the reference test, held midpoint command, position as recorded through the sensor) at
every measured point: an independent path from the diagnosis' own fast native tests, so
the report also shows how well the FMU reproduces what the diagnosis predicted.

Per amplitude: the validity frequency (the paper's criterion, within 0.5 dB and 6 deg up
to the last frequency before the first point outside), RMS errors over all points and over
the held-out band, before and after, and the Bode plot of data, base and extended model.
Writes report.md, report.html (figures embedded) and report.json into the output folder.

Usage: python tools/diagnosis_report.py --data DIR --diagnosis diag.json --params set.json --out DIR
"""
from __future__ import annotations

import argparse
import base64
import csv
import html
import io
import json
import math
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

import sweep  # noqa: E402

GAIN_TOL_DB, PHASE_TOL_DEG = 0.5, 6.0


def read_fr(folder: Path) -> tuple[dict, list]:
    meta = json.loads((folder / "dataset.json").read_text())
    out = []
    for fr in meta.get("frequency_response", []):
        with open(folder / fr["file"], newline="") as f:
            rows = [r for r in csv.DictReader(f)]
        pts = [(float(r["frequency_Hz"]), float(r["gain_dB"]), float(r["phase_deg"])) for r in rows]
        supply = float(fr.get("supply_pressure_Pa", meta["supply_pressure_Pa"]))
        out.append(((float(fr["amplitude_pct"]), supply), sorted(pts)))
    return meta, out


def same_point(key, h, several_supplies):
    """Whether held-out point `h` of the diagnosis' JSON is at response `key` = (amplitude,
    supply as in the manifest); the JSON's supply is absolute, the manifest's may be gauge
    (1 bar apart), so supplies match within 2 bar, and only when the set has several."""
    amp, supply = key
    if h["amplitude_pct"] != amp:
        return False
    return not several_supplies or abs(h.get("supply_pressure_Pa", supply) - supply) < 2e5


def simulate(amplitudes, freqs, params, supply, tank, fmu):
    df = sweep.sweep(amplitudes=amplitudes, frequencies=freqs, params=params, supply=supply, tank=tank,
                     fmu=fmu, jobs=2, progress=False)
    return {a: sorted(zip(g["frequency_Hz"], g["gain_dB"], g["phase_deg"]))
            for a, g in df.groupby("amplitude_pct")}


def on_branch(meas, sim):
    """The simulated phase moved by whole turns onto the measured branch at the first point."""
    shift = 360.0 * round((meas[0][2] - sim[0][2]) / 360.0)
    return [(f, g, p + shift) for f, g, p in sim]


def errors(meas, sim):
    return [(f, gs - gm, ps - pm) for (f, gm, pm), (_, gs, ps) in zip(meas, sim)]


def validity(errs):
    """(valid up to Hz, first violation Hz) by the paper's criterion."""
    last = None
    for f, g, p in errs:
        if abs(g) > GAIN_TOL_DB or abs(p) > PHASE_TOL_DEG:
            return last, f
        last = f
    return last, None


def rms(v):
    v = list(v)
    return math.sqrt(sum(x * x for x in v) / len(v)) if v else float("nan")


def bode_png(a, meas, base, ext, held_from, chosen) -> bytes:
    fig, ax = plt.subplots(2, 1, figsize=(7, 6), sharex=True)
    for data, style, label in ((meas, "ko", "data"), (base, "C0-", "base model (FMU start values)"),
                               (ext, "C3--", f"extended model: {chosen} (FMU, fitted set)")):
        f = [x[0] for x in data]
        ax[0].semilogx(f, [x[1] for x in data], style, label=label, ms=4)
        ax[1].semilogx(f, [x[2] for x in data], style, ms=4)
    for x in ax:
        if held_from is not None:
            x.axvspan(held_from, meas[-1][0] * 1.05, color="0.9", label=None)
        x.grid(True, which="both", alpha=0.3)
    ax[0].set_ylabel("gain (dB)")
    ax[1].set_ylabel("phase (deg)")
    ax[1].set_xlabel("frequency (Hz); shaded: held out of the fit")
    ax[0].set_title(f"{a:g} % stroke")
    ax[0].legend(fontsize=8)
    buf = io.BytesIO()
    fig.tight_layout()
    fig.savefig(buf, format="png", dpi=90)
    plt.close(fig)
    return buf.getvalue()


def fmt(v, spec=".3f"):
    return "-" if v is None or (isinstance(v, float) and not math.isfinite(v)) else format(v, spec)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--data", required=True, type=Path)
    ap.add_argument("--diagnosis", required=True, type=Path)
    ap.add_argument("--params", required=True, type=Path)
    ap.add_argument("--out", required=True, type=Path)
    ap.add_argument("--fmu", default=None)
    a = ap.parse_args(argv)
    meta, frs = read_fr(a.data)
    d = json.loads(a.diagnosis.read_text())
    pset = json.loads(a.params.read_text())
    params = {p["name"]: p["value"] for p in pset["parameters"]}
    tank = meta["tank_pressure_Pa"]
    supplies = sorted({key[1] for key, _ in frs})
    several = len(supplies) > 1
    freqs = sorted({f for _, pts in frs for f, _, _ in pts})
    print(f"diagnosis report: re-simulating {len(frs)} x {len(freqs)} points through the FMU, base and extended",
          file=sys.stderr)
    base, ext = {}, {}
    for supply in supplies:
        amps = [key[0] for key, _ in frs if key[1] == supply]
        for sims, p in ((base, {}), (ext, params)):
            for amp, v in simulate(amps, freqs, p, supply, tank, a.fmu).items():
                sims[(amp, supply)] = v
    held_points = d["held_out_gain"]["points"]
    chosen = d["extended_model"]
    a.out.mkdir(parents=True, exist_ok=True)
    rows, figs = [], []

    def held_at(key, f):
        return [h for h in held_points if h["frequency_Hz"] == f and same_point(key, h, several)]

    for key, meas in frs:
        amp, supply = key
        mf = [p[0] for p in meas]
        b = on_branch(meas, [p for p in base[key] if p[0] in mf])
        e = on_branch(meas, [p for p in ext[key] if p[0] in mf])
        eb, ee = errors(meas, b), errors(meas, e)
        hb = [x for x in eb if held_at(key, x[0])]
        he = [x for x in ee if held_at(key, x[0])]
        row = {
            "amplitude_pct": amp, "supply_pressure_Pa": supply,
            "valid_up_to_Hz_before": validity(eb)[0], "first_violation_Hz_before": validity(eb)[1],
            "valid_up_to_Hz_after": validity(ee)[0], "first_violation_Hz_after": validity(ee)[1],
            "rms_dB_before": rms(x[1] for x in eb), "rms_deg_before": rms(x[2] for x in eb),
            "rms_dB_after": rms(x[1] for x in ee), "rms_deg_after": rms(x[2] for x in ee),
            "held_rms_dB_before": rms(x[1] for x in hb), "held_rms_deg_before": rms(x[2] for x in hb),
            "held_rms_dB_after": rms(x[1] for x in he), "held_rms_deg_after": rms(x[2] for x in he),
        }
        rows.append(row)
        held_from = min((x[0] for x in hb), default=None)
        png = bode_png(amp, meas, b, e, held_from, chosen)
        name = f"bode_{amp:03.0f}_{supply / 1e5:.1f}bar.png" if several else f"bode_{amp:03.0f}.png"
        (a.out / name).write_bytes(png)
        figs.append((amp, name, png))
    # The FMU against the diagnosis' own prediction of the extended model's held-out errors.
    agree = []
    for key, meas in frs:
        e = on_branch(meas, [p for p in ext[key] if p[0] in [m[0] for m in meas]])
        for (f, g, p) in errors(meas, e):
            for h in held_at(key, f):
                if h["after_gain_error_dB"] is not None:
                    agree.append((abs(g - h["after_gain_error_dB"]), abs(p - h["after_phase_error_deg"])))
    fmu_vs_native = (max((x[0] for x in agree), default=float("nan")), max((x[1] for x in agree), default=float("nan")))

    md = report_md(d, meta, rows, figs, fmu_vs_native, params)
    (a.out / "report.md").write_text(md)
    (a.out / "report.html").write_text(report_html(md, figs))
    (a.out / "report.json").write_text(json.dumps({
        "data_set": meta.get("name"), "synthetic": meta.get("synthetic", False), "extended_model": chosen,
        "verdict": d["verdict"], "amplitudes": rows, "parameter_set": pset["parameters"],
        "fmu_vs_native_held_out_max": {"gain_dB": fmu_vs_native[0], "phase_deg": fmu_vs_native[1]},
    }, indent=2) + "\n")
    print(f"diagnosis report: {a.out / 'report.md'}, {a.out / 'report.html'}", file=sys.stderr)
    for r in rows:
        print(f"  {r['amplitude_pct']:5g} %: valid up to {fmt(r['valid_up_to_Hz_before'], '.0f')} Hz -> "
              f"{fmt(r['valid_up_to_Hz_after'], '.0f')} Hz; RMS {r['rms_dB_before']:.2f} dB / {r['rms_deg_before']:.1f} deg -> "
              f"{r['rms_dB_after']:.2f} dB / {r['rms_deg_after']:.1f} deg")
    return 0


def report_md(d, meta, rows, figs, agree, params) -> str:
    s = []
    s.append(f"# Diagnosis: {meta.get('name', '')}\n")
    if meta.get("synthetic"):
        s.append("**SYNTHETIC DATA**: this data set was generated by a model, not measured on a bench.\n")
    s.append(f"Split: {d['split']} ({d['n_train']} training, {d['n_held_out']} held-out points). "
             f"Criterion {d['criterion']}, clear margin {d['margin']}.\n")
    s.append("## What is wrong, per amplitude (before -> after, through the FMU)\n")
    s.append("| amplitude | valid up to (Hz) before | after | RMS before (dB / deg) | after | held-out RMS before | after |")
    s.append("|---|---|---|---|---|---|---|")
    for r in rows:
        s.append(f"| {r['amplitude_pct']:g} % | {fmt(r['valid_up_to_Hz_before'], '.0f')} | {fmt(r['valid_up_to_Hz_after'], '.0f')} "
                 f"| {r['rms_dB_before']:.2f} / {r['rms_deg_before']:.1f} | {r['rms_dB_after']:.2f} / {r['rms_deg_after']:.1f} "
                 f"| {fmt(r['held_rms_dB_before'], '.2f')} / {fmt(r['held_rms_deg_before'], '.1f')} "
                 f"| {fmt(r['held_rms_dB_after'], '.2f')} / {fmt(r['held_rms_deg_after'], '.1f')} |")
    s.append("\nValid up to: the last frequency before the first point outside 0.5 dB / 6 deg (the paper's criterion).\n")
    s.append("## The cause\n")
    s.append(f"**Verdict**: {d['explanation']}\n")
    if d.get("separating_test"):
        s.append(f"**To separate the look-alikes**: {d['separating_test']}\n")
    v = d.get("verdict", {})
    if v.get("kind") == "partly_explained":
        s.append(f"**Partly explained** (no cause named; the ranking alone said {v.get('ranking_verdict')}): "
                 f"{v.get('model')} leaves {fmt(v.get('train_rms_dB'))} dB / {fmt(v.get('train_rms_deg'), '.2f')} deg on the training band "
                 f"({fmt(v.get('train_ratio'), '.1f')} x the noise) and {fmt(v.get('held_out_rms_dB'))} dB / {fmt(v.get('held_out_rms_deg'), '.2f')} deg "
                 f"held out ({fmt(v.get('held_out_ratio'), '.1f')} x its predictive uncertainty; at most {v.get('fit_ratio_limit')} each).\n")
        s.append("| closest candidate | criterion vs base | train RMS dB / deg | held-out RMS dB / deg |")
        s.append("|---|---|---|---|")
        for c in v.get("closest", []):
            s.append(f"| {c['id']} | {fmt(c['vs_base'], '+.1f')} | {fmt(c['train_rms_dB'])} / {fmt(c['train_rms_deg'], '.2f')} "
                     f"| {fmt(c['held_out_rms_dB'])} / {fmt(c['held_out_rms_deg'], '.2f')} |")
        s.append("")
    advice = d.get("test_advice")
    if advice and advice.get("resolves"):
        s.append(f"**A further test**: {advice['test']}: {advice['resolves']}.\n")
    elif advice:
        now = ", ".join(f"{p['name']} +-{100 * p['half_width_95_relative_now']:.1f} %" for p in advice["parameters"])
        later = ", ".join(f"{p['name']} +-{100 * p['half_width_95_relative_with_test']:.1f} %" for p in advice["parameters"])
        s.append(f"**A further test**: these data determine only {now} (95 %); adding {advice['test']} "
                 f"would determine {later} (predicted at the fitted values, to first order).\n")
    limits = d.get("detection_limits", [])
    if limits:
        items = [f"{l['effect']} ({l['parameter']}) {l['direction']} {l['limit']:.3g} {l['unit']}" if l.get("limit") is not None
                 else f"{l['effect']} ({l['parameter']}): not within its range" for l in limits]
        s.append("**Detection limits** (at the calibrated base): these data would have shown " + ", ".join(items) + ".\n")
    s.append("Ranked candidates (training criterion; held-out RMS of each extended model):\n")
    s.append("| rank | candidate | criterion vs best | train RMS dB / deg | held-out RMS dB / deg | fitted |")
    s.append("|---|---|---|---|---|---|")
    best = d["candidates"][0]["criterion"]
    for i, c in enumerate(d["candidates"]):
        fitted = ", ".join(f"{p['name']} = {p['value']:.4g}" for p in c["parameters"])
        s.append(f"| {i + 1} | {c['id']} | {c['criterion'] - best:+.1f} | {fmt(c['train_rms_dB'])} / {fmt(c['train_rms_deg'], '.2f')} "
                 f"| {fmt(c['held_out_rms_dB'])} / {fmt(c['held_out_rms_deg'], '.2f')} | {fitted} |")
    per_amp = d.get("per_amplitude", [])
    if per_amp:
        s.append("\nPer amplitude (training residuals of each amplitude alone, criterion against the base):\n")
        s.append("| amplitude | best | its criterion vs base | runner-up |")
        s.append("|---|---|---|---|")
        for p in per_amp:
            s.append(f"| {p['amplitude_pct']:g} % | {p['best']} | {p['vs_base']:+.1f} | {p.get('runner_up', '-')} |")
    s.append("\n## Fitted parameters (95 % intervals)\n")
    chosen = next((c for c in d["candidates"] if c["id"] == d["extended_model"]), None)
    cal = d.get("calibration", {})
    if chosen is not None and chosen["parameters"]:
        s.append(f"| parameter | start | fitted | interval | with the uncalibrated base parameters' uncertainty ({100 * d.get('base_uncertainty', 0):.0f} % each, assumed) |")
        s.append("|---|---|---|---|---|")
        for p in chosen["parameters"]:
            ci = f"[{p['ci_low']:.4g}, {p['ci_high']:.4g}]" if p.get("ci_low") is not None else ("at its bound" if p["at_bound"] else ("undetermined" if chosen.get("intervals", True) else "not computed"))
            cb = f"[{p['ci_with_base_low']:.4g}, {p['ci_with_base_high']:.4g}]" if p.get("ci_with_base_low") is not None else "-"
            s.append(f"| {p['name']} ({p['unit']}) | {p['start']:.4g} | {p['value']:.4g} | {ci} | {cb} |")
    else:
        s.append("No parameter fitted.\n")
    if cal.get("leakage_calibrated"):
        s.append("\nMetering parameters from the leakage curve: " + ", ".join(f"{p['name']} = {p['value']:.4g} {p['unit']}" for p in cal["leakage_calibrated"]) + ".\n")
    if cal.get("identifiability"):
        s.append("\nIdentifiability of the base parameters on this data set:\n")
        s.append("| parameter | RMS change for 10 % (dB) | independent part | decision |")
        s.append("|---|---|---|---|")
        for b in cal["identifiability"]:
            s.append(f"| {b['name']} | {fmt(b['rms_dB_for_10pct'])} | {100 * b['independence']:.0f} % | {b['reason']} |")
    if cal.get("start_set_off_if_others_nominal"):
        s.append("\nOff **only if** the uncalibrated base parameters are at their start values (with their assumed uncertainty the change may stand in for one of them): " + ", ".join(f"{o['name']} {o['change_pct']:+.1f} % [{o['ci_low_pct']:+.1f}, {o['ci_high_pct']:+.1f}]" for o in cal["start_set_off_if_others_nominal"]) + ".\n")
    if cal.get("start_set_off"):
        s.append("\n**The start set is off** (95 % interval of the change, including the assumed uncertainty of the uncalibrated base parameters) in: " + ", ".join(f"{o['name']} {o['change_pct']:+.1f} % [{o['ci_low_pct']:+.1f}, {o['ci_high_pct']:+.1f}]" for o in cal["start_set_off"]) + ".\n")
    s.append("\n## The gain\n")
    g = d["held_out_gain"]
    s.append(f"Held-out band (native fast sine tests of the diagnosis): RMS {g['rms_before_dB']:.3f} dB / {g['rms_before_deg']:.2f} deg "
             f"-> {g['rms_after_dB']:.3f} dB / {g['rms_after_deg']:.2f} deg.\n")
    s.append(f"The packaged FMU with the written parameter set reproduces the diagnosis' held-out errors of the extended model "
             f"to {fmt(agree[0])} dB / {fmt(agree[1], '.2f')} deg at most (reference sine test through fmpy against the native fast test).\n")
    s.append("Parameter set written (start values for the FMU): " + ", ".join(f"{k} = {v:.6g}" for k, v in params.items()) + ".\n")
    for amp, name, _ in figs:
        s.append(f"\n![Bode plot at {amp:g} %]({name})\n")
    return "\n".join(s) + "\n"


def report_html(md: str, figs) -> str:
    """A self-contained page: the Markdown's text, its tables as tables, figures embedded."""
    imgs = {name: base64.b64encode(png).decode() for _, name, png in figs}
    out = ["<!DOCTYPE html><html><head><meta charset='utf-8'><title>Diagnosis</title>",
           "<style>body{font-family:sans-serif;max-width:60em;margin:auto}table{border-collapse:collapse}"
           "td,th{border:1px solid #ccc;padding:2px 6px;font-size:90%}</style></head><body>"]
    table = []

    def flush():
        if table:
            out.append("<table>")
            for i, r in enumerate(table):
                if i == 1:
                    continue
                cells = [c.strip() for c in r.strip().strip("|").split("|")]
                tag = "th" if i == 0 else "td"
                out.append("<tr>" + "".join(f"<{tag}>{html.escape(c)}</{tag}>" for c in cells) + "</tr>")
            out.append("</table>")
            table.clear()

    for line in md.splitlines():
        if line.startswith("|"):
            table.append(line)
            continue
        flush()
        if line.startswith("# "):
            out.append(f"<h1>{html.escape(line[2:])}</h1>")
        elif line.startswith("## "):
            out.append(f"<h2>{html.escape(line[3:])}</h2>")
        elif line.startswith("!["):
            name = line[line.index("(") + 1:line.index(")")]
            out.append(f"<p><img src='data:image/png;base64,{imgs[name]}' alt='{html.escape(name)}'></p>")
        elif line.strip():
            text = html.escape(line)
            while "**" in text:
                text = text.replace("**", "<b>", 1).replace("**", "</b>", 1)
            out.append(f"<p>{text}</p>")
    flush()
    out.append("</body></html>")
    return "\n".join(out) + "\n"


if __name__ == "__main__":
    sys.exit(main())
