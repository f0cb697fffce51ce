"""A road as a sum of components (obstacles, profiles, items only the core evaluates).

Heights are geometric (what a profilometer measures), in metres, along the
track abscissa x (m); the front contact is at x = 0 at t = 0 unless a run says
otherwise. Road kinds that are not obstacles or profiles (ISO 8608
realisations) join a road as core items through their ``to_road()``.
"""

from __future__ import annotations

import json
import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .. import _core
from .. import _validate as check
from ..errors import ParameterError
from .obstacles import Obstacle
from .profile import Profile

__all__ = ["Road", "as_road", "sample_road"]


@dataclass(frozen=True)
class Road:
    """A sum of components; an empty road is flat ground."""

    obstacles: tuple[Obstacle, ...] = ()
    profiles: tuple[Profile, ...] = ()
    extra_items: tuple[dict[str, Any], ...] = field(default=())

    def __add__(self, other: Road | Obstacle | Profile) -> Road:
        o = as_road(other)
        return Road(self.obstacles + o.obstacles, self.profiles + o.profiles, self.extra_items + o.extra_items)

    def to_core(self) -> tuple[str, np.ndarray | None, np.ndarray | None]:
        """(JSON of the analytic items, profile x, profile h) for the Rust core.
        Several profiles are summed on the union of their grids."""
        items = [o.to_item() for o in self.obstacles] + list(self.extra_items)
        if not self.profiles:
            return json.dumps({"items": items}), None, None
        if len(self.profiles) == 1:
            p = self.profiles[0]
            return json.dumps({"items": items}), p.x_m, p.h_m
        lo = max(p.x_m[0] for p in self.profiles)
        hi = min(p.x_m[-1] for p in self.profiles)
        x = np.unique(np.concatenate([p.x_m for p in self.profiles]))
        x = x[(x >= lo) & (x <= hi)]
        h = sum((p.height_m(x) for p in self.profiles), np.zeros_like(x))
        return json.dumps({"items": items}), x, h

    def height_m(self, x_m: Sequence[float] | np.ndarray) -> np.ndarray:
        """Geometric height (m) at ``x_m``: every component evaluated by the core, as a run sees it
        (profiles interpolated linearly, ISO 8608 items summed directly)."""
        x = np.asarray(x_m, dtype=float)
        road_json, px, ph = self.to_core()
        h, _slope = _core.road_height_slope(road_json, px, ph, np.ascontiguousarray(x.ravel()))
        return np.asarray(h).reshape(x.shape)


def as_road(road: Road | Obstacle | Profile | None) -> Road:
    if road is None:
        return Road()
    if isinstance(road, Road):
        return road
    if isinstance(road, Obstacle):
        return Road(obstacles=(road,))
    if isinstance(road, Profile):
        return Road(profiles=(road,))
    to_road = getattr(road, "to_road", None)
    if callable(to_road):
        r = to_road()
        if isinstance(r, Road):
            return r
    raise ParameterError(
        f"invalid parameter `road`: {type(road).__name__} is not a road",
        "road",
        type(road).__name__,
        "Road | Obstacle | Profile | Iso8608Road",
    )


def sample_road(road: Any, length_m: float, dx_m: float, *, start_x_m: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """Sample any road (obstacles, profiles, ISO 8608 items) on a grid: (x_m, h_m).
    ISO 8608 items go through the exact fast path."""
    r = as_road(road)
    length_m = check.positive("length_m", length_m)
    dx_m = check.positive("dx_m", dx_m)
    start_x_m = check.finite("start_x_m", start_x_m)
    count = int(math.floor(length_m / dx_m * (1 + 1e-12))) + 1
    x = start_x_m + dx_m * np.arange(count)
    iso = [it for it in r.extra_items if it.get("kind") == "iso8608"]
    rest = Road(r.obstacles, r.profiles, tuple(it for it in r.extra_items if it.get("kind") != "iso8608"))
    road_json, px, ph = rest.to_core()
    h, _ = _core.road_height_slope(road_json, px, ph, x)
    h = np.array(h)
    for it in iso:
        spec = {k: v for k, v in it.items() if k not in ("kind", "seed", "realisation", "grids")}
        hi, _ = _core.iso8608_sample(
            json.dumps(spec),
            int(it["seed"]),
            [int(it.get("realisation", 0))],
            start_x_m=start_x_m,
            dx_m=dx_m,
            count=count,
        )
        h += hi[0]
    return x, h
