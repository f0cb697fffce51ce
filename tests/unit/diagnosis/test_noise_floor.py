"""The noise floor reads the measurement noise, not physics that acts all the time (refit.noise_floor)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from escooter_rs.diagnosis.case import Run
from escooter_rs.diagnosis.refit import noise_floor

FS_HZ = 500.0
SIGMA = 0.05


def _run(y: np.ndarray) -> Run:
    return Run("run1", Path("run1.csv"), None, 18.0, FS_HZ, None, {"deck_az": y})


def _recording(vibration_ms2: float, seed: int) -> np.ndarray:
    """4 s: white noise of SIGMA, a wheel-rate vibration through all of it, two decaying impacts."""
    rng = np.random.default_rng(seed)
    t = np.arange(int(4 * FS_HZ)) / FS_HZ
    y = vibration_ms2 * np.sin(2 * np.pi * 7.1 * t) + 0.4 * vibration_ms2 * np.sin(2 * np.pi * 14.2 * t + 1.0)
    for t0 in (1.0, 2.5):
        s = np.clip(t - t0, 0.0, None)
        y += np.where(t > t0, 8.0 * np.exp(-s / 0.08) * np.sin(2 * np.pi * 18.0 * s), 0.0)
    return y + rng.normal(0.0, SIGMA, t.size)


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_white_noise_alone_reads_its_sigma(seed: int) -> None:
    y = _recording(0.0, seed)
    floor = noise_floor([_run(y)])["run1"]["deck_az"] * float(np.sqrt(np.mean(y**2)))
    # The quietest of some 200 stretches of 50 samples reads about 0.7 sigma, by either reading.
    assert 0.6 * SIGMA < floor < 0.85 * SIGMA


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_a_vibration_through_the_whole_run_is_not_read_as_noise(seed: int) -> None:
    """A 0.4 m/s^2 vibration at a wheel's revolution rate and twice it, on every sample: the floor stays at the
    noise (a quietest-stretch reading alone gives three times it)."""
    y = _recording(0.4, seed)
    floor = noise_floor([_run(y)])["run1"]["deck_az"] * float(np.sqrt(np.mean(y**2)))
    assert 0.6 * SIGMA < floor < 0.9 * SIGMA
