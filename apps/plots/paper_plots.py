"""Figures like the paper's figures 6-9 from the CSVs `hexapose paper --plots DIR` writes.

Run with Debian's interpreter and matplotlib: /usr/bin/python3 apps/plots/paper_plots.py DIR
Reads DIR/run1.csv and DIR/rms.csv, writes DIR/fig6-velocity-uncorrected.png,
fig7-velocity-corrected.png, fig8-displacement.png, fig9-rms.png.
"""
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from plot_csv import read_csv  # noqa: E402  (beside this script)


def velocity_figure(folder, t, run, name, title, curves):
    """One velocity-over-time figure: curves are (column, style, label)."""
    fig, ax = plt.subplots(figsize=(7, 4))
    for column, style, label in curves:
        ax.plot(t, run[column], style, label=label)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("velocity [m/s]")
    ax.set_title(title)
    ax.legend()
    ax.grid(True, alpha=0.3)
    fig.tight_layout()
    fig.savefig(os.path.join(folder, name), dpi=120)


def main(folder):
    run = read_csv(os.path.join(folder, "run1.csv"))
    rms = read_csv(os.path.join(folder, "rms.csv"))
    t = run["t"]
    mm = lambda xs: [1e3 * x for x in xs]  # noqa: E731

    velocity_figure(
        folder, t, run, "fig6-velocity-uncorrected.png", "Fig. 6 analogue: velocity without correction (run 1)",
        [("v_true", "k", "truth (laser-like)"), ("v_none", "r", "integrated, no correction")])
    velocity_figure(
        folder, t, run, "fig7-velocity-corrected.png", "Fig. 7 analogue: velocity with correction (run 1)",
        [("v_true", "k", "truth"), ("v_linear", "b--", "velocity reconstruction, eqs. (8)-(9)"),
         ("v_full", "g:", "FIR + bias model + reconstruction")])

    fig, (top, bottom) = plt.subplots(2, 1, figsize=(7, 7), sharex=True)
    top.plot(t, mm(run["x_true"]), "k", label="truth")
    top.plot(t, mm(run["x_none"]), "r", label="no correction")
    top.plot(t, mm(run["x_full"]), "g--", label="FIR + bias model + reconstruction")
    top.set_ylabel("displacement [mm]")
    top.set_title("Fig. 8 analogue: displacement without / with correction (run 1)")
    top.legend()
    top.grid(True, alpha=0.3)
    um = lambda xs: [1e6 * (x - y) for x, y in zip(xs, run["x_true"])]  # noqa: E731
    bottom.plot(t, um(run["x_linear"]), "b", label="(2) reconstruction")
    bottom.plot(t, um(run["x_full"]), "g", label="(3) paper's full chain")
    bottom.plot(t, um(run["x_smoother"]), "m", label="(4) smoother")
    bottom.plot(t, um(run["x_encoder_aided"]), "c", label="(5) encoder-aided")
    bottom.plot(t, um(run["x_encoder"]), color="0.5", label="encoder alone")
    bottom.set_xlabel("t [s]")
    bottom.set_ylabel("error [um]")
    bottom.legend(fontsize=8)
    bottom.grid(True, alpha=0.3)
    fig.tight_layout()
    fig.savefig(os.path.join(folder, "fig8-displacement.png"), dpi=120)

    labels = ["(1) none", "(2) recon.", "(3) full", "(4) smoother", "(5) enc.-aided", "encoder"]
    fig, ax = plt.subplots(figsize=(7, 4))
    x = range(len(rms["row"]))
    ax.bar([i - 0.2 for i in x], mm(rms["rms_m"]), width=0.4, label="hexapose (simulated)")
    paper = [p * 1e3 if p > 0 else 0.0 for p in rms["paper_rms_m"]]
    ax.bar([i + 0.2 for i in x], paper, width=0.4, label="paper (measured)")
    ax.set_yscale("log")
    ax.set_xticks(list(x))
    ax.set_xticklabels(labels[: len(rms["row"])], rotation=15)
    ax.set_ylabel("RMS displacement error [mm]")
    ax.set_title("Fig. 9 analogue: RMS error of each correction")
    ax.legend()
    ax.grid(True, axis="y", alpha=0.3)
    fig.tight_layout()
    fig.savefig(os.path.join(folder, "fig9-rms.png"), dpi=120)


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit("usage: paper_plots.py DIR")
    main(sys.argv[1])
