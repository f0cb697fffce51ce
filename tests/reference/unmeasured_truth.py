"""Concealed-effect cases on roads nobody measured (FORMAT.md, "Runs on a road that was not measured").

The truth is :func:`truth_sim.simulate_truth` (the independent numpy simulator of the measured-road
suite, each effect in its own formulation) driven over an ISO 8608 random road written here: a sum of
sines with the standard deterministic amplitudes ``A_i = sqrt(2 Gd(n_i) dn)`` and uniform random
phases over the stated band, its level ``Gd(n0)`` drawn log-uniformly *inside* the stated class (the
case only says the class letter). The case folder has no road files and no start positions: each run
carries ``road_statistics`` and a nominal speed, as FORMAT.md prescribes; what was concealed goes to
``truth.json`` (which the diagnosis never reads), together with the truth's road level and the
time each tyre spent unloaded.

    make_unmeasured_case(Path("case"), "frame_flex", seed=7)

The scooter and rider (baseline values, parameter errors, the effect and what its strength scales)
are drawn as in :func:`truth_sim.make_case`; the runs differ: 20 s at 500 Hz on a random road, each
with its own class level, a nominal speed of 14-24 km/h (actual +-3 %), and 6 s of settling on the
same road before the recording starts (the run "starts and ends on that road", so no flat lead-in
is recorded). Roads: class A for every effect, except lift-off cases, which need a road rough enough to
unload a tyre (Gd(n0) from the top of class A to the middle of B, 16-24 km/h); their truth is also simulated with
bilateral tyres, and ``truth.json`` records how much lift-off changed each run (``liftoff_nrmse``: 0 = it never
happened).
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from .road_ref import sum_of_sines
from .truth_sim import (
    BLOCKS,
    CHANNELS,
    G,
    Truth,
    _body,
    _hardening_a1,
    answer_record,
    biodynamic_block,
    block_road,
    components,
    draw_scooter_truth,
    recorded_channels,
    simulate_truth,
    write_run_csv,
)
from .truth_sim import (
    _conceal as _truth_sim_conceal,
)

#: Where Gd(n0 = 0.1 cycle/m), m^3, is drawn (log-uniformly) for each class letter. ISO 8608: class A is
#: Gd(n0) < 32e-6, each further class x 4. Class A is drawn in 1e-6-16e-6, the smooth roads the shared
#: examples ride (their levels, estimated from the recordings: 0.6e-6-1.2e-5): near the top of class A
#: a rigid rider on undamped tyres (bounce damping ratio ~0.02) already leaves the ground.
CLASS_DRAW = {
    "A": (1e-6, 16e-6),
    **{c: (32e-6 * 4.0 ** (i - 1), 32e-6 * 4.0**i) for i, c in enumerate("ABCDEFGH") if i},
}
N0 = 0.1
#: Spatial band of every road (cycles/m) and the PSD exponent; the case states both.
BAND = (0.05, 3.0)
WAVINESS = 2.0
#: Frequency spacing of the sum of sines (cycles/m): 200 m before the profile repeats.
DN = 0.005
#: The truth starts at rest; the recording begins this long after, on the same road. The rigid rider on
#: its tyres bounces with a damping ratio ~0.02 (decay rate zeta w ~ 1.1 / s): after 6 s the start-up
#: transient is ~1e-3 of the resonant response. (After 3 s it was ~4 %, which no road-driven model
#: reproduces: the exact model then left 6 % NRMSE on the rear hub.)
SETTLE_S = 6.0
#: Bumped whenever the generated cases change (the suite reuses cases of the same version only).
GENERATOR = 2
DURATION_S = 20.0
FS = 500.0
#: RK4 step of the truth: five steps per integrate-and-dump half window at 500 Hz; the fastest
#: mode in any case (the stiffest rider leg, a 1 kg rear wheel on its tyre) is below 60 Hz.
DT = 2e-4


#: Lift-off cases draw their level here (top of class A to the middle of B): rough enough to unload a
#: tyre for tens of ms to a second or more in 20 s, not the violent jumping of a class C road.
LIFTOFF_DRAW = (12e-6, 64e-6)


def iso_class_of(gd0: float) -> str:
    """The ISO 8608 class letter whose range holds Gd(n0) (class A: below 32e-6 m^3)."""
    return "ABCDEFGH"[min(7, max(0, int(np.floor(np.log(gd0 / 32e-6) / np.log(4.0))) + 1))]


def iso8608_road(
    rng: np.random.Generator,
    level_range: tuple[float, float],
    x_first: float,
    x_end: float,
    *,
    dx: float = 0.002,
    band: tuple[float, float] = BAND,
    waviness: float = WAVINESS,
) -> tuple[np.ndarray, np.ndarray, float]:
    """(x, h, Gd(n0)) of a random road, Gd(n0) log-uniform in ``level_range``; the first 1.5 m ramp in from h = 0.

    The ramp lets the simulation start at rest on level ground; it lies in the settling time, before the recording.
    """
    lo, hi = level_range
    gd0 = float(np.exp(rng.uniform(np.log(lo), np.log(hi))))
    n = np.arange(band[0], band[1] + 0.5 * DN, DN)
    amp = np.sqrt(2.0 * gd0 * (n / N0) ** (-waviness) * DN)
    phase = rng.uniform(0.0, 2 * np.pi, n.size)
    x = np.arange(x_first, x_end, dx)
    h, _ = sum_of_sines(x, 2 * np.pi * n, amp, phase)
    u = np.clip((x - x_first) / 1.5, 0.0, 1.0)
    return x, h * (0.5 - 0.5 * np.cos(np.pi * u)), gd0


#: The one-effect classes drawn below in their own order (kept, so their cases stay as they were), and
#: pairs of them (each part in the order of the name); physics outside the library and pairs with
#: another member are drawn by truth_sim's own concealment (see :func:`draw_truth`).
OWN_DRAWS = {
    "none",
    "none_biodynamic",
    "tire_liftoff",
    "frame_flex",
    "rider_biodynamics",
    "hand_arm_coupling",
    "tire_enveloping",
    "sensor_lowpass",
    "tire_nonlinear_stiffness",
    "rear_suspension",
}


def draw_truth(effect: str, rng: np.random.Generator, strength: float) -> tuple[dict, Truth]:
    """(baseline block, truth) of a concealed case: truth_sim.make_case's parameter errors and effect strengths.

    ``effect`` is one effect or two joined by "+" (both concealed, each at ``strength``, drawn in the
    order of the name). The effects of :data:`OWN_DRAWS` are concealed by this generator's own
    :func:`_conceal`; physics outside the library, and pairs with a member this generator does not
    draw itself, by truth_sim's.
    """
    parts = components(effect)
    own = all(p in OWN_DRAWS for p in parts)
    base, truth, eff = draw_scooter_truth(parts, strength, rng, _conceal if own else _truth_sim_conceal)
    return base, Truth(truth, eff)


def _conceal(effect: str, s: float, truth: dict, eff: dict, rng: np.random.Generator) -> None:
    """Add one effect at strength ``s`` to ``eff`` (and, for the hardening tyre, to ``truth``'s tyres)."""
    if effect == "tire_liftoff":
        eff["tire_liftoff"] = {}
    elif effect == "frame_flex":
        f, mh = rng.uniform(22, 40), 0.45 * s
        eff["frame_flex"] = {
            "mass_kg": mh,
            "k_n_per_m": mh * (2 * np.pi * f) ** 2,
            "c_ns_per_m": 2 * 0.02 * mh * 2 * np.pi * f,
            "f_hz": f,
        }
    elif effect == "rider_biodynamics":
        blk = biodynamic_block(truth["rider"]["mass_kg"])
        for k in ("k_a_n_per_m", "k_b_n_per_m"):
            blk[k] /= s * s
        for k in ("c_a_ns_per_m", "c_b_ns_per_m"):
            blk[k] /= s
        eff["rider_biodynamics"] = blk
    elif effect == "hand_arm_coupling":
        eff["hand_arm_coupling"] = {"k_n_per_m": 8000.0 * s, "c_ns_per_m": 80.0 * s}
    elif effect == "tire_enveloping":
        eff["tire_enveloping"] = {"patch_length_m": 0.06 * s}
    elif effect == "sensor_lowpass":
        eff["sensor_lowpass"] = {"cutoff_hz": 40.0 / s}
    elif effect == "tire_nonlinear_stiffness":
        d_ref = 0.010 / s
        eff["tire_nonlinear_stiffness"] = {"d_ref_m": d_ref}
        m_all, xg_all, _ = _body(truth, True)
        wb = truth["front_wheel"]["x_m"] - truth["rear_wheel"]["x_m"]
        fr = G * m_all * (truth["front_wheel"]["x_m"] - xg_all) / wb
        for t, load in (("tire_front", G * m_all - fr), ("tire_rear", fr)):
            truth[t]["k_n_per_m"] = _hardening_a1(truth[t]["k_n_per_m"], d_ref, load)
    elif effect == "rear_suspension":
        eff["rear_suspension"] = {
            "wheel_mass_kg": truth["rear_wheel"]["mass_kg"],
            "k_n_per_m": 2.5e4,
            "c_ns_per_m": 300.0,
        }


def make_unmeasured_case(
    out: Path,
    effect: str,
    seed: int,
    *,
    strength: float = 1.0,
    n_runs: int = 3,
    fs: float = FS,
    duration_s: float = DURATION_S,
    classes: tuple[str, ...] | None = None,
    measured_runs: int = 0,
    fmt: str = "%.7g",
    measured_fs: float = FS,
) -> dict:
    """Write an unmeasured-road case for ``effect`` ("none" = parameter errors only); returns its answer.

    ``measured_runs`` > 0 appends runs over measured block obstacles (road files, start positions; 2 s,
    as truth_sim.make_case draws them, at ``measured_fs``) by the same scooter and rider: a mixed case.
    They come after the unmeasured runs in the random stream, so the unmeasured runs of a seed do not
    change. Their road files keep every other 1 mm row and every break point (2 mm spacing, exact
    under linear interpolation, as FORMAT.md allows).
    """
    rng = np.random.default_rng(seed)
    out.mkdir(parents=True, exist_ok=True)
    base, truth = draw_truth(effect, rng, strength)
    wb = base["front_wheel"]["x_m"] - base["rear_wheel"]["x_m"]
    liftoff = "tire_liftoff" in components(effect)
    pool = classes or ("A",)
    speeds = (16.0, 18.0, 20.0, 22.0, 24.0) if liftoff else (14.0, 16.0, 18.0, 20.0, 22.0, 24.0)
    bias = rng.normal(0, 0.05, 4)
    runs, truth_runs = [], []
    nrow = int(round(duration_s * fs))
    for i in range(n_runs):
        level = LIFTOFF_DRAW if liftoff and classes is None else CLASS_DRAW[str(rng.choice(pool))]
        speed_kmh = float(rng.choice(speeds))
        v = speed_kmh / 3.6 * rng.uniform(0.97, 1.03)
        tau = float(rng.uniform(-0.04, 0.04))
        x0 = float(rng.uniform(20, 40))
        x_first = x0 - wb - v * SETTLE_S
        x, h, gd0 = iso8608_road(rng, level, x_first, x0 + v * (duration_s + 0.5) + 1.0)
        cls = iso_class_of(gd0)
        rec = simulate_truth(truth, x, h, front_start_x_m=x0, speed_mps=v, tau_s=tau, fs=fs, n=nrow, dt=DT)
        extra = {}
        if liftoff:
            glued = Truth(
                json.loads(json.dumps(truth.base)), {k: p for k, p in truth.effects.items() if k != "tire_liftoff"}
            )
            glued.base["tire_front"]["contact"] = glued.base["tire_rear"]["contact"] = "bilateral"
            ref = simulate_truth(glued, x, h, front_start_x_m=x0, speed_mps=v, tau_s=tau, fs=fs, n=nrow, dt=DT)
            extra["liftoff_nrmse"] = float(
                np.sqrt(np.mean([np.mean((rec[c] - ref[c]) ** 2) / np.mean(ref[c] ** 2) for c in CHANNELS]))
            )
        noise, table = recorded_channels(rec, bias, rng, fs, nrow)
        rid = f"run{i + 1}"
        write_run_csv(out / f"{rid}.csv", table, fmt)
        runs.append(
            {
                "id": rid,
                "data": f"{rid}.csv",
                "speed_kmh": speed_kmh,
                "sample_rate_hz": fs,
                "duration_s": duration_s,
                "road_statistics": {"iso8608_class": cls, "waviness": WAVINESS, "band_cycle_per_m": list(BAND)},
                "road_description": (
                    f"ISO 8608 class {cls} road (not measured), wavelengths {1 / BAND[1]:.2f}-{1 / BAND[0]:.0f} m"
                ),
            }
        )
        truth_runs.append(
            {
                "id": rid,
                "iso8608_class": cls,
                "gd_n0_m3": gd0,
                "speed_mps": v,
                "tau_s": tau,
                "noise_ms2": noise,
                "airborne_s": float(np.sum(np.all([rec[c] < -9.0 for c in CHANNELS], axis=0)) / fs),
                **extra,
            }
        )
    for i in range(n_runs, n_runs + measured_runs):
        obstacle = str(rng.choice(["A", "A", "B", "C"] if liftoff else ["A", "B", "C"]))
        speed_kmh = float(rng.choice([16.0, 18.0, 20.0, 22.0, 24.0]))
        v = speed_kmh / 3.6 * rng.uniform(0.975, 1.025)
        tau = float(rng.uniform(-0.04, 0.04))
        x0 = float(rng.uniform(15, 20))
        x_obs = x0 + v * 0.6 + 0.5
        nrow_m = int(2.0 * measured_fs)
        H, Lb = BLOCKS[obstacle]
        x, h = block_road(x0 - 3.0, x_obs, x0 + v * 1.1 * (2.0 + 0.3) + 1.0, H, Lb)
        rec = simulate_truth(truth, x, h, front_start_x_m=x0, speed_mps=v, tau_s=tau, fs=measured_fs, n=nrow_m)
        noise, table = recorded_channels(rec, bias, rng, measured_fs, nrow_m)
        rid = f"run{i + 1}"
        write_run_csv(out / f"{rid}.csv", table, fmt)
        d2h = np.diff(h, 2)
        keep = np.zeros(x.size, dtype=bool)
        keep[::2] = True
        keep[[0, -1]] = True
        keep[1:-1] |= np.abs(d2h) > 1e-12  # every break point of the piecewise-linear profile
        np.savetxt(
            out / f"{rid}_road.csv",
            np.column_stack([x[keep], h[keep]]),
            delimiter=",",
            header="x_m,h_m",
            comments="",
            fmt=["%.5f", "%.6g"],
        )
        runs.append(
            {
                "id": rid,
                "data": f"{rid}.csv",
                "road": f"{rid}_road.csv",
                "speed_kmh": speed_kmh,
                "sample_rate_hz": measured_fs,
                "front_wheel_start_x_m": x0,
                "duration_s": 2.0,
                "road_description": f"block {obstacle}",
            }
        )
        truth_runs.append({"id": rid, "obstacle": obstacle, "speed_mps": v, "tau_s": tau, "noise_ms2": noise})
    (out / "case.json").write_text(
        json.dumps(
            {
                "schema": "escooter-case/1",
                "name": out.name,
                "description": "concealed-effect case on roads nobody measured",
                "baseline": base,
                "runs": runs,
            },
            indent=1,
        )
    )
    if all(p in OWN_DRAWS for p in effect.split("+")):
        answer = sorted(
            {
                a
                for part in effect.split("+")
                for a in {"none": [], "none_biodynamic": [], "rear_suspension": ["unexplained"]}.get(part, [part])
            }
        )
        record: dict = {"effects": answer}
    else:
        record = answer_record(effect)
    (out / "truth.json").write_text(
        json.dumps(
            {
                **record,
                "effect": effect,
                "strength": strength,
                "truth": truth.base,
                "effect_params": truth.effects,
                "bias": list(bias),
                "runs": truth_runs,
            },
            indent=1,
            default=float,
        )
    )
    return record
