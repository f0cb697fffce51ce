"""The main job: seed 001's comfort study of its reference scooter (``escooter study``).

The cano2024 preset (71 kg rigid rider, linear tires, unilateral contact) on an
ISO 8608 road with Φ(Ω0) = 2e-6 m³ (w = 2), 300 m, at 5–25 km/h, in both
amplitude conventions (docs/roads.md); deck a_w (Wk), mean and 95 % CI over
the realisations.
"""

from __future__ import annotations

import json
from collections.abc import Callable
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ..iso2631 import comfort_classes, comfort_colour
from ..model import ScooterModel, preset
from ..road.iso8608 import Iso8608Road
from ..sweep.engine import monte_carlo
from ..sweep.stats import summarise

__all__ = ["StudyRow", "comfort_study", "write_study", "STUDY_SPEEDS_KMH", "CONVENTIONS", "SEED001_TABLE9_A_W_25"]

STUDY_SPEEDS_KMH = (5.0, 10.0, 15.0, 20.0, 25.0)
#: Amplitude conventions and what they mean (docs/roads.md).
CONVENTIONS = {
    "iso": "A_i = sqrt(2 Φ ΔΩ), ISO-consistent",
    "paper": "A_i = sqrt(Φ ΔΩ / π), as seed 001 prints it",
}
#: Seed 001 Table 9: a_w at 25 km/h from one simulation, m/s².
SEED001_TABLE9_A_W_25 = 3.26


@dataclass(frozen=True)
class StudyRow:
    """One speed of one convention: deck a_w mean, 95 % CI, std over n realisations, classes, colour."""

    speed_kmh: float
    a_w_ms2: float
    ci95: tuple[float, float]
    std: float
    n: int
    comfort_classes: tuple[str, ...]
    colour: str


def comfort_study(
    model: ScooterModel | None = None,
    *,
    realisations: int = 1000,
    seed: int = 1,
    length_m: float = 300.0,
    n_sines: int = 2048,
    n_threads: int | None = None,
    progress: bool | Callable[[int, int], None] | None = None,
) -> dict[str, list[StudyRow]]:
    """Run the study (on ``model``, default the cano2024 preset).

    Rows per convention (``"iso"``, ``"paper"``), one per speed.
    """
    model = preset("cano2024") if model is None else model
    table: dict[str, list[StudyRow]] = {}
    for convention in CONVENTIONS:
        road = Iso8608Road(road_class=None, phi0_m3=2e-6, n_sines=n_sines, convention=convention, seed=seed)
        r = monte_carlo(
            model,
            road,
            speeds_kmh=STUDY_SPEEDS_KMH,
            n_realisations=realisations,
            length_m=length_m,
            n_threads=n_threads,
            channels=["deck_az"],
            progress=progress,
        )
        rows = []
        for j, v in enumerate(STUDY_SPEEDS_KMH):
            s = summarise(r.comfort["deck_az"]["a_w_ms2"][0, j])
            mean = float(s["mean"])
            rows.append(
                StudyRow(
                    v,
                    mean,
                    (float(s["ci95_lo"]), float(s["ci95_hi"])),
                    float(s["std"]),
                    int(s["n"]),
                    comfort_classes(mean),
                    comfort_colour(mean),
                )
            )
        table[convention] = rows
    return table


def write_study(table: dict[str, list[StudyRow]], out_dir: str | Path, settings: dict[str, Any]) -> list[Path]:
    """Write ``study.json`` and, with matplotlib installed, ``study.png``; returns the paths written."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    doc = {**settings, "results": {c: [asdict(r) for r in rows] for c, rows in table.items()}}
    paths = [out / "study.json"]
    paths[0].write_text(json.dumps(doc, indent=1))
    try:
        import matplotlib
    except ImportError:
        return paths
    matplotlib.use("Agg")
    paths.append(out / "study.png")
    _plot(table, paths[-1])
    return paths


def _plot(table: dict[str, list[StudyRow]], path: Path) -> None:
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.5, 4))
    for conv, rows in table.items():
        v = np.array([r.speed_kmh for r in rows])
        m = np.array([r.a_w_ms2 for r in rows])
        lo = np.array([r.ci95[0] for r in rows])
        hi = np.array([r.ci95[1] for r in rows])
        ax.errorbar(v, m, yerr=[m - lo, hi - m], marker="o", capsize=3, label=f"{conv} convention (mean, 95 % CI)")
    ax.plot([25], [SEED001_TABLE9_A_W_25], "k*", ms=10, label="seed 001 Table 9")
    for lim in (0.315, 0.63, 1.0, 1.6, 2.5):
        ax.axhline(lim, color="0.85", lw=0.8)
    ax.set_xlabel("speed [km/h]")
    ax.set_ylabel("deck a_w (Wk) [m/s²]")
    ax.set_yscale("log")
    ax.set_title("cano2024 on Φ(Ω0) = 2e-6 m³, 300 m")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3, which="both")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
