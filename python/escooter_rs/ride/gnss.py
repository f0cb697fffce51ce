"""A ride's GNSS fixes: time on the ride's shared clock, position and speed.

The logger's export (``TimestampGNSS [ns]; UTC time [ms]; Lat [deg]; Lon [deg]; Height [m];
Speed [m/s]; Heading [deg]; ...``, ``;``-separated, a trailing ``;``) is read by the names of
its columns: the time column is the first whose name starts with ``Timestamp`` or ``time``
(its unit in brackets, ``[ns]``, ``[us]``, ``[ms]`` or ``[s]``; nanoseconds without one, as the
logger writes), and latitude, longitude and speed are found by name. A fix without a position
(empty, not a number, outside ±90°/±180°, or exactly 0, 0) is dropped, and the reader says
how many were; a file with no fix left is refused, naming the file.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import numpy.typing as npt

from ..errors import RecordingFormatError

__all__ = ["GnssTrack", "read_gnss"]

_UNIT_S = {"ns": 1e-9, "us": 1e-6, "µs": 1e-6, "ms": 1e-3, "s": 1.0}
_F64 = npt.NDArray[np.float64]


@dataclass(frozen=True)
class GnssTrack:
    """GNSS fixes of a ride, in time order.

    ``t_s`` is on the ride's shared clock (the accelerometer file's), s; ``speed_mps`` the
    receiver's speed (NaN where the file has no speed column), m/s.
    """

    path: Path
    t_s: _F64
    lat_deg: _F64
    lon_deg: _F64
    speed_mps: _F64
    has_speed: bool
    n_dropped: int
    notes: tuple[str, ...]


def _unit_of(name: str) -> str | None:
    m = re.search(r"\[([^\]]+)\]", name)
    return m.group(1).strip() if m else None


def _find(names: list[str], patterns: tuple[str, ...]) -> int | None:
    for pattern in patterns:
        for i, n in enumerate(names):
            if re.match(pattern, n.strip(), re.I):
                return i
    return None


def _header_row(path: Path, lines: list[str]) -> int:
    """The index of the header line: the first of the first 20 naming Lat and Lon columns."""
    header_row = next(
        (i for i, line in enumerate(lines[:20]) if re.search(r"\blat", line, re.I) and re.search(r"\blon", line, re.I)),
        None,
    )
    if header_row is None:
        what = (
            "is empty"
            if not any(line.strip() for line in lines)
            else "has no header with Lat and Lon columns in its first 20 lines"
        )
        raise RecordingFormatError(
            f"GNSS file {path} {what}: a ride needs its GNSS fixes (TimestampGNSS [ns]; ...; Lat [deg]; Lon [deg]; "
            "...)",
            str(path),
        )
    return header_row


def _fixes(
    lines: list[str], sep: str, i_t: int, i_lat: int, i_lon: int, i_v: int | None
) -> tuple[list[tuple[float, float, float, float]], int]:
    """(time, latitude, longitude, speed) of each non-empty line with a readable time, and how many had none."""
    rows = []
    bad_time = 0
    for line in lines:
        cells = line.rstrip().rstrip(sep).split(sep)
        if not line.strip():
            continue
        t = _number(cells, i_t)
        if not np.isfinite(t):
            bad_time += 1
            continue
        rows.append(
            (t, _number(cells, i_lat), _number(cells, i_lon), _number(cells, i_v) if i_v is not None else np.nan)
        )
    return rows, bad_time


def read_gnss(path: str | Path) -> GnssTrack:
    """The fixes of a GNSS export (see the module doc)."""
    path = Path(path)
    try:
        lines = path.read_text(errors="replace").splitlines()
    except OSError as e:
        raise RecordingFormatError(f"cannot read the GNSS file {path}: {e.strerror or e}", str(path)) from None
    header_row = _header_row(path, lines)
    header = lines[header_row]
    sep = ";" if ";" in header else ("\t" if "\t" in header else ",")
    names = [n.strip() for n in header.rstrip().rstrip(sep).split(sep)]
    i_t = _find(names, (r"timestamp", r"time\b(?!.*utc)", r"t\b"))
    i_lat = _find(names, (r"lat(itude)?\b",))
    i_lon = _find(names, (r"lon(gitude)?\b", r"lng\b"))
    i_v = _find(names, (r"speed\b",))
    if i_lat is None or i_lon is None:
        raise RecordingFormatError(
            f"GNSS file {path}: no latitude and longitude columns (Lat..., Lon...) in its header", str(path), "Lat/Lon"
        )
    if i_t is None:
        raise RecordingFormatError(
            f"GNSS file {path}: no time column (a column named Timestamp... or time...)", str(path), "time"
        )
    unit = _unit_of(names[i_t]) or "ns"
    if unit not in _UNIT_S:
        raise RecordingFormatError(
            f"GNSS file {path}: time column {names[i_t]!r} has unit {unit!r}; expected ns, us, ms or s",
            str(path),
            names[i_t],
        )
    speed_unit = _unit_of(names[i_v]) if i_v is not None else None
    speed_scale = {None: 1.0, "m/s": 1.0, "km/h": 1 / 3.6, "kmh": 1 / 3.6}.get(speed_unit)
    if speed_scale is None:
        raise RecordingFormatError(
            f"GNSS file {path}: speed column {names[i_v]!r} has unit {speed_unit!r}; expected m/s or km/h",
            str(path),
            names[i_v],
        )  # type: ignore[index]
    rows, bad_time = _fixes(lines[header_row + 1 :], sep, i_t, i_lat, i_lon, i_v)
    if not rows:
        raise RecordingFormatError(
            f"GNSS file {path} has a header and no fixes: a ride needs its GNSS fixes", str(path)
        )
    a = np.asarray(rows, dtype=float)
    t_s = a[:, 0] * _UNIT_S[unit]
    lat, lon, v = a[:, 1], a[:, 2], a[:, 3] * speed_scale
    ok = np.isfinite(lat) & np.isfinite(lon) & (np.abs(lat) <= 90) & (np.abs(lon) <= 180) & ~((lat == 0) & (lon == 0))
    order = np.argsort(t_s[ok], kind="stable")
    t_s, lat, lon, v = (x[ok][order] for x in (t_s, lat, lon, v))
    keep = np.concatenate([[True], np.diff(t_s) > 0]) if t_s.size else np.zeros(0, bool)
    n_repeat = int(np.sum(~keep))
    t_s, lat, lon, v = (x[keep] for x in (t_s, lat, lon, v))
    notes = []
    n_dropped = int(np.sum(~ok)) + bad_time + n_repeat
    if np.sum(~ok):
        notes.append(
            f"{int(np.sum(~ok))} of {len(rows)} GNSS fixes have no position (empty, not a number or 0, 0) and were "
            "dropped"
        )
    if bad_time:
        notes.append(f"{bad_time} GNSS rows without a readable time were dropped")
    if n_repeat:
        notes.append(f"{n_repeat} GNSS fixes repeating an earlier time were dropped")
    if t_s.size < 2:
        raise RecordingFormatError(
            f"GNSS file {path} has {t_s.size} fix{'es' if t_s.size != 1 else ''} with a position: a ride's track "
            "needs at least two",
            str(path),
        )
    has_speed = i_v is not None and bool(np.any(np.isfinite(v)))
    if has_speed and not np.all(np.isfinite(v)):
        notes.append(f"{int(np.sum(~np.isfinite(v)))} fixes have no speed: interpolated from their neighbours")
        good = np.isfinite(v)
        v = np.interp(t_s, t_s[good], v[good])
    return GnssTrack(
        path, t_s, lat, lon, v if has_speed else np.full_like(t_s, np.nan), has_speed, n_dropped, tuple(notes)
    )


def _number(cells: list[str], i: int) -> float:
    try:
        return float(cells[i])
    except (IndexError, ValueError):
        return float("nan")
