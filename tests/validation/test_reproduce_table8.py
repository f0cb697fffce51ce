"""Pins of the Table 8 / eq. 13 reproduction (docs/reproduction.json and
docs/reproduction_table8.csv, made by ``escooter reproduce --out docs``).

Oracles: seed 001's eq. 13 and eqs. 2, 3, 5 written out again here from the paper (not
imported), the paper's printed Table 5 / Table 9 values, and short seeded reruns of a few
design points that must land inside the pinned confidence intervals."""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path

import numpy as np
import pytest

from escooter_rs.errors import ParameterError
from escooter_rs.studies import reproduce
from escooter_rs.studies import table8 as reproduce_table8
from escooter_rs.sweep import monte_carlo
from escooter_rs.sweep.regression import EQ13_COEFFICIENTS, eq13_seed001, eq13_terms, fit_eq13_form
from reference.paths import ROOT

PINS = ROOT / "docs" / "reproduction.json"
ROWS = ROOT / "docs" / "reproduction_table8.csv"


def eq13_by_hand(V: np.ndarray, m: np.ndarray, I: np.ndarray, z: np.ndarray, x: np.ndarray) -> np.ndarray:
    """Seed 001 eq. 13, typed again from the paper (decimal commas: 373,537 → 373.537; 215,027 → 215.027)."""
    return (
        13.4577
        - 373.537 / V
        + 215.027 / m**6
        - 5078550000 * I**0.1 / V**9
        + 3377.8 * z**0.01 / V**2
        - 0.494219 * (z + x)
        - 0.000147025 * np.sqrt(V + m**5)
        - 0.303662 * np.exp(np.sqrt(I) / m**2)
    )


def frame_plus_driver(
    m: np.ndarray, z: np.ndarray, x: np.ndarray, i_o: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Seed 001 eqs. 2, 3 and 5 with Table 2's driver (71 kg, CoG z 0.7181 m, x 0, Iyy 13 kg·m²)."""
    z_g = (0.7181 * 71 + z * m) / (71 + m)
    x_g = (0.0 * 71 + x * m) / (71 + m)
    iyy = i_o + 13 + 71 * 0.7181**2
    return iyy, z_g, x_g


@pytest.fixture(scope="module")
def pinned() -> dict:
    if not PINS.exists():
        pytest.skip("docs/reproduction.json not generated")
    data = json.loads(PINS.read_text())
    if "seed001_table8" not in data:
        pytest.skip("the Table 8 section has not been generated")
    return data["seed001_table8"]


@pytest.fixture(scope="module")
def rows() -> dict[str, np.ndarray | list[str]]:
    if not ROWS.exists():
        pytest.skip("docs/reproduction_table8.csv not generated")
    with ROWS.open() as f:
        recs = list(csv.DictReader(f))
    out: dict[str, np.ndarray | list[str]] = {
        k: np.array([float(r[k]) for r in recs]) for k in recs[0] if k != "status"
    }
    out["status"] = [r["status"] for r in recs]
    return out


def test_eq13_at_the_table9_point_and_on_random_points() -> None:
    # Seed 001 Table 9's point (Table 5's frame + driver solid): eq. 13 gives 3.194 m/s² (paper's run: 3.26).
    assert eq13_seed001(25, 6.961, 50.964, 0.6693, 0.0069) == pytest.approx(3.1941, abs=1e-4)
    rng = np.random.default_rng(7)
    V = rng.choice([10.0, 15.0, 20.0, 25.0], 200)
    m, I, z, x = (
        rng.uniform(3.4, 14, 200),
        rng.uniform(50.2, 51.7, 200),
        rng.uniform(0.66, 0.69, 200),
        rng.uniform(0.001, 0.02, 200),
    )
    np.testing.assert_allclose(eq13_seed001(V, m, I, z, x), eq13_by_hand(V, m, I, z, x), rtol=1e-12)
    np.testing.assert_allclose(
        eq13_terms(V, m, I, z, x) @ np.array(EQ13_COEFFICIENTS), eq13_by_hand(V, m, I, z, x), rtol=1e-12
    )
    # The basis refitted to eq. 13's own values gives back the printed coefficients (exact data, R² = 1).
    fit = fit_eq13_form(eq13_by_hand(V, m, I, z, x), V, m, I, z, x)
    assert fit.r2 == pytest.approx(1.0, abs=1e-12)
    np.testing.assert_allclose(fit.coefficients, EQ13_COEFFICIENTS, rtol=1e-5)


def test_eq13_variables_are_table5_for_the_reference_frame() -> None:
    v = reproduce_table8.eq13_variables(6.961, 0.172, 0.077, 1.354)
    # Table 5 prints 50.964 kg·m², 0.6693 m and 0.0069 m for frame + driver; its 50.964 adds the
    # rounded 49.61 of eq. 5 (13 + 71 · 0.7181² = 49.6124), hence the 3e-3 tolerance.
    assert float(v["iyy_kgm2"]) == pytest.approx(50.964, abs=3e-3)
    assert float(v["cog_z_m"]) == pytest.approx(0.6693, abs=5e-5)
    assert float(v["cog_x_m"]) == pytest.approx(0.0069, abs=5e-5)
    assert reproduce_table8.eq13_of_frame(25, 6.961, 0.172, 0.077, 1.354) == pytest.approx(3.1941, abs=1e-4)


def test_the_pinned_table_is_the_full_design_with_eq13_on_every_row(pinned: dict, rows: dict) -> None:
    assert len(rows["point"]) == 3500 == pinned["n_rows"]
    assert sorted(set(rows["speed_kmh"].tolist())) == [10.0, 15.0, 20.0, 25.0]
    for k, n in (("frame_mass_kg", 7), ("frame_cog_z_m", 5), ("frame_cog_x_m", 5), ("frame_iyy_origin_kgm2", 5)):
        assert len(set(rows[k].tolist())) == n
    failed = np.array([s == "failed" for s in rows["status"]])
    assert failed.sum() == 4 * pinned["n_failed_points"] == 92
    assert np.all(np.isnan(rows["a_w_mc_mean_ms2"][failed])) and np.all(np.isfinite(rows["a_w_mc_mean_ms2"][~failed]))
    # Failed = a negative frame inertia about its CoG, I_O < m (x² + z²), and only those.
    m, z, x, i_o = (rows[k] for k in ("frame_mass_kg", "frame_cog_z_m", "frame_cog_x_m", "frame_iyy_origin_kgm2"))
    np.testing.assert_array_equal(failed, i_o < m * (x**2 + z**2))
    iyy, z_g, x_g = frame_plus_driver(m, z, x, i_o)
    np.testing.assert_allclose(rows["a_w_eq13_ms2"], eq13_by_hand(rows["speed_kmh"], m, iyy, z_g, x_g), atol=6e-6)


def test_fit_figures_follow_from_the_pinned_table(pinned: dict, rows: dict) -> None:
    m, z, x, i_o = (rows[k] for k in ("frame_mass_kg", "frame_cog_z_m", "frame_cog_x_m", "frame_iyy_origin_kgm2"))
    iyy, z_g, x_g = frame_plus_driver(m, z, x, i_o)
    fit = fit_eq13_form(rows["a_w_mc_mean_ms2"], rows["speed_kmh"], m, iyy, z_g, x_g)
    assert fit.n == 3408
    assert fit.adjusted_r2 == pytest.approx(pinned["fits"]["mc"]["eq13_form"]["adjusted_r2"], abs=2e-4)
    # Paper oracle: eq. 13's form reaches 98.4 % on the paper's runs; on ours within 3 points of it.
    assert abs(fit.adjusted_r2 - 0.984) < 0.03
    # Eq. 13 as printed does not describe our runs (R² well below its own 98.4 %): the level at
    # 10–15 km/h differs by a factor 2–3 (docs/reproduction.md); this pins that finding.
    assert pinned["eq13_vs"]["mc"]["r2_of_eq13"] < 0.8
    ref = {r["speed_kmh"]: r for r in pinned["reference"]}
    assert ref[10.0]["mc"][0] / ref[10.0]["eq13"] < 0.5
    assert ref[25.0]["mc"][0] / reproduce.REFERENCE_A_W_25 == pytest.approx(1.0, abs=0.15)


def test_design_points_rerun_inside_their_pinned_intervals(pinned: dict, rows: dict) -> None:
    """The reference, −50 % and +100 % frame mass at the four speeds, rerun with the pinned seed and
    realisations: the means must fall inside the pinned 95 % intervals (same roads, so a change of the
    physics moves them out, while round-off or thread-count changes cannot)."""
    R = pinned["n_realisations"]
    design = reproduce_table8.table8_study(R, pinned["seed"], pinned["n_sines"])
    points = {int(p) for p in rows["point"]}
    want = []
    for p in range(design.n_points):
        v = design.point_values(p)
        others_ref = all(
            math.isclose(v[k], reproduce_table8.TABLE4_REFERENCE[k], rel_tol=1e-12)
            for k in ("frame_cog_z_m", "frame_cog_x_m", "frame_iyy_origin_kgm2")
        )
        if others_ref and any(math.isclose(v["frame_mass_kg"], m, rel_tol=1e-12) for m in (3.4805, 6.961, 13.922)):
            want.append(p)
    assert len(want) == 3 and set(want) <= points
    plans = design.plans(want)
    r = monte_carlo(
        [p.model for p in plans],
        design.road,
        speeds_kmh=design.speeds_kmh,
        n_realisations=R,
        seed=design.seed,
        channels=["deck_az"],
        progress=False,
    )
    got = r.comfort["deck_az"]["a_w_ms2"].mean(axis=-1)
    idx = {(int(p), s): i for i, (p, s) in enumerate(zip(rows["point"], rows["speed_kmh"]))}
    for a, p in enumerate(want):
        for b, v in enumerate(design.speeds_kmh):
            i = idx[(p, v)]
            lo, hi = rows["a_w_mc_ci95_lo_ms2"][i], rows["a_w_mc_ci95_hi_ms2"][i]
            assert lo - 1e-5 <= got[a, b] <= hi + 1e-5, (p, v, got[a, b], lo, hi)
            assert got[a, b] == pytest.approx(rows["a_w_mc_mean_ms2"][i], abs=(hi - lo) / 2 + 1e-5)


def test_sweep_directory_is_named_by_its_design(tmp_path: Path) -> None:
    a = reproduce_table8.sweep_path(reproduce_table8.table8_study(4), tmp_path)
    assert a == reproduce_table8.sweep_path(reproduce_table8.table8_study(4), tmp_path)
    assert a != reproduce_table8.sweep_path(reproduce_table8.table8_study(5), tmp_path)
    assert a != reproduce_table8.sweep_path(reproduce_table8.table8_study(4, seed=2), tmp_path)
    assert "R4-seed1" in a.name


def test_bad_reproduce_options_are_refused(tmp_path: Path) -> None:
    with pytest.raises(ParameterError, match="table8_realisations"):
        reproduce.run_reproduction(table8_realisations=0, out=tmp_path)
    with pytest.raises(ParameterError, match="table8_realisations"):
        reproduce_table8.table8_study(0)
    with pytest.raises(ParameterError, match="unknown section"):
        reproduce.run_reproduction(only="tabels", out=tmp_path)
    with pytest.raises(ParameterError, match="existing"):
        reproduce.run_reproduction(only="tables", out=tmp_path)
