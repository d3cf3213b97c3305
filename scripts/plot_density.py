"""fig_density.png from a density sweep of the forest family (`sightline sweep --scenarios forest
--param density=...`): % of time occluded against the density for each variant that ran, the
mean over instances with its 95% Student-t band."""
import json
import os
import re

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import sys  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from autotune_runs import summary  # noqa: E402  (the engine's mean and 95% t interval)

COLORS = ["tab:red", "tab:green", "tab:orange", "tab:blue", "tab:purple", "tab:brown", "tab:pink", "tab:gray"]
NAME = re.compile(r"^(?P<family>[^\[]+)\[density=(?P<density>[^\],]+)\]$")


def runs_by_density(sweep_dir):
    """{variant: {density: [occluded_percent per seed, in seed order]}} from the runs files."""
    out = {}
    for name in sorted(os.listdir(sweep_dir)):
        if not (name.startswith("runs") and name.endswith(".jsonl")):
            continue
        with open(os.path.join(sweep_dir, name)) as f:
            for line in f:
                if not line.strip():
                    continue
                r = json.loads(line)
                m = NAME.match(r["scenario"])
                if m is None:
                    continue
                cell = out.setdefault(r["variant"], {}).setdefault(float(m["density"]), {})
                cell[r["seed"]] = r["occluded_percent"]
    return {v: {d: [x for _, x in sorted(seeds.items())] for d, seeds in cells.items()} for v, cells in out.items()}


def mean_ci(xs):
    """The mean and the half-width of its 95% interval, as the tables compute them (0 below two)."""
    s = summary(xs)
    return s["mean"], 0.0 if s["ci95_low"] is None else s["mean"] - s["ci95_low"]


def density_figure(sweep_dir, out_png):
    data = runs_by_density(sweep_dir)
    if not data:
        raise SystemExit(f"plot.py density: no runs of a family with a density parameter in {sweep_dir}")
    fig, ax = plt.subplots(figsize=(6.4, 4.2))
    n = 0
    # Every variant that ran, by name, so that a variant keeps its colour from run to run.
    for i, variant in enumerate(sorted(data)):
        color, label = COLORS[i % len(COLORS)], variant
        ds = sorted(data[variant])
        stats_ = [mean_ci(data[variant][d]) for d in ds]
        means = np.array([m for m, _ in stats_])
        half = np.array([h for _, h in stats_])
        n = max(n, max(len(data[variant][d]) for d in ds))
        ax.plot(ds, means, "o-", color=color, label=label)
        ax.fill_between(ds, means - half, means + half, color=color, alpha=0.2, lw=0)
    ax.set_xscale("log", base=2)
    ticks = sorted({d for cells in data.values() for d in cells})
    ax.set_xticks(ticks, [f"{d:g}" for d in ticks])
    ax.minorticks_off()
    ax.set_xlabel("tree density (trees per m³ of the 26 × 16 × 8 m region)")
    ax.set_ylabel("% of time occluded (any aux UAV)")
    ax.set_ylim(bottom=0)
    ax.grid(alpha=0.3)
    ax.legend()
    ax.set_title(f"Occlusion against forest density: mean and 95% CI over {n} instances")
    fig.tight_layout()
    fig.savefig(out_png, dpi=120)
    plt.close(fig)
