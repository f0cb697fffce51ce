"""OpenCRG roads: sections of generated CRG files in every data format, refusals,
and a cross-check against ASAM's C library (pycrg) where it is installed."""

from __future__ import annotations

import os
import sys
from pathlib import Path

import numpy as np
import pytest

import escooter_rs as es
from escooter_rs.cli.main import main
from escooter_rs.road import parse_road, read_profile_csv
from escooter_rs.road.crg import read_crg_section

pytest.importorskip("pyopencrg")
pycrg = pytest.importorskip("pycrg")

DU = 0.01
V = np.linspace(-1.0, 1.0, 21)
U = 100.0 + DU * np.arange(1201)


def surface(u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Heights linear in v between long sections (OpenCRG interpolates linearly in v)."""
    uu, vv = np.meshgrid(u - u[0], v, indexing="ij")
    return 0.005 * np.sin(2 * np.pi * uu / 0.7) + 0.002 * vv + 0.001 * np.cos(2 * np.pi * uu / 0.23) * vv


def _write(path: Path, fmt: str, **kw: object) -> Path:
    pycrg.write(str(path), surface(U, V), DU, V, u0=U[0], fmt=fmt, **kw)  # type: ignore[arg-type]
    return path


@pytest.mark.parametrize("fmt, tol", [("KRBI", 2e-9), ("KDBI", 1e-12), ("LRFI", 1e-7), ("LDFI", 1e-12)])
@pytest.mark.parametrize("v", [0.0, 0.35, -0.8])
def test_section_equals_the_surface_in_every_data_format(tmp_path: Path, fmt: str, tol: float, v: float) -> None:
    p = _write(tmp_path / f"s_{fmt}.crg", fmt)
    sec = read_crg_section(p, v)
    expect = surface(U, np.array([v]))[:, 0]
    np.testing.assert_allclose(sec.profile.x_m, U - U[0], atol=1e-9)
    np.testing.assert_allclose(sec.profile.h_m, expect, atol=tol)
    assert sec.u_range_m == pytest.approx((U[0], U[-1])) and sec.v_range_m == pytest.approx((-1.0, 1.0))


def test_the_official_c_library_reads_the_same_section(tmp_path: Path) -> None:
    p = _write(tmp_path / "slope.crg", "KDBI", slope=0.02)
    sec = read_crg_section(p, 0.35)
    with pycrg.RoadSurface.open(str(p)) as road:
        z = road.uv_to_z_many(U, np.full_like(U, 0.35))
    np.testing.assert_allclose(sec.profile.h_m, z, atol=1e-12)
    # The reference line's 2 % slope is part of the heights, and said so.
    assert sec.profile.h_m[-1] - sec.profile.h_m[0] == pytest.approx(
        0.02 * (U[-1] - U[0]) + (surface(U, np.array([0.35]))[-1, 0] - surface(U, np.array([0.35]))[0, 0]), abs=1e-9
    )
    assert any("slope" in n for n in sec.notes)


def test_crg_kind_of_the_road_syntax(tmp_path: Path) -> None:
    p = _write(tmp_path / "r.crg", "KRBI")
    road = parse_road(f"crg:{p},v=0.35")
    x = np.linspace(0, 11.9, 500)
    np.testing.assert_allclose(road.height_m(x), np.interp(x, U - U[0], surface(U, np.array([0.35]))[:, 0]), atol=2e-9)
    # Joins other kinds with +.
    both = parse_road(f"crg:{p}+obstacle:B,x=5")
    assert len(both.profiles) == 1 and len(both.obstacles) == 1
    with pytest.raises(es.ParameterError):
        parse_road(f"crg:{p},w=0.3")


def test_cli_road_out_and_classify(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    p = _write(tmp_path / "r.crg", "LDFI")
    out = tmp_path / "profile.csv"
    assert main(["road", "--road", f"crg:{p},v=0.35", "--out", str(out)]) == 0
    prof = read_profile_csv(out)
    np.testing.assert_allclose(prof.h_m, surface(U, np.array([0.35]))[:, 0], atol=1e-9)
    assert "section v = 0.35 m" in capsys.readouterr().out
    assert main(["road", "--classify", str(out)]) == 0
    assert "ISO 8608 class" in capsys.readouterr().out


def test_simulate_over_a_crg_road(tmp_path: Path) -> None:
    p = _write(tmp_path / "r.crg", "KRBI")
    m = es.preset("cano2024")
    r = es.simulate(m, parse_road(f"crg:{p}"), speed_kmh=10, duration_s=2.0, front_start_x_m=1.0)
    # The front contact's road channel is the section under it.
    x_front = 1.0 + 10 / 3.6 * r.t_s
    np.testing.assert_allclose(
        r["front_road_h_m"], np.interp(x_front, U - U[0], surface(U, np.array([0.0]))[:, 0]), atol=1e-8
    )


def test_refusals_name_the_file_and_the_fix(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    p = _write(tmp_path / "r.crg", "KRBI")
    with pytest.raises(es.RecordingFormatError, match="outside the surface") as e:
        read_crg_section(p, 1.5)
    assert e.value.file == str(p)
    bad = tmp_path / "truncated.crg"
    bad.write_bytes(p.read_bytes()[:-123])
    with pytest.raises(es.RecordingFormatError) as e2:
        read_crg_section(bad, 0.0)
    assert e2.value.file == str(bad) and "OpenCRG" in str(e2.value)
    with pytest.raises(es.RecordingFormatError, match="no such CRG file"):
        read_crg_section(tmp_path / "nope.crg")
    # Missing heights at a border: the section there is refused, naming where the data are complete.
    z = surface(U, V)
    z[:, :3] = np.nan
    holes = tmp_path / "holes.crg"
    pycrg.write(str(holes), z, DU, V, u0=U[0], fmt="KDBI")
    with pytest.raises(es.RecordingFormatError, match="v = -0.7 to 1 m"):
        read_crg_section(holes, -0.95)
    assert read_crg_section(holes, 0.0).profile.h_m.size == U.size
    # Without the optional reader: a one-line message with the install command.
    monkeypatch.setitem(sys.modules, "pyopencrg", None)
    from escooter_rs.errors import MissingDependencyError

    with pytest.raises(MissingDependencyError, match=r"pip install 'escooter_rs\[crg\]'"):
        read_crg_section(p)


SAMPLE = os.environ.get("ESCOOTER_CRG_SAMPLE")


@pytest.mark.skipif(not SAMPLE, reason="set ESCOOTER_CRG_SAMPLE to ASAM's belgian_block.crg (not shipped: its licence)")
def test_asam_belgian_block_sample() -> None:
    sec = read_crg_section(SAMPLE, 0.0)  # type: ignore[arg-type]
    with pycrg.RoadSurface.open(str(SAMPLE)) as road:
        z = road.uv_to_z_many(np.asarray(sec.profile.x_m) + sec.u_range_m[0], np.zeros(sec.profile.x_m.size))
    np.testing.assert_allclose(sec.profile.h_m, z, atol=1e-12)
    # A rough surface: ISO 8608 class E or rougher (F at v = 0, E at v = 0.5 m).
    assert es.classify(sec.profile.x_m, sec.profile.h_m)[0] in ("E", "F", "G", "H")
