"""``escooter rides``: bad rides reported and skipped, resume recomputes nothing, the cell map."""

from __future__ import annotations

import json
import shutil

import pandas as pd

from escooter_rs.cli.main import main


def _city(small_ride, tmp_path):
    city = tmp_path / "city"
    for k in range(3):
        d = city / f"r{k}"
        d.mkdir(parents=True)
        for f in small_ride.iterdir():
            shutil.copy(f, d / f.name.replace("small", f"r{k}"))
    broken = city / "broken"
    broken.mkdir()
    (broken / "broken_Acc.csv").write_text(
        "Sensor: x\nVendor: y\nTimestampAcc [ns]; AccX [m/s^2]; AccY [m/s^2]; AccZ [m/s^2]\n"
    )
    (broken / "broken_GNSS.csv").write_text("")
    return city


def test_rides_skip_the_broken_one_and_resume_recomputes_nothing(small_ride, tmp_path, capsys):
    city = _city(small_ride, tmp_path)
    out = tmp_path / "map"
    assert main(["rides", str(city), "--out", str(out), "--jobs", "1", "--json", "-"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["computed"] == 4 and doc["kept"] == 0
    assert sorted(doc["mapped"]) == ["r0", "r1", "r2"]
    assert [f["ride"] for f in doc["failed"]] == ["broken"]
    cells = pd.read_csv(out / "cells.csv")
    # The same street three times: every cell is passed by the three rides.
    assert (cells["n_rides"] == 3).all()
    geo = json.loads((out / "cells.geojson").read_text())
    assert {f["geometry"]["type"] for f in geo["features"]} == {"Polygon"} and len(geo["features"]) == len(cells)
    assert (out / "city.html").is_file()
    records = sorted((out / "rides").glob("*"))
    stamps = {p.name: p.stat().st_mtime_ns for p in records}
    # Again without --resume: refused, naming --resume.
    assert main(["rides", str(city), "--out", str(out), "--jobs", "1"]) == 2
    assert "--resume" in capsys.readouterr().err
    assert main(["rides", str(city), "--out", str(out), "--jobs", "1", "--resume", "--json", "-"]) == 0
    doc2 = json.loads(capsys.readouterr().out)
    assert doc2["computed"] == 0 and doc2["kept"] == 4
    assert {p.name: p.stat().st_mtime_ns for p in sorted((out / "rides").glob("*"))} == stamps
    pd.testing.assert_frame_equal(pd.read_csv(out / "cells.csv"), cells)
    # A changed setting changes the fingerprint: every ride is computed again.
    assert (
        main(["rides", str(city), "--out", str(out), "--jobs", "1", "--resume", "--segment-m", "30", "--json", "-"])
        == 0
    )
    assert json.loads(capsys.readouterr().out)["computed"] == 4


def test_no_ride_readable_is_an_error(tmp_path, capsys):
    d = tmp_path / "only" / "bad"
    d.mkdir(parents=True)
    (d / "bad_Acc.csv").write_text("")
    assert main(["rides", str(tmp_path / "only"), "--out", str(tmp_path / "o"), "--jobs", "1"]) == 2
    assert "none of the 1 rides could be read" in capsys.readouterr().err
