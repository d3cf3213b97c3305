"""scripts/peer_agreement.py: its statistics on synthetic replications, its refusals (one line, exit
2, also without the pytorch_mppi checkout), the strategy settings it gives both sides, and which
torch controller scripts/bench_pytorch times against each benchmark. A run against pytorch_mppi
itself needs the checkout (build/upstream, or $SIGHTLINE_UPSTREAM) and is skipped without it."""
import json
import os
import subprocess
import sys

import numpy as np
import pytest

from conftest import BUILD, ROOT, sightline

sys.path.insert(0, str(ROOT / "scripts"))
import bench_pytorch  # noqa: E402  (needs the path above)
import peer_agreement  # noqa: E402

SCRIPT = ROOT / "scripts" / "peer_agreement.py"
UPSTREAM = os.environ.get("SIGHTLINE_UPSTREAM", str(BUILD / "upstream"))


def run_script(*flags):
    return subprocess.run([sys.executable, str(SCRIPT), *flags], capture_output=True, text=True)


def test_z_scores_of_known_replications():
    a = np.array([[1.0, 5.0], [3.0, 5.0]])     # means 2, 5; variances 2, 0
    b = np.array([[0.0, 5.0], [0.0, 5.0], [0.0, 5.0]])  # means 0, 5; variances 0, 0
    s = peer_agreement.z_scores(a, b)
    np.testing.assert_allclose(s["mean_a"], [2.0, 5.0])
    np.testing.assert_allclose(s["mean_b"], [0.0, 5.0])
    np.testing.assert_allclose(s["standard_error"], [1.0, 0.0])  # sqrt(2 / 2 + 0 / 3)
    np.testing.assert_allclose(s["z"], [2.0, 0.0])                # equal means without spread: 0
    assert peer_agreement.z_scores([[1.0], [1.0]], [[2.0], [2.0]])["z"][0] == -np.inf


def test_z_scores_keep_the_plan_shape_and_refuse_mismatches():
    rng = np.random.default_rng(3)
    s = peer_agreement.z_scores(rng.standard_normal((8, 50, 3)), rng.standard_normal((6, 50, 3)))
    assert s["z"].shape == s["standard_error"].shape == (50, 3)
    with pytest.raises(ValueError, match="at least 2 replications"):
        peer_agreement.z_scores(np.zeros((1, 3)), np.zeros((4, 3)))
    with pytest.raises(ValueError, match="one shape"):
        peer_agreement.z_scores(np.zeros((4, 3)), np.zeros((4, 2)))


def test_largest_names_the_component():
    a = np.zeros((4, 5, 3))
    a[:, 2, 1] = [1.0, 1.2, 0.8, 1.0]  # mean 1 at step 2, axis y
    b = np.zeros((4, 5, 3)) + np.array([0.01, -0.01, 0.01, -0.01])[:, None, None]
    found = peer_agreement.largest(peer_agreement.z_scores(a, b))
    assert found["at"] == [2, 1]
    assert found["max_abs_mean_difference"] == pytest.approx(1.0)
    assert found["max_abs_z"] > 10


def test_the_null_distribution_of_the_largest_z():
    # With many replications z is nearly normal: the largest |z| of 150 is typically 2.5 to 3.5;
    # with 8 a side its tails are Student's, and it is larger.
    many = peer_agreement.null_largest_z(200, 200, 150, draws=300)
    few = peer_agreement.null_largest_z(8, 8, 150, draws=300)
    assert 2.5 < many["q50"] < 3.2 and many["q25"] > 2.2 and many["q75"] < 3.5
    assert 3.0 < few["q50"] < 3.9 and few["q95"] > many["q95"]


def test_a_shift_of_a_few_standard_errors_is_found():
    rng = np.random.default_rng(5)
    a = rng.standard_normal((8, 50, 3))
    b = rng.standard_normal((8, 50, 3))
    b[:, 10, 0] += 4.0
    found = peer_agreement.largest(peer_agreement.z_scores(a, b))
    assert found["at"] == [10, 0] and found["max_abs_z"] > 5


@pytest.mark.parametrize("flags, named", [
    (["--samples", "0"], "--samples"),
    (["--horizon", "5"], "--horizon"),  # fewer steps than the kernel's support points
    (["--replications", "1"], "--replications"),
    (["--replications", "two"], "--replications"),
    (["--pairs", "white,bogus"], "--pairs"),
    (["--pairs", ","], "--pairs"),
    (["--lambda", "-1"], "--lambda"),
    (["--max-accel", "0"], "--max-accel"),
    (["--threads"], "--threads"),
    (["--bogus"], "--bogus"),
    (["--out", "/nonexistent/folder/peer.json"], "--out"),
    (["--upstream", "/nonexistent/upstream"], "--upstream"),
])
def test_bad_flags_are_refused_in_one_line(tmp_path, flags, named):
    out = tmp_path / "peer.json"
    done = run_script("--out", str(out), *flags)
    assert done.returncode == 2, done.stderr
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("scripts/peer_agreement.py: ") and named in lines[0], done.stderr
    assert list(tmp_path.iterdir()) == []


def test_an_upstream_folder_without_the_checkouts_is_named(tmp_path):
    out = tmp_path / "peer.json"
    upstream = tmp_path / "upstream"
    upstream.mkdir()
    done = run_script("--out", str(out), "--upstream", str(upstream))
    assert done.returncode == 2, done.stderr
    [line] = done.stderr.strip().splitlines()
    assert "--upstream" in line and "pytorch_mppi/src/pytorch_mppi/mppi.py" in line and "e04a569cd421" in line, line
    # pytorch_mppi alone: the missing arm_pytorch_utilities is named instead.
    mppi = upstream / "pytorch_mppi" / "src" / "pytorch_mppi" / "mppi.py"
    mppi.parent.mkdir(parents=True)
    mppi.write_text("")
    done = run_script("--out", str(out), "--upstream", str(upstream))
    assert done.returncode == 2, done.stderr
    [line] = done.stderr.strip().splitlines()
    assert "arm_pytorch_utilities/src/arm_pytorch_utilities/tensor_utils.py" in line, line
    assert not out.exists()


@pytest.mark.parametrize("strategy, keys", [
    ("kernel", {"support_points": "SUPPORT_POINTS", "kernel_width_steps": "KERNEL_WIDTH_STEPS"}),
    ("smooth", {"rate_dt_s": "RATE_DT_S", "smoothness_weight": "SMOOTHNESS_WEIGHT"}),
])
def test_the_torch_settings_are_sightlines_defaults(strategy, keys):
    # What the torch controllers are given is what BM_PicIterationKernel / Smooth run with: the
    # defaults. The same seed gives the same plan with those keys spelled out and without them,
    # and another value changes it.
    torch_problem = pytest.importorskip("torch_problem")
    start, goal, obstacles = sightline.benchmark_problem()

    def plan(sampler_keys):
        s = sightline.Sampler(samples=256, horizon=30, lambda_=300.0, ess_target=0.0, seed=4, threads=1,
                              sampler={"strategy": strategy, **sampler_keys})
        return s.iterate(start, goal, obstacles)

    given = {key: getattr(torch_problem, name) for key, name in keys.items()}
    assert np.array_equal(plan({}), plan(given))
    first = next(iter(given))
    assert not np.array_equal(plan({}), plan(dict(given, **{first: given[first] + 1})))


@pytest.mark.parametrize("name, peer", [
    ("BM_PicIteration/K:4096/H:50/threads:1/real_time", "torch float64/threads:1"),
    ("BM_PicIterationFloat/K:4096/H:50/threads:2/real_time", "torch float32/threads:2"),
    ("BM_PicIterationKernel/K:4096/H:50/threads:2/real_time", "torch KMPPI float64/threads:2"),
    ("BM_PicIterationKernelFloat/K:4096/H:50/threads:1/real_time", "torch KMPPI float32/threads:1"),
    ("BM_PicIterationSmooth/K:4096/H:50/threads:2/real_time", "torch SMPPI float64/threads:2"),
    ("BM_PicIterationColored/K:4096/H:50/threads:2/real_time", "torch float64/threads:2"),
])
def test_bench_pytorch_compares_each_strategy_with_its_controller(name, peer):
    pytest.importorskip("torch")
    assert bench_pytorch.torch_peer(name, 2) == peer


def test_bench_pytorch_times_the_strategies_by_default():
    args = bench_pytorch.parse_args(["--out", "/tmp/bench_pytorch_unused.json"])
    assert "BM_PicIterationKernel/K:4096/H:50/threads:2" in args.benchmarks
    assert "BM_PicIterationKernelFloat/K:4096/H:50/threads:2" in args.benchmarks
    assert "BM_PicIterationSmooth/K:4096/H:50/threads:2" in args.benchmarks
    assert args.benchmarks[:2] == ["BM_PicIteration/K:4096/H:50/threads:2",
                                   "BM_PicIterationFloat/K:4096/H:50/threads:2"]


@pytest.mark.skipif(not (os.path.isdir(os.path.join(UPSTREAM, "pytorch_mppi"))
                         and os.path.isdir(os.path.join(UPSTREAM, "arm_pytorch_utilities"))),
                    reason="no pytorch_mppi checkout (build/upstream or $SIGHTLINE_UPSTREAM)")
def test_a_small_run_against_pytorch_mppi(tmp_path):
    pytest.importorskip("functorch")
    out = tmp_path / "peer.json"
    done = run_script("--samples", "512", "--horizon", "20", "--replications", "3", "--threads", "1",
                      "--upstream", UPSTREAM, "--out", str(out))
    assert done.returncode == 0, done.stderr
    record = json.loads(out.read_text())
    assert list(record["pairs"]) == ["white", "kernel", "smooth"]
    assert [p["torch"] for p in record["pairs"].values()] == ["MPPI", "KMPPI", "SMPPI"]
    for p in record["pairs"].values():
        assert np.isfinite(p["max_abs_z"]) and np.shape(p["mean_update"]["torch"]) == (20, 3)
    assert record["upstream"]["pytorch_mppi"]["commit"] == bench_pytorch.UPSTREAM["pytorch_mppi"]["commit"]
    assert record["problem_check_max_relative_difference"]["float64"] < 1e-9
    assert "| white / MPPI |" in done.stdout and "typically" in done.stdout
