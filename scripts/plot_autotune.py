#!/usr/bin/python3
"""The figure of a scripts/autotune search: DIR/autotune.png, every completed trial in two
projections of its three objectives (aux path against % occluded, coloured by K · H; K · H
against aux path, coloured by % occluded), the Pareto set ringed, best.json starred and the base
configuration (trial 0, when it lay in the search space) marked.
  /usr/bin/python3 scripts/plot_autotune.py DIR"""
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.colors import LogNorm  # noqa: E402


def projection(ax, trials, pareto, best, x, y, colour, cmap, norm, labels):
    xs = [t[x] for t in trials]
    ys = [t[y] for t in trials]
    sc = ax.scatter(xs, ys, c=[t[colour] for t in trials], cmap=cmap, norm=norm, s=30, zorder=3)
    front = [t for t in trials if t["number"] in pareto]
    ax.scatter([t[x] for t in front], [t[y] for t in front], facecolors="none", edgecolors="black",
               s=110, lw=1.2, zorder=4, label="Pareto set (all three objectives)")
    ax.scatter([best[x]], [best[y]], marker="*", s=260, color="crimson", edgecolors="black", zorder=5,
               label=f"best.json (trial {best['number']})")
    base = [t for t in trials if t.get("base")]
    if base:
        ax.scatter([base[0][x]], [base[0][y]], marker="s", s=70, facecolors="none", edgecolors="crimson",
                   lw=1.5, zorder=5, label="base configuration")
    ax.set_xlabel(labels[x])
    ax.set_ylabel(labels[y])
    ax.figure.colorbar(sc, ax=ax, label=labels[colour])
    ax.legend(fontsize=7)


def autotune_figure(out_dir):
    with open(os.path.join(out_dir, "trials.json")) as f:
        doc = json.load(f)
    with open(os.path.join(out_dir, "pareto.json")) as f:
        pareto = json.load(f)
    trials = [t for t in doc["trials"] if t["state"] == "complete"]
    pruned = len(doc["trials"]) - len(trials)
    best = next(t for t in trials if t["number"] == pareto["best"])
    s = doc["settings"]
    labels = {"path_length_m": "aux path length (m), mean", "occluded_percent": "% of time occluded, mean",
              "compute": "K · H (sample-steps per UAV and control step)"}
    compute = [t["compute"] for t in trials]
    compute_norm = LogNorm(vmin=min(compute), vmax=max(max(compute), min(compute) * 2))
    fig, axes = plt.subplots(1, 2, figsize=(13, 5.2))
    projection(axes[0], trials, set(pareto["pareto"]), best, "path_length_m", "occluded_percent", "compute",
               "viridis", compute_norm, labels)
    projection(axes[1], trials, set(pareto["pareto"]), best, "compute", "path_length_m", "occluded_percent",
               "magma_r", None, labels)
    axes[1].set_xscale("log")
    axes[1].axvline(pareto["compute_cap"], color="grey", ls="--", lw=1)
    fig.suptitle(f"autotune ({s['sampler']}): {len(trials)} trials ({pruned} pruned not shown), "
                 f"{', '.join(os.path.basename(x) for x in s['scenarios'])}, seeds 1..{s['seeds']}; "
                 f"dashed: best.json's compute cap", fontsize=9)
    fig.tight_layout()
    fig.savefig(os.path.join(out_dir, "autotune.png"), dpi=100)
    plt.close(fig)


if __name__ == "__main__":
    if len(sys.argv) != 2:
        print(__doc__.strip().splitlines()[-1].strip(), file=sys.stderr)
        sys.exit(2)
    autotune_figure(sys.argv[1])
