"""``escooter rides`` over a folder of twenty simulated rides with a broken one, in two processes.

Every good ride is mapped, the broken one is reported and skipped (its record says why), the cell
map is written, and ``--resume`` recomputes nothing: no per-ride file is rewritten (their
modification times are unchanged) and the JSON document counts 0 computed.
"""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest

import escooter_rs as es
from escooter_rs.cli.main import main
from escooter_rs.ride.synthetic import write_simulated_ride

N_GOOD = 19
#: Four streets from one corner (heading in degrees, ISO 8608 class), each ridden by several riders at their own speeds.
STREETS = ((30.0, "A"), (120.0, "B"), (210.0, "A"), (300.0, "C"))


@pytest.fixture(scope="module")
def city(tmp_path_factory):
    root = tmp_path_factory.mktemp("city") / "rides"
    for k in range(N_GOOD):
        heading, road = STREETS[k % 4]
        v = 5.0 + (k % 3)
        write_simulated_ride(
            root / f"ride{k:02d}",
            road_class=road,
            speeds_kmh=(v, v + 1.5),
            leg_m=40.0,
            seed=1000 + k % 4,
            heading_deg=heading,
            gyro=False,
        )
    broken = root / "ride99"
    broken.mkdir()
    (broken / "ride99_Acc.csv").write_text("Sensor: bmi160 Accelerometer Non-wakeup\nVendor: BOSCH\n")
    (broken / "ride99_GNSS.csv").write_text(
        "TimestampGNSS [ns]; UTC time [ms]; Lat [deg]; Lon [deg]; Height [m]; Speed [m/s]; Heading [deg]\n"
    )
    return root


def test_city_maps_every_good_ride_skips_the_broken_and_resumes_without_recomputing(city, tmp_path, capsys):
    out = tmp_path / "map"
    assert main(["rides", str(city), "--out", str(out), "--jobs", "2", "--json", "-"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["rides"] == N_GOOD + 1 and doc["computed"] == N_GOOD + 1
    assert len(doc["mapped"]) == N_GOOD
    assert [f["ride"] for f in doc["failed"]] == ["ride99"] and "ride99_Acc.csv" in doc["failed"][0]["error"]
    rides = pd.read_csv(out / "rides.csv")
    assert (rides.set_index("ride").loc["ride99", "status"]) == "failed"
    cells = pd.read_csv(out / "cells.csv")
    assert cells["n_rides"].max() >= 4 and cells["n_segments"].sum() > 0
    # Streets ridden at 5-8 km/h: the speed exponent is fitted within cells, from the data.
    fit = doc["speed_exponent"]
    assert fit["method"] == "within cells" and fit["ci95"][0] < fit["exponent"] < fit["ci95"][1]
    # Each street's cells (told by their bearing from the corner, away from it) carry its road's roughness.
    k = 6_371_008.8 * np.pi / 180
    dx = (cells["lon_deg"] + 111.6414) * k * np.cos(np.radians(40.2447))
    dy = (cells["lat_deg"] - 40.2447) * k
    bearing = np.degrees(np.arctan2(dx, dy)) % 360
    for heading, road in STREETS:
        on = (np.abs((bearing - heading + 180) % 360 - 180) < 20) & (np.hypot(dx, dy) > 15) & cells["gd_n0_m3"].notna()
        assert on.sum() >= 3
        gd = float(np.median(cells.loc[on, "gd_n0_m3"]))
        assert 0.5 < gd / es.Iso8608Road(road).gd_n0 < 2.0, (heading, road, gd)
    for name in ("cells.geojson", "cells.parquet", "city.html"):
        assert (out / name).is_file()
    stamps = {p.name: p.stat().st_mtime_ns for p in (out / "rides").iterdir()}
    assert len(stamps) == 2 * N_GOOD + 1  # a table and a record per good ride, a record for the broken one
    assert main(["rides", str(city), "--out", str(out), "--jobs", "2", "--resume", "--json", "-"]) == 0
    again = json.loads(capsys.readouterr().out)
    assert again["computed"] == 0 and again["kept"] == N_GOOD + 1
    assert {p.name: p.stat().st_mtime_ns for p in (out / "rides").iterdir()} == stamps
    pd.testing.assert_frame_equal(pd.read_csv(out / "cells.csv"), cells)
