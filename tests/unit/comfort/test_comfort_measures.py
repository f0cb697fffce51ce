"""MTVV, VDV, crest factor, classes, colour, health zone, combined value."""

from __future__ import annotations

import numpy as np
import pytest

import escooter_rs as es


def test_steady_sine_measures_follow_closed_forms() -> None:
    # A weighted sine of amplitude B over T: a_w = B/√2, MTVV = B/√2,
    # VDV = B·(3T/8)^¼, crest = √2. Weighted amplitude B = A·|W(f)|.
    fs, f, amp, T = 1000.0, 6.3, 1.5, 60.0
    t = np.arange(int(T * fs)) / fs
    r = es.comfort(amp * np.sin(2 * np.pi * f * t), fs, "Wk")
    b = amp * float(es.weighting_magnitude([f], "Wk")[0])
    assert r.a_w_ms2 == pytest.approx(b / np.sqrt(2), rel=0.01)
    assert r.mtvv_ms2 == pytest.approx(b / np.sqrt(2), rel=0.06)  # start transient overshoot
    assert r.vdv_ms175 == pytest.approx(b * (3 * T / 8) ** 0.25, rel=0.01)
    assert r.crest_factor == pytest.approx(np.sqrt(2), rel=0.1)
    assert not r.additional_measures_required


def test_isolated_shock_raises_crest_factor_above_9_and_flags_it() -> None:
    fs = 1000.0
    rng = np.random.default_rng(7)
    a = 0.05 * rng.normal(size=int(60 * fs))
    a[30_000:30_010] += 40.0  # a 10 ms, 40 m/s² bump (a kerb hit)
    r = es.comfort(a, fs, "Wk")
    assert r.crest_factor > 9
    assert r.additional_measures_required
    assert r.mtvv_ratio > 1.5


def test_mtvv_of_a_burst_is_its_one_second_rms() -> None:
    # A 1 s, 8 Hz burst in silence: the running RMS peaks near the burst's RMS.
    fs = 1000.0
    a = np.zeros(int(20 * fs))
    t = np.arange(int(fs)) / fs
    a[5000:6000] = np.sin(2 * np.pi * 8 * t)
    r = es.comfort(a, fs, "Wk")
    expected = float(es.weighting_magnitude([8.0], "Wk")[0]) / np.sqrt(2)
    assert r.mtvv_ms2 == pytest.approx(expected, rel=0.08)
    assert r.mtvv_ms2 > 3 * r.a_w_ms2


@pytest.mark.parametrize(
    "a_w, classes",
    [
        (0.2, ("not uncomfortable",)),
        (0.315, ("slightly uncomfortable",)),
        (0.55, ("slightly uncomfortable", "fairly uncomfortable")),
        (0.9, ("fairly uncomfortable", "uncomfortable")),
        (1.3, ("uncomfortable", "very uncomfortable")),
        (2.1, ("very uncomfortable", "extremely uncomfortable")),
        (3.26, ("extremely uncomfortable",)),
    ],
)
def test_comfort_classes_overlap_as_in_table_3(a_w: float, classes: tuple[str, ...]) -> None:
    assert es.comfort_classes(a_w) == classes


@pytest.mark.parametrize(
    "a_w, colour",
    [
        (0.1, "green"),
        (0.629, "green"),
        (0.63, "orange"),
        (1.25, "orange"),
        (1.4, "orange"),
        (1.6, "orange"),
        (1.61, "red"),
    ],
)
def test_table_12_colour_with_the_gap_orange(a_w: float, colour: str) -> None:
    assert es.comfort_colour(a_w) == colour


def test_health_zone_scales_as_root_time() -> None:
    lo8, hi8 = es.health_zone_bounds(8 * 3600)
    assert (lo8, hi8) == pytest.approx((0.43, 0.87))
    lo2, hi2 = es.health_zone_bounds(2 * 3600)
    assert lo2 == pytest.approx(2 * lo8) and hi2 == pytest.approx(2 * hi8)
    assert es.health_zone(0.3, 8 * 3600) == "below"
    assert es.health_zone(0.6, 8 * 3600) == "inside"
    assert es.health_zone(1.2, 8 * 3600) == "above"
    fs = 1000.0
    t = np.arange(int(20 * fs)) / fs
    r = es.comfort(np.sin(2 * np.pi * 6.3 * t), fs, exposure_s=4 * 3600)
    assert r.health_zone == "inside"
    with pytest.raises(es.ParameterError):
        es.health_zone(0.5, 60)


def test_combined_value_with_seated_health_k_factors() -> None:
    assert es.combined_value([0.3, 0.4, 1.0], [1.4, 1.4, 1.0]) == pytest.approx(np.sqrt(0.42**2 + 0.56**2 + 1.0))
    assert es.combined_value([0.3, 0.4, 1.2]) == pytest.approx(1.3, rel=1e-12)
    with pytest.raises(es.ParameterError):
        es.combined_value([0.3, 0.4], [1.0, 1.0, 1.0])
    with pytest.raises(es.ParameterError):
        es.combined_value([np.nan], [1.0])


def test_result_is_frozen_and_serialisable() -> None:
    import dataclasses
    import json

    r = es.comfort(np.ones(500), 500.0)
    with pytest.raises(dataclasses.FrozenInstanceError):
        r.a_w_ms2 = 0.0  # type: ignore[misc]
    json.dumps(r.to_dict())
    json.dumps(es.comfort(np.ones((2, 500)), 500.0).to_dict())
