"""Shared fixtures: the module and the CLI from the build tree ($SIGHTLINE_BUILD_DIR or build/)."""
import json
import os
import pathlib
import subprocess
import sys

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
BUILD = pathlib.Path(os.environ.get("SIGHTLINE_BUILD_DIR", ROOT / "build")).resolve()
sys.path.insert(0, str(BUILD / "python"))

import sightline  # noqa: E402  (needs the path above)

CLI = BUILD / "bin" / "sightline"
# metrics.json keys that are timings, so differ between any two runs.
TIMING_KEYS = ("control_step_ms", "wall_s")


def without_timings(metrics):
    return {k: v for k, v in metrics.items() if k not in TIMING_KEYS}


def run_cli(*args):
    """Runs the CLI; returns (exit code, stderr)."""
    done = subprocess.run([str(CLI), *args], capture_output=True, text=True)
    return done.returncode, done.stderr


@pytest.fixture
def cli_run(tmp_path):
    """cli_run(scenario, variant, seed, *flags) -> (trajectory.json, metrics.json) as dicts."""
    def run(scenario, variant, seed, *flags):
        out = tmp_path / f"{scenario}-{variant}-{seed}"
        code, err = run_cli("run", "--scenario", scenario, "--variant", variant, "--seed", str(seed),
                            "--out", str(out), *flags)
        assert code == 0, err
        return (json.loads((out / "trajectory.json").read_text()),
                json.loads((out / "metrics.json").read_text()))
    return run


def assert_same_run(a, b):
    """Two sightline.Run objects are equal bit for bit (timings aside)."""
    import numpy as np
    for name in ("t", "positions", "velocities", "occluded", "intersection_volume", "obstacle_centers"):
        x, y = getattr(a, name), getattr(b, name)
        assert x.dtype == y.dtype and x.shape == y.shape, name
        assert np.array_equal(x, y), name
    assert without_timings(a.metrics) == without_timings(b.metrics)
