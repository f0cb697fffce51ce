"""What a ride (or a city's rides) is written as: a table (CSV, parquet) and GeoJSON.

GeoJSON (RFC 7946): a FeatureCollection, one Feature per segment (a LineString) or per road
cell (a Polygon), with every figure of the table row as a property, the comfort colour's
name (``colour``) and its hex value as ``stroke`` / ``fill`` (the simplestyle names map
viewers understand). NaN becomes null.
"""

from __future__ import annotations

import json
import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import pandas as pd

from .._extras import require

__all__ = ["finite", "write_table", "write_parquet", "geojson_features", "write_geojson", "COLOUR_HEX"]

#: Seed 001 Table 12 colours as drawn (the same as the whole-ride plot's); grey: no figure.
COLOUR_HEX = {"green": "#2e7d32", "orange": "#ef6c00", "red": "#c62828", "": "#607d8b"}


def write_table(table: pd.DataFrame, path: Path) -> Path:
    """The table as CSV (numbers in full precision, NaN as an empty cell)."""
    table.to_csv(path, index=False, float_format="%.10g")
    return path


def write_parquet(table: pd.DataFrame, path: Path, what: str = "the ride's parquet table") -> Path:
    """The table as parquet (needs pyarrow, the ``sweep`` extra)."""
    require("pyarrow", what)
    table.to_parquet(path, index=False)
    return path


def finite(v: Any) -> Any:
    """``v`` with NaN and infinities as None (JSON null) and numpy numbers as plain ones, recursively."""
    if hasattr(v, "item") and not isinstance(v, (list, tuple, dict)):
        v = v.item()
    if isinstance(v, float):
        return v if math.isfinite(v) else None
    if isinstance(v, dict):
        return {k: finite(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [finite(x) for x in v]
    return v


def _plain(v: Any) -> Any:
    if hasattr(v, "item"):
        v = v.item()
    if isinstance(v, float) and not math.isfinite(v):
        return None
    return v


def geojson_features(table: pd.DataFrame, geometries: Sequence[dict[str, Any]]) -> list[dict[str, Any]]:
    """One Feature per row with that row's geometry and its columns as properties."""
    feats = []
    for row, geom in zip(table.to_dict(orient="records"), geometries):
        props = {k: _plain(v) for k, v in row.items()}
        hex_colour = COLOUR_HEX.get(str(props.get("colour") or ""), COLOUR_HEX[""])
        props["stroke" if geom["type"] == "LineString" else "fill"] = hex_colour
        feats.append({"type": "Feature", "geometry": geom, "properties": props})
    return feats


def write_geojson(path: Path, features: list[dict[str, Any]], metadata: dict[str, Any] | None = None) -> Path:
    doc: dict[str, Any] = {"type": "FeatureCollection", "features": features}
    if metadata:
        doc["metadata"] = metadata
    path.write_text(json.dumps(finite(doc), allow_nan=False, default=_plain, separators=(",", ":")) + "\n")
    return path
