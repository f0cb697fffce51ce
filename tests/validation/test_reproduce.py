"""Pins of the reproduced figures (docs/reproduction.json, made by
``escooter reproduce --out docs``): a short seeded rerun must fall inside the
confidence interval its own sample size allows around the committed mean, so
a change of the physics shows up here."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from escooter_rs.road import envelope_footprint
from escooter_rs.studies import reproduce
from escooter_rs.studies import seed000 as reproduce_seed000
from reference.paths import ROOT

PINS = ROOT / "docs" / "reproduction.json"


@pytest.fixture(scope="module")
def pinned() -> dict:
    if not PINS.exists():
        pytest.skip("docs/reproduction.json not generated")
    return json.loads(PINS.read_text())


def test_table9_reference_and_improvements_stay_inside_their_intervals(pinned: dict) -> None:
    full = pinned["seed001"]
    n_full = full["n_realisations"]
    n = 12
    short = reproduce.seed001_tables(n, full["seed"], full["n_sines"])
    for name in ("reference", "mass", "iyy", "mass+100, cogx-50, iyy+50"):
        key = "a_w_ms2" if name == "reference" else "improvement_pct"
        mean, lo, hi = full["cases"][name][key]
        # Half-width of an n-sample mean from the full run's spread (t for n − 1 dof).
        std = (hi - lo) / 2 / reproduce_t(n_full - 1) * math.sqrt(n_full)
        half = reproduce_t(n - 1) * std / math.sqrt(n)
        got = short["cases"][name][key][0]
        assert abs(got - mean) <= half + 1e-9, (name, got, mean, half)
    # The paper's 3.26 m/s² goes with the printed convention (within 15 %), not with the ISO one.
    ref = full["cases"]["reference"]["a_w_ms2"][0]
    assert abs(ref / reproduce.REFERENCE_A_W_25 - 1) < 0.15
    assert full["reference_iso"][0] / reproduce.REFERENCE_A_W_25 > 1.8


def reproduce_t(dof: int) -> float:
    from escooter_rs.sweep.stats import t_quantile_975

    return t_quantile_975(dof)


def test_seed000_impact_times(pinned: dict) -> None:
    passes = pinned["seed000_obstacles"]
    for kmh, (front, rear) in reproduce_seed000.PAPER_IMPACT_S.items():
        v = passes[f"A {kmh:g} km/h 2.5 bar biodynamic point"]
        # Seed 000: front at about 0.81 s (0.90 s at 17 km/h), rear about 0.15 s (0.17 s) later.
        assert v["t_front_s"] == pytest.approx(front, abs=0.006)
        assert v["t_rear_s"] == pytest.approx(rear, abs=0.006)
        assert v["t_rear_s"] - v["t_front_s"] == pytest.approx(0.79 / (kmh / 3.6), abs=0.001)
        # Enveloped: the block's corner (h = 10 mm up) touches the undeformed tire outline (R = 0.1 m,
        # hub δ0 above the ground) sqrt(2 R (δ0 + h) − (δ0 + h)²) ahead of the contact point.
        e = passes[f"A {kmh:g} km/h 2.5 bar biodynamic enveloped"]
        d0, _ = envelope_footprint(load_n=e["envelope_load_n"], pressure_bar=2.5)
        lead_m = math.sqrt(2 * 0.1 * (d0 + 0.010) - (d0 + 0.010) ** 2)
        assert v["t_front_s"] - e["t_front_s"] == pytest.approx(lead_m / (kmh / 3.6), abs=0.0006)


def test_seed000_passes_rerun_and_envelope_physics(pinned: dict) -> None:
    passes = pinned["seed000_obstacles"]
    again = reproduce_seed000.obstacle_passes([("A", 19.0, 2.5), ("B", 19.0, 2.5)])
    for key, v in again.items():
        # Deterministic runs: the same peaks (to round-off) as the pinned ones.
        np.testing.assert_allclose(list(v["peak_ms2"].values()), list(passes[key]["peak_ms2"].values()), rtol=1e-6)
    for name, kmh, bar in reproduce_seed000.PASSES:
        for rider in ("biodynamic", "rigid"):
            pt = passes[f"{name} {kmh:g} km/h {bar:g} bar {rider} point"]["peak_ms2"]
            en = passes[f"{name} {kmh:g} km/h {bar:g} bar {rider} enveloped"]["peak_ms2"]
            # Enveloping smooths the edges: every channel's peak is lower than over the sharp block.
            assert all(en[c] < pt[c] for c in pt), (name, kmh, bar, rider)
        bio = passes[f"{name} {kmh:g} km/h {bar:g} bar biodynamic enveloped"]["peak_ms2"]
        rig = passes[f"{name} {kmh:g} km/h {bar:g} bar rigid enveloped"]["peak_ms2"]
        # With the biodynamic rider the 11.6 kg frame meets the obstacle nearly alone: larger hub peaks.
        assert bio["front_hub_az"] > 2 * rig["front_hub_az"] and bio["rear_hub_az"] > 2 * rig["rear_hub_az"]
    # Lower pressure = longer footprint = a lower enveloped B (seed 000 §2.2): a smaller kick.
    b20 = passes["B 19 km/h 2 bar biodynamic enveloped"]["peak_ms2"]["front_hub_az"]
    b25 = passes["B 19 km/h 2.5 bar biodynamic enveloped"]["peak_ms2"]["front_hub_az"]
    assert b20 < b25


def test_seed000_road_holding_stays_inside_its_intervals(pinned: dict) -> None:
    full = pinned["seed000_road_holding"]
    n_full, n = full["n_realisations"], 6
    speeds = [10.0, 30.0]
    short = reproduce_seed000.road_holding(classes=("C",), speeds_kmh=speeds, n_realisations=n, seed=full["seed"])
    for label in ("biodynamic 2.0 bar", "rigid 2.0 bar"):
        for w in ("front", "rear"):
            for j, v in enumerate(speeds):
                mean, lo, hi = full["classes"]["C"][label][w]["dlc"][full["speeds_kmh"].index(v)]
                std = (hi - lo) / 2 / reproduce_t(n_full - 1) * math.sqrt(n_full)
                half = reproduce_t(n - 1) * std / math.sqrt(n)
                got = short["classes"]["C"][label][w]["dlc"][j][0]
                assert abs(got - mean) <= half + 1e-9, (label, w, v, got, mean, half)
    # Physics: the dynamic load grows with speed, and the rigid rider loads its wheels far more.
    bio = [x[0] for x in full["classes"]["C"]["biodynamic 2.0 bar"]["front"]["dlc"]]
    rig = [x[0] for x in full["classes"]["C"]["rigid 2.0 bar"]["front"]["dlc"]]
    assert bio[-1] > bio[0] and all(r > b for r, b in zip(rig, bio))


def test_speed_limits_fall_with_rougher_roads(pinned: dict) -> None:
    lim = pinned["seed000_speed_limits"]
    firsts = [lim[c]["first_speed_half_of_runs_lose_contact_kmh"] for c in "CDE"]
    assert all(f is not None for f in firsts)
    assert firsts == sorted(firsts, reverse=True)
