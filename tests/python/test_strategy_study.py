"""scripts/strategy_study.py's pooling on a study.json and runs made here (no sightline run): the
variants read as a (strategy, K) grid, anything else refused, the paired differences against a
hand computation, the least-compute sentence following the data, and the report section replaced,
not added."""
import json
import math
import pathlib
import subprocess
import sys

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "scripts"))
import strategy_study as ss  # noqa: E402

T_975_5 = 2.570581835636314  # Student t, 97.5% quantile, 5 degrees of freedom (6 instances)
SCENARIOS, SEEDS = ("sa", "sb_random"), (1, 2, 3)
STRATEGIES, KS = ("white", "kernel"), (256, 1024)


def level(strategy, k):
    return {"name": f"{strategy}_k{k}", "from": "full", "what": "sampler",
            "config": {"sampler": {"strategy": strategy, "samples": k}}}


def study(variants):
    return {"schema": "sightline.study/1", "name": "tiny", "variants": variants}


STUDY = study([level(s, k) for k in KS for s in STRATEGIES])


def record(scenario, seed, name, occluded, jerk):
    r = {"scenario": scenario, "seed": seed, "variant": name, "occluded_percent": occluded, "config_hash": "h",
         "control_step_ms_mean": 0.1}
    for i in (1, 2):
        r |= {f"aux{i}_path_length_m": 10.0 + i, f"aux{i}_jerk_squared_mean_m2_per_s6": jerk + i,
              f"aux{i}_control_change_mean_mps2": 0.1 * jerk}
    return r


def runs_of(occluded, jerk):
    """{variant: {(scenario, seed): record}}, occluded(name, i) and jerk(name, i) of instance i."""
    keys = [(sc, s) for sc in SCENARIOS for s in SEEDS]
    names = [v["name"] for v in STUDY["variants"]]
    return {n: {k: record(*k, n, occluded(n, i), jerk(n, i)) for i, k in enumerate(keys)} for n in names}


def write_configs(out, horizon=30):
    (out / "configs.json").write_text(json.dumps({"h": {"sampler": {"horizon": horizon}}}))


def test_variants_read_as_a_grid_of_strategy_and_samples():
    strategies, ks, names = ss.levels_of(STUDY)
    assert strategies == ["white", "kernel"] and ks == [256, 1024]
    assert names[("kernel", 1024)] == "kernel_k1024"


@pytest.mark.parametrize("variants, why", [
    ([level("white", 256), "full"], "is not full with a sampler config"),
    ([level("white", 256), {**level("kernel", 256), "from": "no_los"}], "is not full with a sampler config"),
    ([level("white", 256), {**level("kernel", 256), "config": {"sampler": {"strategy": "kernel", "samples": 256,
                                                                           "horizon": 5}}}],
     "its config must be"),
    ([level("white", 256), {**level("white", 256), "name": "again"}], "is white at K = 256, as white_k256 is"),
    ([level("kernel", 256)], "no white level"),
    ([level("white", 256), level("kernel", 1024)], "not a full grid: no white at K = 1024, kernel at K = 256"),
])
def test_other_variants_are_refused_with_one_line(variants, why, capsys):
    with pytest.raises(SystemExit) as e:
        ss.levels_of(study(variants))
    assert e.value.code == 2
    err = capsys.readouterr().err
    assert why in err and err.count("\n") == 1, err


def test_paired_differences_match_a_hand_computation(tmp_path):
    def jerk(name, i):
        return 20.0 + i - (3.0 + 0.5 * i if name.startswith("kernel") else 0.0)
    runs = runs_of(lambda name, i: 1.0, jerk)
    write_configs(tmp_path)
    ss.write(tmp_path, STUDY, runs)
    pooled = json.loads((tmp_path / "strategies_pooled.json").read_text())
    assert pooled["horizon"] == 30
    row = next(r for r in pooled["pooled"] if r["variant"] == "kernel_k256"
               and r["metric"] == "aux_jerk_squared_mean_m2_per_s6")
    diffs = [-(3.0 + 0.5 * i) for i in range(6)]
    mean = sum(diffs) / 6
    half = T_975_5 * math.sqrt(sum((d - mean) ** 2 for d in diffs) / 5) / math.sqrt(6)
    assert row["compute"] == 256 * 30
    assert row["minus_white"]["mean"] == pytest.approx(mean)
    assert row["minus_white"]["ci95_low"] == pytest.approx(mean - half)
    assert (tmp_path / "fig_strategies.png").stat().st_size > 10000


def test_the_least_compute_sentence_follows_the_data(tmp_path):
    write_configs(tmp_path)
    # white improves with K; kernel at 256 is already as good as white at 1024 on every metric
    def jerk(name, i):
        return {"white_k256": 30.0, "white_k1024": 20.0, "kernel_k256": 19.0, "kernel_k1024": 18.0}[name] + 0.1 * i
    runs = runs_of(lambda name, i: 1.0 + 0.01 * i, jerk)
    rows = ss.rows_for(*ss.levels_of(STUDY)[:2], ss.levels_of(STUDY)[2], runs, SCENARIOS, 30)
    said = ss.findings(rows, ["white", "kernel"], [256, 1024])
    assert "start at 7680 sample-steps per control step: kernel (K = 256" in said
    assert "white (K = 256" not in said
    # when every other level is worse, only white at the largest K reaches itself
    runs = runs_of(lambda name, i: 1.0 + 0.01 * i, lambda name, i: (10.0 if name == "white_k1024" else 30.0) + 0.1 * i)
    rows = ss.rows_for(["white", "kernel"], [256, 1024], ss.levels_of(STUDY)[2], runs, SCENARIOS, 30)
    said = ss.findings(rows, ["white", "kernel"], [256, 1024])
    assert "start at 30720" in said and "white (K = 1024" in said


def test_report_section_is_replaced_not_added(tmp_path):
    write_configs(tmp_path)
    runs = runs_of(lambda name, i: 1.0 + 0.1 * i, lambda name, i: 20.0 + i)
    report = tmp_path / "report.md"
    report.write_text("# Report\n\nbody\n")
    ss.write(tmp_path, STUDY, runs, report=str(report))
    ss.write(tmp_path, STUDY, runs, report=str(report))
    text = report.read_text()
    assert text.count(ss.BEGIN) == 1 and text.count(ss.END) == 1 and text.startswith("# Report\n\nbody\n\n")
    assert "`fig_strategies.png` plots each metric against compute" in text


def test_bad_flags_exit_two_before_any_run(tmp_path):
    done = subprocess.run([sys.executable, str(ROOT / "scripts" / "strategy_study.py"), "--out", str(tmp_path),
                           "--seeds", "1"], capture_output=True, text=True)
    assert done.returncode == 2 and "--seeds: need at least 2" in done.stderr
