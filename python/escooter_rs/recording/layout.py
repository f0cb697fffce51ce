"""How a delimited text recording is laid out: encoding, separator, decimal mark, preamble, header.

Phone apps and data loggers write the same numbers many ways: ``;`` or tab
separators with decimal commas (European locales), a UTF-8 byte-order mark,
metadata lines before the header (device, date, sample rate), ``#`` comments.
:func:`sniff_layout` finds each of these from the text and says what it
assumed (``Layout.notes``); every guess can be overridden (``sep``,
``decimal``, ``skip_rows``). What cannot be interpreted is refused with a
:class:`~escooter_rs.errors.RecordingFormatError` naming the file and the
1-based line (the first line of the file is line 1).
"""

from __future__ import annotations

import csv
import re
from dataclasses import dataclass, field

from ..errors import RecordingFormatError

__all__ = ["Layout", "decode_text", "sniff_layout", "split_fields", "parse_number", "is_clock_time", "SEPARATORS"]

#: Separators tried, in order of preference: a file whose rows split
#: consistently on tab or semicolon uses the comma as its decimal mark.
SEPARATORS = ("\t", ";", ",", "|", " ")
_SEP_NAMES = {"\t": "tab", ";": "semicolon", ",": "comma", "|": "bar", " ": "whitespace"}
_COMMENT = ("#", "%", "//")
_NUMBER = re.compile(r"^[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?$")
_NUMBER_COMMA = re.compile(r"^[+-]?(\d+,?\d*|,\d+)([eE][+-]?\d+)?$")
# hh:mm:ss, hh:mm:ss.fff, hh:mm:ss:fff (phone apps), with an optional ISO 8601 date in front.
_CLOCK = re.compile(r"^(\d{4}-\d{2}-\d{2}[T ])?\d{1,2}:\d{2}:\d{2}([.,:]\d+)?(Z|[+-]\d{2}:?\d{2})?$")


def sep_name(sep: str) -> str:
    return _SEP_NAMES.get(sep, repr(sep))


@dataclass(frozen=True)
class Layout:
    """The layout found (or given) for a file."""

    sep: str
    decimal: str
    header_line: int | None
    """1-based line number of the header, ``None`` for a file without one."""
    first_data_line: int
    """1-based line number of the first data row."""
    header: tuple[str, ...]
    notes: tuple[str, ...] = field(default=())
    """What was assumed or done, in words (the CLI prints them)."""


def decode_text(data: bytes, file: str) -> tuple[str, list[str]]:
    """Text of a recording and notes: a UTF-8 (or UTF-16) BOM is removed; bytes that are not
    UTF-8 are read as Latin-1 (said in a note). A NUL byte in an 8-bit file is refused, naming
    its line and byte offset (a binary file, or a UTF-16 file without a BOM)."""
    notes: list[str] = []
    if data.startswith(b"\xef\xbb\xbf"):
        data = data[3:]
        notes.append("UTF-8 byte-order mark removed")
    elif data.startswith((b"\xff\xfe", b"\xfe\xff")):
        try:
            return data.decode("utf-16"), ["UTF-16 text (byte-order mark) decoded"]
        except UnicodeDecodeError as e:
            raise RecordingFormatError(f"{file}: not valid UTF-16 text at byte {e.start}", file, None, None) from None
    nul = data.find(b"\x00")
    if nul >= 0:
        line = data.count(b"\n", 0, nul) + 1
        raise RecordingFormatError(
            f"{file}: line {line} (byte {nul}): a NUL byte: this is not a text CSV file (binary data, or UTF-16 "
            "without a byte-order mark)",
            file,
            None,
            line,
        )
    try:
        return data.decode("utf-8"), notes
    except UnicodeDecodeError as e:
        line = data.count(b"\n", 0, e.start) + 1
        notes.append(f"not UTF-8 (line {line}, byte {e.start}): read as Latin-1")
        return data.decode("latin-1"), notes


def split_lines(text: str) -> list[str]:
    """Lines split on CRLF, LF or CR only (never on the other characters str.splitlines knows)."""
    lines = re.split(r"\r\n|\r|\n", text)
    if lines and lines[-1] == "":
        lines.pop()
    return lines


def split_fields(line: str, sep: str) -> list[str]:
    """Fields of one line: whitespace runs for ``" "``; otherwise ``sep``, honouring double quotes (csv module)."""
    if sep == " ":
        return line.split()
    if '"' not in line:
        return [c.strip() for c in line.split(sep)]
    try:
        return [c.strip() for c in next(csv.reader([line], delimiter=sep, skipinitialspace=True))]
    except (csv.Error, StopIteration):
        return [c.strip() for c in line.split(sep)]


def parse_number(cell: str, decimal: str) -> float | None:
    """A cell as a number with decimal mark ``decimal``, or ``None``."""
    c = cell.strip().strip('"').strip()
    if decimal == ",":
        if not _NUMBER_COMMA.match(c):
            return None
        c = c.replace(",", ".")
    elif not _NUMBER.match(c):
        return None
    return float(c)


def is_clock_time(cell: str) -> bool:
    return bool(_CLOCK.match(cell.strip().strip('"')))


def _is_comment(line: str) -> bool:
    s = line.lstrip().lstrip("\ufeff")
    return s.startswith(_COMMENT)


def _data_cells(cells: list[str], decimal: str) -> bool:
    """A data row: every cell a number, a clock time or empty (a trailing separator), one number at least."""
    n_num = 0
    for c in cells:
        if c == "":
            continue
        if parse_number(c, decimal) is not None:
            n_num += 1
        elif not is_clock_time(c):
            return False
    return n_num > 0 or any(is_clock_time(c) for c in cells)


def _trim_trailing_empty(cells: list[str]) -> list[str]:
    while len(cells) > 1 and cells[-1] == "":
        cells = cells[:-1]
    return cells


def _choose_decimal(rows: list[list[str]], sep: str) -> tuple[str, bool]:
    """Decimal mark of the data rows (and whether it was ambiguous)."""
    if sep == ",":
        return ".", False
    has_comma = any(re.search(r"\d,\d", c) for r in rows for c in r)
    has_point = any(re.search(r"\d\.\d", c) for r in rows for c in r if not is_clock_time(c))
    if has_comma and has_point:
        return "", True
    return ("," if has_comma else "."), False


def _refuse_if_no_samples(body: list[tuple[int, str]], file: str) -> None:
    """Refuse a file none of whose lines is a row of numbers on any separator: a header (and
    perhaps a preamble) with no samples, said in those words."""
    for _, ln in body:
        for cand in SEPARATORS:
            cells = _trim_trailing_empty(split_fields(ln, cand))
            if any(parse_number(c, d) is not None for c in cells for d in ".,") and (
                _data_cells(cells, ".") or _data_cells(cells, ",")
            ):
                return
    n, ln = body[-1]
    raise RecordingFormatError(
        f"{file}: no samples: the file has a header (line {n}: {ln.strip()[:80]!r}) but no rows of numbers after it "
        "(an empty recording?)",
        file,
        None,
        n,
    )


def _data_lines(lines: list[str], file: str, skip_rows: int | None) -> tuple[list[tuple[int, str]], int]:
    """The non-empty, non-comment lines (1-based line number, text) after ``skip_rows``; the comments' count."""
    body = [(i + 1, ln) for i, ln in enumerate(lines) if ln.strip() and not _is_comment(ln)]
    n_comments = sum(1 for ln in lines if ln.strip() and _is_comment(ln))
    if not body:
        raise RecordingFormatError(f"{file}: no data (the file is empty or holds only comments)", file, None, 1)
    if skip_rows is not None:
        if skip_rows < 0:
            raise RecordingFormatError(f"{file}: --skip-rows must be >= 0 (got {skip_rows})", file, None, None)
        body = [(n, ln) for n, ln in body if n > skip_rows]
        if not body:
            raise RecordingFormatError(f"{file}: nothing left after skipping {skip_rows} lines", file, None, skip_rows)
    return body, n_comments


def _detect_separator(body: list[tuple[int, str]], file: str) -> str:
    """The first separator that splits the last (up to 50) lines into one number (>= 2) of fields."""
    tail = body[-50:]
    for cand in SEPARATORS:
        counts = {len(_trim_trailing_empty(split_fields(ln, cand))) for _, ln in tail}
        if len(counts) == 1 and counts.pop() >= 2:
            return cand
    _refuse_if_no_samples(body, file)
    if all(len(split_fields(ln, ",")) == 1 for _, ln in tail):
        return ","  # one column
    raise RecordingFormatError(
        f"{file}: cannot tell the separator: the last lines do not split into the same number of fields "
        "on tab, semicolon, comma, bar or whitespace; give --sep",
        file,
        None,
        tail[0][0],
    )


def _decimal_mark(rows: list[tuple[int, list[str]]], sep: str, decimal: str | None, file: str, notes: list[str]) -> str:
    """The decimal mark: ``decimal`` checked, or detected from the last (up to 200) rows."""
    if decimal is None:
        decimal, ambiguous = _choose_decimal([r for _, r in rows[-200:]], sep)
        if ambiguous:
            raise RecordingFormatError(
                f"{file}: the data use both '.' and ',' between digits: cannot tell the decimal mark; give --decimal",
                file,
                None,
                rows[-1][0],
            )
        if decimal == ",":
            notes.append("decimal mark: comma (detected; --decimal to override)")
    elif decimal not in (".", ","):
        raise RecordingFormatError(f"{file}: --decimal must be '.' or ',' (got {decimal!r})", file, None, None)
    if sep == decimal:
        raise RecordingFormatError(
            f"{file}: the separator and the decimal mark are both {decimal!r}; give --sep and --decimal",
            file,
            None,
            None,
        )
    return decimal


def _first_data_row(
    rows: list[tuple[int, list[str]]], body: list[tuple[int, str]], sep: str, decimal: str, file: str
) -> int:
    """The index in ``rows`` of the first data row; an error naming the last line where there is none."""
    # First data row: the first line as wide as the data (the commonest width of the last
    # lines) that is a data row, with most of the (up to) seven after it data rows too. A bad
    # cell further down is then the reader's to report, naming its line.
    widths = [len(r) for _, r in rows[-50:]]
    data_width = max(set(widths), key=widths.count)
    for k in range(len(rows)):
        if len(rows[k][1]) != data_width or not _data_cells(rows[k][1], decimal):
            continue
        ahead = rows[k + 1 : k + 8]
        if 2 * sum(_data_cells(r, decimal) for _, r in ahead) >= len(ahead):
            return k
    _refuse_if_no_samples(body, file)
    n, r = rows[-1]
    raise RecordingFormatError(
        f"{file}: line {n}: {sep.join(r)[:80]!r} is not a row of numbers (separator {sep_name(sep)}, decimal "
        f"{decimal!r})",
        file,
        None,
        n,
    )


def _header_above(
    rows: list[tuple[int, list[str]]],
    start: int,
    file: str,
    skip_rows: int | None,
    has_header: bool | None,
    notes: list[str],
) -> tuple[int | None, tuple[str, ...]]:
    """The header line's number and names (None, () where there is none); the skipped lines go to ``notes``."""
    header_line: int | None = None
    header: tuple[str, ...] = ()
    if has_header is not False and (skip_rows is not None or start > 0):
        idx = start - 1 if skip_rows is None else 0
        if skip_rows is not None and start == 0:
            # The line after the skipped ones is data: no header.
            idx = -1
        if idx >= 0:
            header_line = rows[idx][0]
            header = tuple(c.strip().strip('"').strip() for c in rows[idx][1])
            if skip_rows is not None and idx != start - 1:
                bad = rows[idx + 1]
                raise RecordingFormatError(
                    f"{file}: line {bad[0]} after the header (line {header_line}) is not a row of numbers",
                    file,
                    None,
                    bad[0],
                )
            pre = [n for n, _ in rows[:idx]]
            if skip_rows is not None and skip_rows:
                notes.append(f"skipped lines 1-{skip_rows} (--skip-rows)")
            elif pre:
                notes.append(
                    f"skipped {len(pre)} preamble line(s) before the header (lines {pre[0]}-{pre[-1]}; --skip-rows "
                    "to set)"
                )
    return header_line, header


def sniff_layout(
    lines: list[str],
    file: str,
    *,
    sep: str | None = None,
    decimal: str | None = None,
    skip_rows: int | None = None,
    has_header: bool | None = None,
) -> Layout:
    """Find the separator, decimal mark, header line and first data row of ``lines``.

    Detection: the separator is the first of tab, semicolon, comma, bar, whitespace that
    splits the last (up to 50) non-comment lines into the same number (>= 2) of fields; the
    decimal mark is the comma if the data cells use one (and the separator is not the
    comma); the first data row is the first line after which every line is a data row (numbers,
    clock times); the header is the line just above it unless that line is itself data; the
    lines above the header are a preamble (skipped, said in the notes). ``skip_rows`` skips that
    many lines and takes the next one as the header.
    """
    notes: list[str] = []
    body, n_comments = _data_lines(lines, file, skip_rows)
    if sep is None:
        sep = _detect_separator(body, file)
        notes.append(f"separator: {sep_name(sep)} (detected; --sep to override)")
    rows = [(n, _trim_trailing_empty(split_fields(ln, sep))) for n, ln in body]
    decimal = _decimal_mark(rows, sep, decimal, file, notes)
    start = _first_data_row(rows, body, sep, decimal, file)
    width = max(len(r) for _, r in rows[start:])
    header_line, header = _header_above(rows, start, file, skip_rows, has_header, notes)
    if has_header and header_line is None:
        raise RecordingFormatError(
            f"{file}: no header line above the first data row (line {rows[start][0]})", file, None, rows[start][0]
        )
    if n_comments:
        notes.append(f"ignored {n_comments} comment line(s) starting with #, % or //")
    if header and len(header) < width:
        header = header + tuple(f"column {j + 1}" for j in range(len(header), width))
    if not header:
        header = tuple(f"column {j + 1}" for j in range(width))
        notes.append(
            f"no header line: columns are named 'column 1' to 'column {width}' (select one by its 1-based index)"
        )
    return Layout(
        sep=sep,
        decimal=decimal,
        header_line=header_line,
        first_data_line=rows[start][0],
        header=header,
        notes=tuple(notes),
    )
