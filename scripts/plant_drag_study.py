"""What a planner that ignores the airframe's drag costs: pools a drag study's runs (a
`sightline.study/1` file; the built-in `drag`, experiments/studies/drag.json) over its random
families. The study's variants are the full controller with the plant's quadratic drag c
(`plant/drag_per_m`), planned once by the paper's drag-free double integrator ("naive") and once
by `double_integrator_drag` at the plant's c ("matched"), and one variant without drag, the
baseline both share. Every variant flies the same seeds, so each effect is a paired difference
over (family, seed) with its 95% Student-t interval, as the report's tables form theirs; the
metrics are pooled over the aux UAVs, which the study's own tables (table_robustness.json) give
one by one.

    /usr/bin/python3 scripts/plant_drag_study.py --out DIR [--study FILE] [--seeds N] [--threads N] [--report REPORT.md]

runs `sightline sweep --study` into DIR and writes DIR/drag_pooled.json and DIR/drag.md; with
--report, puts drag.md's pooled table into REPORT.md between its markers (replacing an older
copy, or appending the section)."""
import functools
import json
import os
import pathlib
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import study_pool  # noqa: E402
from autotune_runs import sightline_binary, write_atomic  # noqa: E402
from study_pool import aux_mean, excludes_zero, show  # noqa: E402

BEGIN, END = "<!-- plant-drag:begin -->", "<!-- plant-drag:end -->"


PROG = "plant_drag_study.py"
fail = functools.partial(study_pool.fail, PROG)


# name: (label, value of a record, decimals shown)
METRICS = {
    "occluded_percent": ("% occluded", lambda r: r["occluded_percent"], 2),
    "aux_path_length_m": ("aux path length (m)", aux_mean("path_length_m"), 2),
    "aux_distance_error_mean_m": ("aux distance error (m)", aux_mean("distance_error_mean_m"), 3),
}


def drag_of(variant):
    """(plant c, whether the sampler models it) of a study.json variant, or None for another change."""
    if isinstance(variant, str):
        return (0.0, False) if variant == "full" else None
    if variant.get("from") != "full" or set(variant) - {"name", "from", "what", "config"}:
        return None
    config = variant.get("config", {})
    if set(config) - {"plant", "sampler"} or set(config.get("plant", {})) - {"drag_per_m"}:
        return None
    c = config.get("plant", {}).get("drag_per_m", 0.0)
    sampler = config.get("sampler", {})
    if not sampler:
        return (c, False)
    if sampler == {"model": "double_integrator_drag", "drag_per_m": c} and c > 0:
        return (c, True)
    return None


def variants_by_drag(study):
    """The baseline's name and {c: (naive name, matched name)} of a drag study; exit 2 otherwise."""
    base, naive, matched = None, {}, {}
    for v in study["variants"]:
        name = v if isinstance(v, str) else v["name"]
        d = drag_of(v)
        if d is None:
            fail(f"{study['name']}: variant {name} is not the full controller under a plant drag")
        c, models = d
        if c == 0:
            if base is not None:
                fail(f"{study['name']}: two variants without drag ({base}, {name})")
            base = name
        else:
            (matched if models else naive)[c] = name
    if base is None:
        fail(f"{study['name']}: no variant without drag (the baseline)")
    if not naive or set(naive) != set(matched):
        fail(f"{study['name']}: each drag needs a naive and a matched variant (naive {sorted(naive)}, "
             f"matched {sorted(matched)})")
    return base, {c: (naive[c], matched[c]) for c in sorted(naive)}


def effect(a, b, metric, families):
    return study_pool.effect(a, b, METRICS[metric][1], families)


def mean_of(runs, metric, families):
    return study_pool.mean_of(runs, METRICS[metric][1], families)


def rows_for(base, naive, matched, families):
    """One row per drag and metric over `families`."""
    rows = []
    for c in naive:
        for metric in METRICS:
            rows.append({
                "drag_per_m": c, "metric": metric,
                "baseline": mean_of(base, metric, families),
                "naive": mean_of(naive[c], metric, families),
                "matched": mean_of(matched[c], metric, families),
                "naive_minus_baseline": effect(naive[c], base, metric, families),
                "matched_minus_naive": effect(matched[c], naive[c], metric, families),
            })
    return rows


def markdown(rows):
    out = ["| plant drag c (1/m) | metric | c = 0 | naive planner | matched planner "
           "| naive − (c = 0) [95% CI] | matched − naive [95% CI] |",
           "|---|---|---|---|---|---|---|"]
    for r in rows:
        label, _, d = METRICS[r["metric"]]
        out.append(f"| {r['drag_per_m']:g} | {label} | {show(r['baseline'], d, False)} "
                   f"| {show(r['naive'], d, False)} | {show(r['matched'], d, False)} "
                   f"| {show(r['naive_minus_baseline'], d)} | {show(r['matched_minus_naive'], d)} |")
    excluding = []
    for effect_key, name in (("naive_minus_baseline", "naive − (c = 0)"), ("matched_minus_naive", "matched − naive")):
        counts = []
        for metric, (label, _, _) in METRICS.items():
            mine = [r[effect_key] for r in rows if r["metric"] == metric]
            n = sum(1 for e in mine if excludes_zero(e))
            counts.append(f"{label} {n}/{len(mine)}")
        excluding.append(f"{name}: {', '.join(counts)}")
    pairs = sorted({r["naive_minus_baseline"]["n"] for r in rows})
    return ("\n".join(out) + f"\n\n{' or '.join(map(str, pairs))} paired (family, seed) instances per cell. Rows whose 95% CI "
            f"excludes 0: {'; '.join(excluding)}.\n")


def report_section(pooled_md):
    return (f"{BEGIN}\n## Plant drag: a planner that ignores it, and one that models it\n\n"
            "Every UAV flies with quadratic drag v' = u − c |v| v (`plant/drag_per_m`); the full controller's "
            "samplers plan either with the paper's drag-free model (*naive*) or with `double_integrator_drag` at "
            "the plant's c (*matched*), over the five random families. The effects are paired over the same "
            "(family, seed) instances (the `drag` study, experiments/studies/drag.json); each family's rows are in "
            "`drag/drag.md`. THC has no drag feed-forward and "
            "its saturation is computed drag-free (docs/model.md, \"Plant drag\"). naive − (c = 0) holds both the "
            "slower flight drag causes and the planner's mismatch; matched − naive is what modelling the drag "
            "changes. The distance error is how well the aux UAVs hold the viewpoint distance (Task 2's aim).\n\n"
            f"{pooled_md}{END}\n")


def write(out, study, runs, report=None):
    """DIR/drag_pooled.json, DIR/drag.md and, given `report`, its section, from the study's runs."""
    out = pathlib.Path(out)
    base_name, by_drag = variants_by_drag(study)
    base = runs.get(base_name, {})
    naive = {c: runs.get(n, {}) for c, (n, _) in by_drag.items()}
    matched = {c: runs.get(m, {}) for c, (_, m) in by_drag.items()}

    families = sorted({family for family, _ in base})
    pooled = rows_for(base, naive, matched, families)
    by_family = {f: rows_for(base, naive, matched, [f]) for f in families}
    seeds = max(seed for _, seed in base)
    table = {"schema": "sightline.drag_study/1", "study": study["name"], "families": families, "seeds": seeds,
             "drags_per_m": sorted(by_drag), "baseline": base_name, "pooled": pooled, "by_family": by_family}
    write_atomic(out / "drag_pooled.json", json.dumps(table, indent=2) + "\n")
    pooled_md = markdown(pooled)
    md = ["# Plant drag study\n", f"## Pooled over {', '.join(families)}\n", pooled_md]
    for f in families:
        md += [f"## {f}\n", markdown(by_family[f])]
    write_atomic(out / "drag.md", "\n".join(md))
    if report:
        study_pool.put_section(report, BEGIN, END, report_section(pooled_md))


def main():
    args = study_pool.checked(PROG, study_pool.arguments(__doc__, "drag"))
    out = pathlib.Path(args.out)
    study, runs = study_pool.sweep(PROG, sightline_binary(), out, args)
    write(out, study, runs, args.report)


if __name__ == "__main__":
    main()
