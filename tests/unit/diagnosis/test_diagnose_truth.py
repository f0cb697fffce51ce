"""The independent truth simulator agrees with the Rust core where both model the same physics.

This is what makes the concealed-effect suite meaningful: with no effect, the truth and the
baseline differ only by numerics, far below the
residual any effect leaves.
"""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import numpy as np
import pytest

import escooter_rs as es
from escooter_rs.diagnosis.align import Alignment, Variant, patch_road, simulate_run
from escooter_rs.diagnosis.case import Run
from reference.truth_sim import Truth, biodynamic_block, block_road, nominal_baseline, simulate_truth


def nrmse(a: dict, b: dict) -> dict:
    return {c: float(np.sqrt(np.mean((a[c] - b[c]) ** 2)) / np.sqrt(np.mean(a[c] ** 2))) for c in a}


@pytest.mark.parametrize("effect", ["none", "rider_biodynamics"])
def test_truth_matches_core(effect: str) -> None:
    b = nominal_baseline(75.0)
    x, h = block_road(10.0, 15.0, 30.0, 0.010, 0.080)
    eff = {}
    model = es.ScooterModel.from_case_baseline(b)
    if effect == "rider_biodynamics":
        blk = biodynamic_block(75.0)
        eff = {"rider_biodynamics": blk}
        model = model.replace(rider=es.BiodynamicRider(0.0, **blk))
    rec = simulate_truth(
        Truth(json.loads(json.dumps(b)), eff), x, h, front_start_x_m=12.0, speed_mps=5.0, tau_s=0.02, fs=500.0, n=900
    )
    run = Run("r", Path("r.csv"), es.Profile(x, h), 18.0, 500.0, 12.0, rec)
    sim = simulate_run(Variant(model), run, Alignment(5.0, 0.02))
    err = nrmse(rec, sim)
    assert max(err.values()) < 0.03, err


@pytest.mark.parametrize("edge_offset_m", [0.0, 0.00013, 0.00037])
def test_liftoff_differs_from_bilateral(edge_offset_m: float) -> None:
    """The concealed lift-off is visible: a bilateral core run is far from the unilateral truth, a unilateral
    one agrees with it, over a 10 mm drop at 6.5 m/s that lifts the wheels.

    Both simulate the road the diagnosis simulates (``patch_road``: the recorded nodes, padded), its edges on
    round numbers or off them (the 0.5 mm grid the recorded nodes replaced left 0.05-0.06 here with the edges
    off its nodes, 0.03 on them). The core runs at a quarter of the diagnosis' step, where it and the truth
    are both converged (the truth's own step error is ~3e-5, test_truth_converges_at_sharp_edges): what is
    left is the road each one sees."""
    b = nominal_baseline(70.0)
    x, h = block_road(10.0, 15.0 + edge_offset_m, 30.0, 0.010, 0.080)
    road = patch_road(Run("r", Path("r.csv"), es.Profile(x, h), 23.4, 500.0, 12.0, {}), 0.0)
    rec = simulate_truth(
        Truth(json.loads(json.dumps(b)), {"tire_liftoff": {}}),
        np.asarray(road.x_m),
        np.asarray(road.h_m),
        front_start_x_m=12.0,
        speed_mps=6.5,
        tau_s=0.0,
        fs=500.0,
        n=900,
    )
    run = Run("r", Path("r.csv"), es.Profile(x, h), 23.4, 500.0, 12.0, rec)
    bil = es.ScooterModel.from_case_baseline(b).with_contact("bilateral")
    uni = es.ScooterModel.from_case_baseline(b).with_contact("unilateral")
    e_bil = nrmse(rec, simulate_run(Variant(bil, step_divisor=4), run, Alignment(6.5, 0.0)))
    e_uni = nrmse(rec, simulate_run(Variant(uni, step_divisor=4), run, Alignment(6.5, 0.0)))
    assert max(e_uni.values()) < 0.012 and min(e_bil.values()) > 0.1, (e_uni, e_bil)


@pytest.mark.parametrize("pivot_fraction", [0.0, 1.0])
def test_fore_aft_hand_element_matches_truth(pivot_fraction: float) -> None:
    """The core's fore-aft hand element (no rider pitch: a pitch spring-damper k_D z_h^2, c_D z_h^2) against
    the truth simulator's own formulation (handlebar fore-aft displacement relative to a rider-side point
    at height z_p). With z_p at the feet (deck level) the two are the same physics and must agree; with z_p
    at the body's CoG the truth's lever is z_h - z_G, and the core matches it at k_D, c_D x ((z_h - z_G) / z_h)^2."""
    from reference.truth_sim import format_mass_geometry

    b = nominal_baseline(75.0)
    blk = biodynamic_block(75.0)
    b["rider_model"] = "biodynamic"
    b["rider"] = {"mass_kg": 75.0, "attach_x_m": 0.0, **blk}
    x, h = block_road(10.0, 15.0, 30.0, 0.010, 0.080)
    hand = {
        "k_n_per_m": 3000.0,
        "c_ns_per_m": 60.0,
        "kx_n_per_m": 20000.0,
        "cx_ns_per_m": 300.0,
        "pivot_fraction": pivot_fraction,
    }
    rec = simulate_truth(
        Truth(json.loads(json.dumps(b)), {"rider_biodynamics": blk, "hand_arm_coupling": hand}),
        x,
        h,
        front_start_x_m=12.0,
        speed_mps=5.0,
        tau_s=0.02,
        fs=500.0,
        n=900,
    )
    run = Run("r", Path("r.csv"), es.Profile(x, h), 18.0, 500.0, 12.0, rec)
    model = es.ScooterModel.from_case_baseline(b)
    zh = b["handlebar"]["z_m"]
    lever = zh - pivot_fraction * format_mass_geometry(b, False)[2]
    scale = (lever / zh) ** 2
    rider = dataclasses.replace(model.rider, hand_arm=es.HandArm(3000.0, 60.0, 20000.0 * scale, 300.0 * scale, 1.4))
    sim = simulate_run(Variant(model.replace(rider=rider)), run, Alignment(5.0, 0.02))
    no_fore_aft = simulate_run(
        Variant(model.replace(rider=dataclasses.replace(rider, hand_arm=es.HandArm(3000.0, 60.0, 0.0, 0.0, 1.4)))),
        run,
        Alignment(5.0, 0.02),
    )
    err, err_without = nrmse(rec, sim), nrmse(rec, no_fore_aft)
    assert max(err.values()) < 0.03, err
    # ... and the element matters: leaving it out is far off on the pitch-sensitive channels.
    assert max(err_without.values()) > 5 * max(err.values()), (err, err_without)


@pytest.mark.parametrize(("contact", "bound"), [("bilateral", 1e-6), ("unilateral", 3e-4)])
def test_truth_converges_at_sharp_edges(contact: str, bound: float) -> None:
    """The truth simulator is an oracle only where it has converged. Oracle: RK4's error falls as dt^4 on a
    smooth input, so where each step sees the road as smooth, halving the step changes the recording by a
    tiny fraction of its RMS. The block's 0.5 mm chamfers are crossed in ~0.08 ms, under two steps; the truth
    cuts a step at a chamfer's corners, so each sub-step sees one linear piece of road: halving its step moves
    the recording by ~3e-12 NRMSE (bilateral) and ~3e-5 (unilateral: its lift-off and touch-down kinks, which
    no step sees as smooth). With the road's rate sampled point-wise at the stages instead, the same halving
    moved it by 2.5e-3 and 4.6e-3, so both bounds fail there."""
    b = nominal_baseline(70.0)
    b["tire_front"]["contact"] = b["tire_rear"]["contact"] = contact
    x, h = block_road(10.0, 15.0, 30.0, 0.010, 0.080)
    kw = {"front_start_x_m": 12.0, "speed_mps": 6.5, "tau_s": 0.0123, "fs": 500.0, "n": 500}
    coarse = simulate_truth(Truth(b), x, h, dt=5e-5, **kw)
    fine = simulate_truth(Truth(b), x, h, dt=2.5e-5, **kw)
    err = nrmse(fine, coarse)
    assert max(err.values()) < bound, err
