"""scripts/plant_drag_study.py on a small real study: one family, one drag, two seeds."""
import json
import subprocess

from conftest import ROOT

SCRIPT = ROOT / "scripts" / "plant_drag_study.py"


def small_study(tmp_path, variants=None):
    """The built-in drag study cut to one family, the drag 0.2 and K = 64."""
    doc = json.loads((ROOT / "experiments" / "studies" / "drag.json").read_text())
    doc["name"], doc["seeds"] = "small_drag", 2
    doc["scenarios"] = ["s1_trees_random"]
    doc["variants"] = variants or [v for v in doc["variants"] if v == "full" or v["name"].endswith("_0.2")]
    doc["comparisons"] = [c for c in doc["comparisons"] if c["treated"].endswith("_0.2")]
    doc["config"] = {"sampler": {"samples": 64}}
    path = tmp_path / "small_drag.json"
    path.write_text(json.dumps(doc))
    return path


def study(tmp_path, path, *flags):
    return subprocess.run(["/usr/bin/python3", str(SCRIPT), "--out", str(tmp_path / "drag"), "--study", str(path),
                           "--threads", "2", *flags], capture_output=True, text=True)


def test_effects_are_the_paired_differences_and_the_report_section_is_replaced(tmp_path):
    report = tmp_path / "report.md"
    report.write_text("# A report\n")
    path = small_study(tmp_path)
    for _ in range(2):  # a second study replaces the section, it does not add one
        done = study(tmp_path, path, "--report", str(report))
        assert done.returncode == 0, done.stderr
    drag = tmp_path / "drag"
    runs = {}
    with open(drag / "runs.jsonl") as f:
        for r in map(json.loads, f):
            runs.setdefault(r["variant"], {})[r["seed"]] = r
    base, naive, matched = runs["full"], runs["naive_0.2"], runs["matched_0.2"]
    # The three configurations differ where they should: the plant's drag, then the planner's model.
    assert len({base[1]["config_hash"], naive[1]["config_hash"], matched[1]["config_hash"]}) == 3
    configs = json.loads((drag / "configs.json").read_text())
    assert configs[matched[1]["config_hash"]]["sampler"]["model"] == "double_integrator_drag"
    assert configs[matched[1]["config_hash"]]["plant"] == {"drag_per_m": 0.2}
    assert configs[naive[1]["config_hash"]]["sampler"]["model"] == "double_integrator"
    assert naive[1]["aux1_path_length_m"] != base[1]["aux1_path_length_m"]  # the drag changed the flight
    table = json.loads((drag / "drag_pooled.json").read_text())
    assert table["drags_per_m"] == [0.2] and table["baseline"] == "full" and table["seeds"] == 2
    rows = {r["metric"]: r for r in table["pooled"]}
    aux = sorted({k.split("_", 1)[0] for k in base[1] if k.startswith("aux") and k.endswith("_path_length_m")})
    assert len(aux) >= 2  # the family's aux UAVs, as its records name them

    def aux_mean(metric):
        return lambda r: sum(r[f"{u}_{metric}"] for u in aux) / len(aux)

    for metric, value in [("occluded_percent", lambda r: r["occluded_percent"]),
                          ("aux_path_length_m", aux_mean("path_length_m")),
                          ("aux_distance_error_mean_m", aux_mean("distance_error_mean_m"))]:
        d_naive = [value(naive[s]) - value(base[s]) for s in (1, 2)]
        d_matched = [value(matched[s]) - value(naive[s]) for s in (1, 2)]
        assert abs(rows[metric]["naive_minus_baseline"]["mean"] - sum(d_naive) / 2) < 1e-12
        assert abs(rows[metric]["matched_minus_naive"]["mean"] - sum(d_matched) / 2) < 1e-12
        assert rows[metric]["naive_minus_baseline"]["n"] == 2
    text = report.read_text()
    assert text.startswith("# A report\n")
    assert text.count("<!-- plant-drag:begin -->") == 1 and text.count("## Plant drag") == 1
    assert "| 0.2 | % occluded |" in text


def test_a_study_that_is_not_a_drag_study_is_one_line_and_exit_two(tmp_path):
    # Without its matched variant, the drag 0.2 has no pair.
    path = small_study(tmp_path, ["full", {"name": "naive_0.2", "from": "full", "config": {"plant": {"drag_per_m": 0.2}}}])
    doc = json.loads(path.read_text())
    doc["comparisons"] = [c for c in doc["comparisons"] if c["treated"] == "naive_0.2"]
    path.write_text(json.dumps(doc))
    done = study(tmp_path, path)
    assert done.returncode == 2
    assert done.stderr == "plant_drag_study.py: small_drag: each drag needs a naive and a matched variant " \
                          "(naive [0.2], matched [])\n", done.stderr
    done = study(tmp_path, tmp_path / "nowhere.json", "--seeds", "1")
    assert done.returncode == 2 and done.stderr == "plant_drag_study.py: --seeds: need at least 2 for an interval (got 1)\n"
    done = study(tmp_path, tmp_path / "nowhere.json")
    assert done.returncode == 2 and done.stderr.count("\n") == 1 and "nowhere.json" in done.stderr, done.stderr
