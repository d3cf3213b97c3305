"""scripts/compare_runs.py on hand-made run records: what moved, by how much, where, and the
collision counts per variant; nothing moved when only timings and hashes differ; bad input."""
import json
import subprocess

from conftest import ROOT

SCRIPT = ROOT / "scripts" / "compare_runs.py"


def record(scenario, variant, seed, **metrics):
    r = {"scenario": scenario, "variant": variant, "seed": seed, "occluded_percent": 1.0, "collisions": 0,
         "steps_outside_world": 0, "aux1_min_clearance_m": 2.0, "wall_s": 0.5, "config_hash": "a", "git_revision": "x"}
    r.update(metrics)
    return r


def write(folder, records, sub=""):
    d = folder / sub
    d.mkdir(parents=True, exist_ok=True)
    (d / "runs.jsonl").write_text("".join(json.dumps(r) + "\n" for r in records))


def compare(tmp_path, *flags):
    return subprocess.run(["/usr/bin/python3", str(SCRIPT), "--before", str(tmp_path / "before"), "--after",
                           str(tmp_path / "after"), *flags], capture_output=True, text=True)


def test_the_metrics_that_moved_with_their_largest_change_and_the_collision_counts(tmp_path):
    before = [record("s1", "full", 1), record("s1", "full", 2), record("s2", "pid", 1)]
    after = [record("s1", "full", 1, aux1_min_clearance_m=1.75, wall_s=9.0),
             record("s1", "full", 2, aux1_min_clearance_m=1.5, collisions=3),
             record("s2", "pid", 1, wall_s=0.1, config_hash="b", git_revision="y")]
    write(tmp_path / "before", before)
    write(tmp_path / "after", after)
    write(tmp_path / "before", before[:1], "float")
    write(tmp_path / "after", after[:1] + [record("s9", "full", 1)], "float")
    report = tmp_path / "report.md"
    report.write_text("# Report\n")
    done = compare(tmp_path, "--report", str(report))
    assert done.returncode == 0, done.stderr
    text = report.read_text()
    assert "- `runs.jsonl`: 3 runs compared, 2 with some metric changed:" in text
    assert "  - `aux1_min_clearance_m`: 2 runs, largest change 0.5 (s1)" in text
    assert "  - `collisions`: 1 runs, largest change 3 (s1)" in text
    assert "  - `collisions` per variant, before → after: full 0 → 3" in text
    assert "pid" not in text.split("per variant")[1]  # timings and hashes alone are no change
    assert "- `float/runs.jsonl`: 1 runs compared, 1 with some metric changed, 1 new:" in text
    # Run again: the section is replaced, not added.
    assert compare(tmp_path, "--report", str(report)).returncode == 0
    assert report.read_text() == text


def test_identical_runs_moved_nothing(tmp_path):
    runs = [record("s1", "full", 1), record("s1", "no_los", 1)]
    write(tmp_path / "before", runs)
    write(tmp_path / "after", [dict(r, wall_s=7.0) for r in runs])
    done = compare(tmp_path)
    assert done.returncode == 0, done.stderr
    assert "- `runs.jsonl`: 2 runs compared, 0 with some metric changed." in done.stdout


def test_bad_input_is_one_line_and_exit_2(tmp_path):
    (tmp_path / "before").mkdir()
    (tmp_path / "after").mkdir()
    done = compare(tmp_path)
    assert done.returncode == 2 and done.stderr.count("\n") == 1 and "no runs.jsonl" in done.stderr
    write(tmp_path / "before", [record("s1", "full", 1)])
    (tmp_path / "after" / "runs.jsonl").write_text('{"scenario": "s1"}\n')
    done = compare(tmp_path)
    assert done.returncode == 2 and "runs.jsonl:1: not a run record" in done.stderr, done.stderr


def test_put_section_replaces_an_older_section_and_appends_a_missing_one(tmp_path):
    import sys
    sys.path.insert(0, str(ROOT / "scripts"))
    from compare_runs import put_section
    report = tmp_path / "report.md"
    report.write_text("# A report\n\nbefore\n\n<!-- x:begin -->\nold\n<!-- x:end -->\n\n## after\n")
    for _ in range(2):
        put_section(report, "<!-- x:begin -->", "<!-- x:end -->", "<!-- x:begin -->\nnew\n<!-- x:end -->\n")
        assert report.read_text() == "# A report\n\nbefore\n\n<!-- x:begin -->\nnew\n<!-- x:end -->\n\n## after\n"
    report.write_text("# A report\n\n\n")
    put_section(report, "<!-- x:begin -->", "<!-- x:end -->", "<!-- x:begin -->\nnew\n<!-- x:end -->\n")
    assert report.read_text() == "# A report\n\n<!-- x:begin -->\nnew\n<!-- x:end -->\n"
