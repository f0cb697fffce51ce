"""The GNSS reader: the logger's layout, fixes without a position dropped and counted, bad files named."""

from __future__ import annotations

import numpy as np
import pytest

from escooter_rs.errors import RecordingFormatError
from escooter_rs.ride.gnss import read_gnss

HEADER = (
    "TimestampGNSS [ns]; UTC time [ms]; Lat [deg]; Lon [deg]; Height [m]; Speed [m/s]; Heading [deg]; Hor Acc [m]\n"
)


def _row(t_ns: int, lat: str, lon: str, v: str) -> str:
    return f"{t_ns};1630095664000;{lat};{lon};1400.0;{v};10.0;3.0;\n"


def test_reads_the_loggers_layout_and_drops_fixes_without_a_position(tmp_path):
    p = tmp_path / "r_GNSS.csv"
    rows = [
        _row(687910168744143, "40.244720230000", "-111.641419240000", "0.18"),
        _row(687911168743779, "", "", "0.20"),  # no position
        _row(687912168743466, "0", "0", "0.5"),  # the logger's "no fix"
        _row(687913168743466, "40.244696080000", "-111.641352670000", "0.58"),
        _row(687914168743466, "40.2447", "-111.6413", "1.5"),
    ]
    p.write_text(HEADER + "".join(rows))
    g = read_gnss(p)
    assert g.t_s.size == 3 and g.n_dropped == 2
    # ns on the boot clock -> s, same clock (no epoch, no offset).
    assert g.t_s[0] == pytest.approx(687910.168744143, abs=1e-6)
    np.testing.assert_allclose(np.diff(g.t_s), [3.0, 1.0], atol=1e-6)
    np.testing.assert_allclose(g.speed_mps, [0.18, 0.58, 1.5])
    assert g.has_speed
    assert any("2 of 5 GNSS fixes have no position" in n for n in g.notes)


def test_speed_in_kmh_is_converted(tmp_path):
    p = tmp_path / "g.csv"
    p.write_text("time [s],lat,lon,speed [km/h]\n0,40,-111,36\n1,40.0001,-111,36\n")
    g = read_gnss(p)
    np.testing.assert_allclose(g.speed_mps, [10.0, 10.0])
    np.testing.assert_allclose(g.t_s, [0.0, 1.0])


@pytest.mark.parametrize(
    ("text", "said"),
    [
        ("", "is empty"),
        (HEADER, "has a header and no fixes"),
        (HEADER + _row(1, "", "", "0") + _row(2, "0", "0", "0"), "0 fixes with a position"),
    ],
)
def test_broken_files_are_refused_naming_the_file(tmp_path, text, said):
    p = tmp_path / "broken_GNSS.csv"
    p.write_text(text)
    with pytest.raises(RecordingFormatError, match=said) as e:
        read_gnss(p)
    assert str(p) in str(e.value)
