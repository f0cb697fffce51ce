"""Tire enveloping of the seed 000 obstacles: trends of seed 000 §2.1–2.3, the measured-envelope
interpolation (scipy's PCHIP as oracle) and use of the effective road in a simulation."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.interpolate import PchipInterpolator

import escooter_rs as es

X_M = np.arange(-0.12, 0.22, 0.0005)


def eff(obstacle, deck_kg, bar):
    return es.envelope(obstacle, X_M, deck_load_kg=deck_kg, pressure_bar=bar).h_m


def engagement_x(h, frac=0.01):
    return X_M[np.argmax(h > frac * h.max())]


@pytest.mark.parametrize("bar", [1.5, 2.0, 2.5])
def test_heavier_load_engages_a_earlier_and_the_final_rise_is_the_step(bar):
    step = es.Obstacle("step", {"start_x_m": 0.0, "height_m": 0.010, "chamfer_m": 0.0005})  # A's up-step phase
    light, heavy = eff(step, 50, bar), eff(step, 90, bar)
    assert engagement_x(heavy) < engagement_x(light) - 1e-3
    for h in (light, heavy):
        assert h[-1] == pytest.approx(0.010, abs=1e-7)
        assert np.all(np.diff(h) >= -1e-9)  # a monotone rise over an up-step


def test_final_rise_on_a_is_its_height_at_every_load_and_pressure():
    a = es.obstacle("A", 0.0)
    tops = []
    for deck in (50, 70, 90):
        for bar in (1.5, 2.0, 2.5):
            d0, half = es.envelope_footprint(deck_load_kg=deck, pressure_bar=bar)
            h = eff(a, deck, bar)
            tops.append(h.max())
            # Geometric footprint from δ0 of the Table 2 law: a = sqrt(2 R δ0 − δ0²).
            assert half == pytest.approx(np.sqrt(2 * 0.1 * d0 - d0**2), rel=1e-12)
    # The 80 mm block is about as long as the footprint: its top still lifts the hub to >= 97 %.
    assert min(tops) > 0.0097 and max(tops) <= 0.010 + 1e-9


@pytest.mark.parametrize("name", ["B", "C"])
def test_mid_obstacle_height_drops_with_load_and_with_lower_pressure(name):
    o = es.obstacle(name, 0.0)
    mid = o.params["length_m"] / 2
    at = lambda deck, bar: float(es.envelope(o, [mid - 1e-4, mid], deck_load_kg=deck, pressure_bar=bar).h_m[1])  # noqa: E731
    for bar in (1.5, 2.0, 2.5):
        assert at(90, bar) < at(70, bar) < at(50, bar)
    for deck in (50, 90):
        assert at(deck, 1.5) < at(deck, 2.0) < at(deck, 2.5)
    assert at(50, 2.5) < o.params["height_m"]  # shorter than the footprint: never the full height


def test_flat_road_and_a_long_plateau_are_left_unchanged():
    assert np.allclose(es.envelope(es.Road(), X_M, load_n=300.0, pressure_bar=2.0).h_m, 0.0, atol=1e-12)
    plateau = es.Obstacle("block", {"start_x_m": -1.0, "length_m": 3.0, "height_m": 0.02, "chamfer_m": 0.0})
    assert np.allclose(es.envelope(plateau, X_M, load_n=300.0, pressure_bar=2.0).h_m, 0.02, atol=1e-9)


def test_bench_load_puts_about_half_the_deck_load_on_the_rear_wheel():
    slope = (es.bench_wheel_load_n(90) - es.bench_wheel_load_n(50)) / 40
    assert slope == pytest.approx(9.81 * 0.399 / 0.79, rel=1e-9)  # g of units.rs; lever arms of seed 001 Table 6


def test_measured_envelope_is_pchip_as_scipy():
    px = np.array([-0.04, -0.02, -0.01, 0.0, 0.01, 0.02, 0.04, 0.06])
    py = np.array([0.0, 0.0005, 0.002, 0.005, 0.006, 0.004, 0.001, 0.0])
    x = np.linspace(-0.05, 0.07, 500)
    prof = es.measured_envelope(px, py, x)
    ref = PchipInterpolator(px, py)(np.clip(x, px[0], px[-1]))
    assert np.allclose(prof.h_m, ref, atol=1e-15, rtol=1e-12)


def test_measured_envelope_rejects_bad_points():
    with pytest.raises(es.ParameterError) as e:
        es.measured_envelope([0.0, 0.01, 0.01], [0.0, 1.0, 2.0])
    assert e.value.parameter == "envelope.x_m[2]"
    with pytest.raises(es.ParameterError) as e:
        es.measured_envelope([0.0, 0.01, 0.02], [0.0, np.nan, 2.0])
    assert e.value.parameter == "envelope.h_m[1]"


def test_effective_road_drives_a_simulation():
    model = es.preset("seed000", pressure_bar=2.0)
    block = es.obstacle("B", 2.0)
    x = np.arange(-2.0, 8.0, 0.0005)
    effective = es.envelope(block, x, deck_load_kg=70, pressure_bar=2.0)
    raw = es.simulate(model, block, speed_kmh=19, duration_s=0.6)
    filtered = es.simulate(model, effective, speed_kmh=19, duration_s=0.6)
    # Enveloping softens the hit: the peak hub acceleration is lower.
    assert np.abs(filtered["front_hub_az"]).max() < np.abs(raw["front_hub_az"]).max()
