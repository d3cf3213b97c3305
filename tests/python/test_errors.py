"""Bad input raises ValueError (sightline.InputError) with the CLI's one-line message."""
import json
import numpy as np
import pytest

from conftest import run_cli, sightline


def cli_error(*args):
    code, err = run_cli(*args)
    assert code == 2, err
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    return lines[0]


def py_error(call, *args, **kwargs):
    with pytest.raises(ValueError) as info:
        call(*args, **kwargs)
    assert isinstance(info.value, sightline.InputError)
    message = str(info.value)
    assert "\n" not in message
    return message


def test_input_error_is_a_value_error():
    assert issubclass(sightline.InputError, ValueError)


@pytest.mark.parametrize("name", ["no_such_scenario", "/nonexistent/scenario.json"])
def test_unknown_scenario_message_is_the_clis(tmp_path, name):
    expected = cli_error("validate", "--scenario", name)
    assert py_error(sightline.load_scenario, name) == expected
    assert py_error(sightline.simulate, name) == expected


@pytest.mark.parametrize("text", [
    "{not json",
    '{"schema": "sightline.scenario/1", "name": "x", "main": {"start": [1, 1, 1], "waypoints": [[2, 2, 2]]},'
    ' "aux": [{"start": [3, 3, 3]}], "steps": 0}',
    '{"schema": "sightline.scenario/1", "name": "x", "main": {"start": [1, 1, 1], "waypoints": [[2, 2, 2]]},'
    ' "aux": [{"start": [3, 3, 3]}], "obstacles": [{"center": [5, 5, 5], "radius": -1}]}',
    '{"schema": "sightline.scenario/1", "name": "x", "bogus": 1}',
])
def test_bad_scenario_file_message_is_the_clis(tmp_path, text):
    path = tmp_path / "bad.json"
    path.write_text(text)
    expected = cli_error("validate", "--scenario", str(path))
    assert py_error(sightline.load_scenario, str(path)) == expected
    assert py_error(sightline.load_scenario, path) == expected  # os.PathLike
    assert py_error(sightline.parse_scenario, text, str(path)) == expected


def test_unknown_variant_message_is_the_clis(tmp_path):
    expected = cli_error("run", "--scenario", "s1_trees", "--variant", "nope", "--out", str(tmp_path / "o"))
    assert expected.startswith("--variant: ")
    got = py_error(sightline.simulate, "s1_trees", variant="nope")
    assert got == "variant: " + expected[len("--variant: "):]
    assert py_error(sightline.ClosedLoop, "s1_trees", variant="nope") == got


@pytest.mark.parametrize("section,key,value", [
    ("sampler", "samples", 0),
    ("sampler", "horizon", -3),
    ("sampler", "lambda", 0),
    ("sampler", "sigma_mps2", -1.5),
    ("sampler", "ess_target", 1.5),
    ("sampler", "smoothing", 1),
    ("thc", "los_buffer_m", 0),
    ("pid", "kp_per_s2", -1),
])
def test_bad_config_message_is_the_config_files(tmp_path, section, key, value):
    # The dict is read as a sightline.controller/1 file is: the same line, "config" for the file.
    path = tmp_path / "c.json"
    path.write_text(json.dumps({"schema": "sightline.controller/1", section: {key: value}}))
    expected = cli_error("run", "--scenario", "s1_trees", "--out", str(tmp_path / "o"), "--config", str(path))
    assert expected.startswith(f"{path}: /{section}/{key}: ")
    got = py_error(sightline.simulate, "s1_trees", config={section: {key: value}})
    assert got == "config" + expected[len(str(path)):]
    assert not (tmp_path / "o").exists()


def test_non_finite_config_value_is_named():
    message = py_error(sightline.simulate, "s1_trees", config={"sampler": {"lambda": float("inf")}})
    assert message == "config: /sampler/lambda: must be a finite number (got inf)"


def test_unknown_config_key_is_named():
    message = py_error(sightline.simulate, "s1_trees", config={"sampler": {"horizon": 20, "sampels": 64}})
    assert message == "config: /sampler/sampels: unknown key 'sampels' (did you mean 'samples'?)"


@pytest.mark.parametrize("config,expected", [
    ({"sampler": {"samples": "many"}}, "config: /sampler/samples: expected a number (got \"many\")"),
    ({"sampler": {"samples": 2.5}}, "config: /sampler/samples: must be an integer (got 2.5)"),
    ({"sampler": {"sigma_mps2": "1"}}, "config: /sampler/sigma_mps2: expected an array of 3 numbers (got \"1\")"),
    ({"schema": "sightline.controller/2"},
     "config: /schema: unsupported schema (expected \"sightline.controller/1\") (got \"sightline.controller/2\")"),
    ([("samples", 1)], "config: expected a dict or None (got [('samples', 1)])"),
])
def test_config_types_are_checked(config, expected):
    assert py_error(sightline.simulate, "s1_trees", config=config) == expected


def test_partial_config_dict_changes_only_what_it_names():
    run = sightline.simulate("s1_trees", seed=1, config={"sampler": {"samples": 64}, "thc": {"los_buffer_m": 2.0}})
    config = run.metrics["config"]
    assert config["sampler"]["samples"] == 64 and config["thc"]["los_buffer_m"] == 2.0
    default = sightline.simulate("s1_trees", seed=1, config={"sampler": {"samples": 64}}).metrics["config"]
    default["thc"]["los_buffer_m"] = 2.0
    assert config == default


def test_bad_seed_and_threads():
    assert py_error(sightline.simulate, "s1_trees", seed=-1).startswith("seed: ")
    assert py_error(sightline.simulate, "s1_trees", seed=2**64).startswith("seed: ")
    assert py_error(sightline.simulate, "s1_trees", seed="1").startswith("seed: ")
    assert py_error(sightline.simulate, "s1_trees", threads=-2) == "threads: must be non-negative (got -2)"
    assert py_error(sightline.simulate, 42).startswith("scenario: expected a built-in name")


def test_sampler_arguments():
    # The CLI's sampler flags and the Sampler's keywords are checked by one function, as a file is.
    assert py_error(sightline.Sampler, samples=0) == "Sampler: /sampler/samples: must be in [1, 16777216] (got 0)"
    assert py_error(sightline.Sampler, precision="half") == (
        'Sampler: /sampler/precision: unknown precision (expected "double" or "float") (got "half")')
    assert py_error(sightline.Sampler, ess_target=-0.1) == "Sampler: /sampler/ess_target: must be in [0, 1] (got -0.1)"
    assert py_error(sightline.Sampler, lambda_=float("nan")).startswith("Sampler: /sampler/lambda: must be a finite number")
    assert py_error(sightline.Sampler, dt=0.0) == "pic config: dt: must be > 0 (got 0)"
    s = sightline.Sampler(samples=64, horizon=10)
    goal = np.array([18.0, 18, 8])
    assert py_error(s.iterate, np.zeros(5), goal) == "Sampler.iterate: state: expected shape (6,) (got (5,))"
    assert py_error(s.iterate, np.zeros(6), goal[:2]) == "Sampler.iterate: goal: expected shape (3,) (got (2,))"
    assert py_error(s.iterate, np.zeros(6), goal, np.zeros((2, 3))).startswith(
        "Sampler.iterate: obstacles: expected shape (n, 4) (got (2, 3))")
    assert py_error(s.iterate, np.zeros(6), goal, "x").startswith("Sampler.iterate: obstacles: expected shape (n, 4)")
    state = np.zeros(6)
    state[1] = np.nan
    assert py_error(s.iterate, state, goal) == "pic problem: start.p[1]: must be finite (got nan)"
    assert py_error(s.iterate, np.zeros(6), goal, [[5, 5, 5, -1]]).startswith("pic problem: obstacles[0].radius")
    assert s.iterations == 0  # nothing ran
