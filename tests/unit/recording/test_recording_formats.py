"""One recording (500 Hz, a_w ≈ 5.46 m/s²) written the ways phone apps and loggers write it.

Each variant is generated here and must give the canonical a_w (read from the plain
``t_s,deck_az`` file), or be refused with a message naming the problem and the fix. The
canonical a_w itself is checked against the multisine's closed form Σ (A_i |Wk(f_i)|)² / 2.
"""

from __future__ import annotations

import datetime as dt
import json
import logging
from pathlib import Path

import numpy as np
import pytest

import escooter_rs as es
from escooter_rs.cli.main import main
from escooter_rs.recording import read_recording, read_recordings, read_table

FS = 500.0
DUR = 12.0
FREQS = np.array([1.6, 2.5, 4.0, 5.0, 6.3, 8.0, 12.5, 20.0, 31.5])
G = 9.80665


def _signal() -> tuple[np.ndarray, np.ndarray, float]:
    t = np.arange(int(DUR * FS)) / FS
    rng = np.random.default_rng(14)
    amp = np.ones(FREQS.size)
    w = es.weighting_magnitude(FREQS, "Wk")
    amp *= 5.46 / np.sqrt(np.sum((amp * w) ** 2) / 2)  # closed-form a_w = 5.46 m/s²
    ph = rng.uniform(0, 2 * np.pi, FREQS.size)
    a = np.sum(amp[:, None] * np.sin(2 * np.pi * FREQS[:, None] * t + ph[:, None]), axis=0)
    return t, a, float(np.sqrt(np.sum((amp * w) ** 2) / 2))


T, A, AW_CLOSED = _signal()


def _write(
    path: Path, header: str, rows: list[str], *, pre: str = "", enc: str = "utf-8", bom: bool = False, eol: str = "\n"
) -> Path:
    text = pre + header + eol + eol.join(rows) + eol
    data = text.encode(enc)
    path.write_bytes((b"\xef\xbb\xbf" if bom else b"") + data)
    return path


def _rows(t_cells: list[str], a: np.ndarray = A, sep: str = ",", dec: str = ".", fmt: str = "{:.6f}") -> list[str]:
    return [f"{tc}{sep}{fmt.format(v).replace('.', dec)}" for tc, v in zip(t_cells, a)]


def _t(fmt: str = "{:.4f}", scale: float = 1.0, offset: float = 0.0) -> list[str]:
    return [fmt.format(offset + ti * scale) for ti in T]


@pytest.fixture(scope="module")
def canonical(tmp_path_factory: pytest.TempPathFactory) -> float:
    p = _write(tmp_path_factory.mktemp("c") / "c.csv", "t_s,deck_az", _rows(_t()))
    r = read_recording(p, "deck_az")
    a_w = es.comfort(r.a_ms2, r.fs_hz).a_w_ms2
    return float(a_w)


def _aw(rec: es.Recording) -> float:
    return float(es.comfort(rec.a_ms2, rec.fs_hz).a_w_ms2)


def test_canonical_a_w_matches_the_multisine_closed_form(canonical: float) -> None:
    # Settling of the 0.4 Hz high pass in 12 s: within 2 %.
    assert canonical == pytest.approx(AW_CLOSED, rel=0.02)
    assert AW_CLOSED == pytest.approx(5.46, rel=1e-9)


LAYOUTS = {
    "semicolon_decimal_comma": dict(
        header="t_s;deck_az",
        rows=lambda: _rows([c.replace(".", ",") for c in _t()], sep=";", dec=","),
        notes=["semicolon", "comma"],
    ),
    "tab_decimal_comma": dict(
        header="t_s\tdeck_az",
        rows=lambda: _rows([c.replace(".", ",") for c in _t()], sep="\t", dec=","),
        notes=["tab", "comma"],
    ),
    "tab_decimal_point": dict(header="t_s\tdeck_az", rows=lambda: _rows(_t(), sep="\t"), notes=["tab"]),
    "bom": dict(header="t_s,deck_az", rows=lambda: _rows(_t()), bom=True, notes=["byte-order mark"]),
    "crlf_quoted_units": dict(
        header='"t_s","deck_az (m/s^2)"', rows=lambda: _rows(_t()), eol="\r\n", notes=["m/s2 (from the header)"]
    ),
    "preamble": dict(
        header="t_s,deck_az",
        rows=lambda: _rows(_t()),
        pre="Device: Pixel 7\nApp: SensorLog 3.1\nSample rate: 500 Hz\n\n",
        notes=["3 preamble line(s)"],
    ),
    "comments": dict(
        header="t_s,deck_az",
        rows=lambda: _rows(_t()),
        pre="# phyphox export\n# 2026-05-01\n",
        notes=["2 comment line(s)"],
    ),
    "latin1_header": dict(
        header="Zeit [s];Beschl. z [m/s²]",
        rows=lambda: _rows([c.replace(".", ",") for c in _t()], sep=";", dec=","),
        enc="latin-1",
        notes=["Latin-1"],
        column="Beschl. z",
    ),
    "trailing_separator": dict(header="t_s,deck_az,", rows=lambda: [r + "," for r in _rows(_t())], notes=[]),
}


@pytest.mark.parametrize("name", list(LAYOUTS))
def test_layouts_give_the_canonical_a_w_and_say_what_was_assumed(tmp_path: Path, canonical: float, name: str) -> None:
    spec = LAYOUTS[name]
    p = _write(
        tmp_path / f"{name}.csv",
        spec["header"],
        spec["rows"](),
        pre=spec.get("pre", ""),
        enc=spec.get("enc", "utf-8"),
        bom=spec.get("bom", False),
        eol=spec.get("eol", "\n"),
    )
    rec = read_recording(p, spec.get("column", "deck_az"))
    assert rec.fs_hz == pytest.approx(FS, rel=1e-9)
    assert _aw(rec) == pytest.approx(canonical, rel=1e-6)
    text = " ".join(rec.notes)
    for word in spec["notes"]:
        assert word in text, (word, rec.notes)


def test_overrides_sep_decimal_skip_rows(tmp_path: Path, canonical: float) -> None:
    pre = "meta;1,5\nmore;2,5\n"
    p = _write(tmp_path / "o.csv", "t_s;deck_az", _rows([c.replace(".", ",") for c in _t()], sep=";", dec=","), pre=pre)
    rec = read_recording(p, "deck_az", sep=";", decimal=",", skip_rows=2)
    assert _aw(rec) == pytest.approx(canonical, rel=1e-6)
    assert any("--skip-rows" in n for n in rec.notes)
    # A wrong decimal override is refused naming the line, not silently misread.
    with pytest.raises(es.RecordingFormatError) as e:
        read_recording(p, "deck_az", sep=";", decimal=".", skip_rows=2)
    assert e.value.row is not None and e.value.file == str(p)


def test_ambiguous_decimal_marks_are_refused(tmp_path: Path) -> None:
    rows = [f"{i * 0.002:.3f};1,{i % 10}" for i in range(50)]
    p = _write(tmp_path / "amb.csv", "t_s;deck_az", rows)
    with pytest.raises(es.RecordingFormatError, match="--decimal"):
        read_recording(p, "deck_az")


TIMES = {
    "s_header_unit": ("t_s", _t("{:.4f}"), "s (from the header)"),
    "ms_suffix": ("time_ms", _t("{:.1f}", 1e3), "ms (from the header)"),
    "ms_parens": ("time (ms)", _t("{:.1f}", 1e3), "ms (from the header)"),
    "s_brackets": ("Time [s]", _t("{:.4f}"), "s (from the header)"),
    "us": ("t [µs]", _t("{:.0f}", 1e6), "us (from the header)"),
    "ns": ("timestamp_ns", _t("{:.0f}", 1e9), "ns (from the header)"),
    "ms_by_step": ("time", _t("{:.0f}", 1e3), "ms (no unit in the header"),
    "ns_by_step": ("time", _t("{:.0f}", 1e9), "ns (no unit in the header"),
    "s_by_step": ("time", _t("{:.4f}"), "s (no unit in the header"),
    "epoch_s": ("timestamp", _t("{:.4f}", 1.0, 1_767_225_600.0), "absolute Unix time in s"),
    "epoch_ms": ("timestamp", _t("{:.1f}", 1e3, 1_767_225_600_000.0), "absolute Unix time in ms"),
    "epoch_ns": (
        "timestamp",
        [str(1_767_225_600_000_000_000 + round(ti * 1e9)) for ti in T],
        "absolute Unix time in ns",
    ),
}


@pytest.mark.parametrize("name", list(TIMES))
def test_time_units_give_the_canonical_rate_and_say_how(tmp_path: Path, canonical: float, name: str) -> None:
    head, cells, how = TIMES[name]
    p = _write(tmp_path / f"{name}.csv", f"{head},deck_az", _rows(cells))
    rec = read_recording(p, "deck_az")
    assert rec.fs_hz == pytest.approx(FS, rel=1e-9)
    assert _aw(rec) == pytest.approx(canonical, rel=1e-6)
    assert any(how in n for n in rec.notes), rec.notes


def _clock(ti: float, style: str) -> str:
    base = dt.datetime(2026, 5, 1, 23, 59, 55)  # crosses midnight
    x = base + dt.timedelta(seconds=ti)
    ms = round(x.microsecond / 1000)
    if style == "hh:mm:ss:ms":
        return f"{x:%H:%M:%S}:{ms:03d}"
    if style == "hh:mm:ss.fff":
        return f"{x:%H:%M:%S}.{ms:03d}"
    return f"{x:%Y-%m-%dT%H:%M:%S}.{ms:03d}Z"


@pytest.mark.parametrize("style", ["hh:mm:ss:ms", "hh:mm:ss.fff", "iso8601"])
def test_clock_times(tmp_path: Path, canonical: float, style: str) -> None:
    cells = [_clock(ti, style) for ti in T]
    p = _write(tmp_path / "clock.csv", "time,deck_az", _rows(cells))
    rec = read_recording(p, "deck_az")
    assert rec.fs_hz == pytest.approx(FS, rel=1e-9)
    assert _aw(rec) == pytest.approx(canonical, rel=1e-6)
    assert rec.t_s is not None and rec.t_s[-1] == pytest.approx(T[-1], abs=1e-9)


def test_time_unit_override(tmp_path: Path, canonical: float) -> None:
    p = _write(tmp_path / "tu.csv", "time,deck_az", _rows(_t("{:.0f}", 1e3)))
    assert read_recording(p, "deck_az", time_unit="ms").fs_hz == pytest.approx(FS)
    # Told the wrong unit, the rate is what the user said (and stated).
    r = read_recording(p, "deck_az", time_unit="us")
    assert r.fs_hz == pytest.approx(FS * 1000) and any("--time-unit" in n for n in r.notes)


@pytest.mark.parametrize("header", ["az (g)", "az [g]", "gFz", "acc_z_g"])
def test_g_from_the_header_is_honoured(tmp_path: Path, canonical: float, header: str) -> None:
    p = _write(tmp_path / "g.csv", f"t_s,{header}", _rows(_t(), A / G + 1.0))  # in g, gravity left in
    rec = read_recording(p, header)
    assert rec.unit == "g" and not rec.warnings
    assert rec.dc_removed_ms2 == pytest.approx(G + np.mean(A), rel=1e-6)
    assert _aw(rec) == pytest.approx(canonical, rel=1e-5)


def test_g_without_a_unit_warns_loudly_and_units_g_fixes_it(
    tmp_path: Path, canonical: float, caplog: pytest.LogCaptureFixture
) -> None:
    p = _write(tmp_path / "g.csv", "t_s,az", _rows(_t(), A / G + 1.0, fmt="{:.7f}"))
    with caplog.at_level(logging.WARNING):
        rec = read_recording(p, "az")
    assert rec.warnings and "LOOKS LIKE g" in rec.warnings[0] and "--units g" in rec.warnings[0]
    assert any("LOOKS LIKE g" in r.message for r in caplog.records)
    fixed = read_recording(p, "az", units="g")
    assert not fixed.warnings and _aw(fixed) == pytest.approx(canonical, rel=1e-5)
    # --units m/s2 confirms the values and silences the warning (and the a_w is then 9.81 x lower).
    confirmed = read_recording(p, "az", units="m/s2")
    assert not confirmed.warnings and _aw(confirmed) == pytest.approx(canonical / G, rel=1e-5)


def test_g_without_gravity_and_without_a_unit_warns(tmp_path: Path) -> None:
    quiet = 0.05 * A / np.std(A)  # 0.05 RMS: a ride in g with gravity removed
    p = _write(tmp_path / "g0.csv", "t_s,az", _rows(_t(), quiet, fmt="{:.7f}"))
    assert read_recording(p, "az").warnings
    # A real m/s² ride does not warn.
    p2 = _write(tmp_path / "ms2.csv", "t_s,az", _rows(_t()))
    assert not read_recording(p2, "az").warnings


def test_gravity_left_in_is_removed_by_default_and_kept_on_request(tmp_path: Path, canonical: float) -> None:
    p = _write(tmp_path / "grav.csv", "t_s,deck_az", _rows(_t(), A + G))
    rec = read_recording(p, "deck_az")
    assert _aw(rec) == pytest.approx(canonical, rel=1e-6)
    assert any("removed before weighting" in n for n in rec.notes)
    # A quiet ride (a_w ~0.27 m/s²) with gravity kept: the weighting's high pass rings on the
    # 9.81 m/s² step at the start, a_w and MTVV grow (the silent error).
    quiet = _write(tmp_path / "quiet.csv", "t_s,deck_az", _rows(_t(), 0.05 * A + G))
    removed = read_recording(quiet, "deck_az")
    kept = read_recording(quiet, "deck_az", keep_dc=True)
    assert kept.dc_removed_ms2 is None and any("--keep-dc" in n for n in removed.notes)
    r0, r1 = es.comfort(removed.a_ms2, FS), es.comfort(kept.a_ms2, FS)
    assert r0.a_w_ms2 == pytest.approx(0.05 * canonical, rel=1e-3)
    assert r1.a_w_ms2 > 1.5 * r0.a_w_ms2 and r1.mtvv_ms2 > 3 * r0.mtvv_ms2


@pytest.mark.parametrize("kind", ["duplicate", "gap", "jitter", "back"])
def test_irregular_time_is_refused_with_the_line_and_a_suggestion(tmp_path: Path, kind: str) -> None:
    t = T.copy()
    if kind == "duplicate":
        t[100] = t[99]
    elif kind == "gap":
        t = np.delete(t, range(200, 210))
    elif kind == "jitter":
        t = t + np.random.default_rng(1).uniform(-0.4, 0.4, t.size) / FS
    else:
        t[300] = t[290]
    p = _write(tmp_path / f"{kind}.csv", "t_s,deck_az", _rows([f"{v:.6f}" for v in t], A[: t.size]))
    with pytest.raises(es.RecordingFormatError) as e:
        read_recording(p, "deck_az")
    msg = str(e.value)
    assert e.value.row is not None and f"line {e.value.row}" in msg and e.value.column == "t_s"
    expect_row = {"duplicate": 102, "gap": 202, "back": 302}.get(kind)
    if expect_row:
        assert e.value.row == expect_row
    assert ("--resample-hz" in msg) or ("split" in msg)


def test_resample_puts_jittered_stamps_on_a_grid(tmp_path: Path, canonical: float) -> None:
    rng = np.random.default_rng(2)
    t = T + rng.uniform(-0.3, 0.3, T.size) / FS
    t[0] = 0.0
    a = np.interp(t, T, A)  # the same signal sampled at the jittered instants (fine enough: 31.5 Hz << 500 Hz)
    fine_t = np.arange(int(DUR * FS * 20)) / (FS * 20)
    a = np.interp(t, fine_t, np.interp(fine_t, T, A))
    p = _write(tmp_path / "jit.csv", "t_s,deck_az", _rows([f"{v:.6f}" for v in t], a))
    rec = read_recording(p, "deck_az", resample_hz=FS)
    assert rec.fs_hz == FS and any("cubic spline" in n for n in rec.notes)
    assert _aw(rec) == pytest.approx(canonical, rel=0.01)


def test_resample_averages_duplicates_and_refuses_long_gaps(tmp_path: Path) -> None:
    t = T.copy()
    t[100] = t[99]
    p = _write(tmp_path / "dup.csv", "t_s,deck_az", _rows([f"{v:.6f}" for v in t]))
    rec = read_recording(p, "deck_az", resample_hz=FS)
    assert any("averaged" in n for n in rec.notes)
    t2 = np.delete(T, range(200, 220))
    p2 = _write(tmp_path / "gap.csv", "t_s,deck_az", _rows([f"{v:.6f}" for v in t2], A[: t2.size]))
    with pytest.raises(es.RecordingFormatError) as e:
        read_recording(p2, "deck_az", resample_hz=FS)
    assert e.value.row == 202 and "4 median steps" in str(e.value)
    assert read_recording(p2, "deck_az", resample_hz=FS, max_gap_s=0.05).fs_hz == FS


def test_resample_to_a_lower_rate_decimates(tmp_path: Path, canonical: float) -> None:
    p = _write(tmp_path / "c.csv", "t_s,deck_az", _rows(_t()))
    rec = read_recording(p, "deck_az", resample_hz=250.0)
    assert rec.fs_hz == 250.0 and any("resample_poly" in n for n in rec.notes)
    assert _aw(rec) == pytest.approx(canonical, rel=0.01)


def test_headerless_file_by_index_and_fs(tmp_path: Path, canonical: float) -> None:
    p = tmp_path / "nohdr.txt"
    p.write_text("\n".join(f"{v:.6f}" for v in A) + "\n")
    rec = read_recording(p, 1, fs_hz=FS, time_column=None)
    assert _aw(rec) == pytest.approx(canonical, rel=1e-6)


def test_several_columns_share_the_time_base(tmp_path: Path) -> None:
    rows = [f"{ti:.4f},{0.5 * v:.6f},{0.2 * v:.6f},{v:.6f}" for ti, v in zip(T, A)]
    p = _write(tmp_path / "xyz.csv", "t_s,ax,ay,az", rows)
    x, y, z = read_recordings(p, ["ax", "ay", "az"])
    assert x.fs_hz == y.fs_hz == z.fs_hz == pytest.approx(FS)
    np.testing.assert_allclose(x.a_ms2, 0.5 * z.a_ms2, atol=1e-6)


def test_read_table_for_other_readers(tmp_path: Path) -> None:
    p = _write(
        tmp_path / "t.csv",
        "t_s;deck_az",
        _rows([c.replace(".", ",") for c in _t()], sep=";", dec=","),
        pre="Device: x\n",
    )
    tab = read_table(p)
    assert tab.header == ("t_s", "deck_az") and tab.layout.sep == ";" and tab.layout.decimal == ","
    assert tab.lines[0] == 3 and tab.numbers("deck_az")[0] == pytest.approx(A[0], abs=1e-6)


# --- the command line -----------------------------------------------------------


def test_cli_stdin_and_several_files(
    tmp_path: Path, canonical: float, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    import io
    import sys

    p = _write(tmp_path / "a.csv", "t_s;deck_az", _rows([c.replace(".", ",") for c in _t()], sep=";", dec=","))
    q = _write(tmp_path / "b.csv", "time_ms,deck_az", _rows(_t("{:.1f}", 1e3)))
    monkeypatch.setattr(sys, "stdin", io.TextIOWrapper(io.BytesIO(p.read_bytes())))
    assert main(["comfort", "-", str(q), "--json"]) == 0
    docs = json.loads(capsys.readouterr().out)
    assert [d["file"] for d in docs] == ["<stdin>", str(q)]
    for d in docs:
        assert d["channel"]["a_w_ms2"] == pytest.approx(canonical, rel=1e-6)


def test_cli_text_says_what_was_assumed(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    p = _write(
        tmp_path / "a.csv", "time;deck_az", _rows([f"{ti * 1e3:.0f}" for ti in T], sep=";", dec=","), pre="Device: x\n"
    )
    assert main(["comfort", str(p)]) == 0
    out = capsys.readouterr().out
    for word in ("semicolon", "comma", "preamble", "ms (no unit in the header", "removed before weighting", "a_w"):
        assert word in out, word


def test_cli_axes_vector_sum_with_k_factors(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    rows = [f"{ti:.4f},{0.5 * v:.6f},{0.2 * v:.6f},{v:.6f}" for ti, v in zip(T, A)]
    p = _write(tmp_path / "xyz.csv", "t_s,ax,ay,az", rows)
    assert main(["comfort", str(p), "--axes", "x=ax,y=ay,z=az", "--k-factors", "health", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    ax = d["axes"]
    assert ax["x"]["weighting"] == "Wd" and ax["z"]["weighting"] == "Wk"
    expect = np.sqrt((1.4 * ax["x"]["a_w_ms2"]) ** 2 + (1.4 * ax["y"]["a_w_ms2"]) ** 2 + ax["z"]["a_w_ms2"] ** 2)
    assert d["vector_sum"]["a_v_ms2"] == pytest.approx(expect, rel=1e-9)
    # Independent check of one axis: Wd of x from the array API.
    x = read_recording(p, "ax")
    assert ax["x"]["a_w_ms2"] == pytest.approx(es.comfort(x.a_ms2, FS, "Wd").a_w_ms2, rel=1e-9)


def test_cli_100_hz_wk_gives_a_marked_band_limited_figure(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    t = np.arange(int(20 * 100)) / 100.0
    a = 2.0 * np.sin(2 * np.pi * 6.3 * t)
    p = _write(tmp_path / "phone.csv", "t_s,az", [f"{ti:.3f},{v:.6f}" for ti, v in zip(t, a)])
    assert main(["comfort", str(p), "--json"]) == 0
    d = json.loads(capsys.readouterr().out)["channel"]
    assert d["iso2631_value"] is False and d["comfort_classes"] is None and d["colour"] is None and "a_w_ms2" not in d
    # A 6.3 Hz sine lies in the band: a_w = A |Wk(6.3)| / √2.
    assert d["a_w_band_limited_ms2"] == pytest.approx(2.0 * es.weighting_magnitude(6.3, "Wk") / np.sqrt(2), rel=0.01)
    assert d["band_hz"][1] == pytest.approx(10 ** (16 / 10) * 10 ** (1 / 20), rel=1e-9) and d["band_hz"][1] < 50
    assert main(["comfort", str(p)]) == 0
    assert "NOT ISO 2631-1" in capsys.readouterr().out


def test_cli_wf_has_no_comfort_class(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    p = _write(tmp_path / "a.csv", "t_s,deck_az", _rows(_t()))
    assert main(["comfort", str(p), "--weighting", "Wf"]) == 0
    out = capsys.readouterr().out
    assert "comfort: none" in out and "colour:" not in out


def test_cli_whole_ride_windows(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    # A quiet half then a rough half: the windows show where comfort was lost.
    a = np.where(T < DUR / 2, 0.1, 1.0) * A
    p = _write(tmp_path / "ride.csv", "t_s,deck_az", _rows(_t(), a))
    table = tmp_path / "ride_table.csv"
    assert main(["comfort", str(p), "--window-m", "5", "--speed-kmh", "18", "--ride-csv", str(table)]) == 0
    rows = table.read_text().splitlines()
    assert rows[0] == "start_s,end_s,start_m,end_m,a_w_ms2,colour"
    vals = [r.split(",") for r in rows[1:]]
    assert float(vals[0][3]) == pytest.approx(5.0, abs=0.02)  # 5 m windows at 5 m/s: 1 s each
    colours = [v[5] for v in vals]
    assert colours[1] == "green" and colours[-1] == "red"
    # Window a_w by an independent RMS of the whole-record weighting.
    y = es.frequency_weighted(read_recording(p).a_ms2, FS)
    k0, k1 = int(float(vals[-1][0]) * FS), int(round(float(vals[-1][1]) * FS))
    assert float(vals[-1][4]) == pytest.approx(np.sqrt(np.mean(y[k0:k1] ** 2)), rel=1e-3)
    if pytest.importorskip("matplotlib"):
        png = tmp_path / "ride.png"
        assert main(["comfort", str(p), "--window-s", "2", "--ride-plot", str(png)]) == 0
        assert png.read_bytes()[:4] == b"\x89PNG"
