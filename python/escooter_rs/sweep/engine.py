"""Monte-Carlo studies over ISO 8608 random roads: many realisations × design
points × speeds, run in the Rust core in parallel, reduced as they stream.

Common random numbers: realisation i of a seed is the same road at every
design point and speed, so design comparisons are not drowned in road noise.
Results are bit-identical whatever the thread count or chunking.
"""

from __future__ import annotations

import json
import logging
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from .. import _core
from .. import _validate as check
from .._progress import progress_callback
from ..errors import ParameterError
from ..model import ScooterModel
from ..road.enveloping import Enveloping, as_enveloping
from ..simulation import SENSOR_CHANNELS
from .result import COMFORT_FIGURES, HOLDING_FIGURES, WHEELS, MonteCarloResult
from .spectral import spectral_study

__all__ = ["monte_carlo", "METHODS"]

#: ``mc``: realisations of the model itself; ``spectral``: the exact expectation of a linear
#: model (refused for a non-linear one); ``linearised``: the expectation of the linearised model.
METHODS = ("mc", "spectral", "linearised")

log = logging.getLogger(__name__)


def monte_carlo(
    model: ScooterModel | Sequence[ScooterModel],
    road: Any,
    *,
    speeds_kmh: Sequence[float],
    n_realisations: int = 100,
    seed: int | None = None,
    length_m: float = 300.0,
    dt_s: float = 1e-3,
    weighting: str = "Wk",
    channels: Sequence[str] = SENSOR_CHANNELS,
    method: str = "mc",
    n_threads: int | None = None,
    progress: bool | Callable[[int, int], None] | None = None,
    chunk: int = 64,
    realisation_offset: int = 0,
    settle_s: float = 0.0,
    road_holding: bool = True,
    envelope: bool | Enveloping | None | Sequence[bool | Enveloping | None] = None,
) -> MonteCarloResult:
    """Run a Monte-Carlo study in the Rust core.

    Parameters
    ----------
    model : ScooterModel or sequence of them
        One design point, or several (they share the road realisations).
    road : Iso8608Road
        The random road; its ``seed`` is used unless ``seed`` is given.
    speeds_kmh : sequence of float
        Speeds, km/h.
    n_realisations : int
        Realisations per point and speed.
    length_m, dt_s : float
        Road length travelled (m) and RK4 step (s; also the filters' sample interval).
    weighting : str
        ISO 2631-1 weighting of the vertical channels (Wk for standing riders).
    channels : sequence of str
        Sensor channels to reduce.
    method : {"mc", "spectral", "linearised"}
        ``mc``: realisations of the model itself. ``spectral``: the expected a_w from the
        road's line spectrum (milliseconds), exact for a linear model (linear tyres,
        bilateral contact) and refused for any other. ``linearised``: the same expectation
        of the model linearised about equilibrium, for any model, with each wheel's Gaussian
        probability of leaving the road; a :class:`~escooter_rs.sweep.spectral.LinearisationWarning`
        says when that probability is not negligible. Expectations have no CI.
    n_threads : int, optional
        Threads (default all cores). Results do not depend on it.
    settle_s : float
        Leave the first seconds of each run out of the figures (the start from static
        equilibrium is not the stationary response); 0 keeps the whole record.
    road_holding : bool
        Compute the road-holding figures (tire-force statistics). ``False`` leaves
        them NaN and saves a linear bilateral run its force sequences (about half
        its time); comfort figures are the same bits either way.
    envelope : bool or Enveloping, or one per model, optional
        Tyre enveloping of every realisation, per wheel (docs/roads.md), with each model's own
        static loads and tyre laws; a sequence selects it per model (``None``/``False`` = point
        contact for that model). The enveloped road
        is no sum of sines: linear models then take the stepped linear map, not the harmonic
        path (logged at INFO; ``method="spectral"`` refuses it).
    progress : bool or callable, optional
        A tqdm bar (default when stderr is a terminal), or ``f(done, total)``.
    """
    models = [model] if isinstance(model, ScooterModel) else list(model)
    if not models or not all(isinstance(m, ScooterModel) for m in models):
        raise ParameterError(
            "invalid parameter `model`: one or more ScooterModel", "model", type(model).__name__, "ScooterModel"
        )
    speeds = check.speeds_kmh("speeds_kmh", speeds_kmh)
    spec_json = getattr(road, "spec_json", None)
    if not callable(spec_json):
        raise ParameterError(
            f"invalid parameter `road`: {type(road).__name__} is not an Iso8608Road",
            "road",
            type(road).__name__,
            "Iso8608Road",
        )
    seed = int(getattr(road, "seed", 0) if seed is None else seed)
    n_realisations = check.integer("n_realisations", n_realisations, minimum=1)
    chans = tuple(channels)
    settings = {
        "road": json.loads(road.spec_json()),
        "length_m": float(length_m),
        "dt_s": float(dt_s),
        "weighting": weighting,
        "settle_s": float(settle_s),
        "road_holding": bool(road_holding),
    }
    check.one_of("method", method, METHODS)
    per_model = isinstance(envelope, (list, tuple))
    envs = [as_enveloping(e) for e in envelope] if per_model else [as_enveloping(envelope)] * len(models)  # type: ignore[union-attr]
    if len(envs) != len(models):
        raise ParameterError(
            f"invalid parameter `envelope`: {len(envs)} entries for {len(models)} models (give one per model)",
            "envelope",
            f"{len(envs)} entries",
            "one per model",
        )
    env = next((e for e in envs if e is not None), None)
    if env is not None:
        settings["envelope"] = (
            [None if e is None else json.loads(e.to_json()) for e in envs] if per_model else json.loads(env.to_json())
        )
        if method != "mc":
            raise ParameterError(
                f"invalid parameter `envelope`: the {method} method is linear in the road and cannot envelope it; "
                "use method='mc'",
                "envelope",
                "True",
                "method='mc' with envelope",
            )
    if method in ("spectral", "linearised"):
        return spectral_study(models, road, speeds, chans, weighting, seed, settings, linearised=method == "linearised")
    total = len(models) * len(speeds) * int(n_realisations)
    cb, bar = progress_callback(progress, total)
    try:
        out = _core.monte_carlo(
            [m.to_json() for m in models],
            road.spec_json(),
            seed=seed,
            speeds_mps=[check.kmh_to_mps(v) for v in speeds],
            n_realisations=int(n_realisations),
            length_m=float(length_m),
            dt_s=float(dt_s),
            weighting=weighting,
            channels=list(chans),
            n_threads=n_threads,
            chunk=int(chunk),
            progress=cb,
            realisation_offset=int(realisation_offset),
            settle_s=float(settle_s),
            road_holding=bool(road_holding),
            envelope_json=None if (per_model or env is None) else env.to_json(),
            envelopes_json=[None if e is None else e.to_json() for e in envs] if per_model else None,
        )
    finally:
        if bar is not None:
            bar.close()
    if env is not None and not out["harmonic_path"]:
        log.info(
            "tyre enveloping: the harmonic (closed-form) path cannot take an enveloped road; linear models ran the "
            "stepped linear map"
        )
    shape = tuple(out["shape"])
    comfort_arr = np.asarray(out["comfort"]).reshape(*shape, len(chans), len(COMFORT_FIGURES))
    holding_arr = np.asarray(out["holding"]).reshape(*shape, 2, len(HOLDING_FIGURES))
    comfort = {c: {f: comfort_arr[..., i, j] for j, f in enumerate(COMFORT_FIGURES)} for i, c in enumerate(chans)}
    holding = {w: {f: holding_arr[..., i, j] for j, f in enumerate(HOLDING_FIGURES)} for i, w in enumerate(WHEELS)}
    return MonteCarloResult(
        "mc",
        seed,
        speeds,
        len(models),
        int(n_realisations),
        chans,
        comfort,
        holding,
        np.asarray(out["linear_path"]).reshape(shape),
        list(out["errors"]),
        settings,
    )
