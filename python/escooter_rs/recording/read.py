"""Reading acceleration recordings (delimited text) into arrays with their sample rate.

:func:`read_table` parses any layout phone apps and loggers write (see :mod:`.layout`)
into named columns; :func:`read_recording` / :func:`read_recordings` pick acceleration
channels, find the time base (:mod:`.timebase`), convert units and remove gravity
(:mod:`.units`), and say what they assumed in ``Recording.notes`` (also logged at INFO;
warnings at WARNING). Errors are :class:`~escooter_rs.errors.RecordingFormatError`
naming the file, the column and the 1-based line (``row``).
"""

from __future__ import annotations

import logging
import math
import re
import sys
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import numpy.typing as npt

from .. import _validate as check
from ..errors import ParameterError, RecordingFormatError
from . import timebase as tb
from . import units as un
from .layout import Layout, decode_text, is_clock_time, parse_number, sniff_layout, split_fields, split_lines

__all__ = [
    "Recording",
    "Table",
    "read_table",
    "read_recording",
    "read_recordings",
    "find_time_column",
    "TIME_COLUMN_NAMES",
]

log = logging.getLogger(__name__)

#: Column names taken as the time column when none is given (case-insensitive, unit stripped).
TIME_COLUMN_NAMES = (
    "t_s",
    "t",
    "time",
    "timestamp",
    "time_s",
    "seconds_elapsed",
    "elapsed",
    "zeit",
    "temps",
    "tiempo",
    "loggingtime",
    "sensortime",
    "time_ms",
    "time_us",
    "time_ns",
    "datetime",
    "date_time",
)


@dataclass(frozen=True)
class Table:
    """A parsed delimited text file: header, data cells by column, their line numbers, the layout."""

    file: str
    layout: Layout
    header: tuple[str, ...]
    cells: tuple[tuple[str, ...], ...]
    """Cells per column (strings, stripped)."""
    lines: npt.NDArray[np.int64]
    """1-based line number of each data row."""

    def column_index(self, column: str | int) -> int:
        """Index of ``column``: its name (exact, then case-insensitive, then without its unit) or a 1-based index."""
        names = list(self.header)
        if isinstance(column, int) or (
            isinstance(column, str) and column.strip().isdigit() and column.strip() not in names
        ):
            j = int(column) - 1
            if 0 <= j < len(names):
                return j
            raise RecordingFormatError(
                f"{self.file}: no column {column} (the file has {len(names)} columns)",
                self.file,
                str(column),
                self.layout.header_line,
            )
        if column in names:
            return names.index(column)
        low = [n.lower() for n in names]
        if column.lower() in low:
            return low.index(column.lower())
        bare = [_bare(n) for n in names]
        if _bare(column) in bare and bare.count(_bare(column)) == 1:
            return bare.index(_bare(column))
        raise RecordingFormatError(
            f"{self.file}: no column {column!r} (columns: {', '.join(names)})",
            self.file,
            column,
            self.layout.header_line,
        )

    def numbers(self, column: str | int) -> npt.NDArray[np.float64]:
        """A column as finite floats; a non-number, an empty cell, NaN or inf is refused naming its line."""
        return self.numbers_at(self.column_index(column))

    def numbers_at(self, j: int) -> npt.NDArray[np.float64]:
        """Column ``j`` (0-based) as finite floats (see :meth:`numbers`)."""
        name = self.header[j]
        out = np.empty(len(self.lines))
        dec = self.layout.decimal
        for k, cell in enumerate(self.cells[j]):
            v = parse_number(cell, dec)
            if v is None:
                line = int(self.lines[k])
                if cell == "":
                    why = "is empty"
                elif cell.lower().strip('"') in ("nan", "inf", "-inf", "+inf", "infinity", "-infinity"):
                    why = "is not finite (NaN/inf samples are not allowed)"
                else:
                    why = f"{cell[:40]!r} is not a number" + (" (decimal mark ',')" if dec == "," else "")
                raise RecordingFormatError(f"{self.file}: line {line}, column {name!r}: {why}", self.file, name, line)
            if not math.isfinite(v):
                line = int(self.lines[k])
                raise RecordingFormatError(
                    f"{self.file}: line {line}, column {name!r}: {cell!r} is not finite", self.file, name, line
                )
            out[k] = v
        return out


def _bare(name: str) -> str:
    """A column name without its unit: ``az (m/s^2)`` -> ``az``."""
    return re.sub(r"\s*[(\[{][^)\]}]*[)\]}]\s*", "", name).strip().lower()


def _read_bytes(path: str | Path) -> tuple[bytes, str]:
    if str(path) == "-":
        return sys.stdin.buffer.read(), "<stdin>"
    file = str(path)
    try:
        return Path(path).read_bytes(), file
    except OSError as e:
        raise RecordingFormatError(f"{file}: cannot read: {e.strerror or e}", file, None, None) from None


def read_table(
    path: str | Path,
    *,
    sep: str | None = None,
    decimal: str | None = None,
    skip_rows: int | None = None,
    data: bytes | None = None,
) -> Table:
    """Parse a delimited text recording (``"-"``: standard input; ``data``: these bytes instead of the file).

    The separator, decimal mark, preamble and header are detected (:func:`~.layout.sniff_layout`)
    unless given; ``Table.layout.notes`` says what was found. Every data row must have a
    cell for every header column (a trailing empty one is allowed); the error names the line.
    """
    if data is None:
        data, file = _read_bytes(path)
    else:
        file = str(path)
    text, notes = decode_text(data, file)
    if sep is not None:
        sep = {"tab": "\t", "\\t": "\t", "semicolon": ";", "comma": ",", "space": " ", "whitespace": " "}.get(sep, sep)
        if len(sep) != 1:
            raise RecordingFormatError(
                f"{file}: --sep must be one character, tab or whitespace (got {sep!r})", file, None, None
            )
    lines = split_lines(text)
    layout = sniff_layout(lines, file, sep=sep, decimal=decimal, skip_rows=skip_rows)
    layout = Layout(
        layout.sep,
        layout.decimal,
        layout.header_line,
        layout.first_data_line,
        layout.header,
        tuple(notes) + layout.notes,
    )
    width = len(layout.header)
    cols: list[list[str]] = [[] for _ in range(width)]
    nums: list[int] = []
    for i in range(layout.first_data_line - 1, len(lines)):
        ln = lines[i]
        s = ln.strip()
        if not s or s.startswith(("#", "%", "//")):
            continue
        cells = split_fields(ln, layout.sep)
        while len(cells) > width and cells[-1] == "":
            cells.pop()
        if len(cells) != width:
            raise RecordingFormatError(
                f"{file}: line {i + 1} has {len(cells)} fields, the header (line {layout.header_line}) has {width}"
                if layout.header_line
                else f"{file}: line {i + 1} has {len(cells)} fields, the data rows have {width}",
                file,
                None,
                i + 1,
            )
        for j, c in enumerate(cells):
            cols[j].append(c.strip().strip('"').strip())
        nums.append(i + 1)
    if not nums:
        raise RecordingFormatError(f"{file}: no data rows after the header", file, None, layout.first_data_line)
    for n in layout.notes:
        log.info("%s: %s", file, n)
    return Table(file, layout, layout.header, tuple(tuple(c) for c in cols), np.asarray(nums, dtype=np.int64))


@dataclass(frozen=True)
class Recording:
    """One acceleration channel (m/s²) read from a recording, on a uniform time base."""

    a_ms2: npt.NDArray[np.float64]
    fs_hz: float
    file: str
    column: str
    t_s: npt.NDArray[np.float64] | None
    """Sample times from the first sample (s), when a time column was read."""
    unit: str = "m/s2"
    """The unit the values were in (``m/s2``, ``g``, ``mg``)."""
    dc_removed_ms2: float | None = None
    """The mean subtracted (gravity and offsets), m/s², or ``None`` if kept."""
    notes: tuple[str, ...] = field(default=())
    """What was assumed or done (layout, time unit, units, DC, resampling)."""
    warnings: tuple[str, ...] = field(default=())
    """What may make the figures wrong (e.g. values that look like g)."""
    source_fs_hz: float | None = None
    """The mean rate of the time column (the rate recorded), when resampled to ``fs_hz``; the
    recorded bandwidth is under half of it, whatever ``fs_hz`` (``None``: as ``fs_hz``)."""


def find_time_column(table: Table) -> int | None:
    """Index of the time column, found by name, then by unit, then by its cells; ``None`` if none.

    In order: a name of :data:`TIME_COLUMN_NAMES` (unit stripped); a name that is ``t``,
    ``time``, ``timestamp``, ``zeit`` or ``elapsed`` followed by a separator or a unit; a name
    starting with ``time`` or ``timestamp`` (``TimestampAcc [ns]``); a column whose header
    states a time unit (``[ns]``, ``(ms)``, ``_us``); the first column of clock times
    (``12:31:05.123``).
    """
    bare = [_bare(n).replace(" ", "_") for n in table.header]
    for want in TIME_COLUMN_NAMES:
        if want in bare:
            return bare.index(want)
    for j, n in enumerate(bare):
        if re.match(r"^(t|time|timestamp|zeit|elapsed)([_ (\[]|$)", n):
            return j
    for j, n in enumerate(bare):
        if re.match(r"^time(stamp)?", n):
            return j
    for j, n in enumerate(table.header):
        if tb.unit_from_header(n) is not None:
            return j
    for j in range(len(table.header)):
        cells = table.cells[j]
        if cells and is_clock_time(cells[0]):
            return j
    return None


def _default_columns(table: Table, time_j: int | None) -> list[int]:
    names = list(table.header)
    if "deck_az" in names:
        return [names.index("deck_az")]
    rest = [j for j in range(len(names)) if j != time_j]
    if len(rest) == 1:
        return rest
    raise RecordingFormatError(
        f"{table.file}: which column? give --column (columns: {', '.join(names)})",
        table.file,
        None,
        table.layout.header_line,
    )


def _time_column_index(table: Table, time_column: str | int | None, fs_hz: float | None) -> int | None:
    """The time column's index (``"auto"``: found by name), or None where ``fs_hz`` replaces it."""
    file = table.file
    time_j: int | None = None
    if time_column == "auto":
        time_j = find_time_column(table)
        if time_j is None and fs_hz is None:
            raise RecordingFormatError(
                f"{file}: no time column found (columns: {', '.join(table.header)}); give --time-column NAME or "
                "--fs-hz F",
                file,
                None,
                table.layout.header_line,
            )
    elif time_column is not None:
        time_j = table.column_index(time_column)
    if fs_hz is None and time_j is None:
        raise ParameterError("give fs_hz or a time column", "fs_hz", "None", "a sample rate in Hz or a time column")
    return time_j


def _column_unit(
    name: str, a: npt.NDArray[np.float64], unit_given: str | None, cnotes: list[str], warns: list[str]
) -> str:
    """A column's unit: ``--units``, else its header's, else m/s² (with a warning where it looks like g)."""
    hdr_unit = un.unit_from_header(name)
    if unit_given:
        unit = unit_given
        cnotes.append(f"{name!r}: values in {unit} (--units)")
        if hdr_unit and hdr_unit != unit:
            warns.append(f"{name!r}: --units {unit} overrides the header's unit {hdr_unit}")
    elif hdr_unit:
        unit = hdr_unit
        cnotes.append(f"{name!r}: values in {unit} (from the header)")
    else:
        unit = "m/s2"
        why = un.looks_like_g(a)
        if why:
            warns.append(
                f"{name!r} LOOKS LIKE g, NOT m/s²: {why}. The values are taken as m/s² (no unit in the header): "
                f"if they are in g, give --units g (a_w would be 9.81 times higher); --units m/s2 silences this"
            )
        cnotes.append(f"{name!r}: values taken as m/s² (no unit in the header; --units to set)")
    return unit


def read_recordings(
    path: str | Path,
    columns: Sequence[str | int] | None = None,
    *,
    time_column: str | int | None = "auto",
    fs_hz: float | None = None,
    time_unit: str | None = None,
    units: str | None = None,
    keep_dc: bool = False,
    resample_hz: float | None = None,
    max_gap_s: float | None = None,
    sep: str | None = None,
    decimal: str | None = None,
    skip_rows: int | None = None,
    data: bytes | None = None,
) -> list[Recording]:
    """Read several acceleration columns sharing one time base (see :func:`read_recording`)."""
    table = read_table(path, sep=sep, decimal=decimal, skip_rows=skip_rows, data=data)
    file = table.file
    notes = list(table.layout.notes)
    unit_given = un.parse_units(units)
    tb.check_time_unit(time_unit)
    if fs_hz is not None:
        fs_hz = check.positive("fs_hz", fs_hz)
    time_j = _time_column_index(table, time_column, fs_hz)
    col_js = _default_columns(table, time_j) if columns is None else [table.column_index(c) for c in columns]
    values = np.column_stack([table.numbers_at(j) for j in col_js])
    lines = table.lines
    t_rel: npt.NDArray[np.float64] | None = None
    source_fs: float | None = None
    if fs_hz is not None:
        fs = fs_hz
        notes.append(f"sample rate {fs:g} Hz (--fs-hz; the time column is not used)")
    else:
        assert time_j is not None
        tname = table.header[time_j]
        tbase = tb.parse_time_column(
            table.cells[time_j], lines, tname, file, decimal=table.layout.decimal, unit=time_unit
        )
        notes.append(f"time column {tname!r}: {tbase.how}")
        if resample_hz is not None:
            resample_hz = check.positive("resample_hz", resample_hz)
            if tbase.t_s.size >= 2 and tbase.t_s[-1] > tbase.t_s[0]:
                source_fs = (tbase.t_s.size - 1) / float(tbase.t_s[-1] - tbase.t_s[0])
            t_rel, values, rs_notes = tb.resample_uniform(
                tbase.t_s, values, resample_hz, max_gap_s=max_gap_s, lines=lines, name=tname, file=file
            )
            notes += rs_notes
            fs = resample_hz
            lines = np.arange(len(t_rel))  # no longer file lines
        else:
            fs = tb.check_uniform(tbase, lines, tname, file)
            t_rel = tbase.t_s
            notes.append(f"sample rate {fs:.6g} Hz from the time column")
    out = []
    for k, j in enumerate(col_js):
        name = table.header[j]
        a = values[:, k]
        cnotes = list(notes)
        warns: list[str] = []
        unit = _column_unit(name, a, unit_given, cnotes, warns)
        a = un.to_ms2(a, unit)
        dc = None
        if not keep_dc:
            a, dc = un.remove_dc(a)
            cnotes.append(
                f"{name!r}: mean {dc:.4g} m/s² (gravity and offset) removed before weighting (--keep-dc to keep it)"
            )
        for n in cnotes[len(notes) :]:
            log.info("%s: %s", file, n)
        for w in warns:
            log.warning("%s: %s", file, w)
        out.append(
            Recording(
                a_ms2=np.ascontiguousarray(a),
                fs_hz=float(fs),
                file=file,
                column=name,
                t_s=t_rel,
                unit=unit,
                dc_removed_ms2=dc,
                notes=tuple(cnotes),
                warnings=tuple(warns),
                source_fs_hz=source_fs,
            )
        )
    return out


def read_recording(
    path: str | Path,
    column: str | int | None = "deck_az",
    *,
    time_column: str | int | None = "auto",
    fs_hz: float | None = None,
    time_unit: str | None = None,
    units: str | None = None,
    keep_dc: bool = False,
    resample_hz: float | None = None,
    max_gap_s: float | None = None,
    sep: str | None = None,
    decimal: str | None = None,
    skip_rows: int | None = None,
    data: bytes | None = None,
) -> Recording:
    """Read one acceleration column of a recording (``"-"``: standard input).

    Layout: separator, decimal mark, BOM, preamble and header detected (``sep``, ``decimal``,
    ``skip_rows`` override). Time base: ``fs_hz`` if given, else the time column
    (``time_column="auto"`` finds ``t_s``, ``time``, ``timestamp``, ...), in s, ms, µs, ns,
    epochs or clock times (``time_unit`` overrides the header's unit or the step-size
    inference); it must be uniform unless ``resample_hz`` asks to resample (``max_gap_s``
    bounds the gaps bridged). Units: ``units`` (``"m/s2"`` or ``"g"``), else the header's,
    else m/s² with a warning if the values look like g. The mean (gravity, offsets) is
    removed unless ``keep_dc``. ``column=None`` takes ``deck_az`` or the only non-time column.
    """
    return read_recordings(
        path,
        None if column is None else [column],
        time_column=time_column,
        fs_hz=fs_hz,
        time_unit=time_unit,
        units=units,
        keep_dc=keep_dc,
        resample_hz=resample_hz,
        max_gap_s=max_gap_s,
        sep=sep,
        decimal=decimal,
        skip_rows=skip_rows,
        data=data,
    )[0]
