"""scripts/peer_agreement.py: its statistics on synthetic replications, its refusals (one line, exit
2, also without the pytorch_mppi checkout), the strategy settings it gives both sides, and which
torch controller scripts/bench_pytorch times against each benchmark.

The agreement bound is bench/README.md's: "When the expected updates are equal, the largest |z|
with 8 replications a side is typically 3.0 to 3.8 (median 3.4, 95th percentile 4.7; simulated,
`null_max_abs_z` in the record)", and every pair it reports lies within that 95th percentile. A
pair agrees when its largest |z| is at most the record's null 95th percentile (at the record's
replications and components). That bound is tested on stand-in samplers whose answer is known
(the same distribution on both sides: within; a known shift: beyond), on the committed records,
and on a run against pytorch_mppi itself, which needs the checkout (build/upstream, or
$SIGHTLINE_UPSTREAM) and is skipped without it."""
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


def pairs_beyond_the_null(record):
    """The pairs of a sightline.peer_agreement/1 record (name: largest |z|) whose largest |z| is not
    within the record's simulated null 95th percentile: bench/README.md's bound."""
    q95 = record["null_max_abs_z"]["q95"]
    return {name: p["max_abs_z"] for name, p in record["pairs"].items() if not p["max_abs_z"] <= q95}


# The stand-in: a plan of H steps x 3 axes after one iteration, with a known expected update and a
# spread that differs by component (as the real plans' standard errors do, and unlike the null's
# unit normals, so a statistic that is not scale-free shows).
H = 50
EXPECTED = np.linspace(-1.5, 1.5, 3 * H).reshape(H, 3)
SPREAD = 0.2 + 0.3 * np.abs(np.sin(np.arange(3 * H))).reshape(H, 3)


def stand_in(stream, shift=0.0):
    """A sampler: seed r -> one iteration's plan (H, 3), EXPECTED + shift plus noise of SPREAD, drawn
    from generator `stream` (each side its own, as sightline's and torch's noise differ for one
    seed)."""
    return lambda r: EXPECTED + shift + SPREAD * np.random.default_rng([stream, r]).standard_normal((H, 3))


def stand_in_record(pairs, replications=8):
    """What peer_agreement.py records for `pairs` {name: (sampler_a, sampler_b)}: each side run at
    seeds r = 0 .. R - 1, stacked, its largest |z| (z_scores, largest), and the null of the largest
    |z| at R a side and H x 3 components (null_largest_z)."""
    record = {"null_max_abs_z": peer_agreement.null_largest_z(replications, replications, 3 * H), "pairs": {}}
    for name, (a, b) in pairs.items():
        plans = [np.stack([side(r) for r in range(replications)]) for side in (a, b)]
        record["pairs"][name] = peer_agreement.largest(peer_agreement.z_scores(*plans))
    return record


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


def test_the_bound_holds_for_equal_updates_and_fails_for_a_shift():
    # Two samplers of one distribution agree; a shift of 4 spreads at one component (8 standard
    # errors with R = 8) is beyond the bound, and found where it is.
    shift = np.zeros((H, 3))
    shift[17, 2] = 4 * SPREAD[17, 2]
    record = stand_in_record({"same": (stand_in(1), stand_in(2)), "shifted": (stand_in(1), stand_in(3, shift))})
    assert 4.4 < record["null_max_abs_z"]["q95"] < 5.0  # bench/README.md's 4.7, here at 150 components too
    assert list(pairs_beyond_the_null(record)) == ["shifted"], record
    assert record["pairs"]["shifted"]["at"] == [17, 2]
    # A shift of the whole plan by one and a half spreads (3 standard errors a component) as well.
    record = stand_in_record({"whole plan": (stand_in(1), stand_in(2, 1.5 * SPREAD))})
    assert list(pairs_beyond_the_null(record)) == ["whole plan"], record


def test_the_bound_is_the_nulls_95th_percentile():
    # Over 100 stand-in comparisons of equal updates the bound is exceeded about 5 times in 100
    # (a binomial count: 1 to 12 covers 99.8% of it; 4 here), and with the shift above nearly
    # every time (8 standard errors against 4.7, with the variances estimated from 8 a side; 99
    # here).
    shift = np.zeros((H, 3))
    shift[17, 2] = 4 * SPREAD[17, 2]
    same = {f"same {i}": (stand_in(2 * i + 10), stand_in(2 * i + 11)) for i in range(100)}
    shifted = {f"shifted {i}": (stand_in(2 * i + 10), stand_in(2 * i + 11, shift)) for i in range(100)}
    beyond = pairs_beyond_the_null(stand_in_record({**same, **shifted}))
    equal_beyond = [name for name in beyond if name.startswith("same")]
    assert 1 <= len(equal_beyond) <= 12, equal_beyond
    assert sum(name in beyond for name in shifted) >= 90, sorted(set(shifted) - set(beyond))


@pytest.mark.parametrize("name", ["peer_agreement.json", "peer_agreement_lambda1000.json"])
def test_the_committed_records_agree_within_the_bound(name):
    # bench/README.md's table: every pair of each committed record within its null 95th
    # percentile, the one that page quotes.
    record = json.loads((ROOT / "results" / name).read_text())
    null = record["null_max_abs_z"]
    assert record["settings"]["replications"] == 8 and null["components"] == 150
    readme = " ".join((ROOT / "bench" / "README.md").read_text().split())
    assert "with 8 replications a side is typically" in readme and f"95th percentile {null['q95']:.1f};" in readme
    assert list(record["pairs"]) == ["white", "kernel", "smooth"]
    assert pairs_beyond_the_null(record) == {}, record["pairs"]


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
@pytest.mark.parametrize("lambda_flags", [[], ["--lambda", "1000"]], ids=["benchmark lambda", "lambda 1000"])
def test_a_small_run_against_pytorch_mppi(tmp_path, lambda_flags):
    # At the benchmark's lambda (ESS about 1) the check is weak; at lambda 1000, as bench/README.md's
    # second record, it resolves a kernel width of 3 steps on one side against 5 on the other
    # (largest |z| 6.5 against a bound of 4.2 at these settings).
    pytest.importorskip("functorch")
    out = tmp_path / "peer.json"
    done = run_script("--samples", "512", "--horizon", "20", "--replications", "8", "--threads", "1",
                      *lambda_flags, "--upstream", UPSTREAM, "--out", str(out))
    assert done.returncode == 0, done.stderr
    record = json.loads(out.read_text())
    assert list(record["pairs"]) == ["white", "kernel", "smooth"]
    assert [p["torch"] for p in record["pairs"].values()] == ["MPPI", "KMPPI", "SMPPI"]
    for p in record["pairs"].values():
        assert np.isfinite(p["max_abs_z"]) and np.shape(p["mean_update"]["torch"]) == (20, 3)
    assert record["upstream"]["pytorch_mppi"]["commit"] == bench_pytorch.UPSTREAM["pytorch_mppi"]["commit"]
    assert record["problem_check_max_relative_difference"]["float64"] < 1e-9
    assert "| white / MPPI |" in done.stdout and "typically" in done.stdout
    # bench/README.md's bound: each pair's largest |z| over the 8 replications a side within the
    # 95th percentile of that statistic's simulated distribution when the expected updates are
    # equal (at these 60 components).
    assert record["null_max_abs_z"]["components"] == 60
    assert pairs_beyond_the_null(record) == {}, {n: p["max_abs_z"] for n, p in record["pairs"].items()}
