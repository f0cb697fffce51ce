"""The package against the peers a user would write instead, side by side in one process.

The work (issue 5): cano2024 (linear tires; bilateral contact, so the model is
exactly linear for every implementation), 300 m of an ISO 8608 road
(Φ(Ω0) = 2e-6 m³, w = 2, N = 200 sines) at 25 km/h, RK4 with dt = 1 ms,
Wk-weighted a_w of the deck vertical acceleration over the whole record.

Peers, written here from the model's parameters (no package numerics but the
Wk SOS coefficients, so that the comparison is of the dynamics and the loop):

* numpy: RK4 vectorised over realisations, road precomputed per realisation
  on the half-step grid (blocks of sin outer products), Wk by scipy sosfilt;
* numba: ``njit(parallel=True)``, ``prange`` over realisations, RK4, the road by
  a rotation recurrence (two complex multiplies per sine and half step) and
  the SOS filter inline — the fast loop a careful user would write;
* scipy ``solve_ivp`` (RK45, rtol 1e-9) for a few realisations, sampled at the
  same 1 ms grid, Wk by sosfilt.

All use the same phases (``_core.iso8608_phases``) and lines
(``Iso8608Road.lines()``); the script checks they agree on a_w, then prints
realisations/s and the package's ratios. Run:

    .venv/bin/python benches/python_peers.py [--realisations 4000] [--threads 2]
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import resource
import sys
import time

import numpy as np

import escooter_rs as es
from escooter_rs import _core

LENGTH_M, SPEED_KMH, DT_S, N_SINES, SEED = 300.0, 25.0, 1e-3, 200, 11


# --- the model, from its parameters -----------------------------------------------------


class Linear2Dof:
    """Bounce z and pitch θ of the rigid scooter + rider about static equilibrium.

    A point at x moves by z + (x − x_G) θ; tire i (hub x_i) pushes
    k_i (h_i − r_i·q) + c_i (ḣ_i − r_i·q̇) with r_i = (1, x_i − x_G). M comes from
    the core's assembly (frame + rider + wheel masses), the rest is built here.
    """

    def __init__(self, model: es.ScooterModel) -> None:
        info = model.info()
        xg = info.body_cog_x_m
        self.M = np.array(info.mass_matrix)
        self.r = np.array([[1.0, model.front_wheel.x_m - xg], [1.0, model.rear_wheel.x_m - xg]])
        self.k = np.array([model.tire_front.k_n_per_m, model.tire_rear.k_n_per_m])
        self.c = np.array([model.tire_front.c_ns_per_m, model.tire_rear.c_ns_per_m])
        self.K = (self.r.T * self.k) @ self.r
        self.C = (self.r.T * self.c) @ self.r
        # Our matrices must be the core's (a check of the reading, not of the package).
        assert np.allclose(self.K, info.stiffness_matrix, rtol=1e-9) and np.allclose(self.C, info.damping_matrix, rtol=1e-9)
        self.Minv = np.linalg.inv(self.M)
        self.deck = np.array([1.0, 0.0 - xg])  # deck centre at x = 0
        self.wheelbase_m = model.wheelbase_m

    def accel(self, q, qd, h, hd):
        """q̈ for states (..., 2) and road inputs h, ḣ (..., 2 wheels)."""
        f = self.k * (h - q @ self.r.T) + self.c * (hd - qd @ self.r.T)
        return (f @ self.r) @ self.Minv.T

    def rest(self, h0):
        """Static equilibrium on the road under the contacts (as the package starts)."""
        return np.linalg.solve(self.K, ((self.k * h0) @ self.r).T).T


def wk_sos() -> np.ndarray:
    sos, _method, _mag_err, _phase_err = _core.weighting_sos("Wk", 1.0 / DT_S)
    return np.asarray(sos).reshape(-1, 6)


def a_w(x: np.ndarray, sos: np.ndarray) -> np.ndarray:
    from scipy.signal import sosfilt

    y = sosfilt(sos, x, axis=-1)
    return np.sqrt(np.mean(y * y, axis=-1))


# --- peer 1: numpy --------------------------------------------------------------------


def road_grid(omega, amp, phase, x, block=4096):
    """h and dh/dx at positions x: Σ A sin(Ω x − φ), Σ A Ω cos(Ω x − φ), in blocks."""
    h = np.empty(len(x))
    s = np.empty(len(x))
    for i in range(0, len(x), block):
        arg = np.outer(x[i : i + block], omega) - phase
        h[i : i + block] = np.sin(arg) @ amp
        s[i : i + block] = np.cos(arg) @ (amp * omega)
    return h, s


def numpy_peer(sys_: Linear2Dof, omega, amp, phases, n_steps, v):
    R = len(phases)
    dx = v * DT_S / 2
    xs = np.arange(2 * n_steps + 1) * dx
    H = np.empty((R, 2, 2 * n_steps + 1))
    Hd = np.empty_like(H)
    for j, ph in enumerate(phases):
        for w, x0 in enumerate((sys_.wheelbase_m, 0.0)):
            h, s = road_grid(omega, amp, ph, x0 + xs)
            H[j, w], Hd[j, w] = h, s * v
    q = sys_.rest(H[:, :, 0])
    qd = np.zeros_like(q)
    out = np.empty((R, n_steps + 1))
    for k in range(n_steps + 1):
        h0, hd0 = H[:, :, 2 * k], Hd[:, :, 2 * k]
        a = sys_.accel(q, qd, h0, hd0)
        out[:, k] = a @ sys_.deck
        if k == n_steps:
            break
        hh, hdh = H[:, :, 2 * k + 1], Hd[:, :, 2 * k + 1]
        h1, hd1 = H[:, :, 2 * k + 2], Hd[:, :, 2 * k + 2]
        k1q, k1v = qd, a
        k2q, k2v = qd + 0.5 * DT_S * k1v, sys_.accel(q + 0.5 * DT_S * k1q, qd + 0.5 * DT_S * k1v, hh, hdh)
        k3q, k3v = qd + 0.5 * DT_S * k2v, sys_.accel(q + 0.5 * DT_S * k2q, qd + 0.5 * DT_S * k2v, hh, hdh)
        k4q, k4v = qd + DT_S * k3v, sys_.accel(q + DT_S * k3q, qd + DT_S * k3v, h1, hd1)
        q = q + DT_S / 6 * (k1q + 2 * k2q + 2 * k3q + k4q)
        qd = qd + DT_S / 6 * (k1v + 2 * k2v + 2 * k3v + k4v)
    return a_w(out, wk_sos())


# --- peer 2: numba --------------------------------------------------------------------


def make_numba_peer():
    try:
        import numba
    except ImportError:
        return None

    @numba.njit(cache=False, fastmath=False)
    def accel(q0, q1, v0, v1, hf, hdf, hr, hdr, k, c, r, Minv):
        ff = k[0] * (hf - q0 - r[0, 1] * q1) + c[0] * (hdf - v0 - r[0, 1] * v1)
        fr = k[1] * (hr - q0 - r[1, 1] * q1) + c[1] * (hdr - v0 - r[1, 1] * v1)
        g0 = ff + fr
        g1 = r[0, 1] * ff + r[1, 1] * fr
        return Minv[0, 0] * g0 + Minv[0, 1] * g1, Minv[1, 0] * g0 + Minv[1, 1] * g1

    @numba.njit(cache=False)
    def road(z, amp, aw, v):
        h = 0.0
        s = 0.0
        for i in range(z.shape[0]):
            h += amp[i] * z[i].imag
            s += aw[i] * z[i].real
        return h, s * v

    @numba.njit(parallel=True, cache=False)
    def run(omega, amp, phases, n_steps, v, dt, k, c, r, Minv, Kinv, deck, wb, sos):
        R = phases.shape[0]
        n_sec = sos.shape[0]
        res = np.empty(R)
        dx = v * dt / 2
        for j in numba.prange(R):
            # Rotating phasors e^{i(Ω x − φ)} per wheel; one rotation per half step.
            zf = np.exp(1j * (omega * wb - phases[j]))
            zr = np.exp(1j * (-phases[j]))
            rot = np.exp(1j * omega * dx)
            aw = amp * omega
            hf, hdf = road(zf, amp, aw, v)
            hr, hdr = road(zr, amp, aw, v)
            g0 = k[0] * hf + k[1] * hr
            g1 = r[0, 1] * k[0] * hf + r[1, 1] * k[1] * hr
            q0 = Kinv[0, 0] * g0 + Kinv[0, 1] * g1
            q1 = Kinv[1, 0] * g0 + Kinv[1, 1] * g1
            v0 = 0.0
            v1 = 0.0
            st = np.zeros((n_sec, 2))
            acc = 0.0
            for step in range(n_steps + 1):
                a0, a1 = accel(q0, q1, v0, v1, hf, hdf, hr, hdr, k, c, r, Minv)
                x = deck[0] * a0 + deck[1] * a1
                for s_ in range(n_sec):  # direct form II transposed, like sosfilt
                    b0, b1, b2, _a0, aa1, aa2 = sos[s_, 0], sos[s_, 1], sos[s_, 2], sos[s_, 3], sos[s_, 4], sos[s_, 5]
                    y = b0 * x + st[s_, 0]
                    st[s_, 0] = b1 * x - aa1 * y + st[s_, 1]
                    st[s_, 1] = b2 * x - aa2 * y
                    x = y
                acc += x * x
                if step == n_steps:
                    break
                zf *= rot
                zr *= rot
                hfh, hdfh = road(zf, amp, aw, v)
                hrh, hdrh = road(zr, amp, aw, v)
                zf *= rot
                zr *= rot
                hf1, hdf1 = road(zf, amp, aw, v)
                hr1, hdr1 = road(zr, amp, aw, v)
                k1q0, k1q1, k1v0, k1v1 = v0, v1, a0, a1
                k2v0, k2v1 = accel(q0 + 0.5 * dt * k1q0, q1 + 0.5 * dt * k1q1, v0 + 0.5 * dt * k1v0, v1 + 0.5 * dt * k1v1, hfh, hdfh, hrh, hdrh, k, c, r, Minv)
                k2q0, k2q1 = v0 + 0.5 * dt * k1v0, v1 + 0.5 * dt * k1v1
                k3v0, k3v1 = accel(q0 + 0.5 * dt * k2q0, q1 + 0.5 * dt * k2q1, v0 + 0.5 * dt * k2v0, v1 + 0.5 * dt * k2v1, hfh, hdfh, hrh, hdrh, k, c, r, Minv)
                k3q0, k3q1 = v0 + 0.5 * dt * k2v0, v1 + 0.5 * dt * k2v1
                k4v0, k4v1 = accel(q0 + dt * k3q0, q1 + dt * k3q1, v0 + dt * k3v0, v1 + dt * k3v1, hf1, hdf1, hr1, hdr1, k, c, r, Minv)
                k4q0, k4q1 = v0 + dt * k3v0, v1 + dt * k3v1
                q0 += dt / 6 * (k1q0 + 2 * k2q0 + 2 * k3q0 + k4q0)
                q1 += dt / 6 * (k1q1 + 2 * k2q1 + 2 * k3q1 + k4q1)
                v0 += dt / 6 * (k1v0 + 2 * k2v0 + 2 * k3v0 + k4v0)
                v1 += dt / 6 * (k1v1 + 2 * k2v1 + 2 * k3v1 + k4v1)
                hf, hdf, hr, hdr = hf1, hdf1, hr1, hdr1
            res[j] = np.sqrt(acc / (n_steps + 1))
        return res

    def peer(sys_: Linear2Dof, omega, amp, phases, n_steps, v):
        return run(omega, amp, np.ascontiguousarray(phases), n_steps, v, DT_S, sys_.k, sys_.c, sys_.r, sys_.Minv, np.linalg.inv(sys_.K), sys_.deck, sys_.wheelbase_m, wk_sos())

    return peer, numba


# --- peer 3: scipy solve_ivp ----------------------------------------------------------------


def solve_ivp_peer(sys_: Linear2Dof, omega, amp, phases, n_steps, v):
    from scipy.integrate import solve_ivp

    t = np.arange(n_steps + 1) * DT_S
    out = []
    for ph in phases:

        def road(tt):
            xf = sys_.wheelbase_m + v * tt
            xr = v * tt
            af, ar = omega * xf - ph, omega * xr - ph
            return np.array([amp @ np.sin(af), amp @ np.sin(ar)]), v * np.array([(amp * omega) @ np.cos(af), (amp * omega) @ np.cos(ar)])

        def rhs(tt, y):
            h, hd = road(tt)
            return np.concatenate([y[2:], sys_.accel(y[:2], y[2:], h, hd)])

        h0, _ = road(0.0)
        y0 = np.concatenate([sys_.rest(h0), [0.0, 0.0]])
        sol = solve_ivp(rhs, (0.0, t[-1]), y0, method="RK45", t_eval=t, rtol=1e-9, atol=1e-12, max_step=2 * DT_S)
        acc = np.array([sys_.accel(sol.y[:2, i], sol.y[2:, i], *road(t[i])) @ sys_.deck for i in range(len(t))])
        out.append(acc)
    return a_w(np.array(out), wk_sos())


# --- the run --------------------------------------------------------------------------


def timed(f, *a):
    t0 = time.perf_counter()
    r = f(*a)
    return r, time.perf_counter() - t0


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--realisations", type=int, default=4000, help="package realisations (timed)")
    p.add_argument("--numpy-realisations", type=int, default=8)
    p.add_argument("--numba-realisations", type=int, default=64)
    p.add_argument("--ivp-realisations", type=int, default=2)
    p.add_argument("--threads", type=int, default=os.cpu_count())
    p.add_argument("--json", help="write the figures here")
    args = p.parse_args(argv)

    model = es.preset("cano2024", contact="bilateral")
    road = es.Iso8608Road(road_class=None, phi0_m3=2e-6, n_sines=N_SINES, seed=SEED)
    omega, amp = road.lines()
    v = SPEED_KMH / 3.6
    n_steps = int(round(LENGTH_M / v / DT_S))
    sys_ = Linear2Dof(model)
    phases = lambda n: np.array([_core.iso8608_phases(road.spec_json(), SEED, i) for i in range(n)])  # noqa: E731

    def package(n, road_holding=False):
        # The peers compute the deck's a_w only; so does the package here
        # (road_holding=False). The row below adds the tire-force figures.
        r = es.monte_carlo(model, road, speeds_kmh=[SPEED_KMH], n_realisations=n, seed=SEED, length_m=LENGTH_M, dt_s=DT_S, channels=["deck_az"],
                           n_threads=args.threads, progress=False, road_holding=road_holding)
        return r.comfort["deck_az"]["a_w_ms2"][0, 0]

    package(16)  # warm-up (thread pool, page faults)
    pkg, t_pkg = timed(package, args.realisations)
    rows = [("escooter_rs (Rust, rayon)", args.realisations, t_pkg, pkg)]
    pkg_h, t_pkg_h = timed(package, args.realisations, True)
    rows.append(("escooter_rs + road-holding figures", args.realisations, t_pkg_h, pkg_h))
    npy, t_np = timed(numpy_peer, sys_, omega, amp, phases(args.numpy_realisations), n_steps, v)
    rows.append(("numpy (vectorised over realisations)", args.numpy_realisations, t_np, npy))
    nb = make_numba_peer()
    if nb is not None:
        peer, numba = nb
        numba.set_num_threads(args.threads)
        peer(sys_, omega, amp, phases(2), 100, v)  # compile (not timed)
        nbr, t_nb = timed(peer, sys_, omega, amp, phases(args.numba_realisations), n_steps, v)
        rows.append((f"numba njit+prange ({args.threads} threads)", args.numba_realisations, t_nb, nbr))
    ivp, t_ivp = timed(solve_ivp_peer, sys_, omega, amp, phases(args.ivp_realisations), n_steps, v)
    rows.append(("scipy solve_ivp RK45 (rtol 1e-9)", args.ivp_realisations, t_ivp, ivp))

    print(f"work: cano2024 (linear tires, bilateral), {LENGTH_M:g} m at {SPEED_KMH:g} km/h, dt {DT_S * 1e3:g} ms ({n_steps} steps), "
          f"N = {N_SINES} sines, Wk a_w of the deck; {args.threads} threads; {platform.processor() or platform.machine()}, {os.cpu_count()} CPUs")
    rate_pkg = args.realisations / t_pkg
    print(f"{'implementation':44s} {'runs':>6s} {'time s':>8s} {'real./s':>10s} {'package ×':>10s}  max |Δa_w|/a_w vs package")
    figures = {}
    for name, n, t, aw in rows:
        rate = n / t
        err = float(np.max(np.abs(aw - pkg[:n]) / pkg[:n]))
        print(f"{name:44s} {n:6d} {t:8.2f} {rate:10.1f} {rate_pkg / rate:10.1f}  {err:.2e}")
        figures[name] = {"realisations": n, "time_s": t, "realisations_per_s": rate, "package_ratio": rate_pkg / rate, "max_rel_diff_a_w": err}
    # Agreement: same RK4 → round-off; solve_ivp (a different integrator) → RK4's own O(dt⁴) error.
    tol = {"escooter_rs": 0.0, "numpy": 1e-9, "numba": 1e-9, "scipy": 1e-5}
    bad = [n for n, _, _, aw in rows[1:] if np.max(np.abs(aw - pkg[: len(aw)]) / pkg[: len(aw)]) > tol[n.split()[0]]]
    rss_mb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    print(f"deck a_w mean over the package's {args.realisations}: {float(np.mean(pkg)):.4f} m/s²; peak RSS {rss_mb:.0f} MB")
    if args.json:
        with open(args.json, "w") as f:
            json.dump({"figures": figures, "threads": args.threads, "python": sys.version.split()[0]}, f, indent=1)
    if bad:
        print(f"DISAGREEMENT: {bad}", file=sys.stderr)
        return 1
    print("all implementations agree on a_w")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
