"""Incremental parquet chunks: an interrupted sweep resumes where it stopped,
loses nothing, and ends bit-identical to an uninterrupted one."""

from __future__ import annotations

import json

import numpy as np
import pytest

from escooter_rs.errors import ParameterError
from escooter_rs.sweep import Design, Factor, design_sweep, seed001_road
from escooter_rs.sweep.persist import read_results
from reference.tables import assert_identical

pytest.importorskip("pyarrow")


def design(**changes) -> Design:
    base = dict(
        factors=(
            Factor("frame_mass_kg", (3.4805, 6.961, 13.922)),
            Factor("frame_cog_z_m", (0.086, 0.258)),
            Factor("frame_iyy_origin_kgm2", (0.677, 2.031)),
        ),
        speeds_kmh=(10.0, 25.0),
        road=seed001_road(n_sines=96),
        n_realisations=3,
        length_m=20.0,
        batch_points=3,
        seed=5,
    )
    base.update(changes)
    return Design(**base)


class Stop(Exception):
    pass


def chunks(path) -> list[str]:
    return sorted(p.name for p in path.iterdir() if p.name.startswith("chunk-"))


def test_interrupted_sweep_resumes_and_equals_an_uninterrupted_run(tmp_path) -> None:
    d = design()
    assert d.n_batches == 4
    full = design_sweep(d, out=tmp_path / "full", progress=False)
    assert full.complete and full.chunks_computed == 4

    # Killed after the second chunk: the exception escapes, two chunks stay on disk.
    seen: list[int] = []

    def stop_after_two(done: int, total: int) -> None:
        seen.append(done)
        if len(seen) == 2:
            raise Stop

    with pytest.raises(Stop):
        design_sweep(d, out=tmp_path / "cut", progress=stop_after_two)
    assert chunks(tmp_path / "cut") == ["chunk-000000.parquet", "chunk-000001.parquet"]
    assert read_results(tmp_path / "cut").num_rows == 2 * 3 * 2
    # A half-written chunk from a kill mid-write is ignored and redone.
    (tmp_path / "cut" / ".chunk-000002.parquet.999.tmp").write_bytes(b"garbage")

    # Stopped again by max_chunks, then finished: only missing batches are computed.
    part = design_sweep(d, out=tmp_path / "cut", resume=True, max_chunks=1, progress=False)
    assert not part.complete and part.chunks_computed == 1 and part.chunks_reused == 2
    rest = design_sweep(d, out=tmp_path / "cut", resume=True, progress=False)
    assert rest.complete and rest.chunks_computed == 1 and rest.chunks_reused == 3
    assert_identical(rest.table, full.table)
    # Chunk by chunk too, and the in-memory run is the same table.
    for name in chunks(tmp_path / "full"):
        import pyarrow.parquet as pq

        assert_identical(pq.read_table(tmp_path / "cut" / name), pq.read_table(tmp_path / "full" / name))
    assert_identical(design_sweep(d, progress=False).table, full.table)
    # A resumed complete sweep computes nothing.
    again = design_sweep(d, out=tmp_path / "cut", resume=True, progress=False)
    assert again.chunks_computed == 0 and again.complete


def test_chunks_hold_seed_factors_figures_and_status(tmp_path) -> None:
    import pandas as pd

    d = design()
    design_sweep(d, out=tmp_path / "r.parquet", progress=False)
    df = pd.read_parquet(tmp_path / "r.parquet")  # the directory is a parquet dataset
    assert len(df) == d.n_points * 2
    assert set(df.seed) == {5} and set(df.n_realisations) == {3}
    for col in (
        "frame_mass_kg",
        "frame_cog_z_m",
        "frame_iyy_origin_kgm2",
        "deck_az_a_w_ms2_mean",
        "deck_az_a_w_ms2_ci95_hi",
        "front_dlc_mean",
        "rear_contact_loss_share_mean",
        "status",
        "error",
    ):
        assert col in df.columns
    failed = df[df.status == "failed"]
    assert len(failed) == 2 and failed.error.notna().all()
    manifest = json.loads((tmp_path / "r.parquet" / "_manifest.json").read_text())
    assert manifest["fingerprint"] == d.fingerprint() and manifest["design"]["seed"] == 5


def test_output_of_another_design_or_without_resume_is_refused(tmp_path) -> None:
    out = tmp_path / "o"
    design_sweep(design(), out=out, max_chunks=1, progress=False)
    with pytest.raises(ParameterError, match="resume"):
        design_sweep(design(), out=out, progress=False)
    with pytest.raises(ParameterError, match="different design"):
        design_sweep(design(seed=6), out=out, resume=True, progress=False)
    (tmp_path / "f").write_text("x")
    with pytest.raises(ParameterError, match="not a directory"):
        design_sweep(design(), out=tmp_path / "f", progress=False)


def test_keep_runs_stores_each_realisation(tmp_path) -> None:
    r = design_sweep(design(keep_runs=True), progress=False).to_pandas()
    ok = r[r.status == "ok"].iloc[0]
    runs = np.asarray(ok.deck_az_a_w_ms2_runs)
    assert runs.shape == (3,) and float(np.sum(runs) / 3) == ok.deck_az_a_w_ms2_mean


@pytest.mark.parametrize("damage", ["truncate", "garbage", "empty"])
def test_a_damaged_chunk_is_named_moved_aside_and_recomputed(tmp_path, caplog, damage: str) -> None:
    """A truncated chunk (full disk, a crash after an unsynced rename) must not end --resume in a pyarrow traceback."""
    d = design()
    full = design_sweep(d, progress=False)
    out = tmp_path / "sweep.parquet"
    design_sweep(d, out=out, progress=False)
    victim = out / "chunk-000002.parquet"
    raw = victim.read_bytes()
    victim.write_bytes(
        {"truncate": raw[: len(raw) // 2], "garbage": b"PAR1" + bytes(range(256)) * 4, "empty": b""}[damage]
    )
    with caplog.at_level("WARNING", logger="escooter_rs.sweep.persist"):
        r = design_sweep(d, out=out, resume=True, progress=False)
    assert r.complete and r.chunks_computed == 1 and r.chunks_reused == 3
    assert "chunk-000002.parquet is damaged" in caplog.text
    assert (out / ".chunk-000002.parquet.damaged").exists(), "the damaged file is kept aside, not deleted"
    assert_identical(r.table, full.table)
    assert not [p for p in out.iterdir() if p.name.endswith(".tmp")], "no temporary file is left behind"


def test_a_damaged_manifest_is_refused_with_what_to_do(tmp_path) -> None:
    d = design()
    out = tmp_path / "sweep.parquet"
    design_sweep(d, out=out, progress=False, max_chunks=1)
    (out / "_manifest.json").write_text('{"format": "escooter-sw')
    with pytest.raises(ParameterError, match="manifest .* is damaged"):
        design_sweep(d, out=out, resume=True, progress=False)


def test_the_cli_says_how_many_chunks_an_interrupted_sweep_kept(tmp_path, monkeypatch, capsys) -> None:
    import escooter_rs.cli.sweep as cli_sweep
    from escooter_rs.cli.main import main
    from escooter_rs.sweep import run as sweep_run

    spec = tmp_path / "s.toml"
    spec.write_text(
        "[study]\nn_realisations = 2\nspeeds_kmh = [10.0]\nlength_m = 20.0\nbatch_points = 1\n[road]\nn_sines = "
        "96\n[factors]\nframe_mass_kg = [5.0, 6.0, 7.0, 8.0]\n"
    )
    real = sweep_run.run_batch
    calls = []

    def interrupted_third(design, k, n_threads=None):
        calls.append(k)
        if len(calls) == 3:
            raise KeyboardInterrupt
        return real(design, k, n_threads)

    monkeypatch.setattr(sweep_run, "run_batch", interrupted_third)
    out = tmp_path / "o.parquet"
    assert main(["sweep", str(spec), "--out", str(out), "--no-fit"]) == 130
    err = capsys.readouterr().err
    assert "interrupted: 2 of 4 chunks are kept" in err and "--resume" in err
    monkeypatch.setattr(sweep_run, "run_batch", real)
    assert main(["sweep", str(spec), "--out", str(out), "--no-fit", "--resume"]) == 0
    assert "2 chunk(s) computed, 2 reused" in capsys.readouterr().out
    assert cli_sweep is not None
