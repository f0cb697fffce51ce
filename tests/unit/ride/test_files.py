"""A ride's files: found in its folder or given one by one, told apart by their names."""

from __future__ import annotations

import re

import pytest

from escooter_rs.errors import ParameterError
from escooter_rs.ride.files import ride_files


def _touch(folder, *names):
    folder.mkdir(parents=True, exist_ok=True)
    for n in names:
        (folder / n).write_text("x\n")


def test_folder_and_files_give_the_same_ride(tmp_path):
    d = tmp_path / "20210827_142100"
    _touch(d, "20210827_142100_Acc.csv", "20210827_142100_GNSS.csv", "20210827_142100_Gyro.csv", "notes.txt")
    f = ride_files(d)
    assert (
        f.name == "20210827_142100"
        and f.acc.name.endswith("_Acc.csv")
        and f.gnss.name.endswith("_GNSS.csv")
        and f.gyro is not None
    )
    g = ride_files([d / "20210827_142100_GNSS.csv", d / "20210827_142100_Acc.csv"])
    assert (g.acc, g.gnss, g.gyro) == (f.acc, f.gnss, None) and g.name == "20210827_142100"


@pytest.mark.parametrize(
    ("names", "said"),
    [
        (("r_GNSS.csv",), "no accelerometer (*_Acc.csv) file"),
        (("r_Acc.csv",), "no GNSS (*_GNSS.csv) file"),
        (("a_Acc.csv", "b_Acc.csv", "a_GNSS.csv"), "more than one acc file"),
    ],
)
def test_a_ride_without_its_files_or_with_two_is_refused(tmp_path, names, said):
    d = tmp_path / "r"
    _touch(d, *names)
    with pytest.raises(ParameterError, match=re.escape(said)) as e:
        ride_files(d)
    assert str(d) in str(e.value)


def test_a_missing_file_is_named(tmp_path):
    with pytest.raises(ParameterError, match="does not exist"):
        ride_files([tmp_path / "x_Acc.csv", tmp_path / "x_GNSS.csv"])
