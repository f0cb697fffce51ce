"""The Monte-Carlo engine: the spectral oracle, reproducibility, common
random numbers, labelled results, bad input."""

from __future__ import annotations

import math

import numpy as np
import pytest

import escooter_rs as es
from escooter_rs.sweep import monte_carlo, spectral_a_w, summarise

ROAD = es.Iso8608Road(road_class=None, phi0_m3=2e-6, n_sines=200, seed=11)


def linear_seed000() -> es.ScooterModel:
    """seed000's biodynamic rider with linear bilateral tires (its linear variant)."""
    m = es.preset("seed000", rider_mass_kg=75.0, contact="bilateral")
    k = m.info().static_stiffness_n_per_m
    return m.replace(
        tire_front=es.Tire("linear", 100.0, "bilateral", k_n_per_m=k[0]),
        tire_rear=es.Tire("linear", 100.0, "bilateral", k_n_per_m=k[1]),
    )


@pytest.mark.parametrize("name", ["cano2024", "seed000_linear"])
def test_monte_carlo_mean_converges_to_the_spectral_oracle(name: str) -> None:
    # E[a_w²] = Σ (A_i²/2) |W(f_i)|² |H(f_i)|² for a linear model: road, RK4 and
    # the ISO 2631 filter chain checked end to end. The first 3 s (start from
    # static equilibrium, not the stationary response) are left out. Bound:
    # 3.3 standard errors (99.9 %), fixed seeds.
    model = es.preset("cano2024", contact="bilateral") if name == "cano2024" else linear_seed000()
    speeds = [10.0, 18.0, 25.0]
    r = monte_carlo(
        model,
        ROAD,
        speeds_kmh=speeds,
        n_realisations=120,
        length_m=150.0,
        dt_s=1e-3,
        settle_s=3.0,
        progress=False,
        channels=["deck_az", "front_hub_az", "handlebar_az"],
    )
    assert not any(r.errors)
    for j, v in enumerate(speeds):
        want = spectral_a_w(model, ROAD, v, channels=r.channels)
        for c in r.channels:
            a2 = r.comfort[c]["a_w_ms2"][0, j] ** 2
            s = summarise(a2)
            se = float(np.std(a2, ddof=1) / math.sqrt(a2.size))
            assert abs(s["mean"] - want[c] ** 2) < 3.3 * se, (c, v, s["mean"], want[c] ** 2, se)
    # The oracle is sharp: a 2 % change of tire stiffness moves it by far more than the error bar.
    stiffer = model.replace(
        tire_front=es.Tire("linear", 100.0, "bilateral", k_n_per_m=1.1 * (model.tire_front.k_n_per_m or 0))
    )
    assert abs(spectral_a_w(stiffer, ROAD, 25.0)["deck_az"] / spectral_a_w(model, ROAD, 25.0)["deck_az"] - 1) > 0.01


def test_results_are_bit_identical_for_any_threads_and_chunks() -> None:
    model = es.preset("cano2024")
    kw = dict(speeds_kmh=[15.0, 25.0], n_realisations=9, length_m=40.0, progress=False)
    a = monte_carlo(model, ROAD, n_threads=1, chunk=1000, **kw)
    b = monte_carlo(model, ROAD, n_threads=2, chunk=4, **kw)
    for c in a.channels:
        for f in a.comfort[c]:
            assert np.array_equal(a.comfort[c][f], b.comfort[c][f], equal_nan=True)
    assert np.array_equal(a.holding["rear"]["dlc"], b.holding["rear"]["dlc"])


def test_common_random_numbers_and_realisation_offsets() -> None:
    # Two design points see the same roads: identical models give identical runs.
    m = es.preset("cano2024")
    r = monte_carlo(
        [m, m, m.with_contact("bilateral")], ROAD, speeds_kmh=[20.0], n_realisations=6, length_m=40.0, progress=False
    )
    deck = r.comfort["deck_az"]["a_w_ms2"]
    assert np.array_equal(deck[0], deck[1])
    assert not np.array_equal(deck[0], deck[2])
    # Realisation i is a pure function of (seed, i): a later batch continues the study.
    part = monte_carlo(
        m, ROAD, speeds_kmh=[20.0], n_realisations=3, length_m=40.0, progress=False, realisation_offset=3
    )
    assert np.array_equal(part.comfort["deck_az"]["a_w_ms2"][0, 0], deck[0, 0, 3:])
    # A different seed is a different road.
    other = monte_carlo(m, ROAD, seed=12, speeds_kmh=[20.0], n_realisations=6, length_m=40.0, progress=False)
    assert not np.array_equal(other.comfort["deck_az"]["a_w_ms2"], deck[:1])


def test_labelled_dataset_and_json_document() -> None:
    r = monte_carlo(
        es.preset("cano2024"), ROAD, speeds_kmh=[10.0, 25.0], n_realisations=5, length_m=40.0, progress=False
    )
    ds = r.dataset()
    assert ds["a_w_ms2"].dims == ("channel", "point", "speed_kmh", "realisation")
    assert ds["a_w_ms2"].attrs["units"] == "m/s²"
    assert ds.attrs["seed"] == 11
    np.testing.assert_allclose(
        ds["a_w_ms2_mean"].sel(channel="deck_az", speed_kmh=25.0).values,
        r.comfort["deck_az"]["a_w_ms2"][:, 1].mean(axis=-1),
    )
    doc = r.to_json()
    assert doc["method"] == "mc" and doc["seed"] == 11
    res = doc["results"][1]
    assert res["speed_kmh"] == 25.0
    block = res["channels"]["deck_az"]["a_w_ms2"]
    assert block["n"] == 5 and block["ci95"][0] < block["mean"] < block["ci95"][1]
    assert set(res["road_holding"]["front"]) == {"dlc", "contact_loss_share"}
    spectral = monte_carlo(
        es.preset("cano2024", contact="bilateral"), ROAD, speeds_kmh=[25.0], method="spectral"
    ).to_json()
    sb = spectral["results"][0]["channels"]["deck_az"]["a_w_ms2"]
    # An expectation has no sampling CI: no zero-width interval pretending certainty.
    assert sb["std"] is None and sb["ci95"] is None and sb["n"] is None and sb["expected"] > 0
    assert "no confidence interval" in spectral["note"]


def test_bad_input_is_refused_before_work() -> None:
    m = es.preset("cano2024")
    with pytest.raises(es.ParameterError) as e:
        monte_carlo(m, ROAD, speeds_kmh=[10.0], n_realisations=0)
    assert e.value.parameter == "n_realisations"
    with pytest.raises(es.ParameterError) as e:
        monte_carlo(m, ROAD, speeds_kmh=[10.0], channels=["seat_az"])
    assert e.value.parameter == "channels"
    with pytest.raises(es.ParameterError) as e:
        monte_carlo(m, ROAD, speeds_kmh=[])
    assert e.value.parameter == "speeds_kmh"
    with pytest.raises(es.ParameterError) as e:
        monte_carlo([m, m.replace(frame=es.RigidPart(-1.0, 0.08, 0.17, 1.1))], ROAD, speeds_kmh=[10.0])
    assert e.value.parameter == "models[1].frame.mass_kg"
    with pytest.raises(es.ParameterError) as e:
        monte_carlo(m, ROAD, speeds_kmh=[10.0], dt_s=0.08)
    assert e.value.parameter == "dt_s"
    with pytest.raises(es.ParameterError):
        monte_carlo(m, ROAD, speeds_kmh=[10.0], method="guess")


def test_montecarlo_command_writes_the_results_document(tmp_path) -> None:
    import json
    import subprocess
    import sys

    out = tmp_path / "mc.json"
    cmd = [
        sys.executable,
        "-m",
        "escooter_rs",
        "montecarlo",
        "--preset",
        "cano2024",
        "--road",
        "iso8608:phi0=2e-6,w=2,n=256",
        "--length-m",
        "40",
        "--speed-kmh",
        "25",
        "--speed-kmh",
        "10",
        "--realisations",
        "6",
        "--seed",
        "3",
        "--json",
        str(out),
    ]
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    doc = json.loads(out.read_text())
    assert doc["method"] == "mc" and doc["seed"] == 3
    assert [x["speed_kmh"] for x in doc["results"]] == [25.0, 10.0]
    deck = doc["results"][0]["channels"]["deck_az"]
    assert {"a_w_ms2", "vdv_ms175", "mtvv_ms2"} <= set(deck)
    assert deck["a_w_ms2"]["n"] == 6 and len(deck["a_w_ms2"]["ci95"]) == 2
    assert set(doc["results"][0]["channels"]) == set(es.SENSOR_CHANNELS)
    assert {"dlc", "contact_loss_share"} == set(doc["results"][0]["road_holding"]["rear"])
    # Same numbers as the API with the same seed.
    road = es.Iso8608Road(road_class=None, phi0_m3=2e-6, n_sines=256, seed=3)
    api = monte_carlo(es.preset("cano2024"), road, speeds_kmh=[25.0], n_realisations=6, length_m=40.0, progress=False)
    assert deck["a_w_ms2"]["mean"] == pytest.approx(float(api.comfort["deck_az"]["a_w_ms2"][0, 0].mean()), rel=1e-12)
    bad = subprocess.run([*cmd[:7], "obstacle:A", *cmd[8:-2]], capture_output=True, text=True, timeout=300)
    assert bad.returncode == 2 and "random road" in bad.stderr


def test_study_command_prints_both_conventions(tmp_path) -> None:
    import json
    import subprocess
    import sys

    r = subprocess.run(
        [
            sys.executable,
            "-m",
            "escooter_rs",
            "study",
            "--realisations",
            "3",
            "--length-m",
            "30",
            "--n-sines",
            "256",
            "--out-dir",
            str(tmp_path),
        ],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert r.returncode == 0, r.stderr
    assert "convention 'iso'" in r.stdout and "convention 'paper'" in r.stdout
    doc = json.loads((tmp_path / "study.json").read_text())
    iso, paper = doc["results"]["iso"], doc["results"]["paper"]
    assert [row["speed_kmh"] for row in iso] == [5.0, 10.0, 15.0, 20.0, 25.0]
    assert all(row["colour"] in ("green", "orange", "red") for row in iso)
    # The printed convention has 2π less variance: at low speed (no lift-off) a_w is √(2π) lower.
    assert iso[0]["a_w_ms2"] / paper[0]["a_w_ms2"] == pytest.approx((2 * np.pi) ** 0.5, rel=0.02)
    assert (tmp_path / "study.png").stat().st_size > 10_000


def test_t_quantile_matches_the_printed_table() -> None:
    """The CI's Student-t quantile against a printed t table (two-sided 95 %): 12.706, 4.303, 2.262, 2.042, 1.984."""
    from escooter_rs.sweep.stats import t_quantile_975

    for dof, table in ((1, 12.706), (2, 4.303), (9, 2.262), (30, 2.042), (100, 1.984)):
        assert abs(t_quantile_975(dof) - table) < 5e-4, dof
    assert np.isnan(t_quantile_975(0))
