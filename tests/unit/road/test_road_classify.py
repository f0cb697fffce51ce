"""ISO 8608 classification with fitted Gd(n0) and waviness, and the IRI."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import escooter_rs as es
from escooter_rs.cli.main import main
from escooter_rs.road.analysis import GOLDEN_CAR, IRI_BASE_M, IRI_SPEED_MPS, classify_profile, iri

pytest.importorskip("scipy")


def _golden_car_relative_gain(wavelength_m: float) -> float:
    """|Z_s − Z_u| / |Y| of the Golden Car at 80 km/h, from its two equations of motion (complex arithmetic)."""
    k1, k2, c, mu = GOLDEN_CAR["k1"], GOLDEN_CAR["k2"], GOLDEN_CAR["c"], GOLDEN_CAR["mu"]
    w = 2 * np.pi * IRI_SPEED_MPS / wavelength_m
    s = 1j * w
    # s² z_s + c s (z_s − z_u) + k2 (z_s − z_u) = 0;  mu s² z_u − c s (z_s − z_u) − k2 (z_s − z_u) + k1 (z_u − y) = 0
    m = np.array([[s**2 + c * s + k2, -(c * s + k2)], [-(c * s + k2), mu * s**2 + c * s + k2 + k1]])
    zs, zu = np.linalg.solve(m, np.array([0.0, k1]))
    return float(abs(zs - zu))


@pytest.mark.parametrize("wavelength_m", [0.8, 1.5, 2.4, 5.0, 15.0, 30.0])
def test_iri_of_a_sine_equals_the_golden_car_steady_state(wavelength_m: float) -> None:
    # A sine of amplitude A: mean |ż_s − ż_u| / v = (2/π) ω |H_rel| A sinc(0.25/λ) / v (the 250 mm average).
    x = np.arange(0, 2000.0, 0.05)
    a = 0.002
    h = a * np.sin(2 * np.pi * x / wavelength_m)
    w = 2 * np.pi * IRI_SPEED_MPS / wavelength_m
    expect = (
        2
        / np.pi
        * w
        * _golden_car_relative_gain(wavelength_m)
        * a
        * np.sinc(IRI_BASE_M / wavelength_m)
        / IRI_SPEED_MPS
        * 1000
    )
    assert iri(x, h) == pytest.approx(expect, rel=0.015)


def test_iri_invariants() -> None:
    x = np.arange(0, 200.0, 0.1)
    assert iri(x, np.zeros_like(x)) == pytest.approx(0.0, abs=1e-12)
    # A constant grade: the initialisation takes its slope, nothing moves relative to it.
    assert iri(x, 0.03 * x) == pytest.approx(0.0, abs=1e-9)
    h = np.random.default_rng(0).normal(0, 0.003, x.size)
    assert iri(x, 2 * h) == pytest.approx(2 * iri(x, h), rel=1e-9)
    # Golden-car peak response near 2.4 m and 15 m is well known: 2.4 m responds more than 0.8 m or 30 m.
    r = {lam: iri(x, 0.001 * np.sin(2 * np.pi * x / lam)) for lam in (0.8, 2.4, 30.0)}
    assert r[2.4] > r[0.8] and r[2.4] > r[30.0]
    with pytest.raises(es.ParameterError):
        iri(np.arange(0, 10, 0.1), np.zeros(100))


@pytest.mark.parametrize("waviness", [1.5, 2.5, 3.0])
def test_fitted_gd_and_waviness_recover_the_generator(waviness: float) -> None:
    road = es.Iso8608Road(gd_n0_m3=100e-6, waviness=waviness)
    fits = [classify_profile(*road.sample(1000.0, 0.05, seed=s)) for s in range(4)]
    w = np.mean([f.waviness_fit for f in fits])
    gd = np.mean([f.gd_n0_fit_m3 for f in fits])
    assert w == pytest.approx(waviness, abs=0.06)
    assert gd == pytest.approx(100e-6, rel=0.15)


def test_class_of_generated_roads_and_the_cli(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    x, h = es.Iso8608Road("D").sample(500.0, 0.02, seed=3)
    c = classify_profile(x, h)
    assert c.road_class == "D" and c.iri_m_per_km is not None and c.iri_m_per_km > 0
    p = tmp_path / "d.csv"
    np.savetxt(p, np.column_stack([x, h]), delimiter=",", header="x_m,h_m", comments="")
    assert main(["road", "--classify", str(p), "--json", str(tmp_path / "c.json")]) == 0
    import json

    doc = json.loads((tmp_path / "c.json").read_text())
    assert doc["iso8608_class"] == "D" and doc["iri_m_per_km"] == pytest.approx(c.iri_m_per_km)
    assert "IRI" in capsys.readouterr().out
