"""The vertical of a three-axis recording that holds gravity: the mean acceleration vector.

An accelerometer at rest reads the specific force, +9.81 m/s² pointing *up*. Over a ride
the vehicle's own accelerations average out, so the mean of the three-axis signal points
up and its length is gravity (docs/recordings.md, "Gravity alignment"):

```text
g   = (1/N) Σ a_k                  u = g / |g|            (up, in sensor axes)
e   = sign(u_j) e_j,  j = argmax |u_j|                   (the sensor axis nearest to up)
R   = I + [v]x + [v]x² / (1 + c),  v = u × e,  c = u · e  (smallest rotation taking u onto e)
b_k = R a_k                                              (rotated: b_k · e = a_k · u)
vertical_k   = a_k · u − |g|                             (gravity removed, positive up)
horizontal_k = the two components of b_k other than j    (in the plane normal to u)
tilt = arccos(c)                                         (angle of that sensor axis from vertical)
```

Assumed: the sensor's orientation is fixed over the record (a phone clamped in a holder).
A phone that shifts in its holder turns part of the vertical into the horizontals and
back; :func:`gravity_align` measures that: ``orientation_spread_deg`` is the largest angle
between the whole record's up and the mean up of any ``block_s`` block, stated so the
caller can warn.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from ..errors import ParameterError

__all__ = ["GravityAligned", "gravity_align", "MIN_GRAVITY_MS2"]

#: Below this mean acceleration (m/s²) the record holds no gravity to find the vertical from.
MIN_GRAVITY_MS2 = 4.0
_AXES = "xyz"


@dataclass(frozen=True)
class GravityAligned:
    """A three-axis record turned so that its mean acceleration is vertical."""

    vertical_ms2: npt.NDArray[np.float64]
    """Acceleration along up, gravity removed (m/s², positive up), shape (n,)."""
    horizontal_ms2: npt.NDArray[np.float64]
    """The two components normal to up (m/s²), shape (n, 2), mean zero."""
    gravity_ms2: float
    """|mean acceleration| (m/s²): gravity as the sensor read it."""
    up_sensor: npt.NDArray[np.float64]
    """Unit vector of up in sensor axes, shape (3,)."""
    up_axis: str
    """The signed sensor axis nearest to up, e.g. ``"-x"``."""
    tilt_deg: float
    """Angle between up and that sensor axis (degrees)."""
    horizontal_axes: tuple[str, str]
    """The sensor axes the two horizontals are turned from, e.g. ``("y", "z")``."""
    rotation: npt.NDArray[np.float64]
    """R (3x3): ``R @ a`` has the vertical along ``up_axis``."""
    orientation_spread_deg: float | None
    """Largest angle between up and the mean up of a ``block_s`` block; ``None`` without ``fs_hz``."""


def _rotation_onto(u: npt.NDArray[np.float64], e: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
    """Smallest rotation taking unit vector ``u`` onto unit vector ``e`` (Rodrigues; needs u·e > 0)."""
    v = np.cross(u, e)
    c = float(u @ e)
    vx = np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])
    return np.eye(3) + vx + vx @ vx / (1.0 + c)


def gravity_align(acc_ms2: npt.ArrayLike, *, fs_hz: float | None = None, block_s: float = 10.0) -> GravityAligned:
    """Vertical and horizontal accelerations of ``acc_ms2`` (n, 3), sensor axes, gravity included.

    See the module doc for the equations and what is assumed. Refused (``ParameterError``)
    when the mean is under :data:`MIN_GRAVITY_MS2`: a record with gravity removed has no
    vertical to find; name the vertical column instead (``--column``).
    """
    a = np.asarray(acc_ms2, dtype=float)
    if a.ndim != 2 or a.shape[1] != 3 or a.shape[0] < 2:
        raise ParameterError(
            f"invalid parameter `acc_ms2`: must be (n, 3) with n >= 2, got shape {a.shape}",
            "acc_ms2",
            str(a.shape),
            "(n, 3)",
        )
    if not np.all(np.isfinite(a)):
        raise ParameterError("invalid parameter `acc_ms2`: holds NaN or inf", "acc_ms2", "non-finite", "finite values")
    g = a.mean(axis=0)
    g_norm = float(np.linalg.norm(g))
    if g_norm < MIN_GRAVITY_MS2:
        raise ParameterError(
            f"the mean acceleration is {g_norm:.3g} m/s^2: the record holds no gravity to find the vertical from (an "
            "export with gravity removed, or values in g read as m/s^2?); give --units g, or name the vertical "
            "column with --column",
            "acc_ms2",
            f"|mean| = {g_norm:.3g} m/s^2",
            f">= {MIN_GRAVITY_MS2:g} m/s^2 (gravity in the signal)",
        )
    u = g / g_norm
    j = int(np.argmax(np.abs(u)))
    sign = 1.0 if u[j] > 0 else -1.0
    e = np.zeros(3)
    e[j] = sign
    rot = _rotation_onto(u, e)
    b = a @ rot.T
    vertical = a @ u - g_norm
    others = tuple(k for k in range(3) if k != j)
    horizontal = np.ascontiguousarray(b[:, list(others)])
    tilt = math.degrees(math.acos(min(1.0, abs(float(u[j])))))
    spread = None
    if fs_hz is not None:
        m = max(2, int(round(block_s * fs_hz)))
        nb = a.shape[0] // m
        if nb >= 2:
            blocks = a[: nb * m].reshape(nb, m, 3).mean(axis=1)
            cosines = blocks @ u / np.linalg.norm(blocks, axis=1)
            spread = math.degrees(math.acos(float(np.clip(cosines.min(), -1.0, 1.0))))
        else:
            spread = 0.0
    return GravityAligned(
        vertical_ms2=np.ascontiguousarray(vertical),
        horizontal_ms2=horizontal,
        gravity_ms2=g_norm,
        up_sensor=u,
        up_axis=("-" if sign < 0 else "+") + _AXES[j],
        tilt_deg=tilt,
        horizontal_axes=(_AXES[others[0]], _AXES[others[1]]),
        rotation=rot,
        orientation_spread_deg=spread,
    )
