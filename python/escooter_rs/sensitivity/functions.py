"""Test functions with known Sobol indices, evaluated through the same code path as the model.

The Ishigami function (Ishigami & Homma 1990), on x_i ~ U(−π, π)::

    f(x) = sin x1 + a sin² x2 + b x3⁴ sin x1,         a = 7, b = 0.1

has the analytic partial variances (Sobol' 1990 decomposition; e.g. Saltelli et al. 2008, §4.6)::

    V1  = ½ (1 + b π⁴ / 5)²,   V2 = a² / 8,   V3 = 0,   V13 = b² π⁸ (1/18 − 1/50) = 8 b² π⁸ / 225
    V   = a² / 8 + b π⁴ / 5 + b² π⁸ / 18 + ½
    S_i = V_i / V,   ST1 = (V1 + V13) / V,   ST2 = V2 / V,   ST3 = V13 / V.

Inputs other than x1, x2, x3 are dummies: the function ignores them, so their indices are 0.

:func:`eq13` is seed 001's fitted response surface (eq. 13, :func:`escooter_rs.sweep.regression.eq13_seed001`)
as a function of the frame's mass geometry at a speed: the frame's mass, CoG and inertia give the
frame + driver solid of seed 001's eqs. 2–5 (:func:`escooter_rs.sweep.design.frame_driver_geometry`),
whose inertia and CoG are eq. 13's variables. Its Sobol' indices, through the same code path, are
what seed 001's own regression says about the parameters.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from ..errors import ParameterError

__all__ = ["ishigami", "ishigami_indices", "ISHIGAMI_A", "ISHIGAMI_B", "eq13", "EQ13_PARAMETERS"]

#: The parameters eq. 13 depends on (through the frame + driver solid).
EQ13_PARAMETERS = ("frame_mass_kg", "frame_cog_x_m", "frame_cog_z_m", "frame_iyy_origin_kgm2", "frame_iyy_cog_kgm2")

ISHIGAMI_A = 7.0
ISHIGAMI_B = 0.1


def ishigami(x: np.ndarray, names: Sequence[str], a: float = ISHIGAMI_A, b: float = ISHIGAMI_B) -> np.ndarray:
    """The Ishigami function of the columns named x1, x2, x3 of ``x`` (n, d); other columns are ignored."""
    cols = list(names)
    missing = [n for n in ("x1", "x2", "x3") if n not in cols]
    if missing:
        raise ParameterError(
            f"the Ishigami function needs parameters x1, x2, x3 (missing {', '.join(missing)})",
            "parameters",
            repr(cols),
            "x1, x2, x3 (and any dummies)",
        )
    x = np.atleast_2d(np.asarray(x, dtype=float))
    x1, x2, x3 = (x[:, cols.index(n)] for n in ("x1", "x2", "x3"))
    return np.sin(x1) + a * np.sin(x2) ** 2 + b * x3**4 * np.sin(x1)


def ishigami_indices(a: float = ISHIGAMI_A, b: float = ISHIGAMI_B) -> dict[str, dict[str, float]]:
    """Analytic first-order and total indices of :func:`ishigami` on U(−π, π)³: ``{"S1": {...}, "ST": {...}}``."""
    pi4 = math.pi**4
    v1 = 0.5 * (1 + b * pi4 / 5) ** 2
    v2 = a**2 / 8
    v13 = b**2 * math.pi**8 * (1 / 18 - 1 / 50)
    v = a**2 / 8 + b * pi4 / 5 + b**2 * math.pi**8 / 18 + 0.5
    return {"S1": {"x1": v1 / v, "x2": v2 / v, "x3": 0.0}, "ST": {"x1": (v1 + v13) / v, "x2": v2 / v, "x3": v13 / v}}


def eq13(x: np.ndarray, names: Sequence[str], speeds_kmh: Sequence[float], base: Any) -> np.ndarray:
    """Seed 001's eq. 13 at each row of frame parameters (others from ``base.frame``) and speed: (n, speeds).
    A frame whose inertia about its CoG would be negative gives NaN (a failed point)."""
    from ..model import RigidPart
    from ..sweep.design import frame_driver_geometry
    from ..sweep.regression import eq13_seed001

    x = np.atleast_2d(np.asarray(x, dtype=float))
    f0 = base.frame
    out = np.full((x.shape[0], len(speeds_kmh)), np.nan)
    for i, row in enumerate(x):
        v = dict(zip(names, row))
        m, cx, cz = (
            v.get("frame_mass_kg", f0.mass_kg),
            v.get("frame_cog_x_m", f0.cog_x_m),
            v.get("frame_cog_z_m", f0.cog_z_m),
        )
        i_cog = (
            v["frame_iyy_origin_kgm2"] - m * (cx**2 + cz**2)
            if "frame_iyy_origin_kgm2" in v
            else v.get("frame_iyy_cog_kgm2", f0.iyy_cog_kgm2)
        )
        if not i_cog >= 0:
            continue
        g = frame_driver_geometry(RigidPart(m, cx, cz, i_cog), base.rider)
        out[i] = [
            eq13_seed001(s, m, g["frame_driver_iyy_origin_kgm2"], g["frame_driver_cog_z_m"], g["frame_driver_cog_x_m"])
            for s in speeds_kmh
        ]
    return out
