"""Sensitivity and optimisation studies on Dask: a 2-worker LocalCluster (processes, loopback)
evaluates the same batches as the local run, so the indices are identical bit for bit."""

from __future__ import annotations

import numpy as np
import pytest

import escooter_rs as es
from escooter_rs.sensitivity import Parameter, ParameterSpace, SobolSettings, Study, parse_output
from escooter_rs.sweep.design import seed001_road

distributed = pytest.importorskip("distributed")
pytest.importorskip("SALib")

pytestmark = [
    pytest.mark.filterwarnings("ignore::DeprecationWarning"),
    pytest.mark.filterwarnings("ignore::ResourceWarning"),
    pytest.mark.filterwarnings("ignore::UserWarning"),
    pytest.mark.filterwarnings("ignore::pytest.PytestUnraisableExceptionWarning"),
]


def study(method: str) -> Study:
    space = ParameterSpace((Parameter("frame_mass_kg", 3.5, 14.0), Parameter("tire_rear.k_n_per_m", 8e4, 1.6e5)))
    return Study(
        space,
        base=es.preset("cano2024", contact="bilateral"),
        road=seed001_road(n_sines=96),
        speeds_kmh=(15.0, 25.0),
        speed_weights=(1.0, 1.0),
        method=method,
        n_realisations=3,
        length_m=20.0,
        batch_points=7,
        outputs=(parse_output("deck_az.a_w_ms2"), parse_output("rear.dlc")),
    )


@pytest.mark.parametrize("method", ["spectral", "mc"])
def test_sobol_on_a_local_cluster_equals_the_local_run_bit_for_bit(dask_cluster, method) -> None:
    settings = SobolSettings(n_base=8, bootstrap=20, mc_bootstrap=20)
    local = es.sensitivity_analysis(study(method), settings=settings)
    with distributed.Client(dask_cluster, set_as_default=False) as client:
        remote = es.sensitivity_analysis(study(method), settings=settings, client=client)
        assert len(client.scheduler_info()["workers"]) == 2
    np.testing.assert_array_equal(remote.evaluation.runs, local.evaluation.runs)
    for k in ("S1", "ST", "S1_sampling", "ST_sampling", "S1_mc", "ST_mc"):
        np.testing.assert_array_equal(getattr(remote, k), getattr(local, k))


def test_sensitivity_through_a_scheduler_address(dask_cluster) -> None:
    settings = SobolSettings(n_base=8, bootstrap=20)
    r = es.sensitivity_analysis(study("spectral"), settings=settings, scheduler=dask_cluster.scheduler_address)
    np.testing.assert_array_equal(r.ST, es.sensitivity_analysis(study("spectral"), settings=settings).ST)


def test_optimisation_on_a_local_cluster_finds_the_same_optimum(dask_cluster) -> None:
    from escooter_rs.sensitivity import optimise, problem_from_dict

    st = study("spectral")
    pr = problem_from_dict(
        {
            "objective": {"output": "deck_az.a_w_ms2"},
            "constraints": [{"output": "rear.dlc", "max": 0.5}],
            "optimiser": {"maxiter": 3, "popsize": 5, "seed": 1, "polish": False},
            "reevaluate": {"n_realisations": 3},
        },
        st,
    )
    local = optimise(st, pr)
    with distributed.Client(dask_cluster, set_as_default=False) as client:
        remote = optimise(st, pr, client=client)
    assert remote.optimum == local.optimum
    assert remote.improvement() == local.improvement()
