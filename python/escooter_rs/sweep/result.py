"""The result of a Monte-Carlo study: per-run figures, their summaries, tables and documents."""

from __future__ import annotations

import json
from dataclasses import dataclass
from typing import Any

import numpy as np

from .. import _core
from .stats import summarise

__all__ = ["MonteCarloResult", "COMFORT_FIGURES", "HOLDING_FIGURES", "WHEELS", "FIGURE_UNITS"]

#: Figures per channel and per wheel, and the wheels, as the core reports them.
COMFORT_FIGURES: tuple[str, ...] = tuple(_core.COMFORT_FIGURES)
HOLDING_FIGURES: tuple[str, ...] = tuple(_core.HOLDING_FIGURES)
WHEELS: tuple[str, ...] = tuple(_core.WHEELS)
FIGURE_UNITS = {"a_w_ms2": "m/s²", "mtvv_ms2": "m/s²", "vdv_ms175": "m/s^1.75", "crest_factor": "1", "dlc": "1", "contact_loss_share": "1", "min_force_n": "N"}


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
        coords = {
            "channel": list(self.channels),
            "wheel": list(WHEELS),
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
            holding = {w: {"dlc": block(self.holding[w]["dlc"][point, j]), "contact_loss_share": block(self.holding[w]["contact_loss_share"][point, j])} for w in WHEELS}
            results.append({"speed_kmh": float(v), "channels": channels, "road_holding": holding})
        return {"method": self.method, "seed": self.seed, "settings": self.settings, "results": results}
