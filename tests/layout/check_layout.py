#!/usr/bin/python3
"""The tree's rooms hold: experiments/ has no source directly in it, and no file of
experiments/analysis/ reaches a controller's header (thc/, pic/, experiments/loop/,
experiments/config/) through its quoted includes, however indirectly.

    check_layout.py ROOT    exit 0 when the layout holds, 1 with one line per breach"""
import os
import re
import sys

INCLUDE = re.compile(r'^\s*#\s*include\s+"([^"]+)"', re.M)
FORBIDDEN = ("thc/", "pic/", "experiments/loop/", "experiments/config/")


def includes(root, rel, cache):
    """The repository files `rel` includes, directly."""
    if rel not in cache:
        path = os.path.join(root, rel)
        with open(path, encoding="utf-8") as f:
            cache[rel] = [i for i in INCLUDE.findall(f.read()) if os.path.isfile(os.path.join(root, i))]
    return cache[rel]


def chain_to_forbidden(root, start, cache):
    """The include chain from `start` to the first forbidden header, or None."""
    seen, stack = {start}, [(start, [start])]
    while stack:
        rel, chain = stack.pop()
        for inc in includes(root, rel, cache):
            if inc.startswith(FORBIDDEN):
                return chain + [inc]
            if inc not in seen:
                seen.add(inc)
                stack.append((inc, chain + [inc]))
    return None


def breaches(root):
    out, cache = [], {}
    loose = sorted(f for f in os.listdir(os.path.join(root, "experiments"))
                   if f.endswith((".cc", ".h")) and os.path.isfile(os.path.join(root, "experiments", f)))
    out += [f"experiments/{f}: a source directly in experiments/ (put it in its room)" for f in loose]
    analysis = os.path.join(root, "experiments", "analysis")
    for f in sorted(os.listdir(analysis)):
        if f.endswith((".cc", ".h")):
            chain = chain_to_forbidden(root, f"experiments/analysis/{f}", cache)
            if chain:
                out.append(f"{chain[0]}: reaches a controller's header: {' -> '.join(chain)}")
    return out


def main(argv):
    if len(argv) != 2:
        print(__doc__, file=sys.stderr)
        return 2
    found = breaches(argv[1])
    for line in found:
        print(line)
    return 1 if found else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
