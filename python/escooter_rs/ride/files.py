"""The files of one ride: a folder (or the files) of one recording on a shared clock.

A phone logger writes one file per sensor, named ``<ride>_Acc.csv``, ``<ride>_GNSS.csv``
and optionally ``<ride>_Gyro.csv``; their time columns count from the same origin (the
phone's boot), so they need no alignment. A ride is given as the folder that holds them
or as the files themselves; the sensor of each file is told by its name.
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from ..errors import ParameterError

__all__ = ["RideFiles", "ride_files"]

#: File-name patterns of each sensor (case-insensitive, before the extension).
_KINDS = {
    "acc": re.compile(r"(^|[_\-. ])(acc|accel|accelerometer|accelerations?)$", re.I),
    "gnss": re.compile(r"(^|[_\-. ])(gnss|gps|location|position)$", re.I),
    "gyro": re.compile(r"(^|[_\-. ])(gyro|gyroscope)$", re.I),
}
_SUFFIXES = {".csv", ".txt", ".tsv"}


@dataclass(frozen=True)
class RideFiles:
    """One ride's files: accelerations and GNSS fixes (required), gyro (optional)."""

    name: str
    acc: Path
    gnss: Path
    gyro: Path | None

    def all(self) -> list[Path]:
        return [p for p in (self.acc, self.gnss, self.gyro) if p is not None]


def _kind(path: Path) -> str | None:
    for kind, pattern in _KINDS.items():
        if pattern.search(path.stem):
            return kind
    return None


def _ride_name(path: Path) -> str:
    return (
        re.sub(
            r"[_\-. ]?(acc|accel|accelerometer|accelerations?|gnss|gps|location|position|gyro|gyroscope)$",
            "",
            path.stem,
            flags=re.I,
        )
        or path.stem
    )


def ride_files(ride: str | Path | Sequence[str | Path]) -> RideFiles:
    """The files of ``ride``: a folder holding ``*_Acc.csv`` and ``*_GNSS.csv`` (``*_Gyro.csv``
    optional), or those files given one by one."""
    items = [Path(ride)] if isinstance(ride, (str, Path)) else [Path(p) for p in ride]
    if not items:
        raise ParameterError(
            "a ride needs its folder or its files", "ride", "nothing", "a folder with *_Acc.csv and *_GNSS.csv"
        )
    if len(items) == 1 and items[0].is_dir():
        folder = items[0]
        candidates = sorted(p for p in folder.iterdir() if p.is_file() and p.suffix.lower() in _SUFFIXES)
        name = folder.name
    else:
        for p in items:
            if not p.is_file():
                raise ParameterError(
                    f"ride file {p} does not exist (give the ride's folder or its files)",
                    "ride",
                    str(p),
                    "existing files",
                )
        candidates = items
        name = _ride_name(items[0])
    found: dict[str, list[Path]] = {k: [] for k in _KINDS}
    for p in candidates:
        kind = _kind(p)
        if kind is not None:
            found[kind].append(p)
    where = f"in {items[0]}" if len(items) == 1 and items[0].is_dir() else f"among {', '.join(str(p) for p in items)}"
    for kind, label in (("acc", "accelerometer (*_Acc.csv)"), ("gnss", "GNSS (*_GNSS.csv)")):
        if not found[kind]:
            raise ParameterError(
                f"no {label} file {where}: a ride needs its accelerations and its GNSS fixes",
                "ride",
                str(items[0]),
                f"a {label} file",
            )
    for kind in _KINDS:
        if len(found[kind]) > 1:
            raise ParameterError(
                f"more than one {kind} file {where} ({', '.join(p.name for p in found[kind])}): give one ride's files",
                "ride",
                str(items[0]),
                "one ride",
            )
    return RideFiles(name, found["acc"][0], found["gnss"][0], found["gyro"][0] if found["gyro"] else None)
