"""The harness's statistics from Python (sightline.summarize, sightline.reduce_uavs): the tables'
95% t-interval and a pooled block's reduction over a run's UAVs, which the scripts use instead of
computing their own."""
import math

import pytest

from conftest import ROOT  # noqa: F401  (puts the build's module on the path)
import sightline


def test_summarize_is_the_tables_interval():
    xs = [1.0, 2.0, 3.0, 4.0]
    s = sightline.summarize(xs)
    sd = math.sqrt(sum((x - 2.5) ** 2 for x in xs) / 3)
    half = 3.182 * sd / 2  # the tables' t quantile at 3 degrees of freedom
    assert s["n"] == 4 and s["mean"] == 2.5
    assert s["ci95_low"] == pytest.approx(2.5 - half, rel=1e-12)
    assert s["ci95_high"] == pytest.approx(2.5 + half, rel=1e-12)
    one = sightline.summarize([7.0])
    assert one == {"mean": 7.0, "ci95_low": None, "ci95_high": None, "n": 1}


def test_reduce_uavs_reduces_as_a_pooled_block():
    uavs = [{"name": "main", "path_length_m": 10.0}, {"name": "aux1", "path_length_m": 2.0},
            {"name": "aux2", "path_length_m": 4.0}]
    assert sightline.reduce_uavs(uavs, "path_length_m") == 3.0  # aux, mean: the main UAV left out
    assert sightline.reduce_uavs(uavs, "path_length_m", "all", "max") == 10.0
    assert sightline.reduce_uavs(uavs, "path_length_m", "aux", "sum") == 6.0
    assert sightline.reduce_uavs(uavs, "path_length_m", "main", "min") == 10.0
    with pytest.raises(sightline.InputError, match="reduce: expected mean, sum, min or max"):
        sightline.reduce_uavs(uavs, "path_length_m", "aux", "median")
    with pytest.raises(sightline.InputError, match="no UAV of the run has distance_error_mean_m"):
        sightline.reduce_uavs(uavs, "distance_error_mean_m")
