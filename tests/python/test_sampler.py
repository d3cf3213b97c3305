"""sightline.Sampler: the fast sampler on the benchmark problem; weights and costs are views."""
import gc

import numpy as np

from conftest import sightline

START, GOAL, OBSTACLES = sightline.benchmark_problem()


def iterate_steps(sampler, n):
    plans = []
    for _ in range(n):
        plans.append(sampler.iterate(START, GOAL, OBSTACLES))
        sampler.shift()
    return plans


def test_benchmark_problem_is_bm_pic_iterations():
    assert np.array_equal(START, [2, 2, 4, 0, 0, 0]) and np.array_equal(GOAL, [18, 18, 8])
    assert np.array_equal(OBSTACLES, [[8, 8, 6, 1.5], [12, 10, 7, 1.2], [14, 15, 9, 1.8]])


def test_defaults_are_the_benchmarks():
    s = sightline.Sampler()
    assert (s.samples, s.horizon) == (1024, 30)
    assert s.stats["lambda"] == 0.0 and s.iterations == 0


def test_plan_weights_and_costs():
    s = sightline.Sampler(samples=1000, horizon=30, threads=2)
    plan = s.iterate(START, GOAL, OBSTACLES)
    assert plan.shape == (30, 3) and plan.dtype == np.float64
    assert np.all(np.abs(plan) <= 3.0)  # the acceleration box
    w, c = s.weights, s.costs
    assert w.shape == (1000,) and c.shape == (1000,)
    assert abs(w.sum() - 1.0) < 1e-12 and np.all(w >= 0)
    assert c.min() == s.stats["min_cost"]
    # The softmax weights of the costs at the temperature used.
    e = np.exp(-(c - c.min()) / s.stats["lambda"])
    assert np.allclose(w, e / e.sum(), rtol=1e-9, atol=1e-300)
    assert np.array_equal(s.first_control, plan[0])


def test_weights_and_costs_are_read_only_views_that_keep_the_sampler_alive():
    s = sightline.Sampler(samples=512, horizon=20)
    s.iterate(START, GOAL, OBSTACLES)
    w, c = s.weights, s.costs
    assert not w.flags.owndata and not w.flags.writeable and not c.flags.owndata
    assert w.__array_interface__["data"][0] == s.weights.__array_interface__["data"][0]  # no copy
    expected = w.copy()
    del s
    gc.collect()
    assert np.array_equal(w, expected)  # still the sampler's buffer, still alive


def test_ess_target_adapts_the_temperature():
    s = sightline.Sampler(samples=2048, horizon=30, ess_target=0.3)
    iterate_steps(s, 3)
    ess = s.stats["effective_sample_size"]
    assert 0.2 * 2048 < ess < 0.4 * 2048, ess
    assert abs(1.0 / np.sum(s.weights ** 2) - ess) < 1e-6 * ess


def test_iterations_lower_the_cost():
    s = sightline.Sampler(samples=1024, horizon=40)
    s.iterate(START, GOAL, OBSTACLES)
    first = s.stats["mean_cost"]
    for _ in range(10):
        s.iterate(START, GOAL, OBSTACLES)  # the same state: the plan is refined in place
    assert s.stats["mean_cost"] < first


def test_threads_do_not_change_a_bit():
    results = []
    for threads in (1, 2):
        s = sightline.Sampler(samples=3000, horizon=25, ess_target=0.3, seed=5, threads=threads)
        plans = iterate_steps(s, 4)
        results.append((plans, s.weights.copy(), s.costs.copy()))
    (plans_a, w_a, c_a), (plans_b, w_b, c_b) = results
    assert all(np.array_equal(a, b) for a, b in zip(plans_a, plans_b))
    assert np.array_equal(w_a, w_b) and np.array_equal(c_a, c_b)


def test_seed_keys_the_noise():
    a = iterate_steps(sightline.Sampler(samples=256, horizon=20, seed=1), 1)[0]
    b = iterate_steps(sightline.Sampler(samples=256, horizon=20, seed=2), 1)[0]
    assert not np.array_equal(a, b)


def test_float_precision_plans_close_to_double_and_does_not_depend_on_threads():
    runs = {}
    for precision, threads in (("double", 2), ("float", 1), ("float", 2)):
        s = sightline.Sampler(samples=4096, horizon=50, ess_target=0.3, seed=5, threads=threads, precision=precision)
        runs[(precision, threads)] = (iterate_steps(s, 5), s.costs.copy())
    (plans_1, costs_1), (plans_2, costs_2) = runs[("float", 1)], runs[("float", 2)]
    assert all(np.array_equal(a, b) for a, b in zip(plans_1, plans_2)) and np.array_equal(costs_1, costs_2)
    plans_d, costs_d = runs[("double", 2)]
    assert not np.array_equal(costs_1, costs_d)  # a different computation, and a close one:
    assert max(np.abs(a - b).max() for a, b in zip(plans_1, plans_d)) < 1e-4
