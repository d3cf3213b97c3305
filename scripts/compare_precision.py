"""Do float32 rollouts reproduce the tables' directions? Reads two sweeps of the same scenarios
and seeds, one per precision (`sightline sweep` and `sightline sweep --precision float`), and
for every scenario and every comparison of the double sweep's study (its study.json; the
built-in paper study's for a sweep without one: experiments/studies/paper.json) forms the
paired difference treated - ablated over seeds, per UAV where the comparison has them, with its
95% Student-t interval in each precision. A row agrees when both means have the same sign; a
row whose double interval excludes zero keeps its significance when the float one does too.

    /usr/bin/python3 scripts/compare_precision.py DOUBLE_SWEEP FLOAT_SWEEP --out DIR

writes DIR/precision.json and DIR/precision.md."""
import argparse
import json
import os
import re
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from autotune_runs import fail as autotune_runs_fail, summary  # noqa: E402  (the project's mean and 95% t interval)

STUDIES = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "experiments", "studies")


def load_comparisons(sweep_dir):
    """The comparisons of the sweep's study (sightline.study/1)."""
    path = os.path.join(sweep_dir, "study.json")
    if not os.path.exists(path):
        path = os.path.join(STUDIES, "paper.json")
    with open(path) as f:
        return json.load(f)["comparisons"]


def metric_keys(comparison, aux):
    """The runs.jsonl keys of a comparison's metrics for a scenario whose aux UAVs are `aux`."""
    keys = []
    for uav in [comparison["uavs"]] if isinstance(comparison["uavs"], str) else comparison["uavs"]:
        names = [None] if uav == "all" else aux if uav == "aux" else [uav]
        for metric in comparison["metrics"]:
            keys += [metric if u is None else f"{u}_{metric}" for u in names]
    return keys


def aux_uavs(runs, scenario):
    """aux1 .. auxN, every aux UAV the scenario's records name, in order."""
    names = {m.group(1) for (sc, _, _), r in runs.items() if sc == scenario
             for m in [re.fullmatch(r"(aux\d+)_path_length_m", k) for k in r] if m}
    return sorted(names, key=lambda n: int(n[3:]))


def fail(message):
    autotune_runs_fail("compare_precision.py", message)


def load_runs(sweep_dir):
    """{(scenario, variant, seed): record} from every runs*.jsonl of a sweep directory."""
    if not os.path.isdir(sweep_dir):
        fail(f"{sweep_dir}: not a directory")
    runs = {}
    for name in sorted(os.listdir(sweep_dir)):
        if name.startswith("runs") and name.endswith(".jsonl"):
            with open(os.path.join(sweep_dir, name)) as f:
                for line in f:
                    if line.strip():
                        r = json.loads(line)
                        runs[(r["scenario"], r["variant"], r["seed"])] = r
    if not runs:
        fail(f"{sweep_dir}: no runs*.jsonl records")
    return runs


def paired(runs, scenario, treated, ablated, metric):
    seeds = sorted(s for (sc, v, s) in runs if sc == scenario and v == treated)
    diffs = [runs[(scenario, treated, s)][metric] - runs[(scenario, ablated, s)][metric]
             for s in seeds if (scenario, ablated, s) in runs and metric in runs[(scenario, treated, s)]]
    return summary(diffs) if diffs else None


def significant(s):
    return bool(s["ci95_low"] is not None and (s["ci95_low"] > 0 or s["ci95_high"] < 0))


def sign(x):
    return (x > 0) - (x < 0)


def compare(double_runs, float_runs, comparisons):
    scenarios = sorted({sc for (sc, _, _) in double_runs})
    rows = []
    for scenario in scenarios:
        aux = aux_uavs(double_runs, scenario)
        for c in comparisons:
            for metric in metric_keys(c, aux):
                d = paired(double_runs, scenario, c["treated"], c["ablated"], metric)
                f = paired(float_runs, scenario, c["treated"], c["ablated"], metric)
                if d is None or f is None:
                    continue
                rows.append({"table": c["table"], "scenario": scenario, "treated": c["treated"],
                             "ablated": c["ablated"], "metric": metric, "double": d, "float": f,
                             "same_direction": sign(d["mean"]) == sign(f["mean"]),
                             "double_significant": significant(d), "float_significant": significant(f)})
    return rows


def show(s):
    if s["ci95_low"] is None:
        return f"{s['mean']:+.3f}"
    return f"{s['mean']:+.3f} [{s['ci95_low']:+.3f}, {s['ci95_high']:+.3f}]"


def markdown(rows):
    agree = sum(r["same_direction"] for r in rows)
    sig = [r for r in rows if r["double_significant"]]
    kept = sum(r["float_significant"] and r["same_direction"] for r in sig)
    lines = ["# Float32 rollouts against double: the tables' directions", "",
             "Paired differences treated - ablated over seeds, 95% Student-t intervals; the same scenarios "
             "and seeds in both precisions.", "",
             f"- Same direction (sign of the mean) in {agree} of {len(rows)} rows.",
             f"- Of the {len(sig)} rows whose double interval excludes 0, {kept} exclude 0 in float too, "
             "with the same sign.", "",
             "| table | scenario | treated | ablated | metric | double | float | same direction |",
             "|---|---|---|---|---|---|---|---|"]
    for r in rows:
        mark = "yes" if r["same_direction"] else "**no**"
        lines.append(f"| {r['table']} | {r['scenario']} | {r['treated']} | {r['ablated']} | {r['metric']} | {show(r['double'])}"
                     f"{' *' if r['double_significant'] else ''} | {show(r['float'])}"
                     f"{' *' if r['float_significant'] else ''} | {mark} |")
    lines += ["", "\\* the interval excludes 0."]
    return "\n".join(lines) + "\n"


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("double_sweep")
    parser.add_argument("float_sweep")
    parser.add_argument("--out", required=True)
    args = parser.parse_args()
    rows = compare(load_runs(args.double_sweep), load_runs(args.float_sweep), load_comparisons(args.double_sweep))
    if not rows:
        fail("the two sweeps share no scenario with both variants of a comparison")
    os.makedirs(args.out, exist_ok=True)
    with open(os.path.join(args.out, "precision.json"), "w") as f:
        json.dump(rows, f, indent=1, sort_keys=True)
        f.write("\n")
    with open(os.path.join(args.out, "precision.md"), "w") as f:
        f.write(markdown(rows))


if __name__ == "__main__":
    main()
