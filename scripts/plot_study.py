"""The figures of a study's sweep folder, from the numbers the sweep wrote (never recomputed):
fig_<name>.png of each pooled block that declares a figure (pooled_<name>.json: each level's mean
and 95% interval against the figure's x factor, one line per series), and, for a study whose
pooled blocks draw none, fig_study.png: each comparison of its study.json, per metric, for the
fixed scenarios each variant's mean and 95% interval (table_NAME.json), for the random families
the treated and ablated means and the paired effect with its interval (table_robustness.json)."""
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import autotune_runs  # noqa: E402


def fail(message):
    autotune_runs.fail("plot.py study", message)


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


def comparisons_figure(sweep_dir):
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


def pooled_figure(sweep_dir, block):
    """fig_<block>.png: per metric of the block's figure, each level's mean and 95% interval against
    the x factor (numbers on a linear or log axis, other values in the levels' order), one line per
    value of the series factor."""
    pooled = read(os.path.join(sweep_dir, f"pooled_{block}.json"))
    spec = pooled["figure"]
    if not pooled["levels"]:
        fail(f"{os.path.join(sweep_dir, f'pooled_{block}.json')}: no level has runs")
    x, series = spec["x"], spec["series"]
    values = [level["factors"][x] for level in pooled["levels"]]
    numeric = all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in values)
    ticks = list(dict.fromkeys(values))  # the levels' order, for values that are not numbers
    lines = list(dict.fromkeys(level["factors"][series] if series else None for level in pooled["levels"]))
    labels = {m["key"]: m["label"] for m in pooled["metrics"]}
    n = len(spec["metrics"])
    columns = min(n, 2)
    rows = (n + columns - 1) // columns
    fig, axes = plt.subplots(rows, columns, figsize=(5.6 * columns, 4.2 * rows), squeeze=False)
    for ax, key in zip(axes.flat, spec["metrics"]):
        for i, line in enumerate(lines):
            mine = [lv for lv in pooled["levels"] if series is None or lv["factors"][series] == line]
            mine = [lv for lv in mine if lv["metrics"][key]["mean"] is not None]
            if numeric:
                mine.sort(key=lambda lv: lv["factors"][x])
            spread = (i - (len(lines) - 1) / 2)  # so the lines' error bars do not overlap
            if numeric:
                xs = [lv["factors"][x] * (1 + 0.04 * spread if spec["log_x"] else 1) for lv in mine]
            else:
                xs = [ticks.index(lv["factors"][x]) + 0.08 * spread for lv in mine]
            means = [lv["metrics"][key]["mean"] for lv in mine]
            ys = [m["mean"] for m in means]
            half = [0.0 if m["ci95_low"] is None else m["mean"] - m["ci95_low"] for m in means]
            ax.errorbar(xs, ys, yerr=half, fmt="o-", capsize=3, color=f"C{i}",
                        label=None if series is None else f"{series} = {line}")
        if spec["log_x"]:
            ax.set_xscale("log", base=2)
        if not numeric:
            ax.set_xticks(range(len(ticks)), [str(t) for t in ticks], rotation=30, ha="right")
        ax.set_xlabel(x)
        ax.set_ylabel(labels[key])
        ax.grid(alpha=0.3)
        if series is not None:
            ax.legend(fontsize=8)
    for ax in list(axes.flat)[n:]:
        ax.set_visible(False)
    counts = sorted({lv["metrics"][k]["mean"]["n"] for lv in pooled["levels"] for k in spec["metrics"]
                     if lv["metrics"][k]["mean"] is not None})
    unit = "(family, seed)" if pooled["over"] == "instances" else "(scenario, seed)"
    fig.suptitle(f"{pooled['title']}: mean and 95% CI over {' or '.join(map(str, counts))} {unit} instances")
    fig.tight_layout()
    path = os.path.join(sweep_dir, f"fig_{block}.png")
    fig.savefig(path, dpi=120, metadata={"Software": None})  # no version stamp: the same runs, the same bytes
    plt.close(fig)
    return path


def study_figure(sweep_dir):
    """Every figure of the study's folder (see the module's doc); returns their paths."""
    study = read(os.path.join(sweep_dir, "study.json"))
    blocks = [b["name"] for b in study.get("pooled", []) if b.get("figure")]
    if blocks:
        return [pooled_figure(sweep_dir, b) for b in blocks]
    return [comparisons_figure(sweep_dir)]
