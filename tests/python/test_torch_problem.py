"""scripts/torch_problem.py is sightline_bench's benchmark problem: the same control sequences give
the same state cost per sample under its torch dynamics and costs as under sightline's model
(sightline.benchmark_rollout_costs); scripts/bench_pytorch refuses bad flags."""
import subprocess
import sys

import numpy as np
import pytest
import torch

from conftest import ROOT, sightline

sys.path.insert(0, str(ROOT / "scripts"))
from torch_problem import TorchBenchmarkProblem  # noqa: E402  (needs the path above)

BENCH_PYTORCH = ROOT / "scripts" / "bench_pytorch"
SAMPLES, HORIZON = 512, 50


def fixed_controls():
    """Controls that reach the box's bounds (so the clamp matters) and, for some samples, fly
    through the obstacles: a push toward each obstacle or the goal, plus wide noise."""
    rng = np.random.default_rng(20240607)
    start, goal, obstacles = sightline.benchmark_problem()
    targets = np.vstack([obstacles[:, :3], goal])
    heading = targets[rng.integers(len(targets), size=SAMPLES)] - start[:3]
    push = 1.5 * heading / np.linalg.norm(heading, axis=1, keepdims=True)
    controls = push[:, None, :] * (np.arange(HORIZON) < 15)[None, :, None]
    return controls + 2.0 * rng.standard_normal((SAMPLES, HORIZON, 3))


def obstacle_hits(problem, controls):
    """Samples whose rollout enters an inflated obstacle at some step (under the torch model)."""
    u = problem.clamp(controls)
    state = problem.start.expand(u.shape[0], -1)
    hit = torch.zeros(u.shape[0], dtype=torch.bool)
    for t in range(u.shape[1]):
        state = problem.dynamics(state, u[:, t])
        d2 = (state[:, None, :3] - problem.centers).square().sum(dim=2)
        hit |= (d2 < problem.radius_sq).any(dim=1)
    return int(hit.sum())


def test_the_controls_exercise_the_clamp_and_the_obstacles():
    controls = torch.from_numpy(fixed_controls())
    problem = TorchBenchmarkProblem(sightline, torch.float64)
    assert (controls.abs() > problem.max_accel).float().mean() > 0.1
    hits = obstacle_hits(problem, controls)
    assert 0.05 * SAMPLES < hits < 0.95 * SAMPLES, hits


def test_float64_costs_agree_with_sightlines_rollout():
    controls = fixed_controls()
    expected = sightline.benchmark_rollout_costs(controls)
    got = TorchBenchmarkProblem(sightline, torch.float64).state_costs(torch.from_numpy(controls)).numpy()
    assert expected.shape == got.shape == (SAMPLES,)
    np.testing.assert_allclose(got, expected, rtol=1e-9, atol=0)
    # The box matters: without it the costs would differ.
    assert not np.allclose(sightline.benchmark_rollout_costs(np.clip(controls, -1, 1)), expected, rtol=1e-3)


def test_float32_costs_agree_to_float32_rounding():
    # No rollout of these controls passes within float32 rounding of an obstacle's surface, so
    # every obstacle step is counted alike and only the rounding of the sums differs.
    controls = fixed_controls()
    expected = sightline.benchmark_rollout_costs(controls)
    got = TorchBenchmarkProblem(sightline, torch.float32).state_costs(torch.from_numpy(controls)).numpy()
    np.testing.assert_allclose(got, expected, rtol=1e-5, atol=0)


def test_rollout_costs_refuse_a_bad_shape():
    with pytest.raises(sightline.InputError, match=r"benchmark_rollout_costs: controls: expected shape \(K, H, 3\)"):
        sightline.benchmark_rollout_costs(np.zeros((4, 10, 2)))
    with pytest.raises(sightline.InputError, match="not finite"):
        sightline.benchmark_rollout_costs(np.full((1, 2, 3), np.nan))


@pytest.mark.parametrize("flags, named", [
    (["--rounds", "0"], "--rounds"),
    (["--samples", "many"], "--samples"),
    (["--threads"], "--threads"),
    (["--min-time", "-1"], "--min-time"),
    (["--bogus"], "--bogus"),
    (["--upstream", "/nonexistent/upstream"], "--upstream"),
])
def test_bench_pytorch_rejects_bad_flags(tmp_path, flags, named):
    out = tmp_path / "bench_pytorch.json"
    done = subprocess.run([str(BENCH_PYTORCH), "--out", str(out), *flags], capture_output=True, text=True)
    assert done.returncode == 2, done.stderr
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("scripts/bench_pytorch: ") and named in lines[0], done.stderr
    assert not out.exists() and list(tmp_path.iterdir()) == []
