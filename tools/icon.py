"""Draws the four FMUs' icons (tools/fmu-pack/icons/<model>.png, 128 x 128 px), the FMI 2.0
`model.png` an importer shows for the block: ISO 1219-style symbols of a servovalve (a
4/3 proportional valve with its torque motor), a double-acting cylinder, a pump with its
relief valve, and a controller block. Run once after a change; the PNGs are committed and
fmu-pack packs them.

    python tools/icon.py
"""
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.patches import Circle, FancyArrow, Polygon, Rectangle  # noqa: E402

OUT = Path(__file__).resolve().parent / "fmu-pack" / "icons"
LW = 2.2


def canvas():
    fig = plt.figure(figsize=(1.28, 1.28), dpi=100)
    ax = fig.add_axes([0, 0, 1, 1])
    ax.set_xlim(0, 100)
    ax.set_ylim(0, 100)
    ax.axis("off")
    return fig, ax


def servovalve(ax):
    # Three envelopes, the middle one (null) closed; arrows in the outer ones.
    for k in range(3):
        ax.add_patch(Rectangle((14 + 24 * k, 34), 24, 30, fill=False, lw=LW))
    # Parallel flow paths (P to A, B to T) in one outer envelope, crossed in the other.
    ax.add_patch(FancyArrow(20, 38, 0, 20, width=0.8, head_width=5, head_length=5, color="k"))
    ax.add_patch(FancyArrow(32, 62, 0, -20, width=0.8, head_width=5, head_length=5, color="k"))
    for x in (42, 56):  # closed ports of the null position
        ax.plot([x, x], [58, 64], "k", lw=LW)
        ax.plot([x - 3, x + 3], [58, 58], "k", lw=LW)
    ax.add_patch(FancyArrow(66, 38, 16, 22, width=0.8, head_width=5, head_length=5, color="k"))
    ax.add_patch(FancyArrow(82, 38, -16, 22, width=0.8, head_width=5, head_length=5, color="k"))
    for x in (44, 56):  # A, B above; P, T below
        ax.plot([x, x], [64, 76], "k", lw=LW)
        ax.plot([x, x], [22, 34], "k", lw=LW)
    ax.text(44, 80, "A", ha="center", fontsize=8)
    ax.text(56, 80, "B", ha="center", fontsize=8)
    ax.text(44, 12, "P", ha="center", fontsize=8)
    ax.text(56, 12, "T", ha="center", fontsize=8)
    # Torque motor (a box with the proportional arrow) and the return spring.
    ax.add_patch(Rectangle((2, 40), 12, 18, fill=False, lw=LW))
    ax.add_patch(FancyArrow(3, 42, 10, 14, width=0.5, head_width=3, head_length=3, color="k"))
    ax.plot([86, 90, 94, 98], [49, 55, 43, 49], "k", lw=LW)
    # Proportional (continuous) valve: lines above and below the envelopes.
    ax.plot([14, 86], [68, 68], "k", lw=1.2)
    ax.plot([14, 86], [30, 30], "k", lw=1.2)


def cylinder(ax):
    ax.add_patch(Rectangle((10, 38), 62, 26, fill=False, lw=LW))
    ax.plot([40, 40], [38, 64], "k", lw=4)
    ax.plot([40, 94], [51, 51], "k", lw=4)
    for x in (18, 64):
        ax.plot([x, x], [24, 38], "k", lw=LW)
    ax.text(18, 12, "A", ha="center", fontsize=9)
    ax.text(64, 12, "B", ha="center", fontsize=9)
    ax.add_patch(FancyArrow(80, 76, 14, 0, width=0.8, head_width=5, head_length=5, color="k"))
    ax.text(72, 80, "F_L", fontsize=8)


def supply(ax):
    ax.add_patch(Circle((40, 50), 20, fill=False, lw=LW))
    ax.add_patch(Polygon([[40, 70], [34, 60], [46, 60]], closed=True, color="k"))
    ax.plot([40, 40], [70, 88], "k", lw=LW)
    ax.plot([40, 40], [30, 14], "k", lw=LW)
    ax.plot([28, 52], [14, 14], "k", lw=LW)
    # Relief valve: a box with an offset arrow and a spring, from P to tank.
    ax.add_patch(Rectangle((68, 40), 18, 28, fill=False, lw=LW))
    ax.add_patch(FancyArrow(73, 46, 0, 16, width=0.6, head_width=4, head_length=4, color="k"))
    ax.plot([40, 77, 77], [80, 80, 68], "k", lw=1.6)
    ax.plot([77, 77, 52], [40, 14, 14], "k", lw=1.6)
    ax.text(42, 92, "P", fontsize=9)


def controller(ax):
    ax.add_patch(Rectangle((20, 28), 60, 44, fill=False, lw=LW))
    ax.text(50, 50, "PID", ha="center", va="center", fontsize=15, weight="bold")
    ax.add_patch(FancyArrow(2, 50, 14, 0, width=0.8, head_width=5, head_length=4, color="k"))
    ax.add_patch(FancyArrow(80, 50, 14, 0, width=0.8, head_width=5, head_length=4, color="k"))
    ax.text(4, 58, "x", fontsize=9)
    ax.text(84, 58, "u", fontsize=9)


def main():
    OUT.mkdir(parents=True, exist_ok=True)
    for name, draw in (("servovalve", servovalve), ("cylinder", cylinder), ("supply", supply),
                       ("controller", controller)):
        fig, ax = canvas()
        draw(ax)
        fig.savefig(OUT / f"{name}.png", dpi=100, metadata={"Software": None})
        plt.close(fig)
        print(f"wrote {OUT / f'{name}.png'}")


if __name__ == "__main__":
    main()
