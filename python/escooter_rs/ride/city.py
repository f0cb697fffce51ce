"""A city's outputs: cells.geojson, cells.parquet, cells.csv, rides.csv and city.html."""

from __future__ import annotations

import logging
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from ..errors import MissingDependencyError
from ..iso2631 import comfort_colour
from .cells import CellMap
from .outputs import COLOUR_HEX, geojson_features, write_geojson, write_parquet, write_table
from .page import write_page

__all__ = ["write_city"]

log = logging.getLogger(__name__)


def _tip(r: dict[str, Any], ref: float) -> str:
    text = (
        f"cell {r['cell_x']},{r['cell_y']}: {r['n_segments']} passes in {r['n_rides']} rides, {r['speed_kmh']:.1f} km/h"
    )
    if np.isfinite(r["a_w_ref_ms2"]):
        text += f"; a_w at {ref:g} km/h {r['a_w_ref_ms2']:.2f} m/s²"
        if np.isfinite(r["a_w_ref_lo_ms2"]):
            text += f" (95 % {r['a_w_ref_lo_ms2']:.2f}-{r['a_w_ref_hi_ms2']:.2f})"
    if r["iso8608_class"]:
        text += f"; ISO 8608 class {r['iso8608_class']} ({r['n_roughness']} estimates)"
    return text


def write_city(
    cmap: CellMap, rides: pd.DataFrame, out: Path, *, notes: list[str], model_label: str = "", parquet: bool = True
) -> dict[str, Path]:
    """Write the cell map, the per-ride table and the page into ``out``."""
    cells = cmap.cells
    paths = {"cells_csv": write_table(cells, out / "cells.csv"), "rides_csv": write_table(rides, out / "rides.csv")}
    if parquet:
        try:
            paths["cells_parquet"] = write_parquet(cells, out / "cells.parquet", "the cell map's parquet table")
        except MissingDependencyError as e:
            log.warning("cells.parquet not written: %s", e)
    rows = cells.to_dict(orient="records")
    rings = [cmap.grid.corners(int(r["cell_x"]), int(r["cell_y"])) for r in rows]
    fit = cmap.fit
    meta = {
        "cell_m": cmap.grid.cell_m,
        "lat_ref_deg": cmap.grid.lat_ref_deg,
        "ref_speed_kmh": cmap.ref_speed_kmh,
        "speed_exponent": fit.to_dict(),
        "model": model_label,
    }
    paths["cells_geojson"] = write_geojson(
        out / "cells.geojson",
        geojson_features(cells, [{"type": "Polygon", "coordinates": [ring]} for ring in rings]),
        meta,
    )
    hexes = [COLOUR_HEX.get(r["colour"], COLOUR_HEX[""]) for r in rows]
    tips = [_tip(r, cmap.ref_speed_kmh) for r in rows]
    sc = [[float(v), float(a), "#37474f", f"{v:.1f} km/h, a_w {a:.2f} m/s²"] for v, a in cmap.scatter]
    fit_line: list[list[float]] = []
    if np.isfinite(fit.exponent) and len(cmap.scatter):
        vs = np.linspace(max(1.0, float(np.min(cmap.scatter[:, 0]))), float(np.max(cmap.scatter[:, 0])), 40)
        fit_line = [[float(v), float(np.exp(fit.log_intercept) * v**fit.exponent)] for v in vs]
    a = cells["a_w_ref_ms2"].to_numpy()
    a = a[np.isfinite(a)]
    bars = []
    if a.size:
        # About 25 bins of a round width (0.05, 0.1, 0.2, 0.5, ... m/s²).
        raw = float(np.max(a)) / 25
        mag = 10 ** np.floor(np.log10(raw)) if raw > 0 else 0.1
        width = next(m * mag for m in (1, 2, 5, 10) if m * mag >= raw)
        edges = np.arange(0.0, float(np.max(a)) + width, width)
        counts, _ = np.histogram(a, edges)
        for lo, hi, c in zip(edges[:-1], edges[1:], counts):
            col = COLOUR_HEX[comfort_colour(float((lo + hi) / 2))]
            bars.append(
                [
                    float(lo),
                    float(hi),
                    int(c),
                    col,
                    f"{c} cells with a_w at {cmap.ref_speed_kmh:g} km/h in {lo:.1f}-{hi:.1f} m/s²",
                ]
            )
    ok = int((rides["status"] == "ok").sum()) if len(rides) else 0
    summary = [
        ("rides", f"{ok} mapped, {len(rides) - ok} failed (see rides.csv)"),
        ("segments", str(cmap.n_segments)),
        ("cells", f"{len(cells)} of {cmap.grid.cell_m:g} m"),
        (
            "a_w ∝ v^n",
            f"n = {fit.exponent:.2f} (95 % {fit.lo:.2f} to {fit.hi:.2f}), {fit.method}, {fit.n_segments} segments",
        ),
        ("speed-normalised to", f"{cmap.ref_speed_kmh:g} km/h"),
    ]
    if model_label:
        summary.append(("roughness model", model_label))
    paths["html"] = write_page(
        out / "city.html",
        title="Rides on the map",
        subtitle=(
            f"Every ride's segments on {cmap.grid.cell_m:g} m road cells, coloured by a_w at {cmap.ref_speed_kmh:g} "
            "km/h; hover a cell for its counts and intervals."
        ),
        map_items=[{"xy": ring, "hex": h, "tip": t, "closed": True} for ring, h, t in zip(rings, hexes, tips)],
        scatter=sc,
        bars=bars,
        summary=summary,
        notes=notes,
        map_title="Road cells, coloured by speed-normalised comfort",
        scatter_title="a_w against speed, with the fitted a_w ∝ v^n",
        bars_title=f"Cells by a_w at {cmap.ref_speed_kmh:g} km/h",
        bars_axes=(f"a_w at {cmap.ref_speed_kmh:g} km/h (m/s²)", "cells"),
        fit=fit_line,
        fit_label=f"a_w ∝ v^{fit.exponent:.2f}",
        levels=[],
    )
    return paths
