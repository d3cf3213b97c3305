"""What a planner that ignores the airframe's drag costs: the full controller on the five random
scenario families with the plant's quadratic drag c (`plant/drag_per_m`) at each of DRAGS, planned
once by the paper's drag-free double integrator ("naive") and once by `double_integrator_drag`
with the plant's c ("matched"); c = 0 is the baseline both share. Every configuration flies the
same seeds, so each effect is a paired difference over (family, seed) with its 95% Student-t
interval, as the report's tables form theirs.

    /usr/bin/python3 scripts/plant_drag_study.py --out DIR [--seeds N] [--threads N] [--report REPORT.md]
        [--families A,B] [--drags C1,C2] [--samples K]   (a smaller study: tests, a quick look)

writes DIR/<naive|matched>_<c>/ (each a `sightline sweep`), DIR/table_drag.json and DIR/drag.md;
with --report, puts drag.md's pooled table into REPORT.md between its markers (replacing an
older copy, or appending the section)."""
import argparse
import json
import math
import os
import pathlib
import re
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from autotune_runs import cli, sightline_binary, summary, write_atomic  # noqa: E402

FAMILIES = ["s1_trees_random", "s2_flying_obstacles_random", "s3_tall_trees_random", "s4_task_switch_random",
            "s5_figure_eight_random"]
DRAGS = [0.05, 0.1, 0.2]  # per m; 0 is the baseline
BEGIN, END = "<!-- plant-drag:begin -->", "<!-- plant-drag:end -->"


def fail(message):
    print(f"plant_drag_study.py: {message}", file=sys.stderr)
    sys.exit(2)


def aux_mean(metric):
    """The mean of `metric` over the run's aux UAVs (every auxN_<metric> the record has)."""
    def value(record):
        xs = [v for k, v in record.items() if re.fullmatch(rf"aux\d+_{metric}", k)]
        return sum(xs) / len(xs)
    return value


# name: (label, value of a record, decimals shown)
METRICS = {
    "occluded_percent": ("% occluded", lambda r: r["occluded_percent"], 2),
    "aux_path_length_m": ("aux path length (m)", aux_mean("path_length_m"), 2),
    "aux_distance_error_mean_m": ("aux distance error (m)", aux_mean("distance_error_mean_m"), 3),
}


def config(plant_drag, matched):
    doc = {"schema": "sightline.controller/1", "plant": {"drag_per_m": plant_drag}}
    if matched:
        doc["sampler"] = {"model": "double_integrator_drag", "drag_per_m": plant_drag}
    return doc


def sweep(binary, out, name, doc, args):
    """Runs one sweep of the full controller over the families; returns {(family, seed): record}."""
    folder = out / name
    folder.mkdir(parents=True, exist_ok=True)
    write_atomic(folder / "controller.json", json.dumps(doc, indent=2) + "\n")
    extra = ["--samples", args.samples] if args.samples is not None else []
    code, _, err = cli(binary, "sweep", "--scenarios", ",".join(args.families), "--variants", "full", "--seeds",
                       args.seeds, "--threads", args.threads, "--quiet", "--config", folder / "controller.json",
                       "--out", folder, *extra)
    if code != 0:
        fail(f"sightline sweep ({name}): exit {code}: {err}")
    runs = {}
    with open(folder / "runs.jsonl") as f:
        for line in f:
            r = json.loads(line)
            runs[(r["scenario"], r["seed"])] = r
    return runs


def effect(a, b, metric, families):
    """Paired mean of metric(a) - metric(b) over the (family, seed) pairs both hold."""
    value = METRICS[metric][1]
    keys = sorted(k for k in a if k in b and k[0] in families)
    return summary([value(a[k]) - value(b[k]) for k in keys])


def mean_of(runs, metric, families):
    value = METRICS[metric][1]
    return summary([value(r) for k, r in sorted(runs.items()) if k[0] in families])


def show(s, digits, signed=True):
    d = digits
    if s["ci95_low"] is None:
        return f"{s['mean']:+.{d}f}" if signed else f"{s['mean']:.{d}f}"
    if not signed:
        return f"{s['mean']:.{d}f} ± {s['mean'] - s['ci95_low']:.{d}f}"
    return f"{s['mean']:+.{d}f} [{s['ci95_low']:+.{d}f}, {s['ci95_high']:+.{d}f}]"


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
            n = sum(1 for e in mine if e["ci95_low"] is not None and (e["ci95_low"] > 0 or e["ci95_high"] < 0))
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
            "(family, seed) instances; each family's rows are in `drag/drag.md`. THC has no drag feed-forward and "
            "its saturation is computed drag-free (docs/model.md, \"Plant drag\"). naive − (c = 0) holds both the "
            "slower flight drag causes and the planner's mismatch; matched − naive is what modelling the drag "
            "changes. The distance error is how well the aux UAVs hold the viewpoint distance (Task 2's aim).\n\n"
            f"{pooled_md}{END}\n")


def put_section(report_path, section):
    text = pathlib.Path(report_path).read_text()
    if BEGIN in text and END in text:
        start, stop = text.index(BEGIN), text.index(END) + len(END) + 1
        text = text[:start] + section + text[stop:]
    else:
        text = text.rstrip("\n") + "\n\n" + section
    write_atomic(report_path, text)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", required=True)
    ap.add_argument("--seeds", type=int, default=6)
    ap.add_argument("--threads", type=int, default=os.cpu_count() or 1)
    ap.add_argument("--report")
    ap.add_argument("--families", default=",".join(FAMILIES))
    ap.add_argument("--drags", default=",".join(f"{c:g}" for c in DRAGS))
    ap.add_argument("--samples", type=int)
    args = ap.parse_args()
    args.families = args.families.split(",")
    try:
        drags = [float(c) for c in args.drags.split(",")]
    except ValueError:
        fail(f"--drags: expected numbers (got {args.drags})")
    if not all(c > 0 and math.isfinite(c) for c in drags):
        fail(f"--drags: each must be finite and > 0; 0 is the baseline (got {args.drags})")
    if args.seeds < 2:
        fail(f"--seeds: need at least 2 for an interval (got {args.seeds})")
    if args.samples is not None and args.samples < 1:
        fail(f"--samples: must be >= 1 (got {args.samples})")
    if args.threads < 1:
        fail(f"--threads: must be >= 1 (got {args.threads})")
    if args.report and not os.path.isfile(args.report):
        fail(f"--report: {args.report}: no such file")
    binary = sightline_binary()
    out = pathlib.Path(args.out)
    base = sweep(binary, out, "naive_0", config(0.0, False), args)
    if len(set(map(repr, drags))) != len(drags):
        fail(f"--drags: each once (got {args.drags})")
    naive = {c: sweep(binary, out, f"naive_{c!r}", config(c, False), args) for c in drags}
    matched = {c: sweep(binary, out, f"matched_{c!r}", config(c, True), args) for c in drags}

    families = args.families
    pooled = rows_for(base, naive, matched, families)
    by_family = {f: rows_for(base, naive, matched, [f]) for f in families}
    table = {"schema": "sightline.drag_study/1", "families": families, "seeds": args.seeds, "drags_per_m": drags,
             "variant": "full", "samples": args.samples, "pooled": pooled, "by_family": by_family}
    write_atomic(out / "table_drag.json", json.dumps(table, indent=2) + "\n")
    pooled_md = markdown(pooled)
    md = ["# Plant drag study\n", f"## Pooled over {', '.join(families)}\n", pooled_md]
    for f in families:
        md += [f"## {f}\n", markdown(by_family[f])]
    write_atomic(out / "drag.md", "\n".join(md))
    if args.report:
        put_section(args.report, report_section(pooled_md))


if __name__ == "__main__":
    main()
