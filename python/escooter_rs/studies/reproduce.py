"""Reproduce the two papers number by number: ``escooter reproduce --out docs``
regenerates docs/reproduction.md, its figures and docs/reproduction.json from scratch.

Every Monte-Carlo figure is a mean over realisations with its 95 % confidence
interval; the design variants share the road realisations (common random
numbers), so their differences are far more precise than the means.
"""

from __future__ import annotations

import dataclasses
import json
import logging
import math
import os
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from .. import _validate as check
from .._extras import require
from ..errors import ParameterError
from ..model import RigidPart, ScooterModel, preset
from ..road.iso8608 import Iso8608Road
from ..sweep.engine import monte_carlo
from ..sweep.stats import summarise
from . import seed000 as reproduce_seed000
from . import table8 as reproduce_table8

log = logging.getLogger(__name__)

#: Seed 001 Table 10 (single parameters on the diagonal, pairs below) and Table 11, improvement in %.
TABLE10 = {
    ("mass",): 9.37,
    ("iyy",): 0.8,
    ("cogz",): 0.67,
    ("cogx",): 0.01,
    ("mass", "iyy"): 7.72,
    ("mass", "cogz"): 9.28,
    ("mass", "cogx"): 9.16,
    ("iyy", "cogz"): 0.14,
    ("iyy", "cogx"): 0.47,
    ("cogz", "cogx"): 0.69,
}
TABLE11 = {
    ("mass", "cogz", "cogx"): 9.34,
    ("mass", "iyy", "cogx"): 8.94,
    ("mass", "iyy", "cogz"): 9.44,
    ("iyy", "cogz", "cogx"): 0.17,
    ("mass", "iyy", "cogz", "cogx"): 9.53,
}
#: §4.3: +100 % mass with −50 % CoG x and +50 % Iyy; −50 % mass with +50 % CoG x, CoG z and Iyy.
SECTION43 = {"mass+100, cogx-50, iyy+50": 7.32, "mass-50, cogx+50, cogz+50, iyy+50": 8.83}
REFERENCE_A_W_25 = 3.26


def frame_values(changes: dict[str, float]) -> tuple[float, float, float, float]:
    """(mass kg, CoG x m, CoG z m, origin Iyy kg·m²) of seed 001's frame (Table 4) with relative
    changes of mass, origin Iyy, CoG z and CoG x."""
    m, x, z, i_o = 6.961, 0.077, 0.172, 1.354
    m *= 1 + changes.get("mass", 0.0)
    i_o *= 1 + changes.get("iyy", 0.0)
    z *= 1 + changes.get("cogz", 0.0)
    x *= 1 + changes.get("cogx", 0.0)
    return m, x, z, i_o


def frame_variant(changes: dict[str, float]) -> RigidPart:
    """Seed 001's frame (Table 4) with relative changes of mass, origin Iyy, CoG z and CoG x.
    Iyy is varied about the deck-centre origin, as Tables 4, 5 and 8 list it."""
    return RigidPart.from_origin_inertia(*frame_values(changes))


def eq13_improvements_pct(speed_kmh: float = 25.0) -> dict[str, float]:
    """What seed 001's own eq. 13 predicts for the Table 10/11 and §4.3 cases: (a_ref − a_case)/a_ref, %."""

    def a(changes: dict[str, float]) -> float:
        m, x, z, i_o = frame_values(changes)
        return float(reproduce_table8.eq13_of_frame(speed_kmh, m, z, x, i_o))

    ref = a({})
    return {name: 100 * (ref - a(c)) / ref for name, c in _cases().items() if name != "reference"}


SIGN = {"mass": -0.5, "iyy": 0.5, "cogz": -0.5, "cogx": 0.5}


def _cases() -> dict[str, dict[str, float]]:
    cases: dict[str, dict[str, float]] = {"reference": {}}
    for key in list(TABLE10) + list(TABLE11):
        cases[" + ".join(key)] = {k: SIGN[k] for k in key}
    cases["mass+100, cogx-50, iyy+50"] = {"mass": 1.0, "cogx": -0.5, "iyy": 0.5}
    cases["mass-50, cogx+50, cogz+50, iyy+50"] = {"mass": -0.5, "cogx": 0.5, "cogz": 0.5, "iyy": 0.5}
    return cases


def table5_inertia_reading(model: ScooterModel, changes: dict[str, float]) -> ScooterModel:
    """Reading B: the body's pitch inertia about its CoG is Table 8's 'Total' Iyy
    (49.61 + the frame's origin value), i.e. Table 5's origin sum taken as if it
    were about the CoG, unchanged by the mass and CoG variations. Implemented by
    adjusting the rigid rider's own inertia so the assembled J_G hits that value."""
    target = 49.61 + 1.354 * (1 + changes.get("iyy", 0.0))
    rider = model.rider
    assert isinstance(rider, RigidPart)
    extra = target - model.info().body_iyy_cog_kgm2
    return model.replace(rider=dataclasses.replace(rider, iyy_cog_kgm2=rider.iyy_cog_kgm2 + extra))


def seed001_tables(n_realisations: int, seed: int, n_sines: int, reading: str = "origin") -> dict[str, Any]:
    """Tables 9–11 and §4.3 at 25 km/h, in the printed (paper) amplitude convention.
    ``reading="origin"``: Table 4/5 Iyy about the deck-centre origin (Steiner, our model);
    ``reading="total_as_cog"``: the paper's total Iyy used as the pitch inertia about the CoG."""
    base = preset("cano2024")
    cases = _cases()
    models = [base.replace(frame=frame_variant(c)) for c in cases.values()]
    if reading == "total_as_cog":
        models = [table5_inertia_reading(m, c) for m, c in zip(models, cases.values())]
    road = Iso8608Road(road_class=None, phi0_m3=2e-6, n_sines=n_sines, convention="paper", seed=seed)
    r = monte_carlo(
        models, road, speeds_kmh=[25.0], n_realisations=n_realisations, channels=["deck_az"], progress=False
    )
    a = r.comfort["deck_az"]["a_w_ms2"][:, 0, :]  # (cases, realisations)
    out: dict[str, Any] = {
        "n_realisations": n_realisations,
        "seed": seed,
        "n_sines": n_sines,
        "reading": reading,
        "cases": {},
    }
    ref = a[0]
    for k, name in enumerate(cases):
        s = summarise(a[k])
        # Improvement per realisation (common random numbers), then its mean and CI.
        imp = summarise(100 * (ref - a[k]) / ref)
        out["cases"][name] = {
            "a_w_ms2": [float(s["mean"]), float(s["ci95_lo"]), float(s["ci95_hi"])],
            "improvement_pct": [float(imp["mean"]), float(imp["ci95_lo"]), float(imp["ci95_hi"])],
            "single_realisation_range_pct": [
                float(np.min(100 * (ref - a[k]) / ref)),
                float(np.max(100 * (ref - a[k]) / ref)),
            ],
        }
    iso = monte_carlo(
        models[0],
        dataclasses.replace(road, convention="iso"),
        speeds_kmh=[25.0],
        n_realisations=n_realisations,
        channels=["deck_az"],
        progress=False,
    )
    s = summarise(iso.comfort["deck_az"]["a_w_ms2"][0, 0])
    out["reference_iso"] = [float(s["mean"]), float(s["ci95_lo"]), float(s["ci95_hi"])]
    out["reference_single_realisation_range"] = [float(ref.min()), float(ref.max())]
    return out


MASS_LEVELS = (-0.5, -0.25, 0.0, 0.25, 0.5, 0.75, 1.0)


def seed001_tendencies(n_realisations: int, seed: int, n_sines: int) -> dict[str, Any]:
    """§4.1's design-guide points 1–3 one by one: a_w against frame mass (Table 8's 7 levels),
    against Iyy and against CoG x (5 levels each), at 10–25 km/h, printed convention."""
    base = preset("cano2024")
    road = Iso8608Road(road_class=None, phi0_m3=2e-6, n_sines=n_sines, convention="paper", seed=seed)
    speeds = [10.0, 15.0, 20.0, 25.0]
    out: dict[str, Any] = {"speeds_kmh": speeds, "n_realisations": n_realisations}
    for factor, levels in (
        ("mass", MASS_LEVELS),
        ("iyy", (-0.5, -0.25, 0.0, 0.25, 0.5)),
        ("cogx", (-0.5, -0.25, 0.0, 0.25, 0.5)),
    ):
        models = [base.replace(frame=frame_variant({factor: lv})) for lv in levels]
        r = monte_carlo(
            models, road, speeds_kmh=speeds, n_realisations=n_realisations, channels=["deck_az"], progress=False
        )
        a = r.comfort["deck_az"]["a_w_ms2"]  # (levels, speeds, realisations)
        ref = a[levels.index(0.0)]
        out[factor] = {
            "levels_pct": [100 * lv for lv in levels],
            "a_w_mean": a.mean(axis=-1).tolist(),
            # Change against the reference level, per realisation (common random numbers).
            "change_pct": [
                [
                    [
                        float(x)
                        for x in (
                            summarise(100 * (a[i, j] - ref[j]) / ref[j])[k] for k in ("mean", "ci95_lo", "ci95_hi")
                        )
                    ]
                    for j in range(len(speeds))
                ]
                for i in range(len(levels))
            ],
        }
    return out


def seed000_speed_limits(
    classes: Sequence[str], speeds_kmh: Sequence[float], n_realisations: int, seed: int
) -> dict[str, Any]:
    """Road holding at increasing speed per ISO class; the first speed at which a wheel loses contact."""
    model = preset("seed000", pressure_bar=2.0)
    out: dict[str, Any] = {}
    for c in classes:
        road = Iso8608Road(road_class=c, n_sines=1024, seed=seed, omega_max_rad_per_m=20 * math.pi)
        r = monte_carlo(
            model,
            road,
            speeds_kmh=speeds_kmh,
            n_realisations=n_realisations,
            length_m=100.0,
            channels=["deck_az"],
            progress=False,
        )
        loss = np.maximum(
            r.holding["front"]["contact_loss_share"][0], r.holding["rear"]["contact_loss_share"][0]
        )  # (speeds, realisations)
        share_runs = (loss > 0).mean(axis=1)
        dlc = np.maximum(r.holding["front"]["dlc"][0], r.holding["rear"]["dlc"][0]).mean(axis=1)
        first = next((float(v) for v, s in zip(speeds_kmh, share_runs) if s >= 0.5), None)
        out[c] = {
            "speeds_kmh": list(map(float, speeds_kmh)),
            "share_of_runs_with_contact_loss": share_runs.tolist(),
            "max_dlc_mean": dlc.tolist(),
            "first_speed_half_of_runs_lose_contact_kmh": first,
        }
    return out


def _fmt(ci: Sequence[float], digits: int = 2) -> str:
    return f"{ci[0]:.{digits}f} [{ci[1]:.{digits}f}, {ci[2]:.{digits}f}]"


def _summary_lines(data: dict[str, Any]) -> list[str]:
    """The headline numbers, paper vs ours, in one table (details in the sections below)."""
    t = data["seed001"]
    ref = t["cases"]["reference"]["a_w_ms2"]
    iso = t["reference_iso"]
    lines = [
        "## Summary: paper, ours, ratio",
        "",
        "| quantity | paper | ours (mean [95 % CI]) | ours / paper | why they differ |",
        "|---|---|---|---|---|",
        f"| Table 9: a_w at 25 km/h, printed road convention (m/s²) | 3.26 | {_fmt(ref, 3)} | "
        f"{ref[0] / REFERENCE_A_W_25:.3f} | one realisation in the paper; single realisations span "
        f"[{t['reference_single_realisation_range'][0]:.2f}, {t['reference_single_realisation_range'][1]:.2f}] |",
        f"| Table 9: a_w at 25 km/h, ISO-consistent road (m/s²) | 3.26 | {_fmt(iso, 3)} | "
        f"{iso[0] / REFERENCE_A_W_25:.3f} | 2π more road variance than the paper printed and used |",
    ]
    t8 = data.get("seed001_table8")
    if t8:
        r25 = next(r for r in t8["reference"] if r["speed_kmh"] == 25)
        lines.append(
            f"| eq. 13 at the Table 9 point vs Table 9 (m/s²) | 3.26 | eq. 13: {r25['eq13']:.3f} | "
            f"{r25['eq13'] / REFERENCE_A_W_25:.3f} | the paper's own fit vs its own simulation |"
        )
        for r in t8["reference"]:
            m, lo, hi = r["mc"]
            lines.append(
                f"| a_w trend, reference point at {r['speed_kmh']:g} km/h, vs eq. 13 (m/s²) | {r['eq13']:.3f} (eq. "
                f"13) | {m:.3f} [{lo:.3f}, {hi:.3f}] ({t8['n_realisations']} real.) | {m / r['eq13']:.3f} | eq. 13's "
                "speed terms interpolate the paper's 4 speed means; see the Table 8 section |"
            )
        f = t8["fits"]
        lines.append(
            f"| Table 8 / eq. 13: adjusted R² of eq. 13's form | 0.984 | {f['mc']['eq13_form']['adjusted_r2']:.4f} "
            f"(refitted to our 3408 runs) | {f['mc']['eq13_form']['adjusted_r2'] / 0.984:.3f} | same form fits both; "
            "coefficients differ |"
        )
        lines.append(
            f"| Table 8: eq. 13 as printed, R² on our design | — | {t8['eq13_vs']['mc']['r2_of_eq13']:.3f} | — | "
            "low-speed level and the mass effect differ |"
        )
    mass = t["cases"]["mass"]["improvement_pct"]
    e13 = data.get("eq13_improvements_pct", {})
    lines.append(
        f"| Table 10: −50 % frame mass, improvement at 25 km/h (%) | 9.37 | {_fmt(mass)} | {mass[0] / 9.37:.3f} | "
        f"the paper's eq. 13 itself predicts {e13.get('mass', float('nan')):.2f} %; single realisations span "
        f"[{t['cases']['mass']['single_realisation_range_pct'][0]:.1f}, "
        f"{t['cases']['mass']['single_realisation_range_pct'][1]:.1f}] % |"
    )
    ob = data.get("seed000_obstacles", {})
    a19 = ob.get("A 19 km/h 2.5 bar biodynamic point")
    a17 = ob.get("A 17 km/h 2 bar biodynamic point")
    if a19 and a17:
        lines.append(
            f"| seed 000: front / rear impact at 19 km/h (s) | 0.81 / 0.96 | {a19['t_front_s']:.3f} / "
            f"{a19['t_rear_s']:.3f} (deterministic) | {a19['t_front_s'] / 0.81:.3f} / {a19['t_rear_s'] / 0.96:.3f} | "
            "obstacle placed for 0.81 s; the rear follows from the wheelbase |"
        )
        lines.append(
            f"| seed 000: front / rear impact at 17 km/h (s) | 0.90 / 1.07 | {a17['t_front_s']:.3f} / "
            f"{a17['t_rear_s']:.3f} (same position) | {a17['t_front_s'] / 0.90:.3f} / {a17['t_rear_s'] / 1.07:.3f} | "
            "none: one position gives both pairs |"
        )
        lines.append(
            "| seed 000: peak hub / deck / handlebar accelerations | figures only | see the seed 000 section | — | "
            "the text has no values |"
        )
    lines.append("")
    return lines


def _budget_lines(data: dict[str, Any]) -> list[str]:
    tim = data.get("timings_s", {})
    t8 = data.get("seed001_table8")
    lines = [
        "## Compute budget",
        "",
        "Measured before choosing the sizes (`escooter montecarlo --preset cano2024 --road "
        "iso8608:phi0=2e-6,w=2,n=2048,convention=paper",
        "--length-m 300 --speed-kmh 10 --speed-kmh 15 --speed-kmh 20 --speed-kmh 25 --realisations 100`, the shared "
        "2-core VM):",
        f"{reproduce_table8.MEASURED_RUNS_PER_S:g} runs/s over the four speeds (25 runs/s with the ISO convention, "
        "which lifts the wheels",
        "more often and leaves the linear-map path). Table 8 at R realisations is 3408 R runs (the 23 failed points",
        "need none), about 72 s per realisation at that rate; the default R = 4 keeps the whole command near 10",
        "minutes on two free cores. `--table8-realisations R` runs more (an hour is about R = 40); the sweep is kept",
        "in `--table8-dir` (default `out/reproduce/`, one directory per R, seed and design) and an interrupted or",
        "repeated reproduce reuses every finished chunk. Tables 9–11 use `--realisations` (300), the §4.1",
        "tendencies an eighth of it.",
        "",
        "| section | wall s (this run) | CPU s |",
        "|---|---|---|",
    ]
    wall = cpu = 0.0
    for k, v in tim.items():
        w, c = (v["wall_s"], v["cpu_s"]) if isinstance(v, dict) else (float(v), math.nan)
        wall += w
        cpu += c
        lines.append(f"| {k} | {w:.0f} | {c:.0f} |")
    lines.append(f"| total | {wall:.0f} | {cpu:.0f} |")
    lines += [
        "",
        f"CPU s / 2 = {cpu / 2 / 60:.1f} min is the wall time on two free cores; this run's wall time is longer when "
        "the",
        f"VM is shared (1-minute load average at the end of this run: {_load(data)}).",
    ]
    if t8:
        rate = f"{t8['runs_per_s']:.1f} runs/s" if t8.get("runs_per_s") else "all chunks reused"
        lines += ["", f"Table 8 sweep: {t8['chunks_computed']} chunks computed, {t8['chunks_reused']} reused ({rate})."]
    lines.append("")
    return lines


def _load(data: dict[str, Any]) -> str:
    v = data.get("load_average_1min_at_end")
    return "not recorded" if v is None else f"{v:.1f}"


def write_markdown(data: dict[str, Any], path: Path) -> None:
    t = data["seed001"]
    lines = [
        "# Reproduction of the two papers",
        "",
        "Generated by `escooter reproduce --out docs` (do not edit by hand). Monte-Carlo figures are means",
        f"over {t['n_realisations']} realisations (seed {t['seed']}, N = {t['n_sines']} sines, 300 m) with 95 % "
        "confidence",
        "intervals unless a section says otherwise; the papers show single simulations. Nothing is tuned to",
        "match: every parameter is the papers' (or a documented choice in docs/model.md), and where our",
        "numbers differ the sections say why.",
        "",
    ]
    lines += _summary_lines(data)
    lines += [
        "## Seed 001 Table 9: reference scooter at 25 km/h",
        "",
        "| quantity | paper | ours (mean [95 % CI]) | ratio |",
        "|---|---|---|---|",
    ]
    ref = t["cases"]["reference"]["a_w_ms2"]
    lines.append(
        f"| a_w, printed convention A = sqrt(Φ ΔΩ / π) | {REFERENCE_A_W_25} | {_fmt(ref, 3)} | "
        f"{ref[0] / REFERENCE_A_W_25:.3f} |"
    )
    iso = t["reference_iso"]
    lines.append(
        f"| a_w, ISO-consistent A = sqrt(2 Φ ΔΩ) | {REFERENCE_A_W_25} | {_fmt(iso, 3)} | "
        f"{iso[0] / REFERENCE_A_W_25:.3f} |"
    )
    lo, hi = t["reference_single_realisation_range"]
    lines += [
        "",
        f"A single realisation (what the paper ran) lands anywhere in [{lo:.2f}, {hi:.2f}] m/s² (printed convention).",
        "The paper's 3.26 m/s² is supported by the convention it prints, not by the ISO-consistent one (2π more",
        "road variance). The remaining 8 % can come from the road realisation, the unknown N and the rider/tire",
        "details Simscape used (seed 001 gives no tire model beyond k and c).",
        "",
        "## Seed 001 Tables 10–11 and §4.3: comfort improvement at 25 km/h",
        "",
        "Improvement = (a_ref − a_case) / a_ref, per realisation (common random numbers), then averaged.",
        "",
        "Column A is our model (Iyy about the deck-centre origin, Steiner); column B is the reading in which",
        "the paper's total Iyy (Table 5 / Table 8 'Total', 50.964 kg·m² for the reference) is the pitch inertia",
        "about the CoG, as a Simscape body would take it if the origin values were entered unconverted.",
        "`eq. 13 %` is what the paper's own regression (eq. 13, its 3500 runs) predicts for the case.",
        "",
        "| case | paper % | eq. 13 % | A: ours % (mean [95 % CI]) | A / paper | A: single-realisation range % | B: "
        "ours % (mean [95 % CI]) |",
        "|---|---|---|---|---|---|---|",
    ]
    tb = data["seed001_total_as_cog"]
    e13 = data.get("eq13_improvements_pct", {})
    paper = {" + ".join(k): v for k, v in {**TABLE10, **TABLE11}.items()} | SECTION43
    for name, v in t["cases"].items():
        if name == "reference":
            continue
        r0, r1 = v["single_realisation_range_pct"]
        pv = paper.get(name, float("nan"))
        lines.append(
            f"| {name} | {pv:.2f} | {e13.get(name, float('nan')):.2f} | {_fmt(v['improvement_pct'])} | "
            f"{v['improvement_pct'][0] / pv:.2f} | [{r0:.1f}, {r1:.1f}] | "
            f"{_fmt(tb['cases'][name]['improvement_pct'])} |"
        )
    refb = tb["cases"]["reference"]["a_w_ms2"]
    mass = t["cases"]["mass"]
    m0, m1 = mass["single_realisation_range_pct"]
    lines += [
        "",
        f"Reading B's reference a_w at 25 km/h (printed convention): {_fmt(refb, 3)} m/s² (paper 3.26).",
        "",
        "**What this says.** The paper's improvements come from one simulation per case. Halving the frame mass",
        f"moves a_w by {_fmt(mass['improvement_pct'])} % on average over the realisations, while a single",
        f"realisation's improvement lands anywhere in [{m0:.1f}, {m1:.1f}] %: the paper's 9.37 % is "
        + (
            "inside that single-realisation range, so it is consistent with road noise,"
            if m0 <= 9.37 <= m1
            else "outside even that single-realisation range,"
        ),
        "and neither reading of the inertia reproduces it as a mean effect. With 4 % of the total mass, the frame "
        "mass hardly moves the body's",
        "bounce and pitch frequencies (7.3 and 8.8 Hz), which is what the deck a_w follows. The sign of the",
        "small Iyy and CoG x effects agrees with the paper (comfort improves slightly).",
        "The paper is inconsistent with itself here: its eq. 13, fitted to all 3500 of its runs, predicts",
        f"{e13.get('mass', float('nan')):.2f} % for −50 % mass and at most "
        f"{max(e13.values()) if e13 else float('nan'):.2f} % for any case of Tables 10–11,",
        "against the 7–9.5 % its single simulations gave.",
    ]
    td = data["seed001_tendencies"]
    lines += [
        "",
        "## Seed 001 §4.1: the design-guide tendencies, one by one",
        "",
        f"Change of deck a_w against the reference level, mean [95 % CI] over {td['n_realisations']} realisations",
        "(printed convention, common random numbers); negative = more comfortable.",
        "",
        "| factor | level % | " + " | ".join(f"{v:g} km/h" for v in td["speeds_kmh"]) + " |",
        "|---|---|" + "---|" * len(td["speeds_kmh"]),
    ]
    for factor in ("mass", "iyy", "cogx"):
        for lv, row in zip(td[factor]["levels_pct"], td[factor]["change_pct"]):
            if lv == 0:
                continue
            lines.append(f"| {factor} | {lv:+.0f} | " + " | ".join(_fmt(c) for c in row) + " |")
    lines += [
        "",
        "Point 1 (a maximum of a_w near 8.4 kg, minimum at 3.48 kg), point 2 (higher Iyy, lower a_w) and point 3",
        "(higher CoG x, slightly lower a_w at 25 km/h) can be read off the rows above: a tendency holds where",
        "its confidence interval excludes zero with the paper's sign. The Table 8 section below gives the same",
        "factors averaged over the other three (main effects), ours and eq. 13's.",
    ]
    lines += [
        "",
        "Readings: −50 % mass, +50 % Iyy, −50 % CoG z, +50 % CoG x of the frame (Table 8's levels); Iyy is varied",
        "about the deck-centre origin as Tables 4, 5 and 8 list it, CoG x from Table 4's 0.077 m (eq. 3); Table 11's",
        "garbled third row (printed like the first) is read as mass + Iyy + CoG z.",
        "",
    ]
    if "seed001_table8" in data:
        lines += reproduce_table8.markdown(data["seed001_table8"])
    if "seed000_obstacles" in data and "seed000_road_holding" in data:
        lines += reproduce_seed000.markdown(data["seed000_obstacles"], data["seed000_road_holding"])
    lines += [
        "## Seed 000: the speed limitation on bad roads",
        "",
        "seed000 preset (biodynamic 71 kg rider, 2.0 bar), 100 m, ΩN = 20π rad/m; a run counts as losing",
        "contact when either wheel has F = 0 at any step.",
        "",
        "| ISO class | paper | first speed with contact loss in ≥ 50 % of runs (km/h) |",
        "|---|---|---|",
    ]
    for c, v in data["seed000_speed_limits"].items():
        lines.append(f"| {c} | not reported | {v['first_speed_half_of_runs_lose_contact_kmh']} |")
    lines += ["", "![speed limits](img/reproduction_speed_limits.png)", ""]
    lines += _budget_lines(data)
    path.write_text("\n".join(lines))


def plot_speed_limits(data: dict[str, Any], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6, 3.5))
    for c, v in data.items():
        ax.plot(v["speeds_kmh"], v["share_of_runs_with_contact_loss"], marker="o", label=f"class {c}")
    ax.set_xlabel("speed [km/h]")
    ax.set_ylabel("share of runs losing contact")
    ax.set_title("seed000 preset on ISO 8608 roads")
    ax.legend()
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=110)


SECTIONS = ("tables", "tendencies", "table8", "obstacles", "road_holding", "speed_limits")
#: ``--only markdown``: recompute nothing, rewrite reproduction.md from reproduction.json.
PSEUDO_SECTIONS = ("markdown",)


def run_reproduction(
    *,
    realisations: int = 300,
    seed: int = 1,
    n_sines: int = 2048,
    table8_realisations: int = 4,
    table8_dir: str | Path = Path("out") / "reproduce",
    only: str | None = None,
    out: str | Path = ".",
) -> Path:
    """Recompute the reproduction and write ``reproduction.md``, its JSON, CSV and figures into ``out``.

    ``only``: comma-separated sections to recompute (the others are read from the
    existing ``out/reproduction.json``); ``"markdown"`` recomputes nothing.
    Returns the path of ``reproduction.md``.
    """
    check.integer("realisations", realisations, minimum=1)
    check.integer("table8_realisations", table8_realisations, minimum=1)
    require("matplotlib", "the reproduction's figures")
    require("pyarrow", "the reproduction's Table 8 sweep")
    check.integer("n_sines", n_sines, minimum=1)
    out = Path(out)
    (out / "img").mkdir(parents=True, exist_ok=True)
    wanted = set(SECTIONS)
    data: dict[str, Any] = {}
    if only:
        wanted = {x.strip() for x in only.split(",") if x.strip()}
        bad = wanted - set(SECTIONS) - set(PSEUDO_SECTIONS)
        if bad:
            known = (*SECTIONS, *PSEUDO_SECTIONS)
            raise ParameterError(
                f"invalid parameter `only`: unknown section(s) {sorted(bad)} (known: {', '.join(known)})",
                "only",
                only,
                " | ".join(known),
            )
        old = out / "reproduction.json"
        if not old.exists():
            raise ParameterError(
                f"`only` needs an existing {old} for the sections it does not recompute (run everything once first)",
                "only",
                only,
                "a full run first",
            )
        data = json.loads(old.read_text())
    timings: dict[str, Any] = dict(data.get("timings_s", {}))

    def timed(name: str, f: Any, *a: Any, **k: Any) -> Any:
        t0, c0 = time.perf_counter(), time.process_time()
        log.info("%s ...", name)
        r = f(*a, **k)
        timings[name] = {"wall_s": time.perf_counter() - t0, "cpu_s": time.process_time() - c0}
        log.info("  %s: %.0f s wall, %.0f s CPU", name, timings[name]["wall_s"], timings[name]["cpu_s"])
        return r

    if "tables" in wanted:
        data["seed001"] = timed("Tables 9-11, reading A", seed001_tables, realisations, seed, n_sines)
        data["seed001_total_as_cog"] = timed(
            "Tables 9-11, reading B", seed001_tables, realisations, seed, n_sines, reading="total_as_cog"
        )
    if "tables" in wanted or "eq13_improvements_pct" not in data:
        data["eq13_improvements_pct"] = eq13_improvements_pct()
    if "tendencies" in wanted:
        data["seed001_tendencies"] = timed(
            "§4.1 tendencies", seed001_tendencies, max(20, realisations // 8), seed, n_sines
        )
    if "table8" in wanted:
        t8 = timed(
            "Table 8 sweep + fits",
            reproduce_table8.run_table8,
            table8_realisations,
            seed,
            n_sines,
            sweep_dir=table8_dir,
        )
        reproduce_table8.write_rows_csv(t8, out / "reproduction_table8.csv")
        reproduce_table8.plot_table8(t8, out / "img" / "reproduction_table8.png")
        data["seed001_table8"] = {k: v for k, v in t8.items() if k != "rows"}
    if "obstacles" in wanted:
        data["seed000_obstacles"] = timed("seed 000 obstacle passes", reproduce_seed000.obstacle_passes)
        cases = [c for c in reproduce_seed000.PAPER_PASSES if c != ("A", 19.0, 2.5)]
        reproduce_seed000.plot_traces(
            reproduce_seed000.traces(cases), cases, out / "img" / "reproduction_seed000_passes.png"
        )
    if "road_holding" in wanted:
        data["seed000_road_holding"] = timed("seed 000 road holding", reproduce_seed000.road_holding, seed=seed)
        reproduce_seed000.plot_road_holding(
            data["seed000_road_holding"], out / "img" / "reproduction_seed000_road_holding.png"
        )
    if "speed_limits" in wanted:
        data["seed000_speed_limits"] = timed(
            "seed 000 speed limits", seed000_speed_limits, "ABCDE", [5.0, 10.0, 15.0, 20.0, 25.0, 30.0], 20, seed
        )
        plot_speed_limits(data["seed000_speed_limits"], out / "img" / "reproduction_speed_limits.png")
    data["timings_s"] = timings
    if wanted - set(PSEUDO_SECTIONS):
        data["load_average_1min_at_end"] = os.getloadavg()[0] if hasattr(os, "getloadavg") else None
    (out / "reproduction.json").write_text(json.dumps(data, indent=1))
    write_markdown(data, out / "reproduction.md")
    return out / "reproduction.md"
