"""Acceleration units (m/s², g) from the header or the caller, gravity/DC removal, the g-or-m/s² check.

Physics of the check (docs/recordings.md): a scooter's vertical vibration while riding is
of order 0.3-10 m/s² RMS, and gravity is 9.81 m/s² = 1 g. Values with no stated unit are
taken as m/s²; they *look like g* when

* the mean is 0.7-1.3 (gravity left in, written in g), or
* gravity is out (|mean| < 0.3) but the whole signal is small: RMS about the mean under
  0.15 and peaks under 2, levels a ride gives in g, not in m/s².

Either gets a loud warning (a_w would be 9.81 times too low, green instead of red); the
caller fixes it with ``units="g"`` (``--units g``) or confirms with ``units="m/s2"``.
"""

from __future__ import annotations

import re

import numpy as np
import numpy.typing as npt

from ..errors import ParameterError
from .timebase import unit_tokens

__all__ = ["STANDARD_GRAVITY_MS2", "ACCEL_UNITS", "unit_from_header", "to_ms2", "looks_like_g", "remove_dc"]

#: ISO 80000-3 standard gravity, m/s² (the g of accelerometer data sheets).
STANDARD_GRAVITY_MS2 = 9.80665
#: Metres per second squared per unit.
ACCEL_UNITS = {"m/s2": 1.0, "g": STANDARD_GRAVITY_MS2, "mg": STANDARD_GRAVITY_MS2 * 1e-3}
_ALIASES = {
    "m/s2": "m/s2",
    "m/s^2": "m/s2",
    "m/s²": "m/s2",
    "ms2": "m/s2",
    "ms^-2": "m/s2",
    "m s^-2": "m/s2",
    "ms-2": "m/s2",
    "mps2": "m/s2",
    "g": "g",
    "gs": "g",
    "mg": "mg",
}


def unit_from_header(name: str) -> str | None:
    """The acceleration unit a column name states: ``(g)``, ``[g]``, ``_g``, ``gFz`` (g-force
    columns of phone apps), ``(m/s^2)``, ``[m/s²]``, ``(mg)``; ``None`` if it states none."""
    for tok in unit_tokens(name):
        u = _ALIASES.get(tok.strip().lower().replace(" ", ""))
        if u:
            return u
    base = re.sub(r"[(\[{][^)\]}]*[)\]}]", "", name).strip()
    if re.fullmatch(r"gF[xyz]?|g[xyz]|[xyz]?gforce|g", base, flags=re.IGNORECASE) or re.fullmatch(r"TgF", base):
        return "g"
    return None


def parse_units(units: str | None) -> str | None:
    if units is None:
        return None
    u = _ALIASES.get(units.strip().lower())
    if u is None:
        raise ParameterError(
            f"invalid parameter `units` = {units!r}: must be 'm/s2' or 'g'", "units", repr(units), "m/s2 | g"
        )
    return u


def to_ms2(a: npt.NDArray[np.float64], unit: str) -> npt.NDArray[np.float64]:
    return a * ACCEL_UNITS[unit]


def looks_like_g(a: npt.NDArray[np.float64]) -> str | None:
    """Why ``a`` (values with no stated unit) looks like g, or ``None``."""
    if a.size == 0:
        return None
    mean = float(np.mean(a))
    ac = a - mean
    rms = float(np.sqrt(np.mean(ac**2)))
    peak = float(np.max(np.abs(ac)))
    if 0.7 <= abs(mean) <= 1.3 and rms < 3.0:
        return f"its mean is {mean:.3g}: gravity left in reads 1 in g (9.81 in m/s²)"
    if abs(mean) < 0.3 and 0 < rms < 0.15 and peak < 2.0:
        return (
            f"its levels (RMS {rms:.3g}, peak {peak:.3g}) are those of a ride in g; in m/s² a ride is 0.3-10 m/s² RMS"
        )
    return None


def remove_dc(a: npt.NDArray[np.float64]) -> tuple[npt.NDArray[np.float64], float]:
    """``a`` minus its mean (gravity and any sensor offset), and the mean removed."""
    mean = float(np.mean(a))
    return a - mean, mean
