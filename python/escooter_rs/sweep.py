"""Monte-Carlo studies over ISO 8608 random roads: many realisations × design
points × speeds, run in the Rust core in parallel, reduced as they stream.

Common random numbers: realisation i of a seed is the same road at every
design point and speed, so design comparisons are not drowned in road noise.
Results are bit-identical whatever the thread count or chunking.
"""

from __future__ import annotations

import json
import math
import sys
from dataclasses import dataclass
from typing import Any, Callable, Sequence

import numpy as np

from . import _core
from .errors import ParameterError
from .model import ScooterModel
from .simulate import SENSOR_CHANNELS

__all__ = ["monte_carlo", "MonteCarloResult", "spectral_a_w", "summarise", "COMFORT_FIGURES", "HOLDING_FIGURES"]

COMFORT_FIGURES = ("a_w_ms2", "mtvv_ms2", "vdv_ms175", "crest_factor")
HOLDING_FIGURES = ("dlc", "contact_loss_share", "min_force_n")
_UNITS = {"a_w_ms2": "m/s²", "mtvv_ms2": "m/s²", "vdv_ms175": "m/s^1.75", "crest_factor": "1", "dlc": "1", "contact_loss_share": "1", "min_force_n": "N"}


def _t975(dof: int) -> float:
    """97.5 % quantile of Student's t (table to 30, Cornish–Fisher beyond)."""
    table = [12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228, 2.201, 2.179, 2.160, 2.145, 2.131, 2.120, 2.110, 2.101, 2.093, 2.086, 2.080, 2.074, 2.069, 2.064, 2.060, 2.056, 2.052, 2.048, 2.045, 2.042]
    if dof < 1:
        return math.nan
    if dof <= 30:
        return table[dof - 1]
    z = 1.959963984540054
    return z + (z**3 + z) / (4 * dof) + (5 * z**5 + 16 * z**3 + 3 * z) / (96 * dof**2)


def summarise(x: np.ndarray, axis: int = -1) -> dict[str, np.ndarray]:
    """Mean, sample std, 95 % CI of the mean (Student's t) and count over ``axis``, ignoring NaN (failed runs)."""
    x = np.asarray(x, dtype=float)
    n = np.sum(np.isfinite(x), axis=axis)
    with np.errstate(invalid="ignore", divide="ignore"):
        mean = np.nansum(x, axis=axis) / np.where(n > 0, n, np.nan)
        dev = np.where(np.isfinite(x), x - np.expand_dims(mean, axis), 0.0)
        std = np.sqrt(np.sum(dev**2, axis=axis) / np.where(n > 1, n - 1, np.nan))
        t = np.vectorize(_t975)(np.maximum(n - 1, 0))
        half = t * std / np.sqrt(np.where(n > 0, n, np.nan))
    return {"mean": mean, "std": std, "ci95_lo": mean - half, "ci95_hi": mean + half, "n": n}


@dataclass(frozen=True)
class MonteCarloResult:
    """Per-run figures of a study and their summaries.

    ``comfort[channel][figure]`` and ``holding[wheel][figure]`` are arrays of shape
    (points, speeds, realisations); ``dataset()`` labels them as an ``xarray.Dataset``.
    """

    method: str
    seed: int
    speeds_kmh: tuple[float, ...]
    n_points: int
    n_realisations: int
    channels: tuple[str, ...]
    comfort: dict[str, dict[str, np.ndarray]]
    holding: dict[str, dict[str, np.ndarray]]
    linear_path: np.ndarray
    errors: list[str | None]
    settings: dict[str, Any]

    def summary(self, channel: str = "deck_az", figure: str = "a_w_ms2", point: int = 0) -> dict[str, np.ndarray]:
        """Mean, std, CI and n over realisations for one channel and figure, per speed."""
        return summarise(self.comfort[channel][figure][point], axis=-1)

    def dataset(self) -> Any:
        """The per-run figures as an ``xarray.Dataset`` (dims point, speed_kmh, realisation; units as attributes),
        with ``<figure>_mean``, ``_std``, ``_ci95_lo``, ``_ci95_hi`` over realisations."""
        import xarray as xr

        dims = ("channel", "point", "speed_kmh", "realisation")
        data: dict[str, Any] = {}
        for fig in COMFORT_FIGURES:
            arr = np.stack([self.comfort[c][fig] for c in self.channels])
            data[fig] = (dims, arr, {"units": _UNITS[fig]})
            s = summarise(arr, axis=-1)
            for k in ("mean", "std", "ci95_lo", "ci95_hi"):
                data[f"{fig}_{k}"] = (dims[:-1], s[k], {"units": _UNITS[fig]})
        wdims = ("wheel", "point", "speed_kmh", "realisation")
        for fig in HOLDING_FIGURES:
            arr = np.stack([self.holding[w][fig] for w in ("front", "rear")])
            data[fig] = (wdims, arr, {"units": _UNITS[fig]})
            s = summarise(arr, axis=-1)
            for k in ("mean", "std", "ci95_lo", "ci95_hi"):
                data[f"{fig}_{k}"] = (wdims[:-1], s[k], {"units": _UNITS[fig]})
        coords = {
            "channel": list(self.channels),
            "wheel": ["front", "rear"],
            "point": np.arange(self.n_points),
            "speed_kmh": list(self.speeds_kmh),
            "realisation": np.arange(self.n_realisations),
        }
        attrs = {"method": self.method, "seed": self.seed, **{k: json.dumps(v) if isinstance(v, (dict, list)) else v for k, v in self.settings.items()}}
        return xr.Dataset(data, coords=coords, attrs=attrs)

    def to_json(self, point: int = 0) -> dict[str, Any]:
        """The ``escooter montecarlo --json`` document for one design point."""

        def block(x: np.ndarray) -> dict[str, Any]:
            s = summarise(x)
            spectral = self.method == "spectral"
            return {
                "mean": float(s["mean"]),
                "std": 0.0 if spectral else float(s["std"]),
                "ci95": [float(s["mean"]), float(s["mean"])] if spectral else [float(s["ci95_lo"]), float(s["ci95_hi"])],
                "n": None if spectral else int(s["n"]),
            }

        results = []
        for j, v in enumerate(self.speeds_kmh):
            channels = {c: {f: block(self.comfort[c][f][point, j]) for f in COMFORT_FIGURES if not np.all(np.isnan(self.comfort[c][f][point, j]))} for c in self.channels}
            holding = {w: {"dlc": block(self.holding[w]["dlc"][point, j]), "contact_loss_share": block(self.holding[w]["contact_loss_share"][point, j])} for w in ("front", "rear")}
            results.append({"speed_kmh": float(v), "channels": channels, "road_holding": holding})
        return {"method": self.method, "seed": self.seed, "settings": self.settings, "results": results}


def _progress_callback(
    progress: bool | Callable[[int, int], None] | None, total: int, *, unit: str = "run", desc: str = "escooter"
) -> tuple[Callable[[int, int], None] | None, Any]:
    """A callable for the engine; a tqdm bar when asked (or on a terminal by default)."""
    if callable(progress):
        return progress, None
    if progress is None:
        progress = sys.stderr.isatty()
    if not progress:
        return None, None
    try:
        from tqdm import tqdm
    except ImportError:
        return None, None
    bar = tqdm(total=total, unit=unit, desc=desc, leave=False)

    def cb(done: int, _total: int) -> None:
        bar.update(done - bar.n)

    return cb, bar


def _check_speeds(speeds_kmh: Sequence[float]) -> tuple[float, ...]:
    out = tuple(float(v) for v in speeds_kmh)
    if not out:
        raise ParameterError("invalid parameter `speeds_kmh`: at least one speed is needed", "speeds_kmh", "[]", "one or more speeds > 0")
    for v in out:
        if not (math.isfinite(v) and v > 0):
            raise ParameterError(f"invalid parameter `speeds_kmh`: {v} must be finite and > 0", "speeds_kmh", repr(v), "> 0")
    return out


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
    method : {"mc", "spectral"}
        ``mc``: realisations; ``spectral``: the linearised model's expected a_w from the
        road's line spectrum (milliseconds; exact in expectation for linear, bilateral models).
    n_threads : int, optional
        Threads (default all cores). Results do not depend on it.
    settle_s : float
        Leave the first seconds of each run out of the figures (the start from static
        equilibrium is not the stationary response); 0 keeps the whole record.
    road_holding : bool
        Compute the road-holding figures (tire-force statistics). ``False`` leaves
        them NaN and saves a linear bilateral run its force sequences (about half
        its time); comfort figures are the same bits either way.
    progress : bool or callable, optional
        A tqdm bar (default when stderr is a terminal), or ``f(done, total)``.
    """
    models = [model] if isinstance(model, ScooterModel) else list(model)
    if not models or not all(isinstance(m, ScooterModel) for m in models):
        raise ParameterError("invalid parameter `model`: one or more ScooterModel", "model", type(model).__name__, "ScooterModel")
    speeds = _check_speeds(speeds_kmh)
    spec_json = getattr(road, "spec_json", None)
    if not callable(spec_json):
        raise ParameterError(f"invalid parameter `road`: {type(road).__name__} is not an Iso8608Road", "road", type(road).__name__, "Iso8608Road")
    seed = int(getattr(road, "seed", 0) if seed is None else seed)
    if isinstance(n_realisations, bool) or not isinstance(n_realisations, (int, np.integer)) or n_realisations < 1:
        raise ParameterError(f"invalid parameter `n_realisations` = {n_realisations!r}: must be an integer >= 1", "n_realisations", repr(n_realisations), ">= 1")
    chans = tuple(channels)
    settings = {"road": json.loads(road.spec_json()), "length_m": float(length_m), "dt_s": float(dt_s), "weighting": weighting, "settle_s": float(settle_s), "road_holding": bool(road_holding)}
    if method == "spectral":
        return _spectral(models, road, speeds, chans, weighting, seed, settings)
    if method != "mc":
        raise ParameterError(f"invalid parameter `method` = {method!r}: must be 'mc' or 'spectral'", "method", repr(method), "mc | spectral")
    total = len(models) * len(speeds) * int(n_realisations)
    cb, bar = _progress_callback(progress, total)
    try:
        out = _core.monte_carlo(
            [m.to_json() for m in models],
            road.spec_json(),
            seed=seed,
            speeds_m_per_s=[v / 3.6 for v in speeds],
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
        )
    finally:
        if bar is not None:
            bar.close()
    shape = tuple(out["shape"])
    comfort_arr = np.asarray(out["comfort"]).reshape(*shape, len(chans), len(COMFORT_FIGURES))
    holding_arr = np.asarray(out["holding"]).reshape(*shape, 2, len(HOLDING_FIGURES))
    comfort = {c: {f: comfort_arr[..., i, j] for j, f in enumerate(COMFORT_FIGURES)} for i, c in enumerate(chans)}
    holding = {w: {f: holding_arr[..., i, j] for j, f in enumerate(HOLDING_FIGURES)} for i, w in enumerate(("front", "rear"))}
    return MonteCarloResult("mc", seed, speeds, len(models), int(n_realisations), chans, comfort, holding, np.asarray(out["linear_path"]).reshape(shape), list(out["errors"]), settings)


def spectral_a_w(model: ScooterModel, road: Any, speed_kmh: float, *, weighting: str = "Wk", channels: Sequence[str] = SENSOR_CHANNELS) -> dict[str, float]:
    """Expected a_w per channel of the model linearised about equilibrium:
    ``E[a_w²] = Σ_i (A_i²/2) |W(f_i)|² |H(f_i)|²`` over the road's sine lines
    (f_i = Ω_i v / 2π), exact in expectation over the random phases for the
    steady-state response of a linear model (H includes the wheelbase delay)."""
    omega, amp = road.lines()
    v = float(speed_kmh) / 3.6
    f = np.asarray(omega) * v / (2 * np.pi)
    w = np.asarray(_core.weighting_magnitude(np.ascontiguousarray(f), weighting))
    H = model.frequency_response(speed_kmh, f)
    return {c: float(np.sqrt(np.sum(0.5 * np.asarray(amp) ** 2 * w**2 * np.abs(H[c]) ** 2))) for c in channels}


def _spectral(models: list[ScooterModel], road: Any, speeds: tuple[float, ...], chans: tuple[str, ...], weighting: str, seed: int, settings: dict[str, Any]) -> MonteCarloResult:
    nan = np.full((len(models), len(speeds), 1), np.nan)
    comfort: dict[str, dict[str, np.ndarray]] = {c: {f: nan.copy() for f in COMFORT_FIGURES} for c in chans}
    for p, m in enumerate(models):
        for j, v in enumerate(speeds):
            for c, a in spectral_a_w(m, road, v, weighting=weighting, channels=chans).items():
                comfort[c]["a_w_ms2"][p, j, 0] = a
    holding = {w: {f: nan.copy() for f in HOLDING_FIGURES} for w in ("front", "rear")}
    return MonteCarloResult("spectral", seed, speeds, len(models), 1, chans, comfort, holding, np.ones(nan.shape, bool), [None], settings)
