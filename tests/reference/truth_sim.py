"""Independent truth simulator for concealed-effect cases (numpy only; shares no code with the Rust core).

It writes case folders in the FORMAT.md layout whose recordings contain an effect the
baseline leaves out, formulated here in its own way:

* ``tire_liftoff``: tyre force max(0, k d + c d') while d > 0, else 0;
* ``frame_flex``: a handlebar point mass *added* on a stem spring-damper at the handlebar point;
* ``rider_biodynamics``: the 2-DOF chain in place of the rigid rider;
* ``hand_arm_coupling``: a spring-damper from the handlebar point to the rider's upper mass
  (on a biodynamic baseline), no preload; optionally (``hand_arm_foreaft``) seed 000 Table 3's
  fore-aft spring-damper between the handlebar and a rider-side point, acting on the pitch;
* ``tire_nonlinear_stiffness``: F = k d + (k / d_ref) d |d| (hardening);
* ``tire_enveloping``: the road seen through a raised-cosine (Hann) contact-patch window;
* ``sensor_lowpass``: a first-order analog sensor pole (or a second-order Butterworth, integrated
  by its own RK4) acting on the acceleration before the integrate-and-dump;
* ``rear_suspension`` (outside the library): the rear wheel as an unsprung mass on a spring-damper;
* ``posture_change`` (outside the library, local in time): from a time in the middle of the run
  on, the 2-DOF rider's springs x f^2 and dampers x f (the rider bends the knees).

Outside the library too, each with the ``found`` place and dependence a right answer names
(:data:`FOUND`), written here in their own way:

* ``rear_runout2``: the rear wheel out of round twice per revolution, extra road height
  a sin(2 s / R + phi) under the rear contact, s the distance rolled, R the case's rear ``radius_m``;
* ``front_runout1``: the front wheel out of round once per revolution, a sin(s / R + phi + turn_run), the
  wheel's angle at each run's start (``turn_run``) its own, as on real passes;
* ``front_bump_stop``: a stop in the front tyre, k_s max(0, d - gap), k_s 1.5-3 k, the gap 2-4 mm beyond the
  static deflection;
* ``rider_knee_friction``: dry friction F_c tanh(e' / v0) in the standing rider's legs (the lower
  element, deck to m_A) of a biodynamic baseline;
* ``bar_sensor_tilt``: the handlebar accelerometer tilted fore and aft by 10-20 degrees (along a raked stem): it reads
  sin(alpha) of the handlebar's fore-aft acceleration besides its vertical one;
* ``deck_sensor_offset``: the deck accelerometer 8-15 cm fore or aft of where the baseline puts it:
  it reads the vertical acceleration there, dx theta'' more;
* ``rear_tire_softening``: the rear tyre's stiffness k (1 + r t), r = -(4-7) % per second, t from the
  start of the simulated run, on 5 s runs over two blocks 2.5 s apart (``none_long``: the same runs,
  parameter errors only).

Cases are on the block roads of seed 000 Table 1, or (posture change) on ISO 8608 random roads
written here as a sum of sines; at 500 Hz, or 200 Hz for the ``_200`` cases.

Equations are written in absolute coordinates with gravity and tyre preload (the static
state is solved first), integrated by classical RK4 on a fixed grid aligned with the samples.
"""

from __future__ import annotations

import json
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

G = 9.81
CHANNELS = ("front_hub_az", "rear_hub_az", "deck_az", "handlebar_az")
BLOCKS = {"A": (0.010, 0.080), "B": (0.010, 0.020), "C": (0.004, 0.040)}


def nominal_baseline(rider_mass_kg: float = 75.0) -> dict:
    return {
        "rider_model": "rigid",
        "frame": {"mass_kg": 6.9, "cog_x_m": 0.078, "cog_z_m": 0.17, "iyy_cog_kgm2": 1.15},
        "front_wheel": {"x_m": 0.399, "z_m": 0.06, "mass_kg": 3.6, "radius_m": 0.127},
        "rear_wheel": {"x_m": -0.391, "z_m": -0.06, "mass_kg": 1.0, "radius_m": 0.1},
        "tire_front": {"law": "linear", "contact": "unilateral", "k_n_per_m": 1.0e5, "c_ns_per_m": 100.0},
        "tire_rear": {"law": "linear", "contact": "unilateral", "k_n_per_m": 1.0e5, "c_ns_per_m": 95.0},
        "rider": {
            "mass_kg": rider_mass_kg,
            "cog_x_m": 0.0,
            "cog_z_m": 0.7181,
            "iyy_cog_kgm2": 13.0 * rider_mass_kg / 71.0,
        },
        "handlebar": {"x_m": 0.45, "z_m": 1.0},
        "sensors": {
            c: {"x_m": x, "z_m": z} for c, x, z in zip(CHANNELS, (0.399, -0.391, 0.0, 0.45), (0.06, -0.06, 0.0, 1.0))
        },
    }


def block_road(
    x_first: float, x_obs: float, x_end: float, height: float, length: float, chamfer: float = 0.0005
) -> tuple[np.ndarray, np.ndarray]:
    x = np.arange(x_first, x_end, 0.001)
    edges = np.array([x_obs, x_obs + chamfer, x_obs + length - chamfer, x_obs + length])
    x = np.unique(np.concatenate([x, edges]))
    h = np.interp(x, edges, [0.0, height, height, 0.0], left=0.0, right=0.0)
    return x, h


def hann_patch(x: np.ndarray, h: np.ndarray, length_m: float) -> tuple[np.ndarray, np.ndarray]:
    dx = 0.0002
    xs = np.arange(x[0], x[-1], dx)
    hs = np.interp(xs, x, h)
    n = max(3, int(length_m / dx) | 1)
    w = np.hanning(n)
    w /= w.sum()
    return xs, np.convolve(np.pad(hs, n // 2, mode="edge"), w, mode="valid")


@dataclass
class Truth:
    """The real scooter of a concealed case: baseline block values times errors, plus effects."""

    base: dict
    effects: dict = field(default_factory=dict)  # name -> parameters


def format_mass_geometry(b: dict, rider_rigid: bool) -> tuple[float, float, float, float]:
    """FORMAT.md's definition, item 1: one rigid body of frame, wheels (point masses) and, if
    `rider_rigid`, the rider: mass, CoG x and z, pitch inertia about the CoG (Steiner)."""
    parts = [(b["frame"]["mass_kg"], b["frame"]["cog_x_m"], b["frame"]["cog_z_m"], b["frame"]["iyy_cog_kgm2"])]
    for w in ("front_wheel", "rear_wheel"):
        parts.append((b[w]["mass_kg"], b[w]["x_m"], b[w]["z_m"], 0.0))
    if rider_rigid:
        r = b["rider"]
        parts.append((r["mass_kg"], r["cog_x_m"], r["cog_z_m"], r["iyy_cog_kgm2"]))
    m = sum(p[0] for p in parts)
    xg = sum(p[0] * p[1] for p in parts) / m
    zg = sum(p[0] * p[2] for p in parts) / m
    J = sum(p[3] + p[0] * ((p[1] - xg) ** 2 + (p[2] - zg) ** 2) for p in parts)
    return m, xg, zg, J


def _body(b: dict, rider_rigid: bool):
    m, xg, _, J = format_mass_geometry(b, rider_rigid)
    return m, xg, J


def _static_deflection(k: float, k2: float, F: float) -> float:
    """The tyre deflection under the static load ``F`` of the law F = k d + k2 d^2."""
    return F / k if k2 == 0 else (-k + np.sqrt(k * k + 4 * k2 * F)) / (2 * k2)


def _tire_force(k, c, d0, h, hd, w, wd, k2=0.0, stop_=None, unilateral=False):
    """A tyre's force: spring (hardening with ``k2``), damper, the bump stop ``stop_`` beyond its gap, and a
    unilateral contact's lift-off."""
    d = d0 + h - w
    F = k * d + k2 * d * abs(d) + c * (hd - wd)
    if stop_ is not None and d > stop_["gap_m"]:
        F += stop_["k_n_per_m"] * (d - stop_["gap_m"])
    if unilateral:
        F = max(F, 0.0) if d > 0 else 0.0
    return F


def _road_heights(
    xfc: np.ndarray,
    x_road: np.ndarray,
    h_road: np.ndarray,
    wb: float,
    b: dict,
    runout: dict | None,
    runout_front: dict | None,
    front_start_x_m: float,
) -> tuple[np.ndarray, np.ndarray]:
    """The road height under the front and the rear contact at the front contact's abscissae ``xfc``, each
    wheel's runout added."""
    hf = np.interp(xfc, x_road, h_road)
    hr = np.interp(xfc - wb, x_road, h_road)
    (rf, _), (rr, _) = _runouts(xfc, xfc[0], b, runout, runout_front, front_start_x_m)
    return hf + rf, hr + rr


def _runouts(
    xfc: np.ndarray,
    x_origin: float,
    b: dict,
    runout: dict | None,
    runout_front: dict | None,
    front_start_x_m: float,
) -> tuple[tuple[np.ndarray, np.ndarray], tuple[np.ndarray, np.ndarray]]:
    """Each wheel's runout height and its slope per metre rolled, ((front, d/dx), (rear, d/dx)), at the front
    contact's abscissae ``xfc``, the distance rolled counted from ``x_origin``."""
    zero = np.zeros_like(xfc)
    front, rear = (zero, zero), (zero, zero)
    if runout:
        # Distance rolled since the grid's start; the phase is drawn, so the origin does not matter.
        w = 2.0 / b["rear_wheel"]["radius_m"]
        u = w * (xfc - x_origin) + runout["phase_rad"]
        rear = (runout["amplitude_m"] * np.sin(u), runout["amplitude_m"] * w * np.cos(u))
    if runout_front:
        # Once per revolution, the wheel's angle at each run's start its own: a fraction of a turn read
        # off the run's start abscissa (drawn per run), as arbitrary as where a rider starts a pass.
        turn = 2 * np.pi * ((front_start_x_m * 7919.0) % 1.0)
        w = 1.0 / b["front_wheel"]["radius_m"]
        u = w * (xfc - x_origin) + runout_front["phase_rad"] + turn
        front = (runout_front["amplitude_m"] * np.sin(u), runout_front["amplitude_m"] * w * np.cos(u))
    return front, rear


def _time_factors(
    t: np.ndarray, t_first: float, soften: dict | None, posture: dict | None
) -> tuple[np.ndarray, np.ndarray]:
    """At times ``t``: the rear tyre's stiffness scale (1 without softening; softening counts from ``t_first``,
    the grid's start) and whether the rider's posture has changed (never without a posture change)."""
    ks = 1.0 + soften["rate_per_s"] * (t - t_first) if soften else np.ones_like(t)
    late = t >= posture["t_s"] if posture else np.zeros(len(t), bool)
    return ks, late


def _sub_step_roads(
    under: _RoadUnder, ta: float, tb: float, t_first: float, soften: dict | None, posture: dict | None
) -> list[tuple]:
    """The stage roads (start, middle, end) of a sub-step from ``ta`` to ``tb`` that lies on one linear piece
    of road under each contact: (heights and rates, the rear tyre's stiffness scale, the posture) each."""
    tt = np.array([ta, 0.5 * (ta + tb), tb])
    factors = zip(*(f.tolist() for f in _time_factors(tt, t_first, soften, posture)))
    return [(*r, *f) for r, f in zip(under.on_pieces(tt, 0.5 * (ta + tb)), factors)]


def _rk4(accel, q: np.ndarray, v: np.ndarray, h: float, r1, r2, r4) -> tuple[np.ndarray, np.ndarray]:
    """One classical RK4 step of length ``h`` of q' = v, v' = accel(q, v, road), the stage roads ``r1``
    (start), ``r2`` (middle, both middle stages), ``r4`` (end)."""
    a1 = accel(q, v, r1)
    q2, v2 = q + 0.5 * h * v, v + 0.5 * h * a1
    a2 = accel(q2, v2, r2)
    q3, v3 = q + 0.5 * h * v2, v + 0.5 * h * a2
    a3 = accel(q3, v3, r2)
    q4, v4 = q + h * v3, v + h * a3
    a4 = accel(q4, v4, r4)
    return q + h / 6 * (v + 2 * v2 + 2 * v3 + v4), v + h / 6 * (a1 + 2 * a2 + 2 * a3 + a4)


def _march(accel, sensor_vel, nq: int, dt: float, roads: list, cuts: dict, on_pieces) -> np.ndarray:
    """The sensors' velocities on the step grid from rest: RK4 steps of q' = v, v' = accel(q, v, road) on the
    grid's stage ``roads`` (three per step, shared ends), a step in ``cuts`` as sub-steps between its cut
    times on their own roads (``on_pieces``)."""
    steps = (len(roads) - 1) // 2
    q = np.zeros(nq)
    v = np.zeros(nq)
    vel = np.empty((steps + 1, 4))
    vel[0] = sensor_vel(q, v)
    for i in range(steps):
        if i in cuts:
            ts = cuts[i]
            for ta, tb in zip(ts[:-1], ts[1:]):
                q, v = _rk4(accel, q, v, tb - ta, *on_pieces(ta, tb))
        else:
            j = 2 * i
            q, v = _rk4(accel, q, v, dt, roads[j], roads[j + 1], roads[j + 2])
        vel[i + 1] = sensor_vel(q, v)
    return vel


@dataclass(frozen=True)
class _RoadUnder:
    """The road under the two contacts: the piecewise-linear road (``x_road``, ``h_road``), the rear contact
    ``wb`` behind the front one, the front contact at ``x0_m + speed_mps t``, each wheel's runout (the
    distance rolled counted from ``x_origin``; the front one's angle at the run's start read off
    ``front_start_x_m``)."""

    x_road: np.ndarray
    h_road: np.ndarray
    wb: float
    speed_mps: float
    x0_m: float
    x_origin: float
    b: dict
    runout: dict | None
    runout_front: dict | None

    front_start_x_m: float

    def _runouts(self, xfc: np.ndarray):
        return _runouts(xfc, self.x_origin, self.b, self.runout, self.runout_front, self.front_start_x_m)

    def exact_rates_near(
        self, vertices: np.ndarray, xfc: np.ndarray, hfd: np.ndarray, hrd: np.ndarray, reach_m: float
    ) -> None:
        """Overwrite the rates ``hfd``, ``hrd`` (at the front contact's abscissae ``xfc``) within ``reach_m``
        of one of ``vertices`` by the exact rates of the pieces they lie on (runout's included)."""
        for contact, off, rate in ((0, 0.0, hfd), (1, self.wb, hrd)):
            near = _near_vertices(xfc - off, vertices, reach_m)
            runout_slope = self._runouts(xfc[near])[contact][1]
            rate[near] = self.speed_mps * (_segment_slope(xfc[near] - off, self.x_road, self.h_road) + runout_slope)

    def on_pieces(self, tt: np.ndarray, t_mid: float) -> list[tuple[float, float, float, float]]:
        """(front height, its rate, rear height, its rate) at times ``tt``, each contact's road the linear
        piece it is on at ``t_mid``, extended over ``tt``."""
        xs, x_mid = self.x0_m + self.speed_mps * tt, self.x0_m + self.speed_mps * t_mid
        (rf, rfs), (rr, rrs) = self._runouts(xs)
        cols = []
        for off, r, rs in ((0.0, rf, rfs), (self.wb, rr, rrs)):
            s = _segment_slope(np.array([x_mid - off]), self.x_road, self.h_road)[0]
            h0 = np.interp(x_mid - off, self.x_road, self.h_road)
            cols += [h0 + s * (xs - x_mid) + r, self.speed_mps * (s + rs)]
        return list(zip(*(c.tolist() for c in cols)))


#: A road vertex is a sharp edge where the road's slope jumps by more than this (dimensionless, m/m): a
#: block's chamfer corners (slope jumps of order 1-20) are, the vertices of a sampled smooth road (random
#: roads at 1 mm: jumps below 1e-3; an enveloped road's) are not.
SHARP_SLOPE_JUMP = 0.01


def _sharp_vertices(x_road: np.ndarray, h_road: np.ndarray) -> np.ndarray:
    """The abscissae of the piecewise-linear road's vertices where its slope jumps by more than
    :data:`SHARP_SLOPE_JUMP`."""
    slope = np.diff(h_road) / np.diff(x_road)
    jump = np.abs(np.diff(slope))
    return x_road[1:-1][jump > SHARP_SLOPE_JUMP]


def _near_vertices(x: np.ndarray, vertices: np.ndarray, reach_m: float) -> np.ndarray:
    """Whether each of ``x`` (ascending) is within ``reach_m`` of one of ``vertices``."""
    near = np.zeros(len(x), bool)
    lo = np.searchsorted(x, vertices - reach_m, side="left")
    hi = np.searchsorted(x, vertices + reach_m, side="right")
    for a, c in zip(lo, hi):
        near[a:c] = True
    return near


def _corner_cuts(
    vertices: np.ndarray,
    offsets_m: tuple[float, ...],
    x0_m: float,
    speed_mps: float,
    th: np.ndarray,
    dt: float,
) -> dict[int, np.ndarray]:
    """Per step (of the half-step grid ``th``) that holds one of ``vertices`` under a contact, the step's
    times cut at each: {step: [t0, ..., t1]}. The front contact is at ``x0_m + speed_mps t``, a contact
    ``offsets_m`` behind it (0 for the front, the wheelbase for the rear)."""
    t_v = np.concatenate([(vertices + off - x0_m) / speed_mps for off in offsets_m])
    t_start, n_steps = th[0], (len(th) - 1) // 2
    cuts: dict[int, list[float]] = {}
    for tv in np.sort(t_v):
        i = int(np.floor((tv - t_start) / dt))
        # A vertex on a step's boundary (to rounding) cuts both steps it touches, so neither reads the
        # grid's one-sided rate there.
        for k in {i - 1, i, i + 1}:
            if not 0 <= k < n_steps:
                continue
            a, c = float(th[2 * k]), float(th[2 * k + 2])
            if a - 1e-12 <= tv <= c + 1e-12:
                cuts.setdefault(k, [a, c])
                if a < tv < c:
                    cuts[k].append(float(tv))
    return {k: np.unique(ts) for k, ts in cuts.items()}


def _segment_slope(x: np.ndarray, x_road: np.ndarray, h_road: np.ndarray) -> np.ndarray:
    """The slope of the road's linear piece that holds each of ``x`` (the piece to the right at a vertex;
    0 off the road's ends, where np.interp holds the end heights)."""
    k = np.searchsorted(x_road, x, side="right") - 1
    inside = (k >= 0) & (k < len(x_road) - 1)
    kk = np.clip(k, 0, len(x_road) - 2)
    slope = (h_road[kk + 1] - h_road[kk]) / (x_road[kk + 1] - x_road[kk])
    return np.where(inside, slope, 0.0)


def _sensor_lowpass(vel: np.ndarray, lp: dict, dt: float) -> np.ndarray:
    """The sensors' low-pass (``sensor_lowpass``: first order, or a second-order Butterworth) on the velocities
    sampled every ``dt``."""
    if lp.get("order", 1) == 1:
        # First-order sensor pole on the acceleration = the same pole on the velocity (linear, zero initial state).
        wc = 2 * np.pi * lp["cutoff_hz"]
        alpha = 1 - np.exp(-wc * dt)
        y = np.empty_like(vel)
        y[0] = vel[0]
        for i in range(1, len(vel)):
            y[i] = y[i - 1] + alpha * (vel[i] - y[i - 1])
        return y
    else:
        # Second-order Butterworth (zeta = 1/sqrt 2, -3 dB at cutoff_hz) on the velocity, by RK4 on the
        # step grid with the input linear between steps: y'' = w^2 (u - y) - 2 zeta w y'.
        if lp["order"] != 2:
            raise ValueError("sensor_lowpass order must be 1 or 2")
        w = 2 * np.pi * lp["cutoff_hz"]
        zt = 1 / np.sqrt(2.0)

        def f(yy, u):
            return np.stack([yy[1], w * w * (u - yy[0]) - 2 * zt * w * yy[1]])

        yy = np.stack([vel[0], np.zeros(4)])
        y = np.empty_like(vel)
        y[0] = vel[0]
        for i in range(1, len(vel)):
            u0, u1 = vel[i - 1], vel[i]
            um = 0.5 * (u0 + u1)
            k1 = f(yy, u0)
            k2 = f(yy + 0.5 * dt * k1, um)
            k3 = f(yy + 0.5 * dt * k2, um)
            k4 = f(yy + dt * k3, u1)
            yy = yy + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
            y[i] = yy[0]
        return y


def _sensor_velocities(
    v: np.ndarray,
    xg: float,
    sensor_x: tuple[float, float, float, float],
    bar_height_over_cog: float,
    offset: dict | None,
    tilt: dict | None,
    flex: dict | None,
    susp: dict | None,
    idx: dict[str, int],
) -> np.ndarray:
    """The four sensors' vertical velocities (front hub, rear hub, deck, handlebar) from the state's velocities
    ``v``: the rigid body's at each sensor's abscissa, then each sensor's own effect."""
    zd, thd = v[0], v[1]
    out = [zd + (x - xg) * thd for x in sensor_x]
    if offset:
        out[2] += offset["dx_m"] * thd
    if tilt:
        # Tilted fore and aft: sin(alpha) of the handlebar's fore-aft velocity, -(z_h - z_G) theta'.
        out[3] += np.sin(np.radians(tilt["angle_deg"])) * (-bar_height_over_cog * thd)
    if flex:
        out[3] = v[idx["zh"]]
    if susp:
        out[1] = v[idx["zw"]]
    return np.array(out)


def _without_rear_wheel(m: float, xg: float, J: float, mw: float, xr: float) -> tuple[float, float, float]:
    """The rigid body's mass, centre of gravity and pitch inertia once the rear wheel's mass ``mw`` (at ``xr``)
    is its own body (a rear suspension)."""
    m -= mw  # the wheel leaves the rigid body
    xg2 = (m + mw) * xg / m - mw * xr / m
    J = J - mw * (xr - xg) ** 2 - m * (xg2 - xg) ** 2
    return m, xg2, J


def _rider_block(bio: dict) -> tuple[float, float, float, float, float, float]:
    """The two-mass rider's masses, springs and dampers: (m_a, m_b, k_a, k_b, c_a, c_b)."""
    ma, mb, ka, kb, ca, cb = (
        bio[k] for k in ("m_a_kg", "m_b_kg", "k_a_n_per_m", "k_b_n_per_m", "c_a_ns_per_m", "c_b_ns_per_m")
    )
    return ma, mb, ka, kb, ca, cb


def _hand_fore_aft(hand: dict | None, zg: float) -> tuple[float, float, float]:
    """The fore-aft hand element: (its rider-side pivot's height, its stiffness, its damping), zeros without
    hands."""
    if not hand:
        return 0.0, 0.0, 0.0
    return hand.get("pivot_fraction", 0.0) * zg, hand.get("kx_n_per_m", 0.0), hand.get("cx_ns_per_m", 0.0)


def simulate_truth(
    t: Truth,
    x_road: np.ndarray,
    h_road: np.ndarray,
    *,
    front_start_x_m: float,
    speed_mps: float,
    tau_s: float,
    fs: float,
    n: int,
    dt: float = 5e-5,
) -> dict[str, np.ndarray]:
    """Integrate-and-dump recording (no noise, no bias) of one run."""
    b = t.base
    eff = t.effects
    bio = eff.get("rider_biodynamics")
    flex = eff.get("frame_flex")
    hand = eff.get("hand_arm_coupling")
    susp = eff.get("rear_suspension")
    lp = eff.get("sensor_lowpass")
    runout = eff.get("rear_runout2")
    runout_front = eff.get("front_runout1")
    stop = eff.get("front_bump_stop")
    knee = eff.get("rider_knee_friction")
    tilt = eff.get("bar_sensor_tilt")
    offset = eff.get("deck_sensor_offset")
    soften = eff.get("rear_tire_softening")
    unilateral = "tire_liftoff" in eff or b["tire_front"]["contact"] == "unilateral"
    if "tire_enveloping" in eff:
        x_road, h_road = hann_patch(x_road, h_road, eff["tire_enveloping"]["patch_length_m"])
    m, xg, J = _body(b, bio is None)
    xf, xr = b["front_wheel"]["x_m"], b["rear_wheel"]["x_m"]
    wb = xf - xr
    kf, cf = b["tire_front"]["k_n_per_m"], b["tire_front"]["c_ns_per_m"]
    kr, cr = b["tire_rear"]["k_n_per_m"], b["tire_rear"]["c_ns_per_m"]
    xa = 0.0
    ma, mb, ka, kb, ca, cb = _rider_block(bio) if bio else (0.0,) * 6
    mr = ma + mb
    posture = eff.get("posture_change")
    mh = flex["mass_kg"] if flex else 0.0
    xh = b["handlebar"]["x_m"]
    mw = susp["wheel_mass_kg"] if susp else 0.0
    m, xg, J = _without_rear_wheel(m, xg, J, mw, xr) if susp else (m, xg, J)
    # Static loads: everything's weight over the two contacts (moment balance about the front contact).
    M = m + mr + mh + mw
    mom = m * xg + mr * xa + mh * xh + mw * xr
    Fr0 = G * (M * xf - mom) / wb
    Ff0 = G * M - Fr0
    quad = eff.get("tire_nonlinear_stiffness")
    # Hardening law F = k d + k2 d^2 with k2 = k / d_ref: the static deflection solves the quadratic.
    k2f = kf / quad["d_ref_m"] if quad else 0.0
    k2r = kr / quad["d_ref_m"] if quad else 0.0

    d0f, d0r = _static_deflection(kf, k2f, Ff0), _static_deflection(kr, k2r, Fr0)
    # The front stop engages a drawn distance beyond the static deflection (so it carries nothing at rest).
    stop_front = {"k_n_per_m": stop["k_n_per_m"], "gap_m": d0f + stop["extra_gap_m"]} if stop else None
    # Fore-aft hand element: the handlebar's fore-aft displacement -(z_h - z_p) theta relative to a
    # rider-side point at height z_p (between the feet, z = 0, and the body's centre of gravity).
    zg = format_mass_geometry(b, bio is None)[2]
    z_bar = b["handlebar"]["z_m"]
    z_piv, kx, cx = _hand_fore_aft(hand, zg)
    # Time grid aligned with the samples (t = 0 is the first sample), starting with the rear contact on the first row.
    t0 = (x_road[0] + wb - front_start_x_m) / speed_mps - tau_s
    k0 = int(np.floor(t0 / dt))
    steps = int(np.ceil((n / fs + 0.001) / dt)) - k0 + 2
    th = (k0 + np.arange(2 * steps + 1) * 0.5) * dt  # half-step grid for RK4 stages
    xfc = front_start_x_m + speed_mps * (th + tau_s)
    hf, hr = _road_heights(xfc, x_road, h_road, wb, b, runout, runout_front, front_start_x_m)
    hfd = np.gradient(hf, 0.5 * dt)
    hrd = np.gradient(hr, 0.5 * dt)
    # Rear tyre stiffness along the run (the half-step grid), 1 without softening.
    k_scale_r, late = _time_factors(th, th[0], soften, posture)

    # State: z, th, (za, zb), (zh), (zw), then velocities; (y_lp per sensor) handled separately.
    names = ["z", "t"] + (["za", "zb"] if bio else []) + (["zh"] if flex else []) + (["zw"] if susp else [])
    nq = len(names)
    idx = {k: i for i, k in enumerate(names)}
    ks_s = susp["k_n_per_m"] if susp else 0.0
    cs_s = susp["c_ns_per_m"] if susp else 0.0

    # Rider mode frequencies x f_after (springs x f^2, dampers x f) from the posture change on.
    fa = posture["freq_after"] if posture else 1.0

    def accel(q, v, road):
        # The road's state at the stage: heights and rates under each contact, the rear tyre's stiffness
        # scale, whether the posture has changed.
        hf_j, hfd_j, hr_j, hrd_j, ks_j, late_j = road
        z, th_, zd, thd = q[0], q[1], v[0], v[1]
        wf = z + (xf - xg) * th_
        wfd = zd + (xf - xg) * thd
        if susp:
            wr, wrd = q[idx["zw"]], v[idx["zw"]]
        else:
            wr, wrd = z + (xr - xg) * th_, zd + (xr - xg) * thd
        Ff = _tire_force(kf, cf, d0f, hf_j, hfd_j, wf, wfd, k2f, stop_front, unilateral)
        # A softening rear tyre: F = k(t) d + c d' with the static deflection of t = 0 (the hub sinks).
        Fr = _tire_force(kr * ks_j, cr, d0r, hr_j, hrd_j, wr, wrd, k2r, None, unilateral)
        Fz = Ff - m * G
        My = (xf - xg) * Ff
        a = np.zeros(nq)
        if susp:
            e = (z + (xr - xg) * th_) - wr
            ed = (zd + (xr - xg) * thd) - wrd
            Fs = ks_s * e + cs_s * ed - (Fr0 - mw * G)  # spring force pulling the body down (preloaded)
            Fz += -Fs
            My += (xr - xg) * (-Fs)
            a[idx["zw"]] = (Fr + Fs - mw * G) / mw
        else:
            Fz += Fr
            My += (xr - xg) * Fr
        if bio:
            za, zb, zad, zbd = q[idx["za"]], q[idx["zb"]], v[idx["za"]], v[idx["zb"]]
            wa = z + (xa - xg) * th_
            wad = zd + (xa - xg) * thd
            sk, sc = (fa * fa, fa) if late_j else (1.0, 1.0)
            Fa = sk * ka * (wa - za) + sc * ca * (wad - zad) + mr * G  # legs push the rider up (preloaded)
            if knee:
                Fa += knee["friction_n"] * np.tanh((wad - zad) / knee["v0_mps"])
            Fb = sk * kb * (za - zb) + sc * cb * (zad - zbd) + mb * G
            a[idx["za"]] = (Fa - Fb - ma * G) / ma
            a[idx["zb"]] = (Fb - mb * G) / mb
            Fz -= Fa
            My += (xa - xg) * (-Fa)
        if hand:
            # Hands: handlebar (frame point, or the stem mass) to the upper body, no preload.
            if flex:
                wh, whd = q[idx["zh"]], v[idx["zh"]]
            else:
                wh, whd = z + (xh - xg) * th_, zd + (xh - xg) * thd
            Fc = hand["k_n_per_m"] * (wh - q[idx["zb"]]) + hand["c_ns_per_m"] * (whd - v[idx["zb"]])
            a[idx["zb"]] += Fc / mb
            if flex:
                a[idx["zh"]] -= Fc / mh
            else:
                Fz -= Fc
                My += (xh - xg) * (-Fc)
            if kx or cx:
                u, ud = -(z_bar - z_piv) * th_, -(z_bar - z_piv) * thd
                Fx = -(kx * u + cx * ud)  # on the handlebar, forward positive
                My += Fx * (-(z_bar - z_piv))
        if flex:
            zh, zhd = q[idx["zh"]], v[idx["zh"]]
            wh = z + (xh - xg) * th_
            whd = zd + (xh - xg) * thd
            Fh = flex["k_n_per_m"] * (wh - zh) + flex["c_ns_per_m"] * (whd - zhd) + mh * G
            a[idx["zh"]] += (Fh - mh * G) / mh  # += : the hands' force on the stem mass is already there
            Fz -= Fh
            My += (xh - xg) * (-Fh)
        a[0] = Fz / m
        a[1] = My / J
        return a

    def sensor_vel(q, v):
        return _sensor_velocities(v, xg, (xf, xr, 0.0, xh), z_bar - zg, offset, tilt, flex, susp, idx)

    # Sharp edges. RK4 samples the road's rate at its stages; a chamfer corner inside a step is a jump of
    # rate the stages catch or miss by where the corner falls, so the damper's impulse c dh would jitter
    # with the corner's phase and halving the step would not converge. A step that holds a corner under
    # either contact is cut at the corners into sub-steps, each on one linear piece of the road under
    # each contact (its rate exact there), and the grid's rates next to a corner are the exact ones of
    # the piece they lie on instead of a difference across the corner.
    x0 = front_start_x_m + speed_mps * tau_s
    under = _RoadUnder(x_road, h_road, wb, speed_mps, x0, xfc[0], b, runout, runout_front, front_start_x_m)
    sharp = _sharp_vertices(x_road, h_road)
    cuts = _corner_cuts(sharp, (0.0, wb), under.x0_m, speed_mps, th, dt)
    under.exact_rates_near(sharp, xfc, hfd, hrd, 0.5 * speed_mps * dt)

    def on_pieces(ta: float, tb: float) -> list[tuple]:
        """The stage roads (start, middle, end) of the sub-step from ``ta`` to ``tb``."""
        return _sub_step_roads(under, ta, tb, th[0], soften, posture)

    # Per half-step grid point, the stage road (plain floats: the loop reads them one at a time).
    roads = list(zip(hf.tolist(), hfd.tolist(), hr.tolist(), hrd.tolist(), k_scale_r.tolist(), late.tolist()))
    vel = _march(accel, sensor_vel, nq, dt, roads, cuts, on_pieces)
    t_grid = (k0 + np.arange(steps + 1)) * dt
    if lp:
        vel = _sensor_lowpass(vel, lp, dt)
    tk = np.arange(n) / fs
    half = 0.5 / fs
    vp = np.column_stack([np.interp(tk + half, t_grid, vel[:, c]) for c in range(4)])
    vm = np.column_stack([np.interp(tk - half, t_grid, vel[:, c]) for c in range(4)])
    acc = (vp - vm) * fs
    return {c: acc[:, i] for i, c in enumerate(CHANNELS)}


def biodynamic_block(M: float) -> dict:
    """Seed 000 Table 4 per kg (71 kg reference), written out here independently."""
    s = M / 71.0
    return {
        "m_a_kg": 39.334 * s,
        "m_b_kg": 32.376 * s,
        "k_a_n_per_m": 311690.0 * s,
        "k_b_n_per_m": 39263.0 * s,
        "c_a_ns_per_m": 283.29 * s,
        "c_b_ns_per_m": 310.27 * s,
    }


#: Per effect: what ``strength`` scales (1 = the nominal concealed effect; smaller = weaker).
STRENGTH = {
    "frame_flex": "moving handlebar mass 0.45 kg x s (stem mode 22-40 Hz, zeta 0.02)",
    "sensor_lowpass": "first-order sensor pole at 40 Hz / s",
    "tire_enveloping": "raised-cosine patch of 60 mm x s",
    "tire_nonlinear_stiffness": "stiffness doubles over d_ref = 10 mm / s of extra deflection (static tangent kept)",
    "rider_biodynamics": "rider spring stiffnesses x 1/s^2, dampings x 1/s (s -> 0: rigid)",
    "hand_arm_coupling": "hands' spring 8 kN/m x s, damper 80 N s/m x s",
    "tire_liftoff": "(none: present or not; speeds and obstacles vary)",
    "rear_suspension": "(fixed: 25 kN/m, 300 N s/m)",
    "none": "(parameter errors only)",
    "none_biodynamic": "(parameter errors only, biodynamic baseline)",
    "none_200": "(parameter errors only, 200 Hz sampling)",
    "hand_arm_foreaft": "hands' spring 8 kN/m x s, damper 80 N s/m x s; fore-aft k_D, c_D = 2.5, 3.1 x those x 0.5-2",
    "sensor_lowpass_200": "2nd-order Butterworth sensor at 40-50 Hz / s, sampled at 200 Hz",
    "posture_change": "(fixed: rider modes x 0.55-0.75 from 35-65 % of each 5 s random-road run on)",
    "rear_runout2": "rear wheel runout 0.2-0.4 mm x s, twice per revolution",
    "front_runout1": (
        "front wheel runout 0.25-0.45 mm x s, once per revolution, the wheel's angle at each run's start its own"
    ),
    "front_bump_stop": "front tyre stop 1.5-3 x k, gap 2-4 mm / s beyond the static deflection",
    "rider_knee_friction": "dry friction 25-45 N x s in the rider's legs, v0 0.01-0.02 m/s",
    "bar_sensor_tilt": "handlebar sensor tilted 10-20 degrees x s fore and aft (as along a raked stem)",
    "deck_sensor_offset": "deck sensor 8-15 cm x s fore or aft of its nominal point",
    "rear_tire_softening": "rear tyre stiffness -(4-7) % per second x s, 5 s runs over two blocks",
    "none_long": "(parameter errors only, 5 s runs over two blocks)",
}


def strength_text(effect: str) -> str:
    """What ``strength`` scales for a case class (a pair: each of its two effects, as above)."""
    parts = components(effect)
    if len(parts) == 1:
        return STRENGTH[effect]
    return "; ".join(f"{p}: {STRENGTH[p]}" for p in parts)


def _hardening_a1(k_tangent: float, d_ref: float, load: float) -> float:
    """a1 of F = a1 d + (a1 / d_ref) d^2 whose tangent at the static deflection is k_tangent (bisection)."""
    lo, hi = 1e-3 * k_tangent, k_tangent
    for _ in range(80):
        a1 = 0.5 * (lo + hi)
        a2 = a1 / d_ref
        d0 = (-a1 + np.sqrt(a1 * a1 + 4 * a2 * load)) / (2 * a2)
        if a1 + 2 * a2 * d0 > k_tangent:
            hi = a1
        else:
            lo = a1
    return 0.5 * (lo + hi)


#: Cases that are not one library effect: name -> (the answer, what the truth contains).
SPECIAL = {
    "none": [],
    "none_biodynamic": [],
    "none_200": [],
    "rear_suspension": ["unexplained"],
    "posture_change": ["unexplained"],
    "hand_arm_foreaft": ["hand_arm_coupling"],
    "sensor_lowpass_200": ["sensor_lowpass"],
    "rear_runout2": ["unexplained"],
    "front_runout1": ["unexplained"],
    "front_bump_stop": ["unexplained"],
    "rider_knee_friction": ["unexplained"],
    "bar_sensor_tilt": ["unexplained"],
    "deck_sensor_offset": ["unexplained"],
    "rear_tire_softening": ["unexplained"],
    "none_long": [],
}
#: Physics outside the library: the ``found`` entry a right answer carries (FORMAT.md), the accepted
#: ``where`` and ``depends_on`` values (a fore-aft acceleration at the handlebar is a pitch
#: acceleration times the handlebar's height above the CoG, so both readings are right).
FOUND = {
    "rear_runout2": {"where": ["rear_wheel", "rear_tyre"], "depends_on": ["wheel_rotation"]},
    "front_runout1": {"where": ["front_wheel", "front_tyre"], "depends_on": ["wheel_rotation"]},
    "front_bump_stop": {"where": ["front_tyre"], "depends_on": ["deflection"]},
    "rider_knee_friction": {"where": ["rider"], "depends_on": ["deflection_rate"]},
    "bar_sensor_tilt": {
        "where": ["sensor:handlebar_az"],
        "depends_on": ["fore_aft_acceleration", "pitch_acceleration"],
    },
    "deck_sensor_offset": {"where": ["sensor:deck_az"], "depends_on": ["pitch_acceleration"]},
    "rear_tire_softening": {"where": ["rear_tyre"], "depends_on": ["time"]},
    "rear_suspension": None,
    "posture_change": None,
}
#: Cases on 5 s runs over two blocks 2.5 s apart (a change during a run shows between the blocks).
LONG_RUNS = {"rear_tire_softening", "none_long"}
#: Cases run on a biodynamic baseline (the hands only make sense there, FORMAT.md).
BIODYNAMIC_BASELINE = {
    "hand_arm_coupling",
    "hand_arm_foreaft",
    "none_biodynamic",
    "posture_change",
    "rider_knee_friction",
}
#: Cases sampled at 200 Hz (the integrate-and-dump is itself a strong low-pass there).
AT_200_HZ = {"sensor_lowpass_200", "none_200"}


def components(effect: str) -> list[str]:
    """The parts of a case name: "frame_flex+sensor_lowpass" -> both; a single name -> itself."""
    return effect.split("+")


def answer_of(effect: str) -> list[str]:
    """The right diagnosis of a case (sorted effect names, [] or ["unexplained"])."""
    out: set[str] = set()
    for c in components(effect):
        out.update(SPECIAL.get(c, [c]))
    return sorted(out)


def found_of(effect: str) -> dict | None:
    """The accepted ``found`` place and dependence of a case's outside physics (None: none is asked for)."""
    specs = [FOUND[c] for c in components(effect) if FOUND.get(c)]
    return specs[0] if specs else None


def answer_record(effect: str) -> dict:
    """A case's answer in FORMAT.md's answers form: ``effects``, and ``found`` for physics outside the library."""
    found = found_of(effect)
    return {"effects": answer_of(effect), **({"found": found} if found else {})}


def iso8608_road(
    rng: np.random.Generator,
    x_first: float,
    x_end: float,
    gd_n0: float,
    *,
    flat_m: float = 1.0,
    ramp_m: float = 1.0,
    band: tuple[float, float] = (0.05, 3.0),
    n_waves: int = 400,
) -> tuple[np.ndarray, np.ndarray]:
    """ISO 8608 road as a sum of sines, Gd(n) = gd_n0 (n / 0.1)^-2 over ``band`` cycles/m, random phases,
    after ``flat_m`` of level ground and a raised-cosine ramp of ``ramp_m`` (FORMAT.md: every road file starts flat)."""
    n = np.geomspace(band[0], band[1], n_waves + 1)
    nc = np.sqrt(n[1:] * n[:-1])
    amp = np.sqrt(2.0 * gd_n0 * (nc / 0.1) ** -2.0 * np.diff(n))
    phase = rng.uniform(0, 2 * np.pi, n_waves)
    x = np.arange(x_first, x_end, 0.001)
    h = np.zeros_like(x)
    for a, f, ph in zip(amp, nc, phase):
        h += a * np.sin(2 * np.pi * f * (x - x_first) + ph)
    u = np.clip((x - x_first - flat_m) / ramp_m, 0.0, 1.0)
    h = (h - h[np.searchsorted(x, x_first + flat_m)]) * 0.5 * (1 - np.cos(np.pi * u))
    return x, h


def recorded_channels(
    rec: dict, bias: np.ndarray, rng: np.random.Generator, fs: float, n: int
) -> tuple[float, np.ndarray]:
    """(noise sigma, table) of a recorded run: the time column, then each of :data:`CHANNELS` of ``rec`` plus
    its bias and white noise of one sigma drawn in 0.02-0.06 m/s^2 for the run (drawn from ``rng`` in that
    order: the sigma, then each channel's noise)."""
    noise = rng.uniform(0.02, 0.06)
    cols = [np.arange(n) / fs] + [rec[c] + bias[k] + rng.normal(0, noise, n) for k, c in enumerate(CHANNELS)]
    return noise, np.column_stack(cols)


def write_run_csv(path: Path, table: np.ndarray, fmt: str) -> None:
    """A run's data file as FORMAT.md has it: header ``t_s,<channels>``, comma-separated, ``fmt`` per value."""
    np.savetxt(path, table, delimiter=",", header="t_s," + ",".join(CHANNELS), comments="", fmt=fmt)


Conceal = Callable[[str, float, dict, dict, np.random.Generator], None]


def draw_scooter_truth(
    parts: list[str], strength: float, rng: np.random.Generator, conceal: Conceal | None = None
) -> tuple[dict, dict, dict]:
    """(baseline block, truth block, effects) of a case: the scooter and rider both suites draw.

    The rider is 65-90 kg; the truth is the baseline with its parameter errors (tyre k -8..+10 %,
    c +-10 %; rider mass -4..+5 % and inertia +-5 %, or, for a biodynamic rider, the masses by one
    factor and each spring and damper by that factor times +-5 %) and each part of the case concealed
    by ``conceal`` (default :func:`_conceal`) at ``strength``, in the order of ``parts``. The draws
    come from ``rng`` in exactly this order, so a case's seed fixes it.
    """
    conceal = _conceal if conceal is None else conceal
    rider = float(rng.uniform(65, 90))
    base = nominal_baseline(rider)
    if "tire_liftoff" in parts:
        base["tire_front"]["contact"] = base["tire_rear"]["contact"] = "bilateral"
    if BIODYNAMIC_BASELINE & set(parts):
        # The hands only make sense on a biodynamic baseline (FORMAT.md); "none_biodynamic" is the
        # parameter-errors-only control on the same kind of baseline.
        base["rider_model"] = "biodynamic"
        base["rider"] = {"mass_kg": rider, "attach_x_m": 0.0, **biodynamic_block(rider)}
    truth = json.loads(json.dumps(base))
    truth["tire_front"]["contact"] = truth["tire_rear"]["contact"] = "unilateral"
    for t in ("tire_front", "tire_rear"):
        truth[t]["k_n_per_m"] *= rng.uniform(0.92, 1.1)
        truth[t]["c_ns_per_m"] *= rng.uniform(0.9, 1.1)
    if base["rider_model"] == "rigid":
        truth["rider"]["mass_kg"] *= rng.uniform(0.96, 1.05)
        truth["rider"]["iyy_cog_kgm2"] *= rng.uniform(0.95, 1.05)
    else:
        f = rng.uniform(0.96, 1.05)
        for k in ("m_a_kg", "m_b_kg"):
            truth["rider"][k] *= f
        for k in ("k_a_n_per_m", "k_b_n_per_m", "c_a_ns_per_m", "c_b_ns_per_m"):
            truth["rider"][k] *= f * rng.uniform(0.95, 1.05)
    s = float(strength)
    eff: dict = {}
    for part in parts:
        conceal(part, s, truth, eff, rng)
    if base["rider_model"] == "biodynamic" and "rider_biodynamics" not in eff:
        eff["rider_biodynamics"] = {
            k: truth["rider"][k]
            for k in ("m_a_kg", "m_b_kg", "k_a_n_per_m", "k_b_n_per_m", "c_a_ns_per_m", "c_b_ns_per_m")
        }
    return base, truth, eff


def make_case(
    out: Path,
    effect: str,
    seed: int,
    *,
    strength: float = 1.0,
    n_runs: int = 3,
    compact: bool = False,
    description: str = "concealed-effect case",
) -> dict:
    """Write a concealed case for ``effect`` ("none" = parameter errors only); returns its answer.

    ``effect`` is a library effect, one of :data:`SPECIAL`, or two of them joined by "+" (both
    concealed at once, each at ``strength``). Random per case: rider 65-90 kg, tyre k (-8..+10 %)
    and c (+-10 %), rider mass (-4..+5 %) and inertia (+-5 %), per-channel bias (sigma 0.05 m/s^2),
    and per run: obstacle (A/B/C), nominal speed 16-24 km/h (actual +-2.5 %), tau +-40 ms, white
    noise 0.02-0.06 m/s^2. ``posture_change`` runs are 5 s of ISO 8608 class B-C road instead.
    ``compact``: small files for shipped examples (the road at FORMAT.md's 2 mm spacing plus the
    obstacles' edges, from just before the rear contact's start to just past the front contact's end;
    5 significant digits of acceleration): the same truth, simulated on the full road.
    """
    parts = components(effect)
    rng = np.random.default_rng(seed)
    out.mkdir(parents=True, exist_ok=True)
    base, truth, eff = draw_scooter_truth(parts, strength, rng)
    bias = rng.normal(0, 0.05, 4)
    changing = "posture_change" in parts
    long_blocks = bool(LONG_RUNS & set(parts))
    fs = 200.0 if AT_200_HZ & set(parts) else 500.0
    runs = []
    truth_runs: list[dict] = []
    for i in range(n_runs):
        run_eff = dict(eff)
        if changing:
            # 5 s on an ISO 8608 class B-C road, or over two blocks 2.5 s apart; at a random time in the
            # middle of the run the rider bends the knees (every rider mode's frequency x f_after, the
            # same damping ratios) and stays so.
            kind = str(rng.choice(["B", "C", "blocks"]))
            speed_kmh = float(rng.choice([16.0, 18.0, 20.0, 22.0, 24.0]))
            v = speed_kmh / 3.6 * rng.uniform(0.975, 1.025)
            tau = float(rng.uniform(-0.04, 0.04))
            x0 = float(rng.uniform(15, 20))
            dur = 5.0
            x_end = x0 + v * 1.1 * (dur + 0.3) + 1.0
            if kind == "blocks":
                (o1, o2), t1 = rng.choice(["A", "B", "C"], 2), float(rng.uniform(0.6, 0.9))
                x, h = block_road(x0 - 3.0, x0 + v * t1, x_end, *BLOCKS[str(o1)])
                x2, h2 = block_road(x0 - 3.0, x0 + v * (t1 + 2.5), x_end, *BLOCKS[str(o2)])
                x = np.unique(np.concatenate([x, x2]))
                h = np.interp(x, *block_road(x0 - 3.0, x0 + v * t1, x_end, *BLOCKS[str(o1)])) + np.interp(x, x2, h2)
                t_change = float(rng.uniform(t1 + 0.6, t1 + 2.2))
                desc, obstacle = f"blocks {o1} then {o2}, 2.5 s apart", f"{o1}{o2}"
            else:
                x, h = iso8608_road(rng, x0 - 3.0, x_end, {"B": 64e-6, "C": 256e-6}[kind], flat_m=1.0, ramp_m=1.5)
                t_change = float(rng.uniform(0.35, 0.65) * dur)
                desc, obstacle = f"ISO 8608 class {kind} random road", f"ISO{kind}"
            run_eff["posture_change"] = {"t_s": t_change, "freq_after": eff["posture_change"]["freq_after"]}
        elif long_blocks:
            # 5 s over two blocks 2.5 s apart: whatever changes during a run differs between the blocks.
            speed_kmh = float(rng.choice([16.0, 18.0, 20.0, 22.0, 24.0]))
            v = speed_kmh / 3.6 * rng.uniform(0.975, 1.025)
            tau = float(rng.uniform(-0.04, 0.04))
            x0 = float(rng.uniform(15, 20))
            dur = 5.0
            x_end = x0 + v * 1.1 * (dur + 0.3) + 1.0
            (o1, o2), t1 = rng.choice(["A", "B", "C"], 2), float(rng.uniform(0.6, 0.9))
            x1, h1 = block_road(x0 - 3.0, x0 + v * t1, x_end, *BLOCKS[str(o1)])
            x2, h2 = block_road(x0 - 3.0, x0 + v * (t1 + 2.5), x_end, *BLOCKS[str(o2)])
            x = np.unique(np.concatenate([x1, x2]))
            h = np.interp(x, x1, h1) + np.interp(x, x2, h2)
            desc, obstacle = f"blocks {o1} then {o2}, 2.5 s apart", f"{o1}{o2}"
        else:
            obstacle = str(rng.choice(["A", "A", "B", "C"] if "tire_liftoff" in parts else ["A", "B", "C"]))
            speed_kmh = float(rng.choice([16.0, 18.0, 20.0, 22.0, 24.0]))
            v = speed_kmh / 3.6 * rng.uniform(0.975, 1.025)
            tau = float(rng.uniform(-0.04, 0.04))
            x0 = float(rng.uniform(15, 20))
            x_obs = x0 + v * 0.6 + 0.5
            dur = 2.0
            H, L = BLOCKS[obstacle]
            x, h = block_road(x0 - 3.0, x_obs, x0 + v * 1.1 * (dur + 0.3) + 1.0, H, L)
            desc = f"block {obstacle}"
        nrow = int(dur * fs)
        rec = simulate_truth(Truth(truth, run_eff), x, h, front_start_x_m=x0, speed_mps=v, tau_s=tau, fs=fs, n=nrow)
        noise, table = recorded_channels(rec, bias, rng, fs, nrow)
        rid = f"run{i + 1}"
        if compact:
            wb = base["front_wheel"]["x_m"] - base["rear_wheel"]["x_m"]
            lo, hi = x0 - wb - 0.25 * v - 0.3, x0 + 1.05 * v * (dur + 0.2) + 0.5
            grid = np.arange(lo, hi, 0.002)
            edges = x[(x > lo) & (x < hi) & (np.abs(np.gradient(h, x)) > 0)]
            xs = np.unique(np.round(np.concatenate([grid, edges]), 5))
            road_rows, fmt_data, fmt_road = np.column_stack([xs, np.interp(xs, x, h)]), "%.5g", ["%.5f", "%.6g"]
        else:
            road_rows, fmt_data, fmt_road = np.column_stack([x, h]), "%.7g", "%.7f"
        write_run_csv(out / f"{rid}.csv", table, fmt_data)
        np.savetxt(out / f"{rid}_road.csv", road_rows, delimiter=",", header="x_m,h_m", comments="", fmt=fmt_road)
        runs.append(
            {
                "id": rid,
                "data": f"{rid}.csv",
                "road": f"{rid}_road.csv",
                "speed_kmh": speed_kmh,
                "sample_rate_hz": fs,
                "front_wheel_start_x_m": x0,
                "duration_s": dur,
                "road_description": desc,
            }
        )
        truth_runs.append(
            {
                "id": rid,
                "obstacle": obstacle,
                "speed_mps": v,
                "tau_s": tau,
                "noise_ms2": noise,
                **({"t_change_s": run_eff["posture_change"]["t_s"]} if changing else {}),
            }
        )
    (out / "case.json").write_text(
        json.dumps(
            {"schema": "escooter-case/1", "name": out.name, "description": description, "baseline": base, "runs": runs},
            indent=1,
        )
    )
    record = answer_record(effect)
    # What was concealed (the diagnosis never reads this file; FORMAT.md readers ignore unknown files).
    (out / "truth.json").write_text(
        json.dumps(
            {
                **record,
                "effect": effect,
                "strength": strength,
                "truth": truth,
                "effect_params": eff,
                "bias": list(bias),
                "runs": truth_runs,
            },
            indent=1,
            default=float,
        )
    )
    return record


def _frame_flex(s: float, truth: dict, rng: np.random.Generator) -> dict:
    f, mh = rng.uniform(22, 40), 0.45 * s
    return {
        "frame_flex": {
            "mass_kg": mh,
            "k_n_per_m": mh * (2 * np.pi * f) ** 2,
            "c_ns_per_m": 2 * 0.02 * mh * 2 * np.pi * f,
        }
    }


def _rider_biodynamics(s: float, truth: dict, rng: np.random.Generator) -> dict:
    blk = biodynamic_block(truth["rider"]["mass_kg"])
    for k in ("k_a_n_per_m", "k_b_n_per_m"):
        blk[k] /= s * s
    for k in ("c_a_ns_per_m", "c_b_ns_per_m"):
        blk[k] /= s
    return {"rider_biodynamics": blk}


def _hand_arm_coupling(s: float, truth: dict, rng: np.random.Generator) -> dict:
    return {
        "rider_biodynamics": {
            k: truth["rider"][k]
            for k in ("m_a_kg", "m_b_kg", "k_a_n_per_m", "k_b_n_per_m", "c_a_ns_per_m", "c_b_ns_per_m")
        },
        "hand_arm_coupling": {"k_n_per_m": 8000.0 * s, "c_ns_per_m": 80.0 * s},
    }


def _hand_arm_foreaft(s: float, truth: dict, rng: np.random.Generator) -> dict:
    out = _hand_arm_coupling(s, truth, rng)
    # Seed 000 Table 3's fore-aft element too, k_D / k_C = 2.5 and c_D / c_C = 3.1 there, each
    # ratio x 0.5-2 here; the rider side of the element is a point that moves fore and aft with the
    # deck at a random height between the deck (the feet) and the body's centre of gravity (a
    # point fixed in the frame moving at the run's speed): where the hidden truth puts it is not known.
    out["hand_arm_coupling"].update(
        kx_n_per_m=8000.0 * s * 2.5 * rng.uniform(0.5, 2.0),
        cx_ns_per_m=80.0 * s * 3.1 * rng.uniform(0.5, 2.0),
        pivot_fraction=float(rng.uniform(0.0, 1.0)),
    )
    return out


def _tire_nonlinear_stiffness(s: float, truth: dict, rng: np.random.Generator) -> dict:
    # The stiffness doubles over d_ref of extra deflection; the linear part is chosen so that the
    # static tangent stiffness is the tyre's (what a bench test would have measured).
    d_ref = 0.010 / s
    m_all, xg_all, _ = _body(truth, True)
    wb = truth["front_wheel"]["x_m"] - truth["rear_wheel"]["x_m"]
    Fr = G * m_all * (truth["front_wheel"]["x_m"] - xg_all) / wb
    for t, load in (("tire_front", G * m_all - Fr), ("tire_rear", Fr)):
        truth[t]["k_n_per_m"] = _hardening_a1(truth[t]["k_n_per_m"], d_ref, load)
    return {"tire_nonlinear_stiffness": {"d_ref_m": d_ref}}


def _rear_suspension(s: float, truth: dict, rng: np.random.Generator) -> dict:
    return {
        "rear_suspension": {
            "wheel_mass_kg": truth["rear_wheel"]["mass_kg"],
            "k_n_per_m": 2.5e4,
            "c_ns_per_m": 300.0,
        }
    }


def _rear_runout2(s: float, truth: dict, rng: np.random.Generator) -> dict:
    return {
        "rear_runout2": {
            "amplitude_m": float(rng.uniform(0.2e-3, 0.4e-3)) * s,
            "phase_rad": float(rng.uniform(0, 2 * np.pi)),
        }
    }


def _front_runout1(s: float, truth: dict, rng: np.random.Generator) -> dict:
    return {
        "front_runout1": {
            "amplitude_m": float(rng.uniform(0.25e-3, 0.45e-3)) * s,
            "phase_rad": float(rng.uniform(0, 2 * np.pi)),
        }
    }


def _front_bump_stop(s: float, truth: dict, rng: np.random.Generator) -> dict:
    return {
        "front_bump_stop": {
            "k_n_per_m": float(rng.uniform(1.5, 3.0)) * truth["tire_front"]["k_n_per_m"],
            "extra_gap_m": float(rng.uniform(2e-3, 4e-3)) / s,
        }
    }


def _rider_knee_friction(s: float, truth: dict, rng: np.random.Generator) -> dict:
    return {
        "rider_knee_friction": {
            "friction_n": float(rng.uniform(25.0, 45.0)) * s,
            "v0_mps": float(rng.uniform(0.01, 0.02)),
        }
    }


#: Each concealed effect's truth entries at strength ``s``: (s, truth, rng) -> entries of ``Truth.effects``
#: (the hardening law also changes the tyres of ``truth``).
_CONCEALED: dict[str, Callable[[float, dict, np.random.Generator], dict]] = {
    "tire_liftoff": lambda s, truth, rng: {"tire_liftoff": {}},
    "frame_flex": _frame_flex,
    "rider_biodynamics": _rider_biodynamics,
    "hand_arm_coupling": _hand_arm_coupling,
    "hand_arm_foreaft": _hand_arm_foreaft,
    "tire_enveloping": lambda s, truth, rng: {"tire_enveloping": {"patch_length_m": 0.06 * s}},
    "sensor_lowpass": lambda s, truth, rng: {"sensor_lowpass": {"cutoff_hz": 40.0 / s}},
    "sensor_lowpass_200": lambda s, truth, rng: {
        "sensor_lowpass": {"cutoff_hz": float(rng.uniform(40.0, 50.0)) / s, "order": 2}
    },
    "tire_nonlinear_stiffness": _tire_nonlinear_stiffness,
    "rear_suspension": _rear_suspension,
    "posture_change": lambda s, truth, rng: {"posture_change": {"freq_after": float(rng.uniform(0.55, 0.75))}},
    "rear_runout2": _rear_runout2,
    "front_runout1": _front_runout1,
    "front_bump_stop": _front_bump_stop,
    "rider_knee_friction": _rider_knee_friction,
    "bar_sensor_tilt": lambda s, truth, rng: {
        "bar_sensor_tilt": {"angle_deg": float(rng.uniform(10.0, 20.0)) * s * float(rng.choice([-1.0, 1.0]))}
    },
    "deck_sensor_offset": lambda s, truth, rng: {
        "deck_sensor_offset": {"dx_m": float(rng.uniform(0.08, 0.15)) * s * float(rng.choice([-1.0, 1.0]))}
    },
    "rear_tire_softening": lambda s, truth, rng: {
        "rear_tire_softening": {"rate_per_s": -float(rng.uniform(0.04, 0.07)) * s}
    },
    **{none: lambda s, truth, rng: {} for none in ("none", "none_biodynamic", "none_200", "none_long")},
}


def _conceal(effect: str, s: float, truth: dict, eff: dict, rng: np.random.Generator) -> None:
    """Add one concealed effect at strength ``s`` to the truth (``eff``; the tyres of ``truth`` for the hardening
    law)."""
    if effect not in _CONCEALED:
        raise ValueError(f"unknown concealed effect {effect!r}")
    eff.update(_CONCEALED[effect](s, truth, rng))
