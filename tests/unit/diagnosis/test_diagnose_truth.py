"""The independent truth simulator agrees with the Rust core where both model the same physics.

This is what makes the concealed-effect suite meaningful: with no effect, the truth and the
baseline differ only by numerics (and the diagnosis' 1 mm road smoothing), far below the
residual any effect leaves.
"""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import numpy as np
import pytest

import escooter_rs as es
from escooter_rs.diagnosis.align import Alignment, Variant, simulate_run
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


def test_liftoff_differs_from_bilateral() -> None:
    """The concealed lift-off is visible: a bilateral core run is far from the unilateral truth."""
    b = nominal_baseline(70.0)
    x, h = block_road(10.0, 15.0, 30.0, 0.010, 0.080)
    rec = simulate_truth(
        Truth(json.loads(json.dumps(b)), {"tire_liftoff": {}}),
        x,
        h,
        front_start_x_m=12.0,
        speed_mps=6.5,
        tau_s=0.0,
        fs=500.0,
        n=900,
    )
    run = Run("r", Path("r.csv"), es.Profile(x, h), 23.4, 500.0, 12.0, rec)
    bil = es.ScooterModel.from_case_baseline(b).with_contact("bilateral")
    uni = es.ScooterModel.from_case_baseline(b).with_contact("unilateral")
    e_bil = nrmse(rec, simulate_run(Variant(bil), run, Alignment(6.5, 0.0)))
    e_uni = nrmse(rec, simulate_run(Variant(uni), run, Alignment(6.5, 0.0)))
    assert max(e_uni.values()) < 0.03 and min(e_bil.values()) > 0.1, (e_uni, e_bil)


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
