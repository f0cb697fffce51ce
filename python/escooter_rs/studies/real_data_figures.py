"""Figures and figures-of-merit of the real-data pages (docs/roads.md enveloping and CRG sections,
docs/recordings.md): ``escooter road --doc-plots DIR [--crg-sample FILE]``.

* the enveloped input's spectrum against the point-contact road and the model's sinc² (random road);
* point contact vs enveloping on a measured surface (ASAM's Belgian-block sample, if given):
  the section, both tyres' effective roads, contact loss and deck a_w;
* a whole ride's a_w per window (a generated recording).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from .._validate import kmh_to_mps

__all__ = ["write_real_data_plots", "compare_enveloping", "crg_tracks_comparison"]

#: Lateral offsets (m) of the tracks compared on ASAM's Belgian-block sample (its complete long sections).
TRACKS_V_M = tuple(np.round(np.arange(-1.25, 1.51, 0.25), 2))


def compare_enveloping(
    model: Any, road: Any, *, speed_kmh: float, duration_s: float, front_start_x_m: float, dt_s: float = 1e-4
) -> dict[str, dict[str, float]]:
    """Contact loss per wheel and deck a_w (Wk, DC removed) with point contact and with enveloping."""
    from ..iso2631 import comfort
    from ..simulation import simulate

    out = {}
    for label, env in (("point contact", None), ("enveloping", True)):
        r = simulate(
            model,
            road,
            speed_kmh=speed_kmh,
            duration_s=duration_s,
            dt_s=dt_s,
            output_dt_s=1e-3,
            front_start_x_m=front_start_x_m,
            envelope=env,
        )
        deck = r["deck_az"] - np.mean(r["deck_az"])
        out[label] = {
            "front_contact_loss": r.road_holding["front"].contact_loss_share,
            "rear_contact_loss": r.road_holding["rear"].contact_loss_share,
            "deck_a_w_ms2": float(comfort(deck, 1000.0).a_w_ms2),
        }
    return out


def crg_tracks_comparison(
    crg_file: str, *, speed_kmh: float = 8.0, tracks_v_m: tuple[float, ...] = TRACKS_V_M
) -> list[dict[str, Any]]:
    """:func:`compare_enveloping` for the cano2024 scooter on several tracks (lateral offsets) of a CRG
    surface: the run starts with the front wheel 0.3 m past a wheelbase (room for the tyre) and ends 0.3 m
    before the end."""
    from ..model import preset
    from ..road.crg import read_crg_section

    model = preset("cano2024")
    wb = model.info().wheelbase_m
    rows = []
    for v in tracks_v_m:
        prof = read_crg_section(crg_file, float(v)).profile
        start = wb + 0.3
        duration = (float(prof.x_m[-1]) - 0.3 - start) / kmh_to_mps(speed_kmh)
        rows.append(
            {
                "v_m": float(v),
                **compare_enveloping(model, prof, speed_kmh=speed_kmh, duration_s=duration, front_start_x_m=start),
            }
        )
    return rows


def write_real_data_plots(out_dir: str, crg_sample: str | None = None) -> list[str]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from ..model import preset
    from ..road.analysis import welch_psd
    from ..road.enveloping import enveloped_road
    from ..road.iso8608 import Iso8608Road

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    written: list[str] = []
    model = preset("cano2024")
    info = model.info()
    a = [float(np.sqrt(2 * 0.1 * d - d * d)) for d in info.static_deflection_m]

    # 1. Spectrum of the enveloped input on a class C road up to 30 cycle/m.
    road = Iso8608Road("C", omega_max_rad_per_m=60 * np.pi).to_road(seed=2)
    env = enveloped_road(model, road, 0.0, 60.0)
    p = env["rear"]
    dx = p.x_m[1] - p.x_m[0]
    n, g = welch_psd(road.height_m(p.x_m), dx, segment_m=5.0)
    _, e = welch_psd(p.h_m, dx, segment_m=5.0)
    fig, ax = plt.subplots(1, 2, figsize=(11, 4.2))
    ax[0].loglog(n[1:], g[1:], color="0.4", lw=0.8, label="road (point contact)")
    ax[0].loglog(n[1:], e[1:], color="C0", lw=0.8, label="enveloped, rear tyre")
    ax[0].set_xlabel("n (cycle/m)")
    ax[0].set_ylabel("Gd (m³)")
    ax[0].set_ylim(1e-16, None)
    ax[0].legend()
    ax[0].set_title("ISO 8608 class C, ΩN = 60π rad/m, 60 m")
    ax[1].semilogx(
        n[1:], e[1:] / np.where(g[1:] > 0, g[1:], np.nan), color="C0", lw=0.8, label="enveloped / road (Welch)"
    )
    ax[1].semilogx(
        n[1:],
        np.sinc(2 * a[1] * n[1:]) ** 2,
        "k--",
        lw=1,
        label=f"sinc²(2a n), 2a = {2e3 * a[1]:.0f} mm (linearised model)",
    )
    ax[1].axvline(1 / (2 * a[1]), color="C3", ls=":", lw=0.8)
    ax[1].text(1 / (2 * a[1]), 1.05, " λ = 2a", color="C3", fontsize=8)
    ax[1].set_xlim(0.3, 30)
    ax[1].set_ylim(0, 1.2)
    ax[1].set_xlabel("n (cycle/m)")
    ax[1].set_ylabel("PSD ratio")
    ax[1].legend(loc="lower left", fontsize=8)
    fig.tight_layout()
    path = out / "road_enveloped_spectrum.png"
    fig.savefig(path, dpi=110)
    plt.close(fig)
    written.append(str(path))

    # 2. The measured surface (not shipped: ASAM's licence), if given.
    if crg_sample:
        from ..road.crg import read_crg_section

        sec = read_crg_section(crg_sample, 0.0)
        prof = sec.profile
        rows = crg_tracks_comparison(crg_sample)
        envs = enveloped_road(model, prof, 0.2, float(prof.x_m[-1]) - 0.2)
        fig, ax = plt.subplots(2, 1, figsize=(10, 6.5), gridspec_kw={"height_ratios": [3, 2]})
        sel = (prof.x_m >= 3.0) & (prof.x_m <= 5.0)
        ax[0].plot(prof.x_m[sel], 1e3 * prof.h_m[sel], color="0.4", lw=1.0, label="section v = 0 (point contact)")
        for w, c, ls in (("front", "C0", "-"), ("rear", "C1", "--")):
            q = envs[w]
            s2 = (q.x_m >= 3.0) & (q.x_m <= 5.0)
            ax[0].plot(q.x_m[s2], 1e3 * q.h_m[s2], color=c, lw=1.0, ls=ls, label=f"effective road, {w} tyre")
        ax[0].set_xlabel("x (m)")
        ax[0].set_ylabel("h (mm)")
        ax[0].legend(fontsize=8)
        ax[0].set_title("ASAM OpenCRG sample belgian_block.crg, 2 m of the v = 0 section")
        labels = ["front contact loss", "rear contact loss", "deck a_w (m/s²) / 20"]
        xs = np.arange(3)
        for k, name in enumerate(("point contact", "enveloping")):
            vals = np.array(
                [
                    [r[name]["front_contact_loss"], r[name]["rear_contact_loss"], r[name]["deck_a_w_ms2"] / 20]
                    for r in rows
                ]
            )
            ax[1].bar(
                xs + 0.38 * k,
                vals.mean(axis=0),
                yerr=vals.std(axis=0, ddof=1) / np.sqrt(len(rows)),
                width=0.36,
                label=name,
                capsize=3,
            )
        ax[1].set_xticks(xs + 0.19, labels)
        ax[1].legend(fontsize=8, loc="lower right")
        ax[1].set_title(
            f"cano2024, unilateral tyres, 8 km/h: mean ± s.e. over {len(rows)} tracks (v = {rows[0]['v_m']:g} to "
            f"{rows[-1]['v_m']:g} m)",
            fontsize=9,
        )
        fig.tight_layout()
        path = out / "road_crg_enveloping.png"
        fig.savefig(path, dpi=110)
        plt.close(fig)
        written.append(str(path))

    # 3. A whole ride's windows (generated: quiet, rough, quiet).
    from ..iso2631 import frequency_weighted
    from ..recording.ride import plot_ride, ride_windows

    fs = 500.0
    t = np.arange(int(60 * fs)) / fs
    rng = np.random.default_rng(5)
    level = np.interp(t, [0, 15, 20, 35, 40, 60], [0.6, 0.6, 7.0, 7.0, 2.0, 2.0])
    a_raw = level * rng.normal(size=t.size)
    y = frequency_weighted(a_raw, fs)
    wins = ride_windows(y, fs, window_m=10.0, speed_mps=kmh_to_mps(18))
    path = out / "recording_ride.png"
    plot_ride(path, wins, title="a_w per 10 m window at 18 km/h (generated ride)")
    written.append(str(path))
    return written
