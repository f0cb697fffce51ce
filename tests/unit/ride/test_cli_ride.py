"""``escooter ride``: its outputs, its JSON, and its refusals in the command line's terms."""

from __future__ import annotations

import json
import shutil

import pandas as pd
import pytest

from escooter_rs.cli.main import main


def test_ride_writes_table_geojson_and_page(small_ride, tmp_path, capsys):
    out = tmp_path / "out"
    assert main(["ride", str(small_ride), "--out", str(out), "--json", "-"]) == 0
    doc = json.loads(capsys.readouterr().out)
    table = pd.read_csv(out / "segments.csv")
    # 120 m in segments of 20 m (the GNSS fixes start 1.5 s in and end 0.5 s early: 5 or 6 segments).
    assert 5 <= len(table) <= 6 and len(doc["segments"]) == len(table)
    assert table["length_m"].iloc[:-1].between(19.5, 20.5).all()
    for col in (
        "a_w_ms2",
        "mtvv_ms2",
        "vdv_ms175",
        "crest_factor",
        "speed_kmh",
        "start_lat_deg",
        "colour",
        "gd_n0_m3",
        "iso8608_class",
        "caveat",
    ):
        assert col in table
    geo = json.loads((out / "segments.geojson").read_text())
    assert geo["type"] == "FeatureCollection" and len(geo["features"]) == len(table)
    f = geo["features"][0]
    assert f["geometry"]["type"] == "LineString" and len(f["geometry"]["coordinates"]) >= 2
    assert f["properties"]["colour"] in ("green", "orange", "red") and f["properties"]["stroke"].startswith("#")
    lon, lat = f["geometry"]["coordinates"][0]
    assert lat == pytest.approx(table["start_lat_deg"].iloc[0], abs=1e-6) and lon == pytest.approx(
        table["start_lon_deg"].iloc[0], abs=1e-6
    )
    page = (out / "ride.html").read_text()
    # Offline: nothing fetched from elsewhere (the SVG namespace is a name, not a fetch).
    assert "<script src" not in page and "<link" not in page and "https://" not in page
    assert abs(doc["summary"]["tilt_deg"] - 16.0) < 0.5
    if shutil.which("chromium") is None:
        pytest.skip("rendering is checked in tests/validation/test_ride_page_browser.py")


def test_segments_by_time_and_no_roughness(small_ride, tmp_path, capsys):
    out = tmp_path / "t"
    assert (
        main(["-q", "ride", str(small_ride), "--out", str(out), "--segment-s", "5", "--no-roughness", "--no-parquet"])
        == 0
    )
    table = pd.read_csv(out / "segments.csv")
    # Within one sample (5 ms) of 5 s: edges fall on samples.
    assert (table["duration_s"].iloc[:-1] - 5.0).abs().max() <= 0.0051
    assert "gd_n0_m3" not in table and not (out / "segments.parquet").exists()


@pytest.mark.parametrize(
    ("extra", "said"),
    [
        (["--segment-m", "-5"], "--segment-m"),
        (["--segment-m", "20", "--segment-s", "5"], "--segment-m or --segment-s"),
        (["--generate", "x"], "--generate"),
        (["--preset", "cano2024", "--model", "m.toml"], "--preset cannot be combined with --model"),
    ],
)
def test_bad_options_are_refused_naming_the_option(small_ride, tmp_path, capsys, extra, said):
    assert main(["ride", str(small_ride), "--out", str(tmp_path / "o"), *extra]) == 2
    assert said in capsys.readouterr().err


def test_a_ride_without_gnss_is_refused_naming_what_is_missing(small_ride, tmp_path, capsys):
    ride = tmp_path / "nognss"
    ride.mkdir()
    shutil.copy(next(small_ride.glob("*_Acc.csv")), ride / "nognss_Acc.csv")
    assert main(["ride", str(ride), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert "no GNSS (*_GNSS.csv) file" in err and str(ride) in err


def test_generate_writes_a_ride_the_command_reads(tmp_path, capsys):
    gen = tmp_path / "gen"
    assert main(["ride", "--generate", str(gen), "--speeds-kmh", "7", "--leg-m", "40", "--road-class", "A"]) == 0
    assert sorted(p.name for p in gen.iterdir()) == ["gen_Acc.csv", "gen_GNSS.csv", "gen_Gyro.csv"]
    assert main(["ride", "--speeds-kmh", "x", "--generate", str(tmp_path / "g2")]) == 2
    assert "--speeds-kmh" in capsys.readouterr().err
