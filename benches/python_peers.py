"""The package against the numba loop a careful user would write, side by side in one process.

The work: 300 m of an ISO 8608 road (Φ(Ω0) = 2e-6 m³, w = 2, N = 200 sines) at
25 km/h, RK4 with dt = 1 ms (43 200 steps), Wk-weighted a_w of the deck vertical acceleration
over the whole record, on three models:

* ``linear``: cano2024 with linear bilateral tires, printed (seed 001 eq. 8) amplitudes;
* ``unilateral``: cano2024 with unilateral tires, ISO amplitudes: a wheel lifts in every run;
* ``seed000``: the seed000 preset at 2 bar (quadratic unilateral tires, 2-DOF rider with pitch
  and hand-arm elements, 10 states), ISO amplitudes.

The package runs ``monte_carlo(..., channels=["deck_az"], road_holding=False)``. The peer,
written here from ``ScooterModel.info()`` (mass, stiffness and damping matrices with the tires'
tangent terms taken out; the tire law applied by the peer at every RK4 stage):

* the road of each realisation put on the RK4 half-step grid of both contacts by ONE inverse
  real FFT per realisation (``numpy.fft.irfft`` of its 4 rows: front and rear height and height
  rate), from the package's own phases and amplitudes;
* ``numba.njit(parallel=True)``, ``prange`` over realisations, classical RK4 fused with the Wk
  SOS cascade (the package's coefficients, transposed direct form II) and the running sum of
  squares: no stored history;
* tires: linear or quadratic spring plus damper, and under unilateral contact no force unless the
  spring is compressed and never a pull (the package's law), at every RK4 stage.

An inverse FFT is exact only for lines on its frequency bins, so the road's Ω range is snapped to
the bins of the peer's FFT (Ω1 = p δ, ΔΩ = q δ, δ = 2π / (M v dt/2); 0.018π–5.99π rad/m instead
of seed 001's 0.02π–6π). The package runs the same road spec; then both compute the same RK4
solution and the script checks a_w agrees realisation by realisation, and prints the difference.

Timing: the package and the peer alternate in rounds on the same realisations; each round times
them in the order package, peer, peer, package and gives each its rate over its two calls, so a
machine that drifts or changes speed within a round weighs on both alike (this shared machine
flips between a fast and a slow state); the load average is printed with them. numba's
compilation is done before timing. Run:

    .venv/bin/python benches/python_peers.py [--works linear unilateral seed000] [--rounds 3]
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import sys
import time
from dataclasses import dataclass

import numpy as np

import escooter_rs as es
from escooter_rs import _core

LENGTH_M, SPEED_KMH, DT_S, N_SINES, SEED, PHI0_M3 = 300.0, 25.0, 1e-3, 200, 11, 2e-6
LINEAR, QUADRATIC = 0, 1

# --- the work ---------------------------------------------------------------------------


@dataclass(frozen=True)
class Work:
    name: str
    model: es.ScooterModel
    convention: str
    #: realisations per timed call: package, peer
    n_package: int
    n_peer: int


def works(scale: float) -> dict[str, Work]:
    def n(x: int) -> int:
        return max(2, int(round(x * scale)))

    return {
        "linear": Work(
            "linear, bilateral (printed convention)",
            es.preset("cano2024", contact="bilateral"),
            "paper",
            n(2000),
            n(256),
        ),
        "unilateral": Work(
            "unilateral, ISO convention (a wheel lifts in every run)",
            es.preset("cano2024", contact="unilateral"),
            "iso",
            n(512),
            n(256),
        ),
        "seed000": Work(
            "seed000 at 2 bar (quadratic unilateral tires, 2-DOF rider), ISO",
            es.preset("seed000", pressure_bar=2.0),
            "iso",
            n(256),
            n(128),
        ),
    }


def fft_grid(n_steps: int) -> tuple[int, float]:
    """FFT length M (5-smooth, >= the 2 n + 1 half-step nodes) and its bin spacing δ, rad/m."""
    dx = SPEED_KMH / 3.6 * DT_S / 2
    m = 2 * n_steps + 1
    while True:
        k = m
        for p in (2, 3, 5):
            while k % p == 0:
                k //= p
        if k == 1:
            break
        m += 1
    return m, 2 * math.pi / (m * dx)


def snapped_road(convention: str, n_steps: int) -> es.Iso8608Road:
    """Seed 001's road with Ω1 and ΔΩ on the FFT's bins (see the module docs)."""
    _, delta = fft_grid(n_steps)
    p = max(1, round(0.02 * math.pi / delta))
    q = max(1, round((6 * math.pi - 0.02 * math.pi) / (N_SINES - 1) / delta))
    return es.Iso8608Road(
        road_class=None,
        phi0_m3=PHI0_M3,
        n_sines=N_SINES,
        seed=SEED,
        convention=convention,
        omega_min_rad_per_m=p * delta,
        omega_max_rad_per_m=(p + (N_SINES - 1) * q) * delta,
    )


# --- the peer ---------------------------------------------------------------------------


class PeerModel:
    """The model as the peer's loop needs it, from ``ScooterModel.info()``.

    ``info()`` gives M, K and C over the active coordinates with the tires' tangent terms
    ``k_t r_t r_tᵀ`` and ``c_t r_t r_tᵀ`` included; taking them out leaves the frame and rider.
    Tire t's hub moves by ``r_t·q`` with ``r_t = (1, x_t − x_G, 0, …)``; the deck centre by
    ``(1, −x_G, 0, …)·q``.
    """

    def __init__(self, model: es.ScooterModel) -> None:
        info = model.info()
        n = len(info.dof_names)
        xg = info.body_cog_x_m
        m = np.array(info.mass_matrix)
        r = np.zeros((2, n))
        r[:, 0] = 1.0
        r[:, 1] = [model.front_wheel.x_m - xg, model.rear_wheel.x_m - xg]
        k_tan = np.array(info.static_stiffness_n_per_m)
        tires = (model.tire_front, model.tire_rear)
        c_t = np.array([t.c_ns_per_m for t in tires])
        k0 = np.array(info.stiffness_matrix) - (r.T * k_tan) @ r
        c0 = np.array(info.damping_matrix) - (r.T * c_t) @ r
        minv = np.linalg.inv(m)
        self.n = n
        self.minv_k = minv @ k0
        self.minv_c = minv @ c0
        self.k0 = k0
        self.g = (minv @ r.T).T.copy()  # q̈ per newton of tire t
        self.r = r
        self.deck = np.zeros(n)
        self.deck[0], self.deck[1] = 1.0, -xg
        self.law = LINEAR if tires[0].law == "linear" else QUADRATIC
        if self.law == LINEAR:
            self.k1 = np.array([t.k_n_per_m for t in tires])
            self.k2 = np.zeros(2)
        else:
            self.k1 = np.array([t.a1_n_per_m for t in tires])
            self.k2 = np.array([t.a2_n_per_m2 for t in tires])
        self.c = c_t
        self.unilateral = tires[0].contact == "unilateral"
        self.static_load = np.array(info.static_load_n)
        self.delta0 = np.array(info.static_deflection_m)
        self.wheelbase_m = model.wheelbase_m

    def spring(self, d: np.ndarray) -> np.ndarray:
        return self.k1 * d + self.k2 * d * np.abs(d)

    def rest(self, h0: np.ndarray) -> np.ndarray:
        """Static coordinates on road heights ``h0`` (R, 2) under the contacts, by Newton (as the package starts)."""
        q = np.zeros((h0.shape[0], self.n))
        for _ in range(50):
            d = self.delta0 + h0 - q @ self.r.T
            res = -q @ self.k0.T + (self.spring(d) - self.static_load) @ self.r
            tangent = self.k1 + 2 * self.k2 * np.abs(d)
            jac = -self.k0 - np.einsum("rt,ti,tj->rij", tangent, self.r, self.r)
            q = q - np.linalg.solve(jac, res[..., None])[..., 0]
            if np.max(np.abs(res)) <= 1e-12 * self.static_load.max():
                break
        return q


def make_road(road: es.Iso8608Road, n_steps: int, wheelbase_m: float):
    """``roads(first, count)`` → (count, 4, M ≥ 2 n + 1): h_front, ḣ_front, h_rear, ḣ_rear on the half-step grid.

    One ``numpy.fft.irfft`` per realisation (its 4 rows), into buffers allocated once (fresh
    100 MB arrays per block would cost more in page faults than the transform).
    """
    m, delta = fft_grid(n_steps)
    omega, amp = road.lines()
    bins = np.rint(omega / delta).astype(np.int64)
    assert np.allclose(bins * delta, omega, rtol=1e-12, atol=0), "lines not on the FFT bins"
    v = SPEED_KMH / 3.6
    spec_json = road.spec_json()
    buffers: dict[int, tuple[np.ndarray, np.ndarray]] = {}

    def roads(first: int, count: int) -> np.ndarray:
        if count not in buffers:
            buffers[count] = (np.zeros((count, 4, m // 2 + 1), dtype=complex), np.empty((count, 4, m)))
        spectrum, out = buffers[count]
        phases = np.array([_core.iso8608_phases(spec_json, SEED, first + i) for i in range(count)])
        # A sin(Ω x − φ) = Re(−i A e^{i(Ω x0 − φ)} e^{iΩ(x − x0)}): bin p gets (M/2)(−i A e^{i(Ω x0 − φ)}),
        # the rate v dh/dx gets (M/2) v Ω A e^{i(Ω x0 − φ)}.
        for row, x0 in ((0, wheelbase_m), (2, 0.0)):
            c = (0.5 * m) * amp * np.exp(1j * (omega * x0 - phases))
            spectrum[:, row, bins] = -1j * c
            spectrum[:, row + 1, bins] = (v * omega) * c
        np.fft.irfft(spectrum, m, axis=-1, out=out)
        return out  # nodes 0..2n of each row; the rest of the period is not used

    return roads


def _numba_rate():
    """The state's rate for numba: the velocities, and the accelerations M⁻¹ (r f − K0 q − C0 v) of tyre forces f."""
    import numba

    @numba.njit(inline="always")
    def rate(ys, node, rd, w, g, r1, law, k1, k2, c, unilateral, static_load, delta0, out):
        n = w.shape[0]
        f0 = 0.0
        f1 = 0.0
        for t in range(2):
            # hub of tire t: (1, x_t − x_G, 0, …)·q
            d = delta0[t] + rd[2 * t, node] - (ys[0] + r1[t] * ys[1])
            dd = rd[2 * t + 1, node] - (ys[n] + r1[t] * ys[n + 1])
            if law == 0:
                f = k1[t] * d + c[t] * dd
            else:
                f = k1[t] * d + k2[t] * d * abs(d) + c[t] * dd
            if unilateral:
                f = max(f, 0.0) if d > 0.0 else 0.0
            if t == 0:
                f0 = f - static_load[0]
            else:
                f1 = f - static_load[1]
        for i in range(n):
            a = f0 * g[0, i] + f1 * g[1, i]
            for l in range(2 * n):
                a -= w[i, l] * ys[l]
            out[i] = ys[n + i]
            out[n + i] = a

    return rate


def make_numba_kernel():
    """The loop for any number of coordinates and either tire law (seed000: 5 coordinates, 10 states)."""
    import numba

    rate = _numba_rate()

    @numba.njit(parallel=True, fastmath=False, cache=False)
    def run(road, n_steps, q0, dt, w, g, r1, deck, law, k1, k2, c, unilateral, static_load, delta0, sos):
        """a_w of the deck per realisation: RK4 fused with the Wk cascade, nothing stored.
        w = [M⁻¹K0 | M⁻¹C0] (n × 2n), g[t] = M⁻¹ r_t."""
        n_real = road.shape[0]
        n = w.shape[0]
        n_sec = sos.shape[0]
        out = np.empty(n_real)
        h = 0.5 * dt
        for j in numba.prange(n_real):
            rd = road[j]
            y = np.zeros(2 * n)
            y[:n] = q0[j]
            ys = np.empty(2 * n)
            k1s = np.empty(2 * n)
            k2s = np.empty(2 * n)
            k3s = np.empty(2 * n)
            k4s = np.empty(2 * n)
            st = np.zeros((n_sec, 2))
            sum_sq = 0.0
            for step in range(n_steps + 1):
                i0 = 2 * step
                rate(y, i0, rd, w, g, r1, law, k1, k2, c, unilateral, static_load, delta0, k1s)
                x = 0.0
                for i in range(n):
                    x += deck[i] * k1s[n + i]
                for s in range(n_sec):
                    yv = sos[s, 0] * x + st[s, 0]
                    st[s, 0] = sos[s, 1] * x - sos[s, 4] * yv + st[s, 1]
                    st[s, 1] = sos[s, 2] * x - sos[s, 5] * yv
                    x = yv
                sum_sq += x * x
                if step == n_steps:
                    break
                for i in range(2 * n):
                    ys[i] = y[i] + h * k1s[i]
                rate(ys, i0 + 1, rd, w, g, r1, law, k1, k2, c, unilateral, static_load, delta0, k2s)
                for i in range(2 * n):
                    ys[i] = y[i] + h * k2s[i]
                rate(ys, i0 + 1, rd, w, g, r1, law, k1, k2, c, unilateral, static_load, delta0, k3s)
                for i in range(2 * n):
                    ys[i] = y[i] + dt * k3s[i]
                rate(ys, i0 + 2, rd, w, g, r1, law, k1, k2, c, unilateral, static_load, delta0, k4s)
                for i in range(2 * n):
                    y[i] += dt / 6.0 * (k1s[i] + 2.0 * k2s[i] + 2.0 * k3s[i] + k4s[i])
            out[j] = math.sqrt(sum_sq / (n_steps + 1))
        return out

    return run


def make_numba_kernel_2dof():
    """The same loop written out in scalars for a 2-DOF (bounce, pitch) model, as a careful user
    writes it for the rigid rider: every state in a register."""
    import numba

    @numba.njit(inline="always")
    def rate(q0, q1, v0, v1, hf, hdf, hr, hdr, p):
        # p: mk00 mk01 mk10 mk11 mc00 mc01 mc10 mc11 g00 g01 g10 g11 r01 r11 k_f k_r c_f c_r s_f s_r d0_f d0_r uni
        df = p[20] + hf - q0 - p[12] * q1
        dr = p[21] + hr - q0 - p[13] * q1
        ff = p[14] * df + p[16] * (hdf - v0 - p[12] * v1)
        fr = p[15] * dr + p[17] * (hdr - v0 - p[13] * v1)
        if p[22] != 0.0:
            ff = max(ff, 0.0) if df > 0.0 else 0.0
            fr = max(fr, 0.0) if dr > 0.0 else 0.0
        ff -= p[18]
        fr -= p[19]
        a0 = p[8] * ff + p[10] * fr - (p[0] * q0 + p[1] * q1 + p[4] * v0 + p[5] * v1)
        a1 = p[9] * ff + p[11] * fr - (p[2] * q0 + p[3] * q1 + p[6] * v0 + p[7] * v1)
        return a0, a1

    @numba.njit(parallel=True, fastmath=False, cache=False)
    def run(road, n_steps, q0s, dt, p, deck0, deck1, sos):
        n_real = road.shape[0]
        n_sec = sos.shape[0]
        out = np.empty(n_real)
        h = 0.5 * dt
        for j in numba.prange(n_real):
            rd = road[j]
            q0 = q0s[j, 0]
            q1 = q0s[j, 1]
            v0 = 0.0
            v1 = 0.0
            st = np.zeros((n_sec, 2))
            sum_sq = 0.0
            for step in range(n_steps + 1):
                i0 = 2 * step
                a0, a1 = rate(q0, q1, v0, v1, rd[0, i0], rd[1, i0], rd[2, i0], rd[3, i0], p)
                x = deck0 * a0 + deck1 * a1
                for s in range(n_sec):
                    yv = sos[s, 0] * x + st[s, 0]
                    st[s, 0] = sos[s, 1] * x - sos[s, 4] * yv + st[s, 1]
                    st[s, 1] = sos[s, 2] * x - sos[s, 5] * yv
                    x = yv
                sum_sq += x * x
                if step == n_steps:
                    break
                i1 = i0 + 1
                i2 = i0 + 2
                b0, b1 = rate(
                    q0 + h * v0, q1 + h * v1, v0 + h * a0, v1 + h * a1, rd[0, i1], rd[1, i1], rd[2, i1], rd[3, i1], p
                )
                c0, c1 = rate(
                    q0 + h * (v0 + h * a0),
                    q1 + h * (v1 + h * a1),
                    v0 + h * b0,
                    v1 + h * b1,
                    rd[0, i1],
                    rd[1, i1],
                    rd[2, i1],
                    rd[3, i1],
                    p,
                )
                d0, d1 = rate(
                    q0 + dt * (v0 + h * b0),
                    q1 + dt * (v1 + h * b1),
                    v0 + dt * c0,
                    v1 + dt * c1,
                    rd[0, i2],
                    rd[1, i2],
                    rd[2, i2],
                    rd[3, i2],
                    p,
                )
                # position rates of the stages: v, v + h a, v + h b, v + dt c
                q0 += dt / 6.0 * (v0 + 2.0 * (v0 + h * a0) + 2.0 * (v0 + h * b0) + (v0 + dt * c0))
                q1 += dt / 6.0 * (v1 + 2.0 * (v1 + h * a1) + 2.0 * (v1 + h * b1) + (v1 + dt * c1))
                v0 += dt / 6.0 * (a0 + 2.0 * b0 + 2.0 * c0 + d0)
                v1 += dt / 6.0 * (a1 + 2.0 * b1 + 2.0 * c1 + d1)
            out[j] = math.sqrt(sum_sq / (n_steps + 1))
        return out

    return run


def wk_sos() -> np.ndarray:
    sos, _method, _mag_err, _phase_err = _core.weighting_sos("Wk", 1.0 / DT_S)
    return np.asarray(sos).reshape(-1, 6)


def make_peer(work: Work, road: es.Iso8608Road, n_steps: int, threads: int, block: int, kernel: str = "best"):
    """``peer(count)`` → a_w of realisations 0..count−1. ``kernel``: ``generic`` (arrays, any DOF and
    tire law), ``scalar`` (2-DOF, linear tires, in registers), ``best`` (scalar where it applies)."""
    pm = PeerModel(work.model)
    roads = make_road(road, n_steps, pm.wheelbase_m)
    import numba

    numba.set_num_threads(threads)
    sos = wk_sos()
    scalar_fits = pm.n == 2 and pm.law == LINEAR
    if kernel == "scalar" and not scalar_fits:
        raise ValueError("the scalar kernel needs a 2-DOF model with linear tires")
    if kernel == "scalar" or (kernel == "best" and scalar_fits):
        run = make_numba_kernel_2dof()
        p = np.array(
            [
                *pm.minv_k.ravel(),
                *pm.minv_c.ravel(),
                *pm.g.ravel(),
                pm.r[0, 1],
                pm.r[1, 1],
                *pm.k1,
                *pm.c,
                *pm.static_load,
                *pm.delta0,
                float(pm.unilateral),
            ]
        )

        def call(rd, q0, steps):
            return run(rd, steps, q0, DT_S, p, pm.deck[0], pm.deck[1], sos)
    else:
        run = make_numba_kernel()
        w = np.hstack([pm.minv_k, pm.minv_c])

        def call(rd, q0, steps):
            return run(
                rd,
                steps,
                q0,
                DT_S,
                w,
                pm.g,
                pm.r[:, 1].copy(),
                pm.deck,
                pm.law,
                pm.k1,
                pm.k2,
                pm.c,
                pm.unilateral,
                pm.static_load,
                pm.delta0,
                sos,
            )

    def peer(count: int, steps: int = n_steps) -> np.ndarray:
        out = np.empty(count)
        for first in range(0, count, block):
            b = min(block, count - first)
            rd = roads(first, b)
            out[first : first + b] = call(rd, pm.rest(rd[:, [0, 2], 0]), steps)
        return out

    return peer


# --- the run ------------------------------------------------------------------------------


def timed(f, *a):
    t0 = time.perf_counter()
    r = f(*a)
    return r, time.perf_counter() - t0


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument(
        "--works", nargs="+", default=["linear", "unilateral", "seed000"], choices=["linear", "unilateral", "seed000"]
    )
    p.add_argument("--rounds", type=int, default=3, help="package, peer, peer, package rounds per work")
    p.add_argument("--scale", type=float, default=1.0, help="scale the realisations per timed call")
    p.add_argument("--threads", type=int, default=os.cpu_count())
    p.add_argument("--block", type=int, default=32, help="peer realisations per FFT block")
    p.add_argument(
        "--check-length-m", type=float, default=20.0, help="run length of the realisation-by-realisation check"
    )
    p.add_argument("--json", help="write the figures here")
    args = p.parse_args(argv)

    v = SPEED_KMH / 3.6
    n_steps = int(round(LENGTH_M / v / DT_S))
    m, _ = fft_grid(n_steps)
    print(
        f"work: {LENGTH_M:g} m at {SPEED_KMH:g} km/h, dt {DT_S * 1e3:g} ms ({n_steps} steps), N = {N_SINES} sines, "
        f"Wk a_w of the deck; {args.threads} threads; {platform.processor() or platform.machine()}, {os.cpu_count()} "
        f"CPUs; peer FFT length {m}"
    )
    all_figures = {}
    bad = []
    for key in args.works:
        work = works(args.scale)[key]
        road = snapped_road(work.convention, n_steps)

        def package(
            count: int, length_m: float = LENGTH_M, work: Work = work, road: es.Iso8608Road = road
        ) -> np.ndarray:
            r = es.monte_carlo(
                work.model,
                road,
                speeds_kmh=[SPEED_KMH],
                n_realisations=count,
                seed=SEED,
                length_m=length_m,
                dt_s=DT_S,
                channels=["deck_az"],
                n_threads=args.threads,
                progress=False,
                road_holding=False,
            )
            return r.comfort["deck_az"]["a_w_ms2"][0, 0]

        peer = make_peer(work, road, n_steps, args.threads, args.block)
        peer(args.block, 100)  # compile and allocate (not timed)
        package(4)  # warm-up
        rates = []
        for _ in range(args.rounds):
            load = os.getloadavg()[0]
            # ABBA: the two calls of each bracket the other's two.
            pkg, t_pkg = timed(package, work.n_package)
            nb, t_nb = timed(peer, work.n_peer)
            _, t_nb2 = timed(peer, work.n_peer)
            _, t_pkg2 = timed(package, work.n_package)
            rates.append((2 * work.n_package / (t_pkg + t_pkg2), 2 * work.n_peer / (t_nb + t_nb2), load))
        n = min(len(nb), len(pkg))
        rel = np.abs(nb[:n] - pkg[:n]) / pkg[:n]
        ratios = [a / b for a, b, _ in rates]
        # Agreement. Where a wheel lands inside an RK4 step the damper's force jumps (no force
        # until the spring is compressed), so round-off moves two equally correct loops apart
        # after a few landings: then only the short run agrees realisation by realisation, and
        # the whole runs agree in the mean (paired t statistic of the differences).
        short_steps = int(round(args.check_length_m / v / DT_S))
        short_pkg = package(args.block, args.check_length_m)
        short_rel = float(np.max(np.abs(peer(args.block, short_steps) - short_pkg) / short_pkg))
        d = nb[:n] - pkg[:n]
        t_stat = float(d.mean() / (d.std(ddof=1) / math.sqrt(n))) if n > 1 and d.std() > 0 else 0.0
        print(
            f"\n{work.name}: {work.model.tire_front.law} tires, {work.model.tire_front.contact}, {road.convention} "
            "amplitudes"
        )
        print(f"  {'round':>5} {'load':>5} {'package /s':>11} {'numba /s':>9} {'ratio':>6}")
        for i, (a, b, load) in enumerate(rates):
            print(f"  {i:5d} {load:5.1f} {a:11.1f} {b:9.1f} {a / b:6.2f}")
        print(f"  ratio median {np.median(ratios):.2f} (range {min(ratios):.2f}–{max(ratios):.2f})")
        print(
            f"  a_w: mean over {n} package {pkg[:n].mean():.4f}, peer {nb[:n].mean():.4f} m/s² (paired t "
            f"{t_stat:+.2f}); max |Δa_w|/a_w {rel.max():.1e} over {LENGTH_M:g} m, {short_rel:.1e} over "
            f"{args.check_length_m:g} m"
        )
        all_figures[key] = {
            "work": work.name,
            "rounds": [{"package_per_s": a, "numba_per_s": b, "load_1min": load} for a, b, load in rates],
            "ratio_median": float(np.median(ratios)),
            "max_rel_diff_a_w": float(rel.max()),
            "max_rel_diff_a_w_short": short_rel,
            "paired_t": t_stat,
            "a_w_mean_package": float(pkg[:n].mean()),
            "a_w_mean_peer": float(nb[:n].mean()),
        }
        exact = rel.max() <= 1e-9
        if not (short_rel <= 1e-9 and (exact or abs(t_stat) < 4.0)):
            bad.append(key)
    if args.json:
        with open(args.json, "w") as f:
            json.dump({"figures": all_figures, "threads": args.threads, "python": sys.version.split()[0]}, f, indent=1)
    if bad:
        print(f"DISAGREEMENT on a_w: {bad}", file=sys.stderr)
        return 1
    print("\npackage and peer agree on a_w")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
