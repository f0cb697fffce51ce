"""Three-axis recordings (phone loggers, IMUs): the axes, the clock, a uniform time base.

:func:`read_triaxial` reads a delimited text file with a time column and three
acceleration axes, with no options for the layouts phone loggers write (see
docs/recordings.md, "Three-axis recordings"):

* the time column by name and unit (:func:`~.read.find_time_column`): ``time``,
  ``timestamp``, ``t``, ``TimestampAcc [ns]``, ``[us]``, ``[ms]``, ``[s]``, Unix epochs,
  clock times;
* the axes by name: ``x``/``y``/``z`` with an optional ``a``, ``acc``, ``accel``,
  ``acceleration`` or ``accelerometer`` before or after (``AccX [m/s^2]``, ``ax``,
  ``accel_z``, ``x-axis``); units from the header (m/s², g), else from gravity's size;
* a time base that jitters (phones stamp samples as they arrive) is put on a uniform grid
  (:func:`~.timebase.resample_uniform`) at the mean rate of the time column, with a note;
  a jitter larger than ``max_jitter_frac`` or a gap longer than ``max_gap_s`` is refused,
  naming the option that accepts it.

Gravity stays in: :func:`~.gravity.gravity_align` finds the vertical from it.
"""

from __future__ import annotations

import logging
import math
import re
from collections.abc import Sequence
from dataclasses import dataclass, field
from decimal import Decimal, InvalidOperation
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from .. import _validate as check
from ..errors import ParameterError, RecordingFormatError
from . import timebase as tb
from . import units as un
from .fastread import fast_columns, read_head
from .read import Table, _bare, _read_bytes, find_time_column, read_table

__all__ = ["TriaxialRecording", "NoAxesError", "read_triaxial", "find_axes", "DEFAULT_MAX_JITTER_FRAC"]

log = logging.getLogger(__name__)

#: Largest RMS of the time steps' deviation from their median, as a fraction of it, that is
#: resampled without asking (``--max-jitter-frac``).
DEFAULT_MAX_JITTER_FRAC = 0.05
#: Largest |value| read as an acceleration (m/s² or g): 10⁵ is beyond any accelerometer's range.
MAX_ABS_VALUE = 1e5
#: |mean| (m/s² or g) ranges read as gravity: the unit of axes whose header states none.
_GRAVITY_RANGE_MS2 = (6.9, 12.7)
_GRAVITY_RANGE_G = (0.7, 1.3)
_AXIS_NAME = re.compile(
    r"^(?:accelerometer|acceleration|accel|acc|a)?([xyz])(?:axis)?(?:accelerometer|acceleration|accel|acc)?$"
)


class NoAxesError(RecordingFormatError):
    """The file has no x, y and z acceleration columns that can be told by their names."""


@dataclass(frozen=True)
class TriaxialRecording:
    """Three acceleration axes on a uniform time base, gravity included."""

    t_s: npt.NDArray[np.float64]
    """Sample times from the first sample (s), uniform: ``k / rate_hz``."""
    acc_ms2: npt.NDArray[np.float64]
    """Accelerations (m/s²), shape (n, 3), sensor axes x, y, z, gravity included."""
    rate_hz: float
    """The uniform sample rate of ``t_s`` and ``acc_ms2``."""
    source_rate_hz: float
    """The mean rate of the file's time column (the bandwidth recorded is under half of it)."""
    clock_start_s: float | None
    """The first sample's time on the file's own clock (s): boot time, epoch or time of day;
    ``None`` when the rate was given instead of a time column. Another file on that clock (GNSS,
    gyro) is aligned by subtracting it."""
    axis_names: tuple[str, str, str]
    """The columns read as x, y, z."""
    file: str
    time_column: str | None
    resampled: bool
    """Whether the samples were put on a new grid (jitter, duplicates, or ``resample_hz``)."""
    notes: tuple[str, ...] = field(default=())
    """What was assumed or done, in words."""
    warnings: tuple[str, ...] = field(default=())
    """What may make the figures wrong."""


def _axis_letter(name: str) -> str | None:
    key = re.sub(r"[\s_\-.:/]", "", _bare(name))
    m = _AXIS_NAME.match(key)
    return m.group(1) if m else None


def find_axes(table: Table, time_j: int | None) -> list[int] | None:
    """Column indices of the x, y, z acceleration axes found by name, ``None`` if not exactly one of each.

    A column whose header states a unit that is no acceleration (``rad/s``, ``deg``) is not an
    axis. Where several columns could be one axis, those naming acceleration (``acc``) win.
    """
    by_axis: dict[str, list[int]] = {"x": [], "y": [], "z": []}
    for j, name in enumerate(table.header):
        if j == time_j:
            continue
        letter = _axis_letter(name)
        if letter is None:
            continue
        bracketed = re.findall(r"[(\[{]([^)\]}]*)[)\]}]", name)
        if bracketed and un.unit_from_header(name) is None:
            continue
        by_axis[letter].append(j)
    out = []
    for letter in "xyz":
        cands = by_axis[letter]
        if len(cands) > 1:
            cands = [j for j in cands if "acc" in table.header[j].lower()] or cands
        if len(cands) != 1:
            return None
        out.append(cands[0])
    return out


def _clock_start_s(cell: str, unit: str, decimal: str) -> float | None:
    """The first time cell on the file's own clock, in seconds."""
    c = cell.strip().strip('"')
    if ":" in c:
        whole, part, _ = tb._clock_seconds(c)
        return None if whole is None else float(whole) + part
    try:
        d = Decimal(c.replace(",", ".") if decimal == "," else c)
    except InvalidOperation:
        return None
    return float(d) * tb.TIME_UNITS.get(unit.removeprefix("epoch "), 1.0)


def _axis_units(
    table: Table, cols: list[int], values: npt.NDArray[np.float64], units: str | None
) -> tuple[str, list[str], list[str]]:
    """The unit of the three axes: ``units``, else the headers', else from the size of gravity."""
    notes: list[str] = []
    warns: list[str] = []
    names = [table.header[j] for j in cols]
    given = un.parse_units(units)
    stated = {u for n in names if (u := un.unit_from_header(n)) is not None}
    g = float(np.linalg.norm(values.mean(axis=0)))
    if given:
        unit = given
        notes.append(f"axes in {unit} (--units)")
    elif len(stated) == 1:
        unit = stated.pop()
        notes.append(f"axes in {unit} (from the header)")
    elif len(stated) > 1:
        raise RecordingFormatError(
            f"{table.file}: the axes' headers state different units ({', '.join(names)}); give --units",
            table.file,
            names[0],
            table.layout.header_line,
        )
    elif _GRAVITY_RANGE_G[0] <= g <= _GRAVITY_RANGE_G[1]:
        unit = "g"
        notes.append(
            f"axes in g (no unit in the header; the mean vector's length {g:.3g} is gravity in g; --units m/s2 to "
            "override)"
        )
    else:
        unit = "m/s2"
        notes.append("axes taken as m/s² (no unit in the header; --units to set)")
    g_ms2 = g * un.ACCEL_UNITS[unit]
    if not (_GRAVITY_RANGE_MS2[0] <= g_ms2 <= _GRAVITY_RANGE_MS2[1]):
        warns.append(
            f"the mean acceleration vector is {g_ms2:.3g} m/s², not gravity's 9.81: the unit ({unit}) may be wrong "
            "(--units), or the export has gravity removed (then no vertical can be found from it)"
        )
    return unit, notes, warns


def _columns(
    table: Table, axes: Sequence[str | int] | None, time_column: str | int | None, fs_hz: float | None
) -> tuple[int | None, list[int]]:
    """The time column's index (``None`` with ``fs_hz``) and the x, y, z columns' indices.

    The axes are looked for first: a file without them is :class:`NoAxesError`, whatever its time base.
    """
    file = table.file
    time_j: int | None = None
    if time_column is not None:
        time_j = table.column_index(time_column)
    elif fs_hz is None:
        time_j = find_time_column(table)
    if axes is not None:
        if len(axes) != 3:
            raise ParameterError(
                f"invalid parameter `axes`: give three columns (x, y, z), got {len(axes)}",
                "axes",
                repr(axes),
                "x, y, z columns",
            )
        cols = [table.column_index(c) for c in axes]
    else:
        found = find_axes(table, time_j)
        if found is None:
            raise NoAxesError(
                f"{file}: no x, y and z acceleration columns found by name (columns: {', '.join(table.header)}); "
                f"give --axes x=COL,y=COL,z=COL, or --column COL for one channel",
                file,
                None,
                table.layout.header_line,
            )
        cols = found
    if time_j is None and fs_hz is None:
        raise RecordingFormatError(
            f"{file}: no time column found (columns: {', '.join(table.header)}); give --time-column NAME or --fs-hz F",
            file,
            None,
            table.layout.header_line,
        )
    return time_j, cols


def _jitter_rms(dt: npt.NDArray[np.float64]) -> tuple[float, float]:
    """RMS of the steps' deviation from the median step, as a fraction of it, and the median.

    Steps over 1.5 median steps are missing samples (gaps, bounded by ``max_gap_s``), not jitter."""
    med = float(np.median(dt))
    near = dt[dt <= 1.5 * med]
    return float(np.sqrt(np.mean((near / med - 1.0) ** 2))), med


def _checked_options(
    time_unit: str | None, fs_hz: float | None, resample_hz: float | None, max_jitter_frac: float | None
) -> tuple[float | None, float | None]:
    """The time options checked (before any reading): ``fs_hz`` and ``resample_hz`` as floats."""
    tb.check_time_unit(time_unit)
    if fs_hz is not None:
        fs_hz = check.positive("fs_hz", fs_hz)
    if resample_hz is not None:
        resample_hz = check.positive("resample_hz", resample_hz)
    if max_jitter_frac is not None and not max_jitter_frac >= 0:
        raise ParameterError(
            f"invalid parameter `max_jitter_frac` = {max_jitter_frac!r}: must be >= 0",
            "max_jitter_frac",
            repr(max_jitter_frac),
            ">= 0",
        )
    return fs_hz, resample_hz


def _read_columns(
    file: str,
    data: bytes,
    axes: Sequence[str | int] | None,
    time_column: str | int | None,
    fs_hz: float | None,
    time_unit: str | None,
    *,
    sep: str | None,
    decimal: str | None,
    skip_rows: int | None,
) -> tuple[Table, int | None, list[int], npt.NDArray[np.float64], tb.TimeBase | None, Any, str | None]:
    """The table, time column, axis columns, their values, the time base, line numbers, first time cell."""
    # A long regular file is parsed at once (fastread); anything else, or anything the fast
    # path cannot read exactly, cell by cell, whose errors name the line.
    fast = None
    got = read_head(file, data, sep=sep, decimal=decimal, skip_rows=skip_rows)
    if got is not None:
        head, text = got
        time_j, cols = _columns(head, axes, time_column, fs_hz)
        fast = fast_columns(head, text, cols, time_j, time_unit=time_unit)
    if fast is not None:
        table = fast.head
        values = np.column_stack([fast.values[j] for j in cols])
        tbase = fast.time
        lines = fast.lines
        tcells0 = None if time_j is None else head.cells[time_j][0]
    else:
        table = read_table(file, sep=sep, decimal=decimal, skip_rows=skip_rows, data=data)
        time_j, cols = _columns(table, axes, time_column, fs_hz)
        values = np.column_stack([table.numbers_at(j) for j in cols])
        lines = table.lines
        tbase = None
        tcells0 = None
        if time_j is not None:
            tbase = tb.parse_time_column(
                table.cells[time_j], lines, table.header[time_j], file, decimal=table.layout.decimal, unit=time_unit
            )
            tcells0 = table.cells[time_j][0]
    return table, time_j, cols, values, tbase, lines, tcells0


def _check_magnitudes(file: str, table: Table, cols: list[int], values: npt.NDArray[np.float64], lines: Any) -> None:
    """No value beyond what an accelerometer reads (a damaged row): the error names its line and column."""
    big = np.abs(values) > MAX_ABS_VALUE
    if big.any():
        i, k = np.argwhere(big)[0]
        line, name = int(lines[i]), table.header[cols[k]]
        raise RecordingFormatError(
            f"{file}: line {line}, column {name!r}: {values[i, k]:.6g} is no acceleration an accelerometer reads "
            f"(|value| > {MAX_ABS_VALUE:g}); a damaged row?",
            file,
            name,
            line,
        )


def _on_time_column(
    file: str,
    tname: str,
    tbase: tb.TimeBase,
    lines: Any,
    values: npt.NDArray[np.float64],
    notes: list[str],
    resample_hz: float | None,
    max_jitter_frac: float | None,
    max_gap_s: float | None,
) -> tuple[npt.NDArray[np.float64], float, float, bool]:
    """The values on a uniform grid from the time column: (values, rate, source rate, resampled).

    Uniform time stamps are kept; irregular ones (or any with ``resample_hz``) are resampled,
    unless their jitter exceeds ``max_jitter_frac``. Notes on what was done go to ``notes``.
    """
    resampled = False
    t = tbase.t_s
    if t.size < 4:
        raise RecordingFormatError(
            f"{file}: {t.size} samples: too few for a recording (time column {tname!r})", file, tname, None
        )
    dt = np.diff(t)
    if dt.size and np.any(dt < 0):
        tb.check_uniform(tbase, lines, tname, file)  # names the line where time goes back
    span = float(t[-1] - t[0])
    if span <= 0:
        raise RecordingFormatError(f"{file}: time column {tname!r} never increases", file, tname, int(lines[0]))
    source_rate = (t.size - 1) / span
    uniform = True
    try:
        rate = tb.check_uniform(tbase, lines, tname, file)
    except RecordingFormatError:
        uniform = False
    if uniform and resample_hz is None:
        notes.append(f"sample rate {rate:.6g} Hz from the time column (uniform)")
    else:
        pos = dt[dt > 0]
        jit, med = _jitter_rms(pos) if pos.size else (0.0, 0.0)
        bound = 4.0 * med if max_gap_s is None else float(max_gap_s)
        if not uniform and pos.size and max_jitter_frac is not None and np.max(pos) <= bound and jit > max_jitter_frac:
            raise RecordingFormatError(
                f"{file}: time column {tname!r}: the steps jitter by {100 * jit:.3g} % RMS of the median step "
                f"{med:.6g} s, more than the {100 * max_jitter_frac:g} % resampled without asking; give "
                f"--max-jitter-frac {math.ceil(jit * 100) / 100:g} to resample them onto a uniform grid anyway",
                file,
                tname,
                None,
            )
        target = resample_hz if resample_hz is not None else source_rate
        t, values, rs_notes = tb.resample_uniform(
            t, values, target, max_gap_s=max_gap_s, lines=lines, name=tname, file=file
        )
        rate = float(target)
        resampled = True
        if not uniform:
            notes.append(
                f"time stamps irregular (steps jitter by {100 * jit:.3g} % RMS of the median {med:.6g} s, "
                f"largest step {float(np.max(dt)):.6g} s): resampled onto a uniform grid"
                + (
                    ""
                    if resample_hz is not None
                    else f" at their mean rate {source_rate:.6g} Hz (--resample-hz to set)"
                )
            )
        notes += rs_notes
    return values, rate, source_rate, resampled


def read_triaxial(
    path: str | Path,
    *,
    axes: Sequence[str | int] | None = None,
    time_column: str | int | None = None,
    fs_hz: float | None = None,
    time_unit: str | None = None,
    units: str | None = None,
    resample_hz: float | None = None,
    max_jitter_frac: float | None = DEFAULT_MAX_JITTER_FRAC,
    max_gap_s: float | None = None,
    sep: str | None = None,
    decimal: str | None = None,
    skip_rows: int | None = None,
    data: bytes | None = None,
) -> TriaxialRecording:
    """Read a three-axis acceleration recording (``"-"``: standard input); see the module doc.

    ``axes``: the x, y, z columns (default: found by name). ``time_column``: the time column
    (default: found by name, unit or clock cells). ``fs_hz``: the sample rate instead of a
    time column. ``resample_hz``: the rate of the uniform grid (default: the time column's mean
    rate when its steps are irregular, no resampling when they are uniform).
    ``max_jitter_frac``: the largest RMS step deviation (fraction of the median step) resampled
    (``None``: no limit). ``max_gap_s``: the longest step bridged (default 4 median steps).
    """
    if data is None:
        data, file = _read_bytes(path)
    else:
        file = str(path)
    fs_hz, resample_hz = _checked_options(time_unit, fs_hz, resample_hz, max_jitter_frac)
    table, time_j, cols, values, tbase, lines, tcells0 = _read_columns(
        file, data, axes, time_column, fs_hz, time_unit, sep=sep, decimal=decimal, skip_rows=skip_rows
    )
    notes = list(table.layout.notes)
    names = tuple(table.header[j] for j in cols)
    notes.append(
        f"axes x, y, z: {', '.join(repr(n) for n in names)}"
        + (" (found by name; --axes to set)" if axes is None else "")
    )
    _check_magnitudes(file, table, cols, values, lines)
    unit, unit_notes, warns = _axis_units(table, cols, values, units)
    notes += unit_notes
    values = un.to_ms2(values, unit)
    clock_start: float | None = None
    resampled = False
    tname: str | None = None
    if time_j is None or tbase is None:
        assert fs_hz is not None
        rate = source_rate = float(fs_hz)
        notes.append(f"sample rate {rate:g} Hz (--fs-hz; no time column used)")
        if resample_hz is not None:
            raise ParameterError(
                "--resample-hz needs the time column (it resamples irregular time stamps)",
                "resample_hz",
                repr(resample_hz),
                "a time column",
            )
    else:
        tname = table.header[time_j]
        notes.append(f"time column {tname!r}: {tbase.how}")
        clock_start = None if tcells0 is None else _clock_start_s(tcells0, tbase.unit, table.layout.decimal)
        values, rate, source_rate, resampled = _on_time_column(
            file, tname, tbase, lines, values, notes, resample_hz, max_jitter_frac, max_gap_s
        )
    n = values.shape[0]
    for msg in notes[len(table.layout.notes) :]:  # read_table logged the layout's
        log.info("%s: %s", file, msg)
    for w in warns:
        log.warning("%s: %s", file, w)
    return TriaxialRecording(
        t_s=np.arange(n) / rate,
        acc_ms2=np.ascontiguousarray(values),
        rate_hz=float(rate),
        source_rate_hz=float(source_rate),
        clock_start_s=clock_start,
        axis_names=(names[0], names[1], names[2]),
        file=file,
        time_column=tname,
        resampled=resampled,
        notes=tuple(notes),
        warnings=tuple(warns),
    )
