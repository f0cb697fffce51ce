"""The parameter space of a sensitivity study or an optimisation: each parameter's name and range.

A parameter is a factor of :mod:`escooter_rs.sweep.design` (frame mass geometry, ``rider_mass_kg``,
``pressure_bar``, or any numeric model key path such as ``tire_front.k_n_per_m``), varied either
**continuously** over ``[low, high]`` (uniform) or over **discrete levels** (each equally likely;
``pressure_bar`` has only seed 000 Table 2's 1.5, 2.0 and 2.5 bar). Samplers work on the unit cube;
:meth:`ParameterSpace.values` maps a unit-cube point to parameter values: ``low + u (high − low)``
for a range, level ``floor(u · n)`` for n levels (the quantile transform of a discrete uniform
variable, so Sobol and Morris treat a discrete factor like any other input).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..errors import ParameterError
from ..model import ScooterModel
from ..sweep.design import Factor

__all__ = ["Parameter", "ParameterSpace"]


@dataclass(frozen=True)
class Parameter:
    """One parameter: a factor name with a continuous range ``(low, high)`` or discrete ``levels``."""

    name: str
    low: float = math.nan
    high: float = math.nan
    levels: tuple[float, ...] | None = None

    @property
    def discrete(self) -> bool:
        return self.levels is not None

    @property
    def bounds(self) -> tuple[float, float]:
        """(min, max) of the values the parameter takes."""
        if self.levels is not None:
            return (min(self.levels), max(self.levels))
        return (self.low, self.high)

    def check(self, base: ScooterModel | None = None, where: str = "parameters", *, model: bool = True) -> None:
        """Name (with ``model``: a known factor or numeric key path of ``base``) and range;
        ParameterError naming ``where.name``."""
        key = f"{where}.{self.name}"
        if self.levels is not None:
            if model:
                Factor(self.name, tuple(self.levels)).check(base)
            elif len(set(self.levels)) != len(self.levels):
                raise ParameterError(
                    f"`{key}` repeats a level: {list(self.levels)}", key, repr(list(self.levels)), "distinct levels"
                )
            if len(self.levels) < 2:
                raise ParameterError(
                    f"`{key}`: give two or more levels (one level is a constant, not a parameter)",
                    key,
                    repr(list(self.levels)),
                    "two or more distinct levels",
                )
            return
        for label, v in (("low", self.low), ("high", self.high)):
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
                raise ParameterError(
                    f"`{key}.{label}` = {v!r} is not a finite number", f"{key}.{label}", repr(v), "a finite number"
                )
        if model:
            Factor(self.name, (float(self.low), float(self.high))).check(base)
        if not self.high > self.low:
            raise ParameterError(
                f"`{key}`: low = {self.low:g} must be below high = {self.high:g}",
                key,
                f"[{self.low:g}, {self.high:g}]",
                "low < high",
            )

    def value(self, u: float) -> float:
        """The value at unit-cube coordinate ``u`` in [0, 1]."""
        if self.levels is not None:
            i = min(int(math.floor(u * len(self.levels))), len(self.levels) - 1)
            return float(self.levels[max(i, 0)])
        return float(self.low + u * (self.high - self.low))

    def to_dict(self) -> dict[str, Any]:
        if self.levels is not None:
            return {"name": self.name, "levels": [float(v) for v in self.levels]}
        return {"name": self.name, "low": float(self.low), "high": float(self.high)}

    @classmethod
    def from_spec(cls, name: str, spec: Any, where: str = "parameters") -> Parameter:
        """From a TOML value: ``[low, high]``, ``{low = L, high = H}``, ``{levels = [...]}`` or
        ``{reference = R, percent = [p_low, p_high]}`` (a range as percentages of R)."""
        key = f"{where}.{name}"
        allowed = "[low, high] | {low, high} | {levels = [...]} | {reference, percent = [p_low, p_high]}"
        if isinstance(spec, Mapping):
            keys = set(spec)
            if keys == {"low", "high"}:
                return cls(name, _num(spec["low"], f"{key}.low"), _num(spec["high"], f"{key}.high"))
            if keys == {"levels"}:
                levels = spec["levels"]
                if not isinstance(levels, Sequence) or isinstance(levels, str):
                    raise ParameterError(
                        f"`{key}.levels` must be a list of numbers", f"{key}.levels", repr(levels), "a list of numbers"
                    )
                return cls(name, levels=tuple(_num(v, f"{key}.levels") for v in levels))
            if keys == {"reference", "percent"}:
                ref = _num(spec["reference"], f"{key}.reference")
                pct = spec["percent"]
                if not isinstance(pct, Sequence) or isinstance(pct, str) or len(pct) != 2:
                    raise ParameterError(
                        f"`{key}.percent` must be [p_low, p_high]", f"{key}.percent", repr(pct), "[p_low, p_high]"
                    )
                lo, hi = (ref * (1 + _num(p, f"{key}.percent") / 100.0) for p in pct)
                return cls(name, min(lo, hi), max(lo, hi))
            raise ParameterError(
                f"`{key}`: unknown form {sorted(keys)} (give {allowed})", key, repr(sorted(keys)), allowed
            )
        if isinstance(spec, Sequence) and not isinstance(spec, str) and len(spec) == 2:
            return cls(name, _num(spec[0], f"{key}[0]"), _num(spec[1], f"{key}[1]"))
        raise ParameterError(f"`{key}`: give a range or levels, got {spec!r}", key, repr(spec), allowed)


def _num(v: Any, key: str) -> float:
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(float(v)):
        raise ParameterError(f"`{key}` = {v!r} is not a finite number", key, repr(v), "a finite number")
    return float(v)


@dataclass(frozen=True)
class ParameterSpace:
    """The parameters of a study, in order (the columns of every sample matrix)."""

    parameters: tuple[Parameter, ...]

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(p.name for p in self.parameters)

    @property
    def dimension(self) -> int:
        return len(self.parameters)

    def check(self, base: ScooterModel | None = None, where: str = "parameters", *, model: bool = True) -> None:
        """Every parameter (:meth:`Parameter.check`) and their combination."""
        if not self.parameters:
            raise ParameterError(
                f"no parameters: give at least one under [{where}]", where, "{}", "one or more parameters"
            )
        names = self.names
        if len(set(names)) != len(names):
            raise ParameterError(
                f"a parameter is given twice: {list(names)}", where, repr(list(names)), "distinct parameters"
            )
        if "frame_iyy_origin_kgm2" in names and "frame_iyy_cog_kgm2" in names:
            raise ParameterError(
                "contradictory parameters: the frame inertia about the origin and about the CoG",
                where,
                "frame_iyy_origin_kgm2 + frame_iyy_cog_kgm2",
                "one of them",
            )
        for p in self.parameters:
            p.check(base, where, model=model)

    def salib_problem(self) -> dict[str, Any]:
        """SALib's problem dict on the unit cube (the mapping to values is :meth:`values`)."""
        return {"num_vars": self.dimension, "names": list(self.names), "bounds": [[0.0, 1.0]] * self.dimension}

    def values(self, unit: np.ndarray) -> np.ndarray:
        """Unit-cube rows (n, d) -> parameter values (n, d)."""
        u = np.atleast_2d(np.asarray(unit, dtype=float))
        out = np.empty_like(u)
        for j, p in enumerate(self.parameters):
            if p.levels is not None:
                idx = np.clip(np.floor(u[:, j] * len(p.levels)).astype(int), 0, len(p.levels) - 1)
                out[:, j] = np.asarray(p.levels, dtype=float)[idx]
            else:
                out[:, j] = p.low + u[:, j] * (p.high - p.low)
        return out

    def point(self, row: Sequence[float]) -> dict[str, float]:
        """A row of values as {name: value}."""
        return {n: float(v) for n, v in zip(self.names, row)}

    def reference(self, base: ScooterModel) -> dict[str, float]:
        """The base model's value of every parameter (the reference design of an optimisation)."""
        out = {}
        for p in self.parameters:
            out[p.name] = float(reference_value(base, p.name))
        return out

    def to_dict(self) -> list[dict[str, Any]]:
        return [p.to_dict() for p in self.parameters]


def reference_value(base: ScooterModel, name: str) -> float:
    """The base model's value of a factor (frame mass geometry, rider mass, pressure or key path)."""
    f = base.frame
    named = {
        "frame_mass_kg": f.mass_kg,
        "frame_cog_x_m": f.cog_x_m,
        "frame_cog_z_m": f.cog_z_m,
        "frame_iyy_cog_kgm2": f.iyy_cog_kgm2,
        "frame_iyy_origin_kgm2": f.iyy_cog_kgm2 + f.mass_kg * (f.cog_x_m**2 + f.cog_z_m**2),
        "rider_mass_kg": base.rider.mass_kg,
    }
    if name in named:
        return float(named[name])
    if name == "pressure_bar":
        from ..model import preset

        for bar in (1.5, 2.0, 2.5):
            law = preset("seed000", pressure_bar=bar).tire_front
            if (
                base.tire_front.law == "quadratic"
                and base.tire_front.a1_n_per_m == law.a1_n_per_m
                and base.tire_front.a2_n_per_m2 == law.a2_n_per_m2
            ):
                return bar
        return math.nan
    return float(base.get(name))
