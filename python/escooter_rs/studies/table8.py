"""Seed 001 Table 8 and eq. 13, reproduced: the full 3500-run design (875 frame mass-geometry
points × 4 speeds) with R road realisations per point (common random numbers), a response
surface fitted to it, and eq. 13's predictions on the same points.

Part of ``escooter reproduce``; the sweep is persisted as parquet chunks under
``--table8-dir`` (default ``out/reproduce/``) and resumed from there, so an interrupted
reproduce continues where it stopped. The directory name carries R, the seed and the design's
fingerprint: another R or seed is another sweep, never a mix.

Three estimates per point and speed:

* ``mc``: the Monte-Carlo mean of deck a_w over R realisations (unilateral contact, the
  simulated model), with its 95 % confidence interval;
* ``spectral``: the expected a_w of the same model linearised with bilateral contact
  (``monte_carlo(method="spectral")``, exact in expectation, no noise) — the noise-free
  surface the Monte-Carlo means scatter around, and a check that the noise does not drive the fit;
* ``spectral_b``: the same for reading B of the inertia (Table 8's "Total" Iyy taken as the
  pitch inertia about the CoG; see docs/reproduction.md), which every Table 8 point admits.
"""

from __future__ import annotations

import dataclasses
import math
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from .. import _validate as check
from ..errors import ParameterError
from ..iso2631 import comfort
from ..model import RigidPart, ScooterModel
from ..road.iso8608 import run_grids
from ..simulation import simulate
from ..sweep.design import TABLE4_REFERENCE, TABLE8_PERCENT, Design, seed001_road, table8_design
from ..sweep.regression import (
    EQ13_COEFFICIENTS,
    EQ13_TERM_NAMES,
    eq13_seed001,
    fit_eq13_form,
    fit_response_surface,
    r2_of_prediction,
)
from ..sweep.run import design_sweep
from ..sweep.spectral import spectral_a_w

FACTORS = ("frame_mass_kg", "frame_cog_z_m", "frame_cog_x_m", "frame_iyy_origin_kgm2")
#: The rigid driver's pitch inertia about the deck-centre origin, seed 001 eq. 5: 13 + 71 · 0.7181².
DRIVER_IYY_ORIGIN_KGM2 = 13.0 + 71.0 * 0.7181**2
DRIVER_MASS_KG = 71.0
DRIVER_COG_Z_M = 0.7181
#: Seed 001 §3.1: eq. 13's adjusted R² on the paper's 3500 runs.
PAPER_ADJUSTED_R2 = 0.984
#: Measured on the shared 2-core VM (docs/reproduction.md, "Compute budget"): Table 8 runs per second
#: (cano2024, printed road convention, 300 m, 2048 sines, mean over the four speeds).
MEASURED_RUNS_PER_S = 47.6


def table8_study(n_realisations: int, seed: int = 1, n_sines: int = 2048) -> Design:
    """Table 8's design (docs/sweeps.md readings) on seed 001's road in the printed amplitude
    convention (the one Table 9's 3.26 m/s² supports), R realisations per point and speed."""
    if isinstance(n_realisations, bool) or not isinstance(n_realisations, int) or n_realisations < 1:
        raise ParameterError(
            f"invalid parameter `table8_realisations` = {n_realisations!r}: must be an integer >= 1",
            "table8_realisations",
            repr(n_realisations),
            ">= 1",
        )
    return table8_design(
        n_realisations=n_realisations, seed=seed, road=seed001_road(convention="paper", n_sines=n_sines)
    )


def sweep_path(design: Design, sweep_dir: str | Path) -> Path:
    """The chunk directory of this design under ``sweep_dir`` (R, seed and fingerprint in the name)."""
    return Path(sweep_dir) / f"table8-R{design.n_realisations}-seed{design.seed}-{design.fingerprint()[:12]}.parquet"


def eq13_variables(
    frame_mass_kg: Any, frame_cog_z_m: Any, frame_cog_x_m: Any, frame_iyy_origin_kgm2: Any
) -> dict[str, np.ndarray]:
    """Eq. 13's variables of a frame (seed 001 eqs. 2, 3, 5): frame mass, and the frame + driver
    solid's CoG z, CoG x and pitch inertia about the origin (Table 8's "Total" row)."""
    m = np.asarray(frame_mass_kg, dtype=float)
    z = np.asarray(frame_cog_z_m, dtype=float)
    x = np.asarray(frame_cog_x_m, dtype=float)
    i_o = np.asarray(frame_iyy_origin_kgm2, dtype=float)
    total = m + DRIVER_MASS_KG
    return {
        "frame_mass_kg": m,
        "iyy_kgm2": i_o + DRIVER_IYY_ORIGIN_KGM2,
        "cog_z_m": (DRIVER_COG_Z_M * DRIVER_MASS_KG + z * m) / total,
        "cog_x_m": (0.0 * DRIVER_MASS_KG + x * m) / total,
    }


def eq13_of_frame(
    speed_kmh: Any, frame_mass_kg: Any, frame_cog_z_m: Any, frame_cog_x_m: Any, frame_iyy_origin_kgm2: Any
) -> Any:
    """Eq. 13 at a frame design point and speed."""
    v = eq13_variables(frame_mass_kg, frame_cog_z_m, frame_cog_x_m, frame_iyy_origin_kgm2)
    return eq13_seed001(speed_kmh, v["frame_mass_kg"], v["iyy_kgm2"], v["cog_z_m"], v["cog_x_m"])


def reading_b_model(base: ScooterModel, values: dict[str, float]) -> ScooterModel:
    """Reading B of a design point: the body's pitch inertia about its CoG is Table 8's "Total"
    Iyy (frame origin Iyy + 49.61 kg·m²), as if the origin values were entered as CoG values.
    The frame gets no own inertia; the rigid rider's is set so the assembled J_G hits the target."""
    m, x, z, i_o = (
        values["frame_mass_kg"],
        values["frame_cog_x_m"],
        values["frame_cog_z_m"],
        values["frame_iyy_origin_kgm2"],
    )
    model = base.replace(frame=RigidPart(m, x, z, 0.0))
    rider = model.rider
    if not isinstance(rider, RigidPart):
        raise ParameterError("reading B needs a rigid rider", "rider", type(rider).__name__, "RigidPart")
    extra = i_o + DRIVER_IYY_ORIGIN_KGM2 - model.info().body_iyy_cog_kgm2
    return model.replace(rider=dataclasses.replace(rider, iyy_cog_kgm2=rider.iyy_cog_kgm2 + extra))


def _spectral_rows(design: Design, reading: str) -> np.ndarray:
    """Expected deck a_w (bilateral linearisation) per (point, speed), point-major like the sweep."""
    out = np.full((design.n_points, len(design.speeds_kmh)), np.nan)
    for i in range(design.n_points):
        if reading == "origin":
            model = design.plan(i).model
        else:
            model = reading_b_model(design.base, design.point_values(i))
        if model is None:
            continue
        for j, v in enumerate(design.speeds_kmh):
            out[i, j] = spectral_a_w(model, design.road, v, channels=["deck_az"])["deck_az"]
    return out


def _surface(y: np.ndarray, cols: dict[str, np.ndarray]) -> dict[str, Any]:
    data = {**cols, "y": y}
    s = fit_response_surface(data, response="y", factors=FACTORS)
    pred = s.predict({k: v for k, v in cols.items()})
    return {"r2": s.r2, "adjusted_r2": s.adjusted_r2, "n": s.n, "p": s.p, "prediction": pred}


def _surface_per_speed(y: np.ndarray, cols: dict[str, np.ndarray]) -> dict[str, Any]:
    """A full quadratic in the 4 factors fitted separately at each speed (speed as a category):
    the mass effect changes sign between speeds, which 1/V and factor/V terms cannot follow."""
    pred = np.full_like(y, np.nan)
    speed = cols["speed_kmh"]
    p_total = 0
    for v in sorted(set(speed.tolist())):
        sel = speed == v
        sub = {k: c[sel] for k, c in cols.items() if k != "speed_kmh"}
        s = fit_response_surface({**sub, "y": y[sel]}, response="y", factors=FACTORS, speed=None)
        pred[sel] = s.predict(sub)
        p_total += s.p + 1
    p_total -= 1  # one intercept overall
    ok = np.isfinite(y)
    r2 = r2_of_prediction(y[ok], pred[ok])
    n = int(ok.sum())
    return {
        "r2": r2,
        "adjusted_r2": 1.0 - (1.0 - r2) * (n - 1) / (n - p_total - 1),
        "n": n,
        "p": p_total,
        "prediction": pred,
    }


def _eq13_refit(y: np.ndarray, ev: dict[str, np.ndarray], speed: np.ndarray) -> dict[str, Any]:
    f = fit_eq13_form(y, speed, ev["frame_mass_kg"], ev["iyy_kgm2"], ev["cog_z_m"], ev["cog_x_m"])
    return {
        "r2": f.r2,
        "adjusted_r2": f.adjusted_r2,
        "n": f.n,
        "rank": f.rank,
        "condition": f.condition,
        "coefficients": [float(c) for c in f.coefficients],
    }


def sensitivities(design: Design) -> dict[str, Any]:
    """What-ifs at the reference point that could explain a gap to eq. 13 (none is used to tune):
    the road's upper cut-off (ΩN = 20π instead of 6π rad/m) and the ISO amplitude convention, by the
    spectral oracle; a run started from undeflected tires instead of static equilibrium, by one
    simulation of realisation 0 (``simulate``; the equilibrium start reproduces the engine's run)."""
    model = design.base
    ref = next(
        p for p in design.plans() if all(math.isclose(p.values[k], TABLE4_REFERENCE[k], rel_tol=1e-12) for k in FACTORS)
    )
    assert ref.model is not None
    model = ref.model
    info = model.info()
    drop_m = float(np.mean(info.static_deflection_m))
    out: dict[str, Any] = {
        "speeds_kmh": list(map(float, design.speeds_kmh)),
        "omega_max_20pi": [],
        "iso_convention": [],
        "equilibrium_start_r0": [],
        "undeflected_start_r0": [],
        "drop_m": drop_m,
    }
    road20 = dataclasses.replace(design.road, omega_max_rad_per_m=20 * math.pi, n_sines=4096)
    road_iso = dataclasses.replace(design.road, convention="iso")
    for v in design.speeds_kmh:
        out["omega_max_20pi"].append(spectral_a_w(model, road20, v, channels=["deck_az"])["deck_az"])
        out["iso_convention"].append(spectral_a_w(model, road_iso, v, channels=["deck_az"])["deck_az"])
        dur = design.length_m / check.kmh_to_mps(v)
        grids = run_grids(
            speed_kmh=v,
            dt_s=design.dt_s,
            duration_s=dur,
            wheelbase_m=info.wheelbase_m,
            front_start_x_m=info.wheelbase_m,
        )
        road = design.road.to_road(seed=design.seed, realisation=0, run_grids=grids)
        for key, init in (
            ("equilibrium_start_r0", None),
            ("undeflected_start_r0", [drop_m] + [0.0] * (len(info.dof_names) - 1)),
        ):
            run = simulate(
                model,
                road,
                speed_kmh=v,
                duration_s=dur,
                dt_s=design.dt_s,
                output_dt_s=None,
                front_start_x_m=info.wheelbase_m,
                initial_displacement=init,
            )
            out[key].append(float(comfort(run["deck_az"], 1.0 / design.dt_s).a_w_ms2))
    return out


def run_table8(
    n_realisations: int,
    seed: int = 1,
    n_sines: int = 2048,
    *,
    sweep_dir: str | Path,
    progress: bool | Callable[[int, int], None] | None = None,
    max_chunks: int | None = None,
) -> dict[str, Any]:
    """Run (or resume) the Table 8 sweep and compare it with eq. 13. Returns plain data; the
    per-row table is under ``rows`` (column lists)."""
    design = table8_study(n_realisations, seed, n_sines)
    path = sweep_path(design, sweep_dir)
    path.parent.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    result = design_sweep(design, out=path, resume=True, progress=progress, max_chunks=max_chunks)
    elapsed = time.perf_counter() - t0
    df = result.to_pandas().sort_values(["point", "speed_kmh"]).reset_index(drop=True)
    speed = df["speed_kmh"].to_numpy(float)
    cols = {k: df[k].to_numpy(float) for k in FACTORS} | {"speed_kmh": speed}
    ev = eq13_variables(*(cols[k] for k in FACTORS))
    eq13 = np.asarray(
        eq13_seed001(speed, ev["frame_mass_kg"], ev["iyy_kgm2"], ev["cog_z_m"], ev["cog_x_m"]), dtype=float
    )
    mc = df["deck_az_a_w_ms2_mean"].to_numpy(float)
    lo = df["deck_az_a_w_ms2_ci95_lo"].to_numpy(float)
    hi = df["deck_az_a_w_ms2_ci95_hi"].to_numpy(float)
    ok = df["status"].to_numpy() == "ok"
    spec_a = _spectral_rows(design, "origin").ravel()
    spec_b = _spectral_rows(design, "total_as_cog").ravel()
    speeds = list(map(float, design.speeds_kmh))
    data: dict[str, Any] = {
        "n_realisations": int(n_realisations),
        "seed": int(seed),
        "n_sines": int(n_sines),
        "convention": "paper",
        "sweep_dir": str(path),
        "complete": bool(result.complete),
        "chunks_computed": int(result.chunks_computed),
        "chunks_reused": int(result.chunks_reused),
        "runs_computed": int(result.runs_computed),
        "elapsed_s": float(elapsed),
        "runs_per_s": float(result.runs_computed / elapsed) if result.runs_computed else None,
        "n_points": int(design.n_points),
        "n_rows": int(len(df)),
        "n_failed_points": int(result.n_failed_points),
        "failed_example": next((e for e in df["error"] if isinstance(e, str)), None),
        "speeds_kmh": speeds,
        "paper_adjusted_r2": PAPER_ADJUSTED_R2,
        "eq13_coefficients_paper": list(EQ13_COEFFICIENTS),
        "eq13_term_names": list(EQ13_TERM_NAMES),
    }
    m_ok = ok & np.isfinite(mc)
    data["mean_ci_half_width_ms2"] = float(np.nanmean((hi - lo)[m_ok] / 2)) if n_realisations > 1 else math.nan
    # --- fits -------------------------------------------------------------------------
    fits: dict[str, Any] = {}
    mc_fit = np.where(m_ok, mc, np.nan)
    for name, y in (
        ("mc", mc_fit),
        ("spectral", np.where(m_ok, spec_a, np.nan)),
        ("spectral_all", spec_a),
        ("spectral_b", spec_b),
    ):
        s = _surface(y, cols)
        sp = _surface_per_speed(y, cols)
        fits[name] = {
            "surface": {k: v for k, v in s.items() if k != "prediction"},
            "surface_per_speed": {k: v for k, v in sp.items() if k != "prediction"},
            "eq13_form": _eq13_refit(y, ev, speed),
        }
        if name == "mc":
            surface_mc = sp["prediction"]
    fits["eq13_self"] = _eq13_refit(eq13, ev, speed)  # the basis refitted to eq. 13 itself: gives back its coefficients
    data["fits"] = fits
    data["eq13_vs"] = {
        name: {
            "r2_of_eq13": r2_of_prediction(y[m_ok], eq13[m_ok]),
            "rms_difference_ms2": float(np.sqrt(np.mean((y[m_ok] - eq13[m_ok]) ** 2))),
            "correlation": float(np.corrcoef(y[m_ok], eq13[m_ok])[0, 1]),
        }
        for name, y in (("mc", mc), ("spectral", spec_a), ("spectral_b", spec_b))
    }
    # --- per speed ------------------------------------------------------------------------
    per_speed = []
    for v in speeds:
        sel = m_ok & (speed == v)
        per_speed.append(
            {
                "speed_kmh": v,
                "mc_mean": float(mc[sel].mean()),
                "mc_min": float(mc[sel].min()),
                "mc_max": float(mc[sel].max()),
                "spectral_mean": float(spec_a[sel].mean()),
                "spectral_b_mean": float(np.nanmean(spec_b[speed == v])),
                "eq13_mean": float(eq13[sel].mean()),
                "eq13_min": float(eq13[sel].min()),
                "eq13_max": float(eq13[sel].max()),
                "corr_mc_eq13": float(np.corrcoef(mc[sel], eq13[sel])[0, 1]),
                "corr_mc_spectral": float(np.corrcoef(mc[sel], spec_a[sel])[0, 1]),
            }
        )
    data["per_speed"] = per_speed
    # --- the reference point (every factor at 0 %) ----------------------------------------------
    ref_vals = {k: TABLE4_REFERENCE[k] for k in FACTORS}
    ref = np.ones(len(df), bool)
    for k in FACTORS:
        ref &= np.isclose(cols[k], ref_vals[k], rtol=1e-12)
    data["reference"] = [
        {
            "speed_kmh": v,
            "mc": [
                float(mc[ref & (speed == v)][0]),
                float(lo[ref & (speed == v)][0]),
                float(hi[ref & (speed == v)][0]),
            ],
            "spectral": float(spec_a[ref & (speed == v)][0]),
            "spectral_b": float(spec_b[ref & (speed == v)][0]),
            "eq13": float(eq13[ref & (speed == v)][0]),
        }
        for v in speeds
    ]
    # --- main effects: level means over the other factors (ok points, same subset for eq. 13) -------
    effects: dict[str, Any] = {}
    for k in FACTORS:
        levels = sorted(set(cols[k].tolist()))
        e = {
            "levels": levels,
            "percent": list(TABLE8_PERCENT[k]),
            "mc": [],
            "eq13": [],
            "spectral": [],
            "spectral_b": [],
        }
        for v in speeds:
            row: dict[str, list[float]] = {"mc": [], "eq13": [], "spectral": [], "spectral_b": []}
            for lv in levels:
                sel = m_ok & (speed == v) & (cols[k] == lv)
                selb = (speed == v) & (cols[k] == lv)
                row["mc"].append(float(mc[sel].mean()))
                row["eq13"].append(float(eq13[sel].mean()))
                row["spectral"].append(float(spec_a[sel].mean()))
                row["spectral_b"].append(float(np.nanmean(spec_b[selb])))
            for key in row:
                e[key].append(row[key])
        effects[k] = e
    data["main_effects"] = effects
    data["sensitivity"] = sensitivities(design)
    data["rows"] = {
        "point": df["point"].astype(int).tolist(),
        "speed_kmh": speed.tolist(),
        **{k: cols[k].tolist() for k in FACTORS},
        "status": df["status"].tolist(),
        "a_w_mc_mean_ms2": mc.tolist(),
        "a_w_mc_ci95_lo_ms2": lo.tolist(),
        "a_w_mc_ci95_hi_ms2": hi.tolist(),
        "a_w_surface_ms2": surface_mc.tolist(),
        "a_w_spectral_ms2": spec_a.tolist(),
        "a_w_spectral_b_ms2": spec_b.tolist(),
        "a_w_eq13_ms2": eq13.tolist(),
    }
    return data


def write_rows_csv(data: dict[str, Any], path: Path) -> None:
    """The per-(point, speed) table behind the parity plot, as CSV (NaN for failed points)."""
    rows = data["rows"]
    names = list(rows)
    lines = [",".join(names)]
    for i in range(len(rows["point"])):
        cells = []
        for n in names:
            v = rows[n][i]
            if isinstance(v, str):
                cells.append(v)
            elif n in ("point",):
                cells.append(str(int(v)))
            elif n in FACTORS or n == "speed_kmh":
                cells.append(f"{v:.8g}")
            else:
                cells.append("nan" if not math.isfinite(v) else f"{v:.5f}")
        lines.append(",".join(cells))
    path.write_text("\n".join(lines) + "\n")


def plot_table8(data: dict[str, Any], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows = data["rows"]
    speed = np.asarray(rows["speed_kmh"])
    mc = np.asarray(rows["a_w_mc_mean_ms2"])
    eq = np.asarray(rows["a_w_eq13_ms2"])
    sur = np.asarray(rows["a_w_surface_ms2"])
    fig, axes = plt.subplots(1, 3, figsize=(14, 4.4))
    hi = float(np.nanmax([np.nanmax(mc), np.nanmax(eq)])) * 1.05
    for v, colour in zip(data["speeds_kmh"], ("tab:blue", "tab:orange", "tab:green", "tab:red")):
        s = speed == v
        axes[0].scatter(eq[s], mc[s], s=5, alpha=0.5, color=colour, label=f"{v:g} km/h")
        axes[1].scatter(sur[s], mc[s], s=5, alpha=0.5, color=colour, label=f"{v:g} km/h")
    for ax, xl, title in (
        (axes[0], "eq. 13 as printed [m/s²]", "ours vs seed 001 eq. 13"),
        (
            axes[1],
            "our response surface [m/s²]",
            "ours vs our per-speed quadratic surface (adj. R² "
            f"{data['fits']['mc']['surface_per_speed']['adjusted_r2']:.3f})",
        ),
    ):
        ax.plot([0, hi], [0, hi], "k--", lw=0.8)
        ax.set_xlim(0, hi)
        ax.set_ylim(0, hi)
        ax.set_xlabel(xl)
        ax.set_ylabel(f"ours: deck a_w, mean of {data['n_realisations']} realisations [m/s²]")
        ax.set_title(title, fontsize=10)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8, markerscale=3)
    e = data["main_effects"]["frame_mass_kg"]
    for j, (v, colour) in enumerate(zip(data["speeds_kmh"], ("tab:blue", "tab:orange", "tab:green", "tab:red"))):
        axes[2].plot(e["levels"], e["mc"][j], "o-", color=colour, label=f"ours {v:g} km/h")
        axes[2].plot(e["levels"], e["eq13"][j], "s--", color=colour, alpha=0.6, label=f"eq. 13 {v:g} km/h")
    axes[2].set_xlabel("frame mass [kg]")
    axes[2].set_ylabel("deck a_w, mean over the other factors [m/s²]")
    axes[2].set_title("main effect of the frame mass", fontsize=10)
    axes[2].grid(alpha=0.3)
    axes[2].legend(fontsize=7, ncol=2)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def markdown(data: dict[str, Any]) -> list[str]:
    """The Table 8 / eq. 13 section of docs/reproduction.md."""
    R = data["n_realisations"]
    fits = data["fits"]
    ev = data["eq13_vs"]
    lines = [
        "## Seed 001 Table 8 and eq. 13: the full 3500-run design",
        "",
        f"All {data['n_points']} points of Table 8 (7 frame masses × 5 CoG z × 5 CoG x × 5 Iyy, docs/sweeps.md's",
        f"readings: CoG x from Table 4's 0.077 m, Iyy about the origin) × {len(data['speeds_kmh'])} speeds = "
        f"{data['n_rows']} runs",
        f"of 300 m, each point and speed with the same {R} road realisations (common random numbers, seed",
        f"{data['seed']}, printed amplitude convention, N = {data['n_sines']}); "
        f"{R * (data['n_rows'] - 4 * data['n_failed_points'])} simulations.",
        (
            f"The mean 95 % CI half-width of a point's mean is {data['mean_ci_half_width_ms2']:.3f} m/s² (Student's "
            f"t, {R - 1} dof);"
            if R > 1
            else "With one realisation per point there is no confidence interval;"
        ),
        "differences between points are far more precise (same roads). `spectral` is the expected a_w of the",
        "linearised model with bilateral contact (exact in expectation, no Monte-Carlo noise); `reading B` takes",
        'Table 8\'s "Total" Iyy as the pitch inertia about the CoG (spectral). Eq. 13 is evaluated as printed',
        "(decimal commas read as 373.537 and 215.027) on each point's frame mass and frame + driver CoG and",
        'Iyy (eqs. 2, 3, 5; Table 8\'s "Total" row).',
        "",
        f"{data['n_failed_points']} points are impossible in our reading (frame inertia about its CoG below zero,",
        "I_O < m (x² + z²): heavy, high-CoG frames with small Iyy); they are kept as failed rows and left out",
        "of the fits. The paper ran all 3500, which fits reading B (where no point is impossible) better than",
        "Steiner's theorem applied to Table 8's origin values.",
        "",
        "### The reference point (Table 9) at every speed",
        "",
        "| speed km/h | paper (Table 9) | ours MC mean [95 % CI] | spectral | reading B | eq. 13 | ours / eq. 13 |",
        "|---|---|---|---|---|---|---|",
    ]
    for r in data["reference"]:
        paper = "3.26" if r["speed_kmh"] == 25 else "—"
        m, lo, hi = r["mc"]
        lines.append(
            f"| {r['speed_kmh']:g} | {paper} | {m:.3f} [{lo:.3f}, {hi:.3f}] | {r['spectral']:.3f} | "
            f"{r['spectral_b']:.3f} | {r['eq13']:.3f} | {m / r['eq13']:.3f} |"
        )
    lines += [
        "",
        "### Fit quality",
        "",
        "| model of a_w | fitted to | adjusted R² | paper |",
        "|---|---|---|---|",
        f"| our response surface (quadratic in the 4 factors, 1/V, 1/V², factor/V; {fits['mc']['surface']['p']} "
        f"regressors) | ours, MC means | {fits['mc']['surface']['adjusted_r2']:.4f} | — |",
        f"| the same | ours, spectral | {fits['spectral']['surface']['adjusted_r2']:.4f} | — |",
        f"| the same | reading B, spectral | {fits['spectral_b']['surface']['adjusted_r2']:.4f} | — |",
        f"| a full quadratic in the 4 factors per speed ({fits['mc']['surface_per_speed']['p']} regressors) | ours, "
        f"MC means | {fits['mc']['surface_per_speed']['adjusted_r2']:.4f} | — |",
        f"| the same | ours, spectral | {fits['spectral']['surface_per_speed']['adjusted_r2']:.4f} | — |",
        f"| the same | reading B, spectral | {fits['spectral_b']['surface_per_speed']['adjusted_r2']:.4f} | — |",
        f"| eq. 13's 8 terms, coefficients refitted | ours, MC means | {fits['mc']['eq13_form']['adjusted_r2']:.4f} "
        "| 0.984 (its own data) |",
        f"| the same | ours, spectral | {fits['spectral']['eq13_form']['adjusted_r2']:.4f} | 0.984 |",
        f"| the same | reading B, spectral | {fits['spectral_b']['eq13_form']['adjusted_r2']:.4f} | 0.984 |",
        f"| eq. 13 as printed (no refit): R² = 1 − SS_res/SS_tot | ours, MC means | {ev['mc']['r2_of_eq13']:.4f} | — |",
        f"| the same | ours, spectral | {ev['spectral']['r2_of_eq13']:.4f} | — |",
        f"| the same | reading B, spectral | {ev['spectral_b']['r2_of_eq13']:.4f} | — |",
        "",
        f"Eq. 13 as printed against our MC means: RMS difference {ev['mc']['rms_difference_ms2']:.3f} m/s², "
        "correlation",
        f"{ev['mc']['correlation']:.4f}. Refitting eq. 13's basis to eq. 13's own values gives back its coefficients",
        f"(R² = {fits['eq13_self']['r2']:.6f}), a check of the evaluator.",
        "",
        "### Per speed, over the design (ok points)",
        "",
        "| speed km/h | ours MC mean (min–max) | spectral mean | reading B mean | eq. 13 mean (min–max) | ours / "
        "eq. 13 | corr(ours, eq. 13) | corr(ours, spectral) |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for s in data["per_speed"]:
        lines.append(
            f"| {s['speed_kmh']:g} | {s['mc_mean']:.3f} ({s['mc_min']:.3f}–{s['mc_max']:.3f}) | "
            f"{s['spectral_mean']:.3f} | {s['spectral_b_mean']:.3f} | {s['eq13_mean']:.3f} "
            f"({s['eq13_min']:.3f}–{s['eq13_max']:.3f}) | {s['mc_mean'] / s['eq13_mean']:.3f} | "
            f"{s['corr_mc_eq13']:.3f} | {s['corr_mc_spectral']:.3f} |"
        )
    e = data["main_effects"]["frame_mass_kg"]
    lines += [
        "",
        "### Main effect of the frame mass (design-guide point 1)",
        "",
        "Mean deck a_w over the other three factors at each mass level (ok points; eq. 13 on the same points), m/s².",
        "",
        "| mass kg | " + " | ".join(f"ours {v:g} | eq. 13 {v:g}" for v in data["speeds_kmh"]) + " |",
        "|---|" + "---|---|" * len(data["speeds_kmh"]),
    ]
    for i, lv in enumerate(e["levels"]):
        lines.append(
            f"| {lv:.4g} | "
            + " | ".join(f"{e['mc'][j][i]:.3f} | {e['eq13'][j][i]:.3f}" for j in range(len(data["speeds_kmh"])))
            + " |"
        )
    lines += [
        "",
        "Spread of the level means (max − min) per factor, ours MC / eq. 13, m/s²:",
        "",
        "| factor | " + " | ".join(f"{v:g} km/h" for v in data["speeds_kmh"]) + " |",
        "|---|" + "---|" * len(data["speeds_kmh"]),
    ]
    for k in FACTORS:
        e = data["main_effects"][k]
        cells = []
        for j in range(len(data["speeds_kmh"])):
            cells.append(f"{np.ptp(e['mc'][j]):.3f} / {np.ptp(e['eq13'][j]):.3f}")
        lines.append(f"| {k} | " + " | ".join(cells) + " |")
    co = fits["mc"]["eq13_form"]["coefficients"]
    lines += [
        "",
        "### Eq. 13's coefficients: printed vs refitted to our MC means",
        "",
        "| term | printed | refitted (ours) |",
        "|---|---|---|",
    ]
    for name, p, c in zip(data["eq13_term_names"], data["eq13_coefficients_paper"], co):
        lines.append(f"| {name} | {p:.6g} | {c:.6g} |")
    lines += [
        "",
        "With 4 speeds, 1, 1/V, 1/V² and 1/V⁹ span every function of V on them, and Iyy^0.1 and CoG_z^0.01 vary by",
        "less than 0.2 % over the design: eq. 13's speed terms interpolate the 4 speed means exactly and their",
        f"single coefficients are not identifiable (condition number {fits['mc']['eq13_form']['condition']:.3g} of "
        "the scaled basis).",
        "",
        "![Table 8 parity](img/reproduction_table8.png)",
        "",
    ]
    return lines + discussion(data)


def discussion(data: dict[str, Any]) -> list[str]:
    """Why ours and eq. 13 differ, with the numbers of this run."""
    sen = data["sensitivity"]
    ref = data["reference"]
    sp = data["speeds_kmh"]

    def row(xs: Sequence[float]) -> str:
        return " / ".join(f"{x:.2f}" for x in xs)

    e = data["main_effects"]["frame_mass_kg"]
    j25 = sp.index(25.0) if 25.0 in sp else len(sp) - 1
    lowest = e["levels"][int(np.argmin(e["mc"][j25]))]
    lowest_spectral = e["levels"][int(np.argmin(e["spectral"][j25]))]
    highest_eq = e["levels"][int(np.argmax(e["eq13"][j25]))]
    spread_eq = [float(np.ptp(e["eq13"][j])) for j in range(len(sp))]
    nb = data["n_failed_points"]
    return [
        "### Why ours and eq. 13 differ",
        "",
        f"* **The level at low speed.** Eq. 13 puts the reference at {row([r['eq13'] for r in ref])} m/s² for",
        f"  {' / '.join(f'{v:g}' for v in sp)} km/h. Ours (printed convention, spectral, i.e. without noise): "
        f"{row([r['spectral'] for r in ref])}:",
        "  they agree at 25 km/h (Table 9) and fall short by a factor 2–3 at 10 and 15 km/h. None of the",
        "  explanations we can test closes the gap (reference point; nothing here is used to tune):",
        f"  * the road's upper cut-off: with ΩN = 20π instead of 6π rad/m, {row(sen['omega_max_20pi'])} (at 10 km/h "
        "the",
        "    6π road stops at 8.3 Hz, below the 8.8 Hz pitch mode; above 10 km/h nothing changes);",
        f"  * the ISO amplitude convention (2.5× the amplitude): {row(sen['iso_convention'])}, too high above 10 "
        "km/h (bilateral",
        "    contact; the Monte Carlo with lift-off gives less at 20–25 km/h, Table 9, but still twice eq. 13);",
        f"  * a start dropped from undeflected tires ({1000 * sen['drop_m']:.2f} mm above equilibrium) instead of "
        "static",
        f"    equilibrium, realisation 0: {row(sen['undeflected_start_r0'])} against "
        f"{row(sen['equilibrium_start_r0'])}.",
        "  Seed 001 ran one realisation per speed and says nothing about its solver, step, start-up or",
        "  filter implementation, so the gap stays unexplained; it is a property of the paper's runs that",
        "  eq. 13 inherits, since its four speed terms interpolate the four speed means exactly.",
        "* **The effect of the frame mass.** Ours: a_w falls with the mass at 15 km/h and rises at 10 and 20 km/h",
        f"  (the body modes move across the road band and the Wk weighting); at 25 km/h it is lowest at {lowest:.4g} "
        "kg",
        f"  ({lowest_spectral:.4g} kg by the noise-free spectral oracle, which has no lift-off).",
        f"  Eq. 13's mass terms (1/m_s⁶, (V + m_s⁵)^0.5, exp(√Iyy / m_s²)) put a maximum at {highest_eq:.4g} kg and "
        "the minimum",
        "  at 3.48 kg at every speed (the §4.1 point 1 the paper states), with a spread of only "
        f"{min(spread_eq):.2f}–{max(spread_eq):.2f} m/s².",
        "* **The form fits, the numbers do not.** Refitted to our runs, eq. 13's eight terms reach an adjusted R²",
        "  close to the paper's 98.4 %, because speed explains almost all of the variance and its four speed",
        "  terms interpolate the four speed means exactly; the mass-geometry terms carry the rest. An adjusted R²",
        "  near 98 % therefore says little about the mass-geometry effects the design guide is about; our per-speed",
        "  quadratic surface fits better still, with more terms.",
        f"* **Impossible points.** In our reading {nb} of the {data['n_points']} frames have a negative inertia "
        "about their own",
        "  CoG; the paper simulated all 3500 runs, which suggests its bodies took the origin Iyy as the CoG inertia",
        "  (reading B). Reading B moves the expected a_w by a few per cent at most (spectral columns), so the",
        "  Steiner question does not explain the differences above.",
        "",
    ]
