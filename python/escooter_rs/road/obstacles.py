"""Analytic lumped obstacles: seed 000's blocks, steps, ramps, potholes, sine bumps.

The geometry is defined once, in the Rust core (``rust/core/road/obstacle.rs``);
:meth:`Obstacle.height_m` evaluates it there.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from .. import _core
from ..errors import ParameterError

__all__ = ["Obstacle", "obstacle", "OBSTACLE_DEFAULT_X_M", "SEED000_BLOCKS", "BLOCK_CHAMFER_M", "OBSTACLE_SHAPES"]

#: Seed 000 Table 1: (height, length) in metres.
SEED000_BLOCKS = {"A": (0.010, 0.080), "B": (0.010, 0.020), "C": (0.004, 0.040)}
#: Default obstacle position: at 19 km/h the front wheel meets it at 0.81 s, as in seed 000.
OBSTACLE_DEFAULT_X_M = 4.275
#: Edge chamfer of the seed 000 blocks (case format), m.
BLOCK_CHAMFER_M = 0.0005
#: Shapes the core knows.
OBSTACLE_SHAPES = ("block", "step", "ramp", "pothole", "sine_bump")


@dataclass(frozen=True)
class Obstacle:
    """An analytic obstacle. ``shape`` is one of block, step, ramp, pothole, sine_bump;
    ``params`` are its dimensions (``start_x_m``, ``length_m``, ``height_m`` or ``depth_m``, ``chamfer_m``)."""

    shape: str
    params: dict[str, float]

    def to_item(self) -> dict[str, Any]:
        if self.shape not in OBSTACLE_SHAPES:
            raise ParameterError(
                f"invalid obstacle shape {self.shape!r}: must be one of {', '.join(OBSTACLE_SHAPES)}",
                "shape",
                repr(self.shape),
                " | ".join(OBSTACLE_SHAPES),
            )
        for k, v in self.params.items():
            if not (isinstance(v, (int, float)) and math.isfinite(v)):
                raise ParameterError(f"invalid parameter `{k}` = {v!r}: must be finite", k, repr(v), "finite")
        return {"kind": "obstacle", "shape": self.shape, **self.params}

    def height_m(self, x_m: np.ndarray) -> np.ndarray:
        """Geometric height (m) at ``x_m``, evaluated by the core (the one definition of the shapes)."""
        x = np.asarray(x_m, dtype=float)
        h, _slope = _core.road_height_slope(
            json.dumps({"items": [self.to_item()]}), None, None, np.ascontiguousarray(x.ravel())
        )
        return np.asarray(h).reshape(x.shape)


def obstacle(name: str, at_x_m: float = OBSTACLE_DEFAULT_X_M) -> Obstacle:
    """Seed 000 Table 1 block A (10 × 80 mm), B (10 × 20 mm) or C (4 × 40 mm) starting at ``at_x_m``."""
    key = name.upper()
    if key not in SEED000_BLOCKS:
        raise ParameterError(
            f"invalid parameter `obstacle` = {name!r}: must be one of A, B, C (seed 000 Table 1)",
            "obstacle",
            repr(name),
            "A | B | C",
        )
    h, L = SEED000_BLOCKS[key]
    return Obstacle("block", {"start_x_m": float(at_x_m), "length_m": L, "height_m": h, "chamfer_m": BLOCK_CHAMFER_M})
