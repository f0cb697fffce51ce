"""An optimisation problem as plain data: objective, constraints, Pareto front, optimiser settings.

Spec sections (``examples/*optimise*.toml``)::

    [objective]           output = "deck_az.a_w_ms2", speed = "weighted"   (or a speed of the study)
    [[constraints]]       output = "front.contact_loss_share", speed = "weighted", max = 0.01
    [[constraints]]       quantity = "static_load_front_share", min = 0.35, max = 0.55
    [[constraints]]       quantity = "frame.mass_kg", min = 5.0             (any numeric key path)
    [pareto]              objectives = [{output = ..., speed = ...}, {output = ..., speed = ...}], points = 7
    [optimiser]           maxiter, popsize, seed, tol, polish
    [reevaluate]          n_realisations, seed

A constraint bounds an output at a condition, or a static quantity of the design point's model
(:data:`QUANTITIES`, or any numeric key path such as ``frame.mass_kg`` or ``front_wheel.x_m``).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from .. import _validate as check
from ..errors import ParameterError
from ..model import ScooterModel
from .outputs import WEIGHTED
from .spec import Study, settings_from_table

__all__ = [
    "Target",
    "Constraint",
    "OptimiserSettings",
    "ReevaluateSettings",
    "Problem",
    "problem_from_dict",
    "QUANTITIES",
    "quantity",
]

#: Static quantities of a design point's model a constraint may bound (besides numeric key paths).
QUANTITIES = {
    "static_load_front_share": "front wheel's share of the static load (the static load split)",
    "static_load_front_n": "front static load, N",
    "static_load_rear_n": "rear static load, N",
    "wheelbase_m": "wheelbase, m",
    "total_mass_kg": "total mass (scooter + rider), kg",
    "body_mass_kg": "mass of the bounce/pitch body, kg",
    "body_cog_x_m": "CoG x of the bounce/pitch body, m",
    "body_cog_z_m": "CoG z of the bounce/pitch body, m",
    "body_iyy_cog_kgm2": "pitch inertia of the body about its CoG, kg·m²",
}


def quantity(model: ScooterModel, name: str) -> float:
    """The value of a static quantity (:data:`QUANTITIES` or a numeric key path) of ``model``."""
    if name in QUANTITIES:
        info = model.info()
        loads = info.static_load_n
        return float(
            {
                "static_load_front_share": loads[0] / (loads[0] + loads[1]),
                "static_load_front_n": loads[0],
                "static_load_rear_n": loads[1],
                "wheelbase_m": info.wheelbase_m,
                "total_mass_kg": info.total_mass_kg,
                "body_mass_kg": info.body_mass_kg,
                "body_cog_x_m": info.body_cog_x_m,
                "body_cog_z_m": info.body_cog_z_m,
                "body_iyy_cog_kgm2": info.body_iyy_cog_kgm2,
            }[name]
        )
    return float(model.get(name))


@dataclass(frozen=True)
class Target:
    """An output at a condition (a speed label such as ``"25"`` or ``"weighted"``)."""

    output: str
    speed: str

    @property
    def label(self) -> str:
        return f"{self.output} at {self.speed}" + (" km/h" if self.speed != WEIGHTED else "")


@dataclass(frozen=True)
class Constraint:
    """``low <= value <= high`` (either may be None) for an output ``target`` or a static ``quantity``."""

    low: float | None
    high: float | None
    target: Target | None = None
    quantity: str | None = None

    @property
    def label(self) -> str:
        what = self.target.label if self.target is not None else str(self.quantity)
        lo = "" if self.low is None else f"{self.low:g} <= "
        hi = "" if self.high is None else f" <= {self.high:g}"
        return f"{lo}{what}{hi}"


@dataclass(frozen=True)
class OptimiserSettings:
    """scipy.optimize.differential_evolution settings (population = popsize × dimensions)."""

    maxiter: int = 30
    popsize: int = 10
    seed: int = 1
    tol: float = 1e-3
    polish: bool = True

    def check(self, where: str = "optimiser") -> None:
        check.integer(f"{where}.maxiter", self.maxiter, minimum=1)
        check.integer(f"{where}.popsize", self.popsize, minimum=4)
        check.integer(f"{where}.seed", self.seed, minimum=0, maximum=2**32 - 1)
        check.positive(f"{where}.tol", self.tol)
        if not isinstance(self.polish, bool):
            raise ParameterError(
                f"`{where}.polish` must be true or false", f"{where}.polish", repr(self.polish), "true | false"
            )


@dataclass(frozen=True)
class ReevaluateSettings:
    """The re-evaluation of the optimum against the reference: Monte Carlo of the model itself,
    ``n_realisations`` roads not used by the optimisation (common random numbers between the two)."""

    n_realisations: int = 64

    def check(self, where: str = "reevaluate") -> None:
        check.integer(f"{where}.n_realisations", self.n_realisations, minimum=2)


@dataclass(frozen=True)
class Problem:
    objective: Target
    constraints: tuple[Constraint, ...] = ()
    pareto: tuple[Target, Target] | None = None
    pareto_points: int = 7
    optimiser: OptimiserSettings = OptimiserSettings()
    reevaluate: ReevaluateSettings = ReevaluateSettings()

    @property
    def targets(self) -> list[Target]:
        """Every output target the problem needs (objective, Pareto objectives, output constraints)."""
        out = [self.objective, *(self.pareto or ()), *(c.target for c in self.constraints if c.target is not None)]
        return list(dict.fromkeys(out))

    def to_dict(self) -> dict[str, Any]:
        return dataclasses.asdict(self)


def _target(d: Any, study: Study, where: str) -> Target:
    if not isinstance(d, Mapping):
        raise ParameterError(
            f"`{where}` must be a table with `output` (and `speed`)", where, repr(d), "{output = ..., speed = ...}"
        )
    bad = sorted(set(d) - {"output", "speed"})
    if bad:
        raise ParameterError(
            f"unknown key(s) {bad} in `{where}` (known: output, speed)", f"{where}.{bad[0]}", repr(bad), "output, speed"
        )
    if "output" not in d:
        raise ParameterError(
            f"`{where}` needs `output` (one of the study's outputs)",
            f"{where}.output",
            "missing",
            ", ".join(o.name for o in study.outputs),
        )
    names = [o.name for o in study.outputs]
    if d["output"] not in names:
        raise ParameterError(
            f"`{where}.output` = {d['output']!r} is not one of the study's outputs ({', '.join(names)}; add it to "
            "[study] outputs)",
            f"{where}.output",
            repr(d["output"]),
            ", ".join(names),
        )
    default = WEIGHTED if WEIGHTED in study.labels else study.labels[-1]
    speed = d.get("speed", default)
    label = speed if isinstance(speed, str) else f"{float(speed):g}"
    if label not in study.labels:
        raise ParameterError(
            f"`{where}.speed` = {speed!r} is not a speed of the study ({', '.join(study.labels)})",
            f"{where}.speed",
            repr(speed),
            ", ".join(study.labels),
        )
    return Target(str(d["output"]), label)


def _bound(d: Mapping[str, Any], key: str, where: str) -> float | None:
    if key not in d:
        return None
    v = d[key]
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(float(v)):
        raise ParameterError(
            f"`{where}.{key}` = {v!r} is not a finite number", f"{where}.{key}", repr(v), "a finite number"
        )
    return float(v)


def _settings(cls: Any, d: Any, where: str) -> Any:
    """The settings of table [``where``], or ``cls``'s defaults without one."""
    s = settings_from_table(cls, d, where)
    return cls() if s is None else s


def problem_from_dict(rest: Mapping[str, Any], study: Study) -> Problem:
    """The problem of a spec's [objective], [[constraints]], [pareto], [optimiser], [reevaluate]."""
    if study.evaluator != "model":
        raise ParameterError(
            'an optimisation needs the scooter model (`study.evaluator` = "model")',
            "study.evaluator",
            repr(study.evaluator),
            "model",
        )
    if "objective" not in rest:
        raise ParameterError(
            'the spec has no [objective] (e.g. output = "deck_az.a_w_ms2", speed = "weighted")',
            "objective",
            "missing",
            "[objective] output = ...",
        )
    objective = _target(rest["objective"], study, "objective")
    cons = _constraints(rest.get("constraints", []), study)
    pareto, points = _pareto(rest["pareto"], study) if "pareto" in rest else (None, 7)
    return Problem(
        objective,
        tuple(cons),
        pareto,
        points,
        _settings(OptimiserSettings, rest.get("optimiser"), "optimiser"),
        _settings(ReevaluateSettings, rest.get("reevaluate"), "reevaluate"),
    )


def _constraints(raw: Any, study: Study) -> list[Constraint]:
    """The spec's [[constraints]], each bounding an output at a speed or a static quantity."""
    if isinstance(raw, Mapping) or not isinstance(raw, Sequence):
        raise ParameterError(
            "constraints are an array of tables: [[constraints]]", "constraints", repr(raw), "[[constraints]] ..."
        )
    return [_constraint(c, study, f"constraints[{i}]") for i, c in enumerate(raw)]


def _constraint(c: Any, study: Study, where: str) -> Constraint:
    """One [[constraints]] table: its bounds and either an output (with a speed) or a quantity."""
    if not isinstance(c, Mapping):
        raise ParameterError(f"`{where}` must be a table", where, repr(c), "a table")
    bad = sorted(set(c) - {"output", "speed", "quantity", "min", "max"})
    if bad:
        raise ParameterError(
            f"unknown key(s) {bad} in `{where}` (known: output, speed, quantity, min, max)",
            f"{where}.{bad[0]}",
            repr(bad),
            "output, speed, quantity, min, max",
        )
    lo, hi = _bound(c, "min", where), _bound(c, "max", where)
    if lo is None and hi is None:
        raise ParameterError(
            f"`{where}` bounds nothing: give `min`, `max` or both", where, repr(dict(c)), "min and/or max"
        )
    if lo is not None and hi is not None and not lo <= hi:
        raise ParameterError(f"`{where}`: min = {lo:g} is above max = {hi:g}", f"{where}.min", repr(lo), "min <= max")
    if ("output" in c) == ("quantity" in c):
        raise ParameterError(
            f"`{where}` needs either `output` (with `speed`) or `quantity`",
            where,
            repr(dict(c)),
            "output | quantity",
        )
    if "output" in c:
        return Constraint(lo, hi, target=_target({k: c[k] for k in ("output", "speed") if k in c}, study, where))
    return Constraint(lo, hi, quantity=_quantity(c["quantity"], study, where))


def _quantity(q: Any, study: Study, where: str) -> str:
    """A constraint's quantity: a static quantity's name or a numeric key path of the model."""
    if not isinstance(q, str):
        raise ParameterError(f"`{where}.quantity` must be a name", f"{where}.quantity", repr(q), ", ".join(QUANTITIES))
    if q not in QUANTITIES:
        try:
            v = study.base.get(q)
        except ParameterError:
            raise ParameterError(
                f"`{where}.quantity` = {q!r} is neither a static quantity ({', '.join(QUANTITIES)}) nor a "
                "key path of the model",
                f"{where}.quantity",
                repr(q),
                ", ".join(QUANTITIES) + " | a key path",
            ) from None
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            raise ParameterError(
                f"`{where}.quantity` = {q!r}: the model's value there is {v!r}, not a number",
                f"{where}.quantity",
                repr(q),
                "a numeric key path",
            )
    return q


def _pareto(p: Any, study: Study) -> tuple[tuple[Target, Target], int]:
    """The spec's [pareto]: its two objectives and its number of points."""
    if not isinstance(p, Mapping):
        raise ParameterError("[pareto] must be a table", "pareto", repr(p), "objectives = [..., ...], points = N")
    bad = sorted(set(p) - {"objectives", "points"})
    if bad:
        raise ParameterError(
            f"unknown key(s) {bad} in [pareto] (known: objectives, points)",
            f"pareto.{bad[0]}",
            repr(bad),
            "objectives, points",
        )
    objs = p.get("objectives")
    if not isinstance(objs, Sequence) or isinstance(objs, str) or len(objs) != 2:
        raise ParameterError(
            '`pareto.objectives` must be two targets, e.g. [{output = "deck_az.a_w_ms2"}, {output = "front.dlc"}]',
            "pareto.objectives",
            repr(objs),
            "two {output, speed} tables",
        )
    pareto = (_target(objs[0], study, "pareto.objectives[0]"), _target(objs[1], study, "pareto.objectives[1]"))
    if pareto[0] == pareto[1]:
        raise ParameterError(
            "`pareto.objectives` names the same target twice",
            "pareto.objectives",
            repr(objs),
            "two different targets",
        )
    points = check.integer("pareto.points", p.get("points", 7), minimum=3, maximum=50)
    return pareto, points
