"""The three-axis reader refuses damage cleanly: byte-level mutations of phone exports (short ones
read cell by cell, long ones by the fast path) give a recording or a RecordingFormatError /
ParameterError naming the file or the parameter, never another exception."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from escooter_rs.errors import EscooterError, RecordingFormatError
from escooter_rs.recording import read_triaxial, triaxial_comfort
from reference.byte_mutations import mutated
from reference.phone_format import phone_ride, write_phone_acc


def _seed(tmp: Path, name: str, n_s: float, **kw: object) -> bytes:
    return write_phone_acc(tmp / f"{name}.csv", phone_ride(n_s, 100.0, seed=13), **kw).read_bytes()  # type: ignore[arg-type]


def _seeds() -> dict[str, bytes]:
    import tempfile

    with tempfile.TemporaryDirectory() as d:
        tmp = Path(d)
        return {
            "short_phone": _seed(tmp, "a", 1.0),
            "long_phone": _seed(tmp, "b", 5.0),
            "long_clock_tab": _seed(tmp, "c", 5.0, time="clock", sep="\t", trailing=False),
            "short_epoch_comma": _seed(tmp, "d", 1.0, time="epoch_s", sep=",", trailing=False, preamble=False),
        }


SEEDS = _seeds()


def _read_and_evaluate(file: str, data: bytes) -> None:
    try:
        rec = read_triaxial(file, data=data)
        res = triaxial_comfort(rec)
    except RecordingFormatError as e:
        assert e.file == file and str(e).startswith(file), e
        return
    except EscooterError as e:  # a clean refusal that must name its parameter
        assert getattr(e, "parameter", None), e
        return
    assert rec.acc_ms2.shape[1] == 3 and np.all(np.isfinite(rec.acc_ms2)) and rec.rate_hz > 0
    assert math.isfinite(res.vertical.a_w_ms2) and math.isfinite(res.a_v_ms2)


@settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(mutated(SEEDS))
def test_mutated_phone_exports_give_a_recording_or_a_clean_error(case: tuple[str, bytes]) -> None:
    name, data = case
    _read_and_evaluate(f"fuzz_{name}.csv", data)


@settings(max_examples=100, deadline=None)
@given(st.binary(max_size=400))
def test_random_bytes_never_raise_anything_else(data: bytes) -> None:
    _read_and_evaluate("junk.csv", data)
