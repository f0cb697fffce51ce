"""Quasi-static tire enveloping of short obstacles (seed 000 §2.1–2.3; docs/roads.md).

The filter itself is in Rust (``rust/core/road/envelope.rs``).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from .. import _core
from .. import _validate as check
from ..errors import ParameterError
from .composite import Road, as_road
from .obstacles import Obstacle
from .profile import Profile

__all__ = ["bench_wheel_load_n", "envelope", "envelope_footprint", "measured_envelope"]


def bench_wheel_load_n(deck_load_kg: float) -> float:
    """Rear-wheel load (N) on the seed 000 enveloping bench with ``deck_load_kg`` on the deck centre."""
    return float(_core.bench_wheel_load_n(float(deck_load_kg)))


def _load(load_n: float | None, deck_load_kg: float | None) -> float:
    if (load_n is None) == (deck_load_kg is None):
        raise ParameterError("give exactly one of load_n or deck_load_kg", "load_n", repr(load_n), "exactly one of load_n / deck_load_kg")
    return float(load_n) if load_n is not None else bench_wheel_load_n(float(deck_load_kg))  # type: ignore[arg-type]


def envelope_footprint(*, load_n: float | None = None, deck_load_kg: float | None = None, pressure_bar: float = 2.5, radius_m: float = 0.1) -> tuple[float, float]:
    """(static deflection δ0, footprint half-length a), m, of the enveloping tire (seed 000 Table 2 law)."""
    return _core.envelope_footprint(radius_m=float(radius_m), load_n=_load(load_n, deck_load_kg), pressure_bar=float(pressure_bar))


def envelope(
    road: Road | Obstacle | Profile,
    x_m: Any,
    *,
    load_n: float | None = None,
    deck_load_kg: float | None = None,
    pressure_bar: float = 2.5,
    radius_m: float = 0.1,
) -> Profile:
    """Effective road (hub rise at constant load) over ``road`` at hub positions ``x_m``.

    Quasi-static geometric filter (see docs/roads.md): the undeformed tire
    circle of radius ``radius_m`` pressed into the ground by a bed calibrated
    so the flat footprint carries the load at the static deflection of seed
    000's quadratic law at ``pressure_bar`` (1.5, 2.0, 2.5). Give the wheel
    load ``load_n`` or the bench's ``deck_load_kg``. Returns a :class:`Profile`.
    """
    x = np.ascontiguousarray(x_m, dtype=float)
    road_json, px, ph = as_road(road).to_core()
    h = _core.envelope(road_json, px, ph, x, radius_m=float(radius_m), load_n=_load(load_n, deck_load_kg), pressure_bar=float(pressure_bar))
    return Profile(x, h, source="envelope")


def measured_envelope(points_x_m: Any, points_rise_m: Any, x_m: Any = None, *, dx_m: float = 0.0005) -> Profile:
    """A measured quasi-static envelope (x, hub rise) as a road: PCHIP through the points
    (seed 000's fit), sampled on ``x_m`` (default: the points' span at ``dx_m``)."""
    px = np.ascontiguousarray(points_x_m, dtype=float)
    py = np.ascontiguousarray(points_rise_m, dtype=float)
    if x_m is None:
        if px.size < 2 or not np.all(np.isfinite(px)):
            raise ParameterError("a measured envelope needs >= 2 finite points", "points_x_m", str(px.size), ">= 2 finite points")
        x = np.arange(px[0], px[-1] + 0.5 * dx_m, check.positive("dx_m", dx_m))
    else:
        x = np.ascontiguousarray(x_m, dtype=float)
    return Profile(x, _core.measured_envelope(px, py, x), source="measured envelope")
