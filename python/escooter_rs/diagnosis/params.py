"""Bounded parameters of the baseline that recalibration may move (multiplicative factors).

The recordings' baseline is "a few per cent off" (FORMAT.md), so the bounds allow
more than that but not so much that a factor could mimic missing physics (e.g. a
tyre damping tenfold would fake a low-pass).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

from ..model import BiodynamicRider, RigidPart, ScooterModel


@dataclass(frozen=True)
class Param:
    name: str
    x0: float
    lo: float
    hi: float
    unit: str = ""
    label: str = ""
    """What it is, for reports."""
    run: str | None = None
    """The run a per-run parameter belongs to (e.g. a wheel's angle at that run's start), None for
    one shared by every run. A fit moves it only on that run's data, and a held-out run's own
    parameters are fitted in its validation (as its time base is)."""
    scale: float = 0.0
    """Encoded unit of an additive parameter whose finite-difference step must be absolute (an angle:
    the residual is periodic in it); 0 scales it to its range instead."""


#: name -> (lower, upper) factor on the baseline value.
BASELINE_FACTORS = {
    "tire_front_k": (0.75, 1.40),
    "tire_rear_k": (0.75, 1.40),
    "tire_front_c": (0.5, 2.0),
    "tire_rear_c": (0.5, 2.0),
    "rider_mass": (0.85, 1.20),
    "pitch_inertia": (0.7, 1.4),
}


def baseline_params(model: ScooterModel) -> list[Param]:
    ps = [Param(n, 1.0, lo, hi, "factor") for n, (lo, hi) in BASELINE_FACTORS.items()]
    if isinstance(model.rider, BiodynamicRider):
        # No rider pitch inertia in the biodynamic baseline: the frame's is the pitch inertia left.
        ps.append(Param("rider_k", 1.0, 0.7, 1.4, "factor"))
    return ps


def physical(model: ScooterModel, name: str) -> tuple[str, str, float, float]:
    """(label, display unit, display scale, baseline value in SI) of the quantity a baseline factor scales.

    The fitted value is the baseline value times the factor (for the biodynamic rider's mass and
    stiffness, as :func:`apply_baseline` applies them).
    """
    r = model.rider
    rigid = isinstance(r, RigidPart)
    table = {
        "tire_front_k": ("front tyre stiffness", "kN/m", 1e-3, model.tire_front.k_n_per_m),
        "tire_rear_k": ("rear tyre stiffness", "kN/m", 1e-3, model.tire_rear.k_n_per_m),
        "tire_front_c": ("front tyre damping", "N s/m", 1.0, model.tire_front.c_ns_per_m),
        "tire_rear_c": ("rear tyre damping", "N s/m", 1.0, model.tire_rear.c_ns_per_m),
        "rider_mass": ("rider mass", "kg", 1.0, r.mass_kg),
        "pitch_inertia": (
            "rider pitch inertia about its CoG" if rigid else "frame pitch inertia about its CoG",
            "kg m²",
            1.0,
            r.iyy_cog_kgm2 if rigid else model.frame.iyy_cog_kgm2,
        ),
    }
    if not rigid:
        table["rider_k"] = ("rider lower spring k_A (k_B alike)", "kN/m", 1e-3, r.k_a_n_per_m)
    return table[name]


def physical_value(model: ScooterModel, name: str, p: dict[str, float]) -> float:
    """The SI value of the quantity factor ``name`` scales under the factors ``p`` (see :func:`apply_baseline`)."""
    base = physical(model, name)[3]
    f = p[name]
    if name == "pitch_inertia" and isinstance(model.rider, RigidPart):
        return base * f * p.get("rider_mass", 1.0)
    if name == "rider_k":
        return base * f * p.get("rider_mass", 1.0)
    return base * f


def apply_baseline(model: ScooterModel, p: dict[str, float]) -> ScooterModel:
    tf = dataclasses.replace(
        model.tire_front,
        k_n_per_m=model.tire_front.k_n_per_m * p["tire_front_k"],
        c_ns_per_m=model.tire_front.c_ns_per_m * p["tire_front_c"],
    )
    tr = dataclasses.replace(
        model.tire_rear,
        k_n_per_m=model.tire_rear.k_n_per_m * p["tire_rear_k"],
        c_ns_per_m=model.tire_rear.c_ns_per_m * p["tire_rear_c"],
    )
    r = model.rider
    frame = model.frame
    if isinstance(r, RigidPart):
        # The rider dominates pitch inertia; the frame keeps its own.
        r = dataclasses.replace(
            r, mass_kg=r.mass_kg * p["rider_mass"], iyy_cog_kgm2=r.iyy_cog_kgm2 * p["rider_mass"] * p["pitch_inertia"]
        )
    else:
        f = p["rider_mass"]
        kf = p.get("rider_k", 1.0)
        r = dataclasses.replace(
            r,
            m_a_kg=r.m_a_kg * f,
            m_b_kg=r.m_b_kg * f,
            k_a_n_per_m=r.k_a_n_per_m * f * kf,
            k_b_n_per_m=r.k_b_n_per_m * f * kf,
            c_a_ns_per_m=r.c_a_ns_per_m * f,
            c_b_ns_per_m=r.c_b_ns_per_m * f,
        )
        frame = dataclasses.replace(frame, iyy_cog_kgm2=frame.iyy_cog_kgm2 * p["pitch_inertia"])
    return model.replace(tire_front=tf, tire_rear=tr, rider=r, frame=frame)
