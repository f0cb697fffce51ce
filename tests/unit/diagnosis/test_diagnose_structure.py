"""The diagnosis package's floor plan: no import cycle, one documented place for each rule,
an effect cannot be added without its signature, and the rules reach the tests they govern."""

from __future__ import annotations

import ast
import dataclasses
from pathlib import Path

import numpy as np
import pytest

import escooter_rs.diagnosis as diag
from escooter_rs.diagnosis.effects import BY_NAME, LIBRARY, Effect, Signature
from escooter_rs.diagnosis.rules import DEFAULT_RULES, Rules

PKG = Path(diag.__file__).parent


def _imports(path: Path) -> set[str]:
    """Modules of the diagnosis package that ``path`` imports, at module level or inside functions."""
    tree = ast.parse(path.read_text())
    out = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.level == 1:
            if node.module:
                out.add(node.module.split(".")[0])
            else:
                out.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module and node.module.startswith("escooter_rs.diagnosis."):
            out.add(node.module.split(".")[2])
    return out


def test_no_import_cycle_inside_diagnosis() -> None:
    """Every import, including function-level ones (which would hide a cycle), forms a DAG."""
    modules = {p.stem: p for p in PKG.rglob("*.py") if p.parent == PKG}
    graph = {m: {i for i in _imports(p) if i in modules and i != m} for m, p in modules.items()}
    assert graph["explain"] and "select" not in graph["explain"], graph["explain"]
    state: dict[str, int] = {}

    def visit(m: str, path: list[str]) -> None:
        if state.get(m) == 1:
            raise AssertionError("import cycle: " + " -> ".join(path + [m]))
        if state.get(m) == 2:
            return
        state[m] = 1
        for n in graph[m]:
            visit(n, path + [m])
        state[m] = 2

    for m in graph:
        if m != "__init__":
            visit(m, [])


def test_every_rule_documented() -> None:
    from escooter_rs.diagnosis.rules import SpectralRules

    for cls in (Rules, SpectralRules):
        for f in dataclasses.fields(cls):
            assert f.metadata.get("unit") and len(f.metadata.get("reason", "")) > 20, f.name
    names = {r["name"] for r in Rules.describe()}
    sections = {f.name for f in dataclasses.fields(Rules) if f.metadata["unit"] == "section"}
    assert sections == {"spectral"}
    assert names == {f.name for f in dataclasses.fields(Rules) if f.name not in sections} | {
        "spectral." + f.name for f in dataclasses.fields(SpectralRules)
    }


@pytest.mark.parametrize(
    ("field", "value"),
    [
        ("accept_gain", -0.1),
        ("held_out_nfev", float("nan")),
        ("recal_stiffness_trials", (0.9, "x")),
        ("coarse_speed_count", 0),
        ("spectral.accept_gain", -0.2),
        ("spectral.max_effects", 0),
    ],
)
def test_bad_rule_refused_by_name(field: str, value) -> None:
    from escooter_rs.diagnosis.rules import SpectralRules

    with pytest.raises(ValueError, match=f"Rules.{field}"):
        if field.startswith("spectral."):
            Rules(spectral=SpectralRules(**{field.split(".", 1)[1]: value}))
        else:
            Rules(**{field: value})


def test_run_diagnosis_refuses_a_non_rules() -> None:
    with pytest.raises(TypeError, match="rules"):
        diag.run_diagnosis(None, rules={"accept_gain": 0.3})  # type: ignore[arg-type]


def test_effect_without_signature_is_an_error() -> None:
    e = LIBRARY[1]
    kw = {f.name: getattr(e, f.name) for f in dataclasses.fields(Effect)}
    kw.pop("signature")
    with pytest.raises(TypeError, match="signature"):
        Effect(**kw)
    with pytest.raises(TypeError, match="signature"):
        Effect(**kw, signature=None)  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="unknown channel"):
        Signature(frozenset({"seat_az"}), None, (0.0, 10.0))
    with pytest.raises(ValueError, match="unknown window"):
        Signature(None, frozenset({"impact"}), (0.0, 10.0))


def test_every_effect_has_its_own_signature_and_evidence_field() -> None:
    assert len(BY_NAME) == len(LIBRARY)
    for e in LIBRARY:
        assert isinstance(e.signature, Signature), e.name
    # A region no signature claims: a 0-4 Hz approach residual on the hubs matches only effects
    # whose band and windows include it -- there is no match-everything default.
    region = {"channel": "front_hub_az", "event": "approach", "band_hz": [100.0, 250.0], "share_of_residual": 1.0}
    assert [e.name for e in LIBRARY if e.signature.matches(region)] == []


class _Run:
    def __init__(self, y: np.ndarray, fs: float) -> None:
        self.id, self.sample_rate_hz = "run1", fs
        self.channels = {"front_hub_az": y, "rear_hub_az": np.zeros_like(y), "deck_az": np.zeros_like(y)}


class _Case:
    def __init__(self, run: _Run) -> None:
        self.runs = [run]


def test_free_fall_rule_is_the_one_rule() -> None:
    """8 ms of free fall on a hub: evidence (and a full signature score) only when the rule's minimum allows it."""
    fs = 500.0
    y = np.zeros(1000)
    y[400:404] = -9.81  # 4 samples = 8 ms
    case = _Case(_Run(y, fs))
    liftoff = BY_NAME["tire_liftoff"]
    assert not liftoff.evidence(case, {}, DEFAULT_RULES).decisive  # type: ignore[misc]
    assert liftoff.signature_score([], case, {}, DEFAULT_RULES) == 0.0  # type: ignore[arg-type]
    loose = Rules(free_fall_min_s=0.005)
    ev = liftoff.evidence(case, {}, loose)  # type: ignore[misc]
    assert ev.decisive and "front hub about 8 ms" in ev.findings[0]
    assert liftoff.signature_score([], case, {}, loose) == 1.0  # type: ignore[arg-type]
    # The threshold itself: -9.81 is not below -10.
    assert not liftoff.evidence(case, {}, Rules(free_fall_min_s=0.005, free_fall_ms2=-10.0)).decisive  # type: ignore[misc]
