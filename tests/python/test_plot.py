"""scripts/plot.py: `figures` refuses a folder without the recorded runs it draws (one line, exit 2,
nothing written); `study` draws a study's comparisons from its sweep's tables."""
import json
import subprocess

from conftest import CLI, ROOT

PLOT = ROOT / "scripts" / "plot.py"


def plot(*args):
    return subprocess.run(["/usr/bin/python3", str(PLOT), *args], capture_output=True, text=True)


def test_figures_without_the_recorded_runs_is_refused_and_writes_nothing(tmp_path):
    (tmp_path / "trajectories" / "s1_trees" / "full").mkdir(parents=True)
    done = plot("figures", str(tmp_path))
    assert done.returncode == 2, done.stderr
    assert done.stderr.count("\n") == 1, done.stderr
    assert f"{tmp_path}/trajectories/s1_trees/full/trajectory.json: missing" in done.stderr
    assert "sightline run --scenario S --variant V --seed 1" in done.stderr
    assert not list(tmp_path.glob("*.png"))


def test_study_draws_the_comparisons_of_a_small_study(tmp_path):
    doc = json.loads((ROOT / "examples" / "studies" / "first.json").read_text())
    doc["seeds"] = 3
    doc["scenarios"] = ["forest", "s1_trees"]  # a family's rows and a fixed scenario's
    study = tmp_path / "small.json"
    study.write_text(json.dumps(doc))
    out = tmp_path / "out"
    done = subprocess.run([str(CLI), "sweep", "--study", str(study), "--quiet", "--threads", "2", "--out", str(out)],
                          capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    done = plot("study", str(out))
    assert done.returncode == 0, done.stderr
    assert (out / "fig_study.png").stat().st_size > 10000
    import sys
    sys.path.insert(0, str(ROOT / "scripts"))
    from plot_study import panels
    name, found = panels(str(out))
    assert name == "first"
    titles = [t for t, *_ in found]
    assert titles == ["task3_by_pid: occluded_percent", "task3_by_pid: path_length_m",
                      "task3_by_pid: distance_error_mean_m"]
    rows = dict((label, (t, a, e)) for label, t, a, e in found[0][1])
    robust = next(r for r in json.loads((out / "table_robustness.json").read_text())
                  if r["metric"] == "occluded_percent" and r["scenario"] == "forest")
    assert rows["forest"][2] == (robust["effect_mean"], *robust["effect_ci95"])  # the sweep's numbers, not recomputed
    assert rows["s1_trees"][2] is None  # a fixed scenario's rows: each variant, no paired effect


def test_study_without_a_sweep_is_one_line_and_exit_2(tmp_path):
    done = plot("study", str(tmp_path))
    assert done.returncode == 2 and done.stderr.count("\n") == 1 and "study.json: missing" in done.stderr, done.stderr
