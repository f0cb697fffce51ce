"""The biodynamic rider on a vibrating platform: apparent mass.

Standing people's vertical apparent mass peaks at about 5–6 Hz (Matsumoto &
Griffin 1998, 2003; the normal-standing posture seed 000 starts from). The
core's value is checked against an independent numpy solution of the same
two-mass chain, and its peak against that band, for several rider masses.
"""

from __future__ import annotations

import numpy as np
import pytest

import escooter_rs as es


def numpy_apparent_mass(r: es.BiodynamicRider, f_hz: np.ndarray) -> np.ndarray:
    out = []
    for f in f_hz:
        w = 2 * np.pi * f
        Ka = r.k_a_n_per_m + 1j * w * r.c_a_ns_per_m
        Kb = r.k_b_n_per_m + 1j * w * r.c_b_ns_per_m
        A = np.array([[Ka + Kb - w**2 * r.m_a_kg, -Kb], [-Kb, Kb - w**2 * r.m_b_kg]])
        za, _ = np.linalg.solve(A, np.array([Ka, 0.0]))
        force = Ka * (1 - za)
        out.append(force / (-(w**2)))
    return np.array(out)


@pytest.mark.parametrize("mass_kg", [50.0, 71.0, 95.0])
def test_apparent_mass_peaks_where_standing_people_do(mass_kg: float) -> None:
    rider = es.biodynamic_rider(mass_kg)
    f = np.linspace(0.5, 20, 1951)
    m = es.apparent_mass(rider, f)
    np.testing.assert_allclose(m, numpy_apparent_mass(rider, f), rtol=1e-9)
    peak = f[np.argmax(np.abs(m))]
    assert 4.5 <= peak <= 6.5, peak
    # Low-frequency limit: the whole rider moves with the platform.
    assert abs(m[0]) == pytest.approx(rider.mass_kg, rel=0.02)
    # Note: the normalised peak is about 3× the static mass with Table 4's
    # damping (ζ_B ≈ 0.14), sharper than the 1.5–2× measured on standing
    # subjects; docs/model.md records this. Not asserted: it is the paper's tuning.


def test_rider_pitch_needs_ankle_or_hands_to_stand() -> None:
    # Without ankle stiffness and hands the inverted pendulum topples: refused.
    r = es.biodynamic_rider(71.0)
    assert r.pitch is not None
    weak = es.RiderPitch(r.pitch.cog_height_m, r.pitch.iyy_cog_kgm2, ankle_k_nm_per_rad=10.0)
    model = es.preset("seed000").replace(rider=es.BiodynamicRider(**{**r.__dict__, "pitch": weak, "hand_arm": None}))
    with pytest.raises(es.EscooterError, match="unstable"):
        model.info()
