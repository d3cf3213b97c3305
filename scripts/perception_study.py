"""Where the occlusion-free guarantee breaks when obstacles are sensed, not known, and what
inflating the believed radii buys: pools a perception study's runs (a `sightline.study/1` file;
the built-in `perception`, experiments/studies/perception.json) over its random families. The
study's variants are root variants (built-ins, under perfect sensing, the paper's setting) and
"levels": a root under a `perception` config and nothing else. The aux UAVs' controllers act on
the obstacles they believe in, the metrics use the true ones. Every variant flies the same seeds,
so each effect (a level against perfect sensing, or a level that adds a remedy, radius inflation or
track memory, against the same sensing without it, always of the same root) is a paired difference over (family, seed) with its
95% Student-t interval, as the report's tables form theirs.

    /usr/bin/python3 scripts/perception_study.py --out DIR [--study FILE|NAME] [--seeds N] [--threads N] [--report REPORT.md] [--figure PNG]

runs `sightline sweep --study` into DIR and writes DIR/perception_pooled.json, DIR/perception.md
and the figure (DIR/fig_perception.png unless --figure names another); with --report, puts the
pooled table and what it shows into REPORT.md between its markers (replacing an older copy, or
appending the section)."""
import functools
import json
import os
import pathlib
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import study_pool  # noqa: E402
from autotune_runs import write_atomic  # noqa: E402
from study_pool import aux_mean, aux_values, effect, excludes_zero, mean_of, show  # noqa: E402

PROG = "perception_study.py"
fail = functools.partial(study_pool.fail, PROG)
BEGIN, END = "<!-- perception:begin -->", "<!-- perception:end -->"
PERFECT = "perfect"

# perception key: its part of a level's label, in the order labels give them
KEYS = {
    "range_m": lambda v: "range ∞" if v is None else f"range {v:g} m",
    "detection_probability": lambda v: f"p_d {v:g}",
    "miss_burst_s": lambda v: f"bursts {v:g} s",
    "position_sd_m": lambda v: f"σ0 {v:g} m",
    "position_sd_per_m": lambda v: f"σ1 {v:g} m/m",
    "radius_sd_m": lambda v: f"σr {v:g} m",
    "track_memory_s": lambda v: f"memory {v:g} s",
    "inflation_sd": lambda v: f"inflation {v:g}σ",
    "accel_sd_mps2": lambda v: f"σa {v:g} m/s²",
    "shared": lambda v: "shared map" if v else "own maps",
}

# name: (label, value of a record, decimals shown)
METRICS = {
    "occluded_percent": ("% occluded", lambda r: r["occluded_percent"], 2),
    "collisions": ("collision steps", lambda r: r["collisions"], 2),
    "aux_believed_clear_occluded_percent": ("believed clear, occluded (%)",
                                            aux_mean("believed_clear_occluded_percent"), 2),
    "aux_missed_obstacle_steps": ("missed obstacle steps", lambda r: sum(aux_values(r, "missed_obstacle_steps")), 1),
    "aux_min_clearance_m": ("min aux clearance (m)", lambda r: min(aux_values(r, "min_clearance_m")), 3),
}
HEADLINE = ("occluded_percent", "collisions")  # the guarantee's two halves: the figure's and the sentences'
# the metrics whose level − perfect the tables show (the belief metrics are 0 under perfect sensing)
SHOWN_EFFECTS = HEADLINE + ("aux_min_clearance_m",)


def label(perception):
    return ", ".join(part(perception[k]) for k, part in KEYS.items() if k in perception)


def why_not_a_level(variant, roots):
    """Why a derived study.json variant is not a root under a perception config alone (None if it is)."""
    if set(variant) - {"name", "from", "what", "config"}:
        return f"has {', '.join(sorted(set(variant) - {'name', 'from', 'what', 'config'}))}"
    if variant.get("from") not in roots:
        return f"is derived from {variant.get('from')!r}, not from a root variant (a built-in) of the study"
    config = variant.get("config")
    if not isinstance(config, dict) or set(config) != {"perception"} or not isinstance(config["perception"], dict):
        return "changes more than the perception section (its config must be {\"perception\": {...}} alone)"
    p = config["perception"]
    if not p:
        return "has an empty perception config (perfect sensing is its root)"
    for k, v in p.items():
        if k not in KEYS:
            return f"has perception key {k}, not one of {', '.join(KEYS)}"
        number = isinstance(v, (int, float)) and not isinstance(v, bool)
        if not (isinstance(v, bool) if k == "shared" else number or (k == "range_m" and v is None)):
            return f"has perception/{k} = {json.dumps(v)}"
    return None


def levels_of(study):
    """(roots in study order, [(label, perception or None)] with perfect first, then levels by first
    appearance, {(label, root): variant name}); exit 2 naming any other variant."""
    roots = [v for v in study["variants"] if isinstance(v, str)]
    levels, names = {PERFECT: None}, {(PERFECT, r): r for r in roots}
    for v in study["variants"]:
        if isinstance(v, str):
            continue
        why = why_not_a_level(v, roots)
        if why:
            fail(f"{study['name']}: variant {v.get('name')} {why}")
        p = v["config"]["perception"]
        at = (label(p), v["from"])
        if at in names:
            fail(f"{study['name']}: variant {v['name']} is the level {at[0]} of {at[1]}, as {names[at]} is")
        if levels.setdefault(at[0], p) != p:
            fail(f"{study['name']}: variant {v['name']}: its perception config {json.dumps(p)} is not "
                 f"{json.dumps(levels[at[0]])}, yet both are labelled {at[0]}")
        names[at] = v["name"]
    return roots, list(levels.items()), names


# perception key: what a level adding it to another level's sensing buys (the report says)
REMEDIES = {"inflation_sd": "inflation", "track_memory_s": "track memory"}


def remedy_pairs(levels):
    """[(level, the level with its perception config less the remedy's key, or None, the key)] for every
    level that sets a remedy's key."""
    def counterpart(p, key):
        rest = {k: v for k, v in p.items() if k != key}
        return next((lab for lab, q in levels if (q or {}) == rest), None)  # == so that 1 matches 1.0
    return [(lab, counterpart(p, key), key) for key in REMEDIES for lab, p in levels if p and key in p]


def rows_for(roots, levels, names, runs, families):
    """One row per root, level and metric over `families`: the mean and the paired level − perfect."""
    rows = []
    for root in roots:
        for lab, _ in levels:
            name = names.get((lab, root))
            if name is None:
                continue
            for metric, (_, value, _) in METRICS.items():
                rows.append({"root": root, "level": lab, "variant": name, "metric": metric,
                             "mean": mean_of(runs[name], value, families),
                             "minus_perfect": None if lab == PERFECT else effect(runs[name], runs[root], value,
                                                                                   families)})
    return rows


def remedy_rows(pairs, roots, names, runs, families):
    """The paired level − its counterpart without the remedy, per root that has both, for the headline metrics."""
    rows = []
    for lab, counterpart, key in pairs:
        for root in roots:
            if counterpart is None or (lab, root) not in names or (counterpart, root) not in names:
                continue
            a, b = runs[names[(lab, root)]], runs[names[(counterpart, root)]]
            for metric in HEADLINE:
                rows.append({"remedy": key, "level": lab, "counterpart": counterpart, "root": root, "metric": metric,
                             "with_minus_without": effect(a, b, METRICS[metric][1], families)})
    return rows


def markdown(rows):
    heads = []
    for metric in METRICS:
        heads.append(METRICS[metric][0])
        if metric in SHOWN_EFFECTS:
            heads.append("− perfect [95% CI]")
    out = ["| variant | sensing | " + " | ".join(heads) + " |", "|---|---|" + "---|" * len(heads)]
    cells = {}
    for r in rows:
        d = METRICS[r["metric"]][2]
        mine = cells.setdefault((r["root"], r["level"]), [])
        mine.append(show(r["mean"], d, False))
        if r["metric"] in SHOWN_EFFECTS:
            mine.append("—" if r["minus_perfect"] is None else show(r["minus_perfect"], d))
    out += [f"| {root} | {lab} | " + " | ".join(c) + " |" for (root, lab), c in cells.items()]
    pairs = sorted({r["minus_perfect"]["n"] for r in rows if r["minus_perfect"]}) or \
        sorted({r["mean"]["n"] for r in rows})
    return "\n".join(out) + f"\n\n{' or '.join(map(str, pairs))} paired (family, seed) instances per cell.\n"


def listed(xs):
    return xs[0] if len(xs) == 1 else f"{', '.join(xs[:-1])} and {xs[-1]}"


def moves(e, what, d):
    """How an effect moves `what`: its sign, and whether its 95% CI excludes 0."""
    said = f"leaves {what} unchanged" if e["mean"] == 0 else f"{'raises' if e['mean'] > 0 else 'lowers'} {what}"
    if e["ci95_low"] is None:
        return f"{said} ({show(e, d)}, too few instances for an interval)"
    return f"{said} ({show(e, d)}, a 95% CI {'excluding' if excludes_zero(e) else 'including'} 0)"


def findings(rows, remedies, pairs, roots):
    """The section's sentences, each from the numbers: what breaks under each root, what inflation (and
    any other remedy the study has) buys."""
    out = []
    for root in roots:
        mine = [r for r in rows if r["root"] == root and r["minus_perfect"] is not None]
        if not mine:
            out.append(f"- `{root}`: the study flies it under perfect sensing only.")
            continue
        parts = []
        for metric in HEADLINE:
            what, _, d = METRICS[metric]
            sig = [r for r in mine if r["metric"] == metric and excludes_zero(r["minus_perfect"])]
            up = [f"*{r['level']}* ({show(r['minus_perfect'], d)})" for r in sig if r["minus_perfect"]["mean"] > 0]
            down = [f"*{r['level']}* ({show(r['minus_perfect'], d)})" for r in sig if r["minus_perfect"]["mean"] < 0]
            part = f"{listed(up)} raise{'s' * (len(up) == 1)} {what}" if up else f"no level raises {what}"
            parts.append(part + (f"; {listed(down)} lower{'s' * (len(down) == 1)} it" if down else ""))
        out.append(f"- `{root}`, each level against perfect sensing, with a 95% CI excluding 0: {'; '.join(parts)}.")
    out.append("")
    if not any(key == "inflation_sd" for _, _, key in pairs):
        out.append("No level of the study inflates the believed radii (`inflation_sd`), so what inflation buys "
                   "is not measured here.")
    for lab, counterpart, key in pairs:
        remedy = REMEDIES[key]
        if counterpart is None:
            out.append(f"The level *{lab}* has no counterpart in the study (a level with the same perception "
                       f"config less `{key}`), so what its {remedy} buys is not measured here.")
            continue
        said = []
        for root in roots:
            mine = {r["metric"]: r["with_minus_without"] for r in remedies
                    if r["remedy"] == key and r["level"] == lab and r["root"] == root}
            if mine:
                said.append(f"under `{root}` it " + " and ".join(
                    moves(mine[m], METRICS[m][0], METRICS[m][2]) for m in HEADLINE))
        out.append(f"What {remedy} buys (*{lab}* against *{counterpart}*, paired, the same root): "
                   + ("; ".join(said) if said else "no root variant flies both levels") + ".")
    return "\n".join(out) + "\n"


def report_section(study_name, pooled_md, sentences, family_md, figure_png):
    return (f"{BEGIN}\n## Sensed obstacles: where the guarantee breaks and what inflation buys\n\n"
            "The aux UAVs' controllers act on the obstacles they believe in: what a sensor with a range, misses "
            "and noise reports, tracked per obstacle (docs/model.md, \"Sensed obstacles\"); the metrics use the "
            "true obstacles. Perfect sensing, belief equal to truth, is the paper's setting and each root "
            "variant's baseline; each level changes the sensing from it, and every variant flies the same "
            f"(family, seed) instances, so each effect is paired (the `{study_name}` study). *believed clear, "
            "occluded* is the % of states (of steps + 1) at which an aux UAV believed its view clear while it was truly occluded (mean "
            "over the aux UAVs), *missed obstacle steps* the (step, in-range obstacle) pairs absent from an aux "
            "UAV's belief (summed over them), the clearance the least over them; a collision step is a step "
            f"with a UAV in contact. Each family's rows are in `{family_md}`; `{figure_png}` plots % occluded and "
            "collision steps against the level, one line per root variant.\n\n"
            f"{pooled_md}\n{sentences}{END}\n")


def figure(rows, roots, levels, path):
    """% occluded and collision steps against the sensing level, one line per root variant."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    colors = ["tab:red", "tab:green", "tab:orange", "tab:blue", "tab:purple", "tab:brown", "tab:pink", "tab:gray"]
    labels = [lab for lab, _ in levels]
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.6))
    for ax, metric in zip(axes, HEADLINE):
        for i, root in enumerate(roots):
            mine = [r for r in rows if r["root"] == root and r["metric"] == metric]
            shift = (i - (len(roots) - 1) / 2) * 0.08  # so the roots' error bars do not overlap
            x = [labels.index(r["level"]) + shift for r in mine]
            y = [r["mean"]["mean"] for r in mine]
            half = [0.0 if r["mean"]["ci95_low"] is None else r["mean"]["mean"] - r["mean"]["ci95_low"] for r in mine]
            ax.errorbar(x, y, yerr=half, fmt="o-", capsize=3, color=colors[i % len(colors)], label=root)
        ax.set_xticks(range(len(labels)), labels, rotation=30, ha="right")
        ax.set_xlabel("sensing level")
        ax.set_ylabel(METRICS[metric][0] if metric != "occluded_percent" else "% of time occluded (any aux UAV)")
        ax.set_ylim(bottom=0)
        ax.grid(alpha=0.3)
    axes[0].legend()
    n = max(r["mean"]["n"] for r in rows)
    fig.suptitle(f"Sensed obstacles against perfect sensing: mean and 95% CI over {n} (family, seed) instances")
    fig.tight_layout()
    fig.savefig(path, dpi=120, metadata={"Software": None})  # no version stamp: the same runs, the same bytes
    plt.close(fig)


def write(out, study, runs, report=None, figure_path=None):
    """DIR/perception_pooled.json, DIR/perception.md, the figure and, given `report`, its section."""
    out = pathlib.Path(out)
    roots, levels, names = levels_of(study)
    families = study_pool.scenarios_flown(PROG, out, runs, names.values())
    pairs = remedy_pairs(levels)
    try:
        pooled = rows_for(roots, levels, names, runs, families)
        by_family = {f: rows_for(roots, levels, names, runs, [f]) for f in families}
        remedies = remedy_rows(pairs, roots, names, runs, families)
    except KeyError as e:
        fail(f"{out / 'runs.jsonl'}: a run has no {e.args[0]}")
    seeds = len({seed for name in names.values() for _, seed in runs[name]})
    table = {"schema": "sightline.perception_study/1", "study": study["name"], "families": families,
             "seeds": seeds, "roots": roots,
             "levels": [{"label": lab, "perception": p, "variants": {r: names[(lab, r)] for r in roots
                                                                    if (lab, r) in names}} for lab, p in levels],
             "pooled": pooled, "remedies": remedies, "by_family": by_family}
    write_atomic(out / "perception_pooled.json", json.dumps(table, indent=2) + "\n")
    pooled_md = markdown(pooled)
    md = ["# Perception study\n", f"## Pooled over {', '.join(families)}\n", pooled_md]
    for f in families:
        md += [f"## {f}\n", markdown(by_family[f])]
    write_atomic(out / "perception.md", "\n".join(md))
    figure_path = pathlib.Path(figure_path or out / "fig_perception.png")
    figure(pooled, roots, levels, figure_path)
    if report:
        here = pathlib.Path(report).resolve().parent  # the report names the files relative to itself
        family_md, figure_png = (os.path.relpath(p.resolve(), here) for p in (out / "perception.md", figure_path))
        sentences = findings(pooled, remedies, pairs, roots)
        study_pool.put_section(report, BEGIN, END,
                               report_section(study["name"], pooled_md, sentences, family_md, figure_png))


def main():
    study_pool.main_with_figure(PROG, __doc__, "perception", write)


if __name__ == "__main__":
    main()
