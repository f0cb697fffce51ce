"""Users' own scooters: model files in JSON or TOML, the format :meth:`ScooterModel.to_dict` writes.

A model file holds the sections of :class:`~escooter_rs.model.ScooterModel`
(``frame``, ``front_wheel``, ``rear_wheel``, ``tire_front``, ``tire_rear``, ``rider``
with ``model = "rigid"|"biodynamic"``, optional ``handlebar``, ``handlebar_flex``,
``gravity_m_per_s2``) and an optional ``schema = "escooter-model/1"``. Every error
names the file and the key path (``tire_front.k_n_per_m``); value ranges are
checked by the core with the same paths. ``escooter model PRESET --out FILE``
writes a starting file.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from ._text import load_json, load_toml
from .errors import ParameterError
from .model import ScooterModel

__all__ = ["MODEL_SCHEMA", "load_model", "save_model", "model_to_toml"]

MODEL_SCHEMA = "escooter-model/1"


def load_model(path: str | Path) -> ScooterModel:
    """Read a model file (``.json`` or ``.toml``); the model is checked by the core before it is returned."""
    p = Path(path)
    suffix = p.suffix.lower()
    if suffix == ".toml":
        data = load_toml(p, "model file")
    elif suffix == ".json":
        data = load_json(p, "model file")
    else:
        raise ParameterError(f"{p}: a model file must end in .json or .toml", "model", str(p), "FILE.json | FILE.toml")
    if isinstance(data, dict) and data.get("schema", MODEL_SCHEMA) != MODEL_SCHEMA:
        raise ParameterError(
            f"{p}: `schema` = {data['schema']!r} is not {MODEL_SCHEMA!r}", "schema", repr(data["schema"]), MODEL_SCHEMA
        )
    model = ScooterModel.from_dict(data, source=str(p))
    try:
        model.info()  # the core's range checks, with key paths
    except ParameterError as e:
        raise ParameterError(f"{p}: {e}", e.parameter, e.value, e.allowed) from None
    return model


def model_to_toml(model: ScooterModel) -> str:
    """The model as a TOML document (sections as tables; absent optional parts are left out)."""
    import tomli_w

    def without_none(d: dict[str, Any]) -> dict[str, Any]:
        return {k: without_none(v) if isinstance(v, dict) else v for k, v in d.items() if v is not None}

    return tomli_w.dumps(without_none({"schema": MODEL_SCHEMA, **model.to_dict()}))


def save_model(model: ScooterModel, path: str | Path) -> Path:
    """Write ``model`` as ``.json`` or ``.toml`` (by the suffix); returns the path."""
    p = Path(path)
    if p.suffix.lower() == ".toml":
        p.write_text(model_to_toml(model))
    elif p.suffix.lower() == ".json":
        p.write_text(json.dumps({"schema": MODEL_SCHEMA, **model.to_dict()}, indent=1) + "\n")
    else:
        raise ParameterError(f"{p}: a model file must end in .json or .toml", "out", str(p), "FILE.json | FILE.toml")
    return p
