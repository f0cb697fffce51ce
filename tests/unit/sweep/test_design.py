"""Full-factorial designs (seed 001 Table 8): counts, levels, mass geometry,
failed points, bad specs, TOML specs, agreement with monte_carlo."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

import escooter_rs as es
from escooter_rs.errors import ParameterError
from escooter_rs.sweep import (
    Design,
    Factor,
    design_from_toml,
    design_sweep,
    frame_driver_geometry,
    monte_carlo,
    seed001_road,
    summarise,
    table8_design,
)
from reference.tables import assert_identical

pytest.importorskip("pyarrow")

from reference.paths import ROOT

ROAD = seed001_road(n_sines=128)


def tiny(**changes) -> Design:
    base = dict(
        factors=(
            Factor("frame_mass_kg", (4.0, 6.961, 13.922)),
            Factor("frame_cog_z_m", (0.086, 0.258)),
            Factor("frame_iyy_origin_kgm2", (0.677, 1.354)),
        ),
        speeds_kmh=(15.0, 25.0),
        road=ROAD,
        n_realisations=3,
        length_m=25.0,
        batch_points=5,
    )
    base.update(changes)
    return Design(**base)


def test_table8_design_counts_and_printed_levels() -> None:
    d = table8_design()
    assert d.n_points == 7 * 5 * 5 * 5 == 875
    assert d.n_points * len(d.speeds_kmh) == 3500
    assert d.speeds_kmh == (10.0, 15.0, 20.0, 25.0)
    lv = {f.name: f.levels for f in d.factors}
    # Table 8 as printed (mass, CoG z), Table 4's 0.077 for CoG x, Iyy with −25 % read as 1.0155.
    np.testing.assert_allclose(
        lv["frame_mass_kg"], [3.4805, 5.22075, 6.961, 8.70125, 10.4415, 12.18175, 13.922], rtol=1e-12
    )
    np.testing.assert_allclose(lv["frame_cog_z_m"], [0.086, 0.129, 0.172, 0.215, 0.258], rtol=1e-12)
    np.testing.assert_allclose(lv["frame_cog_x_m"], [0.0385, 0.05775, 0.077, 0.09625, 0.1155], rtol=1e-12)
    np.testing.assert_allclose(lv["frame_iyy_origin_kgm2"], [0.677, 1.0155, 1.354, 1.6925, 2.031], rtol=1e-12)
    # Table 8's printed CoG x reading is a parameter.
    printed = {f.name: f.levels for f in table8_design(cog_x_reference_m=0.0077).factors}
    np.testing.assert_allclose(printed["frame_cog_x_m"], [0.00385, 0.005775, 0.0077, 0.009625, 0.01155], rtol=1e-12)


def test_points_are_the_cartesian_product_last_factor_fastest() -> None:
    d = tiny()
    expected = [dict(zip(d.factor_names, v)) for v in itertools.product(*(f.levels for f in d.factors))]
    assert d.points() == expected
    assert [d.point_values(i) for i in range(d.n_points)] == expected


def test_frame_driver_geometry_reproduces_table5_and_table8_totals() -> None:
    m = es.preset("cano2024")
    g = frame_driver_geometry(m.frame, m.rider)
    assert g["frame_driver_mass_kg"] == pytest.approx(77.961, abs=1e-9)
    assert g["frame_driver_cog_z_m"] == pytest.approx(0.6693, abs=5e-5)
    assert g["frame_driver_cog_x_m"] == pytest.approx(0.0069, abs=5e-5)
    assert g["frame_driver_iyy_origin_kgm2"] == pytest.approx(50.964, abs=5e-3)
    # Table 8's "Total" row: frame Iyy (about the origin) + 49.61.
    d = table8_design()
    totals = sorted(
        {
            round(p.geometry["frame_driver_iyy_origin_kgm2"] - p.values["frame_iyy_origin_kgm2"], 6)
            for p in d.plans(range(0, 875, 37))
            if p.model is not None
        }
    )
    assert totals == [pytest.approx(13 + 71 * 0.7181**2, abs=1e-6)]
    assert 13 + 71 * 0.7181**2 == pytest.approx(49.61, abs=5e-3)


def test_impossible_inertia_is_a_failed_point_not_fatal_not_dropped() -> None:
    d = table8_design()
    plans = d.plans()
    # Independent oracle: inertia about the CoG = I_O − m (x² + z²) < 0.
    expected = {
        i
        for i, v in enumerate(d.points())
        if v["frame_iyy_origin_kgm2"] - v["frame_mass_kg"] * (v["frame_cog_x_m"] ** 2 + v["frame_cog_z_m"] ** 2) < 0
    }
    assert expected and {p.index for p in plans if p.model is None} == expected
    assert all("iyy_origin_kgm2" in p.error for p in plans if p.model is None)
    # A small sweep with such a point: all rows present, the bad point failed with its error.
    r = design_sweep(tiny(), progress=False)
    df = r.to_pandas()
    assert len(df) == tiny().n_points * 2
    bad = df[(df.frame_mass_kg == 13.922) & (df.frame_cog_z_m == 0.258) & (df.frame_iyy_origin_kgm2 == 0.677)]
    assert len(bad) == 2 and set(bad.status) == {"failed"} and bad.error.str.contains("iyy_origin_kgm2").all()
    assert bad.deck_az_a_w_ms2_mean.isna().all()
    good = df[df.status == "ok"]
    assert len(good) == len(df) - 2 and np.isfinite(good.deck_az_a_w_ms2_mean).all() and good.error.isna().all()
    assert r.n_failed_points == 1 and r.complete


def test_rows_equal_a_direct_monte_carlo_call_bit_for_bit() -> None:
    d = tiny()
    r = design_sweep(d, progress=False).to_pandas()
    plan = d.plan(4)
    direct = monte_carlo(
        plan.model, ROAD, speeds_kmh=d.speeds_kmh, n_realisations=3, seed=d.seed, length_m=25.0, channels=["deck_az"]
    )
    a = direct.comfort["deck_az"]["a_w_ms2"][0]
    rows = r[r.point == 4].sort_values("speed_kmh")
    s = summarise(a, axis=-1)
    for stat in ("mean", "std", "ci95_lo", "ci95_hi"):
        assert rows[f"deck_az_a_w_ms2_{stat}"].tolist() == s[stat].tolist()
    np.testing.assert_allclose(rows.deck_az_a_w_ms2_mean, a.mean(axis=1), rtol=1e-14)
    assert rows.frame_mass_kg.tolist() == [plan.values["frame_mass_kg"]] * 2


def test_batch_size_and_threads_do_not_change_results() -> None:
    one = design_sweep(tiny(batch_points=1), progress=False, n_threads=1).table
    many = design_sweep(tiny(batch_points=7), progress=False, n_threads=2).table
    assert_identical(one, many)


@pytest.mark.parametrize(
    ("changes", "match"),
    [
        ({"factors": ()}, "empty"),
        ({"factors": (Factor("frame_mass_kgg", (1.0,)),)}, "unknown factor"),
        ({"factors": (Factor("frame_iyy_origin_kgm2", (1.0,)), Factor("frame_iyy_cog_kgm2", (1.0,)))}, "contradictory"),
        ({"factors": (Factor("frame_mass_kg", (5.0, 5.0)),)}, "repeats a level"),
        ({"factors": (Factor("frame_mass_kg", ()),)}, "no levels"),
        ({"factors": (Factor("frame_mass_kg", (5.0,)), Factor("frame_mass_kg", (6.0,)))}, "twice"),
        ({"speeds_kmh": ()}, "no speeds"),
        ({"speeds_kmh": (10.0, -5.0)}, "speeds_kmh"),
        ({"channels": ("deck_ax_typo",)}, "unknown channel"),
        ({"n_realisations": 0}, "n_realisations"),
        ({"dt_s": 0.06}, "RK4 is unstable at design point"),
    ],
)
def test_bad_specs_are_parameter_errors_before_work(tmp_path, changes, match) -> None:
    calls = []
    with pytest.raises(ParameterError, match=match):
        design_sweep(tiny(**changes), out=tmp_path / "out", progress=lambda a, b: calls.append(a))
    assert not calls and not (tmp_path / "out").exists()


def test_unstable_dt_for_only_some_points_is_refused() -> None:
    # A stiff rear tire on a light frame raises the limiting mode only for some masses.
    base = es.preset("cano2024")
    limit_light = base.replace(frame=es.RigidPart(0.5, 0.077, 0.172, 0.1)).info().rk4_dt_limit_s
    limit_ref = base.info().rk4_dt_limit_s
    d = tiny(factors=(Factor("frame_mass_kg", (6.961, 0.5)),), dt_s=0.5 * (limit_light + limit_ref))
    if not (limit_light < d.dt_s < limit_ref or limit_ref < d.dt_s < limit_light):
        pytest.skip("frame mass does not move the RK4 limit")
    with pytest.raises(ParameterError, match="unstable"):
        design_sweep(d, progress=False)


def test_toml_spec_matches_the_python_design(tmp_path) -> None:
    spec = tmp_path / "s.toml"
    spec.write_text(
        "[study]\nn_realisations = 4\nseed = 7\nspeeds_kmh = [10, 15, 20, 25]\n"
        "[road]\nphi0_m3 = 2e-6\nn_sines = 2048\n"
        "[factors]\n"
        "frame_mass_kg = {reference = 6.961, percent = [-50, -25, 0, 25, 50, 75, 100]}\n"
        "frame_cog_z_m = {reference = 0.172, percent = [-50, -25, 0, 25, 50]}\n"
        "frame_cog_x_m = {reference = 0.077, percent = [-50, -25, 0, 25, 50]}\n"
        "frame_iyy_origin_kgm2 = {levels = [0.677, 1.0155, 1.354, 1.6925, 2.031]}\n"
    )
    d = design_from_toml(spec)
    ref = table8_design(n_realisations=4, seed=7)
    assert d.n_points == 875
    for a, b in zip(d.factors, ref.factors):
        assert a.name == b.name
        np.testing.assert_allclose(a.levels, b.levels, rtol=1e-14)
    assert d.road == ref.road and d.base == ref.base
    # The shipped example is Table 8.
    ex = design_from_toml(ROOT / "examples" / "seed001_table8.toml")
    assert ex.n_points == 875 and len(ex.speeds_kmh) == 4


@pytest.mark.parametrize(
    ("text", "match"),
    [
        ("", "empty"),
        ("[study]\nn_realisations = 2\n", "empty"),
        ("[factors]\nmass = [1, 2]\n", "unknown factor"),
        ("[factors]\nframe_mass_kg = [1, 2]\n[table8]\n", "contradictory"),
        ("[factors]\nframe_mass_kg = {levels = [1, 2], percent = [3]}\n", "levels"),
        ("[study]\nspeed = [10]\n[factors]\nframe_mass_kg = [1, 2]\n", "unknown key"),
        ("[roads]\n", "unknown section"),
    ],
)
def test_bad_toml_specs(tmp_path, text, match) -> None:
    p = tmp_path / "bad.toml"
    p.write_text(text)
    with pytest.raises(ParameterError, match=match):
        design_from_toml(p)


def test_malformed_toml_spec_names_the_file_and_place(tmp_path) -> None:
    p = tmp_path / "bad.toml"
    p.write_text("[factors\n")
    with pytest.raises(es.RecordingFormatError, match=r"bad.toml: not valid TOML.*line 1"):
        design_from_toml(p)
    p.write_bytes(b"[study]\nseed = 1 # caf\xe9\n")
    with pytest.raises(es.RecordingFormatError, match=r"byte 22 \(line 2, column 15\) is 0xe9"):
        design_from_toml(p)


def test_dataset_has_one_dimension_per_factor_and_speed() -> None:
    ds = design_sweep(tiny(), progress=False).dataset()
    assert dict(ds.sizes) == {"frame_mass_kg": 3, "frame_cog_z_m": 2, "frame_iyy_origin_kgm2": 2, "speed_kmh": 2}
    assert ds["deck_az_a_w_ms2_mean"].attrs["units"] == "m/s²"
    assert ds.attrs["seed"] == 1
    assert math.isnan(
        float(
            ds["deck_az_a_w_ms2_mean"].sel(
                frame_mass_kg=13.922, frame_cog_z_m=0.258, frame_iyy_origin_kgm2=0.677, speed_kmh=25.0
            )
        )
    )
