"""A fast path for long, regular recordings: pandas' C parser instead of cell-by-cell parsing.

:func:`fast_columns` reads the layout from the first lines (:func:`~.read.read_table` on
them), then parses the whole data block at once. It takes only files it can read exactly
as :func:`~.read.read_table` would: no quotes, comments or blank lines among the data,
every row as wide as the header (a trailing empty field allowed), every value column a
finite number. Anything else returns ``None`` and the caller reads the file cell by cell,
whose errors name the line and column.

The time column is read as text: an integer count (``TimestampAcc [ns]``) is exact in
int64; decimals are parsed as float64 (relative error 1e-16 of the value); clock times
go to :func:`~.timebase.parse_time_column`.
"""

from __future__ import annotations

import io
import re
from dataclasses import dataclass
from decimal import Decimal

import numpy as np
import numpy.typing as npt

from . import timebase as tb
from .layout import Layout, decode_text
from .read import Table, read_table

__all__ = ["FastColumns", "fast_columns", "HEAD_LINES"]

#: Lines read cell by cell to find the layout, the header and the columns.
HEAD_LINES = 300
_PLAIN_DECIMAL = re.compile(r"^[+-]?\d+[.,]?\d*$|^[+-]?[.,]\d+$")


@dataclass(frozen=True)
class FastColumns:
    """The parsed data: the head :class:`~.read.Table` (layout, header) and whole columns."""

    head: Table
    values: dict[int, npt.NDArray[np.float64]]
    """Value columns by index (finite floats)."""
    time: tb.TimeBase | None
    lines: npt.NDArray[np.int64]
    """1-based line number of each data row."""


_ODD_LINE = re.compile(r"(?m)^[ \t]*(?:$|#|%|//)")


def read_head(
    path: str, data: bytes, *, sep: str | None, decimal: str | None, skip_rows: int | None
) -> tuple[Table, str] | None:
    """The cell-by-cell table of the first :data:`HEAD_LINES` lines and the whole text; ``None``
    for a short file or one with lone CR line ends (those go cell by cell)."""
    text, decode_notes = decode_text(data, path)
    if "\r" in text:
        text = text.replace("\r\n", "\n")
        if "\r" in text:
            return None
    end = -1
    for _ in range(HEAD_LINES):
        end = text.find("\n", end + 1)
        if end < 0:
            return None
    head = read_table(path, sep=sep, decimal=decimal, skip_rows=skip_rows, data=text[: end + 1].encode("utf-8"))
    if decode_notes:  # what decoding the whole file assumed (a byte-order mark, Latin-1)
        lay = head.layout
        layout = Layout(
            lay.sep, lay.decimal, lay.header_line, lay.first_data_line, lay.header, tuple(decode_notes) + lay.notes
        )
        head = Table(head.file, layout, head.header, head.cells, head.lines)
    return head, text


def fast_columns(
    head: Table, text: str, value_columns: list[int], time_j: int | None, *, time_unit: str | None = None
) -> FastColumns | None:
    """The columns ``value_columns`` (and the time column ``time_j``) of the whole file.

    ``None`` where the fast path does not apply (see the module doc).
    """
    import pandas as pd

    lay = head.layout
    if lay.sep == " ":
        return None
    start = -1
    for _ in range(lay.first_data_line - 1):
        start = text.find("\n", start + 1)
    block = text[start + 1 :].rstrip("\n")
    if not block or '"' in block or _ODD_LINE.search(block):
        return None
    n_rows = block.count("\n") + 1
    width = len(head.header)
    # pandas < 3 parses floats to the nearest double only when asked (its default is faster and
    # may be one unit in the last place off); pandas 3 always does.
    exact = {"float_precision": "round_trip"} if int(pd.__version__.split(".")[0]) < 3 else {}
    try:
        frame = pd.read_csv(
            io.StringIO(block),
            sep=lay.sep,
            header=None,
            decimal=lay.decimal,
            na_filter=False,
            skipinitialspace=True,
            engine="c",
            **exact,
        )
    except (ValueError, pd.errors.ParserError, UnicodeError):
        return None
    if frame.shape[0] != n_rows or frame.shape[1] < width:
        return None
    for extra in range(width, frame.shape[1]):
        col = frame.iloc[:, extra]
        if col.dtype.kind in "fiub" or not (col.astype(str) == "").all():
            return None
    values: dict[int, npt.NDArray[np.float64]] = {}
    for j in value_columns:
        col = frame.iloc[:, j]
        if col.dtype.kind not in "fi":
            return None
        arr = col.to_numpy(dtype=float)
        if not np.all(np.isfinite(arr)):
            return None
        values[j] = arr
    row_lines = np.arange(lay.first_data_line, lay.first_data_line + n_rows, dtype=np.int64)
    time = None
    if time_j is not None:
        col = frame.iloc[:, time_j]
        if col.dtype.kind == "i":
            ints = col.to_numpy(dtype=np.int64)
            time = tb.numeric_time_base(
                (ints - ints[0]).astype(float),
                float(ints[0]),
                0,
                row_lines,
                head.header[time_j],
                head.file,
                unit=time_unit,
            )
        else:
            # Decimals or clock times: the printed text decides the resolution, so read it as text.
            try:
                text_col = pd.read_csv(
                    io.StringIO(block),
                    sep=lay.sep,
                    header=None,
                    usecols=[time_j],
                    dtype=str,
                    na_filter=False,
                    engine="c",
                ).iloc[:, 0]
            except (ValueError, pd.errors.ParserError):
                return None
            time = _time_base(text_col, row_lines, head, time_j, time_unit)
        if time is None:
            return None
    return FastColumns(head, values, time, row_lines)


def _time_base(
    col: object, row_lines: npt.NDArray[np.int64], head: Table, time_j: int, unit: str | None
) -> tb.TimeBase | None:
    import pandas as pd

    s = pd.Series(col, dtype=str).str.strip()
    name = head.header[time_j]
    first = s.iloc[0]
    if ":" in first:
        return tb.parse_time_column(
            s.tolist(), row_lines.tolist(), name, head.file, decimal=head.layout.decimal, unit=unit
        )
    dec = head.layout.decimal
    if not s.str.fullmatch(_PLAIN_DECIMAL.pattern.replace("[.,]", re.escape(dec))).all():
        return None
    # Exact as the cell-by-cell reader's decimals: each stamp as an integer count of its last
    # printed digit, the differences rounded to float once.
    negative = s.str.startswith("-").to_numpy()
    whole_text, _, frac_text = (s.str.lstrip("+-").str.partition(dec)[k] for k in range(3))
    digits = int(frac_text.str.len().max())
    if digits > 18:
        return None
    whole = pd.to_numeric(whole_text.replace("", "0"), errors="coerce")
    frac = pd.to_numeric(frac_text.str.ljust(digits, "0").replace("", "0"), errors="coerce")
    if whole.isna().any() or frac.isna().any() or whole.dtype.kind != "i" or frac.dtype.kind != "i":
        return None
    w = whole.to_numpy(dtype=np.int64)
    if np.abs(w).max() >= 9e18 / 10**digits:
        return None
    counts = w * 10**digits + frac.to_numpy(dtype=np.int64)
    counts = np.where(negative, -counts, counts)
    diff = counts - counts[0]
    if np.abs(diff).max() >= 2**53:
        return None
    first_val = float(Decimal(first.replace(",", ".") if dec == "," else first))
    return tb.numeric_time_base(
        diff.astype(float) / 10**digits, first_val, digits, row_lines, name, head.file, unit=unit
    )
