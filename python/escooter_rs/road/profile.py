"""Tabulated road profiles (``x_m,h_m``), linearly interpolated."""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .._text import read_text
from ..errors import ParameterError, RecordingFormatError

__all__ = ["Profile", "read_profile_csv"]


@dataclass(frozen=True)
class Profile:
    """A tabulated profile, linearly interpolated; x strictly increasing."""

    x_m: np.ndarray
    h_m: np.ndarray
    source: str = "array"

    def __post_init__(self) -> None:
        x = np.ascontiguousarray(self.x_m, dtype=float)
        h = np.ascontiguousarray(self.h_m, dtype=float)
        if x.ndim != 1 or h.ndim != 1 or x.shape != h.shape:
            raise ParameterError(
                f"profile x_m and h_m must be 1-D of equal length (got {x.shape} and {h.shape})",
                "h_m",
                str(h.shape),
                f"shape {x.shape}",
            )
        if x.size < 2:
            raise ParameterError("a profile needs at least 2 rows", "x_m", str(x.size), ">= 2 rows")
        object.__setattr__(self, "x_m", x)
        object.__setattr__(self, "h_m", h)

    def height_m(self, x_m: np.ndarray) -> np.ndarray:
        return np.interp(x_m, self.x_m, self.h_m)


def read_profile_csv(path: str | Path) -> Profile:
    """Read a ``x_m,h_m`` CSV; errors name the file, column and row."""
    p = Path(path)
    text = read_text(p, "road profile")
    rows = list(csv.reader(text.splitlines()))
    if not rows or [c.strip() for c in rows[0][:2]] != ["x_m", "h_m"]:
        raise RecordingFormatError(
            f"{p}: header must be 'x_m,h_m' (got {','.join(rows[0]) if rows else 'an empty file'})", file=str(p), row=1
        )
    xs, hs = [], []
    for i, r in enumerate(rows[1:], start=2):
        if not r or all(not c.strip() for c in r):
            continue
        if len(r) < 2:
            raise RecordingFormatError(f"{p}: row {i}: expected 2 columns x_m,h_m", file=str(p), row=i)
        for col, cell, out in (("x_m", r[0], xs), ("h_m", r[1], hs)):
            try:
                v = float(cell)
            except ValueError:
                raise RecordingFormatError(
                    f"{p}: row {i}, column {col}: {cell!r} is not a number", file=str(p), column=col, row=i
                ) from None
            if not math.isfinite(v):
                raise RecordingFormatError(
                    f"{p}: row {i}, column {col}: value {cell!r} is not finite", file=str(p), column=col, row=i
                )
            out.append(v)
        if len(xs) > 1 and not xs[-1] > xs[-2]:
            raise RecordingFormatError(
                f"{p}: row {i}, column x_m: {xs[-1]} is not greater than the previous {xs[-2]} (x must increase "
                "strictly)",
                file=str(p),
                column="x_m",
                row=i,
            )
    if len(xs) < 2:
        raise RecordingFormatError(f"{p}: a profile needs at least 2 data rows", file=str(p))
    return Profile(np.array(xs), np.array(hs), source=str(p))
