"""Reading the text files users give (model files, specs, profiles, cases): the one place for
decoding, so every reader names the file and the byte or line it cannot read, never a traceback.

UTF-8 with or without a byte-order mark is accepted; anything else is refused with the
byte offset, the line and the byte's value, and what to do about it.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Any

from .errors import RecordingFormatError

__all__ = ["read_text", "load_json", "load_toml"]


def read_text(path: str | Path, what: str) -> str:
    """The file's text (UTF-8, a BOM removed); ``what`` names the file's role in messages ("model file")."""
    p = Path(path)
    try:
        raw = p.read_bytes()
    except IsADirectoryError:
        raise RecordingFormatError(f"{p}: is a folder, not a {what}", file=str(p)) from None
    except OSError as e:
        raise RecordingFormatError(f"{p}: cannot read the {what} ({e.strerror or e})", file=str(p)) from None
    try:
        return raw.decode("utf-8-sig")
    except UnicodeDecodeError as e:
        line = raw[: e.start].count(b"\n") + 1
        col = e.start - (raw.rfind(b"\n", 0, e.start) + 1) + 1
        raise RecordingFormatError(
            f"{p}: byte {e.start} (line {line}, column {col}) is 0x{raw[e.start]:02x}, not UTF-8 text: the {what} "
            "must be saved as UTF-8",
            file=str(p),
            row=line,
        ) from None


def load_json(path: str | Path, what: str) -> Any:
    """Parsed JSON; a syntax error names the line and column."""
    p = Path(path)
    text = read_text(p, what)
    try:
        return json.loads(text)
    except json.JSONDecodeError as e:
        raise RecordingFormatError(
            f"{p}: not valid JSON at line {e.lineno}, column {e.colno}: {e.msg}", file=str(p), row=e.lineno
        ) from None
    except RecursionError:
        raise RecordingFormatError(f"{p}: JSON nested too deeply", file=str(p)) from None


def load_toml(path: str | Path, what: str) -> Any:
    """Parsed TOML (tomllib on Python >= 3.11, tomli on 3.10); a syntax error names where."""
    if sys.version_info >= (3, 11):
        import tomllib
    else:  # pragma: no cover - Python 3.10
        import tomli as tomllib
    p = Path(path)
    text = read_text(p, what)
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        raise RecordingFormatError(f"{p}: not valid TOML: {e}", file=str(p)) from None
    except RecursionError:
        raise RecordingFormatError(f"{p}: TOML nested too deeply", file=str(p)) from None
