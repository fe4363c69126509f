"""Figures of the closed loop from the CSV `hexapose estimate --closed-loop --plots DIR` writes.

Run with Debian's interpreter and matplotlib: /usr/bin/python3 apps/plots/closed_loop_plots.py DIR
Reads DIR/closed_loop.csv, writes DIR/closed-loop-path.png (commanded, uncorrected and corrected
TCP paths in the x-y plane of b, the deviations magnified so that micrometres show) and
DIR/closed-loop-error.png (distance of the true TCP from the commanded TCP over time, and the
strut corrections applied).
"""
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from plot_csv import read_csv  # noqa: E402  (beside this script)


def main(folder):
    c = read_csv(os.path.join(folder, "closed_loop.csv"))
    t = c["t"]
    um = 1e6

    # Paths: the commanded path plus each deviation magnified by `gain`.
    dev = [e for e in c["err_uncorrected"] + c["err_corrected"] if not math.isnan(e)]
    span = max(max(c["x_cmd"]) - min(c["x_cmd"]), max(c["y_cmd"]) - min(c["y_cmd"]), 1e-3)
    gain = max(1.0, 0.05 * span / max(max(dev), 1e-9))
    fig, ax = plt.subplots(figsize=(7, 6))
    ax.plot(c["x_cmd"], c["y_cmd"], "k-", lw=1.0, label="commanded")
    for name, style in (("uncorrected", "r-"), ("corrected", "b-")):
        x = [xc + gain * (xv - xc) for xc, xv in zip(c["x_cmd"], c["x_" + name])]
        y = [yc + gain * (yv - yc) for yc, yv in zip(c["y_cmd"], c["y_" + name])]
        ax.plot(x, y, style, lw=0.8, label=f"{name} (deviation x{gain:.0f})")
    ax.set_xlabel("x in b [m]")
    ax.set_ylabel("y in b [m]")
    ax.set_aspect("equal", adjustable="datalim")
    ax.legend()
    ax.set_title("TCP path: commanded, uncorrected, corrected")
    fig.tight_layout()
    fig.savefig(os.path.join(folder, "closed-loop-path.png"), dpi=120)
    plt.close(fig)

    fig, (a1, a2) = plt.subplots(2, 1, figsize=(9, 7), sharex=True)
    a1.plot(t, [e * um for e in c["err_uncorrected"]], "r-", lw=0.8, label="uncorrected (open loop)")
    a1.plot(t, [e * um for e in c["err_corrected"]], "b-", lw=0.8, label="corrected (closed loop)")
    a1.set_ylabel("|TCP - commanded| [um]")
    a1.legend()
    a1.grid(True, alpha=0.3)
    for k in range(1, 7):
        a2.plot(t, [d * um for d in c[f"dl{k}"]], lw=0.8, label=f"strut {k}")
    a2.set_xlabel("t [s]")
    a2.set_ylabel("strut correction [um]")
    a2.legend(ncol=3, fontsize=8)
    a2.grid(True, alpha=0.3)
    fig.tight_layout()
    fig.savefig(os.path.join(folder, "closed-loop-error.png"), dpi=120)
    plt.close(fig)


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit("usage: closed_loop_plots.py DIR")
    main(sys.argv[1])
