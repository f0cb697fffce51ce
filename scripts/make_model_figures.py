"""Regenerate the figures of docs/model.md: `python scripts/make_model_figures.py`."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import escooter_rs as es  # noqa: E402

IMG = Path(__file__).resolve().parent.parent / "docs" / "img"


def apparent_mass() -> None:
    f = np.linspace(0.5, 20, 800)
    fig, ax = plt.subplots(figsize=(6, 3.5))
    for m in (50, 71, 95):
        r = es.biodynamic_rider(m)
        am = es.apparent_mass(r, f)
        ax.plot(f, np.abs(am) / r.mass_kg, label=f"M = {m} kg")
    ax.axvspan(5, 6, color="0.9", label="standing people's peak")
    ax.set_xlabel("frequency [Hz]")
    ax.set_ylabel("|apparent mass| / static mass")
    ax.set_title("Seed 000 Table 4 rider on a vibrating platform")
    ax.legend()
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(IMG / "model_apparent_mass.png", dpi=110)


def obstacle_pass() -> None:
    fig, axes = plt.subplots(4, 1, figsize=(7, 8), sharex=True)
    for label, model in (
        ("cano2024 (rigid rider)", es.preset("cano2024")),
        ("seed000 (biodynamic, 2.5 bar)", es.preset("seed000", pressure_bar=2.5)),
    ):
        r = es.simulate(model, es.obstacle("A"), speed_kmh=19, duration_s=1.6, dt_s=1e-4, output_dt_s=5e-4)
        for ax, ch in zip(axes, es.SENSOR_CHANNELS):
            ax.plot(r.t_s, r[ch], lw=0.8, label=label)
            ax.set_ylabel(f"{ch}\n[m/s²]")
    for ax in axes:
        # The sharp-edge impulses of a point contact reach ~1000 m/s²; clip to show the response.
        ax.set_ylim(-150, 150)
        ax.axvline(0.81, color="0.5", ls=":")
        ax.axvline(0.81 + 0.79 / (19 / 3.6), color="0.5", ls=":")
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=8)
    axes[0].set_title(
        "Obstacle A (10 × 80 mm) at 19 km/h, point contact, unilateral tires\n(edge impulses clipped)", fontsize=10
    )
    axes[-1].set_xlabel("t [s]")
    fig.tight_layout()
    fig.savefig(IMG / "model_obstacle_A.png", dpi=110)


if __name__ == "__main__":
    IMG.mkdir(parents=True, exist_ok=True)
    apparent_mass()
    obstacle_pass()
