"""Tyre enveloping on any road: the spectrum the model predicts, invariants, and
simulate / Monte Carlo using it (never silently ignored)."""

from __future__ import annotations

import logging

import numpy as np
import pytest

import escooter_rs as es
from escooter_rs.cli.main import main
from escooter_rs.road import Enveloping, Profile, enveloped_road, welch_psd

MODEL = es.preset("cano2024")
R = 0.1


def _half_length_m(wheel: int) -> float:
    """Footprint half-length a = sqrt(2 R δ0 − δ0²) from the model's static deflection."""
    d0 = MODEL.info().static_deflection_m[wheel]
    return float(np.sqrt(2 * R * d0 - d0**2))


@pytest.mark.parametrize("wavelength_m", [1.0, 0.4, 0.2, 0.12])
def test_small_sine_is_averaged_over_the_footprint(wavelength_m: float) -> None:
    # Linearised filter: for small ground waves the contact set stays the flat footprint, and
    # A(b) = W/k' makes h_eff the plain mean of the ground over it: |H| = sinc(2a/λ).
    x = np.arange(-1.0, 4.0, 0.0005)
    amp = 2e-5
    road = Profile(x, amp * np.sin(2 * np.pi * x / wavelength_m))
    env = enveloped_road(MODEL, road, 0.0, 3.0, Enveloping(tread_step_m=2.5e-4, hub_every=2))
    for k, wheel in enumerate(("front", "rear")):
        p = env[wheel]
        sel = (p.x_m > 0.5) & (p.x_m < 2.5)
        ref = np.sin(2 * np.pi * p.x_m[sel] / wavelength_m)
        gain = float(np.dot(p.h_m[sel], ref) / np.dot(ref, ref)) / amp
        assert gain == pytest.approx(np.sinc(2 * _half_length_m(k) / wavelength_m), abs=0.01), wheel


def test_random_road_spectrum_falls_below_the_patch_wavelength() -> None:
    road = es.Iso8608Road("C", omega_max_rad_per_m=60 * np.pi).to_road(seed=2)
    env = enveloped_road(MODEL, road, 0.0, 60.0)
    p = env["rear"]
    g = road.height_m(p.x_m)
    dx = p.x_m[1] - p.x_m[0]
    n, G = welch_psd(g, dx, segment_m=5.0)
    _, E = welch_psd(p.h_m, dx, segment_m=5.0)
    a = _half_length_m(1)
    ratio = E / np.where(G > 0, G, np.nan)
    # Long waves pass; below the first zero the ratio follows sinc² (within the estimate's scatter
    # and the filter's nonlinearity); wavelengths shorter than the patch are removed.
    long = (n > 0.5) & (n < 2.0)
    assert np.nanmean(ratio[long]) == pytest.approx(1.0, abs=0.05)
    mid = (n > 0.2 / (2 * a)) & (n < 0.5 / (2 * a))
    assert np.nanmean(ratio[mid]) == pytest.approx(np.mean(np.sinc(2 * a * n[mid]) ** 2), rel=0.2)
    short = (n > 1.0 / (2 * a)) & (n < 28.0)
    assert np.nanmax(ratio[short]) < 0.1


def test_long_step_final_rise_and_flat_invariance() -> None:
    x = np.arange(-1.0, 3.0, 0.001)
    step = Profile(x, np.where(x >= 1.0, 0.012, 0.0))
    env = enveloped_road(MODEL, step, 0.0, 2.0)
    for wheel in ("front", "rear"):
        p = env[wheel]
        assert p.height_m(0.5) == pytest.approx(0.0, abs=1e-12)
        assert p.height_m(1.5) == pytest.approx(0.012, abs=1e-12)  # translation invariance
        assert np.all(np.diff(p.h_m) >= -1e-12)  # rises monotonically, no overshoot
        # Engagement starts where the undeformed outline, pressed in by δ0, meets the step's
        # top corner: u_c = sqrt(2R(h + δ0) − (h + δ0)²) ahead of the edge, not at it.
        d0 = MODEL.info().static_deflection_m[0 if wheel == "front" else 1]
        u_c = np.sqrt(2 * R * (0.012 + d0) - (0.012 + d0) ** 2)
        assert p.height_m(1.0 - u_c - 0.003) == pytest.approx(0.0, abs=1e-9)
        assert p.height_m(1.0 - u_c + 0.003) > 1e-6
    # Flat ground stays flat: a run is identical with and without enveloping.
    r0 = es.simulate(MODEL, None, speed_kmh=15, duration_s=0.5)
    r1 = es.simulate(MODEL, None, speed_kmh=15, duration_s=0.5, envelope=True)
    np.testing.assert_allclose(r1["deck_az"], r0["deck_az"], atol=1e-12)


def test_simulate_feeds_each_tire_its_own_effective_road() -> None:
    road = es.Iso8608Road("C", omega_max_rad_per_m=40 * np.pi).to_road(seed=1)
    r = es.simulate(MODEL, road, speed_kmh=12, duration_s=1.0, envelope=True, output_dt_s=1e-3)
    env = enveloped_road(MODEL, road, -1.0, 4.0)
    x_front = 12 / 3.6 * r.t_s
    wb = MODEL.info().wheelbase_m
    np.testing.assert_allclose(r["front_road_h_m"], env["front"].height_m(x_front), atol=2e-6)
    np.testing.assert_allclose(r["rear_road_h_m"], env["rear"].height_m(x_front - wb), atol=2e-6)


def test_monte_carlo_envelopes_and_says_it_left_the_harmonic_path(caplog: pytest.LogCaptureFixture) -> None:
    m = es.preset("cano2024", contact="bilateral")  # linear model: the harmonic path is the default
    road = es.Iso8608Road("B", omega_max_rad_per_m=40 * np.pi)
    kw = dict(speeds_kmh=[15.0], n_realisations=2, length_m=30.0, dt_s=5e-4, seed=4)
    with caplog.at_level(logging.INFO, logger="escooter_rs.sweep.engine"):
        env = es.monte_carlo(m, road, envelope=True, **kw)
    assert any("harmonic" in r.message for r in caplog.records)
    pc = es.monte_carlo(m, road, **kw)
    a_env = env.comfort["deck_az"]["a_w_ms2"].ravel()
    assert not np.allclose(a_env, pc.comfort["deck_az"]["a_w_ms2"].ravel(), rtol=1e-3)
    # The same run by simulate (rear contact at 0, front at the wheelbase, as the engine starts).
    wb = m.info().wheelbase_m
    r = es.simulate(
        m,
        road.to_road(seed=4, realisation=0),
        speed_kmh=15.0,
        duration_s=30.0 / (15 / 3.6),
        dt_s=5e-4,
        output_dt_s=None,
        front_start_x_m=wb,
        envelope=True,
    )
    a_sim = es.comfort(r["deck_az"], 1 / 5e-4).a_w_ms2
    assert a_env[0] == pytest.approx(a_sim, rel=2e-3)
    # Per model: enveloping for the first design point only, the second keeps point contact.
    both = es.monte_carlo([m, m], road, envelope=[True, None], **kw)
    a_both = both.comfort["deck_az"]["a_w_ms2"]
    np.testing.assert_allclose(a_both[0].ravel(), a_env, rtol=1e-12)
    np.testing.assert_allclose(a_both[1].ravel(), pc.comfort["deck_az"]["a_w_ms2"].ravel(), rtol=1e-9)
    with pytest.raises(es.ParameterError, match="one per model"):
        es.monte_carlo([m, m], road, envelope=[True], **kw)
    with pytest.raises(es.ParameterError, match="spectral"):
        es.monte_carlo(m, road, envelope=True, method="spectral", **kw)


def test_cli_envelope_options(capsys: pytest.CaptureFixture[str]) -> None:
    assert (
        main(
            [
                "simulate",
                "--speed-kmh",
                "12",
                "--road",
                "iso8608:C,omega_max=62.8",
                "--duration-s",
                "1",
                "--envelope",
                "--wheel-radius-m",
                "0.127,0.1",
            ]
        )
        == 0
    )
    assert "tyre enveloping" in capsys.readouterr().out
    assert main(["simulate", "--speed-kmh", "12", "--duration-s", "1", "--wheel-radius-m", "0.1"]) == 2
    assert "--envelope" in capsys.readouterr().err
