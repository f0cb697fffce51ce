"""`escooter road` and the `--road iso8608:...` syntax; bad input names parameter, file and row."""

from __future__ import annotations

import numpy as np
import pytest

import escooter_rs as es
from escooter_rs.cli.main import main


def read(path):
    with open(path) as f:
        assert f.readline().strip() == "x_m,h_m"
    return np.loadtxt(path, delimiter=",", skiprows=1)


def test_road_command_writes_the_realisation(tmp_path, capsys):
    out = tmp_path / "road.csv"
    assert (
        main(["road", "--road", "iso8608:B", "--length-m", "300", "--dx-m", "0.005", "--seed", "1", "--out", str(out)])
        == 0
    )
    data = read(out)
    x, h = es.Iso8608Road("B").sample(300.0, 0.005, seed=1)
    assert data.shape == (60001, 2)
    assert np.allclose(data[:, 0], x) and np.allclose(data[:, 1], h, rtol=1e-9, atol=1e-13)
    assert "class from the profile: B" in capsys.readouterr().out


def test_paper_convention_and_explicit_phi0(tmp_path):
    iso, paper = tmp_path / "iso.csv", tmp_path / "paper.csv"
    common = ["--length-m", "100", "--dx-m", "0.01", "--seed", "2"]
    assert main(["road", "--road", "iso8608:phi0=2e-6,w=2", *common, "--out", str(iso)]) == 0
    assert main(["road", "--road", "iso8608:phi0=2e-6,w=2", *common, "--convention", "paper", "--out", str(paper)]) == 0
    # Same phases, amplitudes sqrt(2π) apart: the profiles are proportional.
    assert np.allclose(read(iso)[:, 1], np.sqrt(2 * np.pi) * read(paper)[:, 1], rtol=1e-9, atol=1e-14)


def test_obstacle_and_combined_roads(tmp_path):
    out = tmp_path / "b.csv"
    assert main(["road", "--road", "obstacle:B,x=1.0", "--length-m", "2", "--dx-m", "0.001", "--out", str(out)]) == 0
    d = read(out)
    assert d[:, 1].max() == pytest.approx(0.010) and d[d[:, 0] < 0.999, 1].max() == 0.0
    road = es.parse_road("iso8608:C,seed=4,n=256+obstacle:A,x=3")
    assert len(road.extra_items) == 1 and len(road.obstacles) == 1
    x, h = es.sample_road(road, 5.0, 0.01)
    hr, _ = es.Iso8608Road("C", n_sines=256).evaluate(x, seed=4)
    assert np.allclose(h, hr + es.obstacle("A", 3.0).height_m(x), atol=1e-12)


def test_simulate_command_accepts_random_roads(tmp_path):
    out = tmp_path / "run.csv"
    assert (
        main(
            [
                "simulate",
                "--speed-kmh",
                "15",
                "--road",
                "iso8608:A,n=256+obstacle:C,x=2",
                "--duration-s",
                "0.3",
                "--out",
                str(out),
            ]
        )
        == 0
    )
    assert out.exists()


@pytest.mark.parametrize(
    "spec, parameter",
    [
        ("iso8608:Z", "road_class"),
        ("iso8608:B,n=0", "n_sines"),
        ("iso8608:B,omega_min=20,omega_max=10", "omega_max_rad_per_m"),
        ("iso8608:B,convention=other", "convention"),
        ("iso8608:B,foo=1", "road"),
        ("iso8608:phi0=-1", "phi0_m3"),
    ],
)
def test_bad_random_road_specs_name_the_parameter(spec, parameter):
    with pytest.raises(es.ParameterError) as e:
        es.parse_road(spec)
    assert e.value.parameter == parameter
    assert main(["road", "--road", spec, "--length-m", "1"]) == 2


@pytest.mark.parametrize(
    "kw, parameter",
    [
        ({"length_m": 0.0}, "length_m"),
        ({"length_m": -1.0}, "length_m"),
        ({"dx_m": 0.0}, "dx_m"),
        ({"dx_m": float("nan")}, "dx_m"),
    ],
)
def test_bad_lengths_and_spacings(kw, parameter):
    args = {"length_m": 10.0, "dx_m": 0.1, **kw}
    with pytest.raises(es.ParameterError) as e:
        es.Iso8608Road("B").sample(**args)
    assert e.value.parameter == parameter
    with pytest.raises(ValueError):
        es.Iso8608Road("Q").sample(10.0, 0.1)


def test_profile_csv_errors_name_file_and_row(tmp_path):
    p = tmp_path / "p.csv"
    p.write_text("x_m,h_m\n0,0\n0.1,0.001\n0.1,0.002\n")
    with pytest.raises(es.RecordingFormatError) as e:
        es.parse_road(f"profile:{p}")
    assert e.value.row == 4 and e.value.file == str(p) and e.value.column == "x_m"
    p.write_text("x_m,h_m\n0,0\n0.1,nan\n")
    with pytest.raises(es.RecordingFormatError) as e:
        es.parse_road(f"profile:{p}")
    assert e.value.row == 3 and e.value.column == "h_m"
