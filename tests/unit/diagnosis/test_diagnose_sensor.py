"""The sensor_lowpass effect: its -3 dB parameterisation and, against the independent truth
simulator's first-order analog sensor, the core's filter ahead of the integrate-and-dump."""

from __future__ import annotations

import dataclasses
import json
import math
from pathlib import Path

import numpy as np
import pytest
from scipy.signal import freqs

import escooter_rs as es
from escooter_rs.diagnosis.align import Alignment, Variant, patch_road, simulate_run
from escooter_rs.diagnosis.case import Run
from escooter_rs.diagnosis.effects import LIBRARY, lowpass_natural_hz
from reference.truth_sim import Truth, block_road, nominal_baseline, simulate_truth

SENSOR = next(e for e in LIBRARY if e.name == "sensor_lowpass")


@pytest.mark.parametrize("zeta", [0.3, 0.71, 1.0, 2.5, 4.0])
def test_cutoff_is_the_minus_3_db_point(zeta: float) -> None:
    cutoff = 85.0
    w = 2 * math.pi * lowpass_natural_hz(cutoff, zeta)
    _, h = freqs([w * w], [1.0, 2 * zeta * w, w * w], worN=[2 * math.pi * cutoff])
    assert abs(abs(h[0]) - 1 / math.sqrt(2)) < 1e-9


def _nrmse(a: dict, b: dict) -> float:
    return float(np.sqrt(np.mean([np.mean((a[c] - b[c]) ** 2) / np.mean(a[c] ** 2) for c in a])))


@pytest.mark.parametrize(
    ("cutoff_hz", "obstacle"), [(40.0, (0.010, 0.080)), (105.0, (0.010, 0.020)), (133.0, (0.004, 0.040))]
)
def test_core_sensor_matches_truth_first_order_pole(cutoff_hz: float, obstacle: tuple[float, float]) -> None:
    """Truth: a first-order pole on the acceleration before the dump. The effect at the same -3 dB
    point with zeta = 4 (nearly first-order) must be close to it, and far closer than an ideal sensor.

    The nominal tyres are unilateral and the wheels leave the road at these drops, so the comparison is of
    the sensors with the rest alike: both simulate the road the diagnosis simulates (``patch_road``: the
    recorded nodes, padded), and the core runs at a quarter of the
    diagnosis' step (at its own step the lift-off kinks leave 0.01-0.03, what the measured numerics floor
    reports). So set, the effect is 0.004-0.008 from the truth."""
    b = nominal_baseline(75.0)
    x, h = block_road(10.0, 15.0, 30.0, *obstacle)
    v, tau = 5.5, 0.02
    road = patch_road(Run("r", Path("r.csv"), es.Profile(x, h), v * 3.6, 500.0, 12.0, {}), 0.0)
    rec = simulate_truth(
        Truth(json.loads(json.dumps(b)), {"sensor_lowpass": {"cutoff_hz": cutoff_hz}}),
        np.asarray(road.x_m),
        np.asarray(road.h_m),
        front_start_x_m=12.0,
        speed_mps=v,
        tau_s=tau,
        fs=500.0,
        n=900,
    )
    run = Run("r", Path("r.csv"), es.Profile(x, h), v * 3.6, 500.0, 12.0, rec)
    model = es.ScooterModel.from_case_baseline(b)
    # The recording lags by the pole's group delay 1 / wc; the effect advances by its own, so the
    # time base it is given is the one a fit without the sensor would find: tau - 1 / wc.
    al = Alignment(v, tau - 1 / (2 * math.pi * cutoff_hz))
    effect = dataclasses.replace(SENSOR.extend(model, {"cutoff_hz": cutoff_hz, "lowpass_zeta": 4.0}), step_divisor=4)
    with_sensor = _nrmse(rec, simulate_run(effect, run, al))
    ideal = _nrmse(rec, simulate_run(Variant(model, step_divisor=4), run, Alignment(v, tau)))
    ideal_shifted = _nrmse(rec, simulate_run(Variant(model, step_divisor=4), run, al))
    assert with_sensor < 0.02, with_sensor
    assert with_sensor < 0.5 * min(ideal, ideal_shifted), (with_sensor, ideal, ideal_shifted)
