"""scripts/plot.py: `figures` refuses a folder without the recorded runs it draws (one line, exit 2,
nothing written); `study` draws a study's comparisons from its sweep's tables, and each pooled
block's figure from its numbers."""
import json
import subprocess

from conftest import CLI, ROOT

PLOT = ROOT / "scripts" / "plot.py"


def plot(*args):
    return subprocess.run(["/usr/bin/python3", str(PLOT), *args], capture_output=True, text=True)


def sweep(doc, tmp_path):
    """Runs the study `doc` into tmp_path/out; returns the folder."""
    study = tmp_path / f"{doc['name']}.json"
    study.write_text(json.dumps(doc))
    out = tmp_path / "out"
    done = subprocess.run([str(CLI), "sweep", "--study", str(study), "--quiet", "--threads", "2", "--out", str(out)],
                          capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    return out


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
    out = sweep(doc, tmp_path)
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


def test_study_draws_each_pooled_block_from_its_numbers(tmp_path, monkeypatch):
    doc = {"schema": "sightline.study/1", "name": "kh", "seeds": 2, "scenarios": ["forest"],
           "config": {"sampler": {"samples": 16, "horizon": 5}},
           "factors": {"K": "/sampler/samples", "H": "/sampler/horizon"},
           "variants": ["full", {"name": "k32", "from": "full", "config": {"sampler": {"samples": 32}}},
                        {"name": "h8", "from": "full", "config": {"sampler": {"horizon": 8}}}],
           "pooled": [{"name": "kh", "over": "instances", "baseline": {"K": 16, "H": 5},
                       "metrics": ["occluded_percent", {"metric": "path_length_m", "uavs": "aux", "reduce": "mean"}],
                       "figure": {"x": "K", "series": "H", "log_x": True}},
                      {"name": "plain", "metrics": ["collisions"]}]}
    out = sweep(doc, tmp_path)
    import sys
    sys.path.insert(0, str(ROOT / "scripts"))
    import matplotlib.axes
    import plot_study
    drawn = []
    original = matplotlib.axes.Axes.errorbar

    def record(self, x, y, yerr=None, **kw):
        drawn.append((self.get_ylabel(), kw.get("label"), list(y), list(yerr)))
        return original(self, x, y, yerr=yerr, **kw)
    monkeypatch.setattr(matplotlib.axes.Axes, "errorbar", record)
    assert plot_study.study_figure(str(out)) == [str(out / "fig_kh.png")]  # the block without a figure draws none
    assert (out / "fig_kh.png").stat().st_size > 10000 and not (out / "fig_study.png").exists()
    levels = json.loads((out / "pooled_kh.json").read_text())["levels"]
    for key in ("occluded_percent", "aux_mean_path_length_m"):
        for h in (5, 8):
            mine = sorted((lv for lv in levels if lv["factors"]["H"] == h), key=lambda lv: lv["factors"]["K"])
            means = [lv["metrics"][key]["mean"] for lv in mine]
            expected = ([m["mean"] for m in means], [m["mean"] - m["ci95_low"] for m in means])
            assert any(d[1] == f"H = {h}" and (d[2], d[3]) == expected for d in drawn), (key, h, drawn)
