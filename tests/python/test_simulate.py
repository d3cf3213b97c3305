"""simulate and ClosedLoop against the CLI, across thread counts and Python threads."""
import threading

import numpy as np
import pytest

from conftest import assert_same_run, sightline, without_timings

FAST = {"sampler": {"samples": 256}}


def trajectory_arrays(doc):
    """trajectory.json as the arrays a Run holds (float64 parsed exactly from the file)."""
    uavs, aux = doc["uavs"], doc["uavs"][1:]
    states = len(doc["t"])
    return {
        "t": np.array(doc["t"], dtype=np.float64),
        "positions": np.array([u["p"] for u in uavs], dtype=np.float64).transpose(1, 0, 2),
        "velocities": np.array([u["v"] for u in uavs], dtype=np.float64).transpose(1, 0, 2),
        "occluded": np.array([u["occluded"] for u in aux], dtype=bool).T,
        "intersection_volume": np.array([u["intersection_volume_m3"] for u in aux], dtype=np.float64).T,
        "obstacle_centers": np.array([o["c"] for o in doc["obstacles"]], dtype=np.float64)
        .reshape(len(doc["obstacles"]), states, 3).transpose(1, 0, 2),
    }


@pytest.mark.parametrize("scenario,variant,seed,config,flags", [
    ("s1_trees", "full", 3, None, []),
    ("s2_flying_obstacles", "pid", 1, None, []),
    ("s4_task_switch", "no_los", 2, FAST, ["--samples", "256"]),
    ("s3_tall_trees", "no_distance", 5,
     {"sampler": {"samples": 128, "horizon": 20, "lambda": 2.0, "sigma_mps2": 0.5, "smoothing": 0.25}},
     ["--samples", "128", "--horizon", "20", "--lambda", "2", "--sigma", "0.5", "--smoothing", "0.25"]),
    ("s5_figure_eight", "full", 7, {"sampler": {"samples": 128, "lambda": 0.5, "ess_target": 0.2}},
     ["--samples", "128", "--lambda", "0.5", "--ess-target", "0.2"]),
    ("forest[density=0.008]", "no_los", 2, FAST, ["--samples", "256"]),
])
def test_simulate_equals_cli_trajectory_bit_for_bit(cli_run, scenario, variant, seed, config, flags):
    trajectory, metrics = cli_run(scenario, variant, seed, *flags)
    run = sightline.simulate(scenario, variant=variant, seed=seed, config=config)
    scen, _ = sightline.draw_instance(sightline.load_scenario(scenario), seed)  # a family: its instance
    n_states, n_uavs = scen.steps + 1, 1 + scen.num_aux
    assert run.positions.shape == (n_states, n_uavs, 3)
    assert run.occluded.shape == (n_states, scen.num_aux)
    assert run.obstacle_centers.shape == (n_states, len(scen.obstacles), 3)
    for name, expected in trajectory_arrays(trajectory).items():
        got = getattr(run, name)
        assert got.dtype == expected.dtype and got.shape == expected.shape, name
        assert np.array_equal(got, expected), name
    assert without_timings(run.metrics) == without_timings(metrics)
    assert (run.scenario, run.variant, run.seed) == (scenario, variant, seed)


def test_threads_do_not_change_a_bit():
    runs = [sightline.simulate("s5_figure_eight", seed=4, threads=n, config=FAST) for n in (1, 2, 3)]
    for other in runs[1:]:
        assert_same_run(runs[0], other)


def test_config_lambda_fixes_the_temperature_unless_ess_target_is_given():
    default = sightline.simulate("s1_trees", seed=2, config={"sampler": {"samples": 128}})
    fixed = sightline.simulate("s1_trees", seed=2, config={"sampler": {"samples": 128, "lambda": 3.0}})
    both = sightline.simulate("s1_trees", seed=2, config={"sampler": {"samples": 128, "lambda": 3.0, "ess_target": 0.3}})
    # A temperature given by hand is used as given, unless ess_target is given too (as in the CLI).
    def temperature(run):
        return run.metrics["sampler"]["temperature"]

    assert temperature(fixed) == {"mean": 3.0, "p05": 3.0, "p95": 3.0}
    assert temperature(default)["mean"] != 3.0
    assert temperature(both)["mean"] != 3.0
    assert not np.array_equal(default.positions, fixed.positions)


def test_closed_loop_steps_give_the_simulated_run():
    config = {"sampler": {"samples": 128}}
    full = sightline.simulate("s2_flying_obstacles", variant="no_los", seed=9, config=config)
    loop = sightline.ClosedLoop("s2_flying_obstacles", variant="no_los", seed=9, config=config)
    assert loop.current_step == 0 and loop.positions.shape == (1, 3, 3)
    assert loop.step(10) == 10
    assert loop.positions.shape == (11, 3, 3) and loop.occluded.shape == (11, 2)
    assert np.array_equal(loop.positions, full.positions[:11])
    assert np.array_equal(loop.intersection_volume, full.intersection_volume[:11])
    while loop.current_step < loop.scenario.steps:
        loop.step()
    assert_same_run(loop.result(), full)
    with pytest.raises(ValueError, match="all taken"):
        loop.step()


def test_python_threads_run_simulate_at_once_and_agree_with_serial_calls():
    jobs = [("s1_trees", "full", 11), ("s4_task_switch", "no_los", 12)]
    serial = [sightline.simulate(s, variant=v, seed=seed, threads=1) for s, v, seed in jobs]
    results = [None] * len(jobs)

    def work(i):
        s, v, seed = jobs[i]
        results[i] = sightline.simulate(s, variant=v, seed=seed, threads=1)

    threads = [threading.Thread(target=work, args=(i,)) for i in range(len(jobs))]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for got, expected in zip(results, serial):
        assert got is not None
        assert_same_run(got, expected)


def test_simulate_releases_the_gil():
    # While a simulation runs in another thread, this thread keeps running Python code: with the
    # GIL held for the whole call it could not run until the call returned.
    started = threading.Event()

    def work():
        started.set()
        sightline.simulate("s1_trees", seed=1, threads=1)

    worker = threading.Thread(target=work)
    worker.start()
    started.wait()
    worker.join(0.05)  # lets the worker enter simulate
    spins = 0
    while worker.is_alive():
        spins += 1
    worker.join()
    assert spins > 10000, spins


def test_a_family_flies_its_drawn_instance_in_every_variant():
    family = sightline.load_scenario("s2_flying_obstacles_random")
    assert family.is_family and not sightline.load_scenario("s2_flying_obstacles").is_family
    instance, redraws = sightline.draw_instance(family, 4)
    assert not instance.is_family and redraws >= 0
    again, _ = sightline.draw_instance(family, 4)
    np.testing.assert_array_equal(instance.obstacles, again.obstacles)
    other, _ = sightline.draw_instance(family, 5)
    assert not np.array_equal(instance.obstacles, other.obstacles)
    for variant in ("full", "no_los"):
        run = sightline.simulate(family, variant=variant, seed=4, config=FAST)
        np.testing.assert_array_equal(run.obstacle_centers[0], instance.obstacles[:, :3])
        np.testing.assert_array_equal(run.positions[0, 1:], instance.aux_starts)
        assert run.metrics["instance_redraws"] == redraws
    assert sightline.paper_scenarios() == sightline.builtin_scenarios()[:5]
