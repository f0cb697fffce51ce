"""Model assembly and integrator against independent oracles.

The reference (tests/reference/model_ref.py) writes the equations out force by
force in numpy and integrates them with scipy's DOP853 at rtol 1e-10; it
shares no code with the Rust core.
"""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg

import escooter_rs as es
from reference.model_ref import RefModel, block_road, linear_matrices, sine_bump_road, solve

PRESETS = {
    "cano2024": lambda: es.preset("cano2024"),
    "seed000": lambda: es.preset("seed000", rider_mass_kg=75.0, pressure_bar=2.5),
}
V_MPS = 19 / 3.6


def test_steiner_conversion_of_seed001_table5() -> None:
    # Table 4/5 list the frame's Iyy = 1.354 kg m² about the deck-centre origin.
    frame = es.preset("cano2024").frame
    assert frame.iyy_cog_kgm2 == pytest.approx(1.354 - 6.961 * (0.077**2 + 0.172**2), rel=1e-12)
    # Table 5 adds driver and frame about the origin: 49.61 + 1.354 = 50.964, and
    # the combined CoG of eqs. 2–3 (0.6693, 0.0069); about the combined CoG that is
    # 50.964 − 77.961 (0.6693² + 0.0069²) ≈ 16.04 kg m², far from 50.964.
    m = 6.961 + 71.0
    zg = (6.961 * 0.172 + 71 * 0.7181) / m
    xg = 6.961 * 0.077 / m
    assert zg == pytest.approx(0.6693, abs=1e-4) and xg == pytest.approx(0.0069, abs=1e-4)
    i_cog = (
        frame.iyy_cog_kgm2 + 6.961 * ((0.077 - xg) ** 2 + (0.172 - zg) ** 2) + 13.0 + 71 * (xg**2 + (0.7181 - zg) ** 2)
    )
    assert i_cog == pytest.approx(50.964 - m * (zg**2 + xg**2), abs=0.01)
    with pytest.raises(es.ParameterError) as e:
        es.RigidPart.from_origin_inertia(6.961, 0.077, 0.172, 0.1)
    assert e.value.parameter == "iyy_origin_kgm2"


@pytest.mark.parametrize("name", PRESETS)
def test_mass_geometry_and_static_loads_match_reference(name: str) -> None:
    model = PRESETS[name]()
    ref = RefModel(model.to_dict())
    info = model.info()
    assert info.body_mass_kg == pytest.approx(ref.m, rel=1e-12)
    assert info.body_cog_x_m == pytest.approx(ref.xg, rel=1e-12)
    assert info.body_cog_z_m == pytest.approx(ref.zg, rel=1e-12)
    assert info.body_iyy_cog_kgm2 == pytest.approx(ref.J, rel=1e-12)
    assert info.static_load_n == pytest.approx([ref.Ff, ref.Fr], rel=1e-12)
    assert info.static_deflection_m == pytest.approx([ref.d0f, ref.d0r], rel=1e-9)


@pytest.mark.parametrize("name", PRESETS)
def test_assembled_matrices_match_reference_forces(name: str) -> None:
    model = PRESETS[name]()
    ref = RefModel(model.to_dict())
    info = model.info()
    K, C = linear_matrices(ref)
    np.testing.assert_allclose(np.array(info.mass_matrix), ref.M, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(np.array(info.stiffness_matrix), K, rtol=1e-6, atol=1e-6 * np.abs(K).max())
    np.testing.assert_allclose(np.array(info.damping_matrix), C, rtol=1e-6, atol=1e-6 * np.abs(C).max())


def _reference_channels(ref: RefModel, road, t_s: np.ndarray, sol) -> dict[str, np.ndarray]:
    out = {"deck_az": [], "front_hub_az": [], "rear_hub_az": []}
    for k, t in enumerate(t_s):
        hf, sf = road(V_MPS * t)
        hr, sr = road(V_MPS * t - ref.wheelbase)
        acc = ref.accelerations(sol.y[:, k], (hf, sf * V_MPS, hr, sr * V_MPS))
        out["deck_az"].append(acc @ ref.deck_row())
        out["front_hub_az"].append(acc @ ref.hub_row(True))
        out["rear_hub_az"].append(acc @ ref.hub_row(False))
    return {k: np.array(v) for k, v in out.items()}


def _nrmse(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.sqrt(np.mean((a - b) ** 2)) / np.sqrt(np.mean(b**2)))


# (road for the core, reference road, RK4 step, tolerance on NRMSE).
# The block's 0.5 mm chamfers are crossed in 0.09 ms and the wheels lift off,
# so both integrators resolve non-smooth events: a looser but still tight bound.
OBSTACLES = {
    "sine_bump": (
        es.Obstacle("sine_bump", {"start_x_m": 0.5, "length_m": 0.3, "height_m": 0.01}),
        sine_bump_road(0.5, 0.3, 0.01),
        1e-4,
        2e-4,
    ),
    "block_A": (es.obstacle("A", 0.5), block_road(0.5, 0.08, 0.01, 0.0005), 1e-5, 1e-2),
}


@pytest.mark.parametrize("name", PRESETS)
@pytest.mark.parametrize("obstacle", OBSTACLES)
def test_obstacle_pass_agrees_with_independent_solve_ivp(name: str, obstacle: str) -> None:
    model = PRESETS[name]()
    core_road, ref_road, dt, tol = OBSTACLES[obstacle]
    run = es.simulate(model, core_road, speed_kmh=19, duration_s=0.5, dt_s=dt, output_dt_s=1e-3, record_states=True)
    ref = RefModel(model.to_dict())
    sol = solve(ref, ref_road, run.t_s, V_MPS, max_step=5e-5)
    assert sol.status == 0
    expected = _reference_channels(ref, ref_road, run.t_s, sol)
    for ch, want in expected.items():
        assert _nrmse(run[ch], want) < tol, ch
    assert _nrmse(run.states["z_m"], sol.y[0]) < tol
    assert _nrmse(run.states["theta_rad"], sol.y[1]) < tol


def _free_vibration(model: es.ScooterModel, dt_s: float, duration_s: float = 0.4) -> es.SimulationResult:
    n = len(model.info().dof_names)
    disp = [0.002, 0.004] + [0.0] * (n - 2)
    vel = [0.05, -0.1] + [0.0] * (n - 2)
    return es.simulate(
        model,
        None,
        speed_kmh=10,
        duration_s=duration_s,
        dt_s=dt_s,
        output_dt_s=duration_s,
        record_states=True,
        initial_displacement=disp,
        initial_velocity=vel,
    )


@pytest.mark.parametrize("name", PRESETS)
def test_rk4_global_error_is_fourth_order(name: str) -> None:
    # Smooth problem: free vibration (seed000: nonlinear quadratic tires), no lift-off.
    model = PRESETS[name]().with_contact("bilateral")
    ref = RefModel(model.to_dict())
    n = ref.n
    y0 = np.zeros(2 * n)
    y0[:2] = [0.002, 0.004]
    y0[n : n + 2] = [0.05, -0.1]
    T = 0.4
    sol = solve(ref, lambda x: (0.0, 0.0), np.array([0.0, T]), 10 / 3.6, y0=y0, max_step=1e-3)
    truth = sol.y[:, -1]

    def error(dt: float) -> float:
        run = _free_vibration(model, dt, T)
        final = np.array([v[-1] for v in run.states.values()])
        return float(np.abs(final - truth).max())

    dt = 2e-3 if name == "cano2024" else 1e-3
    e1, e2, e3 = error(dt), error(dt / 2), error(dt / 4)
    assert 12 < e1 / e2 < 20, (e1, e2, e3)
    assert 12 < e2 / e3 < 20, (e1, e2, e3)


def _energy(ref: RefModel, model: es.ScooterModel, states: dict[str, np.ndarray]) -> np.ndarray:
    n = ref.n
    Y = np.array(list(states.values()))
    q, qd = Y[:n], Y[n:]
    K, _ = linear_matrices(ref)
    # Remove the tires' tangent stiffness: their potential is added exactly below.
    rows = [ref.hub_row(True), ref.hub_row(False)]
    tires = [(ref.tf, ref.d0f, ref.Ff), (ref.tr, ref.d0r, ref.Fr)]
    from reference.model_ref import tire_tangent

    for row, (t, d0, _) in zip(rows, tires):
        K -= tire_tangent(t, d0) * np.outer(row, row)
    kinetic = 0.5 * np.einsum("it,ij,jt->t", qd, ref.M, qd)
    internal = 0.5 * np.einsum("it,ij,jt->t", q, K, q)
    tire_pot = np.zeros(q.shape[1])
    for row, (t, d0, Fs) in zip(rows, tires):
        d = d0 - row @ q
        if t["law"] == "linear":
            P = lambda s, t=t: 0.5 * t["k_n_per_m"] * s**2  # noqa: E731
        else:
            P = lambda s, t=t: 0.5 * t["a1_n_per_m"] * s**2 + t["a2_n_per_m2"] * s**3 / 3  # noqa: E731
        tire_pot += P(d) - P(d0) - Fs * (d - d0)
    return kinetic + internal + tire_pot


def _undamped(model: es.ScooterModel) -> es.ScooterModel:
    d = model.to_dict()
    for t in ("tire_front", "tire_rear"):
        d[t]["c_ns_per_m"] = 0.0
        d[t]["contact"] = "bilateral"
    r = d["rider"]
    if r["model"] == "biodynamic":
        r["c_a_ns_per_m"] = r["c_b_ns_per_m"] = 0.0
        r["pitch"]["ankle_c_nms_per_rad"] = 0.0
        r["hand_arm"]["c_vertical_ns_per_m"] = r["hand_arm"]["c_longitudinal_ns_per_m"] = 0.0
    return es.ScooterModel.from_dict(d)


@pytest.mark.parametrize("name", PRESETS)
def test_energy_is_conserved_without_damping(name: str) -> None:
    model = _undamped(PRESETS[name]())
    ref = RefModel(model.to_dict())
    n = ref.n
    disp = [0.002, 0.004] + [0.0] * (n - 2)
    vel = [0.05, -0.1] + [0.0] * (n - 2)

    def drift(dt: float) -> float:
        run = es.simulate(
            model,
            None,
            speed_kmh=10,
            duration_s=3.0,
            dt_s=dt,
            output_dt_s=2e-3,
            record_states=True,
            initial_displacement=disp,
            initial_velocity=vel,
        )
        E = _energy(ref, model, run.states)
        assert E[0] > 0
        return float(np.abs(E - E[0]).max() / E[0])

    # RK4 loses |R(iωh)|² − 1 ≈ −(ωh)⁶/72 per step: the drift is small and
    # falls as h⁵ (32× per halving) — a wrong force law would not conserve at all.
    d1, d2 = drift(2e-4), drift(1e-4)
    assert d1 < 2e-6, d1
    assert d1 / d2 > 20, (d1, d2)
    # Control: the damped model loses energy, so the check above can fail.
    damped = PRESETS[name]().with_contact("bilateral")
    run_d = es.simulate(
        damped,
        None,
        speed_kmh=10,
        duration_s=3.0,
        dt_s=2e-4,
        output_dt_s=2e-3,
        record_states=True,
        initial_displacement=disp,
        initial_velocity=vel,
    )
    E_d = _energy(RefModel(damped.to_dict()), damped, run_d.states)
    assert E_d[-1] < 0.5 * E_d[0]


def test_free_decay_frequencies_match_eigenvalues() -> None:
    model = es.preset("cano2024", contact="bilateral")
    info = model.info()
    ref = RefModel(model.to_dict())
    K, _ = linear_matrices(ref)
    # Undamped frequencies from the reference's own generalised eigenproblem.
    w2, shapes = scipy.linalg.eigh(K, ref.M)
    np.testing.assert_allclose(info.undamped_frequencies_hz, np.sqrt(w2) / (2 * np.pi), rtol=1e-6)
    for mode in range(2):
        shape = shapes[:, mode] / np.abs(shapes[:, mode]).max() * 1e-3
        run = es.simulate(
            model,
            None,
            speed_kmh=10,
            duration_s=3.0,
            dt_s=1e-4,
            output_dt_s=1e-4,
            record_states=True,
            initial_displacement=list(shape),
        )
        # Modal coordinate of this mode (damping couples the modes slightly).
        z = (np.linalg.inv(shapes) @ np.array([run.states["z_m"], run.states["theta_rad"]]))[mode]
        t = run.t_s
        s = np.sign(z)
        idx = np.nonzero(s[1:] != s[:-1])[0]
        # Linear interpolation of the zero crossings; half a period between crossings.
        tc = t[idx] - z[idx] * (t[idx + 1] - t[idx]) / (z[idx + 1] - z[idx])
        f_sim = (len(tc) - 1) / (2 * (tc[-1] - tc[0]))
        f_n, zeta = info.mode_frequencies_hz[mode], info.mode_damping_ratios[mode]
        f_d = f_n * np.sqrt(1 - zeta**2)
        assert f_sim == pytest.approx(f_d, rel=2e-3), (mode, f_sim, f_d)


@pytest.mark.parametrize("name", PRESETS)
def test_static_equilibrium_is_a_fixed_point(name: str) -> None:
    run = es.simulate(PRESETS[name](), None, speed_kmh=15, duration_s=2.0, dt_s=1e-3, record_states=True)
    for ch in es.SENSOR_CHANNELS:
        assert np.abs(run[ch]).max() < 1e-12
    info = PRESETS[name]().info()
    np.testing.assert_allclose(run["front_tire_force_n"], info.static_load_n[0], rtol=1e-12)


def test_seed000_undamped_frequencies_match_reference() -> None:
    model = PRESETS["seed000"]()
    ref = RefModel(model.to_dict())
    K, _ = linear_matrices(ref)
    w2 = scipy.linalg.eigh(K, ref.M, eigvals_only=True)
    np.testing.assert_allclose(model.info().undamped_frequencies_hz, np.sqrt(w2) / (2 * np.pi), rtol=1e-6)


def test_rear_input_is_front_input_delayed_by_wheelbase() -> None:
    run = es.simulate(
        es.preset("cano2024"), es.obstacle("A"), speed_kmh=19, duration_s=1.2, dt_s=1e-4, output_dt_s=1e-4
    )
    delay_s = 0.79 / V_MPS
    k = int(round(delay_s / 1e-4))
    np.testing.assert_allclose(
        run["rear_road_h_m"][k:], run["front_road_h_m"][:-k], atol=1e-3 * 0.01 + 1e-12 + 0.01 * 1e-4 * V_MPS / 0.0005
    )
    t_front = run.t_s[np.argmax(run["front_road_h_m"] > 0)]
    assert t_front == pytest.approx(es.road.OBSTACLE_DEFAULT_X_M / V_MPS, abs=2e-4)
    assert t_front == pytest.approx(0.81, abs=0.005)  # seed 000: front wheel meets the obstacle at about 0.81 s


@pytest.mark.parametrize("fs_hz, start_s", [(200.0, 0.0), (500.0, 0.0123)])
def test_integrate_and_dump_is_the_window_mean_of_the_acceleration(fs_hz: float, start_s: float) -> None:
    # Fine steps: the trapezoid oracle must resolve the 0.1 ms edge impulses.
    dt = 2.5e-5
    run = es.simulate(
        es.preset("cano2024"),
        es.obstacle("A"),
        speed_kmh=19,
        duration_s=1.3,
        dt_s=dt,
        output_dt_s=dt,
        acquisition_rate_hz=fs_hz,
        acquisition_start_s=start_s,
    )
    assert run.acquired is not None and run.acquired_t_s is not None
    np.testing.assert_allclose(np.diff(run.acquired_t_s), 1 / fs_hz, rtol=1e-9)
    assert run.acquired_t_s[0] == pytest.approx(start_s)
    half = int(round(0.5 / fs_hz / dt))
    k0 = np.rint(run.acquired_t_s / dt).astype(int)
    lo, hi = np.maximum(k0 - half, 0), k0 + half
    # A window that holds a corner of the block (a kink of the road under either contact) is left out:
    # the core takes such a step's road as straight (the damper's exact impulse c dh over the step), and
    # a trapezoid over the point samples (each its own step's first stage) does not integrate that impulse.
    corners = np.concatenate(
        [np.flatnonzero(np.abs(np.diff(run[f"{w}_road_h_m"], 2)) > 1e-9) + 1 for w in ("front", "rear")]
    )
    clean = ~np.any((corners[None, :] >= lo[:, None] - 1) & (corners[None, :] <= hi[:, None] + 1), axis=1)
    assert 0 < (~clean).sum() <= 16, (~clean).sum()  # the block's 2 x 4 corners, each in one or two windows
    for ch in es.SENSOR_CHANNELS:
        a = run[ch]
        # Trapezoid integral of the point-sampled acceleration over each window
        # (the scooter is at rest before t = 0).
        cum = np.concatenate([[0.0], np.cumsum(0.5 * (a[1:] + a[:-1]) * dt)])
        want = (cum[hi] - cum[lo]) * fs_hz
        rms = np.sqrt(np.mean(want**2))
        # Off the corners both are quadratures of a smooth acceleration: they agree to ~5e-4 of its RMS.
        assert np.abs(run.acquired[ch] - want)[clean].max() < 0.002 * rms + 0.005, ch
    with pytest.raises(es.ParameterError) as e:
        es.simulate(
            es.preset("cano2024"),
            None,
            speed_kmh=19,
            duration_s=0.1,
            dt_s=3e-4,
            acquisition_rate_hz=500.0,
            output_dt_s=None,
        )
    assert e.value.parameter == "dt_s"


@pytest.mark.parametrize("name", PRESETS)
@pytest.mark.parametrize("wavelength_m", [4.0, 0.9, 0.35])
def test_frequency_response_matches_steady_state_of_a_sine_road(name: str, wavelength_m: float) -> None:
    # End-to-end: the time simulation over a sine road (bilateral, so linear for
    # linear tires; small amplitude for the quadratic ones) settles to the
    # frequency response, including the rear wheel's delay.
    model = PRESETS[name]().with_contact("bilateral")
    speed_kmh = 18.0
    v = speed_kmh / 3.6
    f_hz = v / wavelength_m
    amp = 1e-5
    # A fine tabulated sine: its piecewise-constant slope costs RK4 accuracy
    # at every knot (up to 0.4 % at 0.5 mm / 0.1 ms, 0.02 % at 0.25 mm).
    x = np.arange(-1.0, 45.0, 0.00025)
    road = es.Profile(x, amp * np.sin(2 * np.pi * x / wavelength_m))
    run = es.simulate(model, road, speed_kmh=speed_kmh, duration_s=8.0, dt_s=1e-4, output_dt_s=2e-4)
    H = model.frequency_response(speed_kmh, [f_hz])
    t = run.t_s
    keep = t > 4.0  # transients of the lightest-damped mode (ζ ≈ 0.02) have died out
    basis = np.column_stack([np.sin(2 * np.pi * f_hz * t[keep]), np.cos(2 * np.pi * f_hz * t[keep])])
    for ch in ["deck_az", "front_hub_az", "rear_hub_az", "handlebar_az", "rear_tire_force_n"]:
        y = run[ch][keep] - (model.info().static_load_n[1] if ch == "rear_tire_force_n" else 0.0)
        (s_coef, c_coef), *_ = np.linalg.lstsq(basis, y, rcond=None)
        # h_f = amp sin(ωt) = Im(amp e^{iωt}): the response is Im(amp H e^{iωt}).
        want = amp * H[ch][0]
        got = complex(s_coef, c_coef)  # Im(A e^{iωt}) = Re(A) sin + Im(A) cos
        assert abs(got - want) < 3e-3 * abs(want), (ch, got, want)


def test_varying_speed_agrees_with_independent_reference() -> None:
    # Accelerating from 12 to 22 km/h over a bump: positions are the exact
    # integral of the piecewise-linear speed; ḣ uses the instantaneous speed.
    # Bilateral contact keeps the problem smooth (the wheel would lift off).
    model = es.preset("cano2024", contact="bilateral")
    t_knots = np.array([0.0, 0.4, 1.2])
    v_knots = np.array([12.0, 12.0, 22.0]) / 3.6
    bump = es.Obstacle("sine_bump", {"start_x_m": 1.5, "length_m": 0.4, "height_m": 0.008})
    run = es.simulate(
        model,
        bump,
        duration_s=1.5,
        dt_s=1e-4,
        output_dt_s=1e-3,
        speed_profile=(t_knots, v_knots * 3.6),
        record_states=True,
    )
    ref = RefModel(model.to_dict())
    road = sine_bump_road(1.5, 0.4, 0.008)

    def x_v(t: float) -> tuple[float, float]:
        # Independent: integrate the speed numerically with a fine trapezoid rule.
        tt = np.linspace(0.0, t, 2001)
        vv = np.interp(tt, t_knots, v_knots)
        return float(np.trapezoid(vv, tt)), float(np.interp(t, t_knots, v_knots))

    n = ref.n

    def rhs(t: float, y: np.ndarray) -> np.ndarray:
        x, v = x_v(t)
        hf, sf = road(x)
        hr, sr = road(x - ref.wheelbase)
        Q, _, _ = ref.forces(y[:n], y[n:], (hf, sf * v, hr, sr * v))
        return np.concatenate([y[n:], ref.Minv @ Q])

    from scipy.integrate import solve_ivp

    sol = solve_ivp(
        rhs, (0.0, 1.5), np.zeros(2 * n), method="DOP853", t_eval=run.t_s, rtol=1e-10, atol=1e-13, max_step=5e-4
    )
    assert sol.status == 0
    assert _nrmse(run.states["z_m"], sol.y[0]) < 1e-4
    assert _nrmse(run.states["theta_rad"], sol.y[1]) < 1e-4
    # The rear wheel meets the bump when the scooter has travelled one more wheelbase.
    t_front = run.t_s[np.argmax(run["front_road_h_m"] > 0)]
    t_rear = run.t_s[np.argmax(run["rear_road_h_m"] > 0)]
    assert x_v(t_rear)[0] - x_v(t_front)[0] == pytest.approx(0.79, abs=0.01)
