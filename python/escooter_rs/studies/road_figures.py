"""The figures of docs/roads.md (``escooter road --doc-plots DIR``): PSD check, example profiles, enveloping."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .._extras import require
from ..road.enveloping import envelope
from ..road.iso8608 import Iso8608Road
from ..road.obstacles import Obstacle, obstacle

__all__ = ["write_doc_plots"]


def write_doc_plots(out_dir: str) -> list[str]:
    """The figures of docs/roads.md: PSD check, example profiles, enveloping of A, B, C."""
    matplotlib = require("matplotlib", "the docs' road figures")
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import scipy.signal

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    written = []

    # 1. Welch PSD of 16 class-B realisations (800 m, 200 m segments) against the target.
    road = Iso8608Road("B")
    _, h = road.sample(800.0, 0.02, seed=3, realisation=range(16))
    n, g = scipy.signal.welch(h, fs=50.0, window="hann", nperseg=10000, axis=-1)
    fig, ax = plt.subplots(figsize=(7, 4.5))
    ax.loglog(n[1:], g[0, 1:], color="0.75", lw=0.6, label="one realisation")
    ax.loglog(n[1:], g.mean(axis=0)[1:], color="C0", lw=1.2, label="mean of 16 realisations (Welch)")
    ax.loglog(n[1:], road.psd(n_cycle_per_m=n[1:]), "k--", lw=1.2, label="target Gd(n), class B (64e-6 m³)")
    for k, c in enumerate("ABCD"):
        ax.loglog(n[1:], 32e-6 * 4**k * (n[1:] / 0.1) ** -2, color="C3", lw=0.5, alpha=0.6)
        ax.text(0.012, 32e-6 * 4**k * (0.012 / 0.1) ** -2 * 1.1, f"{c}|{'BCDE'[k]}", color="C3", fontsize=7)
    ax.axvline(road.omega_min_rad_per_m / (2 * 3.141592653589793), color="0.5", ls=":")
    ax.axvline(road.omega_max_rad_per_m / (2 * 3.141592653589793), color="0.5", ls=":")
    ax.set(
        xlim=(0.005, 5),
        ylim=(1e-8, 1),
        xlabel="spatial frequency n (cycle/m)",
        ylabel="Gd(n) (m³)",
        title="ISO 8608 class B by sum of sines: PSD check",
    )
    ax.legend(fontsize=8)
    fig.tight_layout()
    written.append(str(out / "road_psd_check.png"))
    fig.savefig(written[-1], dpi=110)
    plt.close(fig)

    # 2. Example profiles (seed 001's AB road, Φ(Ω0) = 2e-6 m³) in both conventions.
    fig, ax = plt.subplots(figsize=(7, 3.2))
    ab = Iso8608Road(phi0_m3=2e-6)
    for conv, color in (("iso", "C0"), ("paper", "C1")):
        x, hh = ab.with_(convention=conv).sample(300.0, 0.05, seed=1)
        ax.plot(x, hh * 1e3, color=color, lw=0.7, label=f"{conv}: std {hh.std() * 1e3:.2f} mm")
    ax.set(xlabel="x (m)", ylabel="h (mm)", title="Φ(Ω0) = 2e-6 m³, w = 2, 300 m, same phases")
    ax.legend(fontsize=8)
    fig.tight_layout()
    written.append(str(out / "road_profile_example.png"))
    fig.savefig(written[-1], dpi=110)
    plt.close(fig)

    # 3. Enveloping of the seed 000 blocks at 50 / 90 kg deck load and 1.5 / 2.5 bar.
    x = np.arange(-0.12, 0.20, 0.0005)
    for name in "ABC":
        o: Obstacle = obstacle(name, 0.0)
        fig, ax = plt.subplots(figsize=(7, 3.6))
        ax.plot(x * 1e3, o.height_m(x) * 1e3, "k", lw=1.5, label="geometric obstacle")
        for deck, ls in ((50, "--"), (90, "-")):
            for bar, color in ((1.5, "C3"), (2.5, "C0")):
                he = envelope(o, x, deck_load_kg=deck, pressure_bar=bar).h_m
                ax.plot(x * 1e3, he * 1e3, color=color, ls=ls, lw=1.1, label=f"{deck} kg, {bar} bar")
        ax.set(
            xlabel="hub position relative to the obstacle start (mm)",
            ylabel="effective height (mm)",
            title=f"obstacle {name}: quasi-static enveloping (rear wheel, R = 0.1 m)",
        )
        ax.legend(fontsize=7, ncol=2)
        fig.tight_layout()
        written.append(str(out / f"road_envelope_{name}.png"))
        fig.savefig(written[-1], dpi=110)
        plt.close(fig)
    return written
