"""scripts/compare_precision.py on two small real sweeps, one per precision."""
import json
import subprocess

from conftest import CLI, ROOT

SCRIPT = ROOT / "scripts" / "compare_precision.py"


def sweep(out, *flags):
    done = subprocess.run([str(CLI), "sweep", "--scenarios", "s1_trees", "--variants", "full,no_los,pid",
                           "--seeds", "3", "--samples", "64", "--threads", "1", "--quiet", "--out", str(out), *flags],
                          capture_output=True, text=True)
    assert done.returncode == 0, done.stderr


def records(sweep_dir):
    with open(sweep_dir / "runs.jsonl") as f:
        return {(r["variant"], r["seed"]): r for r in map(json.loads, f) if r}


def test_rows_are_the_paired_differences_of_each_precision(tmp_path):
    sweep(tmp_path / "double")
    sweep(tmp_path / "float", "--precision", "float")
    done = subprocess.run(["/usr/bin/python3", str(SCRIPT), str(tmp_path / "double"), str(tmp_path / "float"),
                           "--out", str(tmp_path / "cmp")], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    rows = json.loads((tmp_path / "cmp" / "precision.json").read_text())
    # no_los: occluded %; pid: occluded % and three path lengths (no_distance did not run).
    assert sorted((r["ablated"], r["metric"]) for r in rows) == sorted(
        [("no_los", "occluded_percent"), ("pid", "occluded_percent"), ("pid", "main_path_length_m"),
         ("pid", "aux1_path_length_m"), ("pid", "aux2_path_length_m")])
    for precision in ("double", "float"):
        runs = records(tmp_path / precision)
        for r in rows:
            diffs = [runs[("full", s)][r["metric"]] - runs[(r["ablated"], s)][r["metric"]] for s in (1, 2, 3)]
            assert abs(r[precision]["mean"] - sum(diffs) / 3) < 1e-12
            assert r[precision]["n"] == 3
    assert any(r["double"]["mean"] != r["float"]["mean"] for r in rows)  # two different computations
    md = (tmp_path / "cmp" / "precision.md").read_text()
    assert f"in {sum(r['same_direction'] for r in rows)} of {len(rows)} rows" in md


def test_a_missing_sweep_is_one_line_and_exit_two(tmp_path):
    done = subprocess.run(["/usr/bin/python3", str(SCRIPT), str(tmp_path / "nowhere"), str(tmp_path),
                           "--out", str(tmp_path / "cmp")], capture_output=True, text=True)
    assert done.returncode == 2
    assert done.stderr == f"compare_precision.py: {tmp_path / 'nowhere'}: not a directory\n"
    assert not (tmp_path / "cmp").exists()
