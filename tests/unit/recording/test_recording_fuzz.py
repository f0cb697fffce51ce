"""Fuzzing the recording readers: random byte-level mutations of valid files
must give a Recording or a clean RecordingFormatError naming the file (and a line or byte),
never another exception."""

from __future__ import annotations

import math

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from escooter_rs.errors import EscooterError, RecordingFormatError
from escooter_rs.recording import read_recording
from escooter_rs.road import read_profile_csv
from reference.byte_mutations import mutated

FS = 200.0
_t = np.arange(60) / FS
_a = np.sin(2 * np.pi * 7 * _t)
SEEDS = {
    "comma": ("t_s,deck_az\n" + "".join(f"{t:.3f},{a:.5f}\n" for t, a in zip(_t, _a))).encode(),
    "semicolon_comma": (
        "Device: phone\n\ntime (ms);az (g)\n"
        + "".join(f"{t * 1e3:.0f};{a / 9.81:.5f}\n".replace(".", ",") for t, a in zip(_t, _a))
    ).encode(),
    "clock_bom": b"\xef\xbb\xbf"
    + (
        "time\tdeck_az\n"
        + "".join(f"12:00:{int(t):02d}:{round((t % 1) * 1000):03d}\t{a:.5f}\n" for t, a in zip(_t, _a))
    ).encode(),
}


def _check_error(e: RecordingFormatError, file: str) -> None:
    assert e.file == file
    msg = str(e)
    assert msg.startswith(file)
    assert (
        "line" in msg
        or "byte" in msg
        or e.row is not None
        or "column" in msg
        or "empty" in msg
        or "no data" in msg
        or "give" in msg
    )


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(mutated(SEEDS))
def test_mutated_recordings_give_a_recording_or_a_clean_error(case: tuple[str, bytes]) -> None:
    name, data = case
    file = f"fuzz_{name}.csv"
    try:
        rec = read_recording(file, None, data=data)
    except RecordingFormatError as e:
        _check_error(e, file)
        return
    except EscooterError as e:  # a ParameterError is a clean refusal too, but must name its parameter
        assert getattr(e, "parameter", None), e
        return
    assert rec.a_ms2.size >= 1 and np.all(np.isfinite(rec.a_ms2)) and math.isfinite(rec.fs_hz) and rec.fs_hz > 0


@settings(max_examples=150, deadline=None)
@given(st.binary(max_size=300))
def test_random_bytes_never_raise_anything_else(data: bytes) -> None:
    try:
        read_recording("junk.csv", None, data=data, fs_hz=100.0)
    except RecordingFormatError as e:
        _check_error(e, "junk.csv")


@settings(max_examples=150, deadline=None)
@given(mutated(SEEDS))
def test_mutated_profiles_give_a_clean_error(case: tuple[str, bytes]) -> None:
    import tempfile
    from pathlib import Path

    _, data = case
    p = Path(tempfile.mkdtemp()) / "profile.csv"
    p.write_bytes(b"x_m,h_m\n" + data.split(b"\n", 1)[-1])
    try:
        read_profile_csv(p)
    except RecordingFormatError as e:
        assert e.file == str(p)
