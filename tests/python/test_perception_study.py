"""scripts/perception_study.py's pooling on a study.json and runs made here (no sightline run): the
variants grouped into roots and sensing levels, anything else refused, the labels, the paired
effects against a hand computation, the report's sentences following the data's sign, and the
report section replaced, not added."""
import json
import math
import pathlib
import subprocess
import sys

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "scripts"))
import perception_study as ps  # noqa: E402
import study_pool  # noqa: E402

T_975_5 = 2.570581835636314  # Student t, 97.5% quantile, 5 degrees of freedom (6 instances)
FAMILIES, SEEDS = ("fa_random", "fb_random"), (1, 2, 3)


def level(name, root, **perception):
    return {"name": name, "from": root, "what": "perception", "config": {"perception": perception}}


def study(*variants):
    return {"schema": "sightline.study/1", "name": "tiny", "variants": list(variants)}


STUDY = study("full", "no_los",
              level("full_sd0.5", "full", position_sd_m=0.5), level("no_los_sd0.5", "no_los", position_sd_m=0.5),
              level("full_range8", "full", range_m=8.0),
              level("full_sd0.5_inflate2", "full", position_sd_m=0.5, inflation_sd=2.0),
              level("no_los_sd0.5_inflate2", "no_los", inflation_sd=2.0, position_sd_m=0.5))


def record(family, seed, name, occluded, collisions, aux=((0.0, 0, 1.0), (0.0, 0, 2.0))):
    r = {"scenario": family, "seed": seed, "variant": name, "occluded_percent": occluded, "collisions": collisions,
         "steps_outside_world": 0}
    for i, (clear, missed, clearance) in enumerate(aux, 1):
        r |= {f"aux{i}_believed_clear_occluded_percent": clear, f"aux{i}_missed_obstacle_steps": missed,
              f"aux{i}_min_clearance_m": clearance, f"aux{i}_occluded_percent": occluded}
    return r


def runs_of(doc, occluded, collisions=lambda name, i: 0):
    """{variant: {(family, seed): record}}, occluded(name, i) and collisions(name, i) of instance i."""
    keys = [(f, s) for f in FAMILIES for s in SEEDS]
    names = [v if isinstance(v, str) else v["name"] for v in doc["variants"]]
    return {n: {k: record(*k, n, occluded(n, i), collisions(n, i)) for i, k in enumerate(keys)} for n in names}


def hand_summary(xs):
    n, mean = len(xs), sum(xs) / len(xs)
    half = T_975_5 * math.sqrt(sum((x - mean) ** 2 for x in xs) / (n - 1)) / math.sqrt(n)
    return mean, mean - half, mean + half


def test_variants_group_into_roots_and_levels_in_order_of_appearance():
    roots, levels, names = ps.levels_of(STUDY)
    assert roots == ["full", "no_los"]
    assert [lab for lab, _ in levels] == ["perfect", "σ0 0.5 m", "range 8 m", "σ0 0.5 m, inflation 2σ"]
    assert levels[0] == ("perfect", None) and levels[2] == ("range 8 m", {"range_m": 8.0})
    assert names[("perfect", "no_los")] == "no_los" and names[("σ0 0.5 m, inflation 2σ", "no_los")] == \
        "no_los_sd0.5_inflate2"
    assert ("range 8 m", "no_los") not in names  # a level need not be flown by every root
    assert ps.remedy_pairs(levels) == [("σ0 0.5 m, inflation 2σ", "σ0 0.5 m", "inflation_sd")]


@pytest.mark.parametrize("perception, text", [
    ({"position_sd_m": 0.5}, "σ0 0.5 m"), ({"range_m": 8.0}, "range 8 m"), ({"range_m": None}, "range ∞"),
    ({"detection_probability": 0.8}, "p_d 0.8"), ({"miss_burst_s": 1.0, "detection_probability": 0.8},
                                                  "p_d 0.8, bursts 1 s"),
    ({"inflation_sd": 2, "position_sd_m": 0.5}, "σ0 0.5 m, inflation 2σ"),
    ({"position_sd_per_m": 0.05, "shared": True}, "σ1 0.05 m/m, shared map")])
def test_labels_name_each_key_in_a_fixed_order(perception, text):
    assert ps.label(perception) == text


@pytest.mark.parametrize("variant, why", [
    ({"name": "drag", "from": "full", "config": {"plant": {"drag_per_m": 0.2}}}, "changes more than the perception"),
    ({"name": "both", "from": "full", "config": {"perception": {"range_m": 8}, "sampler": {"samples": 64}}},
     "changes more than the perception"),
    (level("elsewhere", "paper_los", range_m=8), "is derived from 'paper_los', not from a root variant"),
    (level("typo", "full", rnage_m=8), "has perception key rnage_m"),
    (level("text", "full", range_m="far"), 'has perception/range_m = "far"'),
    (level("empty", "full"), "has an empty perception config"),
    (level("again", "full", position_sd_m=0.5), "is the level σ0 0.5 m of full, as full_sd0.5 is")])
def test_a_variant_that_is_not_a_root_under_a_perception_config_is_one_line_and_exit_two(variant, why, capsys):
    with pytest.raises(SystemExit) as done:
        ps.levels_of(study("full", level("full_sd0.5", "full", position_sd_m=0.5), variant))
    assert done.value.code == 2
    err = capsys.readouterr().err
    assert err.startswith(f"perception_study.py: tiny: variant {variant['name']} {why}") and err.count("\n") == 1, err


def test_bad_flags_are_refused_before_any_run(tmp_path):
    done = subprocess.run([sys.executable, str(ROOT / "scripts" / "perception_study.py"), "--out", str(tmp_path),
                           "--seeds", "1"], capture_output=True, text=True)
    assert done.returncode == 2 and done.stderr == "perception_study.py: --seeds: need at least 2 for an interval " \
                                                   "(got 1)\n", done.stderr
    assert not any(tmp_path.iterdir())


BASE = [0.0, 1.0, 3.0, 2.0, 0.5, 4.0]  # % occluded under perfect sensing, instance by instance
SD, RANGE, INFLATED = [1.0, 2.0, 0.5, 3.0, 1.5, 2.5], [0.0, 0.5, -0.5, 1.0, 0.0, -1.0], [0.5, 0.5, 0.0, 1.0, 0.5, 1.0]
DELTA = {"full_sd0.5": SD, "no_los_sd0.5": SD, "full_range8": RANGE, "full_sd0.5_inflate2": INFLATED,
         "no_los_sd0.5_inflate2": INFLATED}  # each level's rise over perfect sensing


def test_pooled_effects_are_the_paired_differences_and_the_files_are_deterministic(tmp_path):
    runs = runs_of(STUDY, lambda n, i: BASE[i] + DELTA.get(n, [0.0] * 6)[i],
                   lambda n, i: 0 if "inflate" in n else i % 2)
    # Two aux UAVs that disagree, so that mean, sum and min are told apart.
    runs["full_sd0.5"][("fa_random", 1)] = record("fa_random", 1, "full_sd0.5", 1.0, 0, ((2.0, 7, 0.4), (4.0, 5, 0.9)))
    ps.write(tmp_path, STUDY, runs)
    first = {p: (tmp_path / p).read_bytes() for p in ("perception_pooled.json", "perception.md", "fig_perception.png")}
    ps.write(tmp_path, STUDY, runs)
    assert all((tmp_path / p).read_bytes() == b for p, b in first.items())  # no date or version in any
    table = json.loads(first["perception_pooled.json"])
    assert table["schema"] == "sightline.perception_study/1" and table["study"] == "tiny" and table["seeds"] == 3
    assert table["families"] == list(FAMILIES) and table["roots"] == ["full", "no_los"]
    assert table["levels"][1] == {"label": "σ0 0.5 m", "perception": {"position_sd_m": 0.5},
                                  "variants": {"full": "full_sd0.5", "no_los": "no_los_sd0.5"}}
    rows = {(r["root"], r["level"], r["metric"]): r for r in table["pooled"]}
    for root, lab, delta in (("full", "σ0 0.5 m", SD), ("no_los", "σ0 0.5 m", SD), ("full", "range 8 m", RANGE)):
        got = rows[(root, lab, "occluded_percent")]["minus_perfect"]
        assert (got["mean"], got["ci95_low"], got["ci95_high"]) == pytest.approx(hand_summary(delta))
        assert got["n"] == 6
    assert rows[("full", "perfect", "occluded_percent")]["minus_perfect"] is None
    assert rows[("full", "perfect", "occluded_percent")]["mean"]["mean"] == pytest.approx(sum(BASE) / 6)
    assert rows[("full", "σ0 0.5 m", "collisions")]["minus_perfect"]["mean"] == 0
    # Over the aux UAVs: the mean believed-clear %, the sum of missed steps, the least clearance.
    for metric, want in (("aux_believed_clear_occluded_percent", 3.0 / 6), ("aux_missed_obstacle_steps", 12 / 6),
                         ("aux_min_clearance_m", (0.4 + 5 * 1.0) / 6)):
        assert rows[("full", "σ0 0.5 m", metric)]["mean"]["mean"] == pytest.approx(want)
    inflation = {(r["root"], r["metric"]): r for r in table["remedies"] if r["remedy"] == "inflation_sd"}
    assert {r["counterpart"] for r in inflation.values()} == {"σ0 0.5 m"}
    got = inflation[("no_los", "occluded_percent")]["with_minus_without"]
    assert (got["mean"], got["ci95_low"], got["ci95_high"]) == pytest.approx(
        hand_summary([a - b for a, b in zip(INFLATED, SD)]))
    assert inflation[("full", "collisions")]["with_minus_without"]["mean"] == pytest.approx(-0.5)
    by_family = {(r["root"], r["level"], r["metric"]): r for r in table["by_family"]["fb_random"]}
    assert by_family[("full", "σ0 0.5 m", "occluded_percent")]["minus_perfect"]["mean"] == pytest.approx(7 / 3)
    md = first["perception.md"].decode()
    assert md.startswith("# Perception study\n\n## Pooled over fa_random, fb_random\n") and "## fb_random\n" in md
    assert "| full | σ0 0.5 m | 3.50 ± 2.10 | +1.75 [+0.77, +2.73] | 0.50 ± 0.57 | +0.00 [+0.00, +0.00] | " in md
    assert "6 paired (family, seed)" in md


def section(tmp_path, sign):
    """The report after a study in which σ0 0.5 m raises % occluded by sign·(1, ..., 6) over perfect
    sensing, range 8 m moves it by ±0.1 (no effect), and inflation takes back half the rise."""
    def occluded(name, i):
        rise = sign * (i + 1) * (0.5 if "inflate" in name else 1.0) if "sd0.5" in name else 0.0
        return 10 + rise + (0.1 * (-1) ** i if "range" in name else 0.0)
    out = tmp_path / f"out{sign}"
    out.mkdir()
    report = tmp_path / f"report{sign}.md"
    report.write_text("# A report\n")
    ps.write(out, STUDY, runs_of(STUDY, occluded), report)
    text = report.read_text()
    assert text.startswith("# A report\n\n" + ps.BEGIN) and text.endswith(ps.END + "\n")
    return text


def test_the_sentences_follow_the_sign_of_the_numbers(tmp_path):
    up, down = section(tmp_path, 1), section(tmp_path, -1)
    assert "## Sensed obstacles: where the guarantee breaks and what inflation buys\n" in up
    against = "each level against perfect sensing, with a 95% CI excluding 0:"
    assert f"- `full`, {against} *σ0 0.5 m* (+3.50 [+1.54, +5.46]) and *σ0 0.5 m, inflation 2σ* (+1.75 [+0.77, " \
           "+2.73]) raise % occluded; no level raises collision steps.\n" in up
    assert f"- `no_los`, {against} no level raises % occluded; *σ0 0.5 m* (-3.50 [-5.46, -1.54]) and *σ0 0.5 m, " \
           "inflation 2σ* (-1.75 [-2.73, -0.77]) lower it; no level raises collision steps.\n" in down
    assert "*range 8 m* (" not in up + down  # its ±0.1 has a 95% CI including 0
    said = "What inflation buys (*σ0 0.5 m, inflation 2σ* against *σ0 0.5 m*, paired, the same root): " \
           "under `full` it "
    unchanged = "leaves collision steps unchanged (+0.00 [+0.00, +0.00], a 95% CI including 0)"
    assert said + f"lowers % occluded (-1.75 [-2.73, -0.77], a 95% CI excluding 0) and {unchanged}; under" in up
    assert said + f"raises % occluded (+1.75 [+0.77, +2.73], a 95% CI excluding 0) and {unchanged}; under" in down
    assert "`out1/perception.md`; `out1/fig_perception.png` plots" in up  # relative to the report


def test_an_inflated_level_without_its_counterpart_is_said_so(tmp_path):
    doc = study("full", level("full_sd1", "full", position_sd_m=1.0),
                level("full_sd0.5_inflate2", "full", position_sd_m=0.5, inflation_sd=2.0))
    report = tmp_path / "report.md"
    report.write_text("# A report\n")
    ps.write(tmp_path, doc, runs_of(doc, lambda n, i: float(i)), report)
    assert "The level *σ0 0.5 m, inflation 2σ* has no counterpart in the study (a level with the same perception " \
        "config less `inflation_sd`)" in report.read_text()
    doc = study("full", level("full_sd1", "full", position_sd_m=1.0))
    ps.write(tmp_path, doc, runs_of(doc, lambda n, i: float(i)), report)
    text = report.read_text()
    assert "No level of the study inflates the believed radii" in text and "no counterpart" not in text
    assert text.count(ps.BEGIN) == 1 and text.count("## Sensed obstacles") == 1  # replaced, not added


def test_track_memory_against_the_same_bursts_is_what_memory_buys(tmp_path):
    bursts = dict(detection_probability=0.8, miss_burst_s=1.0)
    doc = study("full", level("full_burst", "full", **bursts),
                level("full_burst_memory", "full", track_memory_s=1.0, **bursts))
    roots, levels, names = ps.levels_of(doc)
    assert ps.remedy_pairs(levels) == [("p_d 0.8, bursts 1 s, memory 1 s", "p_d 0.8, bursts 1 s", "track_memory_s")]
    # Bursts raise % occluded by 2 on every instance; memory takes back 1.5 of it.
    rise = {"full": 0.0, "full_burst": 2.0, "full_burst_memory": 0.5}
    report = tmp_path / "report.md"
    report.write_text("# A report\n")
    ps.write(tmp_path, doc, runs_of(doc, lambda n, i: float(i) + rise[n]), report)
    text = report.read_text()
    assert "What track memory buys (*p_d 0.8, bursts 1 s, memory 1 s* against *p_d 0.8, bursts 1 s*, paired, the " \
        "same root): under `full` it lowers % occluded (-1.50" in text
    assert "No level of the study inflates the believed radii" in text
    table = json.loads((tmp_path / "perception_pooled.json").read_text())
    memory = [r for r in table["remedies"] if r["metric"] == "occluded_percent"]
    assert len(memory) == 1 and memory[0]["with_minus_without"]["mean"] == pytest.approx(-1.5)


def test_runs_without_the_belief_metrics_are_one_line_and_exit_two(tmp_path, capsys):
    runs = runs_of(STUDY, lambda n, i: 0.0)
    for r in runs["no_los_sd0.5"].values():
        del r["aux1_believed_clear_occluded_percent"], r["aux2_believed_clear_occluded_percent"]
    with pytest.raises(SystemExit) as done:
        ps.write(tmp_path, STUDY, runs)
    assert done.value.code == 2
    assert capsys.readouterr().err == f"perception_study.py: {tmp_path / 'runs.jsonl'}: a run has no " \
                                      "aux*_believed_clear_occluded_percent\n"
    assert not any(tmp_path.iterdir())  # nothing written


def test_put_section_replaces_an_older_section_and_appends_a_missing_one(tmp_path):
    report = tmp_path / "report.md"
    report.write_text("# A report\n\nbefore\n\n<!-- x:begin -->\nold\n<!-- x:end -->\n\n## after\n")
    for _ in range(2):
        study_pool.put_section(report, "<!-- x:begin -->", "<!-- x:end -->", "<!-- x:begin -->\nnew\n<!-- x:end -->\n")
        assert report.read_text() == "# A report\n\nbefore\n\n<!-- x:begin -->\nnew\n<!-- x:end -->\n\n## after\n"
    report.write_text("# A report\n\n\n")
    study_pool.put_section(report, "<!-- x:begin -->", "<!-- x:end -->", "<!-- x:begin -->\nnew\n<!-- x:end -->\n")
    assert report.read_text() == "# A report\n\n<!-- x:begin -->\nnew\n<!-- x:end -->\n"
