"""``escooter rides --scheduler``: the rides run on a Dask cluster (a 2-worker LocalCluster on loopback)
give the same cell map as local processes, and a bad ride is reported there too."""

from __future__ import annotations

import json
import shutil

import pandas as pd
import pytest

from escooter_rs.cli.main import main
from escooter_rs.ride.synthetic import write_simulated_ride

distributed = pytest.importorskip("distributed")


def test_rides_on_dask_equal_the_local_run(dask_cluster, tmp_path, capsys):
    city = tmp_path / "rides"
    for k in range(3):
        write_simulated_ride(city / f"r{k}", road_class="B", speeds_kmh=(6.0 + k,), leg_m=40.0, seed=k, gyro=False)
    (city / "bad").mkdir()
    shutil.copy(next((city / "r0").glob("*_GNSS.csv")), city / "bad" / "bad_GNSS.csv")
    (city / "bad" / "bad_Acc.csv").write_text("")
    assert main(["rides", str(city), "--out", str(tmp_path / "local"), "--jobs", "1", "--json", "-"]) == 0
    local = json.loads(capsys.readouterr().out)
    assert (
        main(
            [
                "rides",
                str(city),
                "--out",
                str(tmp_path / "dask"),
                "--scheduler",
                dask_cluster.scheduler_address,
                "--json",
                "-",
            ]
        )
        == 0
    )
    on_dask = json.loads(capsys.readouterr().out)
    assert on_dask["computed"] == 4 and [f["ride"] for f in on_dask["failed"]] == ["bad"]
    assert sorted(on_dask["mapped"]) == sorted(local["mapped"])
    pd.testing.assert_frame_equal(
        pd.read_csv(tmp_path / "dask" / "cells.csv"), pd.read_csv(tmp_path / "local" / "cells.csv")
    )


def test_unreachable_scheduler_is_refused_naming_it(tmp_path, capsys):
    (tmp_path / "r").mkdir()
    write_simulated_ride(tmp_path / "r" / "a", speeds_kmh=(6.0,), leg_m=30.0, gyro=False)
    assert main(["rides", str(tmp_path / "r"), "--out", str(tmp_path / "o"), "--scheduler", "tcp://127.0.0.1:9"]) == 2
    assert "the Dask scheduler at tcp://127.0.0.1:9 did not answer" in capsys.readouterr().err
