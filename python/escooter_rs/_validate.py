"""The one set of argument checks of the Python API, and the km/h -> m/s conversion.

Every public function checks its arguments with these helpers, so every bad
value is refused the same way: a :class:`~escooter_rs.errors.ParameterError`
naming the parameter, the value as the user wrote it (never a numpy repr such
as ``np.float64(0.1)``) and what is allowed. The command line maps the
parameter names to its option names (``escooter_rs.cli.errors``).
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from typing import Any, TypeVar

import numpy as np

from .errors import ParameterError

__all__ = [
    "show",
    "finite",
    "positive",
    "non_negative",
    "integer",
    "one_of",
    "speeds_kmh",
    "kmh_to_mps",
    "mps_to_kmh",
]

T = TypeVar("T")

#: km/h per m/s.
KMH_PER_MPS = 3.6


def show(value: Any) -> str:
    """A value as a user would write it: numpy scalars as plain numbers, strings quoted."""
    if isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, float):
        return f"{value:.12g}"
    if isinstance(value, str):
        return repr(value)
    if isinstance(value, np.ndarray):
        return f"an array of shape {value.shape}"
    return repr(value)


def _refuse(name: str, value: Any, allowed: str) -> ParameterError:
    return ParameterError(f"invalid parameter `{name}` = {show(value)}: must be {allowed}", name, show(value), allowed)


def _is_number(value: Any) -> bool:
    return not isinstance(value, (bool, np.bool_)) and isinstance(value, (int, float, np.integer, np.floating))


def finite(name: str, value: Any) -> float:
    """``value`` as a float; refused unless a finite real number."""
    if not _is_number(value) or not math.isfinite(float(value)):
        raise _refuse(name, value, "a finite number")
    return float(value)


def positive(name: str, value: Any) -> float:
    """``value`` as a float; refused unless finite and > 0."""
    if not _is_number(value) or not math.isfinite(float(value)) or not float(value) > 0:
        raise _refuse(name, value, "finite and > 0")
    return float(value)


def non_negative(name: str, value: Any) -> float:
    """``value`` as a float; refused unless finite and >= 0."""
    if not _is_number(value) or not math.isfinite(float(value)) or not float(value) >= 0:
        raise _refuse(name, value, "finite and >= 0")
    return float(value)


def integer(name: str, value: Any, *, minimum: int | None = None, maximum: int | None = None) -> int:
    """``value`` as an int; refused unless a whole number in [minimum, maximum].

    Floats that are whole numbers (``4.0``, as TOML and JSON may give them) are accepted.
    """
    ok = _is_number(value) and math.isfinite(float(value)) and float(value).is_integer()
    if ok:
        v = int(value)
        ok = (minimum is None or v >= minimum) and (maximum is None or v <= maximum)
    if not ok:
        if minimum is not None and maximum is not None:
            allowed = f"an integer in [{minimum}, {maximum}]"
        elif minimum is not None:
            allowed = f"an integer >= {minimum}"
        elif maximum is not None:
            allowed = f"an integer <= {maximum}"
        else:
            allowed = "an integer"
        raise _refuse(name, value, allowed)
    return int(value)


def one_of(name: str, value: T, choices: Iterable[T]) -> T:
    """``value`` if it is one of ``choices``; refused naming them otherwise."""
    options = tuple(choices)
    if value not in options:
        raise _refuse(name, value, "one of " + ", ".join(str(c) for c in options))
    return value


def speeds_kmh(name: str, value: Any) -> tuple[float, ...]:
    """One speed or a sequence of them, km/h, each finite and > 0, as a tuple."""
    if _is_number(value):
        return (positive(name, value),)
    if isinstance(value, (str, bytes)) or not isinstance(value, (Sequence, np.ndarray)):
        raise ParameterError(
            f"invalid parameter `{name}` = {show(value)}: must be a speed in km/h or a sequence of them",
            name,
            show(value),
            "a number or a sequence of numbers > 0",
        )
    out = tuple(positive(name, v) for v in np.asarray(value, dtype=object).ravel())
    if not out:
        raise ParameterError(
            f"invalid parameter `{name}`: at least one speed is needed", name, "[]", "one or more speeds > 0"
        )
    return out


def kmh_to_mps(speed_kmh: float) -> float:
    """km/h to m/s (the core works in SI)."""
    return float(speed_kmh) / KMH_PER_MPS


def mps_to_kmh(speed_mps: float) -> float:
    """m/s to km/h."""
    return float(speed_mps) * KMH_PER_MPS
