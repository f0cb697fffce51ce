"""Case reading for the diagnosis: bad input gives errors naming the file and the field; partial cases load."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest

from escooter_rs import RecordingFormatError
from escooter_rs.diagnosis import load_case
from reference.paths import shared_or_packaged

EX = shared_or_packaged("ex04", "m08")


@pytest.fixture
def case(tmp_path: Path) -> Path:
    dst = tmp_path / "ex04"
    shutil.copytree(EX, dst)
    for p in dst.iterdir():
        p.chmod(0o644)
    return dst


def edit_json(case: Path, fn) -> None:
    p = case / "case.json"
    d = json.loads(p.read_text())
    fn(d)
    p.write_text(json.dumps(d))


def test_example_loads() -> None:
    c = load_case(EX)
    assert [r.id for r in c.runs] == ["run1", "run2", "run3"]
    assert c.channels == ["front_hub_az", "rear_hub_az", "deck_az", "handlebar_az"]
    # Against the files themselves: the rate case.json declares and the data rows of run1's CSV.
    meta = json.loads((EX / "case.json").read_text())["runs"][0]
    rows = [line for line in (EX / meta["data"]).read_text().splitlines()[1:] if line.strip()]
    assert c.runs[0].sample_rate_hz == meta["sample_rate_hz"] and c.runs[0].n_samples == len(rows)


def test_missing_case_json(case: Path) -> None:
    (case / "case.json").unlink()
    with pytest.raises(RecordingFormatError, match="case.json"):
        load_case(case)


def test_unknown_schema(case: Path) -> None:
    edit_json(case, lambda d: d.update(schema="escooter-case/9"))
    with pytest.raises(RecordingFormatError, match=r"`schema`.*unknown schema") as e:
        load_case(case)
    assert e.value.column == "schema" and e.value.file.endswith("case.json")


def test_missing_baseline_field(case: Path) -> None:
    edit_json(case, lambda d: d["baseline"]["tire_rear"].pop("k_n_per_m"))
    with pytest.raises(RecordingFormatError, match=r"baseline\.tire_rear\.k_n_per_m"):
        load_case(case)


def test_missing_run_file(case: Path) -> None:
    (case / "run2.csv").unlink()
    with pytest.raises(RecordingFormatError, match="run2.csv"):
        load_case(case)


def test_nan_sample_names_row_and_column(case: Path) -> None:
    p = case / "run1.csv"
    lines = p.read_text().splitlines()
    cells = lines[10].split(",")
    cells[3] = "nan"
    lines[10] = ",".join(cells)
    p.write_text("\n".join(lines) + "\n")
    with pytest.raises(RecordingFormatError, match=r"run1.csv: row 11, column deck_az.*not finite") as e:
        load_case(case)
    assert e.value.row == 11 and e.value.column == "deck_az"


def test_mismatched_row_length(case: Path) -> None:
    p = case / "run3.csv"
    lines = p.read_text().splitlines()
    lines[5] = lines[5].rsplit(",", 1)[0]
    p.write_text("\n".join(lines) + "\n")
    with pytest.raises(RecordingFormatError, match=r"run3.csv: row 6: 4 values, the header has 5"):
        load_case(case)


def test_road_not_covering_the_run(case: Path) -> None:
    p = case / "run1_road.csv"
    lines = p.read_text().splitlines()
    p.write_text("\n".join(lines[: len(lines) // 2]) + "\n")
    with pytest.raises(RecordingFormatError, match=r"run1_road.csv: column x_m: the road ends"):
        load_case(case)


def test_unknown_channel(case: Path) -> None:
    p = case / "run1.csv"
    text = p.read_text().replace("deck_az", "deck_accel", 1)
    p.write_text(text)
    with pytest.raises(RecordingFormatError, match=r"unknown column `deck_accel`"):
        load_case(case)


def test_absent_channel_is_a_partial_case(case: Path) -> None:
    p = case / "run2.csv"
    rows = [r.split(",") for r in p.read_text().splitlines()]
    p.write_text("\n".join(",".join(r[:4]) for r in rows) + "\n")  # drop handlebar_az
    c = load_case(case)
    assert "handlebar_az" not in c.runs[1].channels and "handlebar_az" in c.runs[0].channels
    assert any("handlebar_az" in w for w in c.warnings)


def test_cli_reports_bad_case(tmp_path: Path, capsys) -> None:
    from escooter_rs.cli.main import main

    assert main(["diagnose", str(tmp_path / "nope"), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert "escooter diagnose: error:" in err and "nope" in err


def test_cli_registered() -> None:
    from escooter_rs.cli.main import build_parser

    args = build_parser().parse_args(["diagnose", "CASE", "--out", "OUT"])
    assert args.case_dir == "CASE" and args.out == "OUT"
