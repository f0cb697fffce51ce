"""Reading recordings and the ``escooter comfort`` command."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

import escooter_rs as es
from escooter_rs.cli.main import main
from reference.paths import shared_or_packaged

EXAMPLE = shared_or_packaged("ex01", "m01") / "run1.csv"
HEADER = "t_s,front_hub_az,rear_hub_az,deck_az,handlebar_az"


def _write_case_csv(path: Path, fs_hz: float, deck: np.ndarray) -> Path:
    t = np.arange(deck.size) / fs_hz
    rows = [HEADER] + [f"{ti:.3f},0.0,0.0,{d:.6f},0.0" for ti, d in zip(t, deck)]
    path.write_text("\n".join(rows) + "\n")
    return path


def test_read_case_csv_derives_fs_from_time_column(tmp_path: Path) -> None:
    deck = np.sin(np.arange(2000) * 0.1)
    rec = es.read_recording(_write_case_csv(tmp_path / "run.csv", 500.0, deck), "deck_az", keep_dc=True)
    assert rec.fs_hz == pytest.approx(500.0, rel=1e-9)
    np.testing.assert_allclose(rec.a_ms2, deck, atol=1e-6)


def test_example_recording_reads_at_its_case_sample_rate() -> None:
    case = json.loads((EXAMPLE.parent / "case.json").read_text())
    fs_case = next(r["sample_rate_hz"] for r in case["runs"] if r["data"] == EXAMPLE.name)
    rec = es.read_recording(EXAMPLE, "deck_az")
    assert rec.fs_hz == pytest.approx(fs_case, rel=1e-6)


def test_missing_column_names_file_and_column(tmp_path: Path) -> None:
    p = _write_case_csv(tmp_path / "r.csv", 500.0, np.zeros(10))
    with pytest.raises(es.RecordingFormatError) as e:
        es.read_recording(p, "seat_az")
    assert e.value.file == str(p) and e.value.column == "seat_az" and "deck_az" in str(e.value)


def test_non_increasing_time_names_the_row(tmp_path: Path) -> None:
    p = tmp_path / "r.csv"
    p.write_text(f"{HEADER}\n0.000,0,0,0.1,0\n0.002,0,0,0.1,0\n0.002,0,0,0.1,0\n0.006,0,0,0.1,0\n")
    with pytest.raises(es.RecordingFormatError) as e:
        es.read_recording(p, "deck_az")
    assert e.value.row == 4 and e.value.column == "t_s" and "duplicate time stamp" in str(e.value)


def test_non_uniform_time_is_refused(tmp_path: Path) -> None:
    p = tmp_path / "r.csv"
    p.write_text(f"{HEADER}\n0.000,0,0,0.1,0\n0.002,0,0,0.1,0\n0.004,0,0,0.1,0\n0.009,0,0,0.1,0\n0.011,0,0,0.1,0\n")
    with pytest.raises(es.RecordingFormatError) as e:
        es.read_recording(p, "deck_az")
    assert e.value.row == 5


@pytest.mark.parametrize("cell", ["nan", "inf", "-inf", "abc", ""])
def test_bad_sample_names_row_and_column(tmp_path: Path, cell: str) -> None:
    p = tmp_path / "r.csv"
    p.write_text(f"{HEADER}\n0.000,0,0,0.1,0\n0.002,0,0,{cell},0\n0.004,0,0,0.1,0\n")
    with pytest.raises(es.RecordingFormatError) as e:
        es.read_recording(p, "deck_az")
    assert (e.value.file, e.value.column, e.value.row) == (str(p), "deck_az", 3)


def test_fs_given_ignores_time_and_low_fs_is_refused_by_comfort(tmp_path: Path) -> None:
    p = tmp_path / "r.csv"
    p.write_text("a\n" + "\n".join(str(v) for v in np.zeros(50)) + "\n")
    rec = es.read_recording(p, "a", fs_hz=100.0)
    assert rec.fs_hz == 100.0 and rec.t_s is None
    with pytest.raises(es.ParameterError) as e:
        es.comfort(rec.a_ms2, rec.fs_hz)
    assert e.value.parameter == "fs_hz"
    with pytest.raises(es.RecordingFormatError):
        es.read_recording(p, "a")  # no t_s column and no fs


def test_cli_json_has_exactly_the_issue_keys(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    fs = 500.0
    t = np.arange(int(10 * fs)) / fs
    p = _write_case_csv(tmp_path / "r.csv", fs, 0.8 * np.sin(2 * np.pi * 5 * t))
    assert main(["comfort", str(p), "--column", "deck_az", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert list(out) == [
        "a_w_ms2",
        "mtvv_ms2",
        "vdv_ms175",
        "crest_factor",
        "comfort_classes",
        "colour",
        "weighting",
        "fs_hz",
    ]
    direct = es.comfort(es.read_recording(p, "deck_az").a_ms2, fs)
    assert out["a_w_ms2"] == pytest.approx(direct.a_w_ms2) and out["fs_hz"] == pytest.approx(fs)
    assert out["comfort_classes"] == list(direct.comfort_classes) and out["weighting"] == "Wk"


def test_cli_plot_and_text(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    pytest.importorskip("matplotlib")
    fs = 200.0
    p = _write_case_csv(tmp_path / "r.csv", fs, np.random.default_rng(0).normal(size=1000))
    png = tmp_path / "out.png"
    assert main(["comfort", str(p), "--weighting", "Wd", "--plot", str(png)]) == 0
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "a_w" in capsys.readouterr().out


def test_cli_errors_exit_2_with_a_message(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    p = _write_case_csv(tmp_path / "r.csv", 500.0, np.zeros(100))
    assert main(["comfort", str(p), "--column", "nope"]) == 2
    assert "nope" in capsys.readouterr().err
    # Below the 200 Hz Wk needs: a band-limited figure, marked (tests/unit/recording/test_recording_formats.py).
    assert main(["comfort", str(p), "--fs-hz", "150"]) == 0
    assert "NOT ISO 2631-1" in capsys.readouterr().out
    assert main(["comfort", str(p), "--fs-hz", "-1"]) == 2
    err = capsys.readouterr().err
    assert "--fs-hz" in err and "fs_hz" not in err, "the CLI names its option, not the Python parameter"
    assert main(["comfort", str(p), "--weighting", "Wz"]) == 2


def test_a_dropped_sample_at_1_khz_is_caught(tmp_path: Path) -> None:
    t = np.r_[np.arange(10), np.arange(11, 20)] / 1000.0
    p = tmp_path / "r.csv"
    p.write_text(HEADER + "\n" + "\n".join(f"{ti:.3f},0,0,0.1,0" for ti in t) + "\n")
    with pytest.raises(es.RecordingFormatError) as e:
        es.read_recording(p, "deck_az")
    assert e.value.row == 12
