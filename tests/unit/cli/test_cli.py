"""The escooter command line over the same API."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np

import escooter_rs as es


def escooter(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "escooter_rs", *args], capture_output=True, text=True, timeout=300)


def test_simulate_writes_case_format_columns_and_prints_road_holding(tmp_path) -> None:
    out = tmp_path / "run.csv"
    r = escooter(
        "simulate",
        "--preset",
        "cano2024",
        "--speed-kmh",
        "19",
        "--road",
        "obstacle:A",
        "--duration-s",
        "3",
        "--out",
        str(out),
        "--json",
    )
    assert r.returncode == 0, r.stderr
    report = json.loads(r.stdout)
    assert set(report["road_holding"]) == {"front", "rear"}
    for wheel in report["road_holding"].values():
        assert {"dynamic_load_coefficient", "contact_loss_share", "min_force_n", "static_load_n"} <= set(wheel)
    header = out.read_text().splitlines()[0].split(",")
    assert header[:7] == [
        "t_s",
        "front_hub_az",
        "rear_hub_az",
        "deck_az",
        "handlebar_az",
        "front_tire_force_n",
        "rear_tire_force_n",
    ]
    data = np.loadtxt(out, delimiter=",", skiprows=1)
    assert data.shape[0] == 3001
    # Same numbers as the Python API.
    api = es.simulate(es.preset("cano2024"), es.obstacle("A"), speed_kmh=19, duration_s=3)
    np.testing.assert_allclose(data[:, 3], api["deck_az"], rtol=1e-8, atol=1e-8)
    assert report["road_holding"]["front"]["min_force_n"] == api.road_holding["front"].min_force_n


def test_simulate_options_profile_biodynamic_bilateral(tmp_path) -> None:
    prof = tmp_path / "p.csv"
    x = np.linspace(-2, 20, 2201)
    np.savetxt(
        prof, np.column_stack([x, 0.005 * np.sin(2 * np.pi * x / 1.5)]), delimiter=",", header="x_m,h_m", comments=""
    )
    out = tmp_path / "r.csv"
    r = escooter(
        "simulate",
        "--preset",
        "cano2024",
        "--rider",
        "biodynamic",
        "--contact",
        "bilateral",
        "--speed-kmh",
        "12",
        "--road",
        f"profile:{prof}",
        "--duration-s",
        "1",
        "--dt-s",
        "2e-4",
        "--start-x-m",
        "1.0",
        "--out",
        str(out),
    )
    assert r.returncode == 0, r.stderr
    assert "front" in r.stdout and "DLC" in r.stdout
    assert "rider_upper_az" in out.read_text().splitlines()[0]


def test_bad_arguments_give_one_line_errors() -> None:
    r = escooter("simulate", "--speed-kmh", "19", "--road", "obstacle:Q")
    assert r.returncode == 2 and "obstacle" in r.stderr and "Traceback" not in r.stderr
    r = escooter("simulate", "--speed-kmh", "19", "--dt-s", "0.5")
    assert r.returncode == 2 and "dt_s" in r.stderr and "Traceback" not in r.stderr
