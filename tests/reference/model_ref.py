"""Independent reference of the planar model (numpy + scipy), sharing no code
with the Rust core: equations written out force by force (Newton/Lagrange
by hand) from the model description in docs/model.md, integrated by
``scipy.integrate.solve_ivp`` at tight tolerance.

It reads the same parameter dictionaries (``ScooterModel.to_dict()``) so the
two can be compared on identical inputs.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

G_DEFAULT = 9.81


def tire_spring(t: dict[str, Any], d: float) -> float:
    if t["law"] == "linear":
        return t["k_n_per_m"] * d
    return t["a1_n_per_m"] * d + t["a2_n_per_m2"] * d * abs(d)


def tire_tangent(t: dict[str, Any], d: float) -> float:
    if t["law"] == "linear":
        return t["k_n_per_m"]
    return t["a1_n_per_m"] + 2 * t["a2_n_per_m2"] * abs(d)


def static_deflection(t: dict[str, Any], load: float) -> float:
    if t.get("cubic_n_per_m3", 0.0) or t.get("bump_stop_n_per_m", 0.0):
        # Hardening terms: the root of the whole static law, bracketed by the bare law's root.
        return float(
            brentq(
                lambda d: tire_static_force(t, d) - load,
                0.0,
                static_deflection({"law": t["law"], **_law_keys(t)}, load),
                xtol=1e-15,
            )
        )
    if t["law"] == "linear":
        return load / t["k_n_per_m"]
    a1, a2 = t["a1_n_per_m"], t["a2_n_per_m2"]
    if a2 == 0:
        return load / a1
    return (-a1 + np.sqrt(a1 * a1 + 4 * a2 * load)) / (2 * a2)


def _law_keys(t: dict[str, Any]) -> dict[str, Any]:
    return {k: t[k] for k in ("k_n_per_m", "a1_n_per_m", "a2_n_per_m2") if k in t}


# Outside-physics terms, written from docs/model.md ("Outside-physics terms"), each absent = 0.
def tire_static_force(t: dict[str, Any], d: float) -> float:
    """Spring law plus the cubic hardening and the one-sided stop (rate-free, at the run's start)."""
    extra = t.get("cubic_n_per_m3", 0.0) * d**3
    gap = t.get("bump_stop_gap_m", 0.0)
    if d > gap:
        extra += t.get("bump_stop_n_per_m", 0.0) * (d - gap)
    return tire_spring(t, d) + extra


def tire_total_force(t: dict[str, Any], d: float, dd: float, time_s: float) -> float:
    """Radial force before the contact law: drifting spring, damper, friction, cubic, stop."""
    f = tire_spring(t, d) * (1.0 + t.get("stiffness_drift_per_s", 0.0) * time_s) + t["c_ns_per_m"] * dd
    if t.get("friction_n", 0.0):
        f += t["friction_n"] * np.tanh(dd / t["friction_v0_mps"])
    return f + tire_static_force(t, d) - tire_spring(t, d)


def runout(t: dict[str, Any], radius_m: float, distance_m: float, speed_mps: float) -> tuple[float, float]:
    """Extra road height (m) and its rate (m/s) of an out-of-round wheel after rolling ``distance_m``."""
    h, hd = 0.0, 0.0
    for k in (1, 2):
        a, phase = t.get(f"runout{k}_m", 0.0), t.get(f"runout{k}_phase_rad", 0.0)
        u = k * distance_m / radius_m + phase
        h += a * np.sin(u)
        hd += a * k * speed_mps / radius_m * np.cos(u)
    return h, hd


def element_extra_force(e: dict[str, Any], x: float, xd: float) -> float:
    """Friction and cubic terms of a linear element (the rider's legs, the hands' vertical element), resisting its
    deflection."""
    f = e.get("cubic_n_per_m3", 0.0) * x**3
    if e.get("friction_n", 0.0):
        f += e["friction_n"] * np.tanh(xd / e["friction_v0_mps"])
    return f


@dataclass
class RefModel:
    p: dict[str, Any]

    def __post_init__(self) -> None:
        p = self.p
        self.g = p.get("gravity_m_per_s2", G_DEFAULT)
        fr, fw, rw = p["frame"], p["front_wheel"], p["rear_wheel"]
        rider = p["rider"]
        self.bio = rider["model"] == "biodynamic"
        # Rigid-body parts: (m, x, z, I_own).
        parts = [
            (fr["mass_kg"], fr["cog_x_m"], fr["cog_z_m"], fr["iyy_cog_kgm2"]),
            (fw["mass_kg"], fw["x_m"], fw["z_m"], 0.0),
            (rw["mass_kg"], rw["x_m"], rw["z_m"], 0.0),
        ]
        if not self.bio:
            parts.append((rider["mass_kg"], rider["cog_x_m"], rider["cog_z_m"], rider["iyy_cog_kgm2"]))
        m = sum(q[0] for q in parts)
        xg = sum(q[0] * q[1] for q in parts) / m
        zg = sum(q[0] * q[2] for q in parts) / m
        J = sum(q[3] + q[0] * ((q[1] - xg) ** 2 + (q[2] - zg) ** 2) for q in parts)
        self.m, self.xg, self.zg, self.J = m, xg, zg, J
        self.xf, self.xr = fw["x_m"], rw["x_m"]
        self.radius = (fw.get("radius_m") or 0.1, rw.get("radius_m") or 0.1)
        self.xh, self.zh = p["handlebar"]["x_m"], p["handlebar"]["z_m"]
        self.wheelbase = self.xf - self.xr
        # Static loads from the whole system's centre of gravity.
        m_tot, mx = m, m * xg
        if self.bio:
            self.mr = rider["m_a_kg"] + rider["m_b_kg"]
            m_tot += self.mr
            mx += self.mr * rider["attach_x_m"]
        W = m_tot * self.g
        xc = mx / m_tot
        self.Ff = W * (xc - self.xr) / (self.xf - self.xr)
        self.Fr = W - self.Ff
        self.tf, self.tr = p["tire_front"], p["tire_rear"]
        self.d0f = static_deflection(self.tf, self.Ff)
        self.d0r = static_deflection(self.tr, self.Fr)
        self.r = rider
        self.pitch = self.bio and rider.get("pitch") is not None
        self.hands = self.bio and rider.get("hand_arm") is not None
        n = 2 + (2 if self.bio else 0) + (1 if self.pitch else 0)
        self.n = n
        M = np.zeros((n, n))
        M[0, 0] = m
        M[1, 1] = J
        if self.bio:
            M[2, 2] = rider["m_a_kg"]
            M[3, 3] = rider["m_b_kg"]
        if self.pitch:
            h, Ir = rider["pitch"]["cog_height_m"], rider["pitch"]["iyy_cog_kgm2"]
            # Rider CoG horizontal displacement: zg θ − h φ (ankle on the deck, z = 0).
            M[1, 1] += self.mr * zg**2
            M[1, 4] = M[4, 1] = -self.mr * zg * h
            M[4, 4] = Ir + self.mr * h**2
        self.M = M
        self.Minv = np.linalg.inv(M)

    def forces(
        self, q: np.ndarray, qd: np.ndarray, road: tuple[float, float, float, float], time_s: float = 0.0
    ) -> tuple[np.ndarray, float, float]:
        """Generalised forces Q (deviations) and the two tire forces at ``time_s`` of the run."""
        hf, hfd, hr, hrd = road
        z, th = q[0], q[1]
        zd, thd = qd[0], qd[1]
        Q = np.zeros(self.n)

        def tire(t: dict[str, Any], d0: float, Fs: float, x: float, h: float, hd: float) -> float:
            w = z + (x - self.xg) * th
            wd = zd + (x - self.xg) * thd
            d = d0 + h - w
            dd = hd - wd
            F = tire_total_force(t, d, dd, time_s)
            if t.get("contact", "unilateral") == "unilateral":
                F = max(F, 0.0) if d > 0 else 0.0
            Q[0] += F - Fs
            Q[1] += (x - self.xg) * (F - Fs)
            return F

        Ff = tire(self.tf, self.d0f, self.Ff, self.xf, hf, hfd)
        Fr = tire(self.tr, self.d0r, self.Fr, self.xr, hr, hrd)
        if self.bio:
            r = self.r
            xa = r["attach_x_m"]
            zA, zB, zAd, zBd = q[2], q[3], qd[2], qd[3]
            zdeck, zdeckd = z + (xa - self.xg) * th, zd + (xa - self.xg) * thd
            FA = (
                r["k_a_n_per_m"] * (zA - zdeck)
                + r["c_a_ns_per_m"] * (zAd - zdeckd)
                + element_extra_force(r, zA - zdeck, zAd - zdeckd)
            )
            Q[0] += FA
            Q[1] += (xa - self.xg) * FA
            Q[2] -= FA
            FB = r["k_b_n_per_m"] * (zB - zA) + r["c_b_ns_per_m"] * (zBd - zAd)
            Q[2] += FB
            Q[3] -= FB
            if self.pitch:
                pp = r["pitch"]
                phi, phid = q[4], qd[4]
                T = pp["ankle_k_nm_per_rad"] * (phi - th) + pp["ankle_c_nms_per_rad"] * (phid - thd)
                Q[4] -= T
                Q[1] += T
                Q[4] += self.mr * self.g * pp["cog_height_m"] * phi  # gravity topples the rider
            if self.hands:
                ha = r["hand_arm"]
                zbar, zbard = z + (self.xh - self.xg) * th, zd + (self.xh - self.xg) * thd
                FC = (
                    ha["k_vertical_n_per_m"] * (zB - zbar)
                    + ha["c_vertical_ns_per_m"] * (zBd - zbard)
                    + element_extra_force(ha, zB - zbar, zBd - zbard)
                )
                Q[3] -= FC
                Q[0] += FC
                Q[1] += (self.xh - self.xg) * FC
                if self.pitch:
                    hs = ha["shoulder_height_m"]
                    phi, phid = q[4], qd[4]
                    # Shoulder minus handlebar horizontal displacement: (zg θ − hs φ) − (−(zh − zg) θ).
                    e = self.zh * th - hs * phi
                    ed = self.zh * thd - hs * phid
                    FD = ha["k_longitudinal_n_per_m"] * e + ha["c_longitudinal_ns_per_m"] * ed
                    Q[1] -= self.zh * FD
                    Q[4] += hs * FD
        return Q, Ff, Fr

    def rhs_factory(
        self, road: Callable[[float], tuple[float, float]], x0: float, v: float
    ) -> Callable[[float, np.ndarray], np.ndarray]:
        n = self.n

        def rhs(t: float, y: np.ndarray) -> np.ndarray:
            Q, _, _ = self.forces(y[:n], y[n:], self.road_inputs(road, x0, v, t), t)
            return np.concatenate([y[n:], self.Minv @ Q])

        return rhs

    def road_inputs(
        self, road: Callable[[float], tuple[float, float]], x0: float, v: float, t: float
    ) -> tuple[float, float, float, float]:
        """(h, ḣ) front and rear at time ``t``: the road under each contact plus each wheel's runout."""
        xfront = x0 + v * t
        hf, sf = road(xfront)
        hr, sr = road(xfront - self.wheelbase)
        (rf, rfd), (rr, rrd) = runout(self.tf, self.radius[0], v * t, v), runout(self.tr, self.radius[1], v * t, v)
        return hf + rf, sf * v + rfd, hr + rr, sr * v + rrd

    def accelerations(self, y: np.ndarray, road: tuple[float, float, float, float], time_s: float = 0.0) -> np.ndarray:
        Q, _, _ = self.forces(y[: self.n], y[self.n :], road, time_s)
        return self.Minv @ Q

    def deck_row(self) -> np.ndarray:
        r = np.zeros(self.n)
        r[0], r[1] = 1.0, -self.xg
        return r

    def hub_row(self, front: bool) -> np.ndarray:
        r = np.zeros(self.n)
        r[0], r[1] = 1.0, (self.xf if front else self.xr) - self.xg
        return r


def solve(
    ref: RefModel,
    road: Callable[[float], tuple[float, float]],
    t_eval: np.ndarray,
    v: float,
    x0: float = 0.0,
    y0: np.ndarray | None = None,
    max_step: float = 2e-5,
) -> Any:
    y0 = np.zeros(2 * ref.n) if y0 is None else y0
    rhs = ref.rhs_factory(road, x0, v)
    return solve_ivp(
        rhs, (t_eval[0], t_eval[-1]), y0, method="DOP853", t_eval=t_eval, rtol=1e-10, atol=1e-12, max_step=max_step
    )


def block_road(start: float, length: float, height: float, chamfer: float) -> Callable[[float], tuple[float, float]]:
    """Chamfered block: height and slope (written independently of the core)."""

    def f(x: float) -> tuple[float, float]:
        if x < start or x >= start + length:
            return 0.0, 0.0
        if x < start + chamfer:
            return height * (x - start) / chamfer, height / chamfer
        if x >= start + length - chamfer:
            return height * (start + length - x) / chamfer, -height / chamfer
        return height, 0.0

    return f


def sine_bump_road(start: float, length: float, height: float) -> Callable[[float], tuple[float, float]]:
    def f(x: float) -> tuple[float, float]:
        if x < start or x >= start + length:
            return 0.0, 0.0
        w = 2 * np.pi / length
        u = w * (x - start)
        return 0.5 * height * (1 - np.cos(u)), 0.5 * height * w * np.sin(u)

    return f


def linear_matrices(ref: RefModel) -> tuple[np.ndarray, np.ndarray]:
    """Stiffness and damping by central differences of the reference forces about equilibrium."""
    n = ref.n
    K = np.zeros((n, n))
    C = np.zeros((n, n))
    eps = 1e-7
    for j in range(n):
        dq = np.zeros(n)
        dq[j] = eps
        zero = np.zeros(n)
        K[:, j] = -(ref.forces(dq, zero, (0, 0, 0, 0))[0] - ref.forces(-dq, zero, (0, 0, 0, 0))[0]) / (2 * eps)
        C[:, j] = -(ref.forces(zero, dq, (0, 0, 0, 0))[0] - ref.forces(zero, -dq, (0, 0, 0, 0))[0]) / (2 * eps)
    return K, C
