"""The dictionary of generic term families the search for physics outside the library draws from.

One table, :data:`FAMILIES`, of plain data: each :class:`Family` says where a term may act
(FORMAT.md's ``where`` values), what it depends on (``depends_on``), its parameters with bounds
and SI units, how it acts (a model force, through the core's outside-physics keys of
docs/model.md, or a measurement term on a simulated channel), its law as text and the physical
reading of its parameters (a runout in mm, a friction force in N, ...). Adding a family is one
entry: the search (``found.py``) builds a fit candidate from any entry, and a measurement term
names one of the readings of :data:`READINGS`.

Force terms act on a tyre; a family placed on ``tyres`` is one candidate with its force
parameters on both tyres at once (one fit instead of two; each tyre's part is reported where it
is resolved). Measurement terms act on one sensor channel.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

#: Model prefixes of the places a force term acts on.
TIRE_PREFIX = {"front_tyre": "tire_front.", "rear_tyre": "tire_rear."}
#: Model prefixes of the linear elements a force term may act on (docs/model.md, "Outside-physics
#: terms"): the standing rider's legs, the hands' vertical element, the compliant stem. A place is
#: offered only where the baseline has the element.
ELEMENT_PREFIX = {"rider": "rider.", "hands": "rider.hand_arm.", "stem": "handlebar_flex."}
#: Every place a force term acts on, with its model prefix.
FORCE_PREFIX = {**TIRE_PREFIX, **ELEMENT_PREFIX}
#: The wheel whose rotation a periodic term follows, for each place.
WHEEL_OF = {"front_wheel": "front_tyre", "rear_wheel": "rear_tyre"}


@dataclass(frozen=True)
class FamilyParam:
    """One fitted parameter of a family, in SI units."""

    name: str
    lo: float
    hi: float
    unit: str
    starts: tuple[float, ...]
    label: str
    per_tire: bool = True
    """For a term placed on both tyres: fitted once per tyre (else one value shared by both)."""


@dataclass(frozen=True)
class Reading:
    """The physical reading of a fitted parameter: ``value * scale`` in ``unit``, with a label."""

    param: str
    scale: float
    unit: str
    label: str


@dataclass(frozen=True)
class Family:
    name: str
    places: tuple[str, ...]
    """FORMAT.md ``where`` values, ``tyres`` (both tyres in one candidate) or ``sensor:*`` (each channel)."""
    depends_on: str
    params: tuple[FamilyParam, ...]
    acts: str
    """``model``: the parameters map to the core's keys (``keys``); ``measurement``: a reading of :data:`READINGS`."""
    law: str
    physical_name: str
    """The known physics the family matches (``found[].name``), or "" for a description alone."""
    meaning: str
    readings: tuple[Reading, ...] = ()
    keys: dict[str, str] = field(default_factory=dict)
    """Model families: parameter name -> key under the tyre's prefix (docs/model.md, "Outside-physics terms")."""
    fixed: dict[str, float] = field(default_factory=dict)
    """Model families: keys set to a fixed value whenever the term is on (e.g. the friction's regularising speed)."""
    measurement: str = ""
    """Measurement families: the reading (a key of :data:`READINGS`)."""
    screen: str = ""
    """How the search ranks this family before any fit: ``wheel_rotation`` (the residual's projection on the
    wheel's harmonics), ``regression`` (the channel residual's regression on the reading), or ``response``
    (the residual's projection on the term's own simulated response at its starts)."""

    def __post_init__(self) -> None:
        if self.acts not in ("model", "measurement"):
            raise ValueError(f"family {self.name!r}: acts must be 'model' or 'measurement', got {self.acts!r}")
        if self.acts == "model" and set(self.keys) != {p.name for p in self.params}:
            raise ValueError(
                f"family {self.name!r}: keys must map exactly its parameters {[p.name for p in self.params]}"
            )
        if self.acts == "measurement" and self.measurement not in READINGS:
            raise ValueError(f"family {self.name!r}: measurement {self.measurement!r} is not one of {sorted(READINGS)}")
        if self.screen not in ("wheel_rotation", "regression", "response"):
            raise ValueError(
                f"family {self.name!r}: screen must be wheel_rotation, regression or response, got {self.screen!r}"
            )
        for p in self.params:
            if not all(p.lo <= s <= p.hi for s in p.starts):
                raise ValueError(f"family {self.name!r}: starts of {p.name} outside [{p.lo}, {p.hi}]")


def pitch_acceleration(sim: dict[str, np.ndarray], x_front_m: float, x_rear_m: float) -> np.ndarray:
    """The frame's pitch acceleration, rad/s^2, from the two hub channels of a simulation.

    The model's wheels are fixed to the frame (no suspension) and its points move vertically by
    ``z + x theta`` (small angles), so the hubs' vertical accelerations differ by the wheelbase times
    the pitch acceleration; the integrate-and-dump is linear, so the same holds for the dumped samples.
    """
    return (np.asarray(sim["front_hub_az"]) - np.asarray(sim["rear_hub_az"])) / (x_front_m - x_rear_m)


def _offset_reading(sim, channel, value, geometry) -> np.ndarray:
    x_front, x_rear, _ = geometry
    return value * pitch_acceleration(sim, x_front, x_rear)


def _tilt_reading(sim, channel, value, geometry) -> np.ndarray:
    # A sensor tilted by alpha in the pitch plane reads cos(alpha) a_z + sin(alpha) a_x. At constant
    # speed a frame point at height h above the model's origin moves fore and aft by -h theta (small
    # angles), so a_x = -h theta''; the cos(alpha) - 1 part is second order in alpha and left out.
    x_front, x_rear, h = geometry
    return math.sin(value) * (-h) * pitch_acceleration(sim, x_front, x_rear)


def _gain_reading(sim, channel, value, geometry) -> np.ndarray:
    return value * np.asarray(sim[channel])


#: Measurement readings: (simulation channels, channel, parameter value, geometry) -> the term's extra
#: reading; geometry is (front hub x, rear hub x, the channel's point height), m (found.geometry).
READINGS = {"pitch_offset": _offset_reading, "tilt": _tilt_reading, "gain": _gain_reading}


FAMILIES: tuple[Family, ...] = (
    Family(
        name="wheel_runout",
        places=("front_wheel", "rear_wheel"),
        depends_on="wheel_rotation",
        params=(
            FamilyParam("runout1_sin_m", -3e-3, 3e-3, "m", (0.0,), "once per revolution, sine part"),
            FamilyParam("runout1_cos_m", -3e-3, 3e-3, "m", (0.0,), "once per revolution, cosine part"),
            FamilyParam("runout2_sin_m", -1.5e-3, 1.5e-3, "m", (0.0,), "twice per revolution, sine part"),
            FamilyParam("runout2_cos_m", -1.5e-3, 1.5e-3, "m", (0.0,), "twice per revolution, cosine part"),
        ),
        acts="model",
        # The (sine, cosine) parts of each harmonic set its amplitude and phase keys (found.model_values).
        keys={
            "runout1_sin_m": "runout1_m",
            "runout1_cos_m": "runout1_phase_rad",
            "runout2_sin_m": "runout2_m",
            "runout2_cos_m": "runout2_phase_rad",
        },
        law=(
            "h_extra(x) = a1 sin(u + phi1) + a2 sin(2u + phi2), u = x/R + delta_run, x the road abscissa of the "
            "wheel's contact, R its radius, delta_run the wheel's angle in each run (fitted per run, as its time "
            "offset is)"
        ),
        physical_name="wheel_out_of_round",
        meaning="the wheel is not round: the tyre sees an extra road height once (and twice) per revolution",
        readings=(
            Reading("runout1_m", 1e3, "mm", "runout, once per revolution"),
            Reading("runout2_m", 1e3, "mm", "runout, twice per revolution"),
        ),
        screen="wheel_rotation",
    ),
    Family(
        name="tire_dry_friction",
        places=("tires",),
        depends_on="deflection_rate",
        params=(FamilyParam("friction_n", 0.0, 300.0, "N", (10.0, 40.0, 120.0), "friction force"),),
        acts="model",
        keys={"friction_n": "friction_n"},
        fixed={"friction_v0_mps": 0.01},
        law="F = F_f tanh(d' / v0), d' the tyre's deflection rate, v0 = 0.01 m/s",
        physical_name="dry_friction",
        meaning=(
            "a force that follows the sign of the tyre's deflection rate (Coulomb-like friction in the radial "
            "deflection)"
        ),
        readings=(Reading("friction_n", 1.0, "N", "friction force"),),
        screen="response",
    ),
    Family(
        name="element_dry_friction",
        places=("rider", "hands", "stem"),
        depends_on="deflection_rate",
        params=(FamilyParam("friction_n", 0.0, 300.0, "N", (10.0, 40.0, 120.0), "friction force"),),
        acts="model",
        keys={"friction_n": "friction_n"},
        fixed={"friction_v0_mps": 0.01},
        law="F = F_f tanh(e' / v0), e' the element's deflection rate (the rider's legs, the hands, the stem), "
        "v0 = 0.01 m/s",
        physical_name="dry_friction",
        meaning="a force that follows the sign of the element's deflection rate "
        "(Coulomb-like friction in a joint or a sliding fit)",
        readings=(Reading("friction_n", 1.0, "N", "friction force"),),
        screen="response",
    ),
    Family(
        name="tire_cubic_stiffness",
        places=("tires",),
        depends_on="deflection",
        params=(FamilyParam("cubic_n_per_m3", 0.0, 2e10, "N/m^3", (3e8, 3e9), "cubic stiffness"),),
        acts="model",
        keys={"cubic_n_per_m3": "cubic_n_per_m3"},
        law="F = k3 d^3, d the tyre's deflection",
        physical_name="hardening_tire_cubic",
        meaning="a force growing with the cube of the tyre's deflection, beyond its linear law",
        readings=(Reading("cubic_n_per_m3", 1e-9, "kN/mm^3", "cubic stiffness"),),
        screen="response",
    ),
    Family(
        name="tire_bump_stop",
        places=("tires",),
        depends_on="deflection",
        params=(
            FamilyParam("bump_stop_n_per_m", 0.0, 2e6, "N/m", (2e5, 8e5), "stop stiffness"),
            FamilyParam(
                "bump_stop_gap_m",
                1e-3,
                3e-2,
                "m",
                (6e-3, 1.2e-2),
                "deflection at which the stop engages",
                per_tire=False,
            ),
        ),
        acts="model",
        keys={"bump_stop_n_per_m": "bump_stop_n_per_m", "bump_stop_gap_m": "bump_stop_gap_m"},
        law="F = k_s max(0, d - gap), d the tyre's deflection",
        physical_name="bump_stop",
        meaning="a one-sided stop: an extra stiffness once the tyre's deflection passes a gap (the rim or a stop)",
        readings=(
            Reading("bump_stop_n_per_m", 1e-3, "kN/m", "stop stiffness"),
            Reading("bump_stop_gap_m", 1e3, "mm", "gap"),
        ),
        screen="response",
    ),
    Family(
        name="tire_stiffness_drift",
        places=("tires",),
        depends_on="time",
        params=(
            FamilyParam("stiffness_drift_per_s", -0.1, 0.1, "1/s", (0.0,), "relative stiffness change per second"),
        ),
        acts="model",
        keys={"stiffness_drift_per_s": "stiffness_drift_per_s"},
        law="k(t) = k (1 + r t), t from the run's start",
        physical_name="parameter_drift",
        meaning="the tyre's stiffness changes during a run (warming, pressure loss)",
        readings=(Reading("stiffness_drift_per_s", 100.0, "%/s", "stiffness change"),),
        screen="response",
    ),
    Family(
        name="sensor_pitch_offset",
        places=("sensor:*",),
        depends_on="pitch_acceleration",
        params=(
            FamilyParam(
                "offset_m", -0.5, 0.5, "m", (0.0,), "fore-aft offset of the sensor from where the baseline puts it"
            ),
        ),
        acts="measurement",
        measurement="pitch_offset",
        law="a_read = a_z(x + dx) = a_z(x) + dx theta'', theta'' the frame's pitch acceleration",
        physical_name="misplaced_sensor",
        meaning=(
            "the sensor sits fore or aft of where the baseline says: it reads part of the frame's pitch acceleration"
        ),
        readings=(Reading("offset_m", 1e3, "mm", "fore-aft offset"),),
        screen="regression",
    ),
    Family(
        name="sensor_tilt",
        places=("sensor:*",),
        depends_on="fore_aft_acceleration",
        params=(FamilyParam("tilt_rad", -0.6, 0.6, "rad", (0.0,), "tilt of the sensor's axis in the pitch plane"),),
        acts="measurement",
        measurement="tilt",
        law=(
            "a_read = cos(alpha) a_z + sin(alpha) a_x, a_x = -h theta'' the point's fore-aft acceleration (h its "
            "height)"
        ),
        physical_name="tilted_sensor",
        meaning="the sensor's axis is tilted: it reads part of its point's fore-aft acceleration",
        readings=(Reading("tilt_rad", 180.0 / math.pi, "deg", "tilt"),),
        screen="regression",
    ),
    Family(
        name="sensor_gain",
        places=("sensor:*",),
        depends_on="vertical_acceleration",
        params=(FamilyParam("gain_error", -0.5, 0.5, "", (0.0,), "relative gain error"),),
        acts="measurement",
        measurement="gain",
        law="a_read = (1 + g) a_z",
        physical_name="sensor_gain_error",
        meaning="the sensor's sensitivity is off: it reads its point's vertical acceleration scaled",
        readings=(Reading("gain_error", 100.0, "%", "gain error"),),
        screen="regression",
    ),
)
BY_FAMILY: dict[str, Family] = {f.name: f for f in FAMILIES}
