"""ISO 2631-1 weightings: the tabulated factors, the analog definition and the digital filters."""

from __future__ import annotations

import numpy as np
import pytest

import escooter_rs as es
from reference import iso2631_ref as ref

FS_TESTED_HZ = (200.0, 1000.0, 5000.0)


@pytest.mark.parametrize("name", ["Wk", "Wd"])
def test_table3_transcription_agrees_with_the_annex_a_formula(name: str) -> None:
    # The table is typed data; the formula is the independent scipy reference.
    # Three significant digits of rounding, plus the 2-digit entries at 400 Hz.
    f, v = np.array(es.TABLE3_FACTORS[name]).T
    formula = np.abs(ref.analog_response(f, name))
    assert f.size == 37 and f[0] == 0.1 and f[-1] == 400.0
    np.testing.assert_allclose(v, formula, rtol=0.007)


def test_known_bad_public_transcriptions_are_not_ours() -> None:
    wd = dict(es.TABLE3_FACTORS["Wd"])
    assert wd[10.0] == pytest.approx(0.202, abs=5e-4)  # not 0.212
    # A Wk table shifted by three bands would put the 1.054 peak at 12.5 Hz.
    wk = dict(es.TABLE3_FACTORS["Wk"])
    assert max(wk, key=wk.__getitem__) == 6.3


@pytest.mark.parametrize("name", es.WEIGHTINGS)
def test_core_analog_magnitude_equals_reference(name: str) -> None:
    f = np.geomspace(0.01, 1000, 300)
    np.testing.assert_allclose(es.weighting_magnitude(f, name), np.abs(ref.analog_response(f, name)), rtol=1e-10)


@pytest.mark.parametrize("fs_hz", FS_TESTED_HZ)
@pytest.mark.parametrize("name", ["Wk", "Wd"])
def test_digital_filter_within_iso8041_tolerance_of_table3(name: str, fs_hz: float) -> None:
    f, v = np.array(es.TABLE3_FACTORS[name]).T
    # Bands at or above 0.45 fs are reported by the docs script, not tested.
    keep = f < 0.45 * fs_hz
    digital = es.weighting_magnitude(f[keep], name, fs_hz=fs_hz)
    for fi, vi, di in zip(f[keep], v[keep], digital):
        lo, hi = ref.iso8041_tolerance(fi)
        rel = di / vi - 1
        assert lo - 0.005 <= rel <= hi + 0.005, f"{name} at {fs_hz} Hz, band {fi} Hz: {di:.4g} vs {vi:.4g} ({rel:+.2%})"


@pytest.mark.parametrize("fs_hz", [200.0, 250.0, 500.0, 1000.0, 5000.0])
@pytest.mark.parametrize("name", ["Wk", "Wd", "Wb"])
def test_band_edge_near_100_hz_is_kept(name: str, fs_hz: float) -> None:
    # Plain pre-warped bilinear loses the band edge near 100 Hz (26 % at
    # 250 Hz, 5.7 % at 500 Hz); ours stay within 1 % up to 0.45 fs.
    f = np.array([50.0, 63.0, 80.0, 90.0, 100.0])
    f = f[f <= 0.45 * fs_hz]
    rel = es.weighting_magnitude(f, name, fs_hz=fs_hz) / np.abs(ref.analog_response(f, name)) - 1
    assert np.max(np.abs(rel)) < 0.01, dict(zip(f, rel))


@pytest.mark.parametrize("fs_hz, max_deg", [(200.0, 15.0), (250.0, 5.0), (500.0, 1.0), (1000.0, 0.2), (5000.0, 0.2)])
@pytest.mark.parametrize("name", ["Wk", "Wd", "Wb"])
def test_phase_follows_the_analog_chain(name: str, fs_hz: float, max_deg: float) -> None:
    # MTVV, VDV and crest factors depend on the waveform, not only on |H|.
    from scipy import signal

    f = np.geomspace(0.1, min(100.0, 0.45 * fs_hz), 60)
    _, h = signal.sosfreqz(es.weighting_sos(name, fs_hz), worN=f, fs=fs_hz)
    err = np.degrees(np.abs(np.angle(h / ref.analog_response(f, name))))
    assert err.max() < max_deg, f"{err.max():.2f} deg at {f[err.argmax()]:.1f} Hz"


@pytest.mark.parametrize("name", es.WEIGHTINGS)
def test_every_weighting_is_close_to_analog_in_its_band_at_1khz(name: str) -> None:
    f1, f2 = ref.PARAMS[name][0], ref.PARAMS[name][1]
    f = np.geomspace(f1, min(f2, 400.0), 40)
    rel = es.weighting_magnitude(f, name, fs_hz=1000.0) / np.abs(ref.analog_response(f, name)) - 1
    assert np.max(np.abs(rel)) < 0.005


def test_digital_response_matches_scipy_sosfreqz() -> None:
    from scipy import signal

    sos = es.weighting_sos("Wk", 200.0)
    f = np.array([1.0, 8.0, 40.0, 80.0])
    _, h = signal.sosfreqz(sos, worN=f, fs=200.0)
    np.testing.assert_allclose(es.weighting_magnitude(f, "Wk", fs_hz=200.0), np.abs(h), rtol=1e-12)
    # Every section stable (poles inside the unit circle).
    for row in sos:
        assert np.all(np.abs(np.roots(row[3:])) < 1)


def test_unknown_weighting_and_low_fs_are_parameter_errors() -> None:
    with pytest.raises(es.ParameterError) as e:
        es.weighting_magnitude([1.0], "Wz")
    assert e.value.parameter == "weighting"
    with pytest.raises(es.ParameterError) as e:
        es.weighting_sos("Wk", 150.0)
    assert e.value.parameter == "fs_hz" and "200" in str(e.value)
    with pytest.raises(es.ParameterError):
        es.weighting_magnitude([-1.0], "Wk")
