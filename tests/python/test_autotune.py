"""scripts/autotune: the same trials for any --jobs, a killed search resumed to the same study,
bad input refused with one line and nothing written, and a best.json the CLI reads. Runs use
a 60-step copy of s1 and K <= 32, H <= 8 so the whole file takes seconds."""
import json
import os
import shutil
import signal
import sqlite3
import subprocess
import sys
import time

import pytest

from conftest import BUILD, CLI, ROOT

AUTOTUNE = ROOT / "scripts" / "autotune"
TINY = ["--range", "sampler/samples=8:32", "--range", "sampler/horizon=4:8"]
TIMINGS = ("wall_s", "control_step_ms")


@pytest.fixture(scope="module")
def scenario(tmp_path_factory):
    doc = json.loads((ROOT / "experiments" / "scenarios" / "s1_trees.json").read_text())
    doc["steps"] = 60
    path = tmp_path_factory.mktemp("scenario") / "s1_short.json"
    path.write_text(json.dumps(doc))
    return str(path)


def command(scenario, out, *flags):
    return [sys.executable, str(AUTOTUNE), "--scenarios", scenario, "--seeds", "2", "--trials", "9",
            "--batch", "3", "--recheck-seeds", "2", "--quiet", "--out", str(out), *TINY, *flags]


def autotune(scenario, out, *flags):
    done = subprocess.run(command(scenario, out, *flags), capture_output=True, text=True,
                          env={**os.environ, "SIGHTLINE_BUILD_DIR": str(BUILD)})
    assert done.returncode == 0, done.stderr
    return out


def study(out):
    """trials.json without timings and trial numbers (an abandoned trial takes a number), and
    best.json's bytes."""
    doc = json.loads((out / "trials.json").read_text())
    trials = [{k: v for k, v in t.items() if k not in TIMINGS + ("number",)} for t in doc["trials"]]
    return trials, (out / "best.json").read_bytes()


@pytest.fixture(scope="module")
def reference(scenario, tmp_path_factory):
    """An uninterrupted NSGA-II search with --jobs 2."""
    return autotune(scenario, tmp_path_factory.mktemp("reference") / "out", "--jobs", "2")


def test_jobs_give_identical_trials(scenario, reference, tmp_path):
    one = autotune(scenario, tmp_path / "one", "--jobs", "1")
    assert study(one) == study(reference)
    trials, _ = study(reference)
    assert len(trials) == 9 and [t["batch"] for t in trials] == [0, 0, 0, 1, 1, 1, 2, 2, 2]
    assert all(t["state"] == "complete" for t in trials)
    assert len({json.dumps(t["params"], sort_keys=True) for t in trials[:3]}) == 3  # drawn at random


def test_single_objective_with_pruning_is_the_same_for_any_jobs(scenario, tmp_path):
    runs = [study(autotune(scenario, tmp_path / f"tpe{j}", "--sampler", "tpe", "--jobs", str(j)))
            for j in (1, 2)]
    assert runs[0] == runs[1]
    trials, _ = runs[0]
    # The first batch is never pruned (the median needs completed trials); every told trial has
    # its scalarization.
    assert all(t["state"] == "complete" for t in trials[:3])
    assert any(t["state"] == "pruned" for t in trials), "no trial pruned: the test no longer covers pruning"
    assert all(t["scalar"] is not None for t in trials if t["state"] == "complete")


def completed(db):
    try:
        with sqlite3.connect(f"file:{db}?mode=ro", uri=True, timeout=1) as c:
            return c.execute("SELECT count(*) FROM trials WHERE state = 'COMPLETE'").fetchone()[0]
    except sqlite3.Error:  # not created yet
        return 0


def test_killed_search_resumes_to_the_same_study(scenario, reference, tmp_path):
    out = tmp_path / "killed"
    victim = subprocess.Popen(command(scenario, out, "--jobs", "2"), stderr=subprocess.DEVNULL,
                              env={**os.environ, "SIGHTLINE_BUILD_DIR": str(BUILD)})
    deadline = time.monotonic() + 60
    while completed(out / "study.db") < 3 and victim.poll() is None and time.monotonic() < deadline:
        time.sleep(0.01)
    assert victim.poll() is None, "the search ended before it could be killed"
    victim.send_signal(signal.SIGKILL)
    victim.wait()
    assert 3 <= completed(out / "study.db") < 9 and not (out / "trials.json").exists()
    autotune(scenario, out, "--jobs", "1")
    assert study(out) == study(reference)


def test_kill_while_telling_reruns_the_untold_trials(scenario, reference, tmp_path):
    out = tmp_path / "telling"
    shutil.copytree(reference, out)
    (out / "trials.json").unlink()
    # What a kill after trial 6 was told leaves: trials 7 and 8 still running, with their
    # parameters and batch.
    with sqlite3.connect(out / "study.db") as c:
        ids = "SELECT trial_id FROM trials WHERE number IN (7, 8)"
        c.execute(f"DELETE FROM trial_values WHERE trial_id IN ({ids})")
        c.execute("UPDATE trials SET state = 'RUNNING', datetime_complete = NULL WHERE number IN (7, 8)")
    autotune(scenario, out, "--jobs", "1")
    assert study(out) == study(reference)
    assert [t["number"] for t in json.loads((out / "trials.json").read_text())["trials"]] == list(range(9))


def test_kill_while_asking_abandons_and_reasks_the_batch(scenario, reference, tmp_path):
    import optuna
    out = autotune(scenario, tmp_path / "asking", "--jobs", "2", "--trials", "3")
    # What a kill in the middle of asking the next batch leaves: a running trial without its
    # parameters or batch.
    optuna.load_study(study_name="autotune", storage=f"sqlite:///{out / 'study.db'}").ask()
    autotune(scenario, out, "--jobs", "2")
    assert study(out) == study(reference)
    states = [t.state.name for t in optuna.load_study(study_name="autotune",
                                                       storage=f"sqlite:///{out / 'study.db'}").trials]
    assert states.count("FAIL") == 1 and states.count("COMPLETE") == 9


def test_best_json_is_a_controller_file_and_rechecked_on_fresh_seeds(reference):
    pareto = json.loads((reference / "pareto.json").read_text())
    best = next(t for t in pareto["trials"] if t["number"] == pareto["best"])
    done = subprocess.run([str(CLI), "config", "--config", str(reference / "best.json")],
                          capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    config = json.loads(done.stdout)
    for key, value in best["params"].items():
        section, name = key.split("/")
        got = config[section][name]
        assert (got == [value] * 3) if name == "sigma_mps2" else got == value, key
    # The rule: lowest % occluded, then shortest path, among the trials within the compute cap.
    within = [t for t in pareto["trials"] if t["compute"] <= pareto["compute_cap"]]
    assert min((t["occluded_percent"], t["path_length_m"]) for t in within) == \
        (best["occluded_percent"], best["path_length_m"])
    recheck = json.loads((reference / "recheck.json").read_text())
    assert recheck["seeds"] == [3, 4] and recheck["trial"] == best["number"]
    diff = recheck["metrics"]["path_length_m"]["paired_difference"]
    assert diff["n"] == 2 and diff["ci95_low"] <= diff["mean"] <= diff["ci95_high"]
    m = recheck["metrics"]["path_length_m"]
    assert diff["mean"] == pytest.approx(m["best"]["mean"] - m["base"]["mean"])


@pytest.mark.parametrize("flags, named", [
    (["--trials", "0"], "--trials"),
    (["--scenarios", "no_such_scenario"], "no_such_scenario"),
    (["--scenarios", ""], "--scenarios"),
    (["--scenarios", "s1_trees,"], "--scenarios"),
    (["--seeds", "two"], "--seeds"),
    (["--jobs", "0"], "--jobs"),
    (["--batch", "1"], "--batch"),
    (["--recheck-seeds", "0"], "--recheck-seeds"),
    (["--compute-cap", "-5"], "--compute-cap"),
    (["--sampler", "grid"], "--sampler"),
    (["--scalarize", "1,1,1"], "--scalarize"),
    (["--sampler", "tpe", "--scalarize", "1,x,1"], "--scalarize"),
    (["--sampler", "tpe", "--prune-seeds", "2"], "--prune-seeds"),
    (["--range", "sampler/lambda=1:2"], "sampler/lambda"),
    (["--range", "sampler/horizon=0:8"], "/sampler/horizon"),
    (["--range", "sampler/horizon=a:8"], "--range"),
    (["--range", "aux_weights/goal=0:1"], "log scale"),
    (["--range", "sampler/samples=64:100000", "--range", "sampler/horizon=10:5000"], "samples * horizon"),
    (["--config", "/nonexistent/c.json"], "--config"),
    (["--bogus"], "--bogus"),
])
def test_bad_input_is_one_line_exit_2_nothing_written(scenario, tmp_path, flags, named):
    out = tmp_path / "out"
    done = subprocess.run(command(scenario, out) + flags, capture_output=True, text=True,
                          env={**os.environ, "SIGHTLINE_BUILD_DIR": str(BUILD)})
    assert done.returncode == 2, done.stderr
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and named in lines[0], done.stderr
    assert not out.exists()


def test_resume_with_other_settings_is_refused(scenario, reference):
    before = (reference / "study.db").read_bytes()
    done = subprocess.run(command(scenario, reference, "--seed", "7"), capture_output=True, text=True,
                          env={**os.environ, "SIGHTLINE_BUILD_DIR": str(BUILD)})
    assert done.returncode == 2 and done.stderr.strip().startswith("--seed: differs"), done.stderr
    assert (reference / "study.db").read_bytes() == before
