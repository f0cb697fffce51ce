"""One simulation run: the model at constant speed over a road, RK4 in Rust."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from . import _core
from . import _validate as check
from .errors import ParameterError
from .model import ScooterModel
from .road import Obstacle, Profile, Road, as_road
from .road.enveloping import Enveloping, as_enveloping

__all__ = ["simulate", "SimulationResult", "WheelHolding", "SENSOR_CHANNELS"]

#: The case format's sensor channels, in its column order (defined in the core).
SENSOR_CHANNELS: tuple[str, ...] = tuple(_core.SENSOR_CHANNELS)


@dataclass(frozen=True)
class WheelHolding:
    """Road-holding figures of one wheel over a run."""

    static_load_n: float
    mean_force_n: float
    dynamic_load_coefficient: float
    """σ(F) / F_static, dimensionless."""
    contact_loss_share: float
    """Share of the time with F <= 0 (no force between tire and road), 0–1."""
    min_force_n: float


@dataclass(frozen=True)
class SimulationResult:
    """Outputs of a run: ``t_s`` and named channels (numpy arrays), optional states, road holding."""

    t_s: np.ndarray
    channels: dict[str, np.ndarray]
    states: dict[str, np.ndarray]
    road_holding: dict[str, WheelHolding]
    n_steps: int
    dt_s: float
    speed_kmh: float
    acquired_t_s: np.ndarray | None = None
    """Integrate-and-dump sample times (s), when ``acquisition_rate_hz`` was given."""
    acquired: dict[str, np.ndarray] | None = None
    """Integrate-and-dump sensor channels (the case format's nominal acquisition)."""

    def __getitem__(self, name: str) -> np.ndarray:
        if name == "t_s":
            return self.t_s
        try:
            return self.channels[name]
        except KeyError:
            raise KeyError(f"no channel {name!r}; channels: {', '.join(self.channels)}") from None

    def column_order(self) -> list[str]:
        """t_s, the FORMAT.md sensors, tire forces, then the rest."""
        first = [*SENSOR_CHANNELS, "front_tire_force_n", "rear_tire_force_n"]
        return ["t_s", *first, *[c for c in self.channels if c not in first]]

    def to_csv(self, path: Any) -> None:
        """Write ``t_s`` and every channel as CSV."""
        cols = self.column_order()
        data = np.column_stack([self[c] for c in cols])
        np.savetxt(path, data, delimiter=",", header=",".join(cols), comments="", fmt="%.9g")


def _check_profile_coverage(
    road: Road, wheelbase_m: float, front_start_x_m: float, speed_mps: float, duration_s: float
) -> None:
    """A tabulated profile must lie under both wheels for the whole run: say which start and duration would do."""
    if not road.profiles:
        return
    lo = max(float(p.x_m[0]) for p in road.profiles)
    hi = min(float(p.x_m[-1]) for p in road.profiles)
    rear0, front1 = front_start_x_m - wheelbase_m, front_start_x_m + speed_mps * duration_s
    if rear0 < lo - 1e-12:
        raise ParameterError(
            f"invalid parameter `front_start_x_m` = {check.show(front_start_x_m)}: the profile starts at x = {lo:g} "
            f"m and the rear wheel, one wheelbase ({wheelbase_m:.3f} m) behind the front one, would start at "
            f"{rear0:g} m; use front_start_x_m >= {lo + wheelbase_m:.4f}",
            "front_start_x_m",
            check.show(front_start_x_m),
            f">= {lo + wheelbase_m:.4f} (profile start + wheelbase)",
        )
    if front1 > hi + 1e-12:
        longest = (hi - front_start_x_m) / speed_mps
        raise ParameterError(
            f"invalid parameter `duration_s` = {check.show(duration_s)}: the front wheel would reach x = {front1:g} "
            f"m but the profile ends at {hi:g} m; starting at x = {front_start_x_m:g} m at this speed use duration_s "
            f"<= {longest:.4g} (or a longer profile)",
            "duration_s",
            check.show(duration_s),
            f"<= {longest:.4g} s",
        )


def simulate(
    model: ScooterModel,
    road: Road | Obstacle | Profile | None = None,
    *,
    speed_kmh: float | None = None,
    duration_s: float,
    dt_s: float = 1e-4,
    output_dt_s: float | None = 1e-3,
    front_start_x_m: float = 0.0,
    record_states: bool = False,
    initial_displacement: Sequence[float] | None = None,
    initial_velocity: Sequence[float] | None = None,
    acquisition_rate_hz: float | None = None,
    acquisition_start_s: float = 0.0,
    speed_profile: tuple[Sequence[float], Sequence[float]] | None = None,
    envelope: bool | Enveloping | None = None,
) -> SimulationResult:
    """Simulate one run from static equilibrium.

    Parameters
    ----------
    model : ScooterModel
        The model (see :func:`escooter_rs.preset`).
    road : Road, Obstacle or Profile, optional
        Ground profile; flat if omitted.
    speed_kmh : float
        Constant forward speed, km/h (> 0); may be omitted when ``speed_profile`` is given.
    duration_s : float
        Duration, s (> 0).
    dt_s : float
        RK4 step, s. Refused before running if outside RK4's stability region for the
        model's stiffest mode (the error says which step would do). Sharp obstacle
        edges need about 1e-4 s to be resolved.
    output_dt_s : float or None
        Output interval, s, a multiple of ``dt_s`` (point samples); ``None`` = every step.
    front_start_x_m : float
        Front contact abscissa at t = 0, m.
    record_states : bool
        Also return the generalised coordinates and velocities.
    initial_displacement, initial_velocity : sequence of float, optional
        Perturbations of the static state, one per model coordinate (``model.info().dof_names``).
    acquisition_rate_hz : float, optional
        Also return the sensor channels as the case format's integrate-and-dump acquisition at this
        rate: sample k is the mean acceleration over ``t_k ± 1/(2 fs)``; ``1/(2 fs)`` must be a whole
        number of steps.
    acquisition_start_s : float
        Time of the first acquired sample, s (a whole number of steps).
    speed_profile : (t_s, speed_kmh) arrays, optional
        Speed varying along the run: piecewise linear in time from t = 0, held after the last
        point; positions are its exact integral from ``front_start_x_m``, and the rear wheel
        meets the road one wheelbase later in distance.
    envelope : bool or Enveloping, optional
        Tyre enveloping of the whole road (any kind), per wheel, with the model's static wheel
        loads and tyre laws (docs/roads.md): ``True`` for the defaults (radius 0.1 m), an
        :class:`~escooter_rs.road.Enveloping` to set the radii. The ``front_road_h_m`` and
        ``rear_road_h_m`` channels then hold each tyre's effective road. Default: point contact.
    """
    if not isinstance(model, ScooterModel):
        raise ParameterError(
            f"invalid parameter `model`: {type(model).__name__} is not a ScooterModel",
            "model",
            type(model).__name__,
            "ScooterModel",
        )
    profile_t = profile_v = None
    if speed_profile is not None:
        try:
            t_arr, v_arr = speed_profile
        except (TypeError, ValueError):
            raise ParameterError(
                "invalid parameter `speed_profile`: must be a pair (t_s, speed_kmh) of arrays",
                "speed_profile",
                type(speed_profile).__name__,
                "(t_s, speed_kmh)",
            ) from None
        profile_t = np.ascontiguousarray(t_arr, dtype=float)
        profile_v = np.ascontiguousarray(v_arr, dtype=float) / check.KMH_PER_MPS
        if speed_kmh is None:
            speed_kmh = float(np.mean(np.asarray(v_arr, dtype=float))) if profile_v.size else float("nan")
    speed_kmh = check.positive("speed_kmh", speed_kmh)
    duration_s = check.positive("duration_s", duration_s)
    dt_s = check.positive("dt_s", dt_s)
    if output_dt_s is not None:
        output_dt_s = check.positive("output_dt_s", output_dt_s)
    front_start_x_m = check.finite("front_start_x_m", front_start_x_m)
    every = 1
    if output_dt_s is not None:
        ratio = output_dt_s / dt_s
        every = int(round(ratio))
        if every < 1 or abs(ratio - every) > 1e-6 * ratio:
            raise ParameterError(
                f"invalid parameter `output_dt_s` = {output_dt_s}: must be a whole multiple of dt_s = {dt_s}",
                "output_dt_s",
                repr(output_dt_s),
                f"k × {dt_s} for an integer k >= 1",
            )
    if acquisition_rate_hz is not None:
        acquisition_rate_hz = check.positive("acquisition_rate_hz", acquisition_rate_hz)
    start_step = int(round(acquisition_start_s / dt_s)) if math.isfinite(acquisition_start_s) else -1
    if start_step < 0 or abs(start_step * dt_s - acquisition_start_s) > 1e-9 * max(1.0, acquisition_start_s):
        raise ParameterError(
            f"invalid parameter `acquisition_start_s` = {acquisition_start_s}: must be a whole number of steps of "
            f"{dt_s} s, >= 0",
            "acquisition_start_s",
            repr(acquisition_start_s),
            f"k × {dt_s}, k >= 0",
        )
    road_ = as_road(road)
    if speed_profile is None:
        _check_profile_coverage(road_, model.wheelbase_m, front_start_x_m, check.kmh_to_mps(speed_kmh), duration_s)
    road_json, px, ph = road_.to_core()
    out = _core.simulate(
        model.to_json(),
        road_json,
        px,
        ph,
        dt_s=float(dt_s),
        duration_s=float(duration_s),
        speed_mps=check.kmh_to_mps(speed_kmh),
        front_start_x_m=float(front_start_x_m),
        output_every=every,
        record_states=bool(record_states),
        initial_displacement=None if initial_displacement is None else [float(v) for v in initial_displacement],
        initial_velocity=None if initial_velocity is None else [float(v) for v in initial_velocity],
        acquisition_rate_hz=None if acquisition_rate_hz is None else float(acquisition_rate_hz),
        acquisition_start_step=start_step,
        speed_profile_t_s=profile_t,
        speed_profile_mps=profile_v,
        envelope_json=None if (env := as_enveloping(envelope)) is None else env.to_json(),
    )
    holding = {k: WheelHolding(**v) for k, v in out["road_holding"].items()}
    acquired = dict(out["acquired"]) if acquisition_rate_hz is not None else None
    return SimulationResult(
        out["t_s"],
        dict(out["channels"]),
        dict(out["states"]),
        holding,
        int(out["n_steps"]),
        float(dt_s),
        speed_kmh,
        out["acquired_t_s"] if acquisition_rate_hz is not None else None,
        acquired,
    )
