"""fig_study.png of a study's sweep folder: each comparison of its study.json, per metric, with
the numbers the sweep wrote (never recomputed): for the fixed scenarios each variant's mean and
95% interval (table_NAME.json), for the random families the treated and ablated means and the
paired effect with its interval (table_robustness.json)."""
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import study_pool  # noqa: E402


def fail(message):
    study_pool.fail("plot.py study", message)


def read(path):
    if not os.path.isfile(path):
        fail(f"{path}: missing (the folder of a `sightline sweep --study` that has finished)")
    with open(path) as f:
        return json.load(f)


def interval(mean, ci):
    """(mean, low, high); one instance has no interval (the tables write null): (mean, mean, mean)."""
    return (mean, *(ci if ci is not None else (mean, mean)))


def panels(sweep_dir):
    """[(title, [(label, treated (mean, lo, hi), ablated (mean, lo, hi), effect or None)], treated,
    ablated)] per comparison and metric, from the study and its tables."""
    study = read(os.path.join(sweep_dir, "study.json"))
    robustness_path = os.path.join(sweep_dir, "table_robustness.json")
    robustness = read(robustness_path) if os.path.isfile(robustness_path) else []
    out = []
    for c in study["comparisons"]:
        fixed_path = os.path.join(sweep_dir, f"table_{c['table']}.json")
        fixed = read(fixed_path) if os.path.isfile(fixed_path) else []
        for metric in c["metrics"]:
            rows = []
            cells = {}
            for r in fixed:
                if r["metric"] == metric and r["variant"] in (c["treated"], c["ablated"]):
                    ci = None if r["ci95_low"] is None else (r["ci95_low"], r["ci95_high"])
                    cells.setdefault((r["scenario"], r["uav"]), {})[r["variant"]] = interval(r["mean"], ci)
            for (scenario, uav), v in cells.items():
                if c["treated"] in v and c["ablated"] in v:
                    rows.append((f"{scenario} {uav or ''}".strip(), v[c["treated"]], v[c["ablated"]], None))
            for r in robustness:
                if r["table"] == c["table"] and r["metric"] == metric and r["treated"] == c["treated"] and r["ablated"] == c["ablated"]:
                    rows.append((f"{r['scenario']} {r['uav'] or ''}".strip(), interval(r["treated_mean"], r["treated_ci95"]),
                                 interval(r["ablated_mean"], r["ablated_ci95"]), interval(r["effect_mean"], r["effect_ci95"])))
            if rows:
                out.append((f"{c['table']}: {metric}", rows, c["treated"], c["ablated"]))
    if not out:
        fail(f"{sweep_dir}: the study's tables hold no rows of its comparisons")
    return study["name"], out


def study_figure(sweep_dir):
    name, found = panels(sweep_dir)
    heights = [0.55 * len(p[1]) + 1.1 for p in found]
    fig, axes = plt.subplots(len(found), 1, figsize=(8, sum(heights) + 0.6), squeeze=False,
                             gridspec_kw={"height_ratios": heights})
    for ax, (title, rows, treated, ablated) in zip(axes[:, 0], found):
        labels = []
        for i, (label, t, a, effect) in enumerate(rows):
            for y, (mean, lo, hi), color, who in ((i + 0.15, t, "tab:blue", treated), (i - 0.15, a, "tab:red", ablated)):
                ax.errorbar([mean], [y], xerr=[[mean - lo], [hi - mean]], fmt="o", color=color, capsize=3,
                            label=who if i == 0 else None)
            if effect is not None:
                label += f"\neffect {effect[0]:+.3g} [{effect[1]:+.3g}, {effect[2]:+.3g}]"
            labels.append(label)
        ax.set_yticks(range(len(rows)), labels, fontsize=8)
        ax.set_ylim(-0.6, len(rows) - 0.4)
        ax.set_title(title, fontsize=10)
        ax.grid(alpha=0.3, axis="x")
        ax.legend(fontsize=8, loc="best")
    axes[-1, 0].set_xlabel("mean with its 95% interval (effect: treated − ablated, paired)")
    fig.suptitle(f"Study {name}: treated against ablated")
    fig.tight_layout()
    path = os.path.join(sweep_dir, "fig_study.png")
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
