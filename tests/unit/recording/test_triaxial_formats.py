"""Three-axis exports with no options: time columns, separators, units, jitter, gaps, empty files."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

import escooter_rs.recording.fastread as fastread
from escooter_rs.cli.main import main
from escooter_rs.errors import RecordingFormatError
from escooter_rs.recording import read_recording, read_triaxial
from reference.phone_format import G_MS2, clock_start_s, phone_ride, write_phone_acc


@pytest.mark.parametrize("time", ["boot_ns", "us", "ms", "s", "epoch_s", "epoch_ms", "epoch_ns", "clock"])
def test_time_column_units_epochs_and_clock_times_are_recognised(tmp_path: Path, time: str) -> None:
    ride = phone_ride(20.0, 100.0, jitter_frac=0.0, seed=5)
    rec = read_triaxial(write_phone_acc(tmp_path / "r.csv", ride, time=time))
    assert rec.source_rate_hz == pytest.approx(100.0, rel=1e-6)
    assert rec.rate_hz == pytest.approx(100.0, rel=1e-6)
    assert rec.clock_start_s == pytest.approx(clock_start_s(time), abs=1e-6)
    assert rec.acc_ms2.shape == (ride.t_s.size, 3)
    np.testing.assert_allclose(rec.acc_ms2, ride.acc_sensor_ms2, atol=6e-5)


@pytest.mark.parametrize(
    ("sep", "trailing", "preamble"),
    [(";", True, True), (";", False, False), (",", False, True), ("\t", True, False), ("\t", False, True)],
)
def test_separators_with_or_without_a_trailing_one_and_a_preamble(
    tmp_path: Path, sep: str, trailing: bool, preamble: bool
) -> None:
    ride = phone_ride(10.0, 200.0, jitter_frac=0.0, seed=6)
    rec = read_triaxial(write_phone_acc(tmp_path / "r.csv", ride, sep=sep, trailing=trailing, preamble=preamble))
    assert rec.axis_names == ("AccX [m/s^2]", "AccY [m/s^2]", "AccZ [m/s^2]") and rec.time_column == "TimestampAcc [ns]"
    np.testing.assert_allclose(rec.acc_ms2, ride.acc_sensor_ms2, atol=6e-5)


@pytest.mark.parametrize(
    "names", [("ax", "ay", "az"), ("accel_x", "accel_y", "accel_z"), ("x", "y", "z"), ("X-Axis", "Y-Axis", "Z-Axis")]
)
def test_axis_names_and_g_units(tmp_path: Path, names: tuple[str, str, str]) -> None:
    ride = phone_ride(10.0, 100.0, jitter_frac=0.0, seed=7)
    # No unit in the header: gravity's size (1 in g) says the unit, and a note says so.
    rec = read_triaxial(
        write_phone_acc(
            tmp_path / "r.csv", ride, units="g", state_unit=False, names=names, time="ms", time_name="time", digits=6
        )
    )
    assert any("in g" in n for n in rec.notes)
    np.testing.assert_allclose(rec.acc_ms2, ride.acc_sensor_ms2, atol=1e-5 * G_MS2)


def test_jitter_is_resampled_with_a_note_and_a_large_one_refused_naming_the_option(tmp_path: Path) -> None:
    ride = phone_ride(20.0, 200.0, jitter_frac=0.004, seed=8)
    p = write_phone_acc(tmp_path / "r.csv", ride)
    rec = read_triaxial(p)
    assert rec.resampled and any("jitter" in n and "resampled" in n for n in rec.notes)
    # The spline through the jittered stamps gives the signal on the uniform grid.
    t = np.arange(rec.t_s.size) / rec.rate_hz
    truth = np.column_stack([np.sum(a * np.sin(2 * np.pi * f * t[:, None] + ph), axis=1) for a, f, ph in ride.sines])
    expected = (truth + [0, 0, G_MS2]) @ ride.rotation.T
    assert np.sqrt(np.mean((rec.acc_ms2 - expected) ** 2)) < 0.02
    rough = phone_ride(20.0, 200.0, jitter_frac=0.12, seed=8)
    p2 = write_phone_acc(tmp_path / "rough.csv", rough)
    with pytest.raises(RecordingFormatError, match="--max-jitter-frac"):
        read_triaxial(p2)
    assert read_triaxial(p2, max_jitter_frac=0.2).resampled


def test_a_gap_is_refused_naming_max_gap_s_and_bridged_with_it(tmp_path: Path) -> None:
    ride = phone_ride(20.0, 200.0, jitter_frac=0.002, seed=9)
    p = write_phone_acc(tmp_path / "r.csv", ride)
    lines = p.read_text().splitlines()
    del lines[1000:1010]  # ten samples missing: a 55 ms step
    p.write_text("\n".join(lines) + "\n")
    with pytest.raises(RecordingFormatError, match="--max-gap-s") as e:
        read_triaxial(p)
    assert e.value.row == 1001
    assert read_triaxial(p, max_gap_s=0.1).resampled


def test_a_header_without_samples_is_called_that(tmp_path: Path) -> None:
    p = tmp_path / "empty_Acc.csv"
    p.write_text(
        "Sensor: bmi160 Accelerometer Non-wakeup\nVendor: BOSCH\nTimestampAcc [ns]; AccX [m/s^2]; AccY [m/s^2]; "
        "AccZ [m/s^2];\n"
    )
    for reader in (read_triaxial, lambda f: read_recording(f, None)):
        with pytest.raises(RecordingFormatError, match="no samples") as e:
            reader(p)
        assert e.value.row == 3


@pytest.mark.parametrize("variant", ["phone", "bom_crlf", "tab_decimal_comma", "epoch_s"])
def test_the_fast_path_reads_exactly_what_cell_by_cell_reading_does(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, variant: str
) -> None:
    ride = phone_ride(10.0, 198.0, jitter_frac=0.003, seed=10)
    p = write_phone_acc(
        tmp_path / "r.csv", ride, **({"sep": "\t", "trailing": False} if variant == "tab_decimal_comma" else {})
    )
    if variant == "epoch_s":
        p = write_phone_acc(tmp_path / "r.csv", ride, time="epoch_s", sep=",", trailing=False)
    if variant == "bom_crlf":
        p.write_bytes(b"\xef\xbb\xbf" + p.read_bytes().replace(b"\n", b"\r\n"))
    if variant == "tab_decimal_comma":
        p.write_text(p.read_text().replace(".", ","))
    fast = read_triaxial(p)
    assert variant != "bom_crlf" or "UTF-8 byte-order mark removed" in fast.notes
    monkeypatch.setattr(fastread, "HEAD_LINES", 10**9)  # every file is "short": cell by cell
    slow = read_triaxial(p)
    assert np.array_equal(fast.acc_ms2, slow.acc_ms2) and fast.notes == slow.notes and fast.rate_hz == slow.rate_hz
    assert fast.clock_start_s == slow.clock_start_s


def test_a_bad_cell_deep_in_a_long_file_is_named_by_its_line(tmp_path: Path) -> None:
    ride = phone_ride(10.0, 198.0, seed=11)
    p = write_phone_acc(tmp_path / "r.csv", ride)
    lines = p.read_text().splitlines()
    lines[1499] = lines[1499].replace(";", ";x", 2)
    p.write_text("\n".join(lines) + "\n")
    with pytest.raises(RecordingFormatError) as e:
        read_triaxial(p)
    assert e.value.row == 1500 and "line 1500" in str(e.value)


def test_band_honesty_a_116_hz_export_resampled_to_200_hz_stays_band_limited(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    ride = phone_ride(20.0, 116.0, jitter_frac=0.003, seed=12)
    p = write_phone_acc(tmp_path / "r.csv", ride)
    assert main(["-q", "comfort", str(p), "--resample-hz", "200", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    v = doc["axes"]["vertical"]
    assert v["iso2631_value"] is False and "a_w_ms2" not in v and v["source_rate_hz"] == pytest.approx(116.0, rel=1e-6)
    assert v["band_hz"][1] < 58.0 and "a_v_band_limited_ms2" in doc["vector_sum"]
    # The one-channel reader keeps the label too.
    assert main(["-q", "comfort", str(p), "--column", "AccZ", "--resample-hz", "200", "--json"]) == 0
    one = json.loads(capsys.readouterr().out)["channel"]
    assert one["iso2631_value"] is False and one["band_hz"][1] < 58.0 and "resampled to 200 Hz" in one["note"]
