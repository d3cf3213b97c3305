"""sightline export --sqlite on a small real sweep, read back with Python's sqlite3."""
import json
import sqlite3
from conftest import ROOT, run_cli


def sweep(out):
    # A three-aux scenario, so the metrics must name aux3 too.
    doc = json.loads((ROOT / "experiments" / "scenarios" / "s1_trees.json").read_text())
    doc["name"], doc["steps"] = "three_aux", 30
    doc["aux"].append({"start": [12.0, 3.0, 8.0]})
    scenario = out.parent / "three_aux.json"
    scenario.write_text(json.dumps(doc))
    code, err = run_cli("sweep", "--scenarios", f"{scenario},s2_flying_obstacles_random", "--variants",
                        "full,no_distance", "--seeds", "2", "--samples", "64", "--threads", "2", "--quiet",
                        "--out", str(out))
    assert code == 0, err


def rows(db, sql):
    with sqlite3.connect(db) as con:
        return con.execute(sql).fetchall()


def test_runs_metrics_and_comparisons_round_trip(tmp_path):
    out, db = tmp_path / "s", tmp_path / "r.sqlite"
    sweep(out)
    code, err = run_cli("export", str(out), "--sqlite", str(db))
    assert code == 0, err
    records = [json.loads(line) for line in (out / "runs.jsonl").read_text().splitlines()]
    assert rows(db, "SELECT COUNT(*) FROM runs") == [(len(records),)]
    assert rows(db, "SELECT DISTINCT study FROM runs") == [("s",)]
    # Every configuration a run names, as the sweep ran it (configs.json): K = 64 in each.
    configs = rows(db, "SELECT hash, config FROM configs")
    assert {h for h, _ in configs} == {r[k] for r in records for k in ("config_hash", "base_config_hash")}
    assert all(json.loads(c)["sampler"]["samples"] == 64 for _, c in configs)
    assert json.loads((out / "configs.json").read_text()).keys() >= {h for h, _ in configs}
    # Every UAV of every run, each metric as the record holds it.
    for r in records:
        (run_id,) = rows(db, f"SELECT id FROM runs WHERE scenario = '{r['scenario']}' AND variant = '{r['variant']}' "
                             f"AND seed = {r['seed']}")[0]
        stored = {(f"{uav}_{metric}" if uav else metric): value
                  for uav, metric, value in rows(db, f"SELECT uav, metric, value FROM metrics WHERE run_id = {run_id}")}
        for key, value in r.items():
            if key.startswith(("main_", "aux")) or key in ("occluded_percent", "collisions", "steps_outside_world"):
                assert stored[key] == value, (key, r["scenario"])
    uavs = rows(db, "SELECT DISTINCT uav, role FROM metrics r JOIN runs ON runs.id = run_id "
                    "WHERE scenario = 'three_aux' AND uav IS NOT NULL ORDER BY uav")
    assert uavs == [("aux1", "aux"), ("aux2", "aux"), ("aux3", "aux"), ("main", "main")]
    # The tables' rows, aux3's among them, and the robustness rows of the family.
    table = json.loads((out / "table_distance.json").read_text())
    assert rows(db, "SELECT COUNT(*) FROM comparisons WHERE kind = 'table' AND tbl = 'distance'") == [(len(table),)]
    assert rows(db, "SELECT COUNT(*) FROM comparisons WHERE uav = 'aux3'")[0][0] > 0
    robustness = json.loads((out / "table_robustness.json").read_text())
    assert rows(db, "SELECT COUNT(*) FROM comparisons WHERE kind = 'robustness'") == [(len(robustness),)]

    # Re-exporting gives the same rows; another study is refused without --append, added with it.
    dump = lambda: [sorted(map(repr, rows(db, f"SELECT * FROM {t}"))) for t in ("runs", "metrics", "comparisons", "configs")]
    before = dump()
    assert run_cli("export", str(out), "--sqlite", str(db)) == (0, f"export: {len(records)} runs of study 's' -> {db}\n")
    assert dump() == before
    code, err = run_cli("export", str(out), "--sqlite", str(db), "--study", "again")
    assert code == 2 and err == f"{db}: holds the study 's'; --append files 'again' beside it\n", err
    assert dump() == before
    assert run_cli("export", str(out), "--sqlite", str(db), "--study", "again", "--append")[0] == 0
    assert rows(db, "SELECT study, COUNT(*) FROM runs GROUP BY study ORDER BY study") == [
        ("again", len(records)), ("s", len(records))]


def test_bad_input_is_one_line_and_exit_two(tmp_path):
    not_db = tmp_path / "notes.txt"
    not_db.write_text("not a database, " * 200)
    empty = tmp_path / "empty"
    empty.mkdir()
    for args, message in [
        ([str(empty), "--sqlite", str(tmp_path / "x.sqlite")], "export: no run records found in the given directories"),
    ]:
        code, err = run_cli("export", *args)
        assert code == 2 and err.count("\n") == 1 and message in err, err
    out = tmp_path / "s"
    sweep(out)
    code, err = run_cli("export", str(out), "--sqlite", str(not_db))
    assert code == 2 and err == f"{not_db}: not an SQLite database\n", err
    assert not_db.read_text() == "not a database, " * 200


def test_a_study_s_runs_are_filed_under_its_name(tmp_path):
    doc = {"schema": "sightline.study/1", "name": "tiny_study", "seeds": 2, "scenarios": ["s1_trees_random"],
           "variants": ["full", {"name": "k32", "from": "full", "config": {"sampler": {"samples": 32}}}],
           "comparisons": [{"table": "k", "treated": "k32", "ablated": "full", "metrics": ["occluded_percent"],
                            "uavs": "all"}],
           "config": {"sampler": {"samples": 64}}}
    (tmp_path / "tiny.json").write_text(json.dumps(doc))
    out, db = tmp_path / "dir_name", tmp_path / "r.sqlite"
    code, err = run_cli("sweep", "--study", str(tmp_path / "tiny.json"), "--threads", "2", "--quiet", "--out", str(out))
    assert code == 0, err
    assert run_cli("export", str(out), "--sqlite", str(db)) == (0, f"export: 4 runs of study 'tiny_study' -> {db}\n")
    assert rows(db, "SELECT variant, COUNT(*) FROM runs GROUP BY variant ORDER BY variant") == [("full", 2), ("k32", 2)]
    samples = {json.loads(c)["sampler"]["samples"] for (c,) in rows(db, "SELECT config FROM configs")}
    assert samples == {32, 64}
