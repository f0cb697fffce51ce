"""Measured road surfaces in ASAM OpenCRG (``.crg``): the longitudinal section a wheel rolls along.

The file is read by a maintained OpenCRG reader, ``pyopencrg`` (the ``crg`` extra; pure
Python, all four data formats KRBI/KDBI/LRFI/LDFI, files checked when read). It was
checked against ASAM's own C library (through ``pycrg``) on ASAM's Belgian-block sample:
with the file's and OpenCRG's default modifiers applied, both give the same heights to the
last bit; on a copy whose binary block had lost bytes, ``pycrg`` returned heights of 1e37 m
without a word, ``pyopencrg`` refused the file (docs/roads.md).

The section at lateral offset v (m, left positive, as OpenCRG's v) is sampled at the file's
own u increment, ``z(u, v)`` as OpenCRG evaluates it (modifiers applied: the reference
line's slope and banking are in z), and becomes a profile ``x_m = u − u_start``. The planar
model ignores the reference line's curvature: x is the arc length along it.
"""

from __future__ import annotations

import logging
import math
import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import ParameterError, RecordingFormatError
from .profile import Profile

__all__ = ["CrgSection", "read_crg_section", "crg_from_spec"]

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class CrgSection:
    """A longitudinal section of a CRG surface and what was done to get it."""

    profile: Profile
    file: str
    v_m: float
    u_range_m: tuple[float, float]
    v_range_m: tuple[float, float]
    u_increment_m: float
    notes: tuple[str, ...]


def _reader():  # type: ignore[no-untyped-def]
    from .._extras import require

    return require("pyopencrg", "reading OpenCRG files (crg:FILE.crg)")


def read_crg_section(path: str | Path, v_m: float = 0.0) -> CrgSection:
    """The longitudinal section of the CRG file ``path`` at lateral offset ``v_m`` (see the module doc).

    Refused (:class:`RecordingFormatError` naming the file) when the file is unreadable or fails
    OpenCRG's checks, when ``v_m`` is outside the surface, or when the section is not finite.
    """
    crg = _reader()
    file = str(path)
    if not (isinstance(v_m, (int, float)) and math.isfinite(v_m)):
        raise ParameterError(
            f"invalid road option v = {v_m!r}: must be a finite lateral offset in m", "v", repr(v_m), "finite (m)"
        )
    if not Path(path).is_file():
        raise RecordingFormatError(f"{file}: no such CRG file", file, None, None)
    try:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            raw = crg.read(file, apply_mods=False)
            road = crg.read(file, apply_mods=True)
    except Exception as e:  # the reader's own errors: CrgCheckError, ValueError, OSError, ...
        reason = " ".join(str(e).split())
        raise RecordingFormatError(f"{file}: not a readable OpenCRG file: {reason}", file, None, None) from None
    notes = ["OpenCRG file read by pyopencrg (modifiers applied, as OpenCRG evaluates z)"]
    notes += [f"reader warning: {' '.join(str(w.message).split())}" for w in caught]
    v_lo, v_hi = float(road.v_min), float(road.v_max)
    if not (v_lo - 1e-9 <= v_m <= v_hi + 1e-9):
        raise RecordingFormatError(
            f"{file}: lateral offset v = {v_m:g} m is outside the surface (v from {v_lo:g} to {v_hi:g} m); give v= "
            "inside it",
            file,
            "v",
            None,
        )
    u = np.asarray(road.u, dtype=float)
    z = np.asarray(road.uv_to_z(u, np.full_like(u, float(v_m))), dtype=float)
    bad = np.flatnonzero(~np.isfinite(z))
    if bad.size:
        raise RecordingFormatError(
            f"{file}: the section at v = {v_m:g} m has {bad.size} missing heights (first at u = {u[bad[0]]:g} m); "
            "choose another v",
            file,
            "v",
            None,
        )
    if np.max(np.abs(z)) > 1e3:
        raise RecordingFormatError(
            f"{file}: heights up to {np.max(np.abs(z)):.3g} m at v = {v_m:g} m: not a road surface (corrupt data?)",
            file,
            "v",
            None,
        )
    z_raw = (
        np.asarray(raw.uv_to_z(u, np.full_like(u, float(v_m)), grid_only=True), dtype=float)
        if hasattr(raw, "uv_to_z")
        else z
    )
    filled = int(np.count_nonzero(~np.isfinite(z_raw)))
    if filled:
        # OpenCRG fills missing heights by its default rule; a section made of filled values is
        # not a measurement, so it is refused (never silently a fabricated road).
        grid = np.asarray(raw.z, dtype=float)
        complete = np.asarray(raw.v, dtype=float)[~np.isnan(grid).any(axis=0)]
        where = (
            f"long sections with no missing heights lie at v = {complete.min():g} to {complete.max():g} m"
            if complete.size
            else "no long section is complete"
        )
        raise RecordingFormatError(
            f"{file}: {filled} of {u.size} heights of the section at v = {v_m:g} m are missing in the file "
            f"(OpenCRG would fill them by its default rule); {where}: choose v there",
            file,
            "v",
            None,
        )
    straight = bool(road.is_straight()) if callable(getattr(road, "is_straight", None)) else True
    if not straight:
        notes.append("the reference line is curved: the planar model takes the section along its arc length u")
    slope = np.asarray(getattr(road, "slope", np.zeros(1)), dtype=float)
    if np.any(slope != 0):
        notes.append(
            f"the reference line's slope ({np.min(slope) * 100:.2g} % to {np.max(slope) * 100:.2g} %) is part of the "
            "heights"
        )
    notes.append(f"section v = {v_m:g} m, u {u[0]:g}-{u[-1]:g} m every {float(road.u_inc):g} m, as x_m = u - {u[0]:g}")
    for n in notes:
        log.info("%s: %s", file, n)
    prof = Profile(u - u[0], z, source=f"crg:{file},v={v_m:g}")
    return CrgSection(
        prof, file, float(v_m), (float(u[0]), float(u[-1])), (v_lo, v_hi), float(road.u_inc), tuple(notes)
    )


def crg_from_spec(rest: str, spec: str) -> CrgSection:
    """The section a ``crg:FILE.crg[,v=M]`` road string names (``rest`` follows ``crg:``)."""
    file, v = rest, 0.0
    head, sep, tail = rest.rpartition(",")
    if sep and "=" in tail:
        key, _, val = tail.partition("=")
        if key.strip() != "v":
            raise ParameterError(
                f"invalid road {spec!r}: unknown option {key.strip()!r} (allowed: v)",
                "road",
                spec,
                "crg:FILE.crg[,v=M]",
            )
        try:
            v = float(val)
        except ValueError:
            raise ParameterError(
                f"invalid road {spec!r}: v={val!r} is not a number", "v", repr(val), "a lateral offset in m"
            ) from None
        file = head
    if not file.strip():
        raise ParameterError(
            f"invalid road {spec!r}: crg needs a file (crg:FILE.crg[,v=M])", "road", spec, "crg:FILE.crg[,v=M]"
        )
    return read_crg_section(file.strip(), v)
