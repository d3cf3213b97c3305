#!/usr/bin/env python3
"""Every example in README.md and docs/ is a test: the pages' runnable blocks run as a newcomer
walks them (README.md, then the pages in its Documentation list's order, each page's blocks in
order), in one fresh scratch folder that looks like a clone after its build, and each must exit 0
(and print what a following `output` block shows). A failure ends its page's walk.

A fenced block's info string says what it is:
  sh       a shell block, run with bash (-e -u -o pipefail);
  python   a Python block, run with /usr/bin/python3 (the module from the build on PYTHONPATH);
  output   what the runnable block above it prints: each non-empty line must be in its output;
  text, json, cmake, ...: illustration, never run.
A block with no info string is refused (mark it), and so is a runnable block that is only
illustration: the line before it says `<!-- example: not run: WHY -->`.

The scratch folder holds a link to every top-level entry of the repository, `build/` to the build
tree given, and `results/` as a copy of its committed files (what a clone has): an example that
writes into results/ fails (examples write under out/). Long examples run scaled by SIGHTLINE_MAX_SEEDS (docs/usage.md, "Environment"),
which this test sets to 1 unless it is set already.

Usage: run_examples.py ROOT BUILD [PAGE ...] [--keep DIR] [--list]
  PAGE: README.md or docs/NAME.md (default: the walk above). --list prints each
  block's place and what is done with it. Exit 1 if an example failed, 2 on bad usage.
"""
import argparse
import filecmp
import os
import pathlib
import re
import shutil
import subprocess
import sys
import tempfile

RUNNABLE = {"sh", "python"}
ILLUSTRATION = {"text", "json", "cmake", "output"}
NOT_RUN = re.compile(r"^<!-- example: not run: (.+) -->$")
TIMEOUT_S = 900


def blocks(page):
    """(line, info, code, reason-not-run, expected output) for each fenced block of a page."""
    lines = page.read_text().split("\n")
    out, i = [], 0
    while i < len(lines):
        m = re.match(r"^```(\S*)\s*$", lines[i])
        if not m:
            i += 1
            continue
        start, info = i + 1, m.group(1)
        j = i + 1
        while j < len(lines) and not lines[j].startswith("```"):
            j += 1
        code = "\n".join(lines[i + 1:j]) + "\n"
        prev = next((lines[k] for k in range(i - 1, -1, -1) if lines[k].strip()), "")
        reason = NOT_RUN.match(prev.strip())
        out.append({"line": start, "info": info, "code": code, "not_run": reason.group(1) if reason else None,
                    "output": None})
        if info == "output" and len(out) >= 2:
            out[-2]["output"] = code
        i = j + 1
    return out


def walk_order(root):
    """README.md, then the docs pages in the order its Documentation list gives them, then any
    other page of docs/: the path a newcomer takes."""
    listed = re.findall(r"^- \[(docs/[\w-]+\.md)\]", (root / "README.md").read_text(), re.M)
    rest = sorted(f"docs/{p.name}" for p in (root / "docs").glob("*.md") if f"docs/{p.name}" not in listed)
    return ["README.md"] + listed + rest


def scratch(root, build, where):
    """A folder that looks like a clone after its build: links to the repository's entries,
    build/ to the build tree, results/ copied."""
    where.mkdir(parents=True)
    for entry in root.iterdir():
        if entry.name in (".git", "build", "results") or entry.name.startswith("build-"):
            continue
        (where / entry.name).symlink_to(entry)
    (where / "build").symlink_to(build)
    # results/ as a clone has it: the committed files only (a regeneration leaves more beside them).
    listed = subprocess.run(["git", "-C", str(root), "ls-files", "-z", "results"], capture_output=True, text=True)
    if listed.returncode != 0:
        shutil.copytree(root / "results", where / "results", symlinks=True)
        return where
    for rel in filter(None, listed.stdout.split("\0")):
        (where / rel).parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(root / rel, where / rel)
    return where


def results_changed(root, where, committed):
    """The first file of results/ the examples added, removed or changed ("" if none), against
    the copy of it the scratch folder started from (`committed`)."""
    def walk(cmp, rel):
        for name in cmp.left_only + cmp.right_only + cmp.diff_files + cmp.funny_files:
            return str(rel / name)
        for name, sub in cmp.subdirs.items():
            found = walk(sub, rel / name)
            if found:
                return found
        return ""
    return walk(filecmp.dircmp(committed, where / "results", ignore=[]), pathlib.Path("results"))


def run_block(block, where, env):
    cmd = ["bash", "-euo", "pipefail", "-c", block["code"]] if block["info"] == "sh" else ["/usr/bin/python3", "-c", block["code"]]
    try:
        done = subprocess.run(cmd, cwd=where, env=env, capture_output=True, text=True, timeout=TIMEOUT_S)
    except subprocess.TimeoutExpired:
        return f"did not finish in {TIMEOUT_S} s"
    said = done.stdout + done.stderr
    if done.returncode != 0:
        tail = " | ".join(said.strip().split("\n")[-3:])
        return f"exit {done.returncode}: {tail}"
    if block["output"]:
        for want in (line.strip() for line in block["output"].split("\n")):
            if want and want not in said:
                return f"its output lacks '{want}' (the page's output block)"
    return ""


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("root")
    ap.add_argument("build")
    ap.add_argument("pages", nargs="*")
    ap.add_argument("--keep")
    ap.add_argument("--list", action="store_true")
    args = ap.parse_args()
    root, build = pathlib.Path(args.root).resolve(), pathlib.Path(args.build).resolve()
    pages = args.pages or walk_order(root)
    for p in pages:
        if not (root / p).is_file():
            print(f"run_examples.py: {p}: no such page", file=sys.stderr)
            return 2
    env = dict(os.environ)
    env.setdefault("SIGHTLINE_MAX_SEEDS", "1")
    env["PYTHONPATH"] = str(build / "python") + os.pathsep + env.get("PYTHONPATH", "")
    base = pathlib.Path(args.keep) if args.keep else pathlib.Path(tempfile.mkdtemp(prefix="sightline_examples_"))
    failures, ran, where = [], 0, None
    try:
        for p in pages:
            found = blocks(root / p)
            for b in found:
                place = f"{p}:{b['line']}"
                if b["info"] == "":
                    failures.append(f"{place}: a block with no info string (mark it sh, python or text)")
                    continue
                if b["info"] not in RUNNABLE:
                    if b["info"] not in ILLUSTRATION:
                        failures.append(f"{place}: unknown info string '{b['info']}'")
                    continue
                if b["not_run"]:
                    if args.list:
                        print(f"{place}: not run: {b['not_run']}")
                    continue
                if args.list:
                    print(f"{place}: {b['info']}")
                    continue
                if where is None:
                    where = scratch(root, build, base / "clone")
                    shutil.copytree(where / "results", base / "results_at_start")
                ran += 1
                problem = run_block(b, where, env)
                changed = results_changed(root, where, base / "results_at_start") if not problem else ""
                if changed:
                    problem = f"it wrote into results/ ({changed}); examples write under out/"
                print(f"run_examples.py: {'FAIL' if problem else 'ok'}: {place} ({b['info']}){': ' + problem if problem else ''}",
                      file=sys.stderr)
                if problem:
                    failures.append(f"{place}: {problem}")
                    break  # the page's later examples may build on this one
    finally:
        if not args.keep:
            shutil.rmtree(base, ignore_errors=True)
    for f in failures:
        print(f"run_examples.py: {f}", file=sys.stderr)
    if not args.list:
        print(f"run_examples.py: {ran} examples run, {len(failures)} failed", file=sys.stderr)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
