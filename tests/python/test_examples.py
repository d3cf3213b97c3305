"""The Python examples run headless and write what they say."""
import csv
import os
import subprocess
import sys

from conftest import BUILD, ROOT, sightline


def test_sweep_example_writes_the_runs_table_and_the_figure(tmp_path):
    env = dict(os.environ, MPLBACKEND="Agg", PYTHONPATH=str(BUILD / "python"))
    env.pop("DISPLAY", None)
    done = subprocess.run([sys.executable, str(ROOT / "examples/python/sweep_occlusion.py"),
                           "--scenarios", "s1_trees,s4_task_switch", "--variants", "full,no_los",
                           "--seeds", "1", "--samples", "128", "--out", str(tmp_path)],
                          capture_output=True, text=True, env=env)
    assert done.returncode == 0, done.stderr
    assert (tmp_path / "occlusion.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    rows = list(csv.DictReader(open(tmp_path / "occlusion.csv")))
    assert [(r["scenario"], r["variant"]) for r in rows] == [
        ("s1_trees", "full"), ("s1_trees", "no_los"), ("s4_task_switch", "full"), ("s4_task_switch", "no_los")]
    # The example's count from the arrays is the library's metric.
    for r in rows:
        run = sightline.simulate(r["scenario"], variant=r["variant"], seed=1, config={"sampler": {"samples": 128}})
        assert float(r["occluded_percent"]) == run.metrics["occluded_percent"]
        assert int(r["collisions"]) == run.metrics["collisions"]
