"""scripts/plant_drag_study.py on a small real study: one family, one drag, two seeds."""
import json
import subprocess

from conftest import ROOT

SCRIPT = ROOT / "scripts" / "plant_drag_study.py"


def study(tmp_path, *flags):
    return subprocess.run(["/usr/bin/python3", str(SCRIPT), "--out", str(tmp_path / "drag"), "--families",
                           "s1_trees_random", "--drags", "0.2", "--seeds", "2", "--samples", "64", "--threads", "2",
                           *flags], capture_output=True, text=True)


def runs(folder):
    with open(folder / "runs.jsonl") as f:
        return {r["seed"]: r for r in map(json.loads, f)}


def test_effects_are_the_paired_differences_and_the_report_section_is_replaced(tmp_path):
    report = tmp_path / "report.md"
    report.write_text("# A report\n")
    for _ in range(2):  # a second study replaces the section, it does not add one
        done = study(tmp_path, "--report", str(report))
        assert done.returncode == 0, done.stderr
    drag = tmp_path / "drag"
    base, naive, matched = runs(drag / "naive_0"), runs(drag / "naive_0.2"), runs(drag / "matched_0.2")
    # The three configurations differ where they should: the plant's drag, then the planner's model.
    assert len({base[1]["config_hash"], naive[1]["config_hash"], matched[1]["config_hash"]}) == 3
    assert json.loads((drag / "matched_0.2" / "controller.json").read_text())["sampler"] == {
        "model": "double_integrator_drag", "drag_per_m": 0.2}
    assert naive[1]["aux1_path_length_m"] != base[1]["aux1_path_length_m"]  # the drag changed the flight
    table = json.loads((drag / "table_drag.json").read_text())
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


def test_bad_drags_are_one_line_and_exit_two(tmp_path):
    for drags, message in [("0", "--drags: each must be finite and > 0; 0 is the baseline (got 0)"),
                           ("x", "--drags: expected numbers (got x)")]:
        done = subprocess.run(["/usr/bin/python3", str(SCRIPT), "--out", str(tmp_path / "drag"), "--drags", drags],
                              capture_output=True, text=True)
        assert done.returncode == 2
        assert done.stderr == f"plant_drag_study.py: {message}\n"
        assert not (tmp_path / "drag").exists()
