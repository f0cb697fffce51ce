"""Time columns: units (s, ms, µs, ns, epochs, clock times), uniformity, resampling.

The unit comes from the header (``t_ms``, ``time (ms)``, ``Time [s]``, ``µs``, ``ns``) or,
failing that, from the step: the unit among s, ms, µs, ns that puts the median sample rate
in [5 Hz, 5 kHz) (each unit is a factor 1000 from the next, so exactly one does), and it is
said in the notes. Absolute times (Unix epochs, clock times ``hh:mm:ss:ms``,
``hh:mm:ss.fff``, ISO 8601 date-times) are made relative to the first sample.

A time base must be uniform: irregular steps, duplicates, jitter and gaps are refused,
naming the line, unless the caller asks for resampling (:func:`resample_uniform`).
"""

from __future__ import annotations

import datetime as _dt
import math
import re
from collections.abc import Sequence
from dataclasses import dataclass
from decimal import Decimal, InvalidOperation

import numpy as np
import numpy.typing as npt

from ..errors import ParameterError, RecordingFormatError

__all__ = [
    "TIME_UNITS",
    "check_time_unit",
    "unit_from_header",
    "parse_time_column",
    "numeric_time_base",
    "check_uniform",
    "resample_uniform",
    "TimeBase",
]

#: Seconds per unit.
TIME_UNITS = {"s": 1.0, "ms": 1e-3, "us": 1e-6, "ns": 1e-9}


def check_time_unit(time_unit: str | None) -> None:
    """Refuse a ``time_unit`` that is not one of :data:`TIME_UNITS` (None: infer it from the column)."""
    if time_unit is not None and time_unit not in TIME_UNITS:
        raise ParameterError(
            f"invalid parameter `time_unit` = {time_unit!r}: must be one of s, ms, us, ns",
            "time_unit",
            repr(time_unit),
            "s | ms | us | ns",
        )


_UNIT_ALIASES = {
    "s": "s",
    "sec": "s",
    "secs": "s",
    "seconds": "s",
    "second": "s",
    "ms": "ms",
    "msec": "ms",
    "millis": "ms",
    "milliseconds": "ms",
    "us": "us",
    "µs": "us",
    "μs": "us",
    "usec": "us",
    "micros": "us",
    "microseconds": "us",
    "ns": "ns",
    "nsec": "ns",
    "nanos": "ns",
    "nanoseconds": "ns",
}
#: Sample-rate window used to infer a time unit from the step size, Hz.
FS_WINDOW_HZ = (5.0, 5000.0)
_CLOCK = re.compile(r"^(?:(\d{4}-\d{2}-\d{2})[T ])?(\d{1,2}):(\d{2}):(\d{2})(?:([.,:])(\d+))?(Z|[+-]\d{2}:?\d{2})?$")


def unit_tokens(name: str) -> list[str]:
    """Unit-like tokens of a column name: ``(ms)``, ``[ms]``, ``_ms`` suffix, ``/ms``, ``in ms``."""
    out = [m.strip() for m in re.findall(r"[(\[{]([^)\]}]*)[)\]}]", name)]
    base = re.sub(r"[(\[{][^)\]}]*[)\]}]", " ", name).strip()
    m = re.search(r"[_/ .-]([A-Za-zµμ/^²0-9]+)$", base)
    if m:
        out.append(m.group(1))
    m = re.search(r"\bin\s+(\S+)$", base)
    if m:
        out.append(m.group(1))
    return out


def unit_from_header(name: str) -> str | None:
    """The time unit a column name states, or ``None``."""
    for tok in unit_tokens(name):
        u = _UNIT_ALIASES.get(tok.strip().lower().replace("μ", "µ")) or _UNIT_ALIASES.get(tok.strip())
        if u:
            return u
    return None


@dataclass(frozen=True)
class TimeBase:
    """Times relative to the first sample (s) and what was assumed."""

    t_s: npt.NDArray[np.float64]
    unit: str
    """What the column held: s, ms, us, ns, epoch s/ms/us/ns, clock, ISO 8601."""
    how: str
    """How the unit was found, in words."""
    decimals: int
    """Printed decimals of the time values, in seconds (for the rounding tolerance)."""
    raw_span: float | None = None
    """Last minus first time in the column's own unit (for an exactly representable rate)."""
    per_second: float = 1.0
    """Column units per second (1000 for ms)."""


def _clock_seconds(cell: str) -> tuple[int | None, float, int]:
    """(whole seconds, fraction of a second, printed digits) of a clock or ISO 8601 time; whole is ``None`` if not one.
    Whole seconds stay integers so that epochs keep their sub-millisecond differences exactly."""
    m = _CLOCK.match(cell.strip().strip('"'))
    if not m:
        return None, 0.0, 0
    date, hh, mm, ss, fsep, frac, tz = m.groups()
    whole = int(hh) * 3600 + int(mm) * 60 + int(ss)
    digits = 0
    part = 0.0
    if frac:
        if fsep == ":" and len(frac) <= 3:
            # hh:mm:ss:ms (phone apps): the last field counts milliseconds.
            part, digits = int(frac) / 1000.0, 3
        else:
            part, digits = int(frac) / 10 ** len(frac), len(frac)
    if date:
        try:
            d = _dt.date.fromisoformat(date)
        except ValueError:
            return None, 0.0, 0
        offset = 0
        if tz and tz != "Z":
            sign = 1 if tz[0] == "+" else -1
            t = tz[1:].replace(":", "")
            offset = sign * (int(t[:2]) * 3600 + int(t[2:]) * 60)
        whole += (d - _dt.date(1970, 1, 1)).days * 86400 - offset
    return whole, part, digits


def parse_time_column(
    cells: Sequence[str], lines: Sequence[int], name: str, file: str, *, decimal: str = ".", unit: str | None = None
) -> TimeBase:
    """Seconds from the first sample for one column of time cells; ``lines`` are their 1-based line numbers."""
    if not cells:
        raise RecordingFormatError(f"{file}: time column {name!r} is empty", file, name, None)
    first = cells[0].strip().strip('"')
    if ":" in first:
        whole = np.empty(len(cells), dtype=np.int64)
        part = np.empty(len(cells))
        digits = 0
        for k, c in enumerate(cells):
            w, f, d = _clock_seconds(c)
            if w is None:
                raise RecordingFormatError(
                    f"{file}: line {lines[k]}, time column {name!r}: {c!r} is not a clock time like 12:34:56.789, "
                    "12:34:56:789 or 2024-05-01T12:34:56.789Z",
                    file,
                    name,
                    lines[k],
                )
            whole[k], part[k] = w, f
            digits = max(digits, d)
        kind = "ISO 8601 date-time" if re.match(r"^\d{4}-", first) else "clock time (hh:mm:ss)"
        t = (whole - whole[0]).astype(float) + (part - part[0])
        if kind.startswith("clock"):
            # Past midnight a clock time restarts at 0.
            back = np.flatnonzero(np.diff(t) < -43200.0)
            for b in back:
                t[b + 1 :] += 86400.0
            how = f"{kind}, made relative to the first sample" + (" (midnight roll-over handled)" if back.size else "")
        else:
            how = f"{kind}, made relative to the first sample"
        return TimeBase(t, kind, how, digits)
    # Numbers: exact decimal arithmetic so that epochs in ns keep their resolution.
    dec = np.empty(len(cells), dtype=object)
    digits = 0
    for k, c in enumerate(cells):
        s = c.strip().strip('"')
        if decimal == ",":
            s = s.replace(",", ".")
        try:
            d = Decimal(s)
        except InvalidOperation:
            raise RecordingFormatError(
                f"{file}: line {lines[k]}, time column {name!r}: {c!r} is not a number", file, name, lines[k]
            ) from None
        if not d.is_finite():
            raise RecordingFormatError(
                f"{file}: line {lines[k]}, time column {name!r}: {c!r} is not finite", file, name, lines[k]
            )
        if d and not -30 <= d.adjusted() <= 25:
            # Beyond 1e25 (3e8 years in ns) or under 1e-30: no clock writes it; a damaged cell.
            raise RecordingFormatError(
                f"{file}: line {lines[k]}, time column {name!r}: {c[:40]!r} is no time stamp (out of range)",
                file,
                name,
                lines[k],
            )
        exp = d.as_tuple().exponent
        if isinstance(exp, int) and exp < 0:
            digits = max(digits, -exp)
        dec[k] = d
    d0 = dec[0]
    rel = np.array([float(d - d0) for d in dec])
    return numeric_time_base(rel, float(d0), digits, lines, name, file, unit=unit)


def numeric_time_base(
    rel: npt.NDArray[np.float64],
    first_val: float,
    digits: int,
    lines: Sequence[int],
    name: str,
    file: str,
    *,
    unit: str | None = None,
) -> TimeBase:
    """The time base of a numeric time column given as ``rel`` (each value minus the first, in the
    column's unit), ``first_val`` and the printed ``digits`` after the decimal mark (see the module doc)."""
    stated = unit or unit_from_header(name)
    epoch = ""
    if stated is None:
        # Unix epochs: 1e9 s is 2001; as ms, µs, ns the count is 1e3, 1e6, 1e9 times larger.
        for u, lo in (("ns", 1e18), ("us", 1e15), ("ms", 1e12), ("s", 1e9)):
            if lo <= abs(first_val) < lo * 1000:
                stated, epoch = u, "epoch "
                how = f"absolute Unix time in {u} (from its size, {first_val:.6g}), made relative to the first sample"
                break
    if stated is not None and not epoch:
        how = f"{stated} (from {'--time-unit' if unit else 'the header'})"
    if stated is None:
        steps = np.diff(rel)
        pos = steps[steps > 0]
        if pos.size == 0:
            raise RecordingFormatError(f"{file}: time column {name!r} never increases", file, name, lines[0])
        med = float(np.median(pos))
        for u, scale in TIME_UNITS.items():
            fs = 1.0 / (med * scale)
            if FS_WINDOW_HZ[0] <= fs < FS_WINDOW_HZ[1]:
                stated = u
                how = (
                    f"{u} (no unit in the header; a median step of {med:g} gives {fs:g} Hz in {u}, the only unit "
                    f"putting the rate in {FS_WINDOW_HZ[0]:g} Hz-{FS_WINDOW_HZ[1]:g} kHz; name the unit in the "
                    "header, e.g. 't_ms', or give --time-unit)"
                ).replace(f"{FS_WINDOW_HZ[1]:g} kHz", f"{FS_WINDOW_HZ[1] / 1000:g} kHz")
                break
        if stated is None:
            raise RecordingFormatError(
                f"{file}: time column {name!r}: a median step of {med:g} is no plausible sample rate in s, ms, µs or "
                "ns; give --time-unit or --fs-hz",
                file,
                name,
                lines[0],
            )
    scale = TIME_UNITS[stated]
    # The printed resolution, in decimals of a second: an integer count of ms resolves 1e-3 s.
    offset = {"s": 0, "ms": 3, "us": 6, "ns": 9}[stated]
    per_second = {"s": 1.0, "ms": 1e3, "us": 1e6, "ns": 1e9}[stated]
    return TimeBase(rel * scale, epoch + stated, how, digits + offset, float(rel[-1]), per_second)


def _where(lines: Sequence[int], i: int) -> int:
    return int(lines[i]) if i < len(lines) else int(lines[-1])


def check_uniform(tb: TimeBase, lines: Sequence[int], name: str, file: str) -> float:
    """The sample rate of a uniform time base; refuses duplicates, steps back, gaps and jitter, naming the line."""
    t = tb.t_s
    if t.size < 2:
        raise RecordingFormatError(
            f"{file}: time column {name!r} needs at least two rows to give a sample rate", file, name, None
        )
    dt = np.diff(t)
    fix = "give --resample-hz F to put the samples on a uniform grid, or --fs-hz F to ignore the time column"
    dup = np.flatnonzero(dt == 0)
    back = np.flatnonzero(dt < 0)
    if back.size and (not dup.size or back[0] < dup[0]):
        i = int(back[0]) + 1
        raise RecordingFormatError(
            f"{file}: line {_where(lines, i)}, time column {name!r}: time goes back ({t[i - 1]:.9g} s then "
            f"{t[i]:.9g} s from the first sample); the file may be two recordings joined; split it",
            file,
            name,
            _where(lines, i),
        )
    if dup.size:
        i = int(dup[0]) + 1
        raise RecordingFormatError(
            f"{file}: line {_where(lines, i)}, time column {name!r}: duplicate time stamp ({dup.size} in all); {fix} "
            "(duplicates are averaged)",
            file,
            name,
            _where(lines, i),
        )
    typical = float(np.median(dt))
    # 1 % of the median step plus the rounding of the printed times (one unit of the last
    # digit: both ends of a step may be rounded), never half a step: a dropped sample is caught.
    tol = min(0.01 * typical + 10.0 ** (-tb.decimals) * 1.01, 0.45 * typical)
    off = np.flatnonzero(np.abs(dt - typical) > tol)
    if off.size:
        i = int(off[0]) + 1
        step = dt[i - 1]
        what = (
            f"a gap of {step:.6g} s ({step / typical - 1:.3g} samples missing)"
            if step > 1.5 * typical
            else (
                f"an irregular step of {step:.6g} s ({off.size} of {dt.size} steps off the median {typical:.6g} s by "
                f"more than {tol:.3g} s: jitter)"
            )
        )
        raise RecordingFormatError(
            f"{file}: line {_where(lines, i)}, time column {name!r}: {what}; {fix}", file, name, _where(lines, i)
        )
    if tb.raw_span:
        return (t.size - 1) / tb.raw_span * tb.per_second
    return (t.size - 1) / (t[-1] - t[0])


def resample_uniform(
    t_s: npt.NDArray[np.float64],
    a: npt.NDArray[np.float64],
    fs_hz: float,
    *,
    max_gap_s: float | None,
    lines: Sequence[int],
    name: str,
    file: str,
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64], list[str]]:
    """Samples ``a`` (rows: time) at irregular ``t_s`` put on the grid ``k / fs_hz`` from the first sample.

    Method (docs/recordings.md): samples at duplicate time stamps are averaged; steps back are
    refused; a gap longer than ``max_gap_s`` (default 4 median steps) is refused; the samples
    are then interpolated by a cubic spline (scipy ``make_interp_spline``, k = 3, not-a-knot)
    at the mean input rate and, if ``fs_hz`` is lower, decimated to it by
    ``scipy.signal.resample_poly`` (its Kaiser-window FIR, the anti-aliasing low pass).
    """
    from scipy.interpolate import make_interp_spline
    from scipy.signal import resample_poly

    notes: list[str] = []
    dt = np.diff(t_s)
    back = np.flatnonzero(dt < 0)
    if back.size:
        i = int(back[0]) + 1
        raise RecordingFormatError(
            f"{file}: line {_where(lines, i)}, time column {name!r}: time goes back; resampling cannot order it: "
            "split the file",
            file,
            name,
            _where(lines, i),
        )
    uniq, inverse, counts = np.unique(t_s, return_inverse=True, return_counts=True)
    if uniq.size < t_s.size:
        sums = np.zeros((uniq.size,) + a.shape[1:])
        np.add.at(sums, inverse, a)
        a = sums / counts.reshape((-1,) + (1,) * (a.ndim - 1))
        notes.append(f"{t_s.size - uniq.size} duplicate time stamp(s): their samples averaged")
        t_s = uniq
    if t_s.size < 4:
        raise RecordingFormatError(f"{file}: too few distinct time stamps ({t_s.size}) to resample", file, name, None)
    dt = np.diff(t_s)
    med = float(np.median(dt))
    bound = 4.0 * med if max_gap_s is None else float(max_gap_s)
    gaps = np.flatnonzero(dt > bound)
    if gaps.size:
        i = int(gaps[0]) + 1
        raise RecordingFormatError(
            f"{file}: line {_where(lines, i)}, time column {name!r}: a gap of {dt[i - 1]:.6g} s is longer than the "
            f"{bound:.6g} s that resampling may bridge ({'4 median steps' if max_gap_s is None else '--max-gap-s'}); "
            "split the recording there or raise --max-gap-s",
            file,
            name,
            _where(lines, i),
        )
    fs_in = (t_s.size - 1) / (t_s[-1] - t_s[0])
    spline = make_interp_spline(t_s, a, k=3)
    if fs_hz >= fs_in * (1 - 1e-9):
        n = int(math.floor((t_s[-1] - t_s[0]) * fs_hz + 1e-9)) + 1
        grid = t_s[0] + np.arange(n) / fs_hz
        out = spline(grid)
        notes.append(
            f"resampled to {fs_hz:g} Hz by a cubic spline (scipy make_interp_spline, k=3) through {t_s.size} samples "
            f"(mean rate {fs_in:.6g} Hz, largest step {dt.max():.6g} s)"
        )
    else:
        from fractions import Fraction

        # Spline at an integer multiple of the target rate near the input rate, then decimate by FIR.
        up = max(1, int(math.ceil(fs_in / fs_hz)))
        fine = fs_hz * up
        n = int(math.floor((t_s[-1] - t_s[0]) * fine + 1e-9)) + 1
        grid = t_s[0] + np.arange(n) / fine
        frac = Fraction(1, up)
        out = resample_poly(spline(grid), frac.numerator, frac.denominator, axis=0)
        grid = t_s[0] + np.arange(out.shape[0]) / fs_hz
        notes.append(
            f"resampled to {fs_hz:g} Hz: cubic spline at {fine:g} Hz through {t_s.size} samples (mean rate "
            f"{fs_in:.6g} Hz), then decimated by {up} with scipy resample_poly (anti-aliasing FIR)"
        )
    return grid - grid[0], np.asarray(out, dtype=float), notes
