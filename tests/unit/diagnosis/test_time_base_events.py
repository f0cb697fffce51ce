"""A run's time base where its road events lie far apart. One speed grid step shifts an event T seconds after
the first by (step) x T: on two blocks 2.5 s apart the first grid's 0.7 % step is 17 ms, several periods of
the impact's ringing, and the fit that followed kept the second block a period off. The recording here is the
model's own simulation at a known time base off every grid point, so the search must find that time base."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import escooter_rs as es
from escooter_rs.diagnosis.align import Alignment, Variant, coarse_align_many, event_span_s, simulate_run
from escooter_rs.diagnosis.case import Run
from escooter_rs.diagnosis.rules import DEFAULT_RULES
from reference.truth_sim import nominal_baseline

NOMINAL_KMH = 18.0


def _run(blocks_at_s: list[float], speed_mps: float, tau_s: float, duration_s: float) -> tuple[Run, Variant]:
    """A run over blocks the front contact meets ``blocks_at_s`` after the start; its recording the baseline
    model's own simulation at (``speed_mps``, ``tau_s``)."""
    x0, height, length, chamfer = 12.0, 0.010, 0.020, 0.0005
    starts = [x0 + speed_mps * t + 0.000371 for t in blocks_at_s]
    corners = [np.array([s, s + chamfer, s + length - chamfer, s + length]) for s in starts]
    x = np.unique(np.concatenate([np.arange(x0 - 3.0, x0 + speed_mps * duration_s * 1.1 + 3.0, 0.002), *corners]))
    h = sum(np.interp(x, c, [0.0, height, height, 0.0], left=0.0, right=0.0) for c in corners)
    variant = Variant(es.ScooterModel.from_case_baseline(nominal_baseline(75.0)))
    road = es.Profile(x, h)
    blank = Run("r", Path("r.csv"), road, NOMINAL_KMH, 500.0, x0, {"deck_az": np.zeros(int(duration_s * 500))})
    rec = simulate_run(variant, blank, Alignment(speed_mps, tau_s))
    return Run("r", Path("r.csv"), road, NOMINAL_KMH, 500.0, x0, rec), variant


def test_two_blocks_far_apart_get_their_speed() -> None:
    v_true, tau_true = NOMINAL_KMH / 3.6 * 1.0123, 0.0134
    run, variant = _run([0.7, 3.2], v_true, tau_true, 5.0)
    assert event_span_s(run, v_true) == pytest.approx(2.5, abs=0.02)
    (al,) = coarse_align_many([(variant, run, {c: 0.0 for c in run.channels}, None)])
    # Within the rule's shift of the last event against the first, and the offset with it.
    assert abs(al.speed_mps / v_true - 1.0) * 2.5 < DEFAULT_RULES.align_event_shift_s
    assert al.tau_s == pytest.approx(tau_true, abs=0.001)


def test_one_block_keeps_the_grid_search() -> None:
    """A run over one block (events within ~0.1 s) is not refined: its speed is a point of the first grid."""
    v_true = NOMINAL_KMH / 3.6 * 1.0123
    run, variant = _run([0.7], v_true, 0.0134, 2.0)
    (al,) = coarse_align_many([(variant, run, {c: 0.0 for c in run.channels}, None)])
    r = DEFAULT_RULES
    grid = NOMINAL_KMH / 3.6 * np.linspace(1 - r.coarse_speed_span, 1 + r.coarse_speed_span, r.coarse_speed_count)
    assert np.min(np.abs(grid - al.speed_mps)) < 1e-12


def test_a_continuous_rough_stretch_is_one_event() -> None:
    """Steps of a rough road follow each other with no level gap: one event, so no refinement; two such
    stretches with level road between them are two."""
    rng = np.random.default_rng(3)
    v = NOMINAL_KMH / 3.6
    x = np.arange(9.0, 12.0 + v * 5.5, 0.002)
    rough = (x > 12.0 + v * 0.5) & (x < 12.0 + v * 1.5)
    h = np.where(rough, rng.normal(0.0, 0.002, x.size), 0.0)
    run = Run("r", Path("r.csv"), es.Profile(x, h), NOMINAL_KMH, 500.0, 12.0, {"deck_az": np.zeros(2500)})
    assert event_span_s(run, v) == 0.0
    again = (x > 12.0 + v * 3.0) & (x < 12.0 + v * 3.5)
    h2 = np.where(rough | again, rng.normal(0.0, 0.002, x.size), 0.0)
    run2 = Run("r", Path("r.csv"), es.Profile(x, h2), NOMINAL_KMH, 500.0, 12.0, {"deck_az": np.zeros(2500)})
    assert event_span_s(run2, v) == pytest.approx(2.5, abs=0.01)
