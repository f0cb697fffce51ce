"""Full-factorial design of experiments over the frame's mass geometry
(seed 001 §2.6, Table 8), defined in Python or a TOML spec: plain data.
Running a design is :mod:`escooter_rs.sweep.run`.

A design is a set of factors (frame mass, CoG x, CoG z, pitch inertia), each
with its levels, crossed with the speeds. Every design point becomes a
:class:`ScooterModel` via ``base.replace(frame=RigidPart(...))``; the core's
assembly then recomputes the frame + rider (+ wheels) rigid body's mass,
CoG and inertia, which is what seed 001's eqs. 2–5 do by hand.

Points whose geometry is impossible (a negative inertia about the CoG) are
*failed points*: kept, with their error, never dropped and never fatal.
Everything else that is wrong with a spec is a :class:`ParameterError`
before any work starts.

>>> d = table8_design(n_realisations=2)
>>> d.n_points, d.n_runs // d.n_realisations
(875, 3500)
"""

from __future__ import annotations

import dataclasses
import hashlib
import itertools
import json
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from .. import _validate as check
from .._text import load_toml
from ..errors import ParameterError
from ..model import RigidPart, ScooterModel, preset
from ..model_file import load_model
from ..road.iso8608 import Iso8608Road
from ..simulation import SENSOR_CHANNELS

__all__ = [
    "Factor",
    "Design",
    "PointPlan",
    "FACTOR_NAMES",
    "TABLE8_PERCENT",
    "table8_design",
    "design_from_toml",
    "design_from_dict",
    "frame_driver_geometry",
    "seed001_road",
]

#: The frame's mass-geometry factors (seed 001 §2.6; units in the names).
#: ``frame_iyy_origin_kgm2`` is the pitch inertia about the deck-centre origin
#: (seed 001 Tables 4 and 8); ``frame_iyy_cog_kgm2`` about the frame's own CoG.
FACTOR_NAMES = ("frame_mass_kg", "frame_cog_x_m", "frame_cog_z_m", "frame_iyy_origin_kgm2", "frame_iyy_cog_kgm2")
#: Derived factors: ``rider_mass_kg`` rescales the rider (ScooterModel.with_rider_mass);
#: ``pressure_bar`` sets both quadratic tyres to seed 000 Table 2's law at that pressure.
DERIVED_FACTORS = ("rider_mass_kg", "pressure_bar")


def is_key_path(name: str) -> bool:
    """A factor named by a model key path (``tire_front.k_n_per_m``) rather than a named factor."""
    return "." in name and name not in FACTOR_NAMES and name not in DERIVED_FACTORS


def apply_factors(base: ScooterModel, values: Mapping[str, float]) -> ScooterModel:
    """``base`` with a design point's factor values: frame mass geometry, derived factors, key paths.

    The one place a factor value becomes a model (design sweeps and sensitivity studies).
    Raises :class:`ParameterError` for an impossible model (e.g. a negative inertia).
    """
    f0 = base.frame
    model = base
    if any(n in values for n in FACTOR_NAMES):
        mass = values.get("frame_mass_kg", f0.mass_kg)
        x = values.get("frame_cog_x_m", f0.cog_x_m)
        z = values.get("frame_cog_z_m", f0.cog_z_m)
        if "frame_iyy_origin_kgm2" in values:
            frame = RigidPart.from_origin_inertia(mass, x, z, values["frame_iyy_origin_kgm2"])
        else:
            frame = RigidPart(mass, x, z, values.get("frame_iyy_cog_kgm2", f0.iyy_cog_kgm2))
        model = model.replace(frame=frame)
    if "rider_mass_kg" in values:
        model = model.with_rider_mass(values["rider_mass_kg"])
    if "pressure_bar" in values:
        law = preset("seed000", pressure_bar=values["pressure_bar"]).tire_front
        model = model.with_values(
            {f"{t}.{k}": getattr(law, k) for t in ("tire_front", "tire_rear") for k in ("a1_n_per_m", "a2_n_per_m2")}
        )
    paths = {k: v for k, v in values.items() if is_key_path(k)}
    return model.with_values(paths) if paths else model


#: Seed 001 Table 8: percentages of the reference (0 %) per factor.
TABLE8_PERCENT = {
    "frame_mass_kg": (-50.0, -25.0, 0.0, 25.0, 50.0, 75.0, 100.0),
    "frame_cog_z_m": (-50.0, -25.0, 0.0, 25.0, 50.0),
    "frame_cog_x_m": (-50.0, -25.0, 0.0, 25.0, 50.0),
    "frame_iyy_origin_kgm2": (-50.0, -25.0, 0.0, 25.0, 50.0),
}
#: Seed 001 Table 4 references (frame about the deck-centre origin).
TABLE4_REFERENCE = {
    "frame_mass_kg": 6.961,
    "frame_cog_z_m": 0.172,
    "frame_cog_x_m": 0.077,
    "frame_iyy_origin_kgm2": 1.354,
}
#: Table 8 prints CoG x = 0.0077 m (10× Table 4's 0.077, which eq. 3 confirms).
TABLE8_PRINTED_COG_X_M = 0.0077

SEED001_SPEEDS_KMH = (10.0, 15.0, 20.0, 25.0)


def seed001_road(**changes: Any) -> Iso8608Road:
    """Seed 001's road: Φ(Ω0) = 2e-6 m³, w = 2, 2048 sines (repeat length above 2 × 300 m)."""
    return dataclasses.replace(Iso8608Road(road_class=None, phi0_m3=2e-6, n_sines=2048), **changes)


@dataclass(frozen=True)
class Factor:
    """One factor: its name and levels in the name's unit.

    The name is a frame factor (:data:`FACTOR_NAMES`), a derived one (:data:`DERIVED_FACTORS`)
    or any numeric key path of the model (``tire_front.k_n_per_m``, ``front_wheel.x_m``,
    ``rider.cog_z_m``; see :meth:`ScooterModel.get`)."""

    name: str
    levels: tuple[float, ...]

    @classmethod
    def percent(cls, name: str, reference: float, percents: Sequence[float]) -> Factor:
        """Levels as percentages of a reference value (Table 8's form)."""
        return cls(name, tuple(float(reference) * (1.0 + float(p) / 100.0) for p in percents))

    def check(self, base: ScooterModel | None = None) -> None:
        if self.name in ("speed_kmh", "speeds_kmh"):
            raise ParameterError(
                "speed is not a factor: give the speeds as speeds_kmh in [study]",
                "factors",
                repr(self.name),
                "[study] speeds_kmh = [...]",
            )
        if self.name not in FACTOR_NAMES and self.name not in DERIVED_FACTORS:
            if not is_key_path(self.name):
                known = ", ".join((*FACTOR_NAMES, *DERIVED_FACTORS))
                raise ParameterError(
                    f"unknown factor {self.name!r} (known: {known}, or a model key path such as tire_front.k_n_per_m)",
                    "factors",
                    repr(self.name),
                    known + " | a key path",
                )
            if base is not None:
                current = base.get(self.name)
                if isinstance(current, bool) or not isinstance(current, (int, float)):
                    raise ParameterError(
                        f"factor {self.name!r}: the model's value there is {current!r}, not a number",
                        f"factors.{self.name}",
                        repr(current),
                        "a numeric key path",
                    )
        if not self.levels:
            raise ParameterError(
                f"factor {self.name!r} has no levels", f"factors.{self.name}", "[]", "one or more levels"
            )
        for v in self.levels:
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
                raise ParameterError(
                    f"factor {self.name!r}: level {v!r} is not a finite number",
                    f"factors.{self.name}",
                    repr(v),
                    "finite numbers",
                )
        if len(set(self.levels)) != len(self.levels):
            raise ParameterError(
                f"factor {self.name!r} repeats a level: {list(self.levels)}",
                f"factors.{self.name}",
                repr(list(self.levels)),
                "distinct levels",
            )


@dataclass(frozen=True)
class PointPlan:
    """One design point: its index, factor values, model (None if it failed) and error."""

    index: int
    values: dict[str, float]
    model: ScooterModel | None
    error: str | None
    geometry: dict[str, float]


def frame_driver_geometry(frame: RigidPart, rider: Any) -> dict[str, float]:
    """Seed 001 eqs. 2–5: the frame + rigid driver solid (Table 5), inertia about the deck-centre origin.

    Eq. 2/3: mass-weighted CoG; eq. 5: the driver's inertia moved to the origin by Steiner
    (13 + 71 · 0.7181² = 49.61 kg·m²), added to the frame's origin inertia. These are the
    variables of seed 001's eq. 13 (Table 9: 50.964, 0.6693, 0.0069). Wheels are not in it
    (the core's own assembly, reported as ``body_*``, includes them).
    """
    nan = math.nan
    if not isinstance(rider, RigidPart):
        return {
            "frame_driver_mass_kg": nan,
            "frame_driver_cog_x_m": nan,
            "frame_driver_cog_z_m": nan,
            "frame_driver_iyy_origin_kgm2": nan,
        }
    m = frame.mass_kg + rider.mass_kg
    x = (frame.mass_kg * frame.cog_x_m + rider.mass_kg * rider.cog_x_m) / m
    z = (frame.mass_kg * frame.cog_z_m + rider.mass_kg * rider.cog_z_m) / m
    i_frame = frame.iyy_cog_kgm2 + frame.mass_kg * (frame.cog_x_m**2 + frame.cog_z_m**2)
    # Eq. 5 moves the driver's inertia to the origin (its CoG x is 0 in Table 2, so only z counts there).
    i_driver = rider.iyy_cog_kgm2 + rider.mass_kg * (rider.cog_x_m**2 + rider.cog_z_m**2)
    return {
        "frame_driver_mass_kg": m,
        "frame_driver_cog_x_m": x,
        "frame_driver_cog_z_m": z,
        "frame_driver_iyy_origin_kgm2": i_frame + i_driver,
    }


@dataclass(frozen=True)
class Design:
    """A full-factorial design: factors × speeds, run on a random road.

    Points are the Cartesian product of the factors' levels in the order given,
    the last factor varying fastest; each point runs at every speed with the same
    realisations (seed, indices 0..R-1): common random numbers across the design.
    Without an inertia factor the frame keeps its own CoG inertia.
    """

    factors: tuple[Factor, ...]
    speeds_kmh: tuple[float, ...] = SEED001_SPEEDS_KMH
    road: Iso8608Road = field(default_factory=seed001_road)
    base: ScooterModel = field(default_factory=lambda: preset("cano2024"))
    n_realisations: int = 20
    seed: int = 1
    length_m: float = 300.0
    dt_s: float = 1e-3
    channels: tuple[str, ...] = ("deck_az",)
    weighting: str = "Wk"
    settle_s: float = 0.0
    batch_points: int = 25
    keep_runs: bool = False

    # --- checks -----------------------------------------------------------
    def validate(self) -> None:
        """Everything checkable without the models: raises ParameterError."""
        if not self.factors:
            raise ParameterError(
                "the design is empty: give at least one factor", "factors", "[]", "one or more factors"
            )
        names = [f.name for f in self.factors]
        for f in self.factors:
            f.check(self.base)
        if len(set(names)) != len(names):
            raise ParameterError(f"a factor is given twice: {names}", "factors", repr(names), "distinct factors")
        if "frame_iyy_origin_kgm2" in names and "frame_iyy_cog_kgm2" in names:
            raise ParameterError(
                "contradictory factors: the frame inertia is given both about the origin and about the CoG",
                "factors",
                "frame_iyy_origin_kgm2 + frame_iyy_cog_kgm2",
                "one of them",
            )
        if not self.speeds_kmh:
            raise ParameterError("the design has no speeds", "speeds_kmh", "[]", "one or more speeds > 0")
        for v in self.speeds_kmh:
            check.positive("speeds_kmh", v)
        if len(set(self.speeds_kmh)) != len(self.speeds_kmh):
            raise ParameterError(
                f"a speed is given twice: {list(self.speeds_kmh)}",
                "speeds_kmh",
                repr(list(self.speeds_kmh)),
                "distinct speeds",
            )
        check.integer("n_realisations", self.n_realisations, minimum=1)
        check.integer("batch_points", self.batch_points, minimum=1)
        check.integer("seed", self.seed, minimum=0, maximum=2**63 - 1)
        for name in ("length_m", "dt_s"):
            check.positive(name, getattr(self, name))
        check.finite("settle_s", self.settle_s)
        if not self.channels:
            raise ParameterError("the design has no channels", "channels", "[]", " | ".join(SENSOR_CHANNELS))
        for c in self.channels:
            if c not in SENSOR_CHANNELS:
                raise ParameterError(
                    f"unknown channel {c!r} (known: {', '.join(SENSOR_CHANNELS)})",
                    "channels",
                    repr(c),
                    " | ".join(SENSOR_CHANNELS),
                )
        self.road.spec()  # raises on a bad road
        for v in self.speeds_kmh:
            duration_s = self.length_m / check.kmh_to_mps(v)
            steps = round(duration_s / self.dt_s)
            if not 1 <= steps <= 1e9:
                raise ParameterError(
                    f"invalid parameter `dt_s` = {self.dt_s}: {steps} steps at {v} km/h (1 to 1e9 allowed)",
                    "dt_s",
                    repr(self.dt_s),
                    "1 to 1e9 steps per run",
                )
            if not 0 <= self.settle_s < steps * self.dt_s:
                raise ParameterError(
                    f"invalid parameter `settle_s` = {self.settle_s}: must be in [0, {duration_s:.3f} s) at {v} km/h",
                    "settle_s",
                    repr(self.settle_s),
                    "[0, run duration)",
                )

    # --- sizes --------------------------------------------------------------
    @property
    def factor_names(self) -> tuple[str, ...]:
        return tuple(f.name for f in self.factors)

    @property
    def n_points(self) -> int:
        return math.prod(len(f.levels) for f in self.factors)

    @property
    def n_runs(self) -> int:
        """Simulations: points × speeds × realisations."""
        return self.n_points * len(self.speeds_kmh) * int(self.n_realisations)

    @property
    def n_batches(self) -> int:
        return -(-self.n_points // int(self.batch_points))

    def batch_range(self, k: int) -> range:
        b = int(self.batch_points)
        return range(k * b, min((k + 1) * b, self.n_points))

    # --- points -------------------------------------------------------------
    def point_values(self, index: int) -> dict[str, float]:
        """Factor values of point ``index`` (last factor fastest)."""
        out: dict[str, float] = {}
        rest = index
        for f in reversed(self.factors):
            rest, i = divmod(rest, len(f.levels))
            out[f.name] = float(f.levels[i])
        return {f.name: out[f.name] for f in self.factors}

    def points(self) -> list[dict[str, float]]:
        return [
            dict(zip(self.factor_names, map(float, vals)))
            for vals in itertools.product(*(f.levels for f in self.factors))
        ]

    def plan(self, index: int) -> PointPlan:
        """Model of one point, or its error (an impossible geometry fails the point, not the sweep)."""
        values = self.point_values(index)
        f0 = self.base.frame
        mass = values.get("frame_mass_kg", f0.mass_kg)
        x = values.get("frame_cog_x_m", f0.cog_x_m)
        z = values.get("frame_cog_z_m", f0.cog_z_m)
        try:
            model = apply_factors(self.base, values)
            frame = model.frame
            info = model.info()
        except ParameterError as e:
            geo = {
                k: math.nan
                for k in ("body_mass_kg", "body_cog_x_m", "body_cog_z_m", "body_iyy_cog_kgm2", "rk4_dt_limit_s")
            }
            geo.update(frame_driver_geometry(RigidPart(mass, x, z, math.nan), self.base.rider))
            return PointPlan(index, values, None, f"point {index}: {e}", geo)
        geo = {
            "body_mass_kg": info.body_mass_kg,
            "body_cog_x_m": info.body_cog_x_m,
            "body_cog_z_m": info.body_cog_z_m,
            "body_iyy_cog_kgm2": info.body_iyy_cog_kgm2,
            "rk4_dt_limit_s": info.rk4_dt_limit_s,
        }
        geo.update(frame_driver_geometry(frame, model.rider))
        return PointPlan(index, values, model, None, geo)

    def plans(self, indices: Sequence[int] | range | None = None) -> list[PointPlan]:
        return [self.plan(i) for i in (range(self.n_points) if indices is None else indices)]

    def check_points(self) -> list[PointPlan]:
        """Plan every point; an RK4 step too large for any valid point is a ParameterError now."""
        self.validate()
        plans = self.plans()
        for p in plans:
            limit = p.geometry["rk4_dt_limit_s"]
            if p.model is not None and not self.dt_s < limit:
                raise ParameterError(
                    f"invalid parameter `dt_s` = {self.dt_s}: RK4 is unstable at design point {p.index} {p.values} "
                    f"(limit {limit:.4g} s)",
                    "dt_s",
                    repr(self.dt_s),
                    f"< {limit:.4g} s",
                )
        return plans

    # --- serialisation ----------------------------------------------------------
    def to_dict(self) -> dict[str, Any]:
        """Plain data (JSON-able) describing the whole study; the resume fingerprint hashes it."""
        return {
            # Floats, so that a TOML 10 and a Python 10.0 give the same fingerprint.
            "factors": {f.name: [float(v) for v in f.levels] for f in self.factors},
            "speeds_kmh": [float(v) for v in self.speeds_kmh],
            "road": dataclasses.asdict(self.road),
            "base": self.base.to_dict(),
            "n_realisations": int(self.n_realisations),
            "seed": int(self.seed),
            "length_m": float(self.length_m),
            "dt_s": float(self.dt_s),
            "channels": list(self.channels),
            "weighting": self.weighting,
            "settle_s": float(self.settle_s),
            "batch_points": int(self.batch_points),
            "keep_runs": bool(self.keep_runs),
        }

    def fingerprint(self) -> str:
        return hashlib.sha256(json.dumps(self.to_dict(), sort_keys=True).encode()).hexdigest()


def table8_design(*, cog_x_reference_m: float = TABLE4_REFERENCE["frame_cog_x_m"], **settings: Any) -> Design:
    """Seed 001 Table 8: 7 masses × 5 CoG z × 5 CoG x × 5 Iyy (about the origin) × 4 speeds = 3500 runs.

    ``cog_x_reference_m``: the CoG x reference the ±50 % apply to — Table 4's 0.077 m
    (default; eq. 3 uses it) or Table 8's printed 0.0077 m (:data:`TABLE8_PRINTED_COG_X_M`).
    The Iyy levels are Table 4's 1.354 kg·m² about the origin ±50 % (Table 8's −25 % cell reads 1.0155).
    """
    ref = dict(TABLE4_REFERENCE, frame_cog_x_m=float(cog_x_reference_m))
    order = ("frame_mass_kg", "frame_cog_z_m", "frame_cog_x_m", "frame_iyy_origin_kgm2")
    factors = tuple(Factor.percent(n, ref[n], TABLE8_PERCENT[n]) for n in order)
    return Design(factors=factors, **settings)


_STUDY_KEYS = {f.name for f in dataclasses.fields(Design)} - {"factors", "road", "base"}


_FACTOR_DEFINITION_KEYS = ({"levels"}, {"reference", "percent"})


def _flatten_factors(factors: Mapping[str, Any], prefix: str = "") -> dict[str, Any]:
    """TOML's dotted keys (``tire_front.k_n_per_m = [...]``) arrive nested: flatten them to key paths."""
    out: dict[str, Any] = {}
    for k, v in factors.items():
        name = f"{prefix}{k}"
        if isinstance(v, Mapping) and set(v) not in _FACTOR_DEFINITION_KEYS:
            out.update(_flatten_factors(v, name + "."))
        else:
            out[name] = v
    return out


#: [study] keys that choose the base model (the rest are Design fields).
MODEL_KEYS = ("preset", "model", "contact", "rider", "rider_mass_kg", "pressure_bar")


def design_from_dict(spec: Mapping[str, Any], *, base_dir: str | Path | None = None) -> Design:
    """A design from plain data (a parsed TOML spec); see ``examples/seed001_table8.toml``.

    Sections: ``[study]`` (Design settings; the base model as ``preset`` with ``contact``,
    ``rider``, ``rider_mass_kg``, ``pressure_bar``, or as ``model = "FILE"``, a model file
    relative to ``base_dir``), ``[road]`` (Iso8608Road fields), ``[factors]`` (``name =
    [levels]`` or ``name = {reference = R, percent = [...]}``, the name a frame factor,
    ``rider_mass_kg``, ``pressure_bar`` or any model key path such as
    ``tire_front.k_n_per_m``), or ``[table8]`` (``cog_x_reference_m``) instead of ``[factors]``.
    """
    unknown = set(spec) - {"study", "road", "factors", "table8"}
    if unknown:
        raise ParameterError(
            f"unknown section(s) {sorted(unknown)} in the spec (known: study, road, factors, table8)",
            "spec",
            repr(sorted(unknown)),
            "study | road | factors | table8",
        )
    study = dict(spec.get("study", {}))
    choice = {k: study.pop(k) for k in MODEL_KEYS if k in study}
    bad = set(study) - _STUDY_KEYS
    if bad:
        raise ParameterError(
            f"unknown key(s) {sorted(bad)} in [study] (known: {', '.join((*MODEL_KEYS, *sorted(_STUDY_KEYS)))})",
            "study",
            repr(sorted(bad)),
            ", ".join(sorted(_STUDY_KEYS)),
        )
    for k in ("speeds_kmh", "channels"):
        if k in study:
            study[k] = tuple(study[k])
    road_spec = dict(spec.get("road", {}))
    road_fields = {f.name for f in dataclasses.fields(Iso8608Road)}
    bad = set(road_spec) - road_fields
    if bad:
        raise ParameterError(
            f"unknown key(s) {sorted(bad)} in [road] (known: {', '.join(sorted(road_fields))})",
            "road",
            repr(sorted(bad)),
            ", ".join(sorted(road_fields)),
        )
    if road_spec and "road_class" not in road_spec and ("phi0_m3" in road_spec or "gd_n0_m3" in road_spec):
        road_spec["road_class"] = None
    road = seed001_road(**road_spec) if road_spec else seed001_road()
    base = base_model(choice, base_dir)
    if "table8" in spec and "factors" in spec:
        raise ParameterError(
            "contradictory spec: give [factors] or [table8], not both", "factors", "factors + table8", "one of them"
        )
    if "table8" in spec:
        t8 = dict(spec["table8"])
        bad = set(t8) - {"cog_x_reference_m"}
        if bad:
            raise ParameterError(
                f"unknown key(s) {sorted(bad)} in [table8] (known: cog_x_reference_m)",
                "table8",
                repr(sorted(bad)),
                "cog_x_reference_m",
            )
        return table8_design(**t8, road=road, base=base, **study)
    factors = []
    for fname, fdef in _flatten_factors(dict(spec.get("factors", {}))).items():
        if isinstance(fdef, Mapping):
            keys = set(fdef)
            if keys == {"levels"}:
                factors.append(Factor(fname, tuple(fdef["levels"])))
            elif keys == {"reference", "percent"}:
                factors.append(Factor.percent(fname, fdef["reference"], fdef["percent"]))
            else:
                raise ParameterError(
                    f"factor {fname!r}: give `levels` or `reference` + `percent`, got {sorted(keys)}",
                    f"factors.{fname}",
                    repr(sorted(keys)),
                    "levels | reference + percent",
                )
        else:
            factors.append(Factor(fname, tuple(fdef)))
    d = Design(factors=tuple(factors), road=road, base=base, **study)
    d.validate()
    return d


def base_model(choice: Mapping[str, Any], base_dir: str | Path | None = None) -> ScooterModel:
    """The base model a spec's [study] keys choose: a model file, or a preset with its options."""
    if "model" in choice:
        others = sorted(set(choice) - {"model", "rider_mass_kg", "contact"})
        if others:
            raise ParameterError(
                f"[study] model = {choice['model']!r} describes the whole scooter: drop {', '.join(others)}",
                "study.model",
                repr(choice["model"]),
                "model alone, or with rider_mass_kg / contact",
            )
        path = Path(choice["model"])
        model = load_model(path if path.is_absolute() or base_dir is None else Path(base_dir) / path)
        if "rider_mass_kg" in choice:
            model = model.with_rider_mass(choice["rider_mass_kg"])
        return model.with_contact(choice["contact"]) if "contact" in choice else model
    return preset(
        choice.get("preset", "cano2024"),
        contact=choice.get("contact", "unilateral"),
        rider_mass_kg=choice.get("rider_mass_kg"),
        pressure_bar=choice.get("pressure_bar"),
        rider=choice.get("rider"),
    )


def design_from_toml(path: str | Path) -> Design:
    """Read a TOML design spec; errors name the file (and the line for a syntax error or a bad byte)."""
    p = Path(path)
    if not p.exists():
        raise ParameterError(f"spec file {str(p)!r} not found", "spec", str(p), "an existing TOML file")
    spec = load_toml(p, "design spec")
    if not spec:
        raise ParameterError(f"spec file {str(p)!r} is empty", "spec", str(p), "a design")
    return design_from_dict(spec, base_dir=p.parent)
