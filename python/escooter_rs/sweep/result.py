"""The result of a Monte-Carlo study: per-run figures, their summaries, tables and documents."""

from __future__ import annotations

import json
from dataclasses import dataclass
from typing import Any

import numpy as np

from .. import _core
from .._extras import require
from ..errors import ParameterError
from .stats import summarise

__all__ = [
    "MonteCarloResult",
    "FIGURES",
    "COMFORT_FIGURES",
    "HOLDING_FIGURES",
    "SPECTRAL_FIGURES",
    "WHEELS",
    "FIGURE_UNITS",
    "OVER_SPEEDS",
    "EXPECTATION_METHODS",
    "NO_CI_NOTE",
]

#: The core's figure table, one row per Monte-Carlo figure in the order the core reports them:
#: ``name``, ``unit``, ``source`` ("channel": per sensor channel, "wheel": per wheel),
#: ``over_speeds`` (how a ride over several speeds combines it, see
#: :func:`escooter_rs.sensitivity.outputs.combine_over_speeds`) and ``spectral`` (whether the
#: spectral / linearised path gives it). Every list of figures below is read from it.
FIGURES: tuple[dict[str, Any], ...] = tuple(dict(row) for row in _core.FIGURES)
COMFORT_FIGURES: tuple[str, ...] = tuple(f["name"] for f in FIGURES if f["source"] == "channel")
HOLDING_FIGURES: tuple[str, ...] = tuple(f["name"] for f in FIGURES if f["source"] == "wheel")
SPECTRAL_FIGURES: tuple[str, ...] = tuple(f["name"] for f in FIGURES if f["spectral"])
FIGURE_UNITS: dict[str, str] = {f["name"]: f["unit"] for f in FIGURES}
OVER_SPEEDS: dict[str, str] = {f["name"]: f["over_speeds"] for f in FIGURES}
WHEELS: tuple[str, ...] = tuple(_core.WHEELS)


#: Methods whose figures are expectations (no realisations, no sampling error).
EXPECTATION_METHODS = ("spectral", "linearised")
NO_CI_NOTE = (
    "a spectral expectation over the random phases: no realisations, so no sampling error and no confidence interval"
)


@dataclass(frozen=True)
class MonteCarloResult:
    """Per-run figures of a study and their summaries.

    ``comfort[channel][figure]`` and ``holding[wheel][figure]`` are arrays of shape
    (points, speeds, realisations); ``dataset()`` labels them as an ``xarray.Dataset``,
    ``to_pandas()`` as a table, ``summary()`` summarises one figure per speed.
    For ``method`` "spectral" or "linearised" the figures are expectations (one value per
    point and speed, no CI) and ``liftoff_probability[wheel]`` (points × speeds) is the
    Gaussian probability that the tyre force falls below zero.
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
    liftoff_probability: dict[str, np.ndarray] | None = None

    @property
    def is_expectation(self) -> bool:
        """The figures are expectations of the linearised model (no sampling error)."""
        return self.method in EXPECTATION_METHODS

    def __repr__(self) -> str:
        speeds = ", ".join(f"{v:g}" for v in self.speeds_kmh)
        runs = "expectation" if self.is_expectation else f"{self.n_realisations} realisations"
        failed = sum(e is not None for e in self.errors)
        return (
            f"MonteCarloResult(method={self.method!r}, {self.n_points} point(s) × speeds [{speeds}] km/h × {runs}, "
            f"channels {', '.join(self.channels)}, seed {self.seed}{f', {failed} failed run(s)' if failed else ''})"
        )

    def _values(self, channel: str, figure: str) -> np.ndarray:
        if figure in COMFORT_FIGURES:
            if channel not in self.comfort:
                raise ParameterError(
                    f"invalid parameter `channel` = {channel!r}: must be one of {', '.join(self.channels)}",
                    "channel",
                    repr(channel),
                    " | ".join(self.channels),
                )
            return self.comfort[channel][figure]
        if figure in HOLDING_FIGURES:
            if channel not in self.holding:
                raise ParameterError(
                    f"invalid parameter `channel` = {channel!r}: a road-holding figure needs a wheel "
                    f"({', '.join(WHEELS)})",
                    "channel",
                    repr(channel),
                    " | ".join(WHEELS),
                )
            return self.holding[channel][figure]
        known = (*COMFORT_FIGURES, *HOLDING_FIGURES)
        raise ParameterError(
            f"invalid parameter `figure` = {figure!r}: must be one of {', '.join(known)}",
            "figure",
            repr(figure),
            " | ".join(known),
        )

    def summary(self, channel: str = "deck_az", figure: str = "a_w_ms2", point: int = 0) -> Any:
        """Mean, std, 95 % CI of the mean and n over the realisations, per speed, as a
        ``pandas.DataFrame`` indexed by ``speed_kmh`` (``channel`` is a wheel for road-holding figures).
        For an expectation (spectral path) ``mean`` is the expected value and std, CI and n are
        NaN: it has no sampling error (``df.attrs["note"]`` says so)."""
        import pandas as pd

        s = summarise(self._values(channel, figure)[point], axis=-1)
        df = pd.DataFrame(
            {k: np.asarray(s[k], dtype=float) for k in ("mean", "std", "ci95_lo", "ci95_hi", "n")},
            index=pd.Index(list(self.speeds_kmh), name="speed_kmh"),
        )
        df.attrs.update({"channel": channel, "figure": figure, "unit": FIGURE_UNITS[figure], "method": self.method})
        if self.is_expectation:
            df[["std", "ci95_lo", "ci95_hi", "n"]] = np.nan
            df.attrs["note"] = NO_CI_NOTE
        return df

    def to_pandas(self) -> Any:
        """Every run's figures as a ``pandas.DataFrame``, one row per (point, speed_kmh, realisation),
        columns ``<channel>_<figure>`` and ``<wheel>_<figure>`` (units in the names), ``error``."""
        import pandas as pd

        index = pd.MultiIndex.from_product(
            [range(self.n_points), list(self.speeds_kmh), range(self.n_realisations)],
            names=["point", "speed_kmh", "realisation"],
        )
        cols: dict[str, np.ndarray] = {}
        for c in self.channels:
            for f in COMFORT_FIGURES:
                cols[f"{c}_{f}"] = self.comfort[c][f].reshape(-1)
        for w in WHEELS:
            for f in HOLDING_FIGURES:
                cols[f"{w}_{f}"] = self.holding[w][f].reshape(-1)
        df = pd.DataFrame(cols, index=index)
        df["error"] = self.errors if len(self.errors) == len(df) else [None] * len(df)
        df.attrs.update({"method": self.method, "seed": self.seed})
        return df

    def dataset(self) -> Any:
        """The per-run figures as an ``xarray.Dataset`` (dims point, speed_kmh, realisation; units as attributes),
        with ``<figure>_mean``, ``_std``, ``_ci95_lo``, ``_ci95_hi`` over realisations."""
        xr = require("xarray", "MonteCarloResult.dataset()")

        dims = ("channel", "point", "speed_kmh", "realisation")
        data: dict[str, Any] = {}
        for fig in COMFORT_FIGURES:
            arr = np.stack([self.comfort[c][fig] for c in self.channels])
            data[fig] = (dims, arr, {"units": FIGURE_UNITS[fig]})
            s = summarise(arr, axis=-1)
            for k in ("mean", "std", "ci95_lo", "ci95_hi"):
                data[f"{fig}_{k}"] = (dims[:-1], s[k], {"units": FIGURE_UNITS[fig]})
        wdims = ("wheel", "point", "speed_kmh", "realisation")
        for fig in HOLDING_FIGURES:
            arr = np.stack([self.holding[w][fig] for w in WHEELS])
            data[fig] = (wdims, arr, {"units": FIGURE_UNITS[fig]})
            s = summarise(arr, axis=-1)
            for k in ("mean", "std", "ci95_lo", "ci95_hi"):
                data[f"{fig}_{k}"] = (wdims[:-1], s[k], {"units": FIGURE_UNITS[fig]})
        if self.liftoff_probability is not None:
            data["liftoff_probability"] = (
                wdims[:-1],
                np.stack([self.liftoff_probability[w] for w in WHEELS]),
                {"units": "1"},
            )
        coords = {
            "channel": list(self.channels),
            "wheel": list(WHEELS),
            "point": np.arange(self.n_points),
            "speed_kmh": ("speed_kmh", list(self.speeds_kmh), {"units": "km/h"}),
            "realisation": (
                "realisation",
                np.arange(self.n_realisations),
                {"units": "1", "long_name": "realisation index (road phases)"},
            ),
        }
        attrs = {
            "method": self.method,
            "seed": self.seed,
            **{k: json.dumps(v) if isinstance(v, (dict, list)) else v for k, v in self.settings.items()},
        }
        return xr.Dataset(data, coords=coords, attrs=attrs)

    def to_json(self, point: int = 0) -> dict[str, Any]:
        """The ``escooter montecarlo --json`` document for one design point.

        Monte Carlo: mean, std, 95 % CI of the mean and n per figure. Spectral path: the
        expected value, ``"ci95": null`` and a note that it has no sampling error, plus each
        wheel's probability of leaving the road.
        """

        def block(x: np.ndarray) -> dict[str, Any]:
            s = summarise(x)
            if self.is_expectation:
                return {"expected": _num(s["mean"]), "std": None, "ci95": None, "n": None}
            return {
                "mean": _num(s["mean"]),
                "std": _num(s["std"]),
                "ci95": [_num(s["ci95_lo"]), _num(s["ci95_hi"])],
                "n": int(s["n"]),
            }

        results = []
        for j, v in enumerate(self.speeds_kmh):
            channels = {
                c: {
                    f: block(self.comfort[c][f][point, j])
                    for f in COMFORT_FIGURES
                    if not np.all(np.isnan(self.comfort[c][f][point, j]))
                }
                for c in self.channels
            }
            holding: dict[str, Any] = {}
            for w in WHEELS:
                holding[w] = {
                    f: block(self.holding[w][f][point, j])
                    for f in ("dlc", "contact_loss_share")
                    if not np.all(np.isnan(self.holding[w][f][point, j]))
                }
                if self.liftoff_probability is not None:
                    holding[w]["liftoff_probability_gaussian"] = _num(self.liftoff_probability[w][point, j])
            results.append({"speed_kmh": float(v), "channels": channels, "road_holding": holding})
        doc: dict[str, Any] = {"method": self.method, "seed": self.seed, "settings": self.settings, "results": results}
        if self.is_expectation:
            doc["note"] = NO_CI_NOTE
        return doc


def _num(x: Any) -> float | None:
    v = float(x)
    return v if np.isfinite(v) else None
