"""A model built from a case file's baseline block (FORMAT.md, escooter-case/1)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

import escooter_rs as es
from reference.paths import PACKAGED_CASES, SHARED
from reference.truth_sim import format_mass_geometry

# Every case the tests can see: the shared examples when present and the packaged ones always.
EXAMPLES = sorted((SHARED / "recordings" / "examples").glob("ex*/case.json")) + sorted(
    PACKAGED_CASES.glob("*/case.json")
)


@pytest.mark.parametrize("case", EXAMPLES, ids=lambda p: p.parent.name)
def test_baseline_block_builds_the_format_model(case: Path) -> None:
    b = json.loads(case.read_text())["baseline"]
    model = es.ScooterModel.from_case_baseline(b)
    info = model.info()
    m, xg, zg, J = format_mass_geometry(b, b["rider_model"] == "rigid")
    assert (info.body_mass_kg, info.body_cog_x_m, info.body_cog_z_m, info.body_iyy_cog_kgm2) == pytest.approx(
        (m, xg, zg, J), rel=1e-12
    )
    assert model.tire_front.contact == b["tire_front"]["contact"]
    assert model.tire_rear.k_n_per_m == b["tire_rear"]["k_n_per_m"]
    # Static loads are determinate: they balance the weight about the whole
    # system's CoG (a biodynamic rider's m_a + m_b stand at attach_x_m).
    m_tot, mx = m, m * xg
    if b["rider_model"] == "biodynamic":
        mr = b["rider"]["m_a_kg"] + b["rider"]["m_b_kg"]
        m_tot, mx = m + mr, mx + mr * b["rider"]["attach_x_m"]
    xc = mx / m_tot
    F = np.array(info.static_load_n)
    assert F.sum() == pytest.approx(m_tot * 9.81, rel=1e-12)
    assert F[0] * (b["front_wheel"]["x_m"] - xc) + F[1] * (b["rear_wheel"]["x_m"] - xc) == pytest.approx(0.0, abs=1e-9)


def test_biodynamic_baseline_block() -> None:
    b = json.loads(EXAMPLES[0].read_text())["baseline"]
    b = dict(
        b,
        rider_model="biodynamic",
        rider={
            "mass_kg": 78.0,
            "attach_x_m": 0.0,
            "m_a_kg": 43.2,
            "m_b_kg": 35.6,
            "k_a_n_per_m": 3.4e5,
            "k_b_n_per_m": 4.3e4,
            "c_a_ns_per_m": 311.0,
            "c_b_ns_per_m": 341.0,
        },
    )
    model = es.ScooterModel.from_case_baseline(b)
    info = model.info()
    # FORMAT: two vertical point masses, no ankle, no hands, no rider pitch.
    assert info.dof_names == ["z_m", "theta_rad", "z_a_m", "z_b_m"]
    m, xg, _, _ = format_mass_geometry(b, b["rider_model"] == "rigid")
    total = m + 43.2 + 35.6
    xc = (m * xg + (43.2 + 35.6) * 0.0) / total
    assert sum(info.static_load_n) == pytest.approx(total * 9.81)
    assert info.static_load_n[0] == pytest.approx(total * 9.81 * (xc + 0.391) / 0.79)
