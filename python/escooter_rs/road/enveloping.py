"""Quasi-static tyre enveloping (seed 000 §2.1–2.3; docs/roads.md): of short obstacles
(:func:`envelope`), and of any road a run rolls over (:class:`Enveloping`, used by
``simulate(..., envelope=...)``, ``monte_carlo(..., envelope=...)`` and ``--envelope``).

The filter itself is in Rust (``rust/core/road/envelope.rs``, ``enveloped.rs``).
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from typing import Any

import numpy as np

from .. import _core
from .. import _validate as check
from ..errors import ParameterError
from .composite import Road, as_road
from .obstacles import Obstacle
from .profile import Profile

__all__ = [
    "bench_wheel_load_n",
    "envelope",
    "envelope_footprint",
    "measured_envelope",
    "Enveloping",
    "as_enveloping",
    "enveloped_road",
    "DEFAULT_WHEEL_RADIUS_M",
]

#: CHOICE: tyre radius when none is given, m (an 8-inch scooter tyre; FORMAT.md's wheels have
#: ``radius_m`` 0.127 front and 0.1 rear: pass a case's values as ``Enveloping(radius_m=(f, r))``).
DEFAULT_WHEEL_RADIUS_M = 0.1


@dataclass(frozen=True)
class Enveloping:
    """Tyre enveloping of a run's whole road, per wheel (docs/roads.md, "Enveloping on any road").

    The wheel load is the model's static load on that wheel and the tyre law the model's, so
    the footprint is the model's own; ``radius_m`` is (front, rear). The ground is sampled every
    ``tread_step_m`` and the hub height solved every ``hub_every`` samples.
    """

    radius_m: tuple[float, float] = (DEFAULT_WHEEL_RADIUS_M, DEFAULT_WHEEL_RADIUS_M)
    tread_step_m: float = 1e-3
    hub_every: int = 2

    def to_json(self) -> str:
        r = tuple(self.radius_m) if not isinstance(self.radius_m, (int, float)) else (self.radius_m, self.radius_m)
        if len(r) != 2:
            raise ParameterError(
                f"invalid parameter `envelope.radius_m` = {self.radius_m!r}: must be (front, rear)",
                "envelope.radius_m",
                repr(self.radius_m),
                "(front, rear) in m",
            )
        return json.dumps(
            {
                "radius_m": [
                    check.positive("envelope.radius_m", float(r[0])),
                    check.positive("envelope.radius_m", float(r[1])),
                ],
                "tread_step_m": check.positive("envelope.tread_step_m", float(self.tread_step_m)),
                "hub_every": check.integer("envelope.hub_every", self.hub_every, minimum=1),
            }
        )


def as_enveloping(envelope: bool | Enveloping | None) -> Enveloping | None:
    """``None``/``False``: point contact; ``True``: :class:`Enveloping` defaults; an :class:`Enveloping` as given."""
    if envelope is None or envelope is False:
        return None
    if envelope is True:
        return Enveloping()
    if isinstance(envelope, Enveloping):
        return envelope
    raise ParameterError(
        f"invalid parameter `envelope` = {envelope!r}: must be True, False or an Enveloping",
        "envelope",
        repr(envelope),
        "bool | Enveloping",
    )


def enveloped_road(
    model: Any, road: Road | Obstacle | Profile, x_lo_m: float, x_hi_m: float, envelope: bool | Enveloping = True
) -> dict[str, Profile]:
    """Each wheel's effective road (``{"front": Profile, "rear": Profile}``) for hub positions
    in ``[x_lo_m, x_hi_m]``: what ``simulate(model, road, envelope=...)`` feeds the tyres."""
    env = as_enveloping(envelope) or Enveloping()
    road_json, px, ph = as_road(road).to_core()
    out = _core.envelope_road(
        model.to_json(),
        road_json,
        px,
        ph,
        x_lo_m=check.finite("x_lo_m", x_lo_m),
        x_hi_m=check.finite("x_hi_m", x_hi_m),
        envelope_json=env.to_json(),
    )
    return {
        w: Profile(np.asarray(out[w]["x_m"]), np.asarray(out[w]["h_m"]), source=f"enveloped ({w} tyre)")
        for w in ("front", "rear")
    }


def bench_wheel_load_n(deck_load_kg: float) -> float:
    """Rear-wheel load (N) on the seed 000 enveloping bench with ``deck_load_kg`` on the deck centre."""
    return float(_core.bench_wheel_load_n(float(deck_load_kg)))


def _load(load_n: float | None, deck_load_kg: float | None) -> float:
    if (load_n is None) == (deck_load_kg is None):
        raise ParameterError(
            "give exactly one of load_n or deck_load_kg", "load_n", repr(load_n), "exactly one of load_n / deck_load_kg"
        )
    return float(load_n) if load_n is not None else bench_wheel_load_n(float(deck_load_kg))  # type: ignore[arg-type]


def envelope_footprint(
    *, load_n: float | None = None, deck_load_kg: float | None = None, pressure_bar: float = 2.5, radius_m: float = 0.1
) -> tuple[float, float]:
    """(static deflection δ0, footprint half-length a), m, of the enveloping tire (seed 000 Table 2 law)."""
    return _core.envelope_footprint(
        radius_m=float(radius_m), load_n=_load(load_n, deck_load_kg), pressure_bar=float(pressure_bar)
    )


def envelope(
    road: Road | Obstacle | Profile,
    x_m: Any,
    *,
    load_n: float | None = None,
    deck_load_kg: float | None = None,
    pressure_bar: float = 2.5,
    radius_m: float = 0.1,
    tread_step_m: float | None = None,
) -> Profile:
    """Effective road (hub rise at constant load) over ``road`` at hub positions ``x_m``.

    Quasi-static geometric filter (see docs/roads.md): the undeformed tire
    circle of radius ``radius_m`` pressed into the ground by a bed calibrated
    so the flat footprint carries the load at the static deflection of seed
    000's quadratic law at ``pressure_bar`` (1.5, 2.0, 2.5). Give the wheel
    load ``load_n`` or the bench's ``deck_load_kg``. The tread is resolved to R/2000 (the
    blocks' 0.5 mm chamfers) unless ``tread_step_m`` is given. Returns a :class:`Profile`.
    """
    x = np.ascontiguousarray(x_m, dtype=float)
    road_json, px, ph = as_road(road).to_core()
    h = _core.envelope(
        road_json,
        px,
        ph,
        x,
        radius_m=float(radius_m),
        load_n=_load(load_n, deck_load_kg),
        pressure_bar=float(pressure_bar),
        tread_step_m=None if tread_step_m is None else check.positive("tread_step_m", tread_step_m),
    )
    return Profile(x, h, source="envelope")


def measured_envelope(points_x_m: Any, points_rise_m: Any, x_m: Any = None, *, dx_m: float = 0.0005) -> Profile:
    """A measured quasi-static envelope (x, hub rise) as a road: PCHIP through the points
    (seed 000's fit), sampled on ``x_m`` (default: the points' span at ``dx_m``)."""
    px = np.ascontiguousarray(points_x_m, dtype=float)
    py = np.ascontiguousarray(points_rise_m, dtype=float)
    if x_m is None:
        if px.size < 2 or not np.all(np.isfinite(px)):
            raise ParameterError(
                "a measured envelope needs >= 2 finite points", "points_x_m", str(px.size), ">= 2 finite points"
            )
        x = np.arange(px[0], px[-1] + 0.5 * dx_m, check.positive("dx_m", dx_m))
    else:
        x = np.ascontiguousarray(x_m, dtype=float)
    return Profile(x, _core.measured_envelope(px, py, x), source="measured envelope")
