"""The planar scooter–rider model as frozen dataclasses.

The dataclasses mirror the Rust core's parameter structs field for field
(units in every name) and serialise to the JSON the core reads; presets are
defined once, in the Rust core, and read back from there.
"""

from __future__ import annotations

import dataclasses
import json
import math
from dataclasses import dataclass, field
from typing import Any, Literal, Mapping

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

PRESETS = ("cano2024", "seed000")

Contact = Literal["unilateral", "bilateral"]


@dataclass(frozen=True)
class RigidPart:
    """A rigid part: mass (kg), CoG (m) and pitch inertia about its own CoG (kg·m²)."""

    mass_kg: float
    cog_x_m: float
    cog_z_m: float
    iyy_cog_kgm2: float

    @classmethod
    def from_origin_inertia(cls, mass_kg: float, cog_x_m: float, cog_z_m: float, iyy_origin_kgm2: float) -> "RigidPart":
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
    """A wheel: point mass (kg) at its hub (m); the contact point is below the hub."""

    mass_kg: float
    x_m: float
    z_m: float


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
    """

    law: Literal["linear", "quadratic"]
    c_ns_per_m: float
    contact: Contact = "unilateral"
    k_n_per_m: float | None = None
    a1_n_per_m: float | None = None
    a2_n_per_m2: float | None = None

    def to_dict(self) -> dict[str, Any]:
        d: dict[str, Any] = {"law": self.law, "c_ns_per_m": self.c_ns_per_m, "contact": self.contact}
        if self.law == "linear":
            d["k_n_per_m"] = self.k_n_per_m
        elif self.law == "quadratic":
            d["a1_n_per_m"] = self.a1_n_per_m
            d["a2_n_per_m2"] = self.a2_n_per_m2
        else:
            raise ParameterError(f"invalid parameter `law` = {self.law!r}: must be 'linear' or 'quadratic'", "law", str(self.law), "linear | quadratic")
        return d

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> "Tire":
        return cls(
            law=d["law"],
            c_ns_per_m=d["c_ns_per_m"],
            contact=d.get("contact", "unilateral"),
            k_n_per_m=d.get("k_n_per_m"),
            a1_n_per_m=d.get("a1_n_per_m"),
            a2_n_per_m2=d.get("a2_n_per_m2"),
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

    @property
    def mass_kg(self) -> float:
        """Total rider mass m_A + m_B, kg."""
        return self.m_a_kg + self.m_b_kg


@dataclass(frozen=True)
class HandlebarFlex:
    """Compliant stem: handlebar mass (kg) on a vertical spring-damper to the frame."""

    mass_kg: float
    k_n_per_m: float
    c_ns_per_m: float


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
            rider = {"model": "biodynamic", **dataclasses.asdict(self.rider)}
        else:
            raise ParameterError(f"invalid parameter `rider`: {type(self.rider).__name__}", "rider", type(self.rider).__name__, "RigidPart | BiodynamicRider")
        d = {
            "frame": plain(self.frame),
            "front_wheel": plain(self.front_wheel),
            "rear_wheel": plain(self.rear_wheel),
            "tire_front": self.tire_front.to_dict(),
            "tire_rear": self.tire_rear.to_dict(),
            "rider": rider,
            "handlebar": plain(self.handlebar),
            "handlebar_flex": plain(self.handlebar_flex),
            "gravity_m_per_s2": self.gravity_m_per_s2,
        }
        _check_numbers("", d)
        return d

    def to_json(self) -> str:
        """The JSON the Rust core reads."""
        return json.dumps(self.to_dict())

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> "ScooterModel":
        r = dict(d["rider"])
        kind = r.pop("model")
        if kind == "rigid":
            rider: RigidPart | BiodynamicRider = RigidPart(**r)
        else:
            pitch = RiderPitch(**r.pop("pitch")) if r.get("pitch") else None
            hands = HandArm(**r.pop("hand_arm")) if r.get("hand_arm") else None
            r.pop("pitch", None)
            r.pop("hand_arm", None)
            rider = BiodynamicRider(**r, pitch=pitch, hand_arm=hands)
        flex = d.get("handlebar_flex")
        return cls(
            frame=RigidPart(**d["frame"]),
            front_wheel=Wheel(**d["front_wheel"]),
            rear_wheel=Wheel(**d["rear_wheel"]),
            tire_front=Tire.from_dict(d["tire_front"]),
            tire_rear=Tire.from_dict(d["tire_rear"]),
            rider=rider,
            handlebar=Point(**d["handlebar"]),
            handlebar_flex=HandlebarFlex(**flex) if flex else None,
            gravity_m_per_s2=d.get("gravity_m_per_s2", 9.81),
        )

    @classmethod
    def from_case_baseline(cls, baseline: Mapping[str, Any]) -> "ScooterModel":
        """Build the model a case file's ``baseline`` block describes (FORMAT.md, escooter-case/1)."""
        b = dict(baseline)

        def tire(t: Mapping[str, Any]) -> Tire:
            return Tire.from_dict({**t, "law": t.get("law", "linear")})

        if b.get("rider_model", "rigid") == "rigid":
            r = b["rider"]
            rider: RigidPart | BiodynamicRider = RigidPart(r["mass_kg"], r.get("cog_x_m", 0.0), r["cog_z_m"], r["iyy_cog_kgm2"])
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
            front_wheel=Wheel(fw["mass_kg"], fw["x_m"], fw["z_m"]),
            rear_wheel=Wheel(rw["mass_kg"], rw["x_m"], rw["z_m"]),
            tire_front=tire(b["tire_front"]),
            tire_rear=tire(b["tire_rear"]),
            rider=rider,
            handlebar=Point(hb["x_m"], hb["z_m"]),
        )

    def replace(self, **changes: Any) -> "ScooterModel":
        """A copy with some fields replaced (dataclasses.replace)."""
        return dataclasses.replace(self, **changes)

    def with_contact(self, contact: Contact) -> "ScooterModel":
        """Both tires with the given contact condition."""
        if contact not in ("unilateral", "bilateral"):
            raise ParameterError(f"invalid parameter `contact` = {contact!r}: must be 'unilateral' or 'bilateral'", "contact", repr(contact), "unilateral | bilateral")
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

        speed_ms = check.kmh_to_ms(check.finite("speed_kmh", speed_kmh))
        f = np.ascontiguousarray(frequency_hz, dtype=float)
        if f.ndim != 1:
            raise ParameterError("`frequency_hz` must be 1-D", "frequency_hz", f"ndim {f.ndim}", "1-D")
        out = _core.frequency_response(self.to_json(), speed_ms, f)
        return {k: re + 1j * im for k, (re, im) in out.items()}

    @property
    def wheelbase_m(self) -> float:
        return self.front_wheel.x_m - self.rear_wheel.x_m


def _check_numbers(prefix: str, d: Mapping[str, Any]) -> None:
    for k, v in d.items():
        name = f"{prefix}{k}"
        if isinstance(v, Mapping):
            _check_numbers(name + ".", v)
        elif k in ("law", "contact", "model") or v is None:
            continue
        else:
            check.finite(name, v)


def rigid_rider(mass_kg: float = 71.0, cog_x_m: float = 0.0, cog_z_m: float = 0.7181, iyy_cog_kgm2: float | None = None) -> RigidPart:
    """Seed 001's rigid rider (Table 2), pitch inertia scaled with mass unless given."""
    check.finite("mass_kg", mass_kg)
    return RigidPart(mass_kg, cog_x_m, cog_z_m, 13.0 * mass_kg / 71.0 if iyy_cog_kgm2 is None else iyy_cog_kgm2)


def biodynamic_rider(mass_kg: float = 71.0, *, ankle: bool = True, hands: bool = True) -> BiodynamicRider:
    """Seed 000's 2-DOF rider (Table 4 × mass) with the preset's ankle and hand-arm elements."""
    check.finite("mass_kg", mass_kg)
    r = preset("seed000", rider_mass_kg=mass_kg).rider
    assert isinstance(r, BiodynamicRider)
    return dataclasses.replace(r, pitch=r.pitch if ankle else None, hand_arm=r.hand_arm if hands else None)


def preset(
    name: str = "cano2024",
    *,
    contact: Contact = "unilateral",
    rider_mass_kg: float = 71.0,
    pressure_bar: float = 2.5,
    rider: Literal["rigid", "biodynamic"] | None = None,
) -> ScooterModel:
    """A preset model.

    Parameters
    ----------
    name : {"cano2024", "seed000"}
        ``cano2024``: seed 001's reference scooter, 71 kg rigid rider, linear tires.
        ``seed000``: same frame, biodynamic rider of ``rider_mass_kg`` (Table 4), ankle and
        hand-arm elements, quadratic tires at ``pressure_bar`` (1.5, 2.0 or 2.5 bar).
    contact : {"unilateral", "bilateral"}
        Tire contact; unilateral (the wheel may lift off) is the physical default.
    rider_mass_kg : float
        Rider mass for ``seed000`` (and for a swapped rider), kg.
    pressure_bar : float
        Tire inflation pressure for ``seed000``, bar.
    rider : {"rigid", "biodynamic"}, optional
        Swap the preset's rider for the other kind.
    """
    if name not in PRESETS:
        raise ParameterError(f"invalid parameter `preset` = {name!r}: must be one of {', '.join(PRESETS)}", "preset", repr(name), " | ".join(PRESETS))
    check.finite("rider_mass_kg", rider_mass_kg)
    check.finite("pressure_bar", pressure_bar)
    model = ScooterModel.from_dict(json.loads(_core.preset_json(name, contact=contact, rider_mass_kg=rider_mass_kg, pressure_bar=pressure_bar)))
    if rider is None:
        return model
    if rider == "rigid":
        mass = model.rider.mass_kg if isinstance(model.rider, RigidPart) else rider_mass_kg
        return model.replace(rider=rigid_rider(mass))
    if rider == "biodynamic":
        if isinstance(model.rider, BiodynamicRider):
            return model
        return model.replace(rider=biodynamic_rider(model.rider.mass_kg if name == "cano2024" else rider_mass_kg))
    raise ParameterError(f"invalid parameter `rider` = {rider!r}: must be 'rigid' or 'biodynamic'", "rider", repr(rider), "rigid | biodynamic")


def apparent_mass(rider: BiodynamicRider, frequency_hz: Any) -> Any:
    """Complex apparent mass (kg) of the rider standing on a vertically vibrating rigid platform."""
    import numpy as np

    f = np.ascontiguousarray(frequency_hz, dtype=float)
    if f.ndim != 1:
        raise ParameterError("`frequency_hz` must be 1-D", "frequency_hz", f"ndim {f.ndim}", "1-D")
    d = dataclasses.asdict(rider)
    out = _core.apparent_mass(json.dumps(d), f)
    return out["re_kg"] + 1j * out["im_kg"]
