"""The road the diagnosis simulates: the recorded nodes kept where they are, and a contact patch's box average
computed exactly. Resampling a road on a grid moves every obstacle edge by up to half a grid cell, each edge
by its own amount: a timing error no time base can take out (3-6 % NRMSE on a lift-off's ringing from a
0.5 mm grid), which a diagnosis then explains with physics that is not there."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import escooter_rs as es
from escooter_rs.diagnosis.align import box_average, patch_road
from escooter_rs.diagnosis.case import Run
from reference.truth_sim import block_road


def _sliding_mean(x: np.ndarray, h: np.ndarray, at: np.ndarray, length_m: float) -> np.ndarray:
    """The box average by brute force: the road sampled every 0.1 um over each box (level beyond its ends)."""
    u = np.linspace(-0.5, 0.5, 10001) * length_m
    return np.array([np.mean(np.interp(a + u, x, h)) for a in at])


@pytest.mark.parametrize("length_m", [0.001, 0.0186, 0.06])
def test_box_average_is_the_exact_sliding_mean(length_m: float) -> None:
    rng = np.random.default_rng(7)
    x, h = block_road(0.0, 1.00037, 2.0, 0.010, 0.080, chamfer=0.0002)
    # A rough stretch after the block: nodes every 1-3 mm at random heights.
    xr = 1.3 + np.cumsum(rng.uniform(0.001, 0.003, 60))
    x = np.concatenate([x[x < 1.3], xr, x[x > xr[-1]]])
    h = np.concatenate([h[: np.sum(x < 1.3)], rng.normal(0, 0.002, 60), np.zeros(np.sum(x > xr[-1]))])
    nodes, avg = box_average(x, h, length_m)
    at = np.concatenate([np.linspace(0.95, 1.15, 701), np.linspace(1.28, 1.5, 301), [x[0], x[-1]]])
    ref = _sliding_mean(x, h, at, length_m)
    assert np.max(np.abs(np.interp(at, nodes, avg) - ref)) < 1e-6
    # Each edge's start and end (a node +- half the box) is a node of the average.
    for edge in (1.00037, 1.00037 + 0.080):
        assert np.min(np.abs(nodes - (edge + 0.5 * length_m))) < 1e-9
        assert np.min(np.abs(nodes - (edge - 0.5 * length_m))) < 1e-9


def test_unpatched_road_keeps_the_recorded_nodes() -> None:
    x, h = block_road(10.0, 15.00037, 30.0, 0.010, 0.080)
    run = Run("r", Path("r.csv"), es.Profile(x, h), 18.0, 500.0, 12.0, {})
    road = patch_road(run, 0.0)
    assert np.array_equal(np.asarray(road.x_m)[1:-1], x) and np.array_equal(np.asarray(road.h_m)[1:-1], h)
    # Level ground beyond both ends, for trial time bases far off.
    assert road.x_m[0] < x[0] - 1.0 and road.x_m[-1] > x[-1] + 1.0
    assert road.h_m[0] == h[0] and road.h_m[-1] == h[-1]
