"""Every reader of a user's file refuses damage cleanly: seeded byte-level mutations of a
model file, a road profile, a design spec and a case (its case.json, recording and road) give
either a result or an EscooterError naming the file, never another exception or a traceback.
"""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import escooter_rs as es
from escooter_rs.diagnosis import load_case
from escooter_rs.model_file import load_model, save_model
from escooter_rs.sweep.design import design_from_toml

SPEC = """[study]
preset = "cano2024"
n_realisations = 2
speeds_kmh = [10.0, 20.0]
length_m = 50.0

[road]
n_sines = 256

[factors]
frame_mass_kg = [6.0, 8.0]
"tire_front.k_n_per_m" = [1.2e5, 1.4e5]
"""

BASELINE = {
    "rider_model": "rigid",
    "rider": {"mass_kg": 74.3, "cog_x_m": 0.0, "cog_z_m": 0.7181, "iyy_cog_kgm2": 13.6},
    "frame": {"mass_kg": 6.97, "cog_x_m": 0.078, "cog_z_m": 0.17, "iyy_cog_kgm2": 1.12},
    "front_wheel": {"x_m": 0.399, "z_m": 0.06, "mass_kg": 3.6, "radius_m": 0.127},
    "rear_wheel": {"x_m": -0.391, "z_m": -0.06, "mass_kg": 1.0, "radius_m": 0.1},
    "tire_front": {"law": "linear", "contact": "bilateral", "k_n_per_m": 1.21e5, "c_ns_per_m": 104},
    "tire_rear": {"law": "linear", "contact": "bilateral", "k_n_per_m": 1.05e5, "c_ns_per_m": 96},
    "handlebar": {"x_m": 0.45, "z_m": 1.0},
}


def write_case(root: Path) -> Path:
    """A small, valid escooter-case/1 folder: one run of 200 samples at 500 Hz on flat ground."""
    root.mkdir(parents=True, exist_ok=True)
    meta = {
        "schema": "escooter-case/1",
        "name": "fuzz",
        "description": "flat ground",
        "baseline": BASELINE,
        "runs": [
            {
                "id": "run1",
                "data": "run1.csv",
                "road": "run1_road.csv",
                "speed_kmh": 10.0,
                "sample_rate_hz": 500.0,
                "front_wheel_start_x_m": 2.0,
                "duration_s": 0.4,
            }
        ],
    }
    (root / "case.json").write_text(json.dumps(meta, indent=1))
    t = np.arange(200) / 500.0
    rows = ["t_s,front_hub_az,rear_hub_az,deck_az,handlebar_az"] + [f"{ti:.4f},0.01,-0.02,0.0,0.03" for ti in t]
    (root / "run1.csv").write_text("\n".join(rows) + "\n")
    x = np.arange(0.0, 6.0, 0.002)
    (root / "run1_road.csv").write_text("x_m,h_m\n" + "\n".join(f"{xi:.3f},0" for xi in x) + "\n")
    return root


def mutate(data: bytes, edits: list[tuple[int, int, int]]) -> bytes:
    """Apply (kind, position, byte) edits: 0 = replace, 1 = insert, 2 = delete, 3 = truncate there."""
    b = bytearray(data)
    for kind, pos, value in edits:
        if not b:
            break
        i = pos % len(b)
        if kind == 0:
            b[i] = value
        elif kind == 1:
            b.insert(i, value)
        elif kind == 2:
            del b[i]
        else:
            del b[i:]
    return bytes(b)


EDITS = st.lists(st.tuples(st.integers(0, 3), st.integers(0, 10**6), st.integers(0, 255)), min_size=1, max_size=6)
FUZZ = settings(
    max_examples=60, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.function_scoped_fixture]
)


def assert_clean(call, path: Path) -> None:
    try:
        call()
    except es.EscooterError as e:
        assert (
            path.name in str(e)
            or (getattr(e, "file", None) and Path(e.file).name == path.name)
            or getattr(e, "parameter", None)
        ), str(e)


@FUZZ
@given(edits=EDITS, suffix=st.sampled_from([".json", ".toml"]))
def test_model_file_reader(tmp_path_factory: pytest.TempPathFactory, edits, suffix: str) -> None:
    d = tmp_path_factory.mktemp("model")
    good = save_model(es.preset("seed000"), d / f"m{suffix}")
    bad = d / f"bad{suffix}"
    bad.write_bytes(mutate(good.read_bytes(), edits))
    assert_clean(lambda: load_model(bad), bad)


@FUZZ
@given(edits=EDITS)
def test_profile_reader(tmp_path_factory: pytest.TempPathFactory, edits) -> None:
    d = tmp_path_factory.mktemp("profile")
    text = "x_m,h_m\n" + "\n".join(f"{x:.3f},{0.001 * np.sin(x):.6f}" for x in np.arange(0, 2, 0.01)) + "\n"
    bad = d / "road.csv"
    bad.write_bytes(mutate(text.encode(), edits))
    assert_clean(lambda: es.read_profile_csv(bad), bad)


@FUZZ
@given(edits=EDITS)
def test_design_spec_reader(tmp_path_factory: pytest.TempPathFactory, edits) -> None:
    d = tmp_path_factory.mktemp("spec")
    bad = d / "spec.toml"
    bad.write_bytes(mutate(SPEC.encode(), edits))
    assert_clean(lambda: design_from_toml(bad), bad)


@FUZZ
@given(edits=EDITS, which=st.sampled_from(["case.json", "run1.csv", "run1_road.csv"]))
def test_case_reader(tmp_path_factory: pytest.TempPathFactory, edits, which: str) -> None:
    root = write_case(tmp_path_factory.mktemp("case") / "c")
    target = root / which
    target.write_bytes(mutate(target.read_bytes(), edits))
    assert_clean(lambda: load_case(root), target)


def test_the_unmutated_files_read(tmp_path: Path) -> None:
    """The fuzz tests start from files that read: a mutation, not the base file, makes each error."""
    save_model(es.preset("seed000"), tmp_path / "m.toml")
    assert load_model(tmp_path / "m.toml") == es.preset("seed000")
    (tmp_path / "spec.toml").write_text(SPEC)
    assert design_from_toml(tmp_path / "spec.toml").n_points == 4
    case = load_case(write_case(tmp_path / "case"))
    assert case.runs[0].n_samples == 200


def test_a_non_utf8_byte_is_named(tmp_path: Path) -> None:
    root = write_case(tmp_path / "case")
    raw = (root / "case.json").read_bytes()
    (root / "case.json").write_bytes(raw[:40] + b"\xff" + raw[40:])
    with pytest.raises(es.RecordingFormatError, match=r"byte 40 \(line \d+, column \d+\) is 0xff"):
        load_case(root)
    shutil.rmtree(root)
    root = write_case(tmp_path / "case")
    raw = (root / "run1.csv").read_bytes()
    (root / "run1.csv").write_bytes(raw[:100] + b"\xe9" + raw[100:])
    with pytest.raises(es.RecordingFormatError, match=r"run1.csv: byte 100"):
        load_case(root)
