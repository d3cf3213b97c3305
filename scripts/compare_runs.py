"""Run by run, what a regeneration of results/ moved: each runs.jsonl under BEFORE against the one
at the same place under AFTER, matched by (scenario, variant, seed), every metric compared exactly
(timings, hashes and the build revision aside), and a report section saying which metrics moved,
in which scenarios, by how much, and how the collision counts changed per variant.

Usage: compare_runs.py --before DIR --after DIR [--report report.md]
  DIR holds runs.jsonl files (results/ and its study folders); BEFORE is a copy of the committed
  ones (scripts/reproduce takes them from git's HEAD). Without --report the section is printed.
Exit 2 with one line on bad input (no runs.jsonl under either folder, a malformed record)."""
import argparse
import json
import os
import pathlib
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from autotune_runs import fail, write_atomic  # noqa: E402

PROG = "compare_runs.py"
BEGIN, END = "<!-- compare_runs: begin -->", "<!-- compare_runs: end -->"
# Fields that vary from run to run without the results changing, or that name the build.
UNCOMPARED = {"wall_s", "control_step_ms_mean", "control_step_ms_max", "git_revision", "config_hash",
              "base_config_hash", "scenario_hash", "study_hash", "sampler"}
KEY = ("scenario", "variant", "seed")
COUNTS = ("collisions", "steps_outside_world")


def put_section(report_path, begin, end, section):
    """Replaces the report's section between `begin` and `end` (with the newline after `end`) by
    `section`, or appends it after a blank line when the report has none."""
    text = pathlib.Path(report_path).read_text()
    if begin in text and end in text:
        start, stop = text.index(begin), text.index(end) + len(end) + 1
        text = text[:start] + section + text[stop:]
    else:
        text = text.rstrip("\n") + "\n\n" + section
    write_atomic(report_path, text)


def read(path):
    """{(scenario, variant, seed): record} of one runs.jsonl."""
    runs = {}
    with open(path) as f:
        for n, line in enumerate(f, 1):
            try:
                r = json.loads(line)
                runs[tuple(r[k] for k in KEY)] = r
            except (ValueError, KeyError) as e:
                fail(PROG, f"{path}:{n}: not a run record ({e})")
    return runs


def metrics(record):
    """The record's numbers: its metrics (a mark such as random_family is a boolean, not one)."""
    return {k: v for k, v in record.items()
            if k not in UNCOMPARED and k not in KEY and isinstance(v, (int, float)) and not isinstance(v, bool)}


def compare(before, after):
    """What moved between two {key: record}: the runs compared, those with any metric changed,
    per metric (runs changed, largest |change|, scenarios), and per variant the count metrics'
    totals before and after."""
    common = sorted(set(before) & set(after))
    moved, by_metric, counts = 0, {}, {}
    for key in common:
        a, b = metrics(before[key]), metrics(after[key])
        changed = False
        for m in sorted(set(a) | set(b)):
            x, y = a.get(m), b.get(m)
            if x == y:
                continue
            changed = True
            e = by_metric.setdefault(m, {"runs": 0, "largest": 0.0, "scenarios": set()})
            e["runs"] += 1
            e["scenarios"].add(key[0])
            if x is not None and y is not None:
                e["largest"] = max(e["largest"], abs(y - x))
        moved += changed
        for m in COUNTS:
            c = counts.setdefault(key[1], {}).setdefault(m, [0, 0])
            c[0] += before[key].get(m, 0)
            c[1] += after[key].get(m, 0)
    return {"compared": len(common), "only_before": len(set(before) - set(after)),
            "only_after": len(set(after) - set(before)), "moved": moved, "by_metric": by_metric, "counts": counts}


def section(results):
    lines = [BEGIN, "## What moved against the committed results", "",
             "Each run against the run of the same scenario, variant and seed in the committed results "
             "(`scripts/reproduce` compares with git's HEAD, `scripts/compare_runs.py`; timings, hashes and the build revision "
             "aside, every metric compared exactly); a metric not listed is identical in every run.", ""]
    for name, r in results:
        head = (f"- `{name}`: {r['compared']} runs compared, {r['moved']} with some metric changed"
                + (f", {r['only_before']} no longer run" if r["only_before"] else "")
                + (f", {r['only_after']} new" if r["only_after"] else ""))
        lines.append(head + ("." if not r["by_metric"] else ":"))
        for m, e in sorted(r["by_metric"].items()):
            scen = ", ".join(sorted(e["scenarios"])) if len(e["scenarios"]) <= 4 else f"{len(e['scenarios'])} scenarios"
            lines.append(f"  - `{m}`: {e['runs']} runs, largest change {e['largest']:.4g} ({scen})")
        for m in COUNTS:
            moved = {v: c[m] for v, c in sorted(r["counts"].items()) if c[m][0] != c[m][1]}
            if moved:
                lines.append(f"  - `{m}` per variant, before → after: "
                             + "; ".join(f"{v} {a} → {b}" for v, (a, b) in moved.items()))
    lines += ["", END]
    return "\n".join(lines) + "\n"


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--before", required=True)
    ap.add_argument("--after", required=True)
    ap.add_argument("--report")
    args = ap.parse_args()
    before, after = pathlib.Path(args.before), pathlib.Path(args.after)
    for d in (before, after):
        if not d.is_dir():
            fail(PROG, f"{d}: no such folder")
    files = sorted(p.relative_to(after) for p in after.rglob("runs.jsonl"))
    files = [f for f in files if (before / f).is_file()]
    if not files:
        fail(PROG, f"no runs.jsonl under both {before} and {after}")
    if args.report and not os.path.isfile(args.report):
        fail(PROG, f"--report: {args.report}: no such file")
    results = [(str(f), compare(read(before / f), read(after / f))) for f in files]
    text = section(results)
    if args.report:
        put_section(args.report, BEGIN, END, text)
    else:
        sys.stdout.write(text)


if __name__ == "__main__":
    main()
