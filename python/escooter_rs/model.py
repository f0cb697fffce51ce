"""The planar scooter–rider model as frozen dataclasses.

The dataclasses mirror the Rust core's parameter structs field for field
(units in every name) and serialise to the JSON the core reads; presets are
defined once, in the Rust core, and read back from there.
"""

from __future__ import annotations

import dataclasses
import functools
import json
import math
import typing
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any, Literal

from . import _core
from . import _validate as check
from .errors import ParameterError

__all__ = [
    "RigidPart",
    "Wheel",
    "Point",
    "Tire",
    "RiderPitch",
    "HandArm",
    "BiodynamicRider",
    "HandlebarFlex",
    "ScooterModel",
    "ModelInfo",
    "preset",
    "PRESETS",
    "biodynamic_rider",
    "rigid_rider",
    "apparent_mass",
]

PRESETS: tuple[str, ...] = tuple(_core.PRESET_NAMES)

#: Outside-physics keys of a tyre (docs/model.md, "Outside-physics terms"); each defaults to 0,
#: the baseline tyre, and is written to a model's dict only where it is not 0.
TIRE_TERM_KEYS: tuple[str, ...] = (
    "runout1_m",
    "runout1_phase_rad",
    "runout2_m",
    "runout2_phase_rad",
    "friction_n",
    "friction_v0_mps",
    "cubic_n_per_m3",
    "bump_stop_n_per_m",
    "bump_stop_gap_m",
    "stiffness_drift_per_s",
)
#: Outside-physics keys of a linear element (``handlebar_flex``, ``rider.hand_arm``'s vertical element,
#: ``rider``'s legs: the biodynamic rider's lower element).
ELEMENT_TERM_KEYS: tuple[str, ...] = ("friction_n", "friction_v0_mps", "cubic_n_per_m3")


def _without_zero_terms(d: dict[str, Any], keys: tuple[str, ...]) -> dict[str, Any]:
    """``d`` less the outside-physics keys that hold their default 0 (so a baseline model's dict is unchanged)."""
    return {k: v for k, v in d.items() if not (k in keys and v == 0.0)}


Contact = Literal["unilateral", "bilateral"]


@dataclass(frozen=True)
class RigidPart:
    """A rigid part: mass (kg), CoG (m) and pitch inertia about its own CoG (kg·m²)."""

    mass_kg: float
    cog_x_m: float
    cog_z_m: float
    iyy_cog_kgm2: float

    @classmethod
    def from_origin_inertia(cls, mass_kg: float, cog_x_m: float, cog_z_m: float, iyy_origin_kgm2: float) -> RigidPart:
        """Part whose inertia is given about the deck-centre origin (Steiner: I_G = I_O − m(x² + z²))."""
        iyy = iyy_origin_kgm2 - mass_kg * (cog_x_m**2 + cog_z_m**2)
        if not iyy >= 0:
            raise ParameterError(
                f"invalid parameter `iyy_origin_kgm2` = {iyy_origin_kgm2}: must be >= m (x² + z²)",
                "iyy_origin_kgm2",
                str(iyy_origin_kgm2),
                ">= m (x² + z²)",
            )
        return cls(mass_kg, cog_x_m, cog_z_m, iyy)


@dataclass(frozen=True)
class Wheel:
    """A wheel: point mass (kg) at its hub (m); the contact point is below the hub.

    ``radius_m`` (rolling radius) is used only by an out-of-round tyre's runout; absent, the core
    takes 0.1 m.
    """

    mass_kg: float
    x_m: float
    z_m: float
    radius_m: float | None = None

    def to_dict(self) -> dict[str, Any]:
        d = dataclasses.asdict(self)
        if self.radius_m is None:
            del d["radius_m"]
        return d


@dataclass(frozen=True)
class Point:
    """A point in scooter coordinates (m)."""

    x_m: float
    z_m: float


@dataclass(frozen=True)
class Tire:
    """Point-contact tire.

    ``law="linear"`` uses ``k_n_per_m``; ``law="quadratic"`` uses
    ``a1_n_per_m`` and ``a2_n_per_m2`` (F = a1 δ + a2 δ², seed 000 eq. 5).
    The outside-physics terms (:data:`TIRE_TERM_KEYS`, docs/model.md) default to 0.
    """

    law: Literal["linear", "quadratic"]
    c_ns_per_m: float
    contact: Contact = "unilateral"
    k_n_per_m: float | None = None
    a1_n_per_m: float | None = None
    a2_n_per_m2: float | None = None
    runout1_m: float = 0.0
    runout1_phase_rad: float = 0.0
    runout2_m: float = 0.0
    runout2_phase_rad: float = 0.0
    friction_n: float = 0.0
    friction_v0_mps: float = 0.0
    cubic_n_per_m3: float = 0.0
    bump_stop_n_per_m: float = 0.0
    bump_stop_gap_m: float = 0.0
    stiffness_drift_per_s: float = 0.0

    def to_dict(self) -> dict[str, Any]:
        d: dict[str, Any] = {"law": self.law, "c_ns_per_m": self.c_ns_per_m, "contact": self.contact}
        if self.law == "linear":
            d["k_n_per_m"] = self.k_n_per_m
        elif self.law == "quadratic":
            d["a1_n_per_m"] = self.a1_n_per_m
            d["a2_n_per_m2"] = self.a2_n_per_m2
        else:
            raise ParameterError(
                f"invalid parameter `law` = {self.law!r}: must be 'linear' or 'quadratic'",
                "law",
                str(self.law),
                "linear | quadratic",
            )
        d.update(_without_zero_terms({k: getattr(self, k) for k in TIRE_TERM_KEYS}, TIRE_TERM_KEYS))
        return d

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> Tire:
        return cls(
            law=d["law"],
            c_ns_per_m=d["c_ns_per_m"],
            contact=d.get("contact", "unilateral"),
            k_n_per_m=d.get("k_n_per_m"),
            a1_n_per_m=d.get("a1_n_per_m"),
            a2_n_per_m2=d.get("a2_n_per_m2"),
            **{k: d[k] for k in TIRE_TERM_KEYS if k in d},
        )


@dataclass(frozen=True)
class RiderPitch:
    """Rider pitch DOF about the ankle, with the ankle's rotational spring-damper."""

    cog_height_m: float
    iyy_cog_kgm2: float
    ankle_k_nm_per_rad: float
    ankle_c_nms_per_rad: float = 0.0


@dataclass(frozen=True)
class HandArm:
    """Simplified hand-arm elements of seed 000 Table 3 (k_C, c_C vertical; k_D, c_D longitudinal)."""

    k_vertical_n_per_m: float
    c_vertical_ns_per_m: float
    k_longitudinal_n_per_m: float
    c_longitudinal_ns_per_m: float
    shoulder_height_m: float
    friction_n: float = 0.0
    friction_v0_mps: float = 0.0
    cubic_n_per_m3: float = 0.0


@dataclass(frozen=True)
class BiodynamicRider:
    """Standing 2-DOF rider: deck -(k_A, c_A)- m_A -(k_B, c_B)- m_B, plus optional ankle and hands."""

    attach_x_m: float
    m_a_kg: float
    m_b_kg: float
    k_a_n_per_m: float
    k_b_n_per_m: float
    c_a_ns_per_m: float
    c_b_ns_per_m: float
    pitch: RiderPitch | None = None
    hand_arm: HandArm | None = None
    #: Outside-physics terms of the legs, the lower element (:data:`ELEMENT_TERM_KEYS`, docs/model.md; default 0).
    friction_n: float = 0.0
    friction_v0_mps: float = 0.0
    cubic_n_per_m3: float = 0.0

    @property
    def mass_kg(self) -> float:
        """Total rider mass m_A + m_B, kg."""
        return self.m_a_kg + self.m_b_kg


@dataclass(frozen=True)
class HandlebarFlex:
    """Compliant stem: handlebar mass (kg) on a vertical spring-damper to the frame.

    The outside-physics terms (:data:`ELEMENT_TERM_KEYS`, docs/model.md) default to 0.
    """

    mass_kg: float
    k_n_per_m: float
    c_ns_per_m: float
    friction_n: float = 0.0
    friction_v0_mps: float = 0.0
    cubic_n_per_m3: float = 0.0


@dataclass(frozen=True)
class ModelInfo:
    """Assembled properties of a model (from the Rust core)."""

    body_mass_kg: float
    body_cog_x_m: float
    body_cog_z_m: float
    body_iyy_cog_kgm2: float
    total_mass_kg: float
    total_cog_x_m: float
    wheelbase_m: float
    dof_names: list[str]
    static_load_n: list[float]
    static_deflection_m: list[float]
    static_stiffness_n_per_m: list[float]
    mass_matrix: list[list[float]]
    stiffness_matrix: list[list[float]]
    damping_matrix: list[list[float]]
    undamped_frequencies_hz: list[float]
    mode_frequencies_hz: list[float]
    mode_damping_ratios: list[float]
    rk4_dt_limit_s: float
    rk4_limiting_mode_hz: float
    rk4_dt_suggest_s: float


@dataclass(frozen=True)
class ScooterModel:
    """The whole planar model. Build one with :func:`preset` and adjust it with :meth:`replace`."""

    frame: RigidPart
    front_wheel: Wheel
    rear_wheel: Wheel
    tire_front: Tire
    tire_rear: Tire
    rider: RigidPart | BiodynamicRider
    handlebar: Point = field(default_factory=lambda: Point(0.45, 1.0))
    handlebar_flex: HandlebarFlex | None = None
    gravity_m_per_s2: float = 9.81

    def to_dict(self) -> dict[str, Any]:
        def plain(obj: Any) -> Any:
            return None if obj is None else dataclasses.asdict(obj)

        if isinstance(self.rider, RigidPart):
            rider = {"model": "rigid", **dataclasses.asdict(self.rider)}
        elif isinstance(self.rider, BiodynamicRider):
            rider = {"model": "biodynamic", **_without_zero_terms(dataclasses.asdict(self.rider), ELEMENT_TERM_KEYS)}
            if rider["hand_arm"] is not None:
                rider["hand_arm"] = _without_zero_terms(rider["hand_arm"], ELEMENT_TERM_KEYS)
        else:
            raise ParameterError(
                f"invalid parameter `rider`: {type(self.rider).__name__}",
                "rider",
                type(self.rider).__name__,
                "RigidPart | BiodynamicRider",
            )
        d = {
            "frame": plain(self.frame),
            "front_wheel": self.front_wheel.to_dict(),
            "rear_wheel": self.rear_wheel.to_dict(),
            "tire_front": self.tire_front.to_dict(),
            "tire_rear": self.tire_rear.to_dict(),
            "rider": rider,
            "handlebar": plain(self.handlebar),
            "handlebar_flex": None
            if self.handlebar_flex is None
            else _without_zero_terms(plain(self.handlebar_flex), ELEMENT_TERM_KEYS),
            "gravity_m_per_s2": self.gravity_m_per_s2,
        }
        _check_numbers("", d)
        return d

    def to_json(self) -> str:
        """The JSON the Rust core reads."""
        # Kept on the instance: the model is frozen (its parts too), and the diagnosis sends the same
        # model to the core once per run and Jacobian column (thousands of calls a case).
        cached = self.__dict__.get("_json")
        if cached is None:
            cached = json.dumps(self.to_dict())
            object.__setattr__(self, "_json", cached)
        return cached

    @classmethod
    def from_dict(cls, d: Mapping[str, Any], *, source: str = "model") -> ScooterModel:
        """The model a plain dict describes (the format :meth:`to_dict` writes; a model file's).

        Strict: an unknown or missing key, or a value of the wrong type, is a
        :class:`ParameterError` naming its key path (``tire_front.k_n_per_m``)
        and ``source`` (a file name); the values' ranges are checked by the core.
        """
        if not isinstance(d, Mapping):
            raise _key_error(source, "", "the model must be a table/object of sections", type(d).__name__)
        d = {k: v for k, v in d.items() if k != "schema"}
        rider_d = d.get("rider")
        if not isinstance(rider_d, Mapping):
            raise _key_error(
                source, "rider", 'missing section (a table with `model = "rigid"` or `"biodynamic"`)', rider_d
            )
        kind = rider_d.get("model")
        rider_plain = {k: v for k, v in rider_d.items() if k != "model"}
        rider: RigidPart | BiodynamicRider
        if kind == "rigid":
            rider = _build(RigidPart, rider_plain, "rider", source)
        elif kind == "biodynamic":
            rider = _build(BiodynamicRider, rider_plain, "rider", source)
        else:
            raise _key_error(source, "rider.model", 'must be "rigid" or "biodynamic"', kind)
        known = {f.name for f in dataclasses.fields(cls)}
        unknown = sorted(set(d) - known)
        if unknown:
            raise _key_error(source, unknown[0], f"unknown key (known: {', '.join(sorted(known))})", d[unknown[0]])
        flex = d.get("handlebar_flex")
        return cls(
            frame=_build(RigidPart, _section(d, "frame", source), "frame", source),
            front_wheel=_build(Wheel, _section(d, "front_wheel", source), "front_wheel", source),
            rear_wheel=_build(Wheel, _section(d, "rear_wheel", source), "rear_wheel", source),
            tire_front=_build(Tire, _section(d, "tire_front", source), "tire_front", source),
            tire_rear=_build(Tire, _section(d, "tire_rear", source), "tire_rear", source),
            rider=rider,
            handlebar=_build(Point, _section(d, "handlebar", source), "handlebar", source)
            if "handlebar" in d
            else Point(0.45, 1.0),
            handlebar_flex=None
            if flex is None
            else _build(HandlebarFlex, _section(d, "handlebar_flex", source), "handlebar_flex", source),
            gravity_m_per_s2=_number(d.get("gravity_m_per_s2", 9.81), "gravity_m_per_s2", source),
        )

    # --- key paths -----------------------------------------------------------------------
    def get(self, path: str) -> Any:
        """The value at a key path of :meth:`to_dict` (``tire_front.k_n_per_m``, ``rider.mass_kg``).

        A key :meth:`to_dict` leaves out at its default (an outside-physics term at 0, a wheel
        without ``radius_m``) reads as that default.
        """
        node: Any = self.to_dict()
        part: Any = self  # the dataclass at the same path, for keys to_dict leaves out
        keys = path.split(".")
        for i, key in enumerate(keys):
            if isinstance(node, Mapping) and key not in node and i == len(keys) - 1 and _left_out_at_default(part, key):
                return getattr(part, key)
            part = getattr(part, key, None) if dataclasses.is_dataclass(part) else None
            if not isinstance(node, Mapping) or key not in node:
                where = ".".join(path.split(".")[:i]) or "the model"
                known = ", ".join(sorted(node)) if isinstance(node, Mapping) else "none (not a section)"
                raise ParameterError(
                    f"invalid key path `{path}`: {where} has no key {key!r} (keys: {known})",
                    path,
                    repr(path),
                    f"a key path of the model ({known})",
                )
            node = node[key]
        return node

    def with_values(self, values: Mapping[str, Any]) -> ScooterModel:
        """A copy with values set by key path (``{"tire_front.k_n_per_m": 1.5e5}``).

        Every key must exist already (a typo is refused, never added); the new model is
        checked as a model file is. ``rider_mass_kg`` is accepted as a derived key: the
        rider rescaled by :meth:`with_rider_mass`.
        """
        model = self
        plain: dict[str, Any] = {}
        for path, value in values.items():
            if path == "rider_mass_kg":
                model = model.with_rider_mass(value)
            else:
                plain[path] = value
        if not plain:
            return model
        d = model.to_dict()
        for path, value in plain.items():
            model.get(path)  # names a bad path
            keys = path.split(".")
            node = d
            for key in keys[:-1]:
                node = node[key]
            if isinstance(node.get(keys[-1]), Mapping):
                raise ParameterError(
                    f"invalid key path `{path}`: it names a section, not a value",
                    path,
                    repr(path),
                    "a key path to a value",
                )
            node[keys[-1]] = value
        return ScooterModel.from_dict(d, source="with_values")

    def with_rider_mass(self, mass_kg: float) -> ScooterModel:
        """The same model with the rider scaled to ``mass_kg`` (the rider then weighs mass_kg · g).

        Rigid rider: mass and pitch inertia scale by the mass ratio (same shape and stature),
        CoG unchanged. Biodynamic rider: every Table 4 quantity (m_A, m_B, k_A, k_B, c_A, c_B)
        is per kg of rider mass, so all scale by the ratio; so do the pitch inertia and the
        ankle's stiffness and damping; the hand-arm elements (Table 3, absolute) do not.
        """
        m = check.positive("rider_mass_kg", mass_kg)
        r = self.rider
        ratio = m / r.mass_kg
        if isinstance(r, RigidPart):
            return self.replace(rider=dataclasses.replace(r, mass_kg=m, iyy_cog_kgm2=r.iyy_cog_kgm2 * ratio))
        pitch = r.pitch
        if pitch is not None:
            pitch = dataclasses.replace(
                pitch,
                iyy_cog_kgm2=pitch.iyy_cog_kgm2 * ratio,
                ankle_k_nm_per_rad=pitch.ankle_k_nm_per_rad * ratio,
                ankle_c_nms_per_rad=pitch.ankle_c_nms_per_rad * ratio,
            )
        return self.replace(
            rider=dataclasses.replace(
                r,
                m_a_kg=r.m_a_kg * ratio,
                m_b_kg=r.m_b_kg * ratio,
                k_a_n_per_m=r.k_a_n_per_m * ratio,
                k_b_n_per_m=r.k_b_n_per_m * ratio,
                c_a_ns_per_m=r.c_a_ns_per_m * ratio,
                c_b_ns_per_m=r.c_b_ns_per_m * ratio,
                pitch=pitch,
            )
        )

    @classmethod
    def from_case_baseline(cls, baseline: Mapping[str, Any]) -> ScooterModel:
        """Build the model a case file's ``baseline`` block describes (FORMAT.md, escooter-case/1)."""
        b = dict(baseline)

        def tire(t: Mapping[str, Any]) -> Tire:
            return Tire.from_dict({**t, "law": t.get("law", "linear")})

        if b.get("rider_model", "rigid") == "rigid":
            r = b["rider"]
            rider: RigidPart | BiodynamicRider = RigidPart(
                r["mass_kg"], r.get("cog_x_m", 0.0), r["cog_z_m"], r["iyy_cog_kgm2"]
            )
        else:
            r = b["rider"]
            rider = BiodynamicRider(
                attach_x_m=r.get("attach_x_m", 0.0),
                m_a_kg=r["m_a_kg"],
                m_b_kg=r["m_b_kg"],
                k_a_n_per_m=r["k_a_n_per_m"],
                k_b_n_per_m=r["k_b_n_per_m"],
                c_a_ns_per_m=r["c_a_ns_per_m"],
                c_b_ns_per_m=r["c_b_ns_per_m"],
            )
        fw, rw = b["front_wheel"], b["rear_wheel"]
        hb = b.get("handlebar", {"x_m": 0.45, "z_m": 1.0})
        return cls(
            frame=RigidPart(**{k: b["frame"][k] for k in ("mass_kg", "cog_x_m", "cog_z_m", "iyy_cog_kgm2")}),
            front_wheel=Wheel(fw["mass_kg"], fw["x_m"], fw["z_m"], fw.get("radius_m")),
            rear_wheel=Wheel(rw["mass_kg"], rw["x_m"], rw["z_m"], rw.get("radius_m")),
            tire_front=tire(b["tire_front"]),
            tire_rear=tire(b["tire_rear"]),
            rider=rider,
            handlebar=Point(hb["x_m"], hb["z_m"]),
        )

    def replace(self, **changes: Any) -> ScooterModel:
        """A copy with some fields replaced (dataclasses.replace)."""
        return dataclasses.replace(self, **changes)

    def with_contact(self, contact: Contact) -> ScooterModel:
        """Both tires with the given contact condition."""
        if contact not in ("unilateral", "bilateral"):
            raise ParameterError(
                f"invalid parameter `contact` = {contact!r}: must be 'unilateral' or 'bilateral'",
                "contact",
                repr(contact),
                "unilateral | bilateral",
            )
        return self.replace(
            tire_front=dataclasses.replace(self.tire_front, contact=contact),
            tire_rear=dataclasses.replace(self.tire_rear, contact=contact),
        )

    def info(self) -> ModelInfo:
        """Mass geometry, static loads, linearised matrices, frequencies and the RK4 step limit."""
        return ModelInfo(**_core.model_info(self.to_json()))

    def frequency_response(self, speed_kmh: float, frequency_hz: Any) -> dict[str, Any]:
        """Road-to-output frequency response of the model linearised about equilibrium.

        Returns complex arrays per output (sensor accelerations in m/s² per m of road height,
        tire force deviations in N/m), for a road ``h(x) = e^{iΩx}`` travelled at ``speed_kmh``,
        the rear wheel seeing it one wheelbase later. Exact for linear, bilateral models.
        """
        import numpy as np

        speed_mps = check.kmh_to_mps(check.finite("speed_kmh", speed_kmh))
        f = np.ascontiguousarray(frequency_hz, dtype=float)
        if f.ndim != 1:
            raise ParameterError("`frequency_hz` must be 1-D", "frequency_hz", f"ndim {f.ndim}", "1-D")
        out = _core.frequency_response(self.to_json(), speed_mps, f)
        return {k: re + 1j * im for k, (re, im) in out.items()}

    @property
    def wheelbase_m(self) -> float:
        return self.front_wheel.x_m - self.rear_wheel.x_m


def _left_out_at_default(part: Any, key: str) -> bool:
    """Whether ``key`` is a field of dataclass ``part`` that :meth:`ScooterModel.to_dict` leaves out at its default."""
    if isinstance(part, Tire):
        return key in TIRE_TERM_KEYS
    if isinstance(part, (HandArm, HandlebarFlex, BiodynamicRider)):
        return key in ELEMENT_TERM_KEYS
    return isinstance(part, Wheel) and key == "radius_m"


def _key_error(source: str, path: str, what: str, value: Any) -> ParameterError:
    where = f"{source}: " if source else ""
    return ParameterError(f"{where}`{path}` {what} (got {check.show(value)})", path, check.show(value), what)


def _section(d: Mapping[str, Any], key: str, source: str) -> Mapping[str, Any]:
    v = d.get(key)
    if not isinstance(v, Mapping):
        raise _key_error(source, key, "missing section" if v is None else "must be a section (a table/object)", v)
    return v


def _number(v: Any, path: str, source: str) -> float:
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
        raise _key_error(source, path, "must be a finite number", v)
    return float(v)


@functools.cache
def _type_hints(cls: type) -> dict[str, Any]:
    """The resolved field annotations of one of this module's dataclasses (resolved once: they are strings here)."""
    return typing.get_type_hints(cls)


def _build(cls: Any, d: Mapping[str, Any], path: str, source: str) -> Any:
    """Instantiate dataclass ``cls`` from plain data, strictly, naming key paths in errors."""
    hints = _type_hints(cls)
    fields = {f.name: f for f in dataclasses.fields(cls)}
    unknown = sorted(set(d) - set(fields))
    if unknown:
        raise _key_error(source, f"{path}.{unknown[0]}", f"unknown key (known: {', '.join(fields)})", d[unknown[0]])
    kwargs: dict[str, Any] = {}
    for name, f in fields.items():
        key = f"{path}.{name}"
        required = f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING
        if name not in d:
            if required:
                raise _key_error(source, key, "missing key", None)
            continue
        v = d[name]
        hint = hints[name]
        args = typing.get_args(hint)
        nested = [a for a in args if dataclasses.is_dataclass(a)] or ([hint] if dataclasses.is_dataclass(hint) else [])
        if nested:
            if v is None and type(None) in args:
                kwargs[name] = None
            elif isinstance(v, Mapping):
                kwargs[name] = _build(nested[0], v, key, source)
            else:
                raise _key_error(source, key, "must be a section (a table/object)", v)
        elif (
            literals := [hint]
            if typing.get_origin(hint) is Literal
            else [a for a in args if typing.get_origin(a) is Literal]
        ):
            choices = [c for lit in literals for c in typing.get_args(lit)]
            if v not in choices:
                raise _key_error(source, key, f"must be one of {', '.join(map(str, choices))}", v)
            kwargs[name] = v
        elif v is None and type(None) in args:
            kwargs[name] = None
        else:
            kwargs[name] = _number(v, key, source)
    return cls(**kwargs)


def _check_numbers(prefix: str, d: Mapping[str, Any]) -> None:
    for k, v in d.items():
        name = f"{prefix}{k}"
        if isinstance(v, Mapping):
            _check_numbers(name + ".", v)
        elif k in ("law", "contact", "model") or v is None:
            continue
        else:
            check.finite(name, v)


def rigid_rider(
    mass_kg: float = 71.0, cog_x_m: float = 0.0, cog_z_m: float = 0.7181, iyy_cog_kgm2: float | None = None
) -> RigidPart:
    """Seed 001's rigid rider (Table 2) of ``mass_kg``; pitch inertia 13 kg·m² × mass / 71 kg unless given."""
    m = check.positive("mass_kg", mass_kg)
    return RigidPart(m, cog_x_m, cog_z_m, 13.0 * m / 71.0 if iyy_cog_kgm2 is None else iyy_cog_kgm2)


def biodynamic_rider(mass_kg: float = 71.0, *, ankle: bool = True, hands: bool = True) -> BiodynamicRider:
    """Seed 000's 2-DOF rider of ``mass_kg`` (Table 4, masses normalised to sum to ``mass_kg``)
    with the preset's ankle and hand-arm elements."""
    r = preset("seed000", rider_mass_kg=mass_kg).rider
    assert isinstance(r, BiodynamicRider)
    return dataclasses.replace(r, pitch=r.pitch if ankle else None, hand_arm=r.hand_arm if hands else None)


Preset = Literal["cano2024", "seed000"]
RiderModel = Literal["rigid", "biodynamic"]


def preset(
    name: Preset = "cano2024",
    *,
    contact: Contact = "unilateral",
    rider_mass_kg: float | None = None,
    pressure_bar: float | None = None,
    rider: RiderModel | None = None,
) -> ScooterModel:
    """A preset model with options; every option changes the model as documented or is refused.

    Parameters
    ----------
    name : {"cano2024", "seed000"}
        ``cano2024``: seed 001's reference scooter, 71 kg rigid rider, linear tires.
        ``seed000``: same frame and wheels, seed 000's biodynamic rider (Table 4) with ankle
        and hand-arm elements, quadratic tires at ``pressure_bar``.
    contact : {"unilateral", "bilateral"}
        Tire contact; unilateral (the wheel may lift off) is the physical default.
    rider_mass_kg : float, optional
        Rider mass, kg (default 71). The rider weighs this much whatever its model: the
        rigid rider's pitch inertia scales with it, the biodynamic rider's Table 4 values
        are per kg (see docs/model.md).
    pressure_bar : float, optional
        Inflation pressure of seed 000's quadratic tires: 1.5, 2.0 or 2.5 bar (default 2.5).
        Refused for ``cano2024``, whose linear tires have no pressure law.
    rider : {"rigid", "biodynamic"}, optional
        Build the preset with this rider model instead of its own.
    """
    check.one_of("preset", name, PRESETS)
    check.one_of("contact", contact, ("unilateral", "bilateral"))
    if rider is not None:
        check.one_of("rider", rider, ("rigid", "biodynamic"))
    mass = None if rider_mass_kg is None else check.positive("rider_mass_kg", rider_mass_kg)
    bar = None if pressure_bar is None else check.positive("pressure_bar", pressure_bar)
    return ScooterModel.from_dict(
        json.loads(_core.preset_json(name, contact=contact, rider_mass_kg=mass, pressure_bar=bar, rider=rider))
    )


def apparent_mass(rider: BiodynamicRider, frequency_hz: Any) -> Any:
    """Complex apparent mass (kg) of the rider standing on a vertically vibrating rigid platform."""
    import numpy as np

    f = np.ascontiguousarray(frequency_hz, dtype=float)
    if f.ndim != 1:
        raise ParameterError("`frequency_hz` must be 1-D", "frequency_hz", f"ndim {f.ndim}", "1-D")
    d = dataclasses.asdict(rider)
    out = _core.apparent_mass(json.dumps(d), f)
    return out["re_kg"] + 1j * out["im_kg"]
