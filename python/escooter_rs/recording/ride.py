"""A whole ride: a_w window by window along a long recording, in time or in distance.

The record is weighted once, as a whole (the filter runs through window boundaries, so
no window restarts from rest); window i's a_w is the RMS of the weighted signal over it:

```text
a_w,i = [ (1/N_i) Σ_{t_k in window i} a_w(t_k)² ]^½
```

Windows are consecutive, of ``window_s`` seconds or ``window_m`` metres (distance
x(t) = ∫ v dt from a constant speed or a speed column, trapezoidal). A last window
shorter than half the others is merged into the one before. Each gets seed 001's
Table 12 colour, so a plot shows where on the ride comfort was lost.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from ..errors import ParameterError
from ..iso2631 import comfort_colour

__all__ = ["RideWindow", "ride_windows", "write_ride_csv", "plot_ride"]


@dataclass(frozen=True)
class RideWindow:
    start_s: float
    end_s: float
    start_m: float | None
    end_m: float | None
    a_w_ms2: float
    colour: str | None


def ride_windows(
    weighted: npt.ArrayLike,
    fs_hz: float,
    *,
    window_s: float | None = None,
    window_m: float | None = None,
    speed_mps: float | npt.ArrayLike | None = None,
    colours: bool = True,
) -> list[RideWindow]:
    """Windows of ``window_s`` s or ``window_m`` m along a weighted record (see the module doc)."""
    y = np.asarray(weighted, dtype=float)
    n = y.size
    t = np.arange(n) / fs_hz
    x: npt.NDArray[np.float64] | None = None
    if speed_mps is not None:
        v = np.broadcast_to(np.asarray(speed_mps, dtype=float), (n,))
        if not np.all(np.isfinite(v)) or np.any(v < 0):
            raise ParameterError(
                "invalid parameter `speed`: must be finite and >= 0", "speed_kmh", "a negative or NaN speed", ">= 0"
            )
        x = np.concatenate([[0.0], np.cumsum(0.5 * (v[1:] + v[:-1]) / fs_hz)])
    if (window_s is None) == (window_m is None):
        raise ParameterError(
            "give exactly one of window_s or window_m", "window_s", repr(window_s), "one of --window-s / --window-m"
        )
    if window_m is not None:
        if x is None:
            raise ParameterError(
                "windows in metres need the speed (--speed-kmh or --speed-column)", "speed_kmh", "None", "a speed"
            )
        if not window_m > 0:
            raise ParameterError(
                f"invalid parameter `window_m` = {window_m}: must be > 0", "window_m", repr(window_m), "> 0"
            )
        key = x
        width = float(window_m)
    else:
        assert window_s is not None
        if not window_s > 0:
            raise ParameterError(
                f"invalid parameter `window_s` = {window_s}: must be > 0", "window_s", repr(window_s), "> 0"
            )
        key = t
        width = float(window_s)
    edges = list(np.arange(0.0, key[-1] + width * 1e-9, width))
    if len(edges) < 2 or edges[-1] < key[-1]:
        edges.append(float(key[-1]) + 1e-12)
    if len(edges) > 2 and edges[-1] - edges[-2] < 0.5 * width:
        del edges[-2]
    out = []
    for lo, hi in zip(edges[:-1], edges[1:]):
        last = hi >= edges[-1]
        sel = (key >= lo) & ((key <= hi) if last else (key < hi))
        if not np.any(sel):
            continue
        idx = np.flatnonzero(sel)
        a = float(np.sqrt(np.mean(y[idx] ** 2)))
        out.append(
            RideWindow(
                float(t[idx[0]]),
                float(t[idx[-1]] + 1 / fs_hz),
                None if x is None else float(x[idx[0]]),
                None if x is None else float(x[idx[-1]]),
                a,
                comfort_colour(a) if colours else None,
            )
        )
    return out


def write_ride_csv(path: Any, windows: Sequence[RideWindow]) -> None:
    """The windows as CSV: start_s,end_s,start_m,end_m,a_w_ms2,colour."""
    rows = ["start_s,end_s,start_m,end_m,a_w_ms2,colour"]
    for w in windows:
        m0 = "" if w.start_m is None else f"{w.start_m:.3f}"
        m1 = "" if w.end_m is None else f"{w.end_m:.3f}"
        rows.append(f"{w.start_s:.3f},{w.end_s:.3f},{m0},{m1},{w.a_w_ms2:.4f},{w.colour or ''}")
    with open(path, "w") as fh:
        fh.write("\n".join(rows) + "\n")


_COLOURS = {"green": "#2e7d32", "orange": "#ef6c00", "red": "#c62828", None: "#607d8b"}


def plot_ride(
    path: Any,
    windows: Sequence[RideWindow],
    *,
    running_rms: npt.ArrayLike | None = None,
    fs_hz: float | None = None,
    title: str = "",
    note: str = "",
) -> None:
    """Bars of a_w per window, coloured by seed 001 Table 12 (over distance if known, else time)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    by_m = all(w.start_m is not None for w in windows)
    fig, ax = plt.subplots(figsize=(10, 4))
    for w in windows:
        lo, hi = (w.start_m, w.end_m) if by_m else (w.start_s, w.end_s)
        ax.bar(
            lo,
            w.a_w_ms2,
            width=(hi - lo),
            align="edge",
            color=_COLOURS.get(w.colour, "#607d8b"),
            edgecolor="white",
            linewidth=0.5,
        )
    if running_rms is not None and fs_hz and not by_m:
        r = np.asarray(running_rms)
        ax.plot(np.arange(r.size) / fs_hz, r, color="k", lw=0.7, label="running RMS (1 s)")
        ax.legend(loc="upper right")
    for level, label in ((0.63, "0.63 (green/orange)"), (1.6, "1.6 (orange/red)")):
        ax.axhline(level, color="0.3", ls=":", lw=0.8)
        ax.text(ax.get_xlim()[0], level, " " + label, va="bottom", fontsize=7, color="0.3")
    ax.set_xlabel("distance (m)" if by_m else "time (s)")
    ax.set_ylabel("a_w per window (m/s²)")
    ax.set_title(title + (f"\n{note}" if note else ""), fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
