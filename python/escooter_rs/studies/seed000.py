"""Seed 000 reproduced: passes over the lumped obstacles A, B, C at 17 and 19 km/h with
2.0 and 2.5 bar tires, point contact and tire enveloping, biodynamic and rigid rider side by
side; road holding on rough ISO 8608 roads at increasing speed.

Part of ``escooter reproduce``. Seed 000's text gives the impact times (front
wheel at about 0.81 s, rear at about 0.96 s at 19 km/h; 0.90 / 1.07 s at 17 km/h) but no
acceleration values: those are in its Figures 11–13, which the text conversion lacks. The
peaks below are therefore ours only, with the paper column saying so.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from functools import cache
from pathlib import Path
from typing import Any

import numpy as np

from .. import _validate as check
from ..model import ScooterModel, preset
from ..road.enveloping import envelope
from ..road.iso8608 import Iso8608Road
from ..road.obstacles import OBSTACLE_DEFAULT_X_M, SEED000_BLOCKS, obstacle
from ..road.profile import Profile
from ..simulation import SENSOR_CHANNELS, simulate
from ..sweep.engine import monte_carlo
from ..sweep.stats import summarise

#: Every pass: obstacle × speed (km/h) × pressure (bar).
PASSES = tuple((name, kmh, bar) for name in "ABC" for kmh in (17.0, 19.0) for bar in (2.0, 2.5))
#: The passes seed 000 shows, and where (its Table 4 tuning is on A at about 19 km/h and 2.5 bar;
#: the text says A, the caption of its Figure 11 says B).
PAPER_PASSES = {
    ("A", 19.0, 2.5): "§3.2 tuning (text: obstacle A)",
    ("B", 19.0, 2.5): "Figure 11 (caption: obstacle B)",
    ("A", 17.0, 2.0): "Figure 12",
    ("C", 19.0, 2.5): "Figure 13",
}
#: Seed 000's impact times (s): front, rear.
PAPER_IMPACT_S = {19.0: (0.81, 0.96), 17.0: (0.90, 1.07)}
DURATION_S = 1.6
DT_S = 1e-4
OUTPUT_DT_S = 1e-4  # every step: a point contact crosses a 0.5 mm chamfer in about one step


def wheel_load_n(model: ScooterModel) -> float:
    """The load the enveloping filter is computed for: the mean of the two static wheel loads
    (they differ by 7 %; the enveloped heights by at most 0.22 mm, docs/reproduction.md)."""
    return float(np.mean(model.info().static_load_n))


@cache
def enveloped_obstacle(name: str, pressure_bar: float, load_n: float, at_x_m: float = OBSTACLE_DEFAULT_X_M) -> Profile:
    """The obstacle as the point-contact tire sees it after seed 000's quasi-static enveloping
    (docs/roads.md): a profile, fine (0.25 mm) around the block, flat elsewhere, over the
    whole run (−2 … 15 m: the rear contact starts one wheelbase behind x = 0)."""
    h, length = SEED000_BLOCKS[name]
    fine = np.arange(at_x_m - 0.15, at_x_m + length + 0.15, 0.00025)
    hf = envelope(obstacle(name, at_x_m), fine, load_n=load_n, pressure_bar=pressure_bar).h_m
    left = np.arange(-2.0, fine[0] - 0.005, 0.01)
    right = np.arange(fine[-1] + 0.01, 15.0, 0.01)
    x = np.concatenate([left, fine, right])
    y = np.concatenate([np.zeros_like(left), hf, np.zeros_like(right)])
    return Profile(x, y, source=f"enveloped obstacle {name}, {pressure_bar} bar, {load_n:.0f} N")


def _impact_time(t: np.ndarray, h: np.ndarray, threshold_m: float = 1e-5) -> float:
    above = h > threshold_m
    return float(t[np.argmax(above)]) if above.any() else math.nan


def _pass_model(pressure_bar: float, rider_mass_kg: float, rider: str) -> Any:
    """Seed 000's scooter at ``pressure_bar`` with its biodynamic rider (``rider`` "biodynamic") or a rigid one."""
    return preset(
        "seed000",
        pressure_bar=pressure_bar,
        rider_mass_kg=rider_mass_kg,
        rider=None if rider == "biodynamic" else "rigid",
    )


def obstacle_passes(passes: Sequence[tuple[str, float, float]] = PASSES, rider_mass_kg: float = 71.0) -> dict[str, Any]:
    """Every pass with the biodynamic and the rigid rider, over the sharp block (point contact)
    and its envelope: impact times and peak |a| per sensor channel (m/s²)."""
    out: dict[str, Any] = {}
    for name, kmh, bar in passes:
        for rider in ("biodynamic", "rigid"):
            model = _pass_model(bar, rider_mass_kg, rider)
            load = wheel_load_n(preset("seed000", pressure_bar=bar, rider_mass_kg=rider_mass_kg))
            for road_kind in ("point", "enveloped"):
                road = obstacle(name) if road_kind == "point" else enveloped_obstacle(name, bar, round(load, 3))
                run = simulate(model, road, speed_kmh=kmh, duration_s=DURATION_S, dt_s=DT_S, output_dt_s=OUTPUT_DT_S)
                t = run.t_s
                out[f"{name} {kmh:g} km/h {bar:g} bar {rider} {road_kind}"] = {
                    "obstacle": name,
                    "speed_kmh": kmh,
                    "pressure_bar": bar,
                    "rider": rider,
                    "road": road_kind,
                    "envelope_load_n": load,
                    "t_front_s": _impact_time(t, run["front_road_h_m"]),
                    "t_rear_s": _impact_time(t, run["rear_road_h_m"]),
                    "peak_ms2": {c: float(np.abs(run[c]).max()) for c in SENSOR_CHANNELS},
                    "front_contact_loss_share": run.road_holding["front"].contact_loss_share,
                    "rear_contact_loss_share": run.road_holding["rear"].contact_loss_share,
                }
    return out


def traces(cases: Sequence[tuple[str, float, float]], rider_mass_kg: float = 71.0) -> dict[str, Any]:
    """Time histories of the four sensor channels for the paper's passes (enveloped input)."""
    out: dict[str, Any] = {}
    for name, kmh, bar in cases:
        load = wheel_load_n(preset("seed000", pressure_bar=bar, rider_mass_kg=rider_mass_kg))
        for rider in ("biodynamic", "rigid"):
            model = _pass_model(bar, rider_mass_kg, rider)
            run = simulate(
                model,
                enveloped_obstacle(name, bar, round(load, 3)),
                speed_kmh=kmh,
                duration_s=DURATION_S,
                dt_s=DT_S,
                output_dt_s=OUTPUT_DT_S,
            )
            out[f"{name} {kmh:g} {bar:g} {rider}"] = {"t_s": run.t_s, **{c: run[c] for c in SENSOR_CHANNELS}}
    return out


def road_holding(
    classes: Sequence[str] = ("C", "D"),
    speeds_kmh: Sequence[float] = (5.0, 10.0, 15.0, 20.0, 25.0, 30.0),
    n_realisations: int = 20,
    seed: int = 1,
) -> dict[str, Any]:
    """Dynamic load coefficient and contact loss per wheel at increasing speed on rough roads,
    for the biodynamic rider at 2.0 and 2.5 bar and the rigid rider at 2.0 bar (mean [95 % CI])."""
    riders = {
        "biodynamic 2.0 bar": preset("seed000", pressure_bar=2.0),
        "biodynamic 2.5 bar": preset("seed000", pressure_bar=2.5),
        "rigid 2.0 bar": preset("seed000", pressure_bar=2.0, rider="rigid"),
    }
    out: dict[str, Any] = {
        "speeds_kmh": list(map(float, speeds_kmh)),
        "n_realisations": n_realisations,
        "seed": seed,
        "length_m": 100.0,
        "classes": {},
    }
    for c in classes:
        road = Iso8608Road(road_class=c, n_sines=1024, seed=seed, omega_max_rad_per_m=20 * math.pi)
        r = monte_carlo(
            list(riders.values()),
            road,
            speeds_kmh=speeds_kmh,
            n_realisations=n_realisations,
            length_m=100.0,
            channels=["deck_az"],
            progress=False,
        )
        per: dict[str, Any] = {}
        for p, label in enumerate(riders):
            entry: dict[str, Any] = {}
            for w in ("front", "rear"):
                dlc = summarise(r.holding[w]["dlc"][p], axis=-1)
                loss = summarise(100 * r.holding[w]["contact_loss_share"][p], axis=-1)
                entry[w] = {
                    "dlc": [[float(dlc[k][j]) for k in ("mean", "ci95_lo", "ci95_hi")] for j in range(len(speeds_kmh))],
                    "contact_loss_pct": [
                        [float(loss[k][j]) for k in ("mean", "ci95_lo", "ci95_hi")] for j in range(len(speeds_kmh))
                    ],
                    "share_of_runs_losing_contact": (r.holding[w]["contact_loss_share"][p] > 0).mean(axis=-1).tolist(),
                }
            a = summarise(r.comfort["deck_az"]["a_w_ms2"][p], axis=-1)
            entry["deck_a_w_ms2"] = [
                [float(a[k][j]) for k in ("mean", "ci95_lo", "ci95_hi")] for j in range(len(speeds_kmh))
            ]
            per[label] = entry
        out["classes"][c] = per
    return out


def plot_traces(tr: dict[str, Any], cases: Sequence[tuple[str, float, float]], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(len(cases), 4, figsize=(15, 3.0 * len(cases)), sharex=True)
    axes = np.atleast_2d(axes)
    for i, (name, kmh, bar) in enumerate(cases):
        for j, c in enumerate(SENSOR_CHANNELS):
            ax = axes[i, j]
            for rider, style in (("biodynamic", "-"), ("rigid", "--")):
                d = tr[f"{name} {kmh:g} {bar:g} {rider}"]
                ax.plot(d["t_s"], d[c], style, lw=0.8, label=f"{rider} rider")
            for t in PAPER_IMPACT_S[kmh]:
                ax.axvline(t, color="k", lw=0.6, alpha=0.5)
            ax.set_xlim(0.6, 1.5)
            ax.set_title(f"{name}, {kmh:g} km/h, {bar:g} bar: {c}", fontsize=9)
            ax.grid(alpha=0.3)
            if j == 0:
                ax.set_ylabel("m/s²")
            if i == len(cases) - 1:
                ax.set_xlabel("t [s]")
    axes[0, 0].legend(fontsize=8)
    fig.suptitle(
        "seed000 preset (71 kg rider) over the enveloped obstacles; vertical lines: seed 000's impact times",
        fontsize=10,
    )
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def plot_road_holding(rh: dict[str, Any], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    classes = list(rh["classes"])
    fig, axes = plt.subplots(1, 2 * len(classes), figsize=(5 * len(classes) * 2, 3.6))
    v = rh["speeds_kmh"]
    for i, c in enumerate(classes):
        for label, e in rh["classes"][c].items():
            for w, style in (("front", "-o"), ("rear", "--s")):
                d = np.asarray(e[w]["dlc"])
                axes[2 * i].errorbar(
                    v,
                    d[:, 0],
                    yerr=[d[:, 0] - d[:, 1], d[:, 2] - d[:, 0]],
                    fmt=style,
                    ms=3,
                    capsize=2,
                    label=f"{label}, {w}",
                )
                cl = np.asarray(e[w]["contact_loss_pct"])
                axes[2 * i + 1].errorbar(
                    v,
                    cl[:, 0],
                    yerr=[cl[:, 0] - cl[:, 1], cl[:, 2] - cl[:, 0]],
                    fmt=style,
                    ms=3,
                    capsize=2,
                    label=f"{label}, {w}",
                )
        axes[2 * i].set_title(f"class {c}: dynamic load coefficient σ(F)/F_static", fontsize=9)
        axes[2 * i + 1].set_title(f"class {c}: time without contact [%]", fontsize=9)
        for ax in axes[2 * i : 2 * i + 2]:
            ax.set_xlabel("speed [km/h]")
            ax.grid(alpha=0.3)
    axes[0].legend(fontsize=6)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def markdown(passes: dict[str, Any], rh: dict[str, Any]) -> list[str]:
    lead = []
    for name, kmh, bar in PAPER_PASSES:
        p = passes[f"{name} {kmh:g} km/h {bar:g} bar biodynamic point"]
        e = passes[f"{name} {kmh:g} km/h {bar:g} bar biodynamic enveloped"]
        dt = p["t_front_s"] - e["t_front_s"]
        lead.append(f"{name} at {kmh:g} km/h {1000 * dt * check.kmh_to_mps(kmh):.0f} mm ({1000 * dt:.1f} ms)")
    leads = ", ".join(lead)
    lines = [
        "## Seed 000: obstacle passes, point contact and tire enveloping",
        "",
        "seed000 preset: 71 kg rider (seed 000 does not give its rider's mass), frame and wheels of seed 001,",
        "quadratic tires of seed 000 Table 2 at the pass's pressure. `point`: the point-contact tire over the",
        "sharp block (Table 1, 0.5 mm chamfers); `enveloped`: over the block after the quasi-static enveloping",
        "filter of docs/roads.md (tire radius 0.1 m, the pressure's quadratic law, load = mean static wheel",
        "load, 408 N; the front and rear loads, 424 and 393 N, give envelopes within 0.22 mm of each other).",
        "The obstacle starts at x = 4.275 m for every pass. RK4 at 0.1 ms, peaks over every step.",
        "",
        "### Impact times",
        "",
        "| pass | paper front / rear s | ours, point contact: front / rear s | ours, enveloped: first contact front "
        "/ rear s | ratio front (point) |",
        "|---|---|---|---|---|",
    ]
    seen = set()
    for (name, kmh, bar), where in PAPER_PASSES.items():
        p = passes[f"{name} {kmh:g} km/h {bar:g} bar biodynamic point"]
        e = passes[f"{name} {kmh:g} km/h {bar:g} bar biodynamic enveloped"]
        pf, pr = PAPER_IMPACT_S[kmh]
        lines.append(
            f"| {name} {kmh:g} km/h {bar:g} bar ({where}) | {pf:.2f} / {pr:.2f} | {p['t_front_s']:.3f} / "
            f"{p['t_rear_s']:.3f} | {e['t_front_s']:.3f} / {e['t_rear_s']:.3f} | {p['t_front_s'] / pf:.3f} |"
        )
        seen.add((name, kmh, bar))
    lines += [
        "",
        "One obstacle position (4.275 m from the front contact at t = 0) reproduces both of seed 000's time pairs:",
        "4.275 m / (19 km/h) = 0.810 s and 4.275 m / (17 km/h) = 0.905 s, the rear one wheelbase (0.79 m) later",
        "(0.150 and 0.167 s; seed 000: 0.15 and 0.17 s). With enveloping the tire meets the block earlier, when",
        "the block's top corner touches the undeformed tire outline, sqrt(2 R (δ0 + h) − (δ0 + h)²) ahead of the",
        f"contact point: {leads} before the edge reaches it.",
        "",
        "### Peak vertical accelerations, |a| max over the pass (m/s²)",
        "",
        "Seed 000 shows these passes only as figures (11–13), not as numbers: the text gives no peak values, so",
        "the paper column is empty by necessity, not by choice. bio / rigid: the ratio of the two riders' peaks.",
        "",
        "| pass | input | paper | rider | front hub | rear hub | deck | handlebar | front contact lost % |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for name, kmh, bar in PASSES:
        for road_kind in ("point", "enveloped"):
            b = passes[f"{name} {kmh:g} km/h {bar:g} bar biodynamic {road_kind}"]
            r = passes[f"{name} {kmh:g} km/h {bar:g} bar rigid {road_kind}"]
            paper = "figure only" if (name, kmh, bar) in PAPER_PASSES else "not in the paper"
            for label, v in (("biodynamic", b), ("rigid", r)):
                pk = v["peak_ms2"]
                lines.append(
                    f"| {name} {kmh:g} km/h {bar:g} bar | {road_kind} | {paper} | {label} | {pk['front_hub_az']:.0f} "
                    f"| {pk['rear_hub_az']:.0f} | {pk['deck_az']:.0f} | {pk['handlebar_az']:.0f} | "
                    f"{100 * v['front_contact_loss_share']:.1f} |"
                )
            ratio = {c: b["peak_ms2"][c] / r["peak_ms2"][c] for c in SENSOR_CHANNELS}
            lines.append(
                f"| {name} {kmh:g} km/h {bar:g} bar | {road_kind} | | bio / rigid | {ratio['front_hub_az']:.2f} | "
                f"{ratio['rear_hub_az']:.2f} | {ratio['deck_az']:.2f} | {ratio['handlebar_az']:.2f} | |"
            )
    env_a = passes["A 19 km/h 2.5 bar biodynamic enveloped"]["peak_ms2"]["front_hub_az"]
    pt_a = passes["A 19 km/h 2.5 bar biodynamic point"]["peak_ms2"]["front_hub_az"]
    lines += [
        "",
        "**What this says.** Enveloping is what makes the passes physical: over A at 19 km/h and 2.5 bar the",
        f"front-hub peak drops from {pt_a:.0f} to {env_a:.0f} m/s² (the sharp 0.5 mm chamfer is a 20:1 ramp for a "
        "point contact,",
        "crossed in about one RK4 step, so point-contact peaks depend on the step and are not physical figures).",
        "B and C are shorter than the footprint, so the enveloped tire rises only 3.0–3.5 mm (B) and 2.4–2.7 mm (C)",
        "instead of 10 and 4 mm, and lower pressure (larger footprint) lowers it further. The biodynamic rider",
        "couples only through the ankle and hand-arm elements, so the frame (11.6 kg with its wheels) meets the",
        "obstacle almost alone: its peaks are several times the rigid rider's, whose 71 kg are bolted to the deck.",
        "That ratio, not the absolute level, is what seed 000's figures argue for its rider model.",
        "",
        "![obstacle passes](img/reproduction_seed000_passes.png)",
        "",
        "## Seed 000: road holding on rough roads at increasing speed",
        "",
        f"ISO 8608 classes {', '.join(rh['classes'])} (geometric-mean Gd(n0)), 1024 sines, ΩN = 20π rad/m, "
        f"{rh['length_m']:.0f} m,",
        f"{rh['n_realisations']} realisations (seed {rh['seed']}), point contact (the Monte-Carlo engine has no "
        "enveloping,",
        "so waves shorter than the footprint reach the tire unfiltered and contact loss is an upper estimate).",
        "Seed 000 promises this analysis but reports no numbers; mean [95 % CI] per wheel.",
        "",
        "The rigid rider is far worse for road holding at every speed: bolted to the deck, scooter and rider",
        "bounce and pitch on the tires at 5.9 and 7.1 Hz with 2–3 % damping (modes the road's 20π rad/m band",
        "reaches from 2 km/h on), while the biodynamic rider's own dampers (c_A, c_B) isolate the 11.6 kg frame,",
        "whose modes are 9.6–36 Hz with 13–25 % damping. The rider model, not the tires, decides how early a",
        "wheel leaves the ground.",
        "",
    ]
    for c, per in rh["classes"].items():
        lines += [
            f"**Class {c}**",
            "",
            "| speed km/h | rider, tires | DLC front | DLC rear | contact lost front % | contact lost rear % | runs "
            "losing contact (front/rear) | deck a_w m/s² |",
            "|---|---|---|---|---|---|---|---|",
        ]
        for j, v in enumerate(rh["speeds_kmh"]):
            for label, e in per.items():
                f, r = e["front"], e["rear"]
                lines.append(
                    f"| {v:g} | {label} | {_ci(f['dlc'][j], 3)} | {_ci(r['dlc'][j], 3)} | "
                    f"{_ci(f['contact_loss_pct'][j], 2)} | {_ci(r['contact_loss_pct'][j], 2)} | "
                    f"{100 * f['share_of_runs_losing_contact'][j]:.0f} % / "
                    f"{100 * r['share_of_runs_losing_contact'][j]:.0f} % | {_ci(e['deck_a_w_ms2'][j], 2)} |"
                )
        lines.append("")
    lines += ["![road holding](img/reproduction_seed000_road_holding.png)", ""]
    return lines


def _ci(v: Sequence[float], d: int) -> str:
    return f"{v[0]:.{d}f} [{v[1]:.{d}f}, {v[2]:.{d}f}]"
