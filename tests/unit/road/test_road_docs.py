"""docs/roads.md: its Python examples run, and its figures exist."""

from __future__ import annotations

import re

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import escooter_rs as es
from reference.paths import ROOT


def test_roads_doc_python_examples_run():
    text = (ROOT / "docs" / "roads.md").read_text()
    blocks = re.findall(r"```python\n(.*?)```", text, flags=re.S)
    assert blocks
    for block in blocks:
        exec(compile(block, "docs/roads.md", "exec"), {})


def test_roads_doc_figures_exist():
    text = (ROOT / "docs" / "roads.md").read_text()
    for name in re.findall(r"\(img/(road_[a-zA-Z_]+\.png)\)", text):
        assert (ROOT / "docs" / "img" / name).stat().st_size > 10_000


junk = st.one_of(
    st.none(),
    st.booleans(),
    st.integers(-(2**70), 2**70),
    st.floats(allow_nan=True),
    st.text(max_size=5),
    st.lists(st.floats(), max_size=3),
)


@settings(max_examples=60, deadline=None)
@given(cls=junk, n=junk, length=junk, dx=junk, seed=junk, conv=junk)
def test_garbage_only_raises_value_or_type_errors(cls, n, length, dx, seed, conv):
    try:
        road = es.Iso8608Road(cls, n_sines=n, convention=conv) if isinstance(cls, str) else es.Iso8608Road(n_sines=n)
        road.sample(length, dx, seed=seed)
    except (es.EscooterError, ValueError, TypeError, OverflowError):
        pass
    try:
        es.envelope(es.obstacle("B", 0.0), np.array([0.0, 0.01]), load_n=length, pressure_bar=dx)
    except (es.EscooterError, ValueError, TypeError):
        pass


def test_memory_guard_refuses_huge_batches():
    with pytest.raises(es.ParameterError):
        es.Iso8608Road("B", n_sines=8).sample(1e6, 1e-3, realisation=range(1000))
