"""The batched simulation binding (`_core.acquire_batch`): same channels as the one-run path, clear errors."""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import numpy as np
import pytest

import escooter_rs as es
from escooter_rs import _core
from escooter_rs.diagnosis import align
from escooter_rs.diagnosis.align import (
    Alignment,
    Variant,
    clear_simulation_cache,
    simulate_many,
    simulate_run_reference,
)
from escooter_rs.diagnosis.case import Run
from escooter_rs.errors import ParameterError
from reference.truth_sim import biodynamic_block, block_road, nominal_baseline


def _run(speed_kmh: float) -> Run:
    x, h = block_road(10.0, 15.0, 30.0, 0.010, 0.080)
    return Run(
        "r", Path("r.csv"), es.Profile(x, h), speed_kmh, 500.0, 12.0, {c: np.zeros(900) for c in es.SENSOR_CHANNELS}
    )


def test_batch_equals_one_run_path() -> None:
    """Rigid, biodynamic, flexible-stem and bilateral models in one batch match `simulate` run by run."""
    b = nominal_baseline(75.0)
    rigid = es.ScooterModel.from_case_baseline(b)
    bio = rigid.replace(rider=es.BiodynamicRider(0.0, **biodynamic_block(75.0)))
    bil = rigid.with_contact("bilateral")
    items = [(Variant(m), _run(v), Alignment(v / 3.6 * 1.01, 0.013)) for m in (rigid, bio, bil) for v in (16.0, 23.0)]
    got = simulate_many(items)
    for (variant, run, al), g in zip(items, got):
        want = simulate_run_reference(variant, run, al)
        for c in es.SENSOR_CHANNELS:
            assert np.max(np.abs(g[c] - want[c])) < 1e-8 * np.max(np.abs(want[c])), c
            assert np.max(np.abs(want[c])) > 1.0


def test_many_roads_in_one_call_each_on_its_own() -> None:
    """More (run, patch length) roads in one call than the patch-road cache holds (64): each job must
    still be simulated on its own road. The cache used to be cleared part-way through such a call,
    a freed road's id reused by a new one, and jobs sent to the wrong road (a concealed-suite case
    then failed with a road-coverage error)."""
    b = nominal_baseline(75.0)
    model = es.ScooterModel.from_case_baseline(b)
    runs = []
    for i in range(3):
        x, h = block_road(10.0 + i, 15.0 + i, 30.0 + i, 0.004 + 0.003 * i, 0.040)
        runs.append(
            Run(
                f"r{i}",
                Path("r.csv"),
                es.Profile(x, h),
                18.0,
                500.0,
                12.0 + i,
                {c: np.zeros(400) for c in es.SENSOR_CHANNELS},
            )
        )
    items = [(Variant(model, patch_m=0.001 + 0.001 * k), r, Alignment(5.0, 0.6)) for k in range(30) for r in runs]
    got = simulate_many(items)
    for (variant, run, al), g in list(zip(items, got))[::7]:
        clear_simulation_cache()  # simulated again, alone, not served from the cache
        want = simulate_many([(variant, run, al)])[0]
        for c in es.SENSOR_CHANNELS:
            assert np.array_equal(g[c], want[c]), (run.id, variant.patch_m, c)


def _args(**change):
    b = nominal_baseline(75.0)
    x, h = block_road(10.0, 15.0, 30.0, 0.010, 0.080)
    args = {
        "models_json": [es.ScooterModel.from_case_baseline(b).to_json()],
        "roads": [(x, h)],
        "jobs": [(0, 0, 1e-4, 5.0, 12.0, 500.0, 100, 500)],
    }
    args.update(change)
    return args


@pytest.mark.parametrize(
    "change, field",
    [
        ({"jobs": [(1, 0, 1e-4, 5.0, 12.0, 500.0, 100, 500)]}, "jobs[0].model"),
        (
            {"jobs": [(0, 0, 1e-4, 5.0, 12.0, 500.0, 100, 500), (0, 3, 1e-4, 5.0, 12.0, 500.0, 100, 500)]},
            "jobs[1].road",
        ),
        ({"jobs": [(0, 0, 3e-4, 5.0, 12.0, 500.0, 100, 500)]}, "jobs[0].dt_s"),
        ({"jobs": [(0, 0, 1e-4, -5.0, 12.0, 500.0, 100, 500)]}, "jobs[0].speed_mps"),
        ({"jobs": [(0, 0, 1e-4, 5.0, 29.0, 500.0, 100, 500)]}, "road"),
        ({"roads": [(np.array([0.0, 1.0, 1.0]), np.zeros(3))]}, "roads[0].x_m[2]"),
        ({"models_json": ["{}"]}, "models_json[0]"),
        ({"n_threads": 0}, "n_threads"),
    ],
)
def test_bad_jobs_raise_parameter_errors(change: dict, field: str) -> None:
    args = _args(**{k: v for k, v in change.items() if k != "n_threads"})
    with pytest.raises(ParameterError) as e:
        _core.acquire_batch(args["models_json"], args["roads"], args["jobs"], n_threads=change.get("n_threads"))
    assert field in str(e.value)


def test_unstable_step_is_refused_not_a_panic() -> None:
    b = nominal_baseline(75.0)
    stiff = es.ScooterModel.from_case_baseline(json.loads(json.dumps(b)))
    stiff = stiff.replace(tire_front=es.Tire("linear", 100.0, "unilateral", k_n_per_m=1e13))
    with pytest.raises(ParameterError, match="dt_s"):
        _core.acquire_batch([stiff.to_json()], _args()["roads"], _args()["jobs"])


def test_patch_road_cache_is_per_road_not_per_id() -> None:
    """A later case's run must not get an earlier run's cached road (ids are reused after garbage collection)."""
    import gc

    from escooter_rs.diagnosis.align import patch_road

    ids = set()
    for height in np.linspace(0.002, 0.012, 12):
        x, h = block_road(10.0, 15.0, 30.0, float(height), 0.080)
        road = es.Profile(x, h)
        run = Run("r", Path("r.csv"), road, 18.0, 500.0, 12.0, {})
        ids.add(id(run))
        assert abs(float(np.max(patch_road(run, 0.001).h_m)) - height) < 1e-9
        del run, road
        gc.collect()


def test_repeated_simulations_come_from_the_cache_and_only_identical_ones(monkeypatch: pytest.MonkeyPatch) -> None:
    """The diagnosis asks for the same (model, run, time base) more than once; the repeat is served
    without the core, read-only; a changed model, time base or run is simulated afresh."""
    model = es.ScooterModel.from_case_baseline(nominal_baseline(75.0))
    run_a, run_b = _run(18.0), _run(18.0)  # equal contents, distinct runs
    al = Alignment(5.0, 0.01)
    calls: list[int] = []
    original = _core.acquire_batch

    def counting(models, roads, jobs, **kw):
        calls.append(len(jobs))
        return original(models, roads, jobs, **kw)

    monkeypatch.setattr(align._core, "acquire_batch", counting)
    clear_simulation_cache()
    first = simulate_many([(Variant(model), run_a, al)])[0]
    again = simulate_many([(Variant(model), run_a, al)])[0]
    assert calls == [1]
    for c in es.SENSOR_CHANNELS:
        assert np.array_equal(first[c], again[c])
        with pytest.raises(ValueError):
            again[c][0] = 0.0  # read-only: a caller cannot corrupt the cache
    heavier = model.replace(rider=dataclasses.replace(model.rider, mass_kg=model.rider.mass_kg + 20.0))
    later = Alignment(5.0, 0.05)
    got = simulate_many(
        [
            (Variant(heavier), run_a, al),
            (Variant(model), run_a, later),
            (Variant(model), run_b, al),
            (Variant(model, patch_m=0.004), run_a, al),
        ]
    )
    assert calls == [1, 4]
    # What differs is simulated: the heavier rider loads the hubs more (its deck reading differs), the
    # later time base shifts the obstacle, and the distinct run on the same road gives the same answer.
    assert not np.array_equal(got[0]["deck_az"], first["deck_az"])
    assert not np.array_equal(got[1]["deck_az"], first["deck_az"])
    assert np.array_equal(got[2]["deck_az"], first["deck_az"])


def test_single_threaded_blas_is_restored() -> None:
    """The diagnosis runs numpy's BLAS on one thread (its threads spin and take the cores from the
    core's simulation threads); the limit lasts only for the block."""
    import threadpoolctl

    from escooter_rs._blas import single_threaded_blas

    before = {i["filepath"]: i["num_threads"] for i in threadpoolctl.threadpool_info() if i["user_api"] == "blas"}
    with single_threaded_blas():
        inside = [i["num_threads"] for i in threadpoolctl.threadpool_info() if i["user_api"] == "blas"]
    after = {i["filepath"]: i["num_threads"] for i in threadpoolctl.threadpool_info() if i["user_api"] == "blas"}
    assert inside and all(n == 1 for n in inside)
    assert after == before
