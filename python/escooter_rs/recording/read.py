"""Reading acceleration recordings (CSV) into arrays with their sample rate.

Errors are :class:`~escooter_rs.errors.RecordingFormatError` naming the file,
the column and the 1-based line number.
"""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import numpy.typing as npt

from .. import _validate as check
from ..errors import ParameterError, RecordingFormatError

__all__ = ["Recording", "read_recording"]


@dataclass(frozen=True)
class Recording:
    """One acceleration channel read from a CSV file."""

    a_ms2: npt.NDArray[np.float64]
    fs_hz: float
    file: str
    column: str
    t_s: npt.NDArray[np.float64] | None


def _fs_from_time(t: npt.NDArray[np.float64], decimals: int, file: str, column: str) -> float:
    if t.size < 2:
        raise RecordingFormatError(f"{file}: column {column!r} needs at least two rows to give a sample rate", file, column, None)
    dt = np.diff(t)
    bad = np.nonzero(~(dt > 0))[0]
    if bad.size:
        i = int(bad[0]) + 1
        raise RecordingFormatError(f"{file}: time column {column!r} is not increasing at row {i + 2} "
                                   f"({t[i - 1]!r} then {t[i]!r})", file, column, i + 2)
    step = (t[-1] - t[0]) / (t.size - 1)
    # Compare each step with the median one (a gap must not move the
    # reference), allowing 1 % plus the rounding of the printed times (one
    # unit of the last digit: both ends of a step may be rounded).
    typical = float(np.median(dt))
    # Never half a step or more: a dropped sample must always be caught.
    tol = min(0.01 * typical + 10.0 ** (-decimals) * 1.01, 0.45 * typical)
    off = np.nonzero(np.abs(dt - typical) > tol)[0]
    if off.size:
        i = int(off[0]) + 1
        raise RecordingFormatError(f"{file}: time column {column!r} is not uniformly sampled at row {i + 2} "
                                   f"(step {dt[i - 1]:.6g} s, typical {typical:.6g} s); resample or give --fs-hz", file, column, i + 2)
    return 1.0 / step


def read_recording(path: str | Path, column: str = "deck_az", *, time_column: str | None = "t_s",
                   fs_hz: float | None = None) -> Recording:
    """Read one acceleration column (m/s²) of a CSV recording (e.g. the case format's ``runN.csv``).

    The sample rate is ``fs_hz`` if given, else derived from ``time_column``
    (s, strictly increasing and uniform). Errors are :class:`RecordingFormatError`
    naming the file, the column and the 1-based line number (``row``; the header is line 1).
    """
    file = str(path)
    try:
        with open(path, newline="") as fh:
            rows = list(csv.reader(fh))
    except OSError as e:
        raise RecordingFormatError(f"{file}: cannot read: {e.strerror or e}", file, None, None) from e
    except UnicodeDecodeError as e:
        raise RecordingFormatError(f"{file}: not a text CSV file ({e.reason})", file, None, None) from e
    if not rows or not any(cell.strip() for cell in rows[0]):
        raise RecordingFormatError(f"{file}: empty file (expected a header line)", file, None, 1)
    header = [h.strip() for h in rows[0]]
    if column not in header:
        raise RecordingFormatError(f"{file}: no column {column!r} (columns: {', '.join(header)})", file, column, 1)
    use_time = fs_hz is None and time_column is not None
    if fs_hz is None and time_column is None:
        raise ParameterError("give fs_hz or a time column", "fs_hz", "None", "a sample rate in Hz or a time column")
    if use_time and time_column not in header:
        raise RecordingFormatError(f"{file}: no time column {time_column!r} (columns: {', '.join(header)}); give fs_hz instead",
                                   file, time_column, 1)
    data_rows = [(i + 1, r) for i, r in enumerate(rows) if i > 0 and any(c.strip() for c in r)]
    if not data_rows:
        raise RecordingFormatError(f"{file}: no data rows after the header", file, column, 2)

    def read_col(name: str) -> tuple[npt.NDArray[np.float64], int]:
        j = header.index(name)
        out = np.empty(len(data_rows))
        decimals = 0
        for k, (line, r) in enumerate(data_rows):
            if j >= len(r):
                raise RecordingFormatError(f"{file}: line {line} has {len(r)} fields, no value for column {name!r}", file, name, line)
            cell = r[j].strip()
            try:
                v = float(cell)
            except ValueError:
                raise RecordingFormatError(f"{file}: line {line}, column {name!r}: {cell!r} is not a number", file, name, line) from None
            if not math.isfinite(v):
                raise RecordingFormatError(f"{file}: line {line}, column {name!r}: {cell!r} is not finite", file, name, line)
            if "." in cell and "e" not in cell.lower():
                decimals = max(decimals, len(cell.split(".", 1)[1]))
            out[k] = v
        return out, decimals

    a, _ = read_col(column)
    t: npt.NDArray[np.float64] | None = None
    if use_time:
        assert time_column is not None
        t, decimals = read_col(time_column)
        fs = _fs_from_time(t, decimals if decimals else 9, file, time_column)
    else:
        fs = check.positive("fs_hz", fs_hz)
    return Recording(a_ms2=a, fs_hz=fs, file=file, column=column, t_s=t)
