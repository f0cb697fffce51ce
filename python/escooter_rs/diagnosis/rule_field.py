"""How a diagnosis rule is declared and checked: a dataclass field carrying its unit and reason."""

from __future__ import annotations

import dataclasses
import math
from dataclasses import field
from typing import Any


def rule(default: Any, unit: str, reason: str) -> Any:
    """A rule's field: its default, with its unit and the reason for the default in the field's metadata."""
    return field(default=default, metadata={"unit": unit, "reason": reason})


def section(factory: Any, reason: str) -> Any:
    """A nested section of rules (a frozen dataclass of :func:`rule` fields)."""
    return field(default_factory=factory, metadata={"unit": "section", "reason": reason})


def check_numbers(obj: Any, prefix: str, signed: frozenset[str] = frozenset()) -> None:
    """Every :func:`rule` field of ``obj`` a finite number, not negative unless named in ``signed``."""
    for f in dataclasses.fields(obj):
        if f.metadata.get("unit") == "section":
            continue
        v = getattr(obj, f.name)
        for x in v if isinstance(v, tuple) else (v,):
            if isinstance(x, bool) or not isinstance(x, (int, float)) or not math.isfinite(x):
                raise ValueError(f"{prefix}.{f.name} = {v!r}: must be a finite number ({f.metadata['unit']})")
            if x < 0 and f.name not in signed:
                raise ValueError(f"{prefix}.{f.name} = {v!r}: must not be negative ({f.metadata['unit']})")


def describe(cls: type, prefix: str = "") -> list[dict[str, Any]]:
    """Every rule of ``cls`` (nested sections flattened as ``section.name``) with its default, unit and reason."""
    out = []
    for f in dataclasses.fields(cls):
        if f.metadata.get("unit") == "section":
            out += describe(f.default_factory, f"{prefix}{f.name}.")
            continue
        out.append(
            {"name": prefix + f.name, "default": f.default, "unit": f.metadata["unit"], "reason": f.metadata["reason"]}
        )
    return out
