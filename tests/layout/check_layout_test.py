#!/usr/bin/python3
"""check_layout.py finds a loose source in experiments/ and an analysis file that reaches a
controller header through another header, and passes a tree without them."""
import os
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
CHECKER = os.path.join(HERE, "check_layout.py")
sys.path.insert(0, os.path.join(HERE, "..", "docs"))
from check_docs_test import write  # noqa: E402  (a file of a throwaway tree)


def check(root):
    r = subprocess.run([sys.executable, CHECKER, root], capture_output=True, text=True)
    return r.returncode, r.stdout


def main():
    failures = []
    with tempfile.TemporaryDirectory() as root:
        write(root, "thc/controller.h", "")
        write(root, "experiments/records/run_record.h", '#include <map>\n')
        write(root, "experiments/analysis/tables.h", '#include "experiments/records/run_record.h"\n')
        write(root, "experiments/analysis/tables.cc", '#include "experiments/analysis/tables.h"\n')
        code, out = check(root)
        if code != 0:
            failures.append(f"a clean tree fails: {out}")
        write(root, "experiments/records/run_record.h", '#include "thc/controller.h"\n')
        write(root, "experiments/loose.cc", "")
        code, out = check(root)
        want = ["experiments/loose.cc: a source directly in experiments/ (put it in its room)",
                "experiments/analysis/tables.cc: reaches a controller's header: experiments/analysis/tables.cc -> "
                "experiments/analysis/tables.h -> experiments/records/run_record.h -> thc/controller.h"]
        if code != 1 or any(w not in out.splitlines() for w in want):
            failures.append(f"breaches missed: exit {code}: {out}")
    for f in failures:
        print("FAIL:", f)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
