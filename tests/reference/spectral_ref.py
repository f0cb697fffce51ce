"""Independent numpy frequency response of the FORMAT.md scooter (shares no code with the Rust core).

The model is written from its energies: generalised coordinates q = (z_G, theta[, z_a, z_b][, z_h]),
each spring-damper i acting on a stretch ``r_i . q - u_i`` (u_i the road input for a tire, 0 else),
so that K = sum k_i r_i r_i^T, C = sum c_i r_i r_i^T, and the mass matrix from the kinetic energy.
A road ``h(x) = e^{i Omega x}`` at speed v drives the front tire with e^{i w t} and the rear one with
e^{i w (t - wheelbase / v)}. Outputs: the four sensors' vertical accelerations and the two tire
force deviations (k + i w c)(u - r . q), per metre of road.

Effects: the 2-DOF rider (FORMAT.md item 2, its masses standing at ``attach_x_m``), the hands'
vertical spring-damper between the handlebar point and the rider's upper mass and their fore-aft one
(seed 000 Table 3's k_D, c_D: the upright 2-DOF rider moves fore and aft with its feet, so the element
stretches by the handlebar's fore-aft motion relative to the deck, -z_h theta), and the compliant
stem: a handlebar mass on a vertical spring-damper at the handlebar point, the mass taken out of
the frame (Steiner), and moving fore-aft with the frame's pitch (kinetic energy of its horizontal
velocity -(z_h0 - z_G) theta').
"""

from __future__ import annotations

import numpy as np

from .truth_sim import format_mass_geometry


def _frame_without(b: dict, mh: float) -> dict:
    """The case's baseline with a point mass mh at the handlebar taken out of the frame (mass, CoG, inertia)."""
    fr = b["frame"]
    hx, hz = b["handlebar"]["x_m"], b["handlebar"]["z_m"]
    m = fr["mass_kg"] - mh
    x = (fr["mass_kg"] * fr["cog_x_m"] - mh * hx) / m
    z = (fr["mass_kg"] * fr["cog_z_m"] - mh * hz) / m
    # Inertia about the origin is additive; move back to the new CoG.
    j0 = fr["iyy_cog_kgm2"] + fr["mass_kg"] * (fr["cog_x_m"] ** 2 + fr["cog_z_m"] ** 2) - mh * (hx * hx + hz * hz)
    out = dict(b)
    out["frame"] = {"mass_kg": m, "cog_x_m": x, "cog_z_m": z, "iyy_cog_kgm2": j0 - m * (x * x + z * z)}
    return out


def frequency_response(
    b: dict,
    speed_mps: float,
    f_hz: np.ndarray,
    *,
    bio: dict | None = None,
    hands: tuple[float, ...] | None = None,
    flex: tuple[float, float, float] | None = None,
) -> dict[str, np.ndarray]:
    """Complex responses per metre of road: sensors (m/s^2) and tire force deviations (N).

    ``bio``: the 2-DOF rider block (m_a_kg, m_b_kg, k_a/b_n_per_m, c_a/b_ns_per_m, attach_x_m) replacing
    a rigid rider; ``hands`` = (k, c[, k_fore_aft, c_fore_aft]); ``flex`` = (mass, k, c) of the stem.
    """
    rigid_rider = bio is None
    if flex is not None:
        b = _frame_without(b, flex[0])
    m, xg, zg, J = format_mass_geometry(b, rigid_rider)
    names = ["z", "th"] + (["za", "zb"] if bio else []) + (["zh"] if flex else [])
    n = len(names)
    ix = {k: i for i, k in enumerate(names)}
    M = np.zeros((n, n))
    M[0, 0], M[1, 1] = m, J

    def point(x: float) -> np.ndarray:
        r = np.zeros(n)
        r[0], r[1] = 1.0, x - xg
        return r

    def unit(name: str) -> np.ndarray:
        r = np.zeros(n)
        r[ix[name]] = 1.0
        return r

    springs = []  # (row, k, c)
    xf, xr = b["front_wheel"]["x_m"], b["rear_wheel"]["x_m"]
    tires = [
        (point(xf), b["tire_front"]["k_n_per_m"], b["tire_front"]["c_ns_per_m"]),
        (point(xr), b["tire_rear"]["k_n_per_m"], b["tire_rear"]["c_ns_per_m"]),
    ]
    hx, hz = b["handlebar"]["x_m"], b["handlebar"]["z_m"]
    bar = point(hx)
    if flex is not None:
        mh, kh, ch = flex
        M[ix["zh"], ix["zh"]] = mh
        M[1, 1] += mh * (hz - zg) ** 2
        springs.append((unit("zh") - point(hx), kh, ch))
        bar = unit("zh")
    if bio:
        M[ix["za"], ix["za"]] = bio["m_a_kg"]
        M[ix["zb"], ix["zb"]] = bio["m_b_kg"]
        springs.append((unit("za") - point(bio.get("attach_x_m", 0.0)), bio["k_a_n_per_m"], bio["c_a_ns_per_m"]))
        springs.append((unit("zb") - unit("za"), bio["k_b_n_per_m"], bio["c_b_ns_per_m"]))
        if hands is not None:
            springs.append((unit("zb") - bar, hands[0], hands[1]))
            if len(hands) == 4:
                fore_aft = np.zeros(n)
                fore_aft[1] = -hz  # the handlebar's fore-aft displacement relative to the deck (z = 0)
                springs.append((fore_aft, hands[2], hands[3]))
    K = sum(k * np.outer(r, r) for r, k, _ in springs + tires)
    C = sum(c * np.outer(r, r) for r, _, c in springs + tires)
    sensors = {"front_hub_az": point(xf), "rear_hub_az": point(xr), "deck_az": point(0.0), "handlebar_az": bar}
    out = {k: np.zeros(len(f_hz), complex) for k in list(sensors) + ["front_tire_force_n", "rear_tire_force_n"]}
    tau = (xf - xr) / speed_mps
    for i, f in enumerate(np.asarray(f_hz, dtype=float)):
        w = 2 * np.pi * f
        u = np.array([1.0, np.exp(-1j * w * tau)])
        rhs = sum(uu * (k + 1j * w * c) * r for uu, (r, k, c) in zip(u, tires))
        q = np.linalg.solve(-w * w * M + 1j * w * C + K, rhs)
        for k, r in sensors.items():
            out[k][i] = -w * w * (r @ q)
        for name, uu, (r, k, c) in zip(("front_tire_force_n", "rear_tire_force_n"), u, tires):
            out[name][i] = (k + 1j * w * c) * (uu - r @ q)
    return out
