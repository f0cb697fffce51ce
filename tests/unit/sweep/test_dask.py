"""Dask scale-out: a 2-worker LocalCluster (processes, loopback) gives the
local results bit for bit; a scheduler that does not answer is refused
before any work starts."""

from __future__ import annotations

import time

import pytest

from escooter_rs.errors import ParameterError
from escooter_rs.sweep import Design, Factor, design_sweep, seed001_road
from reference.tables import assert_identical

distributed = pytest.importorskip("distributed")

pytestmark = [
    # Dask's own shutdown chatter (closed comms, leaked semaphores) is not ours.
    pytest.mark.filterwarnings("ignore::DeprecationWarning"),
    pytest.mark.filterwarnings("ignore::ResourceWarning"),
    pytest.mark.filterwarnings("ignore::UserWarning"),
    pytest.mark.filterwarnings("ignore::pytest.PytestUnraisableExceptionWarning"),
]


def design() -> Design:
    return Design(
        factors=(
            Factor("frame_mass_kg", (3.4805, 6.961, 13.922)),
            Factor("frame_cog_z_m", (0.086, 0.258)),
            Factor("frame_iyy_origin_kgm2", (0.677, 1.354)),
        ),
        speeds_kmh=(15.0, 25.0),
        road=seed001_road(n_sines=96),
        n_realisations=3,
        length_m=20.0,
        batch_points=2,
        seed=3,
    )


def test_local_cluster_equals_the_local_run_bit_for_bit(dask_cluster, tmp_path) -> None:
    d = design()
    local = design_sweep(d, progress=False)
    with distributed.Client(dask_cluster, set_as_default=False) as client:
        remote = design_sweep(d, client=client, out=tmp_path / "dask.parquet", progress=False)
        # Both workers took part.
        assert len(client.scheduler_info()["workers"]) == 2
    assert remote.complete and remote.chunks_computed == d.n_batches == 6
    assert_identical(remote.table, local.table)
    assert set(remote.to_pandas().status) == {"ok", "failed"}


def test_scheduler_address_and_resume_over_dask(dask_cluster, tmp_path) -> None:
    d = design()
    out = tmp_path / "r.parquet"
    design_sweep(d, out=out, max_chunks=2, progress=False)  # started locally
    r = design_sweep(d, out=out, resume=True, scheduler=dask_cluster.scheduler_address, progress=False)
    assert r.complete and r.chunks_reused == 2 and r.chunks_computed == 4
    assert_identical(r.table, design_sweep(d, progress=False).table)


def test_a_scheduler_that_does_not_answer_is_refused_before_work(tmp_path) -> None:
    t0 = time.perf_counter()
    with pytest.raises(ParameterError, match="did not answer"):
        design_sweep(design(), scheduler="tcp://127.0.0.1:9", out=tmp_path / "o", connect_timeout_s=1.0, progress=False)
    assert time.perf_counter() - t0 < 20
    assert not (tmp_path / "o").exists()
    with pytest.raises(ParameterError, match="tcp://HOST:PORT"):
        design_sweep(design(), scheduler="localhost", progress=False)
