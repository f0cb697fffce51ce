"""A phone export's vertical a_w with no options, against exact evaluations of the known signal.

The generated ride (reference.phone_format) is a sum of sines in the road frame, tilted into
the phone's axes with gravity added and sampled at jittered stamps. Two independent oracles:
the closed form a_w² = Σ (A_i |Wk(f_i)|)² / 2 of the sines, and |Wk(f)| from ISO 2631-1's
formula applied to the FFT of the signal turned upright by the *known* rotation.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from escooter_rs.cli.main import main
from escooter_rs.recording import gravity_align, read_triaxial, triaxial_comfort
from escooter_rs.recording.lowrate import band_edge_hz
from reference.phone_format import exact_a_w, fft_a_w, phone_ride, write_phone_acc


def _cli_json(path: Path, capsys: pytest.CaptureFixture[str], *extra: str) -> dict:
    assert main(["-q", "comfort", str(path), "--json", *extra]) == 0
    return json.loads(capsys.readouterr().out)


def test_phone_export_vertical_a_w_with_no_options_is_within_2_percent_of_the_exact_wk(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    ride = phone_ride(90.0, 198.0, jitter_frac=0.003, tilt_deg=16.0, f_max_hz=60.0, seed=1)
    p = write_phone_acc(tmp_path / "ride_Acc.csv", ride)
    doc = _cli_json(p, capsys)
    v = doc["axes"]["vertical"]
    # 198 Hz holds no full Wk band: the figure is labelled band-limited, edge under 99 Hz.
    assert v["iso2631_value"] is False and v["band_hz"][1] < 99.0
    exact = exact_a_w(ride.sines[2], "Wk")
    upright = ride.acc_sensor_ms2 @ ride.rotation  # the known rotation back: true = R^T sensor
    by_fft = fft_a_w(upright[:, 2], 198.0, "Wk", f_max_hz=v["band_hz"][1])
    assert v["a_w_band_limited_ms2"] == pytest.approx(exact, rel=0.02)
    assert v["a_w_band_limited_ms2"] == pytest.approx(by_fft, rel=0.02)
    assert doc["gravity"]["tilt_deg"] == pytest.approx(16.0, abs=0.3)
    assert doc["gravity"]["up_axis"] == "+z"
    assert any("resampled" in n for n in doc["notes"]) and any("16.0 deg" in n for n in doc["notes"])


def test_full_rate_export_gives_iso_values_on_all_axes_and_the_vector_sum(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    ride = phone_ride(60.0, 400.0, jitter_frac=0.002, tilt_deg=25.0, f_max_hz=40.0, seed=2)
    p = write_phone_acc(tmp_path / "fast_Acc.csv", ride, digits=5)
    doc = _cli_json(p, capsys, "--k-factors", "health")
    v = doc["axes"]["vertical"]
    h = [c for k, c in doc["axes"].items() if k != "vertical"]
    ex_v = exact_a_w(ride.sines[2], "Wk")
    assert v["a_w_ms2"] == pytest.approx(ex_v, rel=0.02)
    # The horizontals are turned from the sensor's x, y: their powers sum to the true pair's.
    ex_h = math.hypot(exact_a_w(ride.sines[0], "Wd"), exact_a_w(ride.sines[1], "Wd"))
    assert math.hypot(h[0]["a_w_ms2"], h[1]["a_w_ms2"]) == pytest.approx(ex_h, rel=0.02)
    # ISO 2631-1 seated health: k = 1.4 on the horizontals, 1 on the vertical.
    a_v = math.sqrt(1.4**2 * ex_h**2 + ex_v**2)
    assert doc["vector_sum"]["a_v_ms2"] == pytest.approx(a_v, rel=0.02)
    assert doc["gravity"]["tilt_deg"] == pytest.approx(25.0, abs=0.3)


def test_python_api_gives_the_same_vertical_and_recovers_a_two_axis_tilt(tmp_path: Path) -> None:
    a, b = math.radians(10.0), math.radians(-20.0)
    rx = np.array([[1, 0, 0], [0, math.cos(a), -math.sin(a)], [0, math.sin(a), math.cos(a)]])
    ry = np.array([[math.cos(b), 0, math.sin(b)], [0, 1, 0], [-math.sin(b), 0, math.cos(b)]])
    rot = ry @ rx
    ride = phone_ride(60.0, 250.0, jitter_frac=0.0, rotation=rot, f_max_hz=40.0, seed=3)
    p = write_phone_acc(tmp_path / "r.csv", ride, digits=5)
    rec = read_triaxial(p)
    assert not rec.resampled and rec.rate_hz == pytest.approx(250.0, rel=1e-9)
    res = triaxial_comfort(rec)
    assert res.iso2631_value and res.vertical.a_w_ms2 == pytest.approx(exact_a_w(ride.sines[2], "Wk"), rel=0.02)
    up_true = rot @ np.array([0.0, 0.0, 1.0])  # up in sensor axes
    g = res.aligned
    assert math.degrees(math.acos(float(np.clip(g.up_sensor @ up_true, -1, 1)))) < 0.3
    assert g.tilt_deg == pytest.approx(math.degrees(math.acos(up_true[2])), abs=0.3)


def test_gravity_align_equations_on_a_constant_tilted_gravity() -> None:
    # A pure gravity vector tilted 30 deg from -x towards +y: the vertical is zero, the tilt 30 deg.
    u = np.array([-math.cos(math.radians(30)), math.sin(math.radians(30)), 0.0])
    wiggle = np.outer(np.tile([0.5, -0.5], 200), np.array([0.0, 0.0, 1.0]))  # zero mean, along sensor z (normal to u)
    acc = 9.81 * u + wiggle
    g = gravity_align(acc, fs_hz=100.0)
    assert g.up_axis == "-x" and g.tilt_deg == pytest.approx(30.0, abs=1e-9)
    assert g.gravity_ms2 == pytest.approx(9.81, rel=1e-3)
    np.testing.assert_allclose(g.vertical_ms2, 0.0, atol=1e-9)
    np.testing.assert_allclose(np.linalg.norm(g.horizontal_ms2, axis=1), np.abs(wiggle[:, 2]), atol=1e-9)
    np.testing.assert_allclose(g.rotation @ g.up_sensor, [-1.0, 0.0, 0.0], atol=1e-12)


def test_gravity_align_refuses_a_record_without_gravity() -> None:
    from escooter_rs.errors import ParameterError

    acc = np.random.default_rng(0).normal(0, 1, (500, 3))
    with pytest.raises(ParameterError, match="no gravity"):
        gravity_align(acc)


def test_band_edge_of_the_198_hz_source_is_the_one_reported(tmp_path: Path) -> None:
    ride = phone_ride(30.0, 198.0, seed=4)
    res = triaxial_comfort(read_triaxial(write_phone_acc(tmp_path / "r.csv", ride)))
    assert not res.iso2631_value and res.vertical.band_hz[1] == pytest.approx(band_edge_hz(198.0)[1])


def test_weighted_signal_of_the_vertical_gives_the_exact_a_w_on_both_paths(tmp_path: Path) -> None:
    from escooter_rs.recording import weighted_signal

    for rate, seed in ((400.0, 14), (198.0, 15)):
        ride = phone_ride(40.0, rate, f_max_hz=40.0, seed=seed)
        rec = read_triaxial(write_phone_acc(tmp_path / f"r{seed}.csv", ride, digits=5))
        g = gravity_align(rec.acc_ms2)
        ws = weighted_signal(g.vertical_ms2, rec.rate_hz, "Wk", source_rate_hz=rec.source_rate_hz)
        assert ws.iso2631_value is (rate >= 200.0)
        assert float(np.sqrt(np.mean(ws.weighted_ms2**2))) == pytest.approx(exact_a_w(ride.sines[2], "Wk"), rel=0.02)


def test_windows_along_a_three_axis_ride_weight_the_vertical(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    ride = phone_ride(40.0, 400.0, f_max_hz=40.0, seed=16)
    p = write_phone_acc(tmp_path / "r.csv", ride, digits=5)
    doc = _cli_json(p, capsys, "--window-s", "10")
    assert len(doc["ride"]) == 4
    a = np.array([w["a_w_ms2"] for w in doc["ride"]])
    # Equal windows: the mean square of the windows' a_w is the whole record's a_w squared.
    assert math.sqrt(float(np.mean(a**2))) == pytest.approx(exact_a_w(ride.sines[2], "Wk"), rel=0.02)
