"""Test functions with known Sobol indices, evaluated through the same code path as the model.

The Ishigami function (Ishigami & Homma 1990), on x_i ~ U(−π, π)::

    f(x) = sin x1 + a sin² x2 + b x3⁴ sin x1,         a = 7, b = 0.1

has the analytic partial variances (Sobol' 1990 decomposition; e.g. Saltelli et al. 2008, §4.6)::

    V1  = ½ (1 + b π⁴ / 5)²,   V2 = a² / 8,   V3 = 0,   V13 = b² π⁸ (1/18 − 1/50) = 8 b² π⁸ / 225
    V   = a² / 8 + b π⁴ / 5 + b² π⁸ / 18 + ½
    S_i = V_i / V,   ST1 = (V1 + V13) / V,   ST2 = V2 / V,   ST3 = V13 / V.

Inputs other than x1, x2, x3 are dummies: the function ignores them, so their indices are 0.
"""

from __future__ import annotations

import math
from typing import Sequence

import numpy as np

from ..errors import ParameterError

__all__ = ["ishigami", "ishigami_indices", "ISHIGAMI_A", "ISHIGAMI_B"]

ISHIGAMI_A = 7.0
ISHIGAMI_B = 0.1


def ishigami(x: np.ndarray, names: Sequence[str], a: float = ISHIGAMI_A, b: float = ISHIGAMI_B) -> np.ndarray:
    """The Ishigami function of the columns named x1, x2, x3 of ``x`` (n, d); other columns are ignored."""
    cols = list(names)
    missing = [n for n in ("x1", "x2", "x3") if n not in cols]
    if missing:
        raise ParameterError(f"the Ishigami function needs parameters x1, x2, x3 (missing {', '.join(missing)})", "parameters", repr(cols), "x1, x2, x3 (and any dummies)")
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
