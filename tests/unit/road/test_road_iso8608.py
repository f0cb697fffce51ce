"""ISO 8608 random roads: spectrum, class, variance, conventions, fast path, determinism."""

from __future__ import annotations

import math

import numpy as np
import pytest
import scipy.signal
from hypothesis import given, settings
from hypothesis import strategies as st

import escooter_rs as es
from escooter_rs import _core
from reference.road_ref import expected_window_variance, gd_from_class, phi_iso8608, sum_of_sines


def test_class_values_are_the_geometric_means_and_table7():
    for letter in "ABCDEFGH":
        assert es.Iso8608Road(letter).gd_n0 == pytest.approx(gd_from_class(letter), rel=1e-12)
    # Seed 001 Table 7: class A upper limit Φ(Ω0) ≈ 2e-6 m³ (w = 2); B upper ≈ 8e-6.
    assert es.Iso8608Road("A", class_value="upper").phi0 == pytest.approx(2e-6, rel=0.01)
    assert es.Iso8608Road("B", class_value="upper").phi0 == pytest.approx(8e-6, rel=0.01)
    # Φ(Ω) and Gd(n) describe the same variance per band: Gd(n) = 2π Φ(2π n).
    r = es.Iso8608Road(phi0_m3=2e-6)
    n = np.array([0.05, 0.1, 1.0])
    assert np.allclose(r.psd(n_cycle_per_m=n), 2 * np.pi * r.psd(2 * np.pi * n), rtol=1e-12)


def test_line_variance_equals_the_integral_of_the_target_psd():
    for w in (1.5, 2.0, 3.0):
        r = es.Iso8608Road("B", waviness=w)
        # Σ A²/2 = Σ Φ(Ω_i) ΔΩ is the midpoint rule for ∫ Φ over [Ω1 − ΔΩ/2, ΩN + ΔΩ/2]; its
        # relative error is bounded by that of the first cell, Φ''/(24 Φ) ΔΩ² = w(w+1)/24 (ΔΩ/Ω1)².
        tol = w * (w + 1) / 24 * (r.delta_omega_rad_per_m / r.omega_min_rad_per_m) ** 2
        assert abs(r.variance_m2() / r.target_variance_m2() - 1) < tol
        assert r.variance_m2() < r.target_variance_m2()  # convex Φ: the midpoint rule is low


def test_paper_convention_is_two_pi_lower_in_variance():
    iso = es.Iso8608Road(phi0_m3=2e-6)
    paper = iso.with_(convention="paper")
    assert iso.variance_m2() / paper.variance_m2() == pytest.approx(2 * np.pi, rel=1e-12)
    # The printed eq. 8 with Gd (per cycle/m) put in for Φ gives the ISO amplitudes back.
    om, a_iso = iso.lines()
    d = iso.delta_omega_rad_per_m
    gd = 2 * np.pi * phi_iso8608(om, 2e-6)
    assert np.allclose(a_iso, np.sqrt(gd * d / np.pi), rtol=1e-12)


def test_sample_variance_matches_the_windowed_expectation():
    # Oracle: E[var over L] = Σ A²/2 (1 − sinc²(ΩL/2)); 256 realisations, 4σ of their mean.
    road = es.Iso8608Road("B", n_sines=1024)
    length = 200.0
    _, h = road.sample(length, 0.02, seed=11, realisation=np.arange(256))
    v = h.var(axis=1)
    om, a = road.lines()
    expected = expected_window_variance(om, a, length)
    assert abs(v.mean() - expected) < 4 * v.std(ddof=1) / math.sqrt(v.size)


@pytest.mark.parametrize("convention, factor", [("iso", 1.0), ("paper", 1 / (2 * np.pi))])
def test_welch_psd_matches_target_per_octave_band(convention, factor):
    road = es.Iso8608Road("B", convention=convention)
    length, dx, seg = 800.0, 0.02, 200.0
    n_real = 16
    _, h = road.sample(length, dx, seed=3, realisation=np.arange(n_real))
    n, g = scipy.signal.welch(h, fs=1 / dx, window="hann", nperseg=int(seg / dx), axis=-1)
    g = g.mean(axis=0)  # average over realisations
    n_seg = (h.shape[1] - int(seg / dx)) // (int(seg / dx) // 2) + 1
    # From 4 bins up: below, the Hann main lobe (±2 bins) leaks the steep Ω^-2 power of lower
    # bins upwards; the octave 0.01–0.02 cycle/m (Ω1 = 0.02π) would need segments over 400 m.
    n_lo = max(4 / seg, road.omega_min_rad_per_m / (2 * np.pi))
    n_hi = road.omega_max_rad_per_m / (2 * np.pi) / 1.2  # keep clear of the cut-off bin
    bands = []
    f = n_lo
    while 2 * f <= n_hi:
        sel = (n >= f) & (n < 2 * f)
        est = g[sel].mean()
        target = factor * road.psd(n_cycle_per_m=n[sel]).mean()
        # Each Welch bin is ~χ² with 2 dof per segment; 50 % overlapped Hann segments are
        # ~0.95 independent; the band mean of K bins over S segments and R realisations has a
        # relative σ of 1/sqrt(0.95 K S R). Tolerance: 4σ plus 3 % for window leakage/bias.
        sigma = 1 / math.sqrt(0.95 * sel.sum() * n_seg * n_real)
        bands.append((f, est / target, 0.03 + 4 * sigma))
        f *= 2
    assert len(bands) >= 5
    for f, ratio, tol in bands:
        assert abs(ratio - 1) < tol, f"octave from {f:.3g} cycle/m: estimate/target = {ratio:.3f} (tol {tol:.3f})"


def test_own_welch_equals_scipy():
    _, h = es.Iso8608Road("C").sample(120.0, 0.02, seed=4)
    n, g = es.welch_psd(h, 0.02, segment_m=20.0)
    n2, g2 = scipy.signal.welch(h, fs=50.0, window="hann", nperseg=1000)
    assert np.allclose(n, n2) and np.allclose(g, g2, rtol=1e-10)


@pytest.mark.parametrize("letter", ["A", "B", "C", "D"])
def test_generated_road_is_classified_as_its_class(letter):
    x, h = es.Iso8608Road(letter).sample(300.0, 0.01, seed=1)
    cls, gd = es.classify(x, h)
    assert cls == letter
    assert gd == pytest.approx(gd_from_class(letter), rel=0.25)


@settings(max_examples=25, deadline=None)
@given(
    n_sines=st.integers(1, 700),
    w_min=st.floats(0.01, 1.0),
    span=st.floats(0.5, 70.0),
    dx=st.floats(1e-4, 0.2),
    start=st.floats(-500.0, 500.0),
    count=st.integers(1, 3000),
    seed=st.integers(0, 2**64 - 1),
)
def test_fast_path_equals_direct_to_1e9(n_sines, w_min, span, dx, start, count, seed):
    road = es.Iso8608Road("C", n_sines=n_sines, omega_min_rad_per_m=w_min, omega_max_rad_per_m=w_min + span)
    length = max(dx * (count - 1), dx)
    x, hf, sf = road.sample(length, dx, seed=seed, start_x_m=start, with_slope=True)
    _, hd, sd = road.sample(length, dx, seed=seed, start_x_m=start, with_slope=True, method="direct")
    om, a = road.lines()
    assert np.max(np.abs(hf - hd)) <= 1e-9 * a.sum()
    assert np.max(np.abs(sf - sd)) <= 1e-9 * (a * om).sum()


def test_direct_path_equals_numpy_reference():
    road = es.Iso8608Road("B", n_sines=333, omega_max_rad_per_m=20 * np.pi)
    x = np.sort(np.random.default_rng(0).uniform(-50, 350, 2000))
    h, s = road.evaluate(x, seed=9, realisation=4)
    om, a = road.lines()
    ph = _core.iso8608_phases(road.spec_json(), 9, 4)
    assert np.all((ph >= 0) & (ph < 2 * np.pi))
    hr, sr = sum_of_sines(x, om, a, ph)
    assert np.max(np.abs(h - hr)) <= 1e-11 * a.sum()
    assert np.max(np.abs(s - sr)) <= 1e-11 * (a * om).sum()


def test_realisations_do_not_depend_on_order_batch_or_threads():
    road = es.Iso8608Road("B", n_sines=512)
    _, batch = road.sample(50.0, 0.05, seed=5, realisation=[7, 3, 0, 5], n_threads=3)
    _, one = road.sample(50.0, 0.05, seed=5, realisation=[5, 0, 3, 7], n_threads=1)
    _, alone = road.sample(50.0, 0.05, seed=5, realisation=3)
    assert np.array_equal(batch[1], alone) and np.array_equal(one[2], alone)
    assert np.array_equal(batch[::-1], one)
    assert not np.array_equal(batch[0], batch[1])
    _, other_seed = road.sample(50.0, 0.05, seed=6, realisation=3)
    assert not np.array_equal(other_seed, alone)


def test_omega_max_up_to_twenty_pi_and_repeat_length():
    road = es.Iso8608Road("B", omega_max_rad_per_m=20 * np.pi)
    assert road.repeat_length_m > 300.0
    assert es.Iso8608Road("B").repeat_length_m > 1000.0
    x, h = road.sample(10.0, 0.002, seed=1)
    assert np.isfinite(h).all()


def test_random_road_runs_in_the_simulation_fast_grids_equal_direct():
    model = es.preset("cano2024")
    road = es.Iso8608Road("B", n_sines=1024)
    wb = model.info().wheelbase_m
    direct = es.simulate(model, road.to_road(seed=2) + es.obstacle("A", 1.5), speed_kmh=15, duration_s=0.4)
    grids = es.run_grids(speed_kmh=15, dt_s=1e-4, duration_s=0.4, wheelbase_m=wb)
    fast = es.simulate(
        model, road.to_road(seed=2, run_grids=grids) + es.obstacle("A", 1.5), speed_kmh=15, duration_s=0.4
    )
    scale = np.abs(direct["deck_az"]).max()
    assert scale > 0.5
    assert np.max(np.abs(fast["deck_az"] - direct["deck_az"])) < 1e-9 * scale
    assert np.allclose(
        fast["front_road_h_m"],
        road.evaluate(15 / 3.6 * fast.t_s, seed=2)[0] + es.obstacle("A", 1.5).height_m(15 / 3.6 * fast.t_s),
        atol=1e-12,
    )


@settings(max_examples=20, deadline=None)
@given(
    speed_kmh=st.floats(3.0, 40.0),
    dt_exp=st.floats(-5.0, -3.0),
    x0=st.floats(-100.0, 100.0),
    wheelbase=st.floats(0.3, 1.5),
    seed=st.integers(0, 2**32),
)
def test_run_grids_answer_rk4_stage_positions_like_direct_evaluation(speed_kmh, dt_exp, x0, wheelbase, seed):
    # The positions simulate.rs queries: x0 + v (k dt + {0, dt/2, dt}) and the same minus the wheelbase.
    dt = 10.0**dt_exp
    v = speed_kmh / 3.6
    n_steps = 400
    road = es.Iso8608Road("B", n_sines=512, omega_max_rad_per_m=20 * np.pi)
    grids = es.run_grids(
        speed_kmh=speed_kmh, dt_s=dt, duration_s=n_steps * dt, wheelbase_m=wheelbase, front_start_x_m=x0
    )
    fast = road.to_road(seed=seed, run_grids=grids)
    t = (np.arange(n_steps)[:, None] * dt + np.array([0.0, 0.5 * dt, dt])[None, :]).ravel()
    x = np.concatenate([x0 + v * t, x0 + v * t - wheelbase])
    hd, _ = road.evaluate(x, seed=seed)
    _, a = road.lines()
    assert np.max(np.abs(fast.height_m(x) - hd)) <= 1e-9 * a.sum()
