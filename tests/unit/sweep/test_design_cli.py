"""``escooter sweep``: runs a TOML spec, writes chunks, resumes, refuses bad input."""

from __future__ import annotations

import pytest

from escooter_rs.cli.main import main

pytest.importorskip("pyarrow")
pd = pytest.importorskip("pandas")

SPEC = """
[study]
n_realisations = 2
length_m = 20.0
batch_points = 2
speeds_kmh = [15, 25]
[road]
phi0_m3 = 2e-6
n_sines = 64
[factors]
frame_mass_kg = { reference = 6.961, percent = [-50, 100] }
frame_cog_z_m = { reference = 0.172, percent = [-50, 50] }
frame_iyy_origin_kgm2 = [0.677, 1.354]
"""


def test_sweep_command_writes_resumes_and_reports(tmp_path, capsys) -> None:
    spec = tmp_path / "s.toml"
    spec.write_text(SPEC)
    out = tmp_path / "r.parquet"
    assert main(["sweep", str(spec), "--out", str(out), "--max-chunks", "1"]) == 0
    assert "incomplete" in capsys.readouterr().err
    assert main(["sweep", str(spec), "--out", str(out)]) == 2  # exists: needs --resume
    assert "--resume" in capsys.readouterr().err
    assert main(["sweep", str(spec), "--out", str(out), "--resume"]) == 0
    text = capsys.readouterr().out
    assert "3 chunk(s) computed, 1 reused" in text and "1 failed point(s)" in text
    # 14 usable rows cannot carry the 15-term surface: said, not fatal.
    assert "no response surface" in text
    df = pd.read_parquet(out)
    assert len(df) == 8 * 2 and (df.status == "failed").sum() == 2


def test_sweep_command_refuses_bad_specs_and_dead_schedulers(tmp_path, capsys) -> None:
    bad = tmp_path / "b.toml"
    bad.write_text("[factors]\nframe_mas_kg = [1.0, 2.0]\n")
    assert main(["sweep", str(bad), "--out", str(tmp_path / "o")]) == 2
    assert "unknown factor" in capsys.readouterr().err
    spec = tmp_path / "s.toml"
    spec.write_text(SPEC)
    assert (
        main(
            [
                "sweep",
                str(spec),
                "--out",
                str(tmp_path / "o"),
                "--scheduler",
                "tcp://127.0.0.1:9",
                "--connect-timeout-s",
                "1",
            ]
        )
        == 2
    )
    assert "did not answer" in capsys.readouterr().err
    assert not (tmp_path / "o").exists()
