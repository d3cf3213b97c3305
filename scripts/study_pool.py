"""What the study scripts (scripts/plant_drag_study.py, scripts/perception_study.py) share: run a
`sightline.study/1` study through `sightline sweep --study`, read its runs as
{variant: {(family, seed): record}}, pool a metric over the (family, seed) instances, pair two
variants over the instances both flew (a paired mean with its 95% Student-t interval, as the
report's tables form theirs), and put a section into a report between its markers."""
import argparse
import json
import os
import pathlib
import re
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from autotune_runs import cli, sightline_binary, summary, write_atomic  # noqa: E402


def fail(prog, message):
    """Bad input or a failed sweep: one line naming the program, exit 2."""
    print(f"{prog}: {message}", file=sys.stderr)
    sys.exit(2)


def arguments(doc, study):
    """The flags every study script takes; `study` is the built-in it runs by default."""
    ap = argparse.ArgumentParser(description=doc.splitlines()[0])
    ap.add_argument("--out", required=True)
    ap.add_argument("--study", default=study)
    ap.add_argument("--seeds", type=int)
    ap.add_argument("--threads", type=int, default=os.cpu_count() or 1)
    ap.add_argument("--report")
    return ap


def checked(prog, ap):
    """The parsed flags, refused before any run when a sweep could not use them."""
    args = ap.parse_args()
    if args.seeds is not None and args.seeds < 2:
        fail(prog, f"--seeds: need at least 2 for an interval (got {args.seeds})")
    if args.threads < 1:
        fail(prog, f"--threads: must be >= 1 (got {args.threads})")
    if args.report and not os.path.isfile(args.report):
        fail(prog, f"--report: {args.report}: no such file")
    return args


def read_runs(out):
    """{variant: {(family, seed): record}} of DIR/runs.jsonl."""
    runs = {}
    with open(pathlib.Path(out) / "runs.jsonl") as f:
        for line in f:
            r = json.loads(line)
            runs.setdefault(r["variant"], {})[(r["scenario"], r["seed"])] = r
    return runs


def sweep(prog, binary, out, args):
    """Runs the study; returns its study.json and {variant: {(family, seed): record}}."""
    seeds = ["--seeds", args.seeds] if args.seeds is not None else []
    code, _, err = cli(binary, "sweep", "--study", args.study, *seeds, "--threads", args.threads, "--quiet",
                       "--out", out)
    if code != 0:
        fail(prog, f"sightline sweep --study {args.study}: exit {code}: {err.strip()}")
    return json.loads((pathlib.Path(out) / "study.json").read_text()), read_runs(out)


def scenarios_flown(prog, out, runs, names):
    """The scenarios (or families) the variants `names` flew, sorted; exit 2 when they flew none or
    one of them lacks a scenario another flew (the pairing would silently drop it)."""
    flown = sorted({sc for name in names for sc, _ in runs.get(name, {})})
    if not flown:
        fail(prog, f"{pathlib.Path(out) / 'runs.jsonl'}: no run of the study's variants")
    for name in names:
        missing = sorted(set(flown) - {sc for sc, _ in runs.get(name, {})})
        if missing:
            fail(prog, f"{pathlib.Path(out) / 'runs.jsonl'}: variant {name} has no run of {', '.join(missing)}")
    return flown


def main_with_figure(prog, doc, study, write):
    """A study script's main: its flags and --figure, the sweep, then write(out, study, runs, report, figure)."""
    ap = arguments(doc, study)
    ap.add_argument("--figure")
    args = checked(prog, ap)
    out = pathlib.Path(args.out)
    study_doc, runs = sweep(prog, sightline_binary(), out, args)
    write(out, study_doc, runs, args.report, args.figure)


def aux_values(record, metric):
    """Every auxN_<metric> of the record; KeyError when it has none (runs without that metric)."""
    xs = [v for k, v in record.items() if re.fullmatch(rf"aux\d+_{metric}", k)]
    if not xs:
        raise KeyError(f"aux*_{metric}")
    return xs


def aux_mean(metric):
    """The mean of `metric` over the run's aux UAVs (every auxN_<metric> the record has)."""
    def value(record):
        xs = aux_values(record, metric)
        return sum(xs) / len(xs)
    return value


def effect(a, b, value, families):
    """Paired mean of value(a) - value(b) over the (family, seed) pairs both hold."""
    keys = sorted(k for k in a if k in b and k[0] in families)
    return summary([value(a[k]) - value(b[k]) for k in keys])


def mean_of(runs, value, families):
    return summary([value(r) for k, r in sorted(runs.items()) if k[0] in families])


def excludes_zero(s):
    return s["ci95_low"] is not None and (s["ci95_low"] > 0 or s["ci95_high"] < 0)


def show(s, digits, signed=True):
    """A summary as the tables show it: mean ± half-width, or a signed effect [95% CI]."""
    d = digits
    if s["ci95_low"] is None:
        return f"{s['mean']:+.{d}f}" if signed else f"{s['mean']:.{d}f}"
    if not signed:
        return f"{s['mean']:.{d}f} ± {s['mean'] - s['ci95_low']:.{d}f}"
    return f"{s['mean']:+.{d}f} [{s['ci95_low']:+.{d}f}, {s['ci95_high']:+.{d}f}]"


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
