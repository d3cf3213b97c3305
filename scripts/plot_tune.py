"""Figures of a `sightline tune` grid (tune.json): per metric a heatmap over the two axes that
vary (one panel per value of any further axis; a bar chart when one axis varies), each cell's
mean with its 95% CI under it and cells whose paired difference to the reference cell is not
significant hatched; and tune_pareto.png, aux path length against % occluded."""
import itertools
import json
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.colors import LogNorm  # noqa: E402

METRICS = [("path_length_m", "aux path length (m), lower is better"),
           ("occluded_percent", "% of time occluded, lower is better"),
           ("mean_ess", "mean effective sample size (meaningful with a fixed λ)"),
           ("temperature", "mean temperature λ used"),
           ("control_step_ms", "control step (ms), all UAVs")]
AXIS_LABELS = {"sampler/samples": "samples K", "sampler/horizon": "horizon H",
               "sampler/sigma_mps2": "σ (m/s²)", "sampler/lambda": "fixed temperature λ",
               "sampler/ess_target": "ESS target (fraction of K)"}


def significant(cell, key):
    """Whether the paired difference to the reference cell has a 95% CI that excludes 0."""
    d = cell["paired_difference"][key]
    return d["ci95_low"] > 0 or d["ci95_high"] < 0


def cell_text(cell, key):
    s = cell[key]
    return f"{s['mean']:.3g}\n[{s['ci95_low']:.3g}, {s['ci95_high']:.3g}]"


def reference_of(tune):
    return next(c for c in tune["cells"] if c["reference"])


def describe(cell):
    temp = f"ESS target {cell['ess_target']:g}" if "ess_target" in cell else f"λ {cell['lambda']:g}"
    return f"K {cell['samples']}, H {cell['horizon']}, σ {cell['sigma']:g}, {temp}"


def heatmap_panel(ax, cells, key, x_axis, y_axis):
    xs, ys = x_axis["values"], y_axis["values"]
    grid = np.full((len(ys), len(xs)), np.nan)
    at = {}
    for c in cells:
        i, j = ys.index(c["values"][y_axis["key"]]), xs.index(c["values"][x_axis["key"]])
        grid[i, j] = c[key]["mean"]
        at[(i, j)] = c
    im = ax.imshow(grid, origin="lower", cmap="viridis", aspect="auto")
    for (i, j), c in at.items():
        marks = "reference" if c["reference"] else ("" if significant(c, key) else "n.s.")
        ax.text(j, i, cell_text(c, key) + (f"\n{marks}" if marks else ""), ha="center", va="center",
                color="white", fontsize=7)
        if not c["reference"] and not significant(c, key):
            ax.add_patch(plt.Rectangle((j - 0.5, i - 0.5), 1, 1, fill=False, hatch="//", edgecolor="white", lw=0))
        if c["reference"]:
            ax.add_patch(plt.Rectangle((j - 0.5, i - 0.5), 1, 1, fill=False, edgecolor="red", lw=2))
    ax.set_xticks(range(len(xs)), [f"{x:g}" for x in xs])
    ax.set_yticks(range(len(ys)), [f"{y:g}" for y in ys])
    ax.set_xlabel(AXIS_LABELS.get(x_axis["key"], x_axis["key"]))
    ax.set_ylabel(AXIS_LABELS.get(y_axis["key"], y_axis["key"]))
    return im


def bar_panel(ax, cells, key, axis):
    labels, means, lows, highs, hatches, colors = [], [], [], [], [], []
    for c in cells:
        s = c[key]
        labels.append("reference" if axis is None or axis["key"] not in c["values"] else f"{c['values'][axis['key']]:g}")
        means.append(s["mean"])
        lows.append(s["mean"] - s["ci95_low"])
        highs.append(s["ci95_high"] - s["mean"])
        hatches.append("" if c["reference"] or significant(c, key) else "//")
        colors.append("tab:red" if c["reference"] else "tab:blue")
    bars = ax.bar(range(len(cells)), means, yerr=[lows, highs], capsize=4, color=colors)
    for bar, hatch in zip(bars, hatches):
        bar.set_hatch(hatch)
    for i, c in enumerate(cells):
        ax.annotate(cell_text(c, key) + ("" if c["reference"] or significant(c, key) else "\nn.s."),
                    (i, 0), xytext=(0, -28), textcoords="offset points", ha="center", va="top", fontsize=7)
    ax.set_xticks(range(len(cells)), labels)
    ax.set_xlabel(AXIS_LABELS.get(axis["key"], axis["key"]) if axis else "")
    ax.tick_params(axis="x", pad=40)


def metric_figure(tune, key, label, varying, tune_dir):
    cells = tune["cells"]
    reference = reference_of(tune)
    in_grid = [c for c in cells if c["values"] or not tune["axes"]]
    if len(varying) >= 2:
        x_axis, y_axis, rest = varying[1], varying[0], varying[2:]
        panels = list(itertools.product(*[a["values"] for a in rest]))
        fig, axes = plt.subplots(1, len(panels), figsize=(max(7.5, 5.5 * len(panels)), 5), squeeze=False)
        for ax, values in zip(axes[0], panels):
            chosen = [c for c in in_grid if all(c["values"][a["key"]] == v for a, v in zip(rest, values))]
            fig.colorbar(heatmap_panel(ax, chosen, key, x_axis, y_axis), ax=ax)
            ax.set_title(", ".join(f"{AXIS_LABELS.get(a['key'], a['key'])} = {v:g}" for a, v in zip(rest, values)),
                         fontsize=9)
    else:
        fig, ax = plt.subplots(figsize=(7.5, 5))
        axis = varying[0] if varying else None
        shown = in_grid if reference in in_grid else [reference] + in_grid
        bar_panel(ax, shown, key, axis)
    fig.suptitle(f"{tune['scenario']}: {label}\nfull variant, mean [95% CI] over {tune['seeds']} seeds; hatched/n.s.: "
                 f"paired difference to the reference not significant\nreference ({describe(reference)}): "
                 f"{reference[key]['mean']:.3g}", fontsize=9)
    fig.tight_layout()
    fig.savefig(os.path.join(tune_dir, f"tune_{key}.png"), dpi=100)
    plt.close(fig)


def non_dominated(cells):
    """Cells no other cell beats on both aux path length and % occluded (lower is better)."""
    points = [(c["path_length_m"]["mean"], c["occluded_percent"]["mean"]) for c in cells]
    return [all(not (q[0] <= p[0] and q[1] <= p[1] and q != p) for q in points) for p in points]


def pareto_figure(tune, tune_dir):
    cells = tune["cells"]
    x = [c["path_length_m"]["mean"] for c in cells]
    y = [c["occluded_percent"]["mean"] for c in cells]
    work = [c["sample_steps_per_control_step"] for c in cells]
    front = non_dominated(cells)
    fig, ax = plt.subplots(figsize=(7.5, 5.5))
    # One compute level only (no K or H axis): a range around it, so the colour bar stays readable.
    lo, hi = (min(work), max(work)) if min(work) < max(work) else (min(work) / 2, max(work) * 2)
    sc = ax.scatter(x, y, c=work, cmap="viridis", norm=LogNorm(vmin=lo, vmax=hi), s=60, zorder=3)
    fx, fy = zip(*sorted((a, b) for a, b, f in zip(x, y, front) if f))
    ax.step(fx, fy, where="post", color="black", lw=1, zorder=2, label="non-dominated")
    ax.scatter(fx, fy, facecolors="none", edgecolors="black", s=160, lw=1.5, zorder=4)
    for c, a, b in zip(cells, x, y):
        tag = ", ".join(f"{c['values'][a['key']]:g}" for a in tune["axes"] if a["key"] in c["values"])
        tag = "reference" + (f" ({tag})" if tag else "") if c["reference"] else tag
        ax.annotate(tag, (a, b), xytext=(4, 4), textcoords="offset points", fontsize=6)
    fig.colorbar(sc, ax=ax, label="sample-steps per control step (K · H · UAVs planning)")
    ax.set_xlabel("aux path length (m), mean")
    ax.set_ylabel("% of time occluded, mean")
    keys = ", ".join(AXIS_LABELS.get(a["key"], a["key"]) for a in tune["axes"])
    ax.set_title(f"{tune['scenario']}: mean over {tune['seeds']} seeds; ringed: non-dominated\ncells labelled ({keys})",
                 fontsize=9)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(tune_dir, "tune_pareto.png"), dpi=100)
    plt.close(fig)


def tune_figures(tune_dir):
    with open(os.path.join(tune_dir, "tune.json")) as f:
        tune = json.load(f)
    varying = [a for a in tune["axes"] if len(a["values"]) > 1]
    for key, label in METRICS:
        metric_figure(tune, key, label, varying, tune_dir)
    pareto_figure(tune, tune_dir)
