"""The sampling strategies at equal compute: pools a strategy study's runs (a `sightline.study/1`
file; the built-in `strategies`, experiments/studies/strategies.json) over its (scenario, seed)
instances. Each variant of the study is a level: the `full` variant with a sampler config of a
strategy and a sample count K and nothing else. Every level flies the same instances, so each
strategy is paired with white at the same K, and with white at the largest K (white's quality),
each difference with its 95% Student-t interval, as the report's tables form theirs. Compute is
sample-steps per control step, K * H.

    /usr/bin/python3 scripts/strategy_study.py --out DIR [--study FILE|NAME] [--seeds N] [--threads N] [--report REPORT.md] [--figure PNG]

runs `sightline sweep --study` into DIR and writes DIR/strategies_pooled.json, DIR/strategies.md
and the figure (DIR/fig_strategies.png unless --figure names another); with --report, puts the
pooled table and what it shows into REPORT.md between its markers (replacing an older copy, or
appending the section)."""
import functools
import json
import os
import pathlib
import statistics
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import study_pool  # noqa: E402
from autotune_runs import write_atomic  # noqa: E402
from study_pool import aux_mean, effect, mean_of, show  # noqa: E402

PROG = "strategy_study.py"
fail = functools.partial(study_pool.fail, PROG)
BEGIN, END = "<!-- strategies:begin -->", "<!-- strategies:end -->"
ROOT = "full"
WHITE = "white"

# name: (label, value of a record, decimals shown); lower is better for every one
METRICS = {
    "occluded_percent": ("% occluded", lambda r: r["occluded_percent"], 2),
    "aux_path_length_m": ("aux path (m)", aux_mean("path_length_m"), 2),
    "aux_jerk_squared_mean_m2_per_s6": ("aux jerk² (m²/s⁶)", aux_mean("jerk_squared_mean_m2_per_s6"), 1),
    "aux_control_change_mean_mps2": ("aux |Δu| (m/s²)", aux_mean("control_change_mean_mps2"), 3),
}
QUALITY = tuple(METRICS)  # white's quality: the occlusion and path the paper measures, and the smoothness


def levels_of(study):
    """{(strategy, K): variant name} in study order; exit 2 naming a variant that is not a level."""
    names = {}
    for v in study["variants"]:
        if isinstance(v, str) or set(v) - {"name", "from", "what", "config"} or v.get("from") != ROOT:
            fail(f"{study['name']}: variant {v if isinstance(v, str) else v.get('name')} is not {ROOT} "
                 "with a sampler config")
        sampler = (v.get("config") or {}).get("sampler")
        if set(v["config"]) != {"sampler"} or not isinstance(sampler, dict) or set(sampler) != {"strategy", "samples"}:
            fail(f"{study['name']}: variant {v['name']}: its config must be "
                 "{\"sampler\": {\"strategy\": ..., \"samples\": ...}} alone")
        at = (sampler["strategy"], sampler["samples"])
        if at in names:
            fail(f"{study['name']}: variant {v['name']} is {at[0]} at K = {at[1]}, as {names[at]} is")
        names[at] = v["name"]
    strategies = list(dict.fromkeys(s for s, _ in names))
    ks = sorted({k for _, k in names})
    if WHITE not in strategies:
        fail(f"{study['name']}: no {WHITE} level to compare with")
    missing = [f"{s} at K = {k}" for s in strategies for k in ks if (s, k) not in names]
    if missing:
        fail(f"{study['name']}: the levels are not a full grid: no {', '.join(missing)}")
    return strategies, ks, names


def horizon_of(out, runs, names):
    """H of every level's runs (one value), from the sweep's configs.json."""
    configs = json.loads((pathlib.Path(out) / "configs.json").read_text())
    hs = {configs[r["config_hash"]]["sampler"]["horizon"] for name in names.values() for r in runs[name].values()}
    if len(hs) != 1:
        fail(f"{out}: the levels plan over different horizons {sorted(hs)}: compute K * H would not be K's")
    return hs.pop()


def rows_for(strategies, ks, names, runs, scenarios, horizon):
    """One row per level and metric: mean, paired − white at the same K and − white at the largest K,
    and the level's median control step time (ms)."""
    rows, best_white = [], runs[names[(WHITE, ks[-1])]]
    for k in ks:
        white = runs[names[(WHITE, k)]]
        for s in strategies:
            mine = runs[names[(s, k)]]
            ms = statistics.median(r["control_step_ms_mean"] for key, r in mine.items() if key[0] in scenarios)
            for metric, (_, value, _) in METRICS.items():
                rows.append({"strategy": s, "samples": k, "compute": k * horizon, "variant": names[(s, k)],
                             "metric": metric, "control_step_ms_median": ms,
                             "mean": mean_of(mine, value, scenarios),
                             "minus_white": None if s == WHITE else effect(mine, white, value, scenarios),
                             "minus_best_white": effect(mine, best_white, value, scenarios)})
    return rows


def markdown(rows, ks):
    heads = []
    for metric, (label, _, _) in METRICS.items():
        heads += [label, "− white [95% CI]"]
    out = ["| strategy | K | K·H | control step (ms) | " + " | ".join(heads) + " |",
           "|---|---:|---:|---:|" + "---|" * len(heads)]
    cells = {}
    for r in rows:
        d = METRICS[r["metric"]][2]
        key = (r["strategy"], r["samples"], r["compute"], r["control_step_ms_median"])
        cells.setdefault(key, []).extend([show(r["mean"], d, False),
                                          "—" if r["minus_white"] is None else show(r["minus_white"], d)])
    for (s, k, compute, ms), c in sorted(cells.items(), key=lambda kv: (kv[0][1], kv[0][0] != WHITE)):
        out.append(f"| {s} | {k} | {compute} | {ms:.3f} | " + " | ".join(c) + " |")
    n = sorted({r["mean"]["n"] for r in rows})
    return "\n".join(out) + (f"\n\n{' or '.join(map(str, n))} paired (scenario, seed) instances per cell; "
                             "− white: paired with white at the same K; control step: the median over the "
                             "instances of a run's mean time for one step of all UAVs.\n")


def reaches(rows, s, k):
    """Whether level (s, k) is not worse than white at the largest K on every quality metric: no
    difference's 95% CI lies wholly above 0."""
    mine = {r["metric"]: r["minus_best_white"] for r in rows if r["strategy"] == s and r["samples"] == k}
    return all(mine[m]["ci95_low"] is not None and mine[m]["ci95_low"] <= 0 for m in QUALITY)


def findings(rows, strategies, ks):
    """The section's sentences, each from the numbers."""
    out = []
    best = f"white at K = {ks[-1]}"
    names_of = [METRICS[m][0] for m in QUALITY]
    labels = names_of[0] if len(names_of) == 1 else ", ".join(names_of[:-1]) + " and " + names_of[-1]
    met = [(r["compute"], r["control_step_ms_median"], r["strategy"], r["samples"]) for r in rows
           if r["metric"] == QUALITY[0] and reaches(rows, r["strategy"], r["samples"])]
    if met:
        least = min(c for c, _, _, _ in met)
        at = sorted((ms, s, k) for c, ms, s, k in met if c == least)
        names = " and ".join(f"{s} (K = {k}, control step {ms:.3f} ms)" for ms, s, k in at)
        out.append(f"- **Least compute for white's quality.** Taking {best} as white's quality, the levels whose "
                   f"{labels} are no worse than it (no 95% CI of the paired difference wholly above 0) start at "
                   f"{least} sample-steps per control step: {names}.")
    else:
        out.append(f"- **Least compute for white's quality.** No level reaches {best}'s {labels} "
                   "(every level is worse on one of them, with a 95% CI wholly above 0).")
    for metric in ("aux_jerk_squared_mean_m2_per_s6", "aux_control_change_mean_mps2"):
        label, _, d = METRICS[metric]
        parts = []
        for k in ks:
            mine = [r for r in rows if r["metric"] == metric and r["samples"] == k and r["minus_white"] is not None]
            lower = [f"{r['strategy']} ({show(r['minus_white'], d)})" for r in mine
                     if r["minus_white"]["ci95_high"] is not None and r["minus_white"]["ci95_high"] < 0]
            higher = [f"{r['strategy']} ({show(r['minus_white'], d)})" for r in mine
                      if r["minus_white"]["ci95_low"] is not None and r["minus_white"]["ci95_low"] > 0]
            said = (f"lower: {', '.join(lower)}" if lower else "none lower") + \
                   (f"; higher: {', '.join(higher)}" if higher else "")
            parts.append(f"K = {k}: {said}")
        out.append(f"- **{label} against white at the same K** (95% CI excluding 0): " + "; ".join(parts) + ".")
    return "\n".join(out) + "\n"


def report_section(study_name, pooled_md, sentences, figure_png):
    return (f"{BEGIN}\n## Sampling strategies at equal compute\n\n"
            "How the sampler draws its noise over the horizon (`sampler/strategy`, docs/model.md, \"Sampling "
            "strategies\"): white (the paper's MPPI, every other table's), smooth (noise on the control's rate "
            "with a smoothness cost, as pytorch_mppi's SMPPI), kernel (noise at 10 support points, RBF-interpolated, "
            "as KMPPI) and colored (noise through a first-order low-pass), each at its defaults and at three "
            "sample counts, on the five fixed scenarios and their random families (the "
            f"`{study_name}` study). Compute is sample-steps per control step, K·H; every level flies the same "
            "(scenario, seed) instances, so each difference is paired. *aux jerk²* is the mean over steps of "
            "|(u_k+1 − u_k) / dt|² of an aux UAV's commanded acceleration and *aux |Δu|* the mean |u_k+1 − u_k|, "
            f"both averaged over the aux UAVs. `{figure_png}` plots each metric against compute.\n\n"
            f"{pooled_md}\n{sentences}{END}\n")


def figure(rows, strategies, path):
    """Each metric against compute, one line per strategy, mean and 95% CI."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    colors = {"white": "black", "smooth": "tab:blue", "kernel": "tab:red", "colored": "tab:green"}
    fig, axes = plt.subplots(2, 2, figsize=(11, 7.5))
    for ax, (metric, (label, _, _)) in zip(axes.flat, METRICS.items()):
        for i, s in enumerate(strategies):
            mine = sorted((r for r in rows if r["strategy"] == s and r["metric"] == metric), key=lambda r: r["compute"])
            shift = 1.0 + (i - (len(strategies) - 1) / 2) * 0.04  # so the error bars do not overlap
            x = [r["compute"] * shift for r in mine]
            y = [r["mean"]["mean"] for r in mine]
            half = [0.0 if r["mean"]["ci95_low"] is None else r["mean"]["mean"] - r["mean"]["ci95_low"] for r in mine]
            ax.errorbar(x, y, yerr=half, fmt="o-", capsize=3, color=colors.get(s, f"C{i}"), label=s)
        ax.set_xscale("log", base=2)
        ax.set_xlabel("compute: sample-steps per control step (K·H)")
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    axes[0][0].legend()
    n = max(r["mean"]["n"] for r in rows)
    fig.suptitle(f"Sampling strategies against compute: mean and 95% CI over {n} (scenario, seed) instances")
    fig.tight_layout()
    fig.savefig(path, dpi=120, metadata={"Software": None})  # no version stamp: the same runs, the same bytes
    plt.close(fig)


def write(out, study, runs, report=None, figure_path=None):
    """DIR/strategies_pooled.json, DIR/strategies.md, the figure and, given `report`, its section."""
    out = pathlib.Path(out)
    strategies, ks, names = levels_of(study)
    scenarios = study_pool.scenarios_flown(PROG, out, runs, names.values())
    horizon = horizon_of(out, runs, names)
    try:
        pooled = rows_for(strategies, ks, names, runs, scenarios, horizon)
    except KeyError as e:
        fail(f"{out / 'runs.jsonl'}: a run has no {e.args[0]}")
    seeds = len({seed for name in names.values() for _, seed in runs[name]})
    table = {"schema": "sightline.strategy_study/1", "study": study["name"], "scenarios": scenarios,
             "seeds": seeds, "horizon": horizon, "strategies": strategies, "samples": ks,
             "levels": [{"strategy": s, "samples": k, "variant": n} for (s, k), n in names.items()],
             "pooled": pooled}
    write_atomic(out / "strategies_pooled.json", json.dumps(table, indent=2) + "\n")
    pooled_md = markdown(pooled, ks)
    write_atomic(out / "strategies.md", f"# Strategy study\n\n## Pooled over {', '.join(scenarios)}\n\n{pooled_md}")
    figure_path = pathlib.Path(figure_path or out / "fig_strategies.png")
    figure(pooled, strategies, figure_path)
    if report:
        here = pathlib.Path(report).resolve().parent  # the report names the files relative to itself
        figure_png = os.path.relpath(figure_path.resolve(), here)
        study_pool.put_section(report, BEGIN, END,
                               report_section(study["name"], pooled_md, findings(pooled, strategies, ks), figure_png))


def main():
    study_pool.main_with_figure(PROG, __doc__, "strategies", write)


if __name__ == "__main__":
    main()
