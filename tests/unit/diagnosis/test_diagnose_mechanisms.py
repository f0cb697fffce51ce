"""The diagnosis's mechanisms one by one, against oracles that do not run the whole pipeline:
the sensor's power-ratio estimate, the time-local test's split, the report's physical units."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest
from scipy.signal import butter, lfilter

import escooter_rs as es
from escooter_rs.diagnosis.align import Alignment
from escooter_rs.diagnosis.case import Run
from escooter_rs.diagnosis.effects import _lowpass_starts, sensor_gain_estimate
from escooter_rs.diagnosis.params import apply_baseline, baseline_params, physical, physical_value
from escooter_rs.diagnosis.rules import DEFAULT_RULES
from escooter_rs.diagnosis.timelocal import split_parts
from reference.truth_sim import biodynamic_block, block_road, iso8608_road, nominal_baseline


class _R:
    def __init__(self, rid: str, channels: dict, fs: float) -> None:
        self.id, self.channels, self.sample_rate_hz = rid, channels, fs


@pytest.mark.parametrize(("fs", "cutoff"), [(200.0, 45.0), (500.0, 60.0), (500.0, 120.0)])
def test_sensor_power_ratio_finds_a_known_lowpass(fs: float, cutoff: float) -> None:
    """Model = broadband impact responses; recording = the same through a 2nd-order Butterworth + noise.
    The ratio must follow |H|^2 and the starts must hold a cut-off within 15 % of the filter's."""
    rng = np.random.default_rng(3)
    b, a = butter(2, cutoff / (0.5 * fs))
    runs, sims = [], {}
    for i in range(2):
        n = int(2.0 * fs)
        x = np.zeros(n)
        for k in rng.integers(int(0.3 * fs), n - 10, 6):
            x[k] += rng.normal(0, 30.0)
        sim = {c: lfilter([1.0], [1.0, -1.6, 0.7], x * (j + 1)) for j, c in enumerate(("front_hub_az", "deck_az"))}
        rec = {c: lfilter(b, a, y) + rng.normal(0, 0.02, n) for c, y in sim.items()}
        runs.append(_R(f"run{i}", rec, fs))
        sims[f"run{i}"] = sim
    f, g2 = sensor_gain_estimate(runs, sims, {})
    w = np.exp(-2j * np.pi * f / fs)
    h2 = np.abs((b[0] + b[1] * w + b[2] * w * w) / (a[0] + a[1] * w + a[2] * w * w)) ** 2
    band = f < 0.8 * min(cutoff * 2, 0.45 * fs)
    assert np.max(np.abs(np.log(g2[band] / h2[band]))) < 0.35, list(zip(f[band], g2[band], h2[band]))
    starts = _lowpass_starts(runs, sims, {})
    assert min(abs(s["cutoff_hz"] / cutoff - 1) for s in starts) < 0.15, starts


def test_sensor_power_ratio_flat_for_ideal_sensors() -> None:
    rng = np.random.default_rng(4)
    fs, n = 500.0, 1000
    x = np.zeros(n)
    x[[300, 520]] = 40.0
    sim = {"deck_az": lfilter([1.0], [1.0, -1.6, 0.7], x)}
    rec = {"deck_az": sim["deck_az"] + rng.normal(0, 0.02, n)}
    f, g2 = sensor_gain_estimate([_R("r", rec, fs)], {"r": sim}, {})
    assert np.all(np.abs(np.log(g2)) < 0.25), g2


def _run(x: np.ndarray, h: np.ndarray, speed: float, dur: float, x0: float) -> Run:
    fs = 500.0
    n = int(dur * fs)
    return Run("r", Path("r.csv"), es.Profile(x, h), speed * 3.6, fs, x0, {"deck_az": np.zeros(n)})


def test_split_needs_excitation_on_both_sides() -> None:
    v, x0, wb = 5.0, 10.0, 0.79
    # One obstacle: the front and rear impacts 0.16 s apart cannot be split into parts excited alike.
    x, h = block_road(5.0, x0 + 2.0, 60.0, 0.010, 0.080)
    assert split_parts(_run(x, h, v, 4.0, x0), Alignment(v, 0.0), wb, DEFAULT_RULES) is None
    # Two obstacles 2.5 s apart: split in the quiet gap between them, each part holding one.
    x1, h1 = block_road(5.0, x0 + v * 0.7, 60.0, 0.010, 0.080)
    x2, h2 = block_road(5.0, x0 + v * 3.2, 60.0, 0.004, 0.040)
    xx = np.unique(np.concatenate([x1, x2]))
    hh = np.interp(xx, x1, h1) + np.interp(xx, x2, h2)
    parts = split_parts(_run(xx, hh, v, 5.0, x0), Alignment(v, 0.0), wb, DEFAULT_RULES)
    assert parts is not None
    t = np.arange(2500) / 500.0
    t_split = t[parts["after"]][0]
    assert 0.7 + wb / v + 0.3 < t_split < 3.2 - 0.3, t_split
    # A random road: the first and last 40 % of its excitation, a gap between them.
    xr, hr = iso8608_road(np.random.default_rng(1), 5.0, 60.0, 64e-6, flat_m=1.0, ramp_m=1.0)
    parts = split_parts(_run(xr, hr, v, 5.0, 5.0 + wb + 2.5), Alignment(v, 0.0), wb, DEFAULT_RULES)
    assert parts is not None
    end_before, start_after = t[parts["before"]][-1], t[parts["after"]][0]
    assert 1.5 < end_before < 2.5 < start_after - 0.3 < 3.5, (end_before, start_after)


@pytest.mark.parametrize("rider", ["rigid", "biodynamic"])
def test_physical_units_are_what_the_fit_simulates(rider: str) -> None:
    """The report's physical values of the factors equal the model the fit builds (apply_baseline)."""
    b = nominal_baseline(78.0)
    if rider == "biodynamic":
        b["rider_model"] = "biodynamic"
        b["rider"] = {"mass_kg": 78.0, "attach_x_m": 0.0, **biodynamic_block(78.0)}
    model = es.ScooterModel.from_case_baseline(b)
    p = {q.name: 1.0 + 0.01 * (i + 1) * (-1) ** i for i, q in enumerate(baseline_params(model))}
    m = apply_baseline(model, p)
    got = {n: physical_value(model, n, p) for n in p}
    assert math.isclose(got["tire_front_k"], m.tire_front.k_n_per_m) and math.isclose(
        got["tire_rear_c"], m.tire_rear.c_ns_per_m
    )
    assert math.isclose(got["rider_mass"], m.rider.mass_kg)
    if rider == "rigid":
        assert math.isclose(got["pitch_inertia"], m.rider.iyy_cog_kgm2)
    else:
        assert math.isclose(got["pitch_inertia"], m.frame.iyy_cog_kgm2)
        assert math.isclose(got["rider_k"], m.rider.k_a_n_per_m)
    assert physical(model, "tire_front_k")[1] == "kN/m" and physical(model, "rider_mass")[1] == "kg"
    assert dataclasses.is_dataclass(m)
