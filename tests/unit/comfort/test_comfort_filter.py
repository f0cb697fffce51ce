"""Time-domain behaviour of the weighting filters and measures, against oracles."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import escooter_rs as es
from reference import iso2631_ref as ref


def _sine(f_hz: float, fs_hz: float, duration_s: float, amplitude: float = 1.0) -> np.ndarray:
    t = np.arange(int(round(duration_s * fs_hz))) / fs_hz
    return amplitude * np.sin(2 * np.pi * f_hz * t)


def _steady_rms(a: np.ndarray, fs_hz: float, name: str, settle_s: float = 10.0) -> float:
    y = es.frequency_weighted(a, fs_hz, name)
    return float(np.sqrt(np.mean(y[int(settle_s * fs_hz) :] ** 2)))


@pytest.mark.parametrize("fs_hz", [200.0, 1000.0])
@pytest.mark.parametrize("f_hz", [0.8, 2.0, 6.3, 16.0, 40.0, 63.0])
@pytest.mark.parametrize("name", ["Wk", "Wd"])
def test_sinusoid_a_w_is_amplitude_times_weight_over_root_two(name: str, f_hz: float, fs_hz: float) -> None:
    amplitude = 2.5
    a = _sine(f_hz, fs_hz, 40.0, amplitude)
    expected = amplitude * abs(ref.analog_response([f_hz], name)[0]) / np.sqrt(2)
    assert _steady_rms(a, fs_hz, name) == pytest.approx(expected, rel=0.04)


def test_linearity_bitwise_scaling_by_power_of_two_and_additivity() -> None:
    rng = np.random.default_rng(1)
    x, y = rng.normal(size=(2, 5000))
    wx, wy = es.frequency_weighted(x, 1000.0), es.frequency_weighted(y, 1000.0)
    # Scaling by 2 is exact in floating point through every multiply-add.
    np.testing.assert_array_equal(es.frequency_weighted(2 * x, 1000.0), 2 * wx)
    np.testing.assert_allclose(es.frequency_weighted(x + 3 * y, 1000.0), wx + 3 * wy, atol=1e-12)


def test_chunked_equals_whole_bit_for_bit() -> None:
    rng = np.random.default_rng(2)
    a = rng.normal(size=12_345)
    whole = es.frequency_weighted(a, 500.0, "Wk")
    f = es.WeightingFilter("Wk", 500.0)
    cuts = [0, 1, 2, 100, 999, 5000, 5001, 12_345]
    parts = np.concatenate([f.process(np.ascontiguousarray(a[i:j])) for i, j in zip(cuts[:-1], cuts[1:])])
    np.testing.assert_array_equal(parts, whole)
    m = es.ComfortMeter("Wk", 500.0)
    for i, j in zip(cuts[:-1], cuts[1:]):
        m.push(np.ascontiguousarray(a[i:j]))
    got = m.figures()
    r = es.comfort(a, 500.0, "Wk")
    for key in ("a_w_ms2", "mtvv_ms2", "vdv_ms175", "crest_factor"):
        assert float(got[key][0]) == getattr(r, key)


def test_2d_input_equals_rows_one_by_one() -> None:
    rng = np.random.default_rng(3)
    a = rng.normal(size=(4, 3000))
    r = es.comfort(a, 1000.0, "Wd")
    assert isinstance(r.a_w_ms2, np.ndarray) and r.a_w_ms2.shape == (4,)
    for i in range(4):
        ri = es.comfort(a[i], 1000.0, "Wd")
        assert r.a_w_ms2[i] == ri.a_w_ms2 and r.vdv_ms175[i] == ri.vdv_ms175
        assert r.comfort_classes[i] == ri.comfort_classes and r.colour[i] == ri.colour
    np.testing.assert_array_equal(es.frequency_weighted(a, 1000.0, "Wd")[2], es.frequency_weighted(a[2], 1000.0, "Wd"))


def _band_limited_noise(fs_hz: float, duration_s: float, seed: int, f_max_hz: float = 80.0) -> np.ndarray:
    # Periodic multisine with equal-amplitude lines 0.5–f_max Hz: the same
    # continuous signal can be sampled at any fs.
    rng = np.random.default_rng(seed)
    f = np.arange(0.5, f_max_hz, 0.25)
    ph = rng.uniform(0, 2 * np.pi, f.size)
    t = np.arange(int(duration_s * fs_hz)) / fs_hz
    return np.sin(2 * np.pi * np.outer(t, f) + ph).sum(axis=1) * np.sqrt(2.0 / f.size)


def test_200_hz_and_1_khz_give_the_same_a_w_within_tolerance() -> None:
    a_w = {}
    for fs in (200.0, 1000.0):
        a = _band_limited_noise(fs, 64.0, seed=4)
        a_w[fs] = _steady_rms(a, fs, "Wk", settle_s=16.0)
    # ±0.5 dB is ISO 8041's in-band magnitude tolerance; we are far inside it.
    assert a_w[200.0] == pytest.approx(a_w[1000.0], rel=0.01)


@pytest.mark.parametrize("fs_hz", [200.0, 500.0, 1000.0])
def test_a_w_agrees_with_ideal_fft_weighting(fs_hz: float) -> None:
    # Reference: analog W(jω) applied in the frequency domain (exact for a
    # periodic band-limited record); compare after the core's start transient.
    a = _band_limited_noise(fs_hz, 64.0, seed=5, f_max_hz=0.45 * fs_hz)
    ideal = ref.ideal_weighted(a, fs_hz, "Wk")
    core = es.frequency_weighted(np.tile(a, 2), fs_hz, "Wk")[a.size :]
    rms = lambda v: float(np.sqrt(np.mean(v**2)))  # noqa: E731
    assert rms(core) == pytest.approx(rms(ideal), rel=0.01)


def test_5_khz_matches_scipy_bilinear_reference_sample_by_sample() -> None:
    from scipy import signal

    fs = 5000.0
    a = _band_limited_noise(fs, 20.0, seed=6, f_max_hz=100.0)
    mine = es.frequency_weighted(a, fs, "Wk")
    theirs = signal.sosfilt(ref.scipy_bilinear_sos("Wk", fs), a)
    assert np.max(np.abs(mine - theirs)) < 0.01 * np.max(np.abs(theirs))


@settings(max_examples=25, deadline=None)
@given(k=st.floats(min_value=1e-3, max_value=1e3), seed=st.integers(0, 2**32 - 1))
def test_property_scaling(k: float, seed: int) -> None:
    a = np.random.default_rng(seed).normal(size=2000)
    r1, rk = es.comfort(a, 400.0, "Wk"), es.comfort(k * a, 400.0, "Wk")
    assert rk.a_w_ms2 == pytest.approx(k * r1.a_w_ms2, rel=1e-9)
    assert rk.vdv_ms175 == pytest.approx(k * r1.vdv_ms175, rel=1e-9)
    assert rk.mtvv_ms2 == pytest.approx(k * r1.mtvv_ms2, rel=1e-9)
    assert rk.crest_factor == pytest.approx(r1.crest_factor, rel=1e-9)


@settings(max_examples=20, deadline=None)
@given(i=st.integers(2, 60), j=st.integers(61, 150), amp=st.floats(0.1, 10.0))
def test_property_superposition_of_orthogonal_frequencies(i: int, j: int, amp: float) -> None:
    # Two sines on distinct FFT lines of a 20 s window (0.05 Hz spacing, lines
    # at 0.5·i and 0.5·j Hz): their weighted signals stay orthogonal, so
    # a_w² adds. Record two windows, measure the second (transient gone).
    fs = 400.0
    fa, fb = 0.5 * i, 0.5 * j
    x, y = _sine(fa, fs, 40.0), _sine(fb, fs, 40.0, amp)
    sl = slice(int(20 * fs), None)
    wx, wy = es.frequency_weighted(x, fs), es.frequency_weighted(y, fs)
    wxy = es.frequency_weighted(x + y, fs)
    ms = lambda v: float(np.mean(v[sl] ** 2))  # noqa: E731
    assert ms(wxy) == pytest.approx(ms(wx) + ms(wy), rel=1e-3, abs=1e-12)


@settings(max_examples=30, deadline=None)
@given(
    a=st.lists(st.floats(-1e6, 1e6, allow_nan=False, allow_infinity=False), min_size=1, max_size=400),
    name=st.sampled_from(es.WEIGHTINGS),
)
def test_property_finite_in_finite_out(a: list[float], name: str) -> None:
    r = es.comfort(np.array(a), 250.0, name)
    for key in ("a_w_ms2", "mtvv_ms2", "vdv_ms175", "crest_factor", "peak_ms2"):
        assert np.isfinite(getattr(r, key)), key
    assert np.all(np.isfinite(es.frequency_weighted(np.array(a), 250.0, name)))


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_non_finite_samples_are_named(bad: float) -> None:
    a = np.zeros(1000)
    a[321] = bad
    with pytest.raises(es.ParameterError) as e:
        es.comfort(a, 1000.0)
    assert e.value.parameter == "a[0, 321]"
    with pytest.raises(es.ParameterError):
        es.frequency_weighted(a, 1000.0)
    with pytest.raises(es.ParameterError):
        es.WeightingFilter("Wk", 1000.0).process(a)


def test_bad_arguments_are_parameter_errors() -> None:
    with pytest.raises(es.ParameterError):
        es.comfort(np.zeros((2, 0)), 1000.0)
    with pytest.raises(es.ParameterError):
        es.comfort(np.zeros(100), 100.0)
    with pytest.raises(es.ParameterError):
        es.comfort(np.zeros(100), 1000.0, "wx")
    with pytest.raises(es.ParameterError):
        es.comfort(np.zeros(100), 1000.0, integration_time_s=0.0)
    with pytest.raises(es.ParameterError):
        es.comfort(np.zeros((2, 2, 2)), 1000.0)


@settings(max_examples=25, deadline=None)
@given(
    cuts=st.lists(st.integers(0, 3000), max_size=8),
    seed=st.integers(0, 2**32 - 1),
    name=st.sampled_from(["Wk", "Wd", "Wb"]),
)
def test_property_any_chunking_is_bit_identical(cuts: list[int], seed: int, name: str) -> None:
    a = np.random.default_rng(seed).normal(size=3000)
    edges = sorted({0, 3000, *cuts})
    f = es.WeightingFilter(name, 300.0)
    parts = np.concatenate([f.process(np.ascontiguousarray(a[i:j])) for i, j in zip(edges[:-1], edges[1:])])
    np.testing.assert_array_equal(parts, es.frequency_weighted(a, 300.0, name))
