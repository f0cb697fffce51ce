"""Outside-physics terms of the model (docs/model.md, "Outside-physics terms").

Oracles: the independent scipy reference (tests/reference/model_ref.py, whose terms are
written from the documented laws, not from the core) integrated by solve_ivp; the closed-form
static deflection of a linear tyre on a stop; and the baseline itself, bit for bit, where
every term is zero.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import root

import escooter_rs as es
from escooter_rs import _core
from escooter_rs.errors import ParameterError
from escooter_rs.model_file import load_model, save_model
from reference.model_ref import RefModel, sine_bump_road, solve

SPEED_KMH = 18.0
V_MPS = SPEED_KMH / 3.6
BUMP = es.Obstacle("sine_bump", {"start_x_m": 0.4, "length_m": 0.3, "height_m": 0.01})
REF_BUMP = sine_bump_road(0.4, 0.3, 0.01)


def _nrmse(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.sqrt(np.mean((a - b) ** 2)) / np.sqrt(np.mean(b**2)))


def _cano() -> es.ScooterModel:
    return es.preset("cano2024")


def _rear_gap_m() -> float:
    return float(_cano().info().static_deflection_m[1]) + 0.5e-3


# Each term on its own, large enough to move the run well beyond the comparison's tolerance.
TERMS: dict[str, tuple[object, dict[str, float], object]] = {
    "runout1_front": (
        _cano,
        {"front_wheel.radius_m": 0.127, "tire_front.runout1_m": 0.6e-3, "tire_front.runout1_phase_rad": 0.7},
        None,
    ),
    "runout2_rear": (_cano, {"tire_rear.runout2_m": 0.5e-3, "tire_rear.runout2_phase_rad": -1.1}, None),
    "friction_both": (
        _cano,
        {
            "tire_front.friction_n": 40.0,
            "tire_front.friction_v0_mps": 0.01,
            "tire_rear.friction_n": 40.0,
            "tire_rear.friction_v0_mps": 0.01,
        },
        BUMP,
    ),
    "cubic_front": (_cano, {"tire_front.cubic_n_per_m3": 4e9}, BUMP),
    "bump_stop_rear": (_cano, {"tire_rear.bump_stop_n_per_m": 4e5}, BUMP),
    "drift_front": (_cano, {"tire_front.stiffness_drift_per_s": -0.6}, BUMP),
    "legs_friction": (
        lambda: es.preset("seed000"),
        {"rider.friction_n": 30.0, "rider.friction_v0_mps": 0.01},
        BUMP,
    ),
    "hands_friction": (
        lambda: es.preset("seed000"),
        {
            "rider.hand_arm.friction_n": 15.0,
            "rider.hand_arm.friction_v0_mps": 0.02,
            "rider.hand_arm.cubic_n_per_m3": 2e7,
        },
        BUMP,
    ),
}


def _with_terms(name: str) -> tuple[es.ScooterModel, object]:
    make, values, road = TERMS[name]
    values = dict(values)
    if name == "bump_stop_rear":
        values["tire_rear.bump_stop_gap_m"] = _rear_gap_m()
    return make().with_values(values), road  # type: ignore[operator]


@pytest.mark.parametrize("name", TERMS)
def test_each_term_agrees_with_the_independent_reference(name: str) -> None:
    model, road = _with_terms(name)
    run = es.simulate(model, road, speed_kmh=SPEED_KMH, duration_s=0.6, dt_s=5e-5, output_dt_s=1e-3, record_states=True)
    ref = RefModel(model.to_dict())
    ref_road = REF_BUMP if road is not None else (lambda x: (0.0, 0.0))
    # Both start at rest in static equilibrium on what the tyres see at t = 0 (a runout lifts it).
    n = ref.n
    hf, _, hr, _ = ref.road_inputs(ref_road, 0.0, V_MPS, 0.0)
    q0 = np.zeros(n)
    if hf or hr:
        q0 = root(lambda q: ref.forces(q, np.zeros(n), (hf, 0.0, hr, 0.0))[0], q0, method="lm", tol=1e-15).x
    sol = solve(ref, ref_road, run.t_s, V_MPS, y0=np.concatenate([q0, np.zeros(n)]), max_step=5e-5)
    assert sol.status == 0
    base = es.simulate(
        _baseline_of(model), road, speed_kmh=SPEED_KMH, duration_s=0.6, dt_s=5e-5, output_dt_s=1e-3, record_states=True
    )
    for k, state in enumerate(("z_m", "theta_rad")):
        err = _nrmse(run.states[state], sol.y[k])
        moved = _nrmse(base.states[state], sol.y[k])
        assert err < 2e-3, (state, err)
        # The term matters: the baseline misses the reference by far more than the tolerance.
        assert moved > 20 * max(err, 1e-4), (state, moved, err)


def _baseline_of(model: es.ScooterModel) -> es.ScooterModel:
    """The same model with every outside-physics term at 0."""
    d = model.to_dict()
    for section in ("tire_front", "tire_rear"):
        for k in es.model.TIRE_TERM_KEYS:
            d[section].pop(k, None)
    for k in es.model.ELEMENT_TERM_KEYS:
        d["rider"].pop(k, None)
    if d["rider"].get("hand_arm"):
        for k in es.model.ELEMENT_TERM_KEYS:
            d["rider"]["hand_arm"].pop(k, None)
    return es.ScooterModel.from_dict(d)


def test_zero_terms_leave_every_result_bit_identical() -> None:
    base = _cano()
    zeros = {f"tire_{w}.{k}": 0.0 for w in ("front", "rear") for k in es.model.TIRE_TERM_KEYS}
    same = base.with_values(zeros)
    assert same.to_json() == base.to_json()
    a = es.simulate(base, BUMP, speed_kmh=SPEED_KMH, duration_s=0.3, dt_s=1e-4, output_dt_s=1e-3)
    b = es.simulate(same, BUMP, speed_kmh=SPEED_KMH, duration_s=0.3, dt_s=1e-4, output_dt_s=1e-3)
    for ch in a.channels:
        assert np.array_equal(a[ch], b[ch]), ch


def test_bump_stop_static_deflection_is_the_closed_form() -> None:
    # Linear tyre k on a stop k_s engaging at gap g below the bare static deflection W / k:
    # k d + k_s (d - g) = W  =>  d = (W + k_s g) / (k + k_s).
    base = _cano()
    k = base.tire_rear.k_n_per_m
    w = base.info().static_load_n[1]
    gap, ks = 0.5 * w / k, 3e5
    info = base.with_values({"tire_rear.bump_stop_n_per_m": ks, "tire_rear.bump_stop_gap_m": gap}).info()
    assert info.static_deflection_m[1] == pytest.approx((w + ks * gap) / (k + ks), rel=1e-12)
    assert info.static_deflection_m[0] == base.info().static_deflection_m[0]


def test_batch_acquisition_sees_the_terms_as_the_one_run_loop_does() -> None:
    # The batch path (the diagnosis's) against the one-run loop checked above: the change the
    # terms make to every acquired channel is the same in both (the two paths' own small
    # difference on a baseline, their road sampling, cancels in the change).
    base = _cano()
    model = base.with_values(
        {
            "tire_front.runout2_m": 0.4e-3,
            "tire_front.runout2_phase_rad": 0.3,
            "tire_rear.friction_n": 25.0,
            "tire_rear.friction_v0_mps": 0.005,
        }
    )
    x = np.linspace(-2.0, 10.0, 12001)
    h = np.array([REF_BUMP(xi)[0] for xi in x])
    fs, dt, n = 500.0, 1e-4, 200

    def one_run(m: es.ScooterModel) -> dict[str, np.ndarray]:
        run = es.simulate(
            m, es.Profile(x, h), speed_kmh=SPEED_KMH, duration_s=0.45, dt_s=dt, acquisition_rate_hz=fs, output_dt_s=None
        )
        assert run.acquired is not None
        return {c: run.acquired[c][:n] for c in _core.SENSOR_CHANNELS}

    batch = _core.acquire_batch(
        [base.to_json(), model.to_json()],
        [(x, h)],
        [(0, 0, dt, V_MPS, 0.0, fs, 0, n), (1, 0, dt, V_MPS, 0.0, fs, 0, n)],
    )
    want_base, want = one_run(base), one_run(model)
    for c, name in enumerate(_core.SENSOR_CHANNELS):
        change = want[name] - want_base[name]
        got = np.asarray(batch["channels"][1][c]) - np.asarray(batch["channels"][0][c])
        assert np.abs(change).max() > 0.3, name  # the terms matter (m/s^2)
        assert np.abs(got - change).max() < 1e-2 * np.abs(change).max(), name
    # The baseline takes the exact linear path; the model with terms declines it.
    assert batch["linear_steps"][0] > 0
    assert batch["linear_steps"][1] == 0


@pytest.mark.parametrize(
    ("values", "key"),
    [
        ({"tire_front.friction_n": 20.0}, "tire_front.friction_v0_mps"),
        ({"tire_rear.bump_stop_n_per_m": -1.0}, "tire_rear.bump_stop_n_per_m"),
        ({"tire_rear.bump_stop_gap_m": -1e-3}, "tire_rear.bump_stop_gap_m"),
        ({"tire_front.friction_n": -5.0, "tire_front.friction_v0_mps": 0.01}, "tire_front.friction_n"),
        ({"front_wheel.radius_m": 0.0}, "front_wheel.radius_m"),
    ],
)
def test_bad_terms_are_refused_by_name(values: dict[str, float], key: str) -> None:
    with pytest.raises(ParameterError, match=key.replace(".", r"\.")):
        _cano().with_values(values).info()


def test_an_unknown_term_is_refused() -> None:
    with pytest.raises(ParameterError, match="runout_m"):
        _cano().with_values({"tire_front.runout_m": 1e-4})


def test_terms_survive_a_model_file(tmp_path) -> None:  # noqa: ANN001
    model = es.preset("seed000").with_values(
        {
            "tire_front.runout1_m": 3e-4,
            "front_wheel.radius_m": 0.127,
            "rider.hand_arm.friction_n": 5.0,
            "rider.hand_arm.friction_v0_mps": 0.01,
        }
    )
    for suffix in (".toml", ".json"):
        back = load_model(save_model(model, tmp_path / f"m{suffix}"))
        assert back == model
        assert back.get("tire_front.runout1_m") == 3e-4
        assert back.get("tire_rear.runout1_m") == 0.0
